"""A corpus of bad overrides: each fails before any stage runs, naming its key."""

from __future__ import annotations

import copy
import subprocess
import sys
from pathlib import Path

import pytest
import yaml
from omegaconf import OmegaConf
from omegaconf.errors import OmegaConfBaseException

from tactile_lfd import config

ROOT = Path(__file__).resolve().parents[1]

BAD = [
    # numbers out of range (config.POSITIVE / NON_NEGATIVE / UPPER)
    "task.physics_rate_hz=0", "task.physics_rate_hz=-960", "task.physics_rate_hz=1e7",
    "task.n_sub_steps=0", "task.n_sub_steps=5000", "task.time_limit=-5", "task.time_limit=0",
    "task.lift_height=0", "task.hold_duration=-1", "task.knock_off.speed=0",
    "task.knock_off.onset=-1", "task.knock_off.clearance=-0.001", "task.table_friction=-1",
    "task.initial_pose.position_range=-0.02", "task.initial_pose.yaw_range_deg=-5",
    "data.seed=-1", "data.num_demos=-1", "data.num_demos=0", "data.num_cae_trials=-3",
    "data.num_heldout_demos=-1", "collect.demo_attempts=0", "collect.cae_trial_time=0",
    "collect.workers=0", "encoder.batch_size=0", "encoder.max_epochs=0",
    "encoder.optimizer.lr=-1", "encoder.optimizer.weight_decay=-0.1", "encoder.seed=-2",
    "policy.chunk=0", "policy.batch_size=-64", "policy.max_epochs=0",
    "policy.optimizer.lr=-1", "policy.optimizer.lr=0", "policy.ensemble_decay=-0.05",
    "policy.replan_every=0", "policy.replan_every=41",
    "policy.encode_batch_size=0", "policy.step_fraction=0", "trainer.devices=0",
    "trainer.accumulate_grad_batches=0", "trainer.log_every_n_steps=0", "seed=-1",
    "eval.episodes=0", "eval.workers=-2", "eval.workers=0", "eval.seed=-1",
    "eval.torch_threads=0", "eval.pushes.count=-1", "eval.pushes.duration=0",
    "eval.video.stride=0", "eval.initial_pose.position_range=-0.01",
    "data.lock_timeout=0", "eval.wall_time_limit=-1", "collect.wall_time_limit=0",
    "export.crf=-1", "export.crf=52",
    "demonstrator.params.touch_steepest=0", "demonstrator.params.touch_steepest=-0.5",
    "demonstrator.params.touch_steepest=2.0",
    # fractions, filters, sizes, names
    "policy.split.val_fraction=1.5", "policy.split.test_fraction=-0.1",
    "encoder.split.val_fraction=1.0", "preprocess.image_median_kernel=2",
    "preprocess.command_median_kernel=0", "preprocess.ssim_window=4",
    "preprocess.image_size=60", "preprocess.image_size=1024", "trainer.precision=64x",
    "trainer.precision=16-mixed", "train.pin_memory=maybe",
    "trainer.enable_progress_bar=false", "policy.monitor=val/los", "stage=evalute",
    "eval.objects=[vail]", "eval.objects=[]", "eval.pushes.directions=[sideways]",
    # typed by the schema (an enum, a type or a key)
    "data.source=simm", "demonstrator.params.profile=foo", "policy.target=delt",
    "data.compression=zip", "task.n_sub_steps=many", "eval.protocols=[initial_pos]",
    "task.uncertainty.table_height=0.02", "tactile.widht=64", "export.format=parquet",
]


@pytest.fixture(scope="module")
def default_cfg():
    return config.compose()


def _key(override: str) -> str:
    return override.split("=")[0].lstrip("+")


def _apply(cfg, override: str):
    """``override`` set on a copy of ``cfg`` as the schema's typed node takes it."""
    key, value = override.split("=", 1)
    cfg = copy.deepcopy(cfg)
    OmegaConf.update(cfg, key, yaml.safe_load(value), merge=False)
    return cfg


def test_the_corpus_is_large_and_every_entry_is_distinct():
    assert len(BAD) >= 50 and len(set(BAD)) == len(BAD)


@pytest.mark.parametrize("override", BAD)
def test_a_bad_override_fails_at_validation_naming_its_key(default_cfg, override):
    key = _key(override)
    with pytest.raises((ValueError, OmegaConfBaseException)) as error:
        config.validate(_apply(default_cfg, override))
    message = str(error.value)
    assert key.split(".")[-1] in message or key.replace(".val_fraction", "") in message


def test_every_rule_names_a_key_of_the_config(default_cfg):
    keys = [*config.POSITIVE, *config.NON_NEGATIVE, *config.ODD, *config.UPPER]
    missing = [k for k in keys if OmegaConf.select(default_cfg, k, default="missing") == "missing"]
    assert not missing
    assert all(OmegaConf.select(default_cfg, f"{k}.val_fraction") is not None
               for k in config.FRACTIONS)


def test_good_values_at_the_bounds_pass(default_cfg):
    for override in ("data.num_cae_trials=0", "policy.split.test_fraction=0",
                     "preprocess.image_size=256", "eval.workers=null",
                     "trainer.enable_progress_bar=false", "task.initial_pose.position_range=0",
                     "trainer.precision=bf16-mixed", "demonstrator.params.touch_steepest=1.5707",
                     "demonstrator.params.touch_steepest=null"):
        cfg = _apply(default_cfg, override)
        if override.startswith("trainer.enable"):
            cfg.trainer.callbacks = []
        config.validate(cfg)


def test_the_whole_config_is_checked_whichever_stages_run(default_cfg):
    cfg = _apply(default_cfg, "eval.objects=[vail]")
    cfg.stage = "collect"
    with pytest.raises(ValueError, match="eval.objects"):
        config.validate(cfg)


@pytest.mark.e2e
def test_run_py_fails_before_the_first_stage_and_writes_nothing(tmp_path):
    result = subprocess.run(
        [sys.executable, str(ROOT / "run.py"), "policy.chunk=0", f"hydra.run.dir={tmp_path}/run",
         f"data.root={tmp_path}/data"],
        capture_output=True, text=True, timeout=120, cwd=tmp_path,
    )
    assert result.returncode != 0 and "policy.chunk=0 is invalid" in result.stderr
    assert not (tmp_path / "data").exists()
