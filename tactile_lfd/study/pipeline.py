"""The stages ``run.py`` runs, in order, and the ``results.json`` each run writes.

A stage is a function ``(cfg, run_dir) -> dict``. What it returns is stored in
``results.json`` under the stage's results key (``cae``, ``bc``, ``eval``, ... or the stage
name), next to ``stages.<name>.seconds`` and ``stages.<name>.cached`` (a stage reports
``cached: True`` when it reused an artifact instead of computing it). ``results.json`` is
rewritten atomically after every stage, so an interrupted run keeps what finished; a
stage that fails adds ``error`` (``stage``, ``type``, ``message``) before the error goes on.

``stage=null`` (the default) runs the study: ``collect``, ``preprocess``, ``train_cae``,
``train_bc``, ``dagger`` (skipped unless ``dagger.rounds`` > 0: then the evaluation and
the saliency use its corrected network), ``evaluate``, ``saliency``, ``report``.
``import`` (real recordings -> episodes), ``export`` (episodes -> a LeRobot or robomimic
dataset) and ``preview`` (the reference roll-and-lift, recorded) run only when named. A
stage that needs an earlier one's results (:attr:`Stage.needs`: ``train_bc`` needs
``preprocess`` and ``train_cae``) must run in the same job: a selection that lacks one
fails before any stage runs, with a :class:`MissingInputError` naming a command that runs
(:func:`hint`; the earlier stages' artifacts are cached, so naming them again reuses them).
A training batch estimated not to fit in memory (``encoder.batch_size``,
``policy.batch_size``) fails then too (:func:`~tactile_lfd.models.memory.check_batch_memory`).
``preprocess`` reads what ``collect`` recorded in the keyed folders; without it, it fails
naming the folder, the settings that key it and the command that records it. A job whose
``eval.agent`` is not the learned policy (``expert``, ``replay``, ``mean_replay``) skips the
stages that only build or analyse the policy (``preprocess``, ``train_cae``, ``train_bc``,
``dagger``, ``saliency``), selected or not: ``stages.<name>.skipped`` says why. So a
sweep's floor and ceiling jobs train nothing.
"""

from __future__ import annotations

import logging
import shlex
import time
from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from omegaconf import DictConfig, OmegaConf
from rich.table import Table

from tactile_lfd.data.atomic import write_json_atomic
from tactile_lfd.study import stage_keys

log = logging.getLogger(__name__)

StageFn = Callable[[DictConfig, Path, dict[str, Any]], dict[str, Any]]
"""A stage: ``(cfg, run_dir, results so far) -> its results`` (may hold ``cached``)."""

FileChecks = dict[str, Callable[[Path], Any]]
"""Results' entries naming files of an artifact, with their loaders
(:func:`~tactile_lfd.data.artifacts.cached_artifact`'s ``files``)."""


@dataclass(frozen=True)
class Stage:
    """One pipeline stage.

    Attributes:
        fn: What it runs.
        results_key: Where ``results.json`` holds its results.
        in_study: Whether ``stage=null`` runs it.
        for_policy: Whether it only builds or analyses the learned policy (skipped when
            ``eval.agent`` is another agent).
        skip: ``cfg -> reason`` to skip it for (``None``: run it), besides ``for_policy``.
        needs: The stages whose results of the same job it reads (for the learned policy:
            with another agent the ``for_policy`` ones are not needed).
    """

    fn: StageFn
    results_key: str
    in_study: bool = True
    for_policy: bool = False
    skip: Callable[[DictConfig], str | None] | None = None
    needs: tuple[str, ...] = ()

    def skipped(self, cfg: DictConfig, learned: bool = True) -> str | None:
        """Why it does not run in a job of ``cfg`` (``learned``: the agent is the policy)."""
        if self.for_policy and not learned:
            agent = getattr(cfg.eval.agent, "value", cfg.eval.agent)
            return f"eval.agent={agent} needs no learned policy"
        return self.skip(cfg) if self.skip is not None else None


COMMAND = "tactile-lfd"
"""The command a hint names (``python run.py`` and ``python -m tactile_lfd`` are the same)."""


class MissingInputError(FileNotFoundError):
    """A stage's input is missing: an earlier stage's results, or the collected episodes.

    Args:
        stage: The stage that cannot run.
        message: What is missing and the command that provides it.
    """

    def __init__(self, stage: str, message: str) -> None:
        super().__init__(message)
        self.stage = stage


def needed(name: str, learned: bool = True, cfg: DictConfig | None = None) -> list[str]:
    """The stages ``name`` needs in its job, directly or through another, in pipeline order.

    Args:
        name: A stage.
        learned: Whether ``eval.agent`` is the learned policy; if not, the ``for_policy``
            stages are skipped and needed by none.
        cfg: The composed config: a stage it skips (:attr:`Stage.skip`, ``dagger`` without
            rounds) is needed by none; ``None``: every stage counts.
    """
    found: set[str] = set()
    todo = list(STAGES[name].needs)
    while todo:
        other = todo.pop()
        runs = (learned or not STAGES[other].for_policy) if cfg is None else \
            not STAGES[other].skipped(cfg, learned)
        if other not in found and runs:
            found.add(other)
            todo += STAGES[other].needs
    return [n for n in STAGES if n in found]


def job_overrides() -> list[str]:
    """The running Hydra job's command-line (and sweep) overrides; none outside a job."""
    from hydra.core.hydra_config import HydraConfig

    return list(HydraConfig.get().overrides.task) if HydraConfig.initialized() else []


def hint(cfg: DictConfig, names: Iterable[str], overrides: Sequence[str] | None = None) -> str:
    """A command that runs the stages ``names`` with every stage they need.

    The stages needed (:func:`needed`) are added, and ``collect`` before ``preprocess`` for
    simulated data (it records only the episodes missing, so it costs nothing when they are
    there); the job's overrides follow (but ``stage``), so the command composes the same
    config: the same keyed folders and cached artifacts.

    Args:
        cfg: The composed config.
        names: The stages to run.
        overrides: The job's overrides; ``None``: :func:`job_overrides`.

    Returns:
        E.g. ``tactile-lfd 'stage=[collect,preprocess,train_cae,train_bc]' seed=1``.
    """
    chosen = set(names)
    for name in list(chosen):
        chosen.update(needed(name, cfg=cfg))
    if "preprocess" in chosen and cfg.data.source == "sim":
        chosen.add("collect")
    stage = f"stage=[{','.join(n for n in STAGES if n in chosen)}]"
    given = job_overrides() if overrides is None else overrides
    others = [o for o in given if o.split("=", 1)[0].lstrip("+~") != "stage"]
    return shlex.join([COMMAND, stage, *others])


def check_inputs(cfg: DictConfig, names: Sequence[str], learned: bool) -> None:
    """Fail, before any stage runs, if a selected stage needs one that is not selected.

    Raises:
        MissingInputError: For the first such stage, naming what it needs and :func:`hint`.
    """
    for name in names:
        if STAGES[name].skipped(cfg, learned):
            continue  # it will not run: it needs nothing
        missing = [n for n in needed(name, learned, cfg) if n not in names]
        if missing:
            raise MissingInputError(name, _needs_message(cfg, name, missing, names))


def _needs_message(cfg: DictConfig, stage: str, missing: Sequence[str],
                   names: Iterable[str]) -> str:
    other_agents = " (or evaluate another agent: eval.agent=expert)" if stage == "evaluate" else ""
    return (f"stage {stage} needs the results of {', '.join(missing)} in the same job (a "
            f"job does not read another's results; their artifacts are cached, so running "
            f"them again reuses them): run {hint(cfg, names)}{other_agents}")


def _require(cfg: DictConfig, results: dict[str, Any], stage: str, other: str) -> dict[str, Any]:
    """The results of the earlier stage ``other`` of this run, or an error saying what to run."""
    key = STAGES[other].results_key
    if key not in results:
        raise MissingInputError(stage, _needs_message(cfg, stage, [other], [stage]))
    return results[key]


def _import_stage(cfg: DictConfig, run_dir: Path, results: dict[str, Any]) -> dict[str, Any]:
    from tactile_lfd.data.importers import import_recordings

    if cfg.importer.src is None:
        raise ValueError("stage=import needs importer.src=PATH (a bag, a folder of bags, ...)")
    dst = import_destination(cfg)
    report = import_recordings(cfg.importer.format, cfg.importer.src, dst, cfg.importer)
    return {
        "dst": str(dst),
        "episodes": [Path(p).name for p in report.episodes],
        "errors": [str(e) for e in report.errors],
    }


def import_destination(cfg: DictConfig) -> Path:
    """Where ``stage=import`` writes: ``importer.dst``, else the folder ``data=recorded`` reads.

    That is ``data.demos_dir`` (or ``data.cae_trials_dir`` for ``importer.kind=cae_trial``)
    of ``data=recorded``, so ``python run.py stage=import data=recorded data.root=R ...``
    then ``python run.py data=recorded data.root=R`` trains on what was imported.

    Raises:
        ValueError: If ``importer.dst`` is not set and ``data.source`` is ``sim``, whose
            folders training never reads recorded episodes from.
    """
    if cfg.importer.dst is not None:
        return Path(cfg.importer.dst)
    if cfg.data.source != "recorded":
        raise ValueError(f"stage=import writes the episodes that training with data=recorded "
                         f"reads, but data.source={cfg.data.source}: add data=recorded (and "
                         "the data.root you will train with), or set importer.dst=DIR")
    from tactile_lfd.data.layout import KIND_INDEX, dataset_dirs

    return dataset_dirs(cfg)[KIND_INDEX[str(cfg.importer.kind)]]


def _export_stage(cfg: DictConfig, run_dir: Path, results: dict[str, Any]) -> dict[str, Any]:
    """The episodes the config names (``export.kinds``) as a LeRobot or robomimic dataset."""
    from tactile_lfd.data.exporters import export_episodes
    from tactile_lfd.data.layout import dataset_files, demo_names
    from tactile_lfd.sim.gym_env import GYM_IDS

    if cfg.export.dst is None:
        raise ValueError("stage=export needs export.dst=PATH (a new folder for "
                         "export.format=lerobot, a new .hdf5 file for robomimic)")
    files = [path for kind in cfg.export.kinds for path in dataset_files(cfg, str(kind))]
    sections = ("task", "tactile", "robot")
    env_args = {"env_name": GYM_IDS.get(cfg.task.name, cfg.task.name), "type": ROBOMIMIC_GYM,
                "env_kwargs": {k: OmegaConf.to_container(cfg[k], resolve=True) for k in sections}}
    heldout = demo_names(cfg)["heldout"] if cfg.data.source == "sim" else []
    return export_episodes(files, cfg.export, env_args, heldout)


ROBOMIMIC_GYM = 2
"""robomimic's ``EnvType.GYM_TYPE``: its environment is ``gymnasium.make(env_name)``."""


def _collect_stage(cfg: DictConfig, run_dir: Path, results: dict[str, Any]) -> dict[str, Any]:
    from tactile_lfd.demos.collect import collect_stage

    return collect_stage(cfg, run_dir)


DATASETS = {"demos": "demo", "cae_trials": "cae_trial"}
"""The preprocess stage's datasets (its results' keys) and the kind of their episodes."""


def _preprocess_stage(cfg: DictConfig, run_dir: Path, results: dict[str, Any]) -> dict[str, Any]:
    """Both datasets' episodes that the config names, processed (none named: ``None``).

    Each dataset's entry is ``{"path", "skipped", "cached"}``: its processed file, the
    episodes left out of it, and whether an earlier job wrote the file. Two jobs at once may
    each write one of the two files, so the stage is ``cached`` only if both were.

    Raises:
        MissingInputError: If a dataset's folder holds none of the episodes the config names
            (:func:`_uncollected`).
    """
    from tactile_lfd.data.layout import dataset_dirs, dataset_names
    from tactile_lfd.data.preprocess import preprocess_dataset
    from tactile_lfd.data.processed import read_info

    out: dict[str, Any] = {"cached": True}
    for (name, kind), src in zip(DATASETS.items(), dataset_dirs(cfg), strict=True):
        names = dataset_names(cfg, kind)
        if names == []:
            out[name] = None
            continue
        _uncollected(cfg, kind, src, names)
        path, cached = preprocess_dataset(src, cfg.preprocess, cfg.data.cache_dir, names,
                                          cfg.data.lock_timeout, progress=cfg.collect.progress)
        out[name] = {"path": str(path), "skipped": read_info(path).get("skipped", []),
                     "cached": cached}
        out["cached"] = out["cached"] and cached
    return out


def _uncollected(cfg: DictConfig, kind: str, src: Path, names: Sequence[str] | None) -> None:
    """Fail if ``src`` holds none of the episodes ``names`` (all, for ``None``).

    Raises:
        MissingInputError: Naming the folder; for simulated data the settings that key it
            and the command that records it, for recorded data the one that imports it.
    """
    from tactile_lfd.data.dataset import Dataset
    from tactile_lfd.data.layout import PREFIX, fingerprint_keys

    held = {*Dataset(src).names(), *(p.stem for p in src.glob("*.h5"))} if src.is_dir() else set()
    if held if names is None else held & set(names):
        return
    if names is None:
        raise MissingInputError("preprocess", (
            f"stage preprocess: {src} holds no episode (data.source={cfg.data.source}): import "
            f"the recordings there with {COMMAND} stage=import importer.src=PATH "
            f"importer.dst={src}"))
    what = f"none of the {len(names)} {PREFIX[kind]} episodes the config names ({names[0]}, ...)"
    others = sorted(p.name for p in src.parent.iterdir() if p.is_dir()) if src.parent.is_dir() \
        else []
    elsewhere = (f"; {src.parent} holds the folders of other settings: {others}" if others
                 else "")
    raise MissingInputError("preprocess", (
        f"stage preprocess: {src} holds {what}: record them with "
        f"{hint(cfg, ['collect', 'preprocess'])}, or use the settings they were recorded "
        f"with. The folder's name is the fingerprint of "
        f"{', '.join(fingerprint_keys(kind))} (not the counts){elsewhere}"))


def _processed(cfg: DictConfig, results: dict[str, Any], stage: str, name: str) -> Path:
    """The processed dataset ``name`` of this run (its file stem is its key).

    Raises:
        ValueError: If the config names no episode of it (``data.num_cae_trials=0``, or
            recorded data without CAE trials).
    """
    processed = _require(cfg, results, stage, "preprocess")[name]
    if processed is None:
        count = "num_cae_trials" if name == "cae_trials" else "num_demos"
        why = (f"data.{count}=0" if cfg.data.source == "sim" else
               f"data.source={cfg.data.source} has none; encoder.kinds=[demo] trains the "
               "CAE on the demonstrations' frames")
        raise ValueError(f"stage {stage} needs {name}, but the config names none ({why})")
    return Path(processed["path"])


def _load(path: Path) -> list[Any]:
    from tactile_lfd.data.processed import load_processed

    return load_processed(path)


def _cached(
    cfg: DictConfig, run_dir: Path, stage: str, payload: dict[str, Any],
    compute: Callable[[Path], dict[str, Any]], files: FileChecks | None = None,
) -> dict[str, Any]:
    """``compute`` through the artifact cache; its files linked into ``run_dir``."""
    from tactile_lfd.data.artifacts import cached_artifact, link_into

    artifact = cached_artifact(Path(cfg.data.cache_dir) / "stages", stage, payload, compute,
                               files, cfg.data.lock_timeout)
    link_into(artifact, run_dir)
    return {**artifact.results, "key": artifact.key, "cached": artifact.cached}


def _checkpoint_file(*others: str) -> FileChecks:
    """A training stage's files: its ``checkpoint`` and ``others``, verified by loading them."""
    from tactile_lfd.models.checkpoints import load_checkpoint

    return dict.fromkeys(("checkpoint", *others), load_checkpoint)


def _resuming(cfg: DictConfig) -> DictConfig:
    """``cfg`` with ``train.resume=true`` unless a checkpoint or run is named.

    So an interrupted artifact continues from its own last checkpoint.
    """
    if cfg.train.resume is not False and cfg.train.resume is not None:
        return cfg
    resumed = cfg.copy()
    resumed.train.resume = True
    return resumed


def _train_cae_stage(cfg: DictConfig, run_dir: Path, results: dict[str, Any]) -> dict[str, Any]:
    from tactile_lfd.models.training import train_cae

    paths = {kind: _processed(cfg, results, "train_cae", name)
             for name, kind in DATASETS.items() if kind in cfg.encoder.kinds}

    def compute(folder: Path) -> dict[str, Any]:
        episodes = [e for kind in cfg.encoder.kinds for e in _load(paths[kind])]
        return train_cae(_resuming(cfg), episodes, folder)

    payload = stage_keys.cae_payload(cfg, {kind: path.stem for kind, path in paths.items()})
    return _cached(cfg, run_dir, "train_cae", payload, compute, _checkpoint_file())


def _bc_demos(cfg: DictConfig, episodes: list[Any]) -> tuple[list[Any], list[Any]]:
    """The demonstrations BC trains on and those held out for val/test.

    Simulated data: the first ``data.num_demos`` and the ``data.num_heldout_demos`` of
    :func:`~tactile_lfd.data.layout.demo_indices`; recorded data (no held-out demos):
    the first ``num_demos`` by name, split by ``policy.split``'s fractions.
    """
    from tactile_lfd.data.layout import demo_names

    if cfg.data.num_heldout_demos == 0:
        return sorted(episodes, key=lambda e: e.name)[: cfg.data.num_demos], []
    by_name = {e.name: e for e in episodes}
    chosen = demo_names(cfg)
    missing = [n for names in chosen.values() for n in names if n not in by_name]
    if missing:
        raise ValueError(f"the processed demos lack {missing}: run collect and preprocess")
    return [by_name[n] for n in chosen["train"]], [by_name[n] for n in chosen["heldout"]]


def _train_bc_stage(cfg: DictConfig, run_dir: Path, results: dict[str, Any]) -> dict[str, Any]:
    from tactile_lfd.models.factory import load_encoder
    from tactile_lfd.models.training import train_bc

    cae = _require(cfg, results, "train_bc", "train_cae")
    demos_path = _processed(cfg, results, "train_bc", "demos")

    def compute(folder: Path) -> dict[str, Any]:
        demos, heldout = _bc_demos(cfg, _load(demos_path))
        encoder = load_encoder(cfg, cae["checkpoint"])
        out = train_bc(_resuming(cfg), demos, encoder, folder, heldout=heldout,
                       dataset_key=f"{demos_path.stem}-{len(demos)}-{len(heldout)}")
        return {**out, "demos": [e.name for e in demos], "heldout": [e.name for e in heldout]}

    payload = stage_keys.bc_payload(cfg, cae.get("key", cae["checkpoint"]), demos_path.stem)
    return _cached(cfg, run_dir, "train_bc", payload, compute, _checkpoint_file("policy"))


def _dagger_stage(cfg: DictConfig, run_dir: Path, results: dict[str, Any]) -> dict[str, Any]:
    """DAgger's rounds from this run's BC network (:mod:`tactile_lfd.study.dagger`)."""
    from tactile_lfd.models.factory import StageCheckpoints
    from tactile_lfd.study.dagger import train_rounds

    cae = _require(cfg, results, "dagger", "train_cae")
    bc = _require(cfg, results, "dagger", "train_bc")
    demos_path = _processed(cfg, results, "dagger", "demos")

    def compute(folder: Path) -> dict[str, Any]:
        demos, heldout = _bc_demos(cfg, _load(demos_path))
        start = StageCheckpoints(cae["checkpoint"], bc["checkpoint"])
        return train_rounds(_resuming(cfg), folder, start, demos, heldout, demos_path.stem)

    payload = stage_keys.dagger_payload(cfg, bc.get("key", bc["checkpoint"]))
    return _cached(cfg, run_dir, "dagger", payload, compute, _checkpoint_file("policy"))


def _no_dagger(cfg: DictConfig) -> str | None:
    """Why the ``dagger`` stage is skipped (no rounds asked for), or ``None``."""
    return "dagger.rounds=0" if cfg.dagger.rounds == 0 else None


def _evaluate_stage(cfg: DictConfig, run_dir: Path, results: dict[str, Any]) -> dict[str, Any]:
    from tactile_lfd.evaluation.runner import evaluate_stage, policy_results
    from tactile_lfd.evaluation.schema import agent_kind

    kind = agent_kind(cfg)
    if kind.learned:
        bc = policy_results(results)
        agent = stage_keys.policy_key(cfg, bc.get("key", bc.get("checkpoint")))
    elif kind.replays_demos:
        agent = {"replay": _replayed_demos(cfg)}
    else:
        agent = {"expert": stage_keys.demonstrator(cfg)}
    out = _cached(cfg, run_dir, "evaluate", stage_keys.eval_payload(cfg, agent),
                  lambda folder: evaluate_stage(cfg, folder, results))
    out.pop("key")
    return out


def _replayed_demos(cfg: DictConfig) -> dict[str, Any]:
    """The key of the demos a replay agent plays, recording them first if missing."""
    from tactile_lfd.data.dataset import Dataset
    from tactile_lfd.demos.collect import collect_training_demos

    files = collect_training_demos(cfg)
    dataset = Dataset(files[0].parent)
    return stage_keys.replay_payload(cfg, files[0].parent.name,
                                     {path.stem: dataset.file_hash(path) for path in files})


def _saliency_stage(cfg: DictConfig, run_dir: Path, results: dict[str, Any]) -> dict[str, Any]:
    from tactile_lfd.evaluation.runner import policy_results
    from tactile_lfd.saliency.stage import saliency_stage

    bc = policy_results(results)  # missing: saliency_stage says what to run
    payload = stage_keys.saliency_payload(cfg, bc.get("key", bc.get("checkpoint")))
    out = _cached(cfg, run_dir, "saliency", payload,
                  lambda folder: saliency_stage(cfg, folder, results))
    out.pop("key")
    return out


def _report_stage(cfg: DictConfig, run_dir: Path, results: dict[str, Any]) -> dict[str, Any]:
    from tactile_lfd.report.writer import report_stage

    return report_stage(cfg, run_dir)


def _preview_stage(cfg: DictConfig, run_dir: Path, results: dict[str, Any]) -> dict[str, Any]:
    from tactile_lfd.study.preview import run_preview

    return run_preview(cfg, run_dir)


STAGES: dict[str, Stage] = {
    "import": Stage(_import_stage, "import", in_study=False),
    "preview": Stage(_preview_stage, "preview", in_study=False),
    "collect": Stage(_collect_stage, "collect"),
    "export": Stage(_export_stage, "export", in_study=False),
    "preprocess": Stage(_preprocess_stage, "preprocess", for_policy=True),
    "train_cae": Stage(_train_cae_stage, "cae", for_policy=True, needs=("preprocess",)),
    "train_bc": Stage(_train_bc_stage, "bc", for_policy=True,
                      needs=("preprocess", "train_cae")),
    "dagger": Stage(_dagger_stage, "dagger", for_policy=True, skip=_no_dagger,
                    needs=("preprocess", "train_cae", "train_bc")),
    "evaluate": Stage(_evaluate_stage, "eval", needs=("train_cae", "train_bc", "dagger")),
    "saliency": Stage(_saliency_stage, "saliency", for_policy=True,
                      needs=("train_cae", "train_bc", "dagger")),
    "report": Stage(_report_stage, "report"),
}


def selected_stages(selection: Any) -> list[str]:
    """The stage names ``cfg.stage`` selects, in pipeline order.

    Raises:
        ValueError: If a name is not a known stage; the message lists the known ones
            (:func:`tactile_lfd.config.stage_names`).
    """
    from tactile_lfd.config import stage_names

    names = stage_names(selection)
    if names is None:
        return [name for name, s in STAGES.items() if s.in_study]
    return [n for n in STAGES if n in names]


def run_stages(cfg: DictConfig, run_dir: str | Path) -> dict[str, Any]:
    """Run the selected stages and write ``results.json`` after each one.

    Args:
        cfg: The composed config.
        run_dir: The job's directory (Hydra's run or sweep sub-directory).

    Returns:
        The results, as written to ``run_dir/results.json``.
    """
    from tactile_lfd.evaluation.schema import agent_kind
    from tactile_lfd.models.memory import BatchMemoryError, check_batch_memory

    run_dir = Path(run_dir)
    run_dir.mkdir(parents=True, exist_ok=True)
    config = OmegaConf.to_container(cfg, resolve=True, enum_to_str=True)
    results: dict[str, Any] = {"stages": {}, "config": config}
    agent = agent_kind(cfg)
    names = selected_stages(cfg.stage)
    try:
        check_inputs(cfg, names, agent.learned)
        check_batch_memory(cfg, [n for n in names if not STAGES[n].skipped(cfg, agent.learned)])
    except (MissingInputError, BatchMemoryError) as error:
        _record_error(results, run_dir, error.stage, error)
        raise
    for name in names:
        stage = STAGES[name]
        reason = stage.skipped(cfg, agent.learned)
        if reason is not None:
            log.info("stage %s skipped: %s", name, reason)
            results["stages"][name] = {"seconds": 0.0, "cached": False, "skipped": reason}
            continue
        log.info("stage %s", name)
        start = time.perf_counter()
        try:
            out = stage.fn(cfg, run_dir, results)
        except Exception as error:
            _record_error(results, run_dir, name, error)
            raise
        cached = bool(out.pop("cached", False))
        results[stage.results_key] = out
        results["stages"][name] = {"seconds": time.perf_counter() - start, "cached": cached}
        write_json_atomic(run_dir / "results.json", results)
    return results


def _record_error(results: dict[str, Any], run_dir: Path, stage: str, error: Exception) -> None:
    """Add the failing stage's ``error`` to ``results`` and write ``results.json``."""
    results["error"] = {"stage": stage, "type": type(error).__name__, "message": str(error)}
    write_json_atomic(run_dir / "results.json", results)


def summary(results: dict[str, Any]) -> Table:
    """A table of what this run measured: stage times, losses, success rates, the preview."""
    table = Table(title="tactile_lfd results")
    table.add_column("what")
    table.add_column("value", justify="right")
    for name, stage in results["stages"].items():
        cached = " (cached)" if stage["cached"] else ""
        took = f"skipped ({stage['skipped']})" if stage.get("skipped") else (
            f"{stage['seconds']:.1f} s{cached}")
        table.add_row(f"stage {name}", took)
    for section, keys in (("cae", ("val_mse", "val_ssim")),
                          ("bc", ("val_loss", "test_loss", "test_loss_next"))):
        for key in keys:
            value = (results.get(section) or {}).get(key)
            if value is not None:
                table.add_row(f"{section}.{key}", f"{value:.4g}")
    for protocol, entry in (results.get("eval") or {}).items():
        low, high = entry["ci95"]
        table.add_row(
            f"eval.{protocol}",
            f"{entry['successes']}/{entry['episodes']} = {entry['success_rate']:.0%} "
            f"[{low:.0%}, {high:.0%}]",
        )
    if results.get("preview"):
        from tactile_lfd.study.preview import outcome_line

        table.add_row("preview", outcome_line(results["preview"]))
    if results.get("report"):
        table.add_row("report", results["report"]["html"])
    return table
