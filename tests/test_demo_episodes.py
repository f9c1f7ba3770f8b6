"""tools/demo_episodes.py: agents rerun on the very episodes the demonstrations recorded."""


import numpy as np
import pytest
import torch

from tactile_lfd.demos.collect import collect
from tactile_lfd.evaluation.agents import AGENTS
from tactile_lfd.testing.tools import load_tool
from tactile_lfd.testing.toy_data import toy_episodes, toy_policy

demo_episodes = load_tool("demo_episodes")

SMALL = ("tactile.width=64", "tactile.height=64", "collect.progress=false",
         "data.num_demos=2", "data.num_heldout_demos=1", "data.num_cae_trials=0",
         "task.hold_duration=0.2")


@pytest.mark.e2e
@pytest.mark.parametrize("agent", ["expert", "replay"])
def test_the_expert_and_a_replay_reproduce_each_demonstration_step_for_step(
    compose_cfg, tmp_path, agent
):
    cfg = compose_cfg(*SMALL, f"data.root={tmp_path}", f"eval.agent={agent}")
    collect(cfg)
    episodes = demo_episodes.rerun_all(cfg, AGENTS[agent](cfg, None))
    assert {n: e["split"] for n, e in episodes.items()} == {
        "demo_0000": "train", "demo_0001": "train", "demo_1000": "heldout"}
    # the replay plays training demonstration i on episode i (on the held-out one, demo 0)
    reproduced = episodes if agent == "expert" else {
        n: e for n, e in episodes.items() if e["split"] == "train"}
    for name, episode in reproduced.items():
        assert episode["reproduced"] == episode["outcome"] == "success", name
        assert episode["reproduced_steps"] == episode["steps"] > 100, name
        assert episode["first_divergence_s"] is None, name  # the very same commands
        assert episode["distance_mm"] == {"0.5": 0.0, "1": 0.0, "1.5": 0.0, "2": 0.0}, name
        assert set(episode["height_mm"].values()) == {0.0}, name
    summary = demo_episodes.summary(episodes)
    assert summary["train"] == {"episodes": 2, "successes": 2, "outcomes": {"success": 2}}
    assert summary["heldout"]["episodes"] == 1


def test_divergence_is_where_the_commands_first_part_by_3_mm():
    demonstrated = np.zeros((90, 12))
    commands = demonstrated.copy()
    commands[45:, 8] = np.linspace(0, 0.006, 45)  # the right tip drifts 6 mm up from 0.75 s
    out = demo_episodes.divergence(commands[:80], demonstrated, 1 / 60)
    assert out["first_divergence_s"] == pytest.approx(68 / 60, abs=1e-3)  # past 3 mm
    assert out["distance_mm"]["0.5"] == 0.0 and out["distance_mm"]["1"] > 2.0
    assert set(out["distance_mm"]) == {"0.5", "1"}  # 80 steps: 1.5 s is past the end
    assert out["height_mm"]["1"] == pytest.approx(out["distance_mm"]["1"] / 2, abs=0.01)


def test_teacher_forced_measures_the_commands_against_the_demonstrations(compose_cfg):
    demos = toy_episodes(demos=3, cae_trials=0, frames=6)
    policy, _ = toy_policy(compose_cfg("encoder=cae_small", values={"policy.chunk": 1}), demos)
    last = policy.net.head.fcn[-1]
    torch.nn.init.zeros_(last.weight)
    torch.nn.init.zeros_(last.bias)  # every command is the targets' training mean
    mean = policy.net.action_norm.mean.numpy()
    out = demo_episodes.teacher_forced(policy, demos[0])
    error = (mean - demos[0].action) * 1e3
    distance = np.maximum(np.linalg.norm(error[:, :3], axis=1),
                          np.linalg.norm(error[:, 6:9], axis=1))
    assert out["median_mm"] == pytest.approx(np.median(distance), abs=0.01)
    assert out["max_mm"] == pytest.approx(distance.max(), abs=0.01)
    assert out["first_dz_mm"] == pytest.approx([error[0, 2], error[0, 8]], abs=0.01)
    assert out["next_median_mm"] == out["median_mm"]  # one-frame chunks: nothing blended


def test_a_demonstration_not_recorded_is_named(compose_cfg, tmp_path):
    cfg = compose_cfg(*SMALL, f"data.root={tmp_path}", "eval.agent=expert")
    with pytest.raises(FileNotFoundError, match=r"demo_0000\.h5: not recorded"):
        demo_episodes.rerun_all(cfg, AGENTS["expert"](cfg, None))
