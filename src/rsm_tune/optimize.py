"""Multi-response optimisation: the factor setting that maximises the overall desirability.

The goals and their desirability are defined in :mod:`rsm_tune.goals`.  The
search maximises D over the factor region (the cube of the factorial levels, or
the design's sphere for rotatable and spherical designs, narrowed by user ranges
and fixed values) by SLSQP from every design point and from seeded random
starts; where D is 0 a start climbs a smooth penalty (how far each response is
from its acceptable range) until D turns positive.  Solutions closer than 0.02
coded units are merged, and the rest ranked by ``D + 1e-3 * beyond`` (the
tie-break of :func:`rsm_tune.goals.beyond`, which leads the search on past a
plateau of D = 1 to the model's own optimum).  With a single min/max goal and
``single=True`` the prediction itself is optimised instead of its desirability.

The Pareto front (:func:`pareto_front`) is the set of predicted points, among
seeded uniform samples of the region and the solutions, that no other point
dominates on the objectives of the goals (:func:`pareto_objectives`: each
min/max response, and a target's distance to it), among the points that meet
the in_range goals.  Every prediction here is the models'
:class:`rsm_tune.modelspec.ModelSpec` (stacked into one product).
"""
from __future__ import annotations

import math
import multiprocessing as mp
import os
from dataclasses import dataclass, field, replace
from itertools import product

import numpy as np
from scipy import optimize as sopt

from .errors import InputError
from .executors import short_pool
from .flightlimits import FlightLimit, held_limits
from .goals import Goal, as_goal, beyond, campaign_goals, default_limits, desirability, overall, shortfall
from .modelspec import SpecStack
from .records import Record
from .schedule import Schedule
from .summary import human
from .verdicts import OptimumVerdict, optimum_verdict

TIE = 1e-3
MERGE = 0.02  # coded distance under which two solutions are one
#: a solution this close (coded units) to a bound of the box is on it: SLSQP's last digits, which differ between
#: BLAS builds, then make no new tuned point (k_att 49.99999999999999 for 50) and no new confirmation runs
AT_BOUND = 1e-9
#: the grid (coded units) on which an interior optimum is written, after Newton steps on the models' own
#: optimum (:func:`polish`): the same runs give the same digits on every machine and from every start
POLISH = 1e-6
#: two points closer than this in every coded factor are one point (for confirmation, validation and tuned.yaml):
#: SLSQP's ftol of 1e-10 fixes a smooth optimum's position to about its square root
POINT_TOL = 1e-5
_NEWTON_H = 1e-4  # the central differences' step of the polishing Newton steps (coded)
PARETO_SAMPLES = 2000
"""Uniform samples of the region that, with the optimiser's solutions, are the Pareto front's candidates."""
PARETO_POINTS = 200
"""The most points of the Pareto front that optimum.json keeps (evenly spaced in the order of the first
objective): with three objectives or more most samples are non-dominated."""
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
        with short_pool(workers) as pool:  # workers that die with this process and hold none of its locks
            return list(pool.map(_solve_start, starts, chunksize=max(1, len(starts) // (4 * workers))))
    finally:
        _SOLVE = None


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
    verdict: OptimumVerdict | None = None  # factors at a limit, and the next step (rsm_tune.verdicts.optimum_verdict)
    rounded: dict = field(default_factory=dict)  # discrete factor -> {from, to}: the best solution's rounding
    per_level: list = field(default_factory=list)  # categorical factors: the best solution at each level combination
    units: dict = field(default_factory=dict, compare=False)  # response -> units, for summary(); not in its JSON
    pareto: tuple = ()  # the Pareto front of the fitted responses (pareto_points): {factors, responses, desirability}
    flights: dict = field(default_factory=dict)  # response -> its limits on the training flights (FlightLimit.report)
    schedule: Schedule | None = None  # a gain schedule (rsm_tune.scheduling.build_schedule)

    @property
    def best(self) -> Solution:
        return self.solutions[0]

    @classmethod
    def from_dict(cls, data: dict) -> "Optimum":
        """Rebuild an Optimum from its ``to_dict()`` JSON (optimum.json)."""
        goals = {name: Goal(name, **g) for name, g in data["goals"].items()}
        verdict = OptimumVerdict.from_dict(data["verdict"]) if data.get("verdict") else None
        return cls(goals, [Solution(**s) for s in data["solutions"]], data.get("region", {}), verdict,
                   data.get("rounded", {}), [Solution(**s) for s in data.get("per_level", [])],
                   pareto=tuple(data.get("pareto", ())), flights=data.get("flights", {}),
                   schedule=Schedule.from_dict(data["schedule"], "schedule") if data.get("schedule") else None)

    def to_dict(self) -> dict:
        out = {"goals": {k: g.to_dict() for k, g in self.goals.items()}, "region": self.region,
               "solutions": [s.to_dict() for s in self.solutions]}
        if self.verdict is not None:
            out["verdict"] = self.verdict.to_dict()
        if self.rounded:
            out["rounded"] = self.rounded
        if self.per_level:
            out["per_level"] = [s.to_dict() for s in self.per_level]
        if self.pareto:
            out["pareto"] = list(self.pareto)
        if self.flights:
            out["flights"] = self.flights
        if self.schedule is not None:
            out["schedule"] = self.schedule.to_dict()
        return out

    def summary(self, top: int = 5) -> str:
        lines = ["Goals: " + ", ".join(f"{k} {g.goal}" + (f" (importance {g.importance})" if g.goal != "none" else "")
                                       for k, g in self.goals.items())]
        for s in self.solutions[:top]:
            fx = ", ".join(f"{k} = {shown(v)}" for k, v in s.factors_actual.items())
            u = self.units
            pr = ", ".join(f"{k} = {human(v['mean'], u.get(k), 5)} [PI {human(v['pi'][0], u.get(k))}, "
                           f"{human(v['pi'][1], u.get(k))}]" for k, v in s.predicted.items())
            lines.append(f"#{s.rank}: D = {s.desirability['overall']:.4f}; {fx}; {pr}")
        for s in self.per_level:
            at = ", ".join(f"{k} = {v:.5g}" for k, v in s.factors_actual.items() if not isinstance(v, str))
            lines.append("best at " + ", ".join(f"{k} = {v}" for k, v in s.factors_actual.items() if isinstance(v, str))
                         + f": D = {s.desirability['overall']:.4f}" + (f" at {at}" if at else ""))
        if self.rounded:
            lines.append("rounded to allowed values (#1 re-predicted there): " + ", ".join(
                f"{k} {v['from']:.6g} -> {v['to']:.6g}" for k, v in self.rounded.items()))
        if self.verdict is not None and self.verdict.meaning:
            lines.append(f"note: {self.verdict.summary()}")
        for f in self.flights.values():
            lines.append(f["text"] + ("" if f["kept"] else "; no gains in the box keep it on enough flights: "
                                      + ", ".join(f"{b['flight']} by {b['by']:.3g}" for b in f["broken"][:5])))
        if self.schedule is not None:
            lines.append(f"gain schedule over {', '.join(self.schedule.features)}: {len(self.schedule.table)} "
                         "grid points (optimum.json's schedule; rsm-tune schedule DIR --at ...)")
        if self.pareto:
            lines.append(f"Pareto front of {', '.join(pareto_objectives(self.goals.values()))}: "
                         f"{len(self.pareto)} non-dominated predicted points (optimum.json's pareto)")
        return "\n".join(lines)


@dataclass(frozen=True)
class _Region:
    """The searched region in coded units: bounds of every factor, fixed ones, the sphere's radius."""

    lo: np.ndarray
    hi: np.ndarray
    fixed: dict
    radius: float | None
    A: np.ndarray | None = None  # linear constraints A x <= b over every coded factor (None: none)
    b: np.ndarray | None = None

    def feasible(self, X, tol: float = 1e-7) -> np.ndarray:
        """Which full coded points ``X`` keep the linear constraints."""
        X = np.atleast_2d(X)
        if self.A is None or not len(self.A):
            return np.ones(len(X), dtype=bool)
        return np.all(X @ self.A.T <= self.b + tol * np.maximum(1.0, np.abs(self.b)), axis=1)

    @property
    def free(self) -> list[int]:
        return [j for j in range(len(self.lo)) if j not in self.fixed]

    def full_x(self, Z) -> np.ndarray:
        """Points of every factor from rows ``Z`` of the free ones."""
        Z = np.atleast_2d(Z)
        X = np.empty((len(Z), len(self.lo)))
        X[:, self.free] = Z
        for j, v in self.fixed.items():
            X[:, j] = v
        return X

    def sample(self, n: int, seed: int) -> np.ndarray:
        """Up to ``n`` seeded uniform points of the region (full coded points): uniform in the box of the
        bounds, those outside the sphere or the constraints rejected (a few rounds, so fewer may come back)."""
        rng = np.random.default_rng(seed)
        free, found = self.free, []
        for _ in range(20):
            X = self.full_x(rng.uniform(self.lo[free], self.hi[free], (n, len(free))))
            keep = self.feasible(X)
            if self.radius:
                keep &= np.sum(X ** 2, axis=1) <= self.radius ** 2
            found.append(X[keep])
            if sum(map(len, found)) >= n:
                break
        return np.vstack(found)[:n]

    def into_sphere(self, z: np.ndarray) -> np.ndarray:
        """Free coordinates pulled onto the free factors' share of the sphere where they lie outside it."""
        r = np.sqrt(max(self.radius ** 2 - sum(v ** 2 for v in self.fixed.values()), 0.0))
        n = np.linalg.norm(z, axis=-1, keepdims=True)
        return np.where(n > r, z * r / np.maximum(n, 1e-12), z)


def _region(factors, radius, ranges, fixed, constraints=(), cube: float | None = None) -> _Region:
    names = [f.name for f in factors]
    rows = [c.coded(factors) for c in constraints or ()]
    A = np.array([a for a, _ in rows]).reshape(len(rows), len(names)) if rows else None
    b = np.array([v for _, v in rows]) if rows else None
    lo = np.full(len(names), -radius if radius else -(cube or 1.0))
    hi = -lo
    for k, (a, b) in (ranges or {}).items():
        j = names.index(k)
        lo[j], hi[j] = max(lo[j], factors[j].code(a)), min(hi[j], factors[j].code(b))
    fixed_c = {names.index(k): float(factors[names.index(k)].code(v)) for k, v in (fixed or {}).items()}
    return _Region(lo, hi, fixed_c, radius, A, b)


class _Objective:
    """The minimised objective over the free coded factors: -(D + tie-break), or the penalty where D is 0."""

    def __init__(self, goals: list[Goal], stacked: SpecStack, region: _Region, single: bool, limits=()):
        self.goals, self.stacked, self.region, self.limits = goals, stacked, region, tuple(limits)
        self.active = [g for g in goals if g.goal != "none"]
        self.one = single and len(self.active) == 1 and self.active[0].goal in ("minimize", "maximize") \
            and not self.limits

    def batch(self, Z) -> np.ndarray:
        """The objective at each row of ``Z`` (free coded factors), in one vectorised call."""
        X = self.region.full_x(Z)
        preds = self.stacked.predict(X)
        if self.one:
            v = preds[self.active[0].response]
            return v if self.active[0].goal == "minimize" else -v
        ds = {g.response: desirability(g, preds[g.response]) for g in self.goals}
        D = overall(self.goals, ds) * limits_met(self.limits, X)
        out = -(D + TIE * beyond(self.goals, preds))
        zero = D <= 0
        if zero.any():  # no desirability yet: climb the smooth penalty instead
            short = sum(shortfall(g, preds[g.response]) for g in self.active) + 1e-3 + sum(
                lim.penalty(X) for lim in self.limits)
            out = np.where(zero, short, out)
        return out

    def __call__(self, z) -> float:
        return float(self.batch(np.asarray(z, float)[None, :])[0])

    def gradient(self, z) -> np.ndarray:
        """Forward differences (backward at an upper bound) with scipy's step, all points in one call."""
        z = np.asarray(z, float)
        h = _FD_STEP * np.maximum(1.0, np.abs(z))
        h = np.where(z + h > self.region.hi[self.region.free], -h, h)
        f = self.batch(np.vstack([z, z + np.diag(h)]))
        return (f[1:] - f[0]) / h


def _solver(objective: _Objective, region: _Region):
    """``solve(z0) -> x``: SLSQP from one start, the result clipped into the region (all factors)."""
    free = region.free
    lo, hi, radius = region.lo[free], region.hi[free], region.radius
    cons = []
    if radius:
        cons.append({"type": "ineq", "fun": lambda z: radius ** 2 - float(np.sum(region.full_x(z)[0] ** 2)),
                     "jac": lambda z: -2.0 * np.asarray(z, float)})
    if region.A is not None:
        cons.append({"type": "ineq", "fun": lambda z: region.b - region.A @ region.full_x(z)[0],
                     "jac": lambda z: -region.A[:, free]})
    bounds = list(zip(lo, hi))
    options = {"maxiter": 200, "ftol": 1e-10}

    def solve(z0):
        if not free:
            return region.full_x(z0)[0]
        res = sopt.minimize(objective, z0, jac=objective.gradient, method="SLSQP", bounds=bounds,
                            constraints=cons, options=options)
        z = on_bounds(res.x, lo, hi)
        if radius and np.sum(region.full_x(z)[0] ** 2) > radius ** 2 * (1 + 1e-6):
            z = region.into_sphere(z)
        return region.full_x(polish(objective, region, z))[0]

    return solve


def _inside(region: _Region, z: np.ndarray) -> bool:
    """Whether free coordinates ``z`` keep the box, the sphere (as the solver accepts it) and the constraints."""
    free = region.free
    x = region.full_x(z)
    return bool(np.all(z >= region.lo[free]) and np.all(z <= region.hi[free])
                and (not region.radius or np.sum(x ** 2) <= region.radius ** 2 * (1 + 1e-6))
                and region.feasible(x)[0])


def _active(region: _Region, z: np.ndarray) -> bool:
    """Whether the sphere or a linear constraint holds ``z`` (free coordinates) on its boundary."""
    x = region.full_x(z)
    on_sphere = region.radius and np.sum(x ** 2) >= region.radius ** 2 * (1 - 1e-6)
    on_plane = region.A is not None and len(region.A) and np.any(x @ region.A.T >= region.b - 1e-6)
    return bool(on_sphere or on_plane)


def _newton(objective: _Objective, z: np.ndarray, inner: list[int]) -> np.ndarray:
    """Newton steps on the coordinates ``inner`` of ``z`` toward the objective's stationary point, gradient and
    Hessian by central differences of step :data:`_NEWTON_H` (their error is the same on every machine, so
    the point they reach is too); ``z`` itself unless the steps converge to a minimum no worse than it."""
    m, h, x = len(inner), _NEWTON_H, np.array(z, dtype=float)
    E = np.zeros((m, len(z)))
    E[np.arange(m), inner] = h
    pairs = [(a, b) for a in range(m) for b in range(a + 1, m)]
    for _ in range(20):
        stencil = [x] + [x + e for e in E] + [x - e for e in E] + \
            [x + sa * E[a] + sb * E[b] for a, b in pairs for sa, sb in ((1, 1), (1, -1), (-1, 1), (-1, -1))]
        f = objective.batch(np.array(stencil))
        plus, minus = f[1:m + 1], f[m + 1:2 * m + 1]
        H = np.diag((plus - 2 * f[0] + minus) / h ** 2)
        for i, (a, b) in enumerate(pairs):
            q = f[2 * m + 1 + 4 * i: 2 * m + 5 + 4 * i]
            H[a, b] = H[b, a] = (q[0] - q[1] - q[2] + q[3]) / (4 * h * h)
        if not np.all(np.isfinite(H)) or np.any(np.linalg.eigvalsh(H) <= 0):
            return z
        step = np.linalg.solve(H, (plus - minus) / (2 * h))
        if np.max(np.abs(step)) > 1e-3:  # far from where SLSQP stopped: not its optimum's neighbourhood
            return z
        x[inner] -= step
        if np.max(np.abs(step)) < 1e-12:
            break
    return x if objective(x) <= objective(z) + 1e-12 * (1 + abs(objective(z))) else z


def polish(objective: _Objective, region: _Region, z: np.ndarray) -> np.ndarray:
    """SLSQP's solution ``z`` (free coordinates) made the same on every machine and from every start: where no
    sphere or constraint holds it, Newton steps on its interior coordinates (:func:`_newton`); then each
    interior coordinate on a multiple of :data:`POLISH` (the nearest, else the first of the roundings down or
    up, in order, that keeps the region and loses at most 1e-7 of the objective), each within POLISH of a bound
    set on it; ``z`` unrounded when no rounding does (an optimum held on a kink of the desirability)."""
    lo, hi = region.lo[region.free], region.hi[region.free]
    z = np.where(np.abs(z - lo) <= POLISH, lo, np.where(np.abs(hi - z) <= POLISH, hi, z))
    inner = [j for j in range(len(z)) if lo[j] < z[j] < hi[j]]
    if not inner:
        return z
    if not _active(region, z):
        found = _newton(objective, z, inner)
        z = found if _inside(region, found) else z
    grid = z[inner] / POLISH
    ways = [np.round(grid)] + [np.where(np.array(up, bool), np.ceil(grid), np.floor(grid))
                               for up in product((0, 1), repeat=len(inner))] if len(inner) <= 4 else [np.round(grid)]
    worst = objective(z) + 1e-7 * (1 + abs(objective(z)))
    for way in ways:
        cand = z.copy()
        cand[inner] = way * POLISH
        if _inside(region, cand) and objective(cand) <= worst:
            return cand
    return z


def on_bounds(z: np.ndarray, lo: np.ndarray, hi: np.ndarray) -> np.ndarray:
    """``z`` clipped into [lo, hi], and each value within :data:`AT_BOUND` of a bound set to it exactly."""
    z = np.clip(np.asarray(z, dtype=float), lo, hi)
    return np.where(z - lo <= AT_BOUND, lo, np.where(hi - z <= AT_BOUND, hi, z))


def _starts(coded_runs: np.ndarray, region: _Region, starts: int, seed: int) -> list:
    """The design points (clipped into the region) and ``starts`` seeded random points, free factors only."""
    free = region.free
    if not free:
        return [np.zeros(0)]
    lo, hi = region.lo[free], region.hi[free]
    rng = np.random.default_rng(seed)
    design_pts = np.unique(np.round(coded_runs[:, free], 9), axis=0)  # once each (a level's runs share them)
    rand = rng.uniform(lo, hi, size=(starts, len(free)))
    if region.radius:
        rand = region.into_sphere(rand)
    return list(np.vstack([np.clip(design_pts, lo, hi), rand]))


def _distinct(X: np.ndarray, score: np.ndarray) -> list[int]:
    """Indices of the points by falling score, each farther than MERGE from every better one kept."""
    kept: list[int] = []
    for i in np.argsort(-score, kind="stable"):
        if all(np.linalg.norm(X[i] - X[j]) > MERGE for j in kept):
            kept.append(int(i))
    return kept


def _solution(rank: int, x: np.ndarray, fits: dict, factors, des: dict) -> Solution:
    pred = {}
    for r, m in fits.items():
        p = m.predict(x[None, :], coded=True)
        pred[r] = {"mean": float(p.mean[0]), "ci": [float(v) for v in p.ci[0]], "pi": [float(v) for v in p.pi[0]]}
    return Solution(rank, {f.name: f.decode(v) if f.categorical else float(f.decode(v)) for f, v in zip(factors, x)},
                    {f.name: float(v) for f, v in zip(factors, x)}, pred, des)


def same_point(a: dict | None, b: dict, factors=None) -> bool:
    """Whether the setting ``a`` holds every factor of ``b`` at the same value: a level the same text, a number
    within :data:`POINT_TOL` coded units of a factor in ``factors`` (its half range times it), else within 1e-12.
    Points that close are one point for confirmation, validation and tuned.yaml: an optimum found again on
    another machine, or from starts 1e-9 apart, keeps the runs made at it."""
    half = {f.name: abs(float(f.half_range)) for f in factors or () if not getattr(f, "categorical", False)}

    def same(k, x, y):
        if isinstance(x, str) or isinstance(y, str):
            return str(x) == str(y)
        return math.isclose(x, y, rel_tol=0, abs_tol=max(1e-12, POINT_TOL * half.get(k, 0.0)))

    return bool(a) and all(k in a and same(k, a[k], v) for k, v in b.items())


def shown(v) -> str:
    """A factor's value as text: a categorical factor's level as it is, a number to 5 significant digits."""
    return v if isinstance(v, str) else f"{v:.5g}"


def _per_level(fits: dict, goals, radius, ranges, fixed, starts, seed, single, constraints, cube=None,
               pareto: int = 0) -> Optimum:
    """:func:`optimize` at each combination of the free categorical factors' levels: every level's solutions
    ranked together (solution #1 the overall best), each level's best in ``per_level``, and the Pareto front of
    every level's fronts together."""
    factors = list(next(iter(fits.values())).factors)
    cats = [f for f in factors if f.categorical and f.name not in (fixed or {})]
    found, errors = [], []
    for combo in product(*[f.levels for f in cats]):
        held = {**(fixed or {}), **{f.name: v for f, v in zip(cats, combo)}}
        try:
            found.append(optimize(fits, goals, radius, ranges, held, starts, seed, single, constraints, cube,
                                  pareto))
        except InputError as exc:  # no desirability at this level: the others may have one
            errors.append(exc)
    if not found:
        raise errors[0]
    best = [o.best for o in found]
    key = [(-s.desirability["overall"], i) for i, s in enumerate(best)]
    order = sorted(range(len(found)), key=lambda i: key[i])
    pooled = sorted([s for o in found for s in o.solutions], key=lambda s: -s.desirability["overall"])
    pooled = [replace(s, rank=r) for r, s in enumerate([best[order[0]]] + [s for s in pooled
                                                                            if s is not best[order[0]]], start=1)]
    region = {**found[0].region, "fixed": fixed or {}}
    points = [p for o in found for p in o.pareto]
    front = pareto_front(goals, {g.response: np.array([p["responses"][g.response] for p in points]) for g in goals})
    return Optimum(found[0].goals, pooled, region, per_level=[replace(best[i], rank=1) for i in order],
                   pareto=tuple(points[i] for i in _thinned(front)))


def _checked_goals(fits: dict, goals: list[Goal], ranges, fixed) -> list[Goal]:
    """The goals with their limits filled in, after checking them and the factor names against the fits."""
    goals = [as_goal(g, f"goals[{i}]") for i, g in enumerate([goals] if isinstance(goals, (str, dict, Goal))
                                                             else goals or [])]
    if not goals or all(g.goal == "none" for g in goals):
        raise InputError("goals: no response has a goal to optimise")
    for g in goals:
        if g.response not in fits:
            raise InputError(f"goals: no model for response '{g.response}' (models: {', '.join(fits)})")
    names = next(iter(fits.values())).names
    for label, d in (("ranges", ranges or {}), ("fixed", fixed or {})):
        for k in d:
            if k not in names:
                raise InputError(f"{label}: unknown factor '{k}' (factors: {', '.join(names)})")
    goals = [default_limits(g, fits[g.response].observed) for g in goals]
    for g in goals:
        g.validate()
    return goals


def optimize(fits: dict, goals: list[Goal], radius: float | None = None, ranges: dict | None = None,
             fixed: dict | None = None, starts: int = 20, seed: int = 0, single: bool = False,
             constraints: list | None = None, cube: float | None = None, pareto: int = PARETO_SAMPLES,
             limits=()) -> Optimum:
    """Maximise the overall desirability of the fitted models.

    Parameters
    ----------
    fits : dict
        Response name -> :class:`rsm_tune.model.ModelFit` (all on the same factors).
    goals : list of Goal, mapping or str
        One per response to optimise (limits filled from the data if missing):
        Goal objects, mappings ``{"response": ..., "goal": ...}`` or ``"NAME=GOAL"``.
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
    constraints : list of LinearConstraint, optional
        Linear constraints in actual units (:func:`rsm_tune.region.parse_constraint`): every
        solution keeps them (SLSQP constraints; a solution that leaves them is dropped).
    cube : float, optional
        Without ``radius``, search the cube [-cube, cube]^k in coded units (default 1: the factorial
        levels; a CCD's alpha for its axial points' cube).
    pareto : int
        Seeded uniform samples of the region (``seed``) which, with the solutions, make the candidates of the
        Pareto front (:func:`pareto_points`); 0 for none.
    limits : sequence of FlightLimit
        Limits held on the training flights' predictions (:mod:`rsm_tune.flightlimits`): D is 0 where too
        few flights keep one.

    Returns
    -------
    Optimum
    """
    goals = _checked_goals(fits, goals, ranges, fixed)
    first = next(iter(fits.values()))
    factors = list(first.factors)
    if any(f.categorical and f.name not in (fixed or {}) for f in factors):
        return _per_level(fits, goals, radius, ranges, fixed, starts, seed, single, constraints, cube, pareto)
    region = _region(factors, radius, ranges, fixed, constraints, cube)
    stacked = SpecStack.of({g.response: fits[g.response].spec for g in goals})
    objective = _Objective(goals, stacked, region, single, limits)
    begin = _starts(first.coded_runs, region, starts, seed)
    X = np.array(_map_starts(_solver(objective, region), begin))
    if region.A is not None:  # never a point outside the constraints: a start that kept them, where the solver left
        X = np.vstack([X, region.full_x(np.array(begin))])
        X = X[region.feasible(X)]
        if not len(X):
            raise InputError("design.constraints: no start of the optimisation keeps the constraints")
    preds = stacked.predict(X)
    ds = {g.response: desirability(g, preds[g.response]) for g in goals}
    D = overall(goals, ds) * limits_met(limits, X)
    score = -objective.batch(X[:, region.free]) if objective.one else D + TIE * beyond(goals, preds) * (D > 0)
    if not objective.one and np.all(D <= 0):
        _explain_unsatisfiable(goals, X, preds, ds)
    solutions = [_solution(rank, X[i], fits, factors, {**{g.response: float(ds[g.response][i]) for g in goals},
                                                       "overall": float(D[i])})
                 for rank, i in enumerate(_distinct(X, score), start=1)]
    region_info = {"shape": "sphere" if radius else "cube", "radius": radius, "ranges": ranges or {},
                   "fixed": fixed or {}}
    if cube and not radius and cube != 1.0:
        region_info["half_width"] = float(cube)
    if constraints:
        region_info["constraints"] = [c.text for c in constraints]
    front = pareto_points(goals, stacked, np.vstack([X, region.sample(pareto, seed)]), factors) if pareto else ()
    return Optimum({g.response: g for g in goals}, solutions, region_info, pareto=front)


def _rounding_choices(factors, x: np.ndarray, discrete: list[int], nearest: int) -> np.ndarray:
    """Every point with each discrete factor at one of its ``nearest`` allowed values around ``x`` (coded)."""
    options = []
    for j in discrete:
        vals = factors[j].allowed_coded
        options.append(vals[np.argsort(np.abs(vals - x[j]), kind="stable")[:nearest]])
    Z = np.repeat(x[None, :], int(np.prod([len(o) for o in options])), axis=0)
    Z[:, discrete] = np.array(list(product(*options)))
    return Z


def round_to_allowed(found: Optimum, fits: dict, constraints=None, radius: float | None = None,
                     ranges: dict | None = None, fixed: dict | None = None) -> Optimum:
    """The optimum with its best solution moved to allowed values of the discrete factors and re-predicted there.

    Each discrete factor (a :class:`rsm_tune.design.Factor` with ``values``) takes one
    of its two nearest allowed values (four, where no pair keeps the region); for each
    combination inside the region (the cube or sphere, ``ranges`` and the constraints)
    the continuous factors are optimised again with the discrete ones held there, and
    the combination of highest overall desirability is the new solution #1.

    Parameters
    ----------
    found : Optimum
    fits : dict
        Response -> ModelFit, the ones optimised.
    constraints, radius, ranges, fixed
        The region, as given to :func:`optimize`.

    Returns
    -------
    Optimum
        With ``rounded`` = {factor: {from, to}} (actual units); ``found`` itself without discrete factors.
    """
    factors = list(next(iter(fits.values())).factors)
    discrete = [j for j, f in enumerate(factors) if f.values is not None and f.name not in (fixed or {})]
    if not discrete:
        return found
    fixed = {**(fixed or {}), **{f.name: found.best.factors_actual[f.name] for f in factors if f.categorical}}
    region = _region(factors, radius, ranges, None, constraints)
    x = np.array([found.best.factors_coded[f.name] for f in factors])
    for nearest in (2, 4):
        Z = _rounding_choices(factors, x, discrete, nearest)
        inside = region.feasible(Z) & np.all((Z >= region.lo - 1e-9) & (Z <= region.hi + 1e-9), axis=1)
        if radius:
            inside &= np.sum(Z ** 2, axis=1) <= radius ** 2 * (1 + 1e-9)
        if inside.any():
            break
    else:
        return found
    best = None
    for z in Z[inside]:
        held = {**(fixed or {}), **{factors[j].name: float(factors[j].decode(z[j])) for j in discrete}}
        try:
            s = optimize(fits, list(found.goals.values()), radius, ranges, held, starts=4, seed=0,
                         constraints=constraints, pareto=0).best
        except InputError:  # no desirability with the factors held there
            continue
        if best is None or s.desirability["overall"] > best.desirability["overall"] + 1e-12:
            best = s
    if best is None:
        return found
    exact = {factors[j].name: float(factors[j].nearest(best.factors_actual[factors[j].name])) for j in discrete}
    best = replace(best, factors_actual={**best.factors_actual, **exact})  # no 1899.9999999 from decoding
    rounded = {factors[j].name: {"from": found.best.factors_actual[factors[j].name],
                                 "to": best.factors_actual[factors[j].name]} for j in discrete}
    return replace(found, solutions=[replace(best, rank=1), *found.solutions[1:]], rounded=rounded)


def optimize_campaign(campaign, fits, overrides=None, importance=None, starts=None, seed=None,
                      pareto: int = PARETO_SAMPLES, flights: dict | None = None) -> Optimum:
    """Optimise a campaign's fitted models with its goals (:func:`rsm_tune.goals.campaign_goals`) and region
    (``campaign``: its :class:`rsm_tune.frozen.FrozenSpec`; ``pareto``: the samples of the Pareto front,
    :func:`optimize`; 0 for none).

    ``flights`` (response -> {training flight: its model}) holds the limits of each response with ``over``
    on the flights (:mod:`rsm_tune.flightlimits`); where no point keeps them all, the optimum is of the rest
    and ``flights`` says which flights break which limit, and by how much."""
    goals = campaign_goals(campaign, overrides, importance)
    limits = flight_limits(campaign, goals, fits, flights or {})
    if not limits:
        return campaign_optimum(campaign, fits, goals, starts, seed, pareto)
    try:
        found, kept = campaign_optimum(campaign, fits, goals, starts, seed, pareto, limits), limits
    except InputError:  # no point keeps every limit on the flights: optimise with those one can keep, and say so
        kept = [lim for lim in limits if _keepable(campaign, fits, goals, starts, seed, lim)]
        found = campaign_optimum(campaign, fits, goals, starts, seed, pareto, kept)
    x = np.array([found.best.factors_coded[f.name] for f in campaign.factors])
    return replace(found, flights={lim.response: lim.report(x, lim in kept) for lim in limits})


def _keepable(campaign, fits, goals, starts, seed, limit) -> bool:
    """Whether some point of the region keeps ``limit`` (with the goals)."""
    try:
        campaign_optimum(campaign, fits, goals, starts, seed, 0, [limit])
    except InputError:
        return False
    return True


def flight_limits(campaign, goals, fits: dict, flights: dict) -> list:
    """The :class:`~rsm_tune.flightlimits.FlightLimit` of each response with ``over`` (its goal's limits)."""
    out = []
    by = {g.response: g for g in goals}
    for name, over in campaign.over.items():
        g = by.get(name)
        if g is None or not flights.get(name):
            continue
        lo, hi = held_limits(g.goal, g.lower, g.upper)
        if lo is None and hi is None:
            continue
        span = float(np.ptp(fits[name].observed)) or 1.0
        out.append(FlightLimit(name, lo, hi, 1.0 if over == "all" else float(over), dict(flights[name]), span,
                               campaign.response_units.get(name, "")))
    return out


def campaign_optimum(campaign, fits, goals, starts, seed, pareto, limits=()) -> Optimum:
    """:func:`optimize` over the campaign's region, rounded to allowed values, with its verdict."""
    spec = campaign.spec.optimize
    region = spec.region if spec else "auto"
    radius = campaign.region_radius
    if region == "cube":
        radius = None
    elif region == "sphere" and radius is None:
        raise InputError(f"{campaign.path}: optimize.region: 'sphere' needs a rotatable or spherical CCD")
    ranges, constraints = dict(spec.ranges) if spec else None, campaign.constraints
    found = optimize(fits, goals, radius=radius,
                     ranges=ranges, fixed=dict(spec.fixed) if spec else None,
                     starts=starts if starts is not None else (spec.starts if spec else 20),
                     seed=seed if seed is not None else (spec.seed if spec else 0), constraints=constraints,
                     pareto=pareto, limits=limits)
    found = round_to_allowed(found, fits, constraints, radius, ranges, dict(spec.fixed) if spec else None)
    return replace(found, verdict=optimum_verdict(found.to_dict(), campaign.factors), units=campaign.response_units)


def limits_met(limits, X: np.ndarray) -> np.ndarray:
    """1 where every flight limit is kept at the coded points ``X`` (enough flights), else 0 (all 1 without)."""
    out = np.ones(len(np.atleast_2d(X)))
    for lim in limits:
        out = out * lim.met(X)
    return out


def _explain_unsatisfiable(goals, X, preds, ds):
    for g in goals:
        if g.goal != "none" and np.all(ds[g.response] <= 0):
            y = preds[g.response]
            raise InputError(f"goals: D is 0 everywhere: response '{g.response}' ({g.goal}) cannot be satisfied; "
                             f"its predictions over the region reach [{y.min():.4g}, {y.max():.4g}] against "
                             f"limits [{g.lower:.4g}, {g.upper:.4g}]")
    raise InputError("goals: D is 0 everywhere: the goals cannot be satisfied together in the region")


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


def _thinned(idx: np.ndarray) -> np.ndarray:
    """At most :data:`PARETO_POINTS` of the front's indices ``idx``, evenly spaced in their order."""
    if len(idx) <= PARETO_POINTS:
        return idx
    return idx[np.unique(np.round(np.linspace(0, len(idx) - 1, PARETO_POINTS)).astype(int))]


def pareto_points(goals: list[Goal], stacked: SpecStack, X: np.ndarray, factors) -> tuple:
    """The Pareto front among the coded points ``X``: ``{factors (actual units), responses (predicted
    means), desirability (overall D)}`` each, as optimum.json's ``pareto`` holds them (at most
    :data:`PARETO_POINTS`, evenly spaced along the first objective)."""
    preds = stacked.predict(X)
    idx = _thinned(pareto_front(goals, preds))
    D = overall(goals, {g.response: desirability(g, preds[g.response]) for g in goals})
    return tuple({"factors": {f.name: f.decode(X[i, j]) if f.categorical else float(f.decode(X[i, j]))
                              for j, f in enumerate(factors)},
                  "responses": {r: float(v[i]) for r, v in preds.items()}, "desirability": float(D[i])}
                 for i in idx)


@dataclass(frozen=True)
class PointPrediction(Record):
    """Design-Expert's point prediction: each response's mean with its 95 % CI and PI at ``at`` (actual
    units, original scale), the desirability where goals are known, and whether ``at`` lies outside the
    design region (the cube of the factorial levels, or the design's sphere)."""

    at: dict
    responses: dict
    desirability: dict | None
    outside: bool
    units: dict = field(default_factory=dict)  # response -> units, where known (a campaign's)

    def summary(self) -> str:
        at = ", ".join(f"{k} = {v if isinstance(v, str) else format(v, '.6g')}" for k, v in self.at.items())
        lines = [f"at {at}" + (" (outside the design region: an extrapolation)" if self.outside else "")]
        for r, p in self.responses.items():
            u = self.units.get(r, "")
            lines.append(f"{r}: {human(p['mean'], u, 6)}, 95% CI [{human(p['ci'][0], u, 6)}, "
                         f"{human(p['ci'][1], u, 6)}], 95% PI [{human(p['pi'][0], u, 6)}, {human(p['pi'][1], u, 6)}]")
        if self.desirability:
            lines.append("desirability: " + ", ".join(f"{k} {v:.4f}" for k, v in self.desirability.items()))
        return "\n".join(lines)


def point_prediction(fits: dict, at: dict, goals: list[Goal] | None = None,
                     radius: float | None = None, units: dict | None = None,
                     constraints: list | None = None) -> PointPrediction:
    """Every model's prediction at ``at`` (every factor, actual units; an unknown or missing factor is an
    InputError naming it), D with ``goals`` (their limits filled from the data), and whether ``at`` is
    outside the cube (or the sphere of coded ``radius``) or breaks one of the linear ``constraints``."""
    factors = list(next(iter(fits.values())).factors)
    names = [f.name for f in factors]
    for k in at:
        if k not in names:
            raise InputError(f"--at: unknown factor '{k}' (factors: {', '.join(names)})")
    missing = [n for n in names if n not in at]
    if missing:
        raise InputError(f"--at: give a value for every factor; missing: {', '.join(missing)}")
    at = {f.name: _at_value(f, at[f.name]) for f in factors}
    x = np.array([[at[n] for n in names]], dtype=object)
    coded = np.array([f.code(x[0, j]) for j, f in enumerate(factors) if not f.categorical])
    outside = bool(np.linalg.norm(coded) > radius + 1e-9) if radius else bool(np.any(np.abs(coded) > 1 + 1e-9))
    outside = outside or not all(c.holds(at) for c in constraints or ())
    out = {}
    for r, m in fits.items():
        p = m.predict(x)
        out[r] = {"mean": float(p.mean[0]), "ci": [float(v) for v in p.ci[0]], "pi": [float(v) for v in p.pi[0]]}
    des = None
    counted = [g for g in goals or [] if g.goal != "none" and g.response in fits]
    if counted:
        counted = [default_limits(g, fits[g.response].observed) for g in counted]
        ds = {g.response: desirability(g, np.array([out[g.response]["mean"]])) for g in counted}
        des = {**{k: float(v[0]) for k, v in ds.items()}, "overall": float(overall(counted, ds)[0])}
    return PointPrediction(at, out, des, outside, dict(units or {}))


def _at_value(f, v):
    """A point's value of factor ``f``: a number, or a categorical factor's level (text)."""
    if f.categorical:
        if str(v) not in map(str, f.levels):
            raise InputError(f"--at {f.name}: unknown level {v!r} (levels: {', '.join(map(str, f.levels))})")
        return str(v)
    try:
        value = float(v)
    except (TypeError, ValueError, OverflowError):
        raise InputError(f"--at {f.name}: expected a number, got {v!r}") from None
    if not np.isfinite(value):  # a prediction at inf is NaN, with numpy's warnings
        raise InputError(f"--at {f.name}: expected a finite number, got {v!r}")
    return value

