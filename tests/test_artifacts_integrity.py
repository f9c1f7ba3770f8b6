"""Artifacts record their files relative and hashed; copies read their own; damage heals."""

import json
import logging
import re
import shutil
from pathlib import Path

import pytest
import torch

from tactile_lfd.data.artifacts import MARKER, cached_artifact
from tactile_lfd.data.dataset import file_sha256
from tactile_lfd.models.checkpoints import load_checkpoint

FILES = {"checkpoint": load_checkpoint}
CHECKPOINT = "cae/checkpoints/best.ckpt"


def write_weights(folder: Path, value: float) -> dict:
    """A stage's computation: a checkpoint of weights ``value`` and results naming it."""
    path = folder / CHECKPOINT
    path.parent.mkdir(parents=True, exist_ok=True)
    torch.save({"state_dict": {"w": torch.full((4,), value)}, "stage": "cae"}, path)
    return {"checkpoint": str(path), "value": value}


def weights(results: dict) -> float:
    return load_checkpoint(results["checkpoint"])["state_dict"]["w"][0].item()


def artifact(cache: Path, value: float = 1.0):
    return cached_artifact(cache, "train_cae", {"a": 1}, lambda f: write_weights(f, value), FILES)


def test_checkpoints_are_recorded_relative_to_the_artifact_with_their_hash(tmp_path):
    first = artifact(tmp_path / "cache")
    record = json.loads((first.path / MARKER).read_text())
    assert record["results"] == {"checkpoint": CHECKPOINT, "value": 1.0}
    assert record["files"] == {CHECKPOINT: file_sha256(first.path / CHECKPOINT)}
    again = artifact(tmp_path / "cache", 2.0)
    assert again.cached and again.results["checkpoint"] == str(first.path / CHECKPOINT)
    assert weights(again.results) == 1.0


def test_a_copied_cache_loads_its_own_weights(tmp_path):
    original = artifact(tmp_path / "cache")
    shutil.copytree(tmp_path / "cache", tmp_path / "copy")
    write_weights(original.path, 2.0)  # the original changes after the copy
    copy = cached_artifact(tmp_path / "copy", "train_cae", {"a": 1},
                           lambda f: pytest.fail("the copy was computed again"), FILES)
    assert copy.cached
    assert copy.results["checkpoint"] == str(tmp_path / "copy" / "train_cae" / copy.key
                                             / CHECKPOINT)
    assert weights(copy.results) == 1.0


def truncate(path: Path) -> None:
    path.write_bytes(path.read_bytes()[: path.stat().st_size // 2])


def rewrite_record(folder: Path, checkpoint: str, sha256: str) -> None:
    """Point ``artifact.json`` at ``checkpoint`` with ``sha256``, as a forger would."""
    record = json.loads((folder / MARKER).read_text())
    record["results"]["checkpoint"] = checkpoint
    record["files"] = {checkpoint: sha256}
    (folder / MARKER).write_text(json.dumps(record))


def replace_by_code_running(folder: Path, write_code_running_checkpoint) -> None:
    """A checkpoint that runs code, its hash recorded: it matches, and must not load."""
    path = write_code_running_checkpoint(folder / CHECKPOINT, folder.parent / "MARKER",
                                         load_checkpoint(folder / CHECKPOINT))
    rewrite_record(folder, CHECKPOINT, file_sha256(path))


def point_outside(folder: Path, write_code_running_checkpoint) -> None:
    outside = folder.parent / "elsewhere.ckpt"
    shutil.copy(folder / CHECKPOINT, outside)
    rewrite_record(folder, "../elsewhere.ckpt", file_sha256(outside))


DAMAGE = {
    "truncated artifact.json": (lambda f, w: truncate(f / MARKER), "artifact.json cannot be read"),
    "checkpoint changed": (lambda f, w: write_weights(f, 5.0), "has SHA-256"),
    "checkpoint truncated": (lambda f, w: truncate(f / CHECKPOINT), "has SHA-256"),
    "checkpoint missing": (lambda f, w: (f / CHECKPOINT).unlink(), "is missing"),
    "checkpoint outside the artifact": (point_outside, "lies outside the artifact"),
    "checkpoint that runs code": (replace_by_code_running, "does not load: checkpoint .* refused"),
}


@pytest.mark.parametrize("damage", DAMAGE)
def test_a_damaged_artifact_is_logged_moved_aside_and_computed_again(
    tmp_path, caplog, write_code_running_checkpoint, damage
):
    first = artifact(tmp_path / "cache")
    damage_fn, reason = DAMAGE[damage]
    damage_fn(first.path, write_code_running_checkpoint)
    with caplog.at_level(logging.WARNING, logger="tactile_lfd.data.artifacts"):
        again = artifact(tmp_path / "cache", 3.0)
    assert not again.cached and again.path == first.path and weights(again.results) == 3.0
    [aside] = first.path.parent.glob(f"{first.key}.damaged-*")
    assert (aside / MARKER).is_file()  # kept as it was, never deleted
    [warning] = [r for r in caplog.records if r.levelno == logging.WARNING]
    assert f"damaged artifact {first.path}" in warning.message
    assert str(aside) in warning.message
    assert re.search(reason, warning.message), warning.message
    assert not (tmp_path / "cache" / "train_cae" / "MARKER").exists()
    assert artifact(tmp_path / "cache", 4.0).cached  # the recomputed one is sound
