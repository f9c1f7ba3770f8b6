"""The paper's tactile image preprocessing on rendered frames."""

from dataclasses import replace

import cv2
import numpy as np
import pytest

from tactile_lfd.tactile import press_rig
from tactile_lfd.tactile.preprocess import FOREGROUND, TactilePreprocessor, binary_median
from tactile_lfd.tactile.schema import TactipConfig
from tactile_lfd.tactile.sensor import TacTip

PAPER = {"size": 256, "threshold": 128, "mask_radius": 0.95, "median_kernel": 5}


@pytest.fixture(scope="module")
def tactip():
    return TacTip(TactipConfig(), "l_")  # the default 640x480 camera


@pytest.fixture(scope="module")
def preprocess():
    return TactilePreprocessor(**PAPER)


def _pins(binary):
    return cv2.connectedComponents(binary, connectivity=8)[0] - 1  # minus the background


def test_undeformed_frame_shows_330_separate_pins(tactip, preprocess):
    binary = preprocess(tactip.reference_frame())
    assert binary.shape == (256, 256) and binary.dtype == np.uint8
    assert set(np.unique(binary)) == {0, FOREGROUND}
    assert _pins(binary) == 330


def test_square_frame_gives_the_same_pins(preprocess):
    square = TacTip(replace(TactipConfig(), width=256, height=256), "l_")
    assert _pins(preprocess(square.reference_frame())) == 330


def test_every_blob_is_a_pin_where_the_camera_put_it(tactip, preprocess):
    """No noise speckle or housing survives, and blobs sit on the pins' pixels (the
    640x480 frame is centre-cropped to 480x480, then scaled to 256)."""
    binary = preprocess(tactip.reference_frame())
    rows, cols = np.indices(binary.shape)
    assert not binary[np.hypot(rows - 127.5, cols - 127.5) > 0.95 * 128].any()
    centroids = cv2.connectedComponentsWithStats(binary)[3][1:]  # (330, 2) col, row
    pins = tactip.renderer.pin_pixels(np.zeros((330, 2))) - (80.0, 0.0)
    pins = (pins + 0.5) * 256 / 480 - 0.5
    nearest = np.linalg.norm(centroids[:, None] - pins[None], axis=2).min(axis=1)
    assert nearest.max() < 1.5


def test_pressed_frame_differs_and_batch_matches(tactip, preprocess):
    rig = press_rig.PressRig(tactip.cfg, press_rig.plate(), "l_")
    rig.press(0.002, press_rig.tilted(20.0, 45.0))
    frames = np.stack([tactip.reference_frame(), tactip.render(tactip.read(rig.model, rig.data))])
    batch = preprocess.batch(frames)
    assert batch.shape == (2, 256, 256)
    np.testing.assert_array_equal(batch[1], preprocess(frames[1]))
    assert np.count_nonzero(batch[0] != batch[1]) > 500


def test_grayscale_input_matches_rgb(tactip, preprocess):
    """Gray frames (real recordings) are taken too; only rounding tells them apart."""
    gray = cv2.cvtColor(tactip.reference_frame(), cv2.COLOR_RGB2GRAY)
    differ = preprocess(gray) != preprocess(tactip.reference_frame())
    assert np.count_nonzero(differ) < 0.002 * differ.size


@pytest.mark.parametrize(
    ("key", "value", "config_key"),
    [
        ("size", 0, "preprocess.image_size"),
        ("threshold", 300, "preprocess.threshold"),
        ("mask_radius", 0.0, "preprocess.mask_radius"),
        ("median_kernel", 4, "preprocess.image_median_kernel"),
    ],
)
def test_bad_parameter_is_named(key, value, config_key):
    with pytest.raises(ValueError, match=rf"{key} \({config_key}\) must .* got {value}"):
        TactilePreprocessor(**{**PAPER, key: value})


def test_rejects_float_frames(preprocess):
    with pytest.raises(ValueError, match="uint8"):
        preprocess(np.zeros((64, 64, 3)))


@pytest.mark.parametrize("kernel", [3, 5, 7, 17])
def test_binary_median_equals_cv2_median_blur(kernel):
    rng = np.random.default_rng(kernel)
    for density in (0.05, 0.5, 0.95):
        ones = (rng.random((67, 90)) < density).astype(np.uint8)  # odd size: borders matter
        np.testing.assert_array_equal(
            binary_median(ones, kernel), cv2.medianBlur(ones * np.uint8(FOREGROUND), kernel)
        )


def test_preprocessing_equals_the_median_blur_pipeline(tactip, preprocess):
    """The box-sum median gives what cv2.medianBlur after the threshold gave."""
    rig = press_rig.PressRig(tactip.cfg, press_rig.plate(), "l_")
    rig.press(0.002, press_rig.tilted(20.0, 45.0))
    frame = tactip.render(tactip.read(rig.model, rig.data))
    square = cv2.resize(frame[:, 80:560], (256, 256), interpolation=cv2.INTER_LINEAR)
    masked = cv2.bitwise_and(cv2.cvtColor(square, cv2.COLOR_RGB2GRAY), preprocess.mask)
    binary = cv2.threshold(masked, PAPER["threshold"], FOREGROUND, cv2.THRESH_BINARY)[1]
    expected = cv2.medianBlur(binary, PAPER["median_kernel"])
    np.testing.assert_array_equal(preprocess(frame), expected)


def test_grey_keeps_a_press_the_binary_image_hides(tactip):
    """``threshold=None``: the masked grey image, in which a shallow press (0.3 mm, a tip
    resting on the desk) changes far more pixels than in the binary image."""
    grey = TactilePreprocessor(size=64, threshold=None, mask_radius=0.95, median_kernel=1)
    binary = TactilePreprocessor(size=64, threshold=128, mask_radius=0.95, median_kernel=1)
    rig = press_rig.PressRig(tactip.cfg, press_rig.plate(), "l_")
    rig.press(0.0003, press_rig.tilted(0.0, 0.0))
    rest, pressed = tactip.reference_frame(), tactip.render(tactip.read(rig.model, rig.data))
    square = cv2.cvtColor(cv2.resize(rest[:, 80:560], (64, 64)), cv2.COLOR_RGB2GRAY)
    np.testing.assert_array_equal(grey(rest), cv2.bitwise_and(square, grey.mask))
    assert len(np.unique(grey(rest))) > 2
    grey_changed = (np.abs(grey(pressed).astype(int) - grey(rest)) > 8).sum()
    binary_changed = (binary(pressed) != binary(rest)).sum()
    assert grey_changed > 3 * max(binary_changed, 1), (grey_changed, binary_changed)


@pytest.mark.parametrize("threshold", [-1, 255])
def test_a_bad_threshold_names_its_key(threshold):
    with pytest.raises(ValueError, match="preprocess.threshold"):
        TactilePreprocessor(size=64, threshold=threshold, mask_radius=0.95, median_kernel=1)
