"""The pipeline runner and the preview stage, on the real config and the real task."""

import json
import logging
import re
import subprocess
import sys
from pathlib import Path

import cv2
import pytest

from tactile_lfd.study.pipeline import run_stages, selected_stages, summary
from tactile_lfd.study.preview import outcome_line

pytestmark = pytest.mark.e2e  # whole stages and multiruns


SMALL = ["tactile.width=96", "tactile.height=72"]
ROOT = Path(__file__).resolve().parents[1]


def test_default_selection_is_the_study_without_import():
    names = selected_stages(None)
    assert names == ["collect", "preprocess", "train_cae", "train_bc", "dagger", "evaluate",
                     "saliency",
                     "report"]


def test_unknown_stage_lists_known_ones():
    with pytest.raises(ValueError, match="known stages: .*preview"):
        selected_stages(["preveiw"])


def test_import_without_source_says_what_is_missing(compose_cfg, tmp_path):
    with pytest.raises(ValueError, match="importer.src"):
        run_stages(compose_cfg("stage=import"), tmp_path)


def test_preview_records_the_roll_and_lift(compose_cfg, tmp_path, capsys):
    cfg = compose_cfg("stage=preview", "preview.frames=2", *SMALL)
    results = run_stages(cfg, tmp_path)
    steps = results["preview"]["steps"] - 1  # the reset is no step
    bar = rf"preview: {re.escape(outcome_line(results['preview']))} \S* {steps}/{steps}"
    assert re.search(bar, capsys.readouterr().out)
    on_disk = json.loads((tmp_path / "results.json").read_text())
    assert on_disk["stages"]["preview"]["seconds"] > 0
    assert on_disk["stages"]["preview"]["cached"] is False
    preview = results["preview"]
    assert preview["outcome"] == "success"
    assert preview["max_lift_mm"] > 30.0
    video = cv2.VideoCapture(preview["video"])
    assert int(video.get(cv2.CAP_PROP_FRAME_COUNT)) == pytest.approx(preview["steps"] / 2, abs=1)
    assert len(preview["frames"]) == 2 and all(Path(p).is_file() for p in preview["frames"])


def test_the_preview_bar_goes_with_its_key_and_the_outcome_is_logged(
    compose_cfg, tmp_path, capsys, caplog
):
    cfg = compose_cfg("stage=preview", "preview.progress=false", "preview.video=false", *SMALL)
    with caplog.at_level(logging.INFO, logger="tactile_lfd.study.preview"):
        results = run_stages(cfg, tmp_path)
    assert "preview" not in capsys.readouterr().out
    assert results["preview"]["outcome"] == "success"
    assert "preview: success, max lift " in caplog.text


def test_hydra_multirun_writes_one_result_per_job(tmp_path):
    cmd = [sys.executable, str(ROOT / "run.py"), "-m", "seed=0,1", "stage=preview",
           "preview.video=false", *SMALL, f"hydra.sweep.dir={tmp_path}"]
    subprocess.run(cmd, check=True, cwd=tmp_path, capture_output=True, timeout=300)
    outcomes = [json.loads((tmp_path / job / "results.json").read_text())["preview"]["outcome"]
                for job in ("0", "1")]
    assert outcomes == ["success", "success"]


def test_summary_shows_rates_with_intervals_and_losses():
    from rich.console import Console

    results = {
        "stages": {"train_cae": {"seconds": 3.0, "cached": True}},
        "cae": {"val_mse": 0.0123, "val_ssim": 0.95},
        "eval": {"initial_pose": {"successes": 19, "episodes": 20, "success_rate": 0.95,
                                  "ci95": [0.764, 0.991]}},
    }
    console = Console(record=True, width=120)
    console.print(summary(results))
    text = console.export_text()
    assert "3.0 s (cached)" in text and "0.0123" in text
    assert "19/20 = 95% [76%, 99%]" in text
    console.print(summary({"stages": {}, "preview": {"outcome": "dropped", "max_lift_mm": 12.04}}))
    assert "failure (dropped), max lift 12.0 mm" in console.export_text()
