"""The tuner comparison's result and its judgement: tuners.json is :class:`TunerResult`'s ``to_dict()``.

Each method's entry (:func:`method_entry`, a :class:`MethodEntry`): its answers per seed, their held-out values
and summaries; the judgement (:func:`judge`): paired tests between the methods over the held-out flights (each
method's per-flight D averaged over its seeds, ``scipy.stats.ttest_rel`` and ``wilcoxon`` with the difference's
95 % CI, effect size and power, :func:`rsm_tune.pairedtests.paired_test`; a :class:`MethodTest` each) and the
winner, the method with the highest held-out desirability (:class:`TunerVerdict`).  A method every run of which
failed is left out of both; with fewer than two methods left, nothing is compared.
:mod:`rsm_tune.tuning` runs the comparison.
"""
from __future__ import annotations

from dataclasses import dataclass, replace
from itertools import combinations

import numpy as np

from .flightlimits import campaign_limits, count_held
from .pairedtests import PairedTest, paired_test
from .records import Shaped
from .store import AllFailed
from .summary import human, number, scenario_words, table
from .tuned import tuned_params


@dataclass(frozen=True, eq=False)
class TunerVerdict(Shaped):
    """The tuner comparison's verdict (tuners.json's ``verdict``): the winning ``method`` and its
    ``heldout_desirability`` (None when nothing was compared), ``compared``; with a runner-up, ``runner_up``,
    ``by`` (the difference in held-out D) and ``significant`` (both paired tests below 0.05; these three are in
    the JSON only then); ``statement`` all of it in words."""

    method: str | None
    heldout_desirability: float | None
    compared: bool
    statement: str
    runner_up: str | None = None
    by: float | None = None
    significant: bool | None = None

    @classmethod
    def from_dict(cls, data: dict) -> "TunerVerdict":
        return cls(data.get("method"), data.get("heldout_desirability"), data.get("compared", True),
                   data["statement"], data.get("runner_up"), data.get("by"), data.get("significant"))

    def to_dict(self) -> dict:
        out = {"method": self.method, "heldout_desirability": self.heldout_desirability, "compared": self.compared}
        if self.runner_up is not None:
            out.update(runner_up=self.runner_up, by=self.by, significant=self.significant)
        out["statement"] = self.statement
        return out

    def summary(self) -> str:
        return self.statement


@dataclass(frozen=True, eq=False)
class MethodEntry(Shaped):
    """One method's entry of tuners.json (:func:`method_entry`): its JSON holds these keys in this order, the
    optional ones only where they apply (not None here).

    Attributes
    ----------
    seeds, calls : list of int
        The seeds and each seed's evaluations.
    points : list of dict or None
        Each seed's answer (the parameters set; ``{}`` the target's defaults, None a failed answer).
    training_desirability : list of float or None
    heldout : dict
        Response (and ``desirability``) -> per seed, per held-out flight, the value (None where it failed).
    note : str or None
        The tuner's note on its answers.
    stats : dict
        tuners.json's ``summary``: key (``training_desirability``, ``calls``, each response, ``desirability``
        and each spread response) -> ``{mean, sd, n}`` over the seeds.
    limits : dict, optional
        Response -> per seed, on how many held-out flights its limit held (with limits only).
    failed : AllFailed, optional
        :class:`~rsm_tune.store.AllFailed` (its ``stage`` named) when every training or held-out run failed.
    schedule, heldout_points : list, optional
        A scheduling tuner's gain schedule per seed, and the gains each seed flew on each held-out flight.
    """

    seeds: list
    calls: list
    points: list
    training_desirability: list
    heldout: dict
    note: str | None
    stats: dict
    limits: dict | None = None
    failed: AllFailed | None = None
    schedule: list | None = None
    heldout_points: list | None = None

    #: the keys of the JSON entry, in its order (``summary`` is :attr:`stats`)
    KEYS = ("seeds", "calls", "points", "training_desirability", "heldout", "note", "summary", "limits", "failed",
            "schedule", "heldout_points")

    def __post_init__(self):
        if isinstance(self.failed, dict):  # a file's entry, or a caller's mapping: the typed failure
            object.__setattr__(self, "failed", AllFailed.from_dict(self.failed))

    @classmethod
    def from_dict(cls, data: dict) -> "MethodEntry":
        """The entry of a tuners.json method's mapping (its :meth:`to_dict`)."""
        return cls(**{("stats" if k == "summary" else k): data.get(k) for k in cls.KEYS})

    def to_dict(self) -> dict:
        values = {k: getattr(self, "stats" if k == "summary" else k) for k in self.KEYS}
        if self.failed is not None:
            values["failed"] = self.failed.to_dict()
        return {k: v for k, v in values.items() if v is not None or k == "note"}

    def summary(self) -> str:
        """``held-out D 0.712 ± 0.031 over 3 seeds`` (or the failure, when every run failed)."""
        if self.failed is not None:
            return self.failed.text
        d = self.stats["desirability"]
        sd = "" if d["sd"] is None else f" ± {number(d['sd'], '.2g')}"
        return f"held-out D {number(d['mean'], '.3f')}{sd} over {d['n']} seed(s)"


@dataclass(frozen=True, eq=False)
class MethodTest(Shaped):
    """A paired test between two methods over the held-out flights: tuners.json's ``tests`` hold
    ``{"a", "b", **test.to_dict()}`` (:class:`rsm_tune.pairedtests.PairedTest`'s keys after ``a`` and ``b``).

    Attributes
    ----------
    a, b : str
        The methods; differences are ``a - b``.
    test : PairedTest
    """

    a: str
    b: str
    test: PairedTest

    @classmethod
    def from_dict(cls, data: dict) -> "MethodTest":
        return cls(data["a"], data["b"], PairedTest.from_dict(data))

    def to_dict(self) -> dict:
        return {"a": self.a, "b": self.b, **self.test.to_dict()}

    def summary(self) -> str:
        return f"{self.a} vs {self.b}: {self.test.summary()}"


@dataclass(frozen=True, eq=False)
class TunerResult(Shaped):
    """A tuner comparison: tuners.json is its :meth:`to_dict`, these keys in this order.

    name, campaign, budget, workshop, seeds
        The tuners file's name, its campaign file and workshop (relative to the tuners file; the workshop
        None for a target without one), the budget of evaluations and the seeds.
    responses : list of str
    units : dict
        Response -> its units.
    limits : dict
        Response -> ``[lower, upper]`` of its goal (filled from the design where the campaign gave none).
    goals : dict
        Response -> its goal (``Goal.to_dict()``).
    heldout_scenarios : list of dict
    methods : dict
        Method -> its :class:`MethodEntry` (:func:`method_entry`): ``seeds``, ``calls``, ``points``,
        ``training_desirability``, ``heldout`` (key -> per seed, per flight), ``note``, ``summary`` (key ->
        ``{mean, sd, n}`` over the seeds), and where they apply ``limits``, ``failed``, ``schedule`` and
        ``heldout_points``.
    tests : list of MethodTest
        ``{"a", "b", **paired_test}`` in the JSON, for each pair of methods with successful runs.
    verdict : TunerVerdict
    """

    name: str
    campaign: str
    budget: int
    workshop: str | None
    seeds: list
    responses: list
    units: dict
    limits: dict
    goals: dict
    heldout_scenarios: list
    methods: dict
    tests: list
    verdict: TunerVerdict

    KEYS = ("name", "campaign", "budget", "workshop", "seeds", "responses", "units", "limits", "goals",
            "heldout_scenarios", "methods", "tests")

    @classmethod
    def from_dict(cls, data: dict) -> "TunerResult":
        """The result of tuners.json's content (its :meth:`to_dict`)."""
        typed = {"methods": {m: MethodEntry.from_dict(e) for m, e in data["methods"].items()},
                 "tests": [MethodTest.from_dict(t) for t in data["tests"]]}
        return cls(**{k: typed.get(k, data[k]) for k in cls.KEYS}, verdict=TunerVerdict.from_dict(data["verdict"]))

    def to_dict(self) -> dict:
        typed = {"methods": {m: e.to_dict() for m, e in self.methods.items()},
                 "tests": [t.to_dict() for t in self.tests]}
        return {**{k: typed.get(k, getattr(self, k)) for k in self.KEYS}, "verdict": self.verdict.to_dict()}

    def summary(self) -> str:
        """A text table of the methods, then the verdict."""
        return tuners_summary(self)


def _lists(a: np.ndarray) -> list:
    return [None if not np.isfinite(x) else float(x) for x in a]


def _sd(v: np.ndarray) -> float | None:
    """The SD (``ddof=1``) of the finite values (a spread response's held-out value), None for fewer than two."""
    ok = v[np.isfinite(v)]
    return float(ok.std(ddof=1)) if len(ok) > 1 else None


def _spread(values: list[float]) -> dict:
    v = np.array([x for x in values if x is not None and np.isfinite(x)], dtype=float)
    return {"mean": float(v.mean()) if len(v) else None, "sd": float(v.std(ddof=1)) if len(v) > 1 else None,
            "n": int(len(v))}


def method_entry(c, answers, heldout: list[dict], names, failed: dict | None = None) -> MethodEntry:
    """tuners.json's entry of one method.

    Parameters
    ----------
    c : FrozenSpec
        The campaign's parts (its per-run responses, spreads and limits).
    answers : list of (int, Tuned)
        Each seed and the tuner's answer for it.
    heldout : list of dict
        Per seed, key (each per-run response and ``desirability``) -> its values on the held-out flights.
    names : list of str
        The target's parameter names (for the points' parameters, :func:`rsm_tune.tuned.tuned_params`).
    failed : AllFailed or dict, optional
        ``{"runs", "stage", "error", "text"}`` (see :func:`rsm_tune.tuning._failure`): the entry then has no
        desirability.

    Returns
    -------
    MethodEntry
    """
    keys = list(c.per_run_names) + ["desirability"]
    training = [t.training_desirability for _, t in answers]
    calls = [t.calls for _, t in answers]
    stats = {"training_desirability": _spread(training), "calls": _spread(calls),
             **{k: _spread([float(np.nanmean(h[k])) if np.isfinite(h[k]).any() else None for h in heldout])
                for k in keys},
             **{k: _spread([_sd(h[src]) for h in heldout]) for k, src in c.spreads.items()}}
    limits = campaign_limits(c)
    held = None
    if limits:  # on how many held-out flights each limit held, per seed (issue 36)
        held = {r: [count_held(h[r], lo, hi).to_dict() for h in heldout] for r, (lo, hi) in limits.items()
                if all(r in h for h in heldout)}
    if failed:
        for k in ("training_desirability", "desirability"):
            stats[k] = _spread([])
    return MethodEntry(
        seeds=[s for s, _ in answers], calls=calls,
        points=[None if t.failed else tuned_params(c, t.point, names) if t.point else {} for _, t in answers],
        training_desirability=training, heldout={k: [_lists(h[k]) for h in heldout] for k in keys},
        note=answers[0][1].note, stats=stats, limits=held,
        failed=failed or None)


def judge(every: dict, n_flights: int, w: dict) -> tuple[list, TunerVerdict]:
    """Paired tests between the methods with successful runs over the flights, and the winner.

    Parameters
    ----------
    every : dict
        Method -> its :class:`MethodEntry`.
    n_flights : int
        The held-out flights.
    w : dict
        The target's words for its scenarios (:func:`rsm_tune.summary.scenario_words`).

    Returns
    -------
    tests : list of MethodTest
        Each pair of methods with successful runs, per-flight D averaged over the seeds.
    verdict : TunerVerdict
        ``compared`` false when a method failed and fewer than two are left.
    """
    methods = {m: e for m, e in every.items() if e.failed is None}
    failed = [m for m in every if m not in methods]
    if failed and len(methods) < 2:
        return [], TunerVerdict(**_nothing_compared(every, methods, failed))
    per_flight = {m: _flight_means(e.heldout["desirability"]) for m, e in methods.items()}
    tests = [MethodTest(a, b, paired_test(per_flight[a], per_flight[b], w["flight"]))
             for a, b in combinations(methods, 2)]
    d = {m: methods[m].stats["desirability"]["mean"] or 0.0 for m in methods}
    ranked = sorted(methods, key=lambda m: -d[m])
    win = ranked[0]
    verdict = {"method": win, "heldout_desirability": d[win], "compared": True}
    if len(ranked) > 1:
        second = ranked[1]
        pair = next(x for x in tests if {x.a, x.b} == {win, second})
        t = pair.test if pair.a == win else flipped(pair.test)  # the statement says win - second
        sig = t.significant
        tested = t.note or (f"paired over {t.n} {w['flights']}: t-test p = {t.p_t:.3g}, Wilcoxon p = "
                            f"{t.p_wilcoxon:.3g}; {effect_words(t, w['flights'])}")
        verdict.update({"runner_up": second, "by": d[win] - d[second], "significant": sig, "statement": (
            f"{win} wins: held-out desirability {d[win]:.3f} against {d[second]:.3f} for {second} "
            f"(+{d[win] - d[second]:.3f}; {tested}; "
            f"{'significant' if sig else 'not significant'} at 0.05) over {n_flights} held-out {w['flights']}.")})
    else:
        verdict["statement"] = f"{win}: held-out desirability {d[win]:.3f} (the only method)."
    if failed:
        verdict["statement"] += f" Left out, every run failed: {_failed_list(every, failed)}."
    return tests, TunerVerdict(**verdict)


def flipped(t: PairedTest) -> PairedTest:
    """The paired test ``t`` of a - b read as b - a: the difference, t, the interval and the effect size change
    sign (the interval's ends trade places); the p-values, Wilcoxon's statistic and the power stay."""
    e = t.effect
    ci = None if e.ci95 is None else (-e.ci95[1], -e.ci95[0])
    return replace(t, mean_diff=_neg(t.mean_diff), t=_neg(t.t),
                   effect=replace(e, ci95=ci, effect_size=_neg(e.effect_size)))


def _neg(v):
    return None if v is None else -v


def _flight_means(seeds: list[list]) -> np.ndarray:
    """Per flight, the mean D over the seeds whose run on it succeeded (NaN where none did: no D, not 0)."""
    d = np.array([[np.nan if x is None else x for x in seed] for seed in seeds], dtype=float)
    n = np.isfinite(d).sum(axis=0)
    return np.where(n > 0, np.nansum(d, axis=0) / np.maximum(n, 1), np.nan)


def effect_words(t: PairedTest, flights: str = "flights") -> str:
    """A paired test's difference (a - b, or tuned - other) with its 95 % CI, effect size and power, in words:
    ``difference +0.012, 95 % CI -0.010 to +0.034, effect size d_z 0.12, power 0.10; 80 % power needs 540 flights``
    (no brackets: the statement goes into Markdown as it is)."""
    e = t.effect
    if e.ci95 is None or e.effect_size is None:
        return f"difference {t.mean_diff:+.3g}" if t.mean_diff is not None else "no difference"
    lo, hi = e.ci95
    need = (f"80 % power needs {e.n_needed:,} {flights}" if e.n_needed is not None
            else "80 % power needs more than a million")
    return (f"difference {t.mean_diff:+.3g}, 95 % CI {lo:+.3g} to {hi:+.3g}, effect size d_z "
            f"{e.effect_size:.2f}, power {e.power:.2f}; {need}")


def _failed_list(every: dict, failed: list[str]) -> str:
    """The failed methods with their counts, then the first error (of the first method that has one)."""
    fs = [every[m].failed for m in failed]
    errors = [f.error for f in fs if f.error]
    return ", ".join(f"{m} ({f.runs} of {f.runs} {f.stage} runs)" for m, f in zip(failed, fs)) + (
        f"; the first error: {errors[0]}" if errors else "")


def _nothing_compared(every: dict, methods: dict, failed: list[str]) -> dict:
    """The verdict when a method failed and fewer than two methods have successful runs."""
    left = "no method has a successful run"
    for m, e in methods.items():  # at most one
        left = f"{m} alone has successful runs, held-out desirability {e.stats['desirability']['mean'] or 0.0:.3f}"
    return {"method": None, "heldout_desirability": None, "compared": False,
            "statement": f"Nothing could be compared: {left}. Left out, every run failed: "
                         f"{_failed_list(every, failed)}."}


def tuners_summary(result) -> str:
    """A text table of the methods, then the verdict, of a :class:`TunerResult` (or tuners.json's mapping)."""
    if isinstance(result, dict):
        result = TunerResult.from_dict(result)
    units = result.units or {}

    def ms(s, k, spec=".4g"):
        v = s[k]
        if k in units:  # a response: seconds below one in ms
            return "" if v["mean"] is None else human(v["mean"], units[k], 4, suffix=False) + (
                f" ± {human(v['sd'], units[k], 2, suffix=False)}" if v["sd"] is not None else "")
        return "" if v["mean"] is None else number(v["mean"], spec) + (
            f" ± {number(v['sd'], '.2g')}" if v["sd"] is not None else "")

    rows = []
    for m, e in result.methods.items():
        s = e.stats
        held = [ms(s, "desirability", ".3f")] + [ms(s, r) for r in result.responses]
        if e.failed is not None:
            held = [e.failed["text"]] + [""] * (len(held) - 1)
        rows.append([m, ms(s, "calls", ".3g"), ms(s, "training_desirability", ".3f")] + held + [len(e.seeds)])
    head = ["method", "calls", "training D", "held-out D"] + list(result.responses) + ["seeds"]
    flights = scenario_words({"workshop": result.workshop})["flights"]
    return "\n".join([f"{result.name}: budget {result.budget} evaluations, "
                      f"{len(result.heldout_scenarios)} held-out {flights}",
                      table(head, rows), "",
                      result.verdict.statement])

