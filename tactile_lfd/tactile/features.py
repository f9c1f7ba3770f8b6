"""Both TacTips' raw frames -> binary images and their SSIM against the episode's first.

One class for preprocessing recorded episodes and for the closed-loop policy, so the
policy sees in control exactly what it was trained on: each frame goes through the
paper's image pipeline (:class:`tactile_lfd.tactile.preprocess.TactilePreprocessor`), and
the tactile image difference ``e_t`` is the SSIM of the binary image against the first
binary image of the episode (per sensor).

The paper computes SSIM "for raw tactile images"; here it is computed on the pipeline's
binary images at ``preprocess.image_size`` instead, which a policy can reproduce from what
it gets, and which the raw frames' camera noise and vignetting do not disturb.
"""

from __future__ import annotations

from typing import Any

import cv2
import numpy as np

from tactile_lfd.tactile.preprocess import FOREGROUND, TactilePreprocessor
from tactile_lfd.tactile.ssim import SSIMReference


class TactileFeatures:
    """Stateful per-episode tactile features; call :meth:`reset` between episodes.

    Args:
        image_size: Side ``S`` of the binary images.
        threshold: Binarisation grey level (0..255); ``None``: grey images in ``[0, 1]``.
        mask_radius: Circle mask radius, fraction of ``S / 2``.
        image_median_kernel: Median filter side on the binary images (odd, 1 = off).
        ssim_window: SSIM window side (odd).
    """

    def __init__(
        self,
        *,
        image_size: int,
        threshold: int | None,
        mask_radius: float,
        image_median_kernel: int,
        ssim_window: int,
    ) -> None:
        self.pipeline = TactilePreprocessor(
            size=image_size,
            threshold=threshold,
            mask_radius=mask_radius,
            median_kernel=image_median_kernel,
        )
        self.ssim_window = ssim_window
        self.dtype = np.dtype(np.uint8 if threshold is not None else np.float32)
        """The images' dtype: uint8 ``{0, 1}`` (binary), float32 in ``[0, 1]`` (grey)."""
        self._references: list[SSIMReference | None] = [None, None]
        self._last: list[tuple[np.ndarray, np.ndarray, float] | None] = [None, None]
        """Per sensor: its last raw frame, that frame's image and SSIM (an equal frame
        has equal features: the pipeline is deterministic)."""

    @classmethod
    def from_config(cls, cfg: Any) -> TactileFeatures:
        """Build from a ``preprocess`` config node or a ``PreprocessConfig``."""
        return cls(
            image_size=cfg.image_size,
            threshold=cfg.threshold,
            mask_radius=cfg.mask_radius,
            image_median_kernel=cfg.image_median_kernel,
            ssim_window=cfg.ssim_window,
        )

    def reset(self) -> None:
        """Start a new episode: the next frames become the SSIM references."""
        self._references, self._last = [None, None], [None, None]

    def __call__(self, left: np.ndarray, right: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Features of one control step.

        Args:
            left: ``(H, W, 3)`` uint8 raw frame of the left TacTip.
            right: ``(H, W, 3)`` uint8 raw frame of the right TacTip.

        Returns:
            ``(2, S, S)`` images (uint8 binary ``{0, 1}``, or :attr:`dtype` float32 grey
            levels in ``[0, 1]`` with ``threshold=None``) and ``(2,)`` float32 SSIM.
        """
        images, ssim = self.batch(left[None], right[None])
        return images[0], ssim[0]

    def batch(
        self,
        left: np.ndarray,
        right: np.ndarray,
        out: tuple[np.ndarray, np.ndarray] | None = None,
    ) -> tuple[np.ndarray, np.ndarray]:
        """Features of consecutive frames of one episode.

        Args:
            left: ``(N, H, W, 3)`` uint8 raw frames of the left TacTip.
            right: ``(N, H, W, 3)`` uint8 raw frames of the right TacTip.
            out: Arrays to write the result into (shapes and dtypes as returned), e.g.
                slices of a whole episode's arrays; new ones if ``None``.

        Returns:
            ``(N, 2, S, S)`` images (of :attr:`dtype`, as :meth:`__call__`) and ``(N, 2)``
            float32 SSIM.
        """
        size = self.pipeline.size
        images, ssim = out or (
            np.empty((len(left), 2, size, size), dtype=self.dtype),
            np.empty((len(left), 2), dtype=np.float32),
        )
        # frame by frame, so each binary image is still in the CPU cache for its SSIM
        for i, frames in enumerate(zip(left, right, strict=True)):
            for side, frame in enumerate(frames):
                last = self._last[side]
                if last is None or not np.array_equal(frame, last[0]):
                    last = self._last[side] = (frame.copy(), *self._features(frame, side))
                images[i, side], ssim[i, side] = last[1], last[2]
        return images, ssim

    def _features(self, frame: np.ndarray, side: int) -> tuple[np.ndarray, float]:
        """The image ``(S, S)`` of :attr:`dtype` and the SSIM of one sensor's raw frame.

        The episode's first frame of each sensor becomes its SSIM reference.
        """
        binary = self.pipeline(frame)
        if self._references[side] is None:
            self._references[side] = SSIMReference(
                binary, data_range=FOREGROUND, win_size=self.ssim_window
            )
        score = self._references[side].score(binary)
        if self.dtype == np.uint8:
            return cv2.threshold(binary, 0, 1, cv2.THRESH_BINARY)[1], score  # to {0, 1}
        return np.divide(binary, np.float32(FOREGROUND)), score  # to [0, 1]
