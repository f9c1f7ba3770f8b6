r"""Do several BC seeds' networks, averaged, grasp more than each alone (issue 13, item 2)?

Plays the evaluation episodes (the same plan, seeds and protocols as ``stage=evaluate``)
with an ensemble of trained policies: at every control step each member predicts its chunk
of the next K commands from the same observation (:meth:`Policy.chunk_batch`), the chunks
are averaged, and the mean goes through the temporal ensemble of the first member's
``policy.ensemble_decay`` and ``policy.replan_every``
(:class:`~tactile_lfd.models.chunk_ensemble.ChunkEnsemble`), exactly as one policy's chunk
would. Every member must have been trained with the overrides given
(the same preprocessing and chunk); one process, one episode at a time.

    python tools/seed_ensemble.py --policies runA/bc/policy.pt,runB/bc/policy.pt \
        -- eval.seed=7919 eval.episodes=20 "eval.protocols=[initial_pose,unseen_objects]"
"""

from __future__ import annotations

import argparse
import json
import sys
from collections import Counter
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from tactile_lfd.config import compose  # noqa: E402
from tactile_lfd.demos.base import Observation, rollout  # noqa: E402
from tactile_lfd.evaluation.agents import Agent, PolicyAgent, policy_agent  # noqa: E402
from tactile_lfd.evaluation.protocols import plan  # noqa: E402
from tactile_lfd.models.chunk_ensemble import ChunkEnsemble  # noqa: E402
from tactile_lfd.sim import load  # noqa: E402


class SeedEnsemble(Agent):
    """The members' chunks averaged, then ensembled over time as one policy's.

    Args:
        members: Policy agents of the same preprocessing and chunk length.

    Raises:
        ValueError: If fewer than two members, or their chunk lengths differ.
    """

    name = "seed_ensemble"

    def __init__(self, members: list[PolicyAgent]) -> None:
        chunks = {member.policy.net.chunk for member in members}
        if len(members) < 2 or len(chunks) != 1:
            raise ValueError(f"--policies: need two or more policies of one chunk length, got "
                             f"{len(members)} with chunks {sorted(chunks)}")
        self.members = members
        self.chunks = self._ensemble()
        self.memories = [member.policy.memory() for member in members]

    def _ensemble(self) -> ChunkEnsemble:
        """A new episode's ensemble of the members' mean chunks (the first member's)."""
        first = self.members[0].policy
        return ChunkEnsemble(first.net.chunk, first.ensemble_decay, first.replan_every)

    def reset(self, observation: Observation, seed: int) -> None:
        """Forget the last episode: SSIM references, tactile state, chunks."""
        self.members[0].features.reset()
        self.memories = [member.policy.memory() for member in self.members]
        self.chunks = self._ensemble()

    def act(self, observation: Observation) -> np.ndarray:
        """The members' mean chunk, ensembled over time: ``(12,)``."""
        images, ssim = self.members[0].features(
            observation["tactile_left"], observation["tactile_right"])
        if not self.chunks.due:
            return self.chunks.command(None)
        chunks = [
            member.policy.chunk_batch(images[None], ssim[None], observation["proprio"][None],
                                      [memory])[0]
            for member, memory in zip(self.members, self.memories, strict=True)
        ]
        return self.chunks.command(np.mean(chunks, axis=0))


def main() -> None:
    """Evaluate the ensemble the command line names; print successes per protocol."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--policies", required=True,
                        help="comma-separated policy files (<run>/bc/policy.pt)")
    parser.add_argument("--json", type=Path, default=None)
    parser.add_argument("overrides", nargs="*")
    args = parser.parse_args()
    cfg = compose(args.overrides)
    agent = SeedEnsemble([policy_agent(cfg, Path(p)) for p in args.policies.split(",")])
    outcomes: dict[str, Counter[str]] = {}
    for spec in plan(cfg):
        env = load(spec.task, seed=spec.seed, tactile=cfg.tactile, robot=cfg.robot,
                   **spec.settings)
        rollout(env, agent, seed=spec.seed)
        outcomes.setdefault(spec.protocol, Counter())[env.task.outcome.value] += 1
        print(spec.protocol, spec.index, env.task.outcome.value, flush=True)
    summary = {protocol: {"successes": counts["success"], "episodes": sum(counts.values()),
                          "outcomes": dict(counts)} for protocol, counts in outcomes.items()}
    print(json.dumps(summary))
    if args.json is not None:
        args.json.write_text(json.dumps(summary, indent=1))


if __name__ == "__main__":
    main()
