"""The comparison study: arms x scenarios x replicates through the runner and store, with statistics
(:mod:`rsm_tune.comparison`: per metric and arm, the tests and a verdict per metric).

Run order interleaves the arms (replicate, then scenario, then arm), so that
drift in the machine's speed spreads over every arm.
"""
from __future__ import annotations

import os
import re
import sys
from dataclasses import dataclass, field
from pathlib import Path
from typing import Annotated, Any, Literal, Optional, Union

import pandas as pd
from pydantic import BaseModel, ConfigDict, Discriminator, Field, Tag, model_validator

from . import __version__
from .benchmarkdb import benchmark_db
from .command import TargetRef, command_identity
from .comparison import ComparisonResult, comparison_stats, comparison_summary
from .errors import InputError
from .executors import ExecutorSettings, executor_settings
from .heldout import heldout_sampler
from .outputs import (
    CommandRun,
    check_output_folder,
    file_sha,
    inputs_hash,
    json_text,
    read_json,
    timing_warning,
)
from .paths import digest, file_marks, fingerprint, inside, resolve_paths
from .pipeline import Made, Pipeline, Step
from .runner import run_pending
from .specfile import RandomScenarios, RunSections, output_dir, read_yaml, validate
from .store import SUPERSEDED, Store, write_csv
from .targets import check_runs, import_target, seeded, seeding, target_params


class ArmSpec(BaseModel):
    """An arm: its name, inline params, an optional params file; any other key is a param too."""

    model_config = ConfigDict(extra="allow")
    name: str
    params: dict[str, Any] = Field(default_factory=dict)
    params_file: Optional[str] = None


def _scenarios_kind(value) -> str:
    return "random-scenarios" if isinstance(value, dict) else "scenario-list"


class CompareSpec(RunSections):
    name: str
    target: Optional[TargetRef] = None
    sampler: Optional[str] = None
    figures: Optional[str] = None
    workshop: Optional[str] = None
    fixed: dict[str, Any] = Field(default_factory=dict)
    arms: list[ArmSpec] = Field(min_length=2)
    scenarios: Annotated[Union[Annotated[list[dict[str, Any]], Tag("scenario-list")],
                               Annotated[dict[str, RandomScenarios], Tag("random-scenarios")]],
                         Discriminator(_scenarios_kind)] = Field(default_factory=list)
    replicates: int = Field(default=1, ge=1, le=100_000)
    metrics: list[str] = Field(min_length=1)
    goals: dict[str, Literal["min", "max"]] = Field(default_factory=dict)
    #: OMPL's run columns of benchmark.db -> the metric that fills each (``time``: the run's duration if unset)
    benchmark: dict[str, str] = Field(default_factory=dict)
    output: str = "comparison"

    @model_validator(mode="after")
    def _check(self):
        for k in self.goals:
            if k not in self.metrics:
                raise ValueError(f"goals: '{k}' is not among the metrics ({', '.join(self.metrics)})")
        for k, m in self.benchmark.items():
            if m not in self.metrics:
                raise ValueError(f"benchmark.{k}: '{m}' is not among the metrics ({', '.join(self.metrics)})")
            if not re.fullmatch(r"[a-z][a-z0-9_]*", k) or k in ("id", "experimentid", "plannerid", "solved", "status"):
                raise ValueError(f"benchmark: '{k}' is not a column OMPL's runs table can take (lower-case "
                                 "letters, digits and '_'; not id, experimentid, plannerid, solved or status)")
        names = [a.name for a in self.arms]
        for i, n in enumerate(names):
            if n in names[:i]:
                raise ValueError(f"arms[{i}]: duplicate name '{n}'")
        if isinstance(self.scenarios, dict) and set(self.scenarios) != {"random"}:
            raise ValueError("scenarios: a list, or {random: {count, seed}}")
        if isinstance(self.scenarios, list):
            for i, s in enumerate(self.scenarios):
                if "name" not in s:
                    raise ValueError(f"scenarios[{i}]: missing key 'name'")
        n_sc = self.scenarios["random"].count if isinstance(self.scenarios, dict) else max(1, len(self.scenarios))
        total = len(self.arms) * n_sc * self.replicates
        if total > self.max_runs:
            raise ValueError(f"{total:,} runs ({len(self.arms)} arms x {n_sc} scenario(s) x {self.replicates} "
                             f"replicate(s)) exceed max_runs = {self.max_runs:,}; raise max_runs to allow it")
        return self


class Study:
    """A loaded comparison file with its arms' parameters resolved."""

    def __init__(self, spec: CompareSpec, path: Path, raw: dict, default_target=None, default_sampler=None):
        self.spec, self.path, self.folder, self.raw = spec, path, path.parent, raw
        self.target = spec.target or default_target
        if not self.target:
            raise InputError(f"{path}: target: missing key")
        fixed = dict(spec.fixed)
        if spec.workshop:
            fixed["workshop"] = spec.workshop
        self.fixed = resolve_paths(fixed, self.folder, f"{path}:")
        self.arms = []
        for i, arm in enumerate(spec.arms):
            params: dict = {}
            if arm.params_file:
                pf = Path(arm.params_file)
                pf = pf if pf.is_absolute() else self.folder / pf
                data = read_yaml(pf)
                if not isinstance(data, dict) or not isinstance(data.get("params"), dict):
                    raise InputError(f"{path}: arms[{i}].params_file: {pf} has no 'params' mapping")
                params.update(data["params"])
            params.update({k: v for k, v in (arm.model_extra or {}).items()})
            params.update(arm.params)
            self.arms.append({"name": arm.name, "params": params})
        if isinstance(spec.scenarios, dict):
            sampler = heldout_sampler(self.target, spec.sampler, default_sampler, f"{path}: sampler")
            fn = import_target(sampler, self.folder, f"{path}: sampler")
            r = spec.scenarios["random"]
            self.scenarios = [dict(s) for s in fn(dict(self.fixed), r.count, r.seed)]
        else:
            self.scenarios = [resolve_paths(s, self.folder, f"{path}: scenarios[{i}]")
                              for i, s in enumerate(spec.scenarios)] or [{"name": ""}]

    @property
    def name(self) -> str:
        return self.spec.name

    def content_hash(self) -> str:
        """Hash of what every run depends on: the target, the metrics and the files in ``fixed`` (by content).

        Arms, scenarios and replicates are not in it: each run is keyed by its
        own arm, parameters, scenario and replicate (:meth:`runs`), so a change
        there re-runs only the runs it changes.
        """
        files = {k: v for k, v in fingerprint(self.fixed, self.folder).items()
                 if isinstance(v, str) and v.startswith("sha256:")}
        return digest({"target": command_identity(self.target, self.folder), "metrics": sorted(self.spec.metrics),
                       "files": files})

    def fingerprint(self) -> dict:
        """Everything the study's results depend on, with files by content (for output manifests)."""
        return {"target": command_identity(self.target, self.folder), "fixed": fingerprint(self.fixed, self.folder),
                "arms": [{"name": a["name"], "params": fingerprint(a["params"], self.folder)} for a in self.arms],
                "scenarios": [fingerprint(s, self.folder) for s in self.scenarios],
                "replicates": self.spec.replicates, "metrics": self.spec.metrics, "goals": self.spec.goals}

    def output_dir(self, override=None) -> Path:
        return output_dir(self.folder, self.spec.output, override, self.path)

    def runs(self) -> pd.DataFrame:
        """The run table (replicate, then scenario, then arm), each run with its ``key``."""
        rows = []
        hook = seeding(import_target(self.target, self.folder, f"{self.path}: target"))
        for rep in range(1, self.spec.replicates + 1):
            for sc in self.scenarios:
                for arm in self.arms:
                    params = seeded(hook, target_params(self.fixed, sc, arm["params"]), 0,
                                    ("compare", arm["name"], sc["name"], rep))
                    n = len(rows) + 1
                    key = digest({"arm": arm["name"], "params": fingerprint(params, self.folder),
                                  "scenario": sc["name"], "replicate": rep})
                    rows.append({"run_id": n, "std_order": 0, "run_order": n, "point_type": "arm", "arm": arm["name"],
                                 "replicate": rep, "scenario": sc["name"], "params": params, "key": key})
        return pd.DataFrame(rows)

    def study_dict(self) -> dict:
        return {"name": self.name, "fixed": self.fixed, "arms": self.arms, "scenarios": self.scenarios}


def load_study(path, default_target=None, default_sampler=None) -> Study:
    """Load and validate a comparison file (the same rules as campaign files)."""
    path = Path(path).resolve() if Path(path).exists() else Path(path)
    data = read_yaml(path)
    spec = validate(CompareSpec, data, path, "comparison")
    study = Study(spec, path, data, default_target, default_sampler)
    import_target(study.target, study.folder, f"{path}: target")
    return study


def study_stats(df: pd.DataFrame, study: Study) -> ComparisonResult:
    """The comparison JSON of the study's runs ``df`` (:func:`rsm_tune.comparison.comparison_stats`)."""
    return comparison_stats(df, [a["name"] for a in study.arms], [s["name"] for s in study.scenarios],
                            study.spec.metrics, study.spec.goals)


class StudyRun(CommandRun):
    """What ``run_study`` did: the statistics (comparison.json's content) and the run's own account."""

    def tables(self) -> str:
        return comparison_summary(self.result)


@dataclass
class StudyContext:
    """What the comparison's steps share: the study, its store (its folder's lock held), the executor, and what
    earlier steps made (the current runs' frame, the statistics, the figures' paths, the runs' counts)."""

    study: Study
    store: Store
    settings: ExecutorSettings
    quiet: bool = False
    frame: pd.DataFrame | None = None
    result: ComparisonResult | None = None
    figures: list = field(default_factory=list)
    executed: int = 0
    reused: int = 0

    @property
    def folder(self) -> Path:
        return self.store.folder


class StudyRunsStep(Step):
    """Match the study's runs with the store and run the missing ones; runs.csv; the current runs' frame.  The
    store keeps the runs up to date one by one: no inputs hash."""

    name, writes = "runs", ("runs.csv",)

    def inputs(self) -> None:
        return None

    def make(self) -> Made:
        ctx, study, store = self.ctx, self.ctx.study, self.ctx.store
        table = study.runs()
        runs = store.sync_keyed(table, base=study.folder)
        pending = store.pending_runs(dict(zip(runs["run_id"], runs["params"])), failed=False)
        warn = timing_warning(study.spec.metrics, ctx.settings, "metric")
        if warn and pending:
            print(warn, file=sys.stderr)
        run_pending(store, pending, study.target, str(study.folder), study.spec.metrics, ctx.settings,
                    study.spec.timeout_s, study.spec.retries, quiet=ctx.quiet, desc=study.name)
        ctx.executed, ctx.reused = len(pending), len(runs) - len(pending)
        write_csv(store, ctx.folder / "runs.csv", [], study.spec.metrics, arms=True)
        frame = store.frame()
        ctx.frame = frame[frame.status != SUPERSEDED] if len(frame) else frame
        return Made()


class StatisticsStep(Step):
    """comparison.json: the statistics of the current runs."""

    name, writes = "comparison", ("comparison.json",)

    def inputs(self) -> str:
        return inputs_hash("comparison", self.ctx.study.fingerprint(), self.ctx.store.digest())

    def reuse(self) -> str:
        self.ctx.result = read_json(self.ctx.folder / "comparison.json", ComparisonResult.from_dict)
        return "comparison.json: up to date"

    def make(self) -> Made:
        self.ctx.result = study_stats(self.ctx.frame, self.ctx.study)
        return Made({"comparison.json": json_text(self.ctx.result.to_dict())}, "comparison.json: written")


class BenchmarkStep(Step):
    """benchmark.db: every current run in OMPL's benchmark database (Planner Arena opens it)."""

    name, writes = "benchmark", ("benchmark.db",)

    def inputs(self) -> str:
        study = self.ctx.study
        return inputs_hash("benchmark", study.fingerprint(), study.spec.benchmark, self.ctx.store.digest())

    def make(self) -> Made:
        study = self.ctx.study
        arms = [{"name": a["name"], "settings": fingerprint(a["params"], study.folder)} for a in study.arms]
        scenarios = [{"name": sc["name"], "setup": {"scenario": fingerprint(sc, study.folder),
                                                    "fixed": fingerprint(study.fixed, study.folder)}}
                     for sc in study.scenarios]
        meta = {"name": study.name, "version": f"rsm-tune {__version__}",
                "timelimit": float(study.spec.timeout_s or 0), "runcount": study.spec.replicates}
        data = benchmark_db(self.ctx.frame, arms, scenarios, study.spec.metrics, meta, study.spec.benchmark)
        return Made({"benchmark.db": data}, "benchmark.db: written")


class FiguresStep(Step):
    """The study's own figures (its ``figures`` hook), drawn when the study changed; the hook writes them, the
    manifest records them as they are."""

    name, writes = "figures", ("figures/",)

    def left_out(self) -> str | None:
        self.ctx.figures = self.outputs.files("figures")
        return None if self.ctx.study.spec.figures else "the comparison names no figures hook"

    def inputs(self) -> str:
        return inputs_hash("figures", self.ctx.study.fingerprint(), self.ctx.study.spec.figures)

    def reuse(self) -> None:
        return None

    def make(self) -> Made:
        study, out_dir = self.ctx.study, self.ctx.folder
        hook = import_target(study.spec.figures, study.folder, f"{study.path}: figures")
        # sorted, as the manifest lists them: the report does not depend on whether the figures were redrawn
        figures = sorted(Path(os.path.relpath(Path(p).resolve(), out_dir.resolve())).as_posix()
                         for p in hook(study.study_dict(), str(out_dir / "figures")))
        outside = next((f for f in figures if not inside(out_dir, f)), None)
        if outside is not None:
            raise InputError(f"{study.path}: figures: the hook returned {outside!r}, which is not inside {out_dir}")
        self.ctx.figures = figures
        return Made(own=figures, note=f"figures: {len(figures)} drawn")


class ComparisonReportStep(Step):
    """report.html and report.md of the comparison."""

    name, reads, writes = "report", ("comparison.json", "figures/"), ("report.html", "report.md")

    def inputs(self) -> str:
        ctx, out_dir = self.ctx, self.ctx.folder
        return inputs_hash("comparison report", ctx.study.raw, ctx.study.fingerprint(),
                           file_sha(out_dir / "comparison.json"), {f: file_sha(out_dir / f) for f in ctx.figures})

    def make(self) -> Made:
        from .report.comparison import render_comparison  # matplotlib and Jinja2 load only for a report
        ctx = self.ctx
        return Made(render_comparison(ctx.study, ctx.frame, ctx.result, ctx.figures), "report.html, report.md: written")


#: the comparison's steps, in order (``rsm-tune compare``)
COMPARISON_STEPS: list = [StudyRunsStep, StatisticsStep, BenchmarkStep, FiguresStep, ComparisonReportStep]


def run_study(path, out=None, executor=None, workers=None, address=None, fresh=False, quiet=False,
              default_target=None, default_sampler=None, force=False) -> StudyRun:
    """Run (or resume) a comparison study, then write comparison.json, runs.csv, figures and reports.

    Runs are matched with the store by their key: the runs of unchanged arms
    are reused, those of changed arms run again and the old ones are kept as
    ``superseded``.  Outputs whose inputs did not change are left as they are
    (``force`` recomputes them).

    Returns
    -------
    StudyRun
        The statistics, the runs executed and reused, and each step's note.
    """
    study = load_study(path, default_target, default_sampler)
    out_dir = study.output_dir(out)
    settings = executor_settings(study.spec.executor, executor, workers, address)
    meta = {"path": Path(os.path.relpath(study.path, out_dir)).as_posix(), "spec": study.raw, "kind": "comparison"}
    table = study.runs()
    labelled = [(f"arm '{a}', scenario '{sc}'", p)
                for a, sc, p in zip(table["arm"], table["scenario"], table["params"])]
    check_runs(import_target(study.target, study.folder, f"{study.path}: target"), study.spec.metrics, labelled,
               str(study.path))
    check_output_folder(study.path, out_dir)
    inputs = file_marks(study.fixed, study.folder)  # kept, to name the file that changed
    with Pipeline.claim(out_dir, study.content_hash(), meta, fresh, inputs, study.folder) as store:
        ctx = StudyContext(study, store, settings, quiet)
        notes = Pipeline(COMPARISON_STEPS, out_dir, force).run(ctx)
        return StudyRun(ctx.result, out_dir, ctx.executed, ctx.reused, notes)
