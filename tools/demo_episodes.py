"""Roll an agent out on the very episodes its demonstrations were recorded on.

Each demonstration file keeps the seed of its episode (its try's, ``EpisodeMeta.seed``),
which fixes the initial pose, the rig's draws and every push. This rolls an agent out on
those seeds, with the task the config composes (which must be the one the demonstrations
were recorded on: the same ``data.root`` and task settings), and compares each outcome
with the demonstration's: whether a learned policy can even reproduce the episodes it was
trained on (``train``) or validated on (``heldout``), against the fresh episodes of
``stage=evaluate``. The scripted expert reproduces its own demonstrations step for step
(``tests/test_demo_episodes.py``), and a blind replay of demonstration ``i`` on its own
episode is that demonstration again.

    python tools/demo_episodes.py --policy <run>/bc/policy.pt -- eval.agent=policy \
        data.root=<the run's data.root>
    python tools/demo_episodes.py -- eval.agent=expert data.root=<root>   # every one a success

Prints one line per demonstration (its split, seed, recorded and reproduced outcome and
steps, and where the agent's commands left the demonstration's: the first time they were
more than 3 mm from it, their distance and the tips' height difference at 0.5, 1, 1.5 and
2 s) and, last, a JSON summary: successes per split (``--json`` writes the episodes too).

``--teacher-forced`` (with ``--policy``) asks instead how closely the policy fits the
demonstrations' commands when it is fed their own observations, frame after frame as in
control (the temporal ensemble included), without acting on them: per demonstration the
median, 90th percentile and largest distance between its command and the demonstration's
(millimetres, the farther of the two tips' positions), the same of each step's own
prediction of the next command (before the ensemble blends it), and the two tips' height
errors at the first frame, which every episode starts from alike:

    python tools/demo_episodes.py --teacher-forced --policy <run>/bc/policy.pt \
        -- data.root=<root>
"""

from __future__ import annotations

import argparse
import json
import sys
from collections import Counter
from pathlib import Path
from typing import Any

import numpy as np
from omegaconf import DictConfig, OmegaConf

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from tactile_lfd.config import compose  # noqa: E402
from tactile_lfd.data.episode_io import EpisodeFile  # noqa: E402
from tactile_lfd.data.layout import dataset_dirs, dataset_names, demo_names  # noqa: E402
from tactile_lfd.data.preprocess import preprocess_dataset  # noqa: E402
from tactile_lfd.data.processed import ProcessedEpisode, load_processed  # noqa: E402
from tactile_lfd.demos.base import rollout  # noqa: E402
from tactile_lfd.demos.factory import control_dt  # noqa: E402
from tactile_lfd.evaluation.agents import AGENTS, Agent  # noqa: E402
from tactile_lfd.evaluation.schema import agent_kind  # noqa: E402
from tactile_lfd.models.policy import Policy  # noqa: E402
from tactile_lfd.sim import make_env  # noqa: E402

TIPS = (slice(0, 3), slice(6, 9))
"""The two tips' positions in a 12-D command."""
DIVERGED_MM = 3.0
"""A command this far from the demonstration's (the farther tip) has left its path."""
AT_S = (0.5, 1.0, 1.5, 2.0)
"""Times at which a rerun's distance from its demonstration is reported, seconds."""


def rerun(cfg: DictConfig, agent: Agent, path: Path, index: int) -> dict[str, Any]:
    """``agent`` on the episode of the demonstration file ``path``.

    ``index`` is the episode's index for the agent (:meth:`Agent.start_episode`): the
    demonstration's within its split, so a blind replay of the training demonstrations
    plays demonstration ``i`` on its own episode.

    Returns:
        The demonstration's ``seed``, its recorded ``outcome`` and ``steps`` (frames, the
        first observation's included), the agent's ``reproduced`` outcome and
        ``reproduced_steps``, and where its commands left the demonstration's
        (:func:`divergence`).
    """
    with EpisodeFile(path) as episode:
        meta, demonstrated = episode.meta, episode.read("action")
    env = make_env(OmegaConf.merge(cfg, {"seed": meta.seed}))
    frames, commands = 0, []

    def record(time_step: Any, action: np.ndarray | None) -> None:
        nonlocal frames
        frames += 1
        if action is not None:
            commands.append(action)

    agent.start_episode(index)
    rollout(env, agent, seed=meta.seed, on_step=record)
    return {"seed": meta.seed, "outcome": meta.outcome, "steps": meta.extra.get("num_steps"),
            "reproduced": env.task.outcome.value, "reproduced_steps": frames,
            **divergence(np.array(commands), demonstrated, control_dt(cfg))}


def divergence(commands: np.ndarray, demonstrated: np.ndarray, dt: float) -> dict[str, Any]:
    """Where the commands ``(N, 12)`` leave the demonstration's ``(M, 12)``, step by step.

    Returns:
        ``first_divergence_s``: the time of the first command farther than
        :data:`DIVERGED_MM` from the demonstration's (the farther tip; ``None``: none is),
        ``distance_mm``: that distance at each of :data:`AT_S` seconds both reach, and
        ``height_mm``: the tips' mean height difference then (the agent's minus the
        demonstration's: negative is lower).
    """
    steps = min(len(commands), len(demonstrated))
    error = (commands[:steps] - demonstrated[:steps]) * 1e3
    distance = distance_mm(error)
    beyond = np.flatnonzero(distance > DIVERGED_MM)
    height = error[:, [tip.start + 2 for tip in TIPS]].mean(axis=1)
    at = {f"{t:g}": round(t / dt) for t in AT_S if round(t / dt) < steps}
    return {"first_divergence_s": round(beyond[0] * dt, 3) if len(beyond) else None,
            "distance_mm": {t: round(float(distance[i]), 2) for t, i in at.items()},
            "height_mm": {t: round(float(height[i]), 2) for t, i in at.items()}}


def rerun_all(cfg: DictConfig, agent: Agent) -> dict[str, dict[str, Any]]:
    """:func:`rerun` on every demonstration the config names, by name, with its ``split``.

    Raises:
        FileNotFoundError: If a demonstration the config names is not in its folder (naming
            the file: record it with ``stage=collect`` first).
    """
    demos_dir, _ = dataset_dirs(cfg)
    out = {}
    for split, names in demo_names(cfg).items():
        for index, name in enumerate(names):
            path = demos_dir / f"{name}.h5"
            if not path.is_file():
                raise FileNotFoundError(f"{path}: not recorded (python run.py stage=collect "
                                        "with the same data.root and task settings)")
            out[name] = {"split": split, **rerun(cfg, agent, path, index)}
            print(name, json.dumps(out[name]), flush=True)
    return out


def summary(episodes: dict[str, dict[str, Any]]) -> dict[str, dict[str, Any]]:
    """Per split: its episodes, the agent's successes and its outcomes counted."""
    out: dict[str, dict[str, Any]] = {}
    for split in dict.fromkeys(e["split"] for e in episodes.values()):
        mine = [e for e in episodes.values() if e["split"] == split]
        out[split] = {"episodes": len(mine),
                      "successes": sum(e["reproduced"] == "success" for e in mine),
                      "outcomes": dict(Counter(e["reproduced"] for e in mine))}
    return out


def teacher_forced(policy: Policy, episode: ProcessedEpisode) -> dict[str, Any]:
    """How far ``policy``'s commands lie from ``episode``'s, fed its observations.

    Returns:
        ``median_mm``, ``p90_mm`` and ``max_mm`` of the per-frame distance (the farther
        tip's position error, mm) of the commands it executes (the temporal ensemble's),
        ``next_median_mm`` and ``next_p90_mm`` of each step's own prediction of the next
        command (its chunk's first frame, before the ensemble; with ``policy.replan_every``
        R > 1 the newest chunk's frame for that step), and ``first_dz_mm``: both
        tips' height errors at frame 0.
    """
    memory, executed, predicted = policy.memory(), [], []
    for t in range(len(episode.time)):
        executed.append(policy.act_batch(episode.tactile[t][None], episode.ssim[t][None],
                                         episode.proprio[t][None], [memory])[0])
        ensemble = memory.ensemble  # the newest chunk's prediction for the frame just taken
        predicted.append(ensemble.chunks[0][(ensemble.steps - 1) % ensemble.replan_every])
    executed, predicted = np.stack(executed), np.stack(predicted)
    executed_mm, predicted_mm = (distance_mm((commands - episode.action) * 1e3)
                                 for commands in (executed, predicted))
    return {"median_mm": round(float(np.median(executed_mm)), 2),
            "p90_mm": round(float(np.percentile(executed_mm, 90)), 2),
            "max_mm": round(float(executed_mm.max()), 2),
            "next_median_mm": round(float(np.median(predicted_mm)), 2),
            "next_p90_mm": round(float(np.percentile(predicted_mm, 90)), 2),
            "first_dz_mm": [round(float((executed[0] - episode.action[0])[tip][2] * 1e3), 2)
                            for tip in TIPS]}


def distance_mm(error: np.ndarray) -> np.ndarray:
    """Per step, the farther tip's distance ``(N,)`` of command errors ``(N, 12)``, mm."""
    return np.max([np.linalg.norm(error[:, tip], axis=1) for tip in TIPS], axis=0)


def teacher_forced_all(cfg: DictConfig, policy: Policy) -> dict[str, dict[str, Any]]:
    """:func:`teacher_forced` on every demonstration the config names, with its ``split``.

    The demonstrations are read preprocessed as the policy was trained on them (its own
    ``preprocess`` section), from the cache the pipeline uses (computed there if missing).
    """
    demos_dir, _ = dataset_dirs(cfg)
    preprocess = OmegaConf.create(policy.config["preprocess"])
    path, _ = preprocess_dataset(demos_dir, preprocess, cfg.data.cache_dir,
                                 dataset_names(cfg, "demo"), cfg.data.lock_timeout)
    split = {name: part for part, names in demo_names(cfg).items() for name in names}
    out = {}
    for episode in load_processed(path):
        if episode.name in split:
            out[episode.name] = {"split": split[episode.name],
                                 **teacher_forced(policy, episode)}
            print(episode.name, json.dumps(out[episode.name]), flush=True)
    return out


def main() -> None:
    """Rerun the demonstrations' episodes with the agent the command line selects."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--policy", type=Path, default=None,
                        help="a trained policy file (bc/policy.pt), for eval.agent=policy")
    parser.add_argument("--teacher-forced", action="store_true",
                        help="the policy's commands on the demonstrations' own observations")
    parser.add_argument("--json", type=Path, default=None)
    parser.add_argument("overrides", nargs="*")
    args = parser.parse_args()
    cfg = compose(args.overrides)
    if args.teacher_forced:
        if args.policy is None:
            parser.error("--teacher-forced needs --policy <run>/bc/policy.pt")
        episodes = teacher_forced_all(cfg, Policy.from_checkpoint(args.policy))
        result = None
    else:
        kind = agent_kind(cfg).value
        if kind == "policy" and args.policy is None:
            parser.error("eval.agent=policy needs --policy <run>/bc/policy.pt (and the "
                         "overrides of the run that trained it)")
        episodes = rerun_all(cfg, AGENTS[kind](cfg, args.policy))
        result = summary(episodes)
        print(json.dumps(result))
    if args.json is not None:
        args.json.write_text(json.dumps({"summary": result, "episodes": episodes}, indent=1))


if __name__ == "__main__":
    main()
