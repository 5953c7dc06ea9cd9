"""The SQLite run store: one file per campaign output folder, ``DIR/runs.sqlite``.

Each finished run is committed at once (WAL mode).  The store keeps the
campaign it was made for and that campaign's content hash; running a changed
campaign against it is refused.  A lock file (``DIR/.lock``, an exclusive
``flock``) keeps a second ``rsm-tune run`` out of a folder in use.  Nothing is
ever deleted: ``fresh()`` moves an old store aside.
"""
from __future__ import annotations

import csv
import fcntl
import json
import math
import os
import sqlite3
import time
from pathlib import Path
from typing import Iterable

import pandas as pd

from .errors import InputError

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
    arm TEXT
);
CREATE INDEX IF NOT EXISTS runs_status ON runs(kind, status);
"""
FINAL = ("ok", "failed", "timeout")


class Store:
    """A campaign's run store.  Open with :func:`open_store`."""

    def __init__(self, folder: Path):
        self.folder = Path(folder)
        self.path = self.folder / "runs.sqlite"
        self.con = sqlite3.connect(self.path, timeout=30, isolation_level=None)
        self.con.execute("PRAGMA journal_mode=WAL")
        self.con.execute("PRAGMA synchronous=NORMAL")
        self.con.executescript(SCHEMA)
        self._lock_fd = None

    # -- meta -------------------------------------------------------------
    def get_meta(self, key: str, default=None):
        row = self.con.execute("SELECT value FROM meta WHERE key = ?", (key,)).fetchone()
        return json.loads(row[0]) if row else default

    def set_meta(self, key: str, value) -> None:
        self.con.execute("INSERT OR REPLACE INTO meta VALUES (?, ?)", (key, json.dumps(value, default=str)))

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
        fd = os.open(self.folder / ".lock", os.O_RDWR | os.O_CREAT, 0o644)
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            holder = os.read(fd, 64).decode(errors="replace").strip() or "another process"
            os.close(fd)
            raise InputError(f"{self.folder}: in use by another rsm-tune run (pid {holder}); "
                             "wait for it to finish") from None
        os.ftruncate(fd, 0)
        os.write(fd, str(os.getpid()).encode())
        self._lock_fd = fd

    def unlock(self) -> None:
        if self._lock_fd is not None:
            fcntl.flock(self._lock_fd, fcntl.LOCK_UN)
            os.close(self._lock_fd)
            self._lock_fd = None

    def close(self) -> None:
        self.unlock()
        self.con.close()

    # -- runs -------------------------------------------------------------
    def add_runs(self, runs: pd.DataFrame, factor_names: list[str], kind: str = "design") -> None:
        """Insert the runs not yet in the store (by run_id)."""
        have = {r[0] for r in self.con.execute("SELECT run_id FROM runs")}
        rows = []
        for r in runs.to_dict("records"):
            if int(r["run_id"]) in have:
                continue
            rows.append((int(r["run_id"]), kind, int(r["std_order"]), int(r["run_order"]), r.get("point_type"),
                         int(r["replicate"]), r["scenario"],
                         json.dumps({f: r[f"{f}_coded"] for f in factor_names}),
                         json.dumps({f: r[f] for f in factor_names}), json.dumps(r["params"], default=str),
                         r.get("arm")))
        with self.con:
            self.con.executemany("INSERT INTO runs (run_id, kind, std_order, run_order, point_type, replicate, "
                                 "scenario, coded, actual, params, arm) VALUES (?,?,?,?,?,?,?,?,?,?,?)", rows)

    def next_run_id(self) -> int:
        return (self.con.execute("SELECT MAX(run_id) FROM runs").fetchone()[0] or 0) + 1

    def pending(self, kind: str = "design") -> list[dict]:
        """Runs of ``kind`` that are not ``ok`` (unfinished, failed, timed out), in run order."""
        cur = self.con.execute("SELECT run_id, params, attempts FROM runs WHERE kind = ? AND status != 'ok' "
                               "ORDER BY run_order, run_id", (kind,))
        return [{"run_id": r[0], "params": json.loads(r[1]), "attempts": r[2]} for r in cur]

    def mark_started(self, run_id: int, worker: str = "") -> None:
        self.con.execute("UPDATE runs SET status = 'running', attempts = attempts + 1, started = ?, worker = ? "
                         "WHERE run_id = ?", (time.time(), worker, run_id))

    def record(self, run_id: int, outcome: dict) -> None:
        """Commit one finished run (status, error, responses, times, worker)."""
        self.con.execute(
            "UPDATE runs SET status = ?, error = ?, responses = ?, started = ?, finished = ?, duration = ?, "
            "worker = ? WHERE run_id = ?",
            (outcome["status"], outcome.get("error"), json.dumps(outcome.get("responses") or {}),
             outcome.get("started"), outcome.get("finished"), outcome.get("duration"),
             outcome.get("worker", ""), run_id))

    def counts(self, kind: str = "design") -> dict[str, int]:
        cur = self.con.execute("SELECT status, COUNT(*) FROM runs WHERE kind = ? GROUP BY status", (kind,))
        return dict(cur.fetchall())

    def frame(self, kind: str | None = "design") -> pd.DataFrame:
        """All runs (of one kind, or all) as a DataFrame with factor and response columns expanded."""
        q = "SELECT * FROM runs" + (" WHERE kind = ?" if kind else "") + " ORDER BY run_order, run_id"
        df = pd.read_sql_query(q, self.con, params=(kind,) if kind else ())
        if df.empty:
            return df
        coded = pd.DataFrame([json.loads(v) for v in df["coded"]], index=df.index).add_suffix("_coded")
        actual = pd.DataFrame([json.loads(v) for v in df["actual"]], index=df.index)
        resp = pd.DataFrame([json.loads(v) if isinstance(v, str) else {} for v in df["responses"]], index=df.index)
        out = pd.concat([df.drop(columns=["coded", "actual", "responses"]), actual, coded, resp], axis=1)
        return out.loc[:, ~out.columns.duplicated()]


def open_store(folder: str | Path) -> Store:
    """Open (creating if needed) the store of an output folder."""
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    return Store(folder)


def claim(folder: str | Path, content_hash: str, meta: dict, fresh_start: bool = False) -> Store:
    """Open an output folder's store, lock it and tie it to one campaign or study.

    With ``fresh_start`` an old store is first moved aside (said on stderr).
    The store is closed again if the lock or the binding is refused.
    """
    if fresh_start:
        aside = fresh(folder)
        if aside:
            import sys
            print(f"moved the old store aside to {aside}", file=sys.stderr)
    store = open_store(folder)
    try:
        store.lock()
        store.bind(content_hash, meta)
    except Exception:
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


def csv_columns(factor_names: list[str], response_names: list[str], arms: bool = False) -> list[str]:
    if arms:
        return ["run_id", "arm", "scenario", "replicate", "status", "error"] + list(response_names) + ["duration_s"]
    return (["run_id", "std_order", "run_order", "replicate", "scenario"] + list(factor_names)
            + [f"{f}_coded" for f in factor_names] + list(response_names) + ["status", "error", "duration_s"])


def _cell(v):
    if v is None or (isinstance(v, float) and math.isnan(v)):
        return ""
    return v


def write_csv(store: Store, path: Path, factor_names: Iterable[str], response_names: Iterable[str],
              kind: str = "design", arms: bool = False) -> None:
    """Rewrite ``path`` from the store, atomically (a temporary file, then a rename)."""
    cols = csv_columns(list(factor_names), list(response_names), arms)
    df = store.frame(kind)
    tmp = path.with_suffix(".csv.tmp")
    with tmp.open("w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(cols)
        for r in df.to_dict("records") if not df.empty else []:
            r["duration_s"] = r.get("duration")
            w.writerow([_cell(r.get(c)) for c in cols])
    os.replace(tmp, path)
