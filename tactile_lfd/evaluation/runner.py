"""Closed-loop evaluation: every episode of the selected protocols, in worker processes.

``evaluate(cfg, policy_or_ckpt, run_dir)`` plans the episodes
(:func:`~tactile_lfd.evaluation.protocols.plan`), runs them in ``eval.workers`` processes
of a ``spawn``/``forkserver`` context (each builds its agent once, from the config and
picklable weights), shows a progress bar and returns the ``results.json`` entries
``eval.<protocol>``. Per-episode records go to ``<run_dir>/eval/episodes.json``, videos to
``<run_dir>/eval/videos/``.
"""

from __future__ import annotations

import json
import logging
import math
import os
from collections.abc import Iterator, Sequence
from pathlib import Path
from typing import Any

from omegaconf import DictConfig, OmegaConf

from tactile_lfd.demos.factory import control_dt
from tactile_lfd.evaluation.agents import AGENTS, Agent, expert_agent
from tactile_lfd.evaluation.episode import EpisodeRecord, failure_reason, run_episode
from tactile_lfd.evaluation.metrics import summarize
from tactile_lfd.evaluation.oracle import TOLERANCE_MM, ShadowedAgent, aggregate
from tactile_lfd.evaluation.protocols import EpisodeSpec, plan
from tactile_lfd.evaluation.schema import agent_kind
from tactile_lfd.models.factory import PolicyWeights, StageCheckpoints, portable_weights
from tactile_lfd.models.policy import Policy
from tactile_lfd.workers import available_cores, progress_bar, run_in_workers

log = logging.getLogger(__name__)

EpisodeRunner = tuple[DictConfig, Agent, Path]
"""What a process runs episodes with: its config, its agent, the run directory."""


def _episode_runner(
    context: tuple[DictConfig | dict[str, Any], PolicyWeights | None, str],
) -> EpisodeRunner:
    """A process's config, agent (built once) and run directory.

    The config is this process's own (one worker) or its resolved container (a pool's
    workers, which have no Hydra context to resolve it in).
    """
    cfg, weights, run_dir = context
    if not isinstance(cfg, DictConfig):
        cfg = OmegaConf.create(cfg)
    agent = AGENTS[agent_kind(cfg).value](cfg, weights)
    if cfg.eval.oracle:
        agent = ShadowedAgent(agent, expert_agent(cfg), control_dt(cfg))
    return cfg, agent, Path(run_dir)


def _run_spec(runner: EpisodeRunner, spec: EpisodeSpec) -> EpisodeRecord:
    cfg, agent, run_dir = runner
    return run_episode(cfg, spec, agent, run_dir)


def _lost(spec: EpisodeSpec, error: BaseException) -> EpisodeRecord:
    """The record of an episode whose worker died (a crash in native code)."""
    return EpisodeRecord(spec.protocol, spec.index, spec.seed, spec.group,
                         failure_reason(error), 0, 0.0, 0.0)


SECONDS_PER_WORKER = 120.0
"""Fewest simulated seconds of episodes per worker when ``eval.workers`` is ``null``.

Starting a spawned worker (imports, MuJoCo, torch) costs about 14 s on a loaded 2-core
machine, the steps of about 60 simulated seconds (~4 ms a 60 Hz step): two workers ran 12
two-second episodes slower than one. 120 s is 8 episodes of the default 15 s.
"""


def episode_workers(
    requested: int | None, episodes: int, seconds: float, key: str = "eval.workers"
) -> int:
    """How many processes run ``episodes`` episodes of ``seconds`` simulated seconds in all.

    ``requested`` (the config's ``key``) as given, but never more than the episodes;
    ``None``: every core, but at least :data:`SECONDS_PER_WORKER` each (a short evaluation
    runs in this process, without a pool). More workers than twice the cores are warned
    about, before any episode runs, and allowed: the episodes' results do not depend on the
    worker count (only the wall time does), and a shared machine's affinity may grow.
    """
    cores = available_cores()
    if requested is None:
        requested = min(cores, math.ceil(seconds / SECONDS_PER_WORKER))
    elif requested > 2 * cores:
        message = (
            f"{key}={requested} is more than twice the {cores} cores this process may "
            f"run on (os.cpu_count()={os.cpu_count()}): the workers will compete for "
            "them, and each holds its own torch and MuJoCo"
        )
        log.warning(message)
    return max(1, min(requested, episodes))


def episode_seconds(cfg: DictConfig) -> float:
    """An episode's simulated length at most: ``eval.time_limit``, else ``task.time_limit``."""
    return float(cfg.eval.time_limit if cfg.eval.time_limit is not None else cfg.task.time_limit)


def run_episodes(
    cfg: DictConfig, specs: Sequence[EpisodeSpec], weights: PolicyWeights | None, run_dir: Path
) -> Iterator[EpisodeRecord]:
    """Run ``specs`` in ``eval.workers`` processes; yield each record as it completes.

    Through :func:`tactile_lfd.workers.run_in_workers`, in :func:`episode_workers`
    processes: one worker runs the episodes in this process; each process builds its agent
    once, with ``eval.torch_threads``. An episode whose worker dies (which breaks the pool:
    every unfinished episode with it) is recorded as a failure with the pool's error as its
    reason.

    Raises:
        RuntimeError: If the pool breaks before any episode finished (it could not start
            its workers): nothing was measured, and nothing is recorded as a failure.
    """
    workers = episode_workers(cfg.eval.workers, len(specs), len(specs) * episode_seconds(cfg))
    portable, options = episode_pool(cfg, workers)
    yield from run_in_workers(
        _run_spec, specs, workers,
        context=(portable, weights, str(run_dir)),
        setup=_episode_runner,
        on_lost=_lost,
        what="episode",
        **options,
    )


def episode_pool(cfg: DictConfig, workers: int) -> tuple[DictConfig | dict[str, Any],
                                                          dict[str, Any]]:
    """How ``workers`` processes run episodes: the config they get, and the pool's options.

    The config is ``cfg`` itself for one worker (this process), else its resolved container
    (spawned workers have no Hydra context to resolve it in). The options are the
    evaluation's start method and torch threads (``run_in_workers``'s keywords).
    ``MUJOCO_GL`` defaults to ``egl`` here, for dm_control in the workers.
    """
    os.environ.setdefault("MUJOCO_GL", "egl")
    portable = cfg if workers == 1 else OmegaConf.to_container(cfg, resolve=True,
                                                               enum_to_str=True)
    start = str(getattr(cfg.eval.start_method, "value", cfg.eval.start_method))
    return portable, {"start_method": start, "torch_threads": cfg.eval.torch_threads}


def evaluate_records(
    cfg: DictConfig, policy_or_ckpt: Policy | PolicyWeights | None, run_dir: str | Path
) -> list[EpisodeRecord]:
    """Run every episode of ``eval.protocols`` with ``eval.agent`` in closed loop.

    Args:
        cfg: The composed config (``eval``, ``task``, ``tactile``, ``robot``,
            ``preprocess``, the model groups, ``demonstrator``).
        policy_or_ckpt: The learned policy: a :class:`Policy`, its state dict, a file
            :meth:`~tactile_lfd.models.policy.Policy.save` wrote, or
            :class:`~tactile_lfd.models.factory.StageCheckpoints`; ignored (may be
            ``None``) for the other agents (``expert``, ``replay``, ``mean_replay``).
        run_dir: The run directory (``eval/episodes.json``, ``eval/videos/``).

    Returns:
        The episodes' records, protocol by protocol, in index order.

    Raises:
        ValueError: For ``eval.agent=policy`` without a policy, or an invalid ``eval`` node.
        FileNotFoundError: For ``eval.agent=replay``/``mean_replay`` when the training
            demonstrations are not recorded.
    """
    kind = agent_kind(cfg)
    agent = kind.value
    if kind.learned and policy_or_ckpt is None:
        raise ValueError("eval.agent=policy needs the policy (weights or checkpoints)")
    weights = portable_weights(policy_or_ckpt) if kind.learned else None
    AGENTS[agent](cfg, weights)  # fail here, clearly, on weights that do not fit
    run_dir = Path(run_dir)
    specs = plan(cfg)
    records: list[EpisodeRecord] = []
    protocols = list(dict.fromkeys(spec.protocol for spec in specs))
    with progress_bar(cfg.eval.progress) as progress:
        bars = {
            p: progress.add_task(f"eval {p}", total=sum(s.protocol == p for s in specs))
            for p in protocols
        }
        for record in run_episodes(cfg, specs, weights, run_dir):
            records.append(record)
            progress.advance(bars[record.protocol])
            if not record.success:
                log.info("eval %s #%d: %s", record.protocol, record.index, record.outcome)
    records.sort(key=lambda r: (protocols.index(r.protocol), r.index))
    _write_records(records, run_dir / "eval" / "episodes.json")
    return records


def evaluate(
    cfg: DictConfig, policy_or_ckpt: Policy | PolicyWeights | None, run_dir: str | Path
) -> dict[str, dict[str, Any]]:
    """Evaluate ``eval.agent`` in closed loop on ``eval.protocols``.

    Args:
        cfg: As for :func:`evaluate_records`.
        policy_or_ckpt: As for :func:`evaluate_records`.
        run_dir: The run directory.

    Returns:
        ``{protocol: entry}``, each entry as :func:`~tactile_lfd.evaluation.metrics.summarize`
        gives it (``episodes``, ``successes``, ``success_rate``, ``ci95``, ``failures``,
        ``groups``, ``videos``), plus ``agent``.

    Raises:
        ValueError: As :func:`evaluate_records`.
        FileNotFoundError: As :func:`evaluate_records`.
    """
    records = evaluate_records(cfg, policy_or_ckpt, run_dir)
    protocols = list(dict.fromkeys(r.protocol for r in records))
    agent = agent_kind(cfg).value
    out = {p: {**summarize([r for r in records if r.protocol == p]), "agent": agent}
           for p in protocols}
    if cfg.eval.oracle:
        for p in protocols:
            shadowed = [r.oracle for r in records if r.protocol == p and r.oracle]
            out[p]["oracle"] = aggregate(shadowed, TOLERANCE_MM)
    return out


def evaluate_stage(
    cfg: DictConfig, run_dir: Path, results: dict[str, Any]
) -> dict[str, dict[str, Any]]:
    """The pipeline's ``evaluate`` stage: :func:`evaluate` this run's trained policy.

    The policy is the one of the run's ``train_cae`` and ``train_bc`` stages, named by
    ``results`` (``cae.checkpoint``, ``bc.checkpoint``); the other agents need none (the
    replays need the training demonstrations recorded: the pipeline's stage records them).

    Raises:
        FileNotFoundError: For ``eval.agent=policy`` when the run has no trained policy.
    """
    checkpoints = None
    if agent_kind(cfg).learned:
        checkpoints = run_checkpoints(results, "or evaluate the expert (eval.agent=expert)")
    return evaluate(cfg, checkpoints, run_dir)


def policy_results(results: dict[str, Any]) -> dict[str, Any]:
    """The results of the stage that trained this run's policy last.

    The ``dagger`` stage's when it trained one (``dagger.rounds`` > 0), else ``train_bc``'s
    (``bc``); ``{}`` if neither ran.
    """
    dagger = results.get("dagger") or {}
    return dagger if dagger.get("checkpoint") else results.get("bc") or {}


def run_checkpoints(results: dict[str, Any], alternative: str = "") -> StageCheckpoints:
    """The trained policy of this run: ``cae.checkpoint`` and :func:`policy_results`'.

    Raises:
        FileNotFoundError: If the run has no trained policy (the message says what to run,
            then ``alternative``).
    """
    paths = [(results.get("cae") or {}).get("checkpoint"),
             policy_results(results).get("checkpoint")]
    if not all(paths):
        raise FileNotFoundError(
            "this run has no cae.checkpoint and bc.checkpoint: run the train_cae and "
            f"train_bc stages in the same job {alternative}".rstrip()
        )
    return StageCheckpoints(*paths)


def _write_records(records: Sequence[EpisodeRecord], path: Path) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps([r.to_dict() for r in records], indent=1))
