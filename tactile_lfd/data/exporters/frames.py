"""An episode on its frames' clock: what both exports store per frame.

The frames are the left TacTip's (60 Hz), as in preprocessing
(:func:`tactile_lfd.data.preprocess.preprocess_episode`): the right TacTip's nearest frame
in time, the measured poses interpolated at each frame (positions linearly, rotations by
slerp) and the command issued at each frame, i.e. the commands interpolated one frame
later (the commands the demonstrator meant, where the episode recorded them apart from
those executed: :data:`~tactile_lfd.data.preprocess.LABEL`). Unlike preprocessing, nothing
is filtered and the images stay raw.
"""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass

import numpy as np

from tactile_lfd.data.episode import COMMAND, PROPRIO, TACTILE
from tactile_lfd.data.episode_io import EpisodeFile
from tactile_lfd.data.preprocess import LABEL
from tactile_lfd.data.sync import interpolate_poses, nearest_indices

CHUNK_FRAMES = 64
"""Frames read from an episode file at once (bounds memory at 640x480)."""


@dataclass(frozen=True)
class FrameTable:
    """One episode on its ``T`` frames.

    Attributes:
        time: ``(T,)`` float64 seconds: the left TacTip's frame times.
        right: ``(T,)`` int64: the right TacTip's frame nearest each.
        state: ``(T, 12)`` float64 measured poses at ``time``.
        action: ``(T, 12)`` float64 command issued at each frame (at ``time`` + one frame).
        fps: The frame rate, from the median frame interval.
    """

    time: np.ndarray
    right: np.ndarray
    state: np.ndarray
    action: np.ndarray
    fps: float


def frame_table(episode: EpisodeFile) -> FrameTable:
    """The per-frame table of an opened episode file (see the module docstring).

    Raises:
        EpisodeError: If a stream cannot be read.
    """
    t = episode.time(TACTILE[0])
    fps = 1.0 / float(np.median(np.diff(t))) if len(t) > 1 else 60.0
    source = LABEL if LABEL in episode.stream_names else COMMAND
    return FrameTable(
        time=t,
        right=nearest_indices(episode.time(TACTILE[1]), t),
        state=interpolate_poses(episode.time(PROPRIO), episode.read(PROPRIO), t),
        action=interpolate_poses(episode.time(source), episode.read(source), t + 1.0 / fps),
        fps=fps,
    )


def frames(episode: EpisodeFile, table: FrameTable, side: str) -> Iterator[np.ndarray]:
    """One TacTip's raw frames on the table's clock, a chunk at a time.

    Args:
        episode: The opened episode file.
        table: Its :func:`frame_table`.
        side: ``tactile_left`` or ``tactile_right``.

    Yields:
        ``(n, H, W, 3)`` uint8 chunks of :data:`CHUNK_FRAMES` frames at most, ``T`` in all.
    """
    for start in range(0, len(table.time), CHUNK_FRAMES):
        rows = slice(start, start + CHUNK_FRAMES)
        if side == TACTILE[0]:
            yield episode.read(side, rows)
        else:
            idx = table.right[rows]
            yield episode.read(side, slice(idx[0], idx[-1] + 1))[idx - idx[0]]
