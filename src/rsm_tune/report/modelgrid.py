"""What a report's figures compute without drawing: the stored model evaluated at coded settings, the grid
of a two-factor slice, the categorical levels a figure is drawn at, and the colours and words the figures
and their captions share.

Kept apart from :mod:`rsm_tune.report.drawing` (matplotlib) so that a report whose figures are all up to
date collects its figures' inputs, and the interactive surfaces, without importing matplotlib.
"""
from __future__ import annotations

import numpy as np

from ..modelspec import ModelSpec

POINT = "#1f77b4"
LIMIT = "#d62728"
#: the legend entry (and the report's caption words) of the hatched part of a slice outside the constraints
OUTSIDE = "outside the design constraints"
HATCH = "////"


def evaluate(resp: dict, names: list[str], X_coded: np.ndarray) -> np.ndarray:
    """The stored model of one response at coded settings, in the response's units (its
    :class:`rsm_tune.modelspec.ModelSpec`, as ``predict`` and the optimiser evaluate it)."""
    return ModelSpec.from_stored(resp, names).mean(X_coded)


def at_levels(factors, ref_coded) -> str:
    """`` at planner = rrtstar``: the categorical factors' levels a figure is drawn at (empty without them)."""
    held = [f"{f.name} = {f.decode(ref_coded[j])}" for j, f in enumerate(factors) if f.categorical]
    return f" at {', '.join(held)}" if held else ""


def _grid(factors, i, j, ref_coded, lim=1.0, n=41):
    u = np.linspace(-lim, lim, n)
    A, B = np.meshgrid(u, u)
    X = np.tile(ref_coded, (A.size, 1))
    X[:, i], X[:, j] = A.ravel(), B.ravel()
    fa, fb = factors[i], factors[j]
    return X, fa.decode(A), fb.decode(B)


def axis_label(factor) -> str:
    return f"{factor.name} ({factor.units})" if factor.units else factor.name


def _resp_label(name: str, units: str = "") -> str:
    return f"{name} ({units})" if units else name
