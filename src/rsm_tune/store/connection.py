"""Connections to a run store, and what SQLite's and the file system's troubles are said as.

A full disk, a folder that cannot be written and a damaged file are each an InputError naming the store;
anything else stays the error it is.
"""
from __future__ import annotations

import errno
import sqlite3
from pathlib import Path

from ..errors import InputError
from .schema import FINAL

RESUME = "the store is kept as it is; move it aside (or run with --fresh) to start afresh"
READ_ONLY_ERRNOS = (errno.EACCES, errno.EPERM, errno.EROFS)


def connect(path: Path, uri: str | None = None) -> sqlite3.Connection:
    """A connection to the store at ``path`` (or at ``uri``), in autocommit mode: the store begins its own
    transactions."""
    return sqlite3.connect(uri or path, uri=uri is not None, timeout=30, isolation_level=None)


def read_connection(path: Path) -> tuple[sqlite3.Connection, bool]:
    """A connection to read ``path`` that writes nothing, and whether it is a read-only one.

    The store is opened read-write but kept to reads (SQLite's own ``-wal`` and
    ``-shm`` files come and go with it, as for any reader).  Where that cannot be
    done (a folder or a file that cannot be written, a full disk) it is opened
    read-only: ``mode=ro`` beside a ``-wal`` file (a writer may be at work), else
    ``immutable`` (without a ``-wal`` nobody writes to it, and a read-only
    connection would leave ``-wal`` and ``-shm`` files behind).
    """
    con = None
    try:
        con = connect(path)
        con.execute("SELECT COUNT(*) FROM main.sqlite_master").fetchone()
        return con, False
    except sqlite3.Error as exc:
        if con is not None:
            con.close()
        if sqlite_trouble(exc) not in ("read-only", "full"):
            raise
    wal = path.with_name(path.name + "-wal").exists()
    con = connect(path, f"{path.resolve().as_uri()}?mode=ro" + ("" if wal else "&immutable=1"))
    try:
        con.execute("SELECT COUNT(*) FROM main.sqlite_master").fetchone()
    except BaseException:
        con.close()
        raise
    return con, True


def sqlite_trouble(exc: sqlite3.Error) -> str | None:
    """``full``, ``read-only`` or ``damaged`` for what SQLite says of a full disk, a file or folder it cannot
    write, a damaged file; None for anything else."""
    code = (getattr(exc, "sqlite_errorcode", None) or 0) & 0xFF
    text = str(exc).lower()
    if code == sqlite3.SQLITE_FULL or "database or disk is full" in text:
        return "full"
    if code in (sqlite3.SQLITE_READONLY, sqlite3.SQLITE_CANTOPEN, sqlite3.SQLITE_PERM) or "readonly" in text \
            or "unable to open database file" in text:
        return "read-only"
    if code in (sqlite3.SQLITE_CORRUPT, sqlite3.SQLITE_NOTADB) or "malformed" in text or "not a database" in text:
        return "damaged"
    return None


def open_error(path: Path, exc: sqlite3.Error) -> InputError:
    """The InputError of a store at ``path`` that did not open because of ``exc``."""
    what = sqlite_trouble(exc)
    if what == "damaged":
        return InputError(f"{path}: damaged run store ({exc}); {RESUME}")
    if what == "full":
        return InputError(f"{path}: no space left on device ({_stored_results(path)} runs stored); free some "
                          "space and run again: it goes on from the stored runs")
    if what == "read-only":
        return InputError(f"{path.parent} is read-only (cannot write the run store)")
    return InputError(f"{path}: cannot open the run store ({exc})")


def os_error(path: Path, exc: OSError) -> Exception:
    """An InputError for a full disk or a read-only folder met writing ``path`` (``exc`` itself otherwise)."""
    if exc.errno == errno.ENOSPC:
        if path.name == "runs.sqlite":
            return open_error(path, sqlite3.OperationalError("database or disk is full"))
        return InputError(f"{path}: no space left on device; free some space and run again")
    if exc.errno in READ_ONLY_ERRNOS:
        what = "the run store" if path.name == "runs.sqlite" else path.name
        return InputError(f"{path.parent} is read-only (cannot write {what})")
    return exc


def results(con: sqlite3.Connection) -> int:
    """How many runs have a result (ok, failed or timed out) in the store of ``con``."""
    try:
        q = f"SELECT COUNT(*) FROM runs WHERE status IN ({', '.join('?' * len(FINAL))})"
        return int(con.execute(q, tuple(FINAL)).fetchone()[0])
    except sqlite3.Error:
        return 0


def _stored_results(path: Path) -> int | str:
    if not path.is_file():
        return 0
    try:
        con, _ = read_connection(path)
    except sqlite3.Error:
        return "?"
    try:
        return results(con)
    finally:
        con.close()
