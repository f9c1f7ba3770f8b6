"""Real jobs under faults: killed at chosen points and resumed, or four at once on one cache.

Each job is ``python run.py`` on the smoke scale (two epochs per training stage, so that a
training stage has a ``last.ckpt`` to resume from), in a subprocess of its own session.

- Kill and resume: a job is killed (``SIGKILL`` to its process group, as a scheduler kills
  a job) the moment a file of a kill point appears under ``data.root``, then started
  again, which is killed at the next point, and so on; the last start runs to the end.
  The episodes, processed datasets, weights, losses and evaluation counts must equal those
  of jobs that were never interrupted. The kill points are files each stage writes, in
  pipeline order: deterministic places, not times.
- Concurrency: four jobs started at once on one ``data.root`` compute each stage once (one
  job per stage reports ``cached: false``; the others log that they wait for the lock
  held by that job's pid) and get identical results. Their results are the uninterrupted
  reference of the kill tests.
"""

from __future__ import annotations

import hashlib
import json
import os
import re
import shutil
import signal
import subprocess
import sys
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import pytest
import torch

from tactile_lfd.data.atomic import TEMP_MARK
from tactile_lfd.data.dataset import Dataset
from tactile_lfd.data.episode_io import read_episode
from tactile_lfd.data.processed import load_processed
from tactile_lfd.models.checkpoints import load_checkpoint

pytestmark = pytest.mark.e2e  # python run.py in subprocesses

ROOT = Path(__file__).resolve().parents[1]
STAGES = ["collect", "preprocess", "train_cae", "train_bc", "evaluate"]
JOB = ["experiment=smoke", "logger=csv", "collect.progress=false", "encoder.max_epochs=2",
       "policy.max_epochs=2"]
JOBS = 4
POLL_S = 0.01


@dataclass(frozen=True)
class KillPoint:
    """Where a job is killed: when a path matching ``glob`` (under ``data.root``) appears.

    Attributes:
        name: The point in words.
        glob: The file (or folder) whose appearance triggers the kill (lock files never do).
        not_yet: A path that must not exist yet when the job is dead (the kill fell inside
            the stage, not after it).
    """

    name: str
    glob: str
    not_yet: str = ""


TRAIN_CAE = "cache/stages/train_cae/*"
TRAIN_BC = "cache/stages/train_bc/*"
EVALUATE = "cache/stages/evaluate/*"
KILL_POINTS = [
    KillPoint("collect: writing the first demo", "demos/*/.demo_0000.h5.tmp-*",
              "demos/*/demo_0000.h5"),
    KillPoint("collect: the first demo written", "demos/*/demo_0000.h5", "demos/*/demo_1001.h5"),
    KillPoint("collect: writing the last held-out demo", "demos/*/.demo_1001.h5.tmp-*",
              "demos/*/demo_1001.h5"),
    KillPoint("collect: writing the second CAE trial", "cae_trials/*/.cae_0001.h5.tmp-*",
              "cae_trials/*/cae_0001.h5"),
    KillPoint("preprocess: writing a processed dataset", "cache/.processed-*.h5.tmp-*",
              f"{TRAIN_CAE}/cae"),
    KillPoint("train_cae: the first epoch saved", f"{TRAIN_CAE}/cae/checkpoints/last.ckpt",
              f"{TRAIN_CAE}/artifact.json"),
    KillPoint("train_cae: done", f"{TRAIN_CAE}/artifact.json", "cache/latents/*.npz"),
    KillPoint("train_bc: latents cached", "cache/latents/*.npz", f"{TRAIN_BC}/artifact.json"),
    KillPoint("train_bc: the first epoch saved", f"{TRAIN_BC}/bc/checkpoints/last.ckpt",
              f"{TRAIN_BC}/artifact.json"),
    KillPoint("train_bc: the policy saved", f"{TRAIN_BC}/bc/policy.pt",
              f"{TRAIN_BC}/artifact.json"),
    KillPoint("evaluate: started", EVALUATE, f"{EVALUATE}/artifact.json"),
    KillPoint("evaluate: the first episode's video", f"{EVALUATE}/eval/videos/initial_pose_000.mp4",
              f"{EVALUATE}/artifact.json"),
]
QUICK = [KILL_POINTS[4], KILL_POINTS[5]]
"""The default run's points: a processed dataset half written, a CAE half trained (on
episodes copied from the reference jobs, which saves collecting them again)."""


# ---- jobs


def start(data: Path, run_dir: Path, stages: list[str]) -> tuple[subprocess.Popen, Path]:
    """``python run.py`` of the smoke job on ``data``, in a session of its own; its log."""
    run_dir.mkdir(parents=True)
    log = run_dir.with_suffix(".log")
    with open(log, "w") as out:
        process = subprocess.Popen(
            [sys.executable, str(ROOT / "run.py"), *JOB, f"stage=[{','.join(stages)}]",
             f"data.root={data}", f"hydra.run.dir={run_dir}"],
            cwd=run_dir, stdout=out, stderr=subprocess.STDOUT, start_new_session=True)
    return process, log


def finish(process: subprocess.Popen, log: Path, timeout: float = 600) -> None:
    """Wait for a job to end, which must succeed."""
    assert process.wait(timeout) == 0, log.read_text()[-3000:]


def matches(data: Path, glob: str) -> set[Path]:
    return {p for p in data.glob(glob) if p.suffix != ".lock"}


def run_until(point: KillPoint, data: Path, run_dir: Path, stages: list[str]) -> None:
    """Start the job and kill its process group as soon as ``point``'s file appears."""
    before = matches(data, point.glob)
    process, log = start(data, run_dir, stages)
    deadline = time.monotonic() + 600
    while not matches(data, point.glob) - before:
        assert process.poll() is None, f"{point.name}: never reached\n{log.read_text()[-3000:]}"
        assert time.monotonic() < deadline, f"{point.name}: not reached in time"
        time.sleep(POLL_S)
    os.killpg(process.pid, signal.SIGKILL)
    assert process.wait(60) == -signal.SIGKILL
    late = matches(data, point.not_yet) if point.not_yet else set()
    assert not late, f"{point.name}: killed too late, {late} already written"


# ---- what a job's results are made of


def digest(*arrays: np.ndarray) -> str:
    h = hashlib.sha256()
    for array in arrays:
        h.update(np.ascontiguousarray(array).tobytes())
    return h.hexdigest()


def episodes(folder: str) -> dict[str, Any]:
    """Each episode of a dataset folder: its metadata and its streams' digests."""
    out = {}
    for name in Dataset(folder).names():
        episode = read_episode(Dataset(folder).path(name))
        meta = episode.meta
        out[name] = {"meta": (meta.kind, meta.outcome, meta.seed, meta.object, meta.extra),
                     **{s: digest(v.time, v.value) for s, v in episode.streams.items()}}
    return out


def processed(path: str) -> dict[str, str]:
    return {e.name: digest(e.time, e.tactile, e.ssim, e.proprio, e.action)
            for e in load_processed(path)}


def outcome(run_dir: Path) -> tuple[dict[str, Any], dict[str, dict[str, torch.Tensor]]]:
    """A finished job's results that must not depend on interruptions, and its weights.

    Not the stages' keys: they hash the episode files' bytes, and two recordings of equal
    episodes need not have equal bytes (HDF5's lzf filter compresses the same frame to
    different bytes from one process to the next).
    """
    results = json.loads((run_dir / "results.json").read_text())
    exact: dict[str, Any] = {}
    weights = {}
    if "collect" in results:
        collect = results["collect"]
        exact["episodes"] = {kind: episodes(collect[f"{kind}_dir"])
                             for kind in ("demos", "cae_trials")}
    if "preprocess" in results:
        exact["processed"] = {name: processed(entry["path"])
                              for name, entry in results["preprocess"].items()}
    for stage in ("cae", "bc"):
        if stage in results:
            entry = results[stage]
            exact[stage] = {k: entry[k] for k in ("epochs", "global_step")}
            exact[f"{stage} losses"] = {k: pytest.approx(v, rel=1e-5) for k, v in entry.items()
                                        if re.fullmatch(r"(val|test)_\w+", k) and v is not None}
            weights[stage] = load_checkpoint(entry["checkpoint"])["state_dict"]
    if "eval" in results:
        exact["eval"] = {p: {k: e[k] for k in ("episodes", "successes", "failures")}
                         for p, e in results["eval"].items()}
    return exact, weights


def assert_same_outcome(got: tuple, want: tuple) -> None:
    """``got``'s sections equal ``want``'s (which may hold more stages)."""
    (exact, weights), (want_exact, want_weights) = got, want
    assert exact == {k: want_exact[k] for k in exact}
    for stage, state in weights.items():
        assert state.keys() == want_weights[stage].keys()
        for key, value in state.items():
            torch.testing.assert_close(value, want_weights[stage][key], msg=f"{stage} {key}")


# ---- four jobs at once, the reference


@pytest.fixture(scope="module")
def four_jobs(tmp_path_factory) -> dict[str, Any]:
    """Four jobs started at once on one ``data.root``; their pids, logs and results."""
    tmp = tmp_path_factory.mktemp("four_jobs")
    jobs = [start(tmp / "data", tmp / f"job{i}", STAGES) for i in range(JOBS)]
    for process, log in jobs:
        finish(process, log)
    return {
        "data": tmp / "data",
        "pids": [process.pid for process, _ in jobs],
        "logs": [log.read_text() for _, log in jobs],
        "results": [json.loads((tmp / f"job{i}" / "results.json").read_text())
                    for i in range(JOBS)],
        "outcomes": [outcome(tmp / f"job{i}") for i in range(JOBS)],
    }


def test_four_jobs_on_one_cache_compute_each_stage_once(four_jobs):
    results, pids, logs = four_jobs["results"], four_jobs["pids"], four_jobs["logs"]
    for stage in STAGES:
        if stage == "preprocess":  # one job per processed file; it may not be the same job
            for dataset in ("demos", "cae_trials"):
                computed = [i for i, r in enumerate(results)
                            if not r["preprocess"][dataset]["cached"]]
                assert len(computed) == 1, f"{dataset} processed by jobs {computed}"
            continue
        computed = [i for i, r in enumerate(results) if not r["stages"][stage]["cached"]]
        assert len(computed) == 1, f"stage {stage} computed by jobs {computed}"
    for stage in ("train_cae", "train_bc", "evaluate"):  # one artifact, none set aside
        folders = [p for p in (four_jobs["data"] / "cache" / "stages" / stage).iterdir()
                   if p.is_dir()]
        assert len(folders) == 1 and (folders[0] / "artifact.json").is_file(), folders
    # the others waited for the lock its holder's file named (the first stage: collect)
    collector = pids[next(i for i, r in enumerate(results)
                          if not r["stages"]["collect"]["cached"])]
    waits = [line for text in logs for line in text.splitlines()
             if "waiting for the lock" in line]
    assert any(f"held by pid {collector} on host" in line for line in waits), waits
    for section in ("cae", "bc"):  # one cache: the same artifacts, by key
        assert len({r[section]["key"] for r in results}) == 1
    first = four_jobs["outcomes"][0]
    for other in four_jobs["outcomes"][1:]:
        assert_same_outcome(other, first)
    assert first[0]["eval"].keys() == {"initial_pose", "unseen_objects", "pushes", "regrasp"}


# ---- killed and resumed


@pytest.mark.parametrize("subset", [
    pytest.param("quick", id=f"{len(QUICK)} kill points"),
    pytest.param("all", id=f"{len(KILL_POINTS)} kill points", marks=pytest.mark.slow),
])
def test_a_job_killed_at_each_point_resumes_to_the_uninterrupted_results(
    subset, four_jobs, tmp_path
):
    data = tmp_path / "data"
    stages, points = STAGES, KILL_POINTS
    if subset == "quick":
        stages, points = STAGES[:3], QUICK
        for folder in ("demos", "cae_trials"):
            shutil.copytree(four_jobs["data"] / folder, data / folder,
                            ignore=shutil.ignore_patterns("*.lock"))
    for i, point in enumerate(points):
        run_until(point, data, tmp_path / f"killed{i}", stages)
    process, log = start(data, tmp_path / "resumed", stages)
    finish(process, log)
    assert_same_outcome(outcome(tmp_path / "resumed"), four_jobs["outcomes"][0])
    partial = [p for p in data.rglob("*") if TEMP_MARK in p.name]
    assert not partial, f"partial files of killed writers left behind: {partial}"
