"""The design's linear constraints on a figure's two-factor slice: where the slice keeps them, each
constraint's boundary across it, and the outside hatched on a plane.

The two-factor slices of a campaign with linear constraints (its contours, surfaces, overall desirability
and overlay plots) hatch (grey, on a surface) the part of the slice outside them and draw each
constraint's boundary, the other factors held at the figure's reference point (:func:`constraint_mask`,
:func:`constraint_boundaries`); without constraints nothing changes.
"""
from __future__ import annotations

import numpy as np

from ..region import kept
from .modelgrid import HATCH, LIMIT, OUTSIDE


def constraint_mask(constraints, factors, X: np.ndarray, shape: tuple | None = None) -> np.ndarray | None:
    """Where the coded grid a figure predicts on keeps the campaign's linear constraints.

    Parameters
    ----------
    constraints : sequence of LinearConstraint
        The campaign's ``design.constraints`` (:func:`rsm_tune.region.parse_constraint`), over its numeric factors.
    factors : sequence of Factor
        The figure's factors, in the order of ``X``'s columns (the categorical ones take no part).
    X : numpy.ndarray
        The coded grid, a row per point (:func:`_grid`'s).
    shape : tuple, optional
        The mask's shape (the grid's ``A.shape``); default one entry per row of ``X``.

    Returns
    -------
    numpy.ndarray or None
        True where every constraint holds (:func:`rsm_tune.region.kept`); None without constraints, when a
        figure masks and draws nothing more.
    """
    if not constraints:
        return None
    num = [k for k, f in enumerate(factors) if not f.categorical]
    ok = kept(constraints, [factors[k] for k in num], np.asarray(X, dtype=float)[:, num])
    return ok if shape is None else ok.reshape(shape)


def _segment(ai: float, aj: float, rest: float, lim: float, n: int = 101):
    """``(u, v)``: ``n`` points of the line ``ai u + aj v = rest`` inside the square ``[-lim, lim]^2``, or None
    when it misses the square (or involves neither axis)."""
    swap = abs(ai) > abs(aj)  # run along the axis of the smaller coefficient: the other is solved for
    p, q = (aj, ai) if swap else (ai, aj)
    if abs(q) < 1e-12:
        return None
    if abs(p) < 1e-12:
        lo, hi = (-lim, lim) if abs(rest / q) <= lim else (0.0, 0.0)
    else:
        ends = sorted(((rest - q * lim) / p, (rest + q * lim) / p))
        lo, hi = max(-lim, ends[0]), min(lim, ends[1])
    if hi <= lo:
        return None
    t = np.linspace(lo, hi, n)
    w = (rest - p * t) / q
    return (w, t) if swap else (t, w)


def constraint_boundaries(constraints, factors, i: int, j: int, ref_coded: np.ndarray,
                          lim: float = 1.0) -> list[np.ndarray]:
    """Each constraint's boundary across the slice of a figure over two factors.

    Parameters
    ----------
    constraints : sequence of LinearConstraint
        The campaign's, over its numeric factors.
    factors : sequence of Factor
        The figure's factors (the categorical ones take no part).
    i, j : int
        The factors of the axes; the others are held at ``ref_coded``.
    ref_coded : numpy.ndarray
        Every factor's coded value.
    lim : float
        The slice spans ``[-lim, lim]`` coded units along each axis.

    Returns
    -------
    list of numpy.ndarray
        For each constraint whose plane crosses the slice, 101 coded points (every factor's column) along
        it, from one edge of the slice to the other; a constraint that misses the slice has none.
    """
    num = [k for k, f in enumerate(factors) if not f.categorical]
    ref = np.asarray(ref_coded, dtype=float)
    lines = []
    for c in constraints or ():
        a = np.zeros(len(factors))
        a[num], b = c.coded([factors[k] for k in num])
        seg = _segment(a[i], a[j], b - a @ ref + a[i] * ref[i] + a[j] * ref[j], lim)
        if seg is not None:
            X = np.tile(ref, (len(seg[0]), 1))
            X[:, i], X[:, j] = seg
            lines.append(X)
    return lines


def _constrained(constraints, factors, i: int, j: int, ref_coded, X: np.ndarray, shape: tuple, lim: float = 1.0):
    """``(mask, lines)`` of a slice's grid (:func:`constraint_mask`, :func:`constraint_boundaries`);
    ``(None, [])`` without constraints."""
    ok = constraint_mask(constraints, factors, X, shape)
    return (None, []) if ok is None else (ok, constraint_boundaries(constraints, factors, i, j, ref_coded, lim))


def _outside(ax, A, B, ok, lines, factors, i: int, j: int) -> None:
    """Hatch the slice where ``ok`` is False, draw the constraints' boundaries (``lines``, coded rows), and name
    both in the legend; nothing without constraints (``ok`` None)."""
    if ok is None:
        return
    if not ok.all():
        ax.contourf(A, B, (~ok).astype(float), levels=[0.5, 1.5], colors=["white"], alpha=0.55, hatches=[HATCH])
    for L in lines:
        ax.plot(factors[i].decode(L[:, i]), factors[j].decode(L[:, j]), color=LIMIT, linestyle="--",
                linewidth=1.3, zorder=2)
    ax.fill([], [], facecolor="white", edgecolor="0.3", hatch=HATCH, label=OUTSIDE)
    if lines:
        ax.plot([], [], color=LIMIT, linestyle="--", linewidth=1.3, label="constraint boundary")
