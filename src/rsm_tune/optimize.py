"""Multi-response optimisation: the factor setting that maximises the overall desirability.

The goals and their desirability are defined in :mod:`rsm_tune.goals`.  The
search maximises D over the factor region (the cube of the factorial levels, or
the design's sphere for rotatable and spherical designs, narrowed by user ranges
and fixed values) by SLSQP from every design point and from seeded random
starts (:mod:`rsm_tune.slsqp`); where D is 0 a start climbs a smooth penalty (how far each response is
from its acceptable range) until D turns positive.  Solutions closer than 0.02
coded units are merged, and the rest ranked by ``D + 1e-3 * beyond`` (the
tie-break of :func:`rsm_tune.goals.beyond`, which leads the search on past a
plateau of D = 1 to the model's own optimum).  With a single min/max goal and
``single=True`` the prediction itself is optimised instead of its desirability.
Categorical factors are optimised at each combination of their levels, discrete
factors rounded to their allowed values (:func:`round_to_allowed`), and a campaign's
optimum holds its limits on the training flights (:func:`optimize_campaign`).

The results are :class:`rsm_tune.optimum.Optimum` and its solutions; the Pareto front is
:mod:`rsm_tune.pareto`'s.  Every prediction here is the models'
:class:`rsm_tune.modelspec.ModelSpec` (stacked into one product).
"""
from __future__ import annotations

from dataclasses import replace
from itertools import product

import numpy as np

from .errors import InputError
from .flightlimits import FlightLimit, held_limits
from .goals import Goal, as_goal, beyond, campaign_goals, default_limits, desirability, overall
from .modelspec import SpecStack
from .optimum import Optimum, Solution
from .pareto import PARETO_SAMPLES, pareto_front, pareto_points, thinned
from .slsqp import TIE, Objective, distinct, limits_met, map_starts, search_region, solver, start_points
from .verdicts import optimum_verdict


def _solution(rank: int, x: np.ndarray, fits: dict, factors, des: dict) -> Solution:
    pred = {}
    for r, m in fits.items():
        p = m.predict(x[None, :], coded=True)
        pred[r] = {"mean": float(p.mean[0]), "ci": [float(v) for v in p.ci[0]], "pi": [float(v) for v in p.pi[0]]}
    return Solution(rank, {f.name: f.decode(v) if f.categorical else float(f.decode(v)) for f, v in zip(factors, x)},
                    {f.name: float(v) for f, v in zip(factors, x)}, pred, des)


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
                   pareto=tuple(points[i] for i in thinned(front)))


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
    region = search_region(factors, radius, ranges, fixed, constraints, cube)
    stacked = SpecStack.of({g.response: fits[g.response].spec for g in goals})
    objective = Objective(goals, stacked, region, single, limits)
    begin = start_points(first.coded_runs, region, starts, seed)
    X = np.array(map_starts(solver(objective, region), begin))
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
                 for rank, i in enumerate(distinct(X, score), start=1)]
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

    Each discrete factor (a :class:`rsm_tune.factors.Factor` with ``values``) takes one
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
    region = search_region(factors, radius, ranges, None, constraints)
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
    return replace(found, verdict=optimum_verdict(found, campaign.factors), units=campaign.response_units)


def _explain_unsatisfiable(goals, X, preds, ds):
    for g in goals:
        if g.goal != "none" and np.all(ds[g.response] <= 0):
            y = preds[g.response]
            raise InputError(f"goals: D is 0 everywhere: response '{g.response}' ({g.goal}) cannot be satisfied; "
                             f"its predictions over the region reach [{y.min():.4g}, {y.max():.4g}] against "
                             f"limits [{g.lower:.4g}, {g.upper:.4g}]")
    raise InputError("goals: D is 0 everywhere: the goals cannot be satisfied together in the region")
