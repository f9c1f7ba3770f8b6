"""Every registered task, stepped in the dm_control manner, from the composed config."""

from __future__ import annotations

import numpy as np
import pytest

from tactile_lfd import sim

SMALL = ("tactile.width=32", "tactile.height=24")


@pytest.fixture
def small_cfg(compose_cfg):
    def _cfg(*overrides: str):
        return compose_cfg(*SMALL, *overrides)

    return _cfg


def _check_observation(observation, observation_spec):
    assert list(observation) == list(observation_spec)
    for key, spec in observation_spec.items():
        value = observation[key]
        assert value.shape == spec.shape, key
        assert value.dtype == spec.dtype, key
        assert np.all(np.isfinite(value)), key


@pytest.mark.parametrize("name", sim.ALL_TASKS)
def test_random_policy_steps_every_task(small_cfg, name):
    env = sim.make_env(small_cfg(f"task={name}"))
    observation_spec, action_spec = env.observation_spec(), env.action_spec()
    assert {s.name.split("/")[0] for s in observation_spec.values()} == set(sim.MODALITIES)
    assert observation_spec["tactile_left"].shape == (24, 32, 3)
    random = np.random.RandomState(0)
    time_step = env.reset()
    _check_observation(time_step.observation, observation_spec)
    home = time_step.observation["proprio"]
    for i in range(30):
        # the first steps wander near home, the last ones anywhere in the action bounds
        if i < 20:
            action = home + random.uniform(-0.01, 0.01, size=12)
        else:
            action = random.uniform(action_spec.minimum, action_spec.maximum)
        action_spec.validate(action)
        time_step = env.step(action)
        _check_observation(time_step.observation, observation_spec)
        assert 0.0 <= time_step.reward <= 1.0
        if time_step.last():
            assert env.task.outcome is not None
            break
        assert env.task.outcome is None


def test_observations_and_streams(small_cfg):
    env = sim.make_env(small_cfg())
    time_step = env.reset()
    action = time_step.observation["proprio"] + np.tile([0, 0, 0.01, 0, 0, 0], 2)
    time_step = env.step(action)
    obs = time_step.observation
    commands = obs["command_stream"]
    assert commands.shape == (16, 12) and obs["proprio_stream"].shape == (16, 12)
    np.testing.assert_allclose(commands[-1], action)
    steps = np.diff(commands, axis=0)
    np.testing.assert_allclose(steps, steps[:1].repeat(15, axis=0), atol=1e-12)
    assert obs["proprio_stream"][-1, 2] > obs["proprio_stream"][0, 2]  # rising, lagging
    assert obs["proprio"][2] < action[2]
    np.testing.assert_allclose(env.physics.object_lift(), 0.0, atol=2e-4)  # on the table
    assert obs["taxel_depth_left"].shape == (330,)


def test_rendering_can_be_turned_off(small_cfg):
    env = sim.make_env(small_cfg("task.render_tactile=false"))
    observation = env.reset().observation
    assert "tactile_left" not in observation and "tactile_left" not in env.observation_spec()
    assert "taxel_depth_left" in observation


def test_determinism_by_seed():
    def rollout(seed):
        env = sim.load("pinch_grasp_disturbance", seed=seed, render_tactile=False)
        first = env.reset().observation
        home = first["proprio"]
        random = np.random.RandomState(1)
        for _ in range(10):
            last = env.step(home + random.uniform(-0.01, 0.01, 12)).observation
        return first["object_pose"], last["proprio"], env.task.schedule.pushes

    pose_a, proprio_a, pushes_a = rollout(3)
    pose_b, proprio_b, pushes_b = rollout(3)
    pose_c, _, pushes_c = rollout(4)
    np.testing.assert_array_equal(pose_a, pose_b)
    np.testing.assert_array_equal(proprio_a, proprio_b)
    assert pushes_a == pushes_b and pushes_a != pushes_c
    assert not np.allclose(pose_a, pose_c)


def test_initial_pose_randomisation_stays_in_range():
    env = sim.load("pinch_grasp", seed=0, render_tactile=False)
    for _ in range(20):
        pose = env.reset().observation["object_pose"]
        assert np.all(np.abs(pose[:2]) <= 0.02)
        yaw = 2 * np.arctan2(pose[6], pose[3])
        assert abs(np.rad2deg(yaw)) <= 20.0 + 1e-9


def test_unknown_names_list_the_valid_ones():
    with pytest.raises(ValueError, match="known tasks: .*pinch_grasp"):
        sim.load("pinch_graps")
    with pytest.raises(ValueError, match="known objects: .*vial"):
        sim.load("pinch_grasp", object="vail")
    with pytest.raises(TypeError, match="valid: .*lift_height"):
        sim.load("pinch_grasp", lift_hieght=0.1)
    with pytest.raises(ValueError, match="known robots"):
        sim.load("pinch_grasp", robot={"name": "ur5"})


@pytest.mark.parametrize("bad", [np.nan, 1e6])
def test_divergence_ends_the_episode(bad):
    env = sim.load("pinch_grasp", seed=0, render_tactile=False)
    home = env.reset().observation["proprio"]
    action = home.copy()
    action[0] = bad
    time_step = env.step(action)
    assert time_step.last() and time_step.discount == 0.0
    assert env.task.outcome == sim.Outcome.PHYSICS_DIVERGED and env.divergence
    for value in time_step.observation.values():
        assert np.all(np.isfinite(value))
    assert env.step(home).first()  # the next step starts a new episode


def test_time_limit_gives_timeout():
    env = sim.load("pinch_grasp", seed=0, render_tactile=False, time_limit=0.25)
    home = env.reset().observation["proprio"]
    steps = 0
    while not (time_step := env.step(home)).last():
        steps += 1
    assert steps + 1 == 15 and time_step.discount == 1.0
    assert env.task.outcome == sim.Outcome.TIMEOUT


def test_push_moves_the_object_and_workspace_ends_it():
    env = sim.load("pinch_grasp", seed=0, render_tactile=False)
    home = env.reset().observation["proprio"]
    env.task.schedule_push("up", force=0.5, onset=0.0, duration=0.05, reference="start")
    env.step(home)
    assert env.physics.object_lift() > 0.005
    env = sim.load(
        "pinch_grasp",
        seed=0,
        render_tactile=False,
        pushes=[
            {
                "direction": "right",
                "force": 2.0,
                "onset": 0.0,
                "duration": 0.3,
                "reference": "start",
            }
        ],
    )
    home = env.reset().observation["proprio"]
    while not (time_step := env.step(home)).last():
        pass
    assert env.task.outcome == sim.Outcome.OUT_OF_WORKSPACE and time_step.discount == 0.0
