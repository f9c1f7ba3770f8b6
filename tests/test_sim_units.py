"""Rotations, push schedules and video frames."""

from __future__ import annotations

import cv2
import mujoco
import numpy as np
import pytest

from tactile_lfd import sim
from tactile_lfd.sim import rotations, video
from tactile_lfd.sim.perturbations import Push, PushSchedule, RandomPushes


def test_rotation_vectors_round_trip_and_match_mujoco():
    random = np.random.RandomState(0)
    axes = random.normal(size=(50, 3))
    rotvecs = axes / np.linalg.norm(axes, axis=1, keepdims=True) * random.uniform(0, 3.1, (50, 1))
    quats = rotations.rotvec_to_quat(rotvecs)
    np.testing.assert_allclose(rotations.quat_to_rotvec(quats), rotvecs, atol=1e-12)
    axis, expected = axes[0] / np.linalg.norm(axes[0]), np.zeros(4)
    mujoco.mju_axisAngle2Quat(expected, axis, 1.0)
    np.testing.assert_allclose(rotations.rotvec_to_quat(axis), expected)
    np.testing.assert_allclose(rotations.quat_to_rotvec(np.array([1.0, 0, 0, 0])), 0.0)
    product = np.zeros(4)
    mujoco.mju_mulQuat(product, quats[0], quats[1])
    np.testing.assert_allclose(rotations.quat_multiply(quats[0], quats[1]), product)


def test_push_schedule_timing():
    schedule = PushSchedule(
        [
            Push("up", 1.0, onset=0.5, duration=0.2),
            Push("left", 2.0, onset=1.0, duration=0.1, reference="start"),
        ]
    )
    np.testing.assert_allclose(schedule.force(1.05), [-2.0, 0, 0])
    np.testing.assert_allclose(schedule.force(0.6), 0.0)  # not grasped yet
    assert schedule.pending(5.0)
    schedule.grasp_time = 2.0
    np.testing.assert_allclose(schedule.force(2.6), [0, 0, 1.0])
    assert schedule.pending(2.65) and not schedule.pending(2.7)
    with pytest.raises(ValueError, match="not one of"):
        Push("sideways")


def test_random_pushes_are_drawn_from_the_recipe():
    recipe = RandomPushes(count=5, directions=("left", "up"), force=(0.2, 0.3), onset=(1.0, 2.0))
    pushes = recipe.sample(np.random.RandomState(0))
    assert len(pushes) == 5 and {p.direction for p in pushes} <= {"left", "up"}
    assert all(0.2 <= p.force <= 0.3 and 1.0 <= p.onset <= 2.0 for p in pushes)


def test_video_frame_puts_tactile_frames_beside_the_scene(tmp_path):
    env = sim.load("pinch_grasp", seed=0, tactile={"width": 40, "height": 30})
    time_step = env.reset()
    frame = video.video_frame(env.physics, time_step.observation, width=64, height=48)
    assert frame.shape == (48, 64 + 32, 3) and frame.dtype == np.uint8
    assert frame[:, :64].std() > 0  # the scene is rendered
    with pytest.raises(ValueError, match="cameras: .*scene"):
        video.render_scene(env.physics, camera="side")


def test_a_kept_camera_renders_what_a_new_camera_per_image_does():
    env = sim.load("pinch_grasp", seed=0, tactile={"width": 40, "height": 30})
    env.reset()
    kept = env.physics.camera("scene", 320, 240)
    assert env.physics.camera("scene", 320, 240) is kept
    assert env.physics.camera("scene", 160, 120) is not kept
    geom = env.physics.model.name2id("object", "geom")
    for _ in range(3):  # the scene moves between frames
        frame = video.render_scene(env.physics, 320, 240, outline="object")
        plain = env.physics.render(240, 320, camera_id="scene")  # dm_control: a new camera
        segments = env.physics.render(240, 320, camera_id="scene", segmentation=True)
        # the outline pass reuses the camera's buffer: the scene image must be a copy
        vial = (segments[..., 0] == geom) & (segments[..., 1] == int(mujoco.mjtObj.mjOBJ_GEOM))
        np.testing.assert_array_equal(frame, video.outlined(plain, vial))
        for _ in range(10):
            env.step(np.full(env.action_spec().shape, 0.002))


def test_video_frames_outline_the_object_and_label_the_tactile_frames():
    env = sim.load("pinch_grasp", seed=0, tactile={"width": 80, "height": 60})
    observation = env.reset().observation
    frame = video.video_frame(env.physics, observation, width=320, height=240)
    plain = video.render_scene(env.physics, 320, 240)
    segments = env.physics.render(240, 320, camera_id="scene", segmentation=True)
    vial = segments[..., 0] == env.physics.model.name2id("object", "geom")
    ring = (frame[:, :320] != plain).any(axis=2)
    beside = cv2.dilate(vial.astype(np.uint8), np.ones((3, 3), np.uint8)) > 0
    assert ring.sum() > 0.1 * vial.sum() and not (ring & (vial | ~beside)).any()  # around it
    assert (frame[:, :320][ring] == video.OUTLINE_RGB).all()
    colour = np.array(video.OUTLINE_RGB)
    for region in (plain[ring], plain[vial]):  # what was there: the desk, the tips; the vial
        assert np.linalg.norm(region - colour, axis=1).mean() > 150  # contrast
    panels = [cv2.resize(observation[f"tactile_{side}"], (160, 120), interpolation=cv2.INTER_AREA)
              for side in ("left", "right")]
    for panel, rows, label in zip(panels, (slice(0, 120), slice(120, 240)),
                                  video.TACTILE_LABELS, strict=True):
        np.testing.assert_array_equal(frame[rows, 320:], video.labelled(panel, label))
        assert (frame[rows, 320:] != panel).any()  # the label is drawn
    assert video.TACTILE_LABELS == ("left TacTip", "right TacTip")  # left on top
