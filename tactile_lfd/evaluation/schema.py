"""Typed schema of the ``eval`` config group (values in ``conf/eval/*.yaml``).

Defaults live here (``conf/eval/default.yaml`` names the schema). ``agent``, ``protocols``,
``start_method`` and ``pushes.directions`` are enums, so ``eval.agent=polcy`` or
``eval.protocols=[initial_pose,pushs]`` fail at compose time, naming the valid values.
Units: metres, degrees where a name says ``_deg``, newtons, seconds.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from enum import Enum
from typing import Any

from hydra.core.config_store import ConfigStore

from tactile_lfd.sim.objects import UNSEEN_OBJECTS
from tactile_lfd.sim.schema import InitialPoseConfig, PushDirection


class AgentKind(str, Enum):
    """Who drives the robot (:data:`tactile_lfd.evaluation.agents.AGENTS`).

    ``policy``: the learned policy; ``expert``: the scripted demonstrator (the ceiling);
    ``replay``: the training demonstrations' command streams played open loop, episode ``i``
    plays demo ``i % data.num_demos``; ``mean_replay``: their mean command trajectory, open
    loop. The two replays use no observation: the blind floor.
    """

    policy = "policy"
    expert = "expert"
    replay = "replay"
    mean_replay = "mean_replay"

    @property
    def learned(self) -> bool:
        """Whether it is the learned policy (what the training stages build)."""
        return self is AgentKind.policy

    @property
    def replays_demos(self) -> bool:
        """Whether it plays the training demonstrations (they must be collected first)."""
        return self in (AgentKind.replay, AgentKind.mean_replay)


def agent_kind(cfg: Any) -> AgentKind:
    """``cfg.eval.agent`` as an :class:`AgentKind` (from a typed config or a plain one)."""
    return AgentKind(str(getattr(cfg.eval.agent, "value", cfg.eval.agent)))


class StartMethod(str, Enum):
    """How worker processes start (never ``fork``: torch threads and GL state)."""

    spawn = "spawn"
    forkserver = "forkserver"


class ProtocolName(str, Enum):
    """The paper's validation trials (IV-C), see :mod:`tactile_lfd.evaluation.protocols`."""

    initial_pose = "initial_pose"
    unseen_objects = "unseen_objects"
    pushes = "pushes"
    regrasp = "regrasp"


@dataclass
class PushTrialConfig:
    """The ``pushes`` protocol: episode ``i`` is pushed from ``directions[i % len]``.

    Each episode gets ``count`` pushes from its direction, forces uniform in ``force``
    (``[low, high]`` N) and onsets uniform in ``onset`` (``[low, high]`` s after the grasp),
    drawn from the episode's seed.
    """

    directions: list[PushDirection] = field(default_factory=lambda: list(PushDirection))
    count: int = 1
    force: list[float] = field(default_factory=lambda: [0.2, 0.5])
    onset: list[float] = field(default_factory=lambda: [0.5, 2.5])
    duration: float = 0.15


@dataclass
class VideoConfig:
    """Videos of the first ``per_protocol`` episodes of each protocol.

    A frame is the scene camera (``width`` x ``height``) beside both raw tactile frames,
    taken every ``stride`` control steps (2: 30 fps); the video plays in real time.
    """

    per_protocol: int = 2
    width: int = 320
    height: int = 240
    stride: int = 2


@dataclass
class EvalConfig:
    """Closed-loop evaluation (``tactile_lfd.evaluation.evaluate``).

    Attributes:
        agent: ``policy`` (needs weights), ``expert`` (``cfg.demonstrator``), or the blind
            floor: ``replay`` / ``mean_replay`` (the first ``data.num_demos``
            demonstrations, open loop; :class:`AgentKind`).
        protocols: The protocols to run, in order.
        episodes: Episodes per protocol.
        seed: Base of the episodes' seeds (:mod:`tactile_lfd.evaluation.seeds`), disjoint
            from the collection's; the same for every job of a sweep by default, so variants
            meet the same episodes.
        workers: Worker processes; ``null``: every core of this process's affinity, with at
            least 120 simulated seconds of episodes each (their time limits: a worker costs
            about 14 s to start), so a short evaluation runs in this process. More than twice
            the cores is warned about (the results do not depend on it).
        start_method: ``spawn`` or ``forkserver``.
        torch_threads: Torch threads per worker.
        keep_latents: The policy reuses the latents of a tactile image equal to its sensor's
            image of the step before (about half the images of an episode) instead of
            encoding it again: the same actions, bit for bit
            (:class:`~tactile_lfd.models.policy.Policy`); ``false`` encodes every image (to
            measure what it saves, ``benchmarks/bench_eval.py``).
        time_limit: Episode length, s; ``null``: the protocol's task's own (15 s, re-grasp
            20 s).
        wall_time_limit: Wall-clock seconds one episode may run (checked between control
            steps); one that runs longer ends as a failure, outcome ``wall_time_limit``,
            and the evaluation goes on; ``null``: no limit.
        initial_pose: Randomisation of the object's initial pose (every protocol): the
            paper's range, +-2 cm and +-20 deg about the nominal pose.
        objects: The ``unseen_objects`` protocol's catalogue names, cycled over episodes.
        pushes: The ``pushes`` protocol.
        video: Episode videos.
        oracle: Shadow the acting agent with the scripted expert and record, per phase,
            where their commands part (:mod:`tactile_lfd.evaluation.oracle`; the
            episodes are unchanged): ``results.json``'s ``eval.<protocol>.oracle``.
        progress: Show a progress bar.
    """

    agent: AgentKind = AgentKind.policy
    protocols: list[ProtocolName] = field(default_factory=lambda: list(ProtocolName))
    episodes: int = 50
    seed: int = 0
    workers: int | None = None
    start_method: StartMethod = StartMethod.spawn
    torch_threads: int = 1
    keep_latents: bool = True
    time_limit: float | None = None
    wall_time_limit: float | None = 600.0
    initial_pose: InitialPoseConfig = field(default_factory=InitialPoseConfig)
    objects: list[str] = field(default_factory=lambda: list(UNSEEN_OBJECTS))
    pushes: PushTrialConfig = field(default_factory=PushTrialConfig)
    video: VideoConfig = field(default_factory=VideoConfig)
    oracle: bool = False
    progress: bool = True


@dataclass
class DaggerConfig:
    """The ``dagger`` stage: interactive correction by the scripted expert (beyond the paper).

    Each round rolls the current policy out on the training task while the scripted
    expert, shadowing it (:class:`~tactile_lfd.evaluation.oracle.ShadowedAgent`), labels
    every visited state with its own command; the BC network is then trained again, from
    scratch, on the demonstrations and every relabelled episode so far
    (:mod:`tactile_lfd.study.dagger`).

    Attributes:
        rounds: Rounds of roll-out, relabelling and retraining; 0 (the default): none, the
            paper's network is evaluated (the stage is skipped).
        episodes: Policy roll-outs per round, on ``task`` (seeds disjoint from the
            collection's and the evaluation's).
        max_epochs: BC epochs of each retraining; ``null``: ``policy.max_epochs`` scaled by
            demos / (demos + relabelled episodes), as many gradient steps as the paper's
            training (at least one epoch).
        workers: Processes for the roll-outs; ``null``: as ``eval.workers=null``.
        anchored: The expert takes the policy's last command as its own before each label
            (the correction from where the policy is); ``false``: it integrates its own
            commands, as the ``eval.oracle`` diagnosis does (its closing, for one, then runs
            at its own pace, and its labels lag or lead the policy's tips).
    """

    rounds: int = 0
    episodes: int = 10
    max_epochs: int | None = None
    workers: int | None = None
    anchored: bool = True


def register_eval_configs(cs: ConfigStore) -> None:
    """Store the ``eval`` group's schema in ``cs``."""
    cs.store(group="eval", name="eval_schema", node=EvalConfig)
