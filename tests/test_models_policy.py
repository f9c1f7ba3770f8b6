"""The closed-loop Policy: same numbers as training, frozen touch honoured in control."""

import copy
from collections import deque

import numpy as np
import pytest
import torch
from hydra.errors import ConfigCompositionException
from omegaconf import OmegaConf

from tactile_lfd.models.bc_net import build_bc_net
from tactile_lfd.models.cae import unit_input
from tactile_lfd.models.datamodules import (
    action_chunks,
    heldout_split,
    split_by_episode,
)
from tactile_lfd.models.policy import policy_config
from tactile_lfd.testing.toy_data import toy_episodes, toy_policy

torch.set_num_threads(1)


@pytest.fixture(scope="module")
def demos():
    return toy_episodes(demos=3, cae_trials=0, frames=6)


def build(compose_cfg, demos, *overrides, **policy):
    """A policy with fitted normalisers, of the small encoder's config with ``overrides``
    and the ``policy.<key>`` values ``policy``; one-frame chunks unless ``chunk`` is given
    (so that the command is the network's output, not a blend of steps)."""
    values = {f"policy.{key}": value for key, value in {"chunk": 1, **policy}.items()}
    return toy_policy(compose_cfg("encoder=cae_small", *overrides, values=values), demos)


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
        expected = policy.net.decode(predicted, item["proprio"][None])[0, 0]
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
    policy, data = build(compose_cfg, demos, target=target)
    net, arrays = policy.net, data.train_arrays()
    action, proprio = arrays["action"], arrays["proprio"]
    normalised = net.action_norm(net.targets(action, proprio)).flatten(1)
    torch.testing.assert_close(net.decode(normalised, proprio), action, rtol=1e-5, atol=1e-6)


def test_delta_target_is_the_displacement_and_its_command_follows_the_proprio(
    compose_cfg, demos
):
    policy, data = build(compose_cfg, demos, target="delta")
    net, arrays = policy.net, data.train_arrays()
    assert net.target == "delta"
    displacement = arrays["action"] - arrays["proprio"][:, None]
    torch.testing.assert_close(net.targets(arrays["action"], arrays["proprio"]), displacement)
    torch.testing.assert_close(net.action_norm.mean, displacement.mean((0, 1)))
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
    policy, data = build(compose_cfg, demos, target="delta", step_fraction=0.25)
    net, arrays = policy.net, data.train_arrays()
    action, proprio = arrays["action"], arrays["proprio"]
    normalised = net.action_norm(net.targets(action, proprio)).flatten(1)
    torch.testing.assert_close(net.decode(normalised, proprio),
                               proprio[:, None] + 0.25 * (action - proprio[:, None]),
                               rtol=1e-5, atol=1e-6)
    with pytest.raises(ValueError, match="only with policy.target=delta"):
        build_bc_net(compose_cfg("encoder=cae_small", values={"policy.step_fraction": 0.5}),
                     (16, 16, 16))


def test_unknown_target_fails_when_composed_and_when_built(compose_cfg):
    with pytest.raises(ConfigCompositionException, match="policy.target"):
        compose_cfg("encoder=cae_small", "policy.target=velocity")
    untyped = OmegaConf.create(OmegaConf.to_container(compose_cfg("encoder=cae_small")))
    untyped.policy.target = "velocity"
    with pytest.raises(ValueError, match="policy.target='velocity'"):
        build_bc_net(untyped, (16, 16, 16))


def test_log_dissimilarity_spreads_a_desk_touch_from_no_touch(compose_cfg, demos):
    policy, data = build(compose_cfg, demos, ssim_feature="log_dissimilarity")
    net, arrays = policy.net, data.train_arrays()
    ssim = torch.tensor([[1.0, 0.999], [0.99, 0.9]])
    feature = net.ssim_norm.feature(ssim)
    torch.testing.assert_close(feature, -torch.log10(1 - ssim + 1e-4), rtol=1e-6, atol=1e-6)
    assert feature[0, 0] == pytest.approx(4.0)
    # its normaliser is fitted on the feature, not on the SSIM, and inverts to the SSIM
    # (what the saliency's attribution takes the inputs through)
    torch.testing.assert_close(net.ssim_norm.mean,
                               net.ssim_norm.feature(arrays["ssim"]).mean(0))
    torch.testing.assert_close(net.ssim_norm.inverse(net.ssim_norm(ssim)), ssim,
                               rtol=1e-5, atol=1e-5)
    paper, _ = build(compose_cfg, demos)
    torch.testing.assert_close(paper.net.ssim_norm.mean, arrays["ssim"].mean(0))
    # a saved policy's config sections read the SSIM as the network was trained to
    saved = policy_config(compose_cfg("encoder=cae_small", "policy.ssim_feature=log_dissimilarity"))
    assert build_bc_net(OmegaConf.create(saved), (16, 16, 16)).ssim_feature == "log_dissimilarity"
    with pytest.raises(ConfigCompositionException, match="policy.ssim_feature"):
        compose_cfg("encoder=cae_small", "policy.ssim_feature=log")


def test_action_chunks_are_the_next_frames_and_hold_the_last():
    action = np.arange(4, dtype=np.float32)[:, None].repeat(12, 1)
    chunks = action_chunks(action, 3)
    assert chunks.shape == (4, 3, 12)
    np.testing.assert_array_equal(chunks[:, :, 0], [[0, 1, 2], [1, 2, 3], [2, 3, 3], [3, 3, 3]])


@pytest.mark.parametrize("target", ["delta", "absolute"])
def test_a_chunked_head_predicts_k_frames_and_decodes_them(compose_cfg, demos, target):
    policy, data = build(compose_cfg, demos, chunk=3, target=target)
    net, arrays = policy.net, data.train_arrays()
    action, proprio = arrays["action"], arrays["proprio"]
    assert action.shape[1:] == (3, 12)
    with torch.no_grad():
        assert net(arrays["latents"][:2], arrays["ssim"][:2], proprio[:2]).shape == (2, 36)
    normalised = net.action_norm(net.targets(action, proprio)).flatten(1)
    torch.testing.assert_close(net.decode(normalised, proprio), action, rtol=1e-5, atol=1e-6)


@pytest.mark.parametrize("decay", [0.0, 0.5])
def test_temporal_ensemble_blends_each_chunks_prediction_for_now(compose_cfg, demos, decay):
    policy, _ = build(compose_cfg, demos, chunk=3, ensemble_decay=decay)
    episode = demos[0]
    chunks = []
    with torch.no_grad():
        for t in range(4):  # the net's chunk of every step, as the policy computes it
            policy.reset()
            for s in range(t + 1):
                act(policy, episode, s)
            chunks.append(policy._memory.ensemble.chunks[0])
    policy.reset()
    actions = [act(policy, episode, t) for t in range(4)]
    np.testing.assert_allclose(actions[0], chunks[0][0], rtol=1e-5, atol=1e-6)
    # at step 3, the chunks of steps 3, 2, 1 predicted it at ages 0, 1, 2
    weights = np.exp(decay * np.arange(3))
    expected = (weights[0] * chunks[3][0] + weights[1] * chunks[2][1] + weights[2] * chunks[1][2])
    np.testing.assert_allclose(actions[3], expected / weights.sum(), rtol=1e-5, atol=1e-6)
    policy.reset()
    np.testing.assert_allclose(act(policy, episode, 0), actions[0], rtol=1e-6)


def test_chunk_below_one_fails_when_built(compose_cfg):
    with pytest.raises(ValueError, match="policy.chunk=0"):  # at compose
        compose_cfg("encoder=cae_small", "policy.chunk=0")
    cfg = compose_cfg("encoder=cae_small")
    cfg.policy.chunk = 0  # a config built in Python: the builder checks it too
    with pytest.raises(ValueError, match="policy.chunk=0"):
        build_bc_net(cfg, (16, 16, 16))


def per_step_reference(policy, images, ssim, proprio):
    """The actions of one episode as the policy computed them before it kept latents: both
    images of every step encoded together, the head on that one step, the ensemble."""
    chunks, out = deque(maxlen=policy.net.chunk), []
    tactile = copy.deepcopy(policy.tactile)
    tactile.reset()
    with torch.no_grad():
        for step_images, step_ssim, step_proprio in zip(images, ssim, proprio, strict=True):
            p, s = torch.as_tensor(step_proprio)[None], torch.as_tensor(step_ssim)[None]
            latents = policy.encoder.encode(unit_input(torch.as_tensor(step_images)[:, None]))
            latents, s = tactile.step(latents[None], s)
            chunk = policy.net.decode(policy.net(latents, s, p), p)[0].numpy()
            chunks.appendleft(chunk)
            ages = np.arange(len(chunks))
            weights = np.exp(policy.ensemble_decay * (ages - ages[-1]))
            predictions = np.stack([c[age] for c, age in zip(chunks, ages, strict=True)])
            out.append((weights @ predictions / weights.sum()).astype(np.float32))
    return np.stack(out)


def acted_alone(policy, images, ssim, proprio):
    """``policy.act`` along one episode's steps, from a reset: ``(T, 12)``."""
    policy.reset()
    steps = zip(images, ssim, proprio, strict=True)
    return np.stack([policy.act(i[0], i[1], s, p) for i, s, p in steps])


@pytest.mark.parametrize("variant", ["proposed", "frozen_tactile"])
def test_a_batch_of_episodes_acts_as_each_episode_alone_bit_for_bit(compose_cfg, demos, variant):
    policy, _ = build(compose_cfg, demos, f"variant={variant}", chunk=3, ensemble_decay=0.05)
    # three episodes whose frames repeat (kept latents) and change, on one sensor or both;
    # one ends early (drops out of the batch)
    frames = [[0, 0, 1, 1, 2, 2, 3], [1, 2, 2, 2, 0, 5], [4, 4, 4, 3, 3, 1, 1]]
    episodes = []
    for e, order in zip(demos, frames, strict=True):
        images = e.tactile[order].copy()
        images[3, 1] = images[2, 1]  # one sensor repeats while the other changes
        episodes.append((images, e.ssim[order], e.proprio[order]))
    expected = [per_step_reference(policy, *episode) for episode in episodes]
    alone = [acted_alone(policy, *episode) for episode in episodes]
    memories = [policy.memory() for _ in episodes]
    together = [[] for _ in episodes]
    for t in range(max(len(images) for images, _, _ in episodes)):
        live = [i for i, (images, _, _) in enumerate(episodes) if t < len(images)]
        inputs = [np.stack([episodes[i][part][t] for i in live]) for part in range(3)]
        actions = policy.act_batch(*inputs, [memories[i] for i in live])
        for i, action in zip(live, actions, strict=True):
            together[i].append(action)
    policy.keep_latents = False
    every_image_encoded = [acted_alone(policy, *episode) for episode in episodes]
    for reference, one, many, encoded in zip(
        expected, alone, together, every_image_encoded, strict=True
    ):
        np.testing.assert_array_equal(one, reference)
        np.testing.assert_array_equal(np.stack(many), reference)
        np.testing.assert_array_equal(encoded, reference)
