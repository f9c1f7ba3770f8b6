"""How hard the expert presses the desk, and what a tip sliding over it reads as touch.

For the first closing of each evaluation episode (``initial_pose``, the expert's own
episodes and seeds), privileged simulator state gives each tip's press into the desk (its
dome's radius less its centre's height above the table top under the object, 12 control
steps into the closing, once the tips have settled) and the largest contact depth the
expert's estimator reads while that tip touches nothing but the desk (the skin dragged over
it while closing): a ``touch_depth`` above that reading keeps the expert from taking the
desk for the object (``docs/TASK.md``, "The expert on the rig").

    python tools/desk_contact.py --episodes 40 -- tactile.width=64 tactile.height=64
    python tools/desk_contact.py --episodes 40 -- tactile.width=64 tactile.height=64 \
        task/uncertainty=none
"""

from __future__ import annotations

import argparse
import contextlib
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from tactile_lfd.config import compose  # noqa: E402
from tactile_lfd.demos.base import rollout  # noqa: E402
from tactile_lfd.evaluation.agents import AGENTS  # noqa: E402
from tactile_lfd.evaluation.protocols import plan  # noqa: E402
from tactile_lfd.sim import load  # noqa: E402
from tactile_lfd.sim.scene import SIDES  # noqa: E402

SETTLED = 12
"""Control steps into the closing at which the press is read (the tips have settled)."""


class _FirstCloseDone(Exception):
    """Raised by the step callback when the expert starts squeezing."""


def first_close(cfg, spec, agent) -> dict[str, list[float]]:
    """One episode's first closing: each tip's press (m) and largest desk-only depth (m)."""
    env = load(spec.task, seed=spec.seed, tactile=cfg.tactile, robot=cfg.robot, **spec.settings)
    expert = agent.demonstrator
    found = {"press": [np.nan, np.nan], "desk_depth": [0.0, 0.0], "steps": 0}

    def on_step(time_step, action) -> None:
        phase = expert.phase.value
        if phase == "squeeze":
            raise _FirstCloseDone
        if phase != "close":
            return
        physics = env.physics
        if found["steps"] == SETTLED:
            table = physics.object_position()[2] - physics.object_radius()
            heights = physics.ee_poses()[:, 2] - table
            found["press"] = [float(expert.tip_radius - h) for h in heights]
        found["steps"] += 1
        for i, side in enumerate(SIDES):
            if physics.tip_contacts(side) == 0:
                depth = expert._estimators[side](time_step.observation[f"tactile_{side}"]).depth
                found["desk_depth"][i] = max(found["desk_depth"][i], float(depth))

    agent.start_episode(spec.index)
    with contextlib.suppress(_FirstCloseDone):
        rollout(env, agent, seed=spec.seed, on_step=on_step)
    return found


def main() -> None:
    """Print the press and desk-depth statistics of the selected episodes."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--episodes", type=int, default=40)
    parser.add_argument("overrides", nargs="*")
    args = parser.parse_args()
    cfg = compose([
        *args.overrides, "eval.agent=expert", "eval.protocols=[initial_pose]",
        f"eval.episodes={args.episodes}",
    ])
    agent = AGENTS["expert"](cfg, None)
    rows = [first_close(cfg, spec, agent) for spec in plan(cfg)]
    press = np.array([r["press"] for r in rows]) * 1e3
    desk = np.array([max(r["desk_depth"]) for r in rows]) * 1e3
    threshold = cfg.demonstrator.params.touch_depth * 1e3
    print(f"{len(rows)} episodes, {' '.join(args.overrides)}")
    print(f"press into the desk (mm, both tips): mean {np.nanmean(press):.2f}, "
          f"std {np.nanstd(press):.2f}, range [{np.nanmin(press):.2f}, {np.nanmax(press):.2f}]")
    print(f"largest desk-only depth per episode (mm): median {np.median(desk):.3f}, "
          f"max {desk.max():.3f}; above 0.3 mm: {(desk > 0.3).sum()}, above touch_depth "
          f"({threshold:.2f} mm): {(desk > threshold).sum()}")


if __name__ == "__main__":
    main()
