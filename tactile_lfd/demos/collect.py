"""Collection: grasp demonstrations and CAE trials recorded in simulation, resumably.

``collect(cfg)`` records ``data.num_demos`` demonstrations of ``cfg.demonstrator`` on the
configured task (``demo_0000.h5``, ...) and ``data.num_cae_trials`` trials of
``collect.explorer`` on random catalogue objects (``cae_0000.h5``, ...), one HDF5 file per
episode through :class:`~tactile_lfd.data.recorder.EpisodeRecorder` (atomic files and
manifest), each kind into a folder named by the fingerprint of its settings
(:func:`dataset_dirs`): ``<data.demos_dir>/<key>/`` and ``<data.cae_trials_dir>/<key>/``.
Jobs of a multirun that differ in anything else (fusion, the BC ``seed``, ...) share the
folders; a lock per folder makes parallel jobs record each episode once.

Seeds: episode ``i`` of a kind, try ``a``, has the seed
``SeedSequence([data.seed, kind, i, a])``; it seeds the task (initial pose, pushes), the
demonstrator's variability and, for CAE trials, the object drawn. The first ``n`` episodes
do not depend on how many are asked for, so ``data.num_demos=10`` adds five to the default
five, and a job asking for fewer uses the first ones. ``data.num_heldout_demos`` more
(``demo_1000``, ...) validate and test the BC network (:func:`demo_indices`).

Resuming: an episode already in the folder's manifest is skipped if it was recorded with
the same settings (the fingerprint, stored in its ``extra``); one recorded with other
settings, or whose file is missing or unreadable, is recorded again. An interrupted
collection thus continues where it stopped (episode files are atomic: a partial one never
appears). A keyed folder left without an episode (a collection that failed before its
first, or ``data.num_cae_trials=0``) is removed. A try that runs past
``collect.wall_time_limit`` seconds of wall-clock time ends as a failed try, recorded with
``task_outcome: wall_time_limit``, and collection goes on.
"""

from __future__ import annotations

import logging
import time
from contextlib import ExitStack
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from omegaconf import DictConfig, OmegaConf

from tactile_lfd.data.dataset import Dataset, remove_if_empty
from tactile_lfd.data.episode import EpisodeError, EpisodeMeta
from tactile_lfd.data.episode_io import EpisodeFile
from tactile_lfd.data.frames import STATE, state_vector
from tactile_lfd.data.layout import (
    KIND_INDEX,
    PREFIX,
    SETTINGS_KEYS,
    dataset_dirs,
    demo_indices,
    fingerprint,
    training_demos,
)
from tactile_lfd.data.locks import locked
from tactile_lfd.data.preprocess import LABEL
from tactile_lfd.data.recorder import EpisodeRecorder
from tactile_lfd.demos.base import (
    PRIVILEGED,
    WALL_TIME_LIMIT,
    Demonstrator,
    WallTimeLimitError,
    rollout,
)
from tactile_lfd.demos.factory import build_demonstrator, control_dt
from tactile_lfd.sim import OBJECTS, make_env
from tactile_lfd.workers import progress_bar, run_in_workers

log = logging.getLogger(__name__)

@dataclass(frozen=True)
class EpisodeJob:
    """One episode to record.

    Attributes:
        kind: ``demo`` or ``cae_trial``.
        index: Its index among episodes of its kind.
        root: The dataset folder.
        fingerprint: The settings' fingerprint (module docstring).
    """

    kind: str
    index: int
    root: str
    fingerprint: str

    @property
    def name(self) -> str:
        """The episode's name (and file stem), e.g. ``demo_0003``."""
        return f"{PREFIX[self.kind]}_{self.index:04d}"


def episode_seed(base: int, kind: str, index: int, attempt: int = 0) -> int:
    """The seed of try ``attempt`` of episode ``index`` of ``kind`` (module docstring)."""
    sequence = np.random.SeedSequence([base, KIND_INDEX[kind], index, attempt])
    return int(sequence.generate_state(1)[0])


def record_episode(cfg: DictConfig, job: EpisodeJob) -> dict[str, Any]:
    """Record one episode (every try of a demo until one succeeds) into its dataset.

    Args:
        cfg: The composed config.
        job: What to record.

    Returns:
        ``name``, ``kind``, ``outcome`` (the task's), ``success`` and ``attempts``.
    """
    dataset = Dataset(job.root, create=True)
    tries = cfg.collect.demo_attempts if job.kind == "demo" else 1
    for attempt in range(tries):
        seed = episode_seed(cfg.data.seed, job.kind, job.index, attempt)
        outcome = _record_try(cfg, job, dataset, seed, attempt, keep=attempt == tries - 1)
        if outcome == "success" or job.kind != "demo":
            break
    return {
        "name": job.name,
        "kind": job.kind,
        "outcome": outcome,
        "success": outcome == "success",
        "attempts": attempt + 1,
    }


def _record_try(
    cfg: DictConfig, job: EpisodeJob, dataset: Dataset, seed: int, attempt: int, keep: bool
) -> str:
    """One try: run and record; commit it if it succeeded, is a CAE trial, or ``keep``."""
    rng = np.random.default_rng(seed)
    episode_cfg = OmegaConf.merge(cfg, {"seed": seed})
    if job.kind == "demo":
        node, overrides = cfg.demonstrator, {}
        obj = str(cfg.task.object.name)
    else:
        node = cfg.collect.explorer
        obj = str(rng.choice(list(cfg.collect.cae_objects) or list(OBJECTS)))
        overrides = {"object": obj, "time_limit": cfg.collect.cae_trial_time}
    env = make_env(episode_cfg, **overrides)
    demonstrator = build_demonstrator(node, cfg)
    meta = EpisodeMeta(
        name=job.name,
        kind=job.kind,
        source="sim",
        seed=seed,
        object=obj,
        demonstrator=demonstrator.name,
        config={k: OmegaConf.to_container(episode_cfg[k], resolve=True) for k in SETTINGS_KEYS},
        extra={"fingerprint": job.fingerprint, "attempt": attempt},
    )
    sensors = {f"tactile_{side}": sensor.cfg for side, sensor in env.task.sensors.items()}
    with EpisodeRecorder(
        dataset,
        meta,
        control_dt(cfg),
        cfg.data.compression,
        sensors=sensors if cfg.data.frames == STATE else None,
    ) as recorder:
        outcome = record_rollout(cfg, env, demonstrator, recorder, seed)
        if outcome == WALL_TIME_LIMIT:
            log.warning("%s, try %d: ran past collect.wall_time_limit", job.name, attempt)
        if job.kind == "cae_trial":
            recorder.finish(outcome="unknown", task_outcome=outcome)
        elif outcome == "success" or keep:
            recorder.finish(
                outcome="success" if outcome == "success" else "failure", task_outcome=outcome
            )
    return outcome


def record_rollout(
    cfg: DictConfig, env: Any, demonstrator: Demonstrator, recorder: EpisodeRecorder, seed: int
) -> str:
    """Run one episode of ``env`` with ``demonstrator``, adding every step to ``recorder``.

    Each step's observation (the privileged keys only with ``collect.record_privileged``)
    and the action executed go to the recorder, and, when the demonstrator has a ``label``
    (the command it meant: DART's noise-free command, or a shadowing expert's), that label
    as the :data:`~tactile_lfd.data.preprocess.LABEL` stream; for the tactile streams the
    recorder stores as states (its ``sensors``), the sensors' taxel states. The recorder is
    not finished.

    Returns:
        The task's outcome, or ``wall_time_limit`` past ``collect.wall_time_limit``.
    """
    hidden = () if cfg.collect.record_privileged else PRIVILEGED

    def record(time_step: Any, action: np.ndarray | None) -> None:
        observation = {k: v for k, v in time_step.observation.items() if k not in hidden}
        label = getattr(demonstrator, "label", None)
        if action is not None and label is not None:
            observation[LABEL] = label
        states = None
        if recorder.sensors:
            taxels = env.task.last_taxels  # those the observation's frames were rendered from
            states = {f"tactile_{side}": state_vector(s) for side, s in taxels.items()}
        recorder.add(observation, action, states=states)

    try:
        rollout(env, demonstrator, seed=seed, on_step=record,
                wall_time_limit=cfg.collect.wall_time_limit)
    except WallTimeLimitError:
        return WALL_TIME_LIMIT
    return env.task.outcome.value


def _recorded_with(dataset: Dataset, name: str, expected: str) -> bool:
    """Whether episode ``name`` is in the manifest, readable, with the ``expected`` fingerprint."""
    if name not in dataset.entries():
        return False
    try:
        with EpisodeFile(dataset.path(name)) as f:
            return f.meta.extra.get("fingerprint") == expected
    except EpisodeError as err:
        log.warning("recording again: %s", err)
        return False


def collect_training_demos(cfg: DictConfig) -> list[Path]:
    """:func:`training_demos`, recording first those missing (simulated data only).

    Records only the ``data.num_demos`` training demonstrations (no held-out demos, no CAE
    trials: the ``collect`` stage records those); already recorded ones are reused.
    """
    if cfg.data.source == "sim":
        demos_only = OmegaConf.merge(cfg, {"data": {"num_heldout_demos": 0, "num_cae_trials": 0}})
        collect(demos_only)
    return training_demos(cfg)


def plan(cfg: DictConfig, demos_dir: Path, cae_dir: Path) -> tuple[list[EpisodeJob], int]:
    """The episodes still to record, and how many are already there."""
    jobs, done = [], 0
    indices = demo_indices(cfg)
    for kind, root, wanted in (
        ("demo", demos_dir, indices["train"] + indices["heldout"]),
        ("cae_trial", cae_dir, range(cfg.data.num_cae_trials)),
    ):
        key = fingerprint(cfg, kind)
        dataset = Dataset(root, create=True)
        dataset.recover()
        for index in wanted:
            job = EpisodeJob(kind, index, str(root), key)
            if _recorded_with(dataset, job.name, key):
                done += 1
            else:
                jobs.append(job)
    return jobs, done


def collect(
    cfg: DictConfig, dst_dir: str | Path | None = None, max_new: int | None = None
) -> dict[str, Any]:
    """Record the missing demonstrations and CAE trials (module docstring).

    Args:
        cfg: The composed config.
        dst_dir: Folder for ``demos/`` and ``cae_trials/``; ``None``: the keyed folders of
            :func:`dataset_dirs`.
        max_new: Stop after recording this many episodes (``None``: all missing).

    Returns:
        ``demos``/``cae_trials`` (episodes on disk), ``recorded`` and ``skipped`` (this
        call), ``demo_successes``, ``demo_attempts`` and ``demo_success_rate`` (of the
        demos recorded now), ``seconds``, the two folders and ``cached`` (nothing to do).
    """
    start = time.perf_counter()
    if dst_dir is None:
        demos_dir, cae_dir = dataset_dirs(cfg)
    else:
        demos_dir, cae_dir = Path(dst_dir) / "demos", Path(dst_dir) / "cae_trials"
    with ExitStack() as locks:
        for folder in (demos_dir, cae_dir):
            locks.enter_context(locked(folder, cfg.data.lock_timeout))
        try:
            return _collect_into(cfg, demos_dir, cae_dir, max_new, start)
        finally:
            for folder in (demos_dir, cae_dir):
                if remove_if_empty(folder):
                    log.info("removed %s: it holds no episode", folder)


def _collect_into(
    cfg: DictConfig, demos_dir: Path, cae_dir: Path, max_new: int | None, start: float
) -> dict[str, Any]:
    """:func:`collect` once its folders are locked."""
    jobs, skipped = plan(cfg, demos_dir, cae_dir)
    jobs = jobs[:max_new] if max_new is not None else jobs
    results = []
    with progress_bar(cfg.collect.progress) as progress:
        bar = progress.add_task("collecting episodes", total=len(jobs))
        for result in run_in_workers(record_episode, jobs, cfg.collect.workers, context=cfg,
                                     what="episode"):
            results.append(result)
            progress.update(bar, advance=1, description=f"{result['name']}: {result['outcome']}")
    demos = [r for r in results if r["kind"] == "demo"]
    successes = sum(r["success"] for r in demos)
    return {
        "demos": len(Dataset(demos_dir).names()),
        "cae_trials": len(Dataset(cae_dir).names()),
        "recorded": len(results),
        "skipped": skipped,
        "demo_successes": successes,
        "demo_attempts": sum(r["attempts"] for r in demos),
        "demo_success_rate": successes / len(demos) if demos else None,
        "seconds": time.perf_counter() - start,
        "demos_dir": str(demos_dir),
        "cae_trials_dir": str(cae_dir),
        "cached": not results,
    }


def collect_stage(cfg: DictConfig, run_dir: Path) -> dict[str, Any]:
    """The ``collect`` stage: :func:`collect` into the ``data`` folders.

    With ``data.source=recorded`` nothing is collected (the folders hold imported episodes)
    and the stage reports ``cached``.
    """
    if cfg.data.source != "sim":
        return {"cached": True, "source": str(cfg.data.source)}
    return collect(cfg)
