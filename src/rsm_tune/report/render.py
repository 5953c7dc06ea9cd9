"""Campaign reports: DIR/report.html (Jinja2, autoescaped) and DIR/report.md, figures under DIR/figures/.

The report reads what earlier steps stored (the runs, analysis.json,
optimum.json, confirmation.json) and computes nothing new beyond evaluating the
stored equations for its figures.  With plotly installed (the ``plotly`` extra)
the HTML report's surfaces are interactive (:mod:`rsm_tune.report.interactive`,
plotly.js written once beside the figures, figures/plotly.min.js, so that the page works offline); report.md keeps
the PNGs.  Each figure has its own inputs hash (:mod:`rsm_tune.report.figuretasks`): a report made again draws only
the figures whose hash changed, and reads the others back from their files.

This module assembles the report (:func:`render_report`, its run tables and design evaluation); which
figures it draws is :mod:`rsm_tune.report.campaignfigures`'s, its answer box :mod:`rsm_tune.report.answer`'s
and its templates' environments :mod:`rsm_tune.report.templating`'s.
"""
from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np
from markupsafe import Markup, escape

from ..analysis import block_numbers
from ..confirm import Confirmation
from ..contracts import RunStatus
from ..evaluation import DesignEvaluation
from ..factors import outside_levels
from ..optimum import Optimum
from ..steepest import SteepestPath
from ..store import frame_records
from ..storedanalysis import StoredAnalysis, stored_analysis
from ..summary import scenario_words
from ..validationresult import validation_result
from . import interactive
from .answer import _answer, analysis_alpha
from .campaignfigures import _graphical_figures, _optimum_figures, _response_entries
from .figuretasks import _Figures
from .templating import _env, _mdcell, _num_cells, _nums

#: rows of the report's run tables at the most (the design in run order, the runs that did not succeed): past
#: them the report says how many more runs.csv lists (a campaign of 100,000 flights would otherwise render a
#: page of 100,000 rows, and hold them all in memory to do it)
SHOWN_RUNS = 2_000


def _runs_context(campaign, frame) -> dict:
    """The run counts, the runs that did not succeed, and the design table (at most :data:`SHOWN_RUNS` rows
    of each)."""
    names = campaign.factor_names
    if frame.empty:
        return {"counts": {}, "failed": [], "n_failed": 0, "design_cols": [], "design_rows": [], "n_design": 0,
                **_design_cells([], [])}
    if campaign.augmentation is not None and not frame.empty:
        frame = frame.assign(block=block_numbers(campaign, frame["std_order"]))
    cols = ["run_order", "std_order", "block", "scenario"] + names + [f"{n}_coded" for n in names] + \
        [r for r in campaign.response_names if r in frame.columns] + ["status"]
    cols = [c for c in cols if c in frame.columns]
    bad = frame[frame.status != RunStatus.OK]
    rows = frame_records(frame.sort_values("run_order").head(SHOWN_RUNS)[cols])
    return {"counts": frame["status"].value_counts().to_dict(),
            "failed": bad[["run_id", "status", "error"]].head(SHOWN_RUNS).to_dict("records"), "n_failed": len(bad),
            "design_cols": cols, "n_design": len(frame), "design_rows": rows, **_design_cells(rows, cols)}


def _design_cells(rows: list[dict], cols: list[str]) -> dict:
    """The design table's rows as the templates wrote them a cell at a time (``num`` each; in Markdown
    ``mdcell`` too, the page's text filter then run over them all, which reads them as it read each cell):
    ``design_html`` and ``design_md``."""
    if not rows or not cols:
        return {"design_html": Markup("<tr></tr>" * len(rows)), "design_md": "| \n" * len(rows)}
    texts = [_column_cells([r[c] for r in rows]) for c in cols]  # a column at a time: numbers need no escape
    html = [t if plain else [str(escape(v)) for v in t] for t, plain in texts]
    md = [t if plain else [_mdcell(v) for v in t] for t, plain in texts]
    return {"design_html": Markup("".join("<tr><td>" + "</td><td>".join(row) + "</td></tr>" for row in zip(*html))),
            "design_md": "".join("| " + " | ".join(row) + " | \n" for row in zip(*md))}


def _column_cells(values: list) -> tuple[list[str], bool]:
    """A design column's cells as ``num`` writes each, and whether they are all numbers (whose text has nothing to
    escape in HTML or Markdown)."""
    kinds = set(map(type, values))
    return _num_cells(values), kinds <= {float} or kinds <= {int}


def _evaluation_context(evaluation: DesignEvaluation | None, figs: _Figures, campaign_name: str) -> dict:
    """The design evaluation's section: the stored evaluation, its terms' rows and its FDS figure."""
    if evaluation is None:
        return {"evaluation": None, "eval_rows": [], "eval_fig": None}
    rows = []
    for t in evaluation.terms:
        pw = (evaluation.power or {}).get(t) or {}
        rows.append({"term": t, "se": evaluation.std_error[t], "vif": evaluation.vif.get(t),
                     "intercept": t not in evaluation.vif,
                     "power": [None if pw.get(r) is None else 100 * pw[r] for r in ("0.5", "1", "2")]})
    h = evaluation.leverage
    # the figure takes evaluation.json's content again (its inputs hash is of the stored JSON)
    stored = {"campaign": campaign_name, **evaluation.to_dict()}
    return {"evaluation": evaluation, "eval_rows": rows,
            "eval_leverage": {"min": min(h), "mean": sum(h) / len(h), "max": max(h)} if h else None,
            # every run's, as the templates' num(3) writes each (a loop a run in a template costs ten times more)
            "eval_leverage_by_run": _nums(h, 3),
            "eval_fig": figs.save("fds", (stored,), "fraction_of_design_space.png")}


def _typed(analysis, optimum, confirmation, validation, steepest) -> tuple:
    """The stored results as the report reads them: a :class:`StoredAnalysis`, an :class:`Optimum`, a
    :class:`Confirmation`, a :class:`ValidationResult` and a :class:`SteepestPath` (each given so, or as its file's
    mapping), or None."""
    return (stored_analysis(analysis), _read_back(optimum, Optimum), _read_back(confirmation, Confirmation),
            None if validation is None else validation_result(validation), _read_back(steepest, SteepestPath))


def _read_back(data, kind):
    """``data`` as a ``kind`` (a result with ``from_dict``): given so, or as its file's mapping; None for none or
    an empty mapping."""
    if data is None or isinstance(data, kind):
        return data
    return kind.from_dict(data) if data else None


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


def render(campaign, frame, out: Path, analysis: StoredAnalysis | dict | None, optimum: Optimum | dict | None = None,
           *args, **options) -> dict:
    """The campaign report's files (:func:`render_report`'s ``files``, with its arguments), every figure drawn
    unless ``previous`` is given."""
    return render_report(campaign, frame, out, analysis, optimum, *args, **options).files


def render_report(campaign, frame, out: Path, analysis: StoredAnalysis | dict | None,
                  optimum: Optimum | dict | None = None,
                  confirmation: Confirmation | dict | None = None, formats=("html", "md"), validation=None,
                  steepest: SteepestPath | dict | None = None, quiet: bool = True, figures: bool = True,
                  evaluation: DesignEvaluation | dict | None = None, previous: dict | None = None) -> Report:
    """The campaign report, from what the earlier steps stored.

    Parameters
    ----------
    campaign : FrozenSpec
        The campaign's parts (:class:`rsm_tune.frozen.FrozenSpec`).
    frame : DataFrame
        The stored runs (``Store.frame()``).
    out : Path
        The campaign output folder.
    analysis : StoredAnalysis, dict or None
        analysis.json read back (or its content, read as one).
    optimum : Optimum, dict or None
        optimum.json read back (or its content, read as one).
    confirmation : Confirmation, dict or None
        confirmation.json read back (or its content, read as one).
    formats : iterable of {"html", "md"}
    validation : ValidationResult, dict or None
        The held-out validation (or validation.json's content, read as one).
    steepest : SteepestPath, dict or None
        steepest.json read back, or its content (a path that ``rsm-tune steepest --run`` ran).
    quiet : bool
        No progress bar while the figures are drawn.
    figures : bool
        Draw the figures; without them (``RSM_TUNE_FIGURES=off``) the report has none and lists none.
    evaluation : DesignEvaluation, dict or None
        evaluation.json read back, or its content (:mod:`rsm_tune.evaluation`): its section and its FDS figure.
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
    analysis, optimum, confirmation, validation, steepest = _typed(analysis, optimum, confirmation, validation,
                                                                   steepest)
    js = interactive.plotly_js() if figures and "html" in formats else None
    best = optimum.best if optimum is not None and optimum.solutions else None
    ref = np.array([best.factors_coded[n] for n in names]) if best else np.zeros(len(names))
    ctx = {
        "c": campaign, "spec": campaign.spec, "factors": campaign.factors, "names": names,
        "responses": _response_entries(campaign, frame, analysis, figs, ref, best is not None, js is not None),
        "optimum": optimum, "best": best,
        "opt_figs": _optimum_figures(campaign, analysis, optimum, best, figs, ref) if best else [],
        "graphical_figs": _graphical_figures(campaign, analysis, optimum, figs, ref) if best else [],
        "confirmation": confirmation, "validation": validation, "steepest": steepest,
        "units": {r.name: r.units for r in campaign.responses},
        "w": scenario_words(campaign.fixed), "planner": bool(campaign.fixed.get("workshop")),
        "alpha": analysis_alpha(campaign, analysis),
        "answer": _answer(campaign, analysis, optimum, confirmation, validation),
        "ref_label": "the optimum" if best else "the design centre",
        "outside": outside_levels(campaign.design, campaign.factors), "n_runs": len(frame),
        "executor": campaign.spec.executor,
        "analysis_claims": (analysis.claims if analysis is not None else None) or [],
        **_runs_context(campaign, frame),
        **_evaluation_context(_read_back(evaluation, DesignEvaluation), figs, campaign.name),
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
