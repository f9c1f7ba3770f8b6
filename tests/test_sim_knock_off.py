"""The re-grasp trials' knock-off rod: its path, and that it really breaks the pinch."""

from __future__ import annotations

import numpy as np
import pytest

from tactile_lfd import sim
from tactile_lfd.demos import build_demonstrator, rollout
from tactile_lfd.sim import knock_off, open_loop
from tactile_lfd.sim.rotations import quat_to_rotvec, rotvec_to_quat
from tactile_lfd.sim.scene import KNOCKER_HALF_LENGTH, KNOCKER_RADIUS

SMALL = ("tactile.width=64", "tactile.height=64")


def test_the_rod_goes_down_to_just_above_the_resting_object_and_back():
    radius, lift, clearance = 0.008, 0.05, 0.002
    centre = np.array([0.01, -0.02, radius + lift])
    stroke = knock_off.plan_stroke(
        2.0, centre, np.array([1.0, 0, 0, 0]), lift, radius, KNOCKER_RADIUS,
        KNOCKER_HALF_LENGTH, 0.2, clearance,
    )
    times = np.array([1.9, 2.0, (2.0 + stroke.end) / 2, stroke.end - 1e-9, stroke.end])
    path = stroke.positions(times)
    np.testing.assert_allclose(path[[0, -1]], [knock_off.PARK, knock_off.PARK])
    underside = path[1:4, 2] - KNOCKER_RADIUS
    assert underside[0] == pytest.approx(centre[2] + radius + knock_off.APPROACH)
    assert underside[1] == pytest.approx(2 * radius + clearance)  # the resting top + clearance
    assert underside[2] == pytest.approx(underside[0], abs=1e-6)
    np.testing.assert_allclose(path[1:4, :2], np.tile(centre[:2], (3, 1)))
    assert stroke.end == pytest.approx(2.0 + 2 * (lift + knock_off.APPROACH - clearance) / 0.2)
    # a capsule's axis (its local z) lies along the object's axis: y for an unturned object
    axis = quat_to_rotvec(stroke.quat)
    assert np.linalg.norm(axis) == pytest.approx(np.pi / 2)


@pytest.mark.parametrize("tilt_deg", [2.0, 16.0])
def test_a_rod_tilted_with_its_object_stops_before_its_end_strikes_the_resting_object(tilt_deg):
    """Its lowest point at least half the clearance above the resting top; level depth below."""
    radius, lift, clearance = 0.008, 0.05, 0.002
    centre = np.array([0.0, 0.0, radius + lift])
    tilt = np.radians(tilt_deg)
    tilted = rotvec_to_quat(np.array([tilt, 0.0, 0.0]))  # the object's axis (y) tilts
    stroke = knock_off.plan_stroke(2.0, centre, tilted, lift, radius, KNOCKER_RADIUS,
                                   KNOCKER_HALF_LENGTH, 0.2, clearance)
    bottom = stroke.positions(np.array([2.0 + stroke.depth / 0.2]))[0, 2]
    lowest = bottom - KNOCKER_RADIUS - KNOCKER_HALF_LENGTH * np.sin(tilt)
    level = lift + knock_off.APPROACH - clearance
    if KNOCKER_HALF_LENGTH * np.sin(tilt) <= clearance / 2:  # 2 degrees: as a level rod
        assert stroke.depth == pytest.approx(level)
    else:
        assert lowest == pytest.approx(2 * radius + clearance / 2)
        assert stroke.depth < level


@pytest.mark.e2e
def test_the_rod_pushes_a_held_vial_out_of_the_pinch_onto_the_desk():
    """An open-loop pinch that holds the vial against any push loses it to the rod."""
    env = sim.load("pinch_grasp_regrasp", seed=3, render_tactile=False, time_limit=7.0)
    lifts, rods = [], []

    def on_step(_):
        lifts.append(env.physics.object_lift())
        rods.append(env.physics.data.mocap_pos[2].copy())

    open_loop.run(env, open_loop.RollAndLift(), on_step=on_step)
    lifts, rods = np.array(lifts), np.array(rods)
    stroke = env.task._stroke
    assert stroke is not None and lifts.max() > 0.05
    assert env.task.outcome == sim.Outcome.DROPPED and lifts[-1] < 1e-3
    assert np.all(np.abs(env.physics.object_pose()[:2]) < 0.06)  # between the tips' homes
    np.testing.assert_allclose(rods[-1], knock_off.PARK)  # gone once its stroke is over
    assert rods[:, 2].min() < 2 * env.physics.object_radius() + 0.01


@pytest.mark.e2e
def test_the_expert_regrasps_and_the_hold_counts_only_after_the_rod(compose_cfg):
    cfg = compose_cfg(*SMALL)
    env = sim.load("pinch_grasp_regrasp", seed=5, tactile=cfg.tactile, robot=cfg.robot)
    rollout(env, build_demonstrator(cfg.demonstrator, cfg), seed=5)
    stroke = env.task._stroke
    assert env.task.outcome == sim.Outcome.SUCCESS
    assert env.physics.data.time >= stroke.end + env.task.settings.hold_duration - 1e-6
