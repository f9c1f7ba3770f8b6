"""Caches that say where: duplicate episodes, lock holders and timeouts, no empty folders."""

from __future__ import annotations

import os
import shutil
import socket

import pytest

from tactile_lfd.data.artifacts import MARKER, cached_artifact, cached_file
from tactile_lfd.data.dataset import Dataset, remove_if_empty, scan_dataset
from tactile_lfd.data.episode import EpisodeError
from tactile_lfd.data.locks import LockTimeout, locked, read_holder
from tactile_lfd.data.preprocess import preprocess_dataset
from tactile_lfd.data.schema import PreprocessConfig


@pytest.fixture
def dataset(synthetic_dataset) -> Dataset:
    return synthetic_dataset


def test_one_episode_under_two_file_names_fails_naming_both(dataset, tmp_path):
    copy = dataset.root / "demo_0001 (copy).h5"
    shutil.copy(dataset.path("demo_0001"), copy)
    with pytest.raises(EpisodeError) as info:
        scan_dataset(dataset.root)
    message = str(info.value)
    assert "holds episode 'demo_0001'" in message
    assert str(copy) in message and str(dataset.path("demo_0001")) in message
    with pytest.raises(EpisodeError, match="one episode under two file names"):
        preprocess_dataset(dataset.root, PreprocessConfig(image_size=32), tmp_path / "cache")
    with pytest.raises(EpisodeError, match=r"demo_0001.h5"):
        dataset.register(copy)
    assert dataset.entries()["demo_0001"].file == "demo_0001.h5"


def test_a_waiter_names_the_lock_file_and_its_holder_and_gives_up_after_its_timeout(tmp_path):
    target = tmp_path / "stages" / "train_cae" / "abc"
    with locked(target):
        holder = read_holder(f"{target}.lock")
        assert holder["pid"] == os.getpid() and holder["host"] == socket.gethostname()
        # a second holder, even in this process, waits
        with pytest.raises(LockTimeout) as info, locked(target, timeout=0.3):
            pass
    message = str(info.value)
    assert f"{target}.lock" in message and f"pid {os.getpid()} on host" in message
    assert "gave up after 0.3 s" in message and info.value.holder == holder
    assert read_holder(f"{target}.lock") is None  # released: the file says nothing
    with pytest.raises(LockTimeout), locked(tmp_path / "x"):
        cached_file(tmp_path / "x", lambda path: path.write_text("x"), lock_timeout=0.1)
    assert not (tmp_path / "x").exists()


def test_a_failed_computation_leaves_no_empty_artifact_folder(tmp_path):
    def fails(folder):
        (folder / "figures").mkdir()
        raise RuntimeError("boom")

    with pytest.raises(RuntimeError, match="boom"):
        cached_artifact(tmp_path, "stage", {"a": 1}, fails)
    assert [p for p in (tmp_path / "stage").iterdir() if p.is_dir()] == []  # its lock stays

    def fails_after_a_file(folder):
        (folder / "last.ckpt").write_text("resume from me")
        raise RuntimeError("boom")

    with pytest.raises(RuntimeError):
        cached_artifact(tmp_path, "stage", {"a": 1}, fails_after_a_file)
    [kept] = [p for p in (tmp_path / "stage").iterdir() if p.is_dir()]
    assert (kept / "last.ckpt").is_file() and not (kept / MARKER).exists()


def test_only_a_dataset_folder_without_episodes_is_removed(dataset, tmp_path):
    empty = Dataset(tmp_path / "empty", create=True)
    empty.recover()
    assert remove_if_empty(empty.root) and not empty.root.exists()
    assert not remove_if_empty(dataset.root) and len(Dataset(dataset.root).names()) == 2
    (tmp_path / "other").mkdir()
    (tmp_path / "other" / "notes.txt").write_text("mine")
    assert not remove_if_empty(tmp_path / "other")
