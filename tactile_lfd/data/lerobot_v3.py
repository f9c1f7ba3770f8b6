"""The LeRobot dataset format v3.0, as this project writes and reads it (no LeRobot needed).

LeRobot's own package cannot be installed beside this project's pins (lerobot 0.5 and later
need Python 3.12; 0.4.x pins torch < 2.11 and opencv < 4.13), so the exporter and the
importer write and read its files with the libraries it is made of: ``pyarrow`` (the
``lerobot`` extra: ``pip install -e ".[lerobot]"``) and the ffmpeg of ``imageio-ffmpeg``.
The layout (LeRobot's ``lerobot/datasets/utils.py``, ``codebase_version`` ``v3.0``)::

    <root>/
      meta/info.json            codebase_version, fps, totals, data_path, video_path, features
      meta/stats.json           per feature: min, max, mean, std, count, q01 .. q99
      meta/tasks.parquet        one row per task: task_index (the pandas index: the task)
      meta/episodes/chunk-000/file-000.parquet   one row per episode: its frames' rows
                                (dataset_from_index, dataset_to_index), files and time span
                                in each video, tasks, per-episode stats
      data/chunk-000/file-000.parquet            one row per frame (the features below)
      videos/<video key>/chunk-000/file-000.mp4  every episode's frames, one after another
      tactile_lfd/streams.parquet                this project's side file (below)

Frames are the left TacTip's (60 Hz); per frame ``observation.state`` holds the measured
poses and ``action`` the command issued at that frame (:data:`POSE_NAMES`). The side file
keeps each episode's native streams (1 kHz proprio and commands, 60 Hz action, privileged
streams) with their own times, one row per stream of an episode, so that an exported
dataset imports back without loss; LeRobot ignores it.
"""

from __future__ import annotations

import json
from pathlib import Path
from types import ModuleType
from typing import Any

CODEBASE_VERSION = "v3.0"
INFO = "meta/info.json"
STATS = "meta/stats.json"
TASKS = "meta/tasks.parquet"
EPISODES = "meta/episodes/chunk-{chunk_index:03d}/file-{file_index:03d}.parquet"
DATA_PATH = "data/chunk-{chunk_index:03d}/file-{file_index:03d}.parquet"
VIDEO_PATH = "videos/{video_key}/chunk-{chunk_index:03d}/file-{file_index:03d}.mp4"
STREAMS = "tactile_lfd/streams.parquet"
"""The side file of native streams: ``episode_index``, ``stream``, ``time``, ``value``
(flattened), ``shape`` (of one sample). The TacTip rows hold the videos' frame times only."""
CHUNKS_SIZE = 1000
DATA_FILES_SIZE_IN_MB = 100
VIDEO_FILES_SIZE_IN_MB = 200
ROBOT_TYPE = "tactile_lfd_bimanual_tactip"
INDEX_FEATURES = ("timestamp", "frame_index", "episode_index", "index", "task_index")
"""The features every LeRobot dataset has besides its own."""
STAT_QUANTILES = {"q01": 0.01, "q10": 0.10, "q50": 0.50, "q90": 0.90, "q99": 0.99}
POSE_NAMES = [f"{part}_{arm}_{axis}" for arm in ("left", "right") for part in ("p", "r")
              for axis in "xyz"]
"""Names of the 12 pose components: ``p_left_x .. r_right_z`` (positions m, rotation vectors)."""
TASK_TEXT = {
    "demo": "Pinch-grasp the cylinder between the two TacTips, roll it up and lift it",
    "cae_trial": "Random contact of the two TacTips with an object (tactile autoencoder data)",
}
"""The LeRobot task of each kind of episode."""
COLUMN_PREFIX = "tactile_lfd/"
"""Episode-table columns this project adds: ``tactile_lfd/name``, ``tactile_lfd/kind`` and
``tactile_lfd/meta`` (the episode's metadata as JSON)."""


def pyarrow() -> ModuleType:
    """``pyarrow``, with ``pyarrow.parquet`` loaded.

    Raises:
        ImportError: Saying how to install it (the ``lerobot`` extra).
    """
    try:
        import pyarrow as pa
        import pyarrow.parquet  # noqa: F401
    except ImportError as error:
        raise ImportError("LeRobot datasets need pyarrow: pip install -e \".[lerobot]\" "
                          "(or pip install pyarrow)") from error
    return pa


def read_info(root: str | Path) -> dict[str, Any]:
    """``meta/info.json`` of the dataset at ``root``.

    Raises:
        FileNotFoundError: If ``root`` holds no ``meta/info.json``.
        ValueError: If its ``codebase_version`` is not ``v3.x``.
    """
    path = Path(root) / INFO
    if not path.is_file():
        raise FileNotFoundError(f"{root}: not a LeRobot dataset (no {INFO})")
    info = json.loads(path.read_text())
    version = str(info.get("codebase_version", ""))
    if not version.startswith("v3."):
        raise ValueError(f"{path}: codebase_version {version!r}; only LeRobot v3 datasets are "
                         "read (convert older ones with LeRobot's convert_dataset_v21_to_v30)")
    return info
