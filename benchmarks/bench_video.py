"""An evaluation video's frame, by the scene's shadow-map size, side by side on one core.

A video frame (:func:`tactile_lfd.sim.video.video_frame`: the scene camera at 320x240,
its segmentation pass for the object's outline, both tactile frames beside it) is the
largest cost of an evaluation's video episodes with software OpenGL (``MUJOCO_GL=egl``
without a GPU). The shadow map is rendered with every lit frame; the scene's own size
(``pinch_grasp.xml``) is timed against ``--against`` (2048: the size before 2026-12-22),
each in its own environment of one process, interleaved over ``--rounds`` rounds of
``--frames`` frames. ``LP_NUM_THREADS=1`` (set here unless given) keeps Mesa's llvmpipe
on one thread, as in an evaluation whose workers fill the cores.

    python benchmarks/bench_video.py [--rounds 7] [--frames 10] [--against 2048] [--tiny]
"""

from __future__ import annotations

import argparse
import os
import statistics
import time

os.environ.setdefault("LP_NUM_THREADS", "1")
os.environ.setdefault("MUJOCO_GL", "egl")

import numpy as np  # noqa: E402
from common import parse, save  # noqa: E402

from tactile_lfd.config import compose  # noqa: E402
from tactile_lfd.sim import load  # noqa: E402
from tactile_lfd.sim.video import video_frame  # noqa: E402

TINY_ARGS = {"rounds": 1, "frames": 1}


def frame_ms(shadow_sizes: list[int], rounds: int, frames: int) -> dict[int, list[float]]:
    """Per shadow-map size, each round's mean milliseconds per video frame."""
    cfg = compose([])
    scenes = {}
    for size in shadow_sizes:
        env = load("pinch_grasp", seed=0, tactile=cfg.tactile, robot=cfg.robot)
        observation = env.reset().observation
        env.physics.model.vis.quality.shadowsize = size  # read when the GL context is made
        video_frame(env.physics, observation, 320, 240)  # the context, the first frame
        scenes[size] = (env.physics, observation)
    samples: dict[int, list[float]] = {size: [] for size in scenes}
    for _ in range(rounds):
        for size, (physics, observation) in scenes.items():
            start = time.perf_counter()
            for _ in range(frames):
                video_frame(physics, observation, 320, 240)
            samples[size].append(1e3 * (time.perf_counter() - start) / frames)
    return samples


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rounds", type=int, default=7, help="interleaved rounds")
    parser.add_argument("--frames", type=int, default=10, help="frames per round and size")
    parser.add_argument("--against", type=int, default=2048, help="the other shadow map size")
    args = parse(parser, TINY_ARGS)
    scene = int(load("pinch_grasp", seed=0).physics.model.vis.quality.shadowsize)
    samples = frame_ms([args.against, scene], args.rounds, args.frames)
    medians = {size: statistics.median(ms) for size, ms in samples.items()}
    lines = [
        f"A 320x240 video frame (scene, outline pass, tactile frames), LP_NUM_THREADS="
        f"{os.environ['LP_NUM_THREADS']}, median of {args.rounds} interleaved rounds of "
        f"{args.frames} frames",
        "",
        "| shadow map | ms per frame | rounds (ms) | speed-up |",
        "|---|---:|---|---:|",
    ]
    for size in samples:
        label = f"{size} (the scene's)" if size == scene else str(size)
        rounds = ", ".join(f"{ms:.1f}" for ms in samples[size])
        lines.append(f"| {label} | {medians[size]:.1f} | {rounds} | "
                     f"{medians[args.against] / medians[size]:.2f}x |")
    save("video", {"scene_shadowsize": scene, "against": args.against,
                   "ms_per_frame": {str(k): v for k, v in medians.items()},
                   "rounds_ms": {str(k): list(np.round(v, 2)) for k, v in samples.items()},
                   "lp_num_threads": os.environ["LP_NUM_THREADS"]},
         "\n".join(lines), args.tiny)


if __name__ == "__main__":
    main()
