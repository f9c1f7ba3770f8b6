"""The paper's tactile image preprocessing (section III-C), one code path for all users.

Raw RGB frame -> centre crop to a square -> resize to ``size x size`` (linear
interpolation) -> grayscale -> circle mask -> binary threshold -> median filter. Training,
the closed-loop policy and imported real recordings all go through
:class:`TactilePreprocessor`, so the policy sees in evaluation exactly what it saw in
training.

The centre crop is not in the paper: it keeps the sensor's circular window circular when a
non-square frame (the TacTip camera's 640x480) is resized to a square; it does nothing to a
square frame.

Values that suit the default sensor (``conf/tactile/tactip.yaml``): ``size=256,
threshold=128, mask_radius=0.95, median_kernel=5``. Pins are about 6 px across at 256 px,
so at small sizes use a smaller ``median_kernel`` (3 at 128 px, 1 = off below that), or the
median filter erases them.

``threshold=None`` (``preprocess.threshold=null``) goes beyond the paper, which binarises:
the masked grey image is kept (median-filtered with ``cv2.medianBlur`` where
``median_kernel > 1``), so the pins' sub-pixel shifts and brightness (a press shallower
than a binary image shows, e.g. a tip resting on the desk) reach the encoder.

On a binary image the median of a ``k x k`` window is foreground exactly when more than half
of its pixels are, so the filter is computed as a box sum and a comparison (several times
faster than ``cv2.medianBlur`` at ``k = 5``, with the same replicated border and output).
"""

from __future__ import annotations

import cv2
import numpy as np

from tactile_lfd.tactile.checks import require

FOREGROUND = 255  # value of pin pixels in the binary output; background pixels are 0


def binary_median(ones: np.ndarray, kernel: int) -> np.ndarray:
    """Median filter of a 0/1 image, equal to ``cv2.medianBlur`` of the 0/255 image.

    Args:
        ones: ``(H, W)`` uint8 image of 0 and 1.
        kernel: Odd side of the window.

    Returns:
        ``(H, W)`` uint8 image of 0 and :data:`FOREGROUND`.
    """
    count = cv2.boxFilter(
        ones, cv2.CV_16U, (kernel, kernel), normalize=False, borderType=cv2.BORDER_REPLICATE
    )
    return cv2.compare(count, kernel * kernel // 2, cv2.CMP_GT)


class TactilePreprocessor:
    """Turns raw tactile frames into the binary (or grey) images the CAE is trained on.

    Args:
        size: Output side ``S`` in pixels.
        threshold: Grey level (0..255); pixels brighter than it become foreground.
            ``None``: no binarisation, the masked grey image is the output.
        mask_radius: Radius of the circle mask as a fraction of ``S / 2``; pixels outside
            it are background.
        median_kernel: Side of the median filter, odd; 1 disables it.

    Raises:
        ValueError: A parameter is out of range; the message names it and the key of the
            ``preprocess`` config group that feeds it.
    """

    def __init__(
        self, *, size: int, threshold: int | None, mask_radius: float, median_kernel: int
    ):
        def check(ok: bool, name: str, key: str, value: object, rule: str) -> None:
            require(ok, f"{name} (preprocess.{key})", value, rule)

        check(isinstance(size, int) and size >= 8, "size", "image_size", size, "be an int >= 8")
        grey_or_level = threshold is None or 0 <= threshold < 255
        check(grey_or_level, "threshold", "threshold", threshold, "be null or lie in [0, 255)")
        check(0 < mask_radius <= 1, "mask_radius", "mask_radius", mask_radius, "lie in (0, 1]")
        odd = isinstance(median_kernel, int) and median_kernel >= 1 and median_kernel % 2 == 1
        check(odd, "median_kernel", "image_median_kernel", median_kernel, "be an odd int >= 1")
        self.size = size
        self.threshold = threshold
        self.median_kernel = median_kernel
        centre = (size - 1) / 2.0
        rows, cols = np.mgrid[0:size, 0:size]
        inside = (rows - centre) ** 2 + (cols - centre) ** 2 <= (mask_radius * size / 2.0) ** 2
        self.mask = (inside * 255).astype(np.uint8)  # (S, S)

    def __call__(self, frame: np.ndarray) -> np.ndarray:
        """Preprocess one frame.

        Args:
            frame: ``(H, W, 3)`` uint8 RGB, or ``(H, W)`` uint8 grayscale.

        Returns:
            ``(S, S)`` uint8 binary image: 0 or :data:`FOREGROUND` (the masked grey
            levels with ``threshold=None``).
        """
        if frame.dtype != np.uint8 or frame.ndim not in (2, 3):
            raise ValueError(
                f"expected an (H, W, 3) or (H, W) uint8 frame, got {frame.shape} {frame.dtype}"
            )
        height, width = frame.shape[:2]
        side = min(height, width)
        top, left = (height - side) // 2, (width - side) // 2
        square = frame[top : top + side, left : left + side]
        resized = cv2.resize(square, (self.size, self.size), interpolation=cv2.INTER_LINEAR)
        gray = cv2.cvtColor(resized, cv2.COLOR_RGB2GRAY) if resized.ndim == 3 else resized
        masked = cv2.bitwise_and(gray, self.mask)
        if self.threshold is None:
            return masked if self.median_kernel == 1 else cv2.medianBlur(masked, self.median_kernel)
        if self.median_kernel == 1:
            return cv2.threshold(masked, self.threshold, FOREGROUND, cv2.THRESH_BINARY)[1]
        _, ones = cv2.threshold(masked, self.threshold, 1, cv2.THRESH_BINARY)
        return binary_median(ones, self.median_kernel)

    def batch(self, frames: np.ndarray) -> np.ndarray:
        """Preprocess a stack of frames.

        Args:
            frames: ``(N, H, W, 3)`` or ``(N, H, W)`` uint8.

        Returns:
            ``(N, S, S)`` uint8 images, as :meth:`__call__` gives them.
        """
        out = np.empty((len(frames), self.size, self.size), dtype=np.uint8)
        for i, frame in enumerate(frames):
            out[i] = self(frame)
        return out
