"""Where the datasets live and what they hold: folders, fingerprints, demonstration names.

The layout of the collected data, shared by whoever records it
(:mod:`tactile_lfd.demos.collect`), trains on it (:mod:`tactile_lfd.study.pipeline`) or
replays it (:mod:`tactile_lfd.evaluation.agents`):

- each kind of episode (``demo``, ``cae_trial``) lives in a folder named by the fingerprint
  of the settings that determine it (:func:`fingerprint`, :func:`dataset_dirs`):
  ``<data.demos_dir>/<key>/`` and ``<data.cae_trials_dir>/<key>/``; with
  ``data.source=recorded`` the two folders themselves hold imported episodes;
- episode ``i`` of a kind is named ``demo_0003`` / ``cae_0003`` (:data:`PREFIX`);
- BC trains on ``demo_0000 .. demo_<data.num_demos - 1>`` and validates and tests on the
  ``data.num_heldout_demos`` from :data:`HELDOUT_START` (:func:`demo_indices`); the CAE on
  ``cae_0000 .. cae_<data.num_cae_trials - 1>``: the stages read the episodes the config
  names (:func:`dataset_names`), never more that an earlier job left in a folder.
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path
from typing import Any

from omegaconf import DictConfig, OmegaConf

from tactile_lfd.data.artifacts import config_key
from tactile_lfd.data.dataset import Dataset
from tactile_lfd.structured import without_defaults, without_unset
from tactile_lfd.versions import (
    ADDED_DEMONSTRATOR_KEYS,
    ARM_ONLY_DEMONSTRATOR_KEYS,
    KNOCK_OFF_REVISION,
    KNOCK_OFF_TASKS,
    SIMULATION_REVISION,
    UNSET_ROBOT_KEYS,
)

KIND_INDEX = {"demo": 0, "cae_trial": 1}
PREFIX = {"demo": "demo", "cae_trial": "cae"}
SETTINGS_KEYS = ("task", "tactile", "robot")  # stored in each episode's config attribute
COLLECT_KEYS = {
    "demo": ("demo_attempts", "record_privileged"),
    "cae_trial": ("explorer", "cae_trial_time", "cae_objects", "record_privileged"),
}
"""The ``collect`` settings each kind's episodes depend on."""
DATA_KEYS = ("seed", "compression", "frames")
"""The ``data`` settings both kinds' episodes depend on."""
HELDOUT_START = 1000
"""Index of the first held-out demonstration (``demo_1000``): apart from training demos."""


def fingerprint(cfg: DictConfig, kind: str) -> str:
    """A short hash of the settings that determine the collected episodes of ``kind``.

    Both kinds depend on ``data.seed``, ``data.compression``, ``data.frames``, ``task``,
    ``tactile`` and ``robot``; demonstrations also on ``demonstrator``, CAE trials on
    ``collect.explorer`` (:data:`COLLECT_KEYS`), and all on the simulation's revision
    (:data:`~tactile_lfd.versions.SIMULATION_REVISION`), and, with the knock-off on, its
    revision (:data:`~tactile_lfd.versions.KNOCK_OFF_REVISION`). Counts, workers and
    progress bars do not count.
    """
    resolved = OmegaConf.to_container(cfg, resolve=True)
    payload = {key: resolved.get(key) for key in SETTINGS_KEYS}
    payload["robot"] = without_unset(payload["robot"], UNSET_ROBOT_KEYS)
    payload["data"] = {k: resolved["data"][k] for k in DATA_KEYS}
    payload["collect"] = {k: resolved["collect"][k] for k in COLLECT_KEYS[kind]}
    if kind == "demo":
        payload["demonstrator"] = demonstrator_key(resolved["demonstrator"],
                                                   on_arm=payload["robot"].get("arm") is not None)
    payload["simulation_revision"] = SIMULATION_REVISION
    task = payload["task"]
    if task["knock_off"]["enabled"] or task["name"] in KNOCK_OFF_TASKS:
        payload["knock_off_revision"] = KNOCK_OFF_REVISION
    return config_key(payload)


def demonstrator_key(demonstrator: Mapping[str, Any], on_arm: bool) -> dict[str, Any]:
    """The resolved ``demonstrator`` section as cache keys hold it.

    Without its :data:`~tactile_lfd.versions.ADDED_DEMONSTRATOR_KEYS` at their defaults,
    and, off an arm (``on_arm`` false), without the
    :data:`~tactile_lfd.versions.ARM_ONLY_DEMONSTRATOR_KEYS` it does not read there.
    """
    section = without_defaults(demonstrator, ADDED_DEMONSTRATOR_KEYS)
    params = section.get("params")
    if not on_arm and isinstance(params, Mapping):
        section["params"] = {k: v for k, v in params.items()
                             if k not in ARM_ONLY_DEMONSTRATOR_KEYS}
    return section


def fingerprint_keys(kind: str) -> list[str]:
    """The config keys :func:`fingerprint` hashes for ``kind``, dotted (``data.seed``, ...).

    What a folder's name stands for: two jobs share a folder when these agree.
    """
    return [*(f"data.{k}" for k in DATA_KEYS), *SETTINGS_KEYS,
            *(f"collect.{k}" for k in COLLECT_KEYS[kind]),
            *(["demonstrator"] if kind == "demo" else []), "the simulation's revision"]


def dataset_dirs(cfg: DictConfig) -> tuple[Path, Path]:
    """The folders of the demonstrations and of the CAE trials.

    With ``data.source=sim``: ``<data.demos_dir>/<fingerprint>`` and
    ``<data.cae_trials_dir>/<fingerprint>`` (:func:`fingerprint`); with ``recorded``: the two
    folders themselves, which hold imported episodes; with ``lerobot``: the episodes of the
    dataset at ``data.repo``, converted once into the cache
    (:func:`~tactile_lfd.data.importers.lerobot.lerobot_dirs`).
    """
    if cfg.data.source == "lerobot":
        from tactile_lfd.data.importers.lerobot import lerobot_dirs

        return lerobot_dirs(cfg)
    demos_dir, cae_dir = Path(cfg.data.demos_dir), Path(cfg.data.cae_trials_dir)
    if cfg.data.source != "sim":
        return demos_dir, cae_dir
    return demos_dir / fingerprint(cfg, "demo"), cae_dir / fingerprint(cfg, "cae_trial")


def demo_indices(cfg: DictConfig) -> dict[str, list[int]]:
    """The demonstrations' indices: ``train`` (``0 .. num_demos-1``) and ``heldout``.

    Held-out demonstrations (``data.num_heldout_demos``, from index :data:`HELDOUT_START`)
    validate and test the BC network and are never trained on, so every point of a
    data-efficiency curve (1, 2, 5, ... training demos) is measured on the same ones.
    """
    heldout = range(HELDOUT_START, HELDOUT_START + cfg.data.num_heldout_demos)
    return {"train": list(range(cfg.data.num_demos)), "heldout": list(heldout)}


def demo_names(cfg: DictConfig) -> dict[str, list[str]]:
    """The episode names of :func:`demo_indices`: ``train`` and ``heldout``."""
    return {part: [f"{PREFIX['demo']}_{i:04d}" for i in ids]
            for part, ids in demo_indices(cfg).items()}


def dataset_names(cfg: DictConfig, kind: str) -> list[str] | None:
    """The episodes of ``kind`` the config names, which its stages read, in index order.

    Simulated data: the demonstrations of :func:`demo_names` (training and held-out) and
    ``cae_0000 .. cae_<data.num_cae_trials - 1>``, whatever else earlier jobs recorded into
    the same folder; recorded data (``recorded``, ``lerobot``): ``None`` (every episode of
    the folder); for CAE trials ``[]`` if their folder holds none (a dataset without CAE
    trials; demonstrations are never optional: an empty folder is the preprocess stage's
    error).
    """
    if cfg.data.source != "sim":
        folder = dataset_dirs(cfg)[KIND_INDEX[kind]]
        empty = not (folder.is_dir() and Dataset(folder).entries())
        return [] if empty and kind == "cae_trial" else None
    if kind == "demo":
        return [name for names in demo_names(cfg).values() for name in names]
    return [f"{PREFIX[kind]}_{i:04d}" for i in range(cfg.data.num_cae_trials)]


def training_demos(cfg: DictConfig) -> list[Path]:
    """The files of the demonstrations BC trains on, as they are on disk.

    Simulated data: ``demo_0000 .. demo_<data.num_demos - 1>`` in the demos' keyed folder
    (:func:`dataset_dirs`); recorded data: the first ``data.num_demos`` episodes by name (as
    BC takes them; fewer if fewer are there).

    Raises:
        FileNotFoundError: Naming ``data.num_demos``, the folder and the missing episodes,
            if they are not recorded (run the ``collect`` stage, or
            :func:`collect_training_demos`).
    """
    demos_dir = dataset_dirs(cfg)[0]
    entries = Dataset(demos_dir).entries() if demos_dir.is_dir() else {}
    if cfg.data.source == "sim":
        names = demo_names(cfg)["train"]
    else:
        names = sorted(entries)[: cfg.data.num_demos]
    missing = [n for n in names if n not in entries]
    if missing or not names:
        raise FileNotFoundError(
            f"data.num_demos={cfg.data.num_demos}: {demos_dir} lacks the demonstrations "
            f"{missing or '(it has none)'}; run stage=collect first"
        )
    return [demos_dir / entries[n].file for n in names]


def dataset_files(cfg: DictConfig, kind: str) -> list[Path]:
    """The files of the episodes of ``kind`` the config names (:func:`dataset_names`).

    In index order (every episode of the folder by name for recorded data).

    Raises:
        FileNotFoundError: Naming the folder and the episodes it lacks (run ``collect``).
    """
    folder = dataset_dirs(cfg)[KIND_INDEX[kind]]
    entries = Dataset(folder).entries() if folder.is_dir() else {}
    names = dataset_names(cfg, kind)
    names = sorted(entries) if names is None else names
    missing = [n for n in names if n not in entries]
    if missing:
        raise FileNotFoundError(f"{folder} lacks the {kind} episodes {missing}: run "
                                "stage=collect first (or stage=[collect,export])")
    return [folder / entries[n].file for n in names]
