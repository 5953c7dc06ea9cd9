"""The whole loop of ``rsm-tune run``: store, runs, then analysis, optimisation, confirmation, report.

This module makes the runs (the design's and the reference's), then runs the
folder's steps (:data:`ANALYSIS_STEPS`: analysis, optimum, confirmation,
validation, tuned, evaluation, report; each a :class:`rsm_tune.pipeline.Step`
over a :class:`StepContext`) through one :class:`rsm_tune.pipeline.Pipeline`:
a step whose inputs did not change says ``up to date`` and leaves its files as
they are.  The folder commands (``optimize``, ``confirm``, ``validate``,
``report``, ``steepest --run``) run the steps they need through the functions
at the end (:func:`optimize_step`, ...).
"""
from __future__ import annotations

import gc
import math
import os
import sys
import time
from dataclasses import dataclass, field, replace
from functools import partial
from pathlib import Path

import yaml

from .analysis import Analysis, analyze_campaign
from .analysisoptions import AnalysisChanges
from .campaign import (  # noqa: F401 - adopt_augmentation: imported from here before it moved
    Campaign,
    adopt_augmentation,
    open_campaign,
)
from .confirm import Confirmation, confirm
from .contracts import RunStatus
from .evaluation import evaluate_campaign
from .executors import ExecutorSettings, executor_settings
from .flightlimits import campaign_limits
from .frozen import FrozenSpec, content_hash, input_marks
from .goals import campaign_goals
from .heldout import SCHEDULED, check_point_params, heldout_scenarios, validation_points, validation_runs
from .noise import noise_features
from .optimize import optimize_campaign
from .optimum import Optimum, same_point
from .outputs import (
    Outputs,
    check_output_folder,
    figures_wanted,
    file_sha,
    inputs_hash,
    json_text,
    phase,
    read_json,
    shown_path,
    timing_warning,
)
from .pipeline import Made, Pipeline, Step
from .reference import REFERENCE, reference_runs, relative_frame, run_reference
from .runner import bounded_output, run_pending
from .runtable import build_runs
from .runtime import Runtime, flight_features, scheduled_gains
from .scheduling import build_schedule
from .store import Store, stored_ok, write_csv, write_if_changed
from .summary import scenario_words
from .targets import check_runs
from .tuned import confirms, target_parameter_names, tuned_text
from .validation import validation_stats
from .validationresult import ValidationResult, validation_line


@dataclass
class RunSummary:
    """What ``run_campaign`` did: ``executed`` runs now, ``reused`` from the store, and each step's note."""

    out: Path
    counts: dict
    executed: int
    reused: int = 0
    steps: list = field(default_factory=list)
    confirmed: bool | None = None  # every confirmation verdict within its PI (None: no confirmation)
    failed: list = field(default_factory=list)  # the design runs that did not succeed: run_id, settings, error
    compared: bool | None = None  # held-out validation compared the tuned point with another (None: none ran)

    def summary(self) -> str:
        c = ", ".join(f"{k} {v}" for k, v in sorted(self.counts.items()))
        lines = [f"{shown_path(self.out)}: {self.executed} run(s) executed now, {self.reused} reused; store: {c}"]
        for f in self.failed[:20]:
            at = ", ".join(f"{k} = {v if isinstance(v, str) else format(v, '.4g')}" for k, v in f["settings"].items())
            lines.append(f"  run {f['run_id']} ({at}) {f['status']}: {f['error']}")
            lines += [f"    {k}: {line[:SHOWN_WIDTH]}" for k in ("stdout", "stderr") if f.get(k)
                      for line in f[k].splitlines()[-SHOWN_LINES:]]
        if len(self.failed) > 20:
            lines.append(f"  ... and {len(self.failed) - 20} more (runs.csv lists them all)")
        lines += [f"  {s}" for s in self.steps]
        return "\n".join(lines)

    def to_dict(self) -> dict:
        return {"out": shown_path(self.out), "executed": self.executed, "reused": self.reused, "counts": self.counts,
                "steps": list(self.steps), "confirmed": self.confirmed, "failed": list(self.failed),
                "compared": self.compared}


#: a failed run shows the end of what its target printed: at most this many characters of each stream in
#: JSON, and its last lines (this many, each cut to a width) in text; the store keeps more (runner.MAX_OUTPUT_CHARS)
SHOWN_OUTPUT, SHOWN_LINES, SHOWN_WIDTH = 1000, 3, 200
#: while runs go on, runs.csv is rewritten at most every this many seconds ...
CSV_EVERY_S = 1.0
#: ... and at most this share of the time (a rewrite of a long table waits for the runs to outweigh it)
CSV_SHARE = 0.05


class _CsvWriter:
    """Rewrites runs.csv from the store as batches of runs are committed, at a bounded rate (at most every
    :data:`CSV_EVERY_S` seconds and :data:`CSV_SHARE` of the time, so that its cost stays linear in the
    runs), and on ``flush``."""

    def __init__(self, store: Store, path: Path, factors: list[str], recorded: list[str], first_block: int | None):
        self.store, self.path = store, path
        self.columns = {"factor_names": factors, "response_names": recorded, "first_block": first_block}
        self.last, self.cost = time.monotonic(), 0.0

    def __call__(self):
        if time.monotonic() - self.last >= max(CSV_EVERY_S, self.cost / CSV_SHARE):
            self.flush()

    def flush(self):
        t0 = time.monotonic()
        write_csv(self.store, self.path, **self.columns)
        self.last = time.monotonic()
        self.cost = self.last - t0


def prepare_store(c: FrozenSpec, out: Path, fresh: bool = False) -> Store:
    """Lock the output folder, open its store and tie it to the campaign (``c``: its frozen spec); copy the
    campaign file in."""
    meta = {"path": Path(os.path.relpath(c.path, out)).as_posix(), "spec": c.raw}
    store = Pipeline.claim(out, content_hash(c), meta, fresh, input_marks(c), c.folder)
    write_if_changed(out / "campaign.yaml", yaml.safe_dump(c.raw, sort_keys=False))
    return store


@dataclass
class StepContext:
    """What the steps after the runs share: the campaign, its store, its folder and what earlier steps made.

    ``spec`` (the campaign's :class:`rsm_tune.frozen.FrozenSpec`) and ``runtime`` (its
    :class:`rsm_tune.runtime.Runtime`: the target and its hooks) are what the steps hand down.

    ``analysis`` (the fits) is computed on first use; ``optimum`` and
    ``confirmation`` are set by their steps (from their files when these are up
    to date); ``executed`` and ``reused`` count the runs the steps made and the ones they found stored;
    ``default_sampler`` draws random held-out scenarios when the campaign names no sampler.
    """

    campaign: Campaign
    store: Store
    out: Path
    executor: ExecutorSettings
    quiet: bool = True
    force: bool = False
    analysis_changes: AnalysisChanges = field(default_factory=AnalysisChanges)
    optimum: Optimum | None = None
    confirmation: Confirmation | None = None
    validation: ValidationResult | None = None
    default_sampler: str | None = None
    executed: int = 0
    reused: int = 0
    runtime: Runtime | None = field(default=None, repr=False)
    outputs: Outputs = field(init=False)
    _analysis: Analysis | None = field(default=None, init=False, repr=False)
    _features: dict | None = field(default=None, init=False, repr=False)

    def __post_init__(self):
        self.out = Path(self.out)
        self.outputs = Outputs(self.out, self.force)
        if self.runtime is None:
            self.runtime = Runtime(self.campaign.frozen)

    @property
    def spec(self) -> FrozenSpec:
        """The campaign's parts, handed down to the steps' modules."""
        return self.runtime.spec

    @property
    def features(self) -> dict:
        """Training scenario name -> its features, where the analysis reads them (else ``{}``): see
        :func:`flight_features`."""
        if self._features is None:
            wanted = self.spec.uses_features or self.analysis_changes.scenarios == "features"
            self._features = flight_features(self.runtime, self.store) if wanted else {}
        return self._features

    @property
    def analysis(self) -> Analysis:
        """The campaign's fits (its stored ok runs, its analysis options with ``analysis_changes``), made on
        first use."""
        if self._analysis is None:
            self._analysis = analyze_campaign(self.spec, relative_frame(self.spec, self.runtime.seeded, self.store),
                                              self.analysis_changes, features=self.features)
            for w in self._analysis.warnings:
                print(f"warning: {w}", file=sys.stderr)
        return self._analysis

    def inputs(self, step: str, *parts, kind: str | None = "design", heldout: bool = False) -> str:
        """The inputs hash of ``step``: the spec, the stored runs of ``kind`` (None: every run; ``""``: none),
        ``parts`` and, for ratios, the reference's runs on the training flights (with ``heldout``: on every
        flight).  A step's hash holds only what it reads, so that a later step's runs (the held-out flights'
        and their reference runs) leave an earlier step up to date."""
        c = self.spec
        flights = None if heldout else [sc["name"] for sc in (c.scenarios or [{"name": ""}])]
        ref = (self.store.digest(REFERENCE, flights),) if c.reference is not None else ()
        runs = self.store.digest(kind) if kind != "" else None
        feats = ({"features": self.features},) if kind != "" and self.features else ()  # none: today's hash
        return inputs_hash(step, c.raw, runs, self.analysis_changes.against(c.analysis_options), *parts, *ref,
                           *feats)

    def sha(self, name: str) -> str | None:
        """The SHA-256 (16 hex digits) of a file in the folder, or None."""
        return file_sha(self.out / name)


def _validation_labels(table) -> list[tuple[str, dict]]:
    """``(label, params)`` of each validation run, for the target's checks."""
    return [(f"validation point '{p}', scenario '{s}'", prm)
            for p, s, prm in zip(table["arm"], table["scenario"], table["params"])]


def _fit_line(analysis: dict) -> str:
    """Each response's R2s and verdict, and the fit summary's suggestion where it is not the model fitted."""
    def said(f: dict) -> str:
        words = [f["verdict"]["trust"]] if f.get("verdict") else []
        suggested = [o["model"] for o in f.get("fit_summary", []) if o["suggested"]]
        if suggested and suggested[0] != f["model"]:
            words.append(f"the fit summary suggests {suggested[0]}")
        return f" ({'; '.join(words)})" if words else ""

    def r2s(f: dict) -> str:
        if f["r2"] is None:
            return f"constant {f['mean']:.6g}, R2 undefined"
        return (f"R2 {f['r2']:.4f}, adj R2 {f['adj_r2']:.4f}, pred R2 "
                f"{'n/a' if f['pred_r2'] is None else format(f['pred_r2'], '.4f')}")

    parts = [f"{r}: {r2s(f['fit'])}" + said(f) for r, f in analysis["responses"].items()]
    return "; ".join(parts)


def _has_goals(c) -> bool:
    return any(r.goal != "none" for r in c.responses) or bool(c.spec.optimize and c.spec.optimize.goals)


#: the store's meta key of the goals and importances `rsm-tune optimize DIR --goal ...` gave the folder
GOAL_OVERRIDES = "goal_overrides"


def _goal_options(saved: dict) -> str:
    """The command-line options of saved goal overrides (``{"goals", "importance"}``): ``--goal out=min ...``."""
    return " ".join([f"--goal {k}={v}" for k, v in (saved.get("goals") or {}).items()]
                    + [f"--importance {k}={v}" for k, v in (saved.get("importance") or {}).items()])


def _replaced_goals(ctx: StepContext) -> None:
    """Say in one line (stderr) that the folder's goals, from `rsm-tune optimize DIR --goal ...`, differ from the
    campaign file's, which `run` uses (they replace them), and how to get them back; then forget them."""
    saved = ctx.store.get_meta(GOAL_OVERRIDES)
    if not saved:
        return
    c = ctx.spec
    theirs = campaign_goals(c, saved.get("goals"), saved.get("importance"))
    mine = campaign_goals(c)
    if [g.to_dict() for g in theirs] != [g.to_dict() for g in mine]:
        words = ", ".join(f"{g.response} {g.goal}" + (f" (importance {g.importance})" if g.importance != 3 else "")
                          for g in mine if g.goal != "none")
        folder, options = shown_path(ctx.out), _goal_options(saved)
        print(f"note: {folder}: the folder's goals (from `rsm-tune optimize {folder} {options}`) differ from "
              f"{c.path.name}'s; run uses the campaign file's ({words}), so they replace them "
              f"(`rsm-tune optimize {folder} {options}` makes them again)", file=sys.stderr)
    ctx.store.set_meta(GOAL_OVERRIDES, None)


def _validated_point(ctx: StepContext) -> dict:
    """The optimum's best point, or the tuned point of DIR/validation.json when it is the same point (within
    POINT_TOL coded units): its held-out runs, keyed by their parameters, then stand for this optimum."""
    point = ctx.optimum.best.factors_actual
    path = ctx.out / "validation.json"
    made = ((((read_json(path) if path.exists() else None) or {}).get("points") or {}).get("tuned") or {}).get("params")
    if isinstance(made, dict) and set(made) == set(point) and same_point(made, point, ctx.spec.factors):
        return dict(made)
    return point


def _of_another_optimum(load: dict, factors=None) -> list[str]:
    """Drop from ``load`` (file name -> content) the confirmation and the validation made at another point than
    optimum.json's best (as after `rsm-tune optimize DIR --goal ...`; within POINT_TOL coded units of each of
    ``factors`` it is the same point); returns their names."""
    optimum = load.get("optimum.json") or {}
    if not optimum.get("solutions"):
        return []
    best = optimum["solutions"][0]["factors_actual"]
    points = {"confirmation.json": (load.get("confirmation.json") or {}).get("point"),
              "validation.json": (((load.get("validation.json") or {}).get("points") or {}).get("tuned") or {})
              .get("params")}
    stale = [n for n, point in points.items() if n in load and not same_point(point, best, factors)]
    for n in stale:
        del load[n]
    return stale



def _checked_runs(rt: Runtime, out_dir: Path, fresh: bool, default_sampler: str | None):
    """The campaign's run table; when runs are still to make, each checked by the target's hooks first,
    with the held-out flights of the defaults and the baselines (the tuned point's are design-like)."""
    c, hook = rt.spec, rt.seed_hook()
    runs = build_runs(c, hook)
    if fresh or stored_ok(out_dir, runs["run_id"]) < len(runs):
        labelled = [(f"run {i}", p) for i, p in zip(runs["run_id"], runs["params"])]
        flights = c.scenarios or [{"name": ""}]
        if c.spec.validation is not None:
            points = {k: v for k, v in validation_points(c, rt.target, {}).items() if k != "tuned"}
            heldout = heldout_scenarios(c, default_sampler)
            table = validation_runs(c, rt.seeded, points, heldout)
            labelled += _validation_labels(table)
            flights = flights + (heldout if c.reference is not None else [])
        if c.reference is not None:
            check_point_params(c, rt.target, "reference", c.reference, "the reference")
            ref = reference_runs(c, rt.seeded, flights)
            labelled += [(f"reference run, scenario '{s}'", prm) for s, prm in zip(ref["scenario"], ref["params"])]
        check_runs(rt.target(), c.recorded_names, labelled, str(c.path))
    return runs


def store_design_runs(c: FrozenSpec, store: Store, runs):
    """Add the design runs not yet stored; returns ``runs`` with their stored run ids.

    Block 1 keeps the run ids of :func:`build_runs`.  The runs of an augmentation's
    block 2 are keyed by their standard order, replicate and scenario and take the
    next free run ids, after every run the folder already holds (confirmation and
    validation runs too).  ``c`` is the campaign's frozen spec.
    """
    if "key" not in runs:
        store.add_runs(runs, c.factor_names, base=c.folder)
        return runs
    second = runs["key"].notna()
    store.add_runs(runs[~second].drop(columns=["key"]), c.factor_names, base=c.folder)
    runs = runs.copy()
    runs.loc[second, "run_id"] = store.ensure_keyed(runs[second], "design", c.folder, c.factor_names)
    return runs


def _design_runs(rt: Runtime, store: Store, runs, out_dir: Path, settings: ExecutorSettings, quiet: bool) -> int:
    """Store the design runs and run those not yet ok (runs.csv kept current); returns how many ran."""
    c = rt.spec
    store.set_meta("parameter_names", target_parameter_names(rt.target))
    runs = store_design_runs(c, store, runs)
    pending = store.pending_runs(dict(zip(runs["run_id"], runs["params"])))
    warn = timing_warning(c.recorded_names, settings)
    if warn and pending:
        print(warn, file=sys.stderr)
    for w in c.design_warnings if pending else ():  # said once, by the command that runs the points
        print(f"warning: {w}", file=sys.stderr)
    first = len(c.base_design) if c.augmentation is not None else None
    csvw = _CsvWriter(store, out_dir / "runs.csv", c.factor_names, c.recorded_names, first)
    run_pending(store, pending, c.spec.target, str(c.folder), c.recorded_names, settings,
                c.spec.timeout_s, c.spec.retries, on_record=csvw, quiet=quiet, desc=c.name)
    csvw.flush()
    return len(pending)


def _failed_runs(store: Store, names: list[str]) -> list[dict]:
    """The design runs that failed or timed out: run id, factor settings, status and message, and the end of
    what the target printed (:data:`SHOWN_OUTPUT` characters of each stream, None when nothing)."""
    bad = store.with_status([RunStatus.FAILED.value, RunStatus.TIMEOUT.value])
    return [{"run_id": r["run_id"], "settings": {n: _setting(r["actual"].get(n, math.nan)) for n in names},
             "status": r["status"], "error": r["error"],
             **{k: None if r[k] is None else bounded_output(r[k], SHOWN_OUTPUT) for k in ("stdout", "stderr")}}
            for r in bad]


def _setting(value):
    """A factor's value as a failed run's settings show it: a categorical level as text, else a float."""
    return value if isinstance(value, str) else float(value)


def _analysis_steps(ctx: StepContext, summary: RunSummary) -> None:
    """Run :data:`ANALYSIS_STEPS`, adding their notes and the confirmation runs to ``summary``."""
    if summary.counts.get(RunStatus.OK.value, 0) != sum(summary.counts.values()):
        summary.steps.append("not every run is ok: the analysis uses the ok runs only")
    summary.steps += run_steps(ctx, ANALYSIS_STEPS)
    summary.executed += ctx.executed
    summary.reused += ctx.reused
    summary.confirmed = ctx.confirmation.passed if ctx.confirmation else None
    summary.compared = ctx.validation.get("compared", True) if ctx.validation else None


def run_campaign(path, out=None, executor=None, workers=None, address=None, fresh=False, quiet=False,
                 analyse=True, force=False, default_sampler=None) -> RunSummary:
    """Run every design run not yet ``ok``, then analyse, optimise, confirm and report.

    Parameters
    ----------
    path : str or Path
        The campaign file.
    out : str, optional
        Output folder (default: the campaign's ``output``).
    executor, workers, address : optional
        Override the campaign's ``executor`` section.
    fresh : bool
        Move an existing store aside first.
    quiet : bool
        No progress bar.
    analyse : bool
        Go on to the analysis steps when every run is done.
    force : bool
        Recompute every step, even those whose inputs did not change.
    default_sampler : str, optional
        ``module:function`` drawing random held-out scenarios when the campaign's
        ``validation`` names no sampler.

    Returns
    -------
    RunSummary
    """
    c, out_dir = open_campaign(path, out, adopt=not fresh)
    return run_loaded(c, out_dir, executor_settings(c.spec.executor, executor, workers, address), fresh, quiet,
                      analyse, force, default_sampler)


def run_loaded(c: Campaign, out_dir: Path, settings: ExecutorSettings, fresh=False, quiet=False, analyse=True,
               force=False, default_sampler=None) -> RunSummary:
    """:func:`run_campaign` for a loaded campaign and its output folder."""
    rt = Runtime(c.frozen)
    spec = rt.spec
    runs = _checked_runs(rt, out_dir, fresh, default_sampler)
    check_output_folder(spec.path, out_dir)
    if spec.uses_features:  # a feature that is no number, or no feature to model, is refused before the first run
        feats = rt.flight_features()
        if spec.analysis_options.scenarios == "features":
            noise_features(feats, f"{spec.path}: scenarios")
    with prepare_store(spec, out_dir, fresh) as store:
        executed = _design_runs(rt, store, runs, out_dir, settings, quiet)
        made, n_ref = run_reference(spec, rt.seeded, store, spec.scenarios or [{"name": ""}], settings,
                                    quiet)  # what ratios divide by
        total, runs = len(runs), None  # the run table is not needed after the runs: its memory goes back
        summary = RunSummary(out_dir, store.counts(), executed + made, total - executed + n_ref - made,
                             failed=_failed_runs(store, spec.factor_names))
        if analyse:
            ctx = StepContext(c, store, out_dir, settings, quiet, force, default_sampler=default_sampler, runtime=rt)
            _analysis_steps(ctx, summary)
        return summary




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
        return ctx.inputs("tuned", ctx.sha("optimum.json"), self.conf.to_dict() if self.conf else None, self.date)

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
        ctx._analysis = None  # the report reads analysis.json: the fits' memory goes back first (made again if asked)
        gc.collect()
        load = {n: read_json(ctx.out / n) for n in self.names}
        self.stale = _of_another_optimum(load, ctx.spec.factors)
        frame = relative_frame(ctx.spec, ctx.runtime.seeded, ctx.store).drop(columns=["params", "worker"],
                                                                            errors="ignore")  # unshown
        self.drawn = render_report(ctx.spec, frame, ctx.out, load.get("analysis.json"), load.get("optimum.json"),
                                   load.get("confirmation.json"), self.formats, validation=load.get("validation.json"),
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
