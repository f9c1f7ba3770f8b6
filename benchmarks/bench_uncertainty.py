"""Cost of ``task.uncertainty`` per environment step: the rig against the nominal task.

Plays the open-loop roll-and-lift (contacts most of the time) for ``--seconds`` of
simulated time on one core, physics only (no tactile frames, where an overhead shows most)
and with both 64x64 frames, alternating ``none``, the rig's code path with every range
1e-9 (the same physics: the cost of sampling and transforming alone) and ``rig`` (other
physics: the open-loop plan meets a moved desk and object) ``--repeats`` times; the best
run counts (the machine is shared). Writes ``benchmarks/results/uncertainty.json``.

    python benchmarks/bench_uncertainty.py [--seconds 5] [--repeats 5] [--tiny]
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
from tactile_lfd.sim.uncertainty_schema import UncertaintyConfig  # noqa: E402

RIG = UncertaintyConfig(
    name="rig", table_height=0.003, table_tilt_deg=0.5, arm_position=0.002,
    arm_angle_deg=0.2, tip_mount=0.0005, object_diameter=0.03, object_mass=0.2,
    object_friction=0.1, table_friction=0.2,
)
"""``conf/task/uncertainty/rig.yaml``'s ranges."""
TINY = UncertaintyConfig(
    name="tiny", table_height=1e-9, table_tilt_deg=1e-9, arm_position=1e-9,
    arm_angle_deg=1e-9, tip_mount=1e-9, object_diameter=1e-9, object_mass=1e-9,
    object_friction=1e-9, table_friction=1e-9,
)
"""Every component drawn, each too small to change the physics: the code's own cost."""
SETTINGS = {"none": None, "rig code path (tiny ranges)": TINY, "rig": RIG}
CASES = {"physics only": {"render_tactile": False},
         "tactile 64x64 x2": {"tactile": {"width": 64, "height": 64}}}


def measure(kwargs: dict, uncertainty: UncertaintyConfig | None, seconds: float) -> float:
    """Wall seconds per control step over ``seconds`` of simulated time."""
    env = sim.load("pinch_grasp", seed=0, time_limit=seconds, hold_duration=1e9,
                   uncertainty=uncertainty, **kwargs)
    env.reset()
    steps = [0]
    start = time.perf_counter()
    open_loop.run(env, on_step=lambda _: steps.__setitem__(0, steps[0] + 1))
    return (time.perf_counter() - start) / steps[0]


def main() -> None:
    """Run both cases for both settings and report."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seconds", type=float, default=5.0)
    parser.add_argument("--repeats", type=int, default=5)
    args = parse(parser, {"seconds": 0.1, "repeats": 1})
    cv2.setNumThreads(1)
    cases = {}
    for name, kwargs in CASES.items():
        best = dict.fromkeys(SETTINGS, float("inf"))
        for _ in range(args.repeats):
            for setting, uncertainty in SETTINGS.items():
                best[setting] = min(best[setting], measure(kwargs, uncertainty, args.seconds))
        cases[name] = {
            **{f"{setting} (ms/step)": t * 1e3 for setting, t in best.items()},
            **{f"{setting} vs none": t / best["none"] - 1.0
               for setting, t in best.items() if setting != "none"},
        }
    payload = {"unit": "wall milliseconds per control step (16 physics steps), one core",
               "simulated_seconds": args.seconds, "repeats": args.repeats, "cases": cases,
               "machine": {"mujoco": mujoco.__version__}}
    names = list(SETTINGS)
    table = ["| case | " + " | ".join(f"{n} (ms/step)" for n in names) + " | code path vs none "
             "| rig vs none |", "|---" * (len(names) + 3) + "|"]
    for case_name, c in cases.items():
        times = " | ".join(f"{c[f'{n} (ms/step)']:.3f}" for n in names)
        table.append(f"| {case_name} | {times} | {100 * c[f'{names[1]} vs none']:+.1f} % | "
                     f"{100 * c['rig vs none']:+.1f} % |")
    save("uncertainty", payload, "\n".join(table), args.tiny)


if __name__ == "__main__":
    main()
