"""The elastomer model on real MuJoCo presses: how the pins move."""

from dataclasses import replace

import cv2
import numpy as np
import pytest

from tactile_lfd.tactile import press_rig
from tactile_lfd.tactile.schema import TactipConfig
from tactile_lfd.tactile.sensor import TacTip
from tactile_lfd.tactile.state import TaxelState

CFG = replace(TactipConfig(), width=256, height=256)
PREFIX = "rig_"


@pytest.fixture(scope="module")
def tactip():
    return TacTip(CFG, PREFIX)


@pytest.fixture(scope="module")
def plate_rig():
    return press_rig.PressRig(CFG, press_rig.plate(), PREFIX)


def _pressed(tactip, rig, depth, **press):
    rig.press(depth, **press)
    return tactip.read(rig.model, rig.data)


def _angle_deg(vector):
    return np.rad2deg(np.arctan2(vector[1], vector[0]))


def _angle_gap_deg(a, b, period=360.0):
    return abs((a - b + period / 2) % period - period / 2)


def test_rest_state_moves_no_pin(tactip):
    assert not tactip.displacement(TaxelState.at_rest(330)).any()


def test_deeper_plate_press_moves_pins_more(tactip, plate_rig):
    means = []
    for depth in (0.0005, 0.001, 0.002, 0.003, 0.004):
        moved = tactip.displacement(_pressed(tactip, plate_rig, depth))
        means.append(np.linalg.norm(moved, axis=1).mean())
    assert means[0] > 0
    assert np.all(np.diff(means) > 0), means


def test_central_press_pushes_pins_outward(tactip, plate_rig):
    moved = tactip.displacement(_pressed(tactip, plate_rig, 0.002))
    rest = tactip.layout.image_coords
    radial = np.sum(moved * rest, axis=1)
    assert radial.min() > -1e-12 and radial.max() > 0
    # Far pins barely move: the outermost ring moves < 5% of the strongest.
    magnitude = np.linalg.norm(moved, axis=1)
    assert magnitude[-60:].max() < 0.05 * magnitude.max()


@pytest.mark.parametrize("azimuth", [0.0, 60.0, 135.0, 250.0])
def test_off_centre_press_moves_image_centroid_towards_contact(tactip, plate_rig, azimuth):
    """Tilting the sensor puts the contact at a known sensor-frame azimuth; the changed
    pixels of the rendered frame must lie that way from the image centre (x -> right,
    y -> down)."""
    radii = []
    for tilt in (15.0, 35.0):
        state = _pressed(tactip, plate_rig, 0.002, orientation=press_rig.tilted(tilt, azimuth))
        frame, reference = (
            cv2.cvtColor(f, cv2.COLOR_RGB2GRAY).astype(float)
            for f in (tactip.render(state), tactip.reference_frame())
        )
        change = np.abs(frame - reference)
        rows, cols = np.indices(change.shape)
        centroid = np.array([np.sum(cols * change), np.sum(rows * change)]) / change.sum()
        offset = centroid - (np.array(change.shape[::-1]) - 1) / 2
        assert _angle_gap_deg(_angle_deg(offset), azimuth) < 5.0
        radii.append(np.linalg.norm(offset))
    assert radii[1] > radii[0]


def _principal_axis_deg(weights, points):
    mean = weights @ points / weights.sum()
    centred = points - mean
    scatter = np.einsum("i,ij,ik->jk", weights, centred, centred)
    _, vectors = np.linalg.eigh(scatter)
    return _angle_deg(vectors[:, -1]) % 180.0


def test_cylinder_yaw_turns_the_displacement_axis(tactip):
    """A cylinder yawed by theta turns the displacement field's principal axis by theta
    (mirrored: the apex-down sensor's y axis is the world's -y)."""
    axes = {}
    for yaw in (0.0, 20.0, 45.0, 70.0, 120.0):
        rig = press_rig.PressRig(CFG, press_rig.cylinder(0.0078, yaw), PREFIX)
        moved = tactip.displacement(_pressed(tactip, rig, 0.002))
        axes[yaw] = _principal_axis_deg(np.sum(moved**2, axis=1), tactip.layout.image_coords)
        world_axis = np.array([np.cos(np.deg2rad(yaw)), np.sin(np.deg2rad(yaw)), 0.0])
        expected = _angle_deg(world_axis @ rig.orientation) % 180.0
        assert _angle_gap_deg(axes[yaw], expected, 180.0) < 3.0
    for yaw, axis in axes.items():
        assert _angle_gap_deg(axis - axes[0.0], -yaw, 180.0) < 3.0


def test_sliding_drags_contact_pins_with_the_friction(tactip, plate_rig):
    state = _pressed(tactip, plate_rig, 0.002, slide_velocity=(0.01, 0.0))
    without_shear = replace(state, shear=np.zeros(2))
    drag = tactip.displacement(state) - tactip.displacement(without_shear)
    in_contact = state.depth > 0
    along = drag[in_contact] @ (state.shear / np.linalg.norm(state.shear))
    assert along.min() > 0
    # Pins far from the contact barely follow.
    assert np.abs(drag[~in_contact][-60:]).max() < 0.05 * along.max()


def test_shear_drag_saturates(tactip):
    depth = np.zeros(330)
    depth[:20] = 0.001
    unsheared = tactip.displacement(TaxelState(depth, np.zeros(2), 1.0))
    drags = [
        np.abs(tactip.displacement(TaxelState(depth, np.array([f, 0.0]), 1.0)) - unsheared).max()
        for f in (1.0, 10.0, 1000.0)
    ]
    arc = CFG.radius * np.deg2rad(CFG.max_polar_angle_deg)  # metres per image unit
    assert drags[0] < drags[1] < drags[2] <= CFG.max_shear_displacement / arc


def _full_products(elastomer, state):
    """The displacement with both maps applied to all pins (full matrix-vector products)."""
    indentation, share = elastomer._indentation, elastomer._contact_share  # row j: pin j's
    moved = (indentation.T @ state.depth).reshape(-1, 2)
    drag = CFG.shear_gain * state.shear
    stretch = np.hypot(*drag)
    limit = CFG.max_shear_displacement
    drag *= limit * np.tanh(stretch / limit) / stretch
    arc = CFG.radius * np.deg2rad(CFG.max_polar_angle_deg)  # metres per image unit
    return moved + (share.T @ (state.depth > 0))[:, None] * (drag / arc)


@pytest.mark.parametrize(
    ("depth", "slide"), [(0.001, (0.01, 0.0)), (0.002, (0.0, -0.01)), (0.003, (0.007, 0.007))]
)
def test_touching_pins_give_the_full_products_and_the_same_frame(tactip, plate_rig, depth, slide):
    """Summing the maps' rows of the touching pins only changes the rounding (~1e-16), and
    renders the same 640x480 frame as the full products."""
    state = _pressed(tactip, plate_rig, depth, slide_velocity=slide)
    assert 0 < np.count_nonzero(state.depth) < 100 and np.any(state.shear != 0)
    moved, full = tactip.displacement(state), _full_products(tactip.elastomer, state)
    np.testing.assert_allclose(moved, full, rtol=0, atol=1e-15)
    camera = TacTip(replace(CFG, width=640, height=480), PREFIX).renderer
    np.testing.assert_array_equal(camera.render(moved), camera.render(full))


@pytest.mark.parametrize("key", ["spread_sigma", "shear_sigma", "max_shear_displacement"])
def test_bad_length_is_named(key):
    with pytest.raises(ValueError, match=f"tactile.{key}"):
        TacTip(replace(CFG, **{key: 0.0}), PREFIX)
