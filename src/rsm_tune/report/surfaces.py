"""The stored model of one response over the factors: its perturbation plot, and over a pair of factors its
response surface (3D) and its contours, the runs and the optimum marked, the design constraints drawn
(:mod:`rsm_tune.report.slices`).
"""
from __future__ import annotations

import numpy as np
from matplotlib.ticker import FormatStrFormatter

from .drawing import _colour_scale, _figure, _layout, _subplots, _title
from .modelgrid import LIMIT, OUTSIDE, _grid, _resp_label, at_levels, axis_label, evaluate
from .slices import _constrained, _outside


def perturbation(resp: dict, name: str, factors, ref_coded: np.ndarray, units: str = "",
                 reference: str = "the reference point"):
    """Each numeric factor moved alone over its coded range, the others held at ``ref_coded`` (``reference``
    names it: the optimum, the design centre); the reference is marked on every curve, where they all meet
    at the reference's predicted value (a dotted line)."""
    fig, ax = _subplots((5, 4))
    t = np.linspace(-1, 1, 41)
    names = [g.name for g in factors]
    y_ref = float(evaluate(resp, names, np.asarray(ref_coded, dtype=float)[None, :])[0])
    for j, f in enumerate(factors):
        if f.categorical:  # held at the reference level (named in the title)
            continue
        X = np.tile(ref_coded, (len(t), 1))
        X[:, j] = t
        line, = ax.plot(t, evaluate(resp, names, X), label=f"{f.symbol or ''} {f.name}".strip())
        ax.plot([ref_coded[j]], [y_ref], marker="o", markersize=6, color=line.get_color(),
                markeredgecolor="black", linestyle="none", zorder=3, gid="reference")
    ax.axhline(y_ref, color="0.4", linestyle=":", linewidth=1, zorder=1)
    ax.plot([], [], marker="o", color="white", markeredgecolor="black", linestyle="none",
            label=f"reference: {reference}")
    ax.set_xlabel(f"coded level of the factor moved (-1 low, +1 high)\nthe others held at {reference}")
    ax.set_xlim(-1.05, 1.05)
    ax.set_ylabel(_resp_label(name, units))
    ax.set_title(f"{name}: perturbation from {reference}{at_levels(factors, ref_coded)}")
    ax.legend(fontsize=8)
    fig.tight_layout()
    return fig


def _surface_outside(ax, resp: dict, factors, i: int, j: int, A, B, Z, ok, lines) -> None:
    """A constrained surface: the part outside the constraints in translucent grey, each boundary drawn on the
    surface (the model evaluated along it), both named in the legend."""
    ax.plot_surface(A, B, np.where(ok, np.nan, Z), color="0.75", alpha=0.35, linewidth=0, antialiased=True)
    for L in lines:
        ax.plot(factors[i].decode(L[:, i]), factors[j].decode(L[:, j]), evaluate(resp, [f.name for f in factors], L),
                color=LIMIT, linestyle="--", linewidth=1.5, zorder=5)
    ax.plot([], [], "s", color="0.75", markersize=9, label=f"{OUTSIDE} (grey)")
    if lines:
        ax.plot([], [], color=LIMIT, linestyle="--", linewidth=1.5, label="constraint boundary")


def surface(resp: dict, name: str, factors, i: int, j: int, ref_coded: np.ndarray, units: str = "",
            optimum: bool = False, constraints=()):
    X, A, B = _grid(factors, i, j, ref_coded)
    names = [f.name for f in factors]
    Z = evaluate(resp, names, X).reshape(A.shape)
    ok, lines = _constrained(constraints, factors, i, j, ref_coded, X, A.shape)
    fig = _figure((6, 4.6))
    ax = fig.add_subplot(projection="3d")
    ax.plot_surface(A, B, Z if ok is None else np.where(ok, Z, np.nan), cmap="viridis",
                    norm=_colour_scale(resp, Z)[1], linewidth=0, antialiased=True, alpha=0.9)
    if ok is not None:
        _surface_outside(ax, resp, factors, i, j, A, B, Z, ok, lines)
    if optimum:
        z = float(evaluate(resp, names, np.asarray(ref_coded, float)[None, :])[0])
        ax.scatter([factors[i].decode(ref_coded[i])], [factors[j].decode(ref_coded[j])], [z], marker="*", s=160,
                   color="cyan", edgecolor="k", depthshade=False, label="optimum")
    ax.set_xlabel(axis_label(factors[i]))
    ax.set_ylabel(axis_label(factors[j]))
    ax.set_zlabel(_resp_label(name, units))
    _title(ax, f"{name}: response surface over {factors[i].name} and {factors[j].name}"
               f"{at_levels(factors, ref_coded)}")
    _layout(fig, ax, legend=ok is not None)
    return fig


def contour(resp: dict, name: str, factors, i: int, j: int, ref_coded: np.ndarray, units: str = "",
            points=None, optimum: bool = False, constraints=()):
    lim = 1.0
    if points is not None and len(points):  # cover the design: a rotatable design's axial points lie beyond 1
        coded = np.column_stack([factors[i].code(points[:, 0]), factors[j].code(points[:, 1])])
        lim = max(1.0, float(np.nanmax(np.abs(coded))))
    X, A, B = _grid(factors, i, j, ref_coded, lim)
    Z = evaluate(resp, [f.name for f in factors], X).reshape(A.shape)
    fig, ax = _subplots((5.2, 4.2))
    levels, norm = _colour_scale(resp, Z)
    cs = ax.contourf(A, B, Z, levels=levels, cmap="viridis", norm=norm)
    ax.contour(A, B, Z, levels=cs.levels, colors="k", linewidths=0.3)
    bar = fig.colorbar(cs, ax=ax, label=_resp_label(name, units) + (" (log colour scale)" if norm else ""))
    if norm is not None:  # ticks at every third level, in the response's own units
        bar.set_ticks(levels[::3])
        bar.ax.yaxis.set_major_formatter(FormatStrFormatter("%.3g"))
        bar.minorticks_off()
    ok, lines = _constrained(constraints, factors, i, j, ref_coded, X, A.shape, lim)
    _outside(ax, A, B, ok, lines, factors, i, j)
    if points is not None:
        ax.plot(points[:, 0], points[:, 1], "o", color="white", markeredgecolor="k", markersize=4, label="runs",
                clip_on=False, zorder=3)
    if optimum:
        ax.plot([factors[i].decode(ref_coded[i])], [factors[j].decode(ref_coded[j])], "*", color="cyan",
                markersize=14, markeredgecolor="k", label="optimum", clip_on=False, zorder=4)
    ax.set_xlabel(axis_label(factors[i]))
    ax.set_ylabel(axis_label(factors[j]))
    _title(ax, f"{name}: contours over {factors[i].name} and {factors[j].name}{at_levels(factors, ref_coded)}")
    _layout(fig, ax, legend=optimum or ok is not None)
    return fig
