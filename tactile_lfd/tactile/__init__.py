"""Simulated TacTip: MuJoCo binding, elastomer, inner camera and the paper's preprocessing.

Pipeline (one direction, tacto-style split of binding and renderer)::

    MjModel, MjData --TaxelBinding--> TaxelState --Elastomer--> (P, 2) pin displacement
        --PinRenderer--> (H, W, 3) uint8 raw frame --TactilePreprocessor--> (S, S) binary

Public API (names are stable; the sim task and the data pipeline call them):

* ``TacTip(cfg, prefix)``: one sensor built from the ``tactile`` config (dataclass or
  ``DictConfig``) and the name prefix of its MJCF (:mod:`tactile_lfd.tactile.mjcf`).

  - ``.read(model, data) -> TaxelState``: depth ``(P,)`` m, shear ``(2,)`` N (sensor x, y),
    ``normal_force`` N. dm_control: ``read(physics.model.ptr, physics.data.ptr)``.
  - ``.binding(model) -> TaxelBinding``: its binding; ``binding.TaxelReader(bindings,
    model).read(model, data)`` reads several sensors in one pass over the contacts.
  - ``.displacement(state) -> (P, 2)``: pin displacement, normalised image units.
  - ``.render(state) -> (H, W, 3) uint8``: the raw camera frame.
  - ``.reference_frame() -> (H, W, 3) uint8``: the undeformed frame (read-only); equals
    ``render`` of any state without contact, exactly.
  - ``.layout``, ``.elastomer``, ``.renderer``, ``.cfg``: the parts.

* ``TactilePreprocessor(size=, threshold=, mask_radius=, median_kernel=)``: ``(frame)
  -> (S, S)`` uint8 in {0, 255}; ``.batch(frames) -> (N, S, S)``.
* ``TaxelState``, ``PinLayout``; ``press_rig`` (a bench scene for tests and benchmarks);
  ``mjcf`` (the sensor's MJCF fragments).
"""

from tactile_lfd.tactile import mjcf, press_rig
from tactile_lfd.tactile.layout import PinLayout
from tactile_lfd.tactile.preprocess import TactilePreprocessor
from tactile_lfd.tactile.sensor import TacTip
from tactile_lfd.tactile.state import TaxelState

__all__ = ["PinLayout", "TacTip", "TactilePreprocessor", "TaxelState", "mjcf", "press_rig"]
