"""Video files through the static ffmpeg of ``imageio-ffmpeg`` (no system install needed).

:class:`H264Writer` writes H.264 MP4: browser-playable yuv420p by default (the evaluation's
and preview's videos), or lossless RGB (``lossless=True``: ``libx264rgb`` at ``-qp 0``, every
pixel kept, for datasets); :func:`read_video` decodes any codec that ffmpeg reads (H.264,
HEVC, AV1, FFV1, ...) into RGB frames. On the lowest floor, so that the simulator's videos
and the dataset exporters share one writer.
"""

from __future__ import annotations

from collections.abc import Generator, Iterator
from pathlib import Path
from typing import Any

import imageio_ffmpeg
import numpy as np


class H264Writer:
    """Appends RGB frames to an H.264 MP4.

    The file is opened at the first frame, whose size every later frame must have. In the
    default yuv420p, a frame with an odd side is padded by one black row or column (chroma
    subsampling needs even sides) unless ``pad=False``, where it is an error.

    Args:
        path: The ``.mp4`` file (its folder is created).
        fps: Frames per second.
        crf: x264's constant rate factor (0-51, lower: better), for yuv420p.
        gop: Frames between key frames (``None``: x264's default, 250); small values make
            random access cheap (LeRobot writes 2).
        lossless: ``libx264rgb`` at ``-qp 0``: the decoded frames equal the written ones
            (stored as planar RGB, ``gbrp``; larger files, fewer players).
        pad: Pad odd sides (yuv420p only; ``False``: refuse them).

    Attributes:
        frames: Frames written so far.
    """

    OUTPUT = ("-movflags", "+faststart", "-preset", "fast")
    """ffmpeg's output options: the index before the frames (playback starts at once)."""

    def __init__(
        self,
        path: str | Path,
        fps: float,
        crf: int = 23,
        gop: int | None = None,
        lossless: bool = False,
        pad: bool = True,
    ) -> None:
        self.path, self.fps = Path(path), float(fps)
        self.crf, self.gop, self.lossless, self.pad = crf, gop, lossless, pad
        self.frames = 0
        self._encoder: Generator[Any, np.ndarray | None, None] | None = None

    @property
    def pix_fmt(self) -> str:
        """The stored pixel format: ``yuv420p``, or ``gbrp`` when lossless."""
        return "gbrp" if self.lossless else "yuv420p"

    def write(self, frame: np.ndarray) -> None:
        """Append ``frame`` ``(H, W, 3)`` uint8 RGB.

        Raises:
            ValueError: If a side is odd in yuv420p with ``pad=False``.
            OSError: If ffmpeg fails (its message is kept).
        """
        odd = (frame.shape[0] % 2, frame.shape[1] % 2)
        if not self.lossless and any(odd):
            if not self.pad:
                raise ValueError(f"{self.path}: frame shape {frame.shape} has an odd side, "
                                 "which yuv420p cannot store (write it lossless)")
            frame = np.pad(frame, ((0, odd[0]), (0, odd[1]), (0, 0)))
        if self._encoder is None:
            self.path.parent.mkdir(parents=True, exist_ok=True)
            quality = ["-qp", "0"] if self.lossless else ["-crf", str(self.crf)]
            gop = [] if self.gop is None else ["-g", str(self.gop)]
            self._encoder = imageio_ffmpeg.write_frames(
                str(self.path), (frame.shape[1], frame.shape[0]), fps=self.fps,
                codec="libx264rgb" if self.lossless else "libx264",
                pix_fmt_out="rgb24" if self.lossless else "yuv420p", macro_block_size=1,
                output_params=[*self.OUTPUT, *quality, *gop], ffmpeg_log_level="error",
            )  # fmt: skip
            self._encoder.send(None)
        self._encoder.send(np.ascontiguousarray(frame, dtype=np.uint8))
        self.frames += 1

    def close(self) -> None:
        """Finish the file (nothing is written before the first frame)."""
        if self._encoder is not None:
            self._encoder.close()
            self._encoder = None

    def __enter__(self) -> H264Writer:
        return self

    def __exit__(self, *exc_info: object) -> None:
        self.close()


def read_video(
    path: str | Path, start: float = 0.0, count: int | None = None
) -> Iterator[np.ndarray]:
    """Decode a video's frames as RGB, from the frame at ``start`` seconds on.

    Args:
        path: Any video ffmpeg reads.
        start: Seconds from the video's start; the first frame yielded is the one shown at
            ``start`` (seeking is frame-accurate: ffmpeg decodes from the key frame before).
        count: Frames to yield at most (``None``: to the end).

    Yields:
        ``(H, W, 3)`` uint8 frames, in display order.

    Raises:
        OSError: If ffmpeg cannot read the file.
    """
    seek = ["-ss", f"{start:.6f}"] if start > 0 else []
    frames = ["-frames:v", str(count)] if count is not None else []
    reader = imageio_ffmpeg.read_frames(str(path), pix_fmt="rgb24", input_params=seek,
                                        output_params=frames)
    meta = next(reader)
    width, height = meta["size"]
    try:
        for data in reader:
            yield np.frombuffer(data, np.uint8).reshape(height, width, 3)
    finally:
        reader.close()
