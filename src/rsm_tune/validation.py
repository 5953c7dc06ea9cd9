"""Held-out validation: the tuned point, the target's defaults and named baselines on flights the tuning never saw.

A campaign's ``validation`` section names held-out scenarios (a list, or
``{random: {count, seed}}`` drawn by a sampler) and optional ``baselines``
(``{name: {param: value}}``).  Each *point* is planned on every held-out
scenario, as runs of kind ``validate`` in the campaign's store, keyed by
point, parameters and scenario (so a changed optimum re-runs only the tuned
point's runs; its old ones stay ``superseded``):

* ``tuned``: the optimum's factor values (the fixed values and the scenario as
  for any run);
* ``defaults``: no factor values at all: the target's own defaults;
* each baseline: its parameters over the fixed values: factors or fixed keys, or, for a target
  that declares ``validate(params)``, whatever that hook accepts.

A held-out run that fails (no path) is final: it is the point's outcome on that
flight, counted in its success rate.  Statistics, per response:

* per point, the per-scenario values and their mean, SD, min, max and n;
* paired tests of ``tuned`` against every other point over the flights both
  flew: ``scipy.stats.ttest_rel`` and ``scipy.stats.wilcoxon`` (two-sided;
  Wilcoxon drops zero differences).  When every difference is zero, or every
  difference is the same number (t is then infinite), the tests are left out
  with a note saying so; fewer than two pairs, likewise.  Each gives the
  difference's size, not only p (:func:`paired_effect`): its 95 % confidence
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

from dataclasses import dataclass
from typing import Annotated, Any, Optional, Union

import numpy as np
import pandas as pd
from pydantic import Discriminator, Field, Tag, model_validator
from scipy import stats
from statsmodels.stats.power import TTestPower

from .contracts import RunStatus
from .errors import InputError, excerpt
from .flightlimits import count_held
from .goals import Goal, desirability, overall
from .paths import digest, fingerprint, resolve_paths
from .records import Shaped
from .specfile import RandomScenarios, Strict
from .store import every_run_failed
from .summary import human, number, pvalue, scenario_words, table
from .targets import import_target, target_params

#: the names of the points every validation plans (baselines may not take them); with a gain schedule,
#: ``scheduled`` flies each held-out flight at the gains the schedule gives for its features
TUNED, DEFAULTS, SCHEDULED = "tuned", "defaults", "scheduled"


def _scenarios_kind(value) -> str:
    return "random-scenarios" if isinstance(value, dict) else "scenario-list"


class ValidationSpec(Strict):
    """A campaign's ``validation`` section."""

    scenarios: Annotated[Union[Annotated[list[dict[str, Any]], Tag("scenario-list")],
                               Annotated[dict[str, RandomScenarios], Tag("random-scenarios")]],
                         Discriminator(_scenarios_kind)]
    sampler: Optional[str] = None
    baselines: dict[str, dict[str, Any]] = Field(default_factory=dict)
    equivalence: Optional[float] = Field(default=None, gt=0, allow_inf_nan=False)  # a TOST margin, in D

    @model_validator(mode="after")
    def _check(self):
        if isinstance(self.scenarios, dict) and set(self.scenarios) != {"random"}:
            raise ValueError("scenarios: a list, or {random: {count, seed}}")
        if isinstance(self.scenarios, list):
            if not self.scenarios:
                raise ValueError("scenarios: at least one held-out scenario")
            names = []
            for i, s in enumerate(self.scenarios):
                if "name" not in s:
                    raise ValueError(f"scenarios[{i}]: missing key 'name'")
                if not isinstance(s["name"], str):  # as a campaign's scenarios: a name is text
                    raise ValueError(f"scenarios[{i}].name: expected text, got {excerpt(s['name'])}")
                if s["name"] in names:
                    raise ValueError(f"scenarios[{i}]: duplicate name '{s['name']}'")
                names.append(s["name"])
        for name in self.baselines:
            if name in (TUNED, DEFAULTS, SCHEDULED) or not str(name).strip():
                raise ValueError(f"baselines: '{name}' is reserved (the points are tuned, defaults and the "
                                 "baselines); choose another name")
        return self


_DRAWN: dict = {}  # drawn scenarios by key, for the checks before the runs and the step after them


def heldout_sampler(target: str, named: str | None, default: str | None, where: str) -> str:
    """The sampler of random scenarios for ``target`` ("module:function"): the one ``named``, else
    ``default`` when it serves the target, else an InputError naming ``where`` (the file and the key to add).

    A default sampler (the command line's is the planner's, ``planner.adapter:random_scenarios``) serves
    the targets of its own module only: it draws scenarios from what such a target reads (a workshop).
    """
    if named:
        return named
    if default and default.partition(":")[0] == target.partition(":")[0]:
        return default
    hint = f"; the default, {default}, draws scenarios for the targets of its module only" if default else ""
    raise InputError(f"{where}: missing: random scenarios need a sampler 'module:function' that draws them for "
                     f"{target}{hint}")


def _drawn(spec, random, sampler: str, where: str, store=None) -> list[dict]:
    """Random held-out scenarios from ``sampler`` (``where``: its key, for errors); kept in the store's meta,
    keyed by what they depend on, so that a run with nothing to do does not draw them again."""
    key = digest({"sampler": sampler, "fixed": fingerprint(spec.fixed, spec.folder), "count": random.count,
                  "seed": random.seed})
    saved = store.get_meta("heldout_scenarios") if store is not None else None
    if isinstance(saved, dict) and saved.get("key") == key and isinstance(saved.get("scenarios"), list):
        return saved["scenarios"]
    if key not in _DRAWN:
        fn = import_target(sampler, spec.folder, where)
        drawn = [dict(s) for s in fn(dict(spec.fixed), random.count, random.seed)]
        _DRAWN[key] = [{**s, "name": f"heldout-{i + 1}"} for i, s in enumerate(drawn)]
    if store is not None:
        store.set_meta("heldout_scenarios", {"key": key, "scenarios": _DRAWN[key]})
    return _DRAWN[key]


def resolve_heldout(spec, scenarios, sampler: str | None, where: str, store=None, folder=None,
                    default_sampler: str | None = None, sampler_key: str | None = None) -> list[dict]:
    """Held-out scenarios from a spec's ``scenarios`` (a list, or ``{random: RandomScenarios}``), resolved
    against ``folder`` (default: the campaign's); one that coincides with a training scenario is an InputError.

    Random ones are drawn by ``sampler`` (else ``default_sampler``, see :func:`heldout_sampler`;
    ``sampler_key`` names its key in errors, default ``{where}.sampler``) from the campaign's fixed
    values and are named ``heldout-1``, ``heldout-2``, ... (``store``: where they are kept between
    runs).  Two scenarios coincide when every key but the name is equal (files by content).
    """
    if isinstance(scenarios, dict):
        at = sampler_key or f"{where}.sampler"
        drawer = heldout_sampler(spec.spec.target, sampler, default_sampler, at)
        out = _drawn(spec, scenarios["random"], drawer, at, store)
    else:
        out = [resolve_paths(s, folder or spec.folder, f"{where}[{i}]") for i, s in enumerate(scenarios)]

    def key(sc):
        return digest(fingerprint({k: val for k, val in sc.items() if k != "name"}, spec.folder))

    training = {key(sc): sc["name"] for sc in spec.scenarios or [{"name": ""}]}
    for i, sc in enumerate(out):
        if key(sc) in training:
            words = scenario_words(spec.fixed)
            label = f"'{training[key(sc)]}'" if training[key(sc)] else f"({words['fixed']})"
            raise InputError(f"{where}.scenarios[{i}] ('{sc['name']}'): coincides with the training scenario "
                             f"{label}; held-out {words['flights']} must be new" + (
                                 " (choose another seed)" if isinstance(scenarios, dict) else ""))
    return out


def heldout_scenarios(spec, default_sampler: str | None = None, store=None) -> list[dict]:
    """The held-out scenarios of a campaign's ``validation`` section (see :func:`resolve_heldout`)."""
    v = spec.spec.validation
    return resolve_heldout(spec, v.scenarios, v.sampler, f"{spec.path}: validation", store,
                           default_sampler=default_sampler)


def check_baselines(spec, target) -> None:
    """Refuse a baseline parameter that is neither a factor nor a fixed key, unless the target declares
    ``validate(params)`` (see :mod:`rsm_tune.targets`), which then judges every baseline's runs.

    A target without that hook would take a misspelt parameter silently, and the baseline would be the
    defaults under another name.  ``target`` returns the imported target (:meth:`rsm_tune.runtime.Runtime.target`).
    """
    for name, params in spec.spec.validation.baselines.items():
        check_point_params(spec, target, f"validation.baselines.{name}", params, "a baseline")


def check_point_params(spec, target, where: str, params: dict, what: str) -> None:
    """Refuse a parameter of ``params`` (a baseline's, the reference's: ``what``, at the file's key ``where``)
    that is neither a factor nor a fixed key, unless the target (``target()``: :meth:`rsm_tune.runtime.Runtime.target`)
    declares ``validate(params)``."""
    if callable(getattr(target(), "validate", None)):
        return
    known = set(spec.factor_names) | set(spec.fixed)
    unknown = sorted(set(params) - known)
    if unknown:
        raise InputError(f"{spec.path}: {where}: unknown parameter '{unknown[0]}' ({what} sets factors or "
                         f"fixed values: {', '.join(sorted(known))}; the target {spec.spec.target} has no "
                         "validate hook to accept others)")


def validation_points(spec, target, point: dict) -> dict[str, dict]:
    """Point name -> the parameters it sets over the fixed values: tuned, defaults, then the baselines
    (checked by :func:`check_baselines` against ``target``)."""
    check_baselines(spec, target)
    out = {TUNED: {k: v if isinstance(v, str) else float(v) for k, v in point.items()}, DEFAULTS: {}}  # a level: text
    for name, params in spec.spec.validation.baselines.items():
        out[name] = resolve_paths(dict(params), spec.folder, f"{spec.path}: validation.baselines.{name}")
    return out


def validation_runs(spec, seeded, points: dict, scenarios: list[dict], scheduled: dict | None = None) -> pd.DataFrame:
    """The run table of a validation: point x scenario, each run keyed by point, parameters and scenario (its
    seed from ``seeded``, :meth:`rsm_tune.runtime.Runtime.seeded`); ``scheduled`` (held-out scenario name -> the
    schedule's gains for it) adds the ``scheduled`` point."""
    rows = []
    for sc in scenarios:
        own = {SCHEDULED: scheduled[sc["name"]]} if scheduled else {}
        for name, over in {**points, **own}.items():
            params = seeded(target_params(spec.fixed, sc, over), ("validate", name, sc["name"]))
            key = digest({"point": name, "params": fingerprint(params, spec.folder), "scenario": sc["name"]})
            n = len(rows) + 1
            rows.append({"run_id": n, "std_order": 0, "run_order": n, "point_type": "validate", "arm": name,
                         "replicate": 1, "scenario": sc["name"], "params": params, "key": key})
    return pd.DataFrame(rows)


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


def paired_test(a: np.ndarray, b: np.ndarray, unit: str = "flight") -> dict:
    """``ttest_rel`` and ``wilcoxon`` of a against b over the pairs where both are finite (or a note, which
    calls a pair a ``unit``: a flight, or a scenario)."""
    both = np.isfinite(a) & np.isfinite(b)
    x, y = a[both], b[both]
    d = x - y
    out = {"n": int(len(d)), "mean_diff": float(d.mean()) if len(d) else None, "t": None, "p_t": None,
           "w": None, "p_wilcoxon": None, "note": None}
    scale = max(1.0, float(np.abs(np.concatenate([x, y])).max())) if len(d) else 1.0
    if len(d) < 2:
        out["note"] = f"{len(d)} paired {unit}(s): too few to test"
    elif np.all(np.abs(d) <= 1e-12 * scale):
        out["note"] = f"the differences are all zero (the same result on every {unit}): nothing to test"
    elif np.ptp(d) <= 1e-12 * scale:
        w = stats.wilcoxon(x, y)
        out.update({"w": float(w.statistic), "p_wilcoxon": float(w.pvalue),
                    "note": f"every difference is {d[0]:.6g}: t is infinite, only the Wilcoxon test is given"})
    else:
        t = stats.ttest_rel(x, y)
        w = stats.wilcoxon(x, y)
        out.update({"t": float(t.statistic), "p_t": float(t.pvalue), "w": float(w.statistic),
                    "p_wilcoxon": float(w.pvalue)})
    out.update(paired_effect(d))
    return out


#: the power a paired comparison is planned for, and its two-sided significance level
POWER, ALPHA = 0.8, 0.05
#: the most pairs :func:`paired_effect` names as needed (a difference nearly zero needs millions)
MAX_PAIRS = 1_000_000


def paired_effect(d: np.ndarray) -> dict:
    """The paired differences ``d``'s 95 % confidence interval of the mean, effect size and power.

    ``ci95`` is ``mean ± t(0.975, n - 1) sd / sqrt(n)``; ``effect_size`` is Cohen's d_z, ``mean / sd``
    (``sd`` with ``ddof=1``); ``power`` is the paired t-test's power to find that effect at two-sided
    alpha 0.05 with these ``n`` pairs, and ``n_needed`` the number of pairs that would give it 80 % power
    (``statsmodels.stats.power.TTestPower``, rounded up; None beyond :data:`MAX_PAIRS`).  With fewer
    than two pairs, or differences all equal (no SD), each is None, or for equal non-zero differences
    the interval is the point itself.
    """
    out = {"ci95": None, "sd_diff": None, "effect_size": None, "power": None, "n_needed": None}
    n = len(d)
    if n < 2:
        return out
    mean, sd = float(d.mean()), float(d.std(ddof=1))
    out["sd_diff"] = sd
    if not sd > 1e-12 * max(1.0, abs(mean)):
        out["ci95"] = [mean, mean]
        return out
    half = float(stats.t.ppf(0.975, n - 1) * sd / np.sqrt(n))
    dz = mean / sd
    out.update({"ci95": [mean - half, mean + half], "effect_size": dz, "power": float(
        TTestPower().power(effect_size=abs(dz), nobs=n, alpha=ALPHA, alternative="two-sided"))})
    out["n_needed"] = pairs_needed(dz)
    return out


def pairs_needed(effect_size: float, power: float = POWER, alpha: float = ALPHA) -> int | None:
    """How many pairs a two-sided paired t-test needs to find ``effect_size`` (d_z) with ``power`` at ``alpha``
    (rounded up; None for no effect or beyond :data:`MAX_PAIRS`)."""
    es = abs(float(effect_size))
    if not es > 0 or TTestPower().power(effect_size=es, nobs=MAX_PAIRS, alpha=alpha) < power:
        return None
    if TTestPower().power(effect_size=es, nobs=2, alpha=alpha) >= power:
        return 2
    n = TTestPower().solve_power(effect_size=es, power=power, alpha=alpha, alternative="two-sided")
    return int(np.ceil(float(np.asarray(n).ravel()[0]) - 1e-9))


def tost_paired(a: np.ndarray, b: np.ndarray, margin: float) -> dict:
    """The paired TOST of ``a`` and ``b`` being equivalent within ``±margin`` (two one-sided t-tests of the
    mean difference against ``-margin`` and ``+margin``; p the larger), over the pairs where both are finite:
    statsmodels' ``ttost_paired(a, b, -margin, margin)``.  None with fewer than two pairs or no spread."""
    both = np.isfinite(a) & np.isfinite(b)
    d = a[both] - b[both]
    n = len(d)
    if n < 2 or not np.std(d, ddof=1) > 0:
        return {"margin": float(margin), "n": int(n), "p": None, "equivalent": None,
                "note": "too few pairs, or no spread in the differences: no equivalence test"}
    se = float(np.std(d, ddof=1) / np.sqrt(n))
    p_low = float(stats.t.sf((d.mean() + margin) / se, n - 1))
    p_high = float(stats.t.cdf((d.mean() - margin) / se, n - 1))
    p = max(p_low, p_high)
    return {"margin": float(margin), "n": int(n), "p": p, "p_lower": p_low, "p_upper": p_high,
            "equivalent": bool(p < ALPHA), "note": None}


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
    tests = [{"against": o, **paired_test(per[TUNED], per[o], unit)} for o in tested]
    if margin is not None:
        for t in tests:
            t["tost"] = tost_paired(per[TUNED], per[t["against"]], margin)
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
    line.  ``margin`` adds each D test's TOST (:func:`tost_paired`); ``scheduled`` (scenario -> gains) is
    the ``scheduled`` point's gains on each flight (the point itself is among ``points``).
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
            "tests": [{"against": o, **paired_test(v[TUNED], v[o], unit)} for o in tested],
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
            c = count_held(values[r][p], lo, hi)
            out[r]["points"][p] = {**c, "text": f"{r} {words} on {c['held']} of {c['of']} held-out flights"}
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


@dataclass(frozen=True, eq=False)
class ValidationResult(Shaped):
    """A held-out validation: validation.json is its :meth:`to_dict`, these keys in this order.

    points : dict
        Point name (``tuned``, ``defaults``, each baseline, ``scheduled``) -> ``{"params": {...}}``, the
        parameters it sets over the fixed values (``scheduled``: ``params`` None and ``per_scenario``,
        held-out scenario -> the schedule's gains on it).
    scenarios : list of dict
        The held-out scenarios, in the order of every per-scenario list.
    responses : dict
        Response -> ``{"per_scenario": {point: [value or None, ...]}, "summary": {point: {n, mean, sd, min,
        max}}, "tests": [...], "gap": {...} or None}``: a test is ``{"against", n, mean_diff, t, p_t, w,
        p_wilcoxon, note, ci95, sd_diff, effect_size, power, n_needed}`` of tuned against that point
        (:func:`paired_test`); the gap ``{predicted, pi, heldout_mean, gap, gap_pct, inside_pi}``.
    failed : dict
        Point -> ``{"runs", "error", "text"}`` for each point whose every held-out run failed.
    compared : bool
        False when the tuned point failed, or every other point did: nothing could be compared.
    units : dict
        Response -> its units ("" for none).
    desirability : dict, optional
        With goals: ``{"per_scenario": {point: [D or None, ...]}, "summary": {point: {mean, sd, at_means}},
        "tests": [...]}``, the tests as above, each with its ``tost`` (:func:`tost_paired`) under a margin.
    limits : dict, optional
        With limits: response -> ``{"lower", "upper", "points": {point: {held, of, text}}}``
        (:func:`heldout_limits`).
    success_rate : dict
        Point -> the share of held-out flights on which every response came back.
    spreads : dict, optional
        With spread responses: name -> ``{"of", "sd", "n", "gap"}`` (:func:`heldout_spreads`).

    An optional key is absent from the JSON when None here.
    """

    points: dict
    scenarios: list
    responses: dict
    failed: dict
    compared: bool
    units: dict
    success_rate: dict
    desirability: dict | None = None
    limits: dict | None = None
    spreads: dict | None = None

    #: the keys of validation.json, in its order
    KEYS = ("points", "scenarios", "responses", "failed", "compared", "units", "desirability", "limits",
            "success_rate", "spreads")

    @classmethod
    def from_dict(cls, data: dict) -> "ValidationResult":
        """The result of validation.json's content (its :meth:`to_dict`)."""
        return cls(**{k: data.get(k) for k in cls.KEYS})

    def to_dict(self) -> dict:
        return {k: getattr(self, k) for k in self.KEYS if getattr(self, k) is not None}

    def line(self) -> str:
        """One line: each point's held-out desirability (or, without goals, its mean of the first response)."""
        failed = self.failed or {}

        def said(p, value):
            return f"{p} failed ({failed[p]['runs']} of {failed[p]['runs']} runs)" if p in failed else f"{p} {value}"

        if self.desirability:
            summary = self.desirability["summary"]
            line = "held-out D: " + ", ".join(said(p, number(s["mean"], ".3f")) for p, s in summary.items())
        else:
            r, v = next(iter(self.responses.items()))
            line = f"held-out mean {r}: " + ", ".join(
                said(p, "n/a" if s["mean"] is None else format(s["mean"], ".5g")) for p, s in v["summary"].items())
        return line + ("" if self.compared is not False else "; nothing could be compared")

    def summary(self) -> str:
        """Text tables: each point's held-out means and D, then the paired tests, limits, TOSTs and gaps."""
        return "\n".join(self._means() + self._tests() + self._gaps())

    def _means(self) -> list[str]:
        responses, units, failed = list(self.responses), self.units or {}, self.failed or {}
        has_d = bool(self.desirability)
        rows = []
        for p in self.points:
            row = [p] + [human(self.responses[r]["summary"][p]["mean"], units.get(r), 6, suffix=False)
                         for r in responses]
            if has_d:
                row.append(number(self.desirability["summary"][p]["mean"], ".4f"))
            if p in failed:  # no number: the failure in the first column, the rest empty
                row = [p, failed[p]["text"]] + [""] * (len(row) - 2)
            rows.append(row + [number(self.success_rate[p], ".2f")])
        lines = [f"{len(self.scenarios)} held-out flight(s); means over the flights each point flew",
                 table(["point"] + responses + (["D"] if has_d else []) + ["success"], rows), ""]
        if failed:
            lines.append(f"left out of the paired tests, every run failed: {', '.join(failed)}"
                         + ("" if self.compared is not False else "; nothing could be compared"))
        return lines

    def _tests(self) -> list[str]:
        lines = []
        tests = [(r, t) for r, v in self.responses.items() for t in v["tests"]]
        d_tests = (self.desirability or {}).get("tests", [])
        for r, t in tests + [("D", t) for t in d_tests]:
            stat = t["note"] or f"t = {t['t']:.4g}, p = {pvalue(t['p_t'])}; Wilcoxon p = {pvalue(t['p_wilcoxon'])}"
            if t["note"] and t["p_wilcoxon"] is not None:
                stat += f"; Wilcoxon p = {pvalue(t['p_wilcoxon'])}"
            diff = "" if t["mean_diff"] is None else f"mean difference {t['mean_diff']:+.4g} over {t['n']} flights: "
            lines.append(f"{r}: tuned vs {t['against']}: {diff}{stat}")
        for lim in (self.limits or {}).values():
            lines.append("; ".join(c["text"] + f" ({p})" for p, c in lim["points"].items()))
        for t in d_tests:
            tost = t.get("tost")
            if tost and tost["p"] is not None:
                said = "equivalent" if tost["equivalent"] else "not shown equivalent"
                lines.append(f"D: tuned vs {t['against']}: TOST within ±{tost['margin']:g}: p = {pvalue(tost['p'])} "
                             f"({said})")
        return lines

    def _gaps(self) -> list[str]:
        lines, units = [], self.units or {}
        for r, v in self.responses.items():
            g = v["gap"]
            if g:
                where = "inside" if g["inside_pi"] else "outside"
                u = units.get(r)
                lines.append(f"{r}: model predicts {human(g['predicted'], u, 5)} [PI {human(g['pi'][0], u)}, "
                             f"{human(g['pi'][1], u)}] at the tuned point; held-out mean "
                             f"{human(g['heldout_mean'], u, 5)} ({where} the interval)")
        return lines


def validation_result(data) -> ValidationResult:
    """``data`` as a :class:`ValidationResult` (validation.json's mapping, or the result itself)."""
    return data if isinstance(data, ValidationResult) else ValidationResult.from_dict(data)


def validation_line(data) -> str:
    """:meth:`ValidationResult.line` of ``data`` (the result, or validation.json's mapping)."""
    return validation_result(data).line()


def validation_summary(data) -> str:
    """:meth:`ValidationResult.summary` of ``data`` (the result, or validation.json's mapping)."""
    return validation_result(data).summary()
