"""The DATA of ``analyze``, ``optimize``, ``predict`` and ``steepest``: a table of runs (a CSV, an OMPL or
MoveIt benchmark database or log), whose factors and responses the command line names, or a campaign output
folder, whose campaign file names them (:mod:`rsm_tune.folders`, :mod:`rsm_tune.sequential`).

A command's analysis options arrive as ``changes``, a function returning its
:class:`~rsm_tune.analysisoptions.AnalysisChanges`: a folder reads them first, a table once it is read (so
that a table's own errors are said before an option's).
"""
from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import pandas as pd

from .analysis import Analysis, analyze_frame
from .analysisoptions import AnalysisChanges, AnalysisOptions
from .benchmarkdb import read_benchmark_db, read_benchmark_log
from .errors import InputError
from .factors import parse_factor_option
from .folders import analyze_folder, optimize_folder, predict_folder
from .goals import Goal, parse_goal
from .optimize import optimize
from .optimum import Optimum
from .paths import shown_path
from .pointprediction import PointPrediction, point_prediction
from .sequential import steepest_folder
from .specfile import output_dir, read_yaml, require_file
from .steepest import SteepestPath, steepest_path

#: file endings read as an OMPL or MoveIt benchmark (a database, or a log through OMPL's parser)
BENCHMARK_SUFFIXES = (".db", ".sqlite", ".sqlite3", ".log")

Changes = Callable[[], AnalysisChanges]


@dataclass(frozen=True)
class Columns:
    """What the command line says of a table's columns: ``--factor`` texts, ``--response`` names and
    ``--block``; and ``--scenarios``, which a table refuses (one row a run). A folder's come from its campaign
    file: there ``--factor`` and ``--block`` are refused."""

    factors: tuple[str, ...] = ()
    responses: tuple[str, ...] = ()
    block: str | None = None
    scenarios: str | None = None


def _limit(value: str, name: str, side: str):
    if not value.strip():
        return None
    try:
        v = float(value)
    except ValueError:
        v = math.nan
    if not math.isfinite(v):
        raise InputError(f"--factor {name}: {side} must be a finite number or empty (no limit), got {value!r}")
    return v


def table_factors(items) -> tuple[list, dict]:
    """A table's factors, ``--factor NAME[:LOW:HIGH[:MIN:MAX]]`` or ``--factor NAME=LEVEL1,LEVEL2,...``
    (categorical), and their hard limits ``{name: (MIN, MAX)}`` (actual units; an empty MIN or MAX is no
    limit)."""
    factors, limits = [], {}
    for text in items or []:
        parts = text.split(":")
        if "=" not in text and len(parts) not in (1, 3, 5):
            raise InputError("--factor: expected NAME, NAME:LOW:HIGH, NAME:LOW:HIGH:MIN:MAX or "
                             f"NAME=LEVEL1,LEVEL2,..., got {text!r}")
        f = parse_factor_option(text if "=" in text else ":".join(parts[:3]))
        if f.name in [g.name for g in factors]:
            raise InputError(f"--factor {f.name}: given twice")
        factors.append(f)
        if len(parts) == 5 and not f.categorical:
            lo, hi = _limit(parts[3], f.name, "MIN"), _limit(parts[4], f.name, "MAX")
            if (lo is not None and lo > f.low) or (hi is not None and hi < f.high):
                raise InputError(f"--factor {f.name}: the hard limits [{parts[3]}, {parts[4]}] must hold LOW and "
                                 f"HIGH [{f.low:g}, {f.high:g}]")
            limits[f.name] = (lo, hi)
    return factors, limits


def _refuse_campaign_file(target: Path) -> None:
    """A YAML file given where a CSV or a campaign folder is wanted: say so, naming its output folder where the
    file says which (pandas would report a tokenising error over two lines)."""
    if target.suffix.lower() not in (".yaml", ".yml"):
        return
    try:
        spec = read_yaml(target)
        where = f" ({shown_path(output_dir(target.parent, spec['output']))})" if isinstance(spec, dict) and \
            isinstance(spec.get("output"), str) else ""
    except InputError:
        where = ""
    raise InputError(f"{target}: a campaign file, not a CSV: give its output folder{where}, or a CSV of runs")


def _read_csv(target: Path, factors) -> pd.DataFrame:
    try:
        header = [str(h).strip() for h in pd.read_csv(target, header=None, nrows=1, dtype=str).iloc[0]]
        df = pd.read_csv(target)
        text = [f.name for f in factors if f.categorical and f.name in df.columns]
        if text:  # a level is text as written ("1", "NA" and "None" too); only an empty cell is missing
            cells = pd.read_csv(target, usecols=text, dtype=str, keep_default_na=False)
            for name in text:
                df[name] = cells[name].str.strip().where(lambda c: c != "")
    except Exception as exc:  # noqa: BLE001 - any unreadable CSV is bad input
        raise InputError(f"{target}: not a readable CSV ({exc})") from None
    twice = sorted({h for h in header if header.count(h) > 1})
    if twice:  # pandas would rename the second 'x' to 'x.1', and a factor would read the first alone
        raise InputError(f"{target}: column '{twice[0]}' is named {header.count(twice[0])} times in the header; "
                         "name each column once")
    return df


def analyze_table(target, columns: Columns, changes: Changes) -> Analysis:
    """The analysis of a table of runs, one row a run: a CSV, or a benchmark (:data:`BENCHMARK_SUFFIXES`)."""
    target = Path(target)
    require_file(target, max_bytes=None)  # /dev/zero: pandas read it until memory ran out
    _refuse_campaign_file(target)
    factors = table_factors(columns.factors)[0]
    if target.suffix.lower() in BENCHMARK_SUFFIXES:
        df = read_benchmark_log(target) if target.suffix.lower() == ".log" else read_benchmark_db(target)
    else:
        df = _read_csv(target, factors)
    if not columns.factors or not columns.responses:
        raise InputError(f"{target}: give --factor and --response for a CSV file")
    if columns.scenarios:
        raise InputError(f"--scenarios: {target} is a CSV file, one row a run; --scenarios is for a campaign "
                         "folder's flights")
    options = AnalysisOptions().updated(changes())
    return analyze_frame(df, factors, list(columns.responses), options, block=columns.block, source=str(target))


def _folder_changes(target: Path, columns: Columns, changes: Changes) -> AnalysisChanges:
    """``changes()`` for a campaign folder, whose factors and blocks are its campaign's."""
    for given, option in ((columns.factors, "--factor"), (columns.block, "--block")):
        if given:
            raise InputError(f"{option}: {target} is a campaign folder, whose factors and blocks are its "
                             f"campaign file's; {option} is for a CSV file")
    return changes()


def analyze_data(target, columns: Columns, changes: Changes) -> Analysis:
    """``rsm-tune analyze``: the models of a campaign folder (its runs relative to the reference) or a table."""
    target = Path(target)
    if target.is_dir():
        return analyze_folder(target, _folder_changes(target, columns, changes))
    return analyze_table(target, columns, changes)


def _table_region(region: str | None, analysis: Analysis) -> dict:
    """:func:`rsm_tune.optimize.optimize`'s region keywords for ``--region`` on a table: ``cube`` [-1, 1]
    (coded), ``sphere`` of radius alpha or ``alpha`` the cube [-alpha, alpha], alpha the design's largest coded
    distance along a numeric factor (a CCD's axial distance; 1 for a factorial); a categorical factor's level is
    no coordinate of a sphere."""
    if region in (None, "cube"):
        return {}
    factors = next(iter(analysis.fits.values())).factors
    cats = [f.name for f in factors if f.categorical]
    if region == "sphere" and cats:
        raise InputError(f"--region sphere: the categorical factor {cats[0]} is no coordinate of a sphere; "
                         "give --region cube or alpha")
    numeric = [j for j, f in enumerate(factors) if not f.categorical]
    if not numeric:
        return {}
    alpha = max(float(abs(fit.coded_runs[:, numeric]).max()) for fit in analysis.fits.values())
    return {"radius": alpha} if region == "sphere" else {"cube": alpha}


def _limit_ranges(factors, limits: dict, half: float) -> dict:
    """``optimize``'s ``ranges`` (actual units) from hard limits: each side its limit, or the region's edge
    (``half`` coded units from the centre) where it has none."""
    by = {f.name: f for f in factors}
    return {k: (by[k].decode(-half) if lo is None else lo, by[k].decode(half) if hi is None else hi)
            for k, (lo, hi) in limits.items()}


def _optimize_table(target: Path, columns: Columns, changes: Changes, goals: dict, importance: dict,
                    region: str | None, starts: int | None, seed: int | None) -> Optimum:
    analysis = analyze_table(target, columns, changes)
    if not goals:
        raise InputError("--goal: give at least one goal, e.g. --goal y=max (or --goals FILE.yaml)")
    unknown = [k for k in list(goals) + list(importance) if k not in analysis.fits]
    if unknown:
        raise InputError(f"--goal: no model for response '{unknown[0]}' (responses: {', '.join(analysis.fits)})")
    gl = [Goal(k, **{"importance": importance.get(k, 3), **parse_goal(v, k)}) for k, v in goals.items()]
    factors, limits = table_factors(columns.factors)
    keywords = _table_region(region, analysis)
    ranges = _limit_ranges(factors, limits, keywords.get("radius") or keywords.get("cube") or 1.0)
    return optimize(analysis.fits, gl, ranges=ranges or None, starts=starts if starts is not None else 20,
                    seed=seed or 0, **keywords)


def optimize_data(target, columns: Columns, changes: Changes, goals: dict, importance: dict,
                  region: str | None = None, starts: int | None = None, seed: int | None = None,
                  force: bool = False) -> tuple[Optimum, list[str]]:
    """``rsm-tune optimize``: a campaign folder's optimum (written there, :func:`rsm_tune.folders.optimize_folder`)
    or a table's (in ``region``, within its factors' hard limits); goals are texts by response.

    Returns the Optimum and the folder's step notes (none for a table).
    """
    target = Path(target)
    if not target.is_dir():
        return _optimize_table(target, columns, changes, goals, importance, region, starts, seed), []
    if region:
        raise InputError(f"--region: {target} is a campaign folder, which searches its design's region; "
                         "--region is for a CSV file")
    return optimize_folder(target, goals=goals, importance=importance, starts=starts, seed=seed, force=force,
                           analysis=_folder_changes(target, columns, changes))


def predict_data(target, columns: Columns, changes: Changes, at: dict) -> PointPrediction:
    """``rsm-tune predict``: the models of a campaign folder or a table at ``at`` (texts by factor)."""
    target = Path(target)
    if target.is_dir():
        return predict_folder(target, at, _folder_changes(target, columns, changes))
    return point_prediction(analyze_table(target, columns, changes).fits, at)


def steepest_data(target, columns: Columns, changes: Changes, response: str, goal: str, run: bool = False,
                  executor: str | None = None, workers: int | None = None, address: str | None = None,
                  quiet: bool = True, **path) -> SteepestPath:
    """``rsm-tune steepest``: the steepest path (or ridge) of ``response`` from a campaign folder's model, run
    there with ``run`` (:func:`rsm_tune.sequential.steepest_folder`), or from a table's model, within its
    factors' hard limits; ``path``: steps, step_size, by, canonical."""
    target = Path(target)
    if target.is_dir():
        return steepest_folder(target, response, goal, run=run, executor=executor, workers=workers,
                               address=address, quiet=quiet, analysis=_folder_changes(target, columns, changes),
                               **path)
    if run:
        raise InputError(f"--run: {target} is a CSV file; a path runs from a campaign output folder")
    return steepest_path(analyze_table(target, columns, changes).fits[response], goal,
                         limits=table_factors(columns.factors)[1], **path)
