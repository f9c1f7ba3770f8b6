"""Policy roll-outs labelled by the shadowing expert, recorded as training episodes (DAgger).

Episode ``j`` of round ``r`` (``dagger_<r>_<jjjj>``, of kind ``demo``) is a roll-out of the
policy on the training task (``cfg.task``, the demonstrations' task) from the seed
``SeedSequence([data.seed, DAGGER_DOMAIN, r, j])``, disjoint from the collection's (second
word 0 or 1) and the evaluation's (:data:`~tactile_lfd.evaluation.seeds.EVAL_DOMAIN`). The
policy acts; the scripted expert, wrapped with it in a
:class:`~tactile_lfd.evaluation.oracle.ShadowedAgent`, sees the same observations (and the
scene once, at the reset, as when it demonstrates), and the command it means at every
step is recorded as the episode's :data:`~tactile_lfd.data.preprocess.LABEL` stream, which
preprocessing takes as the training target; with ``dagger.anchored`` (the default) the
expert first takes the policy's last command as its own, so each label is the correction
it would make from where the policy put the tips. Every roll-out is kept, whatever its outcome:
a failed one holds the corrections most needed. Episodes already in the folder are not
recorded again (an interrupted round resumes).
"""

from __future__ import annotations

import zlib
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from omegaconf import DictConfig, OmegaConf

from tactile_lfd.data.dataset import Dataset
from tactile_lfd.data.episode import EpisodeMeta
from tactile_lfd.data.episode_io import EpisodeFile
from tactile_lfd.data.layout import SETTINGS_KEYS
from tactile_lfd.data.preprocess import LABEL
from tactile_lfd.data.recorder import EpisodeRecorder
from tactile_lfd.demos.collect import record_rollout
from tactile_lfd.demos.factory import control_dt
from tactile_lfd.evaluation.agents import expert_agent, policy_agent
from tactile_lfd.evaluation.oracle import ShadowedAgent
from tactile_lfd.evaluation.runner import episode_pool, episode_workers
from tactile_lfd.models.factory import PolicyWeights
from tactile_lfd.sim import make_env
from tactile_lfd.workers import progress_bar, run_in_workers

DAGGER_DOMAIN = zlib.crc32(b"tactile_lfd.dagger")
"""DAgger's tag in the seed sequence (collection kinds are 0 and 1)."""
DEMONSTRATOR = "dagger:policy+scripted"
"""The ``demonstrator`` of a relabelled episode's metadata: who acted, who labelled."""


@dataclass(frozen=True)
class RelabelJob:
    """One roll-out to record.

    Attributes:
        round: Its DAgger round (from 1).
        index: Its index within the round.
        root: The dataset folder.
    """

    round: int
    index: int
    root: str

    @property
    def name(self) -> str:
        """The episode's name, e.g. ``dagger_1_0003``."""
        return episode_name(self.round, self.index)


def episode_name(round_: int, index: int) -> str:
    """The name of episode ``index`` of round ``round_``."""
    return f"dagger_{round_}_{index:04d}"


def relabel_seed(base: int, round_: int, index: int) -> int:
    """The seed of episode ``index`` of round ``round_`` (module docstring), a uint32."""
    return int(np.random.SeedSequence([base, DAGGER_DOMAIN, round_, index]).generate_state(1)[0])


def _relabeller(context: tuple[DictConfig | dict[str, Any], PolicyWeights]) -> tuple[
    DictConfig, ShadowedAgent
]:
    """A process's config and its policy shadowed by the expert (built once)."""
    cfg, weights = context
    if not isinstance(cfg, DictConfig):
        cfg = OmegaConf.create(cfg)
    agent = ShadowedAgent(policy_agent(cfg, weights), expert_agent(cfg), control_dt(cfg),
                          anchored=cfg.dagger.anchored)
    return cfg, agent


def _record(state: tuple[DictConfig, ShadowedAgent], job: RelabelJob) -> dict[str, Any]:
    """Roll the policy out once, the expert's commands as labels, into ``job.root``."""
    cfg, agent = state
    seed = relabel_seed(cfg.data.seed, job.round, job.index)
    episode_cfg = OmegaConf.merge(cfg, {"seed": seed})
    meta = EpisodeMeta(
        name=job.name,
        kind="demo",
        source="sim",
        seed=seed,
        object=str(cfg.task.object.name),
        demonstrator=DEMONSTRATOR,
        config={k: OmegaConf.to_container(episode_cfg[k], resolve=True) for k in SETTINGS_KEYS},
        extra={"dagger_round": job.round},
    )
    dataset = Dataset(job.root, create=True)
    with EpisodeRecorder(dataset, meta, control_dt(cfg), cfg.data.compression) as recorder:
        outcome = record_rollout(cfg, make_env(episode_cfg), agent, recorder, seed)
        path = recorder.finish(outcome="success" if outcome == "success" else "failure",
                               task_outcome=outcome)
    return _summary(path)


def _summary(path: Path) -> dict[str, Any]:
    """A recorded roll-out's ``name``, ``outcome`` (the task's) and ``labels`` (its steps)."""
    with EpisodeFile(path) as episode:
        meta, labels = episode.meta, len(episode.time(LABEL))
    return {"name": meta.name, "outcome": meta.extra.get("task_outcome"), "labels": labels}


def record_round(
    cfg: DictConfig, round_: int, weights: PolicyWeights, root: str | Path
) -> list[dict[str, Any]]:
    """Record round ``round_``'s ``dagger.episodes`` roll-outs of the policy ``weights``.

    In ``dagger.workers`` processes (``null``: as ``eval.workers=null``), with the
    evaluation's start method and torch threads; those already in ``root`` are kept.

    Returns:
        Per episode, in index order: ``name``, ``outcome``, ``labels``.
    """
    dataset = Dataset(root, create=True)
    dataset.recover()
    jobs = [RelabelJob(round_, j, str(root)) for j in range(cfg.dagger.episodes)]
    done = {job.name: _summary(dataset.path(job.name))
            for job in jobs if job.name in dataset.entries()}
    todo = [job for job in jobs if job.name not in done]
    seconds = len(todo) * float(cfg.task.time_limit)
    workers = episode_workers(cfg.dagger.workers, len(todo), seconds, "dagger.workers")
    portable, options = episode_pool(cfg, workers)
    with progress_bar(cfg.eval.progress) as progress:
        bar = progress.add_task(f"dagger round {round_}", total=len(todo))
        for summary in run_in_workers(_record, todo, workers, context=(portable, weights),
                                      setup=_relabeller, what="episode", **options):
            done[summary["name"]] = summary
            progress.update(bar, advance=1,
                            description=f"dagger round {round_}: {summary['outcome']}")
    return [done[job.name] for job in jobs]
