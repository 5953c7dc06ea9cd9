"""Reacting when the future is not known (issue 40): receding-horizon planning among moving obstacles.

The planner is not told the moving obstacles' trajectories.  Every ``replan_every_s`` seconds of the flight
(from t = 0) it sees each obstacle's current displacement d and velocity v (the motion of the moment, as a
sensor sees it: the velocity of the piece of trajectory that ends now), predicts it at constant velocity over
``horizon_s`` (``d + v (t - now)``, then still at the last predicted place), and plans from where the UAV is
then to the goal with SIPP (A*'s or APFA*'s, :mod:`planner.sipp`, :mod:`planner.sipp_apfa`) against that
prediction, or with OMPL's RRTConnect (:mod:`planner.ompl`) around each predicted obstacle's sweep from the
earliest time the UAV can be at a state (:mod:`planner.swept`: RRTConnect's goal tree has no time to check a
moving obstacle at), seeded ``seed + k`` at the k-th replanning (from 0).  The UAV flies the new plan until the next
replanning (or its arrival).

A replanning that finds no path (the prediction puts an obstacle on the UAV, or walls it in) falls back
(:data:`HOVER_FALLBACK`, :func:`fall_back`, every method): it keeps the plan it flies if the rest of it
keeps the UAV radius plus ``dynamic_margin_m`` from the prediction at every moment (the certified bound of
:func:`planner.dynamic.clearance_bound`), else hovers where the UAV is until the next replanning and then
flies the rest of that plan, unless that replanning finds one; but if the prediction has an obstacle come
onto the hover too, it flies on when that keeps it farther from the prediction until the next replanning.
A hover counts in ``wait_s``; each such replanning is recorded in :attr:`RecedingResult.fallbacks`.
Without it the UAV flew on into a predicted obstacle: RRTConnect plans no waits of its own, and SIPP-A*'s
and SIPP-APFA*'s waits are in the plans they find, so a replanning of theirs that found none kept the plan it
flew, predicted safe or not (a door closing the only corridor was met by all three).

The simulation flies the true trajectories: ``collisions`` counts the moving obstacles the flown path meets
(the certified bound of :func:`planner.dynamic.clearance_bound` under the UAV radius), ``near_misses`` those
it comes within ``near_miss_m`` of the radius without meeting (the flown path is also checked against the
static obstacles and the altitude band, :func:`planner.metrics.static_bound`: a path that met them would count
one collision more), ``min_dynamic_clearance_m`` the least distance to one; ``arrival_s`` the time it reaches
the goal (a flight that has not arrived by ``max_time_s`` is ``timeout``).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from .dynamic import RESOLVED_M, Dynamics, MovingObstacle, clearance_bound, dynamic_metrics, position, timed
from .errors import PlanInputError
from .metrics import in_band, static_bound
from .sipp import prune_timed, safe_intervals, sipp
from .sipp_apfa import sipp_apfa
from .swept import Sweeps
from .voxelgrid import grid

#: the methods a receding-horizon flight replans with
RECEDING_METHODS = ("astar", "apfa", "rrtconnect")

#: the methods whose failed replanning falls back on :func:`fall_back`: every one (a method left out would keep the
#: plan it flies; tests/test_receding_hover.py empties it to fly the door without the fallback)
HOVER_FALLBACK = RECEDING_METHODS

#: what :func:`fall_back` did, as :attr:`RecedingResult.fallbacks` records it
FALLBACKS = ("kept", "hovered", "flew on")

#: the backward difference (s) that measures an obstacle's velocity of the moment
SENSE_DT = 1e-6


@dataclass(frozen=True)
class RecedingResult:
    """A receding-horizon flight: status (``ok``: arrived; ``no_path``: no plan at t = 0; ``timeout``), the flown
    timed path, the times it replanned (found a plan), its metrics, and the replannings that found none and
    fell back (:func:`fall_back`): ``(time, one of FALLBACKS)``."""

    status: str
    method: str
    path: np.ndarray
    times: np.ndarray
    replans: tuple[float, ...] = ()
    metrics: dict = field(default_factory=dict)
    reason: str = ""
    fallbacks: tuple[tuple[float, str], ...] = ()

    @property
    def ok(self) -> bool:
        return self.status == "ok"

    def to_dict(self) -> dict:
        out = {"status": self.status, "method": self.method, "path": [[float(v) for v in p] for p in self.path],
               "times": [float(t) for t in self.times], "replans": list(self.replans), "metrics": dict(self.metrics)}
        out = {**out, "reason": self.reason} if self.reason else out
        return {**out, "fallbacks": [[t, how] for t, how in self.fallbacks]} if self.fallbacks else out

    def summary(self) -> str:
        m = self.metrics
        return (f"receding horizon ({self.method}, replanning every {m['replan_every_s']:g} s): {self.status}"
                + (f" ({self.reason})" if self.reason else "")
                + f"\n  arrival {'-' if m['arrival_s'] is None else format(m['arrival_s'], '.2f')} s, "
                  f"{len(self.replans)} plans, collisions {m['collisions']}, "
                  f"near misses {m['near_misses']}, min clearance to moving obstacles "
                  f"{m['min_dynamic_clearance_m']:.3f} m"
                + (f"\n  {len(self.fallbacks)} replannings found no path: "
                   + ", ".join(f"{how} {sum(h == how for _, h in self.fallbacks)}" for how in FALLBACKS
                               if any(h == how for _, h in self.fallbacks))
                   + f" (waiting {m['wait_s']:.2f} s)" if self.fallbacks else ""))


def predicted(ob: MovingObstacle, now: float, horizon_s: float, start: float | None = None) -> MovingObstacle:
    """``ob`` as the planner sees it at ``now``: its current displacement moving on at its current velocity, for
    ``horizon_s`` seconds from the plan's ``start`` (default ``now``; times relative to it), then still."""
    d = ob.displacement([now])[0]
    if now > 0:
        v = (d - ob.displacement([now - SENSE_DT])[0]) / SENSE_DT
    else:  # at the start: the motion it starts with
        v = (ob.displacement([SENSE_DT])[0] - d) / SENSE_DT
    lag = 0.0 if start is None else start - now
    rows = ((0.0, *map(float, d + v * lag)), (float(horizon_s), *map(float, d + v * (lag + horizon_s))))
    return MovingObstacle(ob.shape, rows, "once")


def branch_point(path: np.ndarray, times: np.ndarray, now: float, finish: bool = True) -> tuple[np.ndarray, float]:
    """Where and when a new plan may start, replanning at ``now`` along the timed path flown: where the UAV is,
    when it hovers, is at a waypoint or (not ``finish``) anywhere; else the end of the move it is making (SIPP-A*
    plans from a cell's centre: from inside a move it would first fly back to the centre)."""
    i = int(np.searchsorted(times, now, side="right")) - 1
    if i >= len(times) - 1:
        return path[-1], float(times[-1])
    if not finish or times[i] == now or np.linalg.norm(path[i + 1] - path[i]) <= 1e-12:
        return position(path, times, [now])[0], now
    return path[i + 1], float(times[i + 1])


def _leg(path: np.ndarray, times: np.ndarray, until: float) -> tuple[np.ndarray, np.ndarray]:
    """The part of a timed path up to ``until`` (its end point interpolated)."""
    keep = times < until
    end = position(path, times, [until])
    return np.vstack([path[keep], end]), np.concatenate([times[keep], [until]])


def _rest(path: np.ndarray, times: np.ndarray, since: float) -> tuple[np.ndarray, np.ndarray]:
    """The part of a timed path from ``since`` on (its first point interpolated)."""
    keep = times > since
    return np.vstack([position(path, times, [since]), path[keep]]), np.concatenate([[since], times[keep]])


def predicted_clearance(path: np.ndarray, times: np.ndarray, seen: Dynamics, reach: float) -> float:
    """The certified lower bound (:func:`planner.dynamic.clearance_bound`) of the distance from the timed path
    (``times`` from the prediction's start) to the prediction ``seen``'s obstacles (inf without any)."""
    return min((clearance_bound(path, times, ob, reach)[1] for ob in seen.moving), default=math.inf)


def fall_back(plan: tuple[np.ndarray, np.ndarray], t0: float, until: float, seen: Dynamics, reach: float
              ) -> tuple[tuple[np.ndarray, np.ndarray], str]:
    """After a replanning that found no path: the timed ``plan`` (from t = 0) flown on (``"kept"``) if its rest
    from ``t0`` (where the new plan would have started) keeps ``reach`` from the prediction ``seen`` (times from
    ``t0``) at every moment; else the plan with a hover where the UAV is at ``t0`` until ``until`` (the next
    replanning), its rest flown after the hover (``"hovered"``); but when the prediction has an obstacle come
    within ``reach`` of the hover too, the plan flown on (``"flew on"``) if until ``until`` it keeps farther
    from the prediction than the hover does."""
    path, times = plan
    rest, at = _rest(path, times, t0)
    if predicted_clearance(rest, at - t0, seen, reach) >= reach - RESOLVED_M:
        return plan, "kept"
    wait = max(0.0, until - t0)
    hover = predicted_clearance(rest[[0, 0]], np.array([0.0, wait]), seen, reach)
    if hover < reach - RESOLVED_M and wait > 0 and \
            predicted_clearance(*_leg(rest, at - t0, min(wait, float(at[-1] - t0))), seen, reach) > hover:
        return plan, "flew on"
    head, before = _leg(path, times, t0)
    return (np.vstack([head, rest]), np.concatenate([before, at + wait])), "hovered"


def _plan_from(g, p, goal, method, params, dyn: Dynamics, k: int):
    """The k-th replanning's plan from ``p`` against the prediction ``dyn``: (path, times from 0, status, expanded,
    reason)."""
    if method == "rrtconnect":
        from .ompl import ompl_plan

        sweeps = Sweeps.of(dyn.moving, g.workshop.uav_radius + dyn.margin_m, p, dyn.speed_mps)
        path, status, expanded, _, why = ompl_plan(g, p, goal, {**params, "seed": params["seed"] + k}, method,
                                                   extra=sweeps)
        return path, timed(path, dyn.speed_mps), status, expanded, why
    si = safe_intervals(g, dyn)
    if method == "apfa":
        return sipp_apfa(g, p, goal, params, dyn, si)
    return sipp(g, p, goal, dyn, si, prune=False)  # each cell's centre a waypoint: a move ends at one


def simulate(ws, start, goal, method: str = "astar", params=None, replan_every_s: float = 1.0,
             horizon_s: float = 5.0, near_miss_m: float = 0.5, max_time_s: float | None = None,
             resolution: float | None = None) -> RecedingResult:
    """Fly a receding-horizon plan through workshop ``ws`` among its true moving obstacles (see the module
    docstring).

    Parameters
    ----------
    method : str
        ``astar`` (SIPP-A*), ``apfa`` (SIPP-APFA*) or ``rrtconnect`` (OMPL's, around the predictions' sweeps), with
        ``params`` (:func:`planner.params.resolve_params`: APFA*'s gains, RRTConnect's range, budget and seed).
    replan_every_s, horizon_s : float
        The replanning period and the prediction's horizon (seconds).
    near_miss_m : float
        How far beyond the UAV radius a pass counts as a near miss.
    max_time_s : float, optional
        The flight's time limit (default: ten times the straight line's time, plus the horizon).

    Raises
    ------
    PlanInputError
        For a workshop without moving obstacles, an unknown method or a period or horizon not positive.
    """
    from .params import resolve_params  # planner.params reads tuned files; not needed by the kernels above

    if ws.dynamics is None:
        raise PlanInputError(f"{ws.source}: moving: receding-horizon planning needs moving obstacles")
    if method not in RECEDING_METHODS:
        raise PlanInputError(f"method: receding-horizon planning plans with {', '.join(RECEDING_METHODS[:-1])} or "
                             f"{RECEDING_METHODS[-1]}, not '{method}'")
    if method == "rrtconnect":
        from .ompl import load_ompl
        load_ompl(method)
    for name, v in (("replan_every_s", replan_every_s), ("horizon_s", horizon_s)):
        if not (isinstance(v, (int, float)) and math.isfinite(v) and v > 0):
            raise PlanInputError(f"{name}: must be a positive number of seconds, got {v!r}")
    truth, p = ws.dynamics, resolve_params(params)
    g = grid(ws, resolution)
    start, goal = np.asarray(start, float), np.asarray(goal, float)
    limit = max_time_s or 10.0 * float(np.linalg.norm(goal - start)) / truth.speed_mps + horizon_s
    plan, replans, now, attempts = None, [], 0.0, 0  # plan: the whole timed path from t = 0, flown and to fly
    fallbacks = []
    while now < limit:
        p0, t0 = (start, 0.0) if plan is None else branch_point(*plan, now, finish=method == "astar")
        if plan is not None and t0 >= plan[1][-1]:  # it finishes its last move at the goal
            return _result("ok", method, *plan, replans, ws, replan_every_s, near_miss_m, fallbacks=fallbacks)
        seen = Dynamics(tuple(predicted(ob, now, horizon_s, t0) for ob in truth.moving), truth.speed_mps,
                        truth.time_step_s, truth.margin_m)
        path, times, status, _, why = _plan_from(g, p0, goal, method, p, seen, attempts)
        attempts += 1
        if status == "ok":
            replans.append(now)
            if plan is None:
                plan = (path, times)
            else:
                head, at = _leg(*plan, t0) if t0 > plan[1][0] else (plan[0][:1], plan[1][:1])
                plan = (np.vstack([head, path[1:]]), np.concatenate([at, times[1:] + t0]))
        elif plan is None:
            return RecedingResult("no_path", method, np.array([start]), np.zeros(1), (), {}, why)
        elif method in HOVER_FALLBACK:
            plan, how = fall_back(plan, t0, now + replan_every_s, seen, ws.uav_radius + truth.margin_m)
            fallbacks.append((now, how))
        if plan[1][-1] <= now + replan_every_s:  # arrives before the next replanning
            return _result("ok", method, *plan, replans, ws, replan_every_s, near_miss_m, fallbacks=fallbacks)
        now += replan_every_s
    return _result("timeout", method, *_leg(*plan, limit), replans, ws, replan_every_s, near_miss_m,
                   f"not at the goal after {limit:g} s", fallbacks)


def _result(status, method, path, times, replans, ws, period, near_miss_m, reason="", fallbacks=()
            ) -> RecedingResult:
    """The flown path's metrics against the true moving obstacles."""
    path, times = prune_timed(path, times)
    radius = ws.uav_radius
    m = dynamic_metrics(path, times, ws.dynamics, radius, near_miss_m)
    hits = int(m["collisions"])
    if not in_band(ws, path) or static_bound(path, ws, radius) < radius - RESOLVED_M:
        hits += 1  # never expected (each plan keeps the static radius): the static geometry counts as one more
    metrics = {"arrival_s": m["arrival_s"] if status == "ok" else None, "wait_s": m["wait_s"],
               "collisions": hits, "near_misses": m["near_misses"],
               "min_dynamic_clearance_m": m["min_dynamic_clearance_m"],
               "replan_every_s": float(period), "plans": len(replans)}
    return RecedingResult(status, method, path, times, tuple(float(t) for t in replans), metrics, reason,
                          tuple((float(t), how) for t, how in fallbacks))
