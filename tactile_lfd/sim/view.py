"""Watch a task in MuJoCo's interactive viewer: ``python -m tactile_lfd.sim.view TASK``.

``dm_control.viewer`` (the default) runs the task itself, its control loop and hooks
included, with a policy that holds the home pose (drag the object or the end-effectors
with the mouse: double-click a body, then Ctrl + right or left drag); ``--viewer mujoco``
opens ``mujoco.viewer`` on the task's scene at its first frame (plain physics: no task
hooks, the mocap targets stay where they are). Both need a display. ``--check`` builds the
environment, takes one step and exits without opening a window (what the tests run).

Examples::

    python -m tactile_lfd.sim.view pinch_grasp
    python -m tactile_lfd.sim.view pinch_grasp_regrasp --seed 3 --object marker
    python -m tactile_lfd.sim.view pinch_grasp --viewer mujoco
"""

from __future__ import annotations

import argparse
from collections.abc import Sequence

import dm_env
import numpy as np

from tactile_lfd.sim.environment import PinchGraspEnvironment
from tactile_lfd.sim.registry import ALL_TASKS, load

VIEWERS = ("dm_control", "mujoco")


def parse_args(argv: Sequence[str] | None = None) -> argparse.Namespace:
    """The command line's options (``--help`` lists them)."""
    parser = argparse.ArgumentParser(
        prog="python -m tactile_lfd.sim.view", description=__doc__.splitlines()[0]
    )
    parser.add_argument("task", choices=ALL_TASKS, help="the registered task")
    parser.add_argument("--seed", type=int, default=0, help="the task's seed (default 0)")
    parser.add_argument("--object", default=None, help="a catalogue object (default: the task's)")
    parser.add_argument("--viewer", choices=VIEWERS, default=VIEWERS[0],
                        help="dm_control.viewer (the task's loop) or mujoco.viewer (the scene)")
    parser.add_argument("--tactile", action="store_true",
                        help="render the TacTip frames too (slower; the viewer shows the scene)")
    parser.add_argument("--check", action="store_true",
                        help="build the environment, take one step and exit (no window)")
    return parser.parse_args(argv)


def build(args: argparse.Namespace) -> PinchGraspEnvironment:
    """The environment the options describe."""
    return load(args.task, seed=args.seed, object=args.object, render_tactile=args.tactile)


def hold_home(env: PinchGraspEnvironment):
    """A viewer policy: ``(time step) -> (12,)`` action that holds the task's home pose."""
    home = np.asarray(env.task.home_pose, dtype=float)

    def policy(timestep: dm_env.TimeStep) -> np.ndarray:
        return home

    return policy


def main(argv: Sequence[str] | None = None) -> int:
    """Open the viewer on the task (or, with ``--check``, only build and step it)."""
    args = parse_args(argv)
    env = build(args)
    policy = hold_home(env)
    if args.check:
        env.step(policy(env.reset()))
        print(f"{args.task}: built and stepped (seed {args.seed}); the viewer needs a display")
        return 0
    if args.viewer == "mujoco":
        import mujoco.viewer

        env.reset()
        mujoco.viewer.launch(env.physics.model.ptr, env.physics.data.ptr)
    else:
        from dm_control import viewer

        viewer.launch(lambda: build(args), policy=policy)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
