"""The campaign report's answer box: the tuned settings, D, each response's prediction and verdict, each
model's adequacy in one line, what held on the flights (:func:`flight_lines`), which gains depend on which
feature (:func:`noise_lines`), and the significance level the models were fitted at.
"""
from __future__ import annotations

from ..noise import dependence_words
from ..schedule import Schedule
from ..summary import number, pvalue, scenario_words
from ..validationresult import ValidationResult
from ..verdicts import heldout_verdict, model_trust, optimum_verdict


def analysis_alpha(campaign, analysis: dict | None) -> float:
    """The significance level the models of analysis.json were fitted at (a command's ``--alpha`` too), else
    the campaign's."""
    return ((analysis or {}).get("options") or {}).get("alpha", campaign.spec.analysis.alpha)


def _lof_words(resp: dict) -> str:
    lof = resp.get("lack_of_fit")
    if lof:
        p = pvalue(lof["p"])
        return (f"lack of fit p {p}" if p.startswith("<") else f"lack of fit p = {p}") + _curvature_words(resp)
    note = resp.get("lack_of_fit_note") or ""
    words = "lack of fit not testable" + (f" ({note.split(': ', 1)[-1].split(' (')[0]})" if note else "")
    return words + _curvature_words(resp)


def _curvature_words(resp: dict) -> str:
    """``; curvature p = ...`` (or why it has no test) for a first-order model of a two-level design."""
    c = resp.get("curvature")
    if not c:
        return ""
    if c.get("p") is None:
        return f"; curvature SS {number(c['ss'])}, not testable (pure error is zero or absent)"
    p = pvalue(c["p"])
    return f"; curvature p {p}" if p.startswith("<") else f"; curvature p = {p}"


def _answer(campaign, analysis: dict | None, optimum: dict | None, confirmation: dict | None,
            validation: ValidationResult | None) -> dict | None:
    """The report's opening box: the tuned settings, D, each response's prediction and verdict, each
    model's adequacy in one line, the constraints and the held-out desirability."""
    if not optimum or not optimum.get("solutions"):
        return None
    best = optimum["solutions"][0]
    units = {r.name: r.units for r in campaign.responses}
    funits = {f.name: f.units for f in campaign.factors}
    checks = (confirmation or {}).get("responses", {})
    responses = []
    for r, p in best["predicted"].items():
        g = optimum["goals"].get(r, {})
        c = checks.get(r)
        verdict = None if c is None else (c.get("verdict") or ("pass" if c.get("pass") else "fail"))
        responses.append({"name": r, "units": units.get(r, ""), "goal": g.get("goal", "none"), "mean": p["mean"],
                          "pi": p["pi"], "verdict": verdict, "passed": None if c is None else c.get("pass"),
                          "lower": g.get("lower"), "upper": g.get("upper")})
    models = []
    alpha = analysis_alpha(campaign, analysis)
    for r, d in (analysis or {}).get("responses", {}).items():
        f = d["fit"]
        models.append({"name": r, "model": d["model"], "transform": d["transform"], "adj_r2": f["adj_r2"],
                       "pred_r2": f["pred_r2"], "adeq": f["adeq_precision"], "perfect": f.get("perfect_fit", False),
                       "constant": f["r2"] is None,
                       "lof": _lof_words(d), "verdict": model_trust(d, alpha, checks.get(r))})
    held = validation.desirability["summary"] if validation is not None and validation.desirability else None
    return {"first": flight_lines(optimum, validation, units, confirmation), "noise": noise_lines(analysis, optimum),
            "settings": [(n, v, funits.get(n, "")) for n, v in best["factors_actual"].items()],
            "D": best["desirability"]["overall"], "responses": responses, "models": models,
            "confirmation_runs": (confirmation or {}).get("runs"),
            "constraints": [x for x in responses if x["goal"] == "in_range"],
            "heldout": held, "heldout_n": len(validation.scenarios) if validation is not None else 0,
            "heldout_failed": (validation.failed if validation is not None else None) or {},
            "edge": optimum_verdict(optimum, campaign.factors, "DIR"),
            "heldout_verdict": heldout_verdict(validation, alpha, unit=scenario_words(campaign.fixed)["flight"])}


def flight_lines(optimum: dict, validation: ValidationResult | None, units: dict,
                 confirmation: dict | None = None) -> list[str]:
    """What the answer box says first (issue 36): on how many flights each limit held, per arm, on the held-out
    flights, and the training flights' predictions where a limit is held ``over`` them; where no gains keep
    one, the flights that break it and by how much."""
    out = []
    for r, f in (optimum.get("flights") or {}).items():
        u = f" {units[r]}" if units.get(r) else ""
        if f["kept"]:
            out.append(f"{f['text']}, as over: {f['over']} asks (at least {f['needed']})")
        else:
            worst = ", ".join(f"{b['flight']} by {b['by']:.3g}{u}" for b in f["broken"][:5])
            more = f" and {len(f['broken']) - 5} more" if len(f["broken"]) > 5 else ""
            out.append(f"no gains in the box keep {f['limit']} on {'every' if f['over'] == 'all' else 'enough'} "
                       f"training flight ({f['needed']} of {f['of']}): at the optimum of the other goals it holds on "
                       f"{f['held']}; {worst}{more} break it (predicted)")
    out += [c["text"] for c in ((confirmation or {}).get("limits") or {}).values()]
    limits = validation.limits if validation is not None else None
    desirability = validation.desirability if validation is not None else None
    for lim in (limits or {}).values():
        arms = list(lim["points"].items())
        out.append(f"{arms[0][1]['text']} with the {arms[0][0]} gains; "
                   + ", ".join(f"{p} {c['held']} of {c['of']}" for p, c in arms[1:]))
    for t in (desirability or {}).get("tests", []):
        if t["against"] == "scheduled" and t.get("mean_diff") is not None and t.get("ci95"):
            significant = t.get("p_t") is not None and t["p_t"] < 0.05
            better = ("beats" if t["mean_diff"] < 0 else "does worse than") if significant else \
                "does not significantly differ from"
            out.append(f"the gain schedule {better} the single tuned gains on the held-out flights: D "
                       f"{-t['mean_diff']:+.3g} (95 % CI {-t['ci95'][1]:+.3g} to {-t['ci95'][0]:+.3g}, paired t-test p "
                       f"{pvalue(t['p_t'])})")
        tost = t.get("tost") if t["against"] == "defaults" else None
        if tost and tost.get("p") is not None and not (t.get("p_t") is not None and t["p_t"] < 0.05):
            words = "are equivalent" if tost["equivalent"] else "are not shown equivalent"
            out.append(f"tuned and {t['against']} {words} within ±{tost['margin']:g} D (TOST p {pvalue(tost['p'])})")
    return out


def noise_lines(analysis: dict | None, optimum: dict | None) -> list[str]:
    """Which gains depend on which feature, and how much (the features model), and the schedule's reach."""
    noise = (analysis or {}).get("noise")
    if not noise:
        return []
    out = dependence_words(noise)
    if (optimum or {}).get("schedule"):
        sched = Schedule.from_dict(optimum["schedule"], "optimum.json: schedule")
        lines = []
        for name in sched.table[0]["params"]:
            vals = [e["params"][name] for e in sched.table if not isinstance(e["params"][name], str)]
            if vals and max(vals) - min(vals) > 0:
                lines.append(f"{name} {min(vals):.4g} to {max(vals):.4g}")
        out.append(f"gain schedule over {', '.join(sched.features)} ({len(sched.table)} grid points; "
                   "rsm-tune schedule DIR --at NAME=V,... looks a flight up): " + ("; ".join(lines) or "the same gains "
                                                                                  "at every grid point"))
    return out
