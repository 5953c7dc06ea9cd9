"""Campaign reports: DIR/report.html (Jinja2, autoescaped) and DIR/report.md, figures under DIR/figures/.

The report reads what earlier steps stored (the runs, analysis.json,
optimum.json, confirmation.json) and computes nothing new beyond evaluating the
stored equations for its figures.  With plotly installed (the ``plotly`` extra)
the HTML report's surfaces are interactive (:mod:`rsm_tune.report.interactive`,
plotly.js written once beside the figures, figures/plotly.min.js, so that the page works offline); report.md keeps
the PNGs.  Each figure has its own inputs hash (:meth:`_Figures.hashes`): a report made again draws only
the figures whose hash changed, and reads the others back from their files.
"""
from __future__ import annotations

import dataclasses
import hashlib
import json
import multiprocessing as mp
import os
import re
import sys
from itertools import combinations
from pathlib import Path

import matplotlib
import numpy as np
from jinja2 import Environment, FileSystemBytecodeCache, PackageLoader, select_autoescape
from tqdm import tqdm

from ..analysis import block_numbers
from ..contracts import RunStatus
from ..equations import equation
from ..executors import short_pool
from ..factors import outside_levels
from ..noise import dependence_words
from ..paths import digest, file_stem
from ..schedule import Schedule
from ..sources import code_digest
from ..summary import human, number, pvalue, scenario_words, tidy
from ..validation import ValidationResult
from ..verdicts import heldout_verdict, model_trust, optimum_verdict
from . import interactive, plots

FIGURES = "figures"


#: what makes Markdown text live: links and images ([...](...), [x]: url), inline HTML and autolinks
#: (<...>), code spans (`); each becomes its escaped, inert form
_MD_LIVE = str.maketrans({"[": "\\[", "]": "\\]", "`": "\\`", "<": "&lt;", ">": "&gt;"})
#: GitHub's extended autolinks (and schemes a link could carry), broken by escaping their colon or dot
_MD_AUTOLINK = re.compile(r"(?i)\b(https?|ftp|mailto|javascript|data|file|vbscript)(:)|\b(www)(\.)")


def _md_text(value):
    """Every piece of text the Markdown templates print, inert: no link, image, tag or code span of its own.

    Markdown is not HTML-escaped (no ``&amp;gt;``); brackets, backticks and angle brackets are
    escaped, and ``http:``, ``javascript:`` or ``www.`` become ``http\\:`` and ``www\\.``, which render
    as text (a name such as ``![x](http://a)`` shows as itself)."""
    if not isinstance(value, str):
        return value
    text = value.translate(_MD_LIVE)
    return _MD_AUTOLINK.sub(lambda m: f"{m.group(1)}\\:" if m.group(1) else f"{m.group(3)}\\.", text)


class _TemplateCache(FileSystemBytecodeCache):
    """Jinja2's file cache of compiled templates, which a full or read-only disk only leaves unwritten."""

    def dump_bytecode(self, bucket) -> None:
        try:
            super().dump_bytecode(bucket)
        except OSError:
            pass


def _bytecode_cache(kind: str):
    """Jinja2's cache of compiled templates, in its own folder under the temporary directory (made private to
    this user, or not used), one file a template and environment ``kind``: compiling the report's templates
    costs a command more than rendering them.  A template whose source changed is compiled again."""
    try:
        return _TemplateCache(pattern=f"rsm-tune-{kind}-%s.cache")
    except (OSError, RuntimeError):  # no private temporary folder: compile every time
        return None


def _env(markdown: bool = False):
    """The templates' environment: HTML autoescaped; Markdown with tags neutralised and nothing else."""
    if markdown:
        env = Environment(loader=PackageLoader("rsm_tune.report", "templates"), autoescape=False,
                          finalize=_md_text, bytecode_cache=_bytecode_cache("md"))
    else:
        env = Environment(loader=PackageLoader("rsm_tune.report", "templates"),
                          autoescape=select_autoescape(["html", "j2"], default_for_string=True),
                          bytecode_cache=_bytecode_cache("html"))
    env.filters["num"] = _num
    env.filters["pval"] = pvalue
    env.filters["mdcell"] = _mdcell
    env.filters["human"] = human
    env.filters["cell"] = lambda v, units="", digits=4: human(v, units, digits, suffix=False)  # seconds in ms
    env.filters["tidy"] = lambda terms: tidy({t["term"]: t["coef"] for t in terms})  # noise printed as 0
    env.filters["equation"] = lambda coefs, stored: equation(tidy(coefs), stored.split(" = ")[0])
    return env


def _num(v, digits=6):
    if isinstance(v, (int, np.integer)) and not isinstance(v, bool):
        return str(v)
    try:
        return number(None if v is None else float(v), f".{digits}g")
    except (TypeError, ValueError):
        return str(v)


def _mdcell(v):
    # the templates are autoescaped (markup in names shows as text in Markdown too): only table syntax here
    return str(v).replace("|", "\\|").replace("\n", " ")


class _Figures:
    """The report's figures, collected as tasks ``(name, plots function, args)`` and drawn together; each has
    its own inputs hash (:func:`figure_hash`), so that a figure whose hash and file are unchanged is reused."""

    def __init__(self):
        self.tasks: list[tuple[str, str, tuple]] = []
        self._parts: dict[int, tuple] = {}  # id(arg) -> (arg, its digest): an entry drawn by many figures
        self.redrawn, self.reused, self.figure_hashes = 0, 0, {}

    def save(self, fn, args: tuple, name: str) -> str:
        if "/" in name or "\\" in name or name.startswith("."):
            raise ValueError(f"figure name {name!r} is not a plain file name (pass user names through file_stem)")
        rel = f"{FIGURES}/{name}"
        self.tasks.append((rel, fn.__name__, args))
        return rel

    def hashes(self) -> dict[str, str]:
        """Each figure's inputs hash: its plots function, the digest of each of its arguments (a response's
        analysis entry, the factors, the reference point, the goals, ...) and :func:`drawing_code`."""
        code = drawing_code()
        return {rel: digest([code, fn, [self._digest(a) for a in args]]) for rel, fn, args in self.tasks}

    def _digest(self, arg) -> str:
        if isinstance(arg, (dict, list, tuple, np.ndarray)):
            held = self._parts.get(id(arg))
            if held is None or held[0] is not arg:
                held = self._parts[id(arg)] = (arg, _value_digest(arg))
            return held[1]
        return _value_digest(arg)

    def draw(self, quiet: bool = True, out: Path | None = None, previous: dict | None = None,
             meanwhile=dict) -> tuple[dict[str, bytes], dict]:
        """PNG bytes of every figure, and what ``meanwhile()`` returns (called in this process while the
        workers draw).

        A figure whose inputs hash is its entry of ``previous`` (name -> hash of the figures whose files under
        ``out`` are as they were written) is read back from its file; the others are drawn, in worker
        processes when there are enough of them and cores to share, the costliest first (with a progress bar
        on a terminal unless ``quiet``).
        """
        hashes = self.hashes()
        previous = previous or {}
        kept = [t[0] for t in self.tasks if previous.get(t[0]) == hashes[t[0]] and out is not None]
        todo = sorted((t for t in self.tasks if t[0] not in set(kept)), key=_cost, reverse=True)
        workers = min(len(todo) // 8, os.cpu_count() or 1, 4)
        bar = tqdm(total=len(todo), desc="figures", unit="figure", file=sys.stderr,
                   disable=quiet or not sys.stderr.isatty() or not todo)
        try:
            if workers < 2 or "fork" not in mp.get_all_start_methods():
                other = meanwhile()
                drawn = dict(zip([t[0] for t in todo], _counted(map(_draw, todo), bar)))
            else:
                with short_pool(workers) as pool:  # workers that die with this process and hold none of its locks
                    futures = [pool.submit(_draw, t) for t in todo]
                    other = meanwhile()
                    drawn = dict(zip([t[0] for t in todo], _counted((f.result() for f in futures), bar)))
        finally:
            bar.close()
        files = {name: drawn[name] if name in drawn else (out / name).read_bytes() for name, _, _ in self.tasks}
        self.redrawn, self.reused, self.figure_hashes = len(drawn), len(kept), hashes
        return files, other


#: the relative cost of drawing each kind of figure (measured on the APFA* campaign's report, a diagnostic plot's
#: 1), to hand the costliest to the workers first so that none waits at the end for a late one
COSTS = {"contour": 1.8, "overlay": 1.8, "desirability_contour": 1.6, "perturbation": 1.5, "surface": 1.4,
         "pareto_plot": 1.35, "desirability_ramp": 1.1, "box_cox_plot": 1.2}


def _cost(task) -> float:
    return COSTS.get(task[1], 1.0)


def drawing_code() -> str:
    """What draws every figure besides its arguments: the source of :mod:`rsm_tune.report.plots` and the
    modules it imports, and the versions of matplotlib and numpy (another matplotlib draws other bytes)."""
    return digest([code_digest(("rsm_tune.report.plots",)), matplotlib.__version__, np.__version__])


def _plain(value):
    """``value`` as JSON can hold it, for a figure's inputs hash: arrays with their dtype and shape, numpy
    scalars as numbers, frozen dataclasses (a Factor, a LinearConstraint) by type and fields."""
    if isinstance(value, np.ndarray):
        return {"ndarray": str(value.dtype), "shape": list(value.shape), "values": value.tolist()}
    if isinstance(value, np.generic):
        return value.item()
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        return {"type": type(value).__qualname__,
                **{f.name: getattr(value, f.name) for f in dataclasses.fields(value)}}
    raise TypeError(f"a figure's argument of type {type(value).__name__} has no inputs hash")


def _value_digest(value) -> str:
    text = json.dumps(value, sort_keys=True, default=_plain, separators=(",", ":"))
    return hashlib.sha256(text.encode()).hexdigest()[:16]


def _counted(items, bar):
    """``items``, ticking ``bar`` once for each."""
    for item in items:
        bar.update(1)
        yield item


def _draw(task) -> bytes:
    _, fn, args = task
    return plots.png(fn, args)


def analysis_alpha(campaign, analysis: dict | None) -> float:
    """The significance level the models of analysis.json were fitted at (a command's ``--alpha`` too), else
    the campaign's."""
    return ((analysis or {}).get("options") or {}).get("alpha", campaign.spec.analysis.alpha)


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
        y = plots.evaluate(resp, names, X)
        spans.append(float(np.ptp(y)))
    return [numeric[i] for i in np.argsort(spans)[::-1]]


def _response_entries(campaign, frame, analysis: dict | None, figs: _Figures, ref: np.ndarray,
                      optimum: bool = False, interactive_surfaces: bool = False) -> list[dict]:
    """Per response: its name, units, stored analysis and figures (diagnostics, perturbation, surfaces);
    ``optimum``: ``ref`` is the optimum, marked on the surfaces and contours; ``interactive_surfaces``: each
    surface carries its plotly figure too (``interactive``), which the HTML report draws instead of the PNG."""
    factors, names = campaign.factors, campaign.factor_names
    units = {r.name: r.units for r in campaign.responses}
    reference = "the optimum" if optimum else "the design centre"
    entries = []
    for r in campaign.response_names:
        resp = (analysis or {}).get("responses", {}).get(r)
        if resp is None:
            continue
        safe = file_stem(r)
        u = units.get(r, "")
        entry = {"name": r, "units": u, "data": resp, "figures": []}
        for fn, args, title in ((plots.normal_probability, (resp, r), "normal probability"),
                                (plots.residuals_vs_predicted, (resp, r, u), "residuals vs predicted"),
                                (plots.residuals_vs_run, (resp, r), "residuals vs run"),
                                (plots.predicted_vs_actual, (resp, r, u), "predicted vs actual"),
                                (plots.box_cox_plot, (resp, r), "Box-Cox"),
                                (plots.cooks_distance, (resp, r), "Cook's distance"),
                                (plots.perturbation, (resp, r, factors, ref, u, reference), "perturbation")):
            entry["figures"].append({"title": f"{r}: {title}", "path": figs.save(
                fn, args, f"{safe}_{title.replace(' ', '_').replace(chr(39), '')}.png")})
        numeric = [j for j, f in enumerate(factors) if not f.categorical]
        cons, note = _constraints_drawn(campaign)
        for i, j in _pairs(resp, names, analysis_alpha(campaign, analysis), numeric):
            for at, here, rows, tail in _levels_drawn(factors, ref, frame):
                pts = rows[[names[i], names[j]]].to_numpy(dtype=float) if not rows.empty else None
                tag, where = f"{file_stem(names[i])}_{file_stem(names[j])}{tail}", plots.at_levels(factors, at)
                for kind, fn, args in (("surface", plots.surface, (at, u, optimum and here, *cons)),
                                       ("contours", plots.contour, (at, u, pts, optimum and here, *cons))):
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


def _optimum_figures(campaign, analysis: dict | None, optimum: dict, best: dict, figs: _Figures,
                     ref: np.ndarray) -> list[dict]:
    """Each goal's desirability ramp, and the overall desirability over the two most influential factors."""
    factors, names = campaign.factors, campaign.factor_names
    units = {r.name: r.units for r in campaign.responses}
    out = []
    for r, g in optimum["goals"].items():
        if g["goal"] == "none":
            continue
        out.append({"title": f"{r}: desirability", "path": figs.save(
            plots.desirability_ramp, (g, r, best["predicted"][r]["mean"], units.get(r, "")),
            f"desirability_{file_stem(r)}.png")})
    if len([f for f in factors if not f.categorical]) >= 2 and analysis:
        score = np.zeros(len(names))
        for r in optimum["goals"]:
            if r in analysis["responses"]:
                order = _influential(analysis["responses"][r], names,
                                     [j for j, f in enumerate(factors) if not f.categorical])
                for rank, j in enumerate(order):
                    score[j] += len(names) - rank
        score[[j for j, f in enumerate(factors) if f.categorical]] = -1  # a level is no axis
        i, j = sorted(np.argsort(score)[::-1][:2])
        b = (factors[i].decode(ref[i]), factors[j].decode(ref[j]))
        cons, note = _constraints_drawn(campaign)
        out.append({"title": f"overall desirability{note.format('hatched')}", "path": figs.save(
            plots.desirability_contour, (analysis["responses"], optimum["goals"], factors, i, j, ref, b, *cons),
            "desirability_overall.png")})
    return out


def _graphical_figures(campaign, analysis: dict | None, optimum: dict, figs: _Figures, ref: np.ndarray) -> list[dict]:
    """Graphical optimisation: the overlay plot of every pair of factors (where every constrained response meets
    its goal's limits, the other factors at the optimum), and the Pareto front of optimum.json."""
    factors, names = campaign.factors, campaign.factor_names
    out = []
    constrained = [r for r, g in optimum["goals"].items() if g["goal"] != "none"]
    if analysis and constrained:
        region = optimum.get("region", {})
        shape = (region.get("radius"), float(region.get("half_width") or 1.0))
        cons, note = _constraints_drawn(campaign)
        for i, j in combinations([j for j, f in enumerate(factors) if not f.categorical], 2):
            tag = f"{file_stem(names[i])}_{file_stem(names[j])}"
            out.append({"title": f"overlay {names[i]} x {names[j]}{note.format('hatched')}", "path": figs.save(
                plots.overlay, (analysis["responses"], optimum["goals"], factors, i, j, ref, *shape, *cons),
                f"overlay_{tag}.png")})
    if optimum.get("pareto"):
        out.append({"title": "Pareto front of the fitted responses", "path": figs.save(
            plots.pareto_plot, (optimum, {r.name: r.units for r in campaign.responses}), "pareto_front.png")})
    return out


#: rows of the report's run tables at the most (the design in run order, the runs that did not succeed): past
#: them the report says how many more runs.csv lists (a campaign of 100,000 flights would otherwise render a
#: page of 100,000 rows, and hold them all in memory to do it)
SHOWN_RUNS = 2_000


def _runs_context(campaign, frame) -> dict:
    """The run counts, the runs that did not succeed, and the design table (at most :data:`SHOWN_RUNS` rows
    of each)."""
    names = campaign.factor_names
    if frame.empty:
        return {"counts": {}, "failed": [], "n_failed": 0, "design_cols": [], "design_rows": [], "n_design": 0}
    if campaign.augmentation is not None and not frame.empty:
        frame = frame.assign(block=block_numbers(campaign, frame["std_order"]))
    cols = ["run_order", "std_order", "block", "scenario"] + names + [f"{n}_coded" for n in names] + \
        [r for r in campaign.response_names if r in frame.columns] + ["status"]
    cols = [c for c in cols if c in frame.columns]
    bad = frame[frame.status != RunStatus.OK]
    return {"counts": frame["status"].value_counts().to_dict(),
            "failed": bad[["run_id", "status", "error"]].head(SHOWN_RUNS).to_dict("records"), "n_failed": len(bad),
            "design_cols": cols, "n_design": len(frame),
            "design_rows": frame.sort_values("run_order")[cols].head(SHOWN_RUNS).to_dict("records")}


def _evaluation_context(evaluation: dict | None, figs: _Figures) -> dict:
    """The design evaluation's section: the stored evaluation, its terms' rows and its FDS figure."""
    if not evaluation:
        return {"evaluation": None, "eval_rows": [], "eval_fig": None}
    rows = []
    for t in evaluation["terms"]:
        pw = (evaluation["power"] or {}).get(t) or {}
        rows.append({"term": t, "se": evaluation["std_error"][t], "vif": evaluation["vif"].get(t),
                     "intercept": t not in evaluation["vif"],
                     "power": [None if pw.get(r) is None else 100 * pw[r] for r in ("0.5", "1", "2")]})
    h = evaluation["leverage"]
    return {"evaluation": evaluation, "eval_rows": rows,
            "eval_leverage": {"min": min(h), "mean": sum(h) / len(h), "max": max(h)} if h else None,
            "eval_fig": figs.save(plots.fds, (evaluation,), "fraction_of_design_space.png")}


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


#: plotly.js, written beside the figures of a report whose surfaces are interactive
PLOTLY_FILE = "figures/plotly.min.js"


@dataclasses.dataclass(frozen=True)
class Report:
    """A campaign report as :func:`render_report` makes it: its files (name relative to the output folder ->
    text or PNG bytes; nothing written yet), each figure's inputs hash, and how many figures were drawn now
    and how many read back unchanged from their files."""

    files: dict
    figure_hashes: dict
    redrawn: int = 0
    reused: int = 0

    def summary(self) -> str:
        return f"{len(self.files)} files; {self.redrawn} figures redrawn, {self.reused} reused"

    def to_dict(self) -> dict:
        return {"files": sorted(self.files), "figure_hashes": dict(self.figure_hashes), "redrawn": self.redrawn,
                "reused": self.reused}


def render(campaign, frame, out: Path, analysis: dict | None, optimum: dict | None = None, *args, **options) -> dict:
    """The campaign report's files (:func:`render_report`'s ``files``, with its arguments), every figure drawn
    unless ``previous`` is given."""
    return render_report(campaign, frame, out, analysis, optimum, *args, **options).files


def render_report(campaign, frame, out: Path, analysis: dict | None, optimum: dict | None = None,
                  confirmation: dict | None = None, formats=("html", "md"), validation=None,
                  steepest: dict | None = None, quiet: bool = True, figures: bool = True,
                  evaluation: dict | None = None, previous: dict | None = None) -> Report:
    """The campaign report, from what the earlier steps stored.

    Parameters
    ----------
    campaign : FrozenSpec
        The campaign's parts (:class:`rsm_tune.frozen.FrozenSpec`).
    frame : DataFrame
        The stored runs (``Store.frame()``).
    out : Path
        The campaign output folder.
    analysis, optimum, confirmation : dict or None
        The contents of analysis.json, optimum.json and confirmation.json (written by
        :mod:`rsm_tune.workflow`'s steps).
    formats : iterable of {"html", "md"}
    validation : ValidationResult, dict or None
        The held-out validation (or validation.json's content, read as one).
    steepest : dict or None
        The content of steepest.json (a path that ``rsm-tune steepest --run`` ran).
    quiet : bool
        No progress bar while the figures are drawn.
    figures : bool
        Draw the figures; without them (``RSM_TUNE_FIGURES=off``) the report has none and lists none.
    evaluation : dict or None
        The content of evaluation.json (the design's evaluation, :mod:`rsm_tune.evaluation`): its section
        and its fraction-of-design-space figure.
    previous : dict or None
        Figure name (``figures/x.png``) -> the inputs hash it was drawn from, for the figures whose files
        under ``out`` are as they were written (:meth:`rsm_tune.outputs.Outputs.figure_hashes`): a figure
        whose hash is unchanged is read back from its file instead of drawn again.

    Returns
    -------
    Report
        The files (nothing is written here), each figure's inputs hash, and the figures redrawn and reused.
    """
    figs = _Figures()
    names = campaign.factor_names
    if isinstance(validation, dict):
        validation = ValidationResult.from_dict(validation)
    js = interactive.plotly_js() if figures and "html" in formats else None
    best = optimum["solutions"][0] if optimum and optimum.get("solutions") else None
    ref = np.array([best["factors_coded"][n] for n in names]) if best else np.zeros(len(names))
    ctx = {
        "c": campaign, "spec": campaign.spec, "factors": campaign.factors, "names": names,
        "responses": _response_entries(campaign, frame, analysis, figs, ref, best is not None, js is not None),
        "optimum": optimum, "best": best,
        "opt_figs": _optimum_figures(campaign, analysis, optimum, best, figs, ref) if optimum and best else [],
        "graphical_figs": _graphical_figures(campaign, analysis, optimum, figs, ref) if optimum and best else [],
        "confirmation": confirmation, "validation": validation, "steepest": steepest,
        "units": {r.name: r.units for r in campaign.responses},
        "w": scenario_words(campaign.fixed), "planner": bool(campaign.fixed.get("workshop")),
        "alpha": analysis_alpha(campaign, analysis),
        "answer": _answer(campaign, analysis, optimum, confirmation, validation),
        "ref_label": "the optimum" if best else "the design centre",
        "outside": outside_levels(campaign.design, campaign.factors), "n_runs": len(frame),
        "executor": campaign.spec.executor, "analysis_claims": (analysis or {}).get("claims", []),
        **_runs_context(campaign, frame),
        **_evaluation_context(evaluation, figs),
    }
    interactive_used = js is not None and any("interactive" in f for e in ctx["responses"] for f in e["figures"])
    ctx["plotly_js"] = PLOTLY_FILE if interactive_used else None
    if not figures:
        ctx["opt_figs"], ctx["eval_fig"], ctx["graphical_figs"] = [], None, []
        for entry in ctx["responses"]:
            entry["figures"] = []
        return Report(_texts(ctx, formats), {})
    files, texts = figs.draw(quiet, out, previous, meanwhile=lambda: _texts(ctx, formats))  # while they draw
    if interactive_used and "html" in formats:
        # a file beside the figures, not inlined: every report's copy is the same blob in git, and the page
        # still works offline
        files[PLOTLY_FILE] = js
    return Report({**files, **texts}, figs.figure_hashes, figs.redrawn, figs.reused)


def _texts(ctx: dict, formats) -> dict[str, str]:
    """report.html and report.md (those of ``formats``) from the templates' context."""
    files = {}
    if "html" in formats:
        files["report.html"] = _env().get_template("campaign.html.j2").render(**ctx)
    if "md" in formats:
        files["report.md"] = _env(markdown=True).get_template("campaign.md.j2").render(**ctx)
    return files
