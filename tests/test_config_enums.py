"""Fixed-value strings are enums (a typo fails at compose time, listing the valid values);
``stage`` and ``policy.monitor`` are checked by :func:`tactile_lfd.config.validate`."""

from __future__ import annotations

import pytest
from hydra.errors import ConfigCompositionException

from tactile_lfd.config import StageName, stage_names
from tactile_lfd.study.pipeline import STAGES


@pytest.mark.parametrize("override, valid", [
    ("data.source=simulated", "sim, recorded, lerobot"),
    ("data.compression=zip", "lzf, gzip, none"),
    ("data.frames=pixels", "raw, state"),
    ("policy.target=absolut", "absolute, delta"),
    ("encoder.kinds=[cae_trials]", "demo, cae_trial"),
    ("demonstrator.params.profile=minjerk", "linear, min_jerk"),
    ("eval.pushes.directions=[left,rigth]", "left, right, up, down"),
])
def test_a_typo_fails_at_compose_time_listing_the_valid_values(compose_cfg, override, valid):
    with pytest.raises(ConfigCompositionException) as error:
        compose_cfg(override)
    assert f"expected one of [{valid}]" in str(error.value.__cause__ or error.value)


@pytest.mark.parametrize("override, message", [
    ("stage=preveiw", "known stages: .*'preview'"),
    ("stage=[collect,evalute]", "known stages: .*'evaluate'"),
    ("policy.monitor=val/los", "valid: .*'val/loss_next'"),
])
def test_stage_and_monitor_typos_fail_when_composed_listing_the_valid_ones(
    compose_cfg, override, message
):
    with pytest.raises(ValueError, match=message):
        compose_cfg(override)


def test_one_stage_or_a_list_still_compose(compose_cfg):
    assert stage_names(compose_cfg("stage=preview").stage) == [StageName.preview]
    assert stage_names(compose_cfg("stage=[collect,report]").stage) == ["collect", "report"]
    assert stage_names(compose_cfg().stage) is None


def test_the_stage_names_are_the_pipelines():
    assert [s.value for s in StageName] == list(STAGES)


def test_enum_values_read_as_their_strings(compose_cfg):
    cfg = compose_cfg("data=recorded")
    assert cfg.data.source == "recorded" and f"{cfg.data.source}" == "recorded"
    assert str(cfg.policy.target) == "absolute"
