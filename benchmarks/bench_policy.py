"""Benchmark of the policy's step on one thread at the quick and the paper scale: the plain
encoder path against the inference one, side by side, against the 16.7 ms of a 60 Hz frame.

Scales: ``quick`` (the default's 128x128 raw frames -> 64 px binary images) and ``paper``
(``experiment=paper``: the TacTip's 640x480 frames -> 256 px). Each is a freshly
initialised policy of the config (``cae`` encoder, tile fusion, conv_fcn head, chunks of
40 with temporal ensembling) on the real raw frames of ``--frames`` steps of a held
episode. Every step is run with both paths in turn (the order alternates), one thread:
``plain`` is ``encoder.encode(binary_input(images))`` (the policy's path
before ``InferenceEncoder``), ``inference`` the policy's
:class:`~tactile_lfd.models.cae.InferenceEncoder` (encoder half only, traced, frozen,
``optimize_for_inference``, ``inference_mode``). Parts, medians over ``--steps`` steps:
preprocessing (binarise + SSIM, the same for both), the encoder (both sensors' images in
one batch), fusion + head (+ decoding the chunk), the whole ``Policy.act`` (encoder,
fusion, head, ensemble) and the step (preprocessing + ``act``), each in wall time and in
the thread's CPU time (``time.thread_time``: on a shared machine, what the step costs a
core of its own). ``identical`` says whether
both paths gave the same latents, bit for bit, on every frame.
Writes ``benchmarks/results/policy.json`` and ``policy.md`` and prints the table.

    python benchmarks/bench_policy.py [--scales quick paper] [--steps 200]
        [--frames 30] [--tiny]
"""

from __future__ import annotations

import argparse
import os
import time
from collections.abc import Callable

os.environ.setdefault("MUJOCO_GL", "egl")

import numpy as np  # noqa: E402
import torch  # noqa: E402
from common import parse, save
from omegaconf import DictConfig  # noqa: E402

from tactile_lfd.config import compose  # noqa: E402
from tactile_lfd.models.policy import Policy  # noqa: E402
from tactile_lfd.sim import make_env  # noqa: E402
from tactile_lfd.tactile.features import TactileFeatures  # noqa: E402

FRAME_MS = 1000.0 / 60.0
SCALES = {"quick": ["experiment=quick"], "paper": ["experiment=paper", "trainer=cpu"]}
"""The overrides of each scale."""
PATHS = ("plain", "inference")
CLOCKS = ("wall", "cpu")
PARTS = ("preprocess", "encoder", "fusion_head", "act", "step")


def raw_frames(cfg: DictConfig, frames: int) -> list[dict[str, np.ndarray]]:
    """The raw observations of ``frames`` steps of an episode held at its start pose."""
    env = make_env(cfg, time_limit=frames / 60.0 + 1.0)
    time_step = env.reset()
    hold = time_step.observation["proprio"].copy()
    observations = []
    for _ in range(frames):
        observations.append({k: np.array(v) for k, v in time_step.observation.items()})
        time_step = env.step(hold)
    return observations


def timed(fn: Callable[[], object]) -> tuple[tuple[float, float], object]:
    """Milliseconds ``fn()`` took, wall and this thread's CPU time, and what it returned."""
    wall, cpu = time.perf_counter(), time.thread_time()
    out = fn()
    return (1000.0 * (time.perf_counter() - wall), 1000.0 * (time.thread_time() - cpu)), out


def one_step(
    policy: Policy, features: TactileFeatures, obs: dict[str, np.ndarray]
) -> tuple[list[tuple[float, float]], torch.Tensor]:
    """``(wall, CPU)`` milliseconds of each of :data:`PARTS` for one step; its latents."""
    pre, (images, ssim) = timed(lambda: features(obs["tactile_left"], obs["tactile_right"]))
    enc, latents = timed(lambda: policy.inference_encoder(torch.as_tensor(images)[:, None]))
    proprio = torch.as_tensor(obs["proprio"], dtype=torch.float32)[None]
    ssim_t = torch.as_tensor(ssim, dtype=torch.float32)[None]
    with torch.no_grad():
        head, _ = timed(
            lambda: policy.net.decode(policy.net(latents[None], ssim_t, proprio), proprio)
        )
    act, _ = timed(lambda: policy.act(images[0], images[1], ssim, obs["proprio"]))
    step = (pre[0] + act[0], pre[1] + act[1])
    return [pre, enc, head, act, step], latents


def scale_case(overrides: list[str], steps: int, frames: int) -> dict:
    """Per-part medians of both paths at one scale, and whether their latents are equal."""
    cfg = compose(overrides)
    torch.manual_seed(0)
    policy = Policy.from_config(cfg)
    observations = raw_frames(cfg, frames)
    features = TactileFeatures.from_config(cfg.preprocess)
    features.reset()
    policy.reset()
    ms = {c: {p: {part: [] for part in PARTS} for p in PATHS} for c in CLOCKS}
    identical = True
    for step in range(steps + 1):  # the first step builds the frozen graph: not counted
        latents = {}
        for path in PATHS[:: 1 if step % 2 else -1]:
            policy.inference_encoder.frozen = path == "inference"
            times, latents[path] = one_step(policy, features, observations[step % frames])
            for part, clocks in zip(PARTS, times, strict=True):
                for clock, value in zip(CLOCKS, clocks, strict=True):
                    ms[clock][path][part] += [value] if step else []
        identical &= torch.equal(latents["plain"], latents["inference"])
    policy.inference_encoder.frozen = True
    return {
        "raw_frame": f"{cfg.tactile.width}x{cfg.tactile.height}",
        "image_size": cfg.preprocess.image_size,
        "steps": steps,
        "identical": identical,
        **{
            f"median_{clock}_ms": {
                p: {part: float(np.median(v)) for part, v in ms[clock][p].items()} for p in PATHS
            }
            for clock in CLOCKS
        },
    }


def markdown(result: dict) -> str:
    lines = [
        f"Policy step, one thread, medians of {result['steps']} steps (budget {FRAME_MS:.1f} ms "
        f"at 60 Hz; 1-min load average {result['load_average'][0]:.1f} -> "
        f"{result['load_average'][1]:.1f}). Wall time, and the thread's CPU time (what the "
        "step costs a core of its own, on a loaded machine too)",
        "",
        "| scale | part | plain | inference | speed-up | plain, CPU | inference, CPU | "
        "speed-up, CPU | inference CPU, share of a 60 Hz frame |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for scale, case in result["scales"].items():
        name = f"{scale} ({case['raw_frame']} -> {case['image_size']} px)"
        for part in PARTS:
            plain, fast = (case["median_wall_ms"][p][part] for p in PATHS)
            plain_cpu, fast_cpu = (case["median_cpu_ms"][p][part] for p in PATHS)
            lines.append(
                f"| {name} | {part} | {plain:.2f} ms | {fast:.2f} ms | {plain / fast:.2f}x | "
                f"{plain_cpu:.2f} ms | {fast_cpu:.2f} ms | {plain_cpu / fast_cpu:.2f}x | "
                f"{fast_cpu / FRAME_MS:.0%} |"
            )
        lines.append(f"| {name} | latents identical | {case['identical']} | | | | | | |")
    return "\n".join(lines) + "\n"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scales", nargs="+", choices=list(SCALES), default=list(SCALES))
    parser.add_argument("--steps", type=int, default=200)
    parser.add_argument("--frames", type=int, default=30)
    args = parse(parser, {"scales": ["quick"], "steps": 3, "frames": 2})
    torch.set_num_threads(1)
    load_before = os.getloadavg()[0]
    result = {
        "threads": torch.get_num_threads(),
        "torch": torch.__version__,
        "scales": {s: scale_case(SCALES[s], args.steps, args.frames) for s in args.scales},
    }
    result["steps"] = args.steps
    result["load_average"] = [load_before, os.getloadavg()[0]]
    save("policy", result, markdown(result), args.tiny)


if __name__ == "__main__":
    main()
