"""Running a campaign's runs through an executor and recording each outcome as it arrives.

Executors (serial, process pool, Dask) live in :mod:`rsm_tune.executors`.

A failure of the target (an exception, a missing response, a non-finite value)
is a recorded outcome (status ``failed``), never a crash; ``timeout_s`` marks a
run ``timeout`` (a SIGALRM timer in the worker's main thread; on Dask, where a
target runs in a worker thread, the runner gives up a run that overruns by a
second, records it as ``timeout`` and has the executor restart its worker).
Interrupted (Ctrl-C, SIGTERM), the runner stops the workers and puts the runs
in flight back to ``pending``: execution is at least once.
"""
from __future__ import annotations

import math
import os
import signal
import socket
import sys
import threading
import time
from collections import deque
from concurrent.futures.process import BrokenProcessPool
from dataclasses import asdict, dataclass, field
from typing import Callable

from tqdm import tqdm

from .executors import make_executor
from .targets import import_target

_TARGETS: dict = {}


@dataclass(frozen=True)
class RunOutcome:
    """What one run produced."""

    status: str
    error: str | None = None
    responses: dict = field(default_factory=dict)
    started: float = 0.0
    finished: float = 0.0
    duration: float = 0.0
    worker: str = ""

    def to_dict(self) -> dict:
        return asdict(self)


class _Timeout(Exception):
    pass


def _alarm(signum, frame):
    raise _Timeout()


def execute_one(target: str, search_dir: str | None, params: dict, responses: list[str],
                timeout_s: float | None = None) -> dict:
    """Call the target once and turn whatever happens into a RunOutcome dict.  Never raises."""
    worker = f"{socket.gethostname()}:{os.getpid()}"
    started = time.time()
    t0 = time.perf_counter()
    use_alarm = bool(timeout_s) and threading.current_thread() is threading.main_thread()
    status, error, values = "ok", None, {}
    try:
        fn = _TARGETS.get(target)
        if fn is None:
            fn = _TARGETS[target] = import_target(target, search_dir)
        if use_alarm:
            old = signal.signal(signal.SIGALRM, _alarm)
            signal.setitimer(signal.ITIMER_REAL, timeout_s)
        try:
            out = fn(dict(params))
        finally:
            if use_alarm:
                signal.setitimer(signal.ITIMER_REAL, 0)
                signal.signal(signal.SIGALRM, old)
        if not isinstance(out, dict):
            raise TypeError(f"target returned {type(out).__name__}, not a dict")
        missing = [r for r in responses if r not in out]
        if missing:
            raise KeyError(f"target did not return response(s): {', '.join(missing)}")
        values = _numeric_responses(out, responses)
        bad = [r for r in responses if not math.isfinite(values.get(r, math.nan))]
        if bad:
            raise ValueError(f"non-finite value for response(s): {', '.join(bad)}")
    except _Timeout:
        status, error, values = "timeout", f"timed out after {timeout_s:g} s", {}
    except (Exception, SystemExit) as exc:  # noqa: BLE001 - a failing target is an outcome, not a crash
        msg = str(exc).splitlines()[0] if str(exc) else ""
        status, error, values = "failed", f"{type(exc).__name__}: {msg}"[:500], {}
    duration = time.perf_counter() - t0
    if status == "ok" and timeout_s and duration > timeout_s:
        status, error = "timeout", f"took {duration:.3g} s, over timeout_s = {timeout_s:g}"
    return RunOutcome(status, error, values, started, time.time(), duration, worker).to_dict()


#: a run stores its declared responses and at most this many other numeric values the target returned
MAX_EXTRA_VALUES = 64


def _numeric_responses(out: dict, responses: list[str]) -> dict:
    """The declared responses (as floats, where they convert) and the first extra numeric values."""
    values, extra = {}, 0
    wanted = set(responses)
    for k, v in out.items():
        if k not in wanted and (extra >= MAX_EXTRA_VALUES or not isinstance(k, str) or len(k) > 100):
            continue
        try:
            values[k] = float(v)
        except (TypeError, ValueError, OverflowError):
            continue
        extra += k not in wanted
    return values


def _first_or_overdue(executor, inflight: dict, started_at: dict, timeout_s: float):
    """Wait for the first finished future; a run that overran ``timeout_s`` (plus 1 s) is abandoned.

    Returns the finished future; for an abandoned run, a finished stand-in (holding a
    ``timeout`` outcome) that takes the run's place in ``inflight``.
    """
    while True:
        now = time.monotonic()
        oldest = min(started_at[f] for f in inflight)
        wait = max(0.05, oldest + timeout_s + 1.0 - now)
        fut = executor.wait_first(list(inflight), wait)
        if fut is not None:
            return fut
        now = time.monotonic()
        overdue = [f for f in inflight if now - started_at[f] > timeout_s + 1.0]
        if overdue:
            f = overdue[0]
            executor.abandon(f)
            done = _Done(RunOutcome("timeout", f"timed out after {timeout_s:g} s (abandoned)",
                                    started=time.time() - timeout_s, finished=time.time()).to_dict())
            inflight[done] = inflight.pop(f)
            started_at.pop(f, None)
            return done


class _Done:
    """A finished stand-in future holding an outcome."""

    def __init__(self, value):
        self._value = value

    def result(self):
        return self._value


def execute_runs(store, runs: list[dict], target: str, search_dir: str | None, responses: list[str],
                 executor, timeout_s: float | None = None, retries: int = 0,
                 on_record: Callable[[], None] | None = None, quiet: bool = False,
                 desc: str = "runs") -> dict[str, int]:
    """Run ``runs`` (dicts with run_id and params) and record each outcome in ``store``.

    Returns the counts of final statuses of the runs executed here.
    """
    queue = deque(runs)
    tries = {r["run_id"]: 0 for r in runs}
    breaks = {r["run_id"]: 0 for r in runs}
    inflight: dict = {}
    started_at: dict = {}
    suspects: set = set()
    # a Dask worker runs one task at a time here: more in flight would queue behind it, so that a run that
    # kills (or is restarted off) its worker would take the runs queued there with it
    window = max(1, executor.workers * getattr(executor, "per_worker", 2))
    counts = {"ok": 0, "failed": 0, "timeout": 0}
    bar = tqdm(total=len(runs), desc=desc, file=sys.stderr, unit="run", dynamic_ncols=True,
               disable=quiet or not sys.stderr.isatty())

    def finish(run, outcome):
        rid = run["run_id"]
        suspects.discard(rid)
        if outcome["status"] != "ok" and tries[rid] <= retries:
            queue.append(run)
            return
        store.record(rid, outcome)
        counts[outcome["status"]] = counts.get(outcome["status"], 0) + 1
        bar.update(1)
        bar.set_postfix(ok=counts["ok"], failed=counts["failed"] + counts["timeout"], refresh=False)
        if on_record:
            on_record()

    try:
        while queue or inflight:
            limit = 1 if suspects else window
            while queue and len(inflight) < limit:
                run = queue.popleft()
                tries[run["run_id"]] += 1
                try:
                    fut = executor.submit(execute_one, target, search_dir, run["params"], responses, timeout_s)
                except BrokenProcessPool:
                    # a worker died before the break surfaced in a result: this run never started
                    tries[run["run_id"]] -= 1
                    queue.appendleft(run)
                    if not inflight:
                        executor.restart()
                        continue
                    break
                store.mark_started(run["run_id"])
                inflight[fut] = run
                started_at[fut] = time.monotonic()
            if timeout_s and not getattr(executor, "enforces_timeout", True):
                fut = _first_or_overdue(executor, inflight, started_at, timeout_s)
            else:
                fut = next(iter(executor.as_completed(list(inflight))))
            run = inflight.pop(fut)
            started_at.pop(fut, None)
            try:
                outcome = fut.result()
            except BrokenProcessPool as exc:
                affected = [run] + list(inflight.values())
                inflight.clear()
                executor.restart()
                if len(affected) == 1:  # run alone, so this run killed its worker
                    rid = run["run_id"]
                    breaks[rid] += 1
                    if breaks[rid] > retries:
                        now = time.time()
                        suspects.discard(rid)
                        store.record(rid, RunOutcome("failed", f"worker died ({exc})"[:500],
                                                     started=now, finished=now).to_dict())
                        counts["failed"] += 1
                        bar.update(1)
                    else:
                        queue.appendleft(run)
                else:  # cannot tell which one: run the suspects one at a time
                    for r in reversed(affected):
                        tries[r["run_id"]] -= 1
                        suspects.add(r["run_id"])
                        queue.appendleft(r)
                continue
            except Exception as exc:  # noqa: BLE001 - e.g. dask's KilledWorker
                now = time.time()
                outcome = RunOutcome("failed", f"{type(exc).__name__}: {exc}"[:500], started=now,
                                     finished=now).to_dict()
                tries[run["run_id"]] = retries + 1
            finish(run, outcome)
    except BaseException:
        # interrupted (Ctrl-C, SIGTERM): stop the workers, and leave unfinished runs pending for a resume
        executor.terminate()
        for run in inflight.values():
            store.mark_pending(run["run_id"])
        raise
    finally:
        bar.close()
    return counts


def run_pending(store, runs: list[dict], target: str, search_dir: str | None, responses: list[str],
                executor: tuple[str, int, str | None], timeout_s: float | None = None, retries: int = 0,
                on_record: Callable[[], None] | None = None, quiet: bool = False,
                desc: str = "runs") -> dict[str, int]:
    """:func:`execute_runs` through an executor built from ``(kind, workers, address)`` for the call.

    No executor is started (no pool, no Dask cluster) when there is nothing to run.
    """
    if not runs:
        return {"ok": 0, "failed": 0, "timeout": 0}
    ex = make_executor(*executor, retries=retries)
    try:
        return execute_runs(store, runs, target, search_dir, responses, ex, timeout_s, retries,
                            on_record=on_record, quiet=quiet, desc=desc)
    finally:
        ex.shutdown()
