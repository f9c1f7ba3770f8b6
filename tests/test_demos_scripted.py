"""The scripted expert: grasps from what a policy sees, and is the ceiling it claims."""

from __future__ import annotations

from collections.abc import Iterator, Mapping

import numpy as np
import pytest
from hydra.errors import InstantiationException

from tactile_lfd import sim
from tactile_lfd.demos import PRIVILEGED, build_demonstrator, rollout
from tactile_lfd.demos.contact import ContactEstimator
from tactile_lfd.demos.factory import control_dt
from tactile_lfd.demos.pose import GraspCommand
from tactile_lfd.demos.scripted import ScriptedDemonstrator
from tactile_lfd.study.rates import TRIALS, measure, run_episode

pytestmark = pytest.mark.e2e  # whole closed-loop episodes of the expert


SMALL = ("tactile.width=64", "tactile.height=64")


class Watched(Mapping):
    """An observation that remembers which keys were read."""

    def __init__(self, observation: Mapping[str, np.ndarray], reads: set[str]) -> None:
        self._observation, self._reads = observation, reads

    def __getitem__(self, key: str) -> np.ndarray:
        self._reads.add(key)
        return self._observation[key]

    def __iter__(self) -> Iterator[str]:
        return iter(self._observation)

    def __len__(self) -> int:
        return len(self._observation)


@pytest.mark.parametrize("seed", [1, 2, 3])
def test_grasps_the_vial_from_random_poses(compose_cfg, seed):
    assert run_episode(compose_cfg(*SMALL), "initial_pose", seed) == "success"


def test_linear_moves_leave_rest_at_once_and_min_jerk_ones_do_not():
    from tactile_lfd.demos.scripted import PROFILES

    assert PROFILES["linear"](0.05) == pytest.approx(0.05)
    assert PROFILES["min_jerk"](0.05) < 0.002  # ~10 s^3: a pose-only policy sees no motion
    for profile in PROFILES.values():
        assert (profile(0.0), profile(1.0), profile(2.0)) == (0.0, 1.0, 1.0)


def test_an_eased_lift_keeps_the_linear_speed_and_comes_to_rest():
    from tactile_lfd.demos.scripted import _ease_out

    tail = 0.4
    speed = 1.0 / (1.0 - tail / 2)  # the linear lift lengthened by this keeps its top speed
    assert _ease_out(0.3, tail) == pytest.approx(speed * 0.3)
    assert _ease_out(1.0 - tail, tail) == pytest.approx(speed * (1.0 - tail))  # continuous
    assert _ease_out(1.0, tail) == _ease_out(1.5, tail) == pytest.approx(1.0)
    assert (1.0 - _ease_out(1.0 - 1e-4, tail)) / 1e-4 == pytest.approx(0.0, abs=1e-3)  # at rest
    assert _ease_out(0.7, 0.0) == pytest.approx(0.7)  # no tail: the linear profile


def test_the_min_jerk_expert_still_grasps(compose_cfg):
    cfg = compose_cfg(*SMALL, "demonstrator.params.profile=min_jerk")
    assert run_episode(cfg, "initial_pose", 1) == "success"


def test_regrasps_after_a_knock_off(compose_cfg):
    assert run_episode(compose_cfg(*SMALL), "regrasp", 1) == "success"


@pytest.mark.parametrize(("trial", "uncertainty"), [("initial_pose", "rig"), ("regrasp", "none")])
def test_grasps_and_regrasps_on_the_panda_arms(compose_cfg, trial, uncertainty):
    """On the compliant arms: the desk found by deflection, the roll and the re-lowering."""
    cfg = compose_cfg(*SMALL, "robot=panda", f"task/uncertainty={uncertainty}",
                      "demonstrator.params.desk_search=true",
                      "demonstrator.params.touch_depth=4.5e-4")
    expert = build_demonstrator(cfg.demonstrator, cfg)
    assert expert.stiffness == cfg.robot.arm.translational_stiffness
    assert build_demonstrator(cfg.demonstrator, compose_cfg(*SMALL)).stiffness is None
    assert run_episode(cfg, trial, 1) == "success"


def test_pitched_tips_roll_the_slim_marker_up_on_the_arms(compose_cfg):
    """Level tips' housings lever the arm up off the 11.7 mm marker; pitched ones do not."""
    level = compose_cfg(*SMALL, "robot=panda", "demonstrator.params.arm_pitch=0")
    pitched = compose_cfg(*SMALL, "robot=panda")  # the arms' default: 0.15 rad, 1.5 mm
    assert build_demonstrator(pitched.demonstrator, pitched).pitch == 0.15
    assert build_demonstrator(pitched.demonstrator, compose_cfg(*SMALL)).pitch == 0.0
    assert run_episode(level, "unseen/marker", 1) == "timeout"
    assert run_episode(pitched, "unseen/marker", 1) == "success"


def phase_seconds(cfg, seed: int = 1) -> tuple[dict[str, float], float]:
    """Seconds the expert spent in each phase of a vial episode of ``cfg``, and its tempo."""
    env = sim.load("pinch_grasp", seed=seed, tactile=cfg.tactile, robot=cfg.robot)
    expert = build_demonstrator(cfg.demonstrator, cfg)
    spent: dict[str, float] = {}

    def on_step(*_) -> None:
        spent[expert.phase.value] = spent.get(expert.phase.value, 0.0) + expert.dt

    rollout(env, expert, seed=seed, on_step=on_step)
    return spent, expert._vary.tempo


@pytest.mark.parametrize("robot", ["panda", "floating"])
def test_on_the_arms_the_felt_radius_picks_the_rolls_and_the_lifts_durations(
    compose_cfg, robot
):
    """A slim object's roll is faster, a big one's roll and lift slower, an eased lift longer.

    The floating rig's never change.
    """
    base = (*SMALL, f"robot={robot}", "eval.time_limit=6")
    slow_roll, fast_lift = "arm_slim_roll_time=null", "arm_big_lift_time=null"
    plain, tempo = phase_seconds(compose_cfg(*base, *(f"demonstrator.params.{k}"
                                                      for k in (slow_roll, fast_lift))))
    eased = 1.0 / (1.0 - 0.4 / 2)  # the default slow-downs lengthen a move by this
    # one change at a time, each threshold passed by every felt radius (the hands' tremor
    # draws once a step, so a shorter roll would change the lift's hesitation)
    for phase, keys, shorter in (
        ("roll", (fast_lift, "arm_slim_radius=1.0"), 1.0 - 0.6),
        ("roll", (slow_roll, fast_lift, "arm_big_radius=0.0"), 1.0 - eased),
        ("lift", (slow_roll, "arm_big_roll_ease=0", "arm_big_radius=0.0"), (1.0 - 1.5) * eased),
        ("lift", (slow_roll, fast_lift, "arm_lift_ease=0"), eased - 1.0),
    ):
        forced, _ = phase_seconds(compose_cfg(*base, *(f"demonstrator.params.{k}" for k in keys)))
        expected = shorter / tempo if robot == "panda" else 0.0
        assert plain[phase] - forced[phase] == pytest.approx(expected, abs=0.035), keys


def test_an_eased_lift_on_the_arms_does_not_overshoot_its_top(compose_cfg):
    """Stopped at once, the lagging arm overshoots the lift's top; slowed to rest, far less."""
    base = (*SMALL, "robot=panda", "eval.time_limit=7")
    overshoot = {}
    for ease in (0.0, 0.4):
        cfg = compose_cfg(*base, f"demonstrator.params.arm_lift_ease={ease}")
        env = sim.load("pinch_grasp", seed=1, tactile=cfg.tactile, robot=cfg.robot)
        expert = build_demonstrator(cfg.demonstrator, cfg)
        above: list[float] = []

        def on_step(time_step, action, expert=expert, above=above) -> None:
            if expert.phase.value == "hold" and action is not None:
                tips_z = time_step.observation["proprio"][[2, 8]]  # measured, each tip
                above.append(float(np.max(tips_z - action[[2, 8]])))

        rollout(env, expert, seed=1, on_step=on_step)
        assert env.task.outcome.value == "success", ease
        overshoot[ease] = max(above[: round(0.5 / expert.dt)])
    print(f"overshoot at the lift's top (mm): {overshoot[0.0] * 1e3:.2f} stopped at once, "
          f"{overshoot[0.4] * 1e3:.2f} slowed to rest")  # docs/ROBOT.md quotes them (-s)
    assert overshoot[0.0] > 1e-3  # about 2 mm: the tips' gap opens on the way
    assert overshoot[0.4] < overshoot[0.0] / 2


@pytest.mark.parametrize("key", ["arm_lift_ease=1.0", "arm_big_roll_ease=-0.1"])
def test_a_move_eased_over_its_whole_length_or_less_than_none_fails_at_build(compose_cfg, key):
    cfg = compose_cfg(*SMALL, "robot=panda", f"demonstrator.params.{key}")
    with pytest.raises(InstantiationException,  # hydra's, around the expert's ValueError
                       match=rf"{key} is out of range; valid: \[0, 1\)"):
        build_demonstrator(cfg.demonstrator, cfg)


def test_turns_to_the_contact_patch_of_a_misjudged_yaw(compose_cfg):
    """With the eye 15 degrees off, the tips turn to the object's yaw while squeezing."""
    cfg = compose_cfg(*SMALL, "task.time_limit=3.5", "demonstrator.params.sight=true")
    env = sim.make_env(cfg)
    expert = build_demonstrator(cfg.demonstrator, cfg)
    yaws = []

    def watch(time_step, action):
        if expert.phase.value == "squeeze":
            yaws.append((expert._cmd.yaw, _yaw(time_step.observation["object_pose"][3:])))

    time_step = env.reset()
    observation = dict(time_step.observation)
    truth = _yaw(observation["object_pose"][3:])
    observation["object_pose"] = observation["object_pose"].copy()
    observation["object_pose"][3:] = _quat_of_yaw(truth + np.deg2rad(15.0))
    expert.reset(observation, seed=0)
    while not time_step.last():
        time_step = env.step(expert(time_step.observation))
        watch(time_step, None)
    start, end = yaws[0], yaws[-1]
    assert abs(start[0] - start[1]) > np.deg2rad(10.0)
    assert abs(end[0] - end[1]) < np.deg2rad(4.0)


def _yaw(quat: np.ndarray) -> float:
    return float(2.0 * np.arctan2(quat[3], quat[0]))  # a turn about z only


def _quat_of_yaw(yaw: float) -> np.ndarray:
    return np.array([np.cos(yaw / 2), 0.0, 0.0, np.sin(yaw / 2)])


def test_reads_no_privileged_key_after_the_first_observation(compose_cfg):
    cfg = compose_cfg(*SMALL, "task.hold_duration=0.3", "demonstrator.params.sight=true")
    env = sim.make_env(cfg)
    expert = build_demonstrator(cfg.demonstrator, cfg)
    time_step = env.reset()
    expert.reset(time_step.observation, seed=0)
    reads: set[str] = set()
    while not time_step.last():
        time_step = env.step(expert(Watched(time_step.observation, reads)))
    assert env.task.outcome == sim.Outcome.SUCCESS
    assert reads and not reads & set(PRIVILEGED)


@pytest.mark.parametrize("seed", [5, 6])
def test_without_sight_it_never_reads_a_privileged_key_and_still_grasps(compose_cfg, seed):
    cfg = compose_cfg(*SMALL, "task.hold_duration=0.3", "demonstrator.params.sight=false")
    env = sim.make_env(cfg)
    expert = build_demonstrator(cfg.demonstrator, cfg)
    reads: set[str] = set()
    time_step = env.reset()
    expert.reset(Watched(time_step.observation, reads), seed=seed)
    while not time_step.last():
        time_step = env.step(expert(Watched(time_step.observation, reads)))
    assert env.task.outcome == sim.Outcome.SUCCESS
    assert reads and not reads & set(PRIVILEGED)


def test_runs_blind_on_observations_without_privileged_keys(compose_cfg):
    cfg = compose_cfg(*SMALL, "task.hold_duration=0.3")
    env = sim.make_env(cfg)
    rollout(env, build_demonstrator(cfg.demonstrator, cfg), seed=4, blind=True)
    assert env.task.outcome == sim.Outcome.SUCCESS


def test_is_reproducible_from_its_seed(compose_cfg):
    cfg = compose_cfg(*SMALL, "task.hold_duration=0.2", "task.time_limit=3.0")
    actions = []
    for _ in range(2):
        env, taken = sim.make_env(cfg), []
        rollout(
            env,
            build_demonstrator(cfg.demonstrator, cfg),
            seed=5,
            on_step=lambda ts, a, taken=taken: taken.append(a),
        )
        actions.append(np.array(taken[1:]))
    np.testing.assert_array_equal(*actions)


def test_varies_between_seeds(compose_cfg):
    cfg = compose_cfg(*SMALL, "task.time_limit=1.0")
    first = []
    for seed in (0, 1):
        env, taken = sim.make_env(cfg), []
        rollout(
            env,
            build_demonstrator(cfg.demonstrator, cfg),
            seed=seed,
            on_step=lambda ts, a, taken=taken: taken.append(a),
        )
        first.append(np.array(taken[1:]))
    assert np.abs(first[0] - first[1]).max() > 1e-3


def test_contact_features_follow_the_taxels(compose_cfg):
    """The frame-derived depth and location agree with the privileged taxel state."""
    cfg = compose_cfg(*SMALL, "task.hold_duration=0.3")
    env = sim.make_env(cfg)
    estimators, errors, sides = {}, [], []
    window = cfg.tactile.window_fraction

    def check(time_step, action):
        o = time_step.observation
        for side in ("left", "right"):
            if side not in estimators:
                estimators[side] = ContactEstimator(o[f"tactile_{side}"], window)
            contact, depth = estimators[side](o[f"tactile_{side}"]), o[f"taxel_depth_{side}"].max()
            if depth == 0.0:
                assert contact.depth == 0.0
            elif depth > 1e-3:
                errors.append(contact.depth - depth)
                sides.append(np.sign(contact.location[0]) == (1 if side == "left" else -1))

    rollout(env, build_demonstrator(cfg.demonstrator, cfg), seed=0, on_step=check)
    assert len(errors) > 50
    assert np.sqrt(np.mean(np.square(errors))) < 5e-4  # metres
    assert np.mean(sides) > 0.95  # contacts below each apex: +u left, -u right (image)


@pytest.mark.slow
def test_success_rates_meet_the_targets(compose_cfg):
    """The ceiling: >= 98 % on the vial (100 poses), >= 90 % elsewhere (30 episodes)."""
    cfg = compose_cfg(*SMALL)
    (vial,) = measure(cfg, ["initial_pose"], episodes=100, workers=2)
    assert vial.success_rate >= 0.98, vial
    others = measure(cfg, [t for t in TRIALS if t != "initial_pose"], episodes=30, workers=2)
    for result in others:
        assert result.success_rate >= 0.9, result


def test_execution_noise_perturbs_the_command_and_labels_the_one_meant(compose_cfg):
    """The same first observation and seed: the label is the noise-free command."""
    noisy = "demonstrator.params.execution_noise.position=0.003"
    env = sim.make_env(compose_cfg(*SMALL))
    observation = env.reset().observation
    commands = {}
    for overrides in ((), (noisy,)):
        cfg = compose_cfg(*SMALL, *overrides)
        expert = build_demonstrator(cfg.demonstrator, cfg)
        expert.reset(observation, seed=3)
        commands[overrides] = (expert(observation), expert.label)
    clean, no_label = commands[()]
    executed, label = commands[(noisy,)]
    assert no_label is None
    np.testing.assert_array_equal(label, clean)
    assert 0 < np.abs(executed - clean)[[0, 1, 2, 6, 7, 8]].max() < 0.02
    np.testing.assert_array_equal(executed[[3, 4, 5, 9, 10, 11]], clean[[3, 4, 5, 9, 10, 11]])


def test_a_touch_from_below_is_the_desk_not_the_object(compose_cfg):
    """With 1 mm of execution noise a closing tip presses into the desk and reads a touch.

    Counted as the object's, it starts the squeeze on nothing, episode after episode;
    ``touch_steepest`` (45 deg) leaves touches from further below to the desk.
    """
    noisy = (*SMALL, "demonstrator.params.execution_noise.position=0.001",
             "demonstrator.params.execution_noise.angle=0.01")
    assert run_episode(compose_cfg(*noisy), "initial_pose", 1) == "timeout"
    steep = compose_cfg(*noisy, "demonstrator.params.touch_steepest=0.785")
    assert run_episode(steep, "initial_pose", 1) == "success"


def test_anchoring_takes_another_agents_tips_as_the_experts_own_command(compose_cfg):
    """``anchor`` inverts ``GraspCommand.to_action``: yaw, centre line, distances, height, roll."""
    import numpy as np


    cfg = compose_cfg("tactile.width=64", "tactile.height=64")
    expert = ScriptedDemonstrator(cfg.tactile, control_dt(cfg), cfg.demonstrator.params)
    expert.reset(sim.make_env(cfg).reset().observation, seed=0)
    other = GraspCommand(np.array([0.004, -0.003]), 0.2, 0.021, 0.017, 0.012, roll=0.3)
    expert.anchor(other.to_action(expert._home_quats))
    taken = expert._cmd
    assert taken.yaw == pytest.approx(0.2) and taken.roll == pytest.approx(0.3)
    assert taken.z == pytest.approx(0.012)
    assert taken.left + taken.right == pytest.approx(0.038)  # the centre slides along the line
    assert np.allclose(taken.to_action(expert._home_quats), other.to_action(expert._home_quats))
