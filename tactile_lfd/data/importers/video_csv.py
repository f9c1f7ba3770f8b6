"""Tactile videos plus a CSV of poses -> episodes.

One recording is a folder::

    <recording>/
      tactile_left.mp4     the left TacTip's frames (.mp4, .avi, .mkv or .mov; OpenCV reads it)
      tactile_right.mp4
      poses.csv            header row, then one row per ~1 kHz sample, times in seconds:
                           time, pose_left_{x,y,z,qx,qy,qz,qw}, pose_right_{...},
                                 command_left_{...}, command_right_{...}
      frames.csv           optional: header time_left,time_right, one row per frame, on
                           poses.csv's clock; without it frame i is at i / importer.fps s

Positions are metres, orientations quaternions ``x, y, z, w`` in the world frame (they
become rotation vectors). Times are shifted so that the earliest sample is at 0; the
shift is kept in the episode's ``extra["time_origin_s"]``.
"""

from __future__ import annotations

import csv
from pathlib import Path
from typing import Any

import cv2
import numpy as np

from tactile_lfd.data.dataset import Dataset
from tactile_lfd.data.episode import COMMAND, PROPRIO, TACTILE, EpisodeError, EpisodeMeta
from tactile_lfd.data.episode_io import EpisodeWriter
from tactile_lfd.data.finite import first_non_finite
from tactile_lfd.data.importers.common import episode_name, join_arms, pose_from_quat, sorted_unique

POSES_CSV = "poses.csv"
FRAMES_CSV = "frames.csv"
VIDEO_SUFFIXES = (".mp4", ".avi", ".mkv", ".mov")
POSE_FIELDS = ("x", "y", "z", "qx", "qy", "qz", "qw")
# the pose streams and the column prefixes of their (left, right) arms
POSE_STREAMS = {PROPRIO: ("pose_left", "pose_right"), COMMAND: ("command_left", "command_right")}
FRAME_COLUMNS = {"tactile_left": "time_left", "tactile_right": "time_right"}
POSE_COLUMNS = ("time",) + tuple(
    f"{arm}_{field}" for arms in POSE_STREAMS.values() for arm in arms for field in POSE_FIELDS
)


def find_recordings(src: Path) -> list[Path]:
    """The recording folders at ``src``: itself if it is one, else its sub-folders that are."""
    if (src / POSES_CSV).is_file():
        return [src]
    return sorted(p for p in src.iterdir() if (p / POSES_CSV).is_file()) if src.is_dir() else []


def import_recording(folder: Path, dataset: Dataset, cfg: Any) -> Path:
    """Import one recording folder as an episode of ``dataset`` (registered in its manifest).

    Args:
        folder: The recording folder (layout in the module docstring).
        dataset: Destination.
        cfg: The ``importer`` config node (uses ``kind``, ``fps``, ``compression``).

    Returns:
        The episode file.

    Raises:
        EpisodeError: Naming the file and the problem (missing file or column, a ``nan``
            or infinite cell, unreadable video, frame count differing from ``frames.csv``).
    """
    table = _read_csv(folder / POSES_CSV, POSE_COLUMNS)
    videos = {side: _video_path(folder, side) for side in TACTILE}
    frame_times = _frame_times(folder)
    first_frames = [float(t[0]) for t in frame_times.values() if len(t)] if frame_times else [0.0]
    origin = min(float(table["time"].min()), *first_frames)
    meta = EpisodeMeta(
        name=episode_name(folder.name),
        kind=str(cfg.kind),
        source="video_csv",
        extra={"source_path": str(folder), "time_origin_s": origin},
    )
    with EpisodeWriter(dataset.path(meta.name), meta, str(cfg.compression)) as writer:
        for side, video in videos.items():
            times = frame_times[side] if frame_times else None
            _append_video(writer, side, video, times, cfg.fps, origin)
        t = table["time"] - origin
        for stream, arms in POSE_STREAMS.items():
            left, right = (
                sorted_unique(
                    f"{folder / POSES_CSV}:{arm}", t, pose_from_quat(_columns(table, arm))
                )
                for arm in arms
            )
            try:
                writer.append(stream, *join_arms(stream, left, right))
            except ValueError as err:
                raise EpisodeError(folder / POSES_CSV, str(err)) from None
        path = writer.commit()
    dataset.register(path)
    return path


def _read_csv(path: Path, required: tuple[str, ...]) -> dict[str, np.ndarray]:
    """Columns of a CSV file with a header row, by name: ``(N,)`` float64 each.

    Raises:
        EpisodeError: If the file is missing, not numeric, lacks a ``required`` column, or
            a cell is ``nan`` or infinite (naming its column and row).
    """
    if not path.is_file():
        raise EpisodeError(path, "file is missing")
    try:
        with open(path, newline="") as f:
            header = [name.strip() for name in next(csv.reader(f), [])]
        if not header:
            raise EpisodeError(path, "no header row (an empty file?)")
        values = np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)
    except (ValueError, csv.Error) as err:  # UnicodeDecodeError is a ValueError
        raise EpisodeError(path, f"not a numeric CSV: {err}") from None
    if values.shape[1] != len(header) or not len(values):
        raise EpisodeError(path, f"{len(header)} header names, {values.shape} values")
    missing = [name for name in required if name not in header]
    if missing:
        raise EpisodeError(path, f"missing columns {missing}")
    bad = first_non_finite(values)
    if bad is not None:
        row, column = bad
        raise EpisodeError(path, f"column {header[column]!r}: non-finite value {values[bad]} "
                                 f"in data row {row} (line {row + 2})")
    return dict(zip(header, values.T, strict=True))


def _columns(table: dict[str, np.ndarray], prefix: str) -> np.ndarray:
    """``(N, 7)`` ``[x, y, z, qx, qy, qz, qw]`` columns of one arm's poses."""
    return np.stack([table[f"{prefix}_{field}"] for field in POSE_FIELDS], axis=1)


def _video_path(folder: Path, side: str) -> Path:
    found = [
        folder / f"{side}{suffix}"
        for suffix in VIDEO_SUFFIXES
        if (folder / f"{side}{suffix}").is_file()
    ]
    if not found:
        raise EpisodeError(folder, f"no video {side}{{{','.join(VIDEO_SUFFIXES)}}}")
    return found[0]


def _frame_times(folder: Path) -> dict[str, np.ndarray] | None:
    """Per side, ``(F,)`` frame times from ``frames.csv``; ``None`` if there is none."""
    if not (folder / FRAMES_CSV).is_file():
        return None
    table = _read_csv(folder / FRAMES_CSV, tuple(FRAME_COLUMNS.values()))
    return {side: table[column] for side, column in FRAME_COLUMNS.items()}


def _append_video(
    writer: EpisodeWriter,
    side: str,
    video: Path,
    times: np.ndarray | None,
    fps: float,
    origin: float,
) -> None:
    """Stream a video's frames into ``side``, at ``times`` (or ``i / fps``) less ``origin``."""
    capture = cv2.VideoCapture(str(video))
    if not capture.isOpened():
        raise EpisodeError(video, "OpenCV cannot open the video")
    count = 0
    try:
        while True:
            ok, bgr = capture.read()
            if not ok:
                break
            if times is None or count < len(times):
                t = count / fps if times is None else times[count]
                writer.append(side, t - origin, cv2.cvtColor(bgr, cv2.COLOR_BGR2RGB))
            count += 1
    except ValueError as err:
        raise EpisodeError(video, str(err)) from None
    finally:
        capture.release()
    if times is not None and count != len(times):
        raise EpisodeError(video, f"{count} frames, but {FRAMES_CSV} has {len(times)} rows")
    if not count:
        raise EpisodeError(video, "no frames")
