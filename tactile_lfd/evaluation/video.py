"""Episode videos: the scene camera beside both tactile frames, written with OpenCV (mp4v).

A video is a by-product: if rendering fails (no OpenGL here, see
:data:`tactile_lfd.sim.video.NO_GL_HINT`), the recorder stops, keeps the reason in
``error`` and the episode goes on unaffected.
"""

from __future__ import annotations

from pathlib import Path

import cv2
import numpy as np

from tactile_lfd.demos.base import Observation
from tactile_lfd.sim.physics import Physics
from tactile_lfd.sim.video import video_frame


class EpisodeVideo:
    """Records every ``stride``-th frame of an episode into ``path``.

    Args:
        path: The ``.mp4`` file.
        fps: Frames per second of the video.
        width: Scene image width, pixels.
        height: Scene image (and frame) height, pixels.
        stride: Control steps per video frame.

    Attributes:
        error: Why recording stopped early (``None`` if it did not).
        frames: Frames written so far.
    """

    def __init__(self, path: Path, fps: float, width: int, height: int, stride: int) -> None:
        self.path, self.fps = path, fps
        self.width, self.height, self.stride = width, height, stride
        self.error: str | None = None
        self.frames = 0
        self._calls = 0
        self._writer: cv2.VideoWriter | None = None

    def add(self, physics: Physics, observation: Observation) -> None:
        """Render the current step (if it is a ``stride``-th one) and append it."""
        self._calls += 1
        if self.error is not None or (self._calls - 1) % self.stride:
            return
        try:
            frame = video_frame(physics, observation, self.width, self.height)
            self._write(frame)
        except Exception as error:  # GL and codec failures come in many types
            self.error = f"{type(error).__name__}: {error}"

    def _write(self, frame: np.ndarray) -> None:
        """Append ``frame`` ``(H, W, 3)`` RGB uint8, opening the file at the first one.

        Odd sides are padded by one black row or column (mp4v crops them otherwise).
        """
        frame = np.pad(frame, ((0, frame.shape[0] % 2), (0, frame.shape[1] % 2), (0, 0)))
        if self._writer is None:
            self.path.parent.mkdir(parents=True, exist_ok=True)
            fourcc = cv2.VideoWriter_fourcc(*"mp4v")
            size = (frame.shape[1], frame.shape[0])
            self._writer = cv2.VideoWriter(str(self.path), fourcc, self.fps, size)
            if not self._writer.isOpened():
                raise RuntimeError(f"OpenCV cannot write {self.path} with the mp4v codec")
        self._writer.write(cv2.cvtColor(frame, cv2.COLOR_RGB2BGR))
        self.frames += 1

    def close(self) -> Path | None:
        """Finish the file; its path, or ``None`` if no frame was written."""
        if self._writer is not None:
            self._writer.release()
            self._writer = None
        return self.path if self.frames else None
