"""Running a campaign's runs through an executor and recording each outcome as it arrives.

Executors share one small interface: ``submit(fn, *args) -> future``,
``as_completed(futures) -> iterator``, ``restart()`` and ``shutdown()``.

* ``serial``: runs each call in this process, when its result is asked for.
* ``process``: a ``concurrent.futures.ProcessPoolExecutor`` with long-lived
  workers, so that a target's caches (a planner's map) are built once per worker.
  A worker that dies breaks the pool: the runs in flight are resubmitted to a
  fresh pool one at a time, so that the run that kills its worker is known; it is
  retried ``retries`` times and then marked ``failed``.
* ``dask``: a ``dask.distributed`` client on ``address``, or a ``LocalCluster``
  on loopback; submitted with ``pure=False`` so replicated centre points are not
  merged.  Dask reschedules the work of a dead worker itself; a run that kills
  workers repeatedly ends as ``failed`` (``KilledWorker``).

A failure of the target (an exception, a missing response, a non-finite value)
is a recorded outcome (status ``failed``), never a crash; ``timeout_s`` marks a
run ``timeout`` (a SIGALRM timer in the worker's main thread; for a target
running in a thread, e.g. on Dask, the run is marked after it returns).
"""
from __future__ import annotations

import concurrent.futures as cf
import math
import multiprocessing as mp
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


class _Lazy:
    def __init__(self, fn, args):
        self.fn, self.args, self._done, self._value = fn, args, False, None

    def result(self):
        if not self._done:
            self._value, self._done = self.fn(*self.args), True
        return self._value


class SerialExecutor:
    """Runs each call in this process."""

    workers = 1

    def submit(self, fn, *args):
        return _Lazy(fn, args)

    def as_completed(self, futures):
        for f in futures:
            f.result()
            yield f

    def restart(self):
        pass

    def shutdown(self):
        pass


def _worker_init(parent: int) -> None:
    """In each pool worker: die with the parent, and hold none of its folder locks.

    On Linux the kernel sends SIGKILL when the parent dies (``PR_SET_PDEATHSIG``);
    elsewhere a daemon thread checks the parent once a second.  Either way a
    worker never outlives the run that started it.
    """
    from .store import close_inherited_locks

    close_inherited_locks()
    signal.signal(signal.SIGINT, signal.SIG_IGN)  # Ctrl-C is the parent's to handle
    try:
        import ctypes
        libc = ctypes.CDLL(None, use_errno=True)
        if libc.prctl(1, signal.SIGKILL, 0, 0, 0) != 0:  # 1 = PR_SET_PDEATHSIG
            raise OSError
    except (OSError, AttributeError):
        pass
    if os.getppid() != parent:  # the parent died before prctl took effect
        os._exit(1)

    def watch():
        while True:
            time.sleep(1.0)
            if os.getppid() != parent:
                os._exit(1)

    threading.Thread(target=watch, daemon=True, name="rsm-tune-parent-watch").start()


class ProcessExecutor:
    """A pool of long-lived worker processes that never outlive this process."""

    def __init__(self, workers: int):
        self.workers = workers
        self._pool = self._new()

    def _new(self):
        ctx = mp.get_context("fork") if "fork" in mp.get_all_start_methods() else None
        return cf.ProcessPoolExecutor(max_workers=self.workers, mp_context=ctx, initializer=_worker_init,
                                      initargs=(os.getpid(),))

    def terminate(self):
        """Kill the workers at once (an interrupted campaign does not wait for its runs)."""
        for p in list(getattr(self._pool, "_processes", {}).values()):
            try:
                p.kill()
            except (OSError, AttributeError):
                pass
        self._pool.shutdown(wait=False, cancel_futures=True)

    def submit(self, fn, *args):
        return self._pool.submit(fn, *args)

    def as_completed(self, futures):
        return cf.as_completed(futures)

    def restart(self):
        self._pool.shutdown(wait=False, cancel_futures=True)
        self._pool = self._new()

    def shutdown(self):
        self._pool.shutdown(wait=True, cancel_futures=True)


class DaskExecutor:
    """A dask.distributed client (a LocalCluster on loopback when no address is given)."""

    #: a target runs in a worker thread here, where no SIGALRM can stop it: the runner enforces timeout_s
    enforces_timeout = False
    per_worker = 1

    def __init__(self, workers: int, address: str | None = None, retries: int = 0):
        try:
            import dask
            from dask.distributed import Client, LocalCluster
        except ImportError:
            from .errors import InputError
            raise InputError("executor: dask is not installed (pip install 'rsm-tune[dask]')") from None
        self.workers = workers
        self._cluster = None
        if address:
            try:
                self.client = Client(address, timeout="10s")
            except (OSError, ValueError, TypeError) as exc:  # unparseable, refused, or no answer in 10 s
                from .errors import InputError
                msg = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
                raise InputError(f"executor.address: cannot reach a Dask scheduler at {address!r} "
                                 f"({msg[:200]})") from None
        else:
            # a run that kills its worker is retried `retries` times, then fails (KilledWorker); one
            # failure more is allowed, because a run that only waited on the dying worker counts one too
            with dask.config.set({"distributed.scheduler.allowed-failures": int(retries) + 1}):
                self._cluster = LocalCluster(n_workers=workers, threads_per_worker=1, processes=True,
                                             host="127.0.0.1", dashboard_address=None, silence_logs=40)
            self.client = Client(self._cluster)
        self.workers = max(1, len(self.client.scheduler_info().get("workers", {})) or workers)

    def submit(self, fn, *args):
        return self.client.submit(fn, *args, pure=False)

    def as_completed(self, futures):
        from dask.distributed import as_completed
        return as_completed(futures)

    def wait_first(self, futures, timeout: float):
        """The first finished future, or None after ``timeout`` seconds."""
        from dask.distributed import wait
        try:
            done, _ = wait(futures, timeout=timeout, return_when="FIRST_COMPLETED")
        except TimeoutError:
            return None
        return next(iter(done)) if done else None

    def abandon(self, fut) -> None:
        """Give up a run that overran its timeout: cancel it and restart the worker still running it.

        A worker thread cannot be interrupted, so the worker process is restarted
        (the runner keeps one task per worker, so no other run is lost with it).
        """
        try:
            busy = [w for w, keys in self.client.processing().items() if fut.key in keys]
            fut.cancel()
            if busy and self._cluster is not None:  # a shared cluster's workers are not ours to restart
                self.client.restart_workers(busy, timeout=30)
        except Exception:  # noqa: BLE001 - a worker that is already gone needs no restart
            pass

    def restart(self):
        pass

    def terminate(self):
        self.shutdown()

    def shutdown(self):
        self.client.close()
        if self._cluster is not None:
            self._cluster.close()


def make_executor(kind: str, workers: int = 1, address: str | None = None, retries: int = 0):
    """Build the executor of a campaign's ``executor`` section."""
    if kind == "serial":
        return SerialExecutor()
    if kind == "process":
        return ProcessExecutor(workers)
    if kind == "dask":
        return DaskExecutor(workers, address, retries)
    from .errors import InputError
    raise InputError(f"executor.kind: unknown executor '{kind}' (known: serial, process, dask)")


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
