"""Elastomer model: taxel state -> lateral pin displacement in the camera image.

Two effects, each a precomputed linear map on the ``P`` pins (a couple of matmuls a frame;
the maps are built once per layout and skin and shared by the sensors that have them, and
the contact weight of the shear term is kept while the set of touching pins stays the same):

* **Indentation** (the Poisson/Laplacian picture of optical tactile sensors): the skin
  displaced by an indentation flows sideways, so pins move down the slope of the smoothed
  depth field, away from the indentation, and far pins barely move:
  ``u = indentation_gain * spread_sigma * -grad(G * depth)``, with ``G`` a Gaussian of width
  ``spread_sigma``. Its gradient is taken analytically, so the whole term is one
  ``(2P, P)`` matrix.
* **Shear drag**: the skin in contact sticks to the object, so pins in the contact region
  shift with the tangential force: ``u = w * L tanh(shear_gain |F| / L) F / |F|``, where the
  contact weight ``w in [0, 1]`` is the fraction of touching pins around each pin (Gaussian
  of width ``shear_sigma``) and ``L = max_shear_displacement`` bounds the skin's stretch.

Distances are taken on the flattened skin: the camera's equidistant projection
(:attr:`~tactile_lfd.tactile.layout.PinLayout.image_coords`) scaled by the arc length
``radius * max_polar_angle`` of the outermost ring, so parameters are in metres and newtons.
Displacements are returned in the image plane's normalised units (the outermost ring lies on
the unit circle); the sensor's x, y map to image u, v.
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np

from tactile_lfd.tactile.checks import require
from tactile_lfd.tactile.layout import PinLayout
from tactile_lfd.tactile.schema import TactipConfig
from tactile_lfd.tactile.state import TaxelState


def _gaussian(sq_dist: np.ndarray, sigma: float) -> np.ndarray:
    return np.exp(-sq_dist / (2.0 * sigma**2))


@lru_cache(maxsize=8)
def _linear_maps(
    layout: PinLayout, spread_sigma: float, indentation_gain: float, shear_sigma: float
) -> tuple[np.ndarray, np.ndarray]:
    """The elastomer's two maps, built once for every sensor of the same layout and skin.

    The sensors of one scene (the two fingertips) share them, so a control step reads one
    copy of these 2.6 MB (330 pins) instead of two.

    Returns:
        The indentation map ``(2P, P)`` (depths -> displacements in image units, rows
        ``du_0, dv_0, du_1 ...``) and the contact share ``(P, P)`` (rows sum to 1), read-only.
    """
    arc = layout.radius * layout.max_polar_angle  # metres per image unit
    flat = layout.image_coords * arc  # (P, 2) metres on the flattened skin
    offsets = flat[:, None, :] - flat[None, :, :]  # (P, P, 2): pin i minus pin j
    sq_dist = np.einsum("ijk,ijk->ij", offsets, offsets)

    # -grad of the smoothed depth phi(x) = sum_j area G(x - x_j) d_j at every pin.
    sigma = spread_sigma
    area = np.pi * (arc * (1.0 + 0.5 / layout.num_rings)) ** 2 / layout.num_pins
    density = area / (2.0 * np.pi * sigma**2) * _gaussian(sq_dist, sigma)  # (P, P)
    downhill = offsets / sigma**2 * density[:, :, None]  # (P, P, 2)
    gain = indentation_gain * sigma / arc
    indentation = gain * downhill.transpose(0, 2, 1).reshape(2 * layout.num_pins, -1)

    neighbours = _gaussian(sq_dist, shear_sigma)
    contact_share = neighbours / neighbours.sum(axis=1, keepdims=True)  # (P, P)
    for matrix in (indentation, contact_share):
        matrix.flags.writeable = False
    return indentation, contact_share


class Elastomer:
    """Maps a :class:`TaxelState` to pin displacements, ``(P, 2)`` image units.

    Args:
        layout: The sensor's pins.
        cfg: Sensor parameters (``spread_sigma``, ``indentation_gain``, ``shear_gain``,
            ``shear_sigma``, ``max_shear_displacement``).

    Raises:
        ValueError: A parameter is out of range (the message names the key).
    """

    def __init__(self, layout: PinLayout, cfg: TactipConfig) -> None:
        for key in ("spread_sigma", "shear_sigma", "max_shear_displacement"):
            value = getattr(cfg, key)
            require(value > 0, f"tactile.{key}", value, "be positive (metres)")
        for key in ("indentation_gain", "shear_gain"):
            value = getattr(cfg, key)
            require(value >= 0, f"tactile.{key}", value, "be >= 0")
        self.num_pins = layout.num_pins
        self._arc = layout.radius * layout.max_polar_angle  # metres per image unit
        self._indentation, self._contact_share = _linear_maps(
            layout, cfg.spread_sigma, cfg.indentation_gain, cfg.shear_sigma
        )  # (2P, P), (P, P)
        # the pins in contact (P,) of the last frame with shear, and their weight (P,)
        self._contact = self._contact_weight = np.empty(0)
        self._shear_gain = cfg.shear_gain
        self._max_shear = cfg.max_shear_displacement

    def displacement(self, state: TaxelState) -> np.ndarray:
        """Lateral pin displacement in the image plane.

        Args:
            state: Depth ``(P,)`` m and shear ``(2,)`` N of the sensor.

        Returns:
            ``(P, 2)`` displacement ``(du, dv)`` in normalised image units; exactly zero
            for a state at rest.
        """
        depth = np.asarray(state.depth, dtype=float)
        if depth.shape != (self.num_pins,):
            raise ValueError(f"depth must have shape ({self.num_pins},), got {depth.shape}")
        if not depth.any():  # no pin touches: nothing moves (the matrices give zeros too)
            return np.zeros((self.num_pins, 2))
        moved = (self._indentation @ depth).reshape(self.num_pins, 2)
        drag = self._shear_gain * np.asarray(state.shear, dtype=float)
        stretch = float(np.hypot(*drag))
        if stretch > 0.0:
            drag *= self._max_shear * np.tanh(stretch / self._max_shear) / stretch
            contact = depth > 0.0
            if not np.array_equal(contact, self._contact):  # else the same weight again
                self._contact, self._contact_weight = contact, self._contact_share @ contact
            moved += self._contact_weight[:, None] * (drag / self._arc)
        return moved
