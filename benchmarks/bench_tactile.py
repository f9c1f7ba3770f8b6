"""Benchmark of the simulated TacTip on one CPU core.

Measures the renderer (256x256 and 640x480 raw frames), the paper's preprocessing to
256x256, and the per-step cost of the binding and the elastomer on a real MuJoCo press.
Reports medians over repeats; writes ``benchmarks/results/tactile.json`` and prints a
Markdown table.

    python benchmarks/bench_tactile.py [--repeats 7] [--tiny]
"""

from __future__ import annotations

import argparse
import os
import statistics
import time
from collections.abc import Callable
from dataclasses import replace

import cv2
import mujoco
import numpy as np
from common import parse, save, value_table

from tactile_lfd.tactile import TactilePreprocessor, TacTip, press_rig
from tactile_lfd.tactile.schema import TactipConfig

PAPER_PREPROCESS = {"size": 256, "threshold": 128, "mask_radius": 0.95, "median_kernel": 5}


def seconds_per_call(fn: Callable[[], object], calls: int, repeats: int) -> float:
    """Median over ``repeats`` of the mean wall time of ``calls`` calls of ``fn``."""
    fn()  # warm-up
    samples = []
    for _ in range(repeats):
        start = time.perf_counter()
        for _ in range(calls):
            fn()
        samples.append((time.perf_counter() - start) / calls)
    return statistics.median(samples)


def pressed_sensor(width: int, height: int) -> tuple[TacTip, press_rig.PressRig]:
    """A sensor with the given camera, pressed 2 mm into a plate, tilted 20 degrees."""
    cfg = replace(TactipConfig(), width=width, height=height)
    rig = press_rig.PressRig(cfg, press_rig.plate(), "b_")
    rig.press(0.002, press_rig.tilted(20.0, 30.0))
    return TacTip(cfg, "b_"), rig


def run(repeats: int) -> dict[str, float]:
    """Every measurement, keyed by name, on one core."""
    os.sched_setaffinity(0, {min(os.sched_getaffinity(0))})  # threads of BLAS included
    cv2.setNumThreads(1)
    results: dict[str, float] = {}
    for width, height in ((256, 256), (640, 480)):
        tactip, rig = pressed_sensor(width, height)
        moved = tactip.displacement(tactip.read(rig.model, rig.data))
        secs = seconds_per_call(lambda t=tactip, m=moved: t.renderer.render(m), 500, repeats)
        results[f"render_{width}x{height}_fps"] = 1.0 / secs
        frame = tactip.renderer.render(moved)
        preprocess = TactilePreprocessor(**PAPER_PREPROCESS)
        secs = seconds_per_call(lambda p=preprocess, f=frame: p(f), 500, repeats)
        results[f"preprocess_{width}x{height}_to_256_fps"] = 1.0 / secs

    tactip, rig = pressed_sensor(640, 480)
    state = tactip.read(rig.model, rig.data)
    results["read_us"] = 1e6 * seconds_per_call(
        lambda: tactip.read(rig.model, rig.data), 2000, repeats
    )
    results["displacement_us"] = 1e6 * seconds_per_call(
        lambda: tactip.displacement(state), 2000, repeats
    )
    results["mj_step_us"] = 1e6 * seconds_per_call(
        lambda: mujoco.mj_step(rig.model, rig.data), 2000, repeats
    )
    results["sensor_step_640x480_us"] = 1e6 * seconds_per_call(
        lambda: tactip.render(tactip.read(rig.model, rig.data)), 500, repeats
    )
    return results


ROWS = (
    ("render_256x256_fps", "Render raw frame 256x256", "frames/s"),
    ("render_640x480_fps", "Render raw frame 640x480", "frames/s"),
    ("preprocess_256x256_to_256_fps", "Preprocess 256x256 raw -> 256x256 binary", "frames/s"),
    ("preprocess_640x480_to_256_fps", "Preprocess 640x480 raw -> 256x256 binary", "frames/s"),
    ("read_us", "Binding: read taxel state (330 depths + contact forces)", "us"),
    ("displacement_us", "Elastomer: taxel state -> pin displacement", "us"),
    ("sensor_step_640x480_us", "read + elastomer + render 640x480 (one sensor, one frame)", "us"),
    ("mj_step_us", "for scale: one mj_step of the press rig", "us"),
)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=7)
    args = parse(parser, {"repeats": 1})
    results = run(args.repeats)
    record = {
        "results": results,
        "repeats": args.repeats,
        "machine": {"opencv": cv2.__version__, "numpy": np.__version__,
                    "mujoco": mujoco.__version__},
    }
    save("tactile", record, value_table(ROWS, results), args.tiny)


if __name__ == "__main__":
    main()
