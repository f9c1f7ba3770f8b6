"""tools/demo_episodes.py: agents rerun on the very episodes the demonstrations recorded."""


import pytest

from tactile_lfd.demos.collect import collect
from tactile_lfd.evaluation.agents import AGENTS
from tactile_lfd.testing.tools import load_tool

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
    summary = demo_episodes.summary(episodes)
    assert summary["train"] == {"episodes": 2, "successes": 2, "outcomes": {"success": 2}}
    assert summary["heldout"]["episodes"] == 1


def test_a_demonstration_not_recorded_is_named(compose_cfg, tmp_path):
    cfg = compose_cfg(*SMALL, f"data.root={tmp_path}", "eval.agent=expert")
    with pytest.raises(FileNotFoundError, match=r"demo_0000\.h5: not recorded"):
        demo_episodes.rerun_all(cfg, AGENTS["expert"](cfg, None))
