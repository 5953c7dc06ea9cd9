"""The whole loop of ``rsm-tune run``: store, runs, then analysis, optimisation, confirmation, report.

Each step is a function of what the step before produced; this module only
chains them and writes their files into the campaign's output folder.
"""
from __future__ import annotations

import json
import os
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path

import yaml

from .campaign import Campaign, build_runs, load_campaign
from .errors import InputError
from .runner import run_pending
from .store import Store, claim, write_csv


@dataclass
class RunSummary:
    """What ``run_campaign`` did."""

    out: Path
    counts: dict
    executed: int
    steps: list = field(default_factory=list)

    def summary(self) -> str:
        c = ", ".join(f"{k} {v}" for k, v in sorted(self.counts.items()))
        lines = [f"{self.out}: {self.executed} run(s) executed now; store: {c}"]
        lines += [f"  {s}" for s in self.steps]
        return "\n".join(lines)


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


def executor_settings(c: Campaign, kind=None, workers=None, address=None) -> tuple[str, int, str | None]:
    e = c.spec.executor
    return kind or e.kind, int(workers or e.workers), address or e.address


def timing_warning(names, kind: str, workers: int, what: str = "response") -> str | None:
    """A warning when some of ``names`` look like timings and several workers share the cores."""
    timed = [n for n in names if "time" in n.lower()]
    if timed and kind != "serial" and workers > 1:
        return (f"warning: {what}(s) {', '.join(timed)} look like timings; {workers} parallel workers share "
                "cores and inflate timing noise")
    return None


def prepare_store(c: Campaign, out: Path, fresh: bool = False) -> Store:
    """Open and lock the output folder's store and tie it to the campaign."""
    store = claim(out, c.content_hash(), {"path": os.path.relpath(c.path, out), "spec": c.raw}, fresh)
    (out / "campaign.yaml").write_text(yaml.safe_dump(c.raw, sort_keys=False))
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
    if not meta:
        raise InputError(f"{folder}/runs.sqlite: no campaign recorded")
    from .campaign import parse_campaign
    path = Path(meta["path"])
    return parse_campaign(meta["spec"], path if path.is_absolute() else (folder / path).resolve(), check_target=False)


def run_campaign(path, out=None, executor=None, workers=None, address=None, fresh=False, quiet=False,
                 analyse=True) -> RunSummary:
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
    """
    c = load_campaign(path)
    out_dir = c.output_dir(out)
    kind, nworkers, addr = executor_settings(c, executor, workers, address)
    store = prepare_store(c, out_dir, fresh)
    try:
        runs = build_runs(c)
        store.add_runs(runs, c.factor_names)
        pending = store.pending()
        warn = timing_warning(c.response_names, kind, nworkers)
        if warn and pending:
            print(warn, file=sys.stderr)
        csvw = _CsvWriter(store, c, out_dir / "runs.csv")
        run_pending(store, pending, c.spec.target, str(c.folder), c.response_names, (kind, nworkers, addr),
                    c.spec.timeout_s, c.spec.retries, on_record=csvw, quiet=quiet, desc=c.name)
        csvw.flush()
        summary = RunSummary(out_dir, store.counts(), len(pending))
        if analyse:
            if summary.counts.get("ok", 0) != sum(summary.counts.values()):
                summary.steps.append("not every run is ok: the analysis uses the ok runs only")
            ctx = {"campaign": c, "store": store, "out": out_dir, "executor": (kind, nworkers, addr),
                   "quiet": quiet}
            for step in ANALYSIS_STEPS:
                note = step(ctx)
                if note:
                    summary.steps.append(note)
        return summary
    finally:
        store.close()


def analysis_step(ctx) -> str:
    """Fit every response and write DIR/analysis.json."""
    from .analysis import analyze_campaign

    c = ctx["campaign"]
    analysis = analyze_campaign(c, ctx["store"].frame())
    ctx["analysis"] = analysis
    for w in analysis.warnings:
        print(f"warning: {w}", file=sys.stderr)
    write_json(ctx["out"] / "analysis.json", analysis.to_dict())
    parts = [f"{r}: R2 {f.fit['r2']:.4f}, adj R2 {f.fit['adj_r2']:.4f}, pred R2 "
             f"{'n/a' if f.fit['pred_r2'] is None else format(f.fit['pred_r2'], '.4f')}"
             for r, f in analysis.fits.items()]
    return "analysis.json: " + "; ".join(parts)


def _has_goals(c) -> bool:
    return any(r.goal != "none" for r in c.responses) or bool(c.spec.optimize and c.spec.optimize.goals)


def optimize_step(ctx) -> str | None:
    """Optimise the fitted models; write DIR/optimum.json and DIR/tuned.yaml."""
    from .confirm import optimize_campaign, write_tuned

    c = ctx["campaign"]
    if not _has_goals(c) or "analysis" not in ctx:
        return None
    opt = optimize_campaign(c, ctx["analysis"].fits)
    ctx["optimum"] = opt
    write_json(ctx["out"] / "optimum.json", opt.to_dict())
    write_tuned(ctx["out"] / "tuned.yaml", c, opt)
    fx = ", ".join(f"{k} = {v:.4g}" for k, v in opt.best.factors_actual.items())
    return f"optimum.json, tuned.yaml: D = {opt.best.desirability['overall']:.4f} at {fx}"


def confirm_step(ctx, runs: int | None = None) -> str | None:
    """Run the campaign's confirmation runs at the best solution; write DIR/confirmation.json."""
    from .confirm import confirm, write_tuned

    c = ctx["campaign"]
    n = runs or (c.spec.confirm.runs if c.spec.confirm else None)
    if not n or "optimum" not in ctx:
        return None
    result = confirm(c, ctx["store"], ctx["analysis"].fits, ctx["optimum"].best.factors_actual, n,
                     ctx["executor"], quiet=ctx.get("quiet", True))
    ctx["confirmation"] = result
    write_json(ctx["out"] / "confirmation.json", result)
    write_tuned(ctx["out"] / "tuned.yaml", c, ctx["optimum"], result)
    parts = [f"{k} {'pass' if v['pass'] else 'FAIL'}" for k, v in result["responses"].items()]
    return f"confirmation.json: {n} run(s): " + ", ".join(parts)


def report_step(ctx) -> str:
    """Write DIR/report.html and DIR/report.md from what the earlier steps stored."""
    from .report import render

    out = ctx["out"]
    analysis = ctx.get("analysis")
    files = render(ctx["campaign"], ctx["store"].frame(), out, analysis.to_dict() if analysis else None,
                   ctx["optimum"].to_dict() if ctx.get("optimum") else None, ctx.get("confirmation"))
    return ", ".join(p.name for p in files)


#: Steps after the runs, in order: each ``step(ctx) -> note or None``; ctx holds campaign, store, out,
#: executor, quiet, and what earlier steps added (analysis, optimum, ...).
ANALYSIS_STEPS: list = [analysis_step, optimize_step, confirm_step, report_step]


def write_json(path: Path, data) -> None:
    path.write_text(json.dumps(data, indent=1, default=float) + "\n")


def _folder_context(folder, lock: bool = False, **analysis_over) -> dict:
    from .analysis import analyze_campaign

    folder = Path(folder)
    c = load_stored_campaign(folder)
    store = Store(folder)
    try:
        if lock:
            store.lock()
        analysis = analyze_campaign(c, store.frame(), **analysis_over)
    except Exception:
        store.close()
        raise
    return {"campaign": c, "store": store, "out": folder, "analysis": analysis,
            "executor": executor_settings(c), "quiet": True}


def optimize_folder(folder, goals=None, importance=None, starts=None, seed=None, scenarios="mean",
                    **analysis_over):
    """Re-fit a campaign folder's models, optimise them, write optimum.json and tuned.yaml."""
    from .confirm import optimize_campaign, write_tuned

    ctx = _folder_context(folder, scenarios=scenarios, **analysis_over)
    try:
        c = ctx["campaign"]
        opt = optimize_campaign(c, ctx["analysis"].fits, goals, importance, starts, seed)
        write_json(ctx["out"] / "optimum.json", opt.to_dict())
        write_tuned(ctx["out"] / "tuned.yaml", c, opt)
        return opt
    finally:
        ctx["store"].close()


def confirm_folder(folder, runs=None, executor=None, workers=None, address=None, quiet=False) -> dict:
    """Confirmation runs at a campaign folder's best solution (from optimum.json when present)."""
    from .confirm import optimize_campaign
    from .optimize import Optimum

    ctx = _folder_context(folder, lock=True)
    try:
        c = ctx["campaign"]
        ctx["executor"] = executor_settings(c, executor, workers, address)
        ctx["quiet"] = quiet
        saved = Path(folder) / "optimum.json"
        ctx["optimum"] = (Optimum.from_dict(json.loads(saved.read_text())) if saved.exists()
                          else optimize_campaign(c, ctx["analysis"].fits))
        n = runs or (c.spec.confirm.runs if c.spec.confirm else 3)
        confirm_step(ctx, n)
        return ctx["confirmation"]
    finally:
        ctx["store"].close()
