"""tools/seed_ensemble.py: the members' mean chunk, ensembled over time as one policy's."""

import copy

import numpy as np
import pytest
import torch

from tactile_lfd.evaluation.agents import PolicyAgent
from tactile_lfd.testing.tools import load_tool
from tactile_lfd.testing.toy_data import toy_episodes, toy_policy

seed_ensemble = load_tool("seed_ensemble")


class EpisodeFeatures:
    """Stands for the preprocessing: gives the recorded episode's images and SSIM of step t."""

    def __init__(self, episode) -> None:
        self.episode = episode

    def reset(self) -> None:
        pass

    def __call__(self, left, right):
        return self.episode.tactile[left], self.episode.ssim[left]


def agent(policy, episode):
    return PolicyAgent(policy, EpisodeFeatures(episode))


def run(ensemble, episode):
    ensemble.reset({}, 0)
    return np.stack([ensemble.act({"tactile_left": t, "tactile_right": t,
                                   "proprio": episode.proprio[t]})
                     for t in range(len(episode.time))])


@pytest.fixture(scope="module")
def demos():
    return toy_episodes(demos=3, cae_trials=0, frames=6)


def build(compose_cfg, demos, chunk: int, ensemble_decay: float = 0.0):
    values = {"policy.chunk": chunk, "policy.ensemble_decay": ensemble_decay}
    return toy_policy(compose_cfg("encoder=cae_small", values=values), demos)


def test_an_ensemble_of_one_policy_twice_acts_as_that_policy(compose_cfg, demos):
    policy, _ = build(compose_cfg, demos, chunk=3, ensemble_decay=0.05)
    episode = demos[0]
    ensemble = seed_ensemble.SeedEnsemble([agent(policy, episode),
                                           agent(copy.deepcopy(policy), episode)])
    policy.reset()
    alone = np.stack([policy.act(episode.tactile[t, 0], episode.tactile[t, 1], episode.ssim[t],
                                 episode.proprio[t]) for t in range(len(episode.time))])
    np.testing.assert_allclose(run(ensemble, episode), alone, rtol=1e-6, atol=1e-7)


def test_two_members_act_on_their_mean_chunk(compose_cfg, demos):
    episode = demos[0]
    first, _ = build(compose_cfg, demos, chunk=3, ensemble_decay=0.05)
    second = copy.deepcopy(first)
    with torch.no_grad():
        for p in second.net.head.parameters():
            p.add_(0.1 * torch.randn_like(p))
    ensemble = seed_ensemble.SeedEnsemble([agent(first, episode), agent(second, episode)])
    actions = run(ensemble, episode)
    # the first step has one chunk: its first command is the mean of the members' first
    chunks = [m.policy.chunk_batch(episode.tactile[:1], episode.ssim[:1], episode.proprio[:1],
                                   [m.policy.memory()])[0] for m in ensemble.members]
    np.testing.assert_allclose(actions[0], (chunks[0][0] + chunks[1][0]) / 2, rtol=1e-5)
    assert not np.allclose(chunks[0], chunks[1])


def test_members_of_other_chunk_lengths_are_refused(compose_cfg, demos):
    episode = demos[0]
    short, _ = build(compose_cfg, demos, chunk=2)
    long, _ = build(compose_cfg, demos, chunk=3)
    with pytest.raises(ValueError, match="--policies"):
        seed_ensemble.SeedEnsemble([agent(short, episode), agent(long, episode)])
    with pytest.raises(ValueError, match="--policies"):
        seed_ensemble.SeedEnsemble([agent(short, episode)])
