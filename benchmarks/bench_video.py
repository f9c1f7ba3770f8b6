"""An evaluation video's frame, by the scene's render settings, side by side on one core.

A video frame (:func:`tactile_lfd.sim.video.video_frame`: the scene camera at 320x240,
its segmentation pass for the object's outline, both tactile frames beside it) is the
largest cost of an evaluation's video episodes with software OpenGL (``MUJOCO_GL=egl``
without a GPU). Each variant below is one way of rendering it, each in its own environment
of one process, interleaved over ``--rounds`` rounds of ``--frames`` frames:

- the scene's visual quality (``shadowsize``: the light's shadow map, rendered with every
  lit frame; ``numslices`` / ``numstacks``: how finely spheres, cylinders and capsules are
  tessellated, which every render pass transforms), set before the GL context is made;
- a camera per image (``dm_control``'s ``Physics.render``, which allocates a new
  ``mjvScene`` per call, as the frames were made before 2026-12-24) or the kept camera of
  :meth:`tactile_lfd.sim.physics.Physics.camera`.

The last variant is the scene as it is (``pinch_grasp.xml``). ``LP_NUM_THREADS=1`` (set
here unless given) keeps Mesa's llvmpipe on one thread, as in an evaluation whose workers
fill the cores.

    python benchmarks/bench_video.py [--rounds 9] [--frames 20] [--tiny]
"""

from __future__ import annotations

import argparse
import os
import statistics
import time
from dataclasses import dataclass

os.environ.setdefault("LP_NUM_THREADS", "1")
os.environ.setdefault("MUJOCO_GL", "egl")

import numpy as np  # noqa: E402
from common import parse, save  # noqa: E402
from dm_control import mujoco  # noqa: E402

from tactile_lfd.config import compose  # noqa: E402
from tactile_lfd.sim import load  # noqa: E402
from tactile_lfd.sim.video import video_frame  # noqa: E402

TINY_ARGS = {"rounds": 1, "frames": 1}


@dataclass(frozen=True)
class Variant:
    """One way of rendering a video frame.

    Attributes:
        label: Its row's name.
        quality: ``model.vis.quality`` settings (``None``: the scene's own).
        kept_camera: The kept camera (``False``: a new one per image, as before 2026-12-24).
    """

    label: str
    quality: dict[str, int] | None
    kept_camera: bool


BEFORE = {"shadowsize": 2048, "numslices": 28, "numstacks": 16}
"""The scene's visual quality before 2026-12-22 (MuJoCo's default tessellation)."""
VARIANTS = (
    Variant("before 2026-12-22: shadow map 2048, 28 slices x 16 stacks, a camera per image",
            BEFORE, False),
    Variant("2026-12-22: shadow map 1024", {**BEFORE, "shadowsize": 1024}, False),
    Variant("+ the kept camera", {**BEFORE, "shadowsize": 1024}, True),
    Variant("+ 16 slices x 8 stacks", {"shadowsize": 1024, "numslices": 16, "numstacks": 8},
            True),
    Variant("+ shadow map 512 (the scene's)", None, True),
)


def _new_camera_per_image(physics: mujoco.Physics) -> None:
    """Make ``physics.camera`` build a new camera at every call (``Physics.render``'s way)."""
    physics.camera = lambda name, width, height: mujoco.Camera(
        physics, height=height, width=width, camera_id=name)


def frame_ms(rounds: int, frames: int) -> dict[str, list[float]]:
    """Per variant (its label), each round's mean milliseconds per video frame."""
    cfg = compose([])
    scenes = {}
    for variant in VARIANTS:
        env = load("pinch_grasp", seed=0, tactile=cfg.tactile, robot=cfg.robot)
        observation = env.reset().observation
        for key, value in (variant.quality or {}).items():
            setattr(env.physics.model.vis.quality, key, value)  # read when the context is made
        if not variant.kept_camera:
            _new_camera_per_image(env.physics)
        video_frame(env.physics, observation, 320, 240)  # the context, the first frame
        scenes[variant.label] = (env.physics, observation)
    samples: dict[str, list[float]] = {label: [] for label in scenes}
    for _ in range(rounds):
        for label, (physics, observation) in scenes.items():
            start = time.perf_counter()
            for _ in range(frames):
                video_frame(physics, observation, 320, 240)
            samples[label].append(1e3 * (time.perf_counter() - start) / frames)
    return samples


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rounds", type=int, default=9, help="interleaved rounds")
    parser.add_argument("--frames", type=int, default=20, help="frames per round and variant")
    args = parse(parser, TINY_ARGS)
    quality = load("pinch_grasp", seed=0).physics.model.vis.quality
    scene = {key: int(getattr(quality, key)) for key in BEFORE}
    samples = frame_ms(args.rounds, args.frames)
    medians = {label: statistics.median(ms) for label, ms in samples.items()}
    first = medians[VARIANTS[0].label]
    lines = [
        f"A 320x240 video frame (scene, outline pass, tactile frames), LP_NUM_THREADS="
        f"{os.environ['LP_NUM_THREADS']}, median of {args.rounds} interleaved rounds of "
        f"{args.frames} frames; the scene's quality now: "
        + ", ".join(f"{key} {value}" for key, value in scene.items()),
        "",
        "| render | ms per frame | rounds (ms) | speed-up |",
        "|---|---:|---|---:|",
    ]
    for label, ms in samples.items():
        rounds = ", ".join(f"{value:.1f}" for value in ms)
        lines.append(f"| {label} | {medians[label]:.1f} | {rounds} | "
                     f"{first / medians[label]:.2f}x |")
    save("video", {"scene_quality": scene, "ms_per_frame": medians,
                   "rounds_ms": {label: list(np.round(ms, 2)) for label, ms in samples.items()},
                   "lp_num_threads": os.environ["LP_NUM_THREADS"]},
         "\n".join(lines), args.tiny)


if __name__ == "__main__":
    main()
