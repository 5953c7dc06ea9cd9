"""Building a gain schedule (issue 36): the optimum searched at each point of a grid over the flights' features.

See :mod:`rsm_tune.schedule` for the rules (the grid, the features chosen, the goals) and :class:`Schedule`,
the table this builds and its lookup.
"""
from __future__ import annotations

from dataclasses import replace
from itertools import product

import numpy as np

from .errors import InputError
from .noise import conditional
from .optimize import campaign_optimum
from .schedule import Schedule

#: grid levels per feature, and the most features a schedule is a function of
LEVELS, MAX_FEATURES = 5, 3
#: the random starts of each grid point's search (besides the design points)
GRID_STARTS = 10


def schedule_features(analysis, goals) -> list[str]:
    """The features a schedule is a function of: all of them up to :data:`MAX_FEATURES`, else those whose
    control x feature interactions (in the goals' responses) have the smallest p."""
    names = analysis.noise.names
    if len(names) <= MAX_FEATURES:
        return list(names)
    best = {n: 1.0 for n in names}
    from_goals = {g.response for g in goals if g.goal != "none"}
    for r, m in analysis.combined.items():
        if r not in from_goals:
            continue
        for row in m.coefficients.to_dict("records"):
            parts = row["term"].split(":")
            if len(parts) == 2 and parts[1] in best and row["p"] is not None:
                best[parts[1]] = min(best[parts[1]], float(row["p"]))
    return sorted(names, key=lambda n: (best[n], names.index(n)))[:MAX_FEATURES]


def build_schedule(campaign, analysis, optimum) -> Schedule:
    """The campaign's gain schedule (see the module docstring) with the goals of ``optimum``.

    Raises
    ------
    InputError
        Without the features model.
    """
    if analysis.noise is None:
        raise InputError(f"{campaign.path}: optimize.schedule: a gain schedule needs the features model "
                         "(analysis: {scenarios: features})")
    noise = analysis.noise
    goals = [g if g.response not in campaign.poes else replace(g, goal="none") for g in optimum.goals.values()]
    names = schedule_features(analysis, goals)
    grid = {f.name: tuple(float(v) for v in np.linspace(f.low, f.high, LEVELS)) for f in noise.factors
            if f.name in names}
    held = {n: noise.mean[n] for n in noise.names if n not in names}
    spec = campaign.spec.optimize
    starts, seed = min(spec.starts, GRID_STARTS), spec.seed
    controls = campaign.factors
    table = []
    for levels in product(*grid.values()):
        z = {**held, **dict(zip(grid, levels))}
        fits = {g.response: conditional(analysis.combined[g.response], controls, noise.coded(z))
                for g in goals if g.response in analysis.combined}
        entry = {"features": dict(zip(grid, levels))}
        try:
            best = campaign_optimum(campaign, fits, [g for g in goals if g.response in fits], starts, seed, 0).best
            entry.update(params=dict(best.factors_actual), desirability=float(best.desirability["overall"]))
        except InputError:  # no gains satisfy the goals on such a flight: the single optimum, with D 0
            entry.update(params=dict(optimum.best.factors_actual), desirability=0.0)
        table.append(entry)
    return Schedule(tuple(grid), grid, tuple(table), held)
