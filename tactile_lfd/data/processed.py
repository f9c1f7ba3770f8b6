"""The processed dataset: episodes synchronised onto the tactile frame times.

This is the interface between preprocessing (which writes it) and training (which reads
it). Every array of one episode has the same first dimension ``T``, the number of tactile
frames.

A processed dataset is one HDF5 file, written atomically by :class:`ProcessedWriter`::

    /                       attrs: format="tactile_lfd.processed", format_version=1,
                                   info (JSON: cache key, preprocess config, sources, skipped)
    /episodes/<name>/       attrs: kind  (tactile: float32 grey with preprocess.threshold=null)
        time     (T,) float64       tactile    (T, 2, S, S) uint8, one chunk per frame
        ssim     (T, 2) float32     proprio    (T, 12) float32     action (T, 12) float32
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import h5py
import numpy as np

from tactile_lfd.data.atomic import AbortOnExit, commit, temp_path
from tactile_lfd.data.finite import require_finite

FORMAT = "tactile_lfd.processed"
FORMAT_VERSION = 1
ARRAYS = ("time", "tactile", "ssim", "proprio", "action")


@dataclass(frozen=True)
class ProcessedEpisode:
    """One episode after the paper's preprocessing.

    Attributes:
        name: Episode name, unique within its dataset (e.g. ``"demo_0003"``).
        kind: ``"demo"`` (a grasp demonstration) or ``"cae_trial"`` (random contact).
        time: ``(T,)`` float64 seconds, the tactile frame timestamps.
        tactile: ``(T, 2, S, S)`` uint8 in ``{0, 1}``: binary images, left then right
            (float32 grey levels in ``[0, 1]`` with ``preprocess.threshold=null``).
        ssim: ``(T, 2)`` float32, SSIM of each frame against the episode's first frame
            (left, right): the paper's tactile image difference ``e_t``.
        proprio: ``(T, 12)`` float32 measured poses, interpolated to the frame times.
        action: ``(T, 12)`` float32 commanded poses, median-filtered and interpolated.
    """

    name: str
    kind: str
    time: np.ndarray
    tactile: np.ndarray
    ssim: np.ndarray
    proprio: np.ndarray
    action: np.ndarray

    def __post_init__(self) -> None:
        n = len(self.time)
        for key in ("tactile", "ssim", "proprio", "action"):
            if len(getattr(self, key)) != n:
                raise ValueError(
                    f"episode {self.name!r}: {key} has {len(getattr(self, key))} rows, "
                    f"time has {n}"
                )


class ProcessedWriter(AbortOnExit):
    """Writes processed episodes one by one into a temporary file, committed atomically.

    Args:
        path: The processed dataset file to create.
    """

    def __init__(self, path: str | Path) -> None:
        self.path = Path(path)
        self._tmp = temp_path(self.path)
        self._file: h5py.File | None = h5py.File(self._tmp, "w")
        self._file.attrs.update({"format": FORMAT, "format_version": FORMAT_VERSION})
        self._episodes = self._file.create_group("episodes")

    def add(self, episode: ProcessedEpisode) -> None:
        """Append one episode (names must be unique).

        Raises:
            NonFiniteError: If an array holds a NaN or infinity (naming the episode, the
                array and the first bad index; nothing of the episode is written).
        """
        for key in ARRAYS:
            require_finite(getattr(episode, key), f"episode {episode.name!r}: {key}")
        group = self._episodes.create_group(episode.name)
        group.attrs["kind"] = episode.kind
        for key in ARRAYS:
            array = getattr(episode, key)
            chunks = (1, *array.shape[1:]) if key == "tactile" and len(array) else None
            group.create_dataset(key, data=array, chunks=chunks, compression="lzf")

    def commit(self, info: dict[str, Any]) -> Path:
        """Store ``info``, close the file and move it into place; returns its path.

        Args:
            info: JSON-serialisable facts, the ``info`` attribute (see :func:`read_info`).
        """
        assert self._file is not None, "ProcessedWriter already closed"
        self._file.attrs["info"] = json.dumps(info)
        self._file.close()
        self._file = None
        commit(self._tmp, self.path)
        return self.path

    def abort(self) -> None:
        """Discard the file if it was not committed."""
        if self._file is not None:
            self._file.close()
            self._file = None
            self._tmp.unlink(missing_ok=True)


def save_processed(
    path: str | Path, episodes: list[ProcessedEpisode], info: dict[str, Any] | None = None
) -> Path:
    """Write processed episodes to one HDF5 file atomically; returns its path."""
    with ProcessedWriter(path) as writer:
        for episode in episodes:
            writer.add(episode)
        return writer.commit(info or {})


def load_processed(path: str | Path) -> list[ProcessedEpisode]:
    """Read a processed dataset file: its episodes, sorted by name.

    Raises:
        ValueError: If the file is not a processed dataset, an episode lacks an array or
            its arrays' rows differ, or an array holds a NaN or infinity (naming the file,
            the episode, the array and the first bad index).
    """
    with _open(path) as f:
        if "episodes" not in f:
            raise ValueError(f"{path}: not a processed dataset (no /episodes group)")
        return [_read_episode(path, name, group) for name, group in sorted(f["episodes"].items())]


def _read_episode(path: str | Path, name: str, group: h5py.Group) -> ProcessedEpisode:
    """Episode ``name`` of the processed file ``path``, its arrays checked finite."""
    missing = [key for key in ARRAYS if key not in group]
    if missing or "kind" not in group.attrs:
        raise ValueError(f"{path}: episode {name!r} lacks {missing or 'its kind'} (has "
                         f"{sorted(group)})")
    arrays = {key: group[key][()] for key in ARRAYS}
    for key, array in arrays.items():
        require_finite(array, f"{path}: episode {name!r}: {key}")
    try:
        return ProcessedEpisode(name=name, kind=str(group.attrs["kind"]), **arrays)
    except ValueError as error:
        raise ValueError(f"{path}: {error}") from None


def read_info(path: str | Path) -> dict[str, Any]:
    """The ``info`` a processed file was written with (cache key, config, sources, skipped).

    Raises:
        ValueError: If the file is not a processed dataset or its ``info`` is not a JSON
            object (naming the file).
    """
    with _open(path) as f:
        try:
            info = json.loads(f.attrs["info"])
        except (KeyError, TypeError, ValueError) as error:
            raise ValueError(f"{path}: its info attribute cannot be read: {error}") from None
    if not isinstance(info, dict):
        raise ValueError(f"{path}: its info attribute is not a JSON object")
    return info


def _open(path: str | Path) -> h5py.File:
    try:
        f = h5py.File(path, "r")
    except OSError as err:
        raise ValueError(f"{path}: cannot be opened as HDF5: {err}") from None
    found = f.attrs.get("format")
    if found != FORMAT:
        f.close()
        raise ValueError(f"{path}: not a processed dataset (format {found!r})")
    return f
