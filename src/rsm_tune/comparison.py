"""The comparison's statistics: per metric and arm, the tests, and a verdict per metric.

Per metric (the paper's Tables 7 and 8): mean, standard deviation, n and
success rate per arm; a one-way ANOVA over all of an arm's ok runs
(``scipy.stats.f_oneway``); Tukey HSD pairs (``statsmodels``
``pairwise_tukeyhsd``); and, with several scenarios, the blocked analysis
``metric ~ arm + scenario`` (statsmodels OLS, Type II ANOVA), the honest test for
deterministic planners whose runs vary only across scenarios.  Where there is
no variance within arms the tests are undefined: a note says so instead of
printing infinities.

:class:`ComparisonResult` is the comparison JSON (comparison.json) of ``rsm-tune compare``
(:mod:`rsm_tune.study` runs the study); :class:`MetricVerdict` is its verdict on one metric.
"""
from __future__ import annotations

from dataclasses import dataclass, fields

import numpy as np
import pandas as pd
import statsmodels.formula.api as smf
from scipy import stats
from statsmodels.stats.anova import anova_lm
from statsmodels.stats.multicomp import pairwise_tukeyhsd

from .contracts import RunStatus
from .records import Shaped
from .store import every_run_failed, failures
from .summary import human, note_numbers, table


@dataclass(frozen=True, eq=False)
class MetricVerdict(Shaped):
    """The comparison's verdict on one metric (comparison.json's ``verdicts`` entry, :func:`verdict`).

    ``best`` is the best arm (None when no arm has a successful run: then only ``best`` and ``statement``
    are in the JSON), ``value`` its mean, ``goal`` min, max or None (the lowest wins);
    ``runner_up``, ``margin`` (best - runner-up), ``margin_pct`` (of the runner-up), ``worst`` and
    ``worst_value`` with two arms or more (``worst`` only then in the JSON); ``test``, ``p`` and ``significant``
    (at 0.05) the test that decided it, None when untested; ``statement`` all of it in words.
    """

    statement: str
    best: str | None = None
    goal: str | None = None
    value: float | None = None
    runner_up: str | None = None
    margin: float | None = None
    margin_pct: float | None = None
    test: str | None = None
    p: float | None = None
    significant: bool | None = None
    worst: str | None = None
    worst_value: float | None = None

    @classmethod
    def from_dict(cls, data: dict) -> "MetricVerdict":
        return cls(**{f.name: data.get(f.name) for f in fields(cls)})

    def to_dict(self) -> dict:
        if self.best is None:
            return {"best": None, "statement": self.statement}
        out = {k: getattr(self, k) for k in ("goal", "best", "value", "runner_up", "margin", "margin_pct", "test",
                                             "p", "significant")}
        if self.runner_up is not None:
            out.update(worst=self.worst, worst_value=self.worst_value)
        out["statement"] = self.statement
        return out

    def summary(self) -> str:
        return self.statement


@dataclass(frozen=True, eq=False)
class ComparisonResult(Shaped):
    """A comparison's statistics: comparison.json is its :meth:`to_dict`, these keys in this order.

    arms : list of str
        The arms, in the file's order.
    scenarios : list of str
        The scenarios' names.
    metrics : dict
        Metric -> ``{"summary": {arm: {mean, std, n, success_rate}}, "anova": {f, p, note}, "blocked": {f, p,
        note} or None, "tukey": [{a, b, diff, ci, p_adj, reject}, ...]}`` (:func:`metric_stats`).
    verdicts : dict
        Metric -> its :class:`MetricVerdict`.
    failed : dict
        Arm -> :class:`~rsm_tune.store.AllFailed` for each arm whose every run failed (no mean, in no verdict).
    compared : bool
        False when fewer than two arms have a successful run.
    left_out : str or None
        The sentence on the failed arms and whether anything was compared (:func:`left_out`).
    """

    arms: list
    scenarios: list
    metrics: dict
    verdicts: dict
    failed: dict
    compared: bool
    left_out: str | None = None

    def __post_init__(self):
        object.__setattr__(self, "failed", failures(self.failed))  # each a typed failure, given so or not

    @classmethod
    def from_dict(cls, data: dict) -> "ComparisonResult":
        """The result of comparison.json's content (its :meth:`to_dict`)."""
        return cls(data["arms"], data["scenarios"], data["metrics"],
                   {m: MetricVerdict.from_dict(v) for m, v in data["verdicts"].items()}, data.get("failed") or {},
                   data.get("compared", True), data.get("left_out"))

    def to_dict(self) -> dict:
        return {"arms": self.arms, "scenarios": self.scenarios, "metrics": self.metrics,
                "verdicts": {m: v.to_dict() for m, v in self.verdicts.items()},
                "failed": {a: f.to_dict() for a, f in self.failed.items()},
                "compared": self.compared, "left_out": self.left_out}

    def summary(self) -> str:
        """Text tables: the verdicts, then each metric; notes said once, at the end."""
        return comparison_summary(self)


def comparison_stats(df: pd.DataFrame, arms: list[str], scenarios: list[str], metrics: list[str],
                     goals: dict) -> ComparisonResult:
    """The comparison of the runs ``df``: per-metric statistics and a verdict per metric (:func:`verdict`).

    Parameters
    ----------
    df : DataFrame
        The current runs (``arm``, ``scenario``, ``status`` and a column per metric).
    arms, scenarios : list of str
        The arms' and the scenarios' names.
    metrics : list of str
    goals : dict
        Metric -> ``min`` or ``max`` (a metric without one: the lowest wins).

    Returns
    -------
    ComparisonResult
        An arm whose every run failed is in ``failed``: it has no mean and is in no verdict; ``compared`` is
        false when fewer than two arms have a successful run; ``left_out`` says both (:func:`left_out`).
    """
    stats_ = {m: metric_stats(df, m, arms) for m in metrics}
    failed = failed_arms(df, arms)
    compared = len(arms) - len(failed) >= 2
    return ComparisonResult(list(arms), list(scenarios), stats_,
                            {m: verdict(m, r, goals.get(m)) for m, r in stats_.items()}, failed, compared,
                            left_out(arms, failed, compared))


def left_out(arms: list[str], failed: dict, compared: bool = True) -> str | None:
    """The sentence on the arms whose every run failed (left out of every verdict), and whether anything was
    compared; None when no arm failed."""
    if not failed:
        return None
    text = "Left out, every run failed: " + "; ".join(f"{a} ({f.text})" for a, f in failed.items()) + "."
    if compared:
        return text
    left = [a for a in arms if a not in failed]
    alone = f"{left[0]} alone has successful runs" if left else "no arm has a successful run"
    return f"Nothing could be compared: {alone}. {text}"


def _anova_note(groups: dict) -> tuple[float | None, float | None, str | None, float]:
    vals = [np.asarray(v, float) for v in groups.values() if len(v)]
    if len(vals) < 2:
        return None, None, "fewer than two arms have successful runs", 0.0
    within = float(sum(((v - v.mean()) ** 2).sum() for v in vals))
    allv = np.concatenate(vals)
    between = float(((allv - allv.mean()) ** 2).sum()) - within
    if sum(len(v) for v in vals) - len(vals) < 1:
        return None, None, "no replicated runs within arms: the one-way test has no error term", within
    if within <= 1e-12 * max(1.0, float(np.abs(allv).max()) ** 2):
        if between <= 1e-12 * max(1.0, float(np.abs(allv).max()) ** 2):
            return None, None, "every run of every arm gives the same value: nothing to test", within
        return None, None, ("no variance within arms (the planners are deterministic here): the F ratio is "
                            "infinite and no p-value is meaningful; use several scenarios and the blocked "
                            "analysis"), within
    f, p = stats.f_oneway(*vals)
    return float(f), float(p), None, within


def metric_stats(df: pd.DataFrame, metric: str, arms: list[str]) -> dict:
    """Summary, one-way ANOVA, blocked ANOVA and Tukey HSD of one metric over the runs ``df``."""
    ok = df[(df.status == RunStatus.OK) & df[metric].notna()] if metric in df else df.iloc[0:0]
    summary = {}
    groups = {}
    for a in arms:
        mine = df[df.arm == a]
        v = ok.loc[ok.arm == a, metric].to_numpy(dtype=float) if len(ok) else np.array([])
        groups[a] = v
        sd = float(v.std(ddof=1)) if len(v) > 1 else None
        if sd is not None and sd <= 1e-12 * max(1.0, abs(float(v.mean()))):
            sd = 0.0  # identical runs: rounding in the mean is not spread
        summary[a] = {"mean": float(v.mean()) if len(v) else None, "std": sd, "n": int(len(v)),
                      "success_rate": float((mine.status == RunStatus.OK).mean()) if len(mine) else 0.0}
    f, p, note, within = _anova_note(groups)
    tukey = []
    if note is None:
        data = ok[ok.arm.isin([a for a, v in groups.items() if len(v)])]
        res = pairwise_tukeyhsd(data[metric].to_numpy(dtype=float), data.arm.to_numpy(), alpha=0.05)
        g = res.groupsunique
        k = 0
        for i in range(len(g)):
            for j in range(i + 1, len(g)):
                tukey.append({"a": str(g[i]), "b": str(g[j]), "diff": float(res.meandiffs[k]),
                              "ci": [float(res.confint[k, 0]), float(res.confint[k, 1])],
                              "p_adj": float(res.pvalues[k]), "reject": bool(res.reject[k])})
                k += 1
    blocked = None
    if ok["scenario"].nunique() > 1 if len(ok) else False:
        blocked = _blocked(ok, metric)
    return {"summary": summary, "anova": {"f": f, "p": p, "note": note}, "blocked": blocked, "tukey": tukey}


def _blocked(ok: pd.DataFrame, metric: str) -> dict:
    data = pd.DataFrame({"y": ok[metric].to_numpy(dtype=float), "arm": ok.arm.astype(str).to_numpy(),
                         "scenario": ok.scenario.astype(str).to_numpy()})
    if data.arm.nunique() < 2:
        return {"f": None, "p": None, "note": "fewer than two arms have successful runs"}
    res = smf.ols("y ~ C(arm) + C(scenario)", data=data).fit()
    if res.df_resid < 1:
        return {"f": None, "p": None, "note": "no degrees of freedom left for error"}
    if res.ssr <= 1e-12 * max(1.0, float((data.y ** 2).sum())):
        return {"f": None, "p": None, "note": "arm and scenario explain every run exactly: no error to test against"}
    table = anova_lm(res, typ=2)
    return {"f": float(table.loc["C(arm)", "F"]), "p": float(table.loc["C(arm)", "PR(>F)"]), "note": None}


def failed_arms(df: pd.DataFrame, arms: list[str]) -> dict:
    """Arm -> :func:`~rsm_tune.store.every_run_failed` of its runs ``df``, for each arm whose every run failed."""
    out = {}
    for a in arms:
        failed = every_run_failed(df[df.arm == a] if len(df) else df)
        if failed:
            out[a] = failed
    return out


def readable(metric: str, value: float | None) -> str:
    """A metric's value in the units a person reads: seconds below one as ms, metres, degrees."""
    if value is None:
        return "n/a"
    units = next((u for end, u in (("_s", "s"), ("_m", "m"), ("_deg", "degrees")) if metric.endswith(end)), "")
    return human(value, units, 3 if units == "s" else 4)


def verdict(metric: str, stats_: dict, goal: str | None) -> MetricVerdict:
    """The best arm of one metric (``goal`` min or max; without one, the lowest), the runner-up, the margin,
    and whether it is significant: the blocked test where there are scenarios, else Tukey's pair, else
    the one-way test; untested (with the reason) when no test applies."""
    arms = [(a, s["mean"]) for a, s in stats_["summary"].items() if s["mean"] is not None]
    if not arms:
        return MetricVerdict(f"{metric}: no arm has a successful run")
    ranked = sorted(arms, key=lambda x: x[1], reverse=(goal == "max"))
    best, value = ranked[0]
    word = {"min": "best (lowest)", "max": "best (highest)", None: "lowest"}[goal]
    out = {"goal": goal, "best": best, "value": value, "runner_up": None, "margin": None, "margin_pct": None,
           "test": None, "p": None, "significant": None}
    if len(ranked) == 1:
        return MetricVerdict(f"{metric}: {word} {best}, {readable(metric, value)} (the only arm with runs)", **out)
    second, v2 = ranked[1]
    margin = value - v2
    worst, vw = ranked[-1]
    out.update({"runner_up": second, "margin": margin, "margin_pct": 100 * margin / v2 if v2 else None,
                "worst": worst, "worst_value": vw})
    blocked, tukey = stats_.get("blocked"), stats_.get("tukey") or []
    pair = next((t for t in tukey if {t["a"], t["b"]} == {best, second}), None)
    if blocked and blocked.get("p") is not None:
        out.update({"test": "blocked (arm + scenario), all arms", "p": blocked["p"]})
    elif pair is not None:
        out.update({"test": f"Tukey HSD, {best} against {second}", "p": pair["p_adj"]})
    elif stats_["anova"]["p"] is not None:
        out.update({"test": "one-way ANOVA, all arms", "p": stats_["anova"]["p"]})
    if out["p"] is not None:
        out["significant"] = bool(out["p"] < 0.05)
        sig = f"{out['test']} p = {out['p']:.3g}: {'significant' if out['significant'] else 'not significant'}"
    else:
        note = (blocked or {}).get("note") or stats_["anova"]["note"] or "no test applies"
        sig = f"untested ({note.split(':')[0]})"
    pct = "" if out["margin_pct"] is None else f", {out['margin_pct']:+.1f} %"
    last = f"; last {worst}, {readable(metric, vw)}" if len(ranked) > 2 else ""
    return MetricVerdict(f"{metric}: {word} {best}, {readable(metric, value)}; next {second}, {readable(metric, v2)} "
                         f"({'+' if margin >= 0 else '-'}{readable(metric, abs(margin))}{pct}){last}; {sig}", **out)



def comparison_summary(result) -> str:
    """Text tables of a comparison (a :class:`ComparisonResult`, or comparison.json's mapping): the verdicts,
    then each metric; notes said once, at the end."""
    if isinstance(result, dict):
        result = ComparisonResult.from_dict(result)
    notes, _ = note_numbers({"metrics": result.metrics})
    failed = result.failed or {}
    lines = [v.statement for v in result.verdicts.values()] + ([result.left_out] if result.left_out else []) + [""]

    def said(note):
        return f"see note [{notes.index(note) + 1}]"

    for m, r in result.metrics.items():
        u = "s" if m.endswith("_s") else ""  # seconds below one in ms
        rows = [[a, failed[a].text if a in failed else human(s["mean"], u, 6, suffix=False),
                 human(s["std"], u, 4, suffix=False), s["n"], f"{s['success_rate']:.2f}"]
                for a, s in r["summary"].items()]
        lines.append(f"{m}")
        lines.append(table(["arm", "mean", "std", "n", "success"], rows))
        an = r["anova"]
        lines.append("one-way ANOVA: " + (said(an["note"]) if an["note"] else f"F = {an['f']:.4g}, p = {an['p']:.4g}"))
        if r["blocked"]:
            b = r["blocked"]
            lines.append("blocked (arm + scenario): "
                         + (said(b["note"]) if b["note"] else f"F = {b['f']:.4g}, p = {b['p']:.4g}"))
        for t in r["tukey"]:
            lines.append(f"  Tukey {t['a']} vs {t['b']}: diff {human(t['diff'], u, 4)}, p_adj {t['p_adj']:.4g}"
                         f"{' (significant)' if t['reject'] else ''}")
        lines.append("")
    lines += [f"[{i}] {n}" for i, n in enumerate(notes, start=1)]
    return "\n".join(lines)
