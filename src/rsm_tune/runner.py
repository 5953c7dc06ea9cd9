"""Running a campaign's runs through an executor and recording their outcomes, in batches, as they arrive.

Executors (serial, process pool, Dask) live in :mod:`rsm_tune.executors`, one run as a worker executes it in
:mod:`rsm_tune.execution`, the runs of one call handed out and recorded in :mod:`rsm_tune.runbatch`.

A failure of the target (an exception, ``SystemExit`` and ``KeyboardInterrupt``
included, a missing response, a non-finite value) is a recorded outcome (status
``failed``), never a crash; only a real signal interrupts the campaign.  A response the target
returns as ``None`` is undefined for that run (a planner's path length when it
found no path, beside its success of 0): the run is ``ok``, the value is not
stored, and the analysis leaves the run out of that response's model; ``timeout_s`` marks a
run ``timeout`` (a SIGALRM timer in the worker's main thread; on Dask, where a
target runs in a worker thread, the runner gives up a run that overruns by a
second, records it as ``timeout`` with the time it had, and has the executor
restart its worker; runs go to the workers that are up meanwhile).
Interrupted (Ctrl-C, SIGTERM), the runner stops the workers, commits what finished and puts the
runs in flight back to ``pending``: execution is at least once.  Outcomes are committed in
batches (:class:`rsm_tune.runbatch.RunBuffer`), so a process killed outright loses the runs of its last batch,
which a resumed campaign makes again; runs go to a process pool in chunks
(:class:`rsm_tune.runbatch._Batch`).  What a target prints to ``sys.stdout`` and ``sys.stderr`` is its
run's (``stdout``, ``stderr`` in the outcome, at most :data:`rsm_tune.execution.MAX_OUTPUT_CHARS` each),
never the command's.  A run the serial executor runs in this process is noted in ``DIR/.running`` while
it runs (:class:`rsm_tune.execution.RunningMark`): if the process dies in it, the next start says so and
counts it, and :data:`rsm_tune.contracts.PROCESS_DEATHS` deaths fail the run.
"""
from __future__ import annotations

import sys
from typing import Callable

from tqdm import tqdm

from .contracts import OUTCOMES
from .execution import RunningMark, _SignalWatch
from .executors import ExecutorSettings, SerialExecutor, make_executor
from .runbatch import _Batch


def _after_death(store, runs: list[dict]) -> list[dict]:
    """Say which run killed this folder's last process, if one did (:meth:`Store.note_death`); ``runs``
    without it once it is failed for good."""
    death = store.note_death()
    if death is None:
        return runs
    print(f"warning: {death.summary()}", file=sys.stderr)
    return [r for r in runs if r["run_id"] != death.run_id] if death.failed else runs


def execute_runs(store, runs: list[dict], target: str, search_dir: str | None, responses: list[str],
                 executor, timeout_s: float | None = None, retries: int = 0,
                 on_record: Callable[[], None] | None = None, quiet: bool = False,
                 desc: str = "runs") -> dict[str, int]:
    """Run ``runs`` (dicts with run_id and params) and record their outcomes in ``store``, a batch at a time.

    Outcomes are committed in batches (:class:`rsm_tune.runbatch.RunBuffer`); ``on_record`` is called after
    each batch committed while the runs go on, and the last batch is committed before this
    returns.  Interrupted (Ctrl-C, SIGTERM), the workers are stopped, what finished is
    committed, the runs in flight are put back to ``pending``, and the interruption goes on up.

    Returns
    -------
    dict
        The counts of final statuses of the runs executed here.
    """
    runs = _after_death(store, runs)
    bar = tqdm(total=len(runs), desc=desc, file=sys.stderr, unit="run", dynamic_ncols=True,
               disable=quiet or not sys.stderr.isatty())
    batch = _Batch(store, runs, executor, (target, search_dir, responses, timeout_s), retries, on_record, bar)
    if isinstance(executor, SerialExecutor) and runs:
        batch.mark = RunningMark(store.folder)
    try:
        with _SignalWatch():
            while batch.queue or batch.inflight:
                batch.step()
            batch.buffer.commit()
    except BaseException as exc:
        batch.interrupted()
        if isinstance(exc, KeyboardInterrupt):
            exc.stored = store.progress()  # for the one line the command line prints
        raise
    finally:
        bar.close()
        if batch.mark is not None:
            batch.mark.close()
    return batch.counts


def run_pending(store, runs: list[dict], target: str, search_dir: str | None, responses: list[str],
                executor: ExecutorSettings, timeout_s: float | None = None, retries: int = 0,
                on_record: Callable[[], None] | None = None, quiet: bool = False,
                desc: str = "runs") -> dict[str, int]:
    """:func:`execute_runs` through an executor built from ``executor`` (its settings) for the call.

    No executor is started (no pool, no Dask cluster) when there is nothing to run.
    """
    if not runs:
        return {s: 0 for s in OUTCOMES}
    ex = make_executor(executor.kind, executor.workers, executor.address, retries=retries)
    try:
        return execute_runs(store, runs, target, search_dir, responses, ex, timeout_s, retries,
                            on_record=on_record, quiet=quiet, desc=desc)
    finally:
        ex.shutdown()

