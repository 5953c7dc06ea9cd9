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
  ``failed`` (``KilledWorker``).  Pool workers die with their parent
  (``PR_SET_PDEATHSIG`` and a parent-watch thread) and close their copy of the
  parent's folder lock.
"""
from __future__ import annotations

import concurrent.futures as cf
import multiprocessing as mp
import os
import signal
import sys
import threading
import time
from dataclasses import dataclass

from .errors import InputError
from .lock import close_inherited_locks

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


def _worker_init(parent: int) -> None:
    """In each pool worker: die with the parent, and hold none of its folder locks.

    On Linux the kernel sends SIGKILL when the parent dies (``PR_SET_PDEATHSIG``);
    elsewhere a daemon thread checks the parent once a second.  Either way a
    worker never outlives the run that started it.
    """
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
            raise InputError("executor: dask is not installed (pip install 'rsm-tune[dask]')") from None
        self.workers = workers
        self._cluster = None
        if address:
            try:
                self.client = Client(address, timeout="10s")
            except (OSError, ValueError, TypeError) as exc:  # unparseable, refused, or no answer in 10 s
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
    """Build the executor named by ``kind`` (see :class:`ExecutorSettings`)."""
    if kind == "serial":
        return SerialExecutor()
    if kind == "process":
        return ProcessExecutor(workers)
    if kind == "dask":
        return DaskExecutor(workers, address, retries)
    raise InputError(f"executor.kind: unknown executor '{kind}' (known: serial, process, dask)")
