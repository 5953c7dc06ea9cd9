"""The folder's steps after the runs, each a :class:`rsm_tune.pipeline.Step` over a :class:`StepContext`.

:data:`ANALYSIS_STEPS` (analysis, optimum, confirmation, validation, tuned,
evaluation, report) is what ``rsm-tune run`` runs through one
:class:`rsm_tune.pipeline.Pipeline` (:mod:`rsm_tune.workflow`): a step whose
inputs did not change says ``up to date`` and leaves its files as they are.  The
folder commands (``optimize``, ``confirm``, ``validate``, ``report``,
``steepest --run``) run the steps they need through the functions at the end
(:func:`optimize_step`, ...).
"""
from __future__ import annotations

import time
from dataclasses import replace
from functools import partial

from .confirm import Confirmation, confirm
from .evaluation import evaluate_campaign
from .flightlimits import campaign_limits
from .frozen import content_hash
from .heldout import SCHEDULED, heldout_scenarios, validation_points, validation_runs
from .optimize import optimize_campaign
from .optimum import Optimum
from .outputs import figures_wanted, json_text, phase, read_json
from .pipeline import Made, Pipeline, Step
from .reference import relative_frame, run_reference
from .runner import run_pending
from .runtime import scheduled_gains
from .scheduling import build_schedule
from .stepcontext import (
    StepContext,
    _fit_line,
    _has_goals,
    _of_another_optimum,
    _replaced_goals,
    _validated_point,
    _validation_labels,
)
from .storedanalysis import StoredAnalysis
from .summary import scenario_words
from .targets import check_runs
from .tuned import confirms, tuned_text
from .validation import validation_stats
from .validationresult import ValidationResult, validation_line


class AnalysisStep(Step):
    """Fit every response; DIR/analysis.json."""

    name, writes = "analysis", ("analysis.json",)

    def inputs(self) -> str:
        return self.ctx.inputs("analysis")

    def reuse(self) -> str:
        return "analysis.json: up to date (" + _fit_line(read_json(self.ctx.out / "analysis.json")) + ")"

    def make(self) -> Made:
        phase(f"analysing {len(self.ctx.spec.response_names)} response(s)", self.ctx.quiet)
        data = self.ctx.analysis.to_dict()
        return Made({"analysis.json": json_text(data)}, "analysis.json: " + _fit_line(data))


class OptimumStep(Step):
    """Optimise the fitted models; DIR/optimum.json.  ``overrides``: goals, importance, starts and seed of
    ``rsm-tune optimize`` (None: ``rsm-tune run``, the campaign file's goals)."""

    name, reads, writes = "optimum", ("analysis.json",), ("optimum.json",)

    def __init__(self, ctx: StepContext, pipeline: Pipeline, overrides: dict | None = None):
        super().__init__(ctx, pipeline)
        self.overrides = overrides

    def left_out(self) -> str | None:
        if not _has_goals(self.ctx.spec) and not (self.overrides or {}).get("overrides"):
            return "no response has a goal"
        return None

    def inputs(self) -> str:
        if self.overrides is None:  # `rsm-tune run`: the campaign file's goals, whatever `optimize --goal` gave
            _replaced_goals(self.ctx)
        return self.ctx.inputs("optimum", self.overrides or {})

    def reuse(self) -> str:
        self.ctx.optimum = replace(read_json(self.ctx.out / "optimum.json", Optimum.from_dict),
                                   units=self.ctx.spec.response_units)  # for its summary: seconds in ms
        return self._line("up to date")

    def make(self) -> Made:
        ctx, c, over = self.ctx, self.ctx.spec, self.overrides or {}
        starts = over.get("starts", c.spec.optimize.starts if c.spec.optimize else 20)
        phase(f"optimising desirability ({starts} random starts and the design points)", ctx.quiet)
        ctx.optimum = optimize_campaign(c, ctx.analysis.fits, **over,
                                        flights={r: ctx.analysis.flight_fits(r) for r in c.over})
        if c.spec.optimize and c.spec.optimize.schedule:
            ctx.optimum = replace(ctx.optimum, schedule=build_schedule(c, ctx.analysis, ctx.optimum))
        return Made({"optimum.json": json_text(ctx.optimum.to_dict())}, self._line("written"))

    def _line(self, state: str) -> str:
        optimum = self.ctx.optimum
        fx = ", ".join(f"{k} = {v if isinstance(v, str) else format(v, '.4g')}"
                       for k, v in optimum.best.factors_actual.items())
        edge = [e["factor"] for e in optimum.verdict.get("at_limits", [])]
        at_edge = f" (at a limit of the box: {', '.join(edge)}; see the report for the next step)" if edge else ""
        return f"optimum.json: {state}: D = {optimum.best.desirability['overall']:.4f} at {fx}{at_edge}"


class ConfirmationStep(Step):
    """The campaign's confirmation runs at the best solution (``runs`` of them: None, the campaign's);
    DIR/confirmation.json."""

    name, reads, writes = "confirmation", ("optimum.json",), ("confirmation.json",)

    def __init__(self, ctx: StepContext, pipeline: Pipeline, runs: int | None = None):
        super().__init__(ctx, pipeline)
        c = ctx.spec
        self.n = runs or (c.spec.confirm.runs if c.spec.confirm else None)

    def left_out(self) -> str | None:
        if not self.n:
            return "the campaign asks for no confirmation runs"
        return "no optimum" if self.ctx.optimum is None else None

    def inputs(self) -> str:
        self.parts = (self.ctx.sha("optimum.json"), self.n)
        return self.ctx.inputs("confirmation", *self.parts, self.ctx.store.digest("confirm"))

    def current(self) -> bool:
        return not self.ctx.store.pending("confirm")

    def reuse(self) -> str:
        self.ctx.confirmation = replace(read_json(self.ctx.out / "confirmation.json", Confirmation.from_dict),
                                        units=self.ctx.spec.response_units)
        return self._line("up to date", 0)

    def make(self) -> Made:
        ctx, c = self.ctx, self.ctx.spec
        started = time.time()
        ctx.confirmation = confirm(c, ctx.runtime.seeded, ctx.store, ctx.analysis.fits,
                                   ctx.optimum.best.factors_actual, self.n, ctx.executor, quiet=ctx.quiet,
                                   goals={k: g.goal for k, g in ctx.optimum.goals.items()},
                                   limits=campaign_limits(c) or None)
        executed = ctx.store.executed_since(started, "confirm")
        return Made({"confirmation.json": json_text(ctx.confirmation.to_dict())},
                    self._line(f"{self.n} run(s)", executed),
                    inputs=ctx.inputs("confirmation", *self.parts, ctx.store.digest("confirm")))

    def _line(self, state: str, executed: int) -> str:
        self.ctx.executed += executed
        self.ctx.reused += self.n * max(1, len(self.ctx.spec.scenarios)) - executed
        verdicts = [f"{k} {v.verdict}" for k, v in self.ctx.confirmation.responses.items()]
        return f"confirmation.json: {state}: " + ", ".join(verdicts)


class ValidationStep(Step):
    """Plan the tuned point, the defaults and the baselines on the held-out flights; DIR/validation.json."""

    name, reads, writes = "validation", ("optimum.json", "validation.json"), ("validation.json",)

    def left_out(self) -> str | None:
        if self.ctx.spec.spec.validation is None:
            return "the campaign has no validation section"
        return "no optimum" if self.ctx.optimum is None else None

    def inputs(self) -> str:
        ctx, c = self.ctx, self.ctx.spec
        self.scenarios = heldout_scenarios(c, ctx.default_sampler, ctx.store)
        self.point = _validated_point(ctx)
        points = validation_points(c, ctx.runtime.target, self.point)
        self.scheduled = scheduled_gains(ctx.runtime, ctx.optimum, self.scenarios)
        self.points = {**points, SCHEDULED: {}} if self.scheduled else points
        self.table = validation_runs(c, ctx.runtime.seeded, {k: v for k, v in self.points.items() if k != SCHEDULED},
                                     self.scenarios, self.scheduled)
        self.parts = (ctx.sha("optimum.json"), list(self.table["key"]))
        return ctx.inputs("validation", *self.parts, ctx.store.digest("validate"), heldout=True)

    def current(self) -> bool:
        return not self.ctx.store.pending("validate", failed=False)

    def reuse(self) -> str:
        self.ctx.validation = read_json(self.ctx.out / "validation.json", ValidationResult.from_dict)
        self.ctx.reused += len(self.table)
        return "validation.json: up to date (" + validation_line(self.ctx.validation) + ")"

    def make(self) -> Made:
        ctx, c, scenarios = self.ctx, self.ctx.spec, self.scenarios
        phase(f"validating on {len(scenarios)} held-out flight(s)", ctx.quiet)
        check_runs(ctx.runtime.target(), c.recorded_names, _validation_labels(self.table), str(c.path))
        runs = ctx.store.sync_keyed(self.table, kind="validate", base=c.folder)
        pending = ctx.store.pending_runs(dict(zip(runs["run_id"], runs["params"])), "validate", failed=False)
        run_pending(ctx.store, pending, c.spec.target, str(c.folder), c.recorded_names, ctx.executor,
                    c.spec.timeout_s, c.spec.retries, quiet=ctx.quiet, desc="validate")
        made, n_ref = run_reference(c, ctx.runtime.seeded, ctx.store, scenarios, ctx.executor, ctx.quiet)
        ctx.executed += len(pending) + made
        ctx.reused += len(self.table) - len(pending) + n_ref - made
        frame = relative_frame(c, ctx.runtime.seeded, ctx.store, "validate", scenarios)
        ctx.validation = validation_stats(frame, self.points,
                                          scenarios, c.per_run_names, list(ctx.optimum.goals.values()),
                                          ctx.analysis.fits, self.point, c.response_units,
                                          scenario_words(c.fixed)["flight"], c.spreads, campaign_limits(c),
                                          c.spec.validation.equivalence, self.scheduled)
        return Made({"validation.json": json_text(ctx.validation.to_dict())},
                    f"validation.json: {len(pending)} run(s) on {len(scenarios)} held-out flight(s) ("
                    + validation_line(ctx.validation) + ")",
                    inputs=ctx.inputs("validation", *self.parts, ctx.store.digest("validate"), heldout=True))


class TunedStep(Step):
    """DIR/tuned.yaml from the optimum (and its confirmation, when made at that point)."""

    name, reads, writes = "tuned", ("optimum.json", "confirmation.json"), ("tuned.yaml",)

    def left_out(self) -> str | None:
        return "no optimum" if self.ctx.optimum is None else None

    def inputs(self) -> str:
        ctx, factors = self.ctx, self.ctx.spec.factors
        if ctx.confirmation is None and (ctx.out / "confirmation.json").exists():
            saved = read_json(ctx.out / "confirmation.json", Confirmation.from_dict)
            ctx.confirmation = saved if confirms(saved, ctx.optimum, factors) else None
        self.conf = ctx.confirmation if confirms(ctx.confirmation, ctx.optimum, factors) else None
        self.date = ctx.store.results_date()
        # the campaign's content hash, which tuned.yaml's provenance holds: a world's or a fixed file's content
        # (or how it is read) can move it while the campaign file and the runs stay the same
        return ctx.inputs("tuned", ctx.sha("optimum.json"), self.conf.to_dict() if self.conf else None, self.date,
                          content_hash(ctx.spec))

    def make(self) -> Made:
        names = self.ctx.store.get_meta("parameter_names")  # recorded by `run`, which imported the target anyway
        text = tuned_text(self.ctx.spec, self.ctx.optimum, self.conf, self.date, names, self.ctx.runtime.target)
        return Made({"tuned.yaml": text}, "tuned.yaml: written" + (" (with its confirmation)" if self.conf else ""))


class EvaluationStep(Step):
    """DIR/evaluation.json: the design's evaluation before its runs (:mod:`rsm_tune.evaluation`; what
    ``rsm-tune evaluate --format json`` prints), for the report; it depends on the campaign alone, and says
    nothing."""

    name, writes = "evaluation", ("evaluation.json",)

    def inputs(self) -> str:
        return self.ctx.inputs("evaluation", kind="")

    def reuse(self) -> None:
        return None

    def make(self) -> Made:
        data = {"campaign": self.ctx.spec.name, **evaluate_campaign(self.ctx.spec).to_dict()}
        return Made({"evaluation.json": json_text(data)})


#: the files the report reads, those that exist
REPORT_READS = ("analysis.json", "optimum.json", "confirmation.json", "validation.json", "steepest.json",
                "evaluation.json")


class ReportStep(Step):
    """DIR/report.html and DIR/report.md (and their figures) from what the earlier steps stored.

    A figure whose own inputs hash (:func:`rsm_tune.report.render.render_report`) and file are unchanged is
    reused, even when the step is forced; ``redraw`` (``rsm-tune report --force``) draws every one again.
    """

    name, reads, writes = "report", REPORT_READS, ("report.html", "report.md")

    def __init__(self, ctx: StepContext, pipeline: Pipeline, formats=("html", "md"), redraw: bool = False):
        super().__init__(ctx, pipeline)
        self.formats, self.redraw = tuple(formats), redraw

    def inputs(self) -> str:
        ctx = self.ctx
        self.names = [n for n in self.reads if (ctx.out / n).exists()]
        self.figures = figures_wanted()
        # whether plotly is installed is not an input: a report made with its interactive surfaces stays up to
        # date in a clone without the extra (the main job needs none), and `--force` redraws it after installing it
        drawn = [] if self.figures else ["no figures"]
        return ctx.inputs("report", {n: ctx.sha(n) for n in self.names}, list(self.formats), *drawn, kind=None,
                          heldout=True)

    def reuse(self) -> str:
        return ", ".join(f"report.{f}" for f in self.formats) + ": up to date"

    def make(self) -> Made:
        from .report.render import render_report  # matplotlib and Jinja2 load only when a report is drawn
        ctx = self.ctx
        phase("drawing the report's figures", ctx.quiet)
        # the report reads analysis.json: the fits go first (made again if asked); a full collection for their
        # cycles cost 60 ms a report and kept 20 MB of 510 at 100,000 runs (benchmarks/scale.py), so none is asked
        ctx._analysis = None
        load = {n: read_json(ctx.out / n) for n in self.names}
        self.stale = _of_another_optimum(load, ctx.spec.factors)
        frame = relative_frame(ctx.spec, ctx.runtime.seeded, ctx.store, keep=False).drop(  # the last to read it
            columns=["params", "worker"], errors="ignore")  # unshown
        analysis, optimum, validation = (load.get(n) for n in ("analysis.json", "optimum.json", "validation.json"))
        self.drawn = render_report(ctx.spec, frame, ctx.out, analysis and StoredAnalysis.from_dict(analysis),
                                   optimum and Optimum.from_dict(optimum), load.get("confirmation.json"), self.formats,
                                   validation=validation and ValidationResult.from_dict(validation),
                                   steepest=load.get("steepest.json"), quiet=ctx.quiet, figures=self.figures,
                                   evaluation=load.get("evaluation.json"),
                                   previous=None if self.redraw else self.outputs.figure_hashes("report"))
        others = tuple(f"report.{f}" for f in ("html", "md") if f not in self.formats)  # a --format not asked for
        return Made(self.drawn.files, keep=others, figures=self.drawn.figure_hashes)

    def said(self, made: Made, changed: list[str]) -> str:
        drawn = self.drawn
        reports = ", ".join(n for n in ("report.html", "report.md") if n in drawn.files)
        left = f"; left out, made at an earlier optimum: {', '.join(self.stale)}" if self.stale else ""
        drew = f"; {drawn.redrawn} figures redrawn, {drawn.reused} reused" if drawn.figure_hashes else ""
        return f"{reports}: written ({len(drawn.files)} files, {len(changed)} changed{drew}{left})"


#: Steps after the runs, in order (``rsm-tune run``).
ANALYSIS_STEPS: list = [AnalysisStep, OptimumStep, ConfirmationStep, ValidationStep, TunedStep, EvaluationStep,
                        ReportStep]


def run_steps(ctx: StepContext, steps) -> list[str]:
    """Run ``steps`` over the campaign folder of ``ctx`` (its manifest, under the lock its store holds)."""
    return Pipeline(steps, ctx.out, ctx.force, outputs=ctx.outputs).run(ctx)


def _one(ctx: StepContext, step) -> str | None:
    notes = run_steps(ctx, [step])
    return notes[0] if notes else None


def optimize_step(ctx: StepContext, overrides: dict | None = None) -> str | None:
    """:class:`OptimumStep` alone (``overrides``: those of ``rsm-tune optimize``); its line or None."""
    return _one(ctx, partial(OptimumStep, overrides=overrides))


def confirm_step(ctx: StepContext, runs: int | None = None) -> str | None:
    """:class:`ConfirmationStep` alone (``runs`` confirmation runs); its line or None."""
    return _one(ctx, partial(ConfirmationStep, runs=runs))


def validation_step(ctx: StepContext) -> str | None:
    """:class:`ValidationStep` alone; its line or None."""
    return _one(ctx, ValidationStep)


def tuned_step(ctx: StepContext) -> str | None:
    """:class:`TunedStep` alone; its line or None."""
    return _one(ctx, TunedStep)


def evaluation_step(ctx: StepContext) -> None:
    """:class:`EvaluationStep` alone."""
    run_steps(ctx, [EvaluationStep])


def report_step(ctx: StepContext, formats=("html", "md"), redraw: bool = False) -> str:
    """The design's evaluation (written first when out of date), then :class:`ReportStep`; the report's line."""
    return run_steps(ctx, [EvaluationStep, partial(ReportStep, formats=formats, redraw=redraw)])[-1]

