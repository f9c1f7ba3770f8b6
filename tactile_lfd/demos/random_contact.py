"""The random-contact explorer: pokes, presses, rolls and slides, for CAE pre-training.

The paper pre-trains its CAE on 20 trials "of random behaviour unrelated to our
experiment". This demonstrator makes such trials: after an approach, a random sequence of
primitives, each by one tip or both, each going out from a neutral pose beside the object
and back:

* ``press``: the skin pressed into the object's side at a random height and depth;
* ``roll``: a press, then the tip turned about the object's axis;
* ``slide``: a press, then the tip dragged along the object's axis;
* ``poke``: the skin pressed into the desk beside the object.

After a primitive the tips go back to the neutral pose with probability ``release``, else
straight on to the next one.

It plans the whole trial at :meth:`~RandomContactDemonstrator.reset` from the object's
initial pose (its centre's height is its radius): it is not a policy to be learned, so it
does not react to anything; it only needs to make varied contacts.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np

from tactile_lfd.demos.base import Observation
from tactile_lfd.demos.pose import SIDES, side_poses
from tactile_lfd.demos.schema import RandomContactParams
from tactile_lfd.demos.variability import Variability
from tactile_lfd.sim.open_loop import Keyframes
from tactile_lfd.sim.physics import poses_to_vector
from tactile_lfd.sim.rotations import quat_multiply, rotvec_to_quat
from tactile_lfd.structured import to_dataclass

PRIMITIVES = ("press", "roll", "slide", "poke")
NEUTRAL_GAP = 0.004  # clearance of the neutral pose from the object (m)


class RandomContactDemonstrator:
    """Random contact primitives against a random object (module docstring).

    Args:
        tactile: The ``tactile`` config (``radius`` is used).
        control_dt: Control period, seconds.
        params: The primitives' ranges; defaults if ``None``.

    Attributes:
        moves: The primitives of the current trial, e.g. ``["press:left", "poke:both"]``.
    """

    name = "random_contact"

    def __init__(
        self,
        tactile: Any,
        control_dt: float,
        params: RandomContactParams | Mapping[str, Any] | None = None,
    ) -> None:
        self.params = to_dataclass(params, RandomContactParams)
        self.tip_radius = float(tactile.radius)
        self.dt = control_dt
        self.moves: list[str] = []
        self._plan: Keyframes | None = None
        self._step = 0

    def reset(self, observation: Observation, seed: int) -> None:
        """Plan the trial from the object's initial pose."""
        rng = np.random.default_rng(seed)
        vary = Variability(self.params.variability, rng, self.dt)
        positions, quats = side_poses(observation["proprio"])
        centre = np.asarray(observation["object_pose"][:3], dtype=float)
        planner = _Planner(self.params, rng, self.tip_radius, centre, quats)
        frames, times = [planner.neutral()], [0.0]

        def go(pose: np.ndarray, duration: float) -> None:
            times.append(times[-1] + vary.duration(duration) + vary.pause())
            frames.append(pose)

        frames[0] = poses_to_vector(np.concatenate([positions, quats], axis=1)[None])[0]
        go(planner.neutral(), 0.7)
        self.moves = []
        for _ in range(int(rng.integers(self.params.moves[0], self.params.moves[1] + 1))):
            kind = str(rng.choice(PRIMITIVES))
            one = rng.random() < self.params.one_sided
            sides = (str(rng.choice(SIDES)),) if one else SIDES
            self.moves.append(f"{kind}:{sides[0] if one else 'both'}")
            for pose in planner.primitive(kind, sides):
                go(pose, float(rng.uniform(*self.params.move_time)))
            if rng.random() < self.params.release:
                go(planner.neutral(), 0.3)
        self._plan = Keyframes(np.array(times), np.stack(frames))
        self._tremor = vary
        self._step = 0

    def __call__(self, observation: Observation) -> np.ndarray:
        """The planned command at the end of the next control step, ``(12,)``."""
        if self._plan is None:
            raise RuntimeError("call reset() before asking for actions")
        self._step += 1
        action = self._plan(self._step * self.dt)
        wobble = self._tremor.tremor()
        action[[0, 1, 2]] += wobble[:3]
        action[[6, 7, 8]] += wobble[:3]
        return action


class _Planner:
    """Poses of the primitives around one object (world frame)."""

    def __init__(
        self,
        params: RandomContactParams,
        rng: np.random.Generator,
        tip_radius: float,
        centre: np.ndarray,
        home_quats: np.ndarray,
    ) -> None:
        self.p, self.rng, self.R = params, rng, tip_radius
        self.centre = centre
        self.r = float(centre[2])  # a cylinder at rest: its centre is one radius up
        self.home_quats = home_quats

    def _pose(self, offsets: dict[str, tuple[float, float, float]], turns: dict[str, np.ndarray]):
        """``(12,)`` from each side's (distance from the axis, y offset, height) and turn."""
        poses = []
        for i, side in enumerate(SIDES):
            distance, dy, z = offsets[side]
            sign = -1.0 if side == "left" else 1.0
            position = self.centre + np.array([sign * distance, dy, 0.0])
            position[2] = z
            quat = quat_multiply(rotvec_to_quat(turns.get(side, np.zeros(3))), self.home_quats[i])
            poses.append(np.concatenate([position, quat]))
        return poses_to_vector(np.stack(poses)[None])[0]

    def _rest(self) -> tuple[float, float, float]:
        return (self.R + self.r + NEUTRAL_GAP, 0.0, self.R + 0.004)

    def neutral(self) -> np.ndarray:
        """Both tips beside the object, clear of it and of the desk."""
        return self._pose(dict.fromkeys(SIDES, self._rest()), {})

    def _touch(self) -> tuple[float, float, float]:
        """A press into the object's side at a random height and depth."""
        reach = self.p.reach
        z = float(self.rng.uniform(self.R - 0.0015, self.R + self.r))
        depth = float(self.rng.uniform(*self.p.depth))
        horizontal = np.sqrt(max((self.R + self.r) ** 2 - (z - self.r) ** 2, 0.0))
        dy = float(self.rng.uniform(-reach, reach))
        return (horizontal - depth, dy, z)

    def primitive(self, kind: str, sides: tuple[str, ...]) -> list[np.ndarray]:
        """The keyframe poses of one primitive by ``sides`` (others stay at rest)."""
        rest = self._rest()
        if kind == "poke":
            depth = float(self.rng.uniform(*self.p.depth))
            gap = float(self.rng.uniform(0.002, 0.008))
            poke = {s: (self.R + self.r + gap, 0.0, self.R - depth) for s in sides}
            return [self._pose({s: poke.get(s, rest) for s in SIDES}, {})]
        touch = {s: self._touch() for s in sides}
        offsets = {s: touch.get(s, rest) for s in SIDES}
        start = self._pose(offsets, {})
        if kind == "press":
            return [start]
        if kind == "roll":
            angles = {s: float(self.rng.uniform(-self.p.roll, self.p.roll)) for s in sides}
            turns = {s: np.array([0.0, angle, 0.0]) for s, angle in angles.items()}
            return [start, self._pose(offsets, turns)]
        slid = {
            s: (d, dy + float(self.rng.uniform(-self.p.slide, self.p.slide)), z)
            for s, (d, dy, z) in offsets.items()
            if s in sides
        }
        return [start, self._pose({s: slid.get(s, rest) for s in SIDES}, {})]
