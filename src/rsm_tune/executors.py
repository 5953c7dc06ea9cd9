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
optimiser's starts) is a :func:`worker_pool`: its workers die with their parent
(``PR_SET_PDEATHSIG`` and a parent-watch thread), close their copy of the
parent's folder lock, ignore Ctrl-C and die of SIGTERM (:func:`worker_init`).
"""
from __future__ import annotations

import concurrent.futures as cf
import concurrent.futures.process as _cf_process
import contextlib
import logging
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
#: seconds an interrupted pool's manager thread is given to wind down (see :func:`kill_pool`)
KILL_JOIN_S = 2.0
#: seconds a Dask worker running an abandoned (overdue) run is given to stop before it is killed
ABANDON_GRACE_S = 0.5
#: seconds to wait for a restarted Dask worker when no other worker is left
RESTART_WAIT_S = 60.0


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


def worker_init(parent: int) -> None:
    """The initializer of every pool worker rsm-tune forks (runs, report figures, optimiser starts).

    A worker holds none of the parent's folder locks (it closes its inherited
    copies), ignores Ctrl-C (the parent handles it, and stops the workers), dies
    of SIGTERM (the parent's handler, inherited by the fork, would raise
    ``Interrupted`` in it: a traceback, or a task that swallows the signal), and
    dies with the parent: on Linux the kernel sends SIGKILL when the parent dies
    (``PR_SET_PDEATHSIG``); elsewhere a daemon thread checks the parent once a
    second.  Either way no worker outlives the command that started it.

    Parameters
    ----------
    parent : int
        The pid of the process that starts the pool.
    """
    close_inherited_locks()
    signal.signal(signal.SIGINT, signal.SIG_IGN)  # Ctrl-C is the parent's to handle
    signal.signal(signal.SIGTERM, signal.SIG_DFL)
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


def worker_pool(workers: int) -> cf.ProcessPoolExecutor:
    """A process pool (forked where the platform can) whose workers start with :func:`worker_init`.

    Parameters
    ----------
    workers : int
        The pool's size.

    Returns
    -------
    concurrent.futures.ProcessPoolExecutor
    """
    ctx = mp.get_context("fork") if "fork" in mp.get_all_start_methods() else None
    return cf.ProcessPoolExecutor(workers, mp_context=ctx, initializer=worker_init, initargs=(os.getpid(),))


def kill_pool(pool: cf.ProcessPoolExecutor) -> None:
    """Kill a pool's workers at once and shut it down without waiting for its tasks.

    The pool's manager thread, which has nothing left to wait for, is given
    :data:`KILL_JOIN_S` to wind down, and the interpreter's exit no longer wakes it
    (see :func:`_unblock_manager`), so that an interrupted command exits at once and
    without a traceback.

    Parameters
    ----------
    pool : concurrent.futures.ProcessPoolExecutor
    """
    manager = getattr(pool, "_executor_manager_thread", None)  # read before shutdown(), which forgets it
    for p in list((getattr(pool, "_processes", None) or {}).values()):  # None once the pool is shut down
        try:
            p.kill()
        except (OSError, AttributeError):
            pass
    _unblock_manager(pool, manager)
    pool.shutdown(wait=False, cancel_futures=True)
    if manager is not None and manager is not threading.current_thread():
        manager.join(timeout=KILL_JOIN_S)


def _unblock_manager(pool: cf.ProcessPoolExecutor, manager) -> None:
    """Let the manager thread of ``pool``, whose workers were just killed, end by itself, and not race the exit.

    A worker killed half-way through sending a result (the report's figures are
    large) leaves the thread waiting in ``recv()`` for the rest, for ever, as this
    process holds a write end of the results' pipe too: closing this process's
    copy makes the dead workers' the last, and the thread reads EOF and winds down
    as for a broken pool (it reads from that pipe, never writes).  At exit,
    concurrent.futures writes to every live manager thread's wake-up pipe (without
    the lock the thread closes it under, before CPython gh-125451) and joins it: a
    thread closing its pipe at that moment makes the write fail with EBADF, a
    traceback after the command's one line.  A killed pool's thread needs no
    waking (its workers' sentinels are ready, so it never waits again), and is
    taken off that list; the interpreter still joins it, as every non-daemon
    thread.
    """
    queue = getattr(pool, "_result_queue", None)
    if queue is not None:
        with contextlib.suppress(OSError, AttributeError):
            queue._writer.close()
    if manager is not None:
        getattr(_cf_process, "_threads_wakeups", {}).pop(manager, None)


@contextlib.contextmanager
def short_pool(workers: int):
    """A :func:`worker_pool` for one computation: shut down after it, killed at once when it raises.

    An interrupted command (Ctrl-C, SIGTERM) does not wait for the tasks still queued.

    Parameters
    ----------
    workers : int
        The pool's size.

    Yields
    ------
    concurrent.futures.ProcessPoolExecutor
    """
    pool = worker_pool(workers)
    try:
        yield pool
    except BaseException:
        kill_pool(pool)
        raise
    pool.shutdown(wait=True)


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


class DaskExecutor:
    """A dask.distributed client (a LocalCluster on loopback when no address is given)."""

    #: a target runs in a worker thread here, where no SIGALRM can stop it: the runner enforces timeout_s
    enforces_timeout = False
    per_worker = 1

    def __init__(self, workers: int, address: str | None = None, retries: int = 0):
        try:
            import dask.distributed  # noqa: F401 - only to know it is there
            from distributed.utils import silence_logging_cmgr
        except ImportError:
            raise InputError("executor: dask is not installed (pip install 'rsm-tune[dask]')") from None
        self.workers = workers
        self._cluster = None
        self._restarting = False  # some workers killed by abandon() may not be back yet
        self._killed: set = set()  # workers abandon() killed that the scheduler still lists
        self._where: dict = {}  # task key -> the worker processing it, when last asked (see reassigned())
        # distributed's own log below ERROR (a restarted worker, a lost connection) is not for the screen: the
        # runner records what happened to each run
        self._quiet = contextlib.ExitStack()
        self._quiet.enter_context(silence_logging_cmgr(logging.ERROR))
        try:
            self.client = self._connect(address, retries)
        except BaseException:
            self._quiet.close()
            raise
        self.workers = max(1, len(self.client.scheduler_info().get("workers", {})) or workers)

    def _connect(self, address: str | None, retries: int):
        """A client of the scheduler at ``address``, or of a new LocalCluster (``self._cluster``)."""
        import dask
        from dask.distributed import Client, LocalCluster

        if address:
            try:
                return Client(address, timeout="10s")
            except (OSError, ValueError, TypeError) as exc:  # unparseable, refused, or no answer in 10 s
                msg = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
                raise InputError(f"executor.address: cannot reach a Dask scheduler at {address!r} "
                                 f"({msg[:200]})") from None
        # a run that kills its worker is retried `retries` times, then fails (KilledWorker); one
        # failure more is allowed, because a run that only waited on the dying worker counts one too
        with dask.config.set({"distributed.scheduler.allowed-failures": int(retries) + 1}):
            self._cluster = LocalCluster(n_workers=self.workers, threads_per_worker=1, processes=True,
                                         host="127.0.0.1", dashboard_address=None, silence_logs=logging.ERROR)
        return Client(self._cluster)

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

        A worker thread cannot be interrupted, so the worker process is killed (after
        :data:`ABANDON_GRACE_S`) and its nanny starts a new one, which nothing waits for: the
        runner keeps one task per worker, so no other run is lost with it, and the other workers
        go on meanwhile.  On a cluster of the user's (``address``) too: the worker is running our
        hung run, and left alone it would hold every later run in the queue until each timed out
        there (a worker without a nanny cannot be restarted and is left).
        """
        try:
            busy = [w for w, keys in self.client.processing().items() if fut.key in keys]
            fut.cancel()
            if busy:
                info = self.client.scheduler_info()["workers"]
                nannies = [info[w]["nanny"] for w in busy if info.get(w, {}).get("nanny")]
                self._killed.update(w for w in busy if info.get(w, {}).get("nanny"))
                self._restarting = True
                self.client.sync(self._kill_workers, nannies)
        except Exception:  # noqa: BLE001 - a worker that is already gone needs no restart
            pass

    def reassigned(self, futures) -> set:
        """The futures among ``futures`` whose worker was lost since the last call (or that no worker held then).

        Dask runs such a task again on another worker, from its start, so the runner restarts its
        clock: a run rescheduled behind a busy or restarting worker does not spend its timeout queued.
        """
        try:
            now = {w: set(keys) for w, keys in self.client.processing().items()}
        except Exception:  # noqa: BLE001 - a scheduler that does not answer now will next time
            return set()
        before, self._where = self._where, {k: w for w, keys in now.items() for k in keys}
        if not set(before.values()) - set(now):
            return set()
        return {f for f in futures if before.get(f.key) not in now}

    def live_workers(self) -> int:
        """How many workers can take a run now: those restarted by :meth:`abandon` count once they are back.

        A worker being killed is not counted while the scheduler still lists it (a run given to it
        would wait there for the restart).  With none live this waits for one (at most
        :data:`RESTART_WAIT_S`), since a run given to no worker would spend its timeout in the
        scheduler's queue.  On a cluster of the user's (``address``) workers come and go, so the
        count is asked every time.
        """
        if not self._restarting and self._cluster is not None:
            return self.workers
        live = self._live()
        deadline = time.monotonic() + RESTART_WAIT_S
        while live == 0 and time.monotonic() < deadline:
            time.sleep(0.1)
            live = self._live()
        self._restarting = live < self.workers or bool(self._killed)
        if self._cluster is None:
            self.workers = max(self.workers, live)
        return max(1, live)

    def _live(self) -> int:
        listed = set(self.client.scheduler_info()["workers"])
        self._killed &= listed  # a killed worker the scheduler no longer lists is gone
        return len(listed - self._killed)

    async def _kill_workers(self, nannies: list[str]) -> None:
        # Client.restart_workers waits for the new workers (30 s when one is slow to come back, then a
        # TimeoutError logged with its traceback), and the scheduler's kill gives a busy worker 4 s
        for nanny in nannies:  # the nanny waits 0.8 of its timeout for the worker to stop, then kills it
            await self.client.rpc(nanny).kill(timeout=ABANDON_GRACE_S / 0.8, reason="rsm-tune-timeout")

    def restart(self):
        pass

    def terminate(self):
        self.shutdown()

    def shutdown(self):
        try:
            self.client.close()
            if self._cluster is not None:
                self._cluster.close()
        finally:
            self._quiet.close()


def make_executor(kind: str, workers: int = 1, address: str | None = None, retries: int = 0):
    """Build the executor named by ``kind`` (see :class:`ExecutorSettings`)."""
    if kind == "serial":
        return SerialExecutor()
    if kind == "process":
        return ProcessExecutor(workers)
    if kind == "dask":
        return DaskExecutor(workers, address, retries)
    raise InputError(f"executor.kind: unknown executor '{kind}' (known: serial, process, dask)")
