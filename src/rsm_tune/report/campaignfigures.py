"""Which figures a campaign report draws, and their titles and file names: per response its diagnostics,
perturbation, surfaces and contours (the factor pairs that matter, at each level of a categorical factor);
the goals' desirability ramps and the overall desirability; the overlay plots and the Pareto front.

The analysis and the optimum come in typed (:class:`rsm_tune.storedanalysis.StoredAnalysis`,
:class:`rsm_tune.optimum.Optimum`); a figure's arguments are their ``to_dict()`` parts, the JSON as stored:
each figure's inputs hash (:mod:`rsm_tune.report.figuretasks`) is of its arguments, and the drawing code
reads that JSON.
"""
from __future__ import annotations

from itertools import combinations

import numpy as np

from ..optimum import Optimum, Solution
from ..paths import file_stem
from ..storedanalysis import StoredAnalysis
from . import interactive, modelgrid
from .answer import analysis_alpha
from .figuretasks import _Figures


def _pairs(resp: dict, names: list[str], alpha: float, numeric=None) -> list[tuple[int, int]]:
    """The factor pairs whose surfaces are drawn (of the ``numeric`` factors' indices, default all)."""
    numeric = list(range(len(names))) if numeric is None else list(numeric)
    sig = [r["source"] for r in resp["anova"] if r["source"].count(":") == 1 and "^" not in r["source"]
           and r["p"] is not None and r["p"] < alpha]
    pairs = [(names.index(a), names.index(b)) for a, b in (s.split(":") for s in sig)
             if a in names and b in names]  # a control x feature row of the features model is no factor pair
    pairs = [p for p in pairs if p[0] in numeric and p[1] in numeric]
    if len(numeric) <= 3:
        pairs = list(combinations(numeric, 2))
    if not pairs and len(numeric) >= 2:
        pairs = [tuple(sorted(_influential(resp, names, numeric)[:2]))]
    return pairs


def _influential(resp: dict, names: list[str], numeric=None) -> list[int]:
    """The (numeric) factors' indices by the span of the response along each from the centre, widest first."""
    numeric = list(range(len(names))) if numeric is None else list(numeric)
    ref = np.zeros(len(names))
    spans = []
    for j in numeric:
        X = np.tile(ref, (21, 1))
        X[:, j] = np.linspace(-1, 1, 21)
        y = modelgrid.evaluate(resp, names, X)
        spans.append(float(np.ptp(y)))
    return [numeric[i] for i in np.argsort(spans)[::-1]]


def _response_entries(campaign, frame, analysis: StoredAnalysis | None, figs: _Figures, ref: np.ndarray,
                      optimum: bool = False, interactive_surfaces: bool = False) -> list[dict]:
    """Per response: its name, units, stored model (``data``, a :class:`StoredFit`) and figures (diagnostics,
    perturbation, surfaces);
    ``optimum``: ``ref`` is the optimum, marked on the surfaces and contours; ``interactive_surfaces``: each
    surface carries its plotly figure too (``interactive``), which the HTML report draws instead of the PNG."""
    factors, names = campaign.factors, campaign.factor_names
    units = {r.name: r.units for r in campaign.responses}
    reference = "the optimum" if optimum else "the design centre"
    entries = []
    for r in campaign.response_names:
        stored = analysis.responses.get(r) if analysis is not None else None
        if stored is None:
            continue
        resp = stored.to_dict()  # the figures' argument: the entry of analysis.json
        safe = file_stem(r)
        u = units.get(r, "")
        entry = {"name": r, "units": u, "data": stored, "figures": []}
        for fn, args, title in (("normal_probability", (resp, r), "normal probability"),
                                ("residuals_vs_predicted", (resp, r, u), "residuals vs predicted"),
                                ("residuals_vs_run", (resp, r), "residuals vs run"),
                                ("predicted_vs_actual", (resp, r, u), "predicted vs actual"),
                                ("box_cox_plot", (resp, r), "Box-Cox"),
                                ("cooks_distance", (resp, r), "Cook's distance"),
                                ("perturbation", (resp, r, factors, ref, u, reference), "perturbation")):
            entry["figures"].append({"title": f"{r}: {title}", "path": figs.save(
                fn, args, f"{safe}_{title.replace(' ', '_').replace(chr(39), '')}.png")})
        numeric = [j for j, f in enumerate(factors) if not f.categorical]
        cons, note = _constraints_drawn(campaign)
        for i, j in _pairs(resp, names, analysis_alpha(campaign, analysis), numeric):
            for at, here, rows, tail in _levels_drawn(factors, ref, frame):
                pts = rows[[names[i], names[j]]].to_numpy(dtype=float) if not rows.empty else None
                tag, where = f"{file_stem(names[i])}_{file_stem(names[j])}{tail}", modelgrid.at_levels(factors, at)
                for kind, fn, args in (("surface", "surface", (at, u, optimum and here, *cons)),
                                       ("contours", "contour", (at, u, pts, optimum and here, *cons))):
                    shown = note.format("grey" if kind == "surface" else "hatched")
                    entry["figures"].append({"title": f"{r}: {kind} {names[i]} x {names[j]}{where}{shown}",
                                             "path": figs.save(fn, (resp, r, factors, i, j, *args),
                                                               f"{safe}_{kind.rstrip('s')}_{tag}.png")})
                    if kind == "surface" and interactive_surfaces:  # drawn by plotly in report.html
                        entry["figures"][-1]["interactive"] = interactive.surface_figure(resp, r, factors, i, j,
                                                                                         *args)
        entries.append(entry)
    return entries


def _constraints_drawn(campaign) -> tuple[tuple, str]:
    """The campaign's linear constraints as the trailing argument of its slices' figures (none without
    constraints, so that those figures are drawn as before) and the words their captions add, ``{}`` for how
    the outside is drawn (hatched on a plane, grey on a surface)."""
    cons = tuple(campaign.constraints)
    return ((cons,), " ({}: outside the design constraints; dashed: their boundaries)") if cons else ((), "")


#: a categorical factor of at most this many levels has its surfaces and contours drawn at every level
LEVELS_DRAWN = 4


def _levels_drawn(factors, ref: np.ndarray, frame):
    """``(point, is_ref, runs, file tail)`` for each drawing of a surface: the reference point itself without
    categorical factors (or with more than one, or one of many levels), else the reference point at each level
    of the one categorical factor, with the runs made there."""
    cats = [j for j, f in enumerate(factors) if f.categorical]
    if len(cats) != 1 or len(factors[cats[0]].levels) > LEVELS_DRAWN:
        yield ref, True, frame, ""
        return
    j, f = cats[0], factors[cats[0]]
    for i, level in enumerate(f.levels):
        at = np.array(ref, dtype=float)
        at[j] = i
        rows = frame[frame[f.name].astype(str) == str(level)] if not frame.empty else frame
        yield at, abs(ref[j] - i) < 1e-9, rows, f"_at_{file_stem(str(level))}"


def _stored(analysis: StoredAnalysis, optimum: Optimum) -> tuple[dict, dict]:
    """The figures' arguments of the analysis and the optimum: analysis.json's ``responses`` and optimum.json's
    ``goals``, as stored."""
    return {r: f.to_dict() for r, f in analysis.responses.items()}, {r: g.to_dict() for r, g in optimum.goals.items()}


def _optimum_figures(campaign, analysis: StoredAnalysis | None, optimum: Optimum, best: Solution, figs: _Figures,
                     ref: np.ndarray) -> list[dict]:
    """Each goal's desirability ramp, and the overall desirability over the two most influential factors."""
    factors, names = campaign.factors, campaign.factor_names
    units = {r.name: r.units for r in campaign.responses}
    out = []
    for r, g in optimum.goals.items():
        if g.goal == "none":
            continue
        out.append({"title": f"{r}: desirability", "path": figs.save(
            "desirability_ramp", (g.to_dict(), r, best.predicted[r]["mean"], units.get(r, "")),
            f"desirability_{file_stem(r)}.png")})
    if len([f for f in factors if not f.categorical]) >= 2 and analysis:
        responses, goals = _stored(analysis, optimum)
        score = np.zeros(len(names))
        for r in goals:
            if r in responses:
                order = _influential(responses[r], names,
                                     [j for j, f in enumerate(factors) if not f.categorical])
                for rank, j in enumerate(order):
                    score[j] += len(names) - rank
        score[[j for j, f in enumerate(factors) if f.categorical]] = -1  # a level is no axis
        i, j = sorted(np.argsort(score)[::-1][:2])
        b = (factors[i].decode(ref[i]), factors[j].decode(ref[j]))
        cons, note = _constraints_drawn(campaign)
        out.append({"title": f"overall desirability{note.format('hatched')}", "path": figs.save(
            "desirability_contour", (responses, goals, factors, i, j, ref, b, *cons),
            "desirability_overall.png")})
    return out


def _graphical_figures(campaign, analysis: StoredAnalysis | None, optimum: Optimum, figs: _Figures,
                       ref: np.ndarray) -> list[dict]:
    """Graphical optimisation: the overlay plot of every pair of factors (where every constrained response meets
    its goal's limits, the other factors at the optimum), and the Pareto front of optimum.json."""
    factors, names = campaign.factors, campaign.factor_names
    out = []
    constrained = [r for r, g in optimum.goals.items() if g.goal != "none"]
    if analysis and constrained:
        responses, goals = _stored(analysis, optimum)
        region = optimum.region or {}
        shape = (region.get("radius"), float(region.get("half_width") or 1.0))
        cons, note = _constraints_drawn(campaign)
        for i, j in combinations([j for j, f in enumerate(factors) if not f.categorical], 2):
            tag = f"{file_stem(names[i])}_{file_stem(names[j])}"
            out.append({"title": f"overlay {names[i]} x {names[j]}{note.format('hatched')}", "path": figs.save(
                "overlay", (responses, goals, factors, i, j, ref, *shape, *cons),
                f"overlay_{tag}.png")})
    if optimum.pareto:
        out.append({"title": "Pareto front of the fitted responses", "path": figs.save(
            "pareto_plot", (optimum.to_dict(), {r.name: r.units for r in campaign.responses}), "pareto_front.png")})
    return out
