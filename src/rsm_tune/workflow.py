"""The whole loop of ``rsm-tune run``: store, runs, then analysis, optimisation, confirmation, report.

Each step is a function of what the step before produced; this module only
chains them and writes their files into the campaign's output folder.  Every
step checks the folder's manifest (:mod:`rsm_tune.outputs`) first: a step whose
inputs did not change says ``up to date`` and leaves its files as they are.
"""
from __future__ import annotations

import os
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path

import yaml

from .campaign import Campaign, build_runs, load_campaign, parse_campaign
from .errors import InputError
from .outputs import Outputs, file_sha, inputs_hash, json_text, read_json
from .runner import run_pending
from .store import Store, claim, stored_ok, write_csv, write_if_changed
from .targets import check_runs

#: files an output folder holds that rsm-tune itself writes (anything else there is the user's)
OWN_FILES = {"runs.sqlite", "runs.sqlite-wal", "runs.sqlite-shm", "runs.csv", "campaign.yaml", "analysis.json",
             "optimum.json", "confirmation.json", "tuned.yaml", "report.html", "report.md", "comparison.json",
             "manifest.json", ".lock"}


@dataclass
class RunSummary:
    """What ``run_campaign`` did: ``executed`` runs now, ``reused`` from the store, and each step's note."""

    out: Path
    counts: dict
    executed: int
    reused: int = 0
    steps: list = field(default_factory=list)

    def summary(self) -> str:
        c = ", ".join(f"{k} {v}" for k, v in sorted(self.counts.items()))
        lines = [f"{_shown(self.out)}: {self.executed} run(s) executed now, {self.reused} reused; store: {c}"]
        lines += [f"  {s}" for s in self.steps]
        return "\n".join(lines)

    def to_dict(self) -> dict:
        return {"out": _shown(self.out), "executed": self.executed, "reused": self.reused, "counts": self.counts,
                "steps": list(self.steps)}


def _shown(path: Path) -> str:
    """A path as a person reads it: relative to the working folder when it lies below it."""
    try:
        return str(Path(path).resolve().relative_to(Path.cwd().resolve()))
    except ValueError:
        return str(path)


class _CsvWriter:
    """Rewrites runs.csv from the store at most once a second, and on ``flush``."""

    def __init__(self, store: Store, campaign: Campaign, path: Path):
        self.store, self.campaign, self.path, self.last = store, campaign, path, 0.0

    def __call__(self):
        if time.monotonic() - self.last >= 1.0:
            self.flush()

    def flush(self):
        write_csv(self.store, self.path, self.campaign.factor_names, self.campaign.response_names)
        self.last = time.monotonic()


def executor_settings(e, kind=None, workers=None, address=None) -> tuple[str, int, str | None]:
    """``(kind, workers, address)`` from an ``executor`` section (campaign or comparison) and the command
    line's overrides."""
    kind = kind or e.kind
    return kind, capped_workers(int(workers or e.workers), kind), address or e.address


def capped_workers(workers: int, kind: str) -> int:
    """Local workers beyond a few per core only queue for the same cores: cap them, with a warning."""
    from .campaign import MAX_WORKERS_PER_CORE
    cap = MAX_WORKERS_PER_CORE * (os.cpu_count() or 1)
    if kind in ("process", "dask") and workers > cap:  # a Dask address's cluster sizes itself
        print(f"warning: {workers} workers on {os.cpu_count()} cores: using {cap}", file=sys.stderr)
        return cap
    return workers


def timing_warning(names, kind: str, workers: int, what: str = "response") -> str | None:
    """A warning when some of ``names`` look like timings and several workers share the cores."""
    timed = [n for n in names if "time" in n.lower()]
    if timed and kind != "serial" and workers > 1:
        return (f"warning: {what}(s) {', '.join(timed)} look like timings; {workers} parallel workers share "
                "cores and inflate timing noise")
    return None


def check_output_folder(spec_path: Path, out: Path) -> None:
    """Refuse an output folder that would overwrite the spec file itself or files that are not rsm-tune's.

    A folder with a run store is rsm-tune's (whether it is this campaign's is
    the store's to say); a new or empty folder is fine; otherwise each file in
    it must be one that rsm-tune writes.
    """
    out = Path(out)
    if out.exists() and not out.is_dir():
        raise InputError(f"{spec_path}: output: {out} is a file, not a folder")
    for parent in out.parents:
        if parent.exists() and not parent.is_dir():
            raise InputError(f"{spec_path}: output: {out} lies under a file ({parent})")
    try:
        out.mkdir(parents=True, exist_ok=True)
        probe = out / ".rsm-tune-write-test"
        probe.touch()
        probe.unlink()
    except OSError as exc:
        raise InputError(f"{spec_path}: output: cannot write in {out} ({exc.strerror or exc})") from None
    for name in ("campaign.yaml", "runs.csv", "report.md", "report.html", "tuned.yaml"):
        try:
            if (out / name).resolve() == Path(spec_path).resolve():
                raise InputError(f"{spec_path}: output: the output folder would overwrite this file "
                                 f"({name}); choose another output folder")
        except OSError:
            pass
    if not out.is_dir() or (out / "runs.sqlite").exists():
        return
    foreign = sorted(p.name for p in out.iterdir() if p.name not in OWN_FILES and p.name != "figures"
                     and not p.name.startswith(("old-", ".")))
    if foreign:
        raise InputError(f"{out}: output: the folder holds files that rsm-tune did not write ({foreign[0]}"
                         f"{', ...' if len(foreign) > 1 else ''}); choose an empty or new output folder")


def prepare_store(c: Campaign, out: Path, fresh: bool = False) -> Store:
    """Lock the output folder, open its store and tie it to the campaign; copy the campaign file in."""
    store = claim(out, c.content_hash(), {"path": Path(os.path.relpath(c.path, out)).as_posix(), "spec": c.raw},
                  fresh)
    write_if_changed(out / "campaign.yaml", yaml.safe_dump(c.raw, sort_keys=False))
    return store


def load_stored_campaign(folder: str | Path) -> Campaign:
    """The campaign a run store was made for (its file re-read if it still exists)."""
    folder = Path(folder)
    if not (folder / "runs.sqlite").exists():
        raise InputError(f"{folder}: no runs.sqlite here (not a campaign output folder)")
    store = Store(folder)
    try:
        meta = store.get_meta("campaign")
    finally:
        store.close()
    if not meta or not isinstance(meta, dict) or "spec" not in meta:
        raise InputError(f"{folder}/runs.sqlite: no campaign recorded")
    if meta.get("kind") == "comparison":
        raise InputError(f"{folder}: a comparison folder, not a campaign's (use rsm-tune compare)")
    path = Path(meta.get("path", "campaign.yaml"))
    return parse_campaign(meta["spec"], path if path.is_absolute() else (folder / path).resolve(), check_target=False)


class StepContext:
    """What the steps after the runs share: the campaign, its store, its folder and what earlier steps made.

    ``analysis`` (the fits) is computed on first use; ``optimum`` and
    ``confirmation`` are set by their steps (from their files when these are up
    to date).
    """

    def __init__(self, campaign: Campaign, store: Store, out: Path, executor: tuple, quiet: bool = True,
                 force: bool = False, analysis_options: dict | None = None):
        self.campaign, self.store, self.out, self.executor, self.quiet = campaign, store, Path(out), executor, quiet
        self.outputs = Outputs(self.out, force)
        self.analysis_options = analysis_options or {}
        self.optimum = None
        self.confirmation = None
        self.executed = 0
        self._analysis = None

    @property
    def analysis(self):
        if self._analysis is None:
            from .analysis import analyze_campaign
            self._analysis = analyze_campaign(self.campaign, self.store.frame(), **self.analysis_options)
            for w in self._analysis.warnings:
                print(f"warning: {w}", file=sys.stderr)
        return self._analysis

    def inputs(self, step: str, *parts, kind: str | None = "design") -> str:
        """The inputs hash of ``step``: the spec, the stored runs of ``kind`` and ``parts``."""
        return inputs_hash(step, self.campaign.raw, self.store.digest(kind), self.analysis_options, *parts)

    def sha(self, name: str) -> str | None:
        return file_sha(self.out / name)


def run_campaign(path, out=None, executor=None, workers=None, address=None, fresh=False, quiet=False,
                 analyse=True, force=False) -> RunSummary:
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
    """
    c = load_campaign(path)
    out_dir = c.output_dir(out)
    settings = executor_settings(c.spec.executor, executor, workers, address)
    runs = build_runs(c)
    if fresh or stored_ok(out_dir, runs["run_id"]) < len(runs):  # runs to make: check them all first
        check_runs(c.import_target(), c.response_names,
                   [(f"run {i}", p) for i, p in zip(runs["run_id"], runs["params"])], str(c.path))
    check_output_folder(c.path, out_dir)
    store = prepare_store(c, out_dir, fresh)
    try:
        from .confirm import target_parameter_names
        store.set_meta("parameter_names", target_parameter_names(c))
        store.add_runs(runs, c.factor_names, base=c.folder)
        params = dict(zip(runs["run_id"], runs["params"]))
        pending = [{"run_id": r["run_id"], "params": params[r["run_id"]]} for r in store.pending()]
        warn = timing_warning(c.response_names, settings[0], settings[1])
        if warn and pending:
            print(warn, file=sys.stderr)
        csvw = _CsvWriter(store, c, out_dir / "runs.csv")
        run_pending(store, pending, c.spec.target, str(c.folder), c.response_names, settings,
                    c.spec.timeout_s, c.spec.retries, on_record=csvw, quiet=quiet, desc=c.name)
        csvw.flush()
        summary = RunSummary(out_dir, store.counts(), len(pending), len(runs) - len(pending))
        if analyse:
            if summary.counts.get("ok", 0) != sum(summary.counts.values()):
                summary.steps.append("not every run is ok: the analysis uses the ok runs only")
            ctx = StepContext(c, store, out_dir, settings, quiet, force)
            for step in ANALYSIS_STEPS:
                note = step(ctx)
                if note:
                    summary.steps.append(note)
            summary.executed += ctx.executed
            if ctx.confirmation:
                summary.reused += ctx.confirmation["runs"] * max(1, len(c.scenarios)) - ctx.executed
        return summary
    finally:
        store.close()


def _fit_line(analysis: dict) -> str:
    parts = [f"{r}: R2 {f['fit']['r2']:.4f}, adj R2 {f['fit']['adj_r2']:.4f}, pred R2 "
             f"{'n/a' if f['fit']['pred_r2'] is None else format(f['fit']['pred_r2'], '.4f')}"
             for r, f in analysis["responses"].items()]
    return "; ".join(parts)


def analysis_step(ctx: StepContext) -> str:
    """Fit every response and write DIR/analysis.json."""
    inputs = ctx.inputs("analysis")
    if ctx.outputs.up_to_date("analysis", inputs):
        return "analysis.json: up to date (" + _fit_line(read_json(ctx.out / "analysis.json")) + ")"
    data = ctx.analysis.to_dict()
    ctx.outputs.write("analysis", inputs, {"analysis.json": json_text(data)})
    return "analysis.json: " + _fit_line(data)


def _has_goals(c) -> bool:
    return any(r.goal != "none" for r in c.responses) or bool(c.spec.optimize and c.spec.optimize.goals)


def optimize_step(ctx: StepContext, overrides: dict | None = None) -> str | None:
    """Optimise the fitted models; write DIR/optimum.json.

    ``overrides``: goals, importance, starts and seed of ``rsm-tune optimize``.
    """
    from .confirm import optimize_campaign
    from .optimize import Optimum

    if not _has_goals(ctx.campaign) and not (overrides or {}).get("overrides"):
        return None
    inputs = ctx.inputs("optimum", overrides or {})
    if ctx.outputs.up_to_date("optimum", inputs):
        ctx.optimum = Optimum.from_dict(read_json(ctx.out / "optimum.json"))
        state = "up to date"
    else:
        ctx.optimum = optimize_campaign(ctx.campaign, ctx.analysis.fits, **(overrides or {}))
        ctx.outputs.write("optimum", inputs, {"optimum.json": json_text(ctx.optimum.to_dict())})
        state = "written"
    fx = ", ".join(f"{k} = {v:.4g}" for k, v in ctx.optimum.best.factors_actual.items())
    return f"optimum.json: {state}: D = {ctx.optimum.best.desirability['overall']:.4f} at {fx}"


def confirm_step(ctx: StepContext, runs: int | None = None) -> str | None:
    """Run the campaign's confirmation runs at the best solution; write DIR/confirmation.json."""
    from .confirm import confirm

    c = ctx.campaign
    n = runs or (c.spec.confirm.runs if c.spec.confirm else None)
    if not n or ctx.optimum is None:
        return None
    parts = (ctx.sha("optimum.json"), n)
    inputs = ctx.inputs("confirmation", *parts, kind=None)
    if ctx.outputs.up_to_date("confirmation", inputs) and not ctx.store.pending("confirm"):
        ctx.confirmation = read_json(ctx.out / "confirmation.json")
        state = "up to date"
    else:
        started = time.time()
        ctx.confirmation = confirm(c, ctx.store, ctx.analysis.fits, ctx.optimum.best.factors_actual, n,
                                   ctx.executor, quiet=ctx.quiet)
        ctx.executed += ctx.store.executed_since(started, "confirm")
        ctx.outputs.write("confirmation", ctx.inputs("confirmation", *parts, kind=None),
                          {"confirmation.json": json_text(ctx.confirmation)})
        state = f"{n} run(s)"
    verdicts = [f"{k} {'pass' if v['pass'] else 'FAIL'}" for k, v in ctx.confirmation["responses"].items()]
    return f"confirmation.json: {state}: " + ", ".join(verdicts)


def tuned_step(ctx: StepContext) -> str | None:
    """Write DIR/tuned.yaml from the optimum (and its confirmation, when made at that point)."""
    from .confirm import confirms, tuned_text

    if ctx.optimum is None:
        return None
    if ctx.confirmation is None and (ctx.out / "confirmation.json").exists():
        saved = read_json(ctx.out / "confirmation.json")
        ctx.confirmation = saved if confirms(saved, ctx.optimum) else None
    conf = ctx.confirmation if confirms(ctx.confirmation, ctx.optimum) else None
    date = ctx.store.results_date()
    inputs = ctx.inputs("tuned", ctx.sha("optimum.json"), conf, date)
    if ctx.outputs.up_to_date("tuned", inputs):
        return "tuned.yaml: up to date"
    names = ctx.store.get_meta("parameter_names")  # recorded by `run`, which imported the target anyway
    text = tuned_text(ctx.campaign, ctx.optimum, conf, date, names)
    ctx.outputs.write("tuned", inputs, {"tuned.yaml": text})
    return "tuned.yaml: written" + (" (with its confirmation)" if conf else "")


def report_step(ctx: StepContext, formats=("html", "md")) -> str:
    """Write DIR/report.html and DIR/report.md (and their figures) from what the earlier steps stored."""
    from .report import render

    names = [n for n in ("analysis.json", "optimum.json", "confirmation.json") if (ctx.out / n).exists()]
    inputs = ctx.inputs("report", {n: ctx.sha(n) for n in names}, list(formats), kind=None)
    if ctx.outputs.up_to_date("report", inputs):
        return ", ".join(f"report.{f}" for f in formats) + ": up to date"
    load = {n: read_json(ctx.out / n) for n in names}
    files = render(ctx.campaign, ctx.store.frame(), ctx.out, load.get("analysis.json"), load.get("optimum.json"),
                   load.get("confirmation.json"), formats)
    others = [f"report.{f}" for f in ("html", "md") if f not in formats]  # a --format the user did not ask for
    changed = ctx.outputs.write("report", inputs, files, keep=others)
    reports = ", ".join(n for n in ("report.html", "report.md") if n in files)
    return f"{reports}: written ({len(files)} files, {len(changed)} changed)"


#: Steps after the runs, in order: each ``step(ctx) -> note or None``.
ANALYSIS_STEPS: list = [analysis_step, optimize_step, confirm_step, tuned_step, report_step]


def folder_context(folder, lock: bool = False, force: bool = False, **analysis_options) -> StepContext:
    """A StepContext for a campaign output folder (the campaign from its store)."""
    folder = Path(folder)
    c = load_stored_campaign(folder)
    store = Store(folder)
    try:
        if lock:
            store.lock()
    except BaseException:
        store.close()
        raise
    options = {k: v for k, v in analysis_options.items() if v is not None}
    return StepContext(c, store, folder, executor_settings(c.spec.executor), True, force, options)


def optimize_folder(folder, goals=None, importance=None, starts=None, seed=None, scenarios="mean", force=False,
                    **analysis_over):
    """Re-fit a campaign folder's models, optimise them, write optimum.json and tuned.yaml.

    Returns the Optimum and the step notes.
    """
    over = {"overrides": goals or None, "importance": importance or None, "starts": starts, "seed": seed}
    over = {k: v for k, v in over.items() if v is not None}
    ctx = folder_context(folder, lock=True, force=force, scenarios=None if scenarios == "mean" else scenarios,
                         **analysis_over)
    try:
        notes = [optimize_step(ctx, over), tuned_step(ctx)]
        return ctx.optimum, [n for n in notes if n]
    finally:
        ctx.store.close()


def report_folder(folder, force: bool = False, formats=("html", "md")) -> str:
    """Write a campaign folder's report (when its inputs changed, or with ``force``); returns the step note."""
    ctx = folder_context(folder, lock=True, force=force)
    try:
        if not (ctx.out / "analysis.json").exists():
            raise InputError(f"{folder}: no analysis.json (run `rsm-tune run` or `rsm-tune analyze` first)")
        return report_step(ctx, tuple(formats))
    finally:
        ctx.store.close()


def confirm_folder(folder, runs=None, executor=None, workers=None, address=None, quiet=False) -> dict:
    """Confirmation runs at a campaign folder's best solution (from optimum.json when present)."""
    from .confirm import optimize_campaign
    from .optimize import Optimum

    ctx = folder_context(folder, lock=True)
    try:
        c = ctx.campaign
        ctx.executor = executor_settings(c.spec.executor, executor, workers, address)
        ctx.quiet = quiet
        saved = Path(folder) / "optimum.json"
        ctx.optimum = (Optimum.from_dict(read_json(saved)) if saved.exists()
                       else optimize_campaign(c, ctx.analysis.fits))
        n = runs or (c.spec.confirm.runs if c.spec.confirm else 3)
        confirm_step(ctx, n)
        tuned_step(ctx)
        return ctx.confirmation
    finally:
        ctx.store.close()
