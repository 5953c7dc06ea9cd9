"""One flight planned as ``rsm-tune plan`` asks for it: a world loaded with the command's options, the method
and parameters chosen from a tuned-parameter file (its gain schedule's gains for the flight, where it has
one), an explicit method and ``--param NAME=VALUE`` overrides; the result with its world, and its figure.
A workshop that declares ``flights`` and no end points is planned as a team (:mod:`planner.multi`,
``--multi``, ``--order``).

The messages name the command's options (``--method``, ``--param``, ``--plot``).
"""
from __future__ import annotations

import sys
from collections.abc import Callable
from dataclasses import dataclass
from typing import TYPE_CHECKING

from . import (
    METHOD_LABELS,
    METHODS,
    PARAMS,
    Params,
    PlanResult,
    Workshop,
    load_params,
    load_workshop,
    method_params,
    plan,
    schedule_lookup,
)
from .errors import PlanInputError

if TYPE_CHECKING:
    from .flights import TeamResult


def _stderr(line: str) -> None:
    print(line, file=sys.stderr)


def _overrides(texts) -> dict:
    """The ``--param NAME=VALUE`` items, a number where the value reads as one."""
    out = {}
    for item in texts or []:
        name, sep, value = item.partition("=")
        if not sep or not name.strip():
            raise PlanInputError(f"--param: expected NAME=VALUE, got {item!r}")
        try:
            out[name.strip()] = float(value.strip())
        except ValueError:
            out[name.strip()] = value.strip()
    return out


def _method_and_params(method, params_file, param_texts, scheduled, say) -> tuple[str, dict]:
    """The method is the one ``params_file`` names (a categorical ``planner`` level, else
    ``provenance.fixed.method``), which an explicit ``method`` must match, else ``method``, else apfa; a --param
    the method does not read is refused as an unknown name, and a tuned parameter it does not read (a
    categorical campaign's, tuned for another level) is said and ignored. With a schedule's gains for the flight
    (``scheduled``), those are the tuned parameters."""
    tuned = load_params(params_file) if params_file else None
    if scheduled is not None:
        tuned = Params(scheduled.params, scheduled.method or tuned.method,
                       "schedule" if scheduled.method else tuned.method_field, str(params_file))
    named = tuned.method if tuned is not None else None
    if method and named and method != named:
        raise PlanInputError(f"--method {method}: {params_file} was tuned for {named} ({tuned.method_field}); "
                             f"give --method {named}, or leave --method out")
    method = method or named or "apfa"
    overrides = _overrides(param_texts)
    if method not in METHODS:
        return method, overrides  # plan() names the unknown method
    reads = method_params(method)
    for name in overrides:
        if name in PARAMS and name not in reads:
            raise PlanInputError(f"--param: unknown parameter '{name}' for {method} (it reads: {', '.join(reads)})")
    for name in tuned or {}:
        if name not in reads:
            say(f"warning: {params_file}: params.{name}: {method} does not read it (ignored)")
    return method, {**(tuned or {}), **overrides}


class _Described:
    """A plan's words and JSON: its result's, with the world it was planned in (``workshop``, ``resolution``)."""

    def summary(self) -> str:
        return self.result.summary()

    def to_dict(self) -> dict:
        return {**self.result.to_dict(), "world": self.workshop.describe(self.resolution)}


@dataclass(frozen=True)
class Planned(_Described):
    """A planned flight: the world it was planned in, the method chosen and the plan's result."""

    workshop: Workshop
    method: str
    result: PlanResult
    resolution: float | None = None

    def write_figure(self, path) -> bool:
        """Write a 3D figure of the path to ``path`` (a PNG); a path of fewer than two points draws none (False)."""
        label = METHOD_LABELS[self.method]
        timed = self.result.times is not None and self.workshop.dynamics is not None  # time as colour
        return _write_figure(self.workshop, {label: self.result.path}, f"{label}: {self.result.status}", path,
                             {label: self.result.times} if timed else None)


@dataclass(frozen=True)
class PlannedTeam(_Described):
    """A workshop's several flights planned together (:func:`planner.multi.plan_team`): the world and the
    team's result (``result.ok``: every flight has a plan)."""

    workshop: Workshop
    result: TeamResult
    resolution: float | None = None

    def write_figure(self, path) -> bool:
        """Write a 3D figure of the flights' paths to ``path`` (a PNG); none when no flight has a path (False)."""
        paths = {p.name: p.path for p in self.result.plans if len(p.path) > 1}
        times = {p.name: p.times for p in self.result.plans if len(p.path) > 1}
        status = "ok" if self.result.ok else "no_path"
        return _write_figure(self.workshop, paths, f"{self.result.mode}, {len(self.result.plans)} flights: {status}",
                             path, times)


def _write_figure(ws: Workshop, paths: dict, title: str, path, times: dict | None = None) -> bool:
    """A 3D figure of ``paths`` (label -> N x 3; ``times``: label -> the waypoints' times, drawn as colour)
    written to ``path``; False (nothing written) when none has two points."""
    if not any(len(p) > 1 for p in paths.values()):
        return False
    import matplotlib.pyplot as plt  # the figures' libraries load only for a figure

    from .figures import paths_figure
    fig = paths_figure(ws, paths, title, times)
    try:
        fig.savefig(path, dpi=100)
    except OSError as exc:
        raise PlanInputError(f"--plot: cannot write {path} ({exc.strerror or exc})") from None
    finally:
        plt.close(fig)
    return True


def plan_request(workshop, start=None, goal=None, method: str | None = None, params_file=None, param_texts=(),
                 world: dict | None = None, resolution: float | None = None,
                 say: Callable[[str], None] = _stderr, multi: str | None = None,
                 order: str | None = None) -> Planned | PlannedTeam:
    """Plan one flight (or a workshop's several flights) as ``rsm-tune plan`` states it.

    Parameters
    ----------
    workshop : str or Path
        A workshop YAML file, a Gazebo world, a mesh or an occupancy map (:func:`planner.load_workshop`).
    start, goal : sequence of 3 floats, optional
        End points in metres; the workshop's own by default.
    method : str, optional
        The method; default: the one ``params_file`` was tuned for, else apfa (an explicit one must match it).
    params_file : str or Path, optional
        A tuned-parameter file; with a gain schedule, the flight's own gains are used (and said).
    param_texts : sequence of str
        ``NAME=VALUE`` overrides, over the tuned parameters.
    world : dict, optional
        :func:`planner.load_workshop`'s options (bounds, altitude, uav, model_path, height, speed_mps).
    resolution : float, optional
        Grid resolution in metres.
    say : callable
        Called with each warning and note line as it arises (default: printed on stderr).
    multi, order : str, optional
        For a workshop that declares ``flights`` (and no ``start`` or ``goal`` given): ``prioritised`` (default)
        or ``cbs``, and prioritised planning's order ("1,0,2"; default as listed).

    Returns
    -------
    Planned or PlannedTeam
        The world, the method and the plan's result (or the team's); the world's own warnings are
        ``workshop.warnings``.
    """
    ws = load_workshop(workshop, **(world or {}))
    if ws.flights is not None and start is None and goal is None:
        return _plan_team(ws, method, params_file, param_texts, multi, order, resolution)
    for option, value in (("--multi", multi), ("--order", order)):
        if value is not None:
            raise PlanInputError(f"{option}: plans a workshop's several flights; {ws.source} declares no flights"
                                 if ws.flights is None else f"{option}: plans the workshop's flights, not a "
                                 "--start/--goal flight (leave those out)")
    scheduled = schedule_lookup(params_file, (ws, start, goal)) if params_file else None
    method, params = _method_and_params(method, params_file, param_texts, scheduled, say)
    if scheduled is not None:  # the flight's own gains from the file's schedule, said apart from the result
        say(f"note: {params_file}: {scheduled.summary()}")
    result = plan(ws, start=start, goal=goal, method=method, params=params, resolution=resolution)
    return Planned(ws, method, result, resolution)


def _plan_team(ws: Workshop, method, params_file, param_texts, multi, order, resolution) -> PlannedTeam:
    """The workshop's flights planned together with SIPP-A*: a method other than astar, tuned parameters and
    an order for CBS are refused (the team's planners read none of them)."""
    from .multi import plan_team  # numba's SIPP kernels, loaded for a team

    if method not in (None, "astar"):
        raise PlanInputError(f"--method {method}: a workshop's several flights are planned with SIPP-A* (astar)")
    if params_file or param_texts:
        raise PlanInputError(f"--param{'s' if params_file else ''}: a workshop's several flights are planned with "
                             "SIPP-A*, which reads no planner parameters")
    if multi == "cbs" and order is not None:
        raise PlanInputError("--order: CBS plans the flights together, in no order (an order is prioritised "
                             "planning's)")
    result = plan_team(ws, mode=multi or "prioritised", order=order, resolution=resolution)
    return PlannedTeam(ws, result, resolution)
