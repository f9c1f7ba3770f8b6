"""The ``tactile`` config group: composed with Hydra, it builds a working sensor."""

import numpy as np
import pytest

from tactile_lfd.config import to_dataclass
from tactile_lfd.tactile import TactilePreprocessor, TacTip, press_rig
from tactile_lfd.tactile.schema import TactipConfig


def test_the_tactip_option_is_the_schema_defaults_and_the_python_api_runs_them(compose_cfg):
    # experiment=quick shrinks the camera; the paper's scale keeps the TacTip's own
    assert to_dataclass(compose_cfg("experiment=paper").tactile, TactipConfig) == TactipConfig()


def test_composed_config_builds_a_sensor_that_sees_a_press(compose_cfg):
    cfg = compose_cfg("tactile.width=256", "tactile.height=256", "tactile.seed=3")
    tactile = to_dataclass(cfg.tactile, TactipConfig)
    assert isinstance(tactile, TactipConfig) and tactile.seed == 3
    tactip = TacTip(cfg.tactile, "l_")  # a DictConfig is converted too
    assert tactip.reference_frame().shape == (256, 256, 3)
    rig = press_rig.PressRig(tactile, press_rig.plate(), "l_")
    rig.press(0.002)
    frame = tactip.render(tactip.read(rig.model, rig.data))
    preprocess = TactilePreprocessor(size=128, threshold=128, mask_radius=0.95, median_kernel=3)
    assert np.count_nonzero(preprocess(frame) != preprocess(tactip.reference_frame())) > 50


def test_geometry_override_reaches_the_pins(compose_cfg):
    cfg = compose_cfg("tactile.num_rings=8")
    tactip = TacTip(cfg.tactile, "l_")
    assert tactip.layout.num_pins == 3 * 8 * 9
    rig = press_rig.PressRig(tactip.cfg, press_rig.plate(), "l_")
    rig.press(0.002)
    assert tactip.read(rig.model, rig.data).depth.shape == (216,)


@pytest.mark.parametrize(
    ("override", "key"),
    [
        ("tactile.height=4", "tactile.height"),
        ("tactile.spread_sigma=-0.001", "tactile.spread_sigma"),
        ("tactile.brightness_jitter=1.5", "tactile.brightness_jitter"),
    ],
)
def test_bad_value_fails_naming_the_key(compose_cfg, override, key):
    with pytest.raises(ValueError, match=f"{key} must"):
        TacTip(compose_cfg(override).tactile, "l_")
