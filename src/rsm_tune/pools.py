"""The process pools rsm-tune starts (the runs', the report's figures', the optimiser's starts).

Every one is a :func:`worker_pool`: its workers die with their parent
(``PR_SET_PDEATHSIG`` and a parent-watch thread), close their copy of the
parent's folder lock, ignore Ctrl-C and die of SIGTERM (:func:`worker_init`).
:func:`kill_pool` kills a pool's workers at once (an interrupted command does not
wait for its tasks) and :func:`short_pool` is a pool for one computation.  The
executors that run a campaign's runs on them are in :mod:`rsm_tune.executors`.
"""
from __future__ import annotations

import concurrent.futures as cf
import concurrent.futures.process as _cf_process
import contextlib
import multiprocessing as mp
import os
import signal
import threading
import time

from .lock import close_inherited_locks

#: seconds an interrupted pool's manager thread is given to wind down (see :func:`kill_pool`)
KILL_JOIN_S = 2.0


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

