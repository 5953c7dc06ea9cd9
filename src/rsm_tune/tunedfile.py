"""A tuned-parameter file read for export, and checked: :class:`TunedFile` (its ``params``, ``provenance``,
the method a categorical factor chose and its gain schedule), and a flight class's gains looked up in its
schedule (``--at``, :func:`scheduled_at`).

A parameter is a number or, from a categorical factor, a level: text (or the number it was declared as).
A bad file is an :class:`~rsm_tune.errors.InputError` naming the file and the field.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from pathlib import Path

from .errors import InputError, excerpt
from .records import Record
from .schedule import Schedule
from .specfile import read_yaml

#: the largest magnitude of a parameter: a YAML integer may have any number of digits, and float() refuses them
MAX_NUMBER = 1e300
#: the provenance keys the export's first comment line quotes
_HEADER_KEYS = ("campaign", "campaign_hash", "date")
#: the keys under tuned.yaml's ``params`` that hold the method a categorical factor chose (as the planner reads)
METHOD_KEYS = ("planner", "method")
#: the longest text a parameter may hold: a categorical factor's level (rsm_tune.campaignspec.MAX_LEVEL_TEXT)
MAX_TEXT = 100


@dataclass(frozen=True)
class TunedFile(Record):
    """A tuned-parameter file as read: its ``params`` and ``provenance``.

    Attributes
    ----------
    path : str
        The file, as given.
    params : dict
        Parameter name -> number, or a categorical factor's level (text, or a number).
    provenance : dict
        Where they came from (empty when the file has none).
    chosen : str or None
        The method a categorical factor chose (``params.planner``), kept out of ``params``.
    chosen_key : str
        The key it was under (``planner`` or ``method``).
    """

    path: str
    params: dict
    provenance: dict = field(default_factory=dict)
    chosen: str | None = None
    chosen_key: str = "planner"
    schedule: dict | None = None  # the gain schedule ({features, grid, table}), when the file has one

    @property
    def method(self) -> str | None:
        """The method a categorical factor chose (``params.planner``), else the one the campaign fixed
        (``provenance.fixed.method``), or None."""
        if self.chosen is not None:
            return self.chosen
        fixed = self.provenance.get("fixed")
        method = fixed.get("method") if isinstance(fixed, dict) else None
        return method if isinstance(method, str) else None


def read_tuned(path) -> TunedFile:
    """Read and check a tuned-parameter file.

    Parameters
    ----------
    path : str or Path
        A tuned.yaml: ``{params: {name: number, ...}, provenance: {...}}``.

    Returns
    -------
    TunedFile

    Raises
    ------
    InputError
        A missing or unreadable file, bad YAML, no ``params`` mapping, a value that is no number, or a
        ``provenance`` that is no mapping; the message names the file and the field.
    """
    data = read_yaml(Path(path))
    if not isinstance(data, dict) or not isinstance(data.get("params"), dict) or not data["params"]:
        raise InputError(f"{path}: field 'params' is missing, empty or not a mapping (not a tuned.yaml?)")
    params = dict(data["params"])
    for name in params:
        if not isinstance(name, str):  # YAML reads an unquoted null, true or 1 as no text
            raise InputError(f"{path}: params: a parameter's name must be text, got {excerpt(name)} "
                             f"(YAML reads an unquoted {excerpt(name)} as a {type(name).__name__}; quote it)")
    chosen, chosen_key = _chosen(path, params)
    for name, value in params.items():
        _check_value(path, name, value)
    provenance = data.get("provenance") or {}
    if not isinstance(provenance, dict):
        raise InputError(f"{path}: field 'provenance' is not a mapping")
    for key in _HEADER_KEYS:  # written into the export's comment line: one line of text (or a number, a date)
        value = provenance.get(key)
        if value is not None and (isinstance(value, (dict, list, bool)) or not str(value).isprintable()):
            raise InputError(f"{path}: provenance.{key}: expected one line of text, got {excerpt(value)}")
    fixed = provenance.get("fixed")
    if fixed is not None and not isinstance(fixed, dict):
        raise InputError(f"{path}: provenance.fixed is not a mapping")
    schedule = data.get("schedule")
    if schedule is not None:
        _check_schedule(schedule, path)
    return TunedFile(str(path), params, provenance, chosen, chosen_key, schedule)


def _chosen(path, params: dict) -> tuple[str | None, str]:
    """The method a categorical factor chose (``params.planner`` or ``params.method``, popped) and its key."""
    named = {k: params.pop(k) for k in METHOD_KEYS if k in params}
    for key, value in named.items():
        if not isinstance(value, str) or not value.strip() or len(value) > MAX_TEXT or not value.isprintable():
            raise InputError(f"{path}: params.{key}: expected a method's name, got {excerpt(value)}")
    if len(set(named.values())) > 1:
        raise InputError(f"{path}: params.planner {named['planner']!r} and params.method {named['method']!r} "
                         "name different methods; give one")
    key = next(iter(named), "planner")
    return named.get(key), key


def _check_value(path, name: str, value) -> None:
    """A parameter is a finite number or a categorical factor's level: one line of text (an InputError else)."""
    if isinstance(value, str):
        if not value.strip() or len(value) > MAX_TEXT or not value.isprintable():
            raise InputError(f"{path}: params.{name}: a level (text) must be one line of at most {MAX_TEXT} "
                             f"printable characters, got {excerpt(value)}")
    elif isinstance(value, bool) or not isinstance(value, (int, float)) or not abs(value) <= MAX_NUMBER:
        raise InputError(f"{path}: params.{name}: expected a finite number (at most {MAX_NUMBER:g} in size) or a "
                         f"level (text), got {excerpt(value)}")


def parse_at(text: str, names: list[str], option: str = "--at") -> dict[str, float]:
    """``name=value,...`` as ``{name: float}``, every name among ``names`` and each of them given once."""
    out: dict[str, float] = {}
    for part in str(text).split(","):
        key, eq, value = part.partition("=")
        key = key.strip()
        try:
            number = float(value)
        except ValueError:
            number = float("nan")
        if not eq or not key or not math.isfinite(number):
            raise InputError(f"{option} {text!r}: expected name=number pairs separated by commas "
                             f"(features: {', '.join(names)})")
        if key not in names or key in out:
            what = f"feature {key!r} is given twice" if key in out else f"unknown feature {key!r}"
            raise InputError(f"{option}: {what} (the schedule's features: {', '.join(names)})")
        out[key] = number
    missing = [n for n in names if n not in out]
    if missing:
        raise InputError(f"{option}: no value for feature(s) {', '.join(missing)} (give every one of "
                         f"{', '.join(names)})")
    return out


def scheduled_at(tuned: TunedFile, at: str) -> tuple[TunedFile, tuple[str, ...]]:
    """The tuned file as if its ``params`` were the gains its schedule gives the flight class ``at``
    (``name=value,...``; :meth:`rsm_tune.schedule.Schedule.lookup`), its schedule left out; and a warning for
    each feature clamped to the schedule's grid."""
    if tuned.schedule is None:
        raise InputError(f"{tuned.path}: --at: the file has no schedule section (its params are for every flight)")
    features = parse_at(at, list(tuned.schedule["features"]))
    found = Schedule.from_dict(tuned.schedule, f"{tuned.path}: schedule").lookup(features)
    params = dict(found.params)
    chosen = params.pop("planner", tuned.chosen)
    prov = {**tuned.provenance, "scheduled_at": features}
    grid = tuned.schedule["grid"]
    said = tuple(f"--at {n}={given:g} lies outside the schedule's grid [{min(grid[n]):g}, {max(grid[n]):g}]: "
                 f"the gains are those at {used:g}" for n, (given, used) in found.clamped.items())
    return replace(tuned, params=params, chosen=chosen, schedule=None, provenance=prov), said


def _check_schedule(schedule, path) -> None:
    """A schedule section's shape: ``features`` names, a ``grid`` of numbers per feature, ``table`` rows each with
    every feature at a grid level and ``params`` of numbers or names; an InputError naming the field."""
    names = schedule.get("features") if isinstance(schedule, dict) else None
    if not isinstance(names, list) or not names or not all(isinstance(n, str) for n in names):
        raise InputError(f"{path}: schedule.features: expected a list of feature names")
    grid = schedule.get("grid")
    if not isinstance(grid, dict) or set(grid) != set(names) or not all(
            isinstance(v, list) and v and all(_is_number(x) for x in v) for v in grid.values()):
        raise InputError(f"{path}: schedule.grid: expected a list of numbers for each of {', '.join(names)}")
    table = schedule.get("table")
    if not isinstance(table, list) or not table:
        raise InputError(f"{path}: schedule.table: expected a list of rows")
    for i, row in enumerate(table):
        feats = row.get("features") if isinstance(row, dict) else None
        params = row.get("params") if isinstance(row, dict) else None
        if not isinstance(feats, dict) or set(feats) != set(names) or not all(
                _is_number(feats[n]) and feats[n] in grid[n] for n in names):
            raise InputError(f"{path}: schedule.table[{i}].features: expected a grid level of each of "
                             f"{', '.join(names)}")
        if not isinstance(params, dict) or not params or set(params) != set(table[0].get("params") or ()) or not all(
                _is_number(v) or isinstance(v, str) for v in params.values()):
            raise InputError(f"{path}: schedule.table[{i}].params: expected the same parameters as the first row, "
                             "each a number or a name")


def _is_number(value) -> bool:
    return not isinstance(value, bool) and isinstance(value, (int, float)) and abs(value) <= MAX_NUMBER
