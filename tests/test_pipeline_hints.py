"""A stage whose input is missing names a command that runs, and the settings that key it."""

from __future__ import annotations

import json
import re
import shlex
import subprocess
import sys
from pathlib import Path

import pytest

from tactile_lfd.data.layout import dataset_dirs, fingerprint_keys
from tactile_lfd.study.pipeline import (
    COMMAND,
    STAGES,
    MissingInputError,
    check_inputs,
    hint,
    run_stages,
)


def hinted(message: str) -> list[str]:
    """The command a message names (after ``run`` or ``with``), as its words."""
    found = re.search(rf"(?:run|with) ({COMMAND} .*?)(?:, or |$| \(or )", message)
    assert found, message
    return shlex.split(found.group(1))


def stages_of(words: list[str]) -> list[str]:
    [selection] = [w for w in words if w.startswith("stage=")]
    return selection.removeprefix("stage=[").removesuffix("]").split(",")


@pytest.mark.parametrize("rounds", [0, 1])
@pytest.mark.parametrize("stage", list(STAGES))
def test_each_stage_alone_fails_only_with_a_hint_that_passes_the_check(
    compose_cfg, stage, rounds
):
    cfg = compose_cfg(values={"dagger.rounds": rounds})
    try:
        check_inputs(cfg, [stage], learned=True)
    except MissingInputError as error:
        assert error.stage == stage
        words = hinted(str(error))
        assert words[0] == COMMAND
        check_inputs(cfg, stages_of(words), learned=True)  # the hint itself runs
    else:  # it needs nothing, or it will not run (dagger without rounds)
        assert STAGES[stage].needs == () or STAGES[stage].skip(cfg)


def test_train_bc_alone_hints_at_every_stage_it_needs(compose_cfg):
    with pytest.raises(MissingInputError) as caught:
        check_inputs(compose_cfg(), ["train_bc"], learned=True)
    assert "needs the results of preprocess, train_cae" in str(caught.value)
    assert stages_of(hinted(str(caught.value))) == ["collect", "preprocess", "train_cae",
                                                     "train_bc"]


def test_a_hint_keeps_the_other_stages_and_the_jobs_overrides(compose_cfg):
    words = shlex.split(hint(compose_cfg(), ["saliency", "report"],
                             ["stage=[saliency,report]", "seed=3", "data.root=/a b"]))
    assert words == [COMMAND, "stage=[collect,preprocess,train_cae,train_bc,saliency,report]",
                     "seed=3", "data.root=/a b"]


def test_other_agents_need_no_policy(compose_cfg):
    check_inputs(compose_cfg(), ["evaluate", "report"], learned=False)
    check_inputs(compose_cfg(), ["train_bc"], learned=False)  # skipped anyway


def test_the_check_fails_before_any_stage_runs_and_records_the_error(compose_cfg, tmp_path):
    cfg = compose_cfg("stage=[collect,evaluate]", f"data.root={tmp_path / 'data'}")
    with pytest.raises(MissingInputError, match=r"or evaluate another agent"):
        run_stages(cfg, tmp_path)
    results = json.loads((tmp_path / "results.json").read_text())
    assert results["stages"] == {} and not (tmp_path / "data").exists()  # collect never ran
    assert results["error"]["stage"] == "evaluate"
    assert stages_of(hinted(results["error"]["message"])) == [
        "collect", "preprocess", "train_cae", "train_bc", "evaluate"]


def test_preprocess_without_collected_data_names_the_folder_its_keys_and_collect(
    compose_cfg, tmp_path
):
    cfg = compose_cfg(f"data.root={tmp_path}")
    (dataset_dirs(cfg)[0].parent / "0123456789abcdef").mkdir(parents=True)  # other settings
    with pytest.raises(MissingInputError) as caught:
        STAGES["preprocess"].fn(cfg, tmp_path / "run", {})
    message = str(caught.value)
    assert str(dataset_dirs(cfg)[0]) in message and "0123456789abcdef" in message
    assert ", ".join(fingerprint_keys("demo")) in message
    assert "data.seed" in message and "demonstrator" in message
    assert stages_of(hinted(message)) == ["collect", "preprocess"]


def test_recorded_data_without_episodes_names_the_import(compose_cfg, tmp_path):
    cfg = compose_cfg("data=recorded", f"data.root={tmp_path}")
    with pytest.raises(MissingInputError, match=r"stage=import importer.src=PATH importer.dst="):
        STAGES["preprocess"].fn(cfg, tmp_path / "run", {})


ROOT = Path(__file__).resolve().parents[1]
TINY = ("experiment=smoke", "data.num_heldout_demos=1", "collect.progress=false")


def command(cwd: Path, *words: str) -> subprocess.CompletedProcess:
    """``tactile-lfd WORDS`` (as ``python -m tactile_lfd``) in ``cwd``; outputs below it."""
    return subprocess.run([sys.executable, "-m", "tactile_lfd", *words], cwd=cwd,
                          capture_output=True, text=True, timeout=600)


def error_of(cwd: Path) -> str:
    """The error message of the one run below ``cwd/outputs``."""
    [results] = (cwd / "outputs").rglob("results.json")
    message = json.loads(results.read_text())["error"]["message"]
    results.unlink()
    return message


@pytest.mark.e2e  # four runs of the command line: collection and both trainings, tiny
def test_the_hints_of_preprocess_and_train_bc_run(tmp_path):
    root = f"data.root={tmp_path / 'data'}"
    failed = command(tmp_path, "stage=preprocess", *TINY, root)
    assert failed.returncode != 0
    words = hinted(error_of(tmp_path))
    assert stages_of(words) == ["collect", "preprocess"] and root in words and TINY[0] in words
    ran = command(tmp_path, *words[1:])  # records the data, then preprocesses it
    assert ran.returncode == 0, ran.stderr[-3000:]
    [done] = (tmp_path / "outputs").rglob("results.json")
    assert json.loads(done.read_text())["preprocess"]["demos"]["skipped"] == []
    done.unlink()

    failed = command(tmp_path, "stage=train_bc", *TINY, root)
    assert failed.returncode != 0
    words = hinted(error_of(tmp_path))
    assert stages_of(words) == ["collect", "preprocess", "train_cae", "train_bc"]
    ran = command(tmp_path, *words[1:])
    assert ran.returncode == 0, ran.stderr[-3000:]
    [results] = (tmp_path / "outputs").rglob("results.json")
    results = json.loads(results.read_text())
    assert results["stages"]["collect"]["cached"] and results["stages"]["preprocess"]["cached"]
    assert results["bc"]["val_loss"] > 0 and Path(results["bc"]["policy"]).is_file()
