"""Checkpoints load without running code: a crafted one is refused by every entry point."""

import re
from pathlib import Path

import pytest
import torch
from hydra.utils import instantiate

from tactile_lfd.models.checkpoints import CheckpointError, load_checkpoint
from tactile_lfd.models.factory import (
    StageCheckpoints,
    build_policy,
    load_encoder,
    load_policy,
)
from tactile_lfd.models.policy import Policy
from tactile_lfd.models.training import resume_checkpoint, train_cae
from tactile_lfd.testing.toy_data import toy_episodes

SMALL = ("encoder=cae_small", "preprocess.image_size=32")


@pytest.fixture
def checkpoints(compose_cfg, tmp_path, save_stage_checkpoints, write_code_running_checkpoint):
    """A real policy's two stage checkpoints, and a code-running copy of the CAE's.

    The crafted one lies where a run keeps its CAE's last checkpoint, so that every form
    of ``train.resume`` finds it.
    """
    cfg = compose_cfg(*SMALL)
    policy = Policy.from_config(cfg)
    good = save_stage_checkpoints(policy, tmp_path, instantiate(cfg.encoder.optimizer))
    marker = tmp_path / "MARKER"
    crafted = write_code_running_checkpoint(
        tmp_path / "run" / "cae" / "checkpoints" / "last.ckpt", marker,
        load_checkpoint(good["cae"]["checkpoint"]),
    )
    return cfg, good, crafted, marker


def test_the_crafted_checkpoint_runs_code_when_code_is_allowed(checkpoints, tmp_path):
    """The control: unpickled as the project did before, the crafted file runs its code."""
    _, _, crafted, marker = checkpoints
    torch.load(crafted, weights_only=False)
    assert marker.is_file()


ENTRY_POINTS = {
    "load_checkpoint": lambda cfg, good, path: load_checkpoint(path),
    "load_encoder": lambda cfg, good, path: load_encoder(cfg, path),
    "load_policy": lambda cfg, good, path: load_policy(
        cfg, load_encoder(cfg, good["cae"]["checkpoint"]), path),
    "build_policy(StageCheckpoints)": lambda cfg, good, path: build_policy(
        cfg, StageCheckpoints(str(path), good["bc"]["checkpoint"])),
    "build_policy(file)": lambda cfg, good, path: build_policy(cfg, path),
    "train.resume=FILE": lambda cfg, good, path: resume_checkpoint(
        str(path), "cae", path.parents[2] / "other"),
    "train.resume=RUN_DIR": lambda cfg, good, path: resume_checkpoint(
        str(path.parents[2]), "cae", path.parents[2] / "other"),
    "train.resume=true": lambda cfg, good, path: resume_checkpoint(True, "cae", path.parents[1]),
}


@pytest.mark.parametrize("entry", ENTRY_POINTS)
def test_every_entry_point_refuses_a_checkpoint_that_runs_code(checkpoints, entry):
    cfg, good, crafted, marker = checkpoints
    with pytest.raises(CheckpointError, match=rf"checkpoint {re.escape(str(crafted))} refused"
                                              r".*could run code.*posix\.system"):
        ENTRY_POINTS[entry](cfg, good, crafted)
    assert not marker.exists()


def test_training_refuses_to_resume_from_a_checkpoint_that_runs_code(
    checkpoints, compose_cfg, tmp_path
):
    """``train.resume=PATH`` through ``train_cae``: refused before Lightning reads it."""
    _, _, crafted, marker = checkpoints
    cfg = compose_cfg("encoder=cae_small", "trainer=debug", "logger=csv",
                      f"train.resume={crafted}")
    episodes = toy_episodes(demos=0, cae_trials=2, frames=8, size=64)
    with pytest.raises(CheckpointError, match=rf"checkpoint {re.escape(str(crafted))} refused"):
        train_cae(cfg, episodes, tmp_path / "job")
    assert not marker.exists()


@pytest.mark.parametrize("cut", [0, 100, -100])
def test_a_truncated_checkpoint_is_reported_with_its_path(checkpoints, tmp_path, cut):
    cfg, good, _, _ = checkpoints
    data = Path(good["cae"]["checkpoint"]).read_bytes()
    broken = tmp_path / "broken.ckpt"
    broken.write_bytes(data[:cut])
    with pytest.raises(CheckpointError, match=rf"checkpoint {re.escape(str(broken))} cannot be "
                                              r"read \(truncated or not a checkpoint\)"):
        load_encoder(cfg, broken)


def test_a_missing_checkpoint_is_named(checkpoints, tmp_path):
    cfg, _, _, _ = checkpoints
    with pytest.raises(FileNotFoundError, match=re.escape(str(tmp_path / "none.ckpt"))):
        load_encoder(cfg, tmp_path / "none.ckpt")


def test_real_checkpoints_still_load(checkpoints, tmp_path):
    cfg, good, _, _ = checkpoints
    policy = build_policy(cfg, StageCheckpoints(good["cae"]["checkpoint"],
                                                good["bc"]["checkpoint"]))
    assert build_policy(cfg, policy.save(tmp_path / "policy.pt")) is not None
    assert resume_checkpoint(good["cae"]["checkpoint"], "cae", tmp_path) == str(
        good["cae"]["checkpoint"])
