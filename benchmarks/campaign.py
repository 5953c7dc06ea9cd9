"""Campaign-engine benchmark: `python benchmarks/campaign.py`.

Prints, measured in this one run:
1. the runner's overhead with a trivial target, serial, SQLite commit and the
   throttled runs.csv included, as runs per second (target: >= 300/s);
2. the speed-up of the process executor with 2 workers over serial on a
   CPU-bound target of about 50 ms a run (target: >= 1.7x);
3. the same through a local Dask cluster.
"""
from __future__ import annotations

import argparse
import sys
import tempfile
import time
from pathlib import Path

import pandas as pd

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))

from rsm_tune.runner import execute_runs, make_executor  # noqa: E402
from rsm_tune.store import open_store, write_csv  # noqa: E402


def _runs(n, ms=0):
    return pd.DataFrame([{"run_id": i, "std_order": i, "run_order": i, "point_type": "center", "replicate": 1,
                          "scenario": "", "x": float(i), "x_coded": 0.0, "params": {"x": float(i), "ms": ms}}
                         for i in range(1, n + 1)])


def timed_campaign(target, n, kind, workers=2, ms=0):
    with tempfile.TemporaryDirectory() as d:
        store = open_store(d)
        store.add_runs(_runs(n, ms), ["x"])
        last = [0.0]

        def csv_tick():
            if time.monotonic() - last[0] >= 1.0:
                write_csv(store, Path(d) / "runs.csv", ["x"], ["y"])
                last[0] = time.monotonic()

        ex = make_executor(kind, workers)
        try:
            if kind != "serial":  # warm the workers up (imports) outside the timing
                execute_runs(store, store.pending()[:workers * 2], f"targets:{target}", str(HERE), ["y"], ex,
                             quiet=True)
                store.con.execute("UPDATE runs SET status = 'pending'")
            pending = store.pending()
            t0 = time.perf_counter()
            counts = execute_runs(store, pending, f"targets:{target}", str(HERE), ["y"], ex, on_record=csv_tick,
                                  quiet=True)
            write_csv(store, Path(d) / "runs.csv", ["x"], ["y"])
            elapsed = time.perf_counter() - t0
        finally:
            ex.shutdown()
            store.close()
        assert counts["ok"] == n, counts
        return elapsed


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--overhead-runs", type=int, default=3000)
    ap.add_argument("--cpu-runs", type=int, default=40)
    args = ap.parse_args(argv)
    t = timed_campaign("trivial", args.overhead_runs, "serial")
    rate = args.overhead_runs / t
    t_serial = timed_campaign("cpu", args.cpu_runs, "serial", ms=50)
    t_proc = timed_campaign("cpu", args.cpu_runs, "process", workers=2, ms=50)
    t_dask = timed_campaign("cpu", args.cpu_runs, "dask", workers=2, ms=50)
    per_run = t_serial / args.cpu_runs
    print(f"1. runner overhead, trivial target, serial: {rate:,.0f} runs/s ({args.overhead_runs} runs in {t:.2f} s)")
    print(f"2. CPU-bound target ({per_run * 1e3:.0f} ms a run, {args.cpu_runs} runs): serial {t_serial:.2f} s, "
          f"process x2 {t_proc:.2f} s, speed-up {t_serial / t_proc:.2f}x")
    print(f"3. same through a local Dask cluster (2 workers): {t_dask:.2f} s, speed-up {t_serial / t_dask:.2f}x")
    checks = [("overhead >= 300 runs/s", rate >= 300), ("process speed-up >= 1.7x", t_serial / t_proc >= 1.7)]
    print("Targets: " + ", ".join(f"{'PASS' if ok else 'FAIL'} {name}" for name, ok in checks))
    return 0 if all(ok for _, ok in checks) else 1


if __name__ == "__main__":
    sys.exit(main())
