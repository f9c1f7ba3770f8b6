"""What each cached stage's artifact depends on: the payloads hashed into its key.

A payload holds the resolved config sections the stage reads and the keys of the artifacts
it consumes, and nothing else (no logger, worker counts, progress bars, model summaries or
logging intervals), so that jobs differing only elsewhere share the artifact
(:mod:`tactile_lfd.data.artifacts`).
"""

from __future__ import annotations

from typing import Any

from omegaconf import DictConfig, OmegaConf

from tactile_lfd.data.layout import demonstrator_key
from tactile_lfd.structured import without_defaults, without_unset
from tactile_lfd.versions import (
    ADDED_POLICY_KEYS,
    KNOCK_OFF_REVISION,
    ORACLE_REVISION,
    SIMULATION_REVISION,
    UNSET_ROBOT_KEYS,
)

RUNTIME_ONLY = {
    "train": ("resume", "num_workers", "pin_memory", "latent_cache_dir"),
    "trainer": ("enable_progress_bar", "enable_model_summary", "log_every_n_steps"),
    "eval": ("workers", "start_method", "torch_threads", "keep_latents", "progress"),
    "dagger": ("workers",),
    "saliency": ("progress",),
}
"""Keys of a section that change how a stage runs or what it displays, not what it computes
(``trainer.log_every_n_steps`` only thins the logged training curve)."""

INFERENCE_ONLY = {"policy": ("ensemble_decay", "replan_every")}
"""Keys of a section that only the trained network's roll-outs read, not its training: they
leave the BC key (a sweep of them trains once) and enter every roll-out's through
:func:`policy_key`."""

ADDED_LATER = {"policy": ADDED_POLICY_KEYS}
"""Keys added to a section after caches existed, with their defaults: a key at its default
is left out of the payload, so the artifacts cached before it was added keep their keys
(the ``robot`` section's are :data:`~tactile_lfd.versions.UNSET_ROBOT_KEYS`)."""

DISPLAY_CALLBACKS = ("RichProgressBar", "TQDMProgressBar", "ModelSummary", "RichModelSummary")
"""Lightning callbacks (by class name) of ``trainer.callbacks`` that only display."""


def section(cfg: DictConfig, name: str, leave: tuple[str, ...] = ()) -> Any:
    """The resolved config section ``name``, without its :data:`RUNTIME_ONLY` keys.

    Nor its :data:`ADDED_LATER` keys where they hold their default.

    Args:
        cfg: The composed config.
        name: The section.
        leave: Further keys to leave out (e.g. :data:`INFERENCE_ONLY`'s).
    """
    value = OmegaConf.to_container(cfg[name], resolve=True, enum_to_str=True)
    if isinstance(value, dict):
        left_out = (*RUNTIME_ONLY.get(name, ()), *leave)
        value = without_defaults({k: v for k, v in value.items() if k not in left_out},
                                 ADDED_LATER.get(name, {}))
    return value


def policy_key(cfg: DictConfig, bc_key: str | None) -> dict[str, Any]:
    """What identifies the learned policy in a roll-out: its BC network and how it acts.

    Args:
        cfg: The composed config.
        bc_key: The ``train_bc`` artifact's key (or checkpoint).
    """
    policy = section(cfg, "policy")
    inference = {key: policy[key] for key in INFERENCE_ONLY["policy"] if key in policy}
    return {"bc": bc_key, **inference}


def training(cfg: DictConfig) -> dict[str, Any]:
    """What both training stages depend on besides their own group: trainer and train.

    The trainer's :data:`DISPLAY_CALLBACKS` are left out, as its :data:`RUNTIME_ONLY` keys.
    """
    trainer = section(cfg, "trainer")
    trainer["callbacks"] = [
        callback for callback in trainer["callbacks"]
        if str(callback.get("_target_")).rsplit(".", 1)[-1] not in DISPLAY_CALLBACKS
    ]
    return {"trainer": trainer, "train": section(cfg, "train")}


def cae_payload(cfg: DictConfig, datasets: dict[str, str]) -> dict[str, Any]:
    """The CAE's: ``encoder`` (with its seed), the training settings, its datasets.

    Args:
        cfg: The composed config.
        datasets: The processed datasets' keys by kind (``demo``, ``cae_trial``); only the
            kinds of ``encoder.kinds`` count.
    """
    kinds = {kind: datasets[kind] for kind in cfg.encoder.kinds}
    return {"encoder": section(cfg, "encoder"), **training(cfg), "datasets": kinds}


def bc_payload(cfg: DictConfig, cae_key: str, demos_key: str) -> dict[str, Any]:
    """The BC network's: ``fusion``, ``policy``, ``seed``, demos used, the CAE, training."""
    return {
        "fusion": section(cfg, "fusion"),
        "policy": section(cfg, "policy", INFERENCE_ONLY["policy"]),
        "seed": cfg.seed,
        "num_demos": cfg.data.num_demos,
        "num_heldout_demos": cfg.data.num_heldout_demos,
        "cae": cae_key,
        "demos": demos_key,
        **training(cfg),
    }


def dagger_payload(cfg: DictConfig, bc_key: str) -> dict[str, Any]:
    """DAgger's: ``dagger``, the policy it starts from, its expert, the simulation.

    The BC key holds the training settings and the demonstrations (:func:`policy_key` adds
    how the policy acts in the roll-outs); the roll-outs' seeds
    add ``data.seed``, their recordings ``data.compression`` and ``collect``'s
    ``record_privileged``, their labels :data:`~tactile_lfd.versions.ORACLE_REVISION`.
    """
    return {
        "dagger": section(cfg, "dagger"),
        "policy": policy_key(cfg, bc_key),
        "demonstrator": demonstrator(cfg),
        "data_seed": cfg.data.seed,
        "compression": cfg.data.compression,
        "record_privileged": cfg.collect.record_privileged,
        "oracle_revision": ORACLE_REVISION,
        **simulation(cfg),
    }


def demonstrator(cfg: DictConfig) -> dict[str, Any]:
    """What identifies the expert: its section as datasets' keys hold it (``demonstrator_key``)."""
    return demonstrator_key(section(cfg, "demonstrator"), on_arm=cfg.robot.arm is not None)


def simulation(cfg: DictConfig) -> dict[str, Any]:
    """What a closed-loop rollout depends on besides its agent.

    The task, sensor, robot and preprocessing sections, and the simulation's and the
    knock-off's revisions (:data:`~tactile_lfd.versions.SIMULATION_REVISION`,
    :data:`~tactile_lfd.versions.KNOCK_OFF_REVISION`).
    """
    payload = {name: section(cfg, name) for name in ("task", "tactile", "robot", "preprocess")}
    payload["robot"] = without_unset(payload["robot"], UNSET_ROBOT_KEYS)
    return {**payload, "simulation_revision": SIMULATION_REVISION,
            "knock_off_revision": KNOCK_OFF_REVISION}


def replay_payload(cfg: DictConfig, collect_key: str, demos: dict[str, str]) -> dict[str, Any]:
    """What identifies a replay agent (``eval.agent=replay``/``mean_replay``).

    Args:
        cfg: The composed config.
        collect_key: The demos' collection key (their folder's name,
            :func:`tactile_lfd.data.layout.dataset_dirs`).
        demos: The replayed demos' file hashes (SHA-256) by name, in index order.
    """
    return {"collect": collect_key, "num_demos": cfg.data.num_demos, "demos": demos}


def eval_payload(cfg: DictConfig, agent_key: dict[str, Any]) -> dict[str, Any]:
    """The evaluation's: ``eval``, the simulation and preprocessing, and the agent.

    Args:
        cfg: The composed config.
        agent_key: What identifies the agent: :func:`policy_key` for the policy, the
            ``demonstrator`` section for the expert, :func:`replay_payload` for a replay.
    """
    return {"eval": section(cfg, "eval"), **simulation(cfg), "agent": agent_key}


def saliency_payload(cfg: DictConfig, bc_key: str | None) -> dict[str, Any]:
    """The saliency rollouts': ``saliency``, the simulation and the policy (:func:`policy_key`)."""
    return {"saliency": section(cfg, "saliency"), **simulation(cfg),
            "policy": policy_key(cfg, bc_key)}
