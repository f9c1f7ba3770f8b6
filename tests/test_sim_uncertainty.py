"""The rig's per-episode uncertainties (``task.uncertainty``), with real physics."""

from __future__ import annotations

import numpy as np
import pytest

from tactile_lfd import sim
from tactile_lfd.demos.base import rollout
from tactile_lfd.demos.factory import build_demonstrator
from tactile_lfd.sim import open_loop
from tactile_lfd.sim.pinch_grasp import home_in_world, poses_to_vector
from tactile_lfd.sim.registry import make_env

SMALL = {"tactile": {"width": 32, "height": 32}}
FRAMES = ("tactile.width=32", "tactile.height=32")
RIG = "task/uncertainty=rig"  # the default task (task/uncertainty=none: the nominal rig)


def _object_trace(env) -> np.ndarray:
    """The object's position at every step of the open-loop roll-and-lift."""
    trace: list[np.ndarray] = []
    open_loop.run(env, on_step=lambda _: trace.append(env.physics.object_pose().copy()))
    return np.array(trace)


def test_the_rig_draws_deterministically_by_seed(compose_cfg):
    cfg = compose_cfg(*FRAMES, RIG)
    assert cfg.task.uncertainty.name == "rig"
    draws = []
    for seed in (3, 3, 4):
        cfg.seed = seed
        env = make_env(cfg, render_tactile=False)
        env.reset()
        draws.append((env.task.rig.summary(), env.physics.object_pose().copy()))
    assert draws[0][0] == draws[1][0]
    np.testing.assert_array_equal(draws[0][1], draws[1][1])
    assert draws[0][0] != draws[2][0]


def test_none_is_the_nominal_task_bit_for_bit(compose_cfg):
    """``task/uncertainty=none`` draws nothing: the same trajectory as the plain task."""
    cfg = compose_cfg(*FRAMES, "task/uncertainty=none", "seed=0")
    configured = make_env(cfg, render_tactile=False, time_limit=2.5)
    plain = sim.load("pinch_grasp", seed=0, render_tactile=False, time_limit=2.5, **SMALL)
    np.testing.assert_array_equal(_object_trace(configured), _object_trace(plain))
    assert configured.task.rig is None
    # the task's random state is consumed as before: the next episode starts alike
    configured.reset(), plain.reset()
    np.testing.assert_array_equal(configured.physics.object_pose(), plain.physics.object_pose())


def test_a_spread_of_the_object_leaves_the_initial_pose_alone():
    nominal = sim.load("pinch_grasp", seed=5, render_tactile=False, **SMALL)
    spread = sim.load("pinch_grasp", seed=5, render_tactile=False,
                      uncertainty={"object_mass": 0.3, "object_friction": 0.2}, **SMALL)
    nominal.reset(), spread.reset()
    np.testing.assert_array_equal(nominal.physics.object_pose(), spread.physics.object_pose())
    model = spread.physics.model.ptr
    assert model.body("object").mass[0] == pytest.approx(0.008 * spread.task.rig.object_mass)
    assert model.body("object").mass[0] != pytest.approx(0.008)


@pytest.mark.parametrize("seed", [1, 2])
def test_the_table_offset_and_tilt_move_the_contact_plane(seed):
    env = sim.load("pinch_grasp", seed=seed, render_tactile=False,
                   uncertainty={"table_height": 0.004, "table_tilt_deg": 1.0,
                                "object_diameter": 0.05}, **SMALL)
    env.reset()
    rig = env.task.rig
    assert abs(rig.table_height) > 1e-4
    for _ in range(30):  # the object settles on the moved top and stays (no roll)
        env.step(env.task.home_pose)
    physics = env.physics
    data = physics.data
    table = physics.model.name2id("table", "geom")
    contacts = [data.contact[i] for i in range(data.ncon) if table in data.contact.geom[i]]
    assert contacts, "the object rests on the table"
    for contact in contacts:  # every contact point lies on the moved, tilted plane
        height = np.dot(rig.table_normal, contact.pos - rig.table_top(0.0, 0.0))
        assert abs(height) < 2e-4
    assert physics.object_lift() == pytest.approx(0.0, abs=2e-4)
    radius = physics.object_radius()
    assert radius == pytest.approx(0.007825 * rig.object_diameter)
    start = rig.table_top(*physics.object_pose()[:2]) + radius * rig.table_normal
    np.testing.assert_allclose(physics.object_pose()[:3], start, atol=1e-3)


def test_each_arm_is_self_consistent_while_the_world_pose_is_offset():
    env = sim.load("pinch_grasp", seed=7, render_tactile=False,
                   uncertainty={"arm_position": 0.003, "arm_angle_deg": 0.3, "tip_mount": 0.001},
                   **SMALL)
    time_step = env.reset()
    rig = env.task.rig
    command = env.task.home_pose.copy()
    command[[2, 8]] -= 0.01  # a move in free space
    for _ in range(40):
        time_step = env.step(command)
    measured = time_step.observation["proprio"]
    np.testing.assert_allclose(measured, command, atol=2e-4)  # the arm's own frame
    world = poses_to_vector(env.physics.ee_poses())
    assert np.max(np.abs(world - command)) > 1e-3  # the world disagrees
    expected = home_in_world(rig, command)
    np.testing.assert_allclose(world[[0, 1, 2, 6, 7, 8]], expected[[0, 1, 2, 6, 7, 8]], atol=2e-4)
    stream = time_step.observation["proprio_stream"]
    np.testing.assert_allclose(stream[-1], measured, atol=1e-9)


@pytest.mark.parametrize(
    ("override", "key"),
    [("table_height", -0.001), ("table_height", 0.05), ("arm_angle_deg", 3.0),
     ("object_diameter", -0.1)],
)
def test_a_bad_range_fails_naming_the_key(override, key):
    with pytest.raises(ValueError, match=rf"task\.uncertainty\.{override}=.*valid: \["):
        sim.load("pinch_grasp", seed=0, uncertainty={override: key}, **SMALL)


def test_a_bad_range_fails_at_compose_and_at_task_build(compose_cfg):
    message = r"task\.uncertainty\.table_height=0\.02.*\[0, 0\.006\]"
    with pytest.raises(ValueError, match=message):
        compose_cfg(*FRAMES, "task.uncertainty.table_height=0.02")
    with pytest.raises(ValueError, match=message):
        sim.load("pinch_grasp", seed=0, render_tactile=False, uncertainty={"table_height": 0.02})


def _expert_outcome(compose_cfg, task: str, seed: int) -> str:
    cfg = compose_cfg(*FRAMES, RIG, "demonstrator.params.desk_search=true")
    settings = {"uncertainty": dict(cfg.task.uncertainty)}
    env = sim.load(task, seed=seed, tactile=cfg.tactile, robot=cfg.robot, **settings)
    rollout(env, build_demonstrator(cfg.demonstrator, cfg), seed=seed)
    return env.task.outcome.value


@pytest.mark.e2e  # a whole closed-loop episode of the expert
def test_the_expert_grasps_on_the_rig(compose_cfg):
    assert _expert_outcome(compose_cfg, "pinch_grasp", 11) == "success"


@pytest.mark.slow
@pytest.mark.e2e  # whole closed-loop episodes of the expert
@pytest.mark.parametrize(
    ("task", "seed"),
    [("pinch_grasp", 12), ("pinch_grasp", 13), ("pinch_grasp_disturbance", 14),
     ("pinch_grasp_regrasp", 15), ("pinch_grasp_regrasp", 16)],
)
def test_the_expert_succeeds_with_every_uncertainty_on(compose_cfg, task, seed):
    assert _expert_outcome(compose_cfg, task, seed) == "success"
