"""The figures of the goals: each goal's desirability ramp, the overall desirability over two factors, the
overlay plot (where every limit is met) and the Pareto front of optimum.json; and the tuner comparison's
held-out desirability of each method.
"""
from __future__ import annotations

import matplotlib.pyplot as plt
import numpy as np

from ..goals import Goal, desirability, overall, shortfall
from ..summary import scenario_words
from .drawing import _layout, _subplots, _title
from .modelgrid import LIMIT, POINT, _grid, _resp_label, at_levels, axis_label, evaluate
from .slices import _constrained, _outside


def _goal(g: dict, name: str) -> Goal:
    return Goal(name, g["goal"], g["lower"], g["upper"], g["target"], g["weight"], g["lower_weight"],
                g["upper_weight"], g["importance"])


def desirability_ramp(goal: dict, name: str, value: float | None = None, units: str = ""):
    g = _goal(goal, name)
    span = g.upper - g.lower
    lo, hi = g.lower, g.upper
    if value is not None:  # the axis reaches the solution, wherever it lies
        lo, hi = min(lo, value), max(hi, value)
    y = np.linspace(lo - 0.15 * (hi - lo or span), hi + 0.15 * (hi - lo or span), 300)
    fig, ax = _subplots((4.6, 3.2))
    ax.plot(y, desirability(g, y), color=POINT)
    if value is not None:
        ax.plot([value], desirability(g, [value]), "o", color=LIMIT, label=f"solution {value:.4g}")
        ax.legend()
    ax.set_ylim(-0.05, 1.05)
    ax.set_xlabel(_resp_label(name, units))
    if units == "s" and hi < 1:  # seconds below one read better as ms
        ax.secondary_xaxis("top", functions=(lambda s: s * 1e3, lambda ms: ms / 1e3)).set_xlabel("ms")
    ax.set_ylabel("desirability d")
    _title(ax, f"{name}: {g.goal} (weight {g.weight:g}, importance {g.importance})", 40)
    fig.tight_layout()
    return fig


def desirability_contour(analysis: dict, goals: dict, factors, i: int, j: int, ref_coded: np.ndarray,
                         best=None, constraints=()):
    X, A, B = _grid(factors, i, j, ref_coded)
    names = [f.name for f in factors]
    gl = [_goal(g, n) for n, g in goals.items()]
    ds = {g.response: desirability(g, evaluate(analysis[g.response], names, X)) for g in gl}
    D = overall(gl, ds).reshape(A.shape)
    fig, ax = _subplots((5.2, 4.2))
    cs = ax.contourf(A, B, D, levels=np.linspace(0, 1, 11), cmap="magma")
    fig.colorbar(cs, ax=ax, label="overall desirability D")
    ok, lines = _constrained(constraints, factors, i, j, ref_coded, X, A.shape)
    _outside(ax, A, B, ok, lines, factors, i, j)
    if best is not None:
        ax.plot([best[0]], [best[1]], "*", color="cyan", markersize=14, markeredgecolor="k", label="optimum")
    ax.set_xlabel(axis_label(factors[i]))
    ax.set_ylabel(axis_label(factors[j]))
    _title(ax, f"Overall desirability over {factors[i].name} and {factors[j].name}{at_levels(factors, ref_coded)}")
    _layout(fig, ax, legend=best is not None or ok is not None)
    return fig


def _limits_met(g: Goal, y: np.ndarray) -> np.ndarray:
    """Where predictions ``y`` meet the goal's limits: at least the lower for maximize, at most the upper for
    minimize, between them for target and in_range (where its desirability is above 0, or 1 for in_range)."""
    return shortfall(g, y) <= 0


def feasible_region(analysis: dict, goals: dict, factors, i: int, j: int, ref_coded: np.ndarray,
                    lim: float = 1.0, n: int = 81):
    """The overlay plot's numbers: a grid over factors ``i`` and ``j`` (the others at ``ref_coded``) and where
    every constrained response (a goal other than none) meets its goal's limits there.

    Parameters
    ----------
    analysis : dict
        analysis.json's ``responses``.
    goals : dict
        optimum.json's ``goals`` (their limits filled in).
    factors : sequence of Factor
    i, j : int
        The factors of the axes.
    ref_coded : numpy.ndarray
        Every factor's coded value (the optimum's); ``i`` and ``j`` vary.
    lim : float
        The grid spans [-lim, lim] coded units.
    n : int
        Grid points along each axis.

    Returns
    -------
    tuple
        ``(A, B, ok, each)``: the factors' actual values over the grid (n x n), where every constrained
        response meets its limits, and response -> (its goal, its predictions over the grid).
    """
    X, A, B = _grid(factors, i, j, ref_coded, lim, n)
    names = [f.name for f in factors]
    ok = np.ones(A.shape, dtype=bool)
    each = {}
    for r, g in goals.items():
        if g["goal"] == "none" or r not in analysis:
            continue
        goal, y = _goal(g, r), evaluate(analysis[r], names, X).reshape(A.shape)
        ok &= _limits_met(goal, y)
        each[r] = (goal, y)
    return A, B, ok, each


def overlay(analysis: dict, goals: dict, factors, i: int, j: int, ref_coded: np.ndarray, radius: float | None = None,
            half_width: float = 1.0, constraints=()):
    """Design-Expert's overlay plot: the region where every constrained response meets its goal's limits, shaded,
    each response's limits drawn, the optimum marked (the other factors held at it); over the optimisation
    region: the cube [-half_width, half_width] (coded), or the sphere of coded ``radius`` (its section drawn);
    the part outside the campaign's linear ``constraints`` hatched, their boundaries drawn."""
    lim = radius or half_width
    A, B, ok, each = feasible_region(analysis, goals, factors, i, j, ref_coded, lim)
    fig, ax = _subplots((5.6, 5.0))
    ax.contourf(A, B, ok.astype(float), levels=[-0.5, 0.5, 1.5], colors=["0.82", "#f7e463"])
    ax.plot([], [], "s", color="#f7e463", markersize=10, label="every limit met")
    if constraints:
        X = _grid(factors, i, j, ref_coded, lim, A.shape[0])[0]
        _outside(ax, A, B, *_constrained(constraints, factors, i, j, ref_coded, X, A.shape, lim), factors, i, j)
    for k, (r, (g, y)) in enumerate(each.items()):
        colour = plt.get_cmap("tab10")(k % 10)
        bounds = {"maximize": [g.lower], "minimize": [g.upper]}.get(g.goal, [g.lower, g.upper])
        met = _limits_met(g, y)
        where = "" if met.any() and not met.all() else " (met everywhere here)" if met.all() else " (met nowhere here)"
        if np.nanmin(y) < max(bounds) and np.nanmax(y) > min(bounds):
            ax.contour(A, B, y, levels=sorted(bounds), colors=[colour], linewidths=1.2)
        ax.plot([], [], color=colour, label=f"{r} {g.goal} limit{where}")
    rest = float(np.sum(np.delete(np.asarray(ref_coded, float), [i, j]) ** 2))
    if radius and radius ** 2 > rest:  # the sphere's section through the optimum: the searched region
        t = np.linspace(0, 2 * np.pi, 200)
        r = np.sqrt(radius ** 2 - rest)
        ax.plot(factors[i].decode(r * np.cos(t)), factors[j].decode(r * np.sin(t)), color="0.3", linestyle="--",
                linewidth=1, label="optimisation region")
    ax.plot([factors[i].decode(ref_coded[i])], [factors[j].decode(ref_coded[j])], "*", color="cyan",
            markersize=14, markeredgecolor="k", label="optimum", clip_on=False, zorder=4)
    ax.set_xlabel(axis_label(factors[i]))
    ax.set_ylabel(axis_label(factors[j]))
    _title(ax, f"Overlay: where every limit is met, over {factors[i].name} and {factors[j].name}"
               f"{at_levels(factors, ref_coded)}")
    handles, labels = ax.get_legend_handles_labels()
    fig.legend(handles, labels, loc="lower center", ncol=2, frameon=False, fontsize=8)
    fig.tight_layout(rect=(0, 0.045 * (1 + (len(handles) - 1) // 2), 1, 1))
    return fig


def _in_ms(optimum: dict, response: str, units: str) -> tuple[float, str]:
    """``(1000, "ms")`` for a response in seconds whose Pareto front lies below one second, else ``(1, units)``."""
    top = max(abs(p["responses"][response]) for p in optimum["pareto"])
    return (1e3, "ms") if units == "s" and top < 1 else (1.0, units)


def pareto_plot(optimum: dict, units: dict | None = None):
    """The Pareto front of optimum.json (its ``pareto`` points) on each pair of objectives, with the desirability
    optimum marked: a target goal's response is drawn itself, its target as a line."""
    goals = optimum["goals"]
    objectives = [r for r, g in goals.items() if g["goal"] in ("minimize", "maximize", "target")]
    pairs = [(a, b) for k, a in enumerate(objectives) for b in objectives[k + 1:]][:6]
    cols = min(len(pairs), 3)
    rows = -(-len(pairs) // cols)
    fig, axes = _subplots((4.6 * cols, 4.0 * rows), rows, cols, squeeze=False)
    best = optimum["solutions"][0]["predicted"]
    units = units or {}
    for ax, (a, b) in zip(axes.flat, pairs):
        (sa, ua), (sb, ub) = (_in_ms(optimum, r, units.get(r, "")) for r in (a, b))
        xs = sa * np.array([p["responses"][a] for p in optimum["pareto"]])
        ys = sb * np.array([p["responses"][b] for p in optimum["pareto"]])
        ax.plot(xs, ys, "o", color=POINT, markersize=4, label="non-dominated")
        ax.plot([sa * best[a]["mean"]], [sb * best[b]["mean"]], "*", color="cyan", markersize=14,
                markeredgecolor="k", label="desirability optimum", zorder=4)
        for r, s, line in ((a, sa, ax.axvline), (b, sb, ax.axhline)):
            if goals[r]["goal"] == "target":
                line(s * goals[r]["target"], color="0.4", linestyle=":", linewidth=1)
        ax.set_xlabel(f"{_resp_label(a, ua)} ({goals[a]['goal']})")
        ax.set_ylabel(f"{_resp_label(b, ub)} ({goals[b]['goal']})")
        _title(ax, f"Pareto front: {a} and {b}")
    for ax in list(axes.flat)[len(pairs):]:
        ax.set_visible(False)
    _layout(fig, axes.flat[0], legend=True)
    return fig


def _flown(entry, responses: list[str]) -> list[int]:
    """The seeds of a method's entry (:class:`rsm_tune.tunerresult.MethodEntry`) with a held-out flight that came
    back (a response on it); none for a method whose every run failed.  A seed whose every flight failed has no
    D, not 0."""
    if entry.failed is not None:
        return []
    held = entry.heldout
    n = len(held["desirability"])
    return [k for k in range(n) if any(v is not None for r in responses for v in held.get(r, [[]] * n)[k])]


def tuner_desirability(result):
    """Held-out desirability per method: one dot a seed (its mean over the flights), a bar at their mean.

    A method whose every run failed, or a seed whose every flight failed, is no dot at 0: the method's
    column says "failed" instead.

    Parameters
    ----------
    result : TunerResult
    """
    methods = list(result.methods)
    fig, ax = _subplots((6.4, 3.6))
    for i, m in enumerate(methods):
        entry = result.methods[m]
        seeds = entry.heldout["desirability"]
        per_seed = [float(np.mean([d for d in seeds[k] if d is not None])) for k in _flown(entry, result.responses)
                    if any(d is not None for d in seeds[k])]  # a failed run has no D (null), not 0
        if not per_seed:
            ax.text(i, 0.5, "failed", ha="center", va="center", color="#d62728", transform=ax.get_xaxis_transform())
            continue
        jitter = np.linspace(-0.12, 0.12, len(per_seed)) if len(per_seed) > 1 else np.zeros(1)
        ax.scatter(i + jitter, per_seed, s=28, color="#1f77b4", zorder=3)
        ax.hlines(np.mean(per_seed), i - 0.3, i + 0.3, color="#d62728", lw=2, zorder=2)
    ax.set_xticks(range(len(methods)), methods)
    ax.set_ylabel("held-out desirability")
    ax.set_title(f"Each seed's chosen point on {len(result.heldout_scenarios)} held-out "
                 f"{scenario_words({'workshop': result.workshop})['flights']} "
                 f"(budget {result.budget})")
    fig.tight_layout()
    return fig
