"""Scale benchmark: `python benchmarks/scale.py [--quick]`.

Prints, measured in this one run (issue 28):

1. ``rsm-tune run`` of a campaign of a target that costs nothing (benchmarks/targets.py:free) and of
   APFA* on the reference workshop (planner.adapter:evaluate, experiments/workshop.yaml, one plan a run),
   at about 1,000, 10,000 and 100,000 runs (100,000: the free target, serially), through the serial
   executor, the process pool and a local Dask cluster (2 workers): runs per second (wall and CPU), the
   framework's time per run (the runs phase minus the same target called in a plain loop over the same
   parameters, in the same process after the command, its caches warm), the same beyond the fixed cost
   (against the smallest campaign of the same target and executor), and the peak memory of the
   command's process.
2. How the cost of design, analysis (the fit of a quadratic model) and optimisation (desirability,
   20 starts) grows with the number of factors (2 to 10, a rotatable CCD) and with the number of runs.
3. Issue 39's runner figures: the marginal rate of the whole command (runs, analysis, optimisation and
   report) over the free target, (10,010 - 13) / (the command's seconds at 10,010 runs - at 13 runs) of a
   2-factor rotatable CCD with 5 centre points (13 points a replicate; 770 replicates), wall and CPU, the
   median of 3 pairs run one after the other; and the peak memory of the whole command at 100,000 runs
   (``--targets``: only these, about a minute and a half).

Each ``rsm-tune run`` is a child process (``--child``) that calls the command line's ``main`` as the console
script does (its BLAS threads and garbage collector set first); the
runs phase is the time from that call to the first analysis step (loading the campaign, building,
checking and storing the run table, executing and committing every run, writing runs.csv).  The
analysis steps are left out but at 100,000 runs, where the whole command (analysis, optimisation and
report) runs, for its peak memory: ``ru_maxrss`` of the child when the command returns (the plain loop
after it holds less).  Times are wall times on a shared machine: the CPU rates, the ratios and the
growth are the figures to read.
"""
from __future__ import annotations

import argparse
import json
import math
import os
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import pandas as pd
import yaml

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
#: the Done-when figures of issue 28
TARGET_RATE, TARGET_MB = 5000.0, 600.0
#: issue 39's: the whole command's marginal runs a second from 13 to 10,010 runs of the free target
TARGET_MARGINAL = 20000.0
#: a 2-factor rotatable CCD with 2 centre points: 10 points a replicate
FREE_POINTS = 10
#: APFA*'s face-centred CCD in 4 gains with 6 centre points (experiments/apfa_ccd.yaml): 30 points a replicate
APFA_POINTS = 30


def free_campaign(folder: Path, runs: int, kind: str) -> Path:
    """A campaign of ``runs`` (a multiple of 10) runs of benchmarks/targets.py:free."""
    spec = {"name": f"free-{runs}", "target": "targets:free",
            "factors": [{"name": "a", "low": -1, "high": 1}, {"name": "b", "low": -1, "high": 1}],
            "design": {"type": "ccd", "alpha": "rotatable", "center": 2, "randomize": True, "seed": 7},
            "replicates": runs // FREE_POINTS, "responses": [{"name": "out", "goal": "maximize"}],
            "executor": {"kind": kind, "workers": 2}, "output": f"out-free-{runs}-{kind}"}
    return _write(folder, spec)


def free13_campaign(folder: Path, runs: int, kind: str) -> Path:
    """A campaign of ``runs`` (a multiple of 13) runs of benchmarks/targets.py:free: a 2-factor rotatable CCD
    with 5 centre points (issue 39's 13-run campaign, replicated)."""
    spec = yaml.safe_load(free_campaign(folder, FREE_POINTS, kind).read_text())
    spec.update(name=f"free13-{runs}", replicates=runs // 13, output=f"out-free13-{runs}-{kind}")
    spec["design"]["center"] = 5
    return _write(folder, spec)


def apfa_campaign(folder: Path, runs: int, kind: str) -> Path:
    """A campaign of about ``runs`` APFA* flights on the reference workshop (apfa_ccd's design, replicated;
    one plan a run)."""
    base = yaml.safe_load((ROOT / "experiments" / "apfa_ccd.yaml").read_text())
    spec = {"name": f"apfa-{runs}", "target": "planner.adapter:evaluate",
            "fixed": {"workshop": str(ROOT / "experiments" / "workshop.yaml"), "method": "apfa",
                      "timing_repeats": 1},
            "factors": base["factors"], "design": base["design"], "scenarios": base["scenarios"],
            "replicates": max(1, round(runs / APFA_POINTS)), "responses": base["responses"],
            "analysis": base["analysis"], "executor": {"kind": kind, "workers": 2},
            "output": f"out-apfa-{runs}-{kind}"}
    return _write(folder, spec)


def _write(folder: Path, spec: dict) -> Path:
    path = folder / f"{spec['output']}.yaml"
    path.write_text(yaml.safe_dump(spec, sort_keys=False))
    return path


def child(path: str, whole: bool) -> int:
    """``rsm-tune run PATH --quiet`` in this process, its runs phase timed (``whole``: the analysis steps too,
    else they are left out), then the campaign's target called on each run's parameters in a plain loop;
    prints one JSON line."""
    import resource

    from rsm_tune import cli  # first, as the console script: its BLAS settings precede numpy's import

    cli.collect_less()  # the console script's collector
    import rsm_tune.workflow as wf
    from rsm_tune.campaign import build_runs, load_campaign

    marks = {}
    steps = wf._analysis_steps

    def timed_steps(ctx, summary):
        marks["runs"], marks["cpu"] = time.perf_counter(), time.process_time()
        if whole:
            steps(ctx, summary)

    wf._analysis_steps = timed_steps
    t0, c0 = time.perf_counter(), time.process_time()
    code = cli.main(["run", path, "--quiet", "--format", "json"])
    command_s, command_cpu_s = time.perf_counter() - t0, time.process_time() - c0
    rss_mb = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024  # the command's peak, before the loop
    c = load_campaign(path)
    fn = c.import_target()
    params = list(build_runs(c)["params"])
    t1, c1 = time.perf_counter(), time.process_time()
    for p in params:
        fn(dict(p))
    print(json.dumps({"code": code, "runs_s": marks["runs"] - t0, "cpu_s": marks["cpu"] - c0, "command_s": command_s,
                      "loop_s": time.perf_counter() - t1, "loop_cpu_s": time.process_time() - c1, "runs": len(params),
                      "rss_mb": rss_mb, "command_cpu_s": command_cpu_s}))
    return 0


class _Popen(subprocess.Popen):
    """A Popen that keeps its child's resource usage (``os.wait4``): the peak memory of that one child."""

    def _try_wait(self, wait_flags):
        pid, status, self.rusage = os.wait4(self.pid, wait_flags)
        return pid, status


def _python(args: list[str], cwd: Path) -> tuple[dict, float, float]:
    """Run this script with ``args`` in a child; its last JSON line, wall seconds and peak RSS (MB)."""
    env = dict(os.environ, PYTHONPATH=os.pathsep.join([str(HERE), str(ROOT / "src"), str(ROOT),
                                                       os.environ.get("PYTHONPATH", "")]))
    t0 = time.perf_counter()
    proc = _Popen([sys.executable, str(Path(__file__).resolve()), *args], cwd=cwd, env=env,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    out, err = proc.communicate()
    wall = time.perf_counter() - t0
    rss_mb = proc.rusage.ru_maxrss / 1024 if getattr(proc, "rusage", None) else math.nan
    if proc.returncode != 0:
        raise SystemExit(f"{' '.join(args)} failed ({proc.returncode}):\n{err[-2000:]}")
    return json.loads(out.strip().splitlines()[-1]), wall, rss_mb


def measure(folder: Path, make, runs: int, kind: str, whole: bool = False) -> dict:
    """One ``rsm-tune run`` of the campaign ``make(folder, runs, kind)`` (``whole``: its analysis steps too)
    and the plain loop of its target, in one child process."""
    path = make(folder, runs, kind)
    out, wall, rss = _python(["--child", str(path)] + (["--whole"] if whole else []), folder)
    n = out["runs"]
    return {"target": make.__name__.split("_")[0], "executor": kind, "runs": n, "runs_s": out["runs_s"],
            "cpu_s": out["cpu_s"], "rate": n / out["runs_s"], "cpu_rate": n / out["cpu_s"], "loop_s": out["loop_s"],
            "framework_us": 1e6 * (out["runs_s"] - out["loop_s"]) / n,
            "framework_cpu_us": 1e6 * (out["cpu_s"] - out["loop_cpu_s"]) / n, "command_s": out["command_s"],
            "command_cpu_s": out["command_cpu_s"], "rss_mb": out["rss_mb"], "child_rss_mb": rss, "whole": whole}


def _marginal(rows: list[dict]) -> None:
    """Each row's framework time per run beyond the fixed cost: against the smallest run of its target and
    executor, ((runs phase - loop) - (the same of the smallest)) / (runs - its runs)."""
    for r in rows:
        small = min((o for o in rows if (o["target"], o["executor"]) == (r["target"], r["executor"])),
                    key=lambda o: o["runs"])
        dn = r["runs"] - small["runs"]
        extra = (r["runs_s"] - r["loop_s"]) - (small["runs_s"] - small["loop_s"])
        r["marginal_us"] = 1e6 * extra / dn if dn else math.nan


def run_table(rows: list[dict]) -> str:
    head = (f"{'target':7} {'executor':8} {'runs':>8} {'runs s':>7} {'runs/s':>7} {'cpu runs/s':>10} {'loop s':>7} "
            f"{'us/run':>7} {'cpu us/run':>10} {'marginal':>8} {'command s':>9} {'peak MB':>7}")
    lines = [head]
    for r in rows:
        lines.append(f"{r['target']:7} {r['executor']:8} {r['runs']:>8,} {r['runs_s']:>7.2f} {r['rate']:>7,.0f} "
                     f"{r['cpu_rate']:>10,.0f} {r['loop_s']:>7.2f} {r['framework_us']:>7.1f} "
                     f"{r['framework_cpu_us']:>10.1f} "
                     f"{r.get('marginal_us', math.nan):>8.1f} {r['command_s']:>8.1f}{'*' if r['whole'] else ' '} "
                     f"{r['rss_mb']:>7.0f}")
    return "\n".join(lines)


def _median_s(fn, repeats: int = 3) -> float:
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return float(np.median(times))


def _synthetic(design: pd.DataFrame, names: list[str], seed: int) -> pd.DataFrame:
    """``design`` with a quadratic response ``y`` of its coded factors plus seeded noise."""
    rng = np.random.default_rng(seed)
    z = design[[f"{n}_coded" for n in names]].to_numpy()
    y = 10 + z @ np.linspace(1, 2, len(names)) - (z ** 2).sum(axis=1) + 0.5 * z[:, 0] * z[:, -1]
    return design.assign(y=y + rng.normal(0, 0.1, len(design)))


def stats_costs(ks: list[int], sizes: list[int]) -> tuple[list[dict], list[dict]]:
    """Seconds for design, fit and optimisation by factors (a CCD in k) and by runs (k = 4, replicated)."""
    from rsm_tune.analysis import analyze_frame
    from rsm_tune.factors import Factor
    from rsm_tune.goals import Goal
    from rsm_tune.makedesign import make_design
    from rsm_tune.optimize import optimize

    def cost(k: int, reps: int) -> dict:
        factors = [Factor(f"x{i}", -1.0, 1.0) for i in range(k)]
        names = [f.name for f in factors]
        spec = {"type": "ccd", "alpha": "rotatable", "center": 4}
        design = make_design(factors, spec)
        data = _synthetic(pd.concat([design] * reps, ignore_index=True), names, k)
        fits = analyze_frame(data, factors, ["y"], model="quadratic").fits
        goal = [Goal("y", "maximize")]
        repeats = 3 if len(data) <= 2_000 else 1  # one fit of a long table takes seconds
        return {"k": k, "runs": len(data), "terms": (k + 1) * (k + 2) // 2,
                "design_s": _median_s(lambda: make_design(factors, spec)),
                "fit_s": _median_s(lambda: analyze_frame(data, factors, ["y"], model="quadratic"), repeats),
                "optimize_s": _median_s(lambda: optimize(fits, goal, starts=20, seed=0), repeats)}

    by_k = []
    for k in ks:
        by_k.append(cost(k, 1))
        print(stats_table(by_k[-1:], None).splitlines()[1], flush=True)
    base = len(make_design([Factor(f"x{i}", -1.0, 1.0) for i in range(4)],
                           {"type": "ccd", "alpha": "rotatable", "center": 4}))
    by_n = []
    for n in sizes:
        by_n.append(cost(4, max(1, round(n / base))))
        print(stats_table(by_n[-1:], None).splitlines()[1], flush=True)
    return by_k, by_n


def _slope(x, y) -> float:
    """The log-log slope of ``y`` on ``x``: the exponent of the growth."""
    return float(np.polyfit(np.log(x), np.log(y), 1)[0])


def stats_table(rows: list[dict], by: str | None) -> str:
    lines = [f"{'factors':>7} {'runs':>8} {'terms':>5} {'design ms':>10} {'fit ms':>9} {'optimise ms':>11}"]
    for r in rows:
        lines.append(f"{r['k']:>7} {r['runs']:>8,} {r['terms']:>5} {1e3 * r['design_s']:>10.1f} "
                     f"{1e3 * r['fit_s']:>9.1f} {1e3 * r['optimize_s']:>11.1f}")
    if by is None:
        return "\n".join(lines)
    x = [r[by] for r in rows]
    lines.append(f"growth exponent in {by} (log-log slope): design {_slope(x, [r['design_s'] for r in rows]):.2f}, "
                 f"fit {_slope(x, [r['fit_s'] for r in rows]):.2f}, "
                 f"optimise {_slope(x, [r['optimize_s'] for r in rows]):.2f}")
    return "\n".join(lines)


def runner_rows(folder: Path, quick: bool) -> list[dict]:
    """Every ``rsm-tune run`` measurement of section 1 (the smallest of each target and executor sets the
    fixed cost)."""
    plan = [(free_campaign, 10, "serial"), (free_campaign, 1_000, "serial"), (free_campaign, 10_010, "serial"),
            (free_campaign, 10, "process"), (free_campaign, 1_000, "process"),
            (free_campaign, 10, "dask"), (free_campaign, 1_000, "dask"),
            (apfa_campaign, 30, "serial"), (apfa_campaign, 1_000, "serial")]
    if not quick:
        plan += [(free_campaign, 100_000, "serial"), (free_campaign, 10_010, "process"),
                 (free_campaign, 10_010, "dask"), (apfa_campaign, 10_000, "serial"), (apfa_campaign, 30, "process"),
                 (apfa_campaign, 1_000, "process"), (apfa_campaign, 30, "dask"), (apfa_campaign, 1_000, "dask")]
    rows = []
    for make, n, kind in plan:
        rows.append(measure(folder, make, n, kind, whole=n == 100_000))
        print(run_table(rows[-1:]).splitlines()[1], flush=True)
    order = {"free": 0, "apfa": 1}
    rows.sort(key=lambda r: (order[r["target"]], r["executor"] != "serial", r["executor"], r["runs"]))
    _marginal(rows)
    return rows


def marginal_pairs(folder: Path, pairs: int = 3) -> list[dict]:
    """Issue 39's marginal rate: ``pairs`` times the whole command at 13 runs then at 10,010 (the free target,
    serially, each in a fresh output folder); each pair's (10,010 - 13) / (the difference of their seconds),
    wall and CPU."""
    out = []
    for _ in range(pairs):
        small, big = (_fresh(folder, n) for n in (13, 10_010))
        dn = big["runs"] - small["runs"]
        out.append({"small_s": small["command_s"], "big_s": big["command_s"], "small_cpu_s": small["command_cpu_s"],
                    "big_cpu_s": big["command_cpu_s"], "rate": dn / (big["command_s"] - small["command_s"]),
                    "cpu_rate": dn / (big["command_cpu_s"] - small["command_cpu_s"])})
        print(pairs_table(out[-1:]).splitlines()[1], flush=True)
    return out


def _fresh(folder: Path, runs: int) -> dict:
    shutil.rmtree(folder / f"out-free13-{runs}-serial", ignore_errors=True)
    return measure(folder, free13_campaign, runs, "serial", whole=True)


def pairs_table(pairs: list[dict]) -> str:
    lines = [f"{'13 runs s':>9} {'10,010 s':>9} {'13 CPU s':>9} {'10,010 CPU s':>12} {'marginal runs/s':>15} "
             f"{'CPU':>8}"]
    for r in pairs:
        lines.append(f"{r['small_s']:>9.2f} {r['big_s']:>9.2f} {r['small_cpu_s']:>9.2f} {r['big_cpu_s']:>12.2f} "
                     f"{r['rate']:>15,.0f} {r['cpu_rate']:>8,.0f}")
    if len(pairs) > 1:
        med = {k: float(np.median([r[k] for r in pairs])) for k in pairs[0]}
        lines.append(pairs_table([med]).splitlines()[1] + "  (medians)")
    return "\n".join(lines)


def checks(rows: list[dict], by_n: list[dict], pairs: list[dict] | None = None) -> list[tuple[str, bool, str]]:
    """The issues' targets and the growth in runs."""
    free = {(r["executor"], r["runs"]): r for r in rows if r["target"] == "free"}
    out = []
    if pairs:
        wall, cpu = (float(np.median([p[k] for p in pairs])) for k in ("rate", "cpu_rate"))
        out.append((f"issue 39: 10,010 free runs through rsm-tune run (the whole command) at >= "
                    f"{TARGET_MARGINAL:,.0f} marginal runs/s over 13 runs (wall, median of {len(pairs)})",
                    wall >= TARGET_MARGINAL, f"{wall:,.0f} (CPU: {cpu:,.0f})"))
    ten = free.get(("serial", 10_010))
    if ten:
        out.append((f"free target, 10,010 runs serially >= {TARGET_RATE:,.0f} runs/s (wall)",
                    ten["rate"] >= TARGET_RATE, f"{ten['rate']:,.0f} (CPU: {ten['cpu_rate']:,.0f})"))
        out.append((f"issue 39's rate on the runs phase alone (the line above): >= {TARGET_MARGINAL:,.0f} runs/s "
                    "(wall)", ten["rate"] >= TARGET_MARGINAL, f"{ten['rate']:,.0f} (CPU: {ten['cpu_rate']:,.0f})"))
    big = free.get(("serial", 100_000))
    if big:
        out.append((f"peak memory of rsm-tune run at 100,000 runs < {TARGET_MB:.0f} MB", big["rss_mb"] < TARGET_MB,
                    f"{big['rss_mb']:.0f} MB"))
    if big and ten:
        ratio = big["marginal_us"] / ten["marginal_us"]
        out.append(("marginal framework time per run, 100,000 runs / 10,010 runs <= 1.5 (linear in runs)",
                    ratio <= 1.5, f"{ratio:.2f}"))
    if not by_n:
        return out
    fit_ratio = by_n[-1]["fit_s"] / by_n[-1]["runs"] / (by_n[0]["fit_s"] / by_n[0]["runs"])
    out.append(("fit time per run, largest / smallest table <= 1.5 (linear in runs)", fit_ratio <= 1.5,
                f"{fit_ratio:.2f}"))
    return out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="fewer sizes: no 100,000-run case, factors 2 to 6")
    ap.add_argument("--targets", action="store_true",
                    help="only issue 39's figures: the marginal rate (3 pairs) and the peak memory at 100,000 runs")
    ap.add_argument("--child", help=argparse.SUPPRESS)
    ap.add_argument("--whole", action="store_true", help=argparse.SUPPRESS)
    args = ap.parse_args(argv)
    if args.child:
        return child(args.child, args.whole)
    print(f"machine: {os.cpu_count()} cores, load average {os.getloadavg()[0]:.1f} at the start")
    by_n = []
    with tempfile.TemporaryDirectory() as d:
        if args.targets:
            rows = [measure(Path(d), free_campaign, 100_000, "serial", whole=True)]
            _marginal(rows)
        else:
            rows = runner_rows(Path(d), args.quick)
        pairs = marginal_pairs(Path(d))
    print("\n1. rsm-tune run: the runs phase (load, run table, runs, store, runs.csv; wall and CPU), the plain "
          "loop of the same target, the framework's time per run (runs phase - loop) / runs, wall and CPU (the "
          "command's CPU: on a pool or a cluster the workers' is not in it), and beyond the fixed cost "
          "(marginal), the command's wall time (* with its analysis, optimisation and report; else those are "
          "left out) and the peak memory of its process")
    print(run_table(rows))
    if not args.targets:
        ks = list(range(2, 7 if args.quick else 11))
        sizes = [1_000, 10_000] if args.quick else [1_000, 10_000, 100_000]
        by_k, by_n = stats_costs(ks, sizes)
        print("\n2a. design (rotatable CCD, 4 centre points), fit (quadratic, one response) and optimisation "
              "(desirability, 20 starts) by the number of factors")
        print(stats_table(by_k, "terms"))
        print("\n2b. the same by the number of runs (4 factors, the CCD replicated)")
        print(stats_table(by_n, "runs"))
    print("\n3. the whole command (runs, analysis, optimisation, report) at 13 and at 10,010 runs of the free "
          "target (a rotatable CCD with 5 centre points), serially, wall and CPU seconds, and the marginal rate "
          "(10,010 - 13) / (the difference), pair by pair")
    print(pairs_table(pairs))
    results = checks(rows, by_n, pairs)
    print(f"\nload average {os.getloadavg()[0]:.1f} at the end\nTargets")
    for name, ok, value in results:
        print(f"  {'PASS' if ok else 'FAIL'}  {name}  {value}")
    return 0 if all(ok for _, ok, _ in results) else 1


if __name__ == "__main__":
    sys.exit(main())
