"""Elastomer model: taxel state -> lateral pin displacement in the camera image.

Two effects, each a precomputed linear map on the ``P`` pins, applied to the touching pins
only (a few dozen of 330): a frame sums the maps' rows of those pins instead of taking a
full matrix-vector product, which rounds the displacements differently, by about 1e-16
image units (no frame rendered from them changed in tests/sim_digests.json's episodes, see
docs/BENCHMARKS.md). The maps are built once per layout and skin and shared by the sensors
that have them:

* **Indentation** (the Poisson/Laplacian picture of optical tactile sensors): the skin
  displaced by an indentation flows sideways, so pins move down the slope of the smoothed
  depth field, away from the indentation, and far pins barely move:
  ``u = indentation_gain * spread_sigma * -grad(G * depth)``, with ``G`` a Gaussian of width
  ``spread_sigma``. Its gradient is taken analytically, so the whole term is one
  ``(P, 2P)`` matrix (row ``j``: the displacements a unit depth at pin ``j`` causes).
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

    Row ``j`` of each is what pin ``j`` contributes to every pin: its depth's (per metre)
    to the displacements, its contact to the contact weights.

    Returns:
        The indentation map ``(P, 2P)`` (columns ``du_0, dv_0, du_1 ...``, image units per
        metre) and the contact share ``(P, P)`` (columns sum to 1), read-only.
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
    indentation = gain * downhill.transpose(1, 0, 2).reshape(layout.num_pins, -1)

    neighbours = _gaussian(sq_dist, shear_sigma)
    contact_share = (neighbours / neighbours.sum(axis=1, keepdims=True)).T  # (P, P)
    maps = np.ascontiguousarray(indentation), np.ascontiguousarray(contact_share)
    for matrix in maps:
        matrix.flags.writeable = False
    return maps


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
        )  # (P, 2P), (P, P)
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
        touching = np.flatnonzero(depth)
        if touching.size == 0:  # no pin touches: nothing moves
            return np.zeros((self.num_pins, 2))
        moved = (depth[touching] @ self._indentation[touching]).reshape(self.num_pins, 2)
        drag = self._shear_gain * np.asarray(state.shear, dtype=float)
        stretch = float(np.hypot(*drag))
        if stretch > 0.0:
            drag *= self._max_shear * np.tanh(stretch / self._max_shear) / stretch
            weight = self._contact_share[touching[depth[touching] > 0.0]].sum(axis=0)  # (P,)
            moved += weight[:, None] * (drag / self._arc)
        return moved
