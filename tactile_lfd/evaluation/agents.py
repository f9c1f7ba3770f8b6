"""What drives the robot in an evaluation episode: the learned policy, the expert, a replay.

An :class:`Agent` learns the episode's index within its protocol in
:meth:`Agent.start_episode`, gets the episode's first observation in :meth:`Agent.reset`
(privileged keys included, as :func:`tactile_lfd.demos.base.rollout` gives them: the expert
looks at the scene once) and every control step's observation without privileged keys in
:meth:`Agent.act`. Calling an agent is :meth:`Agent.act`, so an agent is also a
:class:`~tactile_lfd.demos.base.Demonstrator` and ``rollout`` drives it.

The blind floor (:class:`OpenLoopAgent`) uses no observation at all: ``replay`` plays the
recorded command stream of training demonstration ``i % data.num_demos`` in episode ``i``,
``mean_replay`` the demonstrations' mean command trajectory
(:func:`~tactile_lfd.demos.replay.mean_trajectory`).
"""

from __future__ import annotations

import abc
from collections.abc import Sequence
from typing import Any

import numpy as np
from omegaconf import DictConfig

from tactile_lfd.data.layout import training_demos
from tactile_lfd.demos.base import Demonstrator, Observation
from tactile_lfd.demos.factory import build_demonstrator, control_dt
from tactile_lfd.demos.replay import ReplayDemonstrator, mean_trajectory
from tactile_lfd.evaluation.schema import agent_kind
from tactile_lfd.models.factory import PolicyWeights, build_policy
from tactile_lfd.models.policy import Policy
from tactile_lfd.tactile.features import TactileFeatures


class Agent(abc.ABC):
    """Maps observations to ``(12,)`` absolute pose commands ``[p_l, r_l, p_r, r_r]``."""

    name: str

    def start_episode(self, index: int) -> None:  # noqa: B027 (a hook: most agents need none)
        """Called before each episode with its index within its protocol (here: nothing)."""

    @abc.abstractmethod
    def reset(self, observation: Observation, seed: int) -> None:
        """Start an episode from its first observation; ``seed`` seeds any randomness."""

    @abc.abstractmethod
    def act(self, observation: Observation) -> np.ndarray:
        """The next command, ``(12,)``, for one control step's observation."""

    def __call__(self, observation: Observation) -> np.ndarray:
        """:meth:`act` (the demonstrators' calling convention)."""
        return self.act(observation)


class PolicyAgent(Agent):
    """The learned policy behind the training's own tactile preprocessing.

    Each step's raw frames ``tactile_left``/``tactile_right`` ``(H, W, 3)`` uint8 become
    binary images ``(2, S, S)`` and SSIM ``(2,)`` against the episode's first frames
    (:class:`~tactile_lfd.tactile.features.TactileFeatures`), which the policy maps,
    with ``proprio`` ``(12,)``, to the action.

    Args:
        policy: The policy.
        features: The preprocessing of ``cfg.preprocess``.
    """

    name = "policy"

    def __init__(self, policy: Policy, features: TactileFeatures) -> None:
        self.policy, self.features = policy, features

    def reset(self, observation: Observation, seed: int) -> None:
        """Forget the last episode's SSIM references and tactile state."""
        self.features.reset()
        self.policy.reset()

    def act(self, observation: Observation) -> np.ndarray:
        """Preprocess the frames, encode, fuse with ``proprio``, decode the action."""
        images, ssim = self.features(observation["tactile_left"], observation["tactile_right"])
        return self.policy.act(images[0], images[1], ssim, observation["proprio"])


class ExpertAgent(Agent):
    """A demonstrator (the scripted expert by default) evaluated as the policies are.

    Args:
        demonstrator: Built from a ``demonstrator`` config node.
    """

    def __init__(self, demonstrator: Demonstrator) -> None:
        self.demonstrator = demonstrator
        self.name = f"expert:{demonstrator.name}"

    def reset(self, observation: Observation, seed: int) -> None:
        """Start the demonstrator, its variability drawn from ``seed``."""
        self.demonstrator.reset(observation, seed)

    def act(self, observation: Observation) -> np.ndarray:
        """The demonstrator's command."""
        return self.demonstrator(observation)


class OpenLoopAgent(Agent):
    """Blind: plays command trajectories open loop, observing nothing.

    Episode ``i`` (of any protocol) plays ``players[i % len(players)]`` from its start, so
    an episode's commands depend on its index only, not on the worker that runs it.

    Args:
        name: The agent's name (``replay``, ``mean_replay``).
        players: The trajectories' replays, at least one.
    """

    def __init__(self, name: str, players: Sequence[ReplayDemonstrator]) -> None:
        if not players:
            raise ValueError(f"eval.agent={name} needs at least one trajectory to play")
        self.name, self.players = name, list(players)
        self.player = self.players[0]

    def start_episode(self, index: int) -> None:
        """Pick trajectory ``index % len(players)``."""
        self.player = self.players[index % len(self.players)]

    def reset(self, observation: Observation, seed: int) -> None:
        """Rewind the trajectory (``seed`` is unused: a replay is exact)."""
        self.player.reset(observation, seed)

    def act(self, observation: Observation) -> np.ndarray:
        """The trajectory's next command, ``(12,)``; ``observation`` is ignored."""
        return self.player(observation)


def policy_agent(cfg: DictConfig, weights: PolicyWeights) -> PolicyAgent:
    """The :class:`PolicyAgent` of ``cfg`` with ``weights`` (``eval.keep_latents``)."""
    policy = build_policy(cfg, weights)
    policy.keep_latents = bool(cfg.eval.keep_latents)
    return PolicyAgent(policy, TactileFeatures.from_config(cfg.preprocess))


def expert_agent(cfg: DictConfig, weights: Any = None) -> ExpertAgent:
    """The :class:`ExpertAgent` of ``cfg.demonstrator`` (``weights`` are not used)."""
    return ExpertAgent(build_demonstrator(cfg.demonstrator, cfg))


def demo_replays(cfg: DictConfig) -> list[ReplayDemonstrator]:
    """Replays of the ``data.num_demos`` training demonstrations, in index order.

    Raises:
        FileNotFoundError: If they are not recorded (the message says what to run).
    """
    try:
        files = training_demos(cfg)
    except FileNotFoundError as error:
        raise FileNotFoundError(f"eval.agent={agent_kind(cfg).value} replays the training "
                                f"demonstrations: {error}") from None
    return [ReplayDemonstrator(None, control_dt(cfg), path) for path in files]


def replay_agent(cfg: DictConfig, weights: Any = None) -> OpenLoopAgent:
    """Episode ``i`` replays training demonstration ``i % data.num_demos`` (no ``weights``)."""
    return OpenLoopAgent("replay", demo_replays(cfg))


def mean_replay_agent(cfg: DictConfig, weights: Any = None) -> OpenLoopAgent:
    """Every episode plays the training demonstrations' mean command trajectory."""
    frames = mean_trajectory([replay.frames() for replay in demo_replays(cfg)])
    return OpenLoopAgent("mean_replay", [ReplayDemonstrator.from_frames(frames, control_dt(cfg))])


AGENTS = {"policy": policy_agent, "expert": expert_agent, "replay": replay_agent,
          "mean_replay": mean_replay_agent}
"""Agent builders by ``eval.agent``: ``(cfg, weights) -> Agent``."""
