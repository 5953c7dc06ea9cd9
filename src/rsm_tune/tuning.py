"""The tuner comparison, ``rsm-tune tuners TUNERS.yaml``: several tuners on one problem at the same budget,
each judged by its chosen point on held-out flights.

A tuners file names a campaign (its target, factors, fixed values, training
scenarios, responses, goals and constraints are the problem; see
:mod:`rsm_tune.tuners._base`), a ``budget`` of evaluations, ``seeds`` (at least
5), the ``heldout`` scenarios (a list or ``{random: {count, seed}}``, never a
training scenario) and the ``methods``.  Every randomised method runs once per
seed; ``rsm`` runs once (its design and analysis do not depend on the seed);
``defaults`` uses no budget.  Each chosen point is then planned on every
held-out scenario (runs of kind ``heldout``, keyed by parameters and scenario,
so that identical points share their runs), with per-flight desirability from
the problem's goals and limits (0 for a failed flight).  A random target's runs
(see :mod:`rsm_tune.targets`) get their seeds from the campaign's design seed:
an evaluation's from its method, tuner seed, index and scenario
(:func:`rsm_tune.tuners.evaluation_params`), a held-out run's from its point and
scenario (:func:`heldout_params`).

The verdict: each method's held-out desirability is the mean over its seeds of
the mean over the flights; the method with the highest one wins, and the
paired tests (``scipy.stats.ttest_rel`` and ``wilcoxon`` over the flights, each
method's per-flight D averaged over its seeds) say whether it wins by more than
chance, with the difference's 95 % CI, effect size, power and the number of
flights that 80 % power would need (:func:`rsm_tune.pairedtests.paired_effect`).
Ratio responses are taken against the campaign's reference on each training and
held-out flight (its runs of kind ``reference``); a spread response enters each
evaluation's D as the SD across the training flights, and the held-out
summary as the SD across the held-out ones (not the per-flight D).

A method every run of which failed (every one of its evaluations' training
runs, or every one of its held-out runs) is no number: its entry has
``failed`` (``{"runs", "stage", "error", "text"}``, the text ``failed: N of N
runs (stage); the first error: ...``), no desirability (and a seed whose every
evaluation failed chose no point: ``None``, not flown), and it is left out of
the verdict and the paired tests.  With a method failed and fewer than two
methods left, nothing is compared: the verdict's ``compared`` is false.
"""
from __future__ import annotations

import os
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Annotated, Any, Literal, Optional

import numpy as np
import pandas as pd
from pydantic import Field, StrictInt, ValidationError, model_validator

from .campaign import load_campaign
from .campaignfolder import check_unchanged
from .contracts import RunStatus
from .errors import InputError
from .executors import executor_settings
from .frozen import content_hash
from .goals import campaign_goals
from .heldout import ValidationSpec, check_point_params, resolve_heldout
from .outputs import CommandRun, check_output_folder, inputs_hash, json_text, shown_path
from .paths import digest, fingerprint, relative
from .pipeline import Made, Pipeline, Step
from .reference import reference_runs
from .runtime import Runtime
from .schedule import Schedule
from .specfile import ExecutorSpec, Strict, output_dir, read_yaml, validate
from .store import AllFailed, every_run_failed
from .summary import scenario_words
from .targets import check_runs, target_params
from .tuned import target_parameter_names
from .tunerresult import MethodEntry, TunerResult, judge, method_entry, tuners_summary
from .tuners import CHECKS, METHODS, RANDOMISED, Problem, Tuned, evaluation_params, filled_goals, first_error
from .tuners.rsm import design_points
from .validation import flight_desirabilities

Method = Literal["rsm", "random", "lhs-gp", "tpe", "smac", "rsm-schedule", "defaults"]
#: the methods a tuners file without ``methods`` compares (the ones before SMAC3 and the schedule, whose
#: outputs it keeps)
DEFAULT_METHODS = ("rsm", "random", "lhs-gp", "tpe", "defaults")
#: the largest seed: NumPy's RandomState, which TPE and the GP's restarts use, takes 0 to 2**32 - 1
MAX_SEED = 2 ** 32 - 1


class TunersSpec(Strict):
    """A tuners file."""

    name: str = "tuners"
    campaign: str
    budget: StrictInt = Field(ge=1, le=100_000)
    seeds: list[Annotated[StrictInt, Field(ge=0, le=MAX_SEED)]] = Field(min_length=5)
    methods: list[Method] = Field(default_factory=lambda: list(DEFAULT_METHODS), min_length=1)
    heldout: Any
    sampler: Optional[str] = None
    executor: ExecutorSpec = Field(default_factory=ExecutorSpec)
    output: str = "tuners"

    @model_validator(mode="after")
    def _check(self):
        if len(set(self.seeds)) != len(self.seeds):
            raise ValueError("seeds: the seeds must differ")
        if len(set(self.methods)) != len(self.methods):
            raise ValueError("methods: a method is named twice")
        try:  # the same held-out forms as a campaign's validation, named as this file's heldout
            ValidationSpec(scenarios=self.heldout)
        except ValidationError as exc:
            err = exc.errors()[0]
            where = ".".join(str(x) for x in err["loc"][1:] if x not in ("random-scenarios", "scenario-list"))
            msg = err["msg"].removeprefix("Value error, ")
            raise ValueError(f"heldout{'.' + where if where else ''}: {msg}") from None
        return self


class TunersRun(CommandRun):
    """What ``run_tuners`` did: tuners.json's content, the runs executed and reused, the notes."""

    def tables(self) -> str:
        return tuners_summary(self.result)


def load_tuners(path) -> tuple[TunersSpec, dict, Path]:
    """The validated tuners file, its raw mapping and its resolved path."""
    path = Path(path).resolve() if Path(path).exists() else Path(path)
    data = read_yaml(path)
    return validate(TunersSpec, data, path, "tuners"), data, path


def _campaign(spec: TunersSpec, path: Path):
    cpath = Path(spec.campaign)
    cpath = cpath if cpath.is_absolute() else path.parent / cpath
    try:
        c = load_campaign(cpath)
    except InputError as exc:
        raise InputError(f"{path}: campaign: {exc}") from None
    if c.levels:  # the tuners sample numeric boxes
        raise InputError(f"{path}: campaign: {cpath.name} has categorical factor(s) ({', '.join(c.levels)}); the "
                         "tuner comparison searches numeric factors only: fix the level in the campaign's fixed")
    return c


def _limits_problem(rt: Runtime, store, settings, quiet) -> Problem:
    """The problem, with missing goal limits filled from the observed range of the campaign's design."""
    c = rt.spec
    goals = campaign_goals(c)
    problem = Problem(c, store, settings, goals, quiet, rt.seeded, rt.flight_features)
    evals = problem.evaluate_many(design_points(c), "rsm", 0)  # rsm's own first evaluations
    observed = {r: [e.means.get(r, np.nan) for e in evals] for r in c.response_names}
    _check_design(problem, evals, observed)
    problem.goals = [g for g in filled_goals(goals, observed) if g.goal != "none"]
    return problem


def _check_design(problem: Problem, evals: list, observed: dict) -> None:
    """Refuse a design whose every run failed while a goal's limits are to be filled from it, or that observed
    a goal's response nowhere: no limits to fill from, no model for rsm to fit.  The message names the
    campaign file and the first error.  With every limit given, a design whose every run failed is rsm's
    failure (its row says so), not the file's."""
    c = problem.campaign
    if problem.all_failed(evals):
        if all(g.lower is not None and g.upper is not None for g in problem.goals):
            return
        error = first_error(problem.store.frame("tune"))
        first = f"; the first error: {error}" if error else ""
        raise InputError(f"{c.path}: every run of the campaign's {len(evals)} design points failed, so there is "
                         f"nothing to tune (their errors are in {shown_path(problem.store.path)}){first}")
    for g in problem.goals:
        if not np.isfinite(np.asarray(observed.get(g.response, []), dtype=float)).any():
            raise InputError(f"{c.path}: responses: no run of the campaign's {len(evals)} design points returned "
                             f"'{g.response}', so its goal has nothing to go by")


def _checked(spec: TunersSpec, rt: Runtime, path: Path, default_sampler: str | None) -> list[dict]:
    """Check the whole tuners file before any run; returns the held-out scenarios.

    Each method's budget and packages (``check`` of :data:`rsm_tune.tuners.CHECKS`), the
    campaign's goals (something for the desirability to weigh), and the runs the target can be asked
    for in advance (the design's points on the training scenarios, the defaults on the held-out ones)
    against the target's own checks.
    """
    c = rt.spec
    for m in spec.methods:
        try:
            CHECKS.get(m, lambda *_, **__: None)(c, spec.budget, features=rt.flight_features)
        except InputError as exc:
            raise InputError(f"{path}: {exc}") from None
    if all(g.goal == "none" for g in campaign_goals(c)):
        raise InputError(f"{path}: campaign: {c.path.name} gives no response a goal (minimize, maximize, target "
                         "or in_range), so there is no desirability to compare the tuners by")
    heldout = resolve_heldout(c, ValidationSpec(scenarios=spec.heldout).scenarios, spec.sampler, f"{path}: heldout",
                              folder=path.parent, default_sampler=default_sampler, sampler_key=f"{path}: sampler")
    runs = [(f"design point {i + 1}, scenario '{sc['name']}'", evaluation_params(c, rt.seeded, sc, point, "rsm", 0, i))
            for i, point in enumerate(design_points(c)) for sc in c.scenarios or [{"name": ""}]]
    runs += [(f"held-out scenario '{sc['name']}'", heldout_params(c, rt.seeded, sc, {})) for sc in heldout]
    if c.reference is not None:
        check_point_params(c, rt.target, "reference", c.reference, "the reference")
        table = reference_runs(c, rt.seeded, (c.scenarios or [{"name": ""}]) + heldout)
        runs += [(f"reference run, scenario '{s}'", prm) for s, prm in zip(table["scenario"], table["params"])]
    check_runs(rt.target(), c.recorded_names, runs, str(path))
    return heldout


def _tune_all(spec: TunersSpec, problem: Problem) -> dict[str, list[tuple[int, Tuned]]]:
    """Each method's answers: one per seed for the randomised ones, one for rsm and defaults."""
    out = {}
    for m in spec.methods:
        seeds = spec.seeds if m in RANDOMISED else [0]
        out[m] = [(s, METHODS[m](problem, spec.budget, s)) for s in seeds]
    return out


def heldout_params(c, seeded, scenario: dict, point: dict) -> dict:
    """The parameters of a chosen point's run on a held-out scenario.

    Parameters
    ----------
    c : FrozenSpec
        The campaign's parts.
    seeded : callable
        A run's params with its seed (:meth:`rsm_tune.runtime.Runtime.seeded`).
    scenario : dict
        The held-out scenario.
    point : dict
        The chosen factor values (actual units; ``{}`` for the target's defaults).

    Returns
    -------
    dict
        :func:`rsm_tune.targets.target_params`, with the run's seed where the target is random
        (``seeded``, identity ``("heldout", the point's sorted [factor, value]
        pairs, scenario name)``: a point's runs are the same whichever method chose it).
    """
    identity = ("heldout", sorted([k, v] for k, v in point.items()), scenario["name"])
    return seeded(target_params(c.fixed, scenario, point), identity)


def _heldout_values(problem: Problem, points: list, scenarios: list[dict]) -> tuple[list[dict], list[int]]:
    """Per point: response -> per-scenario values (NaN for a failed flight) on the held-out flights; and the
    runs' ids.  A point of ``None`` (a failed answer's) is not flown: NaN on every flight; a list of points
    (a schedule's) flies each flight at its own."""
    c = problem.campaign
    flown = [p for p in points if p is not None]
    rows = []
    for point in flown:
        for p, sc in zip(point if isinstance(point, list) else [point] * len(scenarios), scenarios):
            params = heldout_params(c, problem.seeded, sc, p)
            key = digest({"params": fingerprint(params, c.folder), "scenario": sc["name"]})
            rows.append({"run_id": 0, "std_order": 0, "run_order": 0, "point_type": "heldout", "arm": "heldout",
                         "replicate": 1, "scenario": sc["name"], "params": params, "key": key})
    ids, outcomes = problem.run_keyed(pd.DataFrame(rows), "heldout", "held-out") if rows else ([], {})
    n = len(scenarios)
    chunks = iter([[outcomes[r] for r in ids[i * n:(i + 1) * n]] for i in range(len(flown))])
    out = []
    per_flight = [g for g in problem.goals if g.response not in c.spreads]  # a spread has no value per flight
    for point in points:
        chunk = next(chunks) if point is not None else [(RunStatus.FAILED, {})] * n
        vals = problem.flight_values(chunk, scenarios)
        ok = np.array([status == RunStatus.OK for status, _ in chunk], dtype=bool)
        # a failed run has no desirability (it was D 0 beside its null responses); an ok run's missing response is 0
        vals["desirability"] = np.where(ok, flight_desirabilities(per_flight, vals), np.nan)
        out.append(vals)
    return out, ids


def _failure(problem: Problem, kind: str, ids: list[int]) -> AllFailed | None:
    """The :class:`~rsm_tune.store.AllFailed` of the runs ``ids`` (of ``kind``) when every one failed, else None."""
    frame = problem.store.frame(kind)
    runs = frame[frame.run_id.isin(ids)] if len(frame) else frame
    return every_run_failed(runs, "training" if kind == "tune" else "held-out")


def _judged(problem: Problem, m: str, answers: list, heldout: list[dict], names) -> MethodEntry:
    """A method's entry: its answers flown on the held-out scenarios (not a failed answer), and whether every
    one of its training runs, or of its held-out runs, failed."""
    flown = [None if t.failed else _scheduled(problem, t.schedule, heldout) if t.schedule else t.point
             for _, t in answers]
    values, ids = _heldout_values(problem, flown, heldout)
    failed = _failure(problem, "tune", list(problem.runs.get(m, {}))) or _failure(problem, "heldout", ids)
    entry = method_entry(problem.campaign, answers, values, names, failed)
    if any(t.schedule for _, t in answers):
        entry = replace(entry, schedule=[t.schedule for _, t in answers],
                        heldout_points=[f if isinstance(f, list) else None for f in flown])
    return entry


def _scheduled(problem: Problem, schedule: dict, heldout: list[dict]) -> list[dict]:
    """Each held-out flight's gains: the ones its features (:meth:`rsm_tune.runtime.Runtime.flight_features`)
    look up in ``schedule``."""
    features = problem.flight_features(heldout, "heldout")
    table = Schedule.from_dict(schedule)
    return [dict(table.lookup(features[sc["name"]]).params) for sc in heldout]


def _folder_hash(campaign_hash: str) -> str:
    """The hash a tuners folder's store is bound to: its campaign's, marked as a tuners folder's."""
    return digest({"tuners": campaign_hash})


def run_tuners(path, out=None, executor=None, workers=None, address=None, quiet=False, force=False,
               default_sampler=None) -> TunersRun:
    """Run (or resume) a tuner comparison and write tuners.json, report.html and report.md.

    Every evaluation and held-out run is stored (``runs.sqlite``; TPE's studies
    in ``optuna.sqlite``), so running the same file again reruns nothing that
    is stored.

    Returns
    -------
    TunersRun
    """
    spec, raw, path = load_tuners(path)
    loaded = _campaign(spec, path)
    rt = Runtime(loaded.frozen)
    c = rt.spec
    out_dir = output_dir(path.parent, spec.output, out, path)
    settings = executor_settings(spec.executor, executor, workers, address)
    heldout = _checked(spec, rt, path, default_sampler)
    check_output_folder(path, out_dir)
    check_unchanged(loaded, out_dir, f"restore what changed, or move {shown_path(out_dir)} aside (or give --out) to "
                    "start afresh", recorded_as=_folder_hash)
    meta = {"path": Path(os.path.relpath(path, out_dir)).as_posix(), "spec": raw, "kind": "tuners"}
    with Pipeline.claim(out_dir, _folder_hash(content_hash(c)), meta) as store:
        problem = _limits_problem(rt, store, settings, quiet)
        answers = _tune_all(spec, problem)
        names = target_parameter_names(rt.target)
        methods = {m: _judged(problem, m, ans, heldout, names) for m, ans in answers.items()}
        tests, verdict = judge(methods, len(heldout), scenario_words(c.fixed))
        where = relative({"campaign": str(c.path), "workshop": c.fixed.get("workshop")}, path.parent)
        result = TunerResult(name=spec.name, campaign=where["campaign"], budget=spec.budget,
                             workshop=where["workshop"], seeds=spec.seeds, responses=list(c.response_names),
                             units=c.response_units,
                             limits={g.response: [g.lower, g.upper] for g in problem.goals},
                             goals={g.response: g.to_dict() for g in problem.goals},
                             heldout_scenarios=[relative(dict(s), path.parent) for s in heldout],
                             methods=methods, tests=tests, verdict=verdict)
        notes = _write(out_dir, raw, result, force)
        return TunersRun(result, out_dir, problem.executed, problem.reused, notes)


@dataclass(frozen=True)
class TunersContext:
    """What the tuner comparison's output steps read: the tuners file's mapping, the result and tuners.json's
    text."""

    raw: dict
    result: TunerResult
    text: str


class TunersStep(Step):
    """tuners.json: every method's answers judged on the held-out flights, and the verdict."""

    name, writes = "tuners", ("tuners.json",)

    def inputs(self) -> str:
        return inputs_hash("tuners", self.ctx.raw, self.ctx.text)

    def make(self) -> Made:
        return Made({"tuners.json": self.ctx.text}, "tuners.json: written")


class TunersReportStep(Step):
    """report.html and report.md of the tuner comparison."""

    name, reads, writes = "report", ("tuners.json",), ("report.html", "report.md")

    def inputs(self) -> str:
        return inputs_hash("tuners report", self.ctx.raw, self.ctx.text)

    def make(self) -> Made:
        from .report.tuners import render_tuners  # matplotlib and Jinja2 load only for a report
        return Made(render_tuners(self.ctx.result), "report.html, report.md: written")


#: the tuner comparison's output steps, in order (after its runs, which the store keeps)
TUNERS_STEPS: list = [TunersStep, TunersReportStep]


def _write(out_dir: Path, raw: dict, result: TunerResult, force: bool) -> list[str]:
    return Pipeline(TUNERS_STEPS, out_dir, force).run(TunersContext(raw, result, json_text(result.to_dict())))
