"""The ``dask`` executor: a ``dask.distributed`` client on an address, or a ``LocalCluster`` on loopback.

Submitted with ``pure=False`` so replicated centre points are not merged; one
task per worker at a time.  Dask reschedules the work of a dead worker itself; a
run that kills workers ``retries`` + 1 times ends as ``failed``
(``KilledWorker``).  A target runs in a worker thread, where no SIGALRM reaches
it (``enforces_timeout = False``): a run that overruns its timeout is given up
(``abandon``) and its worker killed; the nanny starts a new one, which the runner
does not wait for (it gives runs to the workers that are up).  distributed's log
below ERROR is silenced while the executor lives.  The other executors and their
settings are in :mod:`rsm_tune.executors`.
"""
from __future__ import annotations

import contextlib
import logging
import time

from .errors import InputError

#: seconds a Dask worker running an abandoned (overdue) run is given to stop before it is killed
ABANDON_GRACE_S = 0.5
#: seconds to wait for a restarted Dask worker when no other worker is left
RESTART_WAIT_S = 60.0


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

