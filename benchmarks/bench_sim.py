"""Simulation speed of the pinch-grasp task: simulated seconds per wall-clock second.

Runs the open-loop roll-and-lift (contacts on both tips most of the time) on one core with
both TacTips rendering a frame per control step (60 Hz) at 640x480 (the default) and at
128x128, and with tactile rendering off (physics, task logic and taxel reads); the best of
``--repeats`` runs counts (the machine is shared). Writes ``benchmarks/results/sim.json`` and
prints a Markdown table.

    python benchmarks/bench_sim.py [--seconds 5] [--repeats 3] [--tiny]
"""

from __future__ import annotations

import argparse
import os
import time

for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ[_var] = "1"

import cv2  # noqa: E402
import mujoco  # noqa: E402
from common import parse, save  # noqa: E402

from tactile_lfd import sim  # noqa: E402
from tactile_lfd.sim import open_loop  # noqa: E402

CASES = {
    "physics only (no tactile frames)": {"render_tactile": False},
    "tactile 128x128 x2 at 60 Hz": {"tactile": {"width": 128, "height": 128}},
    "tactile 640x480 x2 at 60 Hz": {"tactile": {"width": 640, "height": 480}},
}


def measure(kwargs: dict, seconds: float) -> float:
    """Simulated seconds per wall second over ``seconds`` of simulated time."""
    # an endless hold: the episode runs to the time limit instead of ending in success
    env = sim.load("pinch_grasp", seed=0, time_limit=seconds, hold_duration=1e9, **kwargs)
    env.reset()  # builds the renderers' caches outside the timing
    start = time.perf_counter()
    open_loop.run(env)
    wall = time.perf_counter() - start
    return env.physics.data.time / wall


def main() -> None:
    """Run every case and report."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seconds", type=float, default=5.0, help="simulated seconds per run")
    parser.add_argument("--repeats", type=int, default=3, help="runs per case (best counts)")
    args = parse(parser, {"seconds": 0.1, "repeats": 1})
    cv2.setNumThreads(1)  # with the BLAS variables above: one thread, so one core
    speeds = {
        name: max(measure(kwargs, args.seconds) for _ in range(args.repeats))
        for name, kwargs in CASES.items()
    }
    physics = speeds["physics only (no tactile frames)"]
    payload = {
        "unit": "simulated seconds per wall second (real-time factor), one core",
        "simulated_seconds": args.seconds,
        "repeats": args.repeats,
        "target": 10.0,
        "physics_rate_hz": 960,
        "control_rate_hz": 60,
        "cases": {
            name: {"real_time_factor": s, "vs_physics_only": s / physics}
            for name, s in speeds.items()
        },
        "machine": {"mujoco": mujoco.__version__},
    }
    table = ["| case | real-time factor | vs physics only |", "|---|---:|---:|"]
    table += [f"| {name} | {case['real_time_factor']:.1f}x | {case['vs_physics_only']:.2f} |"
              for name, case in payload["cases"].items()]
    save("sim", payload, "\n".join(table), args.tiny)


if __name__ == "__main__":
    main()
