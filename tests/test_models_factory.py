"""The policy reaches the workers as weights and comes back the same policy."""

import numpy as np
import pytest
import torch
from hydra.utils import instantiate

from tactile_lfd.models.cae import ConvAutoencoder
from tactile_lfd.models.checkpoints import CheckpointError, plain_config
from tactile_lfd.models.factory import (
    StageCheckpoints,
    build_policy,
    portable_weights,
)
from tactile_lfd.models.modules import BCModule, CAEModule
from tactile_lfd.models.policy import Policy
from tactile_lfd.models.tactile_stream import FrozenTactile

SMALL = ("encoder=cae_small", "preprocess.image_size=32")


def act(policy):
    rng = np.random.default_rng(0)
    images = rng.integers(0, 2, (2, 32, 32), dtype=np.uint8)
    policy.reset()
    return policy.act(images[0], images[1], np.array([0.9, 0.8]), rng.normal(size=12))


@pytest.fixture
def trained_like(compose_cfg):
    cfg = compose_cfg(*SMALL)
    torch.manual_seed(3)
    policy = Policy.from_config(cfg)
    policy.net.action_norm.mean.normal_()  # normalisers are part of the weights
    return cfg, policy


def test_state_dict_and_file_rebuild_the_same_policy(trained_like, tmp_path):
    cfg, policy = trained_like
    expected = act(policy)
    weights = portable_weights(policy)
    assert not isinstance(weights, torch.nn.Module)
    np.testing.assert_array_equal(act(build_policy(cfg, weights)), expected)
    path = policy.save(tmp_path / "policy.pt")
    np.testing.assert_array_equal(act(build_policy(cfg, path)), expected)


def test_stage_checkpoints_rebuild_the_same_policy(trained_like, tmp_path):
    cfg, policy = trained_like
    optimizer = instantiate(cfg.encoder.optimizer)
    paths = {}
    for stage, module in (("cae", CAEModule(policy.encoder, optimizer)),
                          ("bc", BCModule(policy.net, optimizer, 1.0))):
        paths[stage] = tmp_path / f"{stage}.ckpt"
        torch.save({"state_dict": module.state_dict(), "stage": stage}, paths[stage])
    rebuilt = build_policy(cfg, StageCheckpoints(str(paths["cae"]), str(paths["bc"])))
    np.testing.assert_array_equal(act(rebuilt), act(policy))


def test_weights_of_another_network_fail_naming_keys(trained_like, compose_cfg):
    _, policy = trained_like
    with pytest.raises(RuntimeError, match="size mismatch|Missing key"):
        build_policy(compose_cfg(*SMALL, "fusion=flatten", "policy=fcn"), portable_weights(policy))


def test_a_saved_policy_describes_itself(trained_like, tmp_path):
    """No composed config: the file holds the sections and the normalisers."""
    _, policy = trained_like
    path = policy.save(tmp_path / "policy.pt")
    loaded = Policy.from_checkpoint(path)
    np.testing.assert_array_equal(act(loaded), act(policy))
    torch.testing.assert_close(loaded.net.action_norm.mean, policy.net.action_norm.mean)
    assert loaded.config == policy.config
    assert loaded.config["preprocess"]["image_size"] == 32


def test_a_policy_saved_before_a_key_existed_reads_it_as_it_was(trained_like, tmp_path):
    _, policy = trained_like
    del policy.config["policy"]["ssim_feature"]  # as a policy.pt of 2026-12-23 holds it
    loaded = Policy.from_checkpoint(policy.save(tmp_path / "policy.pt"))
    assert loaded.net.ssim_feature == "ssim" == loaded.config["policy"]["ssim_feature"]
    np.testing.assert_array_equal(act(loaded), act(policy))


def test_a_frozen_tactile_policy_keeps_its_stream(compose_cfg, tmp_path):
    cfg = compose_cfg(*SMALL, "variant=frozen_tactile")
    policy = Policy.from_config(cfg)
    loaded = Policy.from_checkpoint(policy.save(tmp_path / "policy.pt"))
    assert type(loaded.tactile) is type(policy.tactile) is FrozenTactile
    np.testing.assert_array_equal(act(loaded), act(policy))


@pytest.mark.parametrize("target", ["os.system", "tactile_lfd.models.factory.torch.save",
                                    "tactile_lfd.models.checkpoints.Path"])
def test_a_config_naming_other_code_is_refused(trained_like, tmp_path, target):
    _, policy = trained_like
    policy.config["fusion"]["module"]["_target_"] = target
    with pytest.raises(CheckpointError, match="refused"):
        Policy.from_checkpoint(policy.save(tmp_path / "policy.pt"))


def test_a_bare_state_dict_is_not_a_saved_policy(trained_like, tmp_path):
    _, policy = trained_like
    torch.save(portable_weights(policy), tmp_path / "weights.pt")
    with pytest.raises(CheckpointError, match="not a saved policy"):
        Policy.from_checkpoint(tmp_path / "weights.pt")


def test_a_cae_checkpoint_describes_itself(trained_like, tmp_path):
    cfg, policy = trained_like
    module = CAEModule(policy.encoder, instantiate(cfg.encoder.optimizer),
                       {"encoder": {"net": plain_config(cfg.encoder.net)}})
    checkpoint = {"state_dict": module.state_dict(), "stage": "cae"}
    module.on_save_checkpoint(checkpoint)
    torch.save(checkpoint, tmp_path / "cae.ckpt")
    encoder = ConvAutoencoder.from_checkpoint(tmp_path / "cae.ckpt")
    images = torch.randint(0, 2, (3, 1, 32, 32)).float()
    torch.testing.assert_close(encoder.encode(images), policy.encoder.encode(images))
