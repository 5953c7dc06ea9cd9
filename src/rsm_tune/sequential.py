"""Sequential RSM on a campaign output folder: the steepest path (run or not), augmenting a two-level
factorial into a CCD, and a new campaign file recentred on a better region.

``steepest_folder`` fits the folder's model of one response and follows its
path (:mod:`rsm_tune.steepest`), which ends inside the factors' hard limits and
the campaign's linear constraints; with ``run`` the path's points run through the
runner and the store, as runs of kind ``path`` keyed by their settings and
scenario (so a repeated call reuses them), step by step, until the observed
response has failed to improve on the best step for two steps in a row; the
result is written to DIR/steepest.json.  ``augment_folder`` records a second
block in the folder's stored campaign (a CCD's axial block, or N points added
D-optimally given the design's, :func:`rsm_tune.optimal.augment_points`), adds
its runs (no stored run changes) and runs the loop of ``rsm-tune run`` on the
result.  ``recentre`` writes a new
campaign file around a point of a folder.
"""
from __future__ import annotations

import copy
import math
import os
from dataclasses import replace
from pathlib import Path

import numpy as np
import pandas as pd
import yaml

from .analysis import analyze_campaign
from .analysisoptions import AnalysisChanges
from .campaign import Campaign, build_runs, parse_campaign
from .campaignfolder import check_unchanged, load_stored_campaign
from .designspec import TWO_LEVEL
from .errors import InputError
from .executors import ExecutorSettings, executor_settings
from .factors import limit_breach
from .optimal import runs_missing
from .outputs import json_text, read_json, shown_path
from .paths import digest
from .reference import flight_values, reference_values, relative_frame, run_reference, suite_means
from .runner import run_pending
from .runtime import Runtime
from .steepest import SteepestPath, steepest_path
from .stepcontext import StepContext
from .steps import report_step
from .store import Store, write_if_changed
from .targets import check_runs, target_params
from .terms import model_terms
from .workflow import RunSummary, prepare_store, run_loaded, store_design_runs

#: steps without improvement on the best one after which a run path stops
PATIENCE = 2
#: the most runs ``augment --optimal`` adds (the campaign's max_runs also holds)
MAX_AUGMENT = 10_000


def steepest_folder(folder, response: str, goal: str, steps: int = 10, step_size: float = 1.0,
                    by: str = "largest", run: bool = False, executor: str | None = None, workers: int | None = None,
                    address: str | None = None, quiet: bool = True, canonical: int | None = None,
                    analysis: AnalysisChanges | None = None) -> SteepestPath:
    """The steepest path of ``response`` from a campaign folder's fitted model (its analysis options changed
    by ``analysis``; see the module docstring); ``executor``, ``workers`` and ``address`` override the
    campaign's executor section for ``run``."""
    folder = Path(folder)
    loaded = load_stored_campaign(folder)
    rt = Runtime(loaded.frozen)
    c = rt.spec
    if response not in c.response_names:
        raise InputError(f"--response: no response '{response}' (responses: {', '.join(c.response_names)})")
    with Store(folder) as store:
        frame = relative_frame(c, rt.seeded, store)
    fit = analyze_campaign(c, frame, analysis, rt.flight_features).fits[response]
    path = steepest_path(fit, goal, steps, step_size, by, c.limits, canonical, c.constraints, c.region_radius)
    if not run:
        return path
    if not path.path:
        raise InputError(f"--run: {shown_path(folder)}: the path has no step to run ({path.ended})")
    check_unchanged(loaded, folder)
    settings = executor_settings(c.spec.executor, executor, workers, address)
    with prepare_store(c, folder) as store:
        done = _run_path(rt, store, path, settings, quiet)
        write_if_changed(folder / "steepest.json", json_text(done.to_dict()))
        if (folder / "analysis.json").exists():  # the report's section 6 shows the path
            report_step(StepContext(loaded, store, folder, settings, quiet, runtime=rt))
    return done


def _path_runs(rt: Runtime, step) -> pd.DataFrame:
    """One run per scenario at a path step, keyed by its settings (rounded) and scenario."""
    rows = []
    c = rt.spec
    for sc in c.scenarios or [{"name": ""}]:
        key = digest({"path": {k: round(v, 9) for k, v in step.actual.items()}, "scenario": sc["name"]})
        rows.append({"run_id": 0, "std_order": step.step, "run_order": 0, "point_type": "path", "replicate": 1,
                     "scenario": sc["name"], "arm": f"step {step.step}", "key": key,
                     "params": rt.seeded(target_params(c.fixed, sc, step.actual), ("path", step.step, sc["name"]))})
    return pd.DataFrame(rows)


def _observed(rt: Runtime, store: Store, table: pd.DataFrame, response: str, settings, quiet: bool):
    """A path step's observed ``response`` (its mean over the scenarios, a ratio against the reference on each,
    or a spread's SD across them) and how many of its runs gave it; ``(None, 0)`` when none did."""
    c = rt.spec
    flights = c.scenarios or [{"name": ""}]
    run_reference(c, rt.seeded, store, flights, settings, quiet)  # stored by `run`: made here only if missing
    results = store.outcomes(table["run_id"])
    values = flight_values(c, [results[int(r)] for r in table["run_id"]], [{"name": s} for s in table["scenario"]],
                           reference_values(c, rt.seeded, store, flights))
    y = suite_means(c, values).get(response)
    per_run = values.get(c.spreads.get(response, response), np.array([]))
    return (None if y is None else float(y)), int(np.isfinite(per_run).sum())


def _better(y: float, best: float | None, goal: str) -> bool:
    return best is None or (y > best if goal == "max" else y < best)


def _run_path(rt: Runtime, store: Store, path: SteepestPath, settings: ExecutorSettings, quiet: bool) -> SteepestPath:
    """Run the path step by step until it stops improving; the path with its observations."""
    c = rt.spec
    target = rt.target()
    last = "the path ran to its last step" + (f" ({path.ended})" if path.ended else "")
    out, best, best_step, misses, stopped = [], None, None, 0, last
    for step in path.path:
        table = _path_runs(rt, step)
        check_runs(target, c.recorded_names, [(f"path step {step.step}", p) for p in table["params"]], str(c.path))
        table["run_id"] = store.ensure_keyed(table, "path", base=c.folder)
        pending = store.pending_runs(dict(zip(table["run_id"], table["params"])), "path", failed=False)
        run_pending(store, pending, c.spec.target, str(c.folder), c.recorded_names, settings, c.spec.timeout_s,
                    c.spec.retries, quiet=quiet, desc=f"path step {step.step}")
        y, ok = _observed(rt, store, table, path.response, settings, quiet)
        out.append(replace(step, observed=y, runs=len(table), ok=ok))
        if y is not None and _better(y, best, path.goal):
            best, best_step, misses = y, step.step, 0
        else:
            misses += 1
        if misses >= PATIENCE:
            stopped = f"no improvement at steps {step.step - 1} and {step.step}"
            break
    rest = tuple(s for s in path.path if s.step > out[-1].step)
    return replace(path, path=tuple(out) + rest, best_step=best_step, stopped=stopped)


def augment_folder(folder, to: str = "ccd", alpha="rotatable", center: int = 2, run: bool = True,
                   executor: ExecutorSettings | None = None, quiet: bool = True,
                   default_sampler: str | None = None, optimal: int | None = None, model: str | None = None,
                   seed: int | None = None) -> RunSummary:
    """Augment a campaign folder's design with a second block, recorded in the stored campaign, its runs added:
    a two-level factorial into a CCD (axial points and ``center`` centre runs), or, with ``optimal`` N, any
    design by N points chosen D-optimally for ``model`` (default: quadratic, or the campaign's cubic) given
    the runs already made, over the design region (its constraints, discrete factors on their allowed
    values), seeded by ``seed`` (default: the design's).  With ``run``, they run and the analysis,
    optimisation, confirmation, validation and report follow (with blocks)."""
    folder = Path(folder)
    c = load_stored_campaign(folder)
    where = f"{shown_path(folder)}"
    if optimal is None and to != "ccd":
        raise InputError(f"--to: only ccd is known, got {to!r} (--optimal N adds N D-optimal runs)")
    check_unchanged(c, folder)
    if c.augmentation is not None:
        a = c.augmentation
        done = (f"into a CCD (block 2 with alpha {a.alpha})" if a.to == "ccd"
                else f"with {a.runs} D-optimal runs (block 2)")
        raise InputError(f"{where}: already augmented {done}; a design is augmented once")
    c2 = _ccd_augmented(c, where, alpha, center) if optimal is None else _optimal_augmented(c, where, optimal,
                                                                                             model, seed)
    _check_limits(c2, where)
    c2.import_target()
    settings = executor or executor_settings(c.spec.executor)
    if not run:
        with prepare_store(c2.frozen, folder) as store:
            store_design_runs(c2.frozen, store, build_runs(c2))
            return RunSummary(folder, store.counts(), 0, 0, steps=["augmented: block 2 is stored, not run "
                                                                   "(rsm-tune run or augment again runs it)"])
    return run_loaded(c2, folder, settings, quiet=quiet, default_sampler=default_sampler)


def _ccd_augmented(c: Campaign, where: str, alpha, center: int) -> Campaign:
    """``c`` with a CCD's axial block, refused for a design that is not a two-level factorial."""
    d = c.spec.design
    if d.type not in TWO_LEVEL or (d.type == "factorial" and d.levels != 2):
        raise InputError(f"{where}: a {d.type} design{' with 3 levels' if d.type == 'factorial' else ''} is not a "
                         "two-level factorial; only factorial (levels 2), fracfact and pb designs can be augmented "
                         "into a CCD (--optimal N augments any design)")
    try:
        return c.with_augmentation({"to": "ccd", "alpha": alpha, "center": int(center)})
    except InputError as exc:
        hint = ("; axial points do not separate two-factor interactions that a fraction aliases: run a full "
                "factorial or a resolution V fraction around the region (rsm-tune recentre --design factorial)"
                if d.type in ("fracfact", "pb") and "aliased" in str(exc) else "")
        raise InputError(f"{where}: cannot augment: {str(exc).split(': ', 1)[-1]}{hint}") from None


def _optimal_augmented(c: Campaign, where: str, runs: int, model: str | None, seed: int | None) -> Campaign:
    """``c`` with ``runs`` D-optimal points as block 2, refused (naming ``--optimal``) when they are too few."""
    model = model or ("cubic" if c.analysis_model == "cubic" else "quadratic")
    base = c.base_design()[[f"{n}_coded" for n in c.factor_names]].to_numpy(dtype=float)
    missing = runs_missing(base, c.factor_names, model)
    if not 1 <= runs <= MAX_AUGMENT or runs < missing:
        need = f"at least {max(missing, 1)}" + (f" (the {len(base)} design points estimate "
                                                f"{len(model_terms(c.factor_names, model)) - missing} of the "
                                                f"{model} model's terms)" if missing > 0 else "")
        raise InputError(f"--optimal: {runs} run(s): give {need} and at most {MAX_AUGMENT}")
    spec = {"to": "optimal", "runs": int(runs), "model": model, "seed": seed}
    try:
        return c.with_augmentation({k: v for k, v in spec.items() if v is not None})
    except InputError as exc:
        raise InputError(f"{where}: cannot augment: {str(exc).split(': ', 1)[-1]}") from None


def _check_limits(c: Campaign, where: str) -> None:
    """Refuse an augmentation whose axial points leave a factor's hard limits."""
    for point in c.design()[c.factor_names].to_dict("records"):
        breach = limit_breach(point, c.limits)
        if breach and c.augmentation.to == "optimal":  # its candidates are the box's: a limit inside the levels
            name, value, side, bound = breach
            raise InputError(f"{where}: cannot augment: an optimal point puts {name} at {value:.4g}, "
                             f"{'below' if side == 'min' else 'above'} its {side} {bound:g}")
        if breach:
            name, value, side, bound = breach
            raise InputError(f"{where}: cannot augment with alpha {c.augmentation.alpha}: an axial point puts "
                             f"{name} at {value:.4g}, {'below' if side == 'min' else 'above'} its {side} {bound:g}; "
                             "choose --alpha face or a smaller number")


def _point(c: Campaign, folder: Path, at: str) -> dict:
    """The factor settings (actual units) ``at`` names: ``optimum``, ``best-path`` or ``X=V,...``."""
    if at == "optimum":
        if not (folder / "optimum.json").exists():
            raise InputError(f"--at optimum: {shown_path(folder)} has no optimum.json (run the campaign first)")
        best = read_json(folder / "optimum.json")["solutions"][0]  # ranked best first; read_json checks one is there
        return dict(best["factors_actual"])
    if at == "best-path":
        saved = folder / "steepest.json"
        data = read_json(saved) if saved.exists() else {}
        best = next((s for s in data.get("path", []) if s["step"] == data.get("best_step")), None)
        if best is None:
            raise InputError(f"--at best-path: {shown_path(folder)} has no path that was run "
                             "(rsm-tune steepest ... --run first)")
        return dict(best["actual"])
    point = {f.name: f.mid for f in c.factors}
    for item in at.split(","):
        name, sep, value = item.partition("=")
        name = name.strip()
        if not sep or name not in point:
            raise InputError(f"--at: expected optimum, best-path or NAME=V,... with factors of "
                             f"{', '.join(c.factor_names)}; got {item!r}")
        try:
            point[name] = float(value)
        except ValueError:
            raise InputError(f"--at {name}: expected a number, got {value!r}") from None
    return point


def _rebased(values: dict, resolved: dict, out_folder: Path) -> dict:
    """``values`` with the paths that ``resolved`` holds made relative to ``out_folder``."""
    return {k: (Path(os.path.relpath(resolved[k], out_folder)).as_posix()
                if isinstance(v, str) and resolved.get(k) != v else v) for k, v in values.items()}


def recentre(folder, at: str, out, shrink: float = 1.0, design: str | None = None) -> Path:
    """Write a campaign file centred at a point of a folder, its ranges scaled by ``shrink`` and clipped to
    the factors' hard limits; returns its path.

    ``design`` replaces the design type (``ccd``, ``bbd``, ``factorial``, ``fracfact``, ``pb``); the
    file's name (its stem) names the campaign and its output folder, beside the source folder.
    """
    folder, out = Path(folder), Path(out)
    c = load_stored_campaign(folder)
    if c.levels:
        raise InputError(f"{folder}: the campaign has categorical factor(s) ({', '.join(c.levels)}): recentre moves "
                         "numeric ranges; write the next campaign with the chosen level in fixed")
    if not (np.isfinite(shrink) and shrink > 0):
        raise InputError(f"--shrink: must be a positive number, got {shrink}")
    if "\0" in str(out):
        raise InputError(f"--out: {str(out)!r}: the file name holds a NUL byte")
    if out.suffix not in (".yaml", ".yml"):
        raise InputError(f"--out: {out}: give a NEW.yaml path")
    point = _point(c, folder, at)
    point = {f.name: 0.0 if abs(point[f.name]) <= 1e-9 * f.half_range else float(f"{point[f.name]:.6g}")
             for f in c.factors}
    raw = copy.deepcopy(c.raw)
    for spec, f, fs in zip(raw["factors"], c.factors, c.spec.factors):
        lo, hi = c.limits[f.name]
        new_lo, new_hi = point[f.name] - f.half_range * shrink, point[f.name] + f.half_range * shrink
        new_lo, new_hi = max(new_lo, lo) if lo is not None else new_lo, min(new_hi, hi) if hi is not None else new_hi
        if new_lo >= new_hi:
            raise InputError(f"--at: {f.name} = {point[f.name]:g} leaves no range within its limits [{lo}, {hi}]")
        grain = 10.0 ** (math.floor(math.log10(f.half_range * shrink)) - 2)  # 3 digits of the new half-range
        spec["low"], spec["high"] = (float(f"{round(v / grain) * grain:.12g}") for v in (new_lo, new_hi))
        if fs.step is not None:  # a discrete factor keeps its grid: low and high on the old allowed values
            on = [fs.low + round((v - fs.low) / fs.step) * fs.step for v in (new_lo, new_hi)]
            spec["low"], spec["high"] = float(f"{on[0]:.12g}"), float(f"{max(on[1], on[0] + fs.step):.12g}")
    raw["design"] = {k: v for k, v in (raw.get("design") or {}).items() if k != "augment"}
    if design is not None:
        raw["design"] = {k: v for k, v in raw["design"].items() if k not in ("generators", "resolution", "levels")}
        raw["design"]["type"] = design
        if design in ("ccd", "bbd") and raw.get("analysis", {}).get("model", "quadratic") in ("linear", "2fi"):
            raw.setdefault("analysis", {})["model"] = "quadratic"
    name = out.stem.replace("_", "-")
    raw["name"] = name
    out_folder = out.resolve().parent
    for key, resolved in (("fixed", c.fixed), ("scenarios", c.scenarios)):
        if raw.get(key):
            raw[key] = (_rebased(raw[key], resolved, out_folder) if key == "fixed" else
                        [_rebased(s, r, out_folder) for s, r in zip(raw[key], resolved)])
    raw["output"] = Path(os.path.relpath(folder.resolve().parent / name, out_folder)).as_posix()
    raw["provenance"] = {"from": Path(os.path.relpath(folder.resolve(), out_folder)).as_posix(), "at": at,
                         "point": point, "shrink": shrink}
    head = (f"# Recentred by rsm-tune recentre from {raw['provenance']['from']} at {at}, ranges x {shrink:g}"
            + (f", as a {design} design" if design else "") + ".\n")
    parse_campaign(raw, out.resolve(), check_target=False)
    write_if_changed(out, head + yaml.safe_dump(raw, sort_keys=False, default_flow_style=None, width=110))
    return out
