"""``rsm``: the campaign's own design, its quadratic analysis and desirability optimum, then confirmation runs.

The design's points are evaluated once each (replicated centre points count
once each); the remaining budget goes to confirmation runs at the optimum (at
least one), and the D observed there is the training desirability.  The design
and its analysis do not depend on the seed (the design seed only orders the
runs), so one seed is enough for a deterministic target.
"""
from __future__ import annotations

import pandas as pd

from ..analysis import analyze_frame
from ..errors import InputError
from ..optimize import optimize_campaign
from ._base import Problem, Tuned


def design_points(campaign) -> list[dict]:
    """The campaign's design points (actual units), in standard order, each replicate once (``campaign``: its
    :class:`rsm_tune.frozen.FrozenSpec`)."""
    design = campaign.design
    points = [{f.name: float(row[f.name]) for f in campaign.factors} for _, row in design.iterrows()]
    return points * campaign.spec.replicates


def check(campaign, budget: int, features=None) -> None:
    """Refuse a budget without room for the design's points and one confirmation run (before any run)."""
    n = len(design_points(campaign))
    if budget < n + 1:
        raise InputError(f"budget: rsm needs the campaign's {n} design points and at least one "
                         f"confirmation run, {n + 1} evaluations; the budget is {budget}")


def tune(problem: Problem, budget: int, seed: int) -> Tuned:
    """The RSM answer within ``budget`` evaluations (see the module docstring)."""
    c = problem.campaign
    check(c, budget)
    points = design_points(c)
    confirm = budget - len(points)
    evals = problem.evaluate_many(points, "rsm", seed)
    if problem.all_failed(evals):  # no model to fit: the failure, not a later symptom of it
        return problem.failed_answer(evals)
    data = pd.DataFrame([{**e.point, **e.means, "run_order": i + 1} for i, e in enumerate(evals)])
    responses = [r for r in c.response_names if r in data]
    analysis = analyze_frame(data, c.factors, responses, c.analysis_options.of_responses(responses),
                             run_labels=data["run_order"].to_numpy(), region_radius=c.region_radius,
                             source=f"{c.path} (rsm)")
    best = optimize_campaign(c, analysis.fits, pareto=0).best.factors_actual  # no Pareto front: only the best
    confirmed = problem.evaluate_many([best] * confirm, "rsm", seed, first=len(points))
    d = sum(e.desirability for e in confirmed) / len(confirmed)
    return Tuned(best, len(points) + confirm, d, tuple(evals) + tuple(confirmed),
                 note="one seed: the design and its analysis do not depend on it")
