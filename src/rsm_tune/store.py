"""The SQLite run store: one file per campaign output folder, ``DIR/runs.sqlite``.

The runner commits finished runs in batches, one transaction a batch (WAL mode; see
:class:`rsm_tune.runner.RunBuffer`).  The store keeps the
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
"""
from __future__ import annotations

import csv
import errno
import hashlib
import io
import json
import math
import os
import sqlite3
import sys
import time
from contextlib import contextmanager, suppress
from functools import lru_cache
from pathlib import Path
from typing import Iterable

import pandas as pd

from .contracts import DIED, OUTCOMES, PROCESS_DEATHS, RUNNING_FILE, RunStatus
from .errors import InputError
from .lock import FolderLock
from .paths import relative, shown_path

SCHEMA = """
CREATE TABLE IF NOT EXISTS meta (key TEXT PRIMARY KEY, value TEXT);
CREATE TABLE IF NOT EXISTS runs (
    run_id INTEGER PRIMARY KEY,
    kind TEXT NOT NULL DEFAULT 'design',
    std_order INTEGER, run_order INTEGER, point_type TEXT, replicate INTEGER, scenario TEXT,
    coded TEXT, actual TEXT, params TEXT,
    status TEXT NOT NULL DEFAULT 'pending',
    error TEXT, responses TEXT,
    started REAL, finished REAL, duration REAL, worker TEXT,
    attempts INTEGER NOT NULL DEFAULT 0,
    arm TEXT,
    key TEXT,
    died INTEGER NOT NULL DEFAULT 0,
    stdout TEXT, stderr TEXT
);
CREATE INDEX IF NOT EXISTS runs_status ON runs(kind, status);
"""
FINAL = OUTCOMES
SUPERSEDED = RunStatus.SUPERSEDED.value
#: columns of ``runs`` that stores made before them lack, with how they are added (and read meanwhile)
ADDED_COLUMNS = {"key": ("TEXT", "NULL"), "died": ("INTEGER NOT NULL DEFAULT 0", "0"), "stdout": ("TEXT", "NULL"),
                 "stderr": ("TEXT", "NULL")}
#: columns left out of :meth:`Store.frame` (whose response columns they would shadow: a response may be named so):
#: what a run's target printed, and how often its process died running it
UNFRAMED = ("died", "stdout", "stderr")

#: files an output folder holds that rsm-tune itself writes (anything else there is the user's)
OWN_FILES = {"runs.sqlite", "runs.sqlite-wal", "runs.sqlite-shm", "runs.csv", "campaign.yaml", "analysis.json",
             "optimum.json", "confirmation.json", "validation.json", "tuned.yaml", "report.html", "report.md",
             "comparison.json", "tuners.json", "optuna.sqlite", "manifest.json", ".lock", "steepest.json",
             "evaluation.json", "benchmark.db", RUNNING_FILE}

#: the folder inside an output folder where ``--fresh`` puts the old store and outputs, one subfolder a time
SUPERSEDED_FOLDER = ".superseded"
OK, FAILED, TIMEOUT = RunStatus.OK.value, RunStatus.FAILED.value, RunStatus.TIMEOUT.value
_RESUME = "the store is kept as it is; move it aside (or run with --fresh) to start afresh"


class Store:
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
                self.con, self._read_only = _read_connection(self.path)
                self._reading = not self._read_only
            else:
                self.con = _connect(self.path)
        except sqlite3.Error as exc:
            raise _open_error(self.path, exc) from None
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

    def _check_readable(self) -> None:
        ok = self.con.execute("PRAGMA quick_check").fetchone()[0]
        if ok != "ok":
            raise sqlite3.DatabaseError(ok)

    def _check_schema(self) -> None:
        """Refuse a store that lost a table or a column (an old store without the :data:`ADDED_COLUMNS` is migrated:
        read as if it had them, given them by its first write)."""
        tables = {r[0] for r in self.con.execute("SELECT name FROM main.sqlite_master WHERE type = 'table'")}
        if not tables:
            self._writable()
            self.con.executescript(SCHEMA)
            return
        if not {"meta", "runs"} <= tables:  # a store that lost a table is not re-created empty
            missing = sorted({"meta", "runs"} - tables)
            raise sqlite3.DatabaseError(f"its {' and '.join(missing)} table is missing")
        for table, wanted in _columns().items():
            have = {r[1] for r in self.con.execute(f"PRAGMA main.table_info({table})")}
            missing = [c for c in wanted if c not in have]
            lost = [c for c in missing if table != "runs" or c not in ADDED_COLUMNS]
            if lost:
                raise sqlite3.DatabaseError(f"table {table} lacks column {lost[0]}")
            if table == "runs" and missing:  # read as if migrated (not a byte written); the first write migrates
                given = ", ".join(f"{ADDED_COLUMNS[c][1]} AS {c}" for c in missing)
                self.con.execute(f"CREATE TEMP VIEW runs AS SELECT *, {given} FROM main.runs")
                self._missing = missing

    def _prepare_writing(self) -> None:
        self.con.execute("PRAGMA synchronous=NORMAL")
        if self.con.execute("PRAGMA journal_mode").fetchone()[0].lower() != "wal":
            self.con.execute("PRAGMA journal_mode=WAL")

    def _migrate(self) -> None:
        """Give an old store the :data:`ADDED_COLUMNS` it lacks (inside the first write's transaction: a store
        that is only read, or opened to write and then not written, such as a finished campaign's, stays byte
        for byte as it was)."""
        self.con.execute("DROP VIEW temp.runs")
        for c in self._missing:
            self.con.execute(f"ALTER TABLE main.runs ADD COLUMN {c} {ADDED_COLUMNS[c][0]}")

    def _check_run_ids(self) -> None:
        """Refuse a store where one run is held twice, or a design run's id is not its run order.

        A block-1 design run is keyed by its run id, which is its place in the run order
        (:func:`rsm_tune.campaign.build_runs`); a run id changed by hand would have the run
        made and counted twice.  A keyed run is held once per key.
        """
        row = self.con.execute(
            f"SELECT run_id, run_order FROM runs WHERE {_BLOCK1} AND run_id != run_order LIMIT 1").fetchone()
        if row:
            raise sqlite3.DatabaseError(f"design run {row[0]} is in run order {row[1]}: its run id was changed "
                                        "(a design run's id is its run order)")
        row = self.con.execute(
            f"SELECT GROUP_CONCAT(run_id, ', '), std_order, replicate, scenario FROM runs WHERE {_BLOCK1} "
            "GROUP BY std_order, replicate, scenario HAVING COUNT(*) > 1 LIMIT 1").fetchone()
        if row:
            raise sqlite3.DatabaseError(f"runs {row[0]} are one design run (std_order {row[1]}, replicate "
                                        f"{row[2]}, scenario '{row[3] or ''}'): a run id was changed")
        row = self.con.execute("SELECT GROUP_CONCAT(run_id, ', '), kind FROM runs WHERE key IS NOT NULL "
                               "GROUP BY kind, key HAVING COUNT(*) > 1 LIMIT 1").fetchone()
        if row:
            raise sqlite3.DatabaseError(f"{row[1]} runs {row[0]} have one key: a run was copied or its id changed")

    # -- writing ----------------------------------------------------------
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
        what = _sqlite_trouble(exc)
        if what == "full":
            return self.full_error()
        if what == "read-only":
            return InputError(f"{self.folder} is read-only (cannot write the run store)")
        if what == "damaged" or (opening and not isinstance(exc, sqlite3.OperationalError)):
            return InputError(f"{self.path}: damaged run store ({exc}); {_RESUME}")
        return _open_error(self.path, exc) if opening else exc

    def full_error(self) -> InputError:
        """The InputError of a full disk: the store's name and how many runs it holds with a result.

        Returns
        -------
        InputError
            ``runs.sqlite: no space left on device (N runs stored); ...``; every write is a
            transaction, so the store holds what it held before the write that failed.
        """
        return InputError(f"{self.path}: no space left on device ({_results(self.con)} runs stored); free some "
                          "space and run again: it goes on from the stored runs")

    # -- meta -------------------------------------------------------------
    def get_meta(self, key: str, default=None):
        row = self.con.execute("SELECT value FROM meta WHERE key = ?", (key,)).fetchone()
        if not row:
            return default
        try:
            return json.loads(row[0])
        except (TypeError, ValueError, RecursionError):  # RecursionError: JSON nested beyond Python's stack
            raise InputError(f"{self.path}: damaged run store (meta '{key}' is not JSON); {_RESUME}") from None

    def set_meta(self, key: str, value) -> None:
        """Write a meta value, only when it differs from the stored one."""
        text = json.dumps(value, default=str)
        row = self.con.execute("SELECT value FROM meta WHERE key = ?", (key,)).fetchone()
        if row is None or row[0] != text:
            with self._writing() as con:
                con.execute("INSERT OR REPLACE INTO meta VALUES (?, ?)", (key, text))

    def bind(self, campaign_hash: str, campaign: dict, inputs: dict | None = None,
             inputs_folder: Path | None = None) -> None:
        """Tie the store to a campaign, or refuse if it was made for a different one.

        ``inputs`` (``{file relative to inputs_folder: digest}``, see :func:`rsm_tune.paths.file_marks`) is
        kept, so that a later refusal can name the file whose content (or geometry) changed."""
        old = self.get_meta("campaign_hash")
        if old is not None and old != campaign_hash:
            raise self.changed_error(inputs, inputs_folder,
                                     f"made for a different campaign (hash {old}, this one is {campaign_hash})")
        if old is None:
            self.set_meta("campaign_hash", campaign_hash)
            self.set_meta("created", time.strftime("%Y-%m-%dT%H:%M:%S"))
        self.set_meta("campaign", campaign)
        if inputs is not None:
            self.set_meta("inputs", inputs)

    def changed_error(self, inputs: dict | None, inputs_folder: Path | None, otherwise: str) -> InputError:
        """The refusal of a store whose campaign changed: naming the first input file whose digest differs
        from the one stored with the runs (``its geometry changed`` for a target's ``geometry:`` digest),
        else ``otherwise``; with both ways out."""
        ways = "run with --fresh to put the old store aside, or give the campaign another output: folder"
        stored = self.get_meta("inputs")
        if isinstance(stored, dict) and isinstance(inputs, dict):
            changed = [f for f in sorted(set(stored) | set(inputs)) if stored.get(f) != inputs.get(f)]
            if changed and all(f in stored and f in inputs for f in changed):
                f = changed[0]
                kind = str(inputs[f]).partition(":")[0] if ":" in str(inputs[f]) else "content"
                kind = kind if kind != "sha256" else "content"
                more = f" (and {len(changed) - 1} more)" if len(changed) > 1 else ""
                shown = shown_path(Path(inputs_folder) / f) if inputs_folder is not None else f
                return InputError(f"{shown}: its {kind} changed since the runs in {self.path}{more}; {ways}")
        return InputError(f"{self.path}: {otherwise}; {ways}")

    # -- locking ----------------------------------------------------------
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
                if exc.errno not in _READ_ONLY_ERRNOS:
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

    # -- runs -------------------------------------------------------------
    def add_runs(self, runs: pd.DataFrame, factor_names: list[str], kind: str = "design",
                 base: Path | None = None) -> None:
        """Insert the runs not yet in the store (by run_id).

        ``base``: the campaign file's folder; paths below it are stored relative to it.
        A block-1 design run (no key, no arm) must be stored as the design point it is
        (its standard order, replicate and scenario) under its run id, and under no
        other: a store whose run ids were changed is refused as damaged (its runs would
        be made, and counted, twice).
        """
        have = {r[0] for r in self.con.execute("SELECT run_id FROM runs")}
        records = frame_records(runs)
        new = [r for r in records if int(r["run_id"]) not in have]
        if kind == "design":
            self._check_design_points(records)
        if not new:
            return
        with self._writing() as con:
            self._insert(con, new, factor_names, kind, base)

    def _check_design_points(self, records: list[dict]) -> None:
        """Refuse block-1 design runs whose design point the store holds under another run id."""
        mine = [r for r in records if _blank(r.get("key")) and _blank(r.get("arm"))]
        if not mine:
            return
        stored = {rid: (so, rep, sc or "") for rid, so, rep, sc in self.con.execute(
            f"SELECT run_id, std_order, replicate, scenario FROM runs WHERE {_BLOCK1}")}
        where = {point: rid for rid, point in stored.items()}
        for r in mine:
            rid, point = int(r["run_id"]), (int(r["std_order"]), int(r["replicate"]), r["scenario"] or "")
            held = stored.get(rid)
            other = where.get(point)
            if held not in (None, point) or other not in (None, rid):
                said = (f"run {rid} holds std_order {held[0]}, replicate {held[1]}, scenario '{held[2]}'"
                        if held not in (None, point) else f"run {other} holds run {rid}'s design point")
                raise InputError(f"{self.path}: damaged run store ({said}: a run id was changed; the design has "
                                 f"run {rid} at std_order {point[0]}, replicate {point[1]}, scenario "
                                 f"'{point[2]}'); {_RESUME}")

    @staticmethod
    def _insert(con: sqlite3.Connection, records: list[dict], factor_names: list[str], kind: str,
                base: Path | None) -> None:
        rows, made = [], {}
        coded = [f"{f}_coded" for f in factor_names]
        for r in records:
            params = r["params"] if base is None else _relative_params(r["params"], base, made)
            rows.append((int(r["run_id"]), kind, int(r["std_order"]), int(r["run_order"]), r.get("point_type"),
                         int(r["replicate"]), r["scenario"], _to_json({f: r[c] for f, c in zip(factor_names, coded)}),
                         _to_json({f: r[f] for f in factor_names}), _params_json(params), r.get("arm"),
                         r.get("key")))
        con.executemany("INSERT INTO runs (run_id, kind, std_order, run_order, point_type, replicate, "
                        "scenario, coded, actual, params, arm, key) VALUES (?,?,?,?,?,?,?,?,?,?,?,?)", rows)

    def sync_keyed(self, runs: pd.DataFrame, kind: str = "design", base: Path | None = None) -> pd.DataFrame:
        """Match runs that carry a ``key`` with the stored ones; returns ``runs`` with their run ids.

        A stored run whose key is wanted keeps its run id (and its result); a
        wanted key that is not stored becomes a new run (one run for a key wanted
        twice); a stored run whose key is no longer wanted is marked ``superseded``
        (kept, with its responses), and comes back (``ok`` if it had succeeded, else
        to run again) if its key is wanted again.  All of it is one transaction.
        """
        stored = {k: (rid, st, err) for rid, k, st, err in self.con.execute(
            "SELECT run_id, key, status, error FROM runs WHERE kind = ?", (kind,))}
        wanted = set(runs["key"])
        gone = [(rid,) for k, (rid, st, _) in stored.items() if k not in wanted and st != SUPERSEDED]
        back = [((OK if err is None else FAILED), rid) for k, (rid, st, err) in stored.items()
                if k in wanted and st == SUPERSEDED]
        runs = runs.copy()
        nxt = self.next_run_id()
        order = (self.con.execute("SELECT MAX(run_order) FROM runs").fetchone()[0] or 0) + 1
        ids, new, given = [], [], {}
        for i, k in enumerate(runs["key"]):
            if k in stored:
                ids.append(stored[k][0])
            elif k in given:
                ids.append(given[k])
            else:
                given[k] = nxt
                ids.append(nxt)
                new.append(i)
                nxt += 1
        runs["run_id"] = ids
        runs.loc[runs.index[new], "run_order"] = list(range(order, order + len(new)))
        if back or gone or new:
            with self._writing() as con:
                con.executemany("UPDATE runs SET status = ? WHERE run_id = ?", back)
                con.executemany(f"UPDATE runs SET status = '{SUPERSEDED}' WHERE run_id = ?", gone)
                self._insert(con, frame_records(runs.iloc[new]), [], kind, base)
        return runs

    def ensure_keyed(self, runs: pd.DataFrame, kind: str, base: Path | None = None,
                     factor_names: list[str] | None = None) -> list[int]:
        """The run ids of ``runs`` (each with a ``key``): stored ones keep theirs, new ones are added with
        the next free run ids and run order (and their ``factor_names`` settings, as :meth:`add_runs`).

        Unlike :meth:`sync_keyed`, nothing else is touched: for runs that are asked for a
        few at a time (a sequential tuner's evaluations, a path's steps, an augmentation's block).
        A key asked for twice is one run.
        """
        keys = list(runs["key"])
        marks = ",".join("?" * len(keys))
        stored = dict(self.con.execute(f"SELECT key, run_id FROM runs WHERE kind = ? AND key IN ({marks})",
                                       (kind, *keys)).fetchall()) if keys else {}
        first = {k: i for i, k in reversed(list(enumerate(keys)))}
        new = [i for i, k in enumerate(keys) if k not in stored and first[k] == i]
        if new:
            nxt = self.next_run_id()
            order = (self.con.execute("SELECT MAX(run_order) FROM runs").fetchone()[0] or 0) + 1
            rows = runs.iloc[new].copy()
            rows["run_id"] = range(nxt, nxt + len(new))
            rows["run_order"] = range(order, order + len(new))
            with self._writing() as con:
                self._insert(con, frame_records(rows), factor_names or [], kind, base)
            stored.update(zip(rows["key"], rows["run_id"]))
        return [int(stored[k]) for k in keys]

    def outcomes(self, run_ids) -> dict[int, tuple[str, dict]]:
        """``run_id -> (status, responses)`` of the given runs."""
        ids = [int(i) for i in run_ids]
        if not ids:
            return {}
        marks = ",".join("?" * len(ids))
        cur = self.con.execute(f"SELECT run_id, status, responses FROM runs WHERE run_id IN ({marks})", ids)
        return {r[0]: (r[1], self._json(r[2], "responses")) for r in cur}

    def next_run_id(self) -> int:
        return (self.con.execute("SELECT MAX(run_id) FROM runs").fetchone()[0] or 0) + 1

    def pending(self, kind: str = "design", failed: bool = True) -> list[dict]:
        """Runs of ``kind`` that still need running, in run order: unfinished ones, and failed or timed-out
        ones unless ``failed`` is False (a comparison keeps a planner's failure as its outcome)."""
        cur = self._pending("run_id, params, attempts", kind, failed)
        return [{"run_id": r[0], "params": self._json(r[1], "params"), "attempts": r[2]} for r in cur]

    def _pending(self, columns: str, kind: str, failed: bool):
        """A run that killed the process :data:`PROCESS_DEATHS` times is failed for good: never pending again."""
        done = (OK, SUPERSEDED) if failed else (OK, SUPERSEDED, FAILED, TIMEOUT)
        return self.con.execute(f"SELECT {columns} FROM runs WHERE kind = ? AND status NOT IN "
                                f"({', '.join('?' * len(done))}) AND died < ? ORDER BY run_order, run_id",
                                (kind, *done, PROCESS_DEATHS))

    def pending_runs(self, params: dict, kind: str = "design", failed: bool = True) -> list[dict]:
        """The runs of ``kind`` still to make (see :meth:`pending`) among ``params`` (run id -> the caller's
        parameters, with resolved paths: the store keeps them relative), as ``{run_id, params}`` for the
        runner."""
        return [{"run_id": r[0], "params": params[r[0]]} for r in self._pending("run_id", kind, failed)
                if r[0] in params]

    def _json_column(self, texts, what: str) -> list:
        """Each of ``texts`` read as :meth:`_json` reads it, in one parse of them all (one a row where that fails)."""
        texts = [t if isinstance(t, str) else "{}" for t in texts]
        try:
            values = json.loads("[" + ",".join(texts) + "]")
            if len(values) == len(texts):
                return values
        except (ValueError, RecursionError):
            pass
        return [self._json(t, what) for t in texts]

    def _json(self, text, what: str):
        try:
            return json.loads(text) if isinstance(text, str) else {}
        except (ValueError, RecursionError):
            raise InputError(f"{self.path}: damaged run store (a run's {what} is not JSON); {_RESUME}") from None

    def digest(self, kind: str | None = None, scenarios=None) -> str:
        """A hash of the runs' (of one kind, or all; on the named ``scenarios``, or all) identity, status and
        responses: what outputs are made of."""
        h = hashlib.sha256()
        where = ([("kind = ?", (kind,))] if kind else []) + (
            [(f"scenario IN ({', '.join('?' * len(scenarios))})", tuple(scenarios))] if scenarios is not None else [])
        q = ("SELECT run_id, kind, key, scenario, replicate, actual, status, error, responses FROM runs"
             + (" WHERE " + " AND ".join(w for w, _ in where) if where else "") + " ORDER BY run_id")
        for row in self.con.execute(q, tuple(v for _, args in where for v in args)):
            h.update(repr(row).encode())
        return h.hexdigest()[:16]

    def executed_since(self, t: float, kind: str | None = None) -> int:
        """How many runs (of ``kind``) finished at or after time ``t``."""
        q = "SELECT COUNT(*) FROM runs WHERE finished >= ?" + (" AND kind = ?" if kind else "")
        return int(self.con.execute(q, (t, kind) if kind else (t,)).fetchone()[0])

    def results_date(self) -> str | None:
        """When the stored results were made: the finish time of the last run, ISO 8601 (local time)."""
        last = self.con.execute(f"SELECT MAX(finished) FROM runs WHERE status != '{SUPERSEDED}'").fetchone()[0]
        return None if last is None else time.strftime("%Y-%m-%dT%H:%M:%S", time.localtime(last))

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

        A full disk or an interruption leaves the store as it was before the batch.

        Parameters
        ----------
        started : list of (run_id, time, worker)
            Runs handed to an executor (each marked ``running``, its attempts counted), in order.
        finished : list of (run_id, outcome dict)
            Finished runs (status, error, responses, times, worker, and what the target printed: ``stdout``,
            ``stderr``, absent when nothing), applied after ``started``.
        back_to_pending : iterable of int
            Started runs whose execution was interrupted, put back to ``pending`` last.
        """
        with self._writing() as con:
            for run_id, t, worker in started:
                con.execute("UPDATE runs SET status = 'running', attempts = attempts + 1, started = ?, worker = ? "
                            "WHERE run_id = ?", (t, worker, run_id))
            for run_id, o in finished:
                con.execute(
                    "UPDATE runs SET status = ?, error = ?, responses = ?, started = ?, finished = ?, duration = ?, "
                    "worker = ?, stdout = ?, stderr = ? WHERE run_id = ?",
                    (o["status"], o.get("error"), json.dumps(o.get("responses") or {}), o.get("started"),
                     o.get("finished"), o.get("duration"), o.get("worker", ""), o.get("stdout"), o.get("stderr"),
                     run_id))
            for run_id in back_to_pending:
                con.execute("UPDATE runs SET status = 'pending' WHERE run_id = ? AND status = 'running'", (run_id,))

    def progress(self) -> tuple[int, int]:
        """(finished, total): the runs of every kind with an outcome (or superseded), and all runs."""
        done, total = self.con.execute(
            f"SELECT SUM(status IN ({', '.join('?' * 4)})), COUNT(*) FROM runs", (*FINAL, SUPERSEDED)).fetchone()
        return int(done or 0), int(total or 0)

    def counts(self, kind: str = "design") -> dict[str, int]:
        cur = self.con.execute("SELECT status, COUNT(*) FROM runs WHERE kind = ? GROUP BY status", (kind,))
        return dict(cur.fetchall())

    def with_status(self, statuses: list[str], kind: str = "design") -> list[dict]:
        """The runs of ``kind`` in one of ``statuses``, in run order: run_id, actual (factor values), status, error,
        and what the target printed (``stdout``, ``stderr``: None when nothing)."""
        cur = self.con.execute(f"SELECT run_id, actual, status, error, stdout, stderr FROM runs WHERE kind = ? AND "
                               f"status IN ({', '.join('?' * len(statuses))}) ORDER BY run_order, run_id",
                               (kind, *statuses))
        return [{"run_id": r[0], "actual": self._json(r[1], "factor values"), "status": r[2], "error": r[3],
                 "stdout": r[4], "stderr": r[5]} for r in cur]

    def note_death(self) -> dict | None:
        """Fold a death that :class:`RunningMark` noted into the store; what it found, or None.

        The run the file names was executing in this folder's last process when that process died (its call
        never returned): its ``died`` count goes up, and at :data:`PROCESS_DEATHS` it is failed (error
        :data:`DIED`, with the fatal error's first line where the file holds it) and never run again.  The file
        is removed once the store holds the news.

        Returns
        -------
        dict or None
            ``{"run_id", "died", "failed", "fatal"}``: the run, its deaths so far, whether it is now failed, and
            the first line the fault handler wrote (``""`` without one).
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
        return {"run_id": rid, "died": died, "failed": failed, "fatal": fatal}

    def frame(self, kind: str | None = "design") -> pd.DataFrame:
        """All runs (of one kind, or all) as a DataFrame with factor and response columns expanded (what the
        targets printed, and the deaths, left out: see :meth:`with_status` and :meth:`note_death`)."""
        cols = ", ".join(c for c in _columns()["runs"] if c not in UNFRAMED)
        q = f"SELECT {cols} FROM runs" + (" WHERE kind = ?" if kind else "") + " ORDER BY run_order, run_id"
        df = pd.read_sql_query(q, self.con, params=(kind,) if kind else ())
        if df.empty:
            return df
        coded = pd.DataFrame(self._json_column(df["coded"], "coded values"), index=df.index).add_suffix("_coded")
        actual = pd.DataFrame(self._json_column(df["actual"], "factor values"), index=df.index)
        resp = pd.DataFrame(self._json_column(df["responses"], "responses"), index=df.index)
        out = pd.concat([df.drop(columns=["coded", "actual", "responses"]), actual, coded, resp], axis=1)
        return out.loc[:, ~out.columns.duplicated()]


def first_error(runs: pd.DataFrame) -> str:
    """The first line of the first error among ``runs`` (a store frame's rows), or ``""``."""
    if runs.empty or "error" not in runs:
        return ""
    errors = [e for e in runs.loc[runs.status != RunStatus.OK, "error"] if isinstance(e, str) and e]
    return errors[0].splitlines()[0] if errors else ""


def every_run_failed(runs: pd.DataFrame, stage: str | None = None) -> dict | None:
    """``{"runs", "error", "text"}`` (and ``"stage"`` when given) when there are ``runs`` (a store frame's
    rows) and not one of them succeeded, else None.

    The text is what a report row says in place of a number: ``failed: N of N runs (stage); the first
    error: ...``.  A set of failed runs is never a number.
    """
    if runs.empty or (runs.status == RunStatus.OK).any():
        return None
    n, error = int(len(runs)), first_error(runs)
    text = f"failed: {n} of {n} runs" + (f" ({stage})" if stage else "") + (
        f"; the first error: {error}" if error else "")
    return {"runs": n, **({"stage": stage} if stage else {}), "error": error, "text": text}


def stored_ok(folder: str | Path, run_ids, kind: str = "design") -> int:
    """How many of ``run_ids`` an output folder's store already holds as ``ok`` (read-only; 0 without a store)."""
    path = Path(folder) / "runs.sqlite"
    if not path.is_file():
        return 0
    try:
        con, _ = _read_connection(path)
        try:
            ok = {r[0] for r in con.execute("SELECT run_id FROM runs WHERE kind = ? AND status = ?", (kind, OK))}
        finally:
            con.close()
    except sqlite3.Error:
        return 0  # opening it properly will say what is wrong
    return len(ok & {int(i) for i in run_ids})


def stored_spec(folder: str | Path) -> dict | None:
    """The campaign spec an output folder's store records (read-only; None without a store or a spec)."""
    path = Path(folder) / "runs.sqlite"
    if not path.is_file():
        return None
    try:
        con, _ = _read_connection(path)
        try:
            row = con.execute("SELECT value FROM meta WHERE key = 'campaign'").fetchone()
        finally:
            con.close()
        meta = json.loads(row[0]) if row else None
    except (sqlite3.Error, ValueError, RecursionError):
        return None  # opening it properly will say what is wrong
    return meta.get("spec") if isinstance(meta, dict) and isinstance(meta.get("spec"), dict) else None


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
        raise _os_error(folder / "runs.sqlite", exc) from None
    try:
        if fresh_start:
            try:
                aside = fresh(folder)
            except OSError as exc:
                raise _os_error(folder / "runs.sqlite", exc) from None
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


def fresh(folder: str | Path) -> Path | None:
    """Put an existing store and every output rsm-tune wrote beside it (:data:`OWN_FILES` but the lock, and
    ``figures/``) aside, in one new folder ``DIR/.superseded/YYYY-MM-DDTHH-MM-SS/``; returns it, or None when
    there is no store.  Files that are not rsm-tune's stay where they are."""
    folder = Path(folder)
    if not (folder / "runs.sqlite").exists():
        return None
    stamp = time.strftime("%Y-%m-%dT%H-%M-%S")
    aside, n = folder / SUPERSEDED_FOLDER / stamp, 1
    while aside.exists():  # twice in one second
        n += 1
        aside = folder / SUPERSEDED_FOLDER / f"{stamp}-{n}"
    aside.mkdir(parents=True)
    for p in sorted(folder.iterdir()):
        if (p.name in OWN_FILES and p.name != ".lock") or (p.name == "figures" and p.is_dir()):
            p.rename(aside / p.name)
    return aside


def csv_columns(factor_names: list[str], response_names: list[str], arms: bool = False,
                blocks: bool = False) -> list[str]:
    if arms:
        return ["run_id", "arm", "scenario", "replicate", "status", "error"] + list(response_names) + ["duration_s"]
    return (["run_id", "std_order", "run_order"] + (["block"] if blocks else []) + ["replicate", "scenario"]
            + list(factor_names) + [f"{f}_coded" for f in factor_names] + list(response_names)
            + ["status", "error", "duration_s"])


def _cell(v):
    if v is None or (isinstance(v, float) and math.isnan(v)):
        return ""
    return v


def _csv_column(df: pd.DataFrame, column: str, first_block: int | None) -> list:
    """One column of runs.csv from a store frame, its cells as :func:`_cell` writes them (blank where absent)."""
    if column == "block":
        return [2 if int(v) > first_block else 1 for v in df["std_order"].tolist()]
    name = "duration" if column == "duration_s" else column
    if name not in df:
        return [""] * len(df)
    return [_cell(v) for v in df[name].tolist()]


def write_csv(store: Store, path: Path, factor_names: Iterable[str], response_names: Iterable[str],
              kind: str = "design", arms: bool = False, first_block: int | None = None) -> None:
    """Rewrite ``path`` from the store, atomically (a temporary file, then a rename).

    ``first_block``: the number of design points in block 1 of an augmented design; a
    ``block`` column then says 1 or 2 (a run whose std_order is beyond it is in block 2).
    A full disk is the store's InputError (:meth:`Store.full_error`): the runs are stored,
    only their CSV is not rewritten.
    """
    cols = csv_columns(list(factor_names), list(response_names), arms, blocks=first_block is not None)
    df = store.frame(kind)
    fh = io.StringIO(newline="")
    w = csv.writer(fh)
    w.writerow(cols)
    if not df.empty:
        w.writerows(zip(*(_csv_column(df, c, first_block) for c in cols)))
    try:
        _write_if_changed(Path(path), fh.getvalue().encode())
    except OSError as exc:
        raise (store.full_error() if exc.errno == errno.ENOSPC else _os_error(Path(path), exc)) from None


def write_if_changed(path: Path, text: str | bytes) -> bool:
    """Write ``path`` atomically (a temporary file, then a rename), unless it already holds ``text``.

    Parameters
    ----------
    path : Path
        The file; its folder must exist.
    text : str or bytes
        The new content (a str is written as UTF-8).

    Returns
    -------
    bool
        Whether the file was written.

    Raises
    ------
    InputError
        When the disk is full or the folder is read-only: ``path`` keeps its old content.
    """
    data = text.encode() if isinstance(text, str) else text
    try:
        return _write_if_changed(Path(path), data)
    except OSError as exc:
        raise _os_error(Path(path), exc) from None


def _write_if_changed(path: Path, data: bytes) -> bool:
    try:
        if path.read_bytes() == data:
            return False
    except (FileNotFoundError, IsADirectoryError, NotADirectoryError):
        pass
    tmp = path.with_name(f".{path.name}.tmp")
    try:
        tmp.write_bytes(data)
        os.replace(tmp, path)
    except OSError:
        tmp.unlink(missing_ok=True)  # a half-written copy is not left behind
        raise
    return True


# -- connections and their troubles -------------------------------------------
_BLOCK1 = "kind = 'design' AND key IS NULL AND arm IS NULL"  # a design's block-1 runs: keyed by their run id
_READ_ONLY_ERRNOS = (errno.EACCES, errno.EPERM, errno.EROFS)


def _connect(path: Path, uri: str | None = None) -> sqlite3.Connection:
    return sqlite3.connect(uri or path, uri=uri is not None, timeout=30, isolation_level=None)


def _read_connection(path: Path) -> tuple[sqlite3.Connection, bool]:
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
        con = _connect(path)
        con.execute("SELECT COUNT(*) FROM main.sqlite_master").fetchone()
        return con, False
    except sqlite3.Error as exc:
        if con is not None:
            con.close()
        if _sqlite_trouble(exc) not in ("read-only", "full"):
            raise
    wal = path.with_name(path.name + "-wal").exists()
    con = _connect(path, f"{path.resolve().as_uri()}?mode=ro" + ("" if wal else "&immutable=1"))
    try:
        con.execute("SELECT COUNT(*) FROM main.sqlite_master").fetchone()
    except BaseException:
        con.close()
        raise
    return con, True


def _sqlite_trouble(exc: sqlite3.Error) -> str | None:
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


def _open_error(path: Path, exc: sqlite3.Error) -> InputError:
    what = _sqlite_trouble(exc)
    if what == "damaged":
        return InputError(f"{path}: damaged run store ({exc}); {_RESUME}")
    if what == "full":
        return InputError(f"{path}: no space left on device ({_stored_results(path)} runs stored); free some "
                          "space and run again: it goes on from the stored runs")
    if what == "read-only":
        return InputError(f"{path.parent} is read-only (cannot write the run store)")
    return InputError(f"{path}: cannot open the run store ({exc})")


def _os_error(path: Path, exc: OSError) -> Exception:
    """An InputError for a full disk or a read-only folder met writing ``path`` (``exc`` itself otherwise)."""
    if exc.errno == errno.ENOSPC:
        if path.name == "runs.sqlite":
            return _open_error(path, sqlite3.OperationalError("database or disk is full"))
        return InputError(f"{path}: no space left on device; free some space and run again")
    if exc.errno in _READ_ONLY_ERRNOS:
        what = "the run store" if path.name == "runs.sqlite" else path.name
        return InputError(f"{path.parent} is read-only (cannot write {what})")
    return exc


def _results(con: sqlite3.Connection) -> int:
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
        con, _ = _read_connection(path)
    except sqlite3.Error:
        return "?"
    try:
        return _results(con)
    finally:
        con.close()


@lru_cache(maxsize=None)
def _columns() -> dict[str, tuple[str, ...]]:
    """Every table's columns, as :data:`SCHEMA` makes them."""
    con = sqlite3.connect(":memory:")
    try:
        con.executescript(SCHEMA)
        return {t: tuple(r[1] for r in con.execute(f"PRAGMA table_info({t})")) for t in ("meta", "runs")}
    finally:
        con.close()


_to_json = json.JSONEncoder().encode  # json.dumps(value), without building its call a value
_params_json = json.JSONEncoder(default=str).encode  # json.dumps(value, default=str), likewise


def frame_records(df: pd.DataFrame) -> list[dict]:
    """``df.to_dict("records")``, column by column: the same Python values, in a fraction of the time.

    Parameters
    ----------
    df : DataFrame

    Returns
    -------
    list of dict
        One dict a row, column name -> value.
    """
    cols = list(df.columns)
    return [dict(zip(cols, row)) for row in zip(*(df[c].tolist() for c in cols))]


def _relative_params(params: dict, base: Path, made: dict) -> dict:
    """:func:`rsm_tune.paths.relative` of a run's ``params``, worked out once per distinct set of absolute
    paths among them (``made`` keeps them: a campaign's runs share their few files)."""
    paths = tuple((k, v) for k, v in params.items() if isinstance(v, str) and os.path.isabs(v))
    if not paths:
        return params
    if paths not in made:
        made[paths] = relative(dict(paths), base)
    return {**params, **made[paths]}


def _blank(value) -> bool:
    return value is None or (isinstance(value, float) and math.isnan(value)) or value == ""
