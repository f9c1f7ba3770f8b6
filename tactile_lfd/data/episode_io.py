"""Reading and writing episode files (the HDF5 layout of :mod:`tactile_lfd.data.episode`).

Writers stream samples into a temporary file and move it into place only when the episode
is whole (:class:`EpisodeWriter`), so long episodes never sit in memory and an interrupted
recording leaves no partial file. Readers (:class:`EpisodeFile`) check the layout when they
open a file and raise :class:`~tactile_lfd.data.episode.EpisodeError` naming the file and
the problem; frames are read lazily, in slices.
"""

from __future__ import annotations

from pathlib import Path
from types import TracebackType
from typing import Any

import h5py
import numpy as np

from tactile_lfd.data.atomic import AbortOnExit, commit, temp_path
from tactile_lfd.data.episode import (
    REQUIRED_STREAMS,
    Episode,
    EpisodeError,
    EpisodeMeta,
    Stream,
    check_stream,
    is_image_stream,
)
from tactile_lfd.data.finite import NonFiniteError, first_non_finite, require_finite

# HDF5 filters by name; on camera frames lzf writes ~3x faster than gzip, which is only
# ~1.2-1.7x smaller (benchmarks/bench_data.py)
COMPRESSION: dict[str, dict[str, Any]] = {
    "gzip": {"compression": "gzip", "compression_opts": 4},
    "lzf": {"compression": "lzf"},
    "none": {},
}
DEFAULT_COMPRESSION = "lzf"
VECTOR_CHUNK_ROWS = 1024
BLOCK_BYTES = 32 * 2**20  # buffered samples (all streams) written to the file at once


def value_key(name: str) -> str:
    """The dataset holding stream ``name``'s samples: ``frames`` for images, else ``value``."""
    return "frames" if is_image_stream(name) else "value"


class EpisodeWriter(AbortOnExit):
    """Appends timestamped samples to an episode file, committed atomically.

    Example::

        with EpisodeWriter(path, meta) as w:
            w.append("proprio", t, poses)        # (n,), (n, 12); call again to extend
            ...
            w.commit()                           # without it, nothing is written

    Args:
        path: The episode file to create (``<dataset>/<name>.h5``).
        meta: The episode's metadata; :attr:`meta` may be updated until :meth:`commit`.
        compression: A key of :data:`COMPRESSION`, for every dataset.
    """

    def __init__(
        self,
        path: str | Path,
        meta: EpisodeMeta,
        compression: str = DEFAULT_COMPRESSION,
        block_bytes: int = BLOCK_BYTES,
    ) -> None:
        if compression not in COMPRESSION:
            raise ValueError(f"compression {compression!r} not in {sorted(COMPRESSION)}")
        self.path = Path(path)
        self.meta = meta
        self._filters = {**COMPRESSION[compression], "fletcher32": True}
        self._tmp = temp_path(self.path)
        self._file: h5py.File | None = h5py.File(self._tmp, "w")
        self._streams = self._file.create_group("streams")
        self._last_time: dict[str, float] = {}
        self._counts: dict[str, int] = {}  # samples appended per stream
        self._shapes: dict[str, tuple[int, ...]] = {}
        self._pending: dict[str, list[tuple[np.ndarray, np.ndarray]]] = {}
        self._pending_bytes = 0
        self._block_bytes = block_bytes

    def append(self, name: str, time: Any, value: Any) -> None:
        """Append samples to stream ``name`` (created on first use).

        Samples are checked at once and buffered; they reach the file in blocks of about
        ``block_bytes`` (many small appends to compressed chunks are slow), at the latest
        on :meth:`commit`.

        Args:
            name: Stream name (see the layout in :mod:`tactile_lfd.data.episode`).
            time: ``(n,)`` seconds (or a scalar for one sample), later than the last ones.
            value: ``(n, ...)`` samples (or one sample without the leading axis).

        Raises:
            ValueError: If the samples break the format or hold a NaN or infinity
                (:class:`~tactile_lfd.data.finite.NonFiniteError`), naming the stream.
        """
        time = np.array(time, dtype=np.float64)
        value = np.array(value)
        if time.ndim == 0:
            time, value = time[None], value[None]
        if not is_image_stream(name):
            value = value.astype(np.float64)
        check_stream(name, time, value.shape, value.dtype)
        require_finite(value, f"stream {name!r}", offset=self._counts.get(name, 0))
        self._counts[name] = self._counts.get(name, 0) + len(value)
        if name in self._last_time and time[0] <= self._last_time[name]:
            raise ValueError(
                f"stream {name!r}: time {time[0]:.6f} s is not after the last sample "
                f"({self._last_time[name]:.6f} s)"
            )
        shape = self._shapes.setdefault(name, value.shape[1:])
        if shape != value.shape[1:]:
            raise ValueError(
                f"stream {name!r}: sample shape {value.shape[1:]} differs from the first "
                f"samples' {shape}"
            )
        self._last_time[name] = float(time[-1])
        self._pending.setdefault(name, []).append((time, value))
        self._pending_bytes += time.nbytes + value.nbytes
        if self._pending_bytes >= self._block_bytes:
            self.flush()

    def flush(self) -> None:
        """Write the buffered samples of every stream to the (temporary) file."""
        for name, blocks in self._pending.items():
            time = np.concatenate([t for t, _ in blocks])
            value = np.concatenate([v for _, v in blocks])
            if name not in self._streams:
                self._create(name, value)
            group = self._streams[name]
            for ds, array in ((group["time"], time), (group[value_key(name)], value)):
                n = ds.shape[0]
                ds.resize(n + len(array), axis=0)
                ds[n:] = array
        self._pending.clear()
        self._pending_bytes = 0

    def commit(self) -> Path:
        """Write the metadata, close the file and move it into place.

        Returns:
            The episode file's path.

        Raises:
            ValueError: If a required stream is missing (nothing is written).
        """
        assert self._file is not None, "EpisodeWriter already closed"
        self.flush()
        missing = [n for n in REQUIRED_STREAMS if n not in self._streams]
        if missing:
            self.abort()
            raise ValueError(f"episode {self.meta.name!r}: missing streams {missing}")
        self._file.attrs.update(self.meta.to_attrs())
        self._file.close()
        self._file = None
        commit(self._tmp, self.path)
        return self.path

    def abort(self) -> None:
        """Discard everything written so far."""
        self._pending.clear()
        if self._file is not None:
            self._file.close()
            self._file = None
        self._tmp.unlink(missing_ok=True)


    def _create(self, name: str, value: np.ndarray) -> None:
        group = self._streams.create_group(name)
        tail = value.shape[1:]
        rows = 1 if is_image_stream(name) else VECTOR_CHUNK_ROWS
        shuffle = not is_image_stream(name)
        group.create_dataset(
            "time", shape=(0,), maxshape=(None,), dtype=np.float64,
            chunks=(VECTOR_CHUNK_ROWS,), shuffle=True, **self._filters,
        )  # fmt: skip
        group.create_dataset(
            value_key(name), shape=(0, *tail), maxshape=(None, *tail), dtype=value.dtype,
            chunks=(rows, *tail), shuffle=shuffle, **self._filters,
        )  # fmt: skip


def write_episode(
    path: str | Path, episode: Episode, compression: str = DEFAULT_COMPRESSION
) -> Path:
    """Write an in-memory episode to ``path`` atomically.

    Raises:
        ValueError: If the episode breaks the format (nothing is written).
    """
    episode.check()
    with EpisodeWriter(path, episode.meta, compression) as writer:
        for name, stream in episode.streams.items():
            writer.append(name, stream.time, stream.value)
        return writer.commit()


class EpisodeFile:
    """An episode file opened for reading; its layout is checked on opening.

    Timestamps are read at once (small); values stay on disk until :meth:`read`.

    Args:
        path: The episode file.

    Raises:
        EpisodeError: If the file cannot be opened, is not an episode, lacks a required
            stream, or a stream is malformed (lengths, timestamps, shapes).
    """

    def __init__(self, path: str | Path) -> None:
        self.path = Path(path)
        try:
            self._file = h5py.File(self.path, "r")
        except (OSError, ValueError) as err:
            raise EpisodeError(
                self.path, f"cannot be opened as HDF5 (truncated or corrupt file?): {err}"
            ) from None
        try:
            self.meta = EpisodeMeta.from_attrs(self._file.attrs)
            self._times = self._check_streams()
        except (ValueError, KeyError, OSError) as err:
            self._file.close()
            raise EpisodeError(self.path, str(err).strip("'\"")) from None

    @property
    def stream_names(self) -> list[str]:
        """Names of the streams in the file."""
        return list(self._times)

    def time(self, name: str) -> np.ndarray:
        """``(N,)`` timestamps of stream ``name`` (seconds)."""
        return self._times[name]

    def read(self, name: str, index: slice | np.ndarray = slice(None)) -> np.ndarray:
        """Read stream ``name``'s values (all, a slice or sorted indices).

        Raises:
            EpisodeError: If the stored data cannot be decoded (checksum or filter error),
                or holds a NaN or infinity (naming the stream and the first bad sample).
        """
        try:
            values = self._file["streams"][name][value_key(name)][index]
        except OSError as err:
            raise EpisodeError(self.path, f"stream {name!r}: unreadable data ({err})") from None
        bad = first_non_finite(values)
        if bad is not None:
            sample = int(np.arange(len(self._times[name]))[index][bad[0]])  # in the stream
            error = NonFiniteError(f"stream {name!r}", (sample, *bad[1:]), float(values[bad]))
            raise EpisodeError(self.path, str(error))
        return values

    def load(self) -> Episode:
        """The whole episode in memory."""
        streams = {n: Stream(self.time(n), self.read(n)) for n in self.stream_names}
        return Episode(self.meta, streams)

    def close(self) -> None:
        """Close the file."""
        self._file.close()

    def __enter__(self) -> EpisodeFile:
        return self

    def __exit__(
        self,
        exc_type: type[BaseException] | None,
        exc: BaseException | None,
        tb: TracebackType | None,
    ) -> None:
        self.close()

    def _check_streams(self) -> dict[str, np.ndarray]:
        if "streams" not in self._file:
            raise ValueError("no /streams group")
        group = self._file["streams"]
        missing = [n for n in REQUIRED_STREAMS if n not in group]
        if missing:
            raise ValueError(f"missing streams {missing} (has {sorted(group)})")
        times = {}
        for name in group:
            for key in ("time", value_key(name)):
                if key not in group[name]:
                    raise ValueError(f"stream {name!r}: no {key!r} dataset")
            values = group[name][value_key(name)]
            times[name] = group[name]["time"][()]
            check_stream(name, times[name], values.shape, values.dtype)
        return times


def read_episode(path: str | Path) -> Episode:
    """Read a whole episode file into memory.

    Raises:
        EpisodeError: Naming the file and the problem.
    """
    with EpisodeFile(path) as f:
        return f.load()
