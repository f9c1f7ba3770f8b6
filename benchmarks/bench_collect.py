"""Wall time of the default collection: 5 demonstrations + 20 CAE trials, recorded to HDF5.

Runs ``tactile_lfd.demos.collect.collect`` on the default config at a CPU-friendly tactile
size (``--size``, default 128 px square) into a temporary folder, once per worker count,
and also times one demonstration simulated without recording and recorded (the cost of
recording). Writes
``benchmarks/results/collect.json`` and ``collect.md`` (the Markdown table, also printed).

    python benchmarks/bench_collect.py [--size 128] [--workers 1 2] [override ...] [--tiny]

Overrides are Hydra's, e.g. ``data.num_cae_trials=0``; the figures in docs are for none.
"""

from __future__ import annotations

import argparse
import tempfile
import time
from pathlib import Path

from common import parse, save
from omegaconf import DictConfig

from tactile_lfd import sim
from tactile_lfd.config import compose
from tactile_lfd.data.dataset import Dataset
from tactile_lfd.data.episode import EpisodeMeta
from tactile_lfd.data.recorder import EpisodeRecorder
from tactile_lfd.demos import build_demonstrator, control_dt, rollout
from tactile_lfd.demos.collect import collect

TINY_ARGS = {"size": 32, "workers": [1],
             "overrides": ["data.num_demos=1", "data.num_heldout_demos=0",
                           "data.num_cae_trials=1", "collect.cae_trial_time=0.5"]}
"""``--tiny``: one demonstration and one short CAE trial at 32 px, one worker."""


def time_collection(cfg: DictConfig) -> dict[str, float]:
    """Collect ``cfg``'s datasets into a fresh folder; the stage's summary and frame count."""
    with tempfile.TemporaryDirectory() as tmp:
        out = collect(cfg, tmp)
        frames = sum(
            entry.num_frames
            for kind in ("demos", "cae_trials")
            for entry in Dataset(Path(tmp) / kind).entries().values()
        )
        size_mb = sum(p.stat().st_size for p in Path(tmp).rglob("*.h5")) / 2**20
    return {**out, "frames": frames, "size_mb": size_mb}


def time_one_demo(cfg: DictConfig) -> dict[str, float]:
    """Seconds of one demonstration: simulated only, and simulated and recorded."""
    start = time.perf_counter()
    rollout(sim.make_env(cfg), build_demonstrator(cfg.demonstrator, cfg), seed=0)
    simulated = time.perf_counter() - start
    with tempfile.TemporaryDirectory() as tmp:
        dataset = Dataset(tmp, create=True)
        meta = EpisodeMeta("demo_0000", seed=0)
        start = time.perf_counter()
        with EpisodeRecorder(dataset, meta, control_dt(cfg), cfg.data.compression) as rec:
            rollout(
                sim.make_env(cfg),
                build_demonstrator(cfg.demonstrator, cfg),
                seed=0,
                on_step=lambda ts, a: rec.add(ts.observation, a),
            )
            rec.finish(outcome="success")
        recorded = time.perf_counter() - start
    return {"demo_simulated_s": simulated, "demo_recorded_s": recorded}


def markdown(record: dict) -> str:
    """The results as a Markdown table."""
    lines = [
        f"Collection of {record['num_demos']} demos + {record['num_cae_trials']} CAE "
        f"trials, tactile {record['size']}x{record['size']} px; overrides: "
        f"{' '.join(record['overrides']) or 'none (the default)'}",
        "",
        "| workers | seconds | episodes | frames (per sensor) | demo success | size (MB) |",
        "|---|---|---|---|---|---|",
    ]
    for run in record["runs"]:
        lines.append(
            f"| {run['workers']} | {run['seconds']:.1f} | {run['recorded']} | {run['frames']} "
            f"| {run['demo_successes']}/{record['num_demos']} | {run['size_mb']:.0f} |"
        )
    one = record["one_demo"]
    lines += [
        "",
        f"One demonstration: {one['demo_simulated_s']:.1f} s simulated without recording, "
        f"{one['demo_recorded_s']:.1f} s simulated and recorded.",
    ]
    return "\n".join(lines)


def main() -> None:
    """Run the benchmark and write its results."""
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--size", type=int, default=128)
    parser.add_argument("--workers", type=int, nargs="+", default=[1, 2])
    parser.add_argument("overrides", nargs="*", help="Hydra overrides")
    args = parse(parser, TINY_ARGS)
    overrides = [f"tactile.width={args.size}", f"tactile.height={args.size}",
                 "collect.progress=false", *args.overrides]
    runs = []
    for workers in args.workers:
        cfg = compose([*overrides, f"collect.workers={workers}"])
        runs.append({"workers": workers, **time_collection(cfg)})
    cfg = compose(overrides)
    record = {
        "size": args.size,
        "overrides": args.overrides,
        "num_demos": cfg.data.num_demos,
        "num_cae_trials": cfg.data.num_cae_trials,
        "compression": cfg.data.compression,
        "runs": runs,
        "one_demo": time_one_demo(cfg),
    }
    save("collect", record, markdown(record), args.tiny)


if __name__ == "__main__":
    main()
