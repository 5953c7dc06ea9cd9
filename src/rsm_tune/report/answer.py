"""The campaign report's answer box: the tuned settings, D, each response's prediction and verdict, each
model's adequacy in one line, what held on the flights (:func:`flight_lines`), which gains depend on which
feature (:func:`noise_lines`), and the significance level the models were fitted at.
"""
from __future__ import annotations

from ..confirm import Confirmation
from ..noise import dependence_words
from ..optimum import Optimum
from ..storedanalysis import StoredAnalysis, StoredFit
from ..summary import number, pvalue, scenario_words
from ..validationresult import ValidationResult
from ..verdicts import heldout_verdict, model_trust, optimum_verdict


def analysis_alpha(campaign, analysis: StoredAnalysis | None) -> float:
    """The significance level the models of analysis.json were fitted at (a command's ``--alpha`` too), else
    the campaign's."""
    alpha = analysis.alpha if analysis is not None else None
    return campaign.spec.analysis.alpha if alpha is None else alpha


def _lof_words(resp: StoredFit) -> str:
    lof = resp.lack_of_fit
    if lof:
        p = pvalue(lof.p)
        return (f"lack of fit p {p}" if p.startswith("<") else f"lack of fit p = {p}") + _curvature_words(resp)
    note = resp.lack_of_fit_note or ""
    words = "lack of fit not testable" + (f" ({note.split(': ', 1)[-1].split(' (')[0]})" if note else "")
    return words + _curvature_words(resp)


def _curvature_words(resp: StoredFit) -> str:
    """``; curvature p = ...`` (or why it has no test) for a first-order model of a two-level design."""
    c = resp.curvature
    if not c:
        return ""
    if c.p is None:
        return f"; curvature SS {number(c.ss)}, not testable (pure error is zero or absent)"
    p = pvalue(c.p)
    return f"; curvature p {p}" if p.startswith("<") else f"; curvature p = {p}"


def _answer(campaign, analysis: StoredAnalysis | None, optimum: Optimum | None, confirmation: Confirmation | None,
            validation: ValidationResult | None) -> dict | None:
    """The report's opening box: the tuned settings, D, each response's prediction and verdict, each
    model's adequacy in one line, the constraints and the held-out desirability."""
    if optimum is None or not optimum.solutions:
        return None
    best = optimum.best
    units = {r.name: r.units for r in campaign.responses}
    funits = {f.name: f.units for f in campaign.factors}
    checks = confirmation.responses if confirmation is not None else {}
    responses = []
    for r, p in best.predicted.items():
        g = optimum.goals.get(r)
        c = checks.get(r)
        verdict = None if c is None else (c.verdict or ("pass" if c.passed else "fail"))
        responses.append({"name": r, "units": units.get(r, ""), "goal": "none" if g is None else g.goal,
                          "mean": p["mean"], "pi": p["pi"], "verdict": verdict,
                          "passed": None if c is None else c.passed,
                          "lower": None if g is None else g.lower, "upper": None if g is None else g.upper})
    models = []
    alpha = analysis_alpha(campaign, analysis)
    for r, d in (analysis.responses if analysis is not None else {}).items():
        f = d.fit
        models.append({"name": r, "model": d.model, "transform": d.transform, "adj_r2": f.adj_r2,
                       "pred_r2": f.pred_r2, "adeq": f.adeq_precision, "perfect": d.perfect,
                       "constant": f.r2 is None,
                       # the verdict again, with the confirmation's outcome
                       "lof": _lof_words(d), "verdict": model_trust(d, alpha, checks.get(r))})
    held = validation.desirability["summary"] if validation is not None and validation.desirability else None
    return {"first": flight_lines(optimum, validation, units, confirmation), "noise": noise_lines(analysis, optimum),
            "settings": [(n, v, funits.get(n, "")) for n, v in best.factors_actual.items()],
            "D": best.desirability["overall"], "responses": responses, "models": models,
            "confirmation_runs": confirmation.runs if confirmation is not None else None,
            "constraints": [x for x in responses if x["goal"] == "in_range"],
            "heldout": held, "heldout_n": len(validation.scenarios) if validation is not None else 0,
            "heldout_failed": (validation.failed if validation is not None else None) or {},
            "edge": optimum_verdict(optimum, campaign.factors, "DIR"),
            "heldout_verdict": heldout_verdict(validation, alpha, unit=scenario_words(campaign.fixed)["flight"])}


def flight_lines(optimum: Optimum, validation: ValidationResult | None, units: dict,
                 confirmation: Confirmation | None = None) -> list[str]:
    """What the answer box says first (issue 36): on how many flights each limit held, per arm, on the held-out
    flights, and the training flights' predictions where a limit is held ``over`` them; where no gains keep
    one, the flights that break it and by how much."""
    out = []
    for r, f in (optimum.flights or {}).items():
        u = f" {units[r]}" if units.get(r) else ""
        if f.kept:
            out.append(f"{f.text}, as over: {f.over} asks (at least {f.needed})")
        else:
            worst = ", ".join(f"{b['flight']} by {b['by']:.3g}{u}" for b in f.broken[:5])
            more = f" and {len(f.broken) - 5} more" if len(f.broken) > 5 else ""
            out.append(f"no gains in the box keep {f.limit} on {'every' if f.over == 'all' else 'enough'} "
                       f"training flight ({f.needed} of {f.of}): at the optimum of the other goals it holds on "
                       f"{f.held}; {worst}{more} break it (predicted)")
    out += [c["text"] for c in ((confirmation.limits if confirmation is not None else None) or {}).values()]
    limits = validation.limits if validation is not None else None
    for lim in (limits or {}).values():
        arms = list(lim["points"].items())
        out.append(f"{arms[0][1]['text']} with the {arms[0][0]} gains; "
                   + ", ".join(f"{p} {c['held']} of {c['of']}" for p, c in arms[1:]))
    for entry in (validation.desirability_tests if validation is not None else []):
        against, t = entry.against, entry.test
        significant = t.p_t is not None and t.p_t < 0.05
        if against == "scheduled" and t.mean_diff is not None and t.effect.ci95:
            better = ("beats" if t.mean_diff < 0 else "does worse than") if significant else \
                "does not significantly differ from"
            lo, hi = t.effect.ci95
            out.append(f"the gain schedule {better} the single tuned gains on the held-out flights: D "
                       f"{-t.mean_diff:+.3g} (95 % CI {-hi:+.3g} to {-lo:+.3g}, paired t-test p {pvalue(t.p_t)})")
        tost = entry.tost if against == "defaults" else None
        if tost is not None and tost.p is not None and not significant:
            words = "are equivalent" if tost.equivalent else "are not shown equivalent"
            out.append(f"tuned and {against} {words} within ±{tost.margin:g} D (TOST p {pvalue(tost.p)})")
    return out


def noise_lines(analysis: StoredAnalysis | None, optimum: Optimum | None) -> list[str]:
    """Which gains depend on which feature, and how much (the features model), and the schedule's reach."""
    noise = analysis.noise if analysis is not None else None
    if not noise:
        return []
    out = dependence_words(noise)
    sched = optimum.schedule if optimum is not None else None
    if sched is not None:
        lines = []
        for name in sched.table[0]["params"]:
            vals = [e["params"][name] for e in sched.table if not isinstance(e["params"][name], str)]
            if vals and max(vals) - min(vals) > 0:
                lines.append(f"{name} {min(vals):.4g} to {max(vals):.4g}")
        out.append(f"gain schedule over {', '.join(sched.features)} ({len(sched.table)} grid points; "
                   "rsm-tune schedule DIR --at NAME=V,... looks a flight up): " + ("; ".join(lines) or "the same gains "
                                                                                  "at every grid point"))
    return out
