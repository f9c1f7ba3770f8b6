"""tools/pose_leak.py: how far the measured pose lags the command in and out of contact."""


import numpy as np
import pytest

from tactile_lfd.data.dataset import Dataset
from tactile_lfd.data.episode import Stream
from tactile_lfd.testing.synthetic import synthetic_episode
from tactile_lfd.testing.tools import load_tool

pose_leak = load_tool("pose_leak")


def pressing_episode(name: str, lag_mm: float, seed: int):
    """A recorded episode whose tips touch in its middle third and lag ``lag_mm`` there.

    Out of contact the measured pose follows the command 0.1 mm behind in x.
    """
    episode = synthetic_episode(name, seconds=0.6, frame_shape=(24, 32), seed=seed)
    t_pose = episode.streams["proprio"].time
    t_frames = episode.streams["tactile_left"].time
    touching = (t_frames > 0.2) & (t_frames < 0.4)
    measured = episode.streams["proprio"].value.copy()
    command = measured.copy()
    frame = np.clip(np.searchsorted(t_frames, t_pose), 0, len(t_frames) - 1)
    lag = np.where(touching[frame], lag_mm, 0.1) * 1e-3
    command[:, 0] += lag  # the left tip
    command[:, 6] -= lag  # the right tip
    episode.streams["command"] = Stream(t_pose, command)
    for side in ("left", "right"):
        depth = np.zeros((len(t_frames), 330))
        depth[touching, :5] = 5e-4
        episode.streams[f"taxel_depth_{side}"] = Stream(t_frames, depth)
    return episode


def test_a_lag_in_contact_is_measured_and_separates_contact(tmp_path):
    dataset = Dataset(tmp_path / "demos", create=True)
    for i in range(2):
        dataset.add(pressing_episode(f"demo_{i:04d}", lag_mm=2.0, seed=i))
    leak = pose_leak.folder_leak(tmp_path / "demos")
    assert leak["episodes"] == 2
    assert leak["free_mm"] == pytest.approx(0.1, abs=1e-6)
    assert leak["contact_mm"] == pytest.approx(2.0, abs=1e-6)
    assert leak["auc"] == 1.0 and 0.2 < leak["contact_share"] < 0.45


def test_no_lag_tells_nothing_and_an_empty_folder_is_an_error(tmp_path):
    dataset = Dataset(tmp_path / "demos", create=True)
    dataset.add(pressing_episode("demo_0000", lag_mm=0.1, seed=0))
    assert pose_leak.folder_leak(tmp_path / "demos")["auc"] == pytest.approx(0.5)
    with pytest.raises(FileNotFoundError, match="no episode files"):
        pose_leak.folder_leak(tmp_path / "empty")
    assert pose_leak.auc(np.array([0.0, 1.0]), np.array([2.0, 3.0])) == 1.0


def sweep_job(variant: str, stiffness: float, seed: int, initial: float) -> dict:
    """A job as ``sweep_jobs`` reads it from a multirun."""
    return {"variant": variant, "stiffness": stiffness, "seed": seed, "demos": "unused",
            "success": {"initial_pose": initial, "unseen_objects": 0.5}}


def test_the_sweep_pools_each_variants_seeds_per_stiffness_and_plots_them(tmp_path):
    jobs = [sweep_job("proposed", 500.0, seed, rate) for seed, rate in enumerate([0.1, 0.0, 0.2])]
    jobs += [sweep_job("proposed", 2000.0, 0, 0.35), sweep_job("proprio_only", 500.0, 1, 0.05)]
    found = pose_leak.pooled(jobs)
    assert list(found) == [("proposed", "initial_pose"), ("proposed", "unseen_objects"),
                           ("proprio_only", "initial_pose"), ("proprio_only", "unseen_objects")]
    assert found["proposed", "initial_pose"] == {
        500.0: {"mean": pytest.approx(0.1), "min": 0.0, "max": 0.2, "seeds": 3},
        2000.0: {"mean": 0.35, "min": 0.35, "max": 0.35, "seeds": 1},
    }
    assert found["proprio_only", "initial_pose"] == {
        500.0: {"mean": 0.05, "min": 0.05, "max": 0.05, "seeds": 1}}
    leaks = {500.0: {"auc": 0.6}, 2000.0: {"auc": 0.56}}
    pose_leak.plot_sweep(jobs, leaks, tmp_path / "sweep.png")
    assert (tmp_path / "sweep.png").stat().st_size > 10_000
