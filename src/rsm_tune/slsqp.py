"""The optimiser's search: the region in coded units, the objective, SLSQP from each start and the polish.

:func:`rsm_tune.optimize.optimize` searches the region (:class:`SearchRegion`: the cube of the factorial
levels, or the design's sphere, narrowed by user ranges, fixed values and linear constraints) by SLSQP
(:func:`solver`) from every design point and from seeded random starts (:func:`start_points`), over
forked workers when there are many (:func:`map_starts`).  The objective (:class:`Objective`) is
-(D + 1e-3 * beyond), or where D is 0 a smooth penalty (how far each response is from its acceptable
range) that a start climbs until D turns positive.  Each solution is polished (:func:`polish`: Newton
steps, then a fixed grid) so that the same runs give the same digits on every machine and from every
start; solutions closer than 0.02 coded units are one (:func:`distinct`).
"""
from __future__ import annotations

import multiprocessing as mp
import os
from dataclasses import dataclass
from itertools import product

import numpy as np
from scipy import optimize as sopt

from .executors import short_pool
from .goals import Goal, beyond, desirability, overall, shortfall
from .modelspec import SpecStack

TIE = 1e-3
MERGE = 0.02  # coded distance under which two solutions are one
#: a solution this close (coded units) to a bound of the box is on it: SLSQP's last digits, which differ between
#: BLAS builds, then make no new tuned point (k_att 49.99999999999999 for 50) and no new confirmation runs
AT_BOUND = 1e-9
#: the grid (coded units) on which an interior optimum is written, after Newton steps on the models' own
#: optimum (:func:`polish`): the same runs give the same digits on every machine and from every start
POLISH = 1e-6
_NEWTON_H = 1e-4  # the central differences' step of the polishing Newton steps (coded)
_FD_STEP = float(np.sqrt(np.finfo(float).eps))  # scipy's default finite-difference step


_SOLVE = None


def _solve_start(z0):
    return _SOLVE(z0)


def map_starts(solve, starts: list) -> list:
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
class SearchRegion:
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



def search_region(factors, radius, ranges, fixed, constraints=(), cube: float | None = None) -> SearchRegion:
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
    return SearchRegion(lo, hi, fixed_c, radius, A, b)


class Objective:
    """The minimised objective over the free coded factors: -(D + tie-break), or the penalty where D is 0."""

    def __init__(self, goals: list[Goal], stacked: SpecStack, region: SearchRegion, single: bool, limits=()):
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


def solver(objective: Objective, region: SearchRegion):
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


def _inside(region: SearchRegion, z: np.ndarray) -> bool:
    """Whether free coordinates ``z`` keep the box, the sphere (as the solver accepts it) and the constraints."""
    free = region.free
    x = region.full_x(z)
    return bool(np.all(z >= region.lo[free]) and np.all(z <= region.hi[free])
                and (not region.radius or np.sum(x ** 2) <= region.radius ** 2 * (1 + 1e-6))
                and region.feasible(x)[0])


def _active(region: SearchRegion, z: np.ndarray) -> bool:
    """Whether the sphere or a linear constraint holds ``z`` (free coordinates) on its boundary."""
    x = region.full_x(z)
    on_sphere = region.radius and np.sum(x ** 2) >= region.radius ** 2 * (1 - 1e-6)
    on_plane = region.A is not None and len(region.A) and np.any(x @ region.A.T >= region.b - 1e-6)
    return bool(on_sphere or on_plane)


def _newton(objective: Objective, z: np.ndarray, inner: list[int]) -> np.ndarray:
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


def polish(objective: Objective, region: SearchRegion, z: np.ndarray) -> np.ndarray:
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


def start_points(coded_runs: np.ndarray, region: SearchRegion, starts: int, seed: int) -> list:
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


def distinct(X: np.ndarray, score: np.ndarray) -> list[int]:
    """Indices of the points by falling score, each farther than MERGE from every better one kept."""
    kept: list[int] = []
    for i in np.argsort(-score, kind="stable"):
        if all(np.linalg.norm(X[i] - X[j]) > MERGE for j in kept):
            kept.append(int(i))
    return kept


def limits_met(limits, X: np.ndarray) -> np.ndarray:
    """1 where every flight limit is kept at the coded points ``X`` (enough flights), else 0 (all 1 without)."""
    out = np.ones(len(np.atleast_2d(X)))
    for lim in limits:
        out = out * lim.met(X)
    return out
