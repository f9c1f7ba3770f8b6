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
steps) and, last, a JSON summary: successes per split (``--json`` writes the episodes too).
"""

from __future__ import annotations

import argparse
import json
import sys
from collections import Counter
from pathlib import Path
from typing import Any

from omegaconf import DictConfig, OmegaConf

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from tactile_lfd.config import compose  # noqa: E402
from tactile_lfd.data.episode_io import EpisodeFile  # noqa: E402
from tactile_lfd.data.layout import dataset_dirs, demo_names  # noqa: E402
from tactile_lfd.demos.base import rollout  # noqa: E402
from tactile_lfd.evaluation.agents import AGENTS, Agent  # noqa: E402
from tactile_lfd.evaluation.schema import agent_kind  # noqa: E402
from tactile_lfd.sim import make_env  # noqa: E402


def rerun(cfg: DictConfig, agent: Agent, path: Path, index: int) -> dict[str, Any]:
    """``agent`` on the episode of the demonstration file ``path``.

    ``index`` is the episode's index for the agent (:meth:`Agent.start_episode`): the
    demonstration's within its split, so a blind replay of the training demonstrations
    plays demonstration ``i`` on its own episode.

    Returns:
        The demonstration's ``seed``, its recorded ``outcome`` and ``steps`` (frames, the
        first observation's included), and the agent's ``reproduced`` outcome and
        ``reproduced_steps``.
    """
    with EpisodeFile(path) as episode:
        meta = episode.meta
    env = make_env(OmegaConf.merge(cfg, {"seed": meta.seed}))
    taken = 0

    def count(time_step: Any, action: Any) -> None:
        nonlocal taken
        taken += 1

    agent.start_episode(index)
    rollout(env, agent, seed=meta.seed, on_step=count)
    return {"seed": meta.seed, "outcome": meta.outcome, "steps": meta.extra.get("num_steps"),
            "reproduced": env.task.outcome.value, "reproduced_steps": taken}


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


def main() -> None:
    """Rerun the demonstrations' episodes with the agent the command line selects."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--policy", type=Path, default=None,
                        help="a trained policy file (bc/policy.pt), for eval.agent=policy")
    parser.add_argument("--json", type=Path, default=None)
    parser.add_argument("overrides", nargs="*")
    args = parser.parse_args()
    cfg = compose(args.overrides)
    episodes = rerun_all(cfg, AGENTS[agent_kind(cfg).value](cfg, args.policy))
    result = summary(episodes)
    print(json.dumps(result))
    if args.json is not None:
        args.json.write_text(json.dumps({"summary": result, "episodes": episodes}, indent=1))


if __name__ == "__main__":
    main()
