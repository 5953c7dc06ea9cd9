"""The problem every tuner solves, and what a tuner returns.

A :class:`Problem` is a campaign seen as a black box: its factors span the box
``[low, high]``, one *evaluation* runs one parameter set on every training
scenario (the campaign's scenarios, or its fixed values alone), and the value
of an evaluation is the overall desirability (:mod:`rsm_tune.goals`) of its
responses averaged over those scenarios, with the campaign's goals and limits
(missing limits are filled once, from the observed range of the campaign's own
design: the limits its RSM optimisation uses).  A training flight that fails
makes the evaluation's D zero.  Evaluations run through the runner and the
store, keyed by method, seed, evaluation index, parameters and scenario, so
that a comparison that is run again reuses every evaluation already stored.
A random target's run (see :mod:`rsm_tune.targets`) gets the seed
:func:`rsm_tune.targets.run_seed` of the campaign's design seed and the
identity ``("tune", method, seed, index, scenario)`` (:func:`evaluation_params`),
which enters its parameters and so its key: a re-run gets the same seed.

A tuner is a module with ``tune(problem, budget, seed) -> Tuned`` (see
:class:`Tuner`): the method's chosen point and how many evaluations it used.
"""
from __future__ import annotations

from dataclasses import dataclass, field, replace
from typing import Protocol

import numpy as np
import pandas as pd

from ..contracts import RunStatus
from ..goals import Goal, beyond, desirability, overall
from ..paths import digest, fingerprint
from ..records import Record
from ..reference import REFERENCE, flight_values, reference_runs, reference_values, suite_means
from ..runner import run_pending
from ..store import first_error  # noqa: F401 - re-exported by the package
from ..targets import target_params


def evaluation_params(campaign, seeded, scenario: dict, point: dict, method: str, seed: int, index: int) -> dict:
    """The parameters of one training run of an evaluation.

    Parameters
    ----------
    campaign : FrozenSpec
        The campaign's parts (:class:`rsm_tune.frozen.FrozenSpec`).
    seeded : callable
        A run's params with its seed (:meth:`rsm_tune.runtime.Runtime.seeded`).
    scenario : dict
        A training scenario (``{"name": ""}`` for a campaign without scenarios).
    point : dict
        The factor values (actual units).
    method, seed, index
        The evaluation's method, tuner seed and index.

    Returns
    -------
    dict
        :func:`rsm_tune.targets.target_params`, with the run's seed where the target is random
        (``seeded``, identity ``("tune", method, seed, index, scenario name)``).
    """
    params = target_params(campaign.fixed, scenario, point)
    return seeded(params, ("tune", method, seed, index, scenario["name"]))


@dataclass(frozen=True)
class Evaluation(Record):
    """One evaluation: the point (actual units), its responses averaged over the training scenarios, and D."""

    point: dict
    means: dict
    desirability: float
    failed: int = 0
    #: response -> its value on each training flight (NaN where the run failed), for a model of the flights
    flights: dict = field(default_factory=dict, repr=False, compare=False)


@dataclass(frozen=True)
class Tuned(Record):
    """A tuner's answer: its chosen ``point`` (actual units; ``{}`` for the target's defaults), the
    evaluations it used (``calls``), the D observed at the point, and its history."""

    point: dict
    calls: int
    training_desirability: float | None
    history: tuple = field(default=(), repr=False)
    note: str = ""
    failed: bool = False
    #: a gain schedule (:meth:`rsm_tune.schedule.Schedule.to_dict`): each held-out flight flies the gains its
    #: features look up in it, not ``point``
    schedule: dict | None = None


class Tuner(Protocol):
    """``tune(problem, budget, seed) -> Tuned``: at most ``budget`` evaluations, every random choice
    from ``seed``."""

    def __call__(self, problem: "Problem", budget: int, seed: int) -> Tuned: ...


class Problem:
    """A campaign as a black box for tuners (see the module docstring).

    Parameters
    ----------
    campaign : FrozenSpec
        The campaign's parts (:class:`rsm_tune.frozen.FrozenSpec`).
    store : Store
        Where the evaluations' runs are kept (kind ``tune``).
    executor : ExecutorSettings
    goals : list of Goal
        With every limit set.
    quiet : bool
        No progress bars.
    seeded, flight_features : callable
        A run's params with its seed, and the training flights' features
        (:meth:`rsm_tune.runtime.Runtime.seeded`, :meth:`~rsm_tune.runtime.Runtime.flight_features`).
    """

    def __init__(self, campaign, store, executor, goals: list[Goal], quiet: bool = True, seeded=None,
                 flight_features=None):
        self.campaign, self.store, self.executor, self.quiet = campaign, store, executor, quiet
        self.seeded, self.flight_features = seeded, flight_features
        self.goals = [g for g in goals if g.goal != "none"]
        self.factors = campaign.factors
        self.scenarios = campaign.scenarios or [{"name": ""}]
        self._ran: set[int] = set()  # the run ids made by this problem's calls
        self._used: set[int] = set()  # every run id its calls asked for
        self.runs: dict[str, dict[int, None]] = {}  # method -> the run ids of its evaluations (an ordered set)
        self._reference: dict[str, dict] = {}  # scenario name -> the reference's values (ratios divide by them)

    @property
    def executed(self) -> int:
        """How many distinct runs the calls made."""
        return len(self._ran)

    @property
    def reused(self) -> int:
        """How many distinct runs the calls found stored (a run asked for twice counts once), so that a
        re-run's reused runs are the first run's executed and reused ones."""
        return len(self._used - self._ran)

    @property
    def names(self) -> list[str]:
        return [f.name for f in self.factors]

    @property
    def low(self) -> np.ndarray:
        return np.array([f.low for f in self.factors], dtype=float)

    @property
    def high(self) -> np.ndarray:
        return np.array([f.high for f in self.factors], dtype=float)

    def point(self, x) -> dict:
        """A point (actual units) from a vector in factor order."""
        return {n: float(v) for n, v in zip(self.names, x)}

    def value(self, means: dict, tie: bool = False, goals: list[Goal] | None = None) -> float:
        """D of response means (a response that is missing gives 0) under ``goals`` (default the problem's);
        with ``tie``, plus the tie-break.  NaN while a goal's limits are not yet filled."""
        goals = self.goals if goals is None else goals
        if any(g.lower is None or g.upper is None for g in goals):
            return float("nan")
        if any(g.response not in means or not np.isfinite(means[g.response]) for g in goals):
            return 0.0
        preds = {g.response: np.array([means[g.response]]) for g in goals}
        D = float(overall(goals, {g.response: desirability(g, preds[g.response]) for g in goals})[0])
        return D + (1e-3 * float(beyond(goals, preds)[0]) if tie and D > 0 else 0.0)

    def evaluate_many(self, points: list[dict], method: str, seed: int, first: int = 0) -> list[Evaluation]:
        """Evaluate several points at once (evaluation indices ``first``, ``first + 1``, ...)."""
        rows = [self._row(point, sc, method, seed, first + i) for i, point in enumerate(points)
                for sc in self.scenarios]
        ids, outcomes = self.run_keyed(pd.DataFrame(rows), "tune", f"{method} {seed}")
        self.runs.setdefault(method, {}).update(dict.fromkeys(ids))
        per = len(self.scenarios)
        return [self._evaluation(p, [outcomes[r] for r in ids[i * per:(i + 1) * per]]) for i, p in enumerate(points)]

    def _row(self, point: dict, sc: dict, method: str, seed: int, index: int) -> dict:
        """The run table row of evaluation ``index``'s run on training scenario ``sc`` (keyed by method, seed,
        index, parameters and scenario: a run asked for again, alone or in a whole evaluation, is reused)."""
        params = evaluation_params(self.campaign, self.seeded, sc, point, method, seed, index)
        key = digest({"method": method, "seed": seed, "index": index,
                      "params": fingerprint(params, self.campaign.folder), "scenario": sc["name"]})
        return {"run_id": 0, "std_order": 0, "run_order": 0, "point_type": method, "arm": method,
                "replicate": index + 1, "scenario": sc["name"], "params": params, "key": key}

    def evaluate_flight(self, point: dict, scenario: dict, method: str, seed: int, index: int) -> Evaluation:
        """Evaluation ``index``'s run on one training ``scenario`` alone (for tuners whose trials are one flight,
        such as SMAC's instances): ``means`` are that flight's values, ``desirability`` its D under the per-run
        goals (a spread response has no value on one flight) with the tie-break, 0 when it failed."""
        ids, outcomes = self.run_keyed(pd.DataFrame([self._row(point, scenario, method, seed, index)]), "tune",
                                       f"{method} {seed}")
        self.runs.setdefault(method, {}).update(dict.fromkeys(ids))
        status, _ = outcomes[ids[0]]
        values = self.flight_values([outcomes[ids[0]]], [scenario])
        means = {r: float(v[0]) for r, v in values.items() if np.isfinite(v[0])}
        per_run = [g for g in self.goals if g.response not in self.campaign.spreads]
        failed = int(status != RunStatus.OK)
        return Evaluation(point, means, 0.0 if failed else self.value(means, tie=True, goals=per_run), failed)

    def run_keyed(self, table: pd.DataFrame, kind: str, desc: str) -> tuple[list[int], dict]:
        """Store ``table``'s runs (each with a ``key``) as ``kind``, make those not yet made (a failure is
        final), and return their run ids in ``table``'s order with ``run_id -> (status, responses)``."""
        c = self.campaign
        ids = self.store.ensure_keyed(table, kind, c.folder)
        pending = self.store.pending_runs(dict(zip(ids, table["params"])), kind, failed=False)
        run_pending(self.store, pending, c.spec.target, str(c.folder), c.recorded_names, self.executor,
                    c.spec.timeout_s, c.spec.retries, quiet=self.quiet, desc=desc)
        self._ran.update(int(r["run_id"]) for r in pending)
        self._used.update(int(i) for i in ids)
        return ids, self.store.outcomes(ids)

    def reference(self, scenarios: list[dict]) -> dict[str, dict]:
        """The reference's values on ``scenarios`` (:func:`rsm_tune.reference.reference_values`), its runs made
        once (kind ``reference``); ``{}`` without a reference."""
        c = self.campaign
        todo = [sc for sc in scenarios if sc["name"] not in self._reference]
        if c.reference is not None and todo:
            self.run_keyed(reference_runs(c, self.seeded, todo), REFERENCE, REFERENCE)
            self._reference.update(reference_values(c, self.seeded, self.store, todo))
        return {sc["name"]: self._reference.get(sc["name"], {}) for sc in scenarios}

    def flight_values(self, outcomes: list, scenarios: list[dict]) -> dict[str, np.ndarray]:
        """Each per-run response's value (ratios included) per flight of ``scenarios`` from run ``outcomes``."""
        return flight_values(self.campaign, outcomes, scenarios, self.reference(scenarios))

    def score(self, e: Evaluation) -> float:
        """What a tuner maximises: the evaluation's D with the tie-break, 0 when a training flight failed."""
        return self.value(e.means, tie=True) if not e.failed else 0.0

    def evaluate(self, point: dict, method: str, seed: int, index: int) -> Evaluation:
        """Evaluate one point (evaluation ``index`` of this method and seed)."""
        return self.evaluate_many([point], method, seed, index)[0]

    def all_failed(self, evals: list[Evaluation]) -> bool:
        """Whether every training run of every one of ``evals`` failed (nothing to choose a point from)."""
        return bool(evals) and all(e.failed == len(self.scenarios) for e in evals)

    def failed_answer(self, evals: list[Evaluation], calls: int | None = None) -> Tuned:
        """The answer of a method whose every evaluation failed (see :meth:`all_failed`): no point, no D;
        ``calls`` the budget it used (default: one an evaluation)."""
        return Tuned({}, len(evals) if calls is None else calls, None, tuple(evals), note="every evaluation failed",
                     failed=True)

    def _evaluation(self, point: dict, outcomes: list) -> Evaluation:
        failed = sum(status != RunStatus.OK for status, _ in outcomes)
        values = self.flight_values(outcomes, self.scenarios)
        means = suite_means(self.campaign, values)
        return Evaluation(point, means, 0.0 if failed else self.value(means), failed, values)

    def evaluate_flights(self, points: list[dict], method: str, seed: int, index: int) -> Evaluation:
        """Evaluation ``index``: training flight ``j`` at ``points[j]`` (a schedule's gains for each flight),
        its means and D as for one point on every flight."""
        rows = [self._row(p, sc, method, seed, index) for p, sc in zip(points, self.scenarios)]
        ids, outcomes = self.run_keyed(pd.DataFrame(rows), "tune", f"{method} {seed}")
        self.runs.setdefault(method, {}).update(dict.fromkeys(ids))
        return self._evaluation({}, [outcomes[r] for r in ids])


def filled_goals(goals: list[Goal], observed: dict) -> list[Goal]:
    """Goals with each missing limit filled from ``observed`` (response -> values): its min and max."""
    out = []
    for g in goals:
        vals = np.asarray(observed.get(g.response, []), dtype=float)
        vals = vals[np.isfinite(vals)]
        lo = g.lower if g.lower is not None else (float(vals.min()) if len(vals) else None)
        hi = g.upper if g.upper is not None else (float(vals.max()) if len(vals) else None)
        if lo is not None and hi is not None and lo == hi:
            hi = lo + 1e-12
        out.append(replace(g, lower=lo, upper=hi))
    return out
