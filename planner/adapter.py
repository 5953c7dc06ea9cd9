"""The function campaigns call: ``target: planner.adapter:evaluate``."""
from __future__ import annotations

import math
import statistics
from dataclasses import replace
from typing import Any

import numpy as np

from .core import plan
from .dynamic import MovingObstacle
from .errors import excerpt
from .features import features
from .ompl import OMPL_METHODS, load_ompl
from .params import PARAMS
from .receding import RECEDING_METHODS
from .workshop import load_workshop

RUN_KEYS = {"workshop", "method", "planner", "start", "goal", "timing_repeats", "resolution", "failure",
            # issue 40: the flight's speed, several flights (planner.multi), receding horizon (planner.receding),
            # the moving obstacles' speed, a plan that does not see them
            "speed_mps", "flights", "multi", "order", "separation_m", "replan_every_s", "horizon_s", "near_miss_m",
            "moving_speed", "static_plan"}


def method_of(params: dict[str, Any]) -> str:
    """The planning method of a run: ``planner`` (a campaign's categorical factor that chooses it) or ``method``
    (default ``apfa``); both given, they must agree."""
    method = params.get("method", "apfa")
    if "planner" in params:
        if "method" in params and params["method"] != params["planner"]:
            raise ValueError(f"planner: '{params['planner']}' and method: '{params['method']}' disagree; give one")
        method = params["planner"]
    return method


def plan_from(params: dict[str, Any], workshop=None):
    """One :func:`planner.plan` call from a flat params dict (run keys plus planner parameters).

    ``workshop`` (a loaded Workshop) overrides ``params["workshop"]``; keys that
    are neither run keys nor planner parameters are ignored here.
    """
    return plan(workshop if workshop is not None else params["workshop"], start=params.get("start"),
                goal=params.get("goal"), method=method_of(params),
                params={k: v for k, v in params.items() if k in PARAMS}, resolution=params.get("resolution"))


def evaluate(params: dict[str, Any]) -> dict[str, float]:
    """Plan once (or ``timing_repeats`` times) and return every metric as a float.

    Parameters
    ----------
    params : dict
        Planner parameters plus ``workshop`` (a path), ``method`` (or ``planner``, the same), optionally
        ``start``, ``goal``, ``resolution`` and ``timing_repeats``.

    Returns
    -------
    dict
        Every metric of :func:`planner.plan` as a float (violations as
        ``violations_<name>`` and their total as ``violations``), with
        ``path_length`` = length_m, ``runtime`` = the median runtime_s and
        ``success`` = 1.  With ``failure: record``, a plan that finds no path
        returns ``success`` = 0 and every other response as None (undefined:
        rsm-tune stores the run as ok without them), so that a success rate can
        be modelled, instead of raising.

    Raises
    ------
    RuntimeError
        When the planner finds no path (and ``failure`` is not ``record``); the message names the status.
    """
    unknown = set(params) - RUN_KEYS - set(PARAMS)
    if unknown:
        raise ValueError(f"unknown parameter(s): {', '.join(sorted(unknown))}")
    if "workshop" not in params:
        raise ValueError("params: 'workshop' (a path) is required")
    repeats = max(1, int(params.get("timing_repeats", 1)))
    runtimes = []
    result = None
    ws = _workshop(params)  # once, not once per timing repeat
    if _team(params, ws) or "replan_every_s" in params:
        return timed_responses(params, ws)
    among = ws  # the workshop whose moving obstacles the path is flown among
    if _static_plan(params) and ws.dynamics is not None:
        ws = _static(ws)
    for _ in range(repeats):
        result = plan_from(params, ws)
        if not result.ok and params.get("failure") == "record":
            return {**{name: None for name in evaluate.response_names}, "success": 0.0}
        if not result.ok:
            raise RuntimeError(f"planner status {result.status}" + (f" ({result.reason})" if result.reason else ""))
        runtimes.append(result.metrics["runtime_s"])
    if among is not ws:  # planned around the static geometry only: flown among the moving obstacles, said
        from .core import _with_dynamic
        result = replace(result, metrics=_with_dynamic(result.metrics, result.path, result.times, among))
    out: dict[str, float] = {}
    for k, v in result.metrics.items():
        if k == "violations":
            for name, count in v.items():
                out[f"violations_{name}"] = float(count)
            out["violations"] = float(sum(v.values()))
        else:
            out[k] = float(v)
    out["runtime_s"] = float(statistics.median(runtimes))
    out["path_length"] = out["length_m"]
    out["runtime"] = out["runtime_s"]
    out["success"] = 1.0
    return out


def _workshop(params: dict[str, Any]):
    """The run's workshop, with its ``speed_mps`` when the run sets it (a control factor) and its moving
    obstacles ``moving_speed`` times as fast (the traffic's speed, a noise factor: each trajectory's times
    divided by it, the same places in the same order)."""
    ws = (load_workshop(params["workshop"], speed_mps=float(params["speed_mps"])) if "speed_mps" in params
          else load_workshop(params["workshop"]))
    if "moving_speed" not in params:
        return ws
    k = params["moving_speed"]
    if isinstance(k, bool) or not isinstance(k, (int, float)) or not math.isfinite(k) or k <= 0:
        raise ValueError(f"moving_speed: must be a positive number (a factor on the moving obstacles' speed), "
                         f"got {excerpt(k)}")
    if ws.dynamics is None:
        raise ValueError(f"moving_speed: {ws.source} has no moving obstacles")
    key = (ws.source, ws.content_hash, ws.speed_mps, float(k))
    if key not in _TRAFFIC:
        if len(_TRAFFIC) > 64:
            _TRAFFIC.clear()
        moving = tuple(MovingObstacle(ob.shape, tuple((t / k, dx, dy, dz) for t, dx, dy, dz in ob.trajectory),
                                      ob.repeat) for ob in ws.dynamics.moving)
        # its own content hash: its grid is cached apart from the workshop's (planner.voxelgrid.grid)
        _TRAFFIC[key] = replace(ws, dynamics=replace(ws.dynamics, moving=moving),
                                content_hash=f"{ws.content_hash}:moving_speed={float(k)!r}")
    return _TRAFFIC[key]


#: the workshops of runs with a ``moving_speed``, one per (workshop, speed, factor)
_TRAFFIC: dict = {}


def _static_plan(params: dict[str, Any]) -> bool:
    """A run's ``static_plan``: true plans around the static geometry only (the moving obstacles are not told
    to the planner) and flies the path at ``speed_mps`` among them, its dynamic metrics saying what it met."""
    value = params.get("static_plan", False)
    if not isinstance(value, bool):
        raise ValueError(f"static_plan: expected true or false, got {excerpt(value)}")
    if value and ("replan_every_s" in params or "flights" in params):
        raise ValueError("static_plan: a receding-horizon run or several flights plan among the moving obstacles")
    return value


def _static(ws):
    """``ws`` without its moving obstacles (its own content hash: its grid is cached apart)."""
    key = (ws.source, ws.content_hash, ws.speed_mps, "static")
    if key not in _TRAFFIC:
        _TRAFFIC[key] = replace(ws, dynamics=None, content_hash=f"{ws.content_hash}:static")
    return _TRAFFIC[key]


def _team(params: dict[str, Any], ws) -> bool:
    """Whether a run plans several flights: it gives ``flights``, or its workshop does and it gives no end point."""
    return "flights" in params or (ws.flights is not None and "start" not in params and "goal" not in params)


def timed_responses(params: dict[str, Any], ws) -> dict[str, float | None]:
    """The responses of a run of several flights (:func:`planner.multi.plan_team`) or of a receding-horizon flight
    (:func:`planner.receding.simulate`): as :func:`evaluate` returns them (``success`` 1 when every flight
    arrives, collisions counted among the responses; with ``failure: record`` a failed run is ``success`` 0, its
    other responses None)."""
    import time

    from .multi import plan_team
    from .receding import simulate

    p = {k: v for k, v in params.items() if k in PARAMS}
    t0 = time.perf_counter()
    if _team(params, ws):
        r = plan_team(ws, params.get("flights"), mode=params.get("multi", "prioritised"), order=params.get("order"),
                      separation_m=params.get("separation_m"), resolution=params.get("resolution"))
        ok, m = r.ok, dict(r.metrics)
        lengths = [float(np.linalg.norm(np.diff(f.path, axis=0), axis=1).sum()) for f in r.plans if f.ok]
        m.update(arrival_s=m["makespan_s"], length_m=float(sum(lengths)),
                 wait_s=float(sum(_waited(f.path, f.times) for f in r.plans if f.ok)))
        why = next((f.reason for f in r.plans if not f.ok), "")
    else:
        start, goal = params.get("start", ws.start), params.get("goal", ws.goal)
        r = simulate(ws, start, goal, method=method_of(params), params=p,
                     replan_every_s=float(params["replan_every_s"]), horizon_s=float(params.get("horizon_s", 5.0)),
                     near_miss_m=float(params.get("near_miss_m", 0.5)), resolution=params.get("resolution"))
        ok, m, why = r.ok, dict(r.metrics), r.reason or r.status  # a collision is a response, not a failure
        m["length_m"] = float(np.linalg.norm(np.diff(r.path, axis=0), axis=1).sum())
    runtime = time.perf_counter() - t0
    if not ok and params.get("failure") == "record":
        return {**{name: None for name in evaluate.response_names}, "success": 0.0}
    if not ok:
        raise RuntimeError(f"planner status no_path ({why})")
    out = {k: (None if v is None else float(v)) for k, v in m.items() if not isinstance(v, (list, dict))}
    return {**out, "runtime_s": runtime, "runtime": runtime, "path_length": out["length_m"], "success": float(ok)}


def _waited(path: np.ndarray, times: np.ndarray) -> float:
    still = np.linalg.norm(np.diff(path, axis=0), axis=1) <= 1e-12
    return float(np.diff(times)[still].sum())


def validate(params: dict[str, Any]) -> None:
    """Check one run's parameters without planning: keys, method, workshop, planner parameters, end points.

    Raises
    ------
    ValueError or PlanInputError
        Naming what is wrong; campaigns and comparisons call this for every run before the first one.
    """
    from .core import METHODS, _check_free
    from .params import resolve_params
    from .voxelgrid import grid
    from .workshop import check_endpoint

    unknown = set(params) - RUN_KEYS - set(PARAMS)
    if unknown:
        raise ValueError(f"unknown parameter(s): {', '.join(sorted(unknown))}")
    if "workshop" not in params:
        raise ValueError("params: 'workshop' (a path) is required")
    if params.get("failure", "raise") not in ("raise", "record"):
        raise ValueError(f"failure: expected raise or record, got {excerpt(params['failure'])}")
    method = method_of(params)
    if method not in METHODS:
        raise ValueError(f"method: unknown method '{method}' (known: {', '.join(METHODS)})")
    if method in OMPL_METHODS:
        load_ompl(method)
    if "replan_every_s" in params and method not in RECEDING_METHODS:
        raise ValueError(f"replan_every_s: receding-horizon planning plans with {', '.join(RECEDING_METHODS)}, "
                         f"not '{method}'")
    resolve_params({k: v for k, v in params.items() if k in PARAMS})
    ws = _workshop(params)  # loaded once per file version (see load_workshop)
    _static_plan(params)
    g = grid(ws, params.get("resolution"))
    if _team(params, ws):
        _validate_team(params, ws, g)
        return
    for label in ("start", "goal"):
        point = params.get(label, getattr(ws, label))
        try:
            p = np.asarray(point, dtype=float).reshape(3)
        except (TypeError, ValueError, OverflowError):  # OverflowError: an integer beyond any float
            raise ValueError(f"{label}: must be three numbers, got {excerpt(point)}") from None
        check_endpoint(ws, p, label)
        _check_free(g, p, label)


def _validate_team(params: dict[str, Any], ws, g) -> None:
    """A run of several flights: its flights (or the workshop's), mode, order and separation."""
    from .core import _check_free
    from .flights import Team, parse_flights
    from .multi import MODES, _order
    from .workshop import check_endpoint

    team = parse_flights(params["flights"], "flights") if "flights" in params else ws.flights
    if params.get("multi", "prioritised") not in MODES:
        raise ValueError(f"multi: expected {' or '.join(MODES)}, got {excerpt(params['multi'])}")
    _order(params.get("order"), len(team.flights))
    if "separation_m" in params:
        parse_flights([{"start": f.start, "goal": f.goal} for f in team.flights], "separation_m",
                      params["separation_m"])
    for i, f in enumerate(Team(team.flights).flights):
        for label in ("start", "goal"):
            p = np.asarray(getattr(f, label), dtype=float)
            check_endpoint(ws, p, f"flights[{i}].{label}")
            _check_free(g, p, f"flights[{i}].{label}")


def random_scenarios(fixed: dict[str, Any], count: int, seed: int) -> list[dict]:
    """Draw ``count`` free start/goal pairs in ``fixed["workshop"]`` that A* can connect.

    Points are cell centres of the free space (seeded uniform draws); a pair
    is kept when its ends lie at least a third of the workshop's diagonal
    apart and A* finds a path between them.
    """
    from .voxelgrid import grid

    ws = load_workshop(fixed["workshop"])
    g = grid(ws, fixed.get("resolution"))
    cells = np.argwhere(g.free.astype(bool))
    rng = np.random.default_rng(seed)
    diag = float(np.linalg.norm(np.subtract(ws.bounds_max, ws.bounds_min)))
    out: list[dict] = []
    for _ in range(200 * count):
        if len(out) == count:
            break
        a, b = g.centre(cells[rng.integers(len(cells))]), g.centre(cells[rng.integers(len(cells))])
        if np.linalg.norm(a - b) < diag / 3:
            continue
        a, b = np.round(a, 3), np.round(b, 3)
        try:
            ok = plan(ws, start=a, goal=b, method="astar", resolution=fixed.get("resolution")).ok
        except Exception:  # noqa: BLE001 - a point that rounding moved out of free space
            ok = False
        if ok:
            out.append({"name": f"random-{len(out) + 1}", "start": a.tolist(), "goal": b.tolist()})
    return out


#: The planner parameters among evaluate's inputs: rsm-tune writes these into tuned.yaml.
evaluate.parameter_names = frozenset(PARAMS)
#: Checks a run's parameters before any run (rsm-tune calls it for every run of a campaign or comparison).
evaluate.validate = validate
#: The responses of a plan of one flight in a static workshop.
_BASE_RESPONSES = frozenset(
    ["length_m", "runtime_s", "expanded_nodes", "waypoints", "max_turn_deg", "total_yaw_change_deg",
     "total_pitch_change_deg", "max_pitch_deg", "max_altitude_m", "min_altitude_m", "min_clearance_m",
     "risk_points", "energy", "objective", "violations", "path_length", "runtime", "success"]
    + [f"violations_{v}" for v in ("collision", "altitude", "device_clearance", "pitch", "turn")])
#: Every response evaluate returns: rsm-tune refuses a response or metric not among them.  Issue 40 adds the timed
#: ones: a flight among moving obstacles, a receding-horizon flight, several flights.
evaluate.response_names = _BASE_RESPONSES | frozenset(
    ["arrival_s", "wait_s", "min_dynamic_clearance_m", "violations_dynamic_collision", "collisions", "near_misses",
     "plans", "replan_every_s", "min_separation_m", "makespan_s", "sum_of_arrivals_s", "failures"])


def seeded(params: dict[str, Any]) -> bool:
    """Whether a run is random under its ``seed``: OMPL's planners are (the others are deterministic, APF's
    escapes aside, whose seed the campaign does not vary)."""
    return method_of(params) in OMPL_METHODS


#: Says which runs are random under ``seed`` (rsm-tune then gives each run its own stable seed).
evaluate.seeded = seeded


def input_files(key: str, path: str) -> list[str]:
    """The files a workshop file makes a run read besides itself: a world's models and meshes, a YAML
    workshop's mesh, world and map entries (rsm-tune hashes them by content, so that a campaign notices
    a changed model); none for other keys or a workshop of boxes and cylinders."""
    if key != "workshop":
        return []
    return list(load_workshop(path).files)


#: The other files a ``workshop`` file names (see :func:`input_files`).
evaluate.input_files = input_files


def input_digests(key: str, path: str) -> dict[str, str] | None:
    """What a run takes from each world, mesh and map file a workshop names, as ``geometry:<hex>`` digests
    of the obstacles they load to (triangles and boxes in the world frame, their names, the floor): a
    comment or a ``<visual>`` edited in a world changes nothing.  None for other keys, so their files are
    hashed by their bytes; a YAML workshop itself is (it is not in the answer)."""
    if key != "workshop":
        return None
    return dict(load_workshop(path).geometry)


#: The digests of the geometry a ``workshop`` file loads (see :func:`input_digests`).
evaluate.input_digests = input_digests


#: A scenario's features (``features(scenario, fixed) -> {name: float}``, see :mod:`planner.features`): rsm-tune
#: stores them with the runs and models the flights of a building through them.
evaluate.features = features
