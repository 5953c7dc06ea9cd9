"""Confirmation runs at the best solution, goals from campaigns, and the tuned-parameter file.

A confirmation observation is one replicate at the optimum, averaged over the
campaign's scenarios (the model was fitted to scenario means).  Per response,
the mean of the N observations is held against the model's 95 % prediction
interval for the mean of N future runs,
``yhat +- t(0.025, df_res) * sqrt(MS_res * (1/N + h0))``, back-transformed when
the response is transformed: inside, pass; outside, fail.  When the N runs
repeat exactly (a deterministic target), averaging them removes nothing of the
model's error, so the interval is the one for a single observation,
``sqrt(MS_res * (1 + h0))``, and the entry says ``deterministic: true``.  With several scenarios the
result also holds each response's spread across the scenarios at the point
(``scenario_spread``: per-scenario means, their mean, SD, min and max).  A floating-point
tolerance of 1e-9 (relative) lets a target that the model reproduces exactly
pass although its interval has only rounding width.
"""
from __future__ import annotations

import math

import numpy as np
import pandas as pd
import yaml

from .campaign import parse_goal
from .errors import InputError
from .optimize import Goal, optimize
from .runner import run_pending

#: fixed settings that are never planner/target parameters when the target does not say which are
RUN_SETTINGS = {"timing_repeats", "repeats", "resolution", "timeout_s"}


def campaign_goals(campaign, overrides: dict | None = None, importance: dict | None = None) -> list[Goal]:
    """Goals from the campaign's responses and ``optimize.goals``, then command-line overrides."""
    responses = {r.name: r for r in campaign.responses}
    texts = dict(campaign.spec.optimize.goals if campaign.spec.optimize else {})
    texts.update(overrides or {})
    for name in list(texts) + list(importance or {}):
        if name not in responses:
            raise InputError(f"goals: unknown response '{name}' (responses: {', '.join(responses)})")
    goals = []
    for name, r in responses.items():
        g = {"goal": r.goal, "lower": r.lower, "upper": r.upper, "target": r.target, "weight": r.weight,
             "lower_weight": r.lower_weight, "upper_weight": r.upper_weight, "importance": r.importance}
        if name in texts:
            g.update(parse_goal(texts[name], name))
        if importance and name in importance:
            g["importance"] = importance[name]
        goals.append(Goal(name, **g))
    return goals


def optimize_campaign(campaign, fits, overrides=None, importance=None, starts=None, seed=None):
    """Optimise a campaign's fitted models with its goals and region."""
    from .analysis import region_radius
    spec = campaign.spec.optimize
    region = spec.region if spec else "auto"
    radius = region_radius(campaign.spec.design.model_dump(), len(campaign.factors))
    if region == "cube":
        radius = None
    elif region == "sphere" and radius is None:
        raise InputError(f"{campaign.path}: optimize.region: 'sphere' needs a rotatable or spherical CCD")
    goals = [g for g in campaign_goals(campaign, overrides, importance)]
    return optimize(fits, goals, radius=radius, ranges=dict(spec.ranges) if spec else None,
                    fixed=dict(spec.fixed) if spec else None,
                    starts=starts if starts is not None else (spec.starts if spec else 20),
                    seed=seed if seed is not None else (spec.seed if spec else 0))


def confirm_runs(campaign, point: dict, runs: int, first: int) -> list[dict]:
    """The run rows of ``runs`` confirmation replicates at ``point`` (each over every scenario), ids from ``first``."""
    rows = []
    for rep in range(1, runs + 1):
        for sc in campaign.scenarios or [{"name": ""}]:
            params = dict(campaign.fixed)
            params.update({k: v for k, v in sc.items() if k != "name"})
            params.update(point)
            row = {"run_id": first + len(rows), "std_order": 0, "run_order": first + len(rows),
                   "point_type": "confirm", "replicate": rep, "scenario": sc["name"], "params": params}
            for f in campaign.factors:
                row[f.name] = point[f.name]
                row[f"{f.name}_coded"] = float(f.code(point[f.name]))
            rows.append(row)
    return rows


def confirm(campaign, store, fits, point: dict, runs: int, executor: tuple, quiet: bool = True) -> dict:
    """Run the target ``runs`` times at ``point`` (actual units) and test each response.

    ``executor`` is ``(kind, workers, address)``.  The runs are stored as
    ``confirm`` runs; a repeated call at the same point re-runs only the ones
    that are not ``ok``.
    """
    meta = store.get_meta("confirm")
    same = meta and meta.get("runs") == runs and all(
        math.isclose(meta["point"].get(k, math.nan), v, rel_tol=0, abs_tol=1e-12) for k, v in point.items())
    first = meta["run_ids"][0] if same else store.next_run_id()
    rows = confirm_runs(campaign, point, runs, first)
    ids = [r["run_id"] for r in rows]
    if not same:
        store.add_runs(pd.DataFrame(rows), campaign.factor_names, kind="confirm", base=campaign.folder)
        store.set_meta("confirm", {"point": point, "runs": runs, "run_ids": ids})
    params = {r["run_id"]: r["params"] for r in rows}
    todo = [{"run_id": r["run_id"], "params": params[r["run_id"]]} for r in store.pending("confirm")
            if r["run_id"] in params]
    run_pending(store, todo, campaign.spec.target, str(campaign.folder), campaign.response_names, executor,
                campaign.spec.timeout_s, campaign.spec.retries, quiet=quiet, desc="confirm")
    frame = store.frame("confirm")
    frame = frame[frame.run_id.isin(ids)]
    out = {"point": point, "runs": runs, "responses": {}}
    x = np.array([[point[f.name] for f in campaign.factors]])
    for name, m in fits.items():
        ok = frame[(frame.status == "ok")]
        if name not in ok:
            vals = np.array([])
        else:
            vals = ok.groupby("replicate")[name].mean().to_numpy()
        n = len(vals)
        entry = {"n": n, "failed": int(runs - n)}
        deterministic = n > 1 and float(np.ptp(vals)) <= 1e-12 * max(1.0, float(np.abs(vals).max()))
        if n:
            # runs that repeat exactly carry the model's error once, not n times: interval for one observation
            p = m.predict(x, m=1 if deterministic or n == 1 else n)
            lo, hi = float(p["pi"][0, 0]), float(p["pi"][0, 1])
            mean = float(vals.mean())
            tol = 1e-9 * (1.0 + abs(float(p["mean"][0])))  # a model that is exact has a PI of rounding width
            entry.update({"deterministic": deterministic,
                          "observed_mean": mean, "observed_sd": float(vals.std(ddof=1)) if n > 1 else None,
                          "predicted": float(p["mean"][0]), "pi": [lo, hi],
                          "pass": bool(lo - tol <= mean <= hi + tol)})
        else:
            entry.update({"observed_mean": None, "predicted": None, "pi": None, "pass": False})
        out["responses"][name] = entry
    out["passed"] = all(e["pass"] for e in out["responses"].values())
    ok = frame[frame.status == "ok"]
    if ok["scenario"].nunique() > 1:
        spread = {}
        for name in fits:
            if name not in ok:
                continue
            order = [sc["name"] for sc in campaign.scenarios]
            per = ok.groupby("scenario")[name].mean().reindex(order).dropna()
            spread[name] = {"per_scenario": {str(k): float(v) for k, v in per.items()}, "mean": float(per.mean()),
                            "sd": float(per.std(ddof=1)), "min": float(per.min()), "max": float(per.max())}
        out["scenario_spread"] = spread
    return out


def target_parameter_names(campaign) -> list[str] | None:
    """The target's ``parameter_names`` attribute (sorted), or None when it has none or cannot be imported."""
    try:
        names = getattr(campaign.import_target(), "parameter_names", None)
    except InputError:
        return None
    return None if names is None else sorted(names)


def tuned_params(campaign, point: dict, names=None) -> dict:
    """The factor values plus the fixed values that are target parameters (not paths or run settings).

    A target may declare its parameter names as an attribute ``parameter_names``
    (``names``: given, or found by importing the target); otherwise numeric
    fixed values not in :data:`RUN_SETTINGS` are kept.
    """
    if names is None:
        names = target_parameter_names(campaign)
    params = {}
    for k, v in campaign.fixed.items():
        if names is not None:
            keep = k in names
        else:
            keep = isinstance(v, (int, float)) and not isinstance(v, bool) and k not in RUN_SETTINGS
        if keep:
            params[k] = v
    params.update({k: float(v) for k, v in point.items()})
    return params


def tuned_text(campaign, optimum, confirmation: dict | None = None, date: str | None = None,
               names=None) -> str:
    """The text of DIR/tuned.yaml: ``params`` and ``provenance``.

    ``date`` is when the results were made (the last stored run's finish time),
    so that the file's text depends on the results only.
    """
    best = optimum.best
    data = {
        "params": tuned_params(campaign, best.factors_actual, names),
        "provenance": {
            "campaign": campaign.name, "campaign_hash": campaign.content_hash(),
            "date": date,
            "desirability": best.desirability["overall"],
            "predicted": {k: {"mean": v["mean"], "pi": v["pi"]} for k, v in best.predicted.items()},
            "confirmation": None if confirmation is None else {
                "passed": confirmation["passed"], "runs": confirmation["runs"],
                "responses": {k: {kk: vv for kk, vv in v.items()} for k, v in confirmation["responses"].items()}},
        },
    }
    return yaml.safe_dump(data, sort_keys=False)


def confirms(confirmation: dict | None, optimum) -> bool:
    """True when ``confirmation`` was made at ``optimum``'s best point."""
    if not confirmation:
        return False
    pt = confirmation.get("point", {})
    return all(math.isclose(pt.get(k, math.nan), v, rel_tol=0, abs_tol=1e-12)
               for k, v in optimum.best.factors_actual.items())
