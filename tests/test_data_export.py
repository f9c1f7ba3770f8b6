"""Datasets in and out: the LeRobot v3 export and import, the robomimic export, the import's path.

The LeRobot layout is checked file by file against LeRobot's v3.0 format (as its
``lerobot/datasets/utils.py`` writes it) with pyarrow and two decoders (ffmpeg, OpenCV);
``test_lerobot_dataset_loads_the_export`` also loads it with LeRobot's own ``LeRobotDataset``
where the package is installed (it cannot be beside this project's pins: README).
"""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import cv2
import h5py
import numpy as np
import pyarrow as pa
import pyarrow.parquet as pq
import pytest
from scipy.spatial.transform import Rotation

from tactile_lfd.data import lerobot_v3 as v3
from tactile_lfd.data.dataset import Dataset
from tactile_lfd.data.episode import TACTILE
from tactile_lfd.data.episode_io import EpisodeFile, read_episode
from tactile_lfd.data.exporters.frames import frame_table
from tactile_lfd.data.importers.lerobot import import_lerobot
from tactile_lfd.data.importers.video_csv import POSE_COLUMNS
from tactile_lfd.data.layout import dataset_dirs, dataset_files
from tactile_lfd.data.preprocess import preprocess_episode
from tactile_lfd.data.processed import load_processed
from tactile_lfd.data.schema import PreprocessConfig
from tactile_lfd.media import read_video
from tactile_lfd.study.pipeline import run_stages
from tactile_lfd.tactile.preprocess import TactilePreprocessor
from tactile_lfd.testing.synthetic import synthetic_episode

PIPELINE = TactilePreprocessor(size=64, threshold=128, mask_radius=0.95, median_kernel=1)
FRAMES = {"demo_0000": 12, "demo_0001": 12, "cae_0000": 9}  # 0.2 s, 0.2 s, 0.15 s at 60 Hz
STATS = {"min", "max", "mean", "std", "count", "q01", "q10", "q50", "q90", "q99"}


@pytest.fixture(scope="module")
def recorded(tmp_path_factory) -> Path:
    """A ``data=recorded`` root: two demos and one CAE trial, 48x64 frames."""
    root = tmp_path_factory.mktemp("recorded")
    demos, trials = Dataset(root / "demos", create=True), Dataset(root / "cae_trials", create=True)
    for i in range(2):
        demos.add(synthetic_episode(f"demo_{i:04d}", seconds=0.2, frame_shape=(48, 64), seed=i))
    trials.add(synthetic_episode("cae_0000", seconds=0.15, frame_shape=(48, 64), seed=7,
                                 kind="cae_trial"))
    return root


def export(compose_cfg, root: Path, dst: Path, **values) -> dict:
    """``python run.py data=recorded data.root=ROOT stage=export export.dst=DST ...``."""
    cfg = compose_cfg("data=recorded", "stage=export",
                      values={"data.root": str(root), "export.dst": str(dst), **values})
    return run_stages(cfg, dst.parent / f"run-{dst.name}")["export"]


@pytest.fixture(scope="module")
def exported(compose_cfg, recorded, tmp_path_factory) -> dict[str, Path]:
    """The recorded episodes exported to LeRobot twice: ``lossless`` and ``lossy`` (crf 18)."""
    out = tmp_path_factory.mktemp("exported")
    for name, lossless in (("lossless", True), ("lossy", False)):
        report = export(compose_cfg, recorded, out / name, **{"export.lossless": lossless})
        assert (report["format"], report["episodes"], report["frames"]) == ("lerobot", 3, 33)
    return {"lossless": out / "lossless", "lossy": out / "lossy"}


def sources(root: Path) -> list[Path]:
    """The recorded episode files in export order: demos, then CAE trials."""
    return [*sorted((root / "demos").glob("*.h5")), *sorted((root / "cae_trials").glob("*.h5"))]


def test_lerobot_export_writes_the_v3_layout(exported, recorded):
    root = exported["lossless"]
    info = json.loads((root / "meta/info.json").read_text())
    assert info["codebase_version"] == "v3.0" and info["fps"] == 60
    assert (info["total_episodes"], info["total_frames"], info["total_tasks"]) == (3, 33, 2)
    assert info["data_path"] == "data/chunk-{chunk_index:03d}/file-{file_index:03d}.parquet"
    assert info["video_path"] == (
        "videos/{video_key}/chunk-{chunk_index:03d}/file-{file_index:03d}.mp4")
    features = info["features"]
    for key in ("observation.images.tactile_left", "observation.images.tactile_right"):
        assert features[key]["dtype"] == "video" and features[key]["shape"] == [48, 64, 3]
        assert features[key]["names"] == ["height", "width", "channels"]
        assert features[key]["info"]["video.fps"] == 60
    for key in ("observation.state", "action"):
        assert features[key] == {"dtype": "float32", "shape": [12], "names": v3.POSE_NAMES}
    assert {k: features[k]["dtype"] for k in v3.INDEX_FEATURES} == {
        "timestamp": "float32", "frame_index": "int64", "episode_index": "int64",
        "index": "int64", "task_index": "int64"}

    data = pq.read_table(root / "data/chunk-000/file-000.parquet")
    assert set(data.column_names) == {k for k, f in features.items() if f["dtype"] != "video"}
    assert data.schema.field("observation.state").type == pa.list_(pa.float32(), 12)
    columns = {name: np.asarray(data.column(name).to_pylist()) for name in data.column_names}
    np.testing.assert_array_equal(columns["index"], np.arange(33))
    np.testing.assert_allclose(columns["timestamp"], columns["frame_index"] / 60, atol=1e-6)
    start = 0
    for i, path in enumerate(sources(recorded)):
        with EpisodeFile(path) as episode:
            table = frame_table(episode)
        rows = slice(start, start + len(table.time))
        assert (columns["episode_index"][rows] == i).all()
        np.testing.assert_allclose(columns["observation.state"][rows], table.state, atol=1e-7)
        np.testing.assert_allclose(columns["action"][rows], table.action, atol=1e-7)
        start += len(table.time)

    tasks = pq.read_table(root / "meta/tasks.parquet")
    pandas = json.loads(tasks.schema.metadata[b"pandas"])
    assert tasks.column(pandas["index_columns"][0]).to_pylist() == [
        v3.TASK_TEXT["demo"], v3.TASK_TEXT["cae_trial"]]
    assert tasks.column("task_index").to_pylist() == [0, 1]
    episodes = pq.read_table(root / "meta/episodes/chunk-000/file-000.parquet").to_pylist()
    assert [e["tactile_lfd/name"] for e in episodes] == list(FRAMES)
    assert [e["length"] for e in episodes] == list(FRAMES.values())
    bounds = [(e["dataset_from_index"], e["dataset_to_index"]) for e in episodes]
    assert bounds == [(0, 12), (12, 24), (24, 33)]
    for e, (low, high) in zip(episodes, bounds, strict=True):
        assert e["tasks"] == [v3.TASK_TEXT["cae_trial" if low == 24 else "demo"]]
        key = "videos/observation.images.tactile_left"
        assert (e[f"{key}/from_timestamp"], e[f"{key}/to_timestamp"]) == (low / 60, high / 60)
        assert {k.split("/")[-1] for k in e if k.startswith("stats/observation.state/")} >= STATS
    stats = json.loads((root / "meta/stats.json").read_text())
    assert set(stats) == set(features) and all(set(s) == STATS for s in stats.values())
    image = np.asarray(stats["observation.images.tactile_left"]["mean"])
    assert image.shape == (3, 1, 1) and ((image >= 0) & (image <= 1)).all()


@pytest.mark.parametrize("decoder", ["ffmpeg", "opencv"])
def test_lerobot_lossless_videos_decode_to_the_recorded_frames(exported, recorded, decoder):
    for side in TACTILE:
        video = exported["lossless"] / f"videos/observation.images.{side}/chunk-000/file-000.mp4"
        if decoder == "ffmpeg":
            decoded = np.stack(list(read_video(video)))
        else:
            capture, decoded = cv2.VideoCapture(str(video)), []
            while (frame := capture.read())[0]:
                decoded.append(cv2.cvtColor(frame[1], cv2.COLOR_BGR2RGB))
            decoded = np.stack(decoded)
        recorded_frames = np.concatenate([read_episode(p).streams[side].value
                                          for p in sources(recorded)])
        np.testing.assert_array_equal(decoded, recorded_frames)


def test_read_video_seeks_to_an_episodes_first_frame(exported, recorded):
    video = exported["lossy"] / "videos/observation.images.tactile_left/chunk-000/file-000.mp4"
    whole = np.stack(list(read_video(video)))
    np.testing.assert_array_equal(np.stack(list(read_video(video, 23.5 / 60, 9))), whole[24:])


@pytest.mark.parametrize("lossless", [True, False])
def test_lerobot_round_trip_gives_back_the_episodes(exported, recorded, tmp_path, lossless):
    written = import_lerobot(exported["lossless" if lossless else "lossy"], tmp_path)
    assert written == {"demos": ["demo_0000", "demo_0001"], "cae_trials": ["cae_0000"]}
    for path in sources(recorded):
        want = read_episode(path)
        got = read_episode(tmp_path / path.parent.name / path.name)
        assert (got.meta.name, got.meta.kind, got.meta.seed) == (
            want.meta.name, want.meta.kind, want.meta.seed)
        assert set(got.streams) == set(want.streams)
        for name, stream in want.streams.items():
            np.testing.assert_array_equal(got.streams[name].time, stream.time)
            if name not in TACTILE or lossless:
                np.testing.assert_array_equal(got.streams[name].value, stream.value)
                continue
            error = np.abs(got.streams[name].value.astype(float) - stream.value).mean()
            assert error < 6.0, f"{name}: mean abs error {error}"  # camera noise, mostly
            differ = (PIPELINE.batch(got.streams[name].value)
                      != PIPELINE.batch(stream.value)).mean()
            assert differ < 0.01, f"{name}: {differ:.1%} of the binary pixels differ"


def test_a_lerobot_dataset_without_the_side_file_imports_from_its_frames(exported, tmp_path):
    """A dataset recorded elsewhere: only LeRobot's own files (no names, no native streams)."""
    repo = tmp_path / "foreign"
    shutil.copytree(exported["lossless"], repo)
    shutil.rmtree(repo / "tactile_lfd")
    path = repo / "meta/episodes/chunk-000/file-000.parquet"
    table = pq.read_table(path)
    pq.write_table(table.drop_columns([c for c in table.column_names
                                       if c.startswith("tactile_lfd/")]), path)
    written = import_lerobot(repo, tmp_path / "episodes")
    assert written == {"demos": ["demo_0000", "demo_0001"], "cae_trials": ["cae_0002"]}
    data = pq.read_table(repo / "data/chunk-000/file-000.parquet").to_pydict()
    state, action = np.asarray(data["observation.state"]), np.asarray(data["action"])
    settings = PreprocessConfig(command_median_kernel=1, command_lead=1 / 60)
    for name, rows in (("demos/demo_0000", slice(0, 12)), ("cae_trials/cae_0002", slice(24, 33))):
        with EpisodeFile(tmp_path / "episodes" / f"{name}.h5") as episode:
            assert episode.meta.source == "lerobot"
            processed = preprocess_episode(episode, settings)
        np.testing.assert_allclose(processed.time, np.asarray(data["timestamp"])[rows], atol=1e-7)
        np.testing.assert_allclose(processed.proprio, state[rows], atol=1e-6)
        np.testing.assert_allclose(processed.action, action[rows], atol=1e-6)


def test_data_lerobot_is_what_the_stages_train_on(compose_cfg, exported, tmp_path):
    cfg = compose_cfg("data=lerobot", "stage=preprocess",
                      values={"data.repo": str(exported["lossy"]), "data.root": str(tmp_path)})
    demos_dir, trials_dir = dataset_dirs(cfg)
    assert demos_dir.parent == dataset_dirs(cfg)[0].parent  # converted once, then reused
    results = run_stages(cfg, tmp_path / "run")
    demos = load_processed(results["preprocess"]["demos"]["path"])
    trials = load_processed(results["preprocess"]["cae_trials"]["path"])
    assert [e.name for e in demos] == ["demo_0000", "demo_0001"]
    assert [e.name for e in trials] == ["cae_0000"] and len(trials[0].time) == 9
    assert [p.name for p in dataset_files(cfg, "demo")] == ["demo_0000.h5", "demo_0001.h5"]


def test_data_lerobot_names_a_missing_feature(compose_cfg, exported, tmp_path):
    cfg = compose_cfg("data=lerobot", values={
        "data.repo": str(exported["lossy"]), "data.root": str(tmp_path),
        "data.lerobot.tactile_left": "observation.images.tactip_left"})
    with pytest.raises(ValueError, match=r"observation.images.tactip_left.*tactile_left"):
        dataset_dirs(cfg)
    with pytest.raises(ValueError, match="data.repo"):
        dataset_dirs(compose_cfg("data=lerobot"))


def test_lerobot_dataset_loads_the_export(exported, recorded):
    """LeRobot's own loader, where lerobot is installed (not beside this project's pins)."""
    lerobot = pytest.importorskip("lerobot.datasets.lerobot_dataset")
    dataset = lerobot.LeRobotDataset("tactile_lfd/export", root=exported["lossless"])
    assert (len(dataset), dataset.num_episodes, dataset.fps) == (33, 3, 60)
    frames = np.concatenate([read_episode(p).streams["tactile_right"].value
                             for p in sources(recorded)])
    data = pq.read_table(exported["lossless"] / "data/chunk-000/file-000.parquet").to_pydict()
    for i in range(len(dataset)):
        item = dataset[i]
        np.testing.assert_allclose(item["observation.state"].numpy(), data["observation.state"][i])
        image = item["observation.images.tactile_right"].numpy()  # (3, H, W) in [0, 1]
        np.testing.assert_allclose(image.transpose(1, 2, 0) * 255, frames[i], atol=1e-3)
        assert item["task"] == v3.TASK_TEXT["cae_trial" if i >= 24 else "demo"]


def test_robomimic_export_writes_its_documented_layout(compose_cfg, recorded, tmp_path):
    dst = tmp_path / "pinch.hdf5"
    report = export(compose_cfg, recorded, dst, **{"export.format": "robomimic"})
    assert (report["format"], report["episodes"], report["frames"]) == ("robomimic", 3, 33)
    with h5py.File(dst) as f:
        assert f["data"].attrs["total"] == 33
        env = json.loads(f["data"].attrs["env_args"])
        assert (env["env_name"], env["type"]) == ("tactile_lfd/PinchGrasp-v0", 2)
        assert env["env_kwargs"]["task"]["name"] == "pinch_grasp"
        assert sorted(f["data"]) == ["demo_0", "demo_1", "demo_2"]
        for i, path in enumerate(sources(recorded)):
            demo, episode = f[f"data/demo_{i}"], read_episode(path)
            count = FRAMES[episode.meta.name]
            assert demo.attrs["num_samples"] == count
            assert demo.attrs["tactile_lfd_name"] == episode.meta.name
            assert demo["actions"].shape == (count, 12) and demo["obs/proprio"].shape == (count, 12)
            assert demo["dones"][()].tolist() == [0] * (count - 1) + [1]
            assert demo["rewards"][()].sum() == (episode.meta.outcome == "success")
            frames = episode.streams["tactile_left"].value
            np.testing.assert_array_equal(demo["obs/tactile_left"][()], frames)
            np.testing.assert_array_equal(demo["next_obs/tactile_left"][()],
                                          np.concatenate([frames[1:], frames[-1:]]))
            np.testing.assert_array_equal(demo["next_obs/proprio"][:-1], demo["obs/proprio"][1:])
        masks = {key: [d.decode() for d in f[f"mask/{key}"][()]] for key in f["mask"]}
        assert masks == {"train": ["demo_0", "demo_1"], "valid": [], "demo": ["demo_0", "demo_1"],
                         "cae_trial": ["demo_2"]}


def test_export_needs_a_new_destination_and_recorded_episodes(compose_cfg, recorded, tmp_path):
    with pytest.raises(ValueError, match="export.dst"):
        run_stages(compose_cfg("stage=export"), tmp_path / "run")
    (tmp_path / "taken").mkdir()
    with pytest.raises(FileExistsError, match="taken"):
        export(compose_cfg, recorded, tmp_path / "taken")
    cfg = compose_cfg("stage=export", values={"data.root": str(tmp_path / "sim"),
                                              "export.dst": str(tmp_path / "out")})
    with pytest.raises(FileNotFoundError, match=r"demo_0000.*stage=collect"):
        run_stages(cfg, tmp_path / "run")
    assert not (tmp_path / "out").exists()


def write_video_csv_recording(folder: Path) -> None:
    """A ``video_csv`` recording (two videos + ``poses.csv``) of a synthetic episode."""
    episode = synthetic_episode(seconds=0.1, frame_shape=(48, 64))
    folder.mkdir(parents=True)
    for side in TACTILE:
        writer = cv2.VideoWriter(str(folder / f"{side}.avi"), cv2.VideoWriter_fourcc(*"FFV1"),
                                 60, (64, 48))
        for frame in episode.streams[side].value:
            writer.write(cv2.cvtColor(frame, cv2.COLOR_RGB2BGR))
        writer.release()
    arms = []
    for stream in ("proprio", "command"):
        for arm in (slice(0, 6), slice(6, 12)):
            pose = episode.streams[stream].value[:, arm]
            arms.append(np.concatenate([pose[:, :3], Rotation.from_rotvec(pose[:, 3:]).as_quat()],
                                       axis=1))
    table = np.concatenate([episode.streams["proprio"].time[:, None], *arms], axis=1)
    np.savetxt(folder / "poses.csv", table, delimiter=",", header=",".join(POSE_COLUMNS),
               comments="")


def test_the_import_writes_where_data_recorded_training_reads(compose_cfg, tmp_path):
    """README's chain: stage=import data=recorded data.root=R, then data=recorded data.root=R."""
    write_video_csv_recording(tmp_path / "recordings" / "take_1")
    root = {"data.root": str(tmp_path / "lab")}
    source = {"importer.src": str(tmp_path / "recordings")}
    imported = run_stages(compose_cfg("stage=import", "importer=video_csv", "data=recorded",
                                      values={**root, **source}), tmp_path / "run-import")["import"]
    assert imported["episodes"] == ["take_1.h5"]
    training = compose_cfg("data=recorded", values=root)
    assert Path(imported["dst"]) == dataset_dirs(training)[0]
    assert [p.name for p in dataset_files(training, "demo")] == ["take_1.h5"]
    with pytest.raises(ValueError, match="data=recorded"):
        run_stages(compose_cfg("stage=import", values={"importer.src": str(tmp_path)}),
                   tmp_path / "run-sim")


@pytest.mark.e2e
def test_the_papers_network_trains_on_a_lerobot_dataset(compose_cfg, exported, tmp_path):
    cfg = compose_cfg("data=lerobot", "experiment=smoke", "logger=csv",
                      "stage=[preprocess,train_cae,train_bc]",
                      values={"data.repo": str(exported["lossy"]), "data.root": str(tmp_path),
                              "data.num_demos": 2, "encoder.kinds": ["cae_trial", "demo"],
                              "policy.split.val_fraction": 0.5, "policy.split.test_fraction": 0.0})
    results = run_stages(cfg, tmp_path / "run")
    assert np.isfinite(results["cae"]["val_mse"]) and np.isfinite(results["bc"]["val_loss"])
    assert results["bc"]["demos"] == ["demo_0000", "demo_0001"]
