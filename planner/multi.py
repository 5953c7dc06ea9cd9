"""Several UAVs in one building (issue 40): prioritised planning and Conflict-Based Search over SIPP-A*.

A workshop's ``flights: [{name, start, goal}, ...]`` (and ``separation_m``, default twice the UAV radius) are
planned together: every UAV flies at ``speed_mps`` from t = 0, keeps the radius from every obstacle, static
and moving (:mod:`planner.sipp`), and at every moment at least ``separation_m`` (centre to centre) from every
other UAV.  A UAV that has arrived hovers at its goal for ever (so the others must keep away from it).

**The model the two planners share.**  SIPP-A* counts a UAV in a cell over a time window: from its arrival in
the cell (its departure into it, for a move) to its arrival in the next, the start cell from t = 0, the goal
cell for ever; the UAV's centre is in the cell's closed cube all that time.  A window occupies the time slabs
``[k dt, (k + 1) dt]`` it overlaps (:func:`occupancy`).  Two UAVs *conflict* when they occupy, in one slab,
cells whose closed cubes are closer than ``separation_m``: where they do not, at every moment their centres
lie in cubes that far apart (at a slab's end each is counted in a cell of both slabs), so they keep the
separation.

* **Prioritised planning** (``mode: prioritised``) plans the UAVs one by one in ``order`` (default: as
  listed); each plans with SIPP-A* around the earlier ones' timed paths, every slab they occupy made unsafe
  in every cell nearer than the separation (a reservation table: the earlier UAVs as moving obstacles).  A
  UAV that finds no path is a failure; the later ones plan without it.
* **Conflict-Based Search** (``mode: cbs``; Sharon, Stern, Felner and Sturtevant, AIJ 2015): each UAV plans
  alone; the search takes the constraint-tree node of least sum of arrival times, finds the earliest conflict
  (UAV i in cell c and UAV j in cell c' in slab k), and branches: i may not occupy (c, k), or j may not occupy
  (c', k), each child replanning that one UAV with SIPP-A* (which is optimal under its constraints).  Every
  conflict-free set of paths keeps to one of the two branches, so the first node without conflict has the
  least sum of arrival times of all conflict-free sets: never more than prioritised planning's (whose paths
  are conflict-free in the same model).  Small teams: it gives up after ``max_nodes`` nodes.

Metrics (:class:`TeamResult`): ``makespan_s`` (the last arrival), ``sum_of_arrivals_s``, ``min_separation_m``
(the least distance between two UAVs' centres over the flight, exact between waypoints: the relative motion
is linear between the merged waypoint times) and ``failures`` (flights without a plan).
"""
from __future__ import annotations

import heapq
import math

import numpy as np

from .core import _check_free
from .dynamic import RESOLVED_M, Dynamics, dynamic_metrics
from .errors import PlanInputError
from .flights import Flight, FlightPlan, Team, TeamResult, parse_flights
from .metrics import in_band, static_bound
from .sipp import EPS, _intervals, _path_back, chain, horizon_slabs, moving_runs, search
from .voxelgrid import grid
from .workshop import check_endpoint

MODES = ("prioritised", "cbs")


def min_separation(plans) -> float:
    """The least distance between two UAVs' centres at one moment (each hovering at its goal after its arrival),
    over [0, the last arrival]: exact, as the relative motion is linear between the merged waypoint times."""
    ok = [p for p in plans if p.ok]
    end = max((p.times[-1] for p in ok), default=0.0)
    return min((_pair_separation(ok[a], ok[b], end) for a in range(len(ok)) for b in range(a + 1, len(ok))),
               default=math.inf)


def _pair_separation(a: FlightPlan, b: FlightPlan, end: float) -> float:
    """The least distance between two UAVs' centres over [0, end] (see :func:`min_separation`)."""
    t = np.unique(np.concatenate([a.times, b.times, [0.0, end]]))
    t = t[t <= end]
    d = (np.stack([np.interp(t, a.times, a.path[:, k]) for k in range(3)], axis=1)
         - np.stack([np.interp(t, b.times, b.path[:, k]) for k in range(3)], axis=1))
    best = float(np.linalg.norm(d, axis=1).min())
    u, v = d[:-1], d[1:] - d[:-1]  # on each piece |u + s v|, s in [0, 1]
    vv = (v * v).sum(axis=1)
    s = np.clip(np.where(vv > 0, -(u * v).sum(axis=1) / np.where(vv > 0, vv, 1.0), 0.0), 0.0, 1.0)
    if len(u):
        best = min(best, float(np.linalg.norm(u + s[:, None] * v, axis=1).min()))
    return best


class _Setup:
    """What every UAV's search shares: the grid, the moving obstacles' unsafe runs, the slab horizon and the
    cell offsets nearer than the separation."""

    def __init__(self, ws, team: Team, resolution):
        self.ws, self.g = ws, grid(ws, resolution)
        self.dyn = ws.dynamics if ws.dynamics is not None else Dynamics(speed_mps=ws.speed_mps)
        self.slabs = horizon_slabs(self.g, self.dyn, flights=len(team.flights) + 1)
        self.env = moving_runs(self.g, self.dyn, self.slabs)
        self.sep = team.separation_m if team.separation_m is not None else 2.0 * ws.uav_radius
        self.ncells = int(np.prod(self.g.shape))
        reach = int(math.ceil(self.sep / self.g.resolution)) + 1
        r = np.arange(-reach, reach + 1)
        off = np.stack(np.meshgrid(r, r, r, indexing="ij"), axis=-1).reshape(-1, 3)
        gap = np.maximum(np.abs(off) - 1, 0) * self.g.resolution
        self.near = off[np.sqrt((gap * gap).sum(axis=1)) < self.sep]

    def plan(self, flight: Flight, extra, timed: bool = True) -> tuple:
        """SIPP-A* for one flight against the moving obstacles and ``extra`` unsafe runs, hovering at the goal
        after it: the plan (with ``timed``, else its arrival time) and its occupancy (:func:`occupancy`; None
        when there is no path)."""
        cell, k0, k1 = (np.concatenate([a, np.asarray(b, dtype=np.int64)]) for a, b in zip(self.env, extra))
        si = _intervals(cell, k0, k1, self.slabs, self.dyn.time_step_s, self.g.shape)
        tree = search(self.g, flight.start, flight.goal, self.dyn, si, stay=True)
        if not np.isfinite(tree["arrival"]):
            return FlightPlan(flight.name, "no_path", np.array([flight.start], float), np.zeros(1),
                              tree["reason"]), None
        if not timed:
            return tree["arrival"], occupancy(self, si, tree)
        path, times = _path_back(self.g, si, tree["parent"], tree["depart"], tree["best"], flight.start,
                                 flight.goal, tree["lead"])
        return FlightPlan(flight.name, "ok", path, times), occupancy(self, si, tree)

    def around(self, cell: int) -> list[int]:
        """The cells nearer than the separation to ``cell`` (itself among them)."""
        nb = np.array(np.unravel_index(cell, self.g.shape)) + self.near
        nb = nb[np.all((nb >= 0) & (nb < np.asarray(self.g.shape)), axis=1)]
        return np.ravel_multi_index(tuple(nb.T), self.g.shape).tolist()

    def reserved(self, occ) -> tuple:
        """The runs every cell nearer than the separation to an occupied one must keep clear of."""
        cell, k0, k1 = occ
        idx = np.stack(np.unravel_index(cell, self.g.shape), axis=1)
        nb = idx[:, None, :] + self.near[None, :, :]
        inside = np.all((nb >= 0) & (nb < np.asarray(self.g.shape)), axis=2)
        rows, cols = np.nonzero(inside)
        flat = np.ravel_multi_index(tuple(nb[rows, cols].T), self.g.shape) if len(rows) else np.zeros(0, np.int64)
        return flat.astype(np.int64), k0[rows], k1[rows]


def occupancy(setup: _Setup, si, tree) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The (cell, first slab, last slab) a SIPP-A* path occupies (see the module docstring): each cell of its
    chain from its entry to the arrival in the next, the goal's for ever (slab ``setup.slabs``)."""
    nodes = chain(tree["parent"], len(si.lo))
    best, depart, dt = tree["best"], tree["depart"], setup.dyn.time_step_s
    enter = [0.0] + [float(depart[n]) for n in nodes[1:]]
    leave = [float(best[n]) for n in nodes[1:]] + [math.inf]
    nx, ny, nz = setup.g.shape
    pi, pj, pk = np.unravel_index(si.cell[nodes], (nx + 2, ny + 2, nz + 2))
    cell = np.ravel_multi_index((pi - 1, pj - 1, pk - 1), setup.g.shape).astype(np.int64)
    k0 = np.floor((np.array(enter) + EPS) / dt).astype(np.int64)
    last = np.array([math.ceil((b - EPS) / dt) - 1 if math.isfinite(b) else setup.slabs for b in leave])
    k1 = np.minimum(np.maximum(last, k0), setup.slabs).astype(np.int64)
    return cell, np.minimum(k0, setup.slabs), k1


def _keys(setup: _Setup, occ) -> np.ndarray:
    """Every (slab, cell) an occupancy holds, as ``slab * cells + cell``."""
    cell, k0, k1 = occ
    n = k1 - k0 + 1
    k = np.repeat(k0, n) + (np.arange(n.sum()) - np.repeat(np.cumsum(n) - n, n))
    return np.unique(k * setup.ncells + np.repeat(cell, n))


def first_conflict(setup: _Setup, occs: dict) -> tuple[tuple | None, int]:
    """The earliest conflict ``(slab, i, cell_i, j, cell_j)`` among the UAVs' occupancies ``{i: occ}`` (None: none),
    and the number of conflicting pairs of occupied (slab, cell).

    Every occupied (slab, cell) of every UAV, moved by every offset nearer than the separation, is looked up
    among the others' (one sorted array of them all)."""
    agents = list(occs)
    keys = [_keys(setup, occs[i]) for i in agents]
    if len(agents) < 2:
        return None, 0
    flat = np.concatenate(keys)
    owner = np.concatenate([np.full(len(k), n) for n, k in enumerate(keys)])
    order = np.argsort(flat, kind="stable")
    flat, owner = flat[order], owner[order]
    k, c = np.divmod(flat, setup.ncells)
    idx = np.stack(np.unravel_index(c, setup.g.shape), axis=1)
    nb = idx[:, None, :] + setup.near[None, :, :]
    inside = np.all((nb >= 0) & (nb < np.asarray(setup.g.shape)), axis=2)
    src, off = np.nonzero(inside)
    near = k[src] * setup.ncells + np.ravel_multi_index(tuple(nb[src, off].T), setup.g.shape)
    left, right = np.searchsorted(flat, near, "left"), np.searchsorted(flat, near, "right")
    best, total = None, 0
    for r in range(len(agents)):
        at = left + r
        ok = at < right
        hit = np.flatnonzero(ok & (owner[np.minimum(at, len(flat) - 1)] > owner[src]))
        total += len(hit)
        if len(hit):
            h = hit[np.argmin(k[src[hit]])]
            slab = int(k[src[h]])
            if best is None or slab < best[0]:
                m = at[h]
                best = (slab, agents[owner[src[h]]], int(c[src[h]]), agents[owner[m]], int(flat[m] % setup.ncells))
    return best, total


def _verified(setup: _Setup, plans) -> tuple[FlightPlan, ...]:
    """The plans checked against the geometry itself, a plan that fails made ``no_path`` with the reason (never
    expected: the model is conservative): every segment keeps the radius from the static obstacles and the
    altitude band (:func:`planner.core._clear`, exact), the timed path from every moving obstacle (the certified
    bound of :func:`planner.dynamic.dynamic_metrics`), and each UAV keeps ``separation_m`` from every earlier
    one with a plan (exact, :func:`min_separation`)."""
    out: list[FlightPlan] = []
    r = setup.ws.uav_radius
    end = max((float(p.times[-1]) for p in plans if p.ok), default=0.0)
    for p in plans:
        why = ""
        if p.ok:
            if not in_band(setup.ws, p.path) or static_bound(p.path, setup.ws, r) < r - RESOLVED_M:
                why = "the path failed the exact check against the static obstacles"
            elif setup.ws.dynamics is not None and dynamic_metrics(p.path, p.times, setup.ws.dynamics,
                                                                   setup.ws.uav_radius)["dynamic_collision"]:
                why = "the timed path failed the exact check against the moving obstacles"
            else:
                near = next((q.name for q in out if q.ok and _pair_separation(p, q, end) < setup.sep - 1e-9), "")
                why = f"the timed path keeps less than {setup.sep:g} m from {near} (exact check)" if near else ""
        out.append(FlightPlan(p.name, "no_path", p.path, p.times, why) if why else p)
    return tuple(out)


def _result(setup: _Setup, mode: str, order, plans, nodes: int = 0) -> TeamResult:
    """The team's result, its plans verified (:func:`_verified`) and its metrics (:func:`_metrics`)."""
    plans = _verified(setup, plans)
    return TeamResult(mode, tuple(order), plans, _metrics(setup, plans), nodes)


def _metrics(setup: _Setup, plans) -> dict:
    ok = [p for p in plans if p.ok]
    out = {"makespan_s": max((float(p.times[-1]) for p in ok), default=0.0),
           "sum_of_arrivals_s": float(sum(p.times[-1] for p in ok)),
           "min_separation_m": min(min_separation(plans), 1e9), "failures": len(plans) - len(ok)}
    if setup.ws.dynamics is not None and ok:
        out["min_dynamic_clearance_m"] = min(dynamic_metrics(p.path, p.times, setup.ws.dynamics, setup.ws.uav_radius)
                                             ["min_dynamic_clearance_m"] for p in ok)
    return out


def prioritised(setup: _Setup, flights, order) -> TeamResult:
    """Prioritised planning (see the module docstring) in ``order``."""
    plans, reserved = {}, [np.zeros(0, np.int64)] * 3
    for i in order:
        plan, occ = setup.plan(flights[i], reserved)
        plans[i] = plan
        if occ is not None:
            reserved = [np.concatenate([a, b]) for a, b in zip(reserved, setup.reserved(occ))]
    return _result(setup, "prioritised", order, [plans[i] for i in range(len(flights))])


def _ends_apart(setup: _Setup, flights) -> str:
    """Why no conflict-free plan can exist ("" if none is known): two starts (at t = 0) or two goals (for ever)
    in cells nearer than the separation."""
    near = {tuple(o) for o in setup.near.tolist()}
    for label in ("start", "goal"):
        cells = [np.array(setup.g.cell_of(getattr(f, label))) for f in flights]
        for a in range(len(flights)):
            for b in range(a + 1, len(flights)):
                if tuple((cells[b] - cells[a]).tolist()) in near:
                    return (f"flights {flights[a].name} and {flights[b].name}: their {label}s lie nearer than the "
                            f"separation {setup.sep:g} m (cells {setup.g.resolution:g} m)")
    return ""


def cbs(setup: _Setup, flights, max_nodes: int) -> TeamResult:
    """Conflict-Based Search over SIPP-A* (see the module docstring); of two nodes of one cost, the one with fewer
    conflicting occupancies first.  A node holds each UAV's arrival, occupancy and constraints; the timed paths
    are built for the solution only."""
    n = len(flights)
    none = [np.zeros(0, np.int64)] * 3
    root = {i: setup.plan(flights[i], none, timed=False) for i in range(n)}
    alone = {i: p for i, (p, occ) in root.items() if occ is None}  # no path even alone: a failure whatever CBS does
    team = [i for i in range(n) if i not in alone]
    why = _ends_apart(setup, [flights[i] for i in team])
    sol = {i: (*root[i], ()) for i in team}  # arrival, occupancy, the constraints it was planned under
    conflict, total = first_conflict(setup, {i: sol[i][1] for i in team})
    heap = [] if why else [(sum(sol[i][0] for i in team), total, 0, sol, {i: () for i in team}, conflict)]
    count = expanded = 0
    while heap and expanded < max_nodes:
        cost, conflicts, _, sol, cons, conflict = heapq.heappop(heap)
        expanded += 1
        if conflict is None:
            out = tuple(alone[i] if i in alone else setup.plan(flights[i], _constraints(sol[i][2]))[0]
                        for i in range(n))
            return _result(setup, "cbs", range(n), out, expanded)
        slab, i, ci, j, cj = conflict
        children = []
        for agent, cells in ((i, setup.around(cj)), (j, [cj])):
            new = cons[agent] + tuple((c, slab) for c in cells)
            arrival, occ = setup.plan(flights[agent], _constraints(new), timed=False)
            if occ is None:
                continue
            child = {**sol, agent: (arrival, occ, new)}
            found, total = first_conflict(setup, {a: child[a][1] for a in team})
            children.append((sum(child[a][0] for a in team), total, child, {**cons, agent: new}, found))
        bypass = [c for c in children if c[0] <= cost + EPS and c[1] < conflicts]
        if bypass:  # Boyarski et al. 2015: a child's path as cheap with fewer conflicts meets the parent's constraints
            best = min(bypass, key=lambda c: c[1])
            count += 1
            heapq.heappush(heap, (cost, best[1], count, best[2], cons, best[4]))
            continue
        for c in children:
            count += 1
            heapq.heappush(heap, (c[0], c[1], count, c[2], c[3], c[4]))
    why = why or (f"CBS found no conflict-free plan within {max_nodes} nodes" if heap else
                  "CBS: no conflict-free plan")
    out = tuple(alone[i] if i in alone else FlightPlan(flights[i].name, "no_path", np.array([flights[i].start], float),
                                                       np.zeros(1), why) for i in range(n))
    return _result(setup, "cbs", range(n), out, expanded)


def _constraints(cons) -> tuple:
    """A UAV's constraints ((cell, slab), ...) as unsafe runs."""
    ks = np.array([k for _, k in cons], np.int64)
    return np.array([c for c, _ in cons], np.int64), ks, ks


def _order(order, n: int) -> tuple[int, ...]:
    if order is None:
        return tuple(range(n))
    if isinstance(order, str):
        try:
            order = [int(v) for v in order.replace(" ", "").split(",") if v != ""]
        except ValueError:
            raise PlanInputError(f"order: must be flight indices 0..{n - 1} separated by commas, got {order!r}") \
                from None
    order = tuple(int(v) for v in order)
    if sorted(order) != list(range(n)):
        raise PlanInputError(f"order: must list each flight index 0..{n - 1} once, got {list(order)}")
    return order


def plan_team(ws, flights=None, mode: str = "prioritised", order=None, separation_m: float | None = None,
              resolution: float | None = None, max_nodes: int = 500) -> TeamResult:
    """Plan several UAVs' flights together (see the module docstring).

    Parameters
    ----------
    ws : Workshop
        The workshop (its moving obstacles, speed and radius).
    flights : Team or list, optional
        The flights (a :class:`Team`, or entries as in the workshop file); the workshop's ``flights`` by default.
    mode : str
        ``prioritised`` or ``cbs``.
    order : sequence of int or str, optional
        Prioritised planning's order (flight indices, or "2,0,1"); default as listed.
    separation_m : float, optional
        Over the team's (default: twice the UAV radius).
    max_nodes : int
        CBS's budget of constraint-tree nodes.

    Raises
    ------
    PlanInputError
        For a bad mode, order, flight or end point.
    """
    team = flights if isinstance(flights, Team) else (getattr(ws, "flights", None) if flights is None else
                                                      parse_flights(flights, ws.source))
    if team is None:
        raise PlanInputError(f"{ws.source}: flights: the workshop gives none")
    if mode not in MODES:
        raise PlanInputError(f"multi: unknown mode '{mode}' (known: {', '.join(MODES)})")
    if separation_m is not None:
        team = Team(team.flights, float(separation_m))
    for i, f in enumerate(team.flights):
        for label in ("start", "goal"):
            check_endpoint(ws, np.asarray(getattr(f, label), float), f"flights[{i}].{label}")
    setup = _Setup(ws, team, resolution)
    for i, f in enumerate(team.flights):
        for label in ("start", "goal"):
            _check_free(setup.g, np.asarray(getattr(f, label), float), f"flights[{i}].{label}")
    if mode == "cbs":
        return cbs(setup, team.flights, max_nodes)
    return prioritised(setup, team.flights, _order(order, len(team.flights)))

