"""External pushes on the object: the disturbance and re-grasp trials of the paper.

A :class:`Push` is a constant force on the object's centre of mass for ``duration``
seconds, starting ``onset`` seconds after its reference: the first moment the object is
held (``grasp``, the paper pushes the *grasped* object) or the start of the episode
(``start``). Directions are in the world frame: ``left`` is -x (towards the left tip),
``right`` +x, ``up`` +z, ``down`` -z. The re-grasp trials' knock-off is not a force but a
moving rod (:mod:`tactile_lfd.sim.knock_off`).
"""

from __future__ import annotations

import dataclasses
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

DIRECTIONS: dict[str, tuple[float, float, float]] = {
    "left": (-1.0, 0.0, 0.0),
    "right": (1.0, 0.0, 0.0),
    "up": (0.0, 0.0, 1.0),
    "down": (0.0, 0.0, -1.0),
}
REFERENCES = ("grasp", "start")
_RANGES = ("directions", "force", "onset")


@dataclass(frozen=True)
class Push:
    """A constant force on the object.

    Attributes:
        direction: A key of :data:`DIRECTIONS`.
        force: Magnitude, newtons.
        onset: Seconds after the reference.
        duration: Seconds.
        reference: ``grasp`` (first hold of the episode) or ``start`` (episode start).
    """

    direction: str = "left"
    force: float = 0.3
    onset: float = 1.0
    duration: float = 0.15
    reference: str = "grasp"

    def __post_init__(self) -> None:
        if self.direction not in DIRECTIONS:
            raise ValueError(f"push direction {self.direction!r} is not one of {list(DIRECTIONS)}")
        if self.reference not in REFERENCES:
            raise ValueError(f"push reference {self.reference!r} is not one of {REFERENCES}")
        if self.force < 0 or self.duration <= 0 or self.onset < 0:
            raise ValueError(f"a push needs force >= 0, duration > 0, onset >= 0: got {self}")

    @property
    def vector(self) -> np.ndarray:
        """The force, ``(3,)`` newtons, world frame."""
        return self.force * np.asarray(DIRECTIONS[self.direction])


def _fields(node: Any) -> dict[str, Any]:
    """The fields of a dataclass, a mapping or a config node, as a dict."""
    return dataclasses.asdict(node) if dataclasses.is_dataclass(node) else dict(node.items())


def as_pushes(pushes: Iterable[Push | Any] | None) -> tuple[Push, ...]:
    """Pushes from :class:`Push` objects, ``PushConfig`` dataclasses, mappings or nodes."""
    return tuple(p if isinstance(p, Push) else Push(**_fields(p)) for p in pushes or ())


@dataclass(frozen=True)
class RandomPushes:
    """A recipe for pushes drawn anew every episode (grasp-referenced).

    Attributes:
        count: Pushes per episode.
        directions: Directions to draw from, uniformly.
        force: ``(low, high)`` newtons.
        onset: ``(low, high)`` seconds after the grasp.
        duration: Seconds.
    """

    count: int = 0
    directions: Sequence[str] = ("left", "right", "up", "down")
    force: Sequence[float] = (0.2, 0.5)
    onset: Sequence[float] = (0.5, 2.5)
    duration: float = 0.15

    @classmethod
    def from_config(cls, cfg: RandomPushes | Any | None) -> RandomPushes:
        """From a ``RandomPushConfig``, a mapping, a config node or ``None`` (no pushes)."""
        if cfg is None or isinstance(cfg, RandomPushes):
            return cfg or cls()
        return cls(**{k: tuple(v) if k in _RANGES else v for k, v in _fields(cfg).items()})

    def sample(self, random: np.random.RandomState) -> tuple[Push, ...]:
        """``count`` pushes with drawn directions, forces and onsets."""
        return tuple(
            Push(
                direction=str(random.choice(list(self.directions))),
                force=float(random.uniform(*self.force)),
                onset=float(random.uniform(*self.onset)),
                duration=self.duration,
            )
            for _ in range(self.count)
        )


class PushSchedule:
    """The pushes of one episode, turned into a force at every instant.

    Args:
        pushes: The pushes; more can be added during the episode with :meth:`add`.
    """

    def __init__(self, pushes: Iterable[Push] = ()) -> None:
        self.pushes: list[Push] = list(pushes)
        self.grasp_time: float | None = None

    def add(self, push: Push) -> None:
        """Schedule one more push."""
        self.pushes.append(push)

    def _start(self, push: Push) -> float | None:
        """Episode time at which ``push`` starts (``None``: its grasp has not happened)."""
        if push.reference == "start":
            return push.onset
        return None if self.grasp_time is None else self.grasp_time + push.onset

    def force(self, time: float) -> np.ndarray:
        """The total push force at ``time``, ``(3,)`` newtons."""
        return self.forces(np.array([time]))[0]

    def forces(self, times: np.ndarray) -> np.ndarray:
        """The total push force at each of ``times`` ``(n,)``, ``(n, 3)`` newtons."""
        total = np.zeros((len(times), 3))
        for push in self.pushes:
            start = self._start(push)
            if start is not None:
                total[(start <= times) & (times < start + push.duration)] += push.vector
        return total

    def pending(self, time: float) -> bool:
        """Whether a push is under way or still to come at ``time``."""
        for push in self.pushes:
            start = self._start(push)
            if start is None or time < start + push.duration:
                return True
        return False
