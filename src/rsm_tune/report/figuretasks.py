"""The campaign report's figures as tasks, each with its own inputs hash, drawn together: in worker
processes when there are enough of them, the costliest first, and a figure whose hash and file are unchanged
read back from its file instead of drawn again.
"""
from __future__ import annotations

import hashlib
import multiprocessing as mp
import os
import pickle
import sys
from pathlib import Path

import matplotlib
import numpy as np
from tqdm import tqdm

from ..executors import short_pool
from ..paths import digest
from ..sources import code_digest

FIGURES = "figures"


class _Figures:
    """The report's figures, collected as tasks ``(name, plots function's name, args)`` and drawn together; each
    has its own inputs hash (:func:`figure_hash`), so that a figure whose hash and file are unchanged is reused.
    A task names its function (a key of :data:`rsm_tune.report.plots.DRAWN`), so that collecting the figures
    imports no matplotlib: only drawing one does."""

    def __init__(self):
        self.tasks: list[tuple[str, str, tuple]] = []
        self._parts: dict[int, tuple] = {}  # id(arg) -> (arg, its digest): an entry drawn by many figures
        self.redrawn, self.reused, self.figure_hashes = 0, 0, {}

    def save(self, fn: str, args: tuple, name: str) -> str:
        if "/" in name or "\\" in name or name.startswith("."):
            raise ValueError(f"figure name {name!r} is not a plain file name (pass user names through file_stem)")
        rel = f"{FIGURES}/{name}"
        self.tasks.append((rel, fn, args))
        return rel

    def hashes(self) -> dict[str, str]:
        """Each figure's inputs hash: its plots function, the digest of each of its arguments (a response's
        analysis entry, the factors, the reference point, the goals, ...) and :func:`drawing_code`."""
        code = drawing_code()
        return {rel: digest([code, fn, [self._digest(a) for a in args]]) for rel, fn, args in self.tasks}

    def _digest(self, arg) -> str:
        if isinstance(arg, (dict, list, tuple, np.ndarray)):
            held = self._parts.get(id(arg))
            if held is None or held[0] is not arg:
                held = self._parts[id(arg)] = (arg, _value_digest(arg))
            return held[1]
        return _value_digest(arg)

    def draw(self, quiet: bool = True, out: Path | None = None, previous: dict | None = None,
             meanwhile=dict) -> tuple[dict[str, bytes], dict]:
        """PNG bytes of every figure, and what ``meanwhile()`` returns (called in this process while the
        workers draw).

        A figure whose inputs hash is its entry of ``previous`` (name -> hash of the figures whose files under
        ``out`` are as they were written) is read back from its file; the others are drawn, in worker
        processes when there are enough of them and cores to share, the costliest first (with a progress bar
        on a terminal unless ``quiet``).
        """
        hashes = self.hashes()
        previous = previous or {}
        kept = [t[0] for t in self.tasks if previous.get(t[0]) == hashes[t[0]] and out is not None]
        todo = sorted((t for t in self.tasks if t[0] not in set(kept)), key=_cost, reverse=True)
        workers = min(len(todo) // 4, os.cpu_count() or 1, 4)
        bar = tqdm(total=len(todo), desc="figures", unit="figure", file=sys.stderr,
                   disable=quiet or not sys.stderr.isatty() or not todo)
        if todo:
            _plots()  # before the workers fork, so that they share matplotlib rather than each import it
        try:
            if workers < 2 or "fork" not in mp.get_all_start_methods():
                other = meanwhile()
                drawn = dict(zip([t[0] for t in todo], _counted(map(_draw, todo), bar)))
            else:
                _TASKS[:] = todo  # before the workers fork: each is sent a task's place in the list, not its data
                with short_pool(workers) as pool:  # workers that die with this process and hold none of its locks
                    futures = [pool.submit(_draw_inherited, i) for i in range(len(todo))]
                    other = meanwhile()
                    drawn = dict(zip([t[0] for t in todo], _counted((f.result() for f in futures), bar)))
        finally:
            _TASKS.clear()
            bar.close()
        files = {name: drawn[name] if name in drawn else (out / name).read_bytes() for name, _, _ in self.tasks}
        self.redrawn, self.reused, self.figure_hashes = len(drawn), len(kept), hashes
        return files, other


#: the relative cost of drawing each kind of figure (measured on the APFA* campaign's report, a diagnostic plot's
#: 1), to hand the costliest to the workers first so that none waits at the end for a late one
COSTS = {"contour": 1.8, "overlay": 1.8, "desirability_contour": 1.6, "perturbation": 1.5, "surface": 1.4,
         "pareto_plot": 1.35, "desirability_ramp": 1.1, "box_cox_plot": 1.2}


#: what each run adds to the cost of a figure that draws every run (its entry's diagnostics), in the units of
#: :data:`COSTS` (measured at 10,000 runs: Cook's distance takes 2.2 times a diagnostic plot of 13 runs)
PER_RUN = {"cooks_distance": 1.2e-4, "residuals_vs_run": 0.8e-4, "normal_probability": 0.33e-4,
           "residuals_vs_predicted": 0.25e-4, "predicted_vs_actual": 0.25e-4}


def _cost(task) -> float:
    """A figure's relative cost of drawing (:data:`COSTS`, and :data:`PER_RUN` for each run it draws)."""
    _, fn, args = task
    entry = args[0] if args and isinstance(args[0], dict) else {}
    return COSTS.get(fn, 1.0) + PER_RUN.get(fn, 0.0) * len(entry.get("diagnostics") or ())


def drawing_code() -> str:
    """What draws every figure besides its arguments: the source of :mod:`rsm_tune.report.plots` and the
    modules it imports, and the versions of matplotlib and numpy (another matplotlib draws other bytes)."""
    return digest([code_digest(("rsm_tune.report.plots",)), matplotlib.__version__, np.__version__])


def _value_digest(value) -> str:
    """A figure argument's digest: of its pickle (protocol 5), which holds every number exactly, an array with
    its dtype and shape, a frozen dataclass (a Factor, a LinearConstraint) by its type and fields, and keys in
    their order; an argument pickle cannot hold raises.  (The JSON text of the argument, sorted, took 40 ms for
    a response's entry of 10,000 runs; its pickle 2.5 ms, issue 39.)"""
    return hashlib.sha256(pickle.dumps(value, protocol=5)).hexdigest()[:16]


def _counted(items, bar):
    """``items``, ticking ``bar`` once for each."""
    for item in items:
        bar.update(1)
        yield item


def _plots():
    from . import plots  # deferred: matplotlib loads only when a figure is to be drawn (issue 39)

    return plots


#: the figures being drawn on forked workers, which inherit the list: a response's entry of 10,000 runs, pickled
#: to a worker for each of its figures and unpickled there, took longer than drawing them (issue 39)
_TASKS: list = []


def _draw_inherited(i: int) -> bytes:
    """In a forked worker: the PNG bytes of the ``i``-th figure of :data:`_TASKS`, as the parent held it."""
    return _draw(_TASKS[i])


def _draw(task) -> bytes:
    _, fn, args = task
    return _plots().png(fn, args)
