"""Reading the store: the runs still to make, outcomes, counts, digests and the runs as a DataFrame; and
what a folder's store holds, read without opening it as a :class:`rsm_tune.store.Store`.

Nothing here writes: a store opened to read stays byte for byte as it was.
"""
from __future__ import annotations

import hashlib
import json
import sqlite3
import time
from pathlib import Path

import pandas as pd

from ..contracts import PROCESS_DEATHS, RunStatus
from ..errors import InputError
from .connection import RESUME, read_connection
from .schema import FAILED, FINAL, OK, SUPERSEDED, TIMEOUT, UNFRAMED, table_columns


class Reading:
    """The store's queries (a part of :class:`rsm_tune.store.Store`); uses its ``con`` and ``path``."""

    con: sqlite3.Connection
    path: Path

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
        texts = getattr(texts, "tolist", lambda: texts)()  # a column's tolist: iterating a text column of a frame
        if set(map(type, texts)) != {str}:  # reads it a cell at a time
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
            raise InputError(f"{self.path}: damaged run store (a run's {what} is not JSON); {RESUME}") from None

    def digest(self, kind: str | None = None, scenarios=None) -> str:
        """A hash of the runs' (of one kind, or all; on the named ``scenarios``, or all) identity, status and
        responses: what outputs are made of.  Kept until the store changes (:meth:`_state`)."""
        state = (kind, None if scenarios is None else tuple(scenarios), *self._state())
        digests = self.__dict__.setdefault("_digests", {})  # the steps of one command ask for it several times
        if state not in digests:
            for old in [k for k in digests if k[2:] != state[2:]]:  # made before the store changed
                del digests[old]
            if scenarios is None:  # one kind's and every run's, in one pass (the analysis asks for one, the report
                every, one = hashlib.sha256(), hashlib.sha256()  # for the other)
                for rows in self._digested("", ()):
                    every.update(b"".join(texts := [repr(row).encode() for row in rows]))
                    one.update(b"".join(t for t, row in zip(texts, rows) if row[1] == kind))
                digests[(None, None, *state[2:])] = every.hexdigest()[:16]
                digests[state] = one.hexdigest()[:16] if kind else digests[(None, None, *state[2:])]
            else:
                where = ([("kind = ?", (kind,))] if kind else []) + [
                    (f"scenario IN ({', '.join('?' * len(scenarios))})", tuple(scenarios))]
                h = hashlib.sha256()
                for rows in self._digested(" WHERE " + " AND ".join(w for w, _ in where),
                                           tuple(v for _, args in where for v in args)):
                    h.update(b"".join(repr(row).encode() for row in rows))
                digests[state] = h.hexdigest()[:16]
        return digests[state]

    def _digested(self, where: str, args: tuple):
        """The rows :meth:`digest` hashes, 1,024 at a time (their texts one after another, as one update a row
        hashed them)."""
        cur = self.con.execute("SELECT run_id, kind, key, scenario, replicate, actual, status, error, responses "
                               f"FROM runs{where} ORDER BY run_id", args)
        while rows := cur.fetchmany(1024):
            yield rows

    def executed_since(self, t: float, kind: str | None = None) -> int:
        """How many runs (of ``kind``) finished at or after time ``t``."""
        q = "SELECT COUNT(*) FROM runs WHERE finished >= ?" + (" AND kind = ?" if kind else "")
        return int(self.con.execute(q, (t, kind) if kind else (t,)).fetchone()[0])

    def results_date(self) -> str | None:
        """When the stored results were made: the finish time of the last run, ISO 8601 (local time)."""
        last = self.con.execute(f"SELECT MAX(finished) FROM runs WHERE status != '{SUPERSEDED}'").fetchone()[0]
        return None if last is None else time.strftime("%Y-%m-%dT%H:%M:%S", time.localtime(last))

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

    def _state(self) -> tuple[int, int]:
        """What changes whenever the store does: the rows this connection changed, and SQLite's count of the
        commits of other connections (``data_version``)."""
        return self.con.total_changes, self.con.execute("PRAGMA data_version").fetchone()[0]

    def frame(self, kind: str | None = "design", keep: bool = True) -> pd.DataFrame:
        """All runs (of one kind, or all) as a DataFrame with factor and response columns expanded (what the
        targets printed, and the deaths, left out: see :meth:`with_status` and :meth:`note_death`).

        The last frame read is kept until the store changes, and a copy of it given: a command reads the same
        runs for runs.csv, the analysis and the report.  ``keep=False`` (the last reader): the kept frame
        itself, or one read now, and none kept.
        """
        state = (kind, *self._state())
        held, self.__dict__["_frame"] = self.__dict__.get("_frame"), None
        if held is None or held[0] != state:
            held = None  # an old frame's memory goes back before a new one is read
            held = (state, self._read_frame(kind))
        if not keep:
            return held[1]
        self.__dict__["_frame"] = held
        return held[1].copy()

    def _read_frame(self, kind: str | None) -> pd.DataFrame:
        cols = ", ".join(c for c in table_columns()["runs"] if c not in UNFRAMED)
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


def stored_ok(folder: str | Path, run_ids, kind: str = "design") -> int:
    """How many of ``run_ids`` an output folder's store already holds as ``ok`` (read-only; 0 without a store)."""
    path = Path(folder) / "runs.sqlite"
    if not path.is_file():
        return 0
    try:
        con, _ = read_connection(path)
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
        con, _ = read_connection(path)
        try:
            row = con.execute("SELECT value FROM meta WHERE key = 'campaign'").fetchone()
        finally:
            con.close()
        meta = json.loads(row[0]) if row else None
    except (sqlite3.Error, ValueError, RecursionError):
        return None  # opening it properly will say what is wrong
    return meta.get("spec") if isinstance(meta, dict) and isinstance(meta.get("spec"), dict) else None
