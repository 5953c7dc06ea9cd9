"""Executors: where a campaign's runs execute.

Executors implement :class:`rsm_tune.contracts.Executor`: ``submit(fn, *args)
-> future``, ``as_completed(futures) -> iterator``, ``restart()``,
``terminate()`` (stop at once) and ``shutdown()``; ``workers`` and
``per_worker`` size the runner's window.  An executor whose targets run where no
SIGALRM reaches them sets ``enforces_timeout = False`` and offers
``wait_first(futures, timeout)`` and ``abandon(future)``.  Which executor a
command uses is an :class:`ExecutorSettings`, resolved from a campaign's or
comparison's ``executor`` section and the command line by
:func:`executor_settings`.

* ``serial``: runs each call in this process, when its result is asked for.
* ``process``: a ``concurrent.futures.ProcessPoolExecutor`` with long-lived
  workers, so that a target's caches (a planner's map) are built once per worker.
  A worker that dies breaks the pool: the runs in flight are resubmitted to a
  fresh pool one at a time, so that the run that kills its worker is known; it is
  retried ``retries`` times and then marked ``failed``.
* ``dask``: a ``dask.distributed`` client on ``address``, or a ``LocalCluster``
  on loopback; submitted with ``pure=False`` so replicated centre points are not
  merged; one task per worker at a time.  Dask reschedules the work of a dead
  worker itself; a run that kills workers ``retries`` + 1 times ends as
  ``failed`` (``KilledWorker``).  A run that overruns its timeout is given up
  and its worker killed; the nanny starts a new one, which the runner does not
  wait for (it gives runs to the workers that are up).  distributed's log below
  ERROR is silenced while the executor lives.

Every process pool rsm-tune starts (the runs', the report's figures', the
optimiser's starts) is a :func:`rsm_tune.pools.worker_pool`: its workers die with
their parent (``PR_SET_PDEATHSIG`` and a parent-watch thread), close their copy of
the parent's folder lock, ignore Ctrl-C and die of SIGTERM
(:func:`rsm_tune.pools.worker_init`).  The ``dask`` executor is
:class:`rsm_tune.daskexecutor.DaskExecutor`.
"""
from __future__ import annotations

import concurrent.futures as cf
import os
import sys
from dataclasses import dataclass

from .daskexecutor import DaskExecutor
from .errors import InputError
from .pools import kill_pool, short_pool, worker_pool  # noqa: F401 - short_pool: imported from here

#: more local workers than this many times the cores only queue for the same cores
MAX_WORKERS_PER_CORE = 4


@dataclass(frozen=True)
class ExecutorSettings:
    """Which executor runs a command's runs: ``kind`` (serial, process, dask), ``workers``, Dask ``address``."""

    kind: str = "serial"
    workers: int = 1
    address: str | None = None

    @property
    def parallel(self) -> bool:
        """True when several runs share the machine's cores at once."""
        return self.kind != "serial" and self.workers > 1


def executor_settings(section, kind=None, workers=None, address=None) -> ExecutorSettings:
    """The settings of an ``executor`` section (campaign or comparison) with the command line's overrides.

    Local workers beyond :data:`MAX_WORKERS_PER_CORE` per core are capped, with
    a warning on stderr.
    """
    kind = kind or section.kind
    return ExecutorSettings(kind, capped_workers(int(workers or section.workers), kind), address or section.address)


def capped_workers(workers: int, kind: str) -> int:
    """Local workers beyond a few per core only queue for the same cores: cap them, with a warning."""
    cap = MAX_WORKERS_PER_CORE * (os.cpu_count() or 1)
    if kind in ("process", "dask") and workers > cap:  # a Dask address's cluster sizes itself
        print(f"warning: {workers} workers on {os.cpu_count()} cores: using {cap}", file=sys.stderr)
        return cap
    return workers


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

    def terminate(self):
        pass

    def shutdown(self):
        pass


class ProcessExecutor:
    """A pool of long-lived worker processes that never outlive this process."""

    def __init__(self, workers: int):
        self.workers = workers
        self._pool = self._new()

    def _new(self):
        return worker_pool(self.workers)

    def terminate(self):
        """Kill the workers at once (an interrupted campaign does not wait for its runs)."""
        kill_pool(self._pool)

    def submit(self, fn, *args):
        return self._pool.submit(fn, *args)

    def as_completed(self, futures):
        return cf.as_completed(futures)

    def restart(self):
        self._pool.shutdown(wait=False, cancel_futures=True)
        self._pool = self._new()

    def shutdown(self):
        self._pool.shutdown(wait=True, cancel_futures=True)


def make_executor(kind: str, workers: int = 1, address: str | None = None, retries: int = 0):
    """Build the executor named by ``kind`` (see :class:`ExecutorSettings`)."""
    if kind == "serial":
        return SerialExecutor()
    if kind == "process":
        return ProcessExecutor(workers)
    if kind == "dask":
        return DaskExecutor(workers, address, retries)
    raise InputError(f"executor.kind: unknown executor '{kind}' (known: serial, process, dask)")

