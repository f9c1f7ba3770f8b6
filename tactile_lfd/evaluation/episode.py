"""One evaluation episode, run to its end whatever happens inside it."""

from __future__ import annotations

import time
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

import dm_env
import numpy as np
from omegaconf import DictConfig

from tactile_lfd.demos.base import WALL_TIME_LIMIT, WallTimeLimitError, rollout
from tactile_lfd.demos.factory import control_dt
from tactile_lfd.evaluation.agents import Agent
from tactile_lfd.evaluation.oracle import ShadowedAgent
from tactile_lfd.evaluation.protocols import EpisodeSpec
from tactile_lfd.evaluation.video import EpisodeVideo
from tactile_lfd.sim import Outcome, load


@dataclass(frozen=True)
class EpisodeRecord:
    """How an episode went.

    Attributes:
        protocol: Its protocol.
        index: Its index within the protocol.
        seed: Its seed.
        group: Its object or push direction, if the protocol groups episodes.
        outcome: The task's outcome (``success``, ``dropped``, ``out_of_workspace``,
            ``timeout``, ``physics_diverged``; ``joint_limit``, ``singularity`` with
            ``robot=panda``), ``wall_time_limit`` if it ran past
            ``eval.wall_time_limit`` or, if something raised,
            ``"<ExceptionClass>: <message>"``.
        steps: Control steps taken.
        sim_time: Simulated seconds.
        seconds: Wall-clock seconds.
        video: The video's path relative to the run directory, if one was written.
        video_error: Why the video stopped early, if it did.
        oracle: With ``eval.oracle``, the expert shadow's summary of the episode
            (:func:`~tactile_lfd.evaluation.oracle.summarize_trace`).
    """

    protocol: str
    index: int
    seed: int
    group: str | None
    outcome: str
    steps: int
    sim_time: float
    seconds: float
    video: str | None = None
    video_error: str | None = None
    oracle: dict[str, Any] | None = None

    @property
    def success(self) -> bool:
        """Whether the task ended in success."""
        return self.outcome == Outcome.SUCCESS.value

    def to_dict(self) -> dict[str, Any]:
        """The record as JSON-ready fields."""
        return asdict(self)


def failure_reason(error: BaseException) -> str:
    """An exception as a failure reason: ``"<ExceptionClass>: <message>"`` (300 chars)."""
    return f"{type(error).__name__}: {error}"[:300]


def video_path(spec: EpisodeSpec) -> Path:
    """Where an episode's video goes, relative to the run directory."""
    return Path("eval") / "videos" / f"{spec.protocol}_{spec.index:03d}.mp4"


def run_episode(cfg: DictConfig, spec: EpisodeSpec, agent: Agent, run_dir: Path) -> EpisodeRecord:
    """Run ``spec`` with ``agent``; an exception ends the episode as a failure, never raises.

    So does running past ``eval.wall_time_limit`` (outcome ``wall_time_limit``).

    Args:
        cfg: The composed config (``tactile``, ``robot``, ``eval.video``).
        spec: The episode.
        agent: Who acts; given the episode's index, then reset with its seed.
        run_dir: The run directory (videos go to :func:`video_path` under it).

    Returns:
        The record.
    """
    start = time.perf_counter()
    steps, sim_time = 0, 0.0
    video = None
    if spec.video:
        v = cfg.eval.video
        fps = 1.0 / (control_dt(cfg) * v.stride)
        video = EpisodeVideo(run_dir / video_path(spec), fps, v.width, v.height, v.stride)
    try:
        env = load(spec.task, seed=spec.seed, tactile=cfg.tactile, robot=cfg.robot,
                   **spec.settings)

        def on_step(time_step: dm_env.TimeStep, action: np.ndarray | None) -> None:
            nonlocal steps, sim_time
            steps += action is not None
            sim_time = float(env.physics.data.time)
            if video is not None:
                video.add(env.physics, time_step.observation)

        agent.start_episode(spec.index)
        rollout(env, agent, seed=spec.seed, on_step=on_step,
                wall_time_limit=cfg.eval.wall_time_limit)
        outcome = env.task.outcome.value
    except WallTimeLimitError:
        outcome = WALL_TIME_LIMIT
    except Exception as error:  # the evaluation goes on; the reason is the record's
        outcome = failure_reason(error)
    written = video.close() if video is not None else None
    return EpisodeRecord(
        protocol=spec.protocol,
        index=spec.index,
        seed=spec.seed,
        group=spec.group,
        outcome=outcome,
        steps=steps,
        sim_time=sim_time,
        seconds=time.perf_counter() - start,
        video=str(written.relative_to(run_dir)) if written is not None else None,
        video_error=video.error if video is not None else None,
        oracle=agent.summary() if isinstance(agent, ShadowedAgent) and agent.trace else None,
    )
