"""Atomic file writes: write a temporary file beside the target, then ``os.replace`` it.

A reader (or a process resuming after a crash) sees either the old file or the whole new
one, never a partial write. Temporary files are named ``.<name>.tmp-<pid>-<random>`` so
that :func:`remove_stale_temps` can clean up after interrupted writers.
"""

from __future__ import annotations

import json
import os
import shutil
import uuid
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any, TypeVar

TEMP_MARK = ".tmp-"
_Writer = TypeVar("_Writer", bound="AbortOnExit")


def temp_path(path: Path) -> Path:
    """A unique temporary path in ``path``'s folder (same file system, so rename is atomic)."""
    return path.with_name(f".{path.name}{TEMP_MARK}{os.getpid()}-{uuid.uuid4().hex[:8]}")


def commit(tmp: Path, path: Path) -> None:
    """Flush ``tmp`` to disk and move it onto ``path`` atomically."""
    with open(tmp, "rb") as f:
        os.fsync(f.fileno())
    os.replace(tmp, path)
    dir_fd = os.open(path.parent, os.O_RDONLY)
    try:
        os.fsync(dir_fd)
    finally:
        os.close(dir_fd)


def write_json_atomic(path: Path, payload: Any) -> None:
    """Write ``payload`` as indented JSON to ``path`` atomically."""
    tmp = temp_path(path)
    tmp.write_text(json.dumps(payload, indent=2, sort_keys=True))
    commit(tmp, path)


@contextmanager
def staged(path: Path) -> Iterator[Path]:
    """A temporary path beside ``path`` to write a file or folder into, moved onto it at the end.

    If the block raises, what it wrote is removed and ``path`` never appears.

    Raises:
        FileExistsError: If ``path`` exists (nothing is replaced).
    """
    if path.exists():
        raise FileExistsError(f"{path} exists: remove it or choose another destination")
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = temp_path(path)
    try:
        yield tmp
        os.replace(tmp, path)
    finally:
        if tmp.is_dir():
            shutil.rmtree(tmp)
        else:
            tmp.unlink(missing_ok=True)


def remove_stale_temps(folder: Path, name: str = "*") -> list[Path]:
    """Delete temporary files left in ``folder`` by writers whose process has ended.

    Args:
        folder: Where the temporary files lie.
        name: Only those of the file ``name`` (a glob; default: of every file).

    Returns:
        The removed paths.
    """
    removed = []
    for tmp in folder.glob(f".{name}{TEMP_MARK}*"):
        pid = tmp.name.split(TEMP_MARK)[-1].split("-")[0]
        if pid.isdigit() and not _process_alive(int(pid)):
            tmp.unlink(missing_ok=True)
            removed.append(tmp)
    return removed


def _process_alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True


class AbortOnExit:
    """Mixin for atomic writers used as context managers.

    Leaving the ``with`` block calls :meth:`abort`, which discards what was not committed:
    a writer interrupted by an exception leaves nothing behind, and one that committed
    inside the block has nothing left to discard.
    """

    def abort(self) -> None:
        """Discard the uncommitted write (subclasses implement it)."""
        raise NotImplementedError

    def __enter__(self: _Writer) -> _Writer:
        return self

    def __exit__(self, *exc_info: object) -> None:
        self.abort()
