"""Collection: whole episodes on disk, deterministic seeds, resumable after an interruption."""

from __future__ import annotations

import json

import numpy as np
import pytest
from omegaconf import open_dict

from tactile_lfd.data.dataset import Dataset
from tactile_lfd.data.episode_io import EpisodeFile
from tactile_lfd.data.layout import dataset_dirs
from tactile_lfd.data.preprocess import LABEL, preprocess_dataset
from tactile_lfd.data.processed import load_processed
from tactile_lfd.demos.collect import collect, episode_seed

pytestmark = pytest.mark.e2e  # records whole episodes in worker processes


SMALL = (
    "tactile.width=64",  # the expert needs 64 px (docs/TASK.md)
    "tactile.height=64",
    "collect.progress=false",
    "data.num_demos=2",
    "data.num_heldout_demos=0",
    "data.num_cae_trials=2",
    "task.hold_duration=0.2",
    "collect.cae_trial_time=0.5",
)


def _names(root):
    return Dataset(root).names()


def test_writes_whole_episodes_and_a_manifest(compose_cfg, tmp_path):
    out = collect(compose_cfg(*SMALL), tmp_path)
    assert (out["demos"], out["cae_trials"], out["recorded"]) == (2, 2, 4)
    assert out["demo_successes"] == 2 and out["demo_success_rate"] == 1.0
    assert _names(tmp_path / "demos") == ["demo_0000", "demo_0001"]
    assert _names(tmp_path / "cae_trials") == ["cae_0000", "cae_0001"]
    manifest = json.loads((tmp_path / "demos" / "manifest.json").read_text())
    for name, entry in manifest["episodes"].items():
        with EpisodeFile(tmp_path / "demos" / entry["file"]) as f:
            steps = f.meta.extra["num_steps"]
            assert f.meta.kind == "demo" and f.meta.outcome == "success"
            assert len(f.time("tactile_left")) == steps == entry["num_frames"]
            assert len(f.time("tactile_right")) == steps
            assert len(f.time("proprio")) == 1 + 16 * (steps - 1)  # first pose + substeps
            assert f.read("command").shape == (16 * (steps - 1), 12)
            assert f.meta.seed == episode_seed(0, "demo", int(name[-4:]), f.meta.extra["attempt"])
    with EpisodeFile(tmp_path / "cae_trials" / "cae_0000.h5") as f:
        assert f.meta.kind == "cae_trial" and f.meta.demonstrator == "random_contact"


def test_heldout_demos_stay_apart_and_more_demos_extend_the_first(compose_cfg, tmp_path):
    small = (*SMALL, "data.num_cae_trials=0", "data.num_heldout_demos=1")
    collect(compose_cfg(*small, "data.num_demos=1"), tmp_path)
    assert _names(tmp_path / "demos") == ["demo_0000", "demo_1000"]
    more = collect(compose_cfg(*small, "data.num_demos=2"), tmp_path)
    assert (more["recorded"], more["skipped"]) == (1, 2)
    assert _names(tmp_path / "demos") == ["demo_0000", "demo_0001", "demo_1000"]


def test_resumes_after_an_interruption(compose_cfg, tmp_path):
    cfg = compose_cfg(*SMALL)
    first = collect(cfg, tmp_path, max_new=3)  # stopped after 3 episodes
    assert first["recorded"] == 3 and first["demos"] + first["cae_trials"] == 3
    second = collect(cfg, tmp_path)
    assert (second["recorded"], second["skipped"]) == (1, 3)
    assert _names(tmp_path / "cae_trials") == ["cae_0000", "cae_0001"]
    assert collect(cfg, tmp_path)["cached"]


def test_re_records_episodes_of_other_settings(compose_cfg, tmp_path):
    collect(compose_cfg(*SMALL, "data.num_cae_trials=0"), tmp_path)
    again = collect(compose_cfg(*SMALL, "data.num_cae_trials=0", "data.seed=1"), tmp_path)
    assert again["recorded"] == 2 and again["skipped"] == 0


def test_seeds_are_distinct_and_deterministic():
    seeds = {episode_seed(0, kind, i) for kind in ("demo", "cae_trial") for i in range(50)}
    assert len(seeds) == 100
    assert episode_seed(3, "demo", 7) == episode_seed(3, "demo", 7) != episode_seed(4, "demo", 7)


def test_records_a_corrupt_episode_again(compose_cfg, tmp_path):
    cfg = compose_cfg(*SMALL, "data.num_demos=1", "data.num_cae_trials=0")
    collect(cfg, tmp_path)
    (tmp_path / "demos" / "demo_0000.h5").write_bytes(b"truncated")
    again = collect(cfg, tmp_path)
    assert again["recorded"] == 1
    with EpisodeFile(tmp_path / "demos" / "demo_0000.h5") as f:
        assert f.meta.outcome == "success"


def test_execution_noise_records_the_meant_commands_as_labels(compose_cfg, tmp_path):
    noisy = ("demonstrator.params.execution_noise.position=0.002", "data.num_cae_trials=0")
    collect(compose_cfg(*SMALL, *noisy), tmp_path)
    with EpisodeFile(tmp_path / "demos" / "demo_0000.h5") as f:
        steps = f.meta.extra["num_steps"]
        label, executed = f.read(LABEL), f.read("action")
        assert label.shape == executed.shape == (steps - 1, 12)
        np.testing.assert_array_equal(f.time(LABEL), f.time("tactile_left")[1:])
        # executed = meant + noise: millimetres on positions, nothing on rotations
        offset = executed - label
        assert 5e-4 < np.abs(offset[:, :3]).mean() < 5e-3
        np.testing.assert_allclose(offset[:, 3:6], 0.0, atol=1e-12)
    processed = load_processed(_preprocessed(compose_cfg, tmp_path))[0]
    np.testing.assert_allclose(processed.action[5], label[5], atol=1e-6)  # lead: one frame


def _preprocessed(compose_cfg, root):
    cfg = compose_cfg("preprocess.command_median_kernel=1", "preprocess.command_lead=0.016667")
    return preprocess_dataset(root / "demos", cfg.preprocess, root / "cache")[0]


class FailsAtReset:
    """A demonstrator that raises before its first action, as a broken one would."""

    name = "fails_at_reset"

    def __init__(self, tactile, control_dt):
        pass

    def reset(self, observation, seed):
        raise RuntimeError("broken demonstrator")


def test_a_failed_collection_leaves_no_empty_dataset_folders(compose_cfg, tmp_path):
    cfg = compose_cfg(*SMALL, f"data.root={tmp_path}")
    with open_dict(cfg):
        cfg.demonstrator = {"_target_": f"{__name__}.FailsAtReset"}
    with pytest.raises(RuntimeError, match="broken demonstrator"):
        collect(cfg)
    demos_dir, cae_dir = dataset_dirs(cfg)
    assert not demos_dir.exists() and not cae_dir.exists()
    assert sorted(p.name for p in demos_dir.parent.iterdir()) == [f"{demos_dir.name}.lock"]


def test_a_try_past_its_wall_time_limit_is_a_failure_and_collection_goes_on(
    compose_cfg, tmp_path
):
    cfg = compose_cfg(*SMALL, "data.num_demos=1", "data.num_cae_trials=1",
                      "collect.demo_attempts=2", "collect.wall_time_limit=0.05",
                      "collect.cae_trial_time=20.0")  # 1200 steps: never done in 0.05 s
    out = collect(cfg, tmp_path)
    assert (out["recorded"], out["demo_successes"], out["demo_attempts"]) == (2, 0, 2)
    for path, outcome in ((tmp_path / "demos" / "demo_0000.h5", "failure"),
                          (tmp_path / "cae_trials" / "cae_0000.h5", "unknown")):
        with EpisodeFile(path) as f:
            assert f.meta.outcome == outcome
            assert f.meta.extra["task_outcome"] == "wall_time_limit"
            # cut in the first few simulated seconds of 20, however fast this machine steps
            assert 1 < f.meta.extra["num_steps"] < 200


def test_no_cae_trials_asked_for_leaves_no_cae_trials_folder(compose_cfg, tmp_path):
    out = collect(compose_cfg(*SMALL, "data.num_demos=1", "data.num_cae_trials=0"), tmp_path)
    assert out["cae_trials"] == 0 and not (tmp_path / "cae_trials").exists()
    assert _names(tmp_path / "demos") == ["demo_0000"]


def test_frames_stored_as_states_preprocess_as_the_pixels_do(compose_cfg, tmp_path):
    """``data.frames=state``: the simulated frames re-render bit for bit, in their own folder."""
    one = (*SMALL, "data.num_demos=1", "data.num_cae_trials=1")
    processed = {}
    for frames in ("raw", "state"):
        cfg = compose_cfg(*one, f"data.frames={frames}", f"data.root={tmp_path}")
        collect(cfg)
        demos, trials = dataset_dirs(cfg)
        with EpisodeFile(demos / "demo_0000.h5") as f:
            assert f.storage("tactile_left") == f.storage("tactile_right") == frames
        processed[frames] = [
            load_processed(preprocess_dataset(folder, cfg.preprocess, tmp_path / "cache")[0])
            for folder in (demos, trials)
        ]
        processed[frames + "_dirs"] = (demos, trials)
    assert processed["raw_dirs"][0] != processed["state_dirs"][0]  # data.frames is in the key
    for raw, state in zip(processed["raw"], processed["state"], strict=True):
        for a, b in zip(raw, state, strict=True):
            for key in ("time", "tactile", "ssim", "proprio", "action"):
                np.testing.assert_array_equal(getattr(a, key), getattr(b, key))
    size = {
        k: sum(p.stat().st_size for p in processed[k + "_dirs"][0].glob("*.h5"))
        for k in ("raw", "state")
    }
    assert size["state"] < size["raw"] / 5, size
