"""DAgger: the paper's network corrected by the scripted expert, round by round.

One step beyond the paper (which learns from five demonstrations only). Round ``r``
(``dagger.rounds`` of them) rolls the current policy out ``dagger.episodes`` times on the
training task, the expert labelling every visited state (:mod:`tactile_lfd.evaluation.relabel`),
then trains the BC network again, from scratch, with the same seed and held-out
demonstrations, on the demonstrations plus every relabelled episode so far. Round 1 rolls
out the ``train_bc`` stage's network. The labels it used (one per control step of a
relabelled roll-out) are counted in the results, so the row that reports it says how much
expert supervision it had beyond the demonstrations.

Everything lives in the stage's artifact folder (``episodes/``, ``round_<r>/bc/``), so an
interrupted stage resumes: recorded roll-outs are kept, a round's training continues from
its last checkpoint.
"""

from __future__ import annotations

import logging
from collections import Counter
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from omegaconf import DictConfig

from tactile_lfd.data.preprocess import preprocess_dataset
from tactile_lfd.data.processed import ProcessedEpisode, load_processed
from tactile_lfd.evaluation.relabel import episode_name, record_round
from tactile_lfd.models.factory import StageCheckpoints, load_encoder
from tactile_lfd.models.training import train_bc

log = logging.getLogger(__name__)


def round_epochs(cfg: DictConfig, demos: int, relabelled: int) -> int:
    """A retraining's epochs: ``dagger.max_epochs``, or as many steps as the paper's.

    See :class:`~tactile_lfd.evaluation.schema.DaggerConfig`.
    """
    if cfg.dagger.max_epochs is not None:
        return int(cfg.dagger.max_epochs)
    return max(1, round(cfg.policy.max_epochs * demos / (demos + relabelled)))


def train_rounds(
    cfg: DictConfig,
    folder: Path,
    policy: StageCheckpoints,
    demos: Sequence[ProcessedEpisode],
    heldout: Sequence[ProcessedEpisode],
    demos_key: str,
) -> dict[str, Any]:
    """Run ``dagger.rounds`` rounds from ``policy`` (module docstring).

    Args:
        cfg: The composed config (``dagger``, and what ``train_bc`` and evaluation read);
            ``train.resume`` as the pipeline sets it (``true``: continue a round's training).
        folder: The stage's artifact folder.
        policy: The ``train_cae`` and ``train_bc`` checkpoints of the network to correct.
        demos: The processed training demonstrations.
        heldout: The processed held-out demonstrations (validation and test, every round).
        demos_key: Names the demonstrations in the latents' cache keys.

    Returns:
        The last round's ``train_bc`` results (``checkpoint``, ``policy``, losses, ...), and
        ``rounds`` (per round: ``round``, ``episodes``, ``successes`` of its roll-outs,
        their ``outcomes``, ``labels``, ``relabelled_episodes`` trained on, ``epochs``,
        ``val_loss``), ``labels`` (all rounds') and ``demos``/``heldout`` (names).
    """
    encoder = load_encoder(cfg, policy.encoder)
    root = folder / "episodes"
    rounds: list[dict[str, Any]] = []
    out: dict[str, Any] = {}
    for round_ in range(1, cfg.dagger.rounds + 1):
        rollouts = record_round(cfg, round_, policy, root)
        names = [episode_name(r, j) for r in range(1, round_ + 1)
                 for j in range(cfg.dagger.episodes)]
        path, _ = preprocess_dataset(root, cfg.preprocess, cfg.data.cache_dir, names,
                                     cfg.data.lock_timeout, progress=cfg.collect.progress)
        relabelled = load_processed(path)
        round_cfg = cfg.copy()
        round_cfg.policy.max_epochs = round_epochs(cfg, len(demos), len(relabelled))
        out = train_bc(round_cfg, [*demos, *relabelled], encoder, folder / f"round_{round_}",
                       heldout=heldout,
                       dataset_key=f"{demos_key}-{path.stem}-{len(demos)}-{len(heldout)}")
        policy = StageCheckpoints(policy.encoder, out["checkpoint"])
        outcomes = Counter(r["outcome"] for r in rollouts)
        rounds.append({
            "round": round_,
            "episodes": len(rollouts),
            "successes": outcomes.get("success", 0),
            "outcomes": dict(outcomes.most_common()),
            "labels": sum(r["labels"] for r in rollouts),
            "relabelled_episodes": len(relabelled),
            "epochs": round_cfg.policy.max_epochs,
            "val_loss": out["val_loss"],
        })
        log.info("dagger round %d: the policy grasped %d/%d roll-outs; retrained on %d "
                 "demos + %d relabelled episodes, val loss %.4g", round_,
                 rounds[-1]["successes"], len(rollouts), len(demos), len(relabelled),
                 out["val_loss"])
    return {
        **out,
        "rounds": rounds,
        "labels": sum(r["labels"] for r in rounds),
        "demos": [e.name for e in demos],
        "heldout": [e.name for e in heldout],
    }
