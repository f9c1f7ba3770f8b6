"""How each stage's cost grows with its work: collect, preprocess, CAE, BC and evaluate.

Runs ``python run.py "stage=[collect,preprocess,train_cae,train_bc,evaluate]"`` once per
size, each in a fresh data folder, with the work scaled by a factor per size: the number of
training demonstrations (``data.num_demos``), of CAE trials (``data.num_cae_trials``) and of
evaluation episodes (``eval.episodes``, one protocol); epochs and episode length stay fixed,
so each stage's work is proportional to its input. The stage seconds come from each run's
``results.json``; the work from the collections' manifests (frames per sensor) and the
evaluation's ``episodes.json`` (control steps).

For each stage the table gives its seconds and seconds per unit of work at each size, and
the growth exponent ``k`` of ``seconds ~ work^k`` between the two largest sizes (1: linear;
below 1: a fixed cost still shows; above 1: faster than linear).

    python benchmarks/bench_growth.py [--factors 1 2 4] [--demos 2] [--trials 4] \
        [--episodes 4] [override ...] [--tiny]
"""

from __future__ import annotations

import argparse
import json
import math
import subprocess
import sys
import tempfile
from pathlib import Path

from common import parse, save

ROOT = Path(__file__).resolve().parents[1]
STAGES = ("collect", "preprocess", "train_cae", "train_bc", "evaluate")
SCALE = ["tactile.width=64", "tactile.height=64", "encoder.max_epochs=1",
         "policy.max_epochs=5", "eval.time_limit=5.0", "eval.workers=1",
         "eval.protocols=[initial_pose]", "eval.video.per_protocol=0", "data.seed=0"]
"""The fixed scale of every size: 64 px frames, one CAE epoch, 5 BC epochs, 5 s episodes."""
TINY_ARGS = {"factors": [1, 2], "demos": 1, "trials": 2, "episodes": 1,
             "overrides": ["experiment=smoke", "policy.max_epochs=1", "eval.time_limit=1.0"]}
"""``--tiny``: the smoke scale, two sizes."""
WORK = {
    "collect": "frames recorded",
    "preprocess": "frames recorded",
    "train_cae": "CAE trial frames",
    "train_bc": "training demo frames",
    "evaluate": "control steps",
}


def frames(manifest: Path, kind: str | None = None) -> int:
    """Frames per sensor of a collection's episodes (``kind``: only those of that kind)."""
    episodes = json.loads(manifest.read_text())["episodes"].values()
    return sum(e["num_frames"] for e in episodes if kind is None or e["kind"] == kind)


def run_size(tmp: Path, name: str, overrides: list[str]) -> dict[str, dict[str, float]]:
    """One ``python run.py`` of the pipeline; each stage's seconds and work."""
    data, run = tmp / name / "data", tmp / name / "run"
    stages = "stage=[" + ",".join(STAGES) + "]"
    command = [sys.executable, str(ROOT / "run.py"), stages, f"data.root={data}",
               f"hydra.run.dir={run}", "collect.progress=false", "eval.progress=false",
               "logger=csv", *overrides]
    done = subprocess.run(command, cwd=ROOT, capture_output=True, text=True)
    if done.returncode != 0:
        raise RuntimeError(f"{' '.join(command)} failed:\n{done.stderr[-3000:]}")
    results = json.loads((run / "results.json").read_text())
    collect = results["collect"]
    demos = Path(collect["demos_dir"]) / "manifest.json"
    trials = Path(collect["cae_trials_dir"]) / "manifest.json"
    trained = set(results["bc"]["demos"])
    demo_episodes = json.loads(demos.read_text())["episodes"]
    episodes = json.loads((run / "eval" / "episodes.json").read_text())
    recorded = frames(demos) + frames(trials)
    work = {
        "collect": recorded,
        "preprocess": recorded,
        "train_cae": frames(trials),
        "train_bc": sum(e["num_frames"] for k, e in demo_episodes.items() if k in trained),
        "evaluate": sum(e["steps"] for e in episodes),
    }
    return {s: {"seconds": results["stages"][s]["seconds"], "work": work[s]} for s in STAGES}


def exponent(a: dict[str, float], b: dict[str, float]) -> float:
    """``k`` of ``seconds ~ work^k`` between two sizes (NaN where the work did not grow)."""
    if b["work"] <= a["work"] or min(a["seconds"], b["seconds"]) <= 0:
        return math.nan
    return math.log(b["seconds"] / a["seconds"]) / math.log(b["work"] / a["work"])


def markdown(sizes: list[dict], factors: list[int], overrides: list[str]) -> str:
    """The growth table."""
    head = " | ".join(f"x{f}: work, s (ms/unit)" for f in factors)
    lines = [f"| stage | work | {head} | growth exponent k |",
             "|---|---|" + "---|" * len(factors) + "---:|"]
    for stage in STAGES:
        cells = [
            f"{s[stage]['work']:,}, {s[stage]['seconds']:.1f} "
            f"({1e3 * s[stage]['seconds'] / max(s[stage]['work'], 1):.2f})"
            for s in sizes
        ]
        k = exponent(sizes[-2][stage], sizes[-1][stage])
        lines.append(f"| {stage} | {WORK[stage]} | {' | '.join(cells)} | {k:.2f} |")
    lines += ["", f"Fixed scale: {' '.join(SCALE)}; overrides: {' '.join(overrides) or 'none'}."]
    return "\n".join(lines)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("overrides", nargs="*", help="Hydra overrides of every run")
    parser.add_argument("--factors", type=int, nargs="+", default=[1, 2, 4],
                        help="the work of each size, as a multiple of the first")
    parser.add_argument("--demos", type=int, default=2, help="training demos at factor 1")
    parser.add_argument("--trials", type=int, default=4, help="CAE trials at factor 1")
    parser.add_argument("--episodes", type=int, default=4, help="eval episodes at factor 1")
    args = parse(parser, TINY_ARGS)
    if len(args.factors) < 2 or sorted(set(args.factors)) != args.factors:
        parser.error(f"--factors must be at least two increasing numbers, got {args.factors}")
    sizes = []
    with tempfile.TemporaryDirectory() as tmp:
        for factor in args.factors:
            scaled = [f"data.num_demos={args.demos * factor}",
                      f"data.num_cae_trials={args.trials * factor}",
                      f"eval.episodes={args.episodes * factor}"]
            sizes.append(run_size(Path(tmp), f"x{factor}", [*SCALE, *args.overrides, *scaled]))
            print(f"x{factor}: " + ", ".join(f"{s} {v['seconds']:.1f} s"
                                             for s, v in sizes[-1].items()), flush=True)
    table = markdown(sizes, args.factors, args.overrides)
    save("growth", {"factors": args.factors, "sizes": sizes, "scale": SCALE,
                    "overrides": args.overrides}, table, args.tiny)


if __name__ == "__main__":
    main()
