"""The types a newcomer implements or meets first: run states and the contracts of the plug-in points.

Nothing here runs anything; the modules that call these plug-ins import the
names from here, and a test checks that the library's own implementations
satisfy them (``isinstance`` against a runtime-checkable Protocol checks the
methods' presence, not their signatures).

* :class:`RunStatus`: the state of one stored run.
* :class:`Target`: what a campaign's ``target: "module:function"`` names.
* :class:`Sampler`: what a comparison's ``sampler`` names (random scenarios).
* :class:`FiguresHook`: what a comparison's ``figures`` names.
* :class:`Executor`: where runs execute (:mod:`rsm_tune.executors`).
"""
from __future__ import annotations

from enum import Enum
from typing import Any, Callable, Iterable, Iterator, Mapping, Protocol, runtime_checkable

#: a run that was executing in the command's own process when that process died (a segfault, ``os.abort()``
#: under the serial executor) this many times is failed, with :data:`DIED` as its reason, and never run again
PROCESS_DEATHS = 2
DIED = "the process died running it"
#: the file of an output folder where the serial executor notes the run it is executing (execution.RunningMark)
RUNNING_FILE = ".running"


class RunStatus(str, Enum):
    """The state of one run in the store (a ``str``, so ``RunStatus.OK == "ok"``).

    ``pending`` and ``running`` are not finished; ``ok``, ``failed`` and
    ``timeout`` are outcomes; ``superseded`` keeps a comparison run whose arm
    changed since it ran (its results stay, unused).
    """

    PENDING = "pending"
    RUNNING = "running"
    OK = "ok"
    FAILED = "failed"
    TIMEOUT = "timeout"
    SUPERSEDED = "superseded"

    def __str__(self) -> str:
        return self.value

    def is_finished(self) -> bool:
        """True for an outcome (ok, failed, timeout) or a superseded run."""
        return self not in (RunStatus.PENDING, RunStatus.RUNNING)


#: the outcomes a run can end with
OUTCOMES = (RunStatus.OK.value, RunStatus.FAILED.value, RunStatus.TIMEOUT.value)


@runtime_checkable
class Target(Protocol):
    """A function of one parameter mapping that returns the run's responses.

    ``target(params) -> {response: number, ...}``.  ``params`` merges, in this
    order, the campaign's ``fixed`` values, the scenario's keys (not ``name``)
    and the design point's factor values; paths are absolute.  Raising, or
    returning a non-finite or missing response, makes the run ``failed``; that
    is an outcome, not a crash.  Optional attributes, read when present:

    * ``parameter_names``: the names that are the target's own parameters (the
      tuned file keeps only these of the fixed values);
    * ``response_names``: every response the target can return (an unknown one
      is refused before anything runs);
    * ``validate(params)``: raises on a run the target cannot make (checked
      before anything runs, once per distinct parameter set).
    """

    def __call__(self, params: dict) -> Mapping[str, float]: ...


@runtime_checkable
class Sampler(Protocol):
    """``sampler(fixed, count, seed) -> [{"name": ..., key: value, ...}, ...]``: random scenarios.

    The same ``(fixed, count, seed)`` must give the same scenarios.
    """

    def __call__(self, fixed: dict, count: int, seed: int) -> list[dict]: ...


@runtime_checkable
class FiguresHook(Protocol):
    """``hook(study, folder) -> [path, ...]``: draws a comparison's own figures.

    ``study`` is ``{"name", "fixed", "arms": [{"name", "params"}], "scenarios"}``;
    the hook writes PNG files under ``folder`` and returns their paths.
    """

    def __call__(self, study: dict, folder: str) -> list[str]: ...


@runtime_checkable
class Executor(Protocol):
    """Where runs execute: serial, a process pool, a Dask cluster.

    ``workers`` (and an optional ``per_worker``, default 2) size the runner's
    window of runs in flight.  An executor whose targets run where no SIGALRM
    reaches them sets ``enforces_timeout = False`` and offers
    ``wait_first(futures, timeout)`` and ``abandon(future)``.
    """

    workers: int

    def submit(self, fn: Callable, *args: Any) -> Any:
        """Start ``fn(*args)``; return a future with ``result()``."""

    def as_completed(self, futures: Iterable) -> Iterator:
        """The futures in the order they finish."""

    def restart(self) -> None:
        """Replace broken workers (after a worker died)."""

    def terminate(self) -> None:
        """Stop at once (an interrupted campaign does not wait for its runs)."""

    def shutdown(self) -> None:
        """Stop after the runs in flight."""
