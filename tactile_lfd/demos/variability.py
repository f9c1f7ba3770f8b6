"""Variability of a demonstrator, human-like and injected.

Human-like: tempo, hesitations and a smooth hand tremor. Injected: the DART-style
perturbation of its executed commands (:class:`ExecutionNoise`).
"""

from __future__ import annotations

import numpy as np

from tactile_lfd.demos.schema import ExecutionNoiseConfig, VariabilityConfig


class Variability:
    """One episode's draws of a :class:`VariabilityConfig`.

    Args:
        cfg: The amounts.
        rng: The episode's random generator.
        dt: Control period, seconds.

    Attributes:
        tempo: The episode's speed factor.
    """

    def __init__(self, cfg: VariabilityConfig, rng: np.random.Generator, dt: float) -> None:
        self.cfg = cfg
        self.rng = rng
        self.tempo = float(rng.uniform(*cfg.tempo))
        self._decay = _decay(dt, cfg.tremor_time)
        self._state = np.zeros(4)

    def duration(self, nominal: float) -> float:
        """A phase's length at this episode's tempo."""
        return nominal / self.tempo

    def pause(self) -> float:
        """Length of the hesitation at a phase change (often 0)."""
        if self.rng.random() >= self.cfg.pause_probability:
            return 0.0
        return float(self.rng.uniform(*self.cfg.pause))

    def sight(self, position: np.ndarray, yaw: float) -> tuple[np.ndarray, float]:
        """A seen position ``(2,)`` and yaw, with the eye's errors."""
        error = self.rng.normal(0.0, self.cfg.sight_position, size=2)
        return position + error, yaw + float(self.rng.normal(0.0, self.cfg.sight_yaw))

    def tremor(self) -> np.ndarray:
        """The next sample of the wobble, ``(4,)``: dx, dy, dz (m) and an angle (rad).

        An Ornstein-Uhlenbeck process with the configured stds and correlation time.
        """
        scale = np.array([self.cfg.tremor_position] * 3 + [self.cfg.tremor_angle])
        innovation = np.sqrt(1.0 - self._decay**2) * self.rng.standard_normal(4)
        self._state = self._decay * self._state + innovation
        return scale * self._state


class ExecutionNoise:
    """One episode's perturbation of the executed ``(12,)`` commands.

    An Ornstein-Uhlenbeck process per component, with the stds of ``cfg`` (positions,
    rotation vectors) and its correlation time.

    Args:
        cfg: The amounts (zero stds: always zero).
        rng: The episode's random generator (drawn from only when the noise is on).
        dt: Control period, seconds.
    """

    def __init__(self, cfg: ExecutionNoiseConfig, rng: np.random.Generator, dt: float) -> None:
        self.rng = rng
        self.enabled = cfg.position > 0 or cfg.angle > 0
        self._scale = np.tile(np.repeat([cfg.position, cfg.angle], 3), 2)
        self._decay = _decay(dt, cfg.time)
        self._state = np.zeros(12)

    def __call__(self) -> np.ndarray:
        """The next perturbation ``(12,)`` (metres and radians), zero when disabled."""
        if not self.enabled:
            return np.zeros(12)
        innovation = np.sqrt(1.0 - self._decay**2) * self.rng.standard_normal(12)
        self._state = self._decay * self._state + innovation
        return self._scale * self._state


def _decay(dt: float, correlation_time: float) -> float:
    """Per-step decay of an Ornstein-Uhlenbeck process (0: white noise)."""
    return float(np.exp(-dt / correlation_time)) if correlation_time > 0 else 0.0
