"""The comparison study: arms x scenarios x replicates through the runner and store, with statistics.

Per metric (the paper's Tables 7 and 8): mean, standard deviation, n and
success rate per arm; a one-way ANOVA over all of an arm's ok runs
(``scipy.stats.f_oneway``); Tukey HSD pairs (``statsmodels``
``pairwise_tukeyhsd``); and, with several scenarios, the blocked analysis
``metric ~ arm + scenario`` (statsmodels OLS, Type II ANOVA), the honest test for
deterministic planners whose runs vary only across scenarios.  Where there is
no variance within arms the tests are undefined: a note says so instead of
printing infinities.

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

import numpy as np
import pandas as pd
import statsmodels.formula.api as smf
from pydantic import BaseModel, ConfigDict, Discriminator, Field, Tag, model_validator
from scipy import stats
from statsmodels.stats.anova import anova_lm
from statsmodels.stats.multicomp import pairwise_tukeyhsd

from . import __version__
from .benchmarkdb import benchmark_db
from .command import TargetRef, command_identity
from .contracts import RunStatus
from .errors import InputError
from .executors import ExecutorSettings, executor_settings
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
from .store import SUPERSEDED, Store, every_run_failed, write_csv
from .summary import human, note_numbers, table
from .targets import check_runs, import_target, seeded, seeding, target_params
from .validation import heldout_sampler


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


def _anova_note(groups: dict) -> tuple[float | None, float | None, str | None, float]:
    vals = [np.asarray(v, float) for v in groups.values() if len(v)]
    if len(vals) < 2:
        return None, None, "fewer than two arms have successful runs", 0.0
    within = float(sum(((v - v.mean()) ** 2).sum() for v in vals))
    allv = np.concatenate(vals)
    between = float(((allv - allv.mean()) ** 2).sum()) - within
    if sum(len(v) for v in vals) - len(vals) < 1:
        return None, None, "no replicated runs within arms: the one-way test has no error term", within
    if within <= 1e-12 * max(1.0, float(np.abs(allv).max()) ** 2):
        if between <= 1e-12 * max(1.0, float(np.abs(allv).max()) ** 2):
            return None, None, "every run of every arm gives the same value: nothing to test", within
        return None, None, ("no variance within arms (the planners are deterministic here): the F ratio is "
                            "infinite and no p-value is meaningful; use several scenarios and the blocked "
                            "analysis"), within
    f, p = stats.f_oneway(*vals)
    return float(f), float(p), None, within


def metric_stats(df: pd.DataFrame, metric: str, arms: list[str]) -> dict:
    """Summary, one-way ANOVA, blocked ANOVA and Tukey HSD of one metric over the runs ``df``."""
    ok = df[(df.status == RunStatus.OK) & df[metric].notna()] if metric in df else df.iloc[0:0]
    summary = {}
    groups = {}
    for a in arms:
        mine = df[df.arm == a]
        v = ok.loc[ok.arm == a, metric].to_numpy(dtype=float) if len(ok) else np.array([])
        groups[a] = v
        sd = float(v.std(ddof=1)) if len(v) > 1 else None
        if sd is not None and sd <= 1e-12 * max(1.0, abs(float(v.mean()))):
            sd = 0.0  # identical runs: rounding in the mean is not spread
        summary[a] = {"mean": float(v.mean()) if len(v) else None, "std": sd, "n": int(len(v)),
                      "success_rate": float((mine.status == RunStatus.OK).mean()) if len(mine) else 0.0}
    f, p, note, within = _anova_note(groups)
    tukey = []
    if note is None:
        data = ok[ok.arm.isin([a for a, v in groups.items() if len(v)])]
        res = pairwise_tukeyhsd(data[metric].to_numpy(dtype=float), data.arm.to_numpy(), alpha=0.05)
        g = res.groupsunique
        k = 0
        for i in range(len(g)):
            for j in range(i + 1, len(g)):
                tukey.append({"a": str(g[i]), "b": str(g[j]), "diff": float(res.meandiffs[k]),
                              "ci": [float(res.confint[k, 0]), float(res.confint[k, 1])],
                              "p_adj": float(res.pvalues[k]), "reject": bool(res.reject[k])})
                k += 1
    blocked = None
    if ok["scenario"].nunique() > 1 if len(ok) else False:
        blocked = _blocked(ok, metric)
    return {"summary": summary, "anova": {"f": f, "p": p, "note": note}, "blocked": blocked, "tukey": tukey}


def _blocked(ok: pd.DataFrame, metric: str) -> dict:
    data = pd.DataFrame({"y": ok[metric].to_numpy(dtype=float), "arm": ok.arm.astype(str).to_numpy(),
                         "scenario": ok.scenario.astype(str).to_numpy()})
    if data.arm.nunique() < 2:
        return {"f": None, "p": None, "note": "fewer than two arms have successful runs"}
    res = smf.ols("y ~ C(arm) + C(scenario)", data=data).fit()
    if res.df_resid < 1:
        return {"f": None, "p": None, "note": "no degrees of freedom left for error"}
    if res.ssr <= 1e-12 * max(1.0, float((data.y ** 2).sum())):
        return {"f": None, "p": None, "note": "arm and scenario explain every run exactly: no error to test against"}
    table = anova_lm(res, typ=2)
    return {"f": float(table.loc["C(arm)", "F"]), "p": float(table.loc["C(arm)", "PR(>F)"]), "note": None}


def failed_arms(df: pd.DataFrame, arms: list[str]) -> dict:
    """Arm -> :func:`~rsm_tune.store.every_run_failed` of its runs ``df``, for each arm whose every run failed."""
    out = {}
    for a in arms:
        failed = every_run_failed(df[df.arm == a] if len(df) else df)
        if failed:
            out[a] = failed
    return out


def left_out(result: dict) -> str | None:
    """The sentence on the arms whose every run failed (left out of every verdict), and whether anything was
    compared; None when no arm failed."""
    failed = result.get("failed") or {}
    if not failed:
        return None
    text = "Left out, every run failed: " + "; ".join(f"{a} ({f['text']})" for a, f in failed.items()) + "."
    if result.get("compared", True):
        return text
    left = [a for a in result["arms"] if a not in failed]
    alone = f"{left[0]} alone has successful runs" if left else "no arm has a successful run"
    return f"Nothing could be compared: {alone}. {text}"


def study_stats(df: pd.DataFrame, study: Study) -> dict:
    """The comparison JSON: arms, per-metric statistics, and a verdict per metric (:func:`verdict`).

    An arm whose every run failed is in ``failed`` (arm -> ``{"runs", "error", "text"}``, the text
    ``failed: N of N runs; the first error: ...``): it has no mean and is in no verdict.  ``compared`` is
    false when fewer than two arms have a successful run; ``left_out`` says both (:func:`left_out`).
    """
    arms = [a["name"] for a in study.arms]
    metrics = {m: metric_stats(df, m, arms) for m in study.spec.metrics}
    failed = failed_arms(df, arms)
    result = {"arms": arms, "scenarios": [s["name"] for s in study.scenarios], "metrics": metrics,
              "verdicts": {m: verdict(m, r, study.spec.goals.get(m)) for m, r in metrics.items()},
              "failed": failed, "compared": len(arms) - len(failed) >= 2}
    result["left_out"] = left_out(result)
    return result


def readable(metric: str, value: float | None) -> str:
    """A metric's value in the units a person reads: seconds below one as ms, metres, degrees."""
    if value is None:
        return "n/a"
    units = next((u for end, u in (("_s", "s"), ("_m", "m"), ("_deg", "degrees")) if metric.endswith(end)), "")
    return human(value, units, 3 if units == "s" else 4)


def verdict(metric: str, stats_: dict, goal: str | None) -> dict:
    """The best arm of one metric (``goal`` min or max; without one, the lowest), the runner-up, the margin,
    and whether it is significant: the blocked test where there are scenarios, else Tukey's pair, else
    the one-way test; untested (with the reason) when no test applies."""
    arms = [(a, s["mean"]) for a, s in stats_["summary"].items() if s["mean"] is not None]
    if not arms:
        return {"best": None, "statement": f"{metric}: no arm has a successful run"}
    ranked = sorted(arms, key=lambda x: x[1], reverse=(goal == "max"))
    best, value = ranked[0]
    word = {"min": "best (lowest)", "max": "best (highest)", None: "lowest"}[goal]
    out = {"goal": goal, "best": best, "value": value, "runner_up": None, "margin": None, "margin_pct": None,
           "test": None, "p": None, "significant": None}
    if len(ranked) == 1:
        return {**out, "statement": f"{metric}: {word} {best}, {readable(metric, value)} (the only arm with runs)"}
    second, v2 = ranked[1]
    margin = value - v2
    worst, vw = ranked[-1]
    out.update({"runner_up": second, "margin": margin, "margin_pct": 100 * margin / v2 if v2 else None,
                "worst": worst, "worst_value": vw})
    blocked, tukey = stats_.get("blocked"), stats_.get("tukey") or []
    pair = next((t for t in tukey if {t["a"], t["b"]} == {best, second}), None)
    if blocked and blocked.get("p") is not None:
        out.update({"test": "blocked (arm + scenario), all arms", "p": blocked["p"]})
    elif pair is not None:
        out.update({"test": f"Tukey HSD, {best} against {second}", "p": pair["p_adj"]})
    elif stats_["anova"]["p"] is not None:
        out.update({"test": "one-way ANOVA, all arms", "p": stats_["anova"]["p"]})
    if out["p"] is not None:
        out["significant"] = bool(out["p"] < 0.05)
        sig = f"{out['test']} p = {out['p']:.3g}: {'significant' if out['significant'] else 'not significant'}"
    else:
        note = (blocked or {}).get("note") or stats_["anova"]["note"] or "no test applies"
        sig = f"untested ({note.split(':')[0]})"
    pct = "" if out["margin_pct"] is None else f", {out['margin_pct']:+.1f} %"
    last = f"; last {worst}, {readable(metric, vw)}" if len(ranked) > 2 else ""
    out["statement"] = (f"{metric}: {word} {best}, {readable(metric, value)}; next {second}, "
                        f"{readable(metric, v2)} ({'+' if margin >= 0 else '-'}{readable(metric, abs(margin))}{pct})"
                        f"{last}; {sig}")
    return out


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
    result: dict | None = None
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
        self.ctx.result = read_json(self.ctx.folder / "comparison.json")
        return "comparison.json: up to date"

    def make(self) -> Made:
        self.ctx.result = study_stats(self.ctx.frame, self.ctx.study)
        return Made({"comparison.json": json_text(self.ctx.result)}, "comparison.json: written")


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


def comparison_summary(result: dict) -> str:
    """Text tables of a comparison result: the verdicts, then each metric; notes said once, at the end."""
    notes, _ = note_numbers(result)
    failed = result.get("failed") or {}
    lines = [v["statement"] for v in result.get("verdicts", {}).values()] + (
        [result["left_out"]] if result.get("left_out") else []) + [""]

    def said(note):
        return f"see note [{notes.index(note) + 1}]"

    for m, r in result["metrics"].items():
        u = "s" if m.endswith("_s") else ""  # seconds below one in ms
        rows = [[a, failed[a]["text"] if a in failed else human(s["mean"], u, 6, suffix=False),
                 human(s["std"], u, 4, suffix=False), s["n"], f"{s['success_rate']:.2f}"]
                for a, s in r["summary"].items()]
        lines.append(f"{m}")
        lines.append(table(["arm", "mean", "std", "n", "success"], rows))
        an = r["anova"]
        lines.append("one-way ANOVA: " + (said(an["note"]) if an["note"] else f"F = {an['f']:.4g}, p = {an['p']:.4g}"))
        if r["blocked"]:
            b = r["blocked"]
            lines.append("blocked (arm + scenario): "
                         + (said(b["note"]) if b["note"] else f"F = {b['f']:.4g}, p = {b['p']:.4g}"))
        for t in r["tukey"]:
            lines.append(f"  Tukey {t['a']} vs {t['b']}: diff {human(t['diff'], u, 4)}, p_adj {t['p_adj']:.4g}"
                         f"{' (significant)' if t['reject'] else ''}")
        lines.append("")
    lines += [f"[{i}] {n}" for i, n in enumerate(notes, start=1)]
    return "\n".join(lines)
