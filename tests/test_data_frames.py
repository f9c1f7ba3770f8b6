"""Frames stored as taxel states (``data.frames=state``): bit-exact, smaller, checked.

Every reader (preprocessing, both exporters, the dataset scan) must see the frames of an
episode stored as states exactly as the same episode stored as pixels, and a state that no
longer renders its recorded frame (another renderer) is an error naming the file and frame.
"""

from __future__ import annotations

import json
from pathlib import Path

import h5py
import numpy as np
import pytest

from tactile_lfd.data.dataset import Dataset
from tactile_lfd.data.episode import TACTILE, EpisodeError, EpisodeMeta
from tactile_lfd.data.episode_io import EpisodeFile, EpisodeWriter, read_episode, write_episode
from tactile_lfd.data.frames import frame_digests, sensor_json, state_renderer
from tactile_lfd.data.preprocess import preprocess_dataset
from tactile_lfd.data.processed import load_processed
from tactile_lfd.data.recorder import EpisodeRecorder
from tactile_lfd.data.schema import PreprocessConfig
from tactile_lfd.media import read_video
from tactile_lfd.study.pipeline import run_stages
from tactile_lfd.tactile.schema import TactipConfig
from tactile_lfd.testing.synthetic import taxel_states, write_state_episode

SHAPE = (48, 64)
PREPROCESS = PreprocessConfig(image_size=32, chunk_frames=5)


def _as_raw(src: Path, dst: Dataset) -> Path:
    """The episode of ``src`` (frames rendered) written again as pixels into ``dst``."""
    return dst.add(read_episode(src))


@pytest.fixture
def state_and_raw(tmp_path) -> tuple[Dataset, Dataset]:
    """Two demos stored as states and the same two stored as pixels (lzf)."""
    states = Dataset(tmp_path / "states", create=True)
    raw = Dataset(tmp_path / "raw", create=True)
    for i in range(2):
        path = write_state_episode(states.path(f"demo_{i:04d}"), f"demo_{i:04d}", 0.3, SHAPE, i)
        states.register(path)
        _as_raw(path, raw)
    return states, raw


def test_frames_read_back_bit_for_bit_in_slices_and_by_index(tmp_path):
    cfg = TactipConfig(height=SHAPE[0], width=SHAPE[1])
    path = write_state_episode(tmp_path / "demo_0000.h5", frame_shape=SHAPE, seconds=0.3)
    expected = state_renderer(sensor_json(cfg)).render(taxel_states(cfg, 18, seed=0))
    with EpisodeFile(path) as f:
        assert f.storage("tactile_left") == "state" and f.storage("proprio") == "raw"
        np.testing.assert_array_equal(f.read("tactile_left"), expected)
        np.testing.assert_array_equal(f.read("tactile_left", slice(4, 9)), expected[4:9])
        np.testing.assert_array_equal(
            f.read("tactile_left", np.array([0, 7, 17])), expected[[0, 7, 17]]
        )
    assert not np.array_equal(expected[0], expected[9])  # the contact moves the pins
    with h5py.File(path) as f:
        group = f["streams/tactile_left"]
        assert sorted(group) == ["digest", "state", "time"]
        assert group["state"].shape == (18, 332) and group["state"].fletcher32
        np.testing.assert_array_equal(group["digest"][()], frame_digests(expected))
        assert json.loads(group.attrs["sensor"])["width"] == SHAPE[1]


def test_preprocessing_gives_the_same_dataset_as_from_pixels(state_and_raw, tmp_path):
    states, raw = state_and_raw
    a = load_processed(preprocess_dataset(states.root, PREPROCESS, tmp_path / "c1")[0])
    b = load_processed(preprocess_dataset(raw.root, PREPROCESS, tmp_path / "c2")[0])
    assert [e.name for e in a] == [e.name for e in b] == ["demo_0000", "demo_0001"]
    for x, y in zip(a, b, strict=True):
        for key in ("time", "tactile", "ssim", "proprio", "action"):
            np.testing.assert_array_equal(getattr(x, key), getattr(y, key))
    entries = states.entries()
    assert entries["demo_0001"].num_frames == raw.entries()["demo_0001"].num_frames == 18


def test_both_exports_equal_those_of_the_pixels(compose_cfg, tmp_path):
    roots = {"state": tmp_path / "state", "raw": tmp_path / "raw"}
    for root in roots.values():
        Dataset(root / "cae_trials", create=True)
    demos = Dataset(roots["state"] / "demos", create=True)
    for i in range(2):
        demos.register(
            write_state_episode(demos.path(f"demo_{i:04d}"), f"demo_{i:04d}", 0.2, SHAPE, i)
        )
        _as_raw(demos.path(f"demo_{i:04d}"), Dataset(roots["raw"] / "demos", create=True))
    for name, root in roots.items():
        for fmt, dst in (("robomimic", f"{name}.hdf5"), ("lerobot", f"{name}-lerobot")):
            cfg = compose_cfg(
                "data=recorded",
                "stage=export",
                values={
                    "data.root": str(root),
                    "export.dst": str(tmp_path / dst),
                    "export.format": fmt,
                    "export.lossless": True,
                },
            )
            run_stages(cfg, tmp_path / f"run-{name}-{fmt}")
    with h5py.File(tmp_path / "state.hdf5") as a, h5py.File(tmp_path / "raw.hdf5") as b:
        for demo in ("demo_0", "demo_1"):
            for key in ("obs/tactile_left", "obs/tactile_right", "actions", "obs/proprio"):
                np.testing.assert_array_equal(
                    a[f"data/{demo}/{key}"][()], b[f"data/{demo}/{key}"][()]
                )
    for side in TACTILE:
        videos = [sorted((tmp_path / f"{n}-lerobot").rglob(f"*{side}*/**/*.mp4")) for n in roots]
        assert len(videos[0]) == len(videos[1]) == 1
        a, b = (np.stack(list(read_video(v[0]))) for v in videos)
        np.testing.assert_array_equal(a, b)


def test_a_state_stream_is_at_least_5x_smaller_than_lzf_pixels_at_640x480(tmp_path):
    # a handful of the paper's camera frames: the state (332 float64) against the pixels
    path = write_state_episode(tmp_path / "state.h5", seconds=0.1, frame_shape=(480, 640))
    raw = write_episode(tmp_path / "raw.h5", read_episode(path), "lzf")
    with h5py.File(path) as s, h5py.File(raw) as r:
        size = {
            key: sum(
                f[f"streams/{n}/{d}"].id.get_storage_size()
                for n in TACTILE
                for d in f[f"streams/{n}"]
            )
            for key, f in (("state", s), ("raw", r))
        }
    assert size["raw"] > 50 * size["state"], size  # >= 5x is the target


def test_the_writer_refuses_a_state_that_does_not_render_the_frame(tmp_path):
    cfg = TactipConfig(height=SHAPE[0], width=SHAPE[1])
    states = taxel_states(cfg, 6)
    frames = state_renderer(sensor_json(cfg)).render(states)
    frames[4, 10, 10, 0] ^= 1  # one bit of one pixel: not the sensor's rendering
    path = tmp_path / "demo_0000.h5"
    with EpisodeWriter(path, EpisodeMeta("demo_0000"), sensors={"tactile_left": cfg}) as w:
        w.append("tactile_left", np.arange(3) / 60, frames[:3], states[:3])
        with pytest.raises(
            ValueError,
            match=r"'tactile_left': sample 4: the taxel state does "
            r"not render the frame given.*data.frames=raw",
        ):
            w.append("tactile_left", np.arange(3, 6) / 60, frames[3:], states[3:])
        with pytest.raises(ValueError, match="taxel states are given with the frames of"):
            w.append("tactile_right", 0.0, frames[0], states[0])
        with pytest.raises(ValueError, match=r"taxel states of shape \(1, 330\)"):
            w.append("tactile_left", 0.5, frames[0], states[0, :330])
    assert not path.exists()
    with pytest.raises(ValueError, match="only tactile streams"):
        EpisodeWriter(path, EpisodeMeta("demo_0000"), sensors={"proprio": cfg})


def test_another_renderer_is_an_error_naming_the_file_and_the_frame(tmp_path):
    path = write_state_episode(tmp_path / "demo_0000.h5", frame_shape=SHAPE)
    with h5py.File(path, "r+") as f:
        group = f["streams/tactile_right"]
        group.attrs["sensor"] = json.dumps({**json.loads(group.attrs["sensor"]), "seed": 1})
    with EpisodeFile(path) as f:
        f.read("tactile_left")  # untouched
        with pytest.raises(
            EpisodeError,
            match=r"'tactile_right': frame 2 rendered from its "
            r"stored taxel state differs",
        ) as error:
            f.read("tactile_right", slice(2, 5))
    assert str(path) in str(error.value) and "renderer or config changed" in str(error.value)


def test_the_recorder_needs_the_states_of_its_sensors(tmp_path):
    cfg = TactipConfig(height=SHAPE[0], width=SHAPE[1])
    states = taxel_states(cfg, 2)
    frames = state_renderer(sensor_json(cfg)).render(states)
    dataset = Dataset(tmp_path / "ds", create=True)
    sensors = dict.fromkeys(TACTILE, cfg)
    observation = {"proprio": np.zeros(12), **dict.fromkeys(TACTILE, frames[0])}
    with EpisodeRecorder(dataset, EpisodeMeta("demo_0000"), sensors=sensors) as rec:
        with pytest.raises(
            ValueError,
            match=r"streams \['tactile_left', 'tactile_right'\] "
            "are stored as taxel states",
        ):
            rec.add(observation)
        rec.add(observation, states=dict.fromkeys(TACTILE, states[0]))
        step = {
            **observation,
            **dict.fromkeys(TACTILE, frames[1]),
            "proprio_stream": np.zeros((4, 12)),
            "command_stream": np.zeros((4, 12)),
        }
        rec.add(step, np.zeros(12), states=dict.fromkeys(TACTILE, states[1]))
        path = rec.finish()
    with EpisodeFile(path) as f:
        np.testing.assert_array_equal(f.read("tactile_right"), frames)
