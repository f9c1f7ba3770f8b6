"""Episodes -> a LeRobot v3 dataset (``stage=export export.format=lerobot``).

The layout and what each file holds: :mod:`tactile_lfd.data.lerobot_v3`. Per frame (the
left TacTip's, 60 Hz): both TacTips' raw frames as ``video`` features (H.264 MP4, a key
frame every 2 frames as LeRobot writes them; yuv420p at ``crf``, or lossless RGB), the
measured poses as ``observation.state`` and the command issued at that frame as
``action`` (float32, :mod:`tactile_lfd.data.exporters.frames`); episodes of both kinds in
one dataset, told apart by their task. The native streams go to the side file at full
precision and rate.

What is lossy: yuv420p video (use ``lossless``), float32 poses in the frames table (the side
file keeps float64), the right TacTip's frames taken on the left one's clock (its nearest
frame; the same clock in simulation).
"""

from __future__ import annotations

import json
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from tactile_lfd.data import lerobot_v3 as v3
from tactile_lfd.data.atomic import staged
from tactile_lfd.data.episode import TACTILE, is_image_stream
from tactile_lfd.data.episode_io import EpisodeFile
from tactile_lfd.data.exporters.frames import FrameTable, frame_table, frames
from tactile_lfd.data.schema import LeRobotKeys
from tactile_lfd.media import H264Writer

STAT_FRAMES = 16
"""Frames per episode and TacTip sampled for the image statistics."""
STAT_SIDE = 64
"""Largest side of a sampled frame (strided) for the image statistics."""


def write_lerobot(
    files: Sequence[Path], dst: str | Path, lossless: bool = False, crf: int = 18,
    keys: LeRobotKeys | None = None,
) -> dict[str, Any]:
    """Write episode files as one LeRobot v3 dataset in the new folder ``dst``.

    Args:
        files: Episode files, in the order of their ``episode_index``.
        dst: The dataset's folder (must not exist; written beside it and moved there whole).
        lossless: Lossless RGB videos (else yuv420p at ``crf``).
        crf: x264's quality of yuv420p videos.
        keys: The feature names (default: :class:`~tactile_lfd.data.schema.LeRobotKeys`).

    Returns:
        ``dst``, ``episodes``, ``frames``, ``fps`` and the ``features`` written.

    Raises:
        FileExistsError: If ``dst`` exists.
        ValueError: If ``files`` is empty, or the episodes differ in frame rate or a
            TacTip's frame size (a video holds one size).
        EpisodeError: If an episode cannot be read.
    """
    if not files:
        raise ValueError("no episode to export")
    pa = v3.pyarrow()
    keys = keys or LeRobotKeys()
    video_keys = {TACTILE[0]: keys.tactile_left, TACTILE[1]: keys.tactile_right}
    with staged(Path(dst)) as root:
        writer = _Writer(pa, root, keys, video_keys, lossless, crf)
        try:
            for path in files:
                with EpisodeFile(path) as episode:
                    writer.add(episode)
        finally:
            writer.close()
        writer.finish()
    return {"dst": str(dst), "episodes": len(writer.episodes), "frames": writer.frames,
            "fps": writer.fps, "features": list(writer.features)}


class _Writer:
    """Appends episodes to the dataset being written at ``root``."""

    def __init__(self, pa: Any, root: Path, keys: LeRobotKeys, video_keys: dict[str, str],
                 lossless: bool, crf: int) -> None:
        self.pa, self.root, self.keys, self.video_keys = pa, root, keys, video_keys
        self.lossless, self.crf = lossless, crf
        self.fps: int | None = None
        self.frames = 0
        self.episodes: list[dict[str, Any]] = []
        self.tasks: dict[str, int] = {}
        self.features: dict[str, dict[str, Any]] = {}
        self.samples: dict[str, list[np.ndarray]] = {}
        self.videos: dict[str, H264Writer] = {}
        vector = pa.list_(pa.float32(), 12)
        self.schema = pa.schema([(keys.proprio, vector), (keys.command, vector),
                                 ("timestamp", pa.float32()), *((name, pa.int64()) for name in
                                                                v3.INDEX_FEATURES[1:])])
        self.data = self._parquet(v3.DATA_PATH.format(chunk_index=0, file_index=0), self.schema)
        self.streams = self._parquet(v3.STREAMS, pa.schema([
            ("episode_index", pa.int64()), ("stream", pa.string()),
            ("time", pa.list_(pa.float64())), ("value", pa.list_(pa.float64())),
            ("shape", pa.list_(pa.int64()))]))

    def _parquet(self, relative: str, schema: Any) -> Any:
        path = self.root / relative
        path.parent.mkdir(parents=True, exist_ok=True)
        return self.pa.parquet.ParquetWriter(path, schema)

    def add(self, episode: EpisodeFile) -> None:
        """Append one episode: its frames to the videos and tables, its streams aside."""
        table = frame_table(episode)
        index = len(self.episodes)
        fps = round(table.fps)
        if self.fps is None:
            self.fps = fps
        elif fps != self.fps:
            raise ValueError(f"{episode.path}: {table.fps:.2f} frames/s, but the episodes "
                             f"before it have {self.fps}: a LeRobot dataset has one rate")
        task = v3.TASK_TEXT[episode.meta.kind]
        task_index = self.tasks.setdefault(task, len(self.tasks))
        count = len(table.time)
        row: dict[str, Any] = {"episode_index": index, "tasks": [task], "length": count,
                               "data/chunk_index": 0, "data/file_index": 0,
                               "dataset_from_index": self.frames,
                               "dataset_to_index": self.frames + count}
        sampled = np.unique(np.linspace(0, count - 1, STAT_FRAMES).round().astype(int))
        for side, key in self.video_keys.items():
            row.update(self._video(episode, table, side, key, sampled))
        columns = {
            self.keys.proprio: table.state.astype(np.float32),
            self.keys.command: table.action.astype(np.float32),
            "timestamp": (np.arange(count) / self.fps).astype(np.float32),
            "frame_index": np.arange(count), "episode_index": np.full(count, index),
            "index": self.frames + np.arange(count), "task_index": np.full(count, task_index),
        }
        self.data.write_table(self.pa.table(
            [self._column(columns[field.name]) for field in self.schema],
            schema=self.schema))
        for name, values in columns.items():
            self.features.setdefault(name, _vector_feature(values))
            self.samples.setdefault(name, []).append(values)
        for name in columns.keys() | self.video_keys.values():
            stats = _stats(self.samples[name][-1], name in self.video_keys.values(), count)
            row.update({f"stats/{name}/{stat}": value for stat, value in stats.items()})
        self._side_streams(episode, table, index)
        row.update({"meta/episodes/chunk_index": 0, "meta/episodes/file_index": 0,
                    f"{v3.COLUMN_PREFIX}name": episode.meta.name,
                    f"{v3.COLUMN_PREFIX}kind": episode.meta.kind,
                    f"{v3.COLUMN_PREFIX}meta": json.dumps(episode.meta.to_attrs(), default=str)})
        self.episodes.append(row)
        self.frames += count

    def _column(self, values: np.ndarray) -> Any:
        if values.ndim == 2:
            return self.pa.FixedSizeListArray.from_arrays(self.pa.array(values.ravel()),
                                                          values.shape[1])
        return self.pa.array(values)

    def _video(self, episode: EpisodeFile, table: FrameTable, side: str, key: str,
               sampled: np.ndarray) -> dict[str, Any]:
        """Append one TacTip's frames to its video; its episode-table columns."""
        if side not in self.videos:
            self.videos[side] = H264Writer(
                self.root / v3.VIDEO_PATH.format(video_key=key, chunk_index=0, file_index=0),
                self.fps, crf=self.crf, gop=2, lossless=self.lossless, pad=False)
        video = self.videos[side]
        start, samples = video.frames, []
        for offset, chunk in _offsets(frames(episode, table, side)):
            shape = list(chunk.shape[1:])
            feature = self.features.setdefault(key, self._video_feature(shape))
            if feature["shape"] != shape:
                raise ValueError(f"{episode.path}: {side} frames of {shape}, but the episodes "
                                 f"before it have {feature['shape']}: a video has one size")
            for frame in chunk:
                video.write(frame)
            rows = sampled[(sampled >= offset) & (sampled < offset + len(chunk))] - offset
            step = max(1, max(shape[:2]) // STAT_SIDE)
            samples.append(chunk[rows, ::step, ::step])
        self.samples.setdefault(key, []).append(np.concatenate(samples))
        return {f"videos/{key}/chunk_index": 0, f"videos/{key}/file_index": 0,
                f"videos/{key}/from_timestamp": start / self.fps,
                f"videos/{key}/to_timestamp": video.frames / self.fps}

    def _video_feature(self, shape: list[int]) -> dict[str, Any]:
        height, width, channels = shape
        return {"dtype": "video", "shape": shape, "names": ["height", "width", "channels"],
                "info": {"video.height": height, "video.width": width, "video.codec": "h264",
                         "video.pix_fmt": "gbrp" if self.lossless else "yuv420p",
                         "video.is_depth_map": False, "video.fps": self.fps,
                         "video.channels": channels, "has_audio": False}}

    def _side_streams(self, episode: EpisodeFile, table: FrameTable, index: int) -> None:
        """The episode's native streams, one row each (TacTip rows: the frame times only)."""
        rows: dict[str, list[Any]] = {"episode_index": [], "stream": [], "time": [],
                                      "value": [], "shape": []}
        for name in episode.stream_names:
            image = is_image_stream(name)
            values = np.empty(0) if image else episode.read(name)
            for column, value in (("episode_index", index), ("stream", name),
                                  ("time", table.time if image else episode.time(name)),
                                  ("value", values.ravel()),
                                  ("shape", [] if image else list(values.shape[1:]))):
                rows[column].append(value)
        self.streams.write_table(self.pa.table(rows, schema=self.streams.schema))

    def close(self) -> None:
        """Close the videos and the parquet writers."""
        for video in self.videos.values():
            video.close()
        self.data.close()
        self.streams.close()

    def finish(self) -> None:
        """Write the meta files: episodes, tasks, stats and info."""
        pa, pq = self.pa, self.pa.parquet
        path = self.root / v3.EPISODES.format(chunk_index=0, file_index=0)
        path.parent.mkdir(parents=True, exist_ok=True)
        pq.write_table(pa.Table.from_pylist([_plain(row) for row in self.episodes]), path)
        tasks = sorted(self.tasks, key=self.tasks.get)
        pq.write_table(_pandas_indexed(pa, tasks), self.root / v3.TASKS)
        images = set(self.video_keys.values())
        stats = {name: _plain(_stats(np.concatenate(values), name in images, self.frames))
                 for name, values in self.samples.items()}
        (self.root / v3.STATS).write_text(json.dumps(stats, indent=4))
        features = {name: self.features[name] for name in
                    (*self.video_keys.values(), self.keys.proprio, self.keys.command,
                     *v3.INDEX_FEATURES)}
        info = {
            "codebase_version": v3.CODEBASE_VERSION, "robot_type": v3.ROBOT_TYPE,
            "total_episodes": len(self.episodes), "total_frames": self.frames,
            "total_tasks": len(tasks), "chunks_size": v3.CHUNKS_SIZE,
            "data_files_size_in_mb": v3.DATA_FILES_SIZE_IN_MB,
            "video_files_size_in_mb": v3.VIDEO_FILES_SIZE_IN_MB, "fps": self.fps,
            "splits": {"train": f"0:{len(self.episodes)}"}, "data_path": v3.DATA_PATH,
            "video_path": v3.VIDEO_PATH, "features": features,
        }
        (self.root / v3.INFO).write_text(json.dumps(info, indent=4))


def _offsets(chunks: Any) -> Any:
    """``(offset, chunk)`` of consecutive chunks: the index of each chunk's first frame."""
    offset = 0
    for chunk in chunks:
        yield offset, chunk
        offset += len(chunk)


def _vector_feature(values: np.ndarray) -> dict[str, Any]:
    """The ``info.json`` entry of a frames-table column."""
    dtype = "float32" if values.dtype == np.float32 else "int64"
    if values.ndim == 2:
        return {"dtype": dtype, "shape": [values.shape[1]], "names": list(v3.POSE_NAMES)}
    return {"dtype": dtype, "shape": [1], "names": None}


def _stats(values: np.ndarray, image: bool, count: int) -> dict[str, np.ndarray]:
    """LeRobot's statistics of a feature's values.

    Args:
        values: ``(N,)`` or ``(N, D)`` frames-table values, or ``(N, H, W, 3)`` uint8 sampled
            frames (statistics per channel in [0, 1], shaped ``(3, 1, 1)``).
        image: Whether ``values`` are frames.
        count: The frames they stand for.

    Returns:
        ``min``, ``max``, ``mean``, ``std``, the quantiles of
        :data:`~tactile_lfd.data.lerobot_v3.STAT_QUANTILES` and ``count`` (``(1,)``).
    """
    x = (values.reshape(-1, 3) / 255.0 if image
         else values.reshape(len(values), -1).astype(np.float64))
    out = {"min": x.min(0), "max": x.max(0), "mean": x.mean(0), "std": x.std(0),
           **{name: np.quantile(x, q, axis=0) for name, q in v3.STAT_QUANTILES.items()}}
    if image:
        out = {name: value.reshape(3, 1, 1) for name, value in out.items()}
    return {**out, "count": np.array([count])}


def _plain(row: dict[str, Any]) -> dict[str, Any]:
    """A row with NumPy values as lists and scalars (for JSON and pyarrow)."""
    return {key: value.tolist() if isinstance(value, np.ndarray | np.generic) else value
            for key, value in row.items()}


def _pandas_indexed(pa: Any, tasks: list[str]) -> Any:
    """``meta/tasks.parquet``: ``task_index`` with the tasks as the pandas index.

    LeRobot reads it with ``pandas.read_parquet`` and looks tasks up by index, so the file
    carries the pandas metadata that makes the task strings the index (what
    ``DataFrame.to_parquet`` writes), without needing pandas here.
    """
    index = "__index_level_0__"
    metadata = {
        "index_columns": [index],
        "column_indexes": [{"name": None, "field_name": None, "pandas_type": "unicode",
                            "numpy_type": "object", "metadata": {"encoding": "UTF-8"}}],
        "columns": [{"name": "task_index", "field_name": "task_index", "pandas_type": "int64",
                     "numpy_type": "int64", "metadata": None},
                    {"name": None, "field_name": index, "pandas_type": "unicode",
                     "numpy_type": "object", "metadata": None}],
        "attributes": {}, "creator": {"library": "pyarrow", "version": pa.__version__},
        "pandas_version": "2.2.3",
    }
    table = pa.table({"task_index": pa.array(range(len(tasks)), pa.int64()),
                      index: pa.array(tasks, pa.string())})
    return table.replace_schema_metadata({"pandas": json.dumps(metadata)})
