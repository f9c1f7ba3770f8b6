"""The Gymnasium wrapper: spaces as the dm_control specs, Gymnasium's checker, determinism."""

import gymnasium
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

from tactile_lfd.sim import load, view
from tactile_lfd.sim.gym_env import GYM_IDS, PinchGraspGymEnv

SMALL = {"tactile": {"width": 32, "height": 32}}


def test_every_task_has_a_registered_id():
    assert GYM_IDS == {
        "pinch_grasp": "tactile_lfd/PinchGrasp-v0",
        "pinch_grasp_disturbance": "tactile_lfd/PinchGraspDisturbance-v0",
        "pinch_grasp_regrasp": "tactile_lfd/PinchGraspRegrasp-v0",
    }
    assert set(GYM_IDS.values()) <= set(gymnasium.registry)


@pytest.mark.parametrize("privileged", [False, True])
def test_spaces_match_the_dm_control_specs(privileged):
    env = gymnasium.make("tactile_lfd/PinchGrasp-v0", privileged=privileged, **SMALL).unwrapped
    spec = load("pinch_grasp", **SMALL).observation_spec()
    hidden = {"object_pose", "taxel_depth_left", "taxel_depth_right"}
    expected = set(spec) if privileged else set(spec) - hidden
    assert set(env.observation_space.spaces) == expected
    for key, space in env.observation_space.spaces.items():
        assert (space.shape, space.dtype) == (spec[key].shape, spec[key].dtype), key
    assert env.observation_space["tactile_left"].shape == (32, 32, 3)
    assert env.action_space.shape == (12,)


def test_gymnasium_env_checker_passes():
    env = PinchGraspGymEnv("pinch_grasp", render_tactile=False, privileged=True)
    check_env(env, skip_render_check=True)


def rollout(env, seed, steps=20):
    observation, _ = env.reset(seed=seed)
    frames = [observation]
    for _ in range(steps):
        observation, *_ = env.step(env.unwrapped.env.task.home_pose)
        frames.append(observation)
    assert all(env.observation_space.contains(frame) for frame in frames)
    return frames


def test_reset_with_a_seed_is_deterministic():
    env = gymnasium.make("tactile_lfd/PinchGraspDisturbance-v0", privileged=True, **SMALL)
    first, again = rollout(env, 3), rollout(env, 3)
    other = rollout(env, 4, steps=0)
    for a, b in zip(first, again, strict=True):
        for key in a:
            np.testing.assert_array_equal(a[key], b[key], err_msg=key)
    assert not np.array_equal(first[0]["object_pose"], other[0]["object_pose"])


def test_the_time_limit_truncates_and_the_outcome_is_in_info():
    env = gymnasium.make("tactile_lfd/PinchGrasp-v0", render_tactile=False, time_limit=0.1)
    _, info = env.reset(seed=0)
    assert info == {"outcome": None}
    ends = []
    for _ in range(10):
        _, reward, terminated, truncated, info = env.step(env.unwrapped.env.task.home_pose)
        ends.append((terminated, truncated))
        if terminated or truncated:
            break
    assert ends[-1] == (False, True) and not any(any(end) for end in ends[:-1])
    assert info["outcome"] == "timeout" and isinstance(reward, float)


def test_diverged_physics_terminates():
    env = gymnasium.make("tactile_lfd/PinchGrasp-v0", render_tactile=False)
    env.reset(seed=0)
    _, _, terminated, truncated, info = env.unwrapped.step(np.full(12, 1e6))
    assert (terminated, truncated) == (True, False)
    assert info["outcome"] == "physics_diverged"


def test_the_viewer_command_builds_its_task_without_a_window(capsys):
    assert view.main(["pinch_grasp_regrasp", "--seed", "2", "--object", "marker", "--check"]) == 0
    assert "pinch_grasp_regrasp: built and stepped" in capsys.readouterr().out
    args = view.parse_args(["pinch_grasp", "--viewer", "mujoco"])
    env = view.build(args)
    assert env.task.object.name == "vial" and "tactile_left" not in env.observation_spec()
    with pytest.raises(SystemExit):
        view.parse_args(["no_such_task"])
