"""The stages read exactly the episodes the config names, whatever else a folder holds."""

from __future__ import annotations

import numpy as np
import pytest

from tactile_lfd.data.dataset import Dataset
from tactile_lfd.data.episode_io import read_episode
from tactile_lfd.data.layout import dataset_dirs
from tactile_lfd.data.processed import load_processed
from tactile_lfd.evaluation.agents import policy_agent
from tactile_lfd.models.factory import StageCheckpoints
from tactile_lfd.study.pipeline import STAGES
from tactile_lfd.testing.synthetic import synthetic_episode

pytestmark = pytest.mark.e2e  # whole stages

SMALL = ("data.num_demos=1", "data.num_heldout_demos=0", "preprocess.image_size=32")


def names(processed: dict) -> list[str]:
    return [episode.name for episode in load_processed(processed["path"])]


@pytest.fixture
def folders_with_more(compose_cfg, tmp_path):
    """The keyed folders after an earlier job that recorded 3 demos and 4 CAE trials."""
    cfg = compose_cfg(f"data.root={tmp_path}", *SMALL)
    for folder, prefix, kind, count in zip(dataset_dirs(cfg), ("demo", "cae"),
                                           ("demo", "cae_trial"), (3, 4), strict=True):
        dataset = Dataset(folder, create=True)
        for i in range(count):
            dataset.add(synthetic_episode(f"{prefix}_{i:04d}", seconds=0.1,
                                          frame_shape=(24, 32), seed=i, kind=kind))
    return lambda *overrides: compose_cfg(f"data.root={tmp_path}", *SMALL, *overrides)


def test_preprocess_takes_the_named_episodes_only(folders_with_more, tmp_path):
    out = STAGES["preprocess"].fn(folders_with_more("data.num_cae_trials=2"), tmp_path, {})
    assert names(out["demos"]) == ["demo_0000"]
    assert names(out["cae_trials"]) == ["cae_0000", "cae_0001"]
    six = STAGES["preprocess"].fn(folders_with_more("data.num_cae_trials=6"), tmp_path, {})
    assert names(six["cae_trials"]) == [f"cae_{i:04d}" for i in range(4)]
    assert [s["file"] for s in six["cae_trials"]["skipped"]] == ["cae_0004.h5", "cae_0005.h5"]


def test_no_cae_trials_named_means_none_trained_on(folders_with_more, tmp_path):
    cfg = folders_with_more("data.num_cae_trials=0")
    out = STAGES["preprocess"].fn(cfg, tmp_path, {})
    assert out["cae_trials"] is None and names(out["demos"]) == ["demo_0000"]
    with pytest.raises(ValueError, match=r"stage train_cae needs cae_trials, but the config "
                                         r"names none \(data.num_cae_trials=0\)"):
        STAGES["train_cae"].fn(cfg, tmp_path / "run", {"preprocess": out})


def test_grey_images_train_both_networks_and_drive_the_policy(folders_with_more, tmp_path):
    """``preprocess.threshold=null`` end to end: grey levels are preprocessed, the CAE and
    the BC network train on them, and the trained policy acts on a raw frame's grey image."""
    cfg = folders_with_more(
        "preprocess.threshold=null", "data.num_demos=3", "data.num_cae_trials=2",
        "trainer=debug", "logger=csv", "encoder=cae_small", "encoder.max_epochs=1",
        "encoder.batch_size=8", "policy.max_epochs=1", "policy.batch_size=8", "policy.chunk=4",
    )
    results: dict = {"preprocess": STAGES["preprocess"].fn(cfg, tmp_path / "run", {})}
    demo = load_processed(results["preprocess"]["demos"]["path"])[0]
    assert demo.tactile.dtype == np.float32 and len(np.unique(demo.tactile)) > 2
    for stage in ("train_cae", "train_bc"):
        results[STAGES[stage].results_key] = STAGES[stage].fn(cfg, tmp_path / "run", results)
    weights = StageCheckpoints(results["cae"]["checkpoint"], results["bc"]["checkpoint"])
    agent = policy_agent(cfg, weights)
    episode = read_episode(Dataset(dataset_dirs(cfg)[0]).path("demo_0000"))
    frame = episode.streams["tactile_left"].value[0]
    agent.reset({}, 0)
    action = agent.act({"tactile_left": frame, "tactile_right": frame, "proprio": demo.proprio[0]})
    assert action.shape == (12,) and np.isfinite(action).all()
