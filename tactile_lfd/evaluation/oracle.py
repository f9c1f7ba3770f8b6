"""Where the acting agent leaves the expert: the scripted expert shadows every episode.

With ``eval.oracle=true`` the acting agent (the learned policy, a replay, ...) is wrapped in
a :class:`ShadowedAgent`: every control step the scripted expert receives the very
observation the actor received, and its command is recorded beside the actor's but never
executed, so the episode is the actor's alone (the same outcome as without the shadow).

The diagnosis's shadow is not re-anchored to the actor's state (DAgger's is, with
``anchored=True``: :class:`ShadowedAgent`): it runs its own phase machine on the
actor's sensory events (its ``close`` ends when the actor's tips touch, its ``hold`` tracks
the actor's contact depths), integrating its own commands. A difference therefore reads
"what the expert would command at this moment of the same episode": in a reactive phase,
the correction it would make; in a planned one (approach, lift), also a difference of
timing. Phases are the expert's: ``approach``/``lower`` (approach), ``close``/``squeeze``
(press), ``roll``/``lift`` (roll-and-lift), ``hold``, and ``open`` (re-grasp).

Per step, in millimetres: ``position``, the larger of the two tips' distances between the
actor's and the shadow's commanded positions, and ``height``, the actor's commanded mean
tip height minus the shadow's (positive: the actor holds its tips higher). An episode's
*first divergence* is its first step of a reactive phase group (:data:`REACTIVE`: press
and hold, where both answer the same contact state) whose ``position`` exceeds
``tolerance_mm``; in the planned groups a difference is mostly one of timing (measured on
the default run: the policy's approach differs from the shadow's plan by about 9 mm from
the first step).
"""

from __future__ import annotations

from collections import Counter
from collections.abc import Sequence
from typing import Any

import numpy as np

from tactile_lfd.demos.base import Observation
from tactile_lfd.evaluation.agents import Agent, ExpertAgent

PHASE_GROUPS = {
    "approach": "approach", "lower": "approach", "close": "press", "squeeze": "press",
    "roll": "roll_and_lift", "lift": "roll_and_lift", "hold": "hold", "open": "regrasp",
}
"""The expert's phases grouped as the paper's stages (and the re-grasp's opening)."""
REACTIVE = ("press", "hold")
"""Phase groups in which the expert's command answers the contact state, not a timed plan."""
TOLERANCE_MM = 3.0
"""Position difference (mm) that counts as a divergence."""


class ShadowedAgent(Agent):
    """``actor`` acts; ``shadow`` (the expert) sees the same observations, and is recorded.

    Args:
        actor: The agent that drives the robot.
        shadow: The scripted expert (its commands are never executed).
        control_dt: Seconds per control step.
        anchored: Before each step, the shadow takes the actor's last command as its own
            (``ScriptedDemonstrator.anchor``), so its command is the correction it would
            make from the actor's tips (DAgger's labels); ``False``: it integrates its own
            commands (the diagnosis of ``eval.oracle``, module docstring).

    Attributes:
        label: ``(12,)`` the command the shadow meant at the last step (before any execution
            noise of its own), ``None`` before the first: a recording stores it as the
            training label (DAgger's relabelling, :mod:`tactile_lfd.study.dagger`).
    """

    def __init__(
        self, actor: Agent, shadow: ExpertAgent, control_dt: float, anchored: bool = False
    ) -> None:
        if anchored and not hasattr(shadow.demonstrator, "anchor"):
            raise ValueError(f"the demonstrator {shadow.demonstrator.name!r} cannot be "
                             "anchored to another agent's commands: use demonstrator=scripted")
        self.actor, self.shadow, self.dt, self.anchored = actor, shadow, control_dt, anchored
        self._last: np.ndarray | None = None
        self.name = actor.name
        self.trace: list[tuple[str, float, float]] = []
        self.label: np.ndarray | None = None

    def start_episode(self, index: int) -> None:
        """Forward the episode's index to the actor."""
        self.actor.start_episode(index)

    def reset(self, observation: Observation, seed: int) -> None:
        """Reset both, the shadow with the seed the expert would have had."""
        self.actor.reset(observation, seed)
        self.shadow.reset(observation, seed)
        self.trace = []
        self.label = None
        self._last = None

    def act(self, observation: Observation) -> np.ndarray:
        """The actor's command; the shadow's is recorded beside it."""
        command = np.asarray(self.actor.act(observation), dtype=float)
        if self.anchored and self._last is not None:
            self.shadow.demonstrator.anchor(self._last)
        self._last = command
        oracle = np.asarray(self.shadow.act(observation), dtype=float)
        meant = getattr(self.shadow.demonstrator, "label", None)
        self.label = oracle if meant is None else np.asarray(meant, dtype=float)
        gaps = np.linalg.norm((command - oracle).reshape(2, 6)[:, :3], axis=1)
        height = (command[[2, 8]] - oracle[[2, 8]]).mean()
        phase = str(getattr(self.shadow.demonstrator.phase, "value", "none"))
        self.trace.append((phase, 1e3 * float(gaps.max()), 1e3 * float(height)))
        return command

    def summary(self, tolerance_mm: float = TOLERANCE_MM) -> dict[str, Any]:
        """This episode's :func:`summarize_trace`."""
        return summarize_trace(self.trace, self.dt, tolerance_mm)


def summarize_trace(
    trace: Sequence[tuple[str, float, float]], control_dt: float, tolerance_mm: float
) -> dict[str, Any]:
    """One episode's differences per phase group, and its first divergence.

    Args:
        trace: Per step ``(expert phase, position difference mm, height difference mm)``.
        control_dt: Seconds per step.
        tolerance_mm: The divergence threshold.

    Returns:
        ``{"steps": {group: n}, "position_mm": {group: median}, "height_mm": {group:
        median}, "first_divergence": {"time": s, "phase": group} or None}``.
    """
    groups: dict[str, list[tuple[float, float]]] = {}
    first = None
    for step, (phase, position, height) in enumerate(trace):
        group = PHASE_GROUPS.get(phase, phase)
        groups.setdefault(group, []).append((position, height))
        if first is None and group in REACTIVE and position > tolerance_mm:
            first = {"time": round(step * control_dt, 3), "phase": group}
    medians = {g: np.round(np.median(np.array(v), axis=0), 3) for g, v in groups.items()}
    return {
        "steps": {g: len(v) for g, v in groups.items()},
        "position_mm": {g: float(m[0]) for g, m in medians.items()},
        "height_mm": {g: float(m[1]) for g, m in medians.items()},
        "first_divergence": first,
    }


def aggregate(summaries: Sequence[dict[str, Any]], tolerance_mm: float) -> dict[str, Any]:
    """A protocol's ``oracle`` entry of ``results.json`` from its episodes' summaries.

    Returns:
        ``tolerance_mm``; per phase group the median over episodes of each episode's median
        ``position_mm`` and ``height_mm``, and the episodes that reached it; the share of
        episodes that diverged, in which phase group first, and their median time.
    """
    groups = list(dict.fromkeys(g for s in summaries for g in s["steps"]))
    firsts = [s["first_divergence"] for s in summaries if s["first_divergence"]]

    def median(key: str, group: str) -> float:
        return round(float(np.median([s[key][group] for s in summaries if group in s[key]])), 3)

    return {
        "tolerance_mm": tolerance_mm,
        "episodes": len(summaries),
        "phases": {
            g: {"episodes": sum(g in s["steps"] for s in summaries),
                "position_mm": median("position_mm", g), "height_mm": median("height_mm", g)}
            for g in groups
        },
        "diverged": len(firsts),
        "first_divergence_phase": dict(Counter(f["phase"] for f in firsts).most_common()),
        "first_divergence_time": (
            round(float(np.median([f["time"] for f in firsts])), 3) if firsts else None
        ),
    }
