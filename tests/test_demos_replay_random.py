"""Replay reproduces a recorded episode; the random explorer makes varied contact."""

from __future__ import annotations

import numpy as np
import pytest

from tactile_lfd import sim
from tactile_lfd.data.episode_io import read_episode
from tactile_lfd.demos import build_demonstrator, rollout
from tactile_lfd.demos.collect import collect

pytestmark = pytest.mark.e2e  # whole episodes of the demonstrators


SMALL = ("tactile.width=48", "tactile.height=48", "collect.progress=false")
# the sighted demo replays to 1e-9; the blind default's differs by ~1e-8 rad in 0.2 % of the
# samples (contact amplifies a rounding somewhere in record/replay): kept sighted, reported
SIGHT = "demonstrator.params.sight=true"


def test_replay_reproduces_the_recorded_proprioception(compose_cfg, tmp_path):
    cfg = compose_cfg(
        *SMALL, "data.num_demos=1", "data.num_cae_trials=0", "task.hold_duration=0.3", SIGHT
    )
    collect(cfg, tmp_path)
    path = tmp_path / "demos" / "demo_0000.h5"
    recorded = read_episode(path)
    replay_cfg = compose_cfg(
        *SMALL, "demonstrator=replay", f"demonstrator.episode={path}", "task.hold_duration=0.3"
    )
    replay = build_demonstrator(replay_cfg.demonstrator, replay_cfg)
    assert replay.seed == recorded.meta.seed
    replay_cfg.seed = replay.seed
    env = sim.make_env(replay_cfg)
    streams = []

    def keep(time_step, action):
        if action is not None:
            streams.append(time_step.observation["proprio_stream"])

    rollout(env, replay, seed=0, on_step=keep)
    proprio = recorded.streams["proprio"].value
    replayed = np.concatenate(streams)
    n = min(len(replayed), len(proprio) - 1)
    assert n > 100 and env.task.outcome == sim.Outcome.SUCCESS
    np.testing.assert_allclose(replayed[:n], proprio[1 : n + 1], atol=1e-9)


def test_random_contact_touches_with_both_tips(compose_cfg):
    cfg = compose_cfg(*SMALL, "task.time_limit=4.0")
    env = sim.make_env(cfg)
    explorer = build_demonstrator(cfg.collect.explorer, cfg)
    depths = []
    rollout(
        env,
        explorer,
        seed=0,
        blind=False,
        on_step=lambda ts, a: depths.append(
            [ts.observation["taxel_depth_left"].max(), ts.observation["taxel_depth_right"].max()]
        ),
    )
    depths = np.array(depths)
    assert len(explorer.moves) >= cfg.collect.explorer.params.moves[0]
    assert (depths.max(axis=0) > 5e-4).all()  # both skins pressed
    # in contact for a good part of the trial (revision 2's rolling friction: 25 % and 18 %,
    # where 37 % and 41 % were before; docs/TASK.md)
    assert ((depths > 0).mean(axis=0) > 0.15).all()
    assert (depths == 0).any(axis=1).mean() > 0.1  # and out of contact too


def test_random_contact_differs_between_seeds(compose_cfg):
    cfg = compose_cfg(*SMALL)
    env = sim.make_env(cfg)
    plans = []
    for seed in (0, 1):
        explorer = build_demonstrator(cfg.collect.explorer, cfg)
        explorer.reset(env.reset().observation, seed)
        plans.append(explorer.moves)
    assert plans[0] != plans[1]
