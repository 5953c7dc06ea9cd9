"""The SQLite run store: one file per campaign output folder, ``DIR/runs.sqlite``.

The runner commits finished runs in batches, one transaction a batch (WAL mode; see
:class:`rsm_tune.runbatch.RunBuffer`).  The store keeps the
campaign it was made for and that campaign's content hash; running a changed
campaign against it is refused.  A lock file (``DIR/.lock``, an exclusive
``flock``) keeps a second ``rsm-tune run`` out of a folder in use; it is taken
before anything in the folder is touched, and the kernel releases it when its
holder dies.  Nothing is ever deleted: ``fresh()`` moves an old store and its outputs aside (into
``DIR/.superseded/TIME/``), and a comparison's runs whose parameters changed stay as ``superseded``.

``params`` are stored with paths relative to the campaign file's folder, and a
run may carry a ``key`` (the hash of what made it: a comparison keys each run by
its arm, effective parameters, scenario and replicate); a design's block-1 run is
keyed by its run id, its place in the run order.  A store that opens only to be
read is never written: ``Store(folder)`` reads through a connection that refuses
writes until a write asks for one (a folder that cannot be written is read
read-only, and only a write is refused, as "FOLDER is read-only"); binding,
migrating and CSV exports write only what differs.

Every write is a transaction, so a full disk ("no space left on device", an
InputError naming the store) leaves the store as it was, and the next run goes
on from there.  Opening checks the store: its tables and their columns, and that
no run is held twice (a run id changed by hand would have a run made and counted
twice); what fails is a "damaged run store", kept as it is.  A store made before a column of
:data:`ADDED_COLUMNS` (a run's key, its process deaths, what its target printed) is read as if it had it,
byte for byte as it is, and its first write adds it.

The parts, by what they do: ``schema`` (the tables, the checks on opening, the migration), ``connection``
(connections, and what SQLite's troubles are said as), ``writing`` (transactions and the runner's
batches), ``meta`` (meta values, the campaign binding), ``adding`` (runs added and matched by key),
``reading`` (the queries and the runs as a DataFrame), ``files`` (runs.csv, atomic writes, ``--fresh``).
:class:`Store` is made of the classes of schema, writing, meta, adding and reading; this module opens,
locks and closes it.
"""
from __future__ import annotations

import errno
import sqlite3
import sys
from pathlib import Path

from ..lock import FolderLock
from ..paths import shown_path
from .adding import Adding, frame_records
from .connection import READ_ONLY_ERRNOS, connect, open_error, os_error, read_connection
from .failed import AllFailed, every_run_failed, failures
from .files import OWN_FILES, SUPERSEDED_FOLDER, csv_columns, fresh, write_csv, write_if_changed
from .meta import Meta
from .reading import Reading, first_error, stored_ok, stored_spec
from .schema import ADDED_COLUMNS, FAILED, FINAL, OK, SCHEMA, SUPERSEDED, TIMEOUT, UNFRAMED, Schema
from .writing import Death, Writing

__all__ = ["ADDED_COLUMNS", "FAILED", "FINAL", "OK", "OWN_FILES", "SCHEMA", "SUPERSEDED", "SUPERSEDED_FOLDER",
           "TIMEOUT", "UNFRAMED", "AllFailed", "Death", "FolderLock", "Store", "claim", "csv_columns",
           "every_run_failed", "failures", "first_error", "frame_records", "fresh", "open_store", "stored_ok",
           "stored_spec", "write_csv", "write_if_changed"]


class Store(Schema, Writing, Meta, Adding, Reading):
    """A campaign's run store.

    ``Store(folder)`` opens an existing folder's store to read: nothing is written
    through it until a method that writes is called, which turns the connection into
    a writing one (a folder that cannot be written is opened read-only, and such a
    write is refused as an InputError naming the folder).  ``Store(folder, write=True)``
    opens it for writing at once; :func:`open_store` creates the folder first;
    :func:`claim` also locks it and ties it to a campaign.  Each write is a
    transaction: a full disk leaves the store as it was before the write.  A store is
    a context manager: ``with Store(folder) as store:`` closes it (and releases its
    lock) on the way out.
    """

    def __init__(self, folder: Path, write: bool = False):
        self.folder = Path(folder)
        self.path = self.folder / "runs.sqlite"
        self._lock: FolderLock | None = None
        self._reading = False  # a read-write connection kept to reads (query_only) until a write asks
        self._read_only = False  # nothing here can be written: a read-only connection, or the lock refused
        self._missing: list[str] = []  # the ADDED_COLUMNS an old store lacks (read through a view until a write)
        existed = self.path.exists()
        try:
            if existed and not write:
                self.con, self._read_only = read_connection(self.path)
                self._reading = not self._read_only
            else:
                self.con = connect(self.path)
        except sqlite3.Error as exc:
            raise open_error(self.path, exc) from None
        try:
            if existed:
                self._check_readable()
            self._check_schema()
            if self._reading:
                self.con.execute("PRAGMA query_only = 1")
            elif not self._read_only:
                self._prepare_writing()
            if existed:
                self._check_run_ids()
        except BaseException as exc:
            self.con.close()
            if isinstance(exc, sqlite3.Error):
                raise self._error(exc, opening=True) from None
            raise

    @property
    def read_only(self) -> bool:
        """Whether nothing can be written here (a read-only folder or file)."""
        return self._read_only

    def lock(self) -> None:
        """Take the folder's exclusive lock, or raise InputError when another run holds it.

        A folder that cannot be written is not locked (nothing can be written there,
        nor through this store: a write then says the folder is read-only).
        """
        if self._lock is None and not self._read_only:
            try:
                self._lock = FolderLock(self.folder)
            except OSError as exc:
                if exc.errno == errno.ENOSPC:
                    raise self.full_error() from None
                if exc.errno not in READ_ONLY_ERRNOS:
                    raise
                self._read_only = True

    def unlock(self) -> None:
        if self._lock is not None:
            self._lock.release()
            self._lock = None

    def close(self) -> None:
        self.unlock()
        self.con.close()

    def __enter__(self) -> "Store":
        return self

    def __exit__(self, *exc) -> None:
        self.close()


def open_store(folder: str | Path) -> Store:
    """Open (creating if needed) the store of an output folder."""
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    return Store(folder)


def claim(folder: str | Path, content_hash: str, meta: dict, fresh_start: bool = False,
          inputs: dict | None = None, inputs_folder: Path | None = None) -> Store:
    """Lock an output folder, then open its store and tie it to one campaign or study.

    The lock comes first: a folder in use is refused before anything in it is
    touched.  With ``fresh_start`` an old store is then moved aside (said on
    stderr).  The lock is released again if opening or binding is refused.  A
    folder that cannot be written, or a full disk, is an InputError.
    """
    folder = Path(folder)
    try:
        folder.mkdir(parents=True, exist_ok=True)
        lock = FolderLock(folder)
    except OSError as exc:
        raise os_error(folder / "runs.sqlite", exc) from None
    try:
        if fresh_start:
            try:
                aside = fresh(folder)
            except OSError as exc:
                raise os_error(folder / "runs.sqlite", exc) from None
            if aside:
                print(f"--fresh: the old store and outputs are in {shown_path(aside)}", file=sys.stderr)
        store = Store(folder, write=True)
    except BaseException:
        lock.release()
        raise
    store._lock = lock
    try:
        store.bind(content_hash, meta, inputs, inputs_folder)
    except BaseException:
        store.close()
        raise
    return store
