"""The runs a response-surface model is fitted to (:class:`FitData`): the table's columns read and checked,
the factors coded, the blocks as sum-to-zero columns and the response transformed.

A column that is missing, non-numeric or infinite, a categorical level unknown or without runs, or a
response beyond what the statistics accept is an InputError naming the table and the run;
:func:`rsm_tune.model.fit` fits what :func:`fit_data` returns.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pandas as pd

from .errors import InputError, excerpt
from .factors import Factor, as_factor
from .transforms import LOGIT_OFFSET, check_domain, forward, logit_bounds

#: a response whose runs all agree to this share of its largest magnitude is constant (a success rate of 1 in every
#: run, a spread of 0): it is fitted as such, every effect zero, and R2 is undefined (there is no variation to explain)
CONSTANT_RTOL = 1e-12


#: the largest magnitude of a response value (and of its transform) the statistics accept, and the smallest of a
#: non-zero one: sums of squares, Box-Cox's powers y^L (|L| <= 3) and their squares stay far from overflow
MAX_RESPONSE = 1e40
MIN_RESPONSE = 1e-40


def as_factors(factors) -> tuple[Factor, ...]:
    if isinstance(factors, (str, dict, Factor)):
        factors = [factors]
    return tuple(as_factor(f, f"factors[{i}]") for i, f in enumerate(factors))


def _numeric(df: pd.DataFrame, col: str, source: str) -> np.ndarray:
    if col not in df.columns:
        raise InputError(f"{source}: no column '{col}' (columns: {', '.join(map(str, df.columns))})")
    column = df[col]
    if isinstance(column.dtype, np.dtype) and column.dtype.kind in "fiub":  # numbers already: none to read
        out = column.to_numpy(dtype=float)
    else:
        vals = pd.to_numeric(column, errors="coerce")
        bad = vals.isna() & column.notna() & (column.astype(str).str.strip() != "")
        if bad.any():
            i = int(np.flatnonzero(bad.to_numpy())[0])
            raise InputError(f"{source}: column '{col}' row {i + 1}: non-numeric value {excerpt(column.iloc[i])}")
        out = vals.to_numpy(dtype=float)
    inf = np.isinf(out)
    if inf.any():
        i = int(np.flatnonzero(inf)[0])
        raise InputError(f"{source}: column '{col}' row {i + 1}: infinite value {out[i]:g}")
    return out


def _blocks(values: np.ndarray) -> tuple[np.ndarray, list]:
    levels = list(pd.unique(values))
    B = np.zeros((len(values), max(len(levels) - 1, 0)))
    for j, lev in enumerate(levels[:-1]):
        B[values == lev, j] = 1.0
        B[values == levels[-1], j] = -1.0
    return B, levels


@dataclass(frozen=True)
class FitData:
    """The runs a model is fitted to: coded factors, the (transformed) response, blocks, labels."""

    names: list
    X_coded: np.ndarray
    y_raw: np.ndarray
    y: np.ndarray
    B: np.ndarray
    block_keys: np.ndarray
    labels: np.ndarray
    warnings: tuple
    C: np.ndarray | None = None  # the centred centre-point indicator (n x 1) of a curvature-adjusted model
    levels: dict | None = None  # categorical factor -> its number of levels (X_coded holds its level index)

    @property
    def numeric(self) -> np.ndarray:
        """The coded settings of the numeric factors."""
        return self.X_coded[:, [j for j, n in enumerate(self.names) if n not in (self.levels or {})]]

    @property
    def n(self) -> int:
        return len(self.y)

    @property
    def base(self) -> np.ndarray:
        """The columns every model keeps: the intercept, the blocks and the curvature column."""
        return np.column_stack([np.ones(self.n), self.B] + ([] if self.C is None else [self.C]))


def fit_data(df, factors, response, transform, block, run_labels, source) -> FitData:
    """The runs with a response, coded; a column that is missing, non-numeric or empty is an InputError."""
    yall = _numeric(df, response, source)
    cols = {f.name: _levels(df, f, source) if f.categorical else _numeric(df, f.name, source) for f in factors}
    keep = ~np.isnan(yall)
    warnings = []
    if (~keep).sum():
        warnings.append(f"{response}: {int((~keep).sum())} run(s) with an empty response left out")
    for n, v in cols.items():
        if np.isnan(v[keep]).any():
            raise InputError(f"{source}: column '{n}' has empty values in runs with a response")
    _check_observed(factors, cols, keep, response, source)
    y_raw = yall[keep]
    X_coded = np.column_stack([f.code(cols[f.name][keep]) for f in factors])
    labels = np.asarray(run_labels)[keep] if run_labels is not None else np.arange(1, keep.sum() + 1)
    if block is not None:
        if block not in df.columns:
            raise InputError(f"{source}: no block column '{block}'")
        B, _ = _blocks(df[block].to_numpy()[keep])
        block_keys = df[block].to_numpy()[keep].astype(str)[:, None]
    else:
        B, block_keys = np.zeros((len(y_raw), 0)), np.zeros((len(y_raw), 0))
    if constant_level(y_raw) is not None:  # fitted untransformed (_fit): a spread of 0 has no log
        transform = "none"
    check_domain(transform, y_raw, f"{source}: {response}")
    _check_range(y_raw, f"{source}: {response}", labels)
    if (lb := logit_bounds(transform)) is not None and np.isin(y_raw, lb).any():
        warnings.append(f"{source}: {response}: {int(np.isin(y_raw, lb).sum())} run(s) at a bound of its logit "
                        f"transform [{lb[0]:g}, {lb[1]:g}] moved inside by {LOGIT_OFFSET:g} of the span")
    with np.errstate(over="ignore", under="ignore", divide="ignore"):
        y = forward(transform)(y_raw)
    _check_range(y, f"{source}: {response}: after its {transform} transform", labels)
    levels = {f.name: len(f.levels) for f in factors if f.categorical}
    return FitData([f.name for f in factors], X_coded, y_raw, y, B, block_keys, labels, tuple(warnings),
                 levels=levels)



def _check_range(y: np.ndarray, where: str, labels) -> None:
    """Every value of ``y`` is 0 or of a magnitude from :data:`MIN_RESPONSE` to :data:`MAX_RESPONSE`."""
    a = np.abs(y)
    bad = ~np.isfinite(a) | (a > MAX_RESPONSE) | ((a < MIN_RESPONSE) & (a > 0))
    if bad.any():
        i = int(np.flatnonzero(bad)[0])
        raise InputError(f"{where}: run {labels[i]}: value {y[i]:g} is beyond what the statistics accept (0, or a "
                         f"magnitude from {MIN_RESPONSE:g} to {MAX_RESPONSE:g}: MAX_RESPONSE); rescale the "
                         "response (other units)")


def _levels(df: pd.DataFrame, f: Factor, source: str) -> np.ndarray:
    """A categorical factor's column as level indices (NaN where empty); an unknown level is an InputError."""
    if f.name not in df.columns:
        raise InputError(f"{source}: no column '{f.name}' (columns: {', '.join(map(str, df.columns))})")
    out = np.full(len(df), np.nan)
    for i, v in enumerate(df[f.name].tolist()):
        if v is None or (isinstance(v, float) and np.isnan(v)):
            continue
        try:
            out[i] = f.level_index(v)
        except ValueError:
            raise InputError(f"{source}: column '{f.name}' row {i + 1}: unknown level {excerpt(v)} "
                             f"(levels: {', '.join(map(str, f.levels))})") from None
    return out


def _check_observed(factors, cols: dict, keep: np.ndarray, response: str, source: str) -> None:
    """Every level of each categorical factor has a run with a response: the effect coding estimates an effect
    for each level, and a level without runs would leave its columns aliased with the others."""
    for f in factors:
        if f.categorical:
            seen = set(cols[f.name][keep].astype(int).tolist())
            absent = [str(v) for i, v in enumerate(f.levels) if i not in seen]
            if absent:
                raise InputError(f"{source}: {response}: column '{f.name}' has no run with a response at level "
                                 f"'{absent[0]}' (levels: {', '.join(map(str, f.levels))}); every level needs runs "
                                 "to estimate its effect: leave the level out or add runs at it")


def constant_level(y: np.ndarray) -> float | None:
    """The level of a constant response (:data:`CONSTANT_RTOL`), else None."""
    if len(y) < 2:
        return None
    scale = float(np.max(np.abs(y)))
    return float(np.mean(y)) if np.ptp(y) <= CONSTANT_RTOL * scale else None
