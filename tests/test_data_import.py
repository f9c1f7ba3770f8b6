"""Import of real recordings: ROS 1/2 bags and videos + CSV, written for real from an episode."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from tactile_lfd.data.dataset import Dataset
from tactile_lfd.data.episode import Episode, EpisodeError, EpisodeMeta
from tactile_lfd.data.episode_io import read_episode
from tactile_lfd.data.importers import import_recordings
from tactile_lfd.data.recorder import EpisodeRecorder
from tactile_lfd.data.schema import ImporterConfig
from tactile_lfd.tactile.preprocess import TactilePreprocessor
from tactile_lfd.testing.recordings import ORIGIN_NS, TOPICS, same_rate, write_bag, write_video_csv
from tactile_lfd.testing.synthetic import synthetic_episode

PIPELINE = TactilePreprocessor(size=64, threshold=128, mask_radius=0.95, median_kernel=1)


def _cfg(**kw):
    return ImporterConfig(compression="lzf", **kw)


@pytest.fixture(scope="module")
def source(tmp_path_factory) -> Episode:
    """A short simulated episode (a synthetic one where the simulator is unavailable)."""
    try:
        from tactile_lfd.sim import ALL_TASKS, load
    except ImportError:
        return synthetic_episode(seconds=0.1, frame_shape=(48, 64))
    env = load(ALL_TASKS[0], seed=1)
    ds = Dataset(tmp_path_factory.mktemp("sim"), create=True)
    with EpisodeRecorder(ds, EpisodeMeta("sim_0000", seed=1)) as rec:
        ts = env.reset()
        rec.add(ts.observation, time=env.physics.data.time)
        action = ts.observation["proprio"].copy()
        for _ in range(4):
            action[[2, 8]] -= 0.002
            ts = env.step(action)
            rec.add(ts.observation, action.copy(), time=env.physics.data.time)
        return read_episode(rec.finish())


# ---- ROS bags


def assert_imported(imported: Episode, source: Episode, frame_tol: float, shift: float) -> None:
    """Streams equal within the codec's tolerance; imported time + ``shift`` = source time."""
    for name in ("tactile_left", "tactile_right", "proprio", "command"):
        got, want = imported.streams[name], source.streams[name]
        np.testing.assert_allclose(got.time + shift, want.time, atol=2e-9)
        if name.startswith("tactile"):
            error = np.abs(got.value.astype(float) - want.value).mean()
            assert error <= frame_tol, f"{name}: mean abs error {error}"
            # what the policy sees after the image pipeline barely changes through the codec
            differ = (PIPELINE.batch(got.value) != PIPELINE.batch(want.value)).mean()
            assert differ < 0.01, f"{name}: {differ:.1%} of the binary pixels differ"
        else:
            np.testing.assert_allclose(
                got.value[:, [0, 1, 2, 6, 7, 8]], want.value[:, [0, 1, 2, 6, 7, 8]], atol=1e-12
            )
            for rot in (slice(3, 6), slice(9, 12)):
                rel = (
                    Rotation.from_rotvec(got.value[:, rot])
                    * Rotation.from_rotvec(want.value[:, rot]).inv()
                )
                assert rel.magnitude().max() < 1e-9


@pytest.mark.parametrize(
    ("ros1", "image_format", "frame_tol"),
    [(True, "rgb8", 0.0), (False, "bgr8", 0.0), (False, "png", 0.0), (True, "jpeg", 3.0)],
)
def test_bag_round_trip(tmp_path, source, ros1, image_format, frame_tol):
    bag = write_bag(tmp_path / ("demo.bag" if ros1 else "demo"), source, ros1, image_format)
    report = import_recordings("rosbag", bag, tmp_path / "dst", _cfg())
    assert report.errors == [] and [p.name for p in report.episodes] == ["demo.h5"]
    imported = read_episode(report.episodes[0])
    assert imported.meta.source == "rosbag" and imported.meta.kind == "demo"
    shift = (imported.meta.extra["time_origin_ns"] - ORIGIN_NS) * 1e-9
    assert_imported(imported, source, frame_tol, shift)
    assert Dataset(tmp_path / "dst").names() == ["demo"]


def test_missing_topic_names_it_and_its_config_key(tmp_path, source):
    bag = write_bag(tmp_path / "demo", source, False, "rgb8", skip=(TOPICS.command_right,))
    with pytest.raises(
        EpisodeError,
        match=r"missing topics \['/right_arm/ee_command \(importer.topics.command_right\)'\]",
    ) as info:
        import_recordings("rosbag", bag, tmp_path / "dst", _cfg())
    assert info.value.path == bag
    assert not list((tmp_path / "dst").glob("*.h5"))


def test_renamed_topics_are_configurable(tmp_path, source):
    bag = write_bag(tmp_path / "demo", source, False, "rgb8")
    topics = ImporterConfig().topics
    topics.tactile_left = "/tactip_l/image"
    with pytest.raises(EpisodeError, match="/tactip_l/image"):
        import_recordings("rosbag", bag, tmp_path / "dst", _cfg(topics=topics))


def test_folder_of_bags_imports_the_good_and_reports_the_bad(tmp_path, source):
    (tmp_path / "bags").mkdir()
    write_bag(tmp_path / "bags" / "a.bag", source, True, "rgb8")
    (tmp_path / "bags" / "b.bag").write_bytes(b"garbage")
    report = import_recordings("rosbag", tmp_path / "bags", tmp_path / "dst", _cfg())
    assert [p.name for p in report.episodes] == ["a.h5"]
    assert [e.path.name for e in report.errors] == ["b.bag"]


def test_no_recording_is_an_error(tmp_path):
    (tmp_path / "empty").mkdir()
    with pytest.raises(FileNotFoundError, match="no rosbag recording"):
        import_recordings("rosbag", tmp_path / "empty", tmp_path / "dst", _cfg())


# ---- videos + CSV


@pytest.fixture
def same_rate_source(source):
    """The source with commands on the poses' timestamps (one CSV holds both)."""
    return same_rate(source)


@pytest.mark.parametrize(
    ("fourcc", "suffix", "frames_csv", "frame_tol"),
    [("FFV1", ".avi", True, 0.0), ("mp4v", ".mp4", False, 6.0)],
)
def test_video_csv_round_trip(tmp_path, same_rate_source, fourcc, suffix, frames_csv, frame_tol):
    src = write_video_csv(tmp_path / "rec_01", same_rate_source, fourcc, suffix, frames_csv)
    report = import_recordings("video_csv", src, tmp_path / "dst", _cfg(fps=60.0))
    imported = read_episode(report.episodes[0])
    assert imported.meta.name == "rec_01" and imported.meta.source == "video_csv"
    assert_imported(imported, same_rate_source, frame_tol, imported.meta.extra["time_origin_s"])


def test_video_csv_missing_column_names_the_file(tmp_path, same_rate_source):
    src = write_video_csv(tmp_path / "rec", same_rate_source, "FFV1", ".avi", True)
    text = (src / "poses.csv").read_text().replace("command_right_qw", "command_right_w")
    (src / "poses.csv").write_text(text)
    with pytest.raises(EpisodeError, match=r"poses.csv: missing columns \['command_right_qw'\]"):
        import_recordings("video_csv", src, tmp_path / "dst", _cfg())


def test_video_csv_frame_count_mismatch(tmp_path, same_rate_source):
    src = write_video_csv(tmp_path / "rec", same_rate_source, "FFV1", ".avi", True)
    lines = (src / "frames.csv").read_text().splitlines()
    (src / "frames.csv").write_text("\n".join(lines[:-1]) + "\n")
    with pytest.raises(
        EpisodeError, match=r"tactile_left.avi: \d+ frames, but frames.csv has \d+ rows"
    ):
        import_recordings("video_csv", src, tmp_path / "dst", _cfg())


def test_video_csv_missing_video(tmp_path, same_rate_source):
    src = write_video_csv(tmp_path / "rec", same_rate_source, "FFV1", ".avi", True)
    (src / "tactile_right.avi").unlink()
    with pytest.raises(EpisodeError, match="no video tactile_right"):
        import_recordings("video_csv", src, tmp_path / "dst", _cfg())


def test_video_csv_nan_cell_names_the_file_column_and_row(tmp_path, same_rate_source):
    src = write_video_csv(tmp_path / "rec", same_rate_source, "FFV1", ".avi", True)
    lines = (src / "poses.csv").read_text().splitlines()
    header = lines[0].split(",")
    row = lines[4].split(",")  # data row 3
    row[header.index("pose_left_qy")] = "nan"
    lines[4] = ",".join(row)
    (src / "poses.csv").write_text("\n".join(lines) + "\n")
    with pytest.raises(EpisodeError, match=r"poses.csv: column 'pose_left_qy': non-finite "
                                           r"value nan in data row 3 \(line 5\)"):
        import_recordings("video_csv", src, tmp_path / "dst", _cfg())
    assert not list((tmp_path / "dst").glob("*.h5")) and Dataset(tmp_path / "dst").names() == []


def test_bag_with_a_nan_pose_names_the_bag_topic_and_message(tmp_path, source):
    proprio = source.streams["proprio"]
    value = proprio.value.copy()
    value[2, 1] = np.nan  # the left arm's y of its third measured pose
    streams = {**source.streams, "proprio": type(proprio)(proprio.time, value)}
    bag = write_bag(tmp_path / "demo", Episode(source.meta, streams), False, "rgb8")
    with pytest.raises(EpisodeError, match=r"topic /left_arm/ee_pose .*non-finite value nan "
                                           r"at index \(2, 1\)") as info:
        import_recordings("rosbag", bag, tmp_path / "dst", _cfg())
    assert info.value.path == bag
