"""The inner camera: pin displacement -> raw RGB frame (NumPy/OpenCV, no GL).

The frame shows white pins on black inside the circular window of the dome, with what makes
a real TacTip frame need preprocessing: blurred pins of uneven brightness, vignetting, a
dimmer housing outside the window, and per-pixel fixed-pattern noise.

Everything random is drawn once per sensor from ``seed`` (pin brightness, the noise image),
so a frame is a deterministic function of the displacement and an undeformed sensor gives
:meth:`PinRenderer.reference_frame` exactly.

Speed: the background (window, vignetting, noise) is precomputed; pins are splatted in
float32 from a bank of pre-blurred sprites at ``SUBPIXEL x SUBPIXEL`` sub-pixel phases by
one compiled loop (:func:`_splat`, numba: each pin's sprite times its brightness added
pixel by pixel, pin after pin, the order and float32 roundings of the ``np.add.at`` it
replaced, so every frame is bit-identical; its speed-up: docs/BENCHMARKS.md, "The
compiled splat") into a reused buffer covering only the box of
rows and columns the sprites reach (366 x 366 pixels of a 640x480 frame at rest), and that
box alone is added to a copy of the background with saturating ``cv2.add``; an undeformed
sensor's frame is a copy of the reference. The splat's indices (a megabyte at 640x480) are
kept between frames and redrawn only for the pins whose anchor pixel moved, all of them
when the box changed; a frame still depends only on its displacement.

Geometry: pixel ``(col, row) = centre + scale * (u, v)``, where ``(u, v)`` are the
normalised image coordinates of :mod:`tactile_lfd.tactile.layout` (sensor x -> right,
y -> down). The window (the dome's rim, polar angle 90 degrees) has a radius of
``window_fraction * min(width, height) / 2`` pixels; sizes (``pin_radius``,
``blur_sigma``) are fractions of that radius.
"""

from __future__ import annotations

import math

import cv2
import numba
import numpy as np

from tactile_lfd.tactile.checks import require
from tactile_lfd.tactile.layout import PinLayout
from tactile_lfd.tactile.schema import TactipConfig

SUBPIXEL_BITS = 3
SUBPIXEL = 1 << SUBPIXEL_BITS  # sub-pixel phases per axis of the sprite bank
HOUSING_DIMMING = 0.3  # housing brightness outside the window, relative to the background
_erfc = np.vectorize(math.erfc, otypes=[float])


@numba.njit(cache=True, nogil=True, boundscheck=False)
def _splat(
    light: np.ndarray, index: np.ndarray, sprites: np.ndarray, phase: np.ndarray,
    brightness: np.ndarray,
) -> None:  # pragma: no cover - compiled (tests compare its frames with np.add.at's)
    """Add every pin's sprite, scaled by its brightness, into ``light`` (in place).

    Pin after pin, pixel after pixel: ``light[index[p, k]] += sprites[phase[p], k] *
    brightness[p]`` in float32, the sums and roundings of ``np.add.at(light, index.ravel(),
    (sprites[phase] * brightness[:, None]).ravel())``.

    Args:
        light: ``(N,)`` float32 accumulator (the lit box, flattened).
        index: ``(P, K)`` the pins' sprite pixels in ``light``.
        sprites: ``(SUBPIXEL**2, K)`` float32 sprite bank.
        phase: ``(P,)`` each pin's sprite (row of ``sprites``).
        brightness: ``(P,)`` float32 each pin's brightness.
    """
    for pin in range(index.shape[0]):
        sprite, scale = sprites[phase[pin]], brightness[pin]
        for k in range(index.shape[1]):
            light[index[pin, k]] += sprite[k] * scale


def _check(cfg: TactipConfig) -> None:
    for key in ("width", "height"):
        value = getattr(cfg, key)
        require(isinstance(value, int) and value >= 16, f"tactile.{key}", value, "be an int >= 16")
    require(
        0 < cfg.window_fraction <= 1,
        "tactile.window_fraction",
        cfg.window_fraction,
        "lie in (0, 1]",
    )
    require(cfg.pin_radius > 0, "tactile.pin_radius", cfg.pin_radius, "be positive")
    for key in ("blur_sigma", "noise_std"):
        value = getattr(cfg, key)
        require(value >= 0, f"tactile.{key}", value, "be >= 0")
    for key in ("pin_brightness", "background"):
        value = getattr(cfg, key)
        require(0 <= value <= 255, f"tactile.{key}", value, "lie in [0, 255]")
    for key in ("vignetting", "brightness_jitter"):
        value = getattr(cfg, key)
        require(0 <= value < 1, f"tactile.{key}", value, "lie in [0, 1)")


def _sprite_bank(radius: float, blur: float) -> tuple[np.ndarray, np.ndarray]:
    """Blurred discs at every sub-pixel phase, over the pixels they can reach.

    A pin's centre lies in ``[0, 1)^2`` pixels right of and below its *anchor* pixel; the
    sprite covers every pixel within ``radius + 3 blur`` of some point of that square.

    Returns:
        ``(SUBPIXEL**2, K)`` intensities in [0, 1] (row ``py * SUBPIXEL + px``: the disc
        centred ``((px + .5) / SUBPIXEL, (py + .5) / SUBPIXEL)`` from the anchor), and the
        ``(K, 2)`` ``(col, row)`` offsets of the covered pixels from the anchor.
    """
    reach = radius + 3.0 * blur
    span = np.arange(-math.ceil(reach), math.ceil(reach) + 2)
    cols, rows = (a.ravel() for a in np.meshgrid(span, span))
    gap_col, gap_row = (np.maximum(np.maximum(-a, a - 1), 0) for a in (cols, rows))
    covered = np.hypot(gap_col, gap_row) <= reach
    offsets = np.stack([cols[covered], rows[covered]], axis=1)  # (K, 2)
    phase = (np.arange(SUBPIXEL) + 0.5) / SUBPIXEL
    dx = offsets[None, None, :, 0] - phase[None, :, None]  # (1, px, K)
    dy = offsets[None, None, :, 1] - phase[:, None, None]  # (py, 1, K)
    dist = np.sqrt(dx**2 + dy**2)  # (py, px, K)
    if blur > 0:
        disc = 0.5 * _erfc((dist - radius) / (math.sqrt(2.0) * blur))
    else:
        disc = (dist <= radius).astype(float)
    return disc.reshape(SUBPIXEL * SUBPIXEL, -1), offsets


class PinRenderer:
    """Renders a TacTip's raw camera frame from its pin displacement.

    Args:
        layout: The sensor's pins.
        cfg: Camera parameters (``width``, ``height``, ``window_fraction``, ``pin_radius``,
            ``pin_brightness``, ``background``, ``blur_sigma``, ``noise_std``,
            ``vignetting``, ``brightness_jitter``, ``seed``).

    Raises:
        ValueError: A parameter is out of range (the message names the key).

    :meth:`render` reuses a scratch buffer and the splat's indices of the frame before, so
    one renderer must not render in two threads at once.
    """

    def __init__(self, layout: PinLayout, cfg: TactipConfig) -> None:
        _check(cfg)
        self.height, self.width = cfg.height, cfg.width
        self.num_pins = layout.num_pins
        rng = np.random.default_rng(cfg.seed)
        centre = np.array([(self.width - 1) / 2.0, (self.height - 1) / 2.0])
        self._window = cfg.window_fraction * min(self.width, self.height) / 2.0
        self._scale = self._window * layout.max_polar_angle / (np.pi / 2)  # px per unit
        self._rest = centre + self._scale * layout.image_coords  # (P, 2) pixels (col, row)
        self._centre = centre
        self._vignetting = cfg.vignetting
        self._brightness = cfg.pin_brightness * np.clip(
            1.0 + cfg.brightness_jitter * rng.standard_normal(self.num_pins), 0.0, None
        )

        sprites, offsets = _sprite_bank(
            cfg.pin_radius * self._window, cfg.blur_sigma * self._window
        )  # (SUBPIXEL**2, K), (K, 2)
        self._sprites = sprites.astype(np.float32)
        self._offsets = offsets.T  # (2, K): (col, row) from the anchor
        # Anchors stay where every sprite pixel lies inside the frame.
        self._low = -offsets.min(axis=0)[:, None]  # (2, 1): (col, row)
        self._high = (np.array([self.width - 1, self.height - 1]) - offsets.max(axis=0))[:, None]
        self._span = offsets.max(axis=0) + 1  # (2,): the sprite's last (col, row) offset + 1
        self._light = np.empty(self.height * self.width, dtype=np.float32)  # render's scratch
        # kept from the frame before (see _splat_index): the lit box (left, top, width), the
        # sprite's offsets in it (K,), the pins' anchors in it (P,), the splat's indices (P, K)
        self._box: tuple[int, int, int] | None = None
        self._box_offsets = np.empty(offsets.shape[0], dtype=np.intp)
        self._anchor = np.empty(self.num_pins, dtype=np.intp)
        self._index = np.empty((self.num_pins, offsets.shape[0]), dtype=np.intp)
        self._background = self._draw_background(cfg, rng)
        self._reference = self._draw(self.pin_pixels(np.zeros((self.num_pins, 2))))
        self._reference.flags.writeable = False

    def _radial(self, points: np.ndarray) -> np.ndarray:
        """Squared distance from the image centre, in window radii, ``(...)``."""
        offset = (points - self._centre) / self._window
        return np.einsum("...k,...k->...", offset, offset)

    def _draw_background(self, cfg: TactipConfig, rng: np.random.Generator) -> np.ndarray:
        """The frame without pins, ``(H, W, 3)`` uint8: dark window, dimmer housing, noise."""
        rows, cols = np.mgrid[0 : self.height, 0 : self.width]
        sq_radius = self._radial(np.stack([cols, rows], axis=-1).astype(float))
        level = cfg.background * (1.0 - cfg.vignetting * np.minimum(sq_radius, 1.0))
        level = np.where(sq_radius <= 1.0, level, HOUSING_DIMMING * level)
        noise = cfg.noise_std * rng.standard_normal((self.height, self.width, 3))
        return np.clip(np.rint(level[..., None] + noise), 0, 255).astype(np.uint8)

    def reference_frame(self) -> np.ndarray:
        """The frame of the undeformed sensor, ``(H, W, 3)`` uint8 (read-only)."""
        return self._reference

    def pin_pixels(self, displacement: np.ndarray) -> np.ndarray:
        """Pin centres in the frame, ``(P, 2)`` pixels ``(col, row)``.

        Args:
            displacement: ``(P, 2)`` pin displacement, normalised image units.
        """
        displacement = np.asarray(displacement, dtype=float)
        if displacement.shape != (self.num_pins, 2):
            raise ValueError(
                f"displacement must have shape ({self.num_pins}, 2), got {displacement.shape}"
            )
        return self._rest + self._scale * displacement

    def render(self, displacement: np.ndarray) -> np.ndarray:
        """The raw camera frame for a pin displacement.

        Args:
            displacement: ``(P, 2)`` pin displacement ``(du, dv)``, normalised image units
                (see :class:`~tactile_lfd.tactile.elastomer.Elastomer`).

        Returns:
            ``(H, W, 3)`` uint8 RGB frame.
        """
        centres = self.pin_pixels(displacement)
        if not np.any(displacement):  # the undeformed sensor (a signed zero moves no pin)
            return self._reference.copy()
        return self._draw(centres)

    def _splat_index(self, anchors: np.ndarray) -> tuple[int, int, int, int]:
        """Set the splat's flat indices in the box the sprites reach, ``(P, K)``.

        Light only falls in that box, so it is accumulated there. A pin's indices are kept
        from the frame before unless the box or the pin's anchor changed (a few dozen of
        330 pins in contact, the box a few times an episode).

        Args:
            anchors: ``(2, P)`` the pins' anchor pixels ``(col, row)``.

        Returns:
            The box's first column and row, its width and height.
        """
        left, top = (int(v) for v in anchors.min(axis=1) - self._low[:, 0])
        width, height = (int(v) for v in anchors.max(axis=1) + self._span - (left, top))
        anchor = (anchors[1] - top) * width + (anchors[0] - left)  # (P,) in the box
        box, kept = (left, top, width), self._box
        self._box = None  # until the indices are whole again (a render may be interrupted)
        if box != kept:  # every pin's indices
            self._box_offsets = self._offsets[1] * width + self._offsets[0]  # (K,)
            np.add(anchor[:, None], self._box_offsets, out=self._index)
        else:  # the moved pins'
            moved = np.flatnonzero(anchor != self._anchor)
            self._index[moved] = anchor[moved, None] + self._box_offsets
        self._anchor, self._box = anchor, box
        return left, top, width, height

    def _draw(self, centres: np.ndarray) -> np.ndarray:
        """The frame of pins at ``centres`` ``(P, 2)`` pixels (:meth:`render` at rest too)."""
        vignetted = 1.0 - self._vignetting * np.minimum(self._radial(centres), 1.0)
        brightness = (self._brightness * vignetted).astype(np.float32)  # (P,)
        fine = np.floor(centres.T * SUBPIXEL).astype(np.intp)  # (2, P): (col, row)
        pixel, phase = fine >> SUBPIXEL_BITS, fine & (SUBPIXEL - 1)  # divmod, cheaper
        anchors = np.minimum(np.maximum(pixel, self._low), self._high)  # (2, P): (col, row)
        left, top, width, height = self._splat_index(anchors)
        light = self._light[: height * width]
        light.fill(0.0)
        _splat(light, self._index, self._sprites, phase[1] * SUBPIXEL + phase[0], brightness)
        pins = cv2.convertScaleAbs(light.reshape(height, width))  # uint8, saturating
        frame = self._background.copy()
        box = frame[top : top + height, left : left + width]
        cv2.add(box, cv2.cvtColor(pins, cv2.COLOR_GRAY2RGB), dst=box)
        return frame
