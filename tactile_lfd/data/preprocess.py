"""The paper's preprocessing of episodes (section IV-A), cached by content.

For each episode, onto the left TacTip's frame times ``t`` (T,):

1. tactile frames (both sensors; the right one's nearest frame in time) go through the
   image pipeline and SSIM (:class:`~tactile_lfd.tactile.features.TactileFeatures`),
   a chunk of ``preprocess.chunk_frames`` frames at a time;
2. the ~1 kHz measured poses are interpolated at ``t`` (positions linearly, rotations by
   slerp, see :mod:`tactile_lfd.data.sync`): ``proprio``;
3. the ~1 kHz commands are interpolated at ``t + preprocess.command_lead`` and then
   median-filtered over ``preprocess.command_median_kernel`` frames (the paper's order:
   synchronise, then smooth): ``action``. An episode recorded with execution noise
   (DART) has the commands the demonstrator meant in a 60 Hz :data:`LABEL` stream (sample
   ``k`` at the time its command has been executed, as in the command stream): they are
   the labels then, the noisy commands executed are not.

:func:`preprocess_dataset` writes the episodes of a folder to
``<cache_dir>/processed-<key>.h5``, where the key hashes the episode files' contents, the
preprocess config and the source code of the modules that compute the result, so a
changed input, setting or algorithm gives a new file and an unchanged one is reused. The
file is written atomically under a file lock (:func:`tactile_lfd.data.artifacts.cached_file`):
concurrent runs computing the same key wait for the first and reuse its file. A file there
whose header cannot be read, or that holds another key, is logged and written again.
"""

from __future__ import annotations

import hashlib
import json
import logging
from collections.abc import Sequence
from dataclasses import asdict
from pathlib import Path
from typing import Any

import numpy as np

import tactile_lfd.data.processed
import tactile_lfd.data.sync
import tactile_lfd.tactile.features
import tactile_lfd.tactile.preprocess
import tactile_lfd.tactile.ssim
from tactile_lfd.data.artifacts import cached_file
from tactile_lfd.data.dataset import SUFFIX, Dataset, scan_dataset
from tactile_lfd.data.episode import COMMAND, PROPRIO, TACTILE, EpisodeError
from tactile_lfd.data.episode_io import EpisodeFile
from tactile_lfd.data.processed import ProcessedEpisode, ProcessedWriter, read_info
from tactile_lfd.data.schema import PreprocessConfig
from tactile_lfd.data.sync import interpolate_poses, median_filter_poses, nearest_indices
from tactile_lfd.structured import to_dataclass
from tactile_lfd.tactile.features import TactileFeatures
from tactile_lfd.workers import progress_bar

log = logging.getLogger(__name__)

LABEL = "expert_command"
"""Stream of the commands a demonstrator meant, where they differ from those executed."""

# settings that change how the result is computed, not what it is: left out of the key
NOT_IN_KEY = ("chunk_frames", "strict")
# source files whose code computes the result: editing one invalidates the cache
KEYED_SOURCES = tuple(
    Path(m.__file__)
    for m in (
        tactile_lfd.tactile.preprocess,
        tactile_lfd.tactile.ssim,
        tactile_lfd.data.sync,
        tactile_lfd.tactile.features,
        tactile_lfd.data.processed,
    )
) + (Path(__file__),)


def preprocess_episode(episode: EpisodeFile, cfg: Any) -> ProcessedEpisode:
    """Preprocess one episode file (see the module docstring).

    Args:
        episode: An opened episode file.
        cfg: A ``preprocess`` config node or :class:`~tactile_lfd.data.schema.PreprocessConfig`.

    Returns:
        The episode on the ``T`` left tactile frame times.

    Raises:
        EpisodeError: If its data cannot be read.
    """
    t = episode.time(TACTILE[0])
    right = nearest_indices(episode.time(TACTILE[1]), t)
    features = TactileFeatures.from_config(cfg)
    tactile = np.empty((len(t), 2, cfg.image_size, cfg.image_size), dtype=features.dtype)
    ssim = np.empty((len(t), 2), dtype=np.float32)
    for start in range(0, len(t), cfg.chunk_frames):
        rows = slice(start, start + cfg.chunk_frames)
        idx = right[rows]
        right_frames = episode.read(TACTILE[1], slice(idx[0], idx[-1] + 1))[idx - idx[0]]
        features.batch(
            episode.read(TACTILE[0], rows), right_frames, out=(tactile[rows], ssim[rows])
        )
    proprio = interpolate_poses(episode.time(PROPRIO), episode.read(PROPRIO), t)
    source = LABEL if LABEL in episode.stream_names else COMMAND
    command = interpolate_poses(episode.time(source), episode.read(source), t + cfg.command_lead)
    return ProcessedEpisode(
        name=episode.meta.name,
        kind=episode.meta.kind,
        time=t,
        tactile=tactile,
        ssim=ssim,
        proprio=proprio.astype(np.float32),
        action=median_filter_poses(command, cfg.command_median_kernel).astype(np.float32),
    )


def preprocess_dataset(
    src_dir: str | Path,
    cfg_preprocess: Any,
    cache_dir: str | Path,
    names: Sequence[str] | None = None,
    lock_timeout: float | None = None,
    progress: bool = False,
) -> tuple[Path, bool]:
    """Preprocess the good episodes of a dataset folder (all, or those named) into one file.

    Bad episodes (unreadable, malformed, holding a NaN) are logged and listed in the file's
    info (``read_info(path)["skipped"]``), or fail the call if ``cfg_preprocess.strict``;
    so are named episodes the folder lacks. Episodes of the folder that ``names`` leaves
    out (an earlier job's, which asked for more) are not read: the file holds exactly the
    named ones that are there.

    Args:
        src_dir: A dataset folder (see :mod:`tactile_lfd.data.dataset`).
        cfg_preprocess: The ``preprocess`` config node or a
            :class:`~tactile_lfd.data.schema.PreprocessConfig`.
        cache_dir: Folder of the processed files (created if missing).
        names: The episodes to take, by name; ``None``: every episode of the folder.
        lock_timeout: Seconds to wait for another process writing the same file
            (``None``: for ever).
        progress: Show a progress bar over the episodes.

    Returns:
        The processed file (read it with :func:`~tactile_lfd.data.processed.load_processed`)
        and whether it was already there (``True``: nothing was computed).

    Raises:
        ValueError: If no episode is usable, or ``strict`` and one is bad (lists them all).
        EpisodeError: If two files of the folder hold the same episode (naming both).
        LockTimeout: If the wait for the file's lock outlasts ``lock_timeout``.
    """
    cfg = _as_config(cfg_preprocess)
    src_dir = Path(src_dir)
    cache_dir = Path(cache_dir)
    scan = scan_dataset(src_dir)
    bad = list(scan.errors)
    files = scan.files
    if names is not None:
        wanted = set(names)
        files = [p for p in scan.files if scan.names[p] in wanted]
        bad = [err for err in bad if err.path.stem in wanted]
        found = {scan.names[p] for p in files} | {err.path.stem for err in bad}
        bad += [EpisodeError(src_dir / f"{n}{SUFFIX}", "named by the config but not in the "
                             "folder") for n in names if n not in found]
    _raise_if_strict(src_dir, bad, cfg.strict)
    if not files:
        raise _no_usable_episode(src_dir, bad)
    dataset = Dataset(src_dir)
    sources = [{"file": p.name, "sha256": dataset.file_hash(p)} for p in files]
    key = cache_key(sources, cfg)
    path = cache_dir / f"processed-{key[:20]}.h5"
    written = 0

    def write(path: Path) -> None:
        nonlocal written
        with ProcessedWriter(path) as writer, progress_bar(progress) as bar:
            task = bar.add_task(f"preprocess {src_dir.name}", total=len(files))
            for source in files:
                try:
                    with EpisodeFile(source) as episode:
                        writer.add(preprocess_episode(episode, cfg))
                    written += 1
                except EpisodeError as err:
                    log.warning("bad episode: %s", err)
                    bad.append(err)
                    _raise_if_strict(src_dir, [err], cfg.strict)
                bar.advance(task)
            if not written:
                raise _no_usable_episode(src_dir, bad)
            skipped = [{"file": err.path.name, "problem": err.problem} for err in bad]
            info = {"key": key, "src_dir": str(src_dir), "config": asdict(cfg)}
            writer.commit({**info, "sources": sources, "skipped": skipped})

    def reusable(path: Path) -> bool:
        """Whether the file there is whole and of this key; if not, it is logged and redone."""
        try:
            found = read_info(path).get("key")
        except ValueError as error:
            log.warning("recomputing the processed dataset: %s", error)
            return False
        if found != key:
            log.warning("recomputing the processed dataset: %s holds key %s, not %s", path,
                        found, key)
        return found == key

    if cached_file(path, write, reusable, lock_timeout):
        return path, True
    log.info("preprocessed %d episodes of %s into %s", written, src_dir, path)
    return path, False


def cache_key(sources: list[dict[str, str]], cfg: PreprocessConfig) -> str:
    """Hex SHA-256 of the inputs, the keyed settings and the keyed modules' source code."""
    settings = {k: v for k, v in asdict(cfg).items() if k not in NOT_IN_KEY}
    digest = hashlib.sha256(json.dumps([sources, settings], sort_keys=True).encode())
    for source in KEYED_SOURCES:
        digest.update(source.read_bytes())
    return digest.hexdigest()


def _as_config(cfg: Any) -> PreprocessConfig:
    return to_dataclass(cfg, PreprocessConfig)


def _raise_if_strict(src_dir: Path, bad: list[EpisodeError], strict: bool) -> None:
    if bad and strict:
        raise ValueError(
            f"{src_dir}: {len(bad)} bad episode(s) (preprocess.strict=true):"
            + "".join(f"\n  {err}" for err in bad)
        )


def _no_usable_episode(src_dir: Path, bad: list[EpisodeError]) -> ValueError:
    return ValueError(f"{src_dir}: no usable episode" + "".join(f"\n  {err}" for err in bad))
