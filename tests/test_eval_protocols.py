"""Episode plans of the four protocols, and their seeds."""

import pytest
from hydra.errors import ConfigCompositionException

from tactile_lfd.demos.collect import episode_seed as collection_seed
from tactile_lfd.evaluation.protocols import PROTOCOLS, plan
from tactile_lfd.evaluation.seeds import episode_seed
from tactile_lfd.sim import ALL_TASKS, UNSEEN_OBJECTS, load


def test_default_plan_runs_every_protocol_50_times(compose_cfg):
    specs = plan(compose_cfg())
    assert [s.protocol for s in specs[::50]] == list(PROTOCOLS)
    assert len(specs) == 4 * 50
    assert all(s.task in ALL_TASKS for s in specs)
    assert len({s.seed for s in specs}) == len(specs)


def test_protocols_are_selectable(compose_cfg):
    cfg = compose_cfg(values={"eval.protocols": ["pushes", "initial_pose"], "eval.episodes": 3})
    assert [s.protocol for s in plan(cfg)] == ["pushes"] * 3 + ["initial_pose"] * 3


@pytest.mark.parametrize("override", ["eval.protocols=[initial_pose,pushs]", "eval.agent=polcy",
                                      "eval.start_method=fork", "eval.episodes=many",
                                      "eval.pushes.directions=[left,sideways]"])
def test_bad_eval_values_fail_at_compose_time_naming_the_key(compose_cfg, override):
    with pytest.raises(ConfigCompositionException, match=override.split("=")[0]):
        compose_cfg(override)


def test_unseen_objects_cycle_over_the_ten_objects(compose_cfg):
    specs = plan(compose_cfg(values={"eval.protocols": ["unseen_objects"], "eval.episodes": 20}))
    assert [s.group for s in specs] == list(UNSEEN_OBJECTS) * 2
    assert [s.settings["object"] for s in specs] == list(UNSEEN_OBJECTS) * 2


def test_pushes_cycle_over_the_four_directions_during_the_hold(compose_cfg):
    specs = plan(compose_cfg(values={"eval.protocols": ["pushes"], "eval.episodes": 8}))
    assert [s.group for s in specs] == ["left", "right", "up", "down"] * 2
    assert {s.task for s in specs} == {"pinch_grasp_disturbance"}
    assert specs[2].settings["random_pushes"]["directions"] == ["up"]


def test_every_protocol_shares_the_task_physics_and_eval_initial_pose(compose_cfg):
    cfg = compose_cfg(values={"task.lift_height": 0.04, "eval.initial_pose.yaw_range_deg": 10,
                              "eval.time_limit": 3, "eval.episodes": 1})
    for spec in plan(cfg):
        assert spec.settings["lift_height"] == pytest.approx(0.04)
        assert spec.settings["initial_pose"]["yaw_range_deg"] == pytest.approx(10)
        assert spec.settings["time_limit"] == pytest.approx(3)
        assert spec.settings["render_tactile"] is True
    assert plan(cfg)[-1].task == "pinch_grasp_regrasp"


def test_videos_are_the_first_episodes_of_each_protocol(compose_cfg):
    specs = plan(compose_cfg(values={"eval.episodes": 4, "eval.video.per_protocol": 1}))
    assert [s.index for s in specs if s.video] == [0, 0, 0, 0]


def test_seeds_are_fixed_and_disjoint_from_collection_seeds():
    evaluation = {episode_seed(0, p, i) for p in PROTOCOLS for i in range(200)}
    assert episode_seed(0, "pushes", 7) == episode_seed(0, "pushes", 7)
    assert len(evaluation) == 4 * 200
    collection = {collection_seed(0, kind, i, a) for kind in ("demo", "cae_trial")
                  for i in range(200) for a in range(5)}
    assert not evaluation & collection


def test_episodes_below_one_are_rejected(compose_cfg):
    with pytest.raises(ValueError, match="eval.episodes"):
        plan(compose_cfg(values={"eval.episodes": 0}))


@pytest.mark.parametrize(("key", "value"), [("eval.objects", ["marker", "teapot"]),
                                            ("eval.objects", []), ("eval.pushes.directions", [])])
def test_unknown_objects_and_directions_fail_before_any_episode(compose_cfg, key, value):
    with pytest.raises(ValueError, match=key):
        plan(compose_cfg(values={key: value}))


def test_only_the_regrasp_trials_carry_a_configured_knock_off(compose_cfg):
    cfg = compose_cfg("task.knock_off.speed=0.1", "eval.episodes=1")
    specs = {s.protocol: s for s in plan(cfg)}
    assert specs["regrasp"].settings["knock_off"]["speed"] == pytest.approx(0.1)
    assert all("knock_off" not in s.settings for p, s in specs.items() if p != "regrasp")
    env = load(specs["regrasp"].task, seed=0, **specs["regrasp"].settings)
    assert env.task.settings.knock_off.enabled
    assert env.task.settings.knock_off.speed == pytest.approx(0.1)
    assert not load("pinch_grasp", seed=0).task.settings.knock_off.enabled
