"""The project's one caching idiom: results keyed by what determines them, computed once.

- :func:`config_key`: the short hash of a payload (config sections, upstream keys);
- :func:`~tactile_lfd.data.locks.locked`: the file lock of a path (``<path>.lock``), across
  processes, naming its holder, with a timeout (``data.lock_timeout``);
- :func:`cached_file`: a file reused if it is there, else written once under its lock
  (the preprocessed datasets, the latent maps);
- :func:`cached_artifact`: a stage's folder, complete once its ``artifact.json`` is written
  (``train_cae``, ``train_bc``, ``evaluate``, ``saliency``). Collection locks its keyed
  dataset folders the same way (:mod:`tactile_lfd.demos.collect`).

Stage artifacts are shared between jobs, keyed by the config that determines them.

A cached stage (``train_cae``, ``train_bc``, ``evaluate``) computes into
``<data.cache_dir>/<stage>/<key>/``, where ``key`` hashes only the config sections (and the
upstream artifacts' keys) its result depends on. So the jobs of
``python run.py -m fusion=tile,flatten seed=0,1,2`` train the CAE once and reuse it, and a
job rerun with the same config reuses everything (the payloads:
:mod:`tactile_lfd.study.stage_keys`).

Safety: a file lock (``<key>.lock``) serialises jobs that need the same artifact, also
across processes of a parallel launcher: the second waits, then reuses. An artifact is
complete only once its ``artifact.json`` exists (written atomically, last); a folder without
it is an interrupted computation, which the next job continues in place (Lightning's
``last.ckpt`` resumes training there); a computation that failed before writing any file
leaves no folder. The lock names its holder and a waiter gives up after
``data.lock_timeout`` seconds (:mod:`tactile_lfd.data.locks`).

Files the results name (a training stage's ``checkpoint``) are recorded relative to the
artifact's folder, with their SHA-256, so a copied or moved cache reads its own files.
Reusing an artifact verifies them (:func:`read_artifact`): a record that cannot be read, a
file that is missing, outside the folder, changed since it was recorded or that does not
load marks the artifact damaged; it is logged, moved aside to
``<key>.damaged-<time>`` (never deleted) and computed again as if it were missing.

Each job still gets the artifact's files in its own run directory, as hard links (no copy,
the cache's files are never modified), so the report of a run shows its figures and curves.
"""

from __future__ import annotations

import glob
import hashlib
import json
import logging
import os
import shutil
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from datetime import datetime
from pathlib import Path
from typing import Any

from tactile_lfd.data.atomic import remove_stale_temps, write_json_atomic
from tactile_lfd.data.dataset import file_sha256
from tactile_lfd.data.locks import locked

log = logging.getLogger(__name__)

MARKER = "artifact.json"
"""The file whose presence marks a complete artifact: its results, key payload and files."""

FileCheck = Callable[[Path], object]
"""Loads a file an artifact's results name, raising if it cannot (a checkpoint's loader)."""


class DamagedArtifactError(Exception):
    """A complete artifact whose record or files are not as they were written."""


def config_key(payload: Any) -> str:
    """A short, stable hash of a JSON-serialisable payload (dict keys sorted)."""
    text = json.dumps(payload, sort_keys=True, default=str)
    return hashlib.sha256(text.encode()).hexdigest()[:16]


def cached_file(
    path: str | Path, write: Callable[[Path], None],
    reusable: Callable[[Path], bool] | None = None, lock_timeout: float | None = None,
) -> bool:
    """Reuse the file ``path`` if it is there, else write it once, under its lock.

    A second process asking for the same file meanwhile waits, then reuses it. Partial
    files of writers of ``path`` whose process ended (killed mid-write) are removed first.

    Args:
        path: The cached file; its name is its key.
        write: ``(path) -> None``: computes and writes the file atomically (a temporary
            file committed last, :func:`tactile_lfd.data.atomic.commit`).
        reusable: ``(path) -> bool``: whether an existing file holds what is asked for
            (default: any existing file does).
        lock_timeout: Seconds to wait for another process writing it (``None``: for ever).

    Returns:
        ``True`` if the file was reused, ``False`` if ``write`` computed it.

    Raises:
        LockTimeout: If the wait for the lock outlasts ``lock_timeout``.
    """
    path = Path(path)

    def ready() -> bool:
        return path.exists() and (reusable is None or reusable(path))

    if ready():
        return True
    with locked(path, lock_timeout):
        if ready():
            return True
        for tmp in remove_stale_temps(path.parent, glob.escape(path.name)):
            log.warning("removed the partial file %s of an interrupted writer", tmp)
        write(path)
    return False


@dataclass(frozen=True)
class Artifact:
    """A stage's cached result.

    Attributes:
        path: Its folder, ``<cache_dir>/<stage>/<key>``.
        key: Its key.
        results: What the stage returned (its ``results.json`` section).
        cached: ``True`` if an earlier job computed it.
    """

    path: Path
    key: str
    results: dict[str, Any]
    cached: bool


def cached_artifact(
    cache_dir: str | Path,
    stage: str,
    payload: dict[str, Any],
    compute: Callable[[Path], dict[str, Any]],
    files: Mapping[str, FileCheck] | None = None,
    lock_timeout: float | None = None,
) -> Artifact:
    """The artifact of ``stage`` for ``payload``: reused if complete, else computed.

    A complete artifact found damaged (:func:`read_artifact`) is logged, moved aside
    (:func:`set_aside`) and computed again. A computation that raises writes no
    ``artifact.json`` (so nothing of it is ever reused as complete); its folder stays to
    resume from if it holds a file, and is removed if it holds none.

    Args:
        cache_dir: The cache's root.
        stage: The stage's name (its sub-folder).
        payload: Everything the result depends on (config sections, upstream keys).
        compute: ``(folder) -> results``: computes the artifact into ``folder`` (which may
            hold an interrupted try's files to resume from).
        files: The results' entries that name a file inside the folder (``""`` or missing:
            none), each with the function that loads it, run when the artifact is reused.
        lock_timeout: Seconds to wait for another job computing the same artifact
            (``None``: for ever).

    Returns:
        The artifact.

    Raises:
        LockTimeout: If the wait for the artifact's lock outlasts ``lock_timeout``.
    """
    key = config_key(payload)
    root = Path(cache_dir) / stage
    root.mkdir(parents=True, exist_ok=True)
    path = root / key
    files = files or {}
    with locked(path, lock_timeout):
        if (path / MARKER).exists():
            try:
                results = read_artifact(path, files)
            except DamagedArtifactError as error:
                log.warning("stage %s: damaged artifact %s (%s); moved to %s, computing it "
                            "again", stage, path, error, set_aside(path))
            else:
                log.info("stage %s: reusing %s", stage, path)
                return Artifact(path, key, results, True)
        path.mkdir(exist_ok=True)
        try:
            results = compute(path)
        except BaseException:
            _remove_if_empty(path)
            raise
        write_json_atomic(path / MARKER, {"stage": stage, "key": key, "payload": payload,
                                          **_record(path, results, files)})
    return Artifact(path, key, results, False)


def _remove_if_empty(folder: Path) -> None:
    """Delete ``folder`` (and its empty sub-folders) if no file lies anywhere in it."""
    if any(p.is_file() for p in folder.rglob("*")):
        return
    shutil.rmtree(folder)
    log.info("removed the empty folder %s of a failed computation", folder)


def _record(
    folder: Path, results: dict[str, Any], files: Mapping[str, FileCheck]
) -> dict[str, Any]:
    """``results`` with the ``files`` they name relative to ``folder``, and their hashes."""
    stored, hashes = dict(results), {}
    for name in files:
        if results.get(name):
            relative = Path(results[name]).resolve().relative_to(folder.resolve()).as_posix()
            stored[name] = relative
            hashes[relative] = file_sha256(folder / relative)
    return {"results": stored, "files": hashes}


def read_artifact(folder: Path, files: Mapping[str, FileCheck]) -> dict[str, Any]:
    """The results of the complete artifact in ``folder``, the files they name verified.

    Args:
        folder: The artifact's folder (holding ``artifact.json``).
        files: As :func:`cached_artifact`'s.

    Returns:
        The recorded results, each of ``files`` as the path of its file in ``folder``.

    Raises:
        DamagedArtifactError: If ``artifact.json`` cannot be read, or a file is missing,
            lies outside ``folder``, has another SHA-256 than recorded or does not load;
            the message names the file.
    """
    marker = folder / MARKER
    try:
        record = json.loads(marker.read_text())
        results, hashes = dict(record["results"]), record.get("files", {})
        if not isinstance(hashes, dict):
            raise TypeError(f"its files are a {type(hashes).__name__}, not a mapping")
        named = {name: results[name] for name in files if results.get(name)}
        if not all(isinstance(value, str) for value in named.values()):
            raise TypeError(f"its results name files by other things than paths: {named}")
    except (OSError, ValueError, LookupError, TypeError, AttributeError) as error:
        raise DamagedArtifactError(f"{marker} cannot be read: {error}") from error
    for name, check in files.items():
        if results.get(name):
            results[name] = str(_verified(folder, results[name], hashes.get(results[name]), check))
    return results


def _verified(folder: Path, relative: str, sha256: str | None, check: FileCheck) -> Path:
    """The file ``folder/relative`` after checking it is the one recorded and loads."""
    path = folder / relative
    if not path.resolve().is_relative_to(folder.resolve()):
        raise DamagedArtifactError(f"{path} lies outside the artifact {folder}")
    if not path.is_file():
        raise DamagedArtifactError(f"{path} is missing")
    actual = file_sha256(path)
    if actual != sha256:
        raise DamagedArtifactError(f"{path} has SHA-256 {actual}, recorded {sha256}")
    try:
        check(path)
    except Exception as error:  # the loader's own error, whatever its type
        raise DamagedArtifactError(f"{path} does not load: {error}") from error
    return path


def set_aside(path: Path) -> Path:
    """Rename the folder or file ``path`` to ``<name>.damaged-<time>`` beside it (kept)."""
    target = path.with_name(f"{path.name}.damaged-{datetime.now():%Y%m%dT%H%M%S%f}")
    path.rename(target)
    return target


def link_into(artifact: Artifact, run_dir: str | Path) -> None:
    """Hard-link the artifact's files into ``run_dir`` (same sub-paths; no copy).

    Files already there are kept. Falls back to copying where hard links are impossible
    (another file system).
    """
    run_dir = Path(run_dir)
    for src in artifact.path.rglob("*"):
        if not src.is_file() or src.name == MARKER:
            continue
        dst = run_dir / src.relative_to(artifact.path)
        if dst.exists():
            continue
        dst.parent.mkdir(parents=True, exist_ok=True)
        try:
            os.link(src, dst)
        except OSError:
            shutil.copy2(src, dst)
