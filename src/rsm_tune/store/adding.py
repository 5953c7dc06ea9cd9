"""Adding runs to the store: a design's runs by their run id, keyed runs by their key.

``params`` are stored with paths relative to the campaign file's folder.  A block-1 design run is held
under its run id (its place in the run order) and under no other; a keyed run once per key.
"""
from __future__ import annotations

import json
import math
import os
import sqlite3
from functools import partial
from pathlib import Path

import pandas as pd

from ..errors import InputError
from ..paths import relative
from .connection import RESUME
from .schema import BLOCK1, FAILED, OK, SUPERSEDED


def compiled_json(default=None, check_circular: bool = True):
    """``json.dumps(value, default=default)`` as one call of the compiled encoder (a run's rows encode three
    values, a batch's finish one: the standard call's Python layers cost more than the encoding).

    ``check_circular=False``: for values that cannot refer to themselves (a run's factor settings, its
    responses), one encoder serves every call, without the circular check's marks (a third of the call); a
    value that did would recurse until Python's limit (RecursionError)."""
    enc = json.JSONEncoder(default=default) if default else json.JSONEncoder()
    make = json.encoder.c_make_encoder
    if make is None:
        return enc.encode
    args = (enc.default, json.encoder.encode_basestring_ascii, None, ": ", ", ", False, False, True)
    if not check_circular:
        once = make(None, *args)
        return lambda value: "".join(once(value, 0))
    return lambda value: "".join(make({}, *args)(value, 0))  # {}: the circular check's marks, one set a call


_to_json = compiled_json(check_circular=False)  # json.dumps(value) of a dict of numbers or strings
_params_checked = compiled_json(str)  # json.dumps(value, default=str)
_params_unchecked = compiled_json(str, check_circular=False)


def _params_json(params) -> str:
    """``json.dumps(params, default=str)``: by the encoder without the circular check, which a run's params
    (from YAML, numbers and paths) pass; a params that refers to itself recurses there, and the standard check
    then says so (ValueError)."""
    try:
        return _params_unchecked(params)
    except RecursionError:
        return _params_checked(params)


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


class Adding:
    """Runs added, matched by key and superseded (a part of :class:`rsm_tune.store.Store`).

    Uses the store's ``con`` and ``path``, its ``_writing`` (:class:`rsm_tune.store.writing.Writing`) and its
    ``next_run_id`` (:class:`rsm_tune.store.reading.Reading`).
    """

    con: sqlite3.Connection
    path: Path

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
        if kind == "design":
            self._check_design_points(runs)
        new = runs[[int(rid) not in have for rid in runs["run_id"].tolist()]] if have else runs
        if new.empty:
            return
        with self._writing() as con:
            self._insert(con, new, factor_names, kind, base)

    def _check_design_points(self, runs: pd.DataFrame) -> None:
        """Refuse block-1 design runs whose design point the store holds under another run id."""
        keys, arms = _column(runs, "key"), _column(runs, "arm")
        mine = [i for i, (k, a) in enumerate(zip(keys, arms)) if _blank(k) and _blank(a)]
        if not mine:
            return
        stored = {rid: (so, rep, sc or "") for rid, so, rep, sc in self.con.execute(
            f"SELECT run_id, std_order, replicate, scenario FROM runs WHERE {BLOCK1}")}
        if not stored:
            return
        where = {point: rid for rid, point in stored.items()}
        ids, orders, reps, scenarios = (runs[c].tolist() for c in ("run_id", "std_order", "replicate", "scenario"))
        for i in mine:
            rid, point = int(ids[i]), (int(orders[i]), int(reps[i]), scenarios[i] or "")
            held = stored.get(rid)
            other = where.get(point)
            if held not in (None, point) or other not in (None, rid):
                said = (f"run {rid} holds std_order {held[0]}, replicate {held[1]}, scenario '{held[2]}'"
                        if held not in (None, point) else f"run {other} holds run {rid}'s design point")
                raise InputError(f"{self.path}: damaged run store ({said}: a run id was changed; the design has "
                                 f"run {rid} at std_order {point[0]}, replicate {point[1]}, scenario "
                                 f"'{point[2]}'); {RESUME}")

    @staticmethod
    def _insert(con: sqlite3.Connection, runs: pd.DataFrame, factor_names: list[str], kind: str,
                base: Path | None) -> None:
        """Insert ``runs`` (a run table's rows), a column at a time: each run's coded and actual settings and
        params as JSON."""
        n = len(runs)
        col = partial(_column, runs)
        orders = list(map(int, col("std_order")))

        def settings(names):  # each run's {factor: value} as JSON, written once a design point (its standard
            if not factor_names:  # order in the key: the same values to the bit, -0.0 not taken for 0.0)
                return ["{}"] * n
            texts: dict = {}
            return [texts[k] if k in texts else texts.setdefault(k, _to_json(dict(zip(factor_names, k[1:]))))
                    for k in zip(orders, *(col(c) for c in names))]

        params = col("params")
        if base is not None:
            made: dict = {}
            params = [_relative_params(p, base, made) for p in params]
        rows = zip(map(int, col("run_id")), [kind] * n, orders, map(int, col("run_order")),
                   col("point_type"), map(int, col("replicate")), col("scenario"),
                   settings([f"{f}_coded" for f in factor_names]), settings(factor_names), map(_params_json, params),
                   col("arm"), col("key"))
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
                self._insert(con, runs.iloc[new], [], kind, base)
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
                self._insert(con, rows, factor_names or [], kind, base)
            stored.update(zip(rows["key"], rows["run_id"]))
        return [int(stored[k]) for k in keys]


def _column(runs: pd.DataFrame, name: str) -> list:
    """A run table's column as a list (None for each run where the table has no such column)."""
    return runs[name].tolist() if name in runs else [None] * len(runs)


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
