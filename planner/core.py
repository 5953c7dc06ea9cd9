"""``plan()``: one entry point for the planners (A*, APF, APFA* and OMPL's five), and the PlanResult type."""
from __future__ import annotations

import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable, Mapping

import numpy as np

from .apf import apf
from .apfa import apfa, clear_run
from .astar import astar
from .constraints import raise_pitch
from .dynamic import dynamic_metrics, timed
from .errors import PlanInputError, excerpt
from .metrics import RESOLVED_M, compute_metrics, in_band, static_bound
from .ompl import OMPL_METHODS, load_ompl, ompl_plan
from .params import resolve_params
from .segments import segment_clear
from .sipp import safe_intervals, sipp
from .sipp_apfa import sipp_apfa
from .sipp_apfa import workspace as sipp_apfa_workspace
from .voxelgrid import Grid, grid
from .workshop import Workshop, check_endpoint, load_workshop


def _ompl_method(name: str) -> Callable:
    def run(g, start, goal, params):
        return ompl_plan(g, start, goal, params, name)
    run.__name__ = name
    return run


#: method name -> planner function ``(grid, start, goal, params) -> (path, status, expanded)``; OMPL's
#: return ``(path, status, expanded, solve seconds, reason)`` (see :mod:`planner.ompl`)
METHODS: dict[str, Callable] = {"astar": astar, "apf": apf, "apfa": apfa,
                                **{m: _ompl_method(m) for m in OMPL_METHODS}}
METHOD_LABELS = {"astar": "A*", "apf": "APF", "apfa": "APFA*", "rrtconnect": "RRTConnect", "rrtstar": "RRT*",
                 "informedrrtstar": "Informed RRT*", "prmstar": "PRM*", "bitstar": "BIT*"}


#: the parameters each grid method reads (besides the path constraints every method applies)
_GRID_PARAMS = {"astar": (), "apf": ("k_att", "k_rep", "step", "rho0", "apf_max_iter", "apf_window", "apf_max_escapes",
                                    "apf_escape_steps", "seed"),
                "apfa": ("k_att", "k_rep", "step", "rho0", "w1", "w2", "sense_radius", "vss_min", "vss_max",
                         "density_ref")}
_CONSTRAINTS = ("max_pitch_deg", "max_turn_deg", "raise_pitch")


def used_params(method: str) -> tuple[str, ...]:
    """The parameters ``method`` reads, in the order a person reads them (its own, then the constraints)."""
    if method in OMPL_METHODS:
        own = OMPL_METHODS[method][1] + ("max_iterations", "time_limit_s", "simplify", "seed")
    else:
        own = _GRID_PARAMS.get(method, ())
    return own + _CONSTRAINTS


#: the parameters every method's result reads (the path's metrics), besides :func:`used_params`
METRIC_PARAMS = ("energy_turn_weight",)


def method_params(method: str) -> tuple[str, ...]:
    """Every parameter a plan with ``method`` reads: :func:`used_params` and :data:`METRIC_PARAMS`."""
    return used_params(method) + METRIC_PARAMS


@dataclass(frozen=True)
class PlanResult:
    """The outcome of one plan: status, path (N x 3, metres), metrics and effective parameters."""

    status: str
    method: str
    path: np.ndarray
    metrics: dict = field(default_factory=dict)
    params: dict = field(default_factory=dict)
    reason: str = ""  # why a plan that did not succeed failed, where the planner says (OMPL's)
    times: np.ndarray | None = None  # seconds, one per waypoint, non-decreasing (a wait: two waypoints at one place)

    @property
    def ok(self) -> bool:
        return self.status == "ok"

    def to_dict(self) -> dict:
        """JSON-ready: floats and lists only."""
        out = {"status": self.status, "method": self.method, "params": dict(self.params),
               "path": [[float(v) for v in p] for p in self.path], "metrics": self.metrics}
        if self.times is not None:
            out["times"] = [float(t) for t in self.times]
        if self.reason:
            out["reason"] = self.reason
        return out

    def summary(self) -> str:
        """A few lines for people."""
        lines = [f"{METHOD_LABELS.get(self.method, self.method)}: {self.status}"
                 + (f" ({self.reason})" if self.reason else "")]
        used = [n for n in used_params(self.method) if n in self.params]
        if used:
            lines.append("  parameters: " + ", ".join(f"{n} {self.params[n]:g}" for n in used))
        m = self.metrics
        if m and "length_m" in m:
            lines.append(f"  length {m['length_m']:.3f} m, runtime {m['runtime_s'] * 1e3:.2f} ms, "
                         f"{m['expanded_nodes']} expanded nodes, {m['waypoints']} waypoints")
            lines.append(f"  altitude {m['min_altitude_m']:.3f}..{m['max_altitude_m']:.3f} m, "
                         f"min clearance {m['min_clearance_m']:.3f} m, max turn {m['max_turn_deg']:.1f} deg, "
                         f"max pitch {m['max_pitch_deg']:.1f} deg")
            lines.append(f"  yaw change {m['total_yaw_change_deg']:.1f} deg, pitch change "
                         f"{m['total_pitch_change_deg']:.1f} deg, energy {m['energy']:.3f}, "
                         f"objective {m['objective']:.4f}, risk points {m['risk_points']}")
            bad = {k: v for k, v in m["violations"].items() if v}
            lines.append(f"  violations: {bad if bad else 'none'}")
        if m and "arrival_s" in m:
            lines.append(f"  arrival {m['arrival_s']:.2f} s, waiting {m['wait_s']:.2f} s, min clearance to moving "
                         f"obstacles {m['min_dynamic_clearance_m']:.3f} m")
        return "\n".join(lines)


_WARM: set = set()


def _warm_up(method: str) -> None:
    """Run a method once on a tiny map so that JIT compilation never counts as runtime (``sipp``: SIPP-A*)."""
    if method in _WARM:
        return
    from .workshop import parse_workshop
    moving = [{"name": "m", "min": [2, 0, 0], "max": [2.5, 0.5, 1], "trajectory": [[0, 0, 0, 0], [1, 0, 1, 0]]}]
    tiny = parse_workshop({"name": "warm-up", "bounds": {"min": [0, 0, 0], "max": [3, 3, 3]},
                           "resolution": 0.5, "uav": {"radius": 0.1}, "altitude": {"min": 0.2, "max": 2.8},
                           "safety_distance": 0.5, "start": [0.6, 0.6, 0.6], "goal": [2.4, 2.4, 2.4],
                           **({"moving": moving} if method.startswith("sipp") else {})},
                          source="<warm-up>", content_hash="warm-up")
    tg = grid(tiny)
    if method in ("sipp", "sipp-apfa"):
        si = safe_intervals(tg, tiny.dynamics)
        if method == "sipp":
            sipp(tg, np.array(tiny.start), np.array(tiny.goal), tiny.dynamics, si)
        else:
            sipp_apfa(tg, np.array(tiny.start), np.array(tiny.goal), resolve_params({"sense_radius": 1.0}),
                      tiny.dynamics, si)
        _WARM.add(method)
        return
    tg.density(1.0)
    METHODS[method](tg, np.array(tiny.start), np.array(tiny.goal),
                    resolve_params({"sense_radius": 1.0, "max_iterations": 50}))
    _WARM.add(method)


def _as_point(value, label: str, source: str) -> np.ndarray:
    if value is None:
        raise PlanInputError(f"{source}: {label}: the workshop gives none; give a {label} (X, Y, Z in metres)")
    try:
        p = np.asarray(value, dtype=float).reshape(-1)
    except (TypeError, ValueError, OverflowError):  # OverflowError: an integer beyond any float
        raise PlanInputError(f"{source}: {label}: must be three numbers, got {excerpt(value)}") from None
    if p.shape != (3,):
        raise PlanInputError(f"{source}: {label}: must be three numbers, got {excerpt(value)}")
    return p


def _check_free(g: Grid, p: np.ndarray, label: str) -> None:
    """An end point must lie in a free cell and reach that cell's centre by a clear segment."""
    c = g.cell_of(p)
    if not g.free[c] or not _clear(g, p, g.centre(c)):
        ws = g.workshop
        d = [o.distance(p[None, :])[0] for o in ws.obstacles]
        near = ws.obstacles[int(np.argmin(d))].name if d else "the altitude band"
        raise PlanInputError(f"{ws.source}: {label}: {tuple(p.tolist())} is too close to obstacle '{near}' "
                             f"(its cell at {g.resolution:g} m resolution does not keep the UAV radius "
                             f"{ws.uav_radius:g} m)")


def _clear(g: Grid, a, b) -> bool:
    """Whether segment a-b keeps the UAV radius from every obstacle (see planner.segments.segment_clear)."""
    ws = g.workshop
    return bool(segment_clear(np.asarray(a, float), np.asarray(b, float), *g.checks(), g.origin, g.resolution,
                              *g.shape, ws.altitude_min, ws.altitude_max, ws.uav_radius))


def plan(workshop: Workshop | str | Path, start=None, goal=None, method: str | None = None,
         params: Mapping[str, Any] | None = None, resolution: float | None = None) -> PlanResult:
    """Plan a path through a workshop.

    Parameters
    ----------
    workshop : Workshop or path
        A loaded workshop or the path of its YAML file.
    start, goal : sequence of 3 floats, optional
        End points in metres; the workshop's own by default.
    method : str, optional
        ``apfa``, ``astar``, ``apf`` or one of OMPL's (:data:`METHODS`); default: the method ``params``
        names (a :class:`planner.params.Params` from :func:`planner.load_params`), else ``apfa``.
    params : mapping, optional
        Parameter overrides (see :mod:`planner.params`).
    resolution : float, optional
        Grid resolution; the workshop's own by default.

    Returns
    -------
    PlanResult
        ``status`` is ``ok``, ``no_path`` or ``local_minimum``; a failure to
        find a path is a status, not an exception.

    Raises
    ------
    PlanInputError
        For invalid input (unknown method or parameter, bad end points, ...).
    """
    ws = workshop if isinstance(workshop, Workshop) else load_workshop(workshop)
    if method is None:  # a tuned file's Params name the method they were tuned for
        method = getattr(params, "method", None) or "apfa"
    if method not in METHODS:
        raise PlanInputError(f"method: unknown method '{method}' (known: {', '.join(METHODS)})")
    if method in OMPL_METHODS:
        load_ompl(method)
    p = resolve_params(params)
    s = _as_point(ws.start if start is None else start, "start", ws.source)
    t = _as_point(ws.goal if goal is None else goal, "goal", ws.source)
    check_endpoint(ws, s, "start")
    check_endpoint(ws, t, "goal")
    g = grid(ws, resolution)
    _check_free(g, s, "start")
    _check_free(g, t, "goal")
    if method == "apfa":  # built with the map, not timed
        g.density(p["sense_radius"])
        clear_run(g)
    _warm_up(method)
    g.workspace(padded=method == "astar")  # built with the map, not timed
    if method == "astar":
        g.padded_distance()
        g.near_obstacles()
    if ws.dynamics is not None and method in ("astar", "apfa"):
        return _plan_timed(g, s, t, p, method)
    reason = ""
    t0 = time.perf_counter()
    out = METHODS[method](g, s, t, p)
    runtime = time.perf_counter() - t0
    if method in OMPL_METHODS:
        path, status, expanded, runtime, reason = out
    else:
        path, status, expanded = out
    if status == "ok" and p["raise_pitch"] >= 0.5:
        path, _ = raise_pitch(path, p["max_pitch_deg"], lambda a, b: _clear(g, a, b))
    metrics = compute_metrics(path, ws, p, runtime, expanded) if status == "ok" else \
        {"runtime_s": float(runtime), "expanded_nodes": int(expanded)}
    path = np.asarray(path, dtype=float)
    times = timed(path, ws.speed_mps)
    if status == "ok" and ws.dynamics is not None:  # a static planner among moving obstacles: said, not avoided
        metrics = _with_dynamic(metrics, path, times, ws)
    return PlanResult(status, method, path, metrics, p, reason, times)


def _with_dynamic(metrics: dict, path: np.ndarray, times: np.ndarray, ws: Workshop) -> dict:
    """``metrics`` with the timed path's (planner.dynamic.dynamic_metrics); ``dynamic_collision`` a violation."""
    dyn = dynamic_metrics(path, times, ws.dynamics, ws.uav_radius)
    hit = dyn.pop("dynamic_collision")
    return {**metrics, **dyn, "violations": {**metrics["violations"], "dynamic_collision": hit}}


def _plan_timed(g: Grid, s: np.ndarray, t: np.ndarray, p: dict, method: str = "astar") -> PlanResult:
    """A* or APFA* among moving obstacles: SIPP-A* (planner.sipp) or SIPP-APFA* (planner.sipp_apfa), the path
    checked at every moment (planner.dynamic) and along its length against the static obstacles
    (planner.metrics.static_bound).

    The pitch is not raised (that would move timed waypoints); a steep move is counted in the violations.
    """
    ws = g.workshop
    key = ("safe intervals", ws.dynamics)
    if key not in g._cache:  # built with the map, not timed
        g._cache[key] = safe_intervals(g, ws.dynamics)
    if method == "apfa":
        _warm_up("sipp-apfa")
        sipp_apfa_workspace(g, g._cache[key])  # built with the map, not timed
        t0 = time.perf_counter()
        path, times, status, expanded, reason = sipp_apfa(g, s, t, p, ws.dynamics, g._cache[key])
    else:
        _warm_up("sipp")
        t0 = time.perf_counter()
        path, times, status, expanded, reason = sipp(g, s, t, ws.dynamics, g._cache[key])
    runtime = time.perf_counter() - t0
    if status != "ok":
        return PlanResult(status, method, path, {"runtime_s": float(runtime), "expanded_nodes": int(expanded)}, p,
                          reason, times)
    still = np.concatenate([[False], np.linalg.norm(np.diff(path, axis=0), axis=1) <= 1e-12])
    metrics = _with_dynamic(compute_metrics(path[~still], ws, p, runtime, expanded), path, times, ws)
    if metrics["violations"]["dynamic_collision"]:  # never expected: the safe intervals are conservative
        return PlanResult("no_path", method, path, metrics, p, "the timed path failed the exact check", times)
    if not in_band(ws, path) or static_bound(path, ws, ws.uav_radius) < ws.uav_radius - RESOLVED_M:
        return PlanResult("no_path", method, path, metrics, p, "the path failed the exact check against the static "
                          "obstacles", times)  # never expected either: each move was checked
    return PlanResult(status, method, path, metrics, p, reason, times)
