"""A dataset folder: one episode file per episode and a ``manifest.json`` indexing them.

::

    <dataset>/
      manifest.json      {"format": "tactile_lfd.dataset", "version": 1, "episodes": {
                            "<name>": {"file", "sha256", "size", "mtime_ns", "kind",
                                       "outcome", "num_frames", "duration"}, ...}}
      <name>.h5          one episode (layout in tactile_lfd.data.episode)

Episode files and the manifest are both written atomically, the manifest after its episode,
under a file lock. A collection that is interrupted leaves whole episodes only; at worst
the last one is missing from the manifest, and :meth:`Dataset.recover` adopts it (and
removes temporary files of dead writers), so a collector resumes by skipping
:meth:`Dataset.names`.

Loading a folder (:func:`scan_dataset`, :func:`load_dataset`) reports each bad episode as
an :class:`~tactile_lfd.data.episode.EpisodeError` and still returns the good ones.
"""

from __future__ import annotations

import hashlib
import json
import logging
from dataclasses import asdict, dataclass
from pathlib import Path

from filelock import FileLock

from tactile_lfd.data.atomic import TEMP_MARK, remove_stale_temps, write_json_atomic
from tactile_lfd.data.episode import TACTILE, Episode, EpisodeError
from tactile_lfd.data.episode_io import DEFAULT_COMPRESSION, EpisodeFile, write_episode

log = logging.getLogger(__name__)

MANIFEST = "manifest.json"
MANIFEST_FORMAT = "tactile_lfd.dataset"
SUFFIX = ".h5"


@dataclass
class ManifestEntry:
    """One episode in ``manifest.json``.

    Attributes:
        file: File name inside the dataset folder.
        sha256: Hex digest of the file's bytes when it was registered.
        size: File size in bytes when hashed.
        mtime_ns: Modification time when hashed (a changed size or time forces a re-hash).
        kind: ``demo`` or ``cae_trial``.
        outcome: ``success``, ``failure`` or ``unknown``.
        num_frames: Number of left tactile frames.
        duration: Seconds from the first to the last left tactile frame.
    """

    file: str
    sha256: str
    size: int
    mtime_ns: int
    kind: str
    outcome: str
    num_frames: int
    duration: float


class Dataset:
    """A folder of episode files with its manifest.

    Args:
        root: The folder.
        create: Create it if missing (else a missing folder is an error).

    Raises:
        FileNotFoundError: If ``root`` does not exist and ``create`` is false.
    """

    def __init__(self, root: str | Path, create: bool = False) -> None:
        self.root = Path(root)
        if create:
            self.root.mkdir(parents=True, exist_ok=True)
        if not self.root.is_dir():
            raise FileNotFoundError(f"dataset folder {self.root} does not exist")
        self._lock = FileLock(str(self.root / f".{MANIFEST}.lock"))

    def path(self, name: str) -> Path:
        """The file of episode ``name``."""
        return self.root / f"{name}{SUFFIX}"

    def entries(self) -> dict[str, ManifestEntry]:
        """The manifest's entries by episode name (empty if there is no manifest yet).

        Raises:
            EpisodeError: If ``manifest.json`` is not a readable manifest (names the file).
        """
        path = self.root / MANIFEST
        if not path.exists():
            return {}
        try:
            payload = json.loads(path.read_text())
            if payload.get("format") != MANIFEST_FORMAT:
                raise ValueError(
                    f"format is {payload.get('format')!r}, expected {MANIFEST_FORMAT!r}"
                )
            return {n: ManifestEntry(**e) for n, e in payload["episodes"].items()}
        except (ValueError, KeyError, TypeError, AttributeError) as err:
            raise EpisodeError(path, f"not a valid manifest: {err}") from None

    def names(self) -> list[str]:
        """Names of the registered episodes, sorted."""
        return sorted(self.entries())

    def add(self, episode: Episode, compression: str = DEFAULT_COMPRESSION) -> Path:
        """Write an in-memory episode into the folder and register it.

        Returns:
            The episode file.
        """
        path = write_episode(self.path(episode.meta.name), episode, compression)
        self.register(path)
        return path

    def register(self, path: Path) -> ManifestEntry:
        """Add (or refresh) a committed episode file in the manifest.

        Raises:
            EpisodeError: If the file is not a valid episode, or the manifest holds its
                episode's name under another file that exists (naming both).
        """
        with EpisodeFile(path) as f:
            name, times = f.meta.name, f.time(TACTILE[0])
            kind, outcome = f.meta.kind, f.meta.outcome
        known = self.entries().get(name)
        if known is not None and known.file != path.name and (self.root / known.file).exists():
            raise duplicate_name(name, self.root / known.file, path)
        stat = path.stat()
        entry = ManifestEntry(
            file=path.name, sha256=file_sha256(path), size=stat.st_size,
            mtime_ns=stat.st_mtime_ns, kind=kind, outcome=outcome, num_frames=len(times),
            duration=float(times[-1] - times[0]) if len(times) else 0.0,
        )  # fmt: skip
        with self._lock:
            entries = self.entries()
            entries[name] = entry
            self._write(entries)
        return entry

    def recover(self) -> list[Path]:
        """Make the folder consistent after an interrupted writer.

        Removes temporary files of dead processes and registers valid episode files that
        are missing from the manifest; bad ones are logged and left alone.

        Returns:
            The episode files adopted into the manifest.
        """
        for tmp in remove_stale_temps(self.root):
            log.warning("removed the partial file %s of an interrupted writer", tmp)
        known = {e.file for e in self.entries().values()}
        adopted = []
        for path in _episode_files(self.root):
            if path.name in known:
                continue
            try:
                self.register(path)
            except EpisodeError as err:
                log.warning("not adopted into the manifest: %s", err)
                continue
            adopted.append(path)
        return adopted

    def file_hash(self, path: Path) -> str:
        """SHA-256 of an episode file: the manifest's, unless the file changed since."""
        stat = path.stat()
        for entry in self.entries().values():
            if entry.file == path.name and (entry.size, entry.mtime_ns) == (
                stat.st_size,
                stat.st_mtime_ns,
            ):
                return entry.sha256
        return file_sha256(path)

    def _write(self, entries: dict[str, ManifestEntry]) -> None:
        payload = {
            "format": MANIFEST_FORMAT,
            "version": 1,
            "episodes": {n: asdict(e) for n, e in sorted(entries.items())},
        }
        write_json_atomic(self.root / MANIFEST, payload)


@dataclass
class DatasetScan:
    """The outcome of checking a dataset folder.

    Attributes:
        files: Episode files whose layout is valid, sorted by name.
        errors: One error per bad episode (the file and the problem).
        names: The episode name each of ``files`` holds (its metadata's), by file.
    """

    files: list[Path]
    errors: list[EpisodeError]
    names: dict[Path, str]


def scan_dataset(root: str | Path) -> DatasetScan:
    """Check every episode of a folder: those in the manifest and any other ``*.h5``.

    Only the layout and timestamps are read (not the frames), so this is fast.

    Raises:
        FileNotFoundError: If the folder does not exist.
        EpisodeError: If its manifest is unreadable, or two files hold episodes of the
            same name (the same episode under two file names: the message names both).
    """
    dataset = Dataset(root)
    listed = {dataset.root / e.file for e in dataset.entries().values()}
    files, errors, names = [], [], {}
    for path in sorted(listed | set(_episode_files(dataset.root))):
        if not path.exists():
            errors.append(EpisodeError(path, f"listed in {MANIFEST} but the file is missing"))
            continue
        try:
            with EpisodeFile(path) as f:
                names[path] = f.meta.name
        except EpisodeError as err:
            errors.append(err)
            continue
        files.append(path)
    first: dict[str, Path] = {}
    for path in files:
        other = first.setdefault(names[path], path)
        if other != path:
            raise duplicate_name(names[path], other, path)
    for err in errors:
        log.warning("bad episode: %s", err)
    return DatasetScan(files, errors, names)


def duplicate_name(name: str, first: Path, second: Path) -> EpisodeError:
    """The error of two files that hold episodes named ``name`` in one dataset."""
    return EpisodeError(second, f"holds episode {name!r}, as does {first}: one episode under "
                                "two file names (remove one of them)")


def remove_if_empty(root: str | Path) -> bool:
    """Delete the dataset folder ``root`` if it holds no episode file; say whether it did.

    Only the folder's own bookkeeping may be left in it (an empty manifest, its lock file,
    temporary files of dead writers); anything else keeps the folder.
    """
    root = Path(root)
    if not root.is_dir():
        return False
    remove_stale_temps(root)
    entries = list(root.iterdir())
    bookkeeping = {MANIFEST, f".{MANIFEST}.lock"}
    if any(p.name not in bookkeeping for p in entries) or _lists_episodes(root):
        return False
    for path in entries:
        path.unlink()
    root.rmdir()
    return True


@dataclass
class DatasetLoad:
    """A dataset folder loaded into memory.

    Attributes:
        episodes: The good episodes, sorted by file name.
        errors: One error per bad episode.
    """

    episodes: list[Episode]
    errors: list[EpisodeError]


def load_dataset(root: str | Path) -> DatasetLoad:
    """Load every good episode of a folder into memory and report the bad ones.

    Meant for small datasets; preprocessing streams files instead (:func:`scan_dataset`).
    """
    scan = scan_dataset(root)
    episodes, errors = [], list(scan.errors)
    for path in scan.files:
        try:
            with EpisodeFile(path) as f:
                episodes.append(f.load())
        except EpisodeError as err:
            log.warning("bad episode: %s", err)
            errors.append(err)
    return DatasetLoad(episodes, errors)


def _lists_episodes(root: Path) -> bool:
    """Whether the manifest of ``root`` lists an episode (or cannot be read)."""
    try:
        return bool(Dataset(root).entries())
    except EpisodeError:
        return True


def file_sha256(path: Path) -> str:
    """Hex SHA-256 of a file's bytes."""
    digest = hashlib.sha256()
    with open(path, "rb") as f:
        for block in iter(lambda: f.read(1 << 20), b""):
            digest.update(block)
    return digest.hexdigest()


def _episode_files(root: Path) -> list[Path]:
    return sorted(p for p in root.glob(f"*{SUFFIX}") if TEMP_MARK not in p.name)
