"""One trained policy's closed-loop evaluation by two checkouts of the code, side by side.

Each round runs the same evaluation (``tactile_lfd.evaluation.runner.evaluate`` of
``--policy`` on the composed default config plus the overrides) once in a fresh Python
process of each checkout, ``--baseline`` first, then this one; the table gives the median
wall time of each, their ratio, and whether the two gave the same episodes (outcome,
control steps and simulated time of every episode). Both processes import their own
checkout (``PYTHONPATH``), so the baseline may be any earlier commit, e.g.
``git worktree add --detach /tmp/base edbf3ac``.

    python benchmarks/bench_eval_versions.py --policy PATH --baseline DIR [--rounds 2] \
        [--this-overrides "override ..."] [override ...] [--tiny]

``--this-overrides``: overrides of this checkout's evaluation only, which give it the
baseline's task where a default changed between the two (e.g. ``task/uncertainty=none``
against a baseline before simulation revision 3); ``same episodes`` then says whether they
do.

``--tiny``: a policy that holds still (``bench_eval.holding_policy``), this checkout as
its own baseline, one 0.5 s episode (``--this-overrides`` set to a default's value).
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np
from common import parse, save

ROOT = Path(__file__).resolve().parents[1]
TINY_ARGS = {"rounds": 1, "overrides": ["eval.episodes=1", "eval.time_limit=0.5",
                                        "eval.protocols=[initial_pose]", "eval.workers=1"],
             "this_overrides": "eval.keep_latents=true"}  # the default: the path, same episodes
SNIPPET = """
import json, sys, tempfile, time
from pathlib import Path
from tactile_lfd.config import compose
from tactile_lfd.evaluation.runner import evaluate
policy, overrides = sys.argv[1], json.loads(sys.argv[2])
cfg = compose(overrides)
with tempfile.TemporaryDirectory() as run_dir:
    start = time.perf_counter()
    entries = evaluate(cfg, policy, run_dir)
    wall = time.perf_counter() - start
    records = json.loads((Path(run_dir) / "eval" / "episodes.json").read_text())
episodes = [[r["protocol"], r["index"], r["outcome"], r["steps"], r["sim_time"]]
            for r in records]
print(json.dumps({"wall_s": wall, "episodes": episodes,
                  "successes": {p: e["successes"] for p, e in entries.items()}}))
"""


def evaluation(checkout: Path, policy: Path, overrides: list[str]) -> dict:
    """One evaluation in a fresh process importing ``checkout``; its wall time and episodes."""
    env = {**os.environ, "PYTHONPATH": str(checkout), "MUJOCO_GL": "egl"}
    done = subprocess.run(
        [sys.executable, "-c", SNIPPET, str(policy), json.dumps(overrides)],
        cwd=checkout, env=env, capture_output=True, text=True,
    )
    if done.returncode != 0:
        raise RuntimeError(f"the evaluation in {checkout} failed:\n{done.stderr[-3000:]}")
    return json.loads(done.stdout.strip().splitlines()[-1])


def compare(baseline: Path, policy: Path, overrides: list[str], rounds: int,
            this_overrides: list[str]) -> dict:
    """Both checkouts' evaluations, interleaved ``rounds`` times."""
    runs: dict[str, list[dict]] = {"baseline": [], "this": []}
    for _ in range(rounds):
        runs["baseline"].append(evaluation(baseline, policy, overrides))
        runs["this"].append(evaluation(ROOT, policy, overrides + this_overrides))
    walls = {name: float(np.median([r["wall_s"] for r in done])) for name, done in runs.items()}
    reference = runs["baseline"][0]["episodes"]
    return {
        "walls_s": {name: [r["wall_s"] for r in done] for name, done in runs.items()},
        "wall_s": walls,
        "speed_up": walls["baseline"] / walls["this"],
        "episodes": len(reference),
        "steps": sum(e[3] for e in reference),
        "successes": {name: done[0]["successes"] for name, done in runs.items()},
        "same_episodes": all(r["episodes"] == reference for done in runs.values() for r in done),
    }


def markdown(result: dict, baseline: str, overrides: list[str], rounds: int,
             this_overrides: list[str]) -> str:
    """The comparison as a Markdown table."""
    rates = "; ".join(
        f"{name}: " + ", ".join(f"{p} {n}" for p, n in s.items())
        for name, s in result["successes"].items()
    )
    return "\n".join([
        f"Evaluation of one policy, {result['episodes']} episodes ({result['steps']:,} control "
        f"steps), median of {rounds} interleaved rounds; overrides: "
        f"{' '.join(overrides) or 'none'}"
        + (f"; this checkout also: {' '.join(this_overrides)}" if this_overrides else ""),
        "",
        "| checkout | wall | speed-up | same episodes |",
        "|---|---:|---:|---|",
        f"| baseline ({baseline}) | {result['wall_s']['baseline']:.1f} s | 1.00x | |",
        f"| this | {result['wall_s']['this']:.1f} s | {result['speed_up']:.2f}x "
        f"| {'yes' if result['same_episodes'] else 'NO'} |",
        "",
        f"Successes: {rates}.",
    ])


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("overrides", nargs="*", help="Hydra overrides of both evaluations")
    parser.add_argument("--policy", type=Path, help="a trained policy (bc/policy.pt)")
    parser.add_argument("--baseline", type=Path, help="the other checkout's root")
    parser.add_argument("--rounds", type=int, default=2, help="interleaved rounds")
    parser.add_argument("--this-overrides", default="",
                        help="space-separated overrides of this checkout's evaluation only")
    args = parse(parser, TINY_ARGS)
    with tempfile.TemporaryDirectory() as tmp:
        if args.tiny:
            from bench_eval import holding_policy

            from tactile_lfd.config import compose

            args.policy, args.baseline = Path(tmp) / "policy.pt", ROOT
            holding_policy(compose(args.overrides)).save(args.policy)
        if args.policy is None or args.baseline is None:
            parser.error("--policy and --baseline are needed (or --tiny)")
        this_overrides = args.this_overrides.split()
        result = compare(args.baseline.resolve(), args.policy.resolve(), args.overrides,
                         args.rounds, this_overrides)
    label = args.baseline.name if not args.tiny else "this checkout"
    save("eval_versions", {**result, "baseline": str(args.baseline), "policy": str(args.policy),
                           "overrides": args.overrides, "this_overrides": this_overrides},
         markdown(result, label, args.overrides, args.rounds, this_overrides), args.tiny)


if __name__ == "__main__":
    main()
