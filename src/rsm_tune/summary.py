"""Text for people: number formats, plain-text tables, and ModelFit summaries in Design-Expert's layout.

The number formats (:func:`number`, :func:`pvalue`) are the ones the reports use too.
"""
from __future__ import annotations

import math

from .equations import equation


def number(v, spec: str = ".6g") -> str:
    """``v`` formatted with ``spec``; empty for None, NaN and infinities."""
    if v is None or (isinstance(v, float) and not math.isfinite(v)):
        return ""
    return format(v, spec)


def human(value, units: str | None = "", digits: int = 4, suffix: bool = True) -> str:
    """A value as a person reads it: seconds below one in ms (``0.000686`` s -> ``0.686 ms``), other seconds
    as ``s``, anything else with its units (without them when ``suffix`` is false: a table whose header
    names them); empty for None, NaN and infinities.  The one rule for seconds of every report and console
    line."""
    if value is None or (isinstance(value, float) and not math.isfinite(value)):
        return ""
    if units == "s":
        return f"{value * 1e3:.{digits}g} ms" if abs(value) < 1 else f"{value:.{digits}g} s"
    return f"{value:.{digits}g}" + (f" {units}" if units and suffix else "")


#: the words for a target's scenarios: a planner's (its fixed values name a ``workshop``) are flights, planned
#: between a start and a goal; any other target's are scenarios, run
WORDS = {True: {"flight": "flight", "flights": "flights", "flown": "planned",
                "fixed": "the campaign's fixed start and goal"},
         False: {"flight": "scenario", "flights": "scenarios", "flown": "run", "fixed": "the campaign's fixed values"}}


def scenario_words(fixed: dict | None) -> dict:
    """The words (:data:`WORDS`) for a target whose fixed values are ``fixed``: flights for a planner (they
    name a ``workshop``), scenarios for any other function (tuners.json, whose ``workshop`` is None, too)."""
    return WORDS[bool((fixed or {}).get("workshop"))]


def pvalue(v) -> str:
    """A p-value as Design-Expert prints it: four decimals, ``< 0.0001`` below that; empty when undefined."""
    if v is None or (isinstance(v, float) and not math.isfinite(v)):
        return ""
    return "< 0.0001" if v < 1e-4 else f"{v:.4f}"




def table(headers, rows) -> str:
    widths = [max(len(str(h)), *(len(str(r[i])) for r in rows)) if rows else len(str(h))
              for i, h in enumerate(headers)]
    line = "  ".join(str(h).ljust(w) if i == 0 else str(h).rjust(w) for i, (h, w) in enumerate(zip(headers, widths)))
    out = [line, "-" * len(line)]
    for r in rows:
        out.append("  ".join(str(c).ljust(w) if i == 0 else str(c).rjust(w) for i, (c, w) in enumerate(zip(r, widths))))
    return "\n".join(out)


ZERO_RTOL = 1e-10
"""A coefficient whose size is below this times the largest coefficient's is printed as 0 in text (rounding noise
of an exact fit, 2.2e-15 beside 1); the JSON keeps its value."""


def tidy(coefs: dict) -> dict:
    """``coefs`` (name -> value) with the values below :data:`ZERO_RTOL` of the largest size set to 0."""
    top = max((abs(v) for v in coefs.values()), default=0.0)
    return {k: 0.0 if abs(v) < ZERO_RTOL * top else v for k, v in coefs.items()}


def _anova_text(m) -> list[str]:
    """The ANOVA table, the grouped ANOVA and the curvature term's coefficient."""
    rows = []
    for r in m.anova.to_dict("records"):
        sig = "" if r["p"] is None or (isinstance(r["p"], float) and math.isnan(r["p"])) else \
            ("significant" if r["p"] < m.alpha else "not significant") if r["source"] in ("Model", "Lack of Fit") \
            else ("*" if r["p"] < m.alpha else "")
        rows.append([r["source"], number(r["ss"]), int(r["df"]), number(r["ms"]), number(r["f"], ".4g"),
                     pvalue(r["p"]), sig])
    out = ["ANOVA (partial sums of squares, Type III)",
           table(["Source", "Sum of Squares", "df", "Mean Square", "F-value", "p-value", ""], rows)]
    if m.lack_of_fit_note:
        out.append(f"note: {m.lack_of_fit_note}")
    c = m.curvature
    if c is not None:
        out.append(f"Curvature (centre-point term): coefficient {number(c.coef)}, std. error {number(c.std_err)}; "
                   f"F against {c.denominator} ({c.df_denominator} df), conventions {m.conventions}")
    if m.grouped_anova:
        out += ["", "Grouped ANOVA (R rsm: each group's sequential SS, F against the residual)",
                table(["Source", "Sum of Squares", "df", "Mean Square", "F-value", "p-value"],
                      [[g.source, number(g.ss), g.df, number(g.ms), number(g.f, ".4g"), pvalue(g.p)]
                       for g in m.grouped_anova])]
    return out


def _canonical_text(m) -> list[str]:
    """The stationary point, its eigenvalues and eigenvectors, and R rsm's near-stationary ridge."""
    sp = m.stationary_point
    if not sp:
        return []
    eigenvalues = ", ".join(f"{e:.4g}" for e in sp.eigenvalues)
    if sp.coded is None:
        out = [f"Canonical analysis: a {sp.nature} (eigenvalues {eigenvalues})"]
    else:
        pts = ", ".join(f"{k} = {v:.5g}" for k, v in sp.actual.items())
        out = [f"Stationary point ({sp.nature}, {'inside' if sp.inside_region else 'outside'} the "
               f"design region): {pts}; predicted {m.response} = {sp.predicted:.6g}", f"  eigenvalues: {eigenvalues}"]
    for e, v in zip(sp.eigenvalues, sp.eigenvectors):
        out.append(f"  eigenvector of {e:.4g} (coded): " + ", ".join(f"{x:.4g}" for x in v))
    if sp.warning:
        out.append(f"warning: {sp.warning}")
    return out


def model_summary(m) -> str:
    """ANOVA, fit statistics, coefficients, equations and notes of one ModelFit."""
    requested = " (the fit summary's suggestion)" if m.model_requested == "suggested" else ""
    out = [f"Response {m.response}: {m.model} model{requested}" +
           (f", transform {m.transform}" if m.transform != "none" else ""), ""]
    out += _anova_text(m)
    f = m.stats
    out.append("")
    out.append(table(["Fit statistic", "value"], [
        ["Std. Dev.", number(f.std_dev)], ["Mean", number(f.mean)], ["C.V. %", number(f.cv_percent, ".4g")],
        ["R-squared", number(f.r2, ".4f")], ["Adjusted R-squared", number(f.adj_r2, ".4f")],
        ["Predicted R-squared", number(f.pred_r2, ".4f")], ["PRESS", number(f.press)],
        ["Adeq Precision", number(f.adeq_precision, ".4f")]]))
    for flag in m.flags:
        out.append(f"flag: {flag}")
    if m.fit_summary is not None:
        out += ["", f"Fit summary (sequential model sums of squares; suggested: {m.fit_summary.suggested})",
                m.fit_summary.summary()]
    out.append("")
    out.append("Coefficients in coded units")
    coefs = tidy(dict(zip(m.coefficients.term, m.coefficients.coef)))
    out.append(table(["Term", "Estimate", "Std. Error", "t", "p-value", "95% CI low", "95% CI high", "VIF"],
                     [[r["term"], number(coefs[r["term"]]), number(r["std_err"]), number(r["t"], ".4g"),
                       pvalue(r["p"]), number(r["ci_low"]), number(r["ci_high"]), number(r["vif"], ".4g")]
                      for r in m.coefficients.to_dict("records")]))
    if m.reduction_steps:
        out.append("")
        out.append("Model reduction: " + "; ".join(f"{s['action']} {s['term']} (p = {s['p']:.4f})"
                                                 for s in m.reduction_steps))
    lhs = m.equation_coded.split(" = ")[0]
    out += ["", "Final equation in coded units:", f"  {equation(coefs, lhs)}",
            "Final equation in actual units:", f"  {equation(tidy(m.coefficients_actual), lhs)}"]
    canonical = _canonical_text(m)
    out += [""] + canonical if canonical else []
    if m.box_cox is not None:
        out.append(m.box_cox.summary())
    return "\n".join(out)


def note_numbers(result: dict) -> tuple[list[str], dict]:
    """The distinct notes of the tests (each said once), and per metric the numbers of its notes."""
    notes: list[str] = []
    per: dict = {}
    for m, r in result["metrics"].items():
        mine = [n for n in (r["anova"]["note"], (r.get("blocked") or {}).get("note")) if n]
        for n in mine:
            if n not in notes:
                notes.append(n)
        per[m] = [notes.index(n) + 1 for n in mine]
    return notes, per
