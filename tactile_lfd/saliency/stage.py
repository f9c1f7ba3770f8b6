"""The ``saliency`` stage: how much the learned policy relies on touch, step by step.

The paper's interpretability analysis (IV-G, Fig. 5). ``saliency.episodes`` closed-loop
rollouts of the run's trained policy (``cae`` and ``bc`` checkpoints of ``results``) on
``saliency.protocol``; at every control step the BC network's output is attributed to its
inputs (:mod:`tactile_lfd.saliency.attribution`: gradient x input in the network's
normalised units by default), summed into the importance of touch ``I`` (latent maps of
both sensors + SSIM) and of proprioception ``J`` (the measured poses), and turned into the
weights ``W_i = N(I) / (N(I) + N(J))`` and ``W_j = 1 - W_i``. Each step is assigned to one
of the four grasp stages (:mod:`tactile_lfd.saliency.grasp_stages`: pre-grasp, press,
roll-and-lift, stabilise) from the tips' contacts with the object and the object's height,
privileged simulator state read for this analysis only.

The rollout is :func:`tactile_lfd.demos.base.rollout` driving the evaluation's
:class:`~tactile_lfd.evaluation.agents.PolicyAgent`, wrapped by :class:`AttributingAgent`;
the episodes are those of :func:`tactile_lfd.evaluation.protocols.plan` for the protocol,
with seeds of their own (``saliency.seed``, tagged ``saliency/<protocol>``), never the
``evaluate`` stage's.

Per episode ``i``, under ``<run_dir>/saliency/``: ``saliency_<protocol>_<i>.png`` (the
figure, :func:`~tactile_lfd.saliency.figure.saliency_figure`) and
``saliency_<protocol>_<i>.npz`` (or ``.json``) with the per-step arrays of
:func:`record_episode`; a progress bar per rollout counts its control steps
(``saliency.progress``). ``results.json``'s ``saliency`` entry: the settings, the mean
``W_i`` per stage over every episode's steps (``null`` for a stage no rollout reached), and
per episode its outcome, stage spans, mean ``W_i`` per stage and files (relative to the run
directory).
"""

from __future__ import annotations

import json
from dataclasses import replace
from pathlib import Path
from typing import Any

import dm_env
import numpy as np
from omegaconf import DictConfig, OmegaConf
from rich.progress import Progress

from tactile_lfd.demos.base import Observation, rollout
from tactile_lfd.demos.factory import control_dt
from tactile_lfd.evaluation.agents import Agent, PolicyAgent, policy_agent
from tactile_lfd.evaluation.protocols import EpisodeSpec, plan
from tactile_lfd.evaluation.runner import run_checkpoints
from tactile_lfd.evaluation.schema import ProtocolName
from tactile_lfd.evaluation.seeds import episode_seed
from tactile_lfd.saliency.attribution import (
    attribute,
    bc_normalizers,
    captured_inputs,
    executed_outputs,
    group_sizes,
    group_sums,
    modality_weights,
)
from tactile_lfd.saliency.figure import saliency_figure
from tactile_lfd.saliency.grasp_stages import segment, spans, stage_means
from tactile_lfd.saliency.schema import ArrayFormat, AttributionMethod, Normalization
from tactile_lfd.sim import load
from tactile_lfd.sim.scene import SIDES
from tactile_lfd.workers import StepBar, progress_bar


class AttributingAgent(Agent):
    """A :class:`PolicyAgent` that attributes each of its actions to the network's inputs.

    Args:
        agent: The policy agent; it acts unchanged.
        method: ``grad_x_input`` or ``gradient``.

    Attributes:
        steps: This episode's steps: :func:`~tactile_lfd.saliency.attribution.group_sums`
            (keys prefixed ``importance_``) plus ``action`` ``(12,)`` and the network's
            ``ssim`` input ``(2,)``.
        sizes: The numbers of tactile and proprioceptive features.
    """

    def __init__(self, agent: PolicyAgent, method: AttributionMethod | str) -> None:
        self.agent, self.method = agent, AttributionMethod(method)
        self.name = f"{agent.name}+saliency"
        self.steps: list[dict[str, Any]] = []
        self.sizes = (0, 0)

    def reset(self, observation: Observation, seed: int) -> None:
        """Reset the policy agent and forget the last episode's steps."""
        self.agent.reset(observation, seed)
        self.steps = []

    def act(self, observation: Observation) -> np.ndarray:
        """The policy's action; its attribution is appended to :attr:`steps`."""
        net = self.agent.policy.net
        with captured_inputs(net) as inputs:
            action = self.agent.act(observation)
        importance = attribute(executed_outputs(net), inputs, bc_normalizers(net), self.method)
        self.sizes = group_sizes(importance)
        sums = {f"importance_{key}": value for key, value in group_sums(importance).items()}
        self.steps.append({**sums, "action": np.asarray(action),
                           "ssim": inputs["ssim"][0].cpu().numpy()})
        return action


def saliency_specs(cfg: DictConfig) -> list[EpisodeSpec]:
    """The episodes to analyse: ``saliency.episodes`` of ``saliency.protocol``, own seeds.

    Raises:
        ValueError: If ``saliency.episodes`` is below 1.
    """
    s = cfg.saliency
    if s.episodes < 1:
        raise ValueError(f"saliency.episodes must be at least 1, got {s.episodes}")
    planned = OmegaConf.merge(cfg, {"eval": {"protocols": [s.protocol], "episodes": s.episodes,
                                             "video": {"per_protocol": 0}}})
    return [replace(spec, seed=episode_seed(s.seed, f"saliency/{spec.protocol}", spec.index))
            for spec in plan(planned)]


def record_episode(
    cfg: DictConfig, spec: EpisodeSpec, agent: AttributingAgent, progress: Progress | None = None
) -> tuple[dict[str, np.ndarray], str]:
    """Roll ``spec`` out with ``agent`` and assemble its per-step arrays.

    ``progress``, if given, gets a bar over the episode's control steps.

    Returns:
        The trace, ``T`` control steps: ``time`` ``(T,)`` s; ``action`` ``(T, 12)``;
        ``ssim`` ``(T, 2)``; ``importance_tactile`` (``I``), ``importance_proprio``
        (``J``), ``importance_latents_left``, ``importance_latents_right``,
        ``importance_ssim`` ``(T,)``; ``w_tactile``, ``w_proprio`` ``(T,)``; the
        privileged ``lift`` ``(T,)`` m, ``touching`` ``(T,)`` bool, ``taxel_depth``
        ``(T, 2)`` m (deepest taxel per sensor) of the observation each action answered;
        ``stage`` ``(T,)``. And the episode's outcome.
    """
    env = load(spec.task, seed=spec.seed, tactile=cfg.tactile, robot=cfg.robot, **spec.settings)
    scene: list[tuple[float, bool, list[float]]] = []
    label = f"saliency {spec.protocol} #{spec.index}"
    bar = StepBar(progress, label, env.step_limit) if progress is not None else None

    def on_step(time_step: dm_env.TimeStep, action: np.ndarray | None) -> None:
        obs = time_step.observation
        scene.append((float(obs["object_pose"][2]),
                      any(env.physics.tip_contacts(side) > 0 for side in SIDES),
                      [float(obs[f"taxel_depth_{side}"].max()) for side in SIDES]))
        if bar is not None and action is not None:
            bar.advance()

    rollout(env, agent, seed=spec.seed, on_step=on_step)
    if bar is not None:
        bar.finish(f"{label}: {env.task.outcome.value}")
    steps = agent.steps
    columns = zip(*scene[: len(steps)], strict=True)
    height, touching, depth = (np.array(column) for column in columns)
    trace = {key: np.array([step[key] for step in steps]) for key in steps[0]}
    s = cfg.saliency
    lift = height - height[0]
    w_tactile, w_proprio = modality_weights(trace["importance_tactile"],
                                            trace["importance_proprio"],
                                            s.normalization, agent.sizes)
    stage = segment(touching, lift, cfg.task.lift_height, s.stages.lift_start,
                    s.stages.settle_fraction)
    trace |= {"time": np.arange(len(steps)) * control_dt(cfg), "w_tactile": w_tactile,
              "w_proprio": w_proprio, "lift": lift, "touching": touching,
              "taxel_depth": depth, "stage": stage}
    return trace, env.task.outcome.value


def write_arrays(stem: Path, trace: dict[str, np.ndarray], fmt: ArrayFormat | str) -> Path:
    """Write ``trace`` to ``stem.npz`` or ``stem.json`` (lists); returns the path."""
    if ArrayFormat(fmt) is ArrayFormat.npz:
        np.savez_compressed(stem.with_suffix(".npz"), **trace)
        return stem.with_suffix(".npz")
    path = stem.with_suffix(".json")
    path.write_text(json.dumps({key: value.tolist() for key, value in trace.items()}))
    return path


def saliency_stage(cfg: DictConfig, run_dir: Path, results: dict[str, Any]) -> dict[str, Any]:
    """The pipeline's ``saliency`` stage (module docstring).

    Raises:
        FileNotFoundError: If the run has no trained policy (``train_cae``, ``train_bc``).
    """
    s = cfg.saliency
    checkpoints = run_checkpoints(
        results, "(e.g. stage=[collect,preprocess,train_cae,train_bc,saliency])")
    agent = AttributingAgent(policy_agent(cfg, checkpoints), s.attribution)
    run_dir = Path(run_dir)
    (run_dir / "saliency").mkdir(parents=True, exist_ok=True)
    episodes, weights, labels = [], [], []
    with progress_bar(s.progress) as progress:
        traces = [(spec, *record_episode(cfg, spec, agent, progress))
                  for spec in saliency_specs(cfg)]
    for spec, trace, outcome in traces:
        stem = run_dir / "saliency" / f"saliency_{spec.protocol}_{spec.index}"
        title = (f"{spec.protocol} #{spec.index} (seed {spec.seed}): {outcome}; "
                 f"attribution {AttributionMethod(s.attribution).value}, "
                 f"N = {Normalization(s.normalization).value}")
        figure = saliency_figure(stem.with_suffix(".png"), trace, title)
        arrays = write_arrays(stem, trace, s.format)
        weights.append(trace["w_tactile"])
        labels.append(trace["stage"])
        episodes.append({
            "index": spec.index,
            "seed": spec.seed,
            "outcome": outcome,
            "steps": len(trace["time"]),
            "stages": {k: list(v) if v else None for k, v in spans(trace["stage"]).items()},
            "mean_w_tactile": stage_means(trace["w_tactile"], trace["stage"]),
            "figure": str(figure.relative_to(run_dir)),
            "arrays": str(arrays.relative_to(run_dir)),
        })
    return {
        "protocol": ProtocolName(s.protocol).value,
        "attribution": AttributionMethod(s.attribution).value,
        "normalization": Normalization(s.normalization).value,
        "mean_w_tactile": stage_means(np.concatenate(weights), np.concatenate(labels)),
        "figures": [episode["figure"] for episode in episodes],
        "episodes": episodes,
    }
