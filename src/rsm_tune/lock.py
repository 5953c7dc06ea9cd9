"""The exclusive lock of an output folder: ``DIR/.lock``, an ``flock`` taken before anything in it is touched.

The kernel drops a ``flock`` when every descriptor of it is closed, so the lock
goes with its holder; worker processes close their inherited copy
(:func:`close_inherited_locks`), so that no worker can keep it.
"""
from __future__ import annotations

import fcntl
import os
import time
from pathlib import Path

from .errors import InputError

#: seconds the lock of an ended run is waited for while its leftover workers (which die with it) still hold it
LEFTOVER_WAIT_S = 5.0


class FolderLock:
    """The exclusive ``flock`` of an output folder's ``.lock`` file, taken at construction.

    The kernel drops a ``flock`` when every descriptor of it is closed, so the
    lock goes with its holder; worker processes close their inherited copy
    (:func:`close_inherited_locks`), so that no worker can keep it.
    """

    held: list = []

    def __init__(self, folder: Path):
        self.folder = Path(folder)
        fd = os.open(self.folder / ".lock", os.O_RDWR | os.O_CREAT | os.O_CLOEXEC, 0o644)
        holder = _take(fd)
        if holder is not None and holder.isdigit() and not _alive(int(holder)):
            # the holder has ended and its workers still hold the lock: they die with it, within moments
            deadline = time.monotonic() + LEFTOVER_WAIT_S
            while holder is not None and time.monotonic() < deadline:
                time.sleep(0.05)
                holder = _take(fd)
        if holder is not None:
            os.close(fd)
            if holder.isdigit() and not _alive(int(holder)):
                raise InputError(f"{self.folder}: locked by leftover worker processes of an rsm-tune run "
                                 f"(pid {holder}) that has ended; they stop by themselves within seconds, "
                                 "then run again") from None
            raise InputError(f"{self.folder}: in use by another rsm-tune run (pid {holder or 'unknown'}); "
                             "wait for it to finish") from None
        os.ftruncate(fd, 0)
        os.write(fd, str(os.getpid()).encode())
        self.fd = fd
        FolderLock.held.append(fd)

    def release(self) -> None:
        if self.fd is not None:
            fcntl.flock(self.fd, fcntl.LOCK_UN)
            os.close(self.fd)
            if self.fd in FolderLock.held:
                FolderLock.held.remove(self.fd)
            self.fd = None


def close_inherited_locks() -> None:
    """In a forked worker: close the copies of the parent's lock descriptors (without unlocking)."""
    for fd in FolderLock.held:
        try:
            os.close(fd)
        except OSError:
            pass
    FolderLock.held = []


def _take(fd: int) -> str | None:
    """Take the ``flock`` of ``fd``: None when taken, else the pid its holder wrote (as text)."""
    try:
        fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
    except BlockingIOError:
        os.lseek(fd, 0, os.SEEK_SET)
        return os.read(fd, 64).decode(errors="replace").strip()
    return None


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True
