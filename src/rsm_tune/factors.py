"""Design factors: :class:`Factor` (a factor's factorial levels, its coding, a discrete factor's allowed
values, a categorical factor's levels), read from the command line's ``NAME:LOW:HIGH`` and
``NAME=LEVEL1,LEVEL2,...`` or a campaign-style mapping, and the checks of a design's values against the
factors' levels and limits.

Coding: ``coded = (x - mid) / half_range`` with ``mid`` and ``half_range`` taken from the factorial levels
``low`` and ``high``; a categorical factor's level is coded as its index.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pandas as pd

from .errors import InputError

#: the most levels a categorical factor may have (a campaign's and the command line's)
MAX_LEVELS = 50
#: the largest magnitude of a factor's limits: the actual-units equation of a cubic model (powers up to 3) stays far
#: from overflow
MAX_FACTOR_MAGNITUDE = 1e50
#: the smallest span ``high - low`` of a factor, absolute and relative to its largest limit: coded values keep 9
#: significant digits and ``1 / half_range^3`` stays finite (``x:-1e-320:1e-320`` was a LinAlgError)
MIN_FACTOR_SPAN, MIN_FACTOR_SPAN_RTOL = 1e-50, 1e-9


def span_error(lo: float, hi: float) -> str | None:
    """Why the limits ``lo < hi`` of a numeric factor are beyond what the statistics accept, or None."""
    big = max(abs(lo), abs(hi))
    if big > MAX_FACTOR_MAGNITUDE:
        return f"limits beyond +-{MAX_FACTOR_MAGNITUDE:g} ({lo:g}, {hi:g}) are not accepted (MAX_FACTOR_MAGNITUDE)"
    if hi - lo < max(MIN_FACTOR_SPAN, MIN_FACTOR_SPAN_RTOL * big):
        return (f"the span high - low = {hi - lo:g} is too small to code ({lo:g} to {hi:g}; at least "
                f"{MIN_FACTOR_SPAN:g} and {MIN_FACTOR_SPAN_RTOL:g} of the larger limit: MIN_FACTOR_SPAN)")
    return None


@dataclass(frozen=True)
class Factor:
    """A design factor with its factorial levels ``low`` and ``high`` (actual units)."""

    name: str
    low: float
    high: float
    symbol: str = ""
    units: str = ""
    values: tuple | None = None  # a discrete factor's allowed values (actual units), ascending
    levels: tuple | None = None  # a categorical factor's levels (text); coded, a level is its index 0..k-1

    @property
    def categorical(self) -> bool:
        return self.levels is not None

    @property
    def allowed_coded(self) -> np.ndarray | None:
        """A discrete factor's allowed values in coded units, or None (a continuous factor)."""
        return None if self.values is None else self.code(np.asarray(self.values, dtype=float))

    def nearest(self, x):
        """The allowed value nearest to ``x`` (actual units); ``x`` itself for a continuous factor."""
        if self.values is None:
            return x
        vals = np.asarray(self.values, dtype=float)
        x = np.asarray(x, dtype=float)
        return vals[np.argmin(np.abs(x[..., None] - vals), axis=-1)]

    @property
    def mid(self) -> float:
        return (self.low + self.high) / 2.0

    @property
    def half_range(self) -> float:
        return (self.high - self.low) / 2.0

    def code(self, x):
        """Actual units -> coded units (a categorical factor: level -> its index)."""
        if self.levels is not None:
            return self.level_index(x)
        return (np.asarray(x, dtype=float) - self.mid) / self.half_range

    def decode(self, c):
        """Coded units -> actual units (a categorical factor: index -> its level, text)."""
        if self.levels is not None:
            idx = np.rint(np.asarray(c, dtype=float)).astype(int)
            out = np.asarray(self.levels, dtype=object)[idx]
            return str(out) if np.ndim(out) == 0 else out
        return self.mid + np.asarray(c, dtype=float) * self.half_range

    def level_index(self, x):
        """A categorical factor's level (text; an index passes) -> its index, as float; ValueError for another."""
        where = {str(v): i for i, v in enumerate(self.levels)}
        arr = np.asarray(x, dtype=object)
        flat = [where[str(v)] if str(v) in where else _index_of(v, len(self.levels)) for v in arr.ravel()]
        out = np.asarray(flat, dtype=float).reshape(arr.shape)
        return float(out) if out.ndim == 0 else out


def _index_of(v, k: int) -> float:
    if isinstance(v, (int, float, np.integer, np.floating)) and not isinstance(v, bool) and float(v) in range(k):
        return float(v)
    raise ValueError(f"unknown level {v!r}")


def category_levels(factors) -> dict:
    """Each categorical factor's name -> its number of levels (the ``levels`` of :mod:`rsm_tune.terms`)."""
    return {f.name: len(f.levels) for f in factors if getattr(f, "categorical", False)}


def is_two_level(coded: np.ndarray) -> bool:
    """True when every run is a corner (all factors at +-1) or the centre, with at least one corner."""
    a = np.abs(np.asarray(coded, dtype=float))
    corner = np.all(np.abs(a - 1) < 1e-9, axis=1)
    centre = np.all(a < 1e-9, axis=1)
    return bool(corner.any() and np.all(corner | centre))


def outside_levels(design: pd.DataFrame, factors: list[Factor]) -> list[str]:
    """Factors whose design values leave [low, high] (axial points beyond the factorial levels)."""
    return [f.name for f in factors if not f.categorical and (design[f"{f.name}_coded"].abs() > 1 + 1e-9).any()]


def limit_breach(values: dict, limits: dict) -> tuple[str, float, str, float] | None:
    """The first factor value outside its hard limits, as ``(name, value, "min" or "max", the limit)``, or
    None; ``limits`` maps a factor to ``(min, max)`` in actual units (None for no limit)."""
    for name, v in values.items():
        lo, hi = limits.get(name, (None, None))
        if lo is not None and v < lo - 1e-12:
            return name, float(v), "min", lo
        if hi is not None and v > hi + 1e-12:
            return name, float(v), "max", hi
    return None


def parse_factor_option(text: str, label: str = "--factor") -> Factor:
    """``x1`` (already coded), ``time:80:90`` (actual units with factorial levels 80 and 90) or
    ``gear=1,2,3`` (a categorical factor: its levels, text, in the order given).

    ``label`` names the input in error messages (the command line's option, or an argument).
    """
    if "=" in text:
        return categorical_option(text, label)
    parts = text.split(":")
    if len(parts) == 1:
        return Factor(parts[0], -1.0, 1.0)
    if len(parts) != 3:
        raise InputError(f"{label}: expected NAME, NAME:LOW:HIGH or NAME=LEVEL1,LEVEL2,..., got {text!r}")
    try:
        lo, hi = float(parts[1]), float(parts[2])
    except ValueError:
        raise InputError(f"{label}: LOW and HIGH must be numbers in {text!r}") from None
    return _checked_factor(parts[0], lo, hi, f"{label} {parts[0]}")


def categorical_option(text: str, label: str = "--factor") -> Factor:
    """A categorical factor from ``NAME=LEVEL1,LEVEL2,...``: its levels are text (``gear=1,2,3`` too), in the
    order given (the effect coding's: ``NAME[1]`` is the first level's column, the last level is -1 in every
    column), spaces around each ignored; at least two, distinct, at most :data:`MAX_LEVELS`."""
    name, _, rest = text.partition("=")
    name = name.strip()
    if not name or ":" in name:
        raise InputError(f"{label}: expected NAME=LEVEL1,LEVEL2,... (a categorical factor), got {text!r}")
    where = f"{label} {name}"
    levels = [v.strip() for v in rest.split(",")]
    if len(levels) < 2:
        raise InputError(f"{where}: a categorical factor needs at least two levels, got {text!r}")
    if len(levels) > MAX_LEVELS:
        raise InputError(f"{where}: at most {MAX_LEVELS} levels, got {len(levels)}")
    if "" in levels:
        raise InputError(f"{where}: level {levels.index('') + 1} is empty in {text!r}")
    twice = [v for i, v in enumerate(levels) if v in levels[:i]]
    if twice:
        raise InputError(f"{where}: duplicate level {twice[0]!r}")
    return Factor(name, 0.0, len(levels) - 1.0, levels=tuple(levels))


def _checked_factor(name: str, lo: float, hi: float, where: str, symbol: str = "", units: str = "") -> Factor:
    if not (np.isfinite(lo) and np.isfinite(hi)):
        raise InputError(f"{where}: low and high must be finite numbers, got {lo:g} and {hi:g}")
    if lo >= hi:
        raise InputError(f"{where}: low >= high ({lo:g} >= {hi:g})")
    if (why := span_error(lo, hi)) is not None:
        raise InputError(f"{where}: {why}")
    return Factor(name, lo, hi, symbol, units)


def as_factor(value, where: str = "factors") -> Factor:
    """A Factor from a Factor, a campaign-style mapping ``{name, low, high[, symbol, units]}`` or a string
    ``NAME`` / ``NAME:LOW:HIGH`` / ``NAME=LEVEL1,LEVEL2,...`` (categorical); errors name ``where`` (the
    argument), not a command-line option."""
    if isinstance(value, Factor):
        return value
    if isinstance(value, str):
        return parse_factor_option(value, where)
    if isinstance(value, dict):
        missing = [k for k in ("name", "low", "high") if k not in value]
        if missing:
            raise InputError(f"{where}: a factor mapping needs name, low and high; missing {', '.join(missing)}")
        unknown = sorted(set(value) - {"name", "low", "high", "symbol", "units"})
        if unknown:
            raise InputError(f"{where}: unknown key '{unknown[0]}' (known: name, low, high, symbol, units)")
        try:
            lo, hi = float(value["low"]), float(value["high"])
        except (TypeError, ValueError):
            raise InputError(f"{where} {value['name']}: low and high must be numbers") from None
        return _checked_factor(str(value["name"]), lo, hi, f"{where} {value['name']}", value.get("symbol", ""),
                               value.get("units", ""))
    raise InputError(f"{where}: expected a Factor, a mapping {{name, low, high}} or 'NAME:LOW:HIGH', "
                     f"got {type(value).__name__}")
