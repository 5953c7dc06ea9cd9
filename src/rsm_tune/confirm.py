"""Confirmation runs at the best solution: ``confirm(...) -> Confirmation``.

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
(``scenario_spread``: per-scenario means, their mean, SD, min and max); a spread response
(``spread_of``) is checked with one SD across the scenarios per replicate.  A floating-point
tolerance of 1e-9 (relative) lets a target that the model reproduces exactly
pass although its interval has only rounding width.

Each response's ``verdict`` says it in words: ``within the 95 % PI``, or, for a
minimised or maximised response, ``outside: better than predicted`` or
``outside: worse than predicted`` (lower is better when minimising), else
``outside: above the PI`` or ``outside: below the PI``; ``no ok run`` when none
succeeded.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import pandas as pd

from .contracts import RunStatus
from .flightlimits import count_held
from .optimum import same_point
from .records import Record
from .reference import relative_frame
from .runner import run_pending
from .summary import human
from .targets import target_params


@dataclass(frozen=True)
class ResponseCheck(Record):
    """One response's confirmation: ``n`` ok runs (``failed`` others), their mean against the model's PI.

    ``deterministic``: the runs repeated exactly (None when no run is ok);
    ``passed`` is written ``pass`` in JSON; ``verdict`` in words (module docstring).
    """

    n: int
    failed: int
    observed_mean: float | None = None
    predicted: float | None = None
    pi: tuple | None = None
    passed: bool = False
    deterministic: bool | None = None
    observed_sd: float | None = None
    verdict: str = "no ok run"

    def to_dict(self) -> dict:
        if not self.n:
            return {"n": self.n, "failed": self.failed, "observed_mean": None, "predicted": None, "pi": None,
                    "pass": False, "verdict": self.verdict}
        return {"n": self.n, "failed": self.failed, "deterministic": self.deterministic,
                "observed_mean": self.observed_mean, "observed_sd": self.observed_sd, "predicted": self.predicted,
                "pi": list(self.pi), "pass": self.passed, "verdict": self.verdict}

    @classmethod
    def from_dict(cls, d: dict) -> "ResponseCheck":
        return cls(d["n"], d["failed"], d.get("observed_mean"), d.get("predicted"),
                   None if d.get("pi") is None else tuple(d["pi"]), d["pass"], d.get("deterministic"),
                   d.get("observed_sd"), d.get("verdict") or _verdict(d["pass"], d.get("observed_mean"),
                                                                       d.get("pi"), None))


WITHIN = "within the 95 % PI"


def _verdict(passed: bool, mean: float | None, pi, goal: str | None) -> str:
    """The verdict in words (see the module docstring)."""
    if mean is None or pi is None:
        return "no ok run"
    if passed:
        return WITHIN
    above = mean > pi[1]
    if goal in ("minimize", "maximize"):
        better = above == (goal == "maximize")
        return f"outside: {'better' if better else 'worse'} than predicted"
    return f"outside: {'above' if above else 'below'} the PI"


@dataclass(frozen=True)
class Confirmation(Record):
    """Confirmation runs at ``point`` (actual units): each response's check, and whether all passed.

    ``scenario_spread`` (with several scenarios): per response, the per-scenario
    means at the point, their mean, SD, min and max.
    """

    point: dict
    runs: int
    responses: dict
    scenario_spread: dict | None = None
    units: dict = field(default_factory=dict, compare=False)  # response -> units, for summary(); not in its JSON
    limits: dict | None = None  # response -> on how many training flights its limit held at the point (issue 36)

    @property
    def passed(self) -> bool:
        """True when every response passed."""
        return all(r.passed for r in self.responses.values())

    def to_dict(self) -> dict:
        out = {"point": self.point, "runs": self.runs,
               "responses": {k: v.to_dict() for k, v in self.responses.items()}, "passed": self.passed}
        if self.scenario_spread is not None:
            out["scenario_spread"] = self.scenario_spread
        if self.limits is not None:
            out["limits"] = self.limits
        return out

    @classmethod
    def from_dict(cls, d: dict) -> "Confirmation":
        """Rebuild a Confirmation from its ``to_dict()`` JSON (confirmation.json)."""
        return cls(d["point"], d["runs"], {k: ResponseCheck.from_dict(v) for k, v in d["responses"].items()},
                   d.get("scenario_spread"), limits=d.get("limits"))

    def summary(self) -> str:
        """One line per response: observed mean, prediction, interval and verdict."""
        lines = []
        for name, r in self.responses.items():
            if r.observed_mean is None:
                lines.append(f"{name}: FAIL (no ok confirmation run)")
                continue
            u = self.units.get(name)
            lines.append(f"{name}: observed mean {human(r.observed_mean, u, 6)} over {r.n} run(s); predicted "
                         f"{human(r.predicted, u, 6)}, 95% PI for the mean [{human(r.pi[0], u, 6)}, "
                         f"{human(r.pi[1], u, 6)}]: {r.verdict}")
        return "\n".join(lines)


def confirm_runs(spec, seeded, point: dict, runs: int, first: int) -> list[dict]:
    """The run rows of ``runs`` confirmation replicates at ``point`` (each over every scenario), ids from ``first``;
    ``seeded`` gives a run's params its seed (:meth:`rsm_tune.runtime.Runtime.seeded`)."""
    rows = []
    for rep in range(1, runs + 1):
        for sc in spec.scenarios or [{"name": ""}]:
            row = {"run_id": first + len(rows), "std_order": 0, "run_order": first + len(rows),
                   "point_type": "confirm", "replicate": rep, "scenario": sc["name"],
                   "params": seeded(target_params(spec.fixed, sc, point), ("confirm", rep, sc["name"]))}
            for f in spec.factors:
                row[f.name] = point[f.name]
                row[f"{f.name}_coded"] = float(f.code(point[f.name]))
            rows.append(row)
    return rows


def _stored_runs(spec, seeded, store, point: dict, runs: int) -> list[dict]:
    """The confirmation runs at ``point``: the stored ones when they were made there, else new ones."""
    meta = store.get_meta("confirm")
    same = meta and meta.get("runs") == runs and same_point(meta["point"], point, spec.factors)
    first = meta["run_ids"][0] if same else store.next_run_id()
    rows = confirm_runs(spec, seeded, point, runs, first)
    ids = [r["run_id"] for r in rows]
    if not same:
        store.add_runs(pd.DataFrame(rows), spec.factor_names, kind="confirm", base=spec.folder)
        store.set_meta("confirm", {"point": point, "runs": runs, "run_ids": ids})
    return rows


def check_response(model, x: np.ndarray, values: np.ndarray, runs: int, goal: str | None = None) -> ResponseCheck:
    """The mean of ``values`` (one per ok replicate) against ``model``'s PI at point ``x`` (actual units);
    ``goal`` (minimize, maximize, ...) says which side of the interval is better."""
    n = len(values)
    if not n:
        return ResponseCheck(0, runs)
    deterministic = n > 1 and float(np.ptp(values)) <= 1e-12 * max(1.0, float(np.abs(values).max()))
    # runs that repeat exactly carry the model's error once, not n times: interval for one observation
    p = model.predict(x, m=1 if deterministic or n == 1 else n)
    lo, hi = float(p.pi[0, 0]), float(p.pi[0, 1])
    mean = float(values.mean())
    tol = 1e-9 * (1.0 + abs(float(p.mean[0])))  # a model that is exact has a PI of rounding width
    passed = bool(lo - tol <= mean <= hi + tol)
    return ResponseCheck(n, int(runs - n), mean, float(p.mean[0]), (lo, hi), passed,
                         deterministic, float(values.std(ddof=1)) if n > 1 else None,
                         _verdict(passed, mean, (lo, hi), goal))


def _scenario_spread(ok: pd.DataFrame, names, scenarios: list) -> dict:
    spread = {}
    order = [sc["name"] for sc in scenarios]
    for name in names:
        if name not in ok:
            continue
        per = ok.groupby("scenario")[name].mean().reindex(order).dropna()
        spread[name] = {"per_scenario": {str(k): float(v) for k, v in per.items()}, "mean": float(per.mean()),
                        "sd": float(per.std(ddof=1)), "min": float(per.min()), "max": float(per.max())}
    return spread


def _per_replicate(ok: pd.DataFrame, name: str, spreads: dict) -> np.ndarray:
    """A response's value per confirmation replicate: its mean over the scenarios, or for a spread response the
    SD (``ddof=1``) of its response across them (NaN-free; empty when no run is ok)."""
    source = spreads.get(name)
    col = source or name
    if col not in ok or ok.empty:
        return np.array([])
    per = ok.groupby("replicate")[col]
    values = (per.std() if source else per.mean()).to_numpy(dtype=float)
    return values[np.isfinite(values)]


def confirm(spec, seeded, store, fits, point: dict, runs: int, executor, quiet: bool = True,
            goals: dict | None = None, limits: dict | None = None) -> Confirmation:
    """Run the target ``runs`` times at ``point`` (actual units) and test each response.

    ``spec`` is the campaign's :class:`rsm_tune.frozen.FrozenSpec`, ``seeded`` gives a run's params its seed
    (:meth:`rsm_tune.runtime.Runtime.seeded`).  ``executor`` is an :class:`rsm_tune.executors.ExecutorSettings`;
    ``goals`` maps a response to its goal kind, for the verdicts' words (default: the campaign's responses'
    goals).  The runs are stored as ``confirm`` runs; a
    repeated call at the same point re-runs only the ones that are not ``ok``.  ``limits`` (response ->
    ``(lower, upper)``) adds on how many training flights each held, the flight's mean over the runs (a
    flight without an ok run breaks it).  A POE response has no value per run and is not checked.
    """
    meta = store.get_meta("confirm")
    if meta and same_point(meta.get("point"), point, spec.factors):
        point = dict(meta["point"])  # the runs made at it stand for this optimum, within POINT_TOL
    rows = _stored_runs(spec, seeded, store, point, runs)
    ids = [r["run_id"] for r in rows]
    params = {r["run_id"]: r["params"] for r in rows}  # resolved paths (the store keeps them relative)
    todo = store.pending_runs(params, "confirm")
    run_pending(store, todo, spec.spec.target, str(spec.folder), spec.recorded_names, executor,
                spec.spec.timeout_s, spec.spec.retries, quiet=quiet, desc="confirm")
    frame = relative_frame(spec, seeded, store, "confirm")
    ok = frame[frame.run_id.isin(ids) & (frame.status == RunStatus.OK)]
    x = np.array([[point[f.name] for f in spec.factors]])
    goals = goals if goals is not None else {r.name: r.goal for r in spec.responses}
    checks = {name: check_response(m, x, _per_replicate(ok, name, spec.spreads), runs, goals.get(name))
              for name, m in fits.items() if name not in spec.poes}
    spread = _scenario_spread(ok, fits, spec.scenarios) if ok["scenario"].nunique() > 1 else None
    return Confirmation(point, runs, checks, spread, spec.response_units,
                        _flight_limits(ok, limits, spec) if limits else None)


def _flight_limits(ok: pd.DataFrame, limits: dict, spec) -> dict:
    """Response -> ``{held, of, text}``: on how many training flights its confirmation mean kept its limits."""
    order = [sc["name"] for sc in spec.scenarios] or [""]
    out = {}
    for r, (lo, hi) in limits.items():
        per = (ok.groupby("scenario")[r].mean() if r in ok else pd.Series(dtype=float)).reindex(order)
        held = count_held(per.to_numpy(dtype=float), lo, hi)
        words = " and ".join(([f">= {lo:g}"] if lo is not None else []) + ([f"<= {hi:g}"] if hi is not None else []))
        out[r] = {**held.to_dict(), "text": f"{r} {words} on {held.summary()} training flights (confirmation runs)"}
    return out
