"""Simulation speed of the pinch-grasp task: simulated seconds per wall-clock second.

Plays the open-loop roll-and-lift (contacts on both tips most of the time) on one core, to
the time limit (an endless hold), in four cases, measured side by side in interleaved
rounds (medians count; the machine is shared):

* **bare mj_step of the same trajectory**: the physics reference. The substeps' inputs
  (mocap targets, pushes) recorded from the environment are written into ``MjData`` and
  stepped with ``mujoco.mj_step``, sensors on in the last substep of each control step only,
  as the environment needs them; the replay must end in the environment's final ``qpos``
  bit for bit, or the benchmark fails;
* **env without rendering**: ``env.step`` with ``render_tactile=False`` (physics, task
  logic, taxel reads, observations), replaying the same commands (planned before the
  timing, so the policy does not count; it must end in the same ``qpos`` too);
* **env + tactile 128x128 x2** and **640x480 x2**: both TacTips rendering a frame per
  control step (60 Hz);
* **env + tactile 128x128 x2, robot=panda**: the same plan on the two Franka arms under the
  Cartesian impedance controller at the physics rate (``docs/ROBOT.md``), replaying the
  arms' own first play of it (their trajectory is not the floating rig's); its ratio to the
  floating rig's 128x128 row is the median of the rounds' ratios.

With ``--baseline DIR`` every round also runs the three environment cases from the package
in ``DIR`` (e.g. ``git worktree add --detach /tmp/base edbf3ac``, the env before it was made
thin) in a subprocess on the same core, so a change is measured before and after in one run
(its rows are labelled with ``DIR``'s commit). Writes ``benchmarks/results/sim.json`` and
prints a Markdown table.

    OMP_NUM_THREADS=1 python benchmarks/bench_sim.py [--seconds 5] [--rounds 5] \\
        [--baseline DIR] [--tiny]
"""

from __future__ import annotations

import argparse
import gc
import json
import os
import statistics
import subprocess
import sys
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ[_var] = "1"

import cv2  # noqa: E402
import mujoco  # noqa: E402
import numpy as np  # noqa: E402
from common import parse, save  # noqa: E402

from tactile_lfd import sim  # noqa: E402
from tactile_lfd.sim import open_loop  # noqa: E402
from tactile_lfd.sim.environment import PinchGraspEnvironment  # noqa: E402
from tactile_lfd.sim.scene import SIDES  # noqa: E402

BARE = "bare mj_step of the same trajectory"
PANDA = "env + tactile 128x128 x2, robot=panda"
PANDA_KWARGS = {"tactile": {"width": 128, "height": 128}, "robot": {"name": "panda"}}
ENV_CASES = {
    "env without rendering": {"render_tactile": False},
    "env + tactile 128x128 x2": {"tactile": {"width": 128, "height": 128}},
    "env + tactile 640x480 x2": {"tactile": {"width": 640, "height": 480}},
}
TARGETS = {
    "env without rendering": ("vs_bare_physics", 0.5),
    "env + tactile 640x480 x2": ("real_time_factor", 10.0),
    PANDA: ("real_time_factor", 5.0),
}
"""Case: (figure, the least it should reach)."""


class Stopwatch:
    """Wall-clock and CPU seconds (of this thread) of a ``with`` block.

    As in :mod:`timeit`, the garbage collector is off in the block (after a collection), so
    that the earlier cases' garbage is not swept in a later case's time.
    """

    def __enter__(self) -> Stopwatch:
        gc.collect()
        gc.disable()
        self.wall, self.cpu = time.perf_counter(), time.thread_time()
        return self

    def __exit__(self, *_: object) -> None:
        self.wall, self.cpu = time.perf_counter() - self.wall, time.thread_time() - self.cpu
        gc.enable()

    def speeds(self, simulated: float) -> dict[str, float]:
        """Simulated seconds per CPU second and per wall second."""
        return {"cpu": simulated / self.cpu, "wall": simulated / self.wall}


def _env(seconds: float, **kwargs: Any) -> PinchGraspEnvironment:
    # an endless hold: the episode runs to the time limit instead of ending in success
    return sim.load("pinch_grasp", seed=0, time_limit=seconds, hold_duration=1e9, **kwargs)


@dataclass
class Episode:
    """The roll-and-lift of the first episode of seed 0 (:func:`_env`), as played once.

    Attributes:
        actions: ``(T, 12)`` the commands of its ``T`` control steps.
        final_qpos: The state it ended in (every replay must end there, bit for bit).
    """

    actions: np.ndarray
    final_qpos: np.ndarray


def play(env: PinchGraspEnvironment, on_step: Callable[[Any], None] | None = None) -> Episode:
    """Play :func:`open_loop.run`'s roll-and-lift in a fresh ``env``, keeping its commands.

    ``on_step`` is called with every time step, the first included.
    """
    time_step = env.reset()
    radius = env.task.sensors[SIDES[0]].cfg.radius
    plan = open_loop.roll_and_lift(env.physics, radius, env.task.home_pose)
    dt, actions = env.control_timestep(), []
    while True:
        if on_step is not None:
            on_step(time_step)
        if time_step.last():
            return Episode(np.array(actions), env.physics.data.qpos.copy())
        actions.append(plan(env.physics.data.time + dt))
        time_step = env.step(actions[-1])


def measure_env(kwargs: dict[str, Any], seconds: float, episode: Episode) -> dict[str, float]:
    """Simulated seconds per wall second of ``env.step`` replaying ``episode``'s commands.

    The commands are the policy, planned before the timing: only the environment counts.
    """
    env = _env(seconds, **kwargs)
    env.reset()  # the first episode of the seed, as played
    with Stopwatch() as watch:
        for action in episode.actions:
            env.step(action)
    if not np.array_equal(env.physics.data.qpos, episode.final_qpos):
        raise RuntimeError(f"the env with {kwargs} left the episode's trajectory")
    return watch.speeds(env.physics.data.time)


class BareReplay:
    """The environment's trajectory without rendering, replayed with bare ``mj_step``.

    Args:
        seconds: Simulated seconds of the episode.
    """

    def __init__(self, seconds: float) -> None:
        env = _env(seconds, render_tactile=False)
        self.model, self.data = env.physics.model.ptr, env.physics.data.ptr
        self._spec = mujoco.mjtState.mjSTATE_INTEGRATION
        self._start = np.empty(mujoco.mj_stateSize(self.model, self._spec))
        model = env.physics.model
        tips = model.body_mocapid[[model.name2id(f"{s}_target", "body") for s in SIDES]]
        rod = model.body_mocapid[model.name2id("knocker", "body")]
        mocap_pos, mocap_quat, forces = [], [], []

        def record(time_step: Any) -> None:
            if time_step.first():
                mujoco.mj_getState(self.model, self.data, self._start, self._spec)
                return
            targets = env.task.targets
            n = len(targets.positions)
            pos = np.repeat(self.data.mocap_pos[None], n, axis=0)
            quat = np.repeat(self.data.mocap_quat[None], n, axis=0)
            pos[:, tips], quat[:, tips] = targets.positions, targets.quats
            if targets.knocker is not None:
                pos[:, rod], quat[:, rod] = targets.knocker, targets.knocker_quat
            mocap_pos.append(pos)
            mocap_quat.append(quat)
            forces.append(targets.pushes)

        self.episode = play(env, on_step=record)
        self.n_sub_steps = env.task.settings.n_sub_steps
        self.mocap_pos, self.mocap_quat = np.concatenate(mocap_pos), np.concatenate(mocap_quat)
        self.forces = np.concatenate(forces)
        self.object_body = env.physics.model.name2id("object", "body")

    def measure(self) -> dict[str, float]:
        """Simulated seconds per CPU and wall second of the replay (checked against its end)."""
        model, data = self.model, self.data
        mujoco.mj_setState(model, data, self._start, self._spec)
        mujoco.mj_forward(model, data)
        opt, last = model.opt, self.n_sub_steps - 1
        flags = opt.disableflags
        skip = flags | mujoco.mjtDisableBit.mjDSBL_SENSOR
        pos, quat, xfrc = data.mocap_pos, data.mocap_quat, data.xfrc_applied[self.object_body]
        start_time = data.time
        with Stopwatch() as watch:
            for i in range(len(self.forces)):
                opt.disableflags = flags if i % self.n_sub_steps == last else skip
                pos[:], quat[:], xfrc[:3] = self.mocap_pos[i], self.mocap_quat[i], self.forces[i]
                mujoco.mj_step(model, data)
        opt.disableflags = flags
        if not np.array_equal(data.qpos, self.episode.final_qpos):
            raise RuntimeError("the bare replay left the environment's trajectory")
        return watch.speeds(data.time - start_time)


def baseline_name(folder: Path) -> str:
    """The checkout's short commit (its folder's name if it is no git checkout)."""
    command = ["git", "-C", str(folder), "rev-parse", "--short", "HEAD"]
    done = subprocess.run(command, capture_output=True, text=True)
    return done.stdout.strip() if done.returncode == 0 else folder.name


def baseline_round(folder: Path, seconds: float) -> dict[str, dict[str, float]]:
    """One round of the environment cases with the package in ``folder``, in a subprocess."""
    done = subprocess.run(
        [sys.executable, __file__, "--worker", "--seconds", str(seconds)],
        env={**os.environ, "PYTHONPATH": str(folder)},
        cwd=folder,
        capture_output=True,
        text=True,
        check=True,
    )
    return json.loads(done.stdout.splitlines()[-1])


def env_round(seconds: float, episode: Episode) -> dict[str, dict[str, float]]:
    """One round of the environment cases in this process."""
    return {name: measure_env(kwargs, seconds, episode) for name, kwargs in ENV_CASES.items()}


def _table(cases: dict[str, dict[str, Any]], targets: dict[str, dict[str, Any]]) -> str:
    lines = [
        "| case | real-time factor (CPU) | vs bare physics (CPU) | real-time factor (wall) |",
        "|---|---:|---:|---:|",
    ]
    lines += [
        f"| {name} | {c['real_time_factor']:.1f}x | {c['vs_bare_physics']:.2f} "
        f"| {c['wall']['real_time_factor']:.1f}x |"
        for name, c in cases.items()
    ]
    met = [
        f"{name}, {t['figure'].replace('_', ' ')} >= {t['at_least']:g}: "
        f"{cases[name][t['figure']]:.2f}, {'met' if t['met'] else 'NOT met'}"
        for name, t in targets.items()
    ]
    return "\n".join([*lines, "", "Targets: " + "; ".join(met) + "."])


def _case(samples: dict[str, dict[str, list[float]]], name: str) -> dict[str, Any]:
    """The medians of one case, by CPU time (the main figures) and by wall clock.

    The ratio to bare physics is the median of each round's ratio (its cases ran one after
    the other, so a slower spell of the machine slows both).
    """
    by_clock = {
        clock: {
            "real_time_factor": statistics.median(values),
            "vs_bare_physics": statistics.median(
                [v / bare for v, bare in zip(values, samples[BARE][clock], strict=True)]
            ),
            "samples": values,
        }
        for clock, values in samples[name].items()
    }
    return {**by_clock["cpu"], "wall": by_clock["wall"]}


def main() -> None:
    """Run every case in interleaved rounds and report the medians."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seconds", type=float, default=5.0, help="simulated seconds per run")
    parser.add_argument("--rounds", type=int, default=5, help="interleaved rounds (median counts)")
    parser.add_argument("--baseline", type=Path, help="a checkout to measure side by side")
    parser.add_argument("--worker", action="store_true", help=argparse.SUPPRESS)
    if "--worker" in sys.argv:  # a baseline round: the figures as one JSON line
        args = parser.parse_args()
        cv2.setNumThreads(1)
        episode = play(_env(args.seconds, render_tactile=False))
        print(json.dumps(env_round(args.seconds, episode)))
        return
    args = parse(parser, {"seconds": 0.1, "rounds": 1})
    os.sched_setaffinity(0, {min(os.sched_getaffinity(0))})  # one core, for the baseline too
    cv2.setNumThreads(1)
    load_before = os.getloadavg()[0]
    bare = BareReplay(args.seconds)
    panda = play(_env(args.seconds, render_tactile=False, robot=PANDA_KWARGS["robot"]))
    label = None if args.baseline is None else baseline_name(args.baseline)
    samples: dict[str, dict[str, list[float]]] = {}
    for _ in range(args.rounds):
        figures = {BARE: bare.measure(), **env_round(args.seconds, bare.episode),
                   PANDA: measure_env(PANDA_KWARGS, args.seconds, panda)}
        if args.baseline is not None:
            base = baseline_round(args.baseline, args.seconds)
            figures.update({f"{name}, {label}": s for name, s in base.items()})
        for name, speeds in figures.items():
            for clock, speed in speeds.items():
                samples.setdefault(name, {}).setdefault(clock, []).append(speed)
    cases = {name: _case(samples, name) for name in samples}
    targets = {
        name: {"figure": f, "at_least": v, "met": cases[name][f] >= v}
        for name, (f, v) in TARGETS.items()
    }
    floating = [p / f for p, f in zip(samples[PANDA]["cpu"],
                                      samples["env + tactile 128x128 x2"]["cpu"], strict=True)]
    versus = statistics.median(floating)
    payload = {
        "unit": "simulated seconds per CPU second of the measuring thread (real-time factor), "
        "one core; 'wall': per wall-clock second (the same on a quiet machine)",
        "simulated_seconds": args.seconds,
        "rounds": args.rounds,
        "baseline": args.baseline and {"path": str(args.baseline), "commit": label},
        "targets": targets,
        "physics_rate_hz": 960,
        "control_rate_hz": 60,
        "cases": cases,
        "panda_vs_floating_128": {"median": versus, "samples": floating},
        "load_average_1min": {"start": load_before, "end": os.getloadavg()[0]},
        "machine": {"mujoco": mujoco.__version__},
    }
    note = f"robot=panda / floating at 128x128 (CPU, median of the rounds' ratios): {versus:.2f}."
    save("sim", payload, _table(cases, targets) + "\n\n" + note, args.tiny)


if __name__ == "__main__":
    main()
