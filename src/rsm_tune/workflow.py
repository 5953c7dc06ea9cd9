"""The whole loop of ``rsm-tune run``: store, runs, then analysis, optimisation, confirmation, report.

Each step is a function of what the step before produced; this module only
chains them and writes their files into the campaign's output folder.  Every
step checks the folder's manifest (:mod:`rsm_tune.outputs`) first: a step whose
inputs did not change says ``up to date`` and leaves its files as they are.
"""
from __future__ import annotations

import gc
import math
import os
import sys
import time
from dataclasses import dataclass, field, replace
from pathlib import Path

import yaml

from .analysis import Analysis, analyze_campaign
from .analysisoptions import AnalysisChanges
from .campaign import Campaign, build_runs, load_campaign
from .confirm import Confirmation, confirm
from .contracts import RunStatus
from .errors import InputError
from .evaluation import evaluate_campaign
from .executors import ExecutorSettings, executor_settings
from .flightlimits import campaign_limits
from .goals import campaign_goals
from .noise import noise_features
from .optimize import Optimum, optimize_campaign, same_point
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
from .reference import REFERENCE, reference_runs, relative_frame, run_reference
from .runner import bounded_output, run_pending
from .scheduling import build_schedule
from .store import Store, claim, stored_ok, stored_spec, write_csv, write_if_changed
from .summary import scenario_words
from .targets import check_runs
from .tuned import confirms, target_parameter_names, tuned_text
from .validation import (
    SCHEDULED,
    ValidationResult,
    check_point_params,
    heldout_scenarios,
    validation_line,
    validation_points,
    validation_runs,
    validation_stats,
)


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

    def __init__(self, store: Store, campaign: Campaign, path: Path):
        self.store, self.campaign, self.path = store, campaign, path
        self.last, self.cost = time.monotonic(), 0.0

    def __call__(self):
        if time.monotonic() - self.last >= max(CSV_EVERY_S, self.cost / CSV_SHARE):
            self.flush()

    def flush(self):
        t0 = time.monotonic()
        c = self.campaign
        first = len(c.base_design()) if c.augmentation is not None else None
        write_csv(self.store, self.path, c.factor_names, c.recorded_names, first_block=first)
        self.last = time.monotonic()
        self.cost = self.last - t0


def prepare_store(c: Campaign, out: Path, fresh: bool = False) -> Store:
    """Lock the output folder, open its store and tie it to the campaign; copy the campaign file in."""
    store = claim(out, c.content_hash(), {"path": Path(os.path.relpath(c.path, out)).as_posix(), "spec": c.raw},
                  fresh, c.input_marks(), c.folder)
    write_if_changed(out / "campaign.yaml", yaml.safe_dump(c.raw, sort_keys=False))
    return store


@dataclass
class StepContext:
    """What the steps after the runs share: the campaign, its store, its folder and what earlier steps made.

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
    outputs: Outputs = field(init=False)
    _analysis: Analysis | None = field(default=None, init=False, repr=False)
    _features: dict | None = field(default=None, init=False, repr=False)

    def __post_init__(self):
        self.out = Path(self.out)
        self.outputs = Outputs(self.out, self.force)

    @property
    def features(self) -> dict:
        """Training scenario name -> its features, where the analysis reads them (else ``{}``): see
        :func:`flight_features`."""
        if self._features is None:
            wanted = self.campaign.uses_features or self.analysis_changes.scenarios == "features"
            self._features = flight_features(self.campaign, self.store) if wanted else {}
        return self._features

    @property
    def analysis(self) -> Analysis:
        """The campaign's fits (its stored ok runs, its analysis options with ``analysis_changes``), made on
        first use."""
        if self._analysis is None:
            self._analysis = analyze_campaign(self.campaign, relative_frame(self.campaign, self.store),
                                              self.analysis_changes, features=self.features)
            for w in self._analysis.warnings:
                print(f"warning: {w}", file=sys.stderr)
        return self._analysis

    def inputs(self, step: str, *parts, kind: str | None = "design", heldout: bool = False) -> str:
        """The inputs hash of ``step``: the spec, the stored runs of ``kind`` (None: every run; ``""``: none),
        ``parts`` and, for ratios, the reference's runs on the training flights (with ``heldout``: on every
        flight).  A step's hash holds only what it reads, so that a later step's runs (the held-out flights'
        and their reference runs) leave an earlier step up to date."""
        flights = None if heldout else [sc["name"] for sc in (self.campaign.scenarios or [{"name": ""}])]
        ref = (self.store.digest(REFERENCE, flights),) if self.campaign.reference is not None else ()
        runs = self.store.digest(kind) if kind != "" else None
        feats = ({"features": self.features},) if kind != "" and self.features else ()  # none: today's hash
        return inputs_hash(step, self.campaign.raw, runs,
                           self.analysis_changes.against(self.campaign.analysis_options), *parts, *ref, *feats)

    def sha(self, name: str) -> str | None:
        """The SHA-256 (16 hex digits) of a file in the folder, or None."""
        return file_sha(self.out / name)


#: the store's meta key of the training flights' features (:func:`flight_features`)
FEATURES_META = "features"


def flight_features(c: Campaign, store: Store) -> dict:
    """The training scenarios' features (scenario name -> {feature: value}; ``{}`` when they have none),
    computed once per scenario (:meth:`rsm_tune.campaign.Campaign.flight_features`) and stored with the runs
    (the store's meta ``features``, written only when it differs and the store can be written).  A folder
    read where its target does not import uses the stored ones."""
    saved = store.get_meta(FEATURES_META)
    try:
        feats = c.flight_features()
    except InputError:
        if isinstance(saved, dict) and set(saved) == {sc["name"] for sc in c.scenarios}:
            return saved
        raise
    if feats and any(feats.values()) and saved != feats and not store.read_only:
        store.set_meta(FEATURES_META, feats)
    return feats if any(feats.values()) else {}


def _validation_labels(table) -> list[tuple[str, dict]]:
    """``(label, params)`` of each validation run, for the target's checks."""
    return [(f"validation point '{p}', scenario '{s}'", prm)
            for p, s, prm in zip(table["arm"], table["scenario"], table["params"])]


def _checked_runs(c: Campaign, out_dir: Path, fresh: bool, default_sampler: str | None):
    """The campaign's run table; when runs are still to make, each checked by the target's hooks first,
    with the held-out flights of the defaults and the baselines (the tuned point's are design-like)."""
    runs = build_runs(c)
    if fresh or stored_ok(out_dir, runs["run_id"]) < len(runs):
        labelled = [(f"run {i}", p) for i, p in zip(runs["run_id"], runs["params"])]
        flights = c.scenarios or [{"name": ""}]
        if c.spec.validation is not None:
            points = {k: v for k, v in validation_points(c, {}).items() if k != "tuned"}
            heldout = heldout_scenarios(c, default_sampler)
            labelled += _validation_labels(validation_runs(c, points, heldout))
            flights = flights + (heldout if c.reference is not None else [])
        if c.reference is not None:
            check_point_params(c, "reference", c.reference, "the reference")
            ref = reference_runs(c, flights)
            labelled += [(f"reference run, scenario '{s}'", prm) for s, prm in zip(ref["scenario"], ref["params"])]
        check_runs(c.import_target(), c.recorded_names, labelled, str(c.path))
    return runs


def store_design_runs(c: Campaign, store: Store, runs):
    """Add the design runs not yet stored; returns ``runs`` with their stored run ids.

    Block 1 keeps the run ids of :func:`build_runs`.  The runs of an augmentation's
    block 2 are keyed by their standard order, replicate and scenario and take the
    next free run ids, after every run the folder already holds (confirmation and
    validation runs too).
    """
    if "key" not in runs:
        store.add_runs(runs, c.factor_names, base=c.folder)
        return runs
    second = runs["key"].notna()
    store.add_runs(runs[~second].drop(columns=["key"]), c.factor_names, base=c.folder)
    runs = runs.copy()
    runs.loc[second, "run_id"] = store.ensure_keyed(runs[second], "design", c.folder, c.factor_names)
    return runs


def _design_runs(c: Campaign, store: Store, runs, out_dir: Path, settings: ExecutorSettings, quiet: bool) -> int:
    """Store the design runs and run those not yet ok (runs.csv kept current); returns how many ran."""
    store.set_meta("parameter_names", target_parameter_names(c))
    runs = store_design_runs(c, store, runs)
    pending = store.pending_runs(dict(zip(runs["run_id"], runs["params"])))
    warn = timing_warning(c.recorded_names, settings)
    if warn and pending:
        print(warn, file=sys.stderr)
    for w in c.design_warnings() if pending else ():  # said once, by the command that runs the points
        print(f"warning: {w}", file=sys.stderr)
    csvw = _CsvWriter(store, c, out_dir / "runs.csv")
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
    for step in ANALYSIS_STEPS:
        note = step(ctx)
        if note:
            summary.steps.append(note)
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
    c = load_campaign(path)
    out_dir = c.output_dir(out)
    if not fresh:
        c = adopt_augmentation(c, out_dir)
    return run_loaded(c, out_dir, executor_settings(c.spec.executor, executor, workers, address), fresh, quiet,
                      analyse, force, default_sampler)


def adopt_augmentation(c: Campaign, out_dir: Path) -> Campaign:
    """``c`` with the second block that ``rsm-tune augment`` recorded in ``out_dir``'s store, if any.

    A campaign file that names its own, different augmentation is refused: the
    stored block-2 runs were made at other points.
    """
    stored = stored_spec(out_dir)
    aug = ((stored or {}).get("design") or {}).get("augment")
    if aug is None:
        return c
    if c.augmentation is None:
        return c.with_augmentation(aug)
    if c.augmentation != c.with_augmentation(aug).augmentation:
        mine = c.raw["design"]["augment"]
        raise InputError(f"{c.path}: design.augment: {shown_path(out_dir)} was augmented with {aug}, this file "
                         f"says {mine}; choose another output folder, or run with --fresh")
    return c


def run_loaded(c: Campaign, out_dir: Path, settings: ExecutorSettings, fresh=False, quiet=False, analyse=True,
               force=False, default_sampler=None) -> RunSummary:
    """:func:`run_campaign` for a loaded campaign and its output folder."""
    runs = _checked_runs(c, out_dir, fresh, default_sampler)
    check_output_folder(c.path, out_dir)
    if c.uses_features:  # a feature that is no number, or no feature to model, is refused before the first run
        feats = c.flight_features()
        if c.analysis_options.scenarios == "features":
            noise_features(feats, f"{c.path}: scenarios")
    with prepare_store(c, out_dir, fresh) as store:
        executed = _design_runs(c, store, runs, out_dir, settings, quiet)
        made, n_ref = run_reference(c, store, c.scenarios or [{"name": ""}], settings, quiet)  # what ratios divide by
        total, runs = len(runs), None  # the run table is not needed after the runs: its memory goes back
        summary = RunSummary(out_dir, store.counts(), executed + made, total - executed + n_ref - made,
                             failed=_failed_runs(store, c.factor_names))
        if analyse:
            ctx = StepContext(c, store, out_dir, settings, quiet, force, default_sampler=default_sampler)
            _analysis_steps(ctx, summary)
        return summary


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


def analysis_step(ctx: StepContext) -> str:
    """Fit every response and write DIR/analysis.json."""
    inputs = ctx.inputs("analysis")
    if ctx.outputs.up_to_date("analysis", inputs):
        return "analysis.json: up to date (" + _fit_line(read_json(ctx.out / "analysis.json")) + ")"
    phase(f"analysing {len(ctx.campaign.response_names)} response(s)", ctx.quiet)
    data = ctx.analysis.to_dict()
    ctx.outputs.write("analysis", inputs, {"analysis.json": json_text(data)})
    return "analysis.json: " + _fit_line(data)


def _has_goals(c) -> bool:
    return any(r.goal != "none" for r in c.responses) or bool(c.spec.optimize and c.spec.optimize.goals)


def optimize_step(ctx: StepContext, overrides: dict | None = None) -> str | None:
    """Optimise the fitted models; write DIR/optimum.json.

    ``overrides``: goals, importance, starts and seed of ``rsm-tune optimize``.
    """
    if not _has_goals(ctx.campaign) and not (overrides or {}).get("overrides"):
        return None
    if overrides is None:  # `rsm-tune run`: the campaign file's goals, whatever `optimize --goal` gave the folder
        _replaced_goals(ctx)
    inputs = ctx.inputs("optimum", overrides or {})
    if ctx.outputs.up_to_date("optimum", inputs):
        ctx.optimum = replace(read_json(ctx.out / "optimum.json", Optimum.from_dict),
                              units=ctx.campaign.response_units)  # for its summary: seconds in ms
        state = "up to date"
    else:
        spec = ctx.campaign.spec.optimize
        starts = (overrides or {}).get("starts", spec.starts if spec else 20)
        phase(f"optimising desirability ({starts} random starts and the design points)", ctx.quiet)
        ctx.optimum = optimize_campaign(ctx.campaign, ctx.analysis.fits, **(overrides or {}),
                                        flights={r: ctx.analysis.flight_fits(r) for r in ctx.campaign.over})
        if ctx.campaign.spec.optimize and ctx.campaign.spec.optimize.schedule:
            ctx.optimum = replace(ctx.optimum, schedule=build_schedule(ctx.campaign, ctx.analysis, ctx.optimum))
        ctx.outputs.write("optimum", inputs, {"optimum.json": json_text(ctx.optimum.to_dict())})
        state = "written"
    fx = ", ".join(f"{k} = {v if isinstance(v, str) else format(v, '.4g')}"
                   for k, v in ctx.optimum.best.factors_actual.items())
    edge = [e["factor"] for e in ctx.optimum.verdict.get("at_limits", [])]
    at_edge = f" (at a limit of the box: {', '.join(edge)}; see the report for the next step)" if edge else ""
    return f"optimum.json: {state}: D = {ctx.optimum.best.desirability['overall']:.4f} at {fx}{at_edge}"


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
    c = ctx.campaign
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


def confirm_step(ctx: StepContext, runs: int | None = None) -> str | None:
    """Run the campaign's confirmation runs at the best solution; write DIR/confirmation.json."""
    c = ctx.campaign
    n = runs or (c.spec.confirm.runs if c.spec.confirm else None)
    if not n or ctx.optimum is None:
        return None
    parts = (ctx.sha("optimum.json"), n)
    inputs = ctx.inputs("confirmation", *parts, ctx.store.digest("confirm"))
    executed = 0
    if ctx.outputs.up_to_date("confirmation", inputs) and not ctx.store.pending("confirm"):
        ctx.confirmation = replace(read_json(ctx.out / "confirmation.json", Confirmation.from_dict),
                                   units=c.response_units)
        state = "up to date"
    else:
        started = time.time()
        ctx.confirmation = confirm(c, ctx.store, ctx.analysis.fits, ctx.optimum.best.factors_actual, n,
                                   ctx.executor, quiet=ctx.quiet,
                                   goals={k: g.goal for k, g in ctx.optimum.goals.items()},
                                   limits=campaign_limits(c) or None)
        executed = ctx.store.executed_since(started, "confirm")
        ctx.outputs.write("confirmation", ctx.inputs("confirmation", *parts, ctx.store.digest("confirm")),
                          {"confirmation.json": json_text(ctx.confirmation.to_dict())})
        state = f"{n} run(s)"
    ctx.executed += executed
    ctx.reused += n * max(1, len(c.scenarios)) - executed
    verdicts = [f"{k} {v.verdict}" for k, v in ctx.confirmation.responses.items()]
    return f"confirmation.json: {state}: " + ", ".join(verdicts)


def validation_step(ctx: StepContext) -> str | None:
    """Plan the tuned point, the defaults and the baselines on the held-out flights; write DIR/validation.json."""
    c = ctx.campaign
    if c.spec.validation is None or ctx.optimum is None:
        return None
    scenarios = heldout_scenarios(c, ctx.default_sampler, ctx.store)
    point = _validated_point(ctx)
    points = validation_points(c, point)
    scheduled = scheduled_gains(c, ctx.optimum, scenarios)
    if scheduled:
        points = {**points, SCHEDULED: {}}
    table = validation_runs(c, {k: v for k, v in points.items() if k != SCHEDULED}, scenarios, scheduled)
    parts = (ctx.sha("optimum.json"), list(table["key"]))
    if ctx.outputs.up_to_date("validation", ctx.inputs("validation", *parts, ctx.store.digest("validate"),
                                                       heldout=True)) and \
            not ctx.store.pending("validate", failed=False):
        ctx.validation = read_json(ctx.out / "validation.json", ValidationResult.from_dict)
        ctx.reused += len(table)
        return "validation.json: up to date (" + validation_line(ctx.validation) + ")"
    phase(f"validating on {len(scenarios)} held-out flight(s)", ctx.quiet)
    check_runs(c.import_target(), c.recorded_names, _validation_labels(table), str(c.path))
    runs = ctx.store.sync_keyed(table, kind="validate", base=c.folder)
    pending = ctx.store.pending_runs(dict(zip(runs["run_id"], runs["params"])), "validate", failed=False)
    run_pending(ctx.store, pending, c.spec.target, str(c.folder), c.recorded_names, ctx.executor,
                c.spec.timeout_s, c.spec.retries, quiet=ctx.quiet, desc="validate")
    made, n_ref = run_reference(c, ctx.store, scenarios, ctx.executor, ctx.quiet)
    ctx.executed += len(pending) + made
    ctx.reused += len(table) - len(pending) + n_ref - made
    ctx.validation = validation_stats(relative_frame(c, ctx.store, "validate", scenarios), points, scenarios,
                                      c.per_run_names, list(ctx.optimum.goals.values()), ctx.analysis.fits, point,
                                      c.response_units, scenario_words(c.fixed)["flight"], c.spreads,
                                      campaign_limits(c), c.spec.validation.equivalence, scheduled)
    ctx.outputs.write("validation", ctx.inputs("validation", *parts, ctx.store.digest("validate"), heldout=True),
                      {"validation.json": json_text(ctx.validation.to_dict())})
    return f"validation.json: {len(pending)} run(s) on {len(scenarios)} held-out flight(s) (" + \
        validation_line(ctx.validation) + ")"


def scheduled_gains(c: Campaign, optimum: Optimum, scenarios: list[dict]) -> dict:
    """Held-out scenario name -> the gains the optimum's schedule gives for its features (``{}`` without a
    schedule): the ``scheduled`` point of the held-out validation."""
    if optimum.schedule is None:
        return {}
    schedule = optimum.schedule
    features = c.flight_features(scenarios, "validation.scenarios")
    return {name: schedule.lookup(z).params for name, z in features.items()}


def _validated_point(ctx: StepContext) -> dict:
    """The optimum's best point, or the tuned point of DIR/validation.json when it is the same point (within
    POINT_TOL coded units): its held-out runs, keyed by their parameters, then stand for this optimum."""
    point = ctx.optimum.best.factors_actual
    path = ctx.out / "validation.json"
    made = ((((read_json(path) if path.exists() else None) or {}).get("points") or {}).get("tuned") or {}).get("params")
    if isinstance(made, dict) and set(made) == set(point) and same_point(made, point, ctx.campaign.factors):
        return dict(made)
    return point


def tuned_step(ctx: StepContext) -> str | None:
    """Write DIR/tuned.yaml from the optimum (and its confirmation, when made at that point)."""
    if ctx.optimum is None:
        return None
    if ctx.confirmation is None and (ctx.out / "confirmation.json").exists():
        saved = read_json(ctx.out / "confirmation.json", Confirmation.from_dict)
        ctx.confirmation = saved if confirms(saved, ctx.optimum, ctx.campaign.factors) else None
    conf = ctx.confirmation if confirms(ctx.confirmation, ctx.optimum, ctx.campaign.factors) else None
    date = ctx.store.results_date()
    inputs = ctx.inputs("tuned", ctx.sha("optimum.json"), conf.to_dict() if conf else None, date)
    if ctx.outputs.up_to_date("tuned", inputs):
        return "tuned.yaml: up to date"
    names = ctx.store.get_meta("parameter_names")  # recorded by `run`, which imported the target anyway
    text = tuned_text(ctx.campaign, ctx.optimum, conf, date, names)
    ctx.outputs.write("tuned", inputs, {"tuned.yaml": text})
    return "tuned.yaml: written" + (" (with its confirmation)" if conf else "")


def evaluation_step(ctx: StepContext) -> None:
    """Write DIR/evaluation.json: the design's evaluation before its runs (:mod:`rsm_tune.evaluation`; what
    ``rsm-tune evaluate --format json`` prints), for the report; it depends on the campaign alone."""
    inputs = ctx.inputs("evaluation", kind="")
    if ctx.outputs.up_to_date("evaluation", inputs):
        return
    data = {"campaign": ctx.campaign.name, **evaluate_campaign(ctx.campaign).to_dict()}
    ctx.outputs.write("evaluation", inputs, {"evaluation.json": json_text(data)})


def report_step(ctx: StepContext, formats=("html", "md"), redraw: bool = False) -> str:
    """Write DIR/report.html and DIR/report.md (and their figures) from what the earlier steps stored (and
    the design's evaluation, written first when it is out of date).

    A figure whose own inputs hash (:func:`rsm_tune.report.render.render_report`) and file are unchanged is
    reused, even when the step is forced; ``redraw`` (``rsm-tune report --force``) draws every one again.
    """
    evaluation_step(ctx)
    names = [n for n in ("analysis.json", "optimum.json", "confirmation.json", "validation.json", "steepest.json",
                         "evaluation.json") if (ctx.out / n).exists()]
    figures = figures_wanted()
    # whether plotly is installed is not an input: a report made with its interactive surfaces stays up to date
    # in a clone without the extra (the main job needs none), and `--force` redraws it after installing it
    drawn = [] if figures else ["no figures"]
    inputs = ctx.inputs("report", {n: ctx.sha(n) for n in names}, list(formats), *drawn, kind=None, heldout=True)
    if ctx.outputs.up_to_date("report", inputs):
        return ", ".join(f"report.{f}" for f in formats) + ": up to date"
    from .report.render import render_report  # matplotlib and Jinja2 load only when a report is drawn
    phase("drawing the report's figures", ctx.quiet)
    ctx._analysis = None  # the report reads analysis.json: the fits' memory goes back first (made again if asked)
    gc.collect()
    load = {n: read_json(ctx.out / n) for n in names}
    stale = _of_another_optimum(load, ctx.campaign.factors)
    frame = relative_frame(ctx.campaign, ctx.store).drop(columns=["params", "worker"], errors="ignore")  # unshown
    made = render_report(ctx.campaign, frame, ctx.out, load.get("analysis.json"), load.get("optimum.json"),
                         load.get("confirmation.json"), formats, validation=load.get("validation.json"),
                         steepest=load.get("steepest.json"), quiet=ctx.quiet, figures=figures,
                         evaluation=load.get("evaluation.json"),
                         previous=None if redraw else ctx.outputs.figure_hashes("report"))
    others = [f"report.{f}" for f in ("html", "md") if f not in formats]  # a --format the user did not ask for
    changed = ctx.outputs.write("report", inputs, made.files, keep=others, figures=made.figure_hashes)
    reports = ", ".join(n for n in ("report.html", "report.md") if n in made.files)
    left = f"; left out, made at an earlier optimum: {', '.join(stale)}" if stale else ""
    drew = f"; {made.redrawn} figures redrawn, {made.reused} reused" if made.figure_hashes else ""
    return f"{reports}: written ({len(made.files)} files, {len(changed)} changed{drew}{left})"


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


#: Steps after the runs, in order: each ``step(ctx) -> note or None``.
ANALYSIS_STEPS: list = [analysis_step, optimize_step, confirm_step, validation_step, tuned_step, report_step]
