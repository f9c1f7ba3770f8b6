"""Compose-time validation of the config: typos and wrong types fail with the key's name."""

import pytest
from hydra.errors import ConfigCompositionException, MissingConfigException


def test_default_config_composes(compose_cfg):
    cfg = compose_cfg()
    assert cfg.task.name == "pinch_grasp"
    assert cfg.tactile.radius == pytest.approx(0.02)


def test_override_changes_value(compose_cfg):
    assert compose_cfg("tactile.radius=0.021").tactile.radius == pytest.approx(0.021)


def test_misspelt_key_fails_naming_it(compose_cfg):
    with pytest.raises(ConfigCompositionException, match="tactile.radus"):
        compose_cfg("tactile.radus=0.021")


def test_wrong_type_fails_naming_key(compose_cfg):
    with pytest.raises(ConfigCompositionException, match="tactile.radius"):
        compose_cfg("tactile.radius=abc")


def test_unknown_group_option_lists_valid_ones(compose_cfg):
    with pytest.raises(MissingConfigException, match="tactip"):
        compose_cfg("tactile=tactipp")


def test_each_fusion_brings_its_head_so_fusion_sweeps_compose(compose_cfg):
    assert compose_cfg().policy.name == "conv_fcn"
    assert compose_cfg("fusion=flatten").policy.name == "fcn"
    assert compose_cfg("fusion=proprio_only").policy.name == "fcn"
