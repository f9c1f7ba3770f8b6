"""File locks across processes that say who holds them, and give up after a timeout.

:func:`locked` holds ``<path>.lock`` with ``flock`` (released by the kernel when the holder's
process ends, however it ends) and writes its holder into the lock file while it holds it:
``{"pid", "host", "since", "command"}``. A second process waiting for the lock logs who
holds it once, and after ``timeout`` seconds (``data.lock_timeout``) gives up with a
:class:`LockTimeout` naming the lock file and the holder. The lock file stays in place
when released (emptied), so every waiter locks the same inode.
"""

from __future__ import annotations

import fcntl
import json
import logging
import os
import socket
import sys
import time
from collections.abc import Iterator
from contextlib import contextmanager
from datetime import datetime
from pathlib import Path
from typing import Any

log = logging.getLogger(__name__)

POLL_S = 0.2
"""Seconds between two tries of a waiter."""


class LockTimeout(TimeoutError):
    """A lock still held by another process after the time a waiter allows.

    Attributes:
        lock_file: The lock file.
        holder: What the lock file says of its holder (``None``: it says nothing).
    """

    def __init__(self, lock_file: Path, timeout: float, holder: dict[str, Any] | None) -> None:
        self.lock_file = lock_file
        self.holder = holder
        super().__init__(
            f"gave up after {timeout:g} s waiting for the lock {lock_file}, held by "
            f"{describe_holder(holder)} (data.lock_timeout=null waits for ever; if that "
            "process is gone from a shared file system, delete the lock file)"
        )


def describe_holder(holder: dict[str, Any] | None) -> str:
    """A lock holder in words: ``pid 123 on host h since 2026-01-01T10:00:00 (python ...)``."""
    if not holder:
        return "a process that recorded nothing (it may have just taken the lock)"
    return (f"pid {holder.get('pid')} on host {holder.get('host')} since {holder.get('since')} "
            f"({holder.get('command')})")


def read_holder(lock_file: str | Path) -> dict[str, Any] | None:
    """What ``lock_file`` says of its holder; ``None`` if it is free, missing or unreadable."""
    try:
        text = Path(lock_file).read_text()
        holder = json.loads(text) if text else None
    except (OSError, ValueError):
        return None
    return holder if isinstance(holder, dict) else None


@contextmanager
def locked(path: str | Path, timeout: float | None = None) -> Iterator[None]:
    """Hold the lock of ``path`` (the file ``<path>.lock`` beside it), across processes.

    Args:
        path: What the lock protects (a file or folder, which need not exist).
        timeout: Seconds to wait for another holder; ``None``: wait for ever.

    Raises:
        LockTimeout: If another process still holds the lock after ``timeout`` seconds
            (naming the lock file and its holder).
    """
    lock_file = Path(f"{path}.lock")
    lock_file.parent.mkdir(parents=True, exist_ok=True)
    fd = os.open(lock_file, os.O_RDWR | os.O_CREAT, 0o664)
    try:
        _acquire(fd, lock_file, timeout)
        try:
            _record_holder(fd)
            yield
        finally:
            os.ftruncate(fd, 0)
            fcntl.flock(fd, fcntl.LOCK_UN)
    finally:
        os.close(fd)


def _acquire(fd: int, lock_file: Path, timeout: float | None) -> None:
    """Lock ``fd``, waiting (logging the holder once) at most ``timeout`` seconds."""
    start = time.monotonic()
    waiting = False
    while True:
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
            return
        except BlockingIOError:
            pass
        if not waiting:
            log.info("waiting for the lock %s, held by %s", lock_file,
                     describe_holder(read_holder(lock_file)))
            waiting = True
        waited = time.monotonic() - start
        if timeout is not None and waited >= timeout:
            raise LockTimeout(lock_file, timeout, read_holder(lock_file))
        time.sleep(POLL_S if timeout is None else min(POLL_S, timeout - waited))


def _record_holder(fd: int) -> None:
    """Write this process into the held lock file ``fd``."""
    holder = {"pid": os.getpid(), "host": socket.gethostname(),
              "since": datetime.now().isoformat(timespec="seconds"),
              "command": " ".join(sys.argv)[:200]}
    os.ftruncate(fd, 0)
    os.pwrite(fd, json.dumps(holder).encode(), 0)
