"""The paper's preprocessing of a dataset folder, and its content-keyed cache."""

from __future__ import annotations

import dataclasses
import multiprocessing

import numpy as np
import pytest
from skimage.metrics import structural_similarity

from tactile_lfd.data.dataset import Dataset
from tactile_lfd.data.episode_io import read_episode
from tactile_lfd.data.preprocess import preprocess_dataset
from tactile_lfd.data.processed import load_processed, read_info, save_processed
from tactile_lfd.data.schema import PreprocessConfig
from tactile_lfd.tactile.features import TactileFeatures
from tactile_lfd.tactile.preprocess import FOREGROUND, TactilePreprocessor
from tactile_lfd.tactile.ssim import SSIMReference
from tactile_lfd.testing.synthetic import damage_frame, pose_trajectory, synthetic_episode

CFG = PreprocessConfig(image_size=32, chunk_frames=4, command_lead=0.0)  # the paper alignment


@pytest.fixture
def src(synthetic_dataset):
    return synthetic_dataset


def test_a_progress_bar_counts_the_episodes(src, tmp_path, capsys):
    preprocess_dataset(src.root, CFG, tmp_path / "cache", progress=True)
    shown = capsys.readouterr().out
    assert "preprocess src" in shown and "2/2" in shown
    preprocess_dataset(src.root, CFG, tmp_path / "other", progress=False)
    assert "preprocess" not in capsys.readouterr().out


def test_processed_episodes_follow_the_paper(src, tmp_path):
    path, cached = preprocess_dataset(src.root, CFG, tmp_path / "cache")
    assert not cached and path.parent == tmp_path / "cache"
    episodes = load_processed(path)
    assert [e.name for e in episodes] == ["demo_0000", "demo_0001"]
    ep, raw = episodes[0], read_episode(src.path("demo_0000"))
    t = raw.streams["tactile_left"].time
    np.testing.assert_array_equal(ep.time, t)
    assert ep.tactile.shape == (12, 2, 32, 32) and set(np.unique(ep.tactile)) <= {0, 1}
    # the image pipeline of tactile_lfd.tactile, unchanged
    pipeline = TactilePreprocessor(size=32, threshold=128, mask_radius=0.95, median_kernel=1)
    np.testing.assert_array_equal(
        ep.tactile[:, 1] * 255, pipeline.batch(raw.streams["tactile_right"].value)
    )
    # SSIM of each binary frame against the first, per sensor
    want = [
        structural_similarity(b, ep.tactile[0, 0] * 255, data_range=255)
        for b in ep.tactile[:, 0] * 255
    ]
    np.testing.assert_allclose(ep.ssim[:, 0], want, atol=1e-5)
    assert ep.ssim[0].tolist() == [1.0, 1.0]
    # poses synchronised onto the frame times; commands also median-filtered (spikes gone)
    # (frame 0 precedes the first 960 Hz sample: it takes that sample)
    t_poses = np.maximum(t, raw.streams["proprio"].time[0])
    np.testing.assert_allclose(ep.proprio, pose_trajectory(t_poses), atol=1e-5)
    np.testing.assert_allclose(ep.action, pose_trajectory(t_poses + 0.02), atol=2e-4)
    assert ep.proprio.dtype == np.float32 and ep.ssim.dtype == np.float32


def test_second_call_reuses_the_cache(src, tmp_path):
    first, _ = preprocess_dataset(src.root, CFG, tmp_path / "cache")
    again, cached = preprocess_dataset(
        src.root, dataclasses.replace(CFG, chunk_frames=5), tmp_path / "cache"
    )
    assert cached and again == first


def test_key_follows_the_config_and_the_content(src, tmp_path):
    first, _ = preprocess_dataset(src.root, CFG, tmp_path / "cache")
    other, cached = preprocess_dataset(
        src.root, dataclasses.replace(CFG, threshold=100), tmp_path / "cache"
    )
    assert not cached and other != first
    src.add(synthetic_episode("demo_0000", seconds=0.2, frame_shape=(48, 64), seed=9))
    changed, cached = preprocess_dataset(src.root, CFG, tmp_path / "cache")
    assert not cached and changed not in (first, other)


def test_config_node_is_accepted(src, tmp_path, compose_cfg):
    cfg = compose_cfg("preprocess.image_size=32")
    path, _ = preprocess_dataset(src.root, cfg.preprocess, tmp_path / "cache")
    assert load_processed(path)[0].tactile.shape[-1] == 32
    assert read_info(path)["config"]["image_size"] == 32


def test_bad_episode_is_skipped_and_reported(src, tmp_path):
    src.path("demo_0001").write_bytes(b"broken")
    path, _ = preprocess_dataset(src.root, CFG, tmp_path / "cache")
    assert [e.name for e in load_processed(path)] == ["demo_0000"]
    (skipped,) = read_info(path)["skipped"]
    assert skipped["file"] == "demo_0001.h5" and "cannot be opened" in skipped["problem"]


def test_strict_fails_naming_the_bad_episode(src, tmp_path):
    src.path("demo_0001").write_bytes(b"broken")
    with pytest.raises(ValueError, match="demo_0001.h5: cannot be opened"):
        preprocess_dataset(src.root, dataclasses.replace(CFG, strict=True), tmp_path / "cache")


def test_no_usable_episode_is_an_error(tmp_path):
    ds = Dataset(tmp_path / "src", create=True)
    (ds.root / "demo_0000.h5").write_bytes(b"broken")
    with pytest.raises(ValueError, match="no usable episode"):
        preprocess_dataset(ds.root, CFG, tmp_path / "cache")


def _run(args):
    src, cache = args
    return preprocess_dataset(src, CFG, cache)


@pytest.mark.e2e  # a spawned pool of two worker processes
def test_concurrent_runs_compute_once(src, tmp_path):
    cache = tmp_path / "cache"
    with multiprocessing.get_context("spawn").Pool(2) as pool:
        results = pool.map(_run, [(src.root, cache)] * 2)
    assert results[0][0] == results[1][0]
    assert sorted(cached for _, cached in results) == [False, True]
    assert [p.name for p in cache.glob("*.h5")] == [results[0][0].name]
    assert len(load_processed(results[0][0])) == 2


def test_save_and_load_processed_round_trip(src, tmp_path):
    path, _ = preprocess_dataset(src.root, CFG, tmp_path / "cache")
    episodes = load_processed(path)
    copy = save_processed(tmp_path / "copy.h5", episodes, {"note": 1})
    for a, b in zip(episodes, load_processed(copy), strict=True):
        assert a.name == b.name and a.kind == b.kind
        np.testing.assert_array_equal(a.tactile, b.tactile)
        np.testing.assert_array_equal(a.action, b.action)
    assert read_info(copy) == {"note": 1}
    with pytest.raises(ValueError, match="not a processed dataset"):
        load_processed(src.path("demo_0000"))


def test_grey_images_keep_the_masked_grey_levels(src, tmp_path):
    """``preprocess.threshold=null``: float32 grey levels in [0, 1], under their own key."""
    grey = dataclasses.replace(CFG, threshold=None)
    path, _ = preprocess_dataset(src.root, grey, tmp_path / "cache")
    assert path != preprocess_dataset(src.root, CFG, tmp_path / "cache")[0]
    ep, raw = load_processed(path)[0], read_episode(src.path("demo_0000"))
    pipeline = TactilePreprocessor(size=32, threshold=None, mask_radius=0.95, median_kernel=1)
    want = pipeline.batch(raw.streams["tactile_left"].value)
    assert ep.tactile.dtype == np.float32 and len(np.unique(want)) > 2  # not binary
    np.testing.assert_array_equal(ep.tactile[:, 0], want / np.float32(255))
    assert ep.tactile.min() >= 0.0 and ep.tactile.max() <= 1.0


@pytest.mark.parametrize("threshold", [128, None], ids=["binary", "grey"])
def test_control_time_features_match_training(src, tmp_path, threshold):
    """The policy's step-by-step features equal the preprocessed ones."""
    cfg = dataclasses.replace(CFG, threshold=threshold)
    path, _ = preprocess_dataset(src.root, cfg, tmp_path / "cache")
    ep, raw = load_processed(path)[0], read_episode(src.path("demo_0000"))
    features = TactileFeatures.from_config(cfg)
    left, right = raw.streams["tactile_left"].value, raw.streams["tactile_right"].value
    for k in range(len(left)):
        images, ssim = features(left[k], right[k])
        np.testing.assert_array_equal(images, ep.tactile[k])
        np.testing.assert_allclose(ssim, ep.ssim[k], atol=1e-6)


def test_missing_source_folder_is_an_error(tmp_path):
    with pytest.raises(FileNotFoundError, match="does not exist"):
        preprocess_dataset(tmp_path / "nope", CFG, tmp_path / "cache")


def test_episode_with_unreadable_frames_is_skipped_and_reported(src, tmp_path):
    damage_frame(src.path("demo_0001"), "tactile_right", 5)
    path, _ = preprocess_dataset(src.root, CFG, tmp_path / "cache")
    assert [e.name for e in load_processed(path)] == ["demo_0000"]
    (skipped,) = read_info(path)["skipped"]
    assert skipped["file"] == "demo_0001.h5" and "'tactile_right': unreadable" in skipped["problem"]


@pytest.mark.parametrize("threshold", [128, None], ids=["binary", "grey"])
def test_a_repeated_frame_gets_the_features_it_got_before(src, threshold):
    """Control-time features keep a sensor's last frame's: frames that repeat, on one side
    or both, and a frame that comes back later, get the features computed from scratch."""
    cfg = dataclasses.replace(CFG, threshold=threshold)
    raw = read_episode(src.path("demo_0000"))
    left, right = raw.streams["tactile_left"].value, raw.streams["tactile_right"].value
    order = [(0, 0), (3, 0), (3, 0), (3, 5), (0, 5), (7, 7), (7, 7)]
    features = TactileFeatures.from_config(cfg)
    pipeline = TactilePreprocessor(size=cfg.image_size, threshold=threshold,
                                   mask_radius=cfg.mask_radius,
                                   median_kernel=cfg.image_median_kernel)
    first = [pipeline(left[0]), pipeline(right[0])]
    references = [SSIMReference(f, data_range=FOREGROUND, win_size=cfg.ssim_window)
                  for f in first]
    for i, j in order:
        images, ssim = features(left[i], right[j])
        for side, frame in enumerate((left[i], right[j])):
            want = pipeline(frame)
            scale = 1 if threshold is not None else np.float32(FOREGROUND)
            expected = (want > 0).astype(np.uint8) if threshold is not None else want / scale
            np.testing.assert_array_equal(images[side], expected)
            assert ssim[side] == np.float32(references[side].score(want))
    features.reset()  # a new episode: new references, nothing kept
    images, ssim = features(left[7], right[7])
    np.testing.assert_array_equal(ssim, [1.0, 1.0])
