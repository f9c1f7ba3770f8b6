"""The closed-loop Policy: same numbers as training, frozen touch honoured in control."""

import numpy as np
import pytest
import torch
from hydra.utils import instantiate

from tactile_lfd.models.datamodules import DemoDataModule, heldout_split, split_by_episode
from tactile_lfd.models.latents import encode_episodes
from tactile_lfd.models.policy import Policy
from tactile_lfd.models.schema import SplitConfig
from tactile_lfd.models.toy_data import toy_episodes
from tactile_lfd.models.training import build_bc_net

torch.set_num_threads(1)


@pytest.fixture(scope="module")
def demos():
    return toy_episodes(demos=3, cae_trials=0, frames=6)


def build(compose_cfg, demos, *overrides):
    cfg = compose_cfg("encoder=cae_small", *overrides)
    torch.manual_seed(0)
    encoder, net = instantiate(cfg.encoder.net), build_bc_net(cfg, (16, 16, 16))
    tactile = instantiate(cfg.policy.tactile)
    latents = encode_episodes(encoder, demos) if net.uses_tactile else None
    data = DemoDataModule(demos, latents, tactile, split=SplitConfig(0.3, 0.0, 0), batch_size=4)
    net.fit_normalizers(data.train_arrays())
    return Policy(encoder, net, tactile), data


def act(policy, episode, t, proprio=None):
    return policy.act(
        episode.tactile[t, 0],
        episode.tactile[t, 1],
        episode.ssim[t],
        episode.proprio[t] if proprio is None else proprio,
    )


@pytest.mark.parametrize("variant", ["proposed", "frozen_tactile", "proprio_only", "flatten"])
def test_act_matches_the_training_path(compose_cfg, demos, variant):
    policy, data = build(compose_cfg, demos, f"variant={variant}")
    item = data.datasets["train"][1]  # frame 1 of the first training episode
    first = next(e for e in demos if e.name == data.split_names["train"][0])
    with torch.no_grad():
        predicted = policy.net(item["latents"][None], item["ssim"][None], item["proprio"][None])
        expected = policy.net.decode(predicted, item["proprio"][None])[0]
    policy.reset()
    act(policy, first, 0)
    action = act(policy, first, 1)
    assert action.shape == (12,) and action.dtype == np.float32
    np.testing.assert_allclose(action, expected.numpy(), rtol=1e-4, atol=1e-5)


def test_frozen_touch_holds_the_first_frame_until_reset(compose_cfg, demos):
    policy, _ = build(compose_cfg, demos, "variant=frozen_tactile")
    episode, proprio = demos[0], demos[0].proprio[0]
    policy.reset()
    start = act(policy, episode, 0, proprio)
    np.testing.assert_array_equal(act(policy, episode, 3, proprio), start)
    policy.reset()
    assert not np.array_equal(act(policy, episode, 3, proprio), start)


def test_live_touch_changes_the_action(compose_cfg, demos):
    policy, _ = build(compose_cfg, demos)
    episode, proprio = demos[0], demos[0].proprio[0]
    assert not np.array_equal(act(policy, episode, 0, proprio), act(policy, episode, 3, proprio))


def test_binary_images_in_0_255_are_read_as_0_1(compose_cfg, demos):
    policy, _ = build(compose_cfg, demos)
    e = demos[0]
    np.testing.assert_array_equal(
        policy.act(e.tactile[2, 0] * 255, e.tactile[2, 1] * 255, e.ssim[2], e.proprio[2]),
        act(policy, e, 2),
    )


def test_split_is_by_episode_and_reproducible():
    names = [f"demo_{i}" for i in range(5)]
    split = split_by_episode(names, 0.2, 0.2, seed=3)
    assert sorted(sum(split.values(), [])) == names
    assert [len(split[k]) for k in ("train", "val", "test")] == [3, 1, 1]
    assert split == split_by_episode(names, 0.2, 0.2, seed=3)
    with pytest.raises(ValueError, match="2 episodes"):
        split_by_episode(names[:2], 0.5, 0.5, seed=0)


def test_heldout_demos_validate_and_test_and_are_never_trained_on():
    names = ["demo_0000", "demo_0001", "demo_1000", "demo_1001"]
    split = heldout_split(names, ["demo_1000", "demo_1001"])
    assert split == {"train": ["demo_0000", "demo_0001"], "val": ["demo_1000"],
                     "test": ["demo_1001"]}
    with pytest.raises(ValueError, match="demo_1002"):
        heldout_split(names, ["demo_1002"])
    with pytest.raises(ValueError, match="none is left"):
        heldout_split(names[:1], names[:1])


def test_datamodule_never_mixes_frames_of_one_episode(compose_cfg, demos):
    _, data = build(compose_cfg, demos)
    sizes = {part: len(ds) for part, ds in data.datasets.items()}
    assert sizes == {"train": 12, "val": 6, "test": 0}


@pytest.mark.parametrize("target", ["delta", "absolute"])
def test_decode_undoes_the_targets(compose_cfg, demos, target):
    policy, data = build(compose_cfg, demos, f"policy.target={target}")
    net, arrays = policy.net, data.train_arrays()
    action, proprio = arrays["action"], arrays["proprio"]
    normalised = net.action_norm(net.targets(action, proprio))
    torch.testing.assert_close(net.decode(normalised, proprio), action, rtol=1e-5, atol=1e-6)


def test_delta_target_is_the_displacement_and_its_command_follows_the_proprio(
    compose_cfg, demos
):
    policy, data = build(compose_cfg, demos, "policy.target=delta")
    net, arrays = policy.net, data.train_arrays()
    assert net.target == "delta"
    displacement = arrays["action"] - arrays["proprio"]
    torch.testing.assert_close(net.targets(arrays["action"], arrays["proprio"]), displacement)
    torch.testing.assert_close(net.action_norm.mean, displacement.mean(0))
    # the same tactile input at a shifted measured pose: only the proprio input changes,
    # and the command keeps its displacement from the pose when the head ignores it
    torch.nn.init.zeros_(net.head.fcn[-1].weight)
    episode = demos[0]
    moved = episode.proprio[2] + np.float32(0.01)
    policy.reset()
    np.testing.assert_allclose(
        act(policy, episode, 2, moved) - act(policy, episode, 2),
        np.full(12, 0.01, np.float32),
        atol=1e-6,
    )


def test_step_fraction_executes_part_of_the_displacement(compose_cfg, demos):
    policy, data = build(compose_cfg, demos, "policy.target=delta", "policy.step_fraction=0.25")
    net, arrays = policy.net, data.train_arrays()
    action, proprio = arrays["action"], arrays["proprio"]
    normalised = net.action_norm(net.targets(action, proprio))
    torch.testing.assert_close(net.decode(normalised, proprio),
                               proprio + 0.25 * (action - proprio), rtol=1e-5, atol=1e-6)
    with pytest.raises(ValueError, match="only with policy.target=delta"):
        build_bc_net(compose_cfg("encoder=cae_small", "policy.step_fraction=0.5"), (16, 16, 16))


def test_unknown_target_fails_when_built(compose_cfg):
    cfg = compose_cfg("encoder=cae_small", "policy.target=velocity")
    with pytest.raises(ValueError, match="policy.target='velocity'"):
        build_bc_net(cfg, (16, 16, 16))
