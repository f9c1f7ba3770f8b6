"""The inner-camera renderer: a TacTip-like frame, deterministic in the displacement."""

from dataclasses import replace

import numpy as np
import pytest

from tactile_lfd.tactile import press_rig
from tactile_lfd.tactile.renderer import SUBPIXEL, _splat
from tactile_lfd.tactile.schema import TactipConfig
from tactile_lfd.tactile.sensor import TacTip

CFG = replace(TactipConfig(), width=320, height=240)


@pytest.fixture(scope="module")
def tactip():
    return TacTip(CFG, "l_")


def test_frame_has_the_configured_size(tactip):
    frame = tactip.reference_frame()
    assert frame.shape == (240, 320, 3) and frame.dtype == np.uint8


def test_no_contact_gives_the_reference_frame_exactly(tactip):
    rig = press_rig.PressRig(CFG, press_rig.plate(), "l_")
    rig.press(0.002)
    assert not np.array_equal(
        tactip.render(tactip.read(rig.model, rig.data)), tactip.reference_frame()
    )
    rig.press(-0.003)  # lifted off again
    np.testing.assert_array_equal(
        tactip.render(tactip.read(rig.model, rig.data)), tactip.reference_frame()
    )


def test_rendering_is_deterministic_given_the_seed(tactip):
    displacement = np.random.default_rng(1).normal(0.0, 0.02, (330, 2))
    same_seed = TacTip(CFG, "l_")
    other_seed = TacTip(replace(CFG, seed=1), "l_")
    frame = tactip.renderer.render(displacement)
    np.testing.assert_array_equal(frame, tactip.renderer.render(displacement))
    np.testing.assert_array_equal(frame, same_seed.renderer.render(displacement))
    assert not np.array_equal(frame, other_seed.renderer.render(displacement))


def test_a_frame_does_not_depend_on_the_frames_before(tactip):
    """The splat's indices kept between frames (some pins moved, the box changed, back)
    give each frame exactly as a fresh renderer draws it."""
    rng = np.random.default_rng(3)
    small = rng.normal(0.0, 0.002, (330, 2))
    moved = small.copy()
    moved[:40] += 0.02  # a few pins move by pixels, the box stays
    sequence = [small, moved, rng.normal(0.0, 0.2, (330, 2)), small, np.zeros((330, 2)), moved]
    fresh = [TacTip(CFG, "l_").renderer.render(d) for d in sequence]
    for displacement, expected in zip(sequence, fresh, strict=True):
        np.testing.assert_array_equal(tactip.renderer.render(displacement), expected)


def test_white_pins_on_black_inside_a_circle(tactip):
    gray = tactip.reference_frame().mean(axis=2)
    rows, cols = np.indices(gray.shape)
    radius = np.hypot(cols - 159.5, rows - 119.5) / (CFG.window_fraction * 120)
    assert np.percentile(gray[radius < 0.8], 30) < 40  # black between the pins
    assert np.percentile(gray[radius < 0.8], 99) > 180  # bright pins
    assert gray[radius > 1.05].max() < 40  # no pin outside the window
    assert np.ptp(gray[radius > 1.05]) > 0  # the noise is there, for preprocessing to remove


def test_pin_moves_where_its_displacement_points(tactip):
    """One pin moved by +u (sensor +x) lights pixels right of its rest position."""
    displacement = np.zeros((330, 2))
    displacement[0] = (0.05, 0.0)
    rest_col, rest_row = tactip.renderer.pin_pixels(np.zeros((330, 2)))[0]
    moved_col, moved_row = tactip.renderer.pin_pixels(displacement)[0]
    assert moved_col > rest_col + 4 and moved_row == rest_row
    change = tactip.renderer.render(displacement).astype(int) - tactip.reference_frame()
    rows, cols = np.nonzero(change.sum(axis=2) > 150)
    assert rows.size > 0
    assert abs(cols.mean() - moved_col) < 2 and abs(rows.mean() - moved_row) < 2


@pytest.mark.parametrize(
    ("key", "value"),
    [
        ("width", 8),
        ("window_fraction", 1.5),
        ("pin_radius", 0.0),
        ("vignetting", 1.0),
        ("pin_brightness", 300.0),
        ("noise_std", -1.0),
    ],
)
def test_bad_camera_parameter_is_named(key, value):
    with pytest.raises(ValueError, match=f"tactile.{key} must"):
        TacTip(replace(CFG, **{key: value}), "l_")


def _dense_render(renderer, displacement):
    """The frame accumulated in float64 over the whole image, the plain way."""
    height, width = renderer.height, renderer.width
    centres = renderer.pin_pixels(displacement)
    brightness = renderer._brightness * (
        1.0 - CFG.vignetting * np.minimum(renderer._radial(centres), 1.0)
    )
    fine = np.floor(centres * SUBPIXEL).astype(np.int64)
    col, row = np.clip(fine // SUBPIXEL, renderer._low.T, renderer._high.T).T
    phase = fine % SUBPIXEL
    index = (row * width + col)[:, None] + renderer._offsets[1] * width + renderer._offsets[0]
    weight = renderer._sprites[phase[:, 1] * SUBPIXEL + phase[:, 0]] * brightness[:, None]
    light = np.bincount(index.ravel(), weight.ravel().astype(float), minlength=height * width)
    pins = np.clip(np.rint(light.reshape(height, width)), 0, 255)
    return np.clip(renderer._background + pins[..., None], 0, 255).astype(np.uint8)


@pytest.mark.parametrize("spread", [0.0, 0.03, 0.5])
def test_render_matches_a_dense_float64_render_up_to_rounding(tactip, spread):
    """Accumulating only the lit box, in float32, changes no pixel by more than one level."""
    displacement = np.random.default_rng(2).normal(0.0, spread, (330, 2))
    frame = tactip.renderer.render(displacement).astype(int)
    dense = _dense_render(tactip.renderer, displacement).astype(int)
    assert np.abs(frame - dense).max() <= 1
    assert np.count_nonzero(frame != dense) <= 1e-4 * frame.size


def test_the_compiled_splat_sums_as_np_add_at_bit_for_bit():
    """Overlapping sprites (up to all pins on one pixel), float32: the same sums and roundings."""
    rng = np.random.default_rng(0)
    pins, reach, pixels = 40, 30, 50
    index = rng.integers(0, pixels, (pins, reach))
    sprites = rng.random((SUBPIXEL**2, reach), dtype=np.float32)
    phase = rng.integers(0, SUBPIXEL**2, pins)
    brightness = (255 * rng.random(pins)).astype(np.float32)
    light = np.zeros(pixels, np.float32)
    _splat(light, index, sprites, phase, brightness)
    expected = np.zeros(pixels, np.float32)
    np.add.at(expected, index.ravel(), (sprites[phase] * brightness[:, None]).ravel())
    np.testing.assert_array_equal(light, expected)
