"""Every benchmark runs: ``python benchmarks/bench_<name>.py --tiny``, its results aside."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

pytestmark = pytest.mark.e2e  # runs each benchmark in a subprocess

ROOT = Path(__file__).resolve().parents[1]
BENCHMARKS = sorted(p.stem.removeprefix("bench_") for p in (ROOT / "benchmarks").glob("bench_*.py"))


def _results() -> dict[str, int]:
    return {p.name: p.stat().st_mtime_ns for p in (ROOT / "benchmarks" / "results").iterdir()}


@pytest.mark.parametrize("name", BENCHMARKS)
def test_every_benchmark_runs_tiny_and_leaves_the_results_alone(name, tmp_path):
    before = _results()
    # this checkout's package, whichever one is installed (a script's folder comes first)
    path = os.pathsep.join(filter(None, [str(ROOT), os.environ.get("PYTHONPATH")]))
    done = subprocess.run(
        [sys.executable, str(ROOT / "benchmarks" / f"bench_{name}.py"), "--tiny"],
        cwd=ROOT, capture_output=True, text=True, timeout=600,
        env={**os.environ, "PYTHONPATH": path, "TMPDIR": str(tmp_path), "MUJOCO_GL": "egl",
             "WANDB_MODE": "offline"},
    )
    assert done.returncode == 0, done.stderr[-3000:]
    tiny = tmp_path / "tactile_lfd-benchmarks-tiny"
    assert json.loads((tiny / f"{name}.json").read_text())["machine"]["cores"] == os.cpu_count()
    table = (tiny / f"{name}.md").read_text()
    assert "|---" in table and table.strip() in done.stdout
    assert _results() == before


def test_run_all_replaces_only_a_benchmarks_own_block_and_keeps_the_notes():
    sys.path.insert(0, str(ROOT / "benchmarks"))
    import run_all

    doc = (
        "# Benchmarks\n\n## Sim\n\n" + run_all.block("sim", "old table") + "\n\nA note.\n\n"
        "## Eval\n\n" + run_all.block("eval", "eval table") + "\n\nAnother note.\n"
    )
    updated = run_all.assemble(doc, {"sim": run_all.block("sim", "new table")})
    assert updated == doc.replace("old table", "new table")
    added = run_all.assemble(doc, {"growth": run_all.block("growth", "growth table")})
    assert added.startswith(doc.rstrip()) and added.count("growth table") == 1
    assert f"## {run_all.TITLES['growth']}" in added
