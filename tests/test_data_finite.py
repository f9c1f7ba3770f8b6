"""Nothing non-finite passes silently: real files holding a NaN are refused, naming where."""

from __future__ import annotations

import dataclasses
import logging

import h5py
import numpy as np
import pytest
import torch
from hydra.utils import instantiate

from tactile_lfd.data.dataset import Dataset
from tactile_lfd.data.episode import EpisodeError, EpisodeMeta
from tactile_lfd.data.episode_io import EpisodeFile, EpisodeWriter
from tactile_lfd.data.finite import NonFiniteError, first_non_finite
from tactile_lfd.data.preprocess import preprocess_dataset
from tactile_lfd.data.processed import load_processed, read_info, save_processed
from tactile_lfd.data.schema import PreprocessConfig
from tactile_lfd.models.latents import cached_latents
from tactile_lfd.testing.synthetic import synthetic_episode
from tactile_lfd.testing.toy_data import toy_episodes

CFG = PreprocessConfig(image_size=32, chunk_frames=4)


@pytest.fixture
def dataset(synthetic_dataset) -> Dataset:
    return synthetic_dataset


def poison(path, stream: str, index: tuple[int, int], value: float = np.nan) -> None:
    """Overwrite one stored sample of an episode file in place (past the writer's checks)."""
    with h5py.File(path, "r+") as f:
        f[f"streams/{stream}/value"][index] = value


def test_first_non_finite_finds_the_first_in_c_order():
    values = np.zeros((4, 3))
    values[2, 1], values[3, 0] = np.inf, np.nan
    assert first_non_finite(values) == (2, 1)
    assert first_non_finite(np.zeros((4, 3))) is None
    assert first_non_finite(np.full((2, 2), 255, np.uint8)) is None


@pytest.mark.parametrize(("column", "what"), [(1, "position"), (4, "rotation")])
def test_a_nan_in_an_episode_file_names_the_file_stream_and_sample(dataset, tmp_path, column,
                                                                   what):
    path = dataset.path("demo_0001")
    poison(path, "proprio", (57, column))
    with EpisodeFile(path) as f, pytest.raises(EpisodeError) as info:
        f.read("proprio")
    assert info.value.path == path
    assert f"stream 'proprio': non-finite value nan at index (57, {column})" in str(info.value)
    with EpisodeFile(path) as f, pytest.raises(EpisodeError, match=r"index \(57, "):
        f.read("proprio", slice(50, 60))  # the index is the stream's, not the slice's
    # preprocessing skips it with that reason (never a scipy error), or fails if strict
    processed, _ = preprocess_dataset(dataset.root, CFG, tmp_path / "cache")
    assert [e.name for e in load_processed(processed)] == ["demo_0000"]
    [skipped] = read_info(processed)["skipped"]
    assert skipped["file"] == "demo_0001.h5" and "non-finite value nan" in skipped["problem"]
    strict = PreprocessConfig(image_size=32, chunk_frames=4, strict=True)
    with pytest.raises(ValueError, match=r"demo_0001.h5: stream 'proprio': non-finite"):
        preprocess_dataset(dataset.root, strict, tmp_path / "cache2")


def test_the_writer_refuses_a_nan_and_writes_nothing(tmp_path):
    episode = synthetic_episode(seconds=0.1, frame_shape=(24, 32))
    command = episode.streams["command"]
    with EpisodeWriter(tmp_path / "demo_0000.h5", EpisodeMeta("demo_0000")) as writer:
        writer.append("command", command.time[:10], command.value[:10])
        bad = command.value[10:20].copy()
        bad[3, 7] = -np.inf
        with pytest.raises(NonFiniteError, match=r"stream 'command': non-finite value -inf at "
                                                 r"index \(13, 7\)"):
            writer.append("command", command.time[10:20], bad)
    assert list(tmp_path.iterdir()) == []


def test_a_processed_file_holding_a_nan_names_the_file_episode_and_array(tmp_path):
    episodes = toy_episodes(demos=2, cae_trials=0, frames=6, size=32)
    name = episodes[1].name
    bad = episodes[1].action.copy()
    bad[4, 2] = np.nan
    with pytest.raises(NonFiniteError, match=rf"episode '{name}': action: non-finite value nan "
                                             r"at index \(4, 2\)"):
        save_processed(tmp_path / "refused.h5",
                       [episodes[0], dataclasses.replace(episodes[1], action=bad)])
    assert list(tmp_path.iterdir()) == []
    path = save_processed(tmp_path / "processed.h5", episodes)
    with h5py.File(path, "r+") as f:
        f[f"episodes/{name}/proprio"][3, 5] = np.inf
    with pytest.raises(ValueError, match=rf"{path}: episode '{name}': proprio: non-finite "
                                         r"value inf at index \(3, 5\)"):
        load_processed(path)


def test_latents_caches_holding_a_nan_are_computed_again_and_nan_latents_never_written(
    compose_cfg, tmp_path, caplog
):
    torch.manual_seed(0)
    encoder = instantiate(compose_cfg("encoder=cae_small", "preprocess.image_size=32").encoder.net)
    episodes = toy_episodes(demos=2, cae_trials=0, frames=4, size=32)
    first, cached = cached_latents(encoder, episodes, tmp_path)
    assert not cached
    [path] = tmp_path.glob("*.npz")
    poisoned = [first[0], first[1].copy()]
    poisoned[1][2, 0, 3, 4, 5] = np.nan
    np.savez(path, **{e.name: latents for e, latents in zip(episodes, poisoned, strict=True)})
    with caplog.at_level(logging.WARNING):
        again, cached = cached_latents(encoder, episodes, tmp_path)
    expected = f"{path}: episode '{episodes[1].name}': non-finite value nan at index (2, 0, 3, 4"
    assert not cached and expected in caplog.text
    np.testing.assert_array_equal(again[1], first[1])
    with torch.no_grad():
        next(encoder.parameters())[0] = torch.nan
    with pytest.raises(NonFiniteError, match=rf"latents of episode '{episodes[0].name}'"):
        cached_latents(encoder, episodes, tmp_path / "nan")
    assert not list((tmp_path / "nan").glob("*.npz"))
