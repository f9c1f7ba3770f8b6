"""The TacTip facade: binding + elastomer + inner camera of one simulated sensor."""

from __future__ import annotations

import mujoco
import numpy as np
from omegaconf import DictConfig

from tactile_lfd.structured import to_dataclass
from tactile_lfd.tactile.binding import TaxelBinding
from tactile_lfd.tactile.elastomer import Elastomer
from tactile_lfd.tactile.mjcf import pin_layout
from tactile_lfd.tactile.renderer import PinRenderer
from tactile_lfd.tactile.schema import TactipConfig
from tactile_lfd.tactile.state import TaxelState


class TacTip:
    """One simulated TacTip: reads MuJoCo, deforms the skin, renders the camera frame.

    Args:
        cfg: The ``tactile`` config (dataclass or composed ``DictConfig``).
        prefix: Name prefix of the sensor's MJCF (:mod:`tactile_lfd.tactile.mjcf`), e.g.
            ``"l_"``.

    Attributes:
        cfg: The config as a :class:`TactipConfig`.
        prefix: The name prefix.
        layout: The :class:`~tactile_lfd.tactile.layout.PinLayout` (``P`` pins).
        elastomer: Taxel state -> pin displacement.
        renderer: Pin displacement -> frame.
    """

    def __init__(self, cfg: TactipConfig | DictConfig, prefix: str) -> None:
        self.cfg = to_dataclass(cfg, TactipConfig)
        self.prefix = prefix
        self.layout = pin_layout(self.cfg)
        self.elastomer = Elastomer(self.layout, self.cfg)
        self.renderer = PinRenderer(self.layout, self.cfg)
        self._model: mujoco.MjModel | None = None
        self._binding: TaxelBinding | None = None

    def read(self, model: mujoco.MjModel, data: mujoco.MjData) -> TaxelState:
        """The sensor's taxel state (binds to ``model`` on first use or when it changes).

        Args:
            model: Compiled model containing this prefix's sensor
                (dm_control: ``physics.model.ptr``).
            data: Its data (``physics.data.ptr``), after a step or ``mj_forward``.
        """
        return self.binding(model).read(model, data)

    def binding(self, model: mujoco.MjModel) -> TaxelBinding:
        """The sensor's binding to ``model`` (made on first use or when the model changes)."""
        if model is not self._model:
            self._binding = TaxelBinding(model, self.prefix, self.layout.num_pins)
            self._model = model
        return self._binding

    def displacement(self, state: TaxelState) -> np.ndarray:
        """Pin displacement ``(P, 2)`` in normalised image units for a taxel state."""
        return self.elastomer.displacement(state)

    def render(self, state: TaxelState) -> np.ndarray:
        """The raw camera frame ``(H, W, 3)`` uint8 for a taxel state."""
        return self.renderer.render(self.elastomer.displacement(state))

    def reference_frame(self) -> np.ndarray:
        """The undeformed sensor's frame ``(H, W, 3)`` uint8 (read-only array)."""
        return self.renderer.reference_frame()
