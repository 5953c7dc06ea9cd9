"""Multi-response optimisation by desirability (Derringer and Suich, 1980).

Individual desirabilities, with lower limit L, upper limit U and ramp weights w:

* minimize: 1 for y <= L, ((U - y) / (U - L))^w between, 0 for y >= U;
* maximize: 0 for y <= L, ((y - L) / (U - L))^w between, 1 for y >= U;
* target T: ((y - L) / (T - L))^w_lo from L to T, ((U - y) / (U - T))^w_up from T to U, 0 outside;
* in_range: 1 inside [L, U], 0 outside, a constraint that does not count in sum r_i;
* none: ignored.

Overall D = (prod d_i^r_i)^(1 / sum r_i), r_i the importances (1 to 5).  Limits
default to the observed range of each response.  The search maximises D over
the factor region (the cube of the factorial levels, or the design's sphere for
rotatable and spherical designs, narrowed by user ranges and fixed values) by
SLSQP from every design point and from seeded random starts; where D is 0 a
start climbs a smooth penalty (how far each response is from its acceptable
range) until D turns positive.  Solutions closer than 0.02 coded units are
merged, and the rest ranked by D.  Ties (a plateau of D = 1 where a goal's
limit is passed) are broken by how far past its limit each min/max goal goes,
weighted by importance: ``D + 1e-3 * sum r_i beyond_i / sum r_i``, with
``beyond = (L - y) / (U - L)`` for minimize and ``(y - U) / (U - L)`` for
maximize when positive, which leads the search on to the model's own optimum.  With a single min/max goal and
``single=True`` the prediction itself is optimised instead of its desirability.
"""
from __future__ import annotations

import concurrent.futures as cf
import multiprocessing as mp
import os
from dataclasses import dataclass, field, replace

import numpy as np
from scipy import optimize as sopt

from .errors import InputError
from .transforms import backward

GOALS = ("minimize", "maximize", "target", "in_range", "none")


@dataclass(frozen=True)
class Goal:
    """The goal of one response."""

    response: str
    goal: str = "none"
    lower: float | None = None
    upper: float | None = None
    target: float | None = None
    weight: float = 1.0
    lower_weight: float | None = None
    upper_weight: float | None = None
    importance: int = 3

    def to_dict(self) -> dict:
        return {"goal": self.goal, "lower": self.lower, "upper": self.upper, "target": self.target,
                "weight": self.weight, "lower_weight": self.lower_weight or self.weight,
                "upper_weight": self.upper_weight or self.weight, "importance": self.importance}

    def validate(self, source: str = "goals") -> None:
        where = f"{source}: {self.response}"
        if self.goal not in GOALS:
            raise InputError(f"{where}: unknown goal '{self.goal}' (known: {', '.join(GOALS)})")
        if not 1 <= self.importance <= 5 or int(self.importance) != self.importance:
            raise InputError(f"{where}: importance must be a whole number from 1 to 5, got {self.importance}")
        for name in ("weight", "lower_weight", "upper_weight"):
            w = getattr(self, name)
            if w is not None and not 0.1 <= w <= 10:
                raise InputError(f"{where}: {name} must be from 0.1 to 10, got {w}")
        if self.lower is not None and self.upper is not None and self.lower >= self.upper:
            raise InputError(f"{where}: lower limit {self.lower:g} must be below upper limit {self.upper:g}")
        if self.goal == "target":
            if self.target is None:
                raise InputError(f"{where}: a target goal needs a target value")
            if not self.lower < self.target < self.upper:
                raise InputError(f"{where}: target {self.target:g} lies outside its limits "
                                 f"[{self.lower:g}, {self.upper:g}]")


def desirability(goal: Goal, y):
    """Individual desirability of predicted values ``y`` for ``goal`` (limits must be set)."""
    y = np.asarray(y, dtype=float)
    L, U = goal.lower, goal.upper
    if goal.goal == "none":
        return np.ones_like(y)
    if goal.goal == "in_range":
        return ((y >= L) & (y <= U)).astype(float)
    if goal.goal == "minimize":
        return _ramp((U - y) / (U - L), goal.weight)
    if goal.goal == "maximize":
        return _ramp((y - L) / (U - L), goal.weight)
    T = goal.target
    lo = _ramp((y - L) / (T - L), goal.lower_weight or goal.weight)
    up = _ramp((U - y) / (U - T), goal.upper_weight or goal.weight)
    return np.where(y <= T, lo, up)


def _ramp(u: np.ndarray, weight: float) -> np.ndarray:
    """``clip(u, 0, 1) ** weight``."""
    u = np.minimum(np.maximum(u, 0.0), 1.0)
    return u if weight == 1 else u ** weight


def overall(goals: list[Goal], ds: dict) -> np.ndarray:
    """D = (prod d_i^r_i)^(1/sum r_i) over the counted goals; in_range goals multiply as constraints."""
    counted = [g for g in goals if g.goal in ("minimize", "maximize", "target")]
    shape = np.shape(next(iter(ds.values())))
    logsum, rsum = np.zeros(shape), 0.0
    with np.errstate(divide="ignore"):
        for g in counted:
            logsum = logsum + g.importance * np.log(ds[g.response])
            rsum += g.importance
    D = np.exp(logsum / rsum) if rsum else np.ones(shape)
    for g in goals:
        if g.goal == "in_range":
            D = D * ds[g.response]
    return D


def _shortfall(goal: Goal, y: np.ndarray) -> np.ndarray:
    span = goal.upper - goal.lower
    if goal.goal == "minimize":
        return np.maximum(y - goal.upper, 0) / span
    if goal.goal == "maximize":
        return np.maximum(goal.lower - y, 0) / span
    if goal.goal in ("target", "in_range"):
        return (np.maximum(goal.lower - y, 0) + np.maximum(y - goal.upper, 0)) / span
    return np.zeros_like(y)


def beyond(goals: list[Goal], preds: dict) -> np.ndarray:
    """Importance-weighted distance past the limits of the min/max goals (the tie-break)."""
    counted = [g for g in goals if g.goal in ("minimize", "maximize")]
    if not counted:
        return np.zeros(np.shape(next(iter(preds.values()))))
    total = sum(g.importance for g in counted)
    out = 0.0
    for g in counted:
        y = preds[g.response]
        past = (g.lower - y) if g.goal == "minimize" else (y - g.upper)
        out = out + g.importance * np.maximum(past, 0.0) / (g.upper - g.lower)
    return out / total


TIE = 1e-3
MERGE = 0.02  # coded distance under which two solutions are one
_FD_STEP = float(np.sqrt(np.finfo(float).eps))  # scipy's default finite-difference step


_SOLVE = None


def _solve_start(z0):
    return _SOLVE(z0)


def _map_starts(solve, starts: list) -> list:
    """``solve`` at every start, in order; split over forked worker processes when there are many.

    Each start is independent and deterministic, so the result is the same
    whether the starts run here or in workers.
    """
    global _SOLVE
    workers = min(os.cpu_count() or 1, 4, len(starts) // 16)
    if workers < 2 or "fork" not in mp.get_all_start_methods() or mp.current_process().daemon:
        return [solve(z) for z in starts]
    _SOLVE = solve
    try:
        with cf.ProcessPoolExecutor(workers, mp_context=mp.get_context("fork")) as pool:
            return list(pool.map(_solve_start, starts, chunksize=max(1, len(starts) // (4 * workers))))
    finally:
        _SOLVE = None


class _Stacked:
    """Every goal's model in one model matrix and one coefficient matrix (one product per batch)."""

    def __init__(self, predictors: list, responses: list[str]):
        rows = {tuple(e) for p in predictors for e in p.exponents}
        self.exponents = np.array(sorted(rows), dtype=float)
        index = {tuple(e): i for i, e in enumerate(self.exponents)}
        self.coef = np.zeros((len(self.exponents), len(predictors)))
        for r, p in enumerate(predictors):
            for e, b in zip(p.exponents, p.beta):
                self.coef[index[tuple(e)], r] = b
        self.responses = responses
        self.back = [None if p.transform == "none" else backward(p.transform) for p in predictors]

    def predict(self, X: np.ndarray) -> dict:
        """Response name -> predictions (original units) at coded points ``X`` (n x k)."""
        Z = np.prod(X[:, None, :] ** self.exponents[None, :, :], axis=2) @ self.coef
        return {r: (Z[:, i] if b is None else b(Z[:, i])) for i, (r, b) in enumerate(zip(self.responses, self.back))}


@dataclass(frozen=True)
class Solution:
    """One optimum: factor settings, predicted responses with intervals, desirabilities."""

    rank: int
    factors_actual: dict
    factors_coded: dict
    predicted: dict
    desirability: dict

    def to_dict(self) -> dict:
        return {"rank": self.rank, "factors_actual": self.factors_actual, "factors_coded": self.factors_coded,
                "predicted": self.predicted, "desirability": self.desirability}


@dataclass(frozen=True)
class Optimum:
    """The ranked solutions of one optimisation."""

    goals: dict
    solutions: list
    region: dict = field(default_factory=dict)

    @property
    def best(self) -> Solution:
        return self.solutions[0]

    @classmethod
    def from_dict(cls, data: dict) -> "Optimum":
        """Rebuild an Optimum from its ``to_dict()`` JSON (optimum.json)."""
        goals = {name: Goal(name, **g) for name, g in data["goals"].items()}
        return cls(goals, [Solution(**s) for s in data["solutions"]], data.get("region", {}))

    def to_dict(self) -> dict:
        return {"goals": {k: g.to_dict() for k, g in self.goals.items()}, "region": self.region,
                "solutions": [s.to_dict() for s in self.solutions]}

    def summary(self, top: int = 5) -> str:
        lines = ["Goals: " + ", ".join(f"{k} {g.goal}" + (f" (importance {g.importance})" if g.goal != "none" else "")
                                       for k, g in self.goals.items())]
        for s in self.solutions[:top]:
            fx = ", ".join(f"{k} = {v:.5g}" for k, v in s.factors_actual.items())
            pr = ", ".join(f"{k} = {v['mean']:.5g} [PI {v['pi'][0]:.4g}, {v['pi'][1]:.4g}]"
                           for k, v in s.predicted.items())
            lines.append(f"#{s.rank}: D = {s.desirability['overall']:.4f}; {fx}; {pr}")
        return "\n".join(lines)


def default_limits(goal: Goal, observed: np.ndarray) -> Goal:
    """Fill missing limits with the observed range of the response."""
    lo = float(np.nanmin(observed)) if goal.lower is None else goal.lower
    hi = float(np.nanmax(observed)) if goal.upper is None else goal.upper
    if lo == hi:
        hi = lo + 1e-12
    return replace(goal, lower=lo, upper=hi)


def optimize(fits: dict, goals: list[Goal], radius: float | None = None, ranges: dict | None = None,
             fixed: dict | None = None, starts: int = 20, seed: int = 0, single: bool = False) -> Optimum:
    """Maximise the overall desirability of the fitted models.

    Parameters
    ----------
    fits : dict
        Response name -> :class:`rsm_tune.model.ModelFit` (all on the same factors).
    goals : list of Goal
        One per response to optimise (limits filled from the data if missing).
    radius : float, optional
        Search the sphere of this coded radius instead of the cube [-1, 1]^k.
    ranges : dict, optional
        Factor -> (low, high) in actual units, narrowing the region.
    fixed : dict, optional
        Factor -> value in actual units, held fixed.
    starts : int
        Random starts besides the design points.
    seed : int
        Seed of the random starts.
    single : bool
        With one min/max goal, optimise the prediction itself.

    Returns
    -------
    Optimum
    """
    if not goals or all(g.goal == "none" for g in goals):
        raise InputError("goals: no response has a goal to optimise")
    for g in goals:
        if g.response not in fits:
            raise InputError(f"goals: no model for response '{g.response}' (models: {', '.join(fits)})")
    first = next(iter(fits.values()))
    factors = list(first.factors)
    names = [f.name for f in factors]
    for label, d in (("ranges", ranges or {}), ("fixed", fixed or {})):
        for k in d:
            if k not in names:
                raise InputError(f"{label}: unknown factor '{k}' (factors: {', '.join(names)})")
    goals = [default_limits(g, fits[g.response].observed) for g in goals]
    for g in goals:
        g.validate()
    lo = np.full(len(names), -radius if radius else -1.0)
    hi = -lo
    for k, (a, b) in (ranges or {}).items():
        j = names.index(k)
        lo[j], hi[j] = max(lo[j], factors[j].code(a)), min(hi[j], factors[j].code(b))
    fixed_c = {names.index(k): float(factors[names.index(k)].code(v)) for k, v in (fixed or {}).items()}
    free = [j for j in range(len(names)) if j not in fixed_c]

    stacked = _Stacked([fits[g.response].predictor for g in goals], [g.response for g in goals])

    def full_x(Z):
        Z = np.atleast_2d(Z)
        X = np.empty((len(Z), len(names)))
        X[:, free] = Z
        for j, v in fixed_c.items():
            X[:, j] = v
        return X

    predict_all = stacked.predict

    active = [g for g in goals if g.goal != "none"]
    one = single and len(active) == 1 and active[0].goal in ("minimize", "maximize")

    def objective_batch(Z) -> np.ndarray:
        """The minimised objective at each row of ``Z`` (free coded factors), in one vectorised call."""
        preds = predict_all(full_x(Z))
        if one:
            v = preds[active[0].response]
            return v if active[0].goal == "minimize" else -v
        ds = {g.response: desirability(g, preds[g.response]) for g in goals}
        D = overall(goals, ds)
        out = -(D + TIE * beyond(goals, preds))
        zero = D <= 0
        if zero.any():  # no desirability yet: climb the smooth penalty instead
            short = sum(_shortfall(g, preds[g.response]) for g in active) + 1e-3
            out = np.where(zero, short, out)
        return out

    def objective(z):
        return float(objective_batch(np.asarray(z, float)[None, :])[0])

    def gradient(z):
        # forward differences (backward at an upper bound) with scipy's step, all points in one call
        z = np.asarray(z, float)
        h = _FD_STEP * np.maximum(1.0, np.abs(z))
        h = np.where(z + h > hi[free], -h, h)
        f = objective_batch(np.vstack([z, z + np.diag(h)]))
        return (f[1:] - f[0]) / h

    cons = []
    if radius:
        cons.append({"type": "ineq", "fun": lambda z: radius ** 2 - float(np.sum(full_x(z)[0] ** 2)),
                     "jac": lambda z: -2.0 * np.asarray(z, float)})
    bounds = list(zip(lo[free], hi[free]))
    rng = np.random.default_rng(seed)
    design_pts = np.unique(np.round(first.coded_runs, 9), axis=0)[:, free] if free else np.zeros((1, 0))
    rand = rng.uniform(lo[free], hi[free], size=(starts, len(free)))
    # the free factors' share of the sphere once the fixed ones take theirs
    free_radius = np.sqrt(max(radius ** 2 - sum(v ** 2 for v in fixed_c.values()), 0.0)) if radius else None

    def into_sphere(z):
        n = np.linalg.norm(z, axis=-1, keepdims=True)
        return np.where(n > free_radius, z * free_radius / np.maximum(n, 1e-12), z)

    if radius:
        rand = into_sphere(rand)
    options = {"maxiter": 200, "ftol": 1e-10}

    def solve(z0):
        if not free:
            return full_x(z0)[0]
        res = sopt.minimize(objective, z0, jac=gradient, method="SLSQP", bounds=bounds, constraints=cons,
                            options=options)
        z = np.clip(res.x, lo[free], hi[free])
        if radius and np.sum(full_x(z)[0] ** 2) > radius ** 2 * (1 + 1e-6):
            z = into_sphere(z)
        return full_x(z)[0]

    starts_z = np.vstack([np.clip(design_pts, lo[free], hi[free]), rand]) if free else [np.zeros(0)]
    found = _map_starts(solve, list(starts_z))
    X = np.array(found)
    preds = predict_all(X)
    ds = {g.response: desirability(g, preds[g.response]) for g in goals}
    D = overall(goals, ds)
    score = -objective_batch(X[:, free]) if one else D + TIE * beyond(goals, preds) * (D > 0)
    if not one and np.all(D <= 0):
        _explain_unsatisfiable(goals, fits, X, preds, ds)
    order = np.argsort(-score, kind="stable")
    kept: list[int] = []
    for i in order:
        if all(np.linalg.norm(X[i] - X[j]) > MERGE for j in kept):
            kept.append(int(i))
    solutions = []
    for rank, i in enumerate(kept, start=1):
        x = X[i]
        pred = {}
        for r, m in fits.items():
            p = m.predict(x[None, :], coded=True)
            pred[r] = {"mean": float(p["mean"][0]), "ci": [float(v) for v in p["ci"][0]],
                       "pi": [float(v) for v in p["pi"][0]]}
        des = {g.response: float(ds[g.response][i]) for g in goals}
        des["overall"] = float(D[i])
        solutions.append(Solution(rank, {f.name: float(f.decode(v)) for f, v in zip(factors, x)},
                                  {n: float(v) for n, v in zip(names, x)}, pred, des))
    region = {"shape": "sphere" if radius else "cube", "radius": radius, "ranges": ranges or {}, "fixed": fixed or {}}
    return Optimum({g.response: g for g in goals}, solutions, region)


def _explain_unsatisfiable(goals, fits, X, preds, ds):
    for g in goals:
        if g.goal != "none" and np.all(ds[g.response] <= 0):
            y = preds[g.response]
            raise InputError(f"goals: D is 0 everywhere: response '{g.response}' ({g.goal}) cannot be satisfied; "
                             f"its predictions over the region reach [{y.min():.4g}, {y.max():.4g}] against "
                             f"limits [{g.lower:.4g}, {g.upper:.4g}]")
    raise InputError("goals: D is 0 everywhere: the goals cannot be satisfied together in the region")
