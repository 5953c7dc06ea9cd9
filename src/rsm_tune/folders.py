"""Commands on a campaign output folder: ``analyze``, ``optimize``, ``predict``, ``schedule``, ``confirm``,
``validate`` and ``report`` on what ``rsm-tune run`` stored there, through the same steps as the run
(:mod:`rsm_tune.steps`)."""
from __future__ import annotations

from pathlib import Path

from .analysis import Analysis, analyze_campaign
from .analysisoptions import AnalysisChanges
from .campaignfolder import check_unchanged, load_stored_campaign
from .confirm import Confirmation
from .errors import InputError
from .executors import executor_settings
from .goals import campaign_goals
from .optimize import optimize_campaign
from .optimum import Optimum
from .outputs import read_json
from .pointprediction import PointPrediction, point_prediction
from .reference import relative_frame
from .runtime import Runtime
from .schedule import Schedule, ScheduledGains
from .stepcontext import GOAL_OVERRIDES, StepContext
from .steps import confirm_step, optimize_step, report_step, tuned_step, validation_step
from .store import Store
from .validationresult import ValidationResult


def folder_context(folder, lock: bool = False, force: bool = False, runs: bool = False,
                   analysis: AnalysisChanges | None = None) -> StepContext:
    """A StepContext for a campaign output folder (the campaign from its store), its models fitted with the
    campaign's analysis options changed by ``analysis``; ``runs``: for a command that makes runs, refused
    (after taking the lock) when the campaign changed since (:func:`check_unchanged`)."""
    folder = Path(folder)
    c = load_stored_campaign(folder)
    store = Store(folder)
    try:
        if lock:
            store.lock()
        if runs:
            check_unchanged(c, folder)
        return StepContext(c, store, folder, executor_settings(c.spec.executor), False, force,
                           analysis or AnalysisChanges())
    except BaseException:  # a damaged manifest, too: the lock is released
        store.close()
        raise


def optimize_folder(folder, goals=None, importance=None, starts=None, seed=None, force=False,
                    analysis: AnalysisChanges | None = None) -> tuple[Optimum, list[str]]:
    """Re-fit a campaign folder's models (its analysis options changed by ``analysis``), optimise them, write
    optimum.json, tuned.yaml and the report, together.

    Goals and importances given here are the folder's until the next ``rsm-tune run`` of its campaign file,
    which uses the file's own (and says so): they are kept in the store's meta (:data:`GOAL_OVERRIDES`), and
    a note says it.  The report leaves out a confirmation or validation made at an earlier optimum.

    Returns the Optimum and the step notes.
    """
    over = {"overrides": goals or None, "importance": importance or None, "starts": starts, "seed": seed}
    over = {k: v for k, v in over.items() if v is not None}
    ctx = folder_context(folder, lock=True, force=force, analysis=analysis)
    with ctx.store:
        notes = [optimize_step(ctx, over), tuned_step(ctx)]
        if (ctx.out / "analysis.json").exists():
            notes.append(report_step(ctx))
        saved = {"goals": goals, "importance": importance} if goals or importance else None
        if saved or ctx.store.get_meta(GOAL_OVERRIDES):  # an optimize without goals writes nothing new
            ctx.store.set_meta(GOAL_OVERRIDES, saved)
        if saved:
            notes.append(f"note: these goals are the folder's until `rsm-tune run {ctx.campaign.path.name}`, which "
                         f"uses the campaign file's goals instead (put them in its optimize.goals to keep them)")
        return ctx.optimum, [n for n in notes if n]


def report_folder(folder, force: bool = False, formats=("html", "md")) -> str:
    """Write a campaign folder's report (when its inputs changed, or with ``force``); returns the step note."""
    ctx = folder_context(folder, lock=True, force=force)
    with ctx.store:
        if not (ctx.out / "analysis.json").exists():
            raise InputError(f"{folder}: no analysis.json (run `rsm-tune run` or `rsm-tune analyze` first)")
        return report_step(ctx, tuple(formats), redraw=force)


def confirm_folder(folder, runs=None, executor=None, workers=None, address=None, quiet=False) -> Confirmation:
    """Confirmation runs at a campaign folder's best solution (from optimum.json when present)."""
    ctx = folder_context(folder, lock=True, runs=True)
    with ctx.store:
        c = ctx.spec
        ctx.executor = executor_settings(c.spec.executor, executor, workers, address)
        ctx.quiet = quiet
        saved = Path(folder) / "optimum.json"
        ctx.optimum = (read_json(saved, Optimum.from_dict) if saved.exists()
                       else optimize_campaign(c, ctx.analysis.fits))
        n = runs or (c.spec.confirm.runs if c.spec.confirm else 3)
        confirm_step(ctx, n)
        tuned_step(ctx)
        return ctx.confirmation


def validate_folder(folder, executor=None, workers=None, address=None, quiet=False, force=False,
                    default_sampler=None) -> tuple[ValidationResult, list[str]]:
    """Held-out validation of a campaign folder's optimum (optimum.json); then its report.

    Returns the validation (validation.json is its ``to_dict()``) and the step notes.
    """
    ctx = folder_context(folder, lock=True, force=force, runs=True)
    with ctx.store:
        c = ctx.spec
        if c.spec.validation is None:
            raise InputError(f"{c.path}: validation: the campaign has no validation section (held-out "
                             "scenarios and baselines) to run")
        saved = Path(folder) / "optimum.json"
        if not saved.exists():
            raise InputError(f"{folder}: no optimum.json (run `rsm-tune run` or `rsm-tune optimize` first)")
        ctx.executor = executor_settings(c.spec.executor, executor, workers, address)
        ctx.quiet, ctx.default_sampler = quiet, default_sampler
        ctx.optimum = read_json(saved, Optimum.from_dict)
        notes = [validation_step(ctx)]
        if (ctx.out / "analysis.json").exists():
            notes.append(report_step(ctx))
        return ctx.validation, notes


def predict_folder(folder, at: dict, analysis: AnalysisChanges | None = None) -> PointPrediction:
    """A campaign folder's models (its analysis options changed by ``analysis``) at ``at``, with the goals of
    its optimum.json when there is one (else the campaign's), and the design region's test."""
    ctx = folder_context(folder, analysis=analysis)
    with ctx.store:
        c = ctx.spec
        saved = Path(folder) / "optimum.json"
        goals = list(read_json(saved, Optimum.from_dict).goals.values()) if saved.exists() else campaign_goals(c)
        radius = c.region_radius
        return point_prediction(ctx.analysis.fits, at, goals, radius, c.response_units, c.constraints)



def analyze_folder(folder, analysis: AnalysisChanges | None = None) -> Analysis:
    """A campaign folder's models fitted again (its analysis options changed by ``analysis``) to its runs
    relative to the reference; nothing is written."""
    rt = Runtime(load_stored_campaign(folder).frozen)
    with Store(folder) as store:
        frame = relative_frame(rt.spec, rt.seeded, store)
    return analyze_campaign(rt.spec, frame, analysis, rt.flight_features)


def schedule_folder(folder, at: dict) -> ScheduledGains:
    """The gains that a campaign folder's gain schedule (optimize.schedule, in its optimum.json) gives the
    flight whose features are ``at`` (texts by feature)."""
    folder = Path(folder)
    saved = folder / "optimum.json"
    if not folder.is_dir() or not saved.is_file():
        raise InputError(f"{folder}: no optimum.json (run `rsm-tune run` on a campaign with optimize.schedule)")
    data = read_json(saved).get("schedule")
    if not data:
        raise InputError(f"{saved}: no schedule (the campaign's optimize.schedule is off, or it has no features "
                         "model)")
    return Schedule.from_dict(data, str(saved)).lookup(at)
