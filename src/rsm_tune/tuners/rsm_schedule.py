"""``rsm-schedule``: the campaign's gain schedule (issue 36), each flight flying the gains its features look up.

The campaign's design is evaluated as for ``rsm`` (the same runs: nothing is run twice), then fitted as the
combined-array model (one row a run, the training flights' features as noise variables:
``analysis.scenarios: features``, :mod:`rsm_tune.noise`) and optimised at each point of the features' grid
(:func:`rsm_tune.scheduling.build_schedule`).  The remaining budget confirms the schedule: each confirmation
flies every training flight at its own scheduled gains, and the mean D of those evaluations is the training
desirability.  Judged on the held-out flights, each held-out flight flies the gains its own features look up
(:meth:`rsm_tune.schedule.Schedule.lookup`); the answer's ``point`` is the mean model's optimum, which it does
not fly.  A spread response (an SD across flights) has no model in the features model, so its goal is
left out of the schedule (it enters the training D as for every method).  A campaign without features
(no target ``features`` hook, no scenario ``features``) or with one training flight has no schedule:
refused before any run.
"""
from __future__ import annotations

from dataclasses import replace

import pandas as pd

from ..analysis import analyze_campaign
from ..analysisoptions import AnalysisChanges
from ..contracts import RunStatus
from ..errors import InputError
from ..goals import campaign_goals
from ..optimize import campaign_optimum
from ..responsespec import OptimizeSpec
from ..scheduling import build_schedule
from ._base import Problem, Tuned
from .rsm import check as rsm_check
from .rsm import design_points


def check(campaign, budget: int, features=None) -> None:
    """Refuse a campaign whose flights have no features or that has fewer than two of them, and a budget
    without room for the design and one confirmation (before any run); ``features()`` gives the training
    flights' features (:meth:`rsm_tune.runtime.Runtime.flight_features`)."""
    rsm_check(campaign, budget)
    if len(campaign.scenarios) < 2 or not any(features().values()):
        raise InputError(f"campaign: rsm-schedule needs two training flights or more with features (the target's "
                         f"features hook or the scenarios' features:); {campaign.path.name} has "
                         f"{len(campaign.scenarios)} flight(s)"
                         + ("" if campaign.scenarios and any(features().values()) else ", no features"))


def _frame(problem: Problem, evals) -> pd.DataFrame:
    """The design's runs as a store frame (one row a run: factors, per-run responses, status)."""
    rows = []
    for i, e in enumerate(evals):
        for j, sc in enumerate(problem.scenarios):
            values = {r: float(v[j]) for r, v in e.flights.items()}
            ok = all(v == v for v in values.values()) and bool(values)
            rows.append({"std_order": i + 1, "replicate": 1, "run_order": i + 1, "scenario": sc["name"], "block": 1,
                         "status": RunStatus.OK if ok else RunStatus.FAILED, **e.point, **values})
    return pd.DataFrame(rows)


def _with_schedule(campaign):
    """The campaign with an ``optimize`` section that asks for a schedule (its own starts and seed kept)."""
    spec = campaign.spec.optimize or OptimizeSpec()
    return replace(campaign, spec=campaign.spec.model_copy(update={"optimize": spec.model_copy(
        update={"schedule": True})}))


def tune(problem: Problem, budget: int, seed: int) -> Tuned:
    """The schedule within ``budget`` evaluations (see the module docstring)."""
    c = problem.campaign
    check(c, budget, problem.flight_features)
    points = design_points(c)
    evals = problem.evaluate_many(points, "rsm", 0)  # rsm's own evaluations: the same runs, reused
    if problem.all_failed(evals):
        return problem.failed_answer(evals)
    analysis = analyze_campaign(c, _frame(problem, evals), AnalysisChanges(scenarios="features"),
                                problem.flight_features)
    # a spread across flights has no value on one flight, so no model here: its goal is left out (a POE's is
    # left out of the grid's searches by build_schedule, for the same reason)
    goals = [g for g in campaign_goals(c) if g.response in analysis.fits]
    optimum = campaign_optimum(c, analysis.fits, goals, None, None, 0)
    schedule = build_schedule(_with_schedule(c), analysis, optimum)
    features = problem.flight_features()
    own = [schedule.lookup(features[sc["name"]]).params for sc in problem.scenarios]
    confirmed = [problem.evaluate_flights(own, "rsm-schedule", seed, len(points) + k)
                 for k in range(budget - len(points))]
    d = sum(e.desirability for e in confirmed) / len(confirmed)
    return Tuned(dict(optimum.best.factors_actual), budget, d, tuple(evals) + tuple(confirmed),
                 note="one seed; each flight flies the gains its features look up in the schedule",
                 schedule=schedule.to_dict())
