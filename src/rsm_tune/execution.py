"""One run as a worker executes it: the target called, its outcome, what it printed, its timeout.

:func:`execute_one` calls the target (imported once a process) and turns whatever
happens into a :class:`RunOutcome` dict: a failure of the target is a ``failed``
outcome, a run over ``timeout_s`` a ``timeout`` one (a SIGALRM timer in the main
thread), and only a real signal (counted by :class:`_SignalWatch`) goes on up.
What the target prints is the run's (:class:`_Capture`, at most
:data:`MAX_OUTPUT_CHARS` a stream, :func:`bounded_output`).  :func:`execute_chunk`
runs the runs of one task in turn; :class:`RunningMark` notes in ``DIR/.running``
the run that the serial executor is executing in this process.  The runner that
hands the runs out is :mod:`rsm_tune.runner`.
"""
from __future__ import annotations

import contextlib
import faulthandler
import functools
import gc
import io
import math
import mmap
import os
import re
import signal
import socket
import sys
import threading
import time
from dataclasses import dataclass, field
from pathlib import Path

from .contracts import RUNNING_FILE, RunStatus
from .targets import import_target

_TARGETS: dict = {}

#: the cyclic collector's thresholds a target is called under, when this process runs rsm-tune's own work under
#: others (the console script's :func:`rsm_tune.cli.collect_less` sets it); None: the process's, left as they are
TARGET_THRESHOLDS: list = [None]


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
        return {"status": self.status, "error": self.error, "responses": dict(self.responses),
                "started": self.started, "finished": self.finished, "duration": self.duration, "worker": self.worker}


class _Timeout(Exception):
    pass


#: how many SIGINT and SIGTERM have reached this process while runs executed in it (see :class:`_SignalWatch`)
_SIGNALS = [0]


class _SignalWatch:
    """While runs execute in this process's main thread: count each SIGINT and SIGTERM, then let its handler act.

    A ``KeyboardInterrupt`` that a target raises itself is a failed run; one that a
    signal raised (Ctrl-C, or ``Interrupted`` from the command line's SIGTERM handler)
    interrupts the campaign.  The count tells them apart in :func:`execute_one`.
    """

    def __enter__(self):
        self.previous = {}
        if threading.current_thread() is threading.main_thread():
            for sig in (signal.SIGINT, signal.SIGTERM):
                handler = signal.getsignal(sig)
                if callable(handler):  # SIG_DFL ends the process anyway; SIG_IGN raises nothing
                    self.previous[sig] = handler
                    signal.signal(sig, functools.partial(_noted, handler))
        return self

    def __exit__(self, *exc):
        for sig, handler in self.previous.items():
            signal.signal(sig, handler)
        return False


def _noted(handler, signum, frame):
    _SIGNALS[0] += 1
    handler(signum, frame)


def _alarm(signum, frame):
    raise _Timeout()


_WORKER: list = [None, "", None]  # (pid, "host:pid", its _Capture) of this process, made once a process


def _worker_name() -> str:
    """``host:pid`` of the process running a target (a forked worker has its own)."""
    pid = os.getpid()
    if _WORKER[0] != pid:
        _WORKER[:] = [pid, f"{socket.gethostname()}:{pid}", _Capture()]
    return _WORKER[1]


def execute_one(target: str, search_dir: str | None, params: dict, responses: list[str],
                timeout_s: float | None = None) -> dict:
    """Call the target once and turn whatever happens into a RunOutcome dict.

    Raises only the ``KeyboardInterrupt`` of a signal that arrived while the target ran
    (see :class:`_SignalWatch`); the target's own exceptions, ``SystemExit`` and
    ``KeyboardInterrupt`` included, make a ``failed`` run.
    """
    worker = _worker_name()
    started = time.time()
    t0 = time.perf_counter()
    use_alarm = bool(timeout_s) and threading.current_thread() is threading.main_thread()
    status, error, values = RunStatus.OK.value, None, {}
    signals = _SIGNALS[0]
    capture, streams = _WORKER[2], (sys.stdout, sys.stderr)  # this process's, made by _worker_name()
    sys.stdout, sys.stderr = capture.streams  # what the target prints (its import too) is the run's
    try:
        fn = _TARGETS.get((target, search_dir))
        if fn is None:
            fn = _TARGETS[target, search_dir] = import_target(target, search_dir)
        if use_alarm:
            old = signal.signal(signal.SIGALRM, _alarm)
            signal.setitimer(signal.ITIMER_REAL, timeout_s)
        collector = TARGET_THRESHOLDS[0]  # the target's cyclic garbage freed as often as in a process of its own
        if collector is not None:
            kept = gc.get_threshold()
            gc.set_threshold(*collector)
        try:
            out = fn(dict(params))
        finally:
            if collector is not None:
                gc.set_threshold(*kept)
            if use_alarm:
                signal.setitimer(signal.ITIMER_REAL, 0)
                signal.signal(signal.SIGALRM, old)
        if not isinstance(out, dict):
            raise TypeError(f"target returned {type(out).__name__}, not a dict")
        missing = [r for r in responses if r not in out]
        if missing:
            raise KeyError(f"target did not return response(s): {', '.join(missing)}")
        values = _numeric_responses(out, responses)
        bad = [r for r in responses if out[r] is not None and not math.isfinite(values.get(r, math.nan))]
        if bad:
            raise ValueError(f"non-finite value for response(s): {', '.join(bad)}")
    except _Timeout:
        status, error, values = RunStatus.TIMEOUT.value, f"timed out after {timeout_s:g} s", {}
    except (Exception, SystemExit, KeyboardInterrupt) as exc:  # noqa: BLE001 - a failing target is an outcome
        if isinstance(exc, KeyboardInterrupt) and _SIGNALS[0] != signals:
            capture.take()  # the run is not recorded: neither is what it printed
            raise  # Ctrl-C or SIGTERM while the target ran: the campaign is interrupted, not the run failed
        msg = str(exc).splitlines()[0] if str(exc) else ""
        status, error, values = RunStatus.FAILED.value, f"{type(exc).__name__}: {msg}"[:500], {}
    finally:
        sys.stdout, sys.stderr = streams
    duration = time.perf_counter() - t0
    if status == RunStatus.OK and timeout_s and duration > timeout_s:
        status, error = RunStatus.TIMEOUT.value, f"took {duration:.3g} s, over timeout_s = {timeout_s:g}"
    outcome = {"status": status, "error": error, "responses": values, "started": started, "finished": time.time(),
               "duration": duration, "worker": worker}
    if capture.used():
        outcome.update(capture.take())
    return outcome


#: a run keeps at most the last this many characters of each of its stdout and stderr (the end says most)
MAX_OUTPUT_CHARS = 4000


class _Capture:
    """What targets print, one run at a time: ``sys.stdout`` and ``sys.stderr`` while a target runs, one pair a
    process (a text layer on a byte buffer each, so that a target that writes to ``sys.stdout.buffer`` works)."""

    def __init__(self):
        self.raw = (io.BytesIO(), io.BytesIO())
        self.streams = tuple(io.TextIOWrapper(b, encoding="utf-8", errors="backslashreplace", write_through=True)
                             for b in self.raw)

    def used(self) -> bool:
        return bool(self.raw[0].tell() or self.raw[1].tell())

    def take(self) -> dict:
        """``{"stdout": ..., "stderr": ...}`` of the run that just ended (the streams it wrote to), emptied."""
        out = {}
        for name, text, raw in zip(("stdout", "stderr"), self.streams, self.raw):
            text.flush()
            if raw.tell():
                out[name] = bounded_output(raw.getvalue().decode("utf-8", "replace"))
                raw.seek(0)
                raw.truncate()
        return out


_CUT = re.compile(r"\[([\d,]+) characters cut\] ")


def bounded_output(text: str, limit: int = MAX_OUTPUT_CHARS) -> str:
    """``text``, or its last ``limit`` characters after a note of how many were cut (counting those that an
    earlier cut of the same text noted)."""
    cut = _CUT.match(text)
    before, body = (int(cut.group(1).replace(",", "")), text[cut.end():]) if cut else (0, text)
    if len(body) <= limit:
        return text
    return f"[{before + len(body) - limit:,} characters cut] " + body[-limit:]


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


class RunningMark:
    """``DIR/.running``: the run the serial executor is executing in this process, for the next start to see.

    The run's id is written before each call and blanked after it, into a shared memory map of the file (under
    a microsecond; a ``pwrite`` costs 6 us here and a transaction of the store's 40 us, more than the run of a
    free target), so that a process that dies in a target (a segfault, ``os.abort()``, SIGKILL) leaves the
    run's id in the page cache, with the fault handler's report below it when Python's ``faulthandler`` was
    not already on; :meth:`rsm_tune.store.Store.note_death` reads it at the next start.  The file is removed
    when the runs end normally.  A folder where it cannot be written gets none (the runs go on, unguarded).
    """

    WIDTH = 24
    BLANK = b" " * WIDTH + b"\n"

    def __init__(self, folder: Path):
        self.path = Path(folder) / RUNNING_FILE
        self.map, self.fault_fd = None, None
        try:
            fd = os.open(self.path, os.O_RDWR | os.O_CREAT | os.O_TRUNC | os.O_CLOEXEC, 0o644)
            try:
                os.write(fd, self.BLANK)
                self.map = mmap.mmap(fd, len(self.BLANK))
            finally:
                os.close(fd)  # the map keeps the file
            if not faulthandler.is_enabled():  # a fatal error's report goes below the run's id
                self.fault_fd = os.open(self.path, os.O_WRONLY | os.O_APPEND | os.O_CLOEXEC)
                faulthandler.enable(self.fault_fd, all_threads=False)
        except (OSError, ValueError):
            self.close()

    def set(self, run_id: int) -> None:
        if self.map is not None:
            self.map[:] = b"%*d\n" % (self.WIDTH, run_id)

    def clear(self) -> None:
        if self.map is not None:
            self.map[:] = self.BLANK

    def close(self) -> None:
        """Stop the fault handler this mark started and remove the file (no run is under way now)."""
        if self.fault_fd is not None:
            faulthandler.disable()
            os.close(self.fault_fd)
        if self.map is not None:
            self.map.close()
            with contextlib.suppress(OSError):
                self.path.unlink()
        self.map = self.fault_fd = None


def _marked(mark: RunningMark, run_id: int, *args) -> dict:
    """:func:`execute_one` with ``run_id`` noted in ``mark`` while it runs (see :class:`RunningMark`)."""
    mark.set(run_id)
    try:
        return execute_one(*args)
    finally:
        mark.clear()


def execute_chunk(target: str, search_dir: str | None, params: list[dict], responses: list[str],
                  timeout_s: float | None = None) -> list[dict]:
    """:func:`execute_one` for each of ``params`` in turn: the runs of one task (a chunk); their outcome dicts."""
    return [execute_one(target, search_dir, p, responses, timeout_s) for p in params]

