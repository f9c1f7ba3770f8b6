"""A small real closed-loop evaluation: parallel runs agree, failures are counted, videos play.

The agents here are real demonstrators (``_target_`` of ``cfg.demonstrator``, built in the
workers as the scripted expert is): one holds the home pose, one raises on even seeds.
"""

import dataclasses
import json
import time

import cv2
import numpy as np
import pytest
import torch
from hydra.utils import instantiate
from omegaconf import open_dict

from tactile_lfd.evaluation.agents import Agent, ExpertAgent, expert_agent, policy_agent
from tactile_lfd.evaluation.episode import run_episode
from tactile_lfd.evaluation.protocols import plan
from tactile_lfd.evaluation.runner import evaluate, evaluate_stage
from tactile_lfd.models.policy import Policy

pytestmark = pytest.mark.e2e  # closed-loop episodes in worker processes


TINY = ("tactile.width=64", "tactile.height=48", "preprocess.image_size=32",
        "encoder=cae_small", "eval.time_limit=0.25", "eval.progress=false",
        "eval.video.width=96", "eval.video.height=64")


class HoldPose:
    """Holds the end-effectors at the episode's first measured pose."""

    name = "hold"

    def __init__(self, tactile, control_dt):
        self.pose = None

    def reset(self, observation, seed):
        self.pose = np.array(observation["proprio"])

    def __call__(self, observation):
        return self.pose


class FailsOnEvenSeeds(HoldPose):
    """Holds the pose, but raises on the third step of episodes with an even seed."""

    name = "fails_on_even_seeds"

    def reset(self, observation, seed):
        super().reset(observation, seed)
        self.seed, self.steps = seed, 0

    def __call__(self, observation):
        self.steps += 1
        if self.seed % 2 == 0 and self.steps == 3:
            raise RuntimeError(f"lost at step {self.steps}")
        return self.pose


class RunsAwayOnOddSeeds(HoldPose):
    """Holds the pose, but takes 0.2 s of wall-clock time per step on odd seeds."""

    name = "runs_away_on_odd_seeds"

    def reset(self, observation, seed):
        super().reset(observation, seed)
        self.slow = seed % 2 == 1

    def __call__(self, observation):
        if self.slow:
            time.sleep(0.2)
        return self.pose


@pytest.fixture
def tiny_cfg(compose_cfg):
    """The real config, shrunk; ``agent=`` a demonstrator class makes it the expert."""
    def make(*overrides, agent=None):
        cfg = compose_cfg(*TINY, *overrides)
        if agent is not None:
            cfg.eval.agent = "expert"
            with open_dict(cfg):
                cfg.demonstrator = {"_target_": f"{__name__}.{agent.__name__}"}
        return cfg
    return make


def without_timing(records):
    return [{k: v for k, v in r.items() if k != "seconds"} for r in records]


def test_one_and_two_workers_give_identical_results(tiny_cfg, tmp_path):
    cfg = tiny_cfg("eval.protocols=[initial_pose,unseen_objects]", "eval.episodes=2",
                   "eval.video.per_protocol=1")
    torch.manual_seed(0)
    policy = Policy.from_config(cfg)
    # untrained, but its outputs are millimetres about the home pose: episodes run their course
    policy.net.action_norm.mean.copy_(torch.tensor(list(cfg.robot.home_pose)))
    policy.net.action_norm.std.fill_(1e-3)
    weights = policy.save(tmp_path / "policy.pt")
    runs = {}
    for workers in (1, 2):
        cfg.eval.workers = workers
        run_dir = tmp_path / f"w{workers}"
        runs[workers] = (evaluate(cfg, weights, run_dir),
                         json.loads((run_dir / "eval" / "episodes.json").read_text()))
    assert runs[1][0] == runs[2][0]
    assert without_timing(runs[1][1]) == without_timing(runs[2][1])
    results, records = runs[2]
    assert set(results) == {"initial_pose", "unseen_objects"}
    for entry in results.values():
        assert entry["episodes"] == 2
        assert sum(entry["failures"].values()) == 2 - entry["successes"]
        assert entry["ci95"][0] <= entry["success_rate"] <= entry["ci95"][1]
    assert set(results["unseen_objects"]["groups"]) == {"marker", "aa_battery"}
    assert [r["steps"] for r in records] == [15] * 4  # 0.25 s at 60 Hz


def test_videos_show_the_scene_beside_both_tactile_frames(tiny_cfg, tmp_path):
    cfg = tiny_cfg("eval.protocols=[regrasp]", "eval.episodes=2",
                   "eval.workers=1", "eval.video.per_protocol=1", "eval.video.stride=3",
                   agent=HoldPose)
    [video] = evaluate(cfg, None, tmp_path)["regrasp"]["videos"]
    capture = cv2.VideoCapture(str(tmp_path / video))
    frames = int(capture.get(cv2.CAP_PROP_FRAME_COUNT))
    ok, frame = capture.read()
    capture.release()
    # 0.25 s at 60 Hz: 15 steps + the first observation, every 3rd -> 6 frames
    assert ok and frames == 6
    # 96 px of scene, the 64x48 tactile frames scaled to height 32 (43 px wide), 1 px pad
    assert frame.shape == (64, 96 + 43 + 1, 3)


def _four_mixed_episodes(tiny_cfg, tmp_path, agent, *overrides):
    """Four initial-pose episodes of ``agent``, whose seeds mix odd and even ones.

    Returns:
        The seeds, the protocol's ``results.json`` entry and the episodes' records.
    """
    cfg = tiny_cfg("eval.protocols=[initial_pose]", "eval.episodes=4", "eval.workers=1",
                   "eval.video.per_protocol=0", *overrides, agent=agent)
    seeds = [spec.seed for spec in plan(cfg)]
    assert 0 < sum(s % 2 == 0 for s in seeds) < 4  # the plan mixes both kinds
    entry = evaluate(cfg, None, tmp_path)["initial_pose"]
    records = json.loads((tmp_path / "eval" / "episodes.json").read_text())
    return seeds, entry, records


def test_an_agent_that_raises_is_a_failure_with_its_reason_and_the_evaluation_goes_on(
    tiny_cfg, tmp_path
):
    seeds, entry, records = _four_mixed_episodes(
        tiny_cfg, tmp_path, FailsOnEvenSeeds, "eval.start_method=forkserver")
    raised = sum(s % 2 == 0 for s in seeds)
    assert entry["episodes"] == 4
    assert entry["failures"]["RuntimeError: lost at step 3"] == raised
    assert entry["failures"]["timeout"] == 4 - raised  # holding still never lifts it
    assert [r["steps"] for r in records] == [2 if s % 2 == 0 else 15 for s in seeds]


def test_run_episode_in_process_records_the_exception(tiny_cfg, tmp_path):
    cfg = tiny_cfg("eval.episodes=1", "eval.protocols=[pushes]", "eval.video.per_protocol=0")
    [spec] = plan(cfg)
    agent = ExpertAgent(FailsOnEvenSeeds(None, None))
    record = run_episode(cfg, dataclasses.replace(spec, seed=2), agent, tmp_path)
    assert record.outcome == "RuntimeError: lost at step 3" and not record.success


def test_policy_agent_needs_weights(tiny_cfg, tmp_path):
    with pytest.raises(ValueError, match="needs the policy"):
        evaluate(tiny_cfg(), None, tmp_path)


def test_evaluate_stage_finds_the_runs_checkpoints(tiny_cfg, tmp_path, save_stage_checkpoints):
    cfg = tiny_cfg("eval.protocols=[regrasp]", "eval.episodes=1", "eval.workers=1",
                   "eval.video.per_protocol=0")
    with pytest.raises(FileNotFoundError, match="train_cae"):
        evaluate_stage(cfg, tmp_path, {})
    policy = Policy.from_config(cfg)
    optimizer = instantiate(cfg.encoder.optimizer)
    results = save_stage_checkpoints(policy, tmp_path, optimizer)
    entry = evaluate_stage(cfg, tmp_path, results)["regrasp"]
    assert entry["episodes"] == 1 and entry["agent"] == "policy"


def test_an_episode_past_its_wall_time_limit_is_a_failure_and_the_evaluation_goes_on(
    tiny_cfg, tmp_path
):
    seeds, entry, records = _four_mixed_episodes(
        tiny_cfg, tmp_path, RunsAwayOnOddSeeds, "eval.wall_time_limit=1.0")
    runaways = sum(s % 2 == 1 for s in seeds)
    assert entry["failures"] == {"wall_time_limit": runaways, "timeout": 4 - runaways}
    for seed, record in zip(seeds, records, strict=True):  # 0.25 s at 60 Hz: 15 steps
        assert record["steps"] == 15 or (seed % 2 and record["steps"] <= 5)  # 0.2 s a step


class ExpertActsPolicyWatches(Agent):
    """The scripted expert drives (it grasps: the tips touch); the policy watches each step.

    Attributes:
        actions: The policy's action of every step, ``(12,)`` each.
        repeated: Per step and sensor, whether its binary image was the step before's.
    """

    name = "expert_acts_policy_watches"

    def __init__(self, expert, watcher):
        self.expert, self.watcher = expert, watcher
        self.actions, self.repeated = [], []

    def reset(self, observation, seed):
        self.expert.reset(observation, seed)
        self.watcher.reset(observation, seed)

    def act(self, observation):
        last = self.watcher.policy._memory.images
        self.actions.append(self.watcher.act(observation))
        images = self.watcher.policy._memory.images
        if last is not None:
            self.repeated.append([np.array_equal(images[s], last[s]) for s in range(2)])
        return self.expert.act(observation)


def test_the_policy_acts_alike_bit_for_bit_whether_it_keeps_latents_or_not(tiny_cfg, tmp_path):
    overrides = ("eval.protocols=[initial_pose]", "eval.episodes=1", "eval.time_limit=1.5")
    cfg = tiny_cfg(*overrides, "eval.video.per_protocol=0")
    [spec] = plan(cfg)
    torch.manual_seed(0)
    weights = Policy.from_config(cfg).cpu_state_dict()
    runs = {}
    for keep in (True, False):
        cfg.eval.keep_latents = keep
        agent = ExpertActsPolicyWatches(expert_agent(cfg), policy_agent(cfg, weights))
        assert agent.watcher.policy.keep_latents is keep
        record = run_episode(cfg, spec, agent, tmp_path)
        runs[keep] = record, np.stack(agent.actions), np.array(agent.repeated)
    (kept, kept_actions, repeated), (encoded, encoded_actions, _) = runs[True], runs[False]
    assert 0 < repeated.sum() < repeated.size  # images repeat and change: both paths ran
    assert kept.outcome == encoded.outcome and kept.steps == encoded.steps == len(kept_actions)
    np.testing.assert_array_equal(kept_actions, encoded_actions)
