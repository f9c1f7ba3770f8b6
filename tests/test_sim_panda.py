"""``robot=panda``: kinematics against Franka's DH table, the impedance law, faults, bad gains."""

from __future__ import annotations

import re

import mujoco
import numpy as np
import pytest

from tactile_lfd.sim import Outcome, make_env
from tactile_lfd.sim.panda import mjcf, spec

PANDA = ("robot=panda", "tactile.width=32", "tactile.height=32")

FCI_DH = [  # (a, d, alpha), FCI "Robot and interface specifications", typed in again here
    (0, 0.333, 0), (0, 0, -np.pi / 2), (0, 0.316, np.pi / 2), (0.0825, 0, np.pi / 2),
    (-0.0825, 0.384, -np.pi / 2), (0, 0, np.pi / 2), (0.088, 0, np.pi / 2),
]
FCI_FLANGE_D = 0.107


def _craig(a: float, d: float, alpha: float, theta: float) -> np.ndarray:
    """Craig's modified DH transform ``Rx(alpha) Tx(a) Rz(theta) Tz(d)``, ``(4, 4)``."""
    ca, sa, ct, st = np.cos(alpha), np.sin(alpha), np.cos(theta), np.sin(theta)
    return np.array([
        [ct, -st, 0, a],
        [st * ca, ct * ca, -sa, -d * sa],
        [st * sa, ct * sa, ca, d * ca],
        [0, 0, 0, 1],
    ])


def _flange_in_base(q: np.ndarray) -> np.ndarray:
    out = np.eye(4)
    for (a, d, alpha), theta in zip(FCI_DH, q, strict=True):
        out = out @ _craig(a, d, alpha, theta)
    return out @ _craig(0, FCI_FLANGE_D, 0, 0)


@pytest.fixture
def panda_env(compose_cfg):
    # the nominal rig: the pinch below is set up from the exact home pose (no base errors)
    cfg = compose_cfg(*PANDA, "task/uncertainty=none")
    env = make_env(cfg, render_tactile=False)
    env.reset()
    return env, np.array(cfg.robot.home_pose), cfg


def _pose_matrix(position: np.ndarray, matrix: np.ndarray) -> np.ndarray:
    out = np.eye(4)
    out[:3, :3], out[:3, 3] = matrix.reshape(3, 3), position
    return out


def _matrix(quat: np.ndarray) -> np.ndarray:
    out = np.zeros(9)
    mujoco.mju_quat2Mat(out, quat)
    return out


def test_flange_and_tip_follow_franka_dh(panda_env):
    env, _, cfg = panda_env
    model, data = env.physics.model.ptr, env.physics.data.ptr
    arms = env.physics.arms
    random = np.random.RandomState(0)
    for side_index, side in enumerate(("left", "right")):
        position, quat = mjcf.base_pose(side, cfg.robot.arm.base_distance,
                                        cfg.robot.arm.base_height)
        base = _pose_matrix(position, _matrix(quat))
        for _ in range(4):
            q = random.uniform(spec.Q_MIN, spec.Q_MAX)
            data.qpos[arms.qadr[side_index]] = q
            mujoco.mj_kinematics(model, data)
            site = model.site(f"{side}_flange").id
            measured = _pose_matrix(data.site_xpos[site], data.site_xmat[site])
            np.testing.assert_allclose(measured, base @ _flange_in_base(q), atol=1e-9)
            # the sensor frame (the measured pose): the flange, then the bracket's mount
            offset, quat = mjcf.tip_mount(side, cfg.robot.arm.tip_mount,
                                           cfg.robot.arm.tip_pitch_deg)
            body = model.body(f"{side}_ee").id
            tip = _pose_matrix(data.xpos[body], data.xmat[body])
            mount = _pose_matrix(offset, _matrix(quat))
            np.testing.assert_allclose(tip, measured @ mount, atol=1e-9)


def test_inertias_and_limits_are_franka_published(panda_env):
    env, _, _ = panda_env
    model = env.physics.model.ptr
    link4 = model.body("left_link4").id
    assert model.body_mass[link4] == pytest.approx(3.587895)  # Gaz et al. 2019
    joint = model.joint("right_joint4")
    np.testing.assert_allclose(joint.range, [-3.0718, -0.0698])
    np.testing.assert_allclose(model.actuator("left_joint7").ctrlrange, [-12.0, 12.0])
    assert model.nu == 14 and model.neq == 0


def test_holds_the_home_pose_for_three_seconds(panda_env):
    env, home, _ = panda_env
    for _ in range(180):
        time_step = env.step(home)
        assert not time_step.last()
    np.testing.assert_allclose(time_step.observation["proprio"], home, atol=1e-5)
    assert env.physics.max_speed() < 1e-4
    # a 2 cm jump of the 12-D command is followed, within 0.1 mm after two seconds
    target = home.copy()
    target[[2, 8]] += 0.02
    for _ in range(120):
        time_step = env.step(target)
    np.testing.assert_allclose(time_step.observation["proprio"], target, atol=1e-4)


def _pinch_force(physics) -> np.ndarray:
    """The force of the right tip on the left one, world frame, N."""
    model, data = physics.model.ptr, physics.data.ptr
    left = {model.geom(f"left_{g}").id for g in ("skin", "core", "housing")}
    right = {model.geom(f"right_{g}").id for g in ("skin", "core", "housing")}
    total, wrench = np.zeros(3), np.zeros(6)
    for k in range(data.ncon):
        contact = data.contact[k]
        pair = {contact.geom1, contact.geom2}
        if pair & left and pair & right:
            mujoco.mj_contactForce(model, data, k, wrench)
            frame = contact.frame.reshape(3, 3)
            sign = 1.0 if contact.geom1 in right else -1.0  # force on geom2, along frame
            total += sign * frame.T @ wrench[:3]
    return total


def test_a_2_newton_pinch_deflects_by_force_over_stiffness(panda_env):
    env, home, cfg = panda_env
    stiffness = cfg.robot.arm.translational_stiffness
    command = home.copy()
    command[0], command[6] = -0.0178, 0.0178  # each tip 2.2 mm past touching the other
    for _ in range(90):
        time_step = env.step(command)
    force = _pinch_force(env.physics)
    error = command - time_step.observation["proprio"]
    assert 1.5 < abs(force[0]) < 2.5
    expected = abs(force[0]) / stiffness
    for position in (error[0], -error[6]):
        assert position == pytest.approx(expected, rel=0.2)
    assert np.abs(error[[3, 4, 5, 9, 10, 11]]).max() < 1e-3


def _ramp(env, home: np.ndarray, offset: list[float], steps: int = 500) -> None:
    """Move the left tip's command by ``offset`` over 5 s (then hold), until the episode ends."""
    for i in range(steps):
        command = home.copy()
        command[:3] += np.asarray(offset) * min(1.0, i / 300)
        if env.step(command).last():
            return


@pytest.mark.parametrize(("offset", "outcome", "detail"), [
    ([-0.45, 0.0, 0.0], Outcome.JOINT_LIMIT, "left joint 4 at its position limit"),  # folded
    ([0.0, 0.0, 0.6], Outcome.SINGULARITY, "left arm singular"),  # upright: axes 1, 3 align
])
def test_joint_limit_and_singularity_end_the_episode_with_their_reason(
    panda_env, offset, outcome, detail
):
    env, home, _ = panda_env
    _ramp(env, home, offset)
    assert env.task.outcome == outcome
    assert detail in env.physics.arms.detail
    assert np.all(np.isfinite(env.physics.data.qpos))


def test_unreachable_command_fails_with_a_reason_not_divergence(panda_env):
    env, home, _ = panda_env
    command = home.copy()
    command[:3] += [0.6, 0.0, 0.0]  # 0.6 m away at once: the error is clipped, the arm
    for _ in range(300):           # speeds into its velocity limit
        if env.step(command).last():
            break
    assert env.task.outcome in (Outcome.JOINT_LIMIT, Outcome.SINGULARITY)
    assert env.physics.max_speed() < 5.0


def test_negative_gain_fails_at_compose(compose_cfg):
    with pytest.raises(ValueError, match=r"robot\.arm\.rotational_damping=-1 is invalid"):
        compose_cfg(*PANDA, values={"robot.arm.rotational_damping": -1.0})


def test_unstable_gain_fails_at_build_with_the_stable_range(compose_cfg):
    cfg = compose_cfg(*PANDA, values={"robot.arm.translational_stiffness": 1e7})
    with pytest.raises(ValueError, match=r"robot\.arm\.translational_stiffness=1e\+07 is "
                                         r"unstable at the physics rate \(960 Hz") as error:
        make_env(cfg, render_tactile=False)
    bound = float(re.search(r"stable range is \[0, ([\d.e+]+)\]", str(error.value)).group(1))
    # the range is real: just inside it the arms hold a pose (its margin is a factor 2)
    cfg.robot.arm.translational_stiffness = 0.9 * bound
    env = make_env(cfg, render_tactile=False)
    env.reset()
    home = np.array(cfg.robot.home_pose)
    for _ in range(60):
        time_step = env.step(home)
        assert not time_step.last()
    np.testing.assert_allclose(time_step.observation["proprio"], home, atol=1e-5)


def test_home_pose_out_of_reach_fails_at_build(compose_cfg):
    home = [-1.5, 0.0, 0.045, 0.0, 1.5707963, 0.0, 0.07, 0.0, 0.045, 0.0, -1.5707963, 0.0]
    cfg = compose_cfg(*PANDA, values={"robot.home_pose": home})
    with pytest.raises(ValueError, match="robot.home_pose is out of the Panda arms' reach"):
        make_env(cfg, render_tactile=False)


def test_cache_keys_of_the_floating_rig_omit_the_unset_arm(compose_cfg):
    from tactile_lfd.study.stage_keys import simulation

    assert "arm" not in simulation(compose_cfg())["robot"]
    arm = simulation(compose_cfg(*PANDA))["robot"]["arm"]
    assert arm["translational_stiffness"] == 2000.0


def test_rig_uncertainty_moves_the_arms_commands_and_measurements(compose_cfg):
    cfg = compose_cfg(*PANDA, "task/uncertainty=rig")
    env = make_env(cfg, render_tactile=False)
    env.reset()
    home = np.array(cfg.robot.home_pose)
    assert env.task.rig.moves_arms
    for _ in range(30):
        time_step = env.step(home)
    # each arm reaches its own believed home pose (placed by inverse kinematics there)
    np.testing.assert_allclose(time_step.observation["proprio"], home, atol=1e-6)
    world = env.physics.proprio()
    assert np.abs(world - home)[[0, 1, 2, 6, 7, 8]].max() > 1e-4  # but the world sees errors
