"""The runs of one :func:`rsm_tune.runner.execute_runs` call, handed out and recorded (:class:`_Batch`).

:class:`_Batch` keeps the queue, the chunks in flight on the executor and the
counts of outcomes; it sizes the chunks (:data:`CHUNK_S`, :data:`MAX_CHUNK`),
retries runs, runs one at a time the suspects of a broken pool, and gives up a
run that overruns on an executor without timeouts (:func:`_first_or_overdue`).
:class:`RunBuffer` commits the outcomes to the store in batches.
"""
from __future__ import annotations

import time
from collections import deque
from concurrent.futures.process import BrokenProcessPool
from typing import Callable

from .contracts import OUTCOMES, RunStatus
from .execution import RunningMark, RunOutcome, _marked, execute_chunk, execute_one
from .executors import SerialExecutor

#: seconds between looks for a restarted worker while an executor is short of workers
RESTART_POLL_S = 0.25
#: seconds between looks at which worker holds each run (Dask), to restart the clock of a run whose worker was lost
REASSIGN_POLL_S = 0.5
#: the runner commits a batch of outcomes once it holds this many runs (see :class:`RunBuffer`) ...
FLUSH_RUNS = 1000
#: ... or once this many seconds passed since its last commit
FLUSH_S = 0.5
#: a chunk (the runs one task executes in a worker) is sized to take about this many seconds ...
CHUNK_S = 0.05
#: ... and holds at most this many runs
MAX_CHUNK = 256


def _capacity(executor) -> int:
    """How many workers can take a run now: fewer than ``workers`` while an executor restarts some."""
    live = getattr(executor, "live_workers", None)
    return live() if live else executor.workers


def _first_or_overdue(executor, inflight: dict, started_at: dict, timeout_s: float):
    """Wait for the first finished future; a run that overran ``timeout_s`` (plus 1 s) is abandoned.

    Returns the finished future; for an abandoned run, a finished stand-in (holding a
    ``timeout`` outcome, with the time the run had when it was given up) that takes the
    run's place in ``inflight``; None when a worker that was restarting is back, to be
    given a run.
    """
    capacity = _capacity(executor)
    moved = getattr(executor, "reassigned", None)
    while True:
        now = time.monotonic()
        oldest = min(started_at[f] for f in inflight)
        wait = max(0.05, oldest + timeout_s + 1.0 - now)
        if capacity < executor.workers:
            wait = min(wait, RESTART_POLL_S)
        if moved is not None:
            wait = min(wait, REASSIGN_POLL_S)
        fut = executor.wait_first(list(inflight), wait)
        if fut is not None:
            return fut
        now = time.monotonic()
        if moved is not None:  # a run whose worker was lost starts again elsewhere: so does its clock
            for f in moved(list(inflight)):
                started_at[f] = now
        overdue = [f for f in inflight if now - started_at[f] > timeout_s + 1.0]
        if overdue:
            f = overdue[0]
            ran, given_up = now - started_at[f], time.time()
            executor.abandon(f)
            done = _Done(RunOutcome(RunStatus.TIMEOUT.value, f"timed out after {timeout_s:g} s (abandoned)",
                                    started=given_up - ran, finished=given_up, duration=ran).to_dict())
            inflight[done] = inflight.pop(f)
            started_at.pop(f, None)
            return done
        if capacity < executor.workers and _capacity(executor) > capacity:
            return None


def _failed(exc: BaseException) -> dict:
    """The outcome of a run whose call raised ``exc`` outside the target (its task, not the run, failed)."""
    now = time.time()
    return RunOutcome(RunStatus.FAILED.value, f"{type(exc).__name__}: {exc}"[:500], started=now,
                      finished=now).to_dict()


#: the key in flight of the run :meth:`_Batch.run_here` is executing
_HERE = object()


class _Done:
    """A finished stand-in future holding an outcome."""

    def __init__(self, value):
        self._value = value

    def result(self):
        return self._value


class RunBuffer:
    """The runner's news for the store, committed in batches: one transaction a batch, not one a run.

    A batch is committed once it holds ``limit`` finished runs (1 at first, doubling up to
    :data:`FLUSH_RUNS`, so that the first results are in the store at once), once
    :data:`FLUSH_S` seconds passed since the last commit, at the end, and when the campaign
    is interrupted (Ctrl-C, SIGTERM).  A process that is killed loses the runs of the batch
    it had not committed (at most :data:`FLUSH_RUNS`, finished within the last
    :data:`FLUSH_S` seconds): they are pending again, and a resumed campaign makes them again.
    ``on_commit`` is called after each batch committed while the runs go on.
    """

    def __init__(self, store, on_commit: Callable[[], None] | None = None):
        self.store, self.on_commit = store, on_commit
        self.started: list[tuple] = []
        self.finished: list[tuple] = []
        self.limit, self.last = 1, time.monotonic()

    def start(self, run_id: int) -> None:
        """A run handed to the executor (marked ``running``, its attempt counted, at the next commit)."""
        self.started.append((run_id, time.time(), ""))

    def finish(self, run_id: int, outcome: dict) -> None:
        """A run's final outcome; commits the batch when it is full or old enough."""
        self.finished.append((run_id, outcome))
        if len(self.finished) >= self.limit or time.monotonic() - self.last >= FLUSH_S:
            self.commit()
            if self.on_commit:
                self.on_commit()

    def commit(self, back_to_pending=()) -> None:
        """Commit what is buffered (and put ``back_to_pending`` runs back) in one transaction."""
        if self.started or self.finished or back_to_pending:
            self.store.commit_batch(self.started, self.finished, back_to_pending)
            self.started, self.finished = [], []
            self.limit = min(FLUSH_RUNS, 2 * self.limit)
        self.last = time.monotonic()


class _Batch:
    """The runs of one :func:`execute_runs` call: a queue, the chunks in flight, and the outcomes recorded.

    A chunk is the runs one task executes, one after another, in a worker
    (:func:`execute_chunk`): one run while the run times are unknown, then as many as take
    about :data:`CHUNK_S` seconds (at most :data:`MAX_CHUNK`, and no more than a share of the
    queue per worker).  Runs are chunked on the process pool, whose workers enforce
    ``timeout_s`` themselves, and on Dask without ``timeout_s`` (with it, one run a task, so
    that the runner can give up the one that overruns); the serial executor gains nothing by it.
    """

    def __init__(self, store, runs: list[dict], executor, call: tuple, retries: int, on_record, bar):
        self.store, self.executor, self.call, self.retries, self.bar = store, executor, call, retries, bar
        self.buffer = RunBuffer(store, on_record)
        self.queue = deque(runs)
        self.tries = {r["run_id"]: 0 for r in runs}
        self.breaks = {r["run_id"]: 0 for r in runs}
        self.inflight: dict = {}  # future -> the runs of its chunk
        self.started_at: dict = {}
        self.suspects: set = set()
        self.counts = {s: 0 for s in OUTCOMES}
        self.mean_s: float | None = None  # the mean run time seen so far (it sizes the chunks)
        self.chunked = not isinstance(executor, SerialExecutor) and (
            not call[3] or getattr(executor, "enforces_timeout", True))
        self.mark: RunningMark | None = None  # set by execute_runs for runs that execute in this process

    def chunk_size(self, window: int) -> int:
        """How many runs the next task takes."""
        if not self.chunked or self.suspects or self.mean_s is None:
            return 1
        size = MAX_CHUNK if self.mean_s <= 0 else int(CHUNK_S / self.mean_s)
        return max(1, min(size, MAX_CHUNK, -(-len(self.queue) // window)))

    def submit_ready(self) -> None:
        """Fill the window (one run at a time while a broken pool's suspects are retried)."""
        # a Dask worker runs one task at a time here: more in flight would queue behind it, so that a run that
        # kills (or is restarted off) its worker would take the runs queued there with it, and a run queued for a
        # worker still restarting would spend its timeout waiting
        limit = 1 if self.suspects else max(1, _capacity(self.executor) * getattr(self.executor, "per_worker", 2))
        while self.queue and len(self.inflight) < limit:
            size = self.chunk_size(limit)
            chunk = [self.queue.popleft() for _ in range(min(size, len(self.queue)))]
            for run in chunk:
                self.tries[run["run_id"]] += 1
            try:
                fut = self._submit(chunk)
            except BrokenProcessPool:
                # a worker died before the break surfaced in a result: these runs never started
                for run in reversed(chunk):
                    self.tries[run["run_id"]] -= 1
                    self.queue.appendleft(run)
                if not self.inflight:
                    self.executor.restart()
                    continue
                break
            for run in chunk:
                self.buffer.start(run["run_id"])
            self.inflight[fut] = chunk
            self.started_at[fut] = time.monotonic()

    def _submit(self, chunk: list[dict]):
        target, search_dir, responses, timeout_s = self.call
        if self.mark is not None:  # in this process: the run is noted before the call, for a death's sake
            return self.executor.submit(_marked, self.mark, chunk[0]["run_id"], target, search_dir,
                                        chunk[0]["params"], responses, timeout_s)
        if len(chunk) == 1:
            return self.executor.submit(execute_one, target, search_dir, chunk[0]["params"], responses, timeout_s)
        return self.executor.submit(execute_chunk, target, search_dir, [r["params"] for r in chunk], responses,
                                    timeout_s)

    def next_finished(self):
        """The next finished future and its chunk (an overdue run on an executor without timeouts, abandoned);
        ``(None, None)`` when a restarted worker is back and can take a run."""
        timeout_s = self.call[3]
        if timeout_s and not getattr(self.executor, "enforces_timeout", True):
            fut = _first_or_overdue(self.executor, self.inflight, self.started_at, timeout_s)
            if fut is None:
                return None, None
        else:
            fut = next(iter(self.executor.as_completed(list(self.inflight))))
        self.started_at.pop(fut, None)
        return fut, self.inflight.pop(fut)

    def retry_alone(self, runs: list[dict]) -> None:
        """Queue ``runs`` again at the front, to run one at a time (a chunk lost as a whole: which run?)."""
        for r in reversed(runs):
            self.tries[r["run_id"]] -= 1
            self.suspects.add(r["run_id"])
            self.queue.appendleft(r)

    def worker_died(self, chunk: list[dict], exc: BaseException) -> None:
        """A broken pool: the run alone in flight killed its worker; with others, run them one at a time."""
        affected = chunk + [r for runs in self.inflight.values() for r in runs]
        self.inflight.clear()
        self.executor.restart()
        if len(affected) > 1:  # cannot tell which one: run the suspects one at a time
            self.retry_alone(affected)
            return
        run = chunk[0]
        rid = run["run_id"]
        self.breaks[rid] += 1
        if self.breaks[rid] <= self.retries:
            self.queue.appendleft(run)
            return
        now = time.time()
        self.suspects.discard(rid)
        self._record(rid, RunOutcome(RunStatus.FAILED.value, f"worker died ({exc})"[:500],
                                     started=now, finished=now).to_dict())

    def finish(self, run: dict, outcome: dict) -> None:
        """Record a run's outcome, or queue it again while it has retries left."""
        rid = run["run_id"]
        self.suspects.discard(rid)
        d = outcome.get("duration") or 0.0
        self.mean_s = d if self.mean_s is None else 0.8 * self.mean_s + 0.2 * d
        if outcome["status"] != RunStatus.OK and self.tries[rid] <= self.retries:
            self.queue.append(run)
            return
        self._record(rid, outcome)

    def _record(self, rid: int, outcome: dict) -> None:
        self.buffer.finish(rid, outcome)
        self.counts[outcome["status"]] = self.counts.get(outcome["status"], 0) + 1
        if not self.bar.disable:
            self.bar.update(1)
            c = self.counts
            self.bar.set_postfix(ok=c[RunStatus.OK.value],
                                 failed=c[RunStatus.FAILED.value] + c[RunStatus.TIMEOUT.value], refresh=False)

    def step(self) -> None:
        """Submit what fits, then take one finished chunk (in this process: run the next run)."""
        if self.mark is not None:
            self.run_here()
            return
        self.submit_ready()
        fut, chunk = self.next_finished()
        if fut is None:
            return
        try:
            result = fut.result()
        except BrokenProcessPool as exc:
            self.worker_died(chunk, exc)
            return
        except Exception as exc:  # noqa: BLE001 - e.g. dask's KilledWorker
            if len(chunk) > 1:
                self.retry_alone(chunk)
                return
            result = _failed(exc)
            self.tries[chunk[0]["run_id"]] = self.retries + 1
        for run, outcome in zip(chunk, result if len(chunk) > 1 else [result]):
            self.finish(run, outcome)

    def run_here(self) -> None:
        """The serial executor's step: the next run, called here, as its future would call it.

        No future: the run is in flight (under :data:`_HERE`, for :meth:`interrupted`) while the target runs,
        marked ``running`` at the next commit and noted in the running mark.
        """
        run = self.queue.popleft()
        rid = run["run_id"]
        self.tries[rid] += 1
        self.buffer.start(rid)
        self.inflight[_HERE] = [run]
        target, search_dir, responses, timeout_s = self.call
        try:
            outcome = _marked(self.mark, rid, target, search_dir, run["params"], responses, timeout_s)
        except Exception as exc:  # noqa: BLE001 - as step() records a future's error: failed, no retry
            outcome = _failed(exc)
            self.tries[rid] = self.retries + 1
        del self.inflight[_HERE]
        self.finish(run, outcome)

    def interrupted(self) -> None:
        """Stop the workers, commit what finished, and leave the runs in flight pending for a resume."""
        self.executor.terminate()
        self.buffer.commit(back_to_pending=[r["run_id"] for runs in self.inflight.values() for r in runs])

