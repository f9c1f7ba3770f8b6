"""MuJoCo versions side by side: the env step and the default run, old against new.

The new side is this interpreter (the lock's MuJoCo), the old one a virtual environment
with the lock but MuJoCo 4.0.1 and dm-control 1.0.52, made on first use under
``benchmarks/.venv-mujoco-4.0.1`` (git-ignored); ``--python OLD --python NEW`` names other
interpreters instead. The rounds alternate between them, so a change of the shared
machine's load hits both alike; medians and the ratio count.

Per round, on one core, the open-loop roll-and-lift of the default task (contacts on both
tips most of the time) for ``--seconds`` simulated seconds:

* bare physics: ``mj_step`` of the same scene for the same number of physics steps, the
  tips' mocap targets following the plan (no task, no sensors);
* the env without tactile rendering (physics, the task's substep hooks, taxel reads);
* the env with both TacTips rendering 128x128 frames at 60 Hz (the default's camera).

``--run`` also times one fresh ``python run.py`` (the embedded default, its own data
folder) per interpreter, one after the other.

    python benchmarks/bench_mujoco.py [--run] [--rounds 5] [--python OLD --python NEW] [--tiny]

``--tiny`` runs one short round with this interpreter on both sides (no venv is made).
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from common import parse, save

ROOT = Path(__file__).resolve().parents[1]
CASES = ("bare mj_step", "env, no tactile frames", "env, tactile 128x128 x2")
OLD = {"mujoco": "4.0.1", "dm-control": "1.0.52"}
OLD_VENV = Path(__file__).resolve().parent / ".venv-mujoco-4.0.1"


def old_python() -> str:
    """The interpreter of a venv with the lock but :data:`OLD`'s versions (made if missing)."""
    python = OLD_VENV / "bin" / "python"
    if not python.is_file():
        subprocess.run([sys.executable, "-m", "venv", str(OLD_VENV)], check=True)
        held = {name.lower() for name in OLD} | {"mujoco-core", "mujoco-studio",
                                                  "mujoco-studio-wasm"}
        lock = (ROOT / "constraints.txt").read_text().splitlines()
        kept = [line for line in lock if line.split("==")[0].lower() not in held]
        constraints = OLD_VENV / "constraints.txt"
        constraints.write_text("\n".join(kept) + "\n")
        subprocess.run([str(python), "-m", "pip", "install", "-q", "-c", str(constraints),
                        "torch==2.13.0", *(f"{n}=={v}" for n, v in OLD.items()), "-e", "."],
                       check=True, cwd=ROOT)
    return str(python)


def child(seconds: float) -> dict[str, float]:
    """One round in this interpreter: control steps per wall second of each case."""
    for var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
        os.environ[var] = "1"
    import cv2
    import mujoco

    from tactile_lfd import sim
    from tactile_lfd.sim import open_loop
    from tactile_lfd.sim.rotations import rotvec_to_quat

    cv2.setNumThreads(1)
    speeds = {}
    for case, kwargs in ((CASES[1], {"render_tactile": False}),
                         (CASES[2], {"tactile": {"width": 128, "height": 128}})):
        env = sim.load("pinch_grasp", seed=0, time_limit=seconds, hold_duration=1e9, **kwargs)
        env.reset()
        start = time.perf_counter()
        open_loop.run(env)
        speeds[case] = env.physics.data.time / (time.perf_counter() - start)
    env = sim.load("pinch_grasp", seed=0, time_limit=seconds, render_tactile=False)
    env.reset()
    plan = open_loop.roll_and_lift(env.physics, env.task.sensors["left"].cfg.radius,
                                   env.task.home_pose)
    model, data = env.physics.model.ptr, env.physics.data.ptr
    commands = [plan(i * model.opt.timestep).reshape(2, 2, 3)
                for i in range(int(seconds / model.opt.timestep))]
    targets = [(c[:, 0], rotvec_to_quat(c[:, 1])) for c in commands]
    start = time.perf_counter()
    for position, quat in targets:
        data.mocap_pos[:2], data.mocap_quat[:2] = position, quat  # the tips; 2: the knock-off rod
        mujoco.mj_step(model, data)
    speeds[CASES[0]] = len(targets) * model.opt.timestep / (time.perf_counter() - start)
    speeds["mujoco"] = mujoco.__version__
    return speeds


def _round(python: str, seconds: float) -> dict:
    out = subprocess.run([python, __file__, "--child", "--seconds", str(seconds)],
                         capture_output=True, text=True, check=True, cwd=ROOT)
    return json.loads(out.stdout.strip().splitlines()[-1])


def _default_run(python: str) -> tuple[float, dict]:
    with tempfile.TemporaryDirectory() as tmp:
        run_dir = Path(tmp) / "run"
        command = [python, str(ROOT / "run.py"), f"data.root={tmp}/data",
                   f"hydra.run.dir={run_dir}", "collect.progress=false", "eval.progress=false"]
        start = time.perf_counter()
        subprocess.run(command, check=True, cwd=ROOT, capture_output=True, text=True,
                       env={**os.environ, "MUJOCO_GL": "egl", "WANDB_MODE": "offline"})
        wall = time.perf_counter() - start
        return wall, json.loads((run_dir / "results.json").read_text())


def main() -> None:
    """Alternate rounds between the interpreters; report medians and ratios."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--python", action="append", help="old, then new interpreter")
    parser.add_argument("--seconds", type=float, default=4.0, help="simulated s per case")
    parser.add_argument("--rounds", type=int, default=5, help="rounds per interpreter")
    parser.add_argument("--run", action="store_true", help="also time python run.py")
    parser.add_argument("--child", action="store_true", help=argparse.SUPPRESS)
    args = parse(parser, {"python": [sys.executable, sys.executable], "rounds": 1,
                          "seconds": 0.1})
    if args.child:
        print(json.dumps(child(args.seconds)))
        return
    old, new = args.python or (old_python(), sys.executable)
    rounds: dict[str, list[dict]] = {old: [], new: []}
    for _ in range(args.rounds):
        for python in (old, new):
            rounds[python].append(_round(python, args.seconds))
    version = {p: r[0]["mujoco"] for p, r in rounds.items()}
    medians = {p: {c: statistics.median(r[c] for r in rs) for c in CASES}
               for p, rs in rounds.items()}
    rows = [f"| case (real-time factor, one core, median of {args.rounds}) | MuJoCo "
            f"{version[old]} | MuJoCo {version[new]} | new / old |", "|---|---:|---:|---:|"]
    rows += [f"| {c} | {medians[old][c]:.1f}x | {medians[new][c]:.1f}x | "
             f"{medians[new][c] / medians[old][c]:.2f} |" for c in CASES]
    payload = {"rounds": rounds, "medians": medians, "versions": version,
               "seconds": args.seconds}
    if args.run:
        runs = {p: _default_run(p) for p in (old, new)}
        payload["default_run"] = {version[p]: {"wall_s": w, "stages": r["stages"],
                                               "eval": r.get("eval")}
                                  for p, (w, r) in runs.items()}
        rows.append(f"| `python run.py` (wall s, one fresh run each) | {runs[old][0]:.0f} | "
                    f"{runs[new][0]:.0f} | {runs[old][0] / runs[new][0]:.2f} (speed-up) |")
    save("mujoco", payload, "\n".join(rows), args.tiny)


if __name__ == "__main__":
    main()
