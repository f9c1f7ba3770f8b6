"""Episode files and dataset folders: round trips, atomic writes, integrity errors."""

from __future__ import annotations

import json
import os
import re
import shutil
import subprocess
import sys

import h5py
import numpy as np
import pytest

from tactile_lfd.data.dataset import MANIFEST, Dataset, load_dataset, scan_dataset
from tactile_lfd.data.episode import EpisodeError
from tactile_lfd.data.episode_io import EpisodeFile, EpisodeWriter, read_episode, write_episode
from tactile_lfd.testing.synthetic import damage_frame, synthetic_episode


@pytest.fixture
def episode():
    return synthetic_episode("demo_0000", seconds=0.25, frame_shape=(24, 32))


@pytest.fixture
def dataset(tmp_path, episode):
    ds = Dataset(tmp_path / "ds", create=True)
    for i in range(3):
        ds.add(synthetic_episode(f"demo_{i:04d}", seconds=0.25, frame_shape=(24, 32), seed=i))
    return ds


@pytest.mark.parametrize("compression", ["gzip", "lzf", "none"])
def test_round_trip_keeps_streams_and_meta(tmp_path, episode, compression):
    episode.meta.config = {"task": {"name": "pinch_grasp"}}
    path = write_episode(tmp_path / "e.h5", episode, compression)
    back = read_episode(path)
    assert back.meta == episode.meta
    assert set(back.streams) == set(episode.streams)
    for name, stream in episode.streams.items():
        np.testing.assert_array_equal(back.streams[name].time, stream.time)
        np.testing.assert_array_equal(back.streams[name].value, stream.value)


def test_layout_is_the_documented_one(tmp_path, episode):
    path = write_episode(tmp_path / "e.h5", episode)
    with h5py.File(path) as f:
        assert f.attrs["format"] == "tactile_lfd.episode"
        assert f["streams/proprio/value"].shape[1:] == (12,)
        frames = f["streams/tactile_left/frames"]
        assert frames.dtype == np.uint8 and frames.chunks == (1, 24, 32, 3)
        assert frames.compression == "lzf" and frames.fletcher32


def test_writer_appends_incrementally_and_checks_order(tmp_path, episode):
    with EpisodeWriter(tmp_path / "e.h5", episode.meta) as w:
        w.append("proprio", 0.0, np.zeros(12))
        w.append("proprio", [0.1, 0.2], np.ones((2, 12)))
        with pytest.raises(ValueError, match="not after the last sample"):
            w.append("proprio", 0.15, np.zeros(12))
        with pytest.raises(ValueError, match=r"expected \(N, 12\)"):
            w.append("command", 0.0, np.zeros(6))
        w.append("tactile_left", 0.0, np.zeros((4, 4, 3), np.uint8))
        with pytest.raises(ValueError, match="differs from the first"):
            w.append("tactile_left", 0.1, np.zeros((5, 4, 3), np.uint8))
        with pytest.raises(ValueError, match=r"expected \(N, H, W, 3\) uint8"):
            w.append("tactile_right", 0.0, np.zeros((4, 4, 3)))
        with pytest.raises(ValueError, match="missing streams"):
            w.commit()
    assert not list(tmp_path.iterdir()), "an aborted episode leaves no file"


def test_unfinished_writer_leaves_no_episode(tmp_path, episode):
    with EpisodeWriter(tmp_path / "e.h5", episode.meta) as w:
        w.append("proprio", 0.0, np.zeros(12))
    assert not list(tmp_path.iterdir())


@pytest.mark.e2e  # a Python subprocess that dies mid-episode
def test_killed_writer_leaves_only_whole_episodes(tmp_path):
    """A collection killed mid-episode: the whole episodes load, the partial one is gone."""
    script = f"""
import os
from tactile_lfd.data.dataset import Dataset
from tactile_lfd.data.episode_io import EpisodeWriter
from tactile_lfd.testing.synthetic import damage_frame, synthetic_episode
ds = Dataset({str(tmp_path / "ds")!r}, create=True)
ds.add(synthetic_episode("demo_0000", seconds=0.1, frame_shape=(8, 8)))
w = EpisodeWriter(ds.path("demo_0001"), synthetic_episode("demo_0001", 0.1, (8, 8)).meta)
w.append("proprio", 0.0, [0.0] * 12)
os._exit(1)
"""
    subprocess.run([sys.executable, "-c", script], check=False)
    ds = Dataset(tmp_path / "ds")
    assert [p.name for p in ds.root.glob("*.h5")] == ["demo_0000.h5"]
    assert ds.names() == ["demo_0000"]
    assert len(list(ds.root.glob(".*tmp-*"))) == 1
    ds.recover()
    assert not list(ds.root.glob(".*tmp-*")), "recover removes dead writers' temp files"
    assert len(load_dataset(ds.root).episodes) == 1


def test_recover_adopts_an_episode_missing_from_the_manifest(dataset, episode):
    write_episode(dataset.path("demo_0009"), synthetic_episode("demo_0009", 0.1, (8, 8)))
    assert "demo_0009" not in dataset.names()
    assert [p.name for p in dataset.recover()] == ["demo_0009.h5"]
    assert "demo_0009" in dataset.names()


def test_manifest_records_hash_and_counts(dataset):
    entry = dataset.entries()["demo_0001"]
    assert entry.num_frames == 15 and entry.kind == "demo"
    assert len(entry.sha256) == 64
    assert dataset.file_hash(dataset.path("demo_0001")) == entry.sha256


# ---- bad input: each case is a real file, and the error names the file and the problem


def _edit(path, fn):
    with h5py.File(path, "r+") as f:
        fn(f)


def _replace(f, name, data):
    del f[name]
    f[name] = data


def _truncate(path):
    data = path.read_bytes()
    path.write_bytes(data[: len(data) // 2])


def _garbage(path):
    path.write_bytes(b"not an hdf5 file" * 100)


def _missing_stream(path):
    _edit(path, lambda f: f.__delitem__("streams/tactile_right"))


def _non_monotonic(path):
    def fn(f):
        t = f["streams/proprio/time"][()]
        t[5], t[6] = t[6], t[5]
        f["streams/proprio/time"][...] = t

    _edit(path, fn)


def _length_mismatch(path):
    _edit(path, lambda f: _replace(f, "streams/command/time", np.arange(10) / 960.0))


def _wrong_image_shape(path):
    _edit(path, lambda f: _replace(f, "streams/tactile_left/frames", np.zeros((15, 24, 32), "u1")))


def _wrong_vector_shape(path):
    _edit(path, lambda f: _replace(f, "streams/proprio/value", np.zeros((240, 6))))


def _empty_stream(path):
    def fn(f):
        _replace(f, "streams/tactile_right/time", np.zeros(0))
        _replace(f, "streams/tactile_right/frames", np.zeros((0, 24, 32, 3), "u1"))

    _edit(path, fn)


def _not_an_episode(path):
    _edit(path, lambda f: f.attrs.__setitem__("format", "robomimic"))


BAD_FILES = {
    "truncated": (_truncate, "cannot be opened as HDF5"),
    "garbage": (_garbage, "cannot be opened as HDF5"),
    "missing_stream": (_missing_stream, r"missing streams \['tactile_right'\]"),
    "non_monotonic": (_non_monotonic, "'proprio': timestamps not strictly increasing at index 6"),
    "length_mismatch": (_length_mismatch, "'command': 10 timestamps but 240 values"),
    "wrong_image_shape": (_wrong_image_shape, r"'tactile_left': frames have shape \(15, 24, 32\)"),
    "wrong_vector_shape": (_wrong_vector_shape, r"'proprio': values have shape \(240, 6\)"),
    "empty_stream": (_empty_stream, "'tactile_right': no samples"),
    "not_an_episode": (_not_an_episode, "format is 'robomimic'"),
}


@pytest.mark.parametrize("case", sorted(BAD_FILES))
def test_bad_file_gives_clear_error(tmp_path, episode, case):
    spoil, message = BAD_FILES[case]
    path = write_episode(tmp_path / "bad.h5", episode)
    spoil(path)
    with pytest.raises(EpisodeError, match=message) as info:
        read_episode(path)
    assert str(path) in str(info.value) and info.value.path == path


@pytest.mark.parametrize("compression", ["gzip", "none"])
def test_corrupt_frame_data_is_caught_by_the_checksum(tmp_path, episode, compression):
    path = write_episode(tmp_path / "bad.h5", episode, compression)
    damage_frame(path, "tactile_left", 7)
    with EpisodeFile(path) as ep:  # the layout is intact
        np.testing.assert_array_equal(
            ep.read("tactile_left", slice(0, 7)), episode.streams["tactile_left"].value[:7]
        )
        with pytest.raises(EpisodeError, match="'tactile_left': unreadable data") as info:
            ep.read("tactile_left")
    assert str(path) in str(info.value)


@pytest.mark.parametrize("case", ["truncated", "missing_stream", "non_monotonic"])
def test_dataset_loads_the_good_episodes_and_reports_the_bad(dataset, case):
    BAD_FILES[case][0](dataset.path("demo_0001"))
    loaded = load_dataset(dataset.root)
    assert [e.meta.name for e in loaded.episodes] == ["demo_0000", "demo_0002"]
    assert [e.path.name for e in loaded.errors] == ["demo_0001.h5"]
    assert re.search(BAD_FILES[case][1], str(loaded.errors[0]))


def test_dataset_reports_an_episode_listed_but_missing(dataset):
    os.remove(dataset.path("demo_0002"))
    scan = scan_dataset(dataset.root)
    assert [p.name for p in scan.files] == ["demo_0000.h5", "demo_0001.h5"]
    assert "listed in manifest.json but the file is missing" in str(scan.errors[0])


def test_dataset_folder_without_manifest_still_loads(dataset, tmp_path):
    copy = tmp_path / "copy"
    shutil.copytree(dataset.root, copy)
    (copy / MANIFEST).unlink()
    assert len(load_dataset(copy).episodes) == 3


def test_corrupt_manifest_names_the_file(dataset):
    (dataset.root / MANIFEST).write_text("{")
    with pytest.raises(EpisodeError, match="manifest.json: not a valid manifest"):
        scan_dataset(dataset.root)


def test_manifest_is_json_with_the_documented_keys(dataset):
    payload = json.loads((dataset.root / MANIFEST).read_text())
    assert payload["format"] == "tactile_lfd.dataset"
    assert set(payload["episodes"]["demo_0000"]) == {
        "file", "sha256", "size", "mtime_ns", "kind", "outcome", "num_frames", "duration",
    }  # fmt: skip
