"""Tactile frames stored as the sensor state that re-renders them (``data.frames=state``).

A simulated TacTip's frame is a deterministic function of its taxel state
(:class:`~tactile_lfd.tactile.state.TaxelState`: depth ``(P,)`` and shear ``(2,)``; what the
camera keeps between frames saves work and changes no frame) and of the sensor's config
(which seeds its noise and pin brightness). So a simulated episode may store, per frame, the
``P + 2`` float64 numbers of that state instead of the ``H x W x 3`` pixels, and render the
frames again when they are read: 2.7 kB a frame before compression (220 B with lzf on
recorded episodes) instead of 922 kB at 640x480 (docs/DATA.md, "Storing tactile frames").

Each stored frame keeps the CRC-32 of its pixels as recorded, and every re-rendered frame
is checked against it, so reading gives the recorded frames bit for bit or fails naming the
stream and the frame (the renderer's code changed since the recording, say). The episode
file therefore still determines its frames, and caches keyed by the file's hash stay valid.
"""

from __future__ import annotations

import json
import zlib
from dataclasses import asdict
from functools import lru_cache
from typing import Any

import numpy as np

from tactile_lfd.structured import to_dataclass
from tactile_lfd.tactile.elastomer import Elastomer
from tactile_lfd.tactile.mjcf import pin_layout
from tactile_lfd.tactile.renderer import PinRenderer
from tactile_lfd.tactile.schema import TactipConfig
from tactile_lfd.tactile.state import TaxelState

RAW, STATE = "raw", "state"
"""How an episode stores a tactile stream: its pixels, or the states that render them."""


def state_vector(state: TaxelState) -> np.ndarray:
    """The stored form of a taxel state: ``(P + 2,)`` float64, depth (m) then shear (N)."""
    return np.concatenate([np.asarray(state.depth, float), np.asarray(state.shear, float)])


def frame_digests(frames: np.ndarray) -> np.ndarray:
    """CRC-32 of each frame's bytes, ``(n,)`` uint32, for ``(n, H, W, 3)`` uint8 frames."""
    return np.array([zlib.crc32(np.ascontiguousarray(f)) for f in frames], dtype=np.uint32)


def sensor_json(cfg: Any) -> str:
    """The sensor's config as canonical JSON (``TactipConfig``, dict or ``DictConfig``)."""
    return json.dumps(asdict(to_dataclass(cfg, TactipConfig)), sort_keys=True)


class StateRenderer:
    """Renders stored taxel states into frames, as the simulated sensor did.

    Args:
        sensor: :func:`sensor_json` of the sensor that recorded the states.

    Raises:
        ValueError: If the config is not a valid ``tactile`` config (naming the key).
    """

    def __init__(self, sensor: str) -> None:
        try:
            cfg = TactipConfig(**json.loads(sensor))
        except (TypeError, ValueError) as err:
            raise ValueError(f"its sensor config cannot be read ({err})") from None
        layout = pin_layout(cfg)  # as TacTip builds it, without binding to MuJoCo
        self.num_pins = layout.num_pins
        self.frame_shape = (cfg.height, cfg.width, 3)
        self._elastomer = Elastomer(layout, cfg)
        self._renderer = PinRenderer(layout, cfg)

    def render(self, states: np.ndarray) -> np.ndarray:
        """Frames ``(n, H, W, 3)`` uint8 of states ``(n, P + 2)`` (:func:`state_vector`)."""
        frames = np.empty((len(states), *self.frame_shape), dtype=np.uint8)
        for frame, state in zip(frames, states, strict=True):
            taxels = TaxelState(state[: self.num_pins], state[self.num_pins :], 0.0)
            frame[...] = self._renderer.render(self._elastomer.displacement(taxels))
        return frames


@lru_cache(maxsize=4)
def state_renderer(sensor: str) -> StateRenderer:
    """A :class:`StateRenderer` per sensor config, built once per process (~0.1-0.4 s)."""
    return StateRenderer(sensor)
