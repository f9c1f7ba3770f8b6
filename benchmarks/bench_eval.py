"""Benchmark of closed-loop evaluation: episodes per minute with 1 and 2 workers, and the
policy's per-step latency against the 16.7 ms of a 60 Hz tactile frame.

The policy is a freshly initialised one of the default config (``cae`` encoder, tile
fusion, conv_fcn head, binary images from the default raw frames) whose action
normaliser is set to the robot's home pose, so that it holds still and every episode runs
to the time limit (an untrained policy otherwise crashes the tips into the desk within a
few steps). Throughput: ``--episodes`` episodes of ``initial_pose`` of ``--time-limit``
seconds each, no videos (the 1-min load average before and after is recorded: on a
shared machine other processes take cores from the workers); ``wall`` includes the
workers' start (imports, policy build), ``steady`` counts the episodes' own time only.
Latency: one thread, ``--steps`` steps of real observations (the raw frames of a held
episode): preprocessing (binarise + SSIM), the policy (encode both images, fuse, head)
and their sum.
Writes ``benchmarks/results/eval.json`` and ``eval.md`` and prints the table.

    python benchmarks/bench_eval.py [--episodes 4] [--time-limit 2] [--steps 200] [--tiny]
"""

from __future__ import annotations

import argparse
import json
import os
import tempfile
import time
from pathlib import Path

os.environ.setdefault("MUJOCO_GL", "egl")

import numpy as np  # noqa: E402
import torch  # noqa: E402
from common import parse, save
from omegaconf import DictConfig  # noqa: E402

from tactile_lfd.config import compose  # noqa: E402
from tactile_lfd.evaluation.runner import evaluate  # noqa: E402
from tactile_lfd.models.policy import Policy  # noqa: E402
from tactile_lfd.sim import make_env  # noqa: E402
from tactile_lfd.tactile.features import TactileFeatures  # noqa: E402

FRAME_MS = 1000.0 / 60.0


def holding_policy(cfg: DictConfig) -> Policy:
    """A fresh policy whose outputs stay within a few micrometres of the home pose."""
    torch.manual_seed(0)
    policy = Policy.from_config(cfg)
    policy.net.action_norm.mean.copy_(torch.tensor(list(cfg.robot.home_pose)))
    policy.net.action_norm.std.fill_(1e-6)
    return policy


def throughput(cfg: DictConfig, policy: Policy, workers: int, episodes: int) -> dict:
    """Episodes per minute of ``evaluate`` with ``workers`` processes."""
    cfg.eval.workers, cfg.eval.episodes = workers, episodes
    with tempfile.TemporaryDirectory() as run_dir:
        start = time.perf_counter()
        entry = evaluate(cfg, policy, run_dir)["initial_pose"]
        wall = time.perf_counter() - start
        records = json.loads((Path(run_dir) / "eval" / "episodes.json").read_text())
    busy = sum(r["seconds"] for r in records)
    steps = sum(r["steps"] for r in records)
    return {
        "workers": workers,
        "episodes": entry["episodes"],
        "steps": steps,
        "wall_s": wall,
        "episodes_per_min_wall": 60.0 * episodes / wall,
        "episodes_per_min_steady": 60.0 * episodes * workers / busy,
        "ms_per_step_in_episode": 1000.0 * busy / steps,
        "outcomes": entry["failures"],
    }


def latency(cfg: DictConfig, policy: Policy, steps: int) -> dict:
    """Per-step milliseconds of preprocessing and the policy, one thread."""
    torch.set_num_threads(1)
    env = make_env(cfg, time_limit=steps / 60.0 + 1.0)
    time_step = env.reset()
    home = time_step.observation["proprio"].copy()
    features = TactileFeatures.from_config(cfg.preprocess)
    features.reset()
    policy.reset()
    timings = {"preprocess": [], "policy": []}
    for _ in range(steps):
        obs = time_step.observation
        t0 = time.perf_counter()
        images, ssim = features(obs["tactile_left"], obs["tactile_right"])
        t1 = time.perf_counter()
        policy.act(images[0], images[1], ssim, obs["proprio"])
        t2 = time.perf_counter()
        timings["preprocess"].append(t1 - t0)
        timings["policy"].append(t2 - t1)
        time_step = env.step(home)
    timings["total"] = list(np.add(timings["preprocess"], timings["policy"]))
    return {
        name: {"mean_ms": 1000 * float(np.mean(v)), "median_ms": 1000 * float(np.median(v)),
               "p95_ms": 1000 * float(np.percentile(v, 95))}
        for name, v in timings.items()
    }


def markdown(result: dict) -> str:
    lines = [
        f"Evaluation benchmark ({result['episode_seconds']} s episodes, "
        f"{result['raw_frame']} raw frames, "
        f"{result['image_size']} px images; 1-min load average "
        f"{result['load_average'][0]:.1f} -> {result['load_average'][1]:.1f})",
        "",
        "| workers | episodes | wall | episodes/min (wall) | episodes/min (steady) | "
        "ms/step in episode | speed-up (steady) |",
        "|---|---|---|---|---|---|---|",
    ]
    base = result["throughput"][0]["episodes_per_min_steady"]
    for row in result["throughput"]:
        lines.append(
            f"| {row['workers']} | {row['episodes']} | {row['wall_s']:.1f} s | "
            f"{row['episodes_per_min_wall']:.1f} | {row['episodes_per_min_steady']:.1f} | "
            f"{row['ms_per_step_in_episode']:.1f} | "
            f"{row['episodes_per_min_steady'] / base:.2f}x |"
        )
    lines += ["", f"Per-step latency, one thread (budget {FRAME_MS:.1f} ms at 60 Hz)", "",
              "| part | mean | median | p95 | share of a 60 Hz frame |", "|---|---|---|---|---|"]
    for name, row in result["latency"].items():
        lines.append(f"| {name} | {row['mean_ms']:.2f} ms | {row['median_ms']:.2f} ms | "
                     f"{row['p95_ms']:.2f} ms | {row['mean_ms'] / FRAME_MS:.0%} |")
    return "\n".join(lines) + "\n"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--episodes", type=int, default=12)
    parser.add_argument("--time-limit", type=float, default=2.0)
    parser.add_argument("--steps", type=int, default=200)
    args = parse(parser, {"episodes": 2, "time_limit": 0.2, "steps": 3})
    cfg = compose([
        "eval.protocols=[initial_pose]", f"eval.time_limit={args.time_limit}",
        "eval.video.per_protocol=0", "eval.progress=false"])
    policy = holding_policy(cfg)
    load_before = os.getloadavg()[0]
    result = {
        "episode_seconds": args.time_limit,
        "image_size": cfg.preprocess.image_size,
        "raw_frame": f"{cfg.tactile.width}x{cfg.tactile.height}",
        "latency": latency(cfg, policy, args.steps),
        "throughput": [throughput(cfg, policy, w, args.episodes) for w in (1, 2)],
    }
    result["load_average"] = [load_before, os.getloadavg()[0]]
    save("eval", result, markdown(result), args.tiny)


if __name__ == "__main__":
    main()
