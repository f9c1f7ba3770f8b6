"""tools/latent_probe.py: linear probes from the CAE's latents to the taxels' ground truth.

On episodes the real stages record and preprocess at tiny sizes (16 and 32 px, 8x8 latent
maps, one CAE epoch).
"""

from pathlib import Path

import h5py
import numpy as np
import pytest

from tactile_lfd.data.dataset import Dataset
from tactile_lfd.data.layout import dataset_dirs
from tactile_lfd.data.processed import load_processed
from tactile_lfd.study.pipeline import run_stages
from tactile_lfd.tactile.layout import PinLayout
from tactile_lfd.testing.tools import load_tool

pytestmark = pytest.mark.e2e  # the collect, preprocess and train_cae stages

latent_probe = load_tool("latent_probe")

TINY = ("tactile.width=64", "tactile.height=64", "encoder=cae_small",
        "encoder.net.latent_size=8", "encoder.max_epochs=1", "data.num_demos=1",
        "data.num_heldout_demos=1", "data.num_cae_trials=2", "collect.cae_trial_time=1.0",
        "collect.progress=false")


@pytest.fixture(scope="module")
def root(tmp_path_factory) -> Path:
    return tmp_path_factory.mktemp("latent_probe")


def tiny(size: int, root: Path):
    return latent_probe.size_config(size, [*TINY, f"data.root={root / 'data'}"])


@pytest.fixture(scope="module")
def probed(root) -> dict[int, dict]:
    return {size: latent_probe.probe_size(tiny(size, root), root / f"run_{size}", stride=1)
            for size in (16, 32)}


def test_a_size_the_cae_cannot_take_names_the_key():
    with pytest.raises(ValueError, match=r"preprocess\.image_size=48"):
        latent_probe.size_config(48, TINY)


def test_each_size_trains_its_own_cae_on_the_shared_episodes(probed):
    small, large = probed[16], probed[32]
    assert small["latent_shape"] == large["latent_shape"] == [16, 8, 8]
    assert small["cae"]["key"] != large["cae"]["key"]
    assert large["stage_seconds"]["collect"] < small["stage_seconds"]["collect"]  # cached
    for row in (small, large):
        assert row["test_episodes"] == ["demo_1000"]
        assert row["rows"]["test"] > 0 and row["rows"]["train"] > row["rows"]["test"]
        assert 0 < row["rows"]["test_contact_fraction"] < 1
        assert set(row["probes"]) == {"latents", "pixels_16", "taxel_depths"}
        for scores in row["probes"].values():
            assert set(scores) == set(latent_probe.COLUMNS)
            assert 0.5 <= scores["contact_balanced_accuracy"] <= 1.0
            assert all(np.isfinite(v) and v <= 1.0 for v in scores.values())
        assert row["probes"]["latents"]["depth_mm"] > 0.5  # touch is in the latents
    table = latent_probe.table([small, large])
    assert table.count("| latents |") == 2 and table.count("| taxel_depths |") == 1


def test_the_depths_are_those_the_frames_were_rendered_from(root, probed):
    cfg = tiny(16, root)
    results = run_stages(cfg, root / "run_16")
    episode = next(e for e in load_processed(results["preprocess"]["demos"]["path"])
                   if e.name == "demo_1000")
    raw = Dataset(dataset_dirs(cfg)[0]).path("demo_1000")
    depths = latent_probe.frame_depths(raw, episode)
    assert depths.shape == (len(episode.time), 2, 330)
    with h5py.File(raw) as f:  # the stored taxel states (data.frames=state): depth, shear
        states = [f[f"streams/tactile_{side}/state"][:, :330] for side in ("left", "right")]
    np.testing.assert_array_equal(depths[:, 0], states[0])
    assert depths.max() > latent_probe.CONTACT_DEPTH


def test_a_probe_of_the_ground_truth_itself_recovers_it(root, probed):
    cfg = tiny(16, root)
    results = run_stages(cfg, root / "run_16")
    frames = latent_probe.load_frames(cfg, Path(results["preprocess"]["demos"]["path"]),
                                      ["demo_0000", "demo_1000"], stride=1)
    positions = PinLayout().positions
    truth = latent_probe.targets(frames.depths, positions)
    x = np.nan_to_num(np.stack(list(truth.values()), axis=1)).astype(np.float32)
    n = len(x)
    fit, val, test = (np.arange(n) % 3 == k for k in range(3))
    scores = latent_probe.probe(x, truth, fit, val, test)
    for key in latent_probe.REGRESSIONS:
        assert scores[key] > 0.999, key
    assert scores["contact_balanced_accuracy"] == 1.0


def test_targets_of_known_depths():
    positions = np.array([[0.0, 0.0, 1.0], [2e-3, 0.0, 1.0], [0.0, 4e-3, 1.0]])
    depths = np.array([[0.0, 0.0, 0.0], [1e-3, 1e-3, 1e-4], [0.0, 0.0, 6e-4]])
    truth = latent_probe.targets(depths, positions)
    np.testing.assert_allclose(truth["depth_mm"], [0.0, 1.0, 0.6])
    np.testing.assert_array_equal(truth["contact"], [0, 1, 1])
    np.testing.assert_array_equal(truth["pins"], [0, 2, 1])
    np.testing.assert_allclose(truth["centroid_x_mm"], [np.nan, 1.0, 0.0])
    np.testing.assert_allclose(truth["centroid_y_mm"], [np.nan, 0.0, 4.0])


def test_pooled_pixels_are_block_means_and_other_sizes_are_refused():
    images = np.zeros((1, 32, 32), np.uint8)
    images[0, :2, :2] = 1
    images[0, 30:, :] = 1
    out = latent_probe.pooled(images).reshape(16, 16)
    assert out[0, 0] == 1.0 and out[-1].tolist() == [1.0] * 16 and out.sum() == 17
    with pytest.raises(ValueError, match="image size 40"):
        latent_probe.pooled(np.zeros((1, 40, 40), np.uint8))
