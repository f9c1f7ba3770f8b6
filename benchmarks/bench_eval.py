"""Benchmark of closed-loop evaluation: the policy encoding every tactile image (the old path,
``eval.keep_latents=false``) against keeping the latents of unchanged images (the default),
side by side, and where an episode's step goes.

Policy: ``--policy PATH`` (a trained ``bc/policy.pt``: it reaches, grasps and lifts, so
its images change as in a real evaluation) or, by default, a freshly initialised one of the
default config whose action normaliser is set to the robot's home pose, so that it holds
still and every episode runs to the time limit (an untrained policy otherwise crashes the
tips into the desk within a few steps); holding still, its tips touch nothing and every
image after the first is kept: the new path's best case.

Throughput: ``--episodes`` episodes of each of ``--protocols`` of ``--time-limit`` seconds
(``task``: the protocols' own, 15 s, re-grasp 20 s), no videos, with 1 and 2 workers, both
paths interleaved (old, new per worker count, ``--rounds`` times; the medians); ``wall``
includes the workers' start (imports, policy build); the two paths' episode records
(outcome, steps, simulated time) are compared: ``same episodes`` says whether all agree.
``CPU``: CPU seconds of this process and its workers (on a machine other jobs load, the
wall time swings with their load; the CPU time much less).

Per-step split (one thread): one episode of the scripted expert (it grasps: the tips touch
and the images change), ``--steps`` control steps: the env's step (physics and both tactile
frames), preprocessing (binarise + SSIM) and the policy on the same observations: encoding
every image (old), keeping unchanged images' latents (new), and ``act_batch`` of four
episodes at once (lock-step batching), per episode; the three take turns at every step,
``max(--rounds, 3)`` passes.
Writes ``benchmarks/results/eval.json`` and ``eval.md`` and prints the table.

    python benchmarks/bench_eval.py [--policy PATH] [--protocols initial_pose]
        [--episodes 12] [--time-limit 2] [--rounds 1] [--steps 600] [--tiny]
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import tempfile
import time
from pathlib import Path

os.environ.setdefault("MUJOCO_GL", "egl")

import numpy as np  # noqa: E402
import torch  # noqa: E402
from common import parse, save
from omegaconf import DictConfig  # noqa: E402

from tactile_lfd.config import compose  # noqa: E402
from tactile_lfd.demos.base import without_privileged  # noqa: E402
from tactile_lfd.evaluation.agents import expert_agent  # noqa: E402
from tactile_lfd.evaluation.runner import evaluate  # noqa: E402
from tactile_lfd.models.policy import Policy  # noqa: E402
from tactile_lfd.sim import make_env  # noqa: E402
from tactile_lfd.tactile.features import TactileFeatures  # noqa: E402

FRAME_MS = 1000.0 / 60.0
PATHS = {"old": False, "new": True}
"""The two paths by ``eval.keep_latents``."""
BATCH = 4
"""Episodes of the lock-step case."""


def holding_policy(cfg: DictConfig) -> Policy:
    """A fresh policy whose outputs stay within a few micrometres of the home pose."""
    torch.manual_seed(0)
    policy = Policy.from_config(cfg)
    policy.net.action_norm.mean.copy_(torch.tensor(list(cfg.robot.home_pose)))
    policy.net.action_norm.std.fill_(1e-6)
    return policy


def cpu_seconds() -> float:
    """CPU seconds of this process and of its ended children (a pool's workers)."""
    own, children = (
        resource.getrusage(resource.RUSAGE_SELF),
        resource.getrusage(resource.RUSAGE_CHILDREN),
    )
    return own.ru_utime + own.ru_stime + children.ru_utime + children.ru_stime


def evaluation(cfg: DictConfig, policy: Policy, workers: int, keep: bool) -> dict:
    """One ``evaluate`` of ``cfg``'s episodes with ``workers`` processes; its figures."""
    cfg.eval.workers, cfg.eval.keep_latents = workers, keep
    with tempfile.TemporaryDirectory() as run_dir:
        start, cpu = time.perf_counter(), cpu_seconds()
        entries = evaluate(cfg, policy, run_dir)
        wall, cpu = time.perf_counter() - start, cpu_seconds() - cpu
        records = json.loads((Path(run_dir) / "eval" / "episodes.json").read_text())
    return {
        "wall_s": wall,
        "cpu_s": cpu,
        "busy_s": sum(r["seconds"] for r in records),
        "steps": sum(r["steps"] for r in records),
        "episodes": [
            [r["protocol"], r["index"], r["outcome"], r["steps"], r["sim_time"]] for r in records
        ],
        "successes": {p: e["successes"] for p, e in entries.items()},
    }


def throughput(cfg: DictConfig, policy: Policy, rounds: int) -> list[dict]:
    """Both paths at 1 and 2 workers, interleaved; a row per worker count and path."""
    runs: dict[tuple[int, str], list[dict]] = {}
    for _ in range(rounds):
        for workers in (1, 2):
            for path, keep in PATHS.items():
                runs.setdefault((workers, path), []).append(evaluation(cfg, policy, workers, keep))
    reference = runs[1, "old"][0]["episodes"]
    rows = []
    for (workers, path), done in runs.items():
        wall = float(np.median([d["wall_s"] for d in done]))
        episodes = len(done[0]["episodes"])
        rows.append(
            {
                "workers": workers,
                "path": path,
                "episodes": episodes,
                "steps": done[0]["steps"],
                "wall_s": wall,
                "walls_s": [d["wall_s"] for d in done],
                "cpu_s": float(np.median([d["cpu_s"] for d in done])),
                "episodes_per_min_wall": 60.0 * episodes / wall,
                "ms_per_step_in_episode": float(
                    np.median([1000.0 * d["busy_s"] / d["steps"] for d in done])
                ),
                "successes": done[0]["successes"],
                "same_episodes": all(d["episodes"] == reference for d in done),
            }
        )
    return rows


def expert_stream(cfg: DictConfig, steps: int) -> tuple[list, list[float]]:
    """The policy's inputs along one expert episode, and its env steps' seconds."""
    env = make_env(cfg, time_limit=steps / 60.0)
    time_step = env.reset()
    expert = expert_agent(cfg)
    expert.reset(time_step.observation, cfg.eval.seed)
    features = TactileFeatures.from_config(cfg.preprocess)
    features.reset()
    stream, env_s, preprocess_s = [], [], []
    while not time_step.last():
        obs = time_step.observation
        t0 = time.perf_counter()
        images, ssim = features(obs["tactile_left"], obs["tactile_right"])
        t1 = time.perf_counter()
        stream.append((images, ssim, obs["proprio"].copy()))
        action = expert.act(without_privileged(obs))
        t2 = time.perf_counter()
        time_step = env.step(action)
        env_s.append(time.perf_counter() - t2)
        preprocess_s.append(t1 - t0)
    return stream, env_s, preprocess_s


CASES = {
    "policy, old (every image encoded)": (False, 1),
    "policy, new (unchanged images kept)": (True, 1),
    f"policy, new, {BATCH} episodes in one act_batch (per episode)": (True, BATCH),
}
"""The policy's cases of the split: ``eval.keep_latents`` and the episodes per call."""


def policy_seconds(policy: Policy, stream: list, rounds: int) -> dict[str, list[float]]:
    """Seconds per episode of each step of each of :data:`CASES` along ``stream``.

    The cases take turns at every step (each with its own episodes' memories), so that a
    change of the machine's load falls on all of them alike.
    """
    seconds: dict[str, list[float]] = {name: [] for name in CASES}
    for _ in range(rounds):
        memories = {name: [policy.memory() for _ in range(n)] for name, (_, n) in CASES.items()}
        for images, ssim, proprio in stream:
            for name, (keep, n) in CASES.items():
                batch = [np.repeat(x[None], n, axis=0) for x in (images, ssim, proprio)]
                policy.keep_latents = keep
                t0 = time.perf_counter()
                policy.act_batch(*batch, memories[name])
                seconds[name].append((time.perf_counter() - t0) / n)
    return seconds


def split(cfg: DictConfig, policy: Policy, steps: int, rounds: int) -> dict:
    """Per-step milliseconds of an expert episode's parts, one thread."""
    previous = torch.get_num_threads()
    torch.set_num_threads(1)
    stream, env_s, preprocess_s = expert_stream(cfg, steps)
    timings = {
        "env step": env_s,
        "preprocess": preprocess_s,
        **policy_seconds(policy, stream, max(rounds, 3)),
    }
    torch.set_num_threads(previous)
    images = np.stack([s[0] for s in stream])
    kept = float((images[1:] == images[:-1]).all(axis=(2, 3)).mean()) if len(stream) > 1 else 0.0
    return {
        "steps": len(stream),
        "kept_image_fraction": kept,
        "parts": {
            name: {"mean_ms": 1000 * float(np.mean(v)), "median_ms": 1000 * float(np.median(v))}
            for name, v in timings.items()
        },
    }


def markdown(result: dict) -> str:
    load = result["load_average"]
    lines = [
        f"Evaluation benchmark ({result['policy']}; {result['protocols']}, "
        f"{result['episode_seconds']} episodes, {result['raw_frame']} raw frames, "
        f"{result['image_size']} px images; 1-min load average {load[0]:.1f} -> {load[1]:.1f})",
        "",
        "| workers | path | episodes | steps | wall | episodes/min (wall) | ms/step in episode | "
        "speed-up (wall, new/old) | CPU | speed-up (CPU, new/old) | successes | same episodes |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    old = {row["workers"]: row for row in result["throughput"] if row["path"] == "old"}
    for row in result["throughput"]:
        successes = ", ".join(f"{p} {n}" for p, n in row["successes"].items())
        lines.append(
            f"| {row['workers']} | {row['path']} | {row['episodes']} | {row['steps']} | "
            f"{row['wall_s']:.1f} s | {row['episodes_per_min_wall']:.1f} | "
            f"{row['ms_per_step_in_episode']:.2f} | "
            f"{old[row['workers']]['wall_s'] / row['wall_s']:.2f}x | {row['cpu_s']:.1f} s | "
            f"{old[row['workers']]['cpu_s'] / row['cpu_s']:.2f}x | "
            f"{successes} | {'yes' if row['same_episodes'] else 'NO'} |"
        )
    split_ = result["split"]
    lines += [
        "",
        f"Per-step split, one thread: an expert episode of {split_['steps']} steps "
        f"({split_['kept_image_fraction']:.0%} of its images equal the step before's; "
        f"budget {FRAME_MS:.1f} ms at 60 Hz)",
        "",
        "| part | mean | median | share of a 60 Hz frame |",
        "|---|---|---|---|",
    ]
    for name, row in split_["parts"].items():
        lines.append(
            f"| {name} | {row['mean_ms']:.2f} ms | {row['median_ms']:.2f} ms | "
            f"{row['mean_ms'] / FRAME_MS:.0%} |"
        )
    return "\n".join(lines) + "\n"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument(
        "--policy",
        type=Path,
        default=None,
        help="a trained bc/policy.pt (default: a fresh one holding still)",
    )
    parser.add_argument(
        "--protocols", default="initial_pose", help="comma-separated eval.protocols"
    )
    parser.add_argument("--episodes", type=int, default=12)
    parser.add_argument(
        "--time-limit", default="2.0", help="seconds per episode, or 'task' for the protocols' own"
    )
    parser.add_argument("--rounds", type=int, default=1)
    parser.add_argument("--steps", type=int, default=600)
    args = parse(parser, {"episodes": 2, "time_limit": "0.2", "steps": 3, "rounds": 1})
    limit = "null" if args.time_limit == "task" else args.time_limit
    cfg = compose(
        [
            f"eval.protocols=[{args.protocols}]",
            f"eval.time_limit={limit}",
            f"eval.episodes={args.episodes}",
            "eval.video.per_protocol=0",
            "eval.progress=false",
        ]
    )
    policy = holding_policy(cfg) if args.policy is None else Policy.from_checkpoint(args.policy)
    load_before = os.getloadavg()[0]
    result = {
        "policy": f"trained policy {args.policy.name}" if args.policy else "holding policy",
        "protocols": args.protocols,
        "episode_seconds": "task-length" if limit == "null" else f"{limit} s",
        "image_size": cfg.preprocess.image_size,
        "raw_frame": f"{cfg.tactile.width}x{cfg.tactile.height}",
        "split": split(cfg, policy, args.steps, args.rounds),
        "throughput": throughput(cfg, policy, args.rounds),
    }
    result["load_average"] = [load_before, os.getloadavg()[0]]
    save("eval", result, markdown(result), args.tiny)


if __name__ == "__main__":
    main()
