"""Wall time of ``python run.py`` on the embedded default, per stage, fresh and cached.

Runs the default study twice in a fresh data folder: the first run computes every stage;
the second, with the same config, finds every artifact cached (collection, preprocessing,
CAE, BC, evaluation) and only rewrites the report. The per-stage seconds come from each
run's ``results.json``; the wall time includes Python's start-up and imports.

``python benchmarks/bench_pipeline.py [override ...] [--tiny]`` (extra Hydra overrides,
e.g. ``eval.episodes=10`` for a quicker look; the figures in docs are for none). The table
lists the stages that ran, in order (``stage=...`` selects fewer).
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from common import parse, save

ROOT = Path(__file__).resolve().parents[1]
TINY_ARGS = {"overrides": ["experiment=smoke", "stage=[collect,preprocess]"]}
"""``--tiny``: the smoke scale's collection and preprocessing (tests/test_smoke.py runs
every stage)."""


def run_default(data_root: Path, run_dir: Path, overrides: list[str]) -> tuple[float, dict]:
    """One ``python run.py``; its wall time and its ``results.json``."""
    command = [sys.executable, str(ROOT / "run.py"), f"data.root={data_root}",
               f"hydra.run.dir={run_dir}", "collect.progress=false", "eval.progress=false",
               *overrides]
    start = time.perf_counter()
    subprocess.run(command, check=True, cwd=ROOT, capture_output=True, text=True)
    return time.perf_counter() - start, json.loads((run_dir / "results.json").read_text())


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("overrides", nargs="*", help="Hydra overrides of both runs")
    args = parse(parser, TINY_ARGS)
    overrides = args.overrides
    with tempfile.TemporaryDirectory() as tmp:
        fresh_s, fresh = run_default(Path(tmp) / "data", Path(tmp) / "fresh", overrides)
        cached_s, cached = run_default(Path(tmp) / "data", Path(tmp) / "cached", overrides)
    rows = ["| Stage | Fresh run (s) | Same config again (s) |", "|---|---:|---:|"]
    for name, a in fresh["stages"].items():
        b = cached["stages"][name]
        mark = " (cached)" if b["cached"] else ""
        rows.append(f"| {name} | {a['seconds']:.1f} | {b['seconds']:.1f}{mark} |")
    rows.append(f"| **wall time of `python run.py`** | **{fresh_s:.0f}** | **{cached_s:.0f}** |")
    rates = ", ".join(f"{p} {e['successes']}/{e['episodes']}"
                      for p, e in fresh.get("eval", {}).items()) or "not evaluated"
    table = "\n".join(rows) + (
        f"\n\nOverrides: {' '.join(overrides) or 'none (the embedded default)'}. "
        f"Target: under 15 min (900 s). The fresh run's success: {rates}."
    )
    save("pipeline", {"fresh_wall_s": fresh_s, "cached_wall_s": cached_s,
                      "fresh_stages": fresh["stages"], "cached_stages": cached["stages"],
                      "overrides": overrides, "eval": fresh.get("eval")}, table, args.tiny)


if __name__ == "__main__":
    main()
