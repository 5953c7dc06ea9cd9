"""The store's writes: one transaction each, and the runner's news committed in batches.

A store opened to read turns into a writing one at its first write (or refuses it, when nothing in its
folder can be written); a full disk rolls the write back and is an InputError naming the store.
"""
from __future__ import annotations

import sqlite3
import time
from collections import Counter
from contextlib import contextmanager, suppress
from dataclasses import dataclass
from pathlib import Path

from ..contracts import DIED, PROCESS_DEATHS, RUNNING_FILE
from ..errors import InputError
from ..records import Record
from .adding import _to_json
from .connection import RESUME, open_error, results, sqlite_trouble
from .schema import FAILED


@dataclass(frozen=True)
class Death(Record):
    """A run that was executing when its folder's last process died (:meth:`rsm_tune.store.Store.note_death`).

    Attributes
    ----------
    run_id : int
    died : int
        Its deaths so far; at :data:`rsm_tune.contracts.PROCESS_DEATHS` it is failed for good.
    failed : bool
        Whether it is now failed (and never run again).
    fatal : str
        The first line the fault handler wrote (``""`` without one).
    """

    run_id: int
    died: int
    failed: bool
    fatal: str = ""

    def summary(self) -> str:
        """``run 7 killed the process last time (attempt 1 of 2): it runs again`` (the fatal line first in the
        brackets, where there is one)."""
        fatal = f"{self.fatal}; " if self.fatal else ""
        then = f"recorded as failed ({DIED})" if self.failed else "it runs again"
        return (f"run {self.run_id} killed the process last time ({fatal}attempt {self.died} of {PROCESS_DEATHS}): "
                f"{then}")


class Writing:
    """Write transactions, their errors, and the runner's batches (a part of :class:`rsm_tune.store.Store`).

    Uses the store's ``con``, ``folder``, ``path``, ``_reading``, ``_read_only`` and ``_missing``, and its
    ``_prepare_writing`` and ``_migrate`` (:class:`rsm_tune.store.schema.Schema`).
    """

    con: sqlite3.Connection
    folder: Path
    path: Path
    _reading: bool
    _read_only: bool
    _missing: list[str]

    def _writable(self) -> None:
        """Turn a reading store into a writing one, or refuse if nothing here can be written."""
        if self._read_only:
            raise InputError(f"{self.folder} is read-only (cannot write the run store)")
        if self._reading:
            self.con.execute("PRAGMA query_only = 0")
            self._reading = False
            try:
                self._prepare_writing()
            except sqlite3.Error as exc:
                raise self._error(exc) from None

    @contextmanager
    def _writing(self):
        """A write transaction (joined when one is open); a full disk or a read-only folder is an InputError."""
        self._writable()
        if self.con.in_transaction:
            yield self.con
            return
        migrating = bool(self._missing)
        try:
            self.con.execute("BEGIN IMMEDIATE")
            if migrating:
                self._migrate()
            yield self.con
            self.con.execute("COMMIT")
            if migrating:
                self._missing = []
        except BaseException as exc:
            if self.con.in_transaction:  # SQLite may have rolled a full disk's transaction back itself
                try:
                    self.con.execute("ROLLBACK")
                except sqlite3.Error:
                    pass
            if isinstance(exc, sqlite3.Error):
                raise self._error(exc) from None
            raise

    def _error(self, exc: sqlite3.Error, opening: bool = False) -> Exception:
        """What to raise for ``exc``: a full disk, a read-only folder and a damaged store are InputErrors
        (``opening``: and anything else that stops the store from opening)."""
        what = sqlite_trouble(exc)
        if what == "full":
            return self.full_error()
        if what == "read-only":
            return InputError(f"{self.folder} is read-only (cannot write the run store)")
        if what == "damaged" or (opening and not isinstance(exc, sqlite3.OperationalError)):
            return InputError(f"{self.path}: damaged run store ({exc}); {RESUME}")
        return open_error(self.path, exc) if opening else exc

    def full_error(self) -> InputError:
        """The InputError of a full disk: the store's name and how many runs it holds with a result.

        Returns
        -------
        InputError
            ``runs.sqlite: no space left on device (N runs stored); ...``; every write is a
            transaction, so the store holds what it held before the write that failed.
        """
        return InputError(f"{self.path}: no space left on device ({results(self.con)} runs stored); free some "
                          "space and run again: it goes on from the stored runs")

    def mark_started(self, run_id: int, worker: str = "") -> None:
        self.commit_batch([(run_id, time.time(), worker)], [])

    def mark_pending(self, run_id: int) -> None:
        """Put a started run back to ``pending`` (its execution was interrupted)."""
        self.commit_batch([], [], back_to_pending=[run_id])

    def record(self, run_id: int, outcome: dict) -> None:
        """Commit one finished run (status, error, responses, times, worker)."""
        self.commit_batch([], [(run_id, outcome)])

    def commit_batch(self, started: list[tuple], finished: list[tuple], back_to_pending=()) -> None:
        """Commit a batch of the runner's news in one transaction: runs started, runs finished, runs put back.

        Parameters
        ----------
        started : list of (run_id, time, worker)
            Runs handed to an executor (each marked ``running``, its attempts counted), in order.
        finished : list of (run_id, outcome dict)
            Finished runs (status, error, responses, times, worker, and what the target printed: ``stdout``,
            ``stderr``, absent when nothing), applied after ``started``.
        back_to_pending : iterable of int
            Started runs whose execution was interrupted, put back to ``pending`` last.

        A full disk or an interruption leaves the store as it was before the batch.  A run that is both started
        and finished in the batch is one statement's row: its finish counts its attempt.
        """
        starts, ends = Counter(s[0] for s in started), Counter(f[0] for f in finished)
        # a run started once and finished once in the batch: its finish counts the attempt, one statement for
        # the two (the finish set every field the start sets; none is read in between)
        folded = {run_id for run_id, n in starts.items() if n == 1 and ends.get(run_id) == 1}
        with self._writing() as con:  # one statement a kind, in this order (executemany keeps the rows' order)
            con.executemany("UPDATE runs SET status = 'running', attempts = attempts + 1, started = ?, worker = ? "
                            "WHERE run_id = ?", [(t, worker, run_id) for run_id, t, worker in started
                                                 if run_id not in folded])
            for attempt, runs in ((", attempts = attempts + 1", [f for f in finished if f[0] in folded]),
                                  ("", [f for f in finished if f[0] not in folded])):
                con.executemany(
                    "UPDATE runs SET status = ?, error = ?, responses = ?, started = ?, finished = ?, duration = ?, "
                    f"worker = ?, stdout = ?, stderr = ?{attempt} WHERE run_id = ?",
                    [(o["status"], o.get("error"), _to_json(o.get("responses") or {}), o.get("started"),
                      o.get("finished"), o.get("duration"), o.get("worker", ""), o.get("stdout"), o.get("stderr"),
                      run_id) for run_id, o in runs])
            con.executemany("UPDATE runs SET status = 'pending' WHERE run_id = ? AND status = 'running'",
                            [(run_id,) for run_id in back_to_pending])

    def note_death(self) -> Death | None:
        """Fold a death that :class:`RunningMark` noted into the store; what it found, or None.

        The run the file names was executing in this folder's last process when that process died (its call
        never returned): its ``died`` count goes up, and at :data:`PROCESS_DEATHS` it is failed (error
        :data:`DIED`, with the fatal error's first line where the file holds it) and never run again.  The file
        is removed once the store holds the news.

        Returns
        -------
        Death or None
            The run, its deaths so far, whether it is now failed, and the first line the fault handler wrote.
        """
        path = self.folder / RUNNING_FILE
        try:
            text = path.read_bytes()[:4096].decode("utf-8", "replace")
        except OSError:
            return None
        head, _, rest = text.partition("\n")
        row = None
        if head.strip().isdigit():
            row = self.con.execute("SELECT died FROM runs WHERE run_id = ?", (int(head),)).fetchone()
        if row is None:
            with suppress(OSError):
                path.unlink()
            return None
        rid, died = int(head), int(row[0]) + 1
        fatal = next((ln.strip() for ln in rest.splitlines() if ln.strip()), "")[:200]
        failed = died >= PROCESS_DEATHS
        error = f"{DIED} ({died} times" + (f"; {fatal})" if fatal else ")")
        with self._writing() as con:
            con.execute("UPDATE runs SET died = ? WHERE run_id = ?", (died, rid))
            if failed:
                con.execute("UPDATE runs SET status = ?, error = ?, responses = '{}', finished = ? WHERE run_id = ?",
                            (FAILED, error, time.time(), rid))
        with suppress(OSError):
            path.unlink()
        return Death(rid, died, failed, fatal)
