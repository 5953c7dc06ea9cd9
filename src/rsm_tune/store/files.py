"""The files beside a store: runs.csv written from it, any output written atomically and only when it
changed, and ``--fresh``'s move of an old store and its outputs aside.

Nothing is ever deleted: :func:`fresh` moves what rsm-tune wrote into ``DIR/.superseded/TIME/``.
"""
from __future__ import annotations

import csv
import errno
import io
import math
import os
import time
from pathlib import Path
from typing import Iterable, Protocol

import numpy as np
import pandas as pd

from ..contracts import RUNNING_FILE
from ..errors import InputError
from .connection import os_error

#: files an output folder holds that rsm-tune itself writes (anything else there is the user's)
OWN_FILES = {"runs.sqlite", "runs.sqlite-wal", "runs.sqlite-shm", "runs.csv", "campaign.yaml", "analysis.json",
             "optimum.json", "confirmation.json", "validation.json", "tuned.yaml", "report.html", "report.md",
             "comparison.json", "tuners.json", "optuna.sqlite", "manifest.json", ".lock", "steepest.json",
             "evaluation.json", "benchmark.db", RUNNING_FILE}

#: the folder inside an output folder where ``--fresh`` puts the old store and outputs, one subfolder a time
SUPERSEDED_FOLDER = ".superseded"


class FrameSource(Protocol):
    """What :func:`write_csv` reads of a :class:`rsm_tune.store.Store`: its runs, and its full-disk error."""

    def frame(self, kind: str | None = "design") -> pd.DataFrame: ...

    def full_error(self) -> InputError: ...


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
    values = df[name]
    kind = values.dtype.kind if isinstance(values.dtype, np.dtype) else "O"
    if kind in "biu" or not values.isna().any():  # no blank among them: the cells as they are
        return values.tolist()
    return [_cell(v) for v in values.tolist()]


def write_csv(store: FrameSource, path: Path, factor_names: Iterable[str], response_names: Iterable[str],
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
        raise (store.full_error() if exc.errno == errno.ENOSPC else os_error(Path(path), exc)) from None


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
        raise os_error(Path(path), exc) from None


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
