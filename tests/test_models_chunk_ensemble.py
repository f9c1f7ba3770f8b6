"""How a chunked policy's chunks become commands: temporal ensembling and replanning."""

import numpy as np
import pytest
import torch

from tactile_lfd.models.chunk_ensemble import ChunkEnsemble
from tactile_lfd.testing.toy_data import toy_episodes, toy_policy

torch.set_num_threads(1)


def chunks(count: int, frames: int = 4) -> list[np.ndarray]:
    """``count`` distinct ``(frames, 12)`` chunks."""
    return [np.arange(frames * 12, dtype=np.float32).reshape(frames, 12) + 100 * i
            for i in range(count)]


def test_replanning_every_second_step_blends_the_live_chunks_by_their_age():
    a, b, c = chunks(3)
    ensemble = ChunkEnsemble(chunk=4, decay=0.5, replan_every=2)
    out = [ensemble.command(a), ensemble.command(None), ensemble.command(b),
           ensemble.command(None), ensemble.command(c)]
    np.testing.assert_allclose(out[0], a[0])
    np.testing.assert_allclose(out[1], a[1])  # open loop: the chunk of step 0, a step on
    w = np.exp(-1.0)  # exp(0.5 * (age - oldest age)): the newer chunk 2 steps younger
    np.testing.assert_allclose(out[2], (w * b[0] + a[2]) / (1 + w), rtol=1e-6)
    np.testing.assert_allclose(out[3], (w * b[1] + a[3]) / (1 + w), rtol=1e-6)
    # step 4: a is 4 steps old, past its last frame, and no longer counts
    np.testing.assert_allclose(out[4], (w * c[0] + b[2]) / (1 + w), rtol=1e-6)


def test_replanning_once_a_chunk_executes_each_chunk_as_it_is():
    a, b = chunks(2, frames=3)
    ensemble = ChunkEnsemble(chunk=3, decay=0.05, replan_every=3)
    commands = [ensemble.command(a if t == 0 else b if t == 3 else None) for t in range(6)]
    np.testing.assert_array_equal(np.stack(commands), np.concatenate([a, b]))


def test_every_step_is_temporal_ensembling_over_the_last_k_chunks():
    cs = chunks(5, frames=3)
    ensemble = ChunkEnsemble(chunk=3, decay=0.05)
    commands = [ensemble.command(c) for c in cs]
    weights = np.exp(0.05 * (np.arange(3) - 2))  # ages 0, 1, 2 at step 4
    expected = weights @ np.stack([cs[4][0], cs[3][1], cs[2][2]]) / weights.sum()
    np.testing.assert_allclose(commands[4], expected, rtol=1e-6)


def test_a_chunk_given_off_its_step_or_missing_on_it_is_an_error():
    a, b = chunks(2)
    ensemble = ChunkEnsemble(chunk=4, decay=0.0, replan_every=2)
    with pytest.raises(ValueError, match="step 0: a chunk is due every 2 steps, got none"):
        ensemble.command(None)
    ensemble.command(a)
    with pytest.raises(ValueError, match="step 1: .* got one"):
        ensemble.command(b)


@pytest.mark.parametrize("replan_every", [0, 5])
def test_replanning_outside_a_chunk_fails_naming_the_key(replan_every):
    with pytest.raises(ValueError, match=rf"policy.replan_every={replan_every}: must lie in "
                                         r"\[1, policy.chunk=4\]"):
        ChunkEnsemble(chunk=4, decay=0.0, replan_every=replan_every)


def test_a_replanning_policy_reads_its_observation_only_when_it_replans(compose_cfg):
    demos = toy_episodes(demos=3, cae_trials=0, frames=6)
    cfg = compose_cfg("encoder=cae_small", "policy.chunk=3", "policy.replan_every=3")
    policy, _ = toy_policy(cfg, demos)
    episode = demos[0]

    def actions(proprio_between: np.ndarray | None) -> np.ndarray:
        memory, out = policy.memory(), []
        for t in range(6):
            proprio = episode.proprio[t] if proprio_between is None or t % 3 == 0 \
                else proprio_between
            out.append(policy.act_batch(episode.tactile[t][None], episode.ssim[t][None],
                                        proprio[None], [memory])[0])
        return np.stack(out)

    along, perturbed = actions(None), actions(episode.proprio[0] + 0.05)
    np.testing.assert_array_equal(along, perturbed)  # steps 1, 2, 4, 5 run open loop
    with torch.no_grad():
        p = torch.as_tensor(episode.proprio[3])[None]
        memory = policy.memory()
        policy.chunk_batch(episode.tactile[:1], episode.ssim[:1], episode.proprio[:1], [memory])
        chunk = policy.chunk_batch(episode.tactile[3][None], episode.ssim[3][None],
                                   p.numpy(), [memory])[0]
    np.testing.assert_allclose(along[3:], chunk, rtol=1e-5, atol=1e-6)


def test_episodes_replanning_at_other_steps_act_in_a_batch_as_alone(compose_cfg):
    demos = toy_episodes(demos=2, cae_trials=0, frames=6)
    cfg = compose_cfg("encoder=cae_small", "policy.chunk=3", "policy.replan_every=2")
    policy, _ = toy_policy(cfg, demos)

    def alone(episode) -> np.ndarray:
        memory = policy.memory()
        return np.stack([policy.act_batch(episode.tactile[t][None], episode.ssim[t][None],
                                          episode.proprio[t][None], [memory])[0]
                         for t in range(6)])

    expected = [alone(e) for e in demos]
    memories, together = [policy.memory(), policy.memory()], [[], []]
    for t in range(7):  # the second episode starts a step later: it replans on odd steps
        live = [(i, t - i) for i in range(2) if 0 <= t - i < 6]
        inputs = [np.stack([getattr(demos[i], part)[s] for i, s in live])
                  for part in ("tactile", "ssim", "proprio")]
        for (i, _), action in zip(live, policy.act_batch(*inputs, [memories[i] for i, _ in live]),
                                  strict=True):
            together[i].append(action)
    for reference, many in zip(expected, together, strict=True):
        np.testing.assert_array_equal(np.stack(many), reference)
