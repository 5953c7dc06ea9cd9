"""The SQLite run store: one file per campaign output folder, ``DIR/runs.sqlite``.

Each finished run is committed at once (WAL mode).  The store keeps the
campaign it was made for and that campaign's content hash; running a changed
campaign against it is refused.  A lock file (``DIR/.lock``, an exclusive
``flock``) keeps a second ``rsm-tune run`` out of a folder in use; it is taken
before anything in the folder is touched, and the kernel releases it when its
holder dies.  Nothing is ever deleted: ``fresh()`` moves an old store aside,
and a comparison's runs whose parameters changed stay as ``superseded``.

``params`` are stored with paths relative to the campaign file's folder, and a
run may carry a ``key`` (the hash of what made it: a comparison keys each run by
its arm, effective parameters, scenario and replicate).  A store that opens
only to be read is never written: binding, migrating and CSV exports write
only what differs.
"""
from __future__ import annotations

import csv
import hashlib
import io
import json
import math
import os
import sqlite3
import sys
import time
from pathlib import Path
from typing import Iterable

import pandas as pd

from .contracts import OUTCOMES, RunStatus
from .errors import InputError
from .lock import FolderLock
from .paths import relative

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
    key TEXT
);
CREATE INDEX IF NOT EXISTS runs_status ON runs(kind, status);
"""
FINAL = OUTCOMES
SUPERSEDED = RunStatus.SUPERSEDED.value
OK, FAILED, TIMEOUT = RunStatus.OK.value, RunStatus.FAILED.value, RunStatus.TIMEOUT.value
_RESUME = "the store is kept as it is; move it aside (or run with --fresh) to start afresh"


class Store:
    """A campaign's run store.

    ``Store(folder)`` opens an existing folder's store to read (:func:`open_store`
    creates the folder first; :func:`claim` also locks it and ties it to a
    campaign).  A store is a context manager: ``with Store(folder) as store:``
    closes it (and releases its lock) on the way out.
    """

    def __init__(self, folder: Path):
        self.folder = Path(folder)
        self.path = self.folder / "runs.sqlite"
        self._lock: FolderLock | None = None
        existed = self.path.exists()
        try:
            self.con = sqlite3.connect(self.path, timeout=30, isolation_level=None)
        except sqlite3.Error as exc:
            raise InputError(f"{self.path}: cannot open the run store ({exc})") from None
        try:
            if existed:
                self._check_readable()
            if self.con.execute("PRAGMA journal_mode").fetchone()[0].lower() != "wal":
                self.con.execute("PRAGMA journal_mode=WAL")
            self.con.execute("PRAGMA synchronous=NORMAL")
            tables = {r[0] for r in self.con.execute("SELECT name FROM sqlite_master WHERE type = 'table'")}
            if tables and not {"meta", "runs"} <= tables:  # a store that lost a table is not re-created empty
                missing = sorted({"meta", "runs"} - tables)
                raise sqlite3.DatabaseError(f"its {' and '.join(missing)} table is missing")
            if not tables:
                self.con.executescript(SCHEMA)
            columns = {r[1] for r in self.con.execute("PRAGMA table_info(runs)")}
            if "key" not in columns:  # stores made before runs had keys
                self.con.execute("ALTER TABLE runs ADD COLUMN key TEXT")
        except sqlite3.DatabaseError as exc:
            self.con.close()
            raise InputError(f"{self.path}: damaged run store ({exc}); {_RESUME}") from None

    def _check_readable(self) -> None:
        ok = self.con.execute("PRAGMA quick_check").fetchone()[0]
        if ok != "ok":
            raise sqlite3.DatabaseError(ok)

    # -- meta -------------------------------------------------------------
    def get_meta(self, key: str, default=None):
        row = self.con.execute("SELECT value FROM meta WHERE key = ?", (key,)).fetchone()
        if not row:
            return default
        try:
            return json.loads(row[0])
        except (TypeError, ValueError):
            raise InputError(f"{self.path}: damaged run store (meta '{key}' is not JSON); {_RESUME}") from None

    def set_meta(self, key: str, value) -> None:
        """Write a meta value, only when it differs from the stored one."""
        text = json.dumps(value, default=str)
        row = self.con.execute("SELECT value FROM meta WHERE key = ?", (key,)).fetchone()
        if row is None or row[0] != text:
            self.con.execute("INSERT OR REPLACE INTO meta VALUES (?, ?)", (key, text))

    def bind(self, campaign_hash: str, campaign: dict) -> None:
        """Tie the store to a campaign, or refuse if it was made for a different one."""
        old = self.get_meta("campaign_hash")
        if old is not None and old != campaign_hash:
            raise InputError(f"{self.path}: made for a different campaign (hash {old}, this one is "
                             f"{campaign_hash}); run with --fresh to move the old store aside")
        if old is None:
            self.set_meta("campaign_hash", campaign_hash)
            self.set_meta("created", time.strftime("%Y-%m-%dT%H:%M:%S"))
        self.set_meta("campaign", campaign)

    # -- locking ----------------------------------------------------------
    def lock(self) -> None:
        """Take the folder's exclusive lock, or raise InputError when another run holds it."""
        if self._lock is None:
            self._lock = FolderLock(self.folder)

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
        """
        have = {r[0] for r in self.con.execute("SELECT run_id FROM runs")}
        rows = []
        for r in runs.to_dict("records"):
            if int(r["run_id"]) in have:
                continue
            params = relative(r["params"], base) if base is not None else r["params"]
            rows.append((int(r["run_id"]), kind, int(r["std_order"]), int(r["run_order"]), r.get("point_type"),
                         int(r["replicate"]), r["scenario"],
                         json.dumps({f: r[f"{f}_coded"] for f in factor_names}),
                         json.dumps({f: r[f] for f in factor_names}), json.dumps(params, default=str),
                         r.get("arm"), r.get("key")))
        if not rows:
            return
        with self.con:
            self.con.executemany("INSERT INTO runs (run_id, kind, std_order, run_order, point_type, replicate, "
                                 "scenario, coded, actual, params, arm, key) VALUES (?,?,?,?,?,?,?,?,?,?,?,?)", rows)

    def sync_keyed(self, runs: pd.DataFrame, kind: str = "design", base: Path | None = None) -> pd.DataFrame:
        """Match runs that carry a ``key`` with the stored ones; returns ``runs`` with their run ids.

        A stored run whose key is wanted keeps its run id (and its result); a
        wanted key that is not stored becomes a new run; a stored run whose key is
        no longer wanted is marked ``superseded`` (kept, with its responses), and
        comes back (``ok`` if it had succeeded, else to run again) if its key is
        wanted again.
        """
        stored = {k: (rid, st, err) for rid, k, st, err in self.con.execute(
            "SELECT run_id, key, status, error FROM runs WHERE kind = ?", (kind,))}
        wanted = set(runs["key"])
        gone = [rid for k, (rid, st, _) in stored.items() if k not in wanted and st != SUPERSEDED]
        back = [((OK if err is None else FAILED), rid) for k, (rid, st, err) in stored.items()
                if k in wanted and st == SUPERSEDED]
        runs = runs.copy()
        nxt = self.next_run_id()
        order = (self.con.execute("SELECT MAX(run_order) FROM runs").fetchone()[0] or 0) + 1
        ids, orders, new = [], [], []
        for i, k in enumerate(runs["key"]):
            if k in stored:
                ids.append(stored[k][0])
                orders.append(None)
            else:
                ids.append(nxt)
                orders.append(order)
                new.append(i)
                nxt, order = nxt + 1, order + 1
        runs["run_id"] = ids
        runs.loc[runs.index[new], "run_order"] = [orders[i] for i in new]
        with self.con:
            self.con.executemany("UPDATE runs SET status = ? WHERE run_id = ?", back)
            self.con.executemany(f"UPDATE runs SET status = '{SUPERSEDED}' WHERE run_id = ?", [(r,) for r in gone])
        if new:
            self.add_runs(runs.iloc[new], [], kind, base)
        return runs

    def ensure_keyed(self, runs: pd.DataFrame, kind: str, base: Path | None = None,
                     factor_names: list[str] | None = None) -> list[int]:
        """The run ids of ``runs`` (each with a ``key``): stored ones keep theirs, new ones are added with
        the next free run ids and run order (and their ``factor_names`` settings, as :meth:`add_runs`).

        Unlike :meth:`sync_keyed`, nothing else is touched: for runs that are asked for a
        few at a time (a sequential tuner's evaluations, a path's steps, an augmentation's block).
        """
        keys = list(runs["key"])
        marks = ",".join("?" * len(keys))
        stored = dict(self.con.execute(f"SELECT key, run_id FROM runs WHERE kind = ? AND key IN ({marks})",
                                       (kind, *keys)).fetchall()) if keys else {}
        new = [i for i, k in enumerate(keys) if k not in stored]
        if new:
            nxt = self.next_run_id()
            order = (self.con.execute("SELECT MAX(run_order) FROM runs").fetchone()[0] or 0) + 1
            rows = runs.iloc[new].copy()
            rows["run_id"] = range(nxt, nxt + len(new))
            rows["run_order"] = range(order, order + len(new))
            self.add_runs(rows, factor_names or [], kind, base)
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
        done = (OK, SUPERSEDED) if failed else (OK, SUPERSEDED, FAILED, TIMEOUT)
        cur = self.con.execute("SELECT run_id, params, attempts FROM runs WHERE kind = ? AND status NOT IN "
                               f"({', '.join('?' * len(done))}) ORDER BY run_order, run_id", (kind, *done))
        return [{"run_id": r[0], "params": self._json(r[1], "params"), "attempts": r[2]} for r in cur]

    def pending_runs(self, params: dict, kind: str = "design", failed: bool = True) -> list[dict]:
        """The runs of ``kind`` still to make (see :meth:`pending`) among ``params`` (run id -> the caller's
        parameters, with resolved paths: the store keeps them relative), as ``{run_id, params}`` for the
        runner."""
        return [{"run_id": r["run_id"], "params": params[r["run_id"]]} for r in self.pending(kind, failed)
                if r["run_id"] in params]

    def _json(self, text, what: str):
        try:
            return json.loads(text) if isinstance(text, str) else {}
        except ValueError:
            raise InputError(f"{self.path}: damaged run store (a run's {what} is not JSON); {_RESUME}") from None

    def digest(self, kind: str | None = None) -> str:
        """A hash of the runs' (of one kind, or all) identity, status and responses: what outputs are made of."""
        h = hashlib.sha256()
        q = ("SELECT run_id, kind, key, scenario, replicate, actual, status, error, responses FROM runs"
             + (" WHERE kind = ?" if kind else "") + " ORDER BY run_id")
        for row in self.con.execute(q, (kind,) if kind else ()):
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
        self.con.execute("UPDATE runs SET status = 'running', attempts = attempts + 1, started = ?, worker = ? "
                         "WHERE run_id = ?", (time.time(), worker, run_id))

    def mark_pending(self, run_id: int) -> None:
        """Put a started run back to ``pending`` (its execution was interrupted)."""
        self.con.execute("UPDATE runs SET status = 'pending' WHERE run_id = ? AND status = 'running'", (run_id,))

    def record(self, run_id: int, outcome: dict) -> None:
        """Commit one finished run (status, error, responses, times, worker)."""
        self.con.execute(
            "UPDATE runs SET status = ?, error = ?, responses = ?, started = ?, finished = ?, duration = ?, "
            "worker = ? WHERE run_id = ?",
            (outcome["status"], outcome.get("error"), json.dumps(outcome.get("responses") or {}),
             outcome.get("started"), outcome.get("finished"), outcome.get("duration"),
             outcome.get("worker", ""), run_id))

    def progress(self) -> tuple[int, int]:
        """(finished, total): the runs of every kind with an outcome (or superseded), and all runs."""
        done, total = self.con.execute(
            f"SELECT SUM(status IN ({', '.join('?' * 4)})), COUNT(*) FROM runs", (*FINAL, SUPERSEDED)).fetchone()
        return int(done or 0), int(total or 0)

    def counts(self, kind: str = "design") -> dict[str, int]:
        cur = self.con.execute("SELECT status, COUNT(*) FROM runs WHERE kind = ? GROUP BY status", (kind,))
        return dict(cur.fetchall())

    def frame(self, kind: str | None = "design") -> pd.DataFrame:
        """All runs (of one kind, or all) as a DataFrame with factor and response columns expanded."""
        q = "SELECT * FROM runs" + (" WHERE kind = ?" if kind else "") + " ORDER BY run_order, run_id"
        df = pd.read_sql_query(q, self.con, params=(kind,) if kind else ())
        if df.empty:
            return df
        coded = pd.DataFrame([self._json(v, "coded values") for v in df["coded"]], index=df.index).add_suffix("_coded")
        actual = pd.DataFrame([self._json(v, "factor values") for v in df["actual"]], index=df.index)
        resp = pd.DataFrame([self._json(v, "responses") for v in df["responses"]], index=df.index)
        out = pd.concat([df.drop(columns=["coded", "actual", "responses"]), actual, coded, resp], axis=1)
        return out.loc[:, ~out.columns.duplicated()]


def stored_ok(folder: str | Path, run_ids, kind: str = "design") -> int:
    """How many of ``run_ids`` an output folder's store already holds as ``ok`` (read-only; 0 without a store)."""
    path = Path(folder) / "runs.sqlite"
    if not path.is_file():
        return 0
    try:
        con = sqlite3.connect(f"file:{path}?mode=ro", uri=True, timeout=30)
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
        con = sqlite3.connect(f"file:{path}?mode=ro", uri=True, timeout=30)
        try:
            row = con.execute("SELECT value FROM meta WHERE key = 'campaign'").fetchone()
        finally:
            con.close()
        meta = json.loads(row[0]) if row else None
    except (sqlite3.Error, ValueError):
        return None  # opening it properly will say what is wrong
    return meta.get("spec") if isinstance(meta, dict) and isinstance(meta.get("spec"), dict) else None


def open_store(folder: str | Path) -> Store:
    """Open (creating if needed) the store of an output folder."""
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    return Store(folder)


def claim(folder: str | Path, content_hash: str, meta: dict, fresh_start: bool = False) -> Store:
    """Lock an output folder, then open its store and tie it to one campaign or study.

    The lock comes first: a folder in use is refused before anything in it is
    touched.  With ``fresh_start`` an old store is then moved aside (said on
    stderr).  The lock is released again if opening or binding is refused.
    """
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    lock = FolderLock(folder)
    try:
        if fresh_start:
            aside = fresh(folder)
            if aside:
                print(f"moved the old store aside to {aside}", file=sys.stderr)
        store = Store(folder)
    except BaseException:
        lock.release()
        raise
    store._lock = lock
    try:
        store.bind(content_hash, meta)
    except BaseException:
        store.close()
        raise
    return store


def fresh(folder: str | Path) -> Path | None:
    """Move an existing store (and its CSV) aside; returns the new folder of the old files."""
    folder = Path(folder)
    old = folder / "runs.sqlite"
    if not old.exists():
        return None
    aside = folder / f"old-{time.strftime('%Y%m%d-%H%M%S')}-{os.getpid()}"
    aside.mkdir(parents=True)
    for name in ("runs.sqlite", "runs.sqlite-wal", "runs.sqlite-shm", "runs.csv"):
        if (folder / name).exists():
            (folder / name).rename(aside / name)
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


def write_csv(store: Store, path: Path, factor_names: Iterable[str], response_names: Iterable[str],
              kind: str = "design", arms: bool = False, first_block: int | None = None) -> None:
    """Rewrite ``path`` from the store, atomically (a temporary file, then a rename).

    ``first_block``: the number of design points in block 1 of an augmented design; a
    ``block`` column then says 1 or 2 (a run whose std_order is beyond it is in block 2).
    """
    cols = csv_columns(list(factor_names), list(response_names), arms, blocks=first_block is not None)
    df = store.frame(kind)
    fh = io.StringIO(newline="")
    w = csv.writer(fh)
    w.writerow(cols)
    for r in df.to_dict("records") if not df.empty else []:
        r["duration_s"] = r.get("duration")
        if first_block is not None:
            r["block"] = 2 if int(r["std_order"]) > first_block else 1
        w.writerow([_cell(r.get(c)) for c in cols])
    write_if_changed(path, fh.getvalue())


def write_if_changed(path: Path, text: str | bytes) -> bool:
    """Write ``path`` atomically (a temporary file, then a rename), unless it already holds ``text``.

    Returns whether the file was written.
    """
    data = text.encode() if isinstance(text, str) else text
    path = Path(path)
    try:
        if path.read_bytes() == data:
            return False
    except (FileNotFoundError, IsADirectoryError, NotADirectoryError):
        pass
    tmp = path.with_name(f".{path.name}.tmp")
    tmp.write_bytes(data)
    os.replace(tmp, path)
    return True
