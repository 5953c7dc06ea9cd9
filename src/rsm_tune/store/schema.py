"""The run store's schema, the checks a store passes on opening, and the migration of an old store.

A store made before a column of :data:`ADDED_COLUMNS` is read through a temporary view that gives it the
column (nothing written), and its first write adds the column for good (:meth:`Schema._migrate`).
"""
from __future__ import annotations

import sqlite3
from functools import lru_cache

from ..contracts import OUTCOMES, RunStatus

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
OK, FAILED, TIMEOUT = RunStatus.OK.value, RunStatus.FAILED.value, RunStatus.TIMEOUT.value
#: columns of ``runs`` that stores made before them lack, with how they are added (and read meanwhile)
ADDED_COLUMNS = {"key": ("TEXT", "NULL"), "died": ("INTEGER NOT NULL DEFAULT 0", "0"), "stdout": ("TEXT", "NULL"),
                 "stderr": ("TEXT", "NULL")}
#: columns left out of :meth:`Store.frame` (whose response columns they would shadow: a response may be named so):
#: what a run's target printed, and how often its process died running it
UNFRAMED = ("died", "stdout", "stderr")
BLOCK1 = "kind = 'design' AND key IS NULL AND arm IS NULL"  # a design's block-1 runs: keyed by their run id


@lru_cache(maxsize=None)
def table_columns() -> dict[str, tuple[str, ...]]:
    """Every table's columns, as :data:`SCHEMA` makes them."""
    con = sqlite3.connect(":memory:")
    try:
        con.executescript(SCHEMA)
        return {t: tuple(r[1] for r in con.execute(f"PRAGMA table_info({t})")) for t in ("meta", "runs")}
    finally:
        con.close()


class Schema:
    """The store's checks on opening and its migration (a part of :class:`rsm_tune.store.Store`).

    Uses the store's ``con`` and ``_missing`` (the :data:`ADDED_COLUMNS` an old store lacks), and its
    ``_writable`` (:class:`rsm_tune.store.writing.Writing`) to make the tables of a new store.
    """

    con: sqlite3.Connection
    _missing: list[str]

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
        for table, wanted in table_columns().items():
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
            f"SELECT run_id, run_order FROM runs WHERE {BLOCK1} AND run_id != run_order LIMIT 1").fetchone()
        if row:
            raise sqlite3.DatabaseError(f"design run {row[0]} is in run order {row[1]}: its run id was changed "
                                        "(a design run's id is its run order)")
        row = self.con.execute(
            f"SELECT GROUP_CONCAT(run_id, ', '), std_order, replicate, scenario FROM runs WHERE {BLOCK1} "
            "GROUP BY std_order, replicate, scenario HAVING COUNT(*) > 1 LIMIT 1").fetchone()
        if row:
            raise sqlite3.DatabaseError(f"runs {row[0]} are one design run (std_order {row[1]}, replicate "
                                        f"{row[2]}, scenario '{row[3] or ''}'): a run id was changed")
        row = self.con.execute("SELECT GROUP_CONCAT(run_id, ', '), kind FROM runs WHERE key IS NOT NULL "
                               "GROUP BY kind, key HAVING COUNT(*) > 1 LIMIT 1").fetchone()
        if row:
            raise sqlite3.DatabaseError(f"{row[1]} runs {row[0]} have one key: a run was copied or its id changed")
