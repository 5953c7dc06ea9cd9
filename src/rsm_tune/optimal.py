"""Optimal designs over a constrained region: the candidate set and a seeded point exchange.

The candidates are built as Design-Expert builds them: the region's vertices (the
box's corners inside the constraints and the points where the constraint planes cut
the box's edges), its edge centres, the centroids of its facets and its overall
centroid, and (``candidates: grid``, the default) the box's grid at ``grid_levels``
levels a factor (5, fewer for many factors so that the grid stays within
:data:`MAX_GRID` points), kept where it lies in the region.  A discrete factor's
candidate coordinates are its allowed values (the geometric points are moved to the
nearest one and dropped when that leaves the region).

The exchange is Cook and Nachtsheim's modified Fedorov algorithm: from a seeded
start (``p`` random candidates completed by the points of largest prediction
variance), each design point in turn is swapped for the candidate that improves the
criterion most, until a pass changes nothing; of :data:`rsm_tune.exchange.STARTS` starts the
best is kept (:mod:`rsm_tune.exchange`).  As in Fedorov's exact designs, a candidate may be chosen more than once
(a D-optimal design repeats the vertices where its criterion gains by it; requiring
distinct points would cost it several percent against a fine grid).  pyDOE3's
``doe_optimal`` is not used: its models are full polynomials of a degree (no 2FI
model, not this package's terms) and its I criterion integrates over the cube, not
over a constrained region.  Criteria (maximised): D ``log det(X'X)``;
A ``-trace((X'X)^-1)``; I ``-trace(W (X'X)^-1)``, with ``W`` the moment matrix of
the model over the region (2,000 seeded uniform points).  The exchange chooses
``runs - K`` points; the ``K`` replicates for lack of fit repeat the points of highest
leverage among them, as Design-Expert's do.  Categorical factors: the candidates are the
numeric candidates crossed with every combination of levels (:func:`cross_levels`), the
model has their effect-coded columns (:mod:`rsm_tune.terms`), and the I criterion's moment
matrix weighs the levels equally.
"""
from __future__ import annotations

from dataclasses import dataclass
from itertools import product

import numpy as np

from .errors import InputError
from .exchange import augment_exchange, exchange
from .region import Region, distinct_rows
from .terms import design_matrix, model_matrix, model_terms

MAX_GRID = 20_000
#: the most work an exchange may take, runs x candidates x model columns (about 30 s on one core): a default
#: grid is coarsened (to no fewer than 3 levels) to stay within it, and a design beyond it is refused
MAX_WORK = 250_000_000
CRITERIA = ("D", "A", "I")


@dataclass(frozen=True)
class OptimalOptions:
    """An optimal design's settings (see :class:`rsm_tune.campaignspec.DesignSpec`)."""

    runs: int
    model: str = "quadratic"
    criterion: str = "D"
    replicates: int = 0
    candidates: str = "grid"
    grid_levels: int | None = None
    seed: int = 0


def grid_levels(k: int, asked: int | None, work: int = 0) -> int:
    """Levels a factor of the candidate grid: ``asked``, or 5 lowered until the grid has at most MAX_GRID points
    and (to no fewer than 3 levels) ``work`` (the runs times the model's columns times the level combinations
    of any categorical factors) times the grid's points is within MAX_WORK."""
    if asked:
        return int(asked)
    levels = 5
    while levels > 2 and (levels ** k > MAX_GRID or (levels > 3 and levels ** k * work > MAX_WORK)):
        levels -= 1
    return levels


def _snap(Z: np.ndarray, allowed: list) -> np.ndarray:
    """Each discrete factor's coordinates moved to its nearest allowed coded value."""
    Z = np.array(Z, dtype=float)
    for j, vals in enumerate(allowed):
        if vals is not None and len(Z):
            vals = np.asarray(vals, dtype=float)
            Z[:, j] = vals[np.argmin(np.abs(Z[:, j][:, None] - vals[None, :]), axis=1)]
    return Z


def cross_levels(Z: np.ndarray, names: list[str], levels: dict | None) -> np.ndarray:
    """Coded points over every factor ``names``: each row of ``Z`` (the numeric factors, in order) at each
    combination of the categorical factors' level indices (``levels``: name -> k), the first level
    combination first (the numeric rows in order within each)."""
    levels = levels or {}
    num = [j for j, n in enumerate(names) if n not in levels]
    cat = [j for j, n in enumerate(names) if n in levels]
    combos = list(product(*[range(levels[names[j]]) for j in cat])) if cat else [()]
    Z = np.asarray(Z, dtype=float).reshape(-1, len(num))
    out = np.zeros((len(Z) * len(combos), len(names)))
    for c, combo in enumerate(combos):
        rows = slice(c * len(Z), (c + 1) * len(Z))
        out[rows][:, num] = Z
        for j, i in zip(cat, combo):
            out[rows, j] = i
    return out


def candidate_set(region: Region, kind: str = "grid", levels: int | None = None, allowed=None,
                  work: int = 0) -> np.ndarray:
    """The candidate points (coded) of an optimal design over ``region``; see the module docstring.

    Parameters
    ----------
    region : Region
    kind : {"grid", "points"}
        The geometric points with the box's grid, or the geometric points alone.
    levels : int, optional
        Grid levels a factor (default: :func:`grid_levels`).
    allowed : list, optional
        Per factor, its allowed coded values (a discrete factor) or None.
    work : int
        Runs x model columns x categorical level combinations, to coarsen the default grid (:func:`grid_levels`).

    Returns
    -------
    ndarray
        Distinct candidate points in the region, in lexicographic order.
    """
    k = region.k
    allowed = list(allowed) if allowed is not None else [None] * k
    pts = [region.geometric_points()]
    if kind == "grid":
        n = grid_levels(k, levels, work)
        axes = [np.linspace(region.lo[j], region.hi[j], n) if allowed[j] is None else np.asarray(allowed[j], float)
                for j in range(k)]
        mesh = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, k)
        pts.append(mesh)
    Z = _snap(np.vstack(pts), allowed)
    return distinct_rows(Z[region.contains(Z)])


def _replicates(X: np.ndarray, k: int) -> list[int]:
    """Positions of the ``k`` design points of highest leverage (first in design order among equals)."""
    if k <= 0:
        return []
    h = np.einsum("ij,jk,ik->i", X, np.linalg.pinv(X.T @ X), X)
    order = np.argsort(-np.round(h, 9), kind="stable")
    return [int(order[i % len(order)]) for i in range(k)]


def optimal_points(region: Region, names: list[str], opts: OptimalOptions, allowed=None,
                   candidates: np.ndarray | None = None, levels: dict | None = None) -> tuple[np.ndarray, list[str]]:
    """An optimal design's coded points (chosen points, then the replicates) and their point types.

    ``region``, ``allowed`` and ``candidates`` are over the numeric factors; ``names`` are every factor's,
    ``levels`` the categorical ones' level counts (see :func:`cross_levels`).

    Raises
    ------
    InputError
        ``design.runs`` too few for the model (its columns and 1 for error, as the analysis needs: a saturated
        design is refused before its first run), or beyond :data:`MAX_WORK`.
    """
    terms = model_terms(names, opts.model, levels)
    p, n = len(model_matrix(np.zeros((1, len(names))), terms, names, levels)[1]), opts.runs - opts.replicates
    if n < p:
        raise InputError(f"design.runs: {opts.runs} runs less {opts.replicates} replicate(s) leave {n} points, "
                         f"fewer than the {p} columns of the {opts.model} model")
    if opts.runs < p + 1:
        raise InputError(f"design.runs: {opts.runs} runs leave no degree of freedom for error: the analysis of the "
                         f"{opts.model} model needs at least {p + 1} ({p} columns and 1 for error)")
    Z = candidate_set(region, opts.candidates, opts.grid_levels, allowed) if candidates is None else candidates
    Z = cross_levels(Z, names, levels)
    F = model_matrix(Z, terms, names, levels)[0]
    check_work(n, len(F), p, "design.runs")
    W = None
    if opts.criterion == "I":
        S = cross_levels(region.sample(2000, opts.seed), names, levels)  # every level equally
        S = model_matrix(S, terms, names, levels)[0]
        W = S.T @ S / len(S)
    chosen = Z[exchange(F, n, opts.criterion, W, opts.seed)]
    reps = _replicates(model_matrix(chosen, terms, names, levels)[0], opts.replicates)
    return np.vstack([chosen, chosen[reps]]), ["optimal"] * n + ["replicate"] * len(reps)


def check_work(runs: int, candidates: int, columns: int, where: str) -> None:
    """Refuse an exchange of ``runs`` over ``candidates`` for ``columns`` model columns beyond :data:`MAX_WORK`."""
    if runs * candidates * columns > MAX_WORK:
        raise InputError(f"{where}: {runs:,} runs over {candidates:,} candidate points for {columns} model columns "
                         f"exceed the exchange's bound (runs x candidates x columns at most {MAX_WORK:,}, about "
                         "30 s): give fewer runs, a lower grid_levels, or candidates: points")


def check_region(constraints, factors, names: list[str], model: str, kind: str = "grid",
                 levels: int | None = None, allowed=None, work: int = 0) -> np.ndarray:
    """The candidate set of the box cut by ``constraints``, after checking it can carry ``model``.

    Raises
    ------
    InputError
        Naming ``design.constraints[i]``, the first constraint after which the region
        is empty or its candidates can no longer estimate the model.
    """
    terms = model_terms(names, model)
    k = len(names)

    def problem(i):
        region = Region.box(k, constraints[:i], factors)
        if i and not len(region.vertices()[0]):
            return None, (f"design.constraints[{i - 1}]: {constraints[i - 1].text!r} leaves no point of the box"
                          + (" with the constraints before it" if i > 1 else "") + ": the region is empty")
        Z = candidate_set(region, kind, levels, allowed, work)
        rank = np.linalg.matrix_rank(model_matrix(Z, terms, names)[0]) if len(Z) else 0
        if rank >= len(terms):
            return Z, None
        what = f"design.constraints[{i - 1}]: {constraints[i - 1].text!r} leaves" if i else "design: the box holds"
        return Z, (f"{what} {len(Z)} candidate point(s), too few to estimate the {len(terms)} terms of the "
                   f"{model} model")

    Z, message = problem(len(constraints))
    if message is None:
        return Z
    for i in range(len(constraints)):  # name the first constraint that empties the region or starves it
        found = problem(i)[1]
        if found:
            raise InputError(found)
    raise InputError(message)



# --- optimal augmentation: runs added D-optimally to the runs already made ------------------------------------


def runs_missing(prior: np.ndarray, names: list[str], model: str) -> int:
    """How many runs the runs ``prior`` (coded) lack at least to estimate ``model``: its terms less the rank."""
    terms = model_terms(names, model)
    X0 = design_matrix(np.atleast_2d(np.asarray(prior, dtype=float)), terms, names)
    return len(terms) - int(np.linalg.matrix_rank(X0))


def augment_points(region: Region, names: list[str], model: str, n: int, prior: np.ndarray, allowed=None,
                   seed: int = 0, candidates: np.ndarray | None = None,
                   where: str = "design.augment.runs") -> np.ndarray:
    """``n`` coded points that, added to the runs ``prior`` (coded, one row a run), make the combined design
    D-optimal for ``model`` among the candidates of ``region`` (:func:`candidate_set`, discrete factors on
    their allowed values; or ``candidates``).

    Raises
    ------
    InputError
        Naming ``where``: ``n`` too few for the runs made and the new ones to estimate the model, or no
        choice of the candidates that estimates it.
    """
    terms = model_terms(names, model)
    p = len(terms)
    X0 = design_matrix(np.atleast_2d(np.asarray(prior, dtype=float)), terms, names)
    missing = runs_missing(prior, names, model)
    if n < max(missing, 1):
        raise InputError(f"{where}: {n} run(s) cannot complete the {model} model: the {len(X0)} runs made "
                         f"estimate {p - missing} of its {p} terms, so at least {missing} more are needed")
    Z = candidate_set(region, "grid", None, allowed, n * p) if candidates is None else np.asarray(candidates, float)
    F = design_matrix(Z, terms, names)
    check_work(n, len(F), p, where)
    M0 = X0.T @ X0
    chosen = Z[augment_exchange(F, n, M0, seed)]
    X = design_matrix(np.vstack([prior, chosen]), terms, names)
    if np.linalg.matrix_rank(X) < p:
        raise InputError(f"{where}: no {n} run(s) of the design region complete the {model} model with the runs "
                         "made (the region's candidates cannot estimate it)")
    return chosen
