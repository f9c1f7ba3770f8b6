"""The ``train_cae`` stage's artifact, end to end: a copy reads its own, damage heals."""

import json
import logging
import shutil
from pathlib import Path

import pytest
import torch

from tactile_lfd.data.artifacts import MARKER
from tactile_lfd.data.dataset import file_sha256
from tactile_lfd.data.processed import save_processed
from tactile_lfd.models.checkpoints import load_checkpoint
from tactile_lfd.models.factory import load_encoder
from tactile_lfd.study.pipeline import STAGES
from tactile_lfd.testing.toy_data import toy_episodes

pytestmark = pytest.mark.e2e  # Lightning fits

torch.set_num_threads(1)


@pytest.fixture(scope="module")
def preprocessed(tmp_path_factory) -> dict:
    """What the ``preprocess`` stage hands ``train_cae``: two processed datasets."""
    folder = tmp_path_factory.mktemp("processed")
    episodes = toy_episodes(demos=1, cae_trials=3, frames=12, size=64)
    return {"preprocess": {
        name: {"path": str(save_processed(folder / f"{name}-key.h5",
                                          [e for e in episodes if e.kind == kind]))}
        for name, kind in (("demos", "demo"), ("cae_trials", "cae_trial"))
    }}


@pytest.fixture
def train_cae(compose_cfg, preprocessed, tmp_path):
    """Run the real ``train_cae`` stage, small, with its cache in ``tmp_path/<cache>``."""
    runs = iter(range(100))

    def _run(cache: str) -> dict:
        cfg = compose_cfg("encoder=cae_small", "encoder.max_epochs=1", "encoder.batch_size=16",
                          "trainer=debug", "logger=csv", f"data.cache_dir={tmp_path / cache}")
        return STAGES["train_cae"].fn(cfg, tmp_path / f"run{next(runs)}", preprocessed)

    return _run


def state(checkpoint: str | Path) -> dict:
    return load_checkpoint(checkpoint)["state_dict"]


def assert_same(a: dict, b: dict) -> None:
    for key, value in a.items():
        torch.testing.assert_close(b[key], value, msg=key)


def test_a_copied_cache_trains_nothing_and_loads_its_own_weights(
    train_cae, compose_cfg, tmp_path
):
    first = train_cae("cache")
    assert not first["cached"]
    folder = tmp_path / "cache" / "stages" / "train_cae" / first["key"]
    record = json.loads((folder / MARKER).read_text())
    relative = Path(first["checkpoint"]).relative_to(folder).as_posix()
    assert record["results"]["checkpoint"] == relative
    assert record["files"] == {relative: file_sha256(folder / relative)}
    trained = state(first["checkpoint"])
    shutil.copytree(tmp_path / "cache", tmp_path / "copy")
    changed = load_checkpoint(first["checkpoint"])
    changed["state_dict"] = {k: v + 1 for k, v in trained.items()}
    torch.save(changed, first["checkpoint"])  # the original changes after the copy
    copy = train_cae("copy")
    assert copy["cached"] and copy["key"] == first["key"]
    assert copy["checkpoint"] == str(tmp_path / "copy" / "stages" / "train_cae" / first["key"]
                                     / relative)
    encoder = load_encoder(compose_cfg("encoder=cae_small"), copy["checkpoint"])
    assert_same({k.removeprefix("net."): v for k, v in trained.items()}, encoder.state_dict())


def test_damaged_cae_artifacts_are_moved_aside_and_trained_again(
    train_cae, tmp_path, caplog, write_code_running_checkpoint
):
    first = train_cae("cache")
    folder = tmp_path / "cache" / "stages" / "train_cae" / first["key"]
    checkpoint = Path(first["checkpoint"])
    checkpoint.write_bytes(checkpoint.read_bytes()[:1000])  # truncated
    with caplog.at_level(logging.WARNING, logger="tactile_lfd.data.artifacts"):
        healed = train_cae("cache")
    assert not healed["cached"] and Path(healed["checkpoint"]).is_file()
    assert f"damaged artifact {folder}" in caplog.text and "has SHA-256" in caplog.text
    # a checkpoint that runs code, its hash forged into artifact.json: refused, never run
    marker = tmp_path / "MARKER"
    crafted = write_code_running_checkpoint(Path(healed["checkpoint"]), marker,
                                            load_checkpoint(healed["checkpoint"]))
    record = json.loads((folder / MARKER).read_text())
    record["files"] = {record["results"]["checkpoint"]: file_sha256(crafted)}
    (folder / MARKER).write_text(json.dumps(record))
    caplog.clear()
    with caplog.at_level(logging.WARNING, logger="tactile_lfd.data.artifacts"):
        again = train_cae("cache")
    assert not again["cached"] and not marker.exists()
    assert f"checkpoint {crafted} refused" in caplog.text
    assert len(list(folder.parent.glob(f"{first['key']}.damaged-*"))) == 2
    assert "state_dict" in load_checkpoint(again["checkpoint"])
