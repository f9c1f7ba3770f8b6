"""The expert as a shadow oracle: where the acting agent's commands leave the expert's."""

from __future__ import annotations

import pytest

from tactile_lfd.data.atomic import write_json_atomic
from tactile_lfd.demos import rollout
from tactile_lfd.demos.factory import control_dt
from tactile_lfd.evaluation.agents import expert_agent
from tactile_lfd.evaluation.oracle import ShadowedAgent, aggregate, summarize_trace
from tactile_lfd.evaluation.runner import evaluate
from tactile_lfd.report.writer import write_report
from tactile_lfd.sim import make_env

SMALL = ("tactile.width=64", "tactile.height=64", "eval.workers=1", "eval.video.per_protocol=0",
         "eval.progress=false")


def test_a_trace_is_summarised_per_phase_with_its_first_divergence():
    trace = [("approach", 0.5, 0.1), ("lower", 1.5, 0.3), ("close", 4.0, 2.0),
             ("squeeze", 6.0, 2.5), ("hold", 1.0, -0.5)]
    summary = summarize_trace(trace, 0.5, tolerance_mm=3.0)
    assert summary["steps"] == {"approach": 2, "press": 2, "hold": 1}
    assert summary["position_mm"] == {"approach": 1.0, "press": 5.0, "hold": 1.0}
    assert summary["height_mm"]["press"] == pytest.approx(2.25)
    assert summary["first_divergence"] == {"time": 1.0, "phase": "press"}
    planned = summarize_trace([("approach", 9.0, 0.0), ("roll", 9.0, 0.0)], 0.5, 3.0)
    assert planned["first_divergence"] is None  # timing in planned phases is no divergence
    calm = summarize_trace([("hold", 0.1, 0.0)], 0.5, tolerance_mm=3.0)
    entry = aggregate([summary, calm], 3.0)
    assert entry["diverged"] == 1 and entry["first_divergence_phase"] == {"press": 1}
    assert entry["phases"]["hold"] == {"episodes": 2, "position_mm": 0.55, "height_mm": -0.25}


@pytest.mark.e2e
def test_the_expert_shadowing_itself_never_diverges_and_changes_nothing(compose_cfg, tmp_path):
    overrides = (*SMALL, "eval.agent=expert", "eval.protocols=[initial_pose]", "eval.episodes=1")
    plain = evaluate(compose_cfg(*overrides), None, tmp_path / "plain")["initial_pose"]
    shadowed = evaluate(compose_cfg(*overrides, "eval.oracle=true"), None,
                        tmp_path / "shadowed")["initial_pose"]
    assert shadowed["successes"] == plain["successes"] == 1
    oracle = shadowed["oracle"]
    assert oracle["episodes"] == 1 and oracle["diverged"] == 0
    assert set(oracle["phases"]) >= {"approach", "press", "roll_and_lift", "hold"}
    assert all(p["position_mm"] == 0.0 for p in oracle["phases"].values())
    (tmp_path / "run").mkdir()
    write_json_atomic(tmp_path / "run" / "results.json", {"eval": {"initial_pose": shadowed}})
    markdown = write_report(tmp_path / "run")[1].read_text()
    assert "Where the agent leaves the expert" in markdown and "| initial_pose | 0/1 |" in markdown
    assert (tmp_path / "run" / "report_files" / "oracle.png").is_file()


@pytest.mark.e2e
def test_a_slower_actor_leaves_the_expert_in_the_approach_but_not_by_touch(compose_cfg):
    cfg = compose_cfg("tactile.width=64", "tactile.height=64")
    slow = compose_cfg("tactile.width=64", "tactile.height=64",
                       "demonstrator.params.approach_time=1.4")
    agent = ShadowedAgent(expert_agent(slow), expert_agent(cfg), control_dt(cfg))
    env = make_env(cfg, time_limit=3.0)
    rollout(env, agent, seed=3)
    summary = agent.summary()
    assert summary["position_mm"]["approach"] > 1.0  # a timing difference: not a divergence


def shadow_gaps(compose_cfg, actor: dict, phase: str, seconds: float) -> dict[bool, list]:
    """Position differences (mm) in the expert's ``phase`` between an expert with the
    ``actor`` settings acting and the default expert shadowing it, free and anchored."""
    cfg = compose_cfg("tactile.width=64", "tactile.height=64")
    other = compose_cfg("tactile.width=64", "tactile.height=64", values=actor)
    gaps = {}
    for anchored in (False, True):
        agent = ShadowedAgent(expert_agent(other), expert_agent(cfg), control_dt(cfg), anchored)
        rollout(make_env(cfg, time_limit=seconds), agent, seed=3)
        gaps[anchored] = [gap for name, gap, _ in agent.trace if name == phase]
        assert agent.label is not None and agent.label.shape == (12,)
    return gaps


@pytest.mark.e2e
def test_an_anchored_expert_labels_the_correction_from_the_actors_tips(compose_cfg):
    """A faster-closing actor: the free shadow lags millimetres behind, the anchored one
    stays within a step's difference of closing (DAgger's labels)."""
    cfg = compose_cfg()
    speed = cfg.demonstrator.params.close_speed
    press = shadow_gaps(compose_cfg, {"demonstrator.params.close_speed": 2 * speed}, "close",
                        2.5)
    assert max(press[False]) > 3.0
    step_mm = 1e3 * speed * 1.25 * control_dt(cfg)  # fastest tempo
    assert max(press[True]) < step_mm + 0.5  # a step's difference, plus the tremor's


@pytest.mark.e2e
def test_an_anchored_expert_corrects_a_late_approach_from_where_the_tips_are(compose_cfg):
    """A slower approach: the free shadow labels its own clock (mm ahead), the anchored one
    the rest of the move from the actor's tips at the plan's speed (under a mm a step)."""
    approach = shadow_gaps(compose_cfg, {"demonstrator.params.approach_time": 1.4}, "approach",
                           1.0)
    assert max(approach[False]) > 3.0
    assert max(approach[True]) < 1.5


def test_only_the_scripted_expert_can_be_anchored(compose_cfg):
    cfg = compose_cfg()
    explorer = expert_agent(compose_cfg("demonstrator=random_contact"))
    with pytest.raises(ValueError, match="cannot be anchored.*demonstrator=scripted"):
        ShadowedAgent(expert_agent(cfg), explorer, control_dt(cfg), anchored=True)
