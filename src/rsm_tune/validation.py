"""Held-out validation's statistics: the tuned point, the target's defaults and named baselines on flights the
tuning never saw.

A campaign's ``validation`` section names held-out scenarios and optional baselines; its plan (the points,
the scenarios, the run table) is :mod:`rsm_tune.heldout`'s, the paired tests :mod:`rsm_tune.pairedtests`'
and the result :class:`~rsm_tune.validationresult.ValidationResult`, whose docstring lists
validation.json's keys.

A held-out run that fails (no path) is final: it is the point's outcome on that
flight, counted in its success rate.  Statistics, per response:

* per point, the per-scenario values and their mean, SD, min, max and n;
* paired tests of ``tuned`` against every other point over the flights both
  flew: ``scipy.stats.ttest_rel`` and ``scipy.stats.wilcoxon``
  (:func:`rsm_tune.pairedtests.paired_test`), each with the difference's size, not
  only p (:func:`rsm_tune.pairedtests.paired_effect`): its 95 % confidence
  interval, the effect size d_z (mean difference / SD of the differences), the
  power to find it with these flights and how many flights 80 % power needs;
* the generalisation gap: the model's prediction at the tuned point with its
  95 % prediction interval for one new observation (what the model was fitted
  to: a training run, or the mean over the training scenarios) against the
  held-out mean; ``gap = heldout_mean - predicted``, ``inside_pi`` whether the
  held-out mean lies in the interval.

Desirability on held-out flights uses the optimum's goals with the limits the
optimisation used (optimum.json): per scenario, the overall D of that flight's
responses (0 for a failed flight); a point's held-out desirability is their
mean, and ``at_means`` is D of its mean responses.  Ratio responses
(:mod:`rsm_tune.reference`) are taken against the reference on each held-out
flight, so their limits mean the same there.  A spread response (the SD across
flights) has no value per flight: it is left out of the per-flight D, and
``spreads`` gives each point's SD across the held-out flights instead.

A point whose every held-out run failed is no number: it is in ``failed``
(``failed: N of N runs; the first error: ...``), has no D (None, not 0) and no
paired test; with the tuned point failed, or every other point, nothing could
be compared (``compared`` false, and the command exits 3).
"""
from __future__ import annotations

import numpy as np
import pandas as pd

from .contracts import RunStatus
from .flightlimits import count_held
from .goals import Goal, desirability, overall
from .heldout import SCHEDULED, TUNED
from .pairedtests import paired_test, tost_paired
from .store import every_run_failed
from .validationresult import HeldoutTest, ValidationResult


def _values(frame: pd.DataFrame, point: str, response: str, scenarios: list[str]) -> np.ndarray:
    """The point's value per scenario, NaN where its run did not succeed."""
    mine = frame[(frame.arm == point) & (frame.status == RunStatus.OK)]
    if response not in mine:
        return np.full(len(scenarios), np.nan)
    per = mine.groupby("scenario")[response].mean()
    return per.reindex(scenarios).to_numpy(dtype=float)


def _summary(v: np.ndarray) -> dict:
    ok = v[np.isfinite(v)]
    return {"n": int(len(ok)), "mean": float(ok.mean()) if len(ok) else None,
            "sd": float(ok.std(ddof=1)) if len(ok) > 1 else None,
            "min": float(ok.min()) if len(ok) else None, "max": float(ok.max()) if len(ok) else None}


def flight_desirabilities(goals: list[Goal], values: dict[str, np.ndarray]) -> np.ndarray:
    """Overall D per scenario from each response's values (0 where a response is missing: a failed flight)."""
    n = len(next(iter(values.values())))
    ds = {}
    for g in goals:
        y = values.get(g.response, np.full(n, np.nan))
        ds[g.response] = np.where(np.isfinite(y), desirability(g, np.nan_to_num(y)), 0.0)
    return overall(goals, ds)


def _gap(fit, point: dict, heldout: np.ndarray) -> dict | None:
    ok = heldout[np.isfinite(heldout)]
    if fit is None or not len(ok):
        return None
    p = fit.predict(dict(point), m=1)  # one named point: scalars
    lo, hi = float(p.pi[0]), float(p.pi[1])
    pred, mean = float(p.mean), float(ok.mean())
    return {"predicted": pred, "pi": [lo, hi], "heldout_mean": mean, "gap": mean - pred,
            "gap_pct": 100.0 * (mean - pred) / pred if pred else None, "inside_pi": bool(lo <= mean <= hi)}


def _failures(frame: pd.DataFrame, points: dict, names: list[str]) -> dict:
    """Point -> :func:`~rsm_tune.store.every_run_failed` of its runs on the flights ``names``, for each point
    whose every run failed."""
    out = {}
    for p in points:
        mine = frame[(frame.arm == p) & frame.scenario.isin(names)] if len(frame) else frame
        failed = every_run_failed(mine)
        if failed:
            out[p] = failed
    return out


def _desirability(goals, values: dict, points: dict, tested: list[str], failed: dict, unit: str,
                  margin: float | None = None) -> dict:
    """validation.json's ``desirability``: per point and flight D, their summary and the paired tests of
    ``tuned`` against the ``tested`` points; a failed point has no D (None), not 0 on every flight."""
    per = {p: flight_desirabilities(goals, {r: values[r][p] for r in values}) for p in points}
    means = {p: {r: np.array([np.nanmean(values[r][p])]) if np.isfinite(values[r][p]).any()
                 else np.array([np.nan]) for r in values} for p in points}
    summary = {p: {"mean": float(per[p].mean()), "sd": float(per[p].std(ddof=1)) if len(per[p]) > 1 else None,
                   "at_means": float(flight_desirabilities(goals, means[p])[0])} for p in points}
    for p in failed:
        summary[p] = {"mean": None, "sd": None, "at_means": None}
    tests = [HeldoutTest(o, paired_test(per[TUNED], per[o], unit),
                         None if margin is None else tost_paired(per[TUNED], per[o], margin)) for o in tested]
    return {"per_scenario": {p: [None] * len(per[p]) if p in failed else [float(x) for x in per[p]]
                             for p in points},
            "summary": summary, "tests": tests}


def validation_stats(frame: pd.DataFrame, points: dict, scenarios: list[dict], responses: list[str], goals,
                     fits: dict, point: dict, units: dict | None = None, unit: str = "flight",
                     spreads: dict | None = None, limits: dict | None = None, margin: float | None = None,
                     scheduled: dict | None = None) -> ValidationResult:
    """validation.json (a :class:`ValidationResult`): per response and point the per-scenario values, summaries,
    paired tests, the gap, and the held-out desirability (see the module docstring).

    A point whose every run failed is in ``failed`` (point -> ``{"runs", "error", "text"}``, the text
    ``failed: N of N runs; the first error: ...``): it has no D and no paired test.  ``compared`` is
    false when the tuned point failed or every other point did: nothing could be compared.  ``units``
    (response -> units) are kept for the tables (seconds below one in ms); ``unit`` is what the tests' notes
    call a held-out scenario.  ``spreads`` (a spread response -> the response it is of) adds ``spreads``:
    per spread response and point, the SD of its response across the held-out flights, and its gap.
    ``limits`` (response -> its limits ``(lower, upper)``, None where open) adds ``limits``: per response and
    point, on how many held-out flights the limit held (a failed flight breaks it), the answer's first
    line.  ``margin`` adds each D test's TOST (:func:`rsm_tune.pairedtests.tost_paired`); ``scheduled``
    (scenario -> gains) is the ``scheduled`` point's gains on each flight (the point itself is among ``points``).
    """
    names = [s["name"] for s in scenarios]
    frame = frame[frame.status != RunStatus.SUPERSEDED] if len(frame) else frame
    values = {r: {p: _values(frame, p, r, names) for p in points} for r in responses}
    failed = _failures(frame, points, names)
    tested = [] if TUNED in failed else [p for p in points if p != TUNED and p not in failed]
    out = {"points": {p: {"params": v} if p != SCHEDULED else {"params": None, "per_scenario": dict(scheduled or {})}
                      for p, v in points.items()},
           "scenarios": [dict(s) for s in scenarios], "responses": {}, "failed": failed, "compared": bool(tested),
           "units": {r: (units or {}).get(r, "") for r in responses}}
    for r in responses:
        v = values[r]
        out["responses"][r] = {
            "per_scenario": {p: [None if not np.isfinite(x) else float(x) for x in v[p]] for p in points},
            "summary": {p: _summary(v[p]) for p in points},
            "tests": [HeldoutTest(o, paired_test(v[TUNED], v[o], unit)) for o in tested],
            "gap": _gap(fits.get(r), point, v[TUNED]),
        }
    goals = [g for g in goals if g.goal != "none" and g.response in values]
    if goals:
        out["desirability"] = _desirability(goals, values, points, tested, failed, unit, margin)
    if limits:
        out["limits"] = heldout_limits(values, limits, points, units or {})
    out["success_rate"] = {p: float(np.isfinite(np.vstack([values[r][p] for r in responses])).all(axis=0).mean())
                           for p in points}
    if spreads:
        out["spreads"] = heldout_spreads(values, spreads, fits, point)
    return ValidationResult.from_dict(out)


def heldout_limits(values: dict, limits: dict, points, units: dict) -> dict:
    """validation.json's ``limits``: per response with limits, per point, on how many held-out flights its
    value kept them (``{held, of, text}``: "min_clearance_m >= 0.5 m on 42 of 50 held-out flights")."""
    out = {}
    for r, (lo, hi) in limits.items():
        if r not in values or (lo is None and hi is None):
            continue
        u = f" {units[r]}" if units.get(r) else ""
        words = " and ".join(([f">= {lo:g}{u}"] if lo is not None else []) + ([f"<= {hi:g}{u}"] if hi is not None
                                                                              else []))
        out[r] = {"lower": lo, "upper": hi, "points": {}}
        for p in points:
            held = count_held(values[r][p], lo, hi)
            out[r]["points"][p] = {**held.to_dict(), "text": f"{r} {words} on {held.summary()} held-out flights"}
    return out


def heldout_spreads(values: dict, spreads: dict, fits: dict, point: dict) -> dict:
    """validation.json's ``spreads``: per spread response, its response (``of``), each point's SD across the
    held-out flights it flew (``sd``, with ``n``; None for fewer than two), and the gap of the tuned point's
    SD from the spread model's prediction (:func:`_gap`, one suite SD as the new observation)."""
    out = {}
    for name, source in spreads.items():
        if source not in values:
            continue
        per = {p: _summary(v) for p, v in values[source].items()}
        sd = per[TUNED]["sd"]
        out[name] = {"of": source, "sd": {p: s["sd"] for p, s in per.items()}, "n": {p: s["n"] for p, s in per.items()},
                     "gap": _gap(fits.get(name), point, np.array([np.nan if sd is None else sd]))}
    return out
