"""The Pareto front of the fitted responses, as optimum.json's ``pareto`` holds it.

The Pareto front (:func:`pareto_front`) is the set of predicted points, among
seeded uniform samples of the region and the solutions, that no other point
dominates on the objectives of the goals (:func:`pareto_objectives`: each
min/max response, and a target's distance to it), among the points that meet
the in_range goals.  Its predictions are the models'
:class:`rsm_tune.modelspec.ModelSpec` (stacked into one product).
"""
from __future__ import annotations

import numpy as np

from .goals import Goal, desirability, overall, shortfall
from .modelspec import SpecStack

PARETO_SAMPLES = 2000
"""Uniform samples of the region that, with the optimiser's solutions, are the Pareto front's candidates."""
PARETO_POINTS = 200
"""The most points of the Pareto front that optimum.json keeps (evenly spaced in the order of the first
objective): with three objectives or more most samples are non-dominated."""


def pareto_objectives(goals) -> dict:
    """Response -> what the Pareto front minimises or maximises: each min/max goal's response, and a target
    goal's distance to its target (minimised); in_range goals are constraints, ``none`` goals ignored."""
    return {g.response: {"target": "distance to target"}.get(g.goal, g.goal) for g in goals
            if g.goal in ("minimize", "maximize", "target")}


def non_dominated(F: np.ndarray) -> np.ndarray:
    """Which rows of ``F`` (n x m, every column minimised) no other row dominates (at most as large in every
    column and smaller in one).

    The rows are taken by rising sum (ties by the columns in order), so that a row's dominators all come
    before it; by transitivity a row is dominated exactly when a row already on the front dominates it.
    """
    F = np.asarray(F, dtype=float)
    keep = np.zeros(len(F), dtype=bool)
    front = np.empty((0, F.shape[1]))
    for i in np.lexsort(tuple(F[:, c] for c in reversed(range(F.shape[1]))) + (F.sum(axis=1),)):
        if not np.any(np.all(front <= F[i], axis=1) & np.any(front < F[i], axis=1)):
            keep[i] = True
            front = np.vstack([front, F[i]])
    return keep


def pareto_front(goals: list[Goal], preds: dict) -> np.ndarray:
    """Indices of the predicted points ``preds`` (response -> (n,) values) on the Pareto front of the goals'
    objectives (:func:`pareto_objectives`), among those that meet every in_range goal, by the first
    objective; a point whose objectives repeat an earlier one is left out.  Fewer than two objectives: none."""
    objectives = [g for g in goals if g.goal in ("minimize", "maximize", "target")]
    if len(objectives) < 2:
        return np.zeros(0, dtype=int)
    F = np.column_stack([preds[g.response] if g.goal == "minimize" else -preds[g.response] if g.goal == "maximize"
                         else np.abs(preds[g.response] - g.target) for g in objectives])
    ok = np.all([shortfall(g, preds[g.response]) <= 0 for g in goals if g.goal == "in_range"] or
                [np.ones(len(F), dtype=bool)], axis=0) & np.all(np.isfinite(F), axis=1)
    idx = np.flatnonzero(ok)
    idx = idx[non_dominated(F[idx])]
    _, first = np.unique(F[idx], axis=0, return_index=True)
    idx = idx[np.sort(first)]
    return idx[np.argsort(F[idx, 0], kind="stable")]


def thinned(idx: np.ndarray) -> np.ndarray:
    """At most :data:`PARETO_POINTS` of the front's indices ``idx``, evenly spaced in their order."""
    if len(idx) <= PARETO_POINTS:
        return idx
    return idx[np.unique(np.round(np.linspace(0, len(idx) - 1, PARETO_POINTS)).astype(int))]


def pareto_points(goals: list[Goal], stacked: SpecStack, X: np.ndarray, factors) -> tuple:
    """The Pareto front among the coded points ``X``: ``{factors (actual units), responses (predicted
    means), desirability (overall D)}`` each, as optimum.json's ``pareto`` holds them (at most
    :data:`PARETO_POINTS`, evenly spaced along the first objective)."""
    preds = stacked.predict(X)
    idx = thinned(pareto_front(goals, preds))
    D = overall(goals, {g.response: desirability(g, preds[g.response]) for g in goals})
    return tuple({"factors": {f.name: f.decode(X[i, j]) if f.categorical else float(f.decode(X[i, j]))
                              for j, f in enumerate(factors)},
                  "responses": {r: float(v[i]) for r, v in preds.items()}, "desirability": float(D[i])}
                 for i in idx)
