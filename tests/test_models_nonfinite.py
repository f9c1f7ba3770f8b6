"""Training stops at the first non-finite loss, naming the stage and step; nothing complete."""

from __future__ import annotations

import pytest
import torch
from hydra.utils import instantiate

from tactile_lfd.data.artifacts import MARKER
from tactile_lfd.data.processed import save_processed
from tactile_lfd.models.modules import NonFiniteLossError
from tactile_lfd.models.training import train_bc
from tactile_lfd.study.pipeline import STAGES
from tactile_lfd.testing.toy_data import toy_episodes

pytestmark = pytest.mark.e2e  # Lightning fits

torch.set_num_threads(1)

SMALL = ("trainer=debug", "logger=csv", "encoder=cae_small", "encoder.max_epochs=2",
         "encoder.batch_size=8", "policy.max_epochs=2", "policy.batch_size=16")


def test_a_nan_in_the_demos_stops_bc_at_its_first_step(compose_cfg, tmp_path):
    cfg = compose_cfg(*SMALL, f"train.latent_cache_dir={tmp_path / 'latents'}")
    episodes = toy_episodes(demos=4, cae_trials=0, frames=12, size=64)
    for episode in episodes:  # in memory: no reader stands in between
        episode.proprio[5, 1] = float("nan")
    torch.manual_seed(0)
    encoder = instantiate(cfg.encoder.net)
    with pytest.raises(NonFiniteLossError,
                       match=r"stage bc: the train loss is nan at step 0 \(epoch 0, batch 0\)"):
        train_bc(cfg, episodes, encoder, tmp_path / "run")
    assert not list((tmp_path / "run" / "bc").rglob("*.ckpt"))


def test_a_diverging_cae_fails_its_stage_and_writes_no_complete_artifact(compose_cfg, tmp_path):
    episodes = toy_episodes(demos=1, cae_trials=3, frames=12, size=64)
    results = {"preprocess": {
        name: {"path": str(save_processed(tmp_path / f"{name}.h5",
                                          [e for e in episodes if e.kind == kind]))}
        for name, kind in (("demos", "demo"), ("cae_trials", "cae_trial"))
    }}
    cfg = compose_cfg(*SMALL, "encoder.optimizer.lr=1e30", f"data.cache_dir={tmp_path / 'cache'}")
    with pytest.raises(NonFiniteLossError, match=r"stage cae: the (train|val) loss is (nan|inf) "
                                                 r"at step [1-9]\d* \(epoch \d+, batch \d+\)"):
        STAGES["train_cae"].fn(cfg, tmp_path / "run", results)
    stages = tmp_path / "cache" / "stages" / "train_cae"
    assert not list(stages.rglob(MARKER))
    assert not list(stages.rglob("*.ckpt"))  # no checkpoint of the diverged weights
