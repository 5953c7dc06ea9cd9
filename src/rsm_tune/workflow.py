"""The whole loop of ``rsm-tune run``: store, runs, then analysis, optimisation, confirmation, report.

This module makes the runs (the design's and the reference's), then runs the
folder's steps (:data:`rsm_tune.steps.ANALYSIS_STEPS`: analysis, optimum,
confirmation, validation, tuned, evaluation, report; each a
:class:`rsm_tune.pipeline.Step` over a :class:`rsm_tune.stepcontext.StepContext`)
through one :class:`rsm_tune.pipeline.Pipeline`: a step whose inputs did not
change says ``up to date`` and leaves its files as they are.  The steps and the
functions the folder commands run them by are in :mod:`rsm_tune.steps`.
"""
from __future__ import annotations

import math
import os
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path

import yaml

from .campaign import Campaign
from .campaignfolder import (  # noqa: F401 - adopt_augmentation: imported from here before it moved
    adopt_augmentation,
    open_campaign,
)
from .contracts import RunStatus
from .execution import bounded_output
from .executors import ExecutorSettings, executor_settings
from .frozen import FrozenSpec, content_hash, input_marks
from .heldout import check_point_params, heldout_scenarios, validation_points, validation_runs
from .noise import noise_features
from .outputs import check_output_folder, shown_path, timing_warning
from .pipeline import Pipeline
from .reference import reference_runs, run_reference
from .runner import run_pending
from .runtable import build_runs
from .runtime import Runtime
from .stepcontext import StepContext, _validation_labels
from .steps import ANALYSIS_STEPS, run_steps
from .store import Store, stored_ok, write_csv, write_if_changed
from .targets import check_runs
from .tuned import target_parameter_names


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
#: JSON, and its last lines (this many, each cut to a width) in text; the store keeps more (execution.MAX_OUTPUT_CHARS)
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


def _checked_runs(rt: Runtime, out_dir: Path, fresh: bool, default_sampler: str | None):
    """The campaign's run table; when runs are still to make, each checked by the target's hooks first,
    with the held-out flights of the defaults and the baselines (the tuned point's are design-like)."""
    c, hook = rt.spec, rt.seed_hook()
    runs = build_runs(c, hook)
    if fresh or stored_ok(out_dir, runs["run_id"]) < len(runs):
        labelled = [(f"run {i}", p) for i, p in zip(runs["run_id"].tolist(), runs["params"].tolist())]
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

