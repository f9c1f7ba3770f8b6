"""Episode videos: the scene camera beside both tactile frames, in H.264 (browsers play it).

A video is a by-product: if rendering fails (no OpenGL here, see
:data:`tactile_lfd.sim.video.NO_GL_HINT`), the recorder stops, keeps the reason in
``error`` and the episode goes on unaffected.
"""

from __future__ import annotations

from pathlib import Path

from tactile_lfd.demos.base import Observation
from tactile_lfd.sim.physics import Physics
from tactile_lfd.sim.video import H264Writer, video_frame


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
        self._calls = 0
        self._writer = H264Writer(path, fps)

    @property
    def frames(self) -> int:
        """Frames written so far."""
        return self._writer.frames

    def add(self, physics: Physics, observation: Observation) -> None:
        """Render the current step (if it is a ``stride``-th one) and append it."""
        self._calls += 1
        if self.error is not None or (self._calls - 1) % self.stride:
            return
        try:
            self._writer.write(video_frame(physics, observation, self.width, self.height))
        except Exception as error:  # GL and codec failures come in many types
            self.error = f"{type(error).__name__}: {error}"

    def close(self) -> Path | None:
        """Finish the file; its path, or ``None`` if no frame was written."""
        self._writer.close()
        return self.path if self.frames else None
