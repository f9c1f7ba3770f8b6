"""The main job itself: ``python run.py experiment=smoke`` runs every stage, collect to report."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

pytestmark = pytest.mark.e2e  # runs python run.py experiment=smoke in a subprocess


ROOT = Path(__file__).resolve().parents[1]
STUDY = ["collect", "preprocess", "train_cae", "train_bc", "dagger", "evaluate", "saliency",
         "report"]
PROTOCOLS = ["initial_pose", "unseen_objects", "pushes", "regrasp"]


def test_python_run_py_runs_the_whole_study_on_the_smoke_scale(tmp_path):
    run_dir = tmp_path / "run"
    done = subprocess.run(
        [sys.executable, str(ROOT / "run.py"), "experiment=smoke",
         f"data.root={tmp_path / 'data'}", f"hydra.run.dir={run_dir}"],
        cwd=tmp_path, capture_output=True, text=True, timeout=900)
    assert done.returncode == 0, done.stderr[-3000:]
    results = json.loads((run_dir / "results.json").read_text())
    assert sorted(results["stages"]) == sorted(STUDY)
    assert not any("error" in stage for stage in results["stages"].values())
    assert [results["eval"][p]["episodes"] for p in PROTOCOLS] == [1, 1, 1, 1]
    assert results["bc"]["test_loss"] > 0 and results["cae"]["val_mse"] > 0
    for protocol in PROTOCOLS:
        assert (run_dir / "eval" / "videos" / f"{protocol}_000.mp4").stat().st_size > 0
    html = (run_dir / "report.html").read_text()
    assert "initial_pose" in html and "unseen_objects" in html
