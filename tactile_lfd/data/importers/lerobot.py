"""A LeRobot v3 dataset -> episodes: ``data=lerobot data.repo=PATH`` trains on it.

The dataset's episodes become episode files once, in an artifact of the cache
(``<data.cache_dir>/stages/lerobot_import/<key>/{demos,cae_trials}/``, keyed by the
dataset's files (path, size, modification time), ``data.lerobot`` and
``data.compression``), which the stages then read as recorded data. Which feature holds
which stream: ``data.lerobot`` (:class:`~tactile_lfd.data.schema.LeRobotKeys`); the two
TacTips must be ``video`` features.

- A dataset this project exported (:mod:`tactile_lfd.data.exporters.lerobot`) carries its
  side file of native streams and each episode's name, kind and metadata: it comes back as
  the episodes it was made of (frames as the videos decode them: exact when exported
  ``lossless``).
- Any other dataset: episode ``i`` becomes ``demo_<i>`` (``cae_<i>`` if its task is the
  exporter's CAE-trial task), ``source="lerobot"``; both TacTips' frames and
  ``observation.state`` at the frames' ``timestamp``, the ``action`` of frame ``k`` as the
  command at ``timestamp + 1/fps`` (the command issued at the frame, which preprocessing
  reads one frame later: ``preprocess.command_lead``).
"""

from __future__ import annotations

import json
import logging
from collections.abc import Iterator
from dataclasses import asdict
from pathlib import Path
from typing import Any

import numpy as np
from omegaconf import DictConfig

from tactile_lfd.data import lerobot_v3 as v3
from tactile_lfd.data.artifacts import cached_artifact
from tactile_lfd.data.dataset import Dataset
from tactile_lfd.data.episode import COMMAND, PROPRIO, TACTILE, EpisodeError, EpisodeMeta
from tactile_lfd.data.episode_io import EpisodeWriter
from tactile_lfd.data.schema import LeRobotKeys
from tactile_lfd.media import read_video
from tactile_lfd.structured import to_dataclass

log = logging.getLogger(__name__)

FOLDERS = {"demo": "demos", "cae_trial": "cae_trials"}
"""The artifact's dataset folder of each kind."""
PREFIX = {"demo": "demo", "cae_trial": "cae"}
"""Episode names of a dataset that does not carry them: ``demo_0003``, ``cae_0003``."""
VERSION = 1
"""Of this conversion: part of the artifact's key."""


def lerobot_dirs(cfg: DictConfig) -> tuple[Path, Path]:
    """The demonstrations' and CAE trials' folders of ``data=lerobot``, converted if needed.

    Raises:
        ValueError: If ``data.repo`` is not set, or the dataset lacks a feature of
            ``data.lerobot`` (naming it and the features it has).
        FileNotFoundError: If ``data.repo`` holds no LeRobot dataset.
    """
    if cfg.data.repo is None:
        raise ValueError("data=lerobot needs data.repo=PATH (a LeRobot v3 dataset folder)")
    repo = Path(cfg.data.repo).resolve()
    v3.read_info(repo)
    keys = to_dataclass(cfg.data.lerobot, LeRobotKeys)
    compression = str(cfg.data.compression)
    files = [[str(p.relative_to(repo)), p.stat().st_size, p.stat().st_mtime_ns]
             for p in sorted(repo.rglob("*")) if p.is_file()]
    payload = {"repo": str(repo), "files": files, "keys": asdict(keys),
               "compression": compression, "version": VERSION}
    artifact = cached_artifact(Path(cfg.data.cache_dir) / "stages", "lerobot_import", payload,
                               lambda folder: import_lerobot(repo, folder, keys, compression),
                               lock_timeout=cfg.data.lock_timeout)
    return artifact.path / FOLDERS["demo"], artifact.path / FOLDERS["cae_trial"]


def import_lerobot(
    repo: str | Path, dst: str | Path, keys: LeRobotKeys | None = None,
    compression: str = "lzf",
) -> dict[str, Any]:
    """Write the episodes of the LeRobot dataset ``repo`` into ``dst/demos``, ``dst/cae_trials``.

    Args:
        repo: The dataset's folder.
        dst: Where the two dataset folders go (both created, maybe empty).
        keys: Which features hold which stream (default: the exporter's names).
        compression: HDF5 filter of the episode files.

    Returns:
        ``demos`` and ``cae_trials``: the episode names written of each kind.

    Raises:
        ValueError: If a feature of ``keys`` is missing or not a video.
        EpisodeError: If an episode's data or video cannot be read (naming the file).
    """
    pa = v3.pyarrow()
    repo, dst, keys = Path(repo), Path(dst), keys or LeRobotKeys()
    info = v3.read_info(repo)
    _check_features(repo, info["features"], keys)
    datasets = {kind: Dataset(dst / folder, create=True) for kind, folder in FOLDERS.items()}
    streams = _side_streams(pa, repo)
    tables: dict[Path, dict[str, np.ndarray]] = {}
    written: dict[str, list[str]] = {"demos": [], "cae_trials": []}
    for row in sorted(_episode_rows(pa, repo), key=lambda r: r["episode_index"]):
        data_file = repo / info["data_path"].format(chunk_index=row["data/chunk_index"],
                                                    file_index=row["data/file_index"])
        if data_file not in tables:
            tables[data_file] = _frames_table(pa, data_file, keys)
        table = tables[data_file]
        rows = table["episode_index"] == row["episode_index"]
        meta = _meta(row, repo)
        native = streams.get(row["episode_index"], {})
        time = native[TACTILE[0]][0] if native else table["timestamp"][rows]
        with EpisodeWriter(datasets[meta.kind].path(meta.name), meta, compression) as writer:
            for side, key in zip(TACTILE, (keys.tactile_left, keys.tactile_right), strict=True):
                frames = _video_frames(repo, info, row, key, len(time))
                for t, frame in zip(time, frames, strict=True):
                    writer.append(side, t, frame)
            if native:
                for name, (t, value) in native.items():
                    if name not in TACTILE:
                        writer.append(name, t, value)
            else:
                writer.append(PROPRIO, time, table[keys.proprio][rows])
                writer.append(COMMAND, time + 1.0 / info["fps"], table[keys.command][rows])
            path = writer.commit()
        datasets[meta.kind].register(path)
        written[FOLDERS[meta.kind]].append(meta.name)
    log.info("imported %d demos and %d CAE trials from %s", len(written["demos"]),
             len(written["cae_trials"]), repo)
    return written


def _check_features(repo: Path, features: dict[str, Any], keys: LeRobotKeys) -> None:
    for field, key in asdict(keys).items():
        if key not in features:
            raise ValueError(f"{repo}: no feature {key!r} (data.lerobot.{field}); its "
                             f"features: {sorted(features)}")
        if field.startswith("tactile") and features[key]["dtype"] != "video":
            raise ValueError(f"{repo}: feature {key!r} (data.lerobot.{field}) is "
                             f"{features[key]['dtype']!r}; only video features are read")


def _episode_rows(pa: Any, repo: Path) -> list[dict[str, Any]]:
    """The episodes table's rows, without the per-episode statistics."""
    rows = []
    for path in sorted((repo / "meta" / "episodes").glob("*/*.parquet")):
        names = [n for n in pa.parquet.read_schema(path).names if not n.startswith("stats/")]
        rows += pa.parquet.read_table(path, columns=names).to_pylist()
    if not rows:
        raise FileNotFoundError(f"{repo}: no episode in meta/episodes/")
    return rows


def _frames_table(pa: Any, path: Path, keys: LeRobotKeys) -> dict[str, np.ndarray]:
    """The columns of a data file the episodes need: ``(N,)`` or ``(N, 12)`` float64."""
    table = pa.parquet.read_table(path, columns=["episode_index", "timestamp", keys.proprio,
                                                 keys.command])
    out = {}
    for name in table.column_names:
        column = table.column(name).combine_chunks()
        if pa.types.is_fixed_size_list(column.type) or pa.types.is_list(column.type):
            out[name] = column.flatten().to_numpy().reshape(len(column), -1).astype(np.float64)
        else:
            out[name] = column.to_numpy().astype(np.float64)
    out["episode_index"] = out["episode_index"].astype(np.int64)
    return out


def _side_streams(pa: Any, repo: Path) -> dict[int, dict[str, tuple[np.ndarray, np.ndarray]]]:
    """The exporter's native streams by episode index and name: ``(time, value)``."""
    path = repo / v3.STREAMS
    if not path.is_file():
        return {}
    table = pa.parquet.read_table(path)
    out: dict[int, dict[str, tuple[np.ndarray, np.ndarray]]] = {}
    for i in range(table.num_rows):
        row = {name: table.column(name)[i] for name in table.column_names}
        shape = row["shape"].as_py()
        time = row["time"].values.to_numpy()
        value = row["value"].values.to_numpy().reshape(len(time), *shape) if shape else None
        out.setdefault(row["episode_index"].as_py(), {})[row["stream"].as_py()] = (time, value)
    return out


def _meta(row: dict[str, Any], repo: Path) -> EpisodeMeta:
    """The episode's metadata: the exporter's, else a name from its index and task."""
    stored = row.get(f"{v3.COLUMN_PREFIX}meta")
    if stored:
        meta = EpisodeMeta.from_attrs(json.loads(stored))
    else:
        kind = "cae_trial" if v3.TASK_TEXT["cae_trial"] in (row.get("tasks") or []) else "demo"
        meta = EpisodeMeta(name=f"{PREFIX[kind]}_{row['episode_index']:04d}", kind=kind,
                           source="lerobot")
    meta.extra = {**meta.extra, "lerobot": {"repo": str(repo),
                                             "episode_index": row["episode_index"]}}
    return meta


def _video_frames(repo: Path, info: dict[str, Any], row: dict[str, Any], key: str,
                  count: int) -> Iterator[np.ndarray]:
    """The ``count`` frames of one episode in the video of feature ``key``.

    Raises:
        EpisodeError: If the video holds fewer frames there (naming the file).
    """
    path = repo / info["video_path"].format(video_key=key,
                                            chunk_index=row[f"videos/{key}/chunk_index"],
                                            file_index=row[f"videos/{key}/file_index"])
    start = float(row[f"videos/{key}/from_timestamp"])
    read = 0
    for frame in read_video(path, max(0.0, start - 0.5 / info["fps"]), count):
        read += 1
        yield frame
    if read < count:
        raise EpisodeError(path, f"episode {row['episode_index']}: {read} frames from "
                                 f"{start:.3f} s, the episodes table says {count}")
