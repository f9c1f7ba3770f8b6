"""DAgger: the policy's roll-outs relabelled by the shadowing expert, and the BC retrained."""

import numpy as np
import pytest

from tactile_lfd.data.episode import COMMAND
from tactile_lfd.data.episode_io import EpisodeFile
from tactile_lfd.data.preprocess import LABEL
from tactile_lfd.demos.collect import episode_seed
from tactile_lfd.evaluation import seeds
from tactile_lfd.evaluation.relabel import DEMONSTRATOR, relabel_seed
from tactile_lfd.evaluation.runner import policy_results
from tactile_lfd.report.writer import write_report
from tactile_lfd.study.dagger import round_epochs
from tactile_lfd.study.pipeline import run_stages

STAGES = "stage=[collect,preprocess,train_cae,train_bc,dagger,evaluate]"
SMOKE = ["experiment=smoke", "eval.protocols=[initial_pose]", "task.time_limit=3.0",
         "collect.demo_attempts=1"]


def test_the_roll_outs_seeds_are_their_own():
    dagger = {relabel_seed(0, r, j) for r in (1, 2) for j in range(50)}
    collection = {episode_seed(0, kind, i) for kind in ("demo", "cae_trial") for i in range(50)}
    evaluation = {seeds.episode_seed(0, "initial_pose", i) for i in range(50)}
    assert len(dagger) == 100
    assert not dagger & collection and not dagger & evaluation


def test_retraining_takes_as_many_steps_as_the_papers_unless_told(compose_cfg):
    cfg = compose_cfg(values={"policy.max_epochs": 200})
    assert round_epochs(cfg, demos=5, relabelled=15) == 50
    assert round_epochs(cfg, demos=5, relabelled=10_000) == 1
    cfg.dagger.max_epochs = 7
    assert round_epochs(cfg, demos=5, relabelled=15) == 7


def test_the_evaluated_policy_is_daggers_when_it_trained_one():
    bc, dagger = {"checkpoint": "bc.ckpt"}, {"checkpoint": "dagger.ckpt"}
    assert policy_results({"bc": bc, "dagger": dagger}) is dagger
    assert policy_results({"bc": bc, "dagger": {}}) is bc
    assert policy_results({}) == {}


@pytest.mark.e2e
def test_no_rounds_skips_the_stage(compose_cfg, tmp_path):
    cfg = compose_cfg("stage=dagger", *SMOKE, values={"data.root": str(tmp_path / "data")})
    results = run_stages(cfg, tmp_path / "run")
    assert results["stages"]["dagger"]["skipped"] == "dagger.rounds=0"
    assert "dagger" not in results


@pytest.mark.e2e
def test_two_rounds_relabel_retrain_and_resume_from_the_cache(compose_cfg, tmp_path):
    cfg = compose_cfg(STAGES, *SMOKE, values={
        "data.root": str(tmp_path / "data"), "dagger.rounds": 2, "dagger.episodes": 1,
        "dagger.workers": 1, "policy.max_epochs": 2})
    results = run_stages(cfg, tmp_path / "run")
    dagger = results["dagger"]
    assert [r["round"] for r in dagger["rounds"]] == [1, 2]
    assert [r["relabelled_episodes"] for r in dagger["rounds"]] == [1, 2]
    assert [r["epochs"] for r in dagger["rounds"]] == [1, 1]  # 2 epochs x 1 demo / (1 + n)
    assert all(r["episodes"] == 1 and r["labels"] > 0 for r in dagger["rounds"])
    assert dagger["labels"] == sum(r["labels"] for r in dagger["rounds"])
    assert dagger["checkpoint"] != results["bc"]["checkpoint"]
    assert dagger["demos"] == results["bc"]["demos"]

    episodes = sorted((tmp_path / "data").rglob("dagger_*.h5"))
    assert [p.stem for p in episodes] == ["dagger_1_0000", "dagger_2_0000"]
    with EpisodeFile(episodes[0]) as episode:
        assert episode.meta.demonstrator == DEMONSTRATOR and episode.meta.kind == "demo"
        meant, label_times = episode.read(LABEL), episode.time(LABEL)  # 60 Hz, per step
        at = np.searchsorted(episode.time(COMMAND), label_times)  # the 1 kHz stream
        executed = episode.read(COMMAND)[np.minimum(at, len(episode.time(COMMAND)) - 1)]
    assert len(meant) == dagger["rounds"][0]["labels"]
    assert np.isfinite(meant).all()
    # the policy acted and the expert labelled: the two command streams are not the same
    assert np.abs(executed - meant).max() > 1e-3

    markdown = write_report(tmp_path / "run")[1].read_text()
    assert "DAgger rounds" in markdown
    assert f"policy (learned + DAgger, {dagger['labels']} expert labels)" in markdown

    again = run_stages(cfg, tmp_path / "run2")
    assert again["stages"]["dagger"]["cached"] is True
    assert again["dagger"]["rounds"] == dagger["rounds"]


def test_with_rounds_the_evaluation_needs_the_dagger_stage_in_its_job(compose_cfg, tmp_path):
    from tactile_lfd.study.pipeline import MissingInputError

    cfg = compose_cfg("stage=[collect,preprocess,train_cae,train_bc,evaluate]",
                      values={"dagger.rounds": 1})
    with pytest.raises(MissingInputError, match=r"needs the results of dagger.*"
                                                r"stage=\[collect,preprocess,train_cae,"
                                                r"train_bc,dagger,evaluate\]"):
        run_stages(cfg, tmp_path)
