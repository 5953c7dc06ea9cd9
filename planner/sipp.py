"""Safe Interval Path Planning (Phillips and Likhachev, ICRA 2011) for A* on the voxel grid (issue 40).

The search is A*'s (:mod:`planner.astar`): the same 26-connected cells, the same move costs and the same
static clearance checks, but a node is a cell and one of its *safe intervals*, and its key is the
earliest time of arrival in that interval.  The UAV flies every move at the workshop's ``speed_mps`` and
may hover in a cell while the cell stays safe.

**When a cell is safe.**  The UAV's centre is, at every moment, in the closed cube of a cell it is
counted in: waiting in a cell, at its centre; moving between two neighbouring centres, on the segment
between them, which lies in the union of the two closed cubes (its first half in the first, its second
half in the second), so the move counts in both cells for its whole duration.  A cell is *unsafe* during
the time slab ``[k dt, (k + 1) dt]`` (``dt``: the workshop's ``time_step_s``) when its cube meets the open
box that bounds every position of some moving obstacle during the slab (the shape's bounds at the slab's
ends and at every row of the trajectory inside it: between rows the motion is linear, so these bound it),
grown on every side by ``R = radius + dynamic_margin_m``.  A cube that does not meet it is at least R from
the bounding box on some axis, so every point of the cube is at least R from the obstacle during the
whole slab: a UAV in a cell safe over a time span keeps R from every moving obstacle during it.  The
bound is conservative by the box's corners, a cylinder's corners, and the sweep over one slab.

Safe intervals are the maximal runs of safe slabs, closed (at a slab's end the obstacle lies in both
slabs' boxes).  Beyond the horizon ``H`` (the last row of any trajectory, two of the longest cycle, and
the time to fly twice across the grid's extent), a cell is safe only when it is safe against every place
each obstacle can be from then on (:meth:`planner.dynamic.MovingObstacle.whole_range`): exact for
``once``, conservative for the cycles.

**The search.**  From a node (cell c, interval [a, b]) reached at t, a move to a neighbour c' of
duration ``tau`` enters each safe interval [a', b'] of c' at the earliest departure ``max(t, a')``,
when it arrives by ``min(b, b')`` (c must stay safe while the UAV waits and while it moves; c' from the
departure on).  Departing earlier is never worse within one interval (it can wait), so the earliest
arrival per (cell, interval) is all the search keeps, as in SIPP; the heuristic is the straight-line
time to the goal, consistent, so the first arrival at the goal is the earliest.  The path leaves the
start point for its cell's centre at t = 0 and ends with the leg from the goal cell's centre to the goal
point, each in its own cell (the start cell must be safe from 0 until the UAV reaches its centre).  The
flight ends at the goal: nothing is required of the goal cell after the arrival.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numba import njit

from .dynamic import Dynamics
from .sampling import planning_obstacles
from .search import OFFSETS, heap_pop, heap_push_or_decrease
from .segments import _move_clear

#: a time tolerance (s) in the interval comparisons
EPS = 1e-9


@dataclass(frozen=True, eq=False)
class SafeIntervals:
    """The safe intervals of every cell of a grid, as CSR arrays over the *padded* grid's flat index (see
    :meth:`planner.workshop.Grid.padded_free`): cell p's intervals are ``lo[start[p]:start[p + 1]]`` to
    ``hi[...]`` (seconds, in time order; ``hi`` may be inf), and ``cell`` names each interval's cell.  An
    interval is a node of the search."""

    dt: float
    horizon: float
    start: np.ndarray
    lo: np.ndarray
    hi: np.ndarray
    cell: np.ndarray

    def of(self, p: int) -> list[tuple[float, float]]:
        """The safe intervals [(lo, hi), ...] of padded cell ``p``."""
        a, b = self.start[p], self.start[p + 1]
        return list(zip(self.lo[a:b].tolist(), self.hi[a:b].tolist()))


def _intervals(cell: np.ndarray, k0: np.ndarray, k1: np.ndarray, slabs: int, dt: float, shape) -> SafeIntervals:
    """Safe intervals from unsafe runs: cell ``cell[n]`` is unsafe over slabs ``k0[n]..k1[n]`` (slab ``slabs``: from
    the horizon on).  Each cell's runs are merged; its safe intervals are the gaps before, between and after them;
    a cell with no run is safe from 0 for ever."""
    nx, ny, nz = shape
    order = np.lexsort((k0, cell))
    cell, k0, k1 = cell[order], k0[order], k1[order]
    # the latest unsafe slab so far within each cell (cells offset so that one running maximum serves them all)
    reach = np.maximum.accumulate(cell * (slabs + 2) + k1) - cell * (slabs + 2) if len(cell) else k1
    prev = np.r_[-1, reach[:-1]] if len(cell) else reach
    first = np.r_[True, cell[1:] != cell[:-1]] if len(cell) else np.zeros(0, bool)
    prev = np.where(first, -1, prev)
    opens = prev + 1 < k0  # a safe gap before this run
    last = np.r_[cell[1:] != cell[:-1], True] if len(cell) else np.zeros(0, bool)
    after = last & (reach < slabs)
    untouched = np.ones(nx * ny * nz, dtype=bool)
    untouched[cell] = False
    clear = np.flatnonzero(untouched)
    c = np.concatenate([clear, cell[opens], cell[after]])
    lo = np.concatenate([np.zeros(len(clear)), (prev[opens] + 1) * dt, (reach[after] + 1) * dt])
    hi = np.concatenate([np.full(len(clear), np.inf), k0[opens] * dt, np.full(after.sum(), np.inf)])
    i, j, kk = np.unravel_index(c, shape)
    padded = ((i + 1) * (ny + 2) + j + 1) * (nz + 2) + kk + 1
    order = np.lexsort((lo, padded))
    counts = np.bincount(padded, minlength=(nx + 2) * (ny + 2) * (nz + 2))
    return SafeIntervals(dt, slabs * dt, np.concatenate([[0], np.cumsum(counts)]).astype(np.int64),
                         np.ascontiguousarray(lo[order]), np.ascontiguousarray(hi[order]),
                         padded[order].astype(np.int64))


def _index_span(lo, hi, origin, res, shape):
    """Per axis, the first and last cell whose closed cube meets the open interval (lo, hi)."""
    a = np.maximum(np.floor((lo - origin) / res), 0).astype(int)
    b = np.minimum(np.ceil((hi - origin) / res) - 1, np.asarray(shape) - 1).astype(int)
    return a, b


def _slab_boxes(ob, slabs: int, dt: float) -> tuple[np.ndarray, np.ndarray]:
    """The bounds (slabs + 1, 3) of the obstacle in each slab and, last, from the horizon on."""
    lo0, hi0 = ob.bounds()
    horizon = slabs * dt
    ends = ob.displacement(np.arange(slabs + 1) * dt)
    dlo, dhi = np.minimum(ends[:-1], ends[1:]), np.maximum(ends[:-1], ends[1:])
    turns = ob.breakpoints(horizon)
    if turns is None:  # too many cycles to unroll: every slab takes the whole range
        rows = np.asarray(ob.trajectory, dtype=float)[:, 1:]
        dlo[:], dhi[:] = rows.min(axis=0), rows.max(axis=0)
    elif len(turns):
        k = np.clip(np.floor(turns / dt).astype(int), 0, slabs - 1)
        d = ob.displacement(turns)
        np.minimum.at(dlo, k, d)
        np.maximum.at(dhi, k, d)
    tlo, thi = ob.whole_range()
    return np.vstack([lo0 + dlo, tlo]), np.vstack([hi0 + dhi, thi])


def horizon_slabs(g, dyn: Dynamics, flights: int = 1) -> int:
    """The slabs up to the horizon (see the module docstring): the last trajectory row, two of the longest cycle,
    and ``flights`` times the time to fly once along the grid's three extents."""
    end = max((ob.end_time for ob in dyn.moving), default=0.0)
    cycle = max((ob.period for ob in dyn.moving), default=0.0)
    fly = flights * sum(g.shape) * g.resolution / dyn.speed_mps
    return max(1, int(math.ceil((end + 2.0 * cycle + fly) / dyn.time_step_s)))


def moving_runs(g, dyn: Dynamics, slabs: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The unsafe runs ``(cell, first slab, last slab)`` (flat unpadded cells; slab ``slabs``: from the horizon
    on) of the grid's cells against the moving obstacles (see the module docstring)."""
    dt = dyn.time_step_s
    reach = g.workshop.uav_radius + dyn.margin_m
    ny, nz = g.shape[1], g.shape[2]
    runs = []
    for ob in dyn.moving:
        lo, hi = _slab_boxes(ob, slabs, dt)
        a, b = _index_span(lo - reach, hi + reach, g.origin, g.resolution, g.shape)
        box = np.hstack([a, b])
        change = np.flatnonzero(np.any(box[1:] != box[:-1], axis=1)) + 1  # slabs of one box form one run
        for k0, k1 in zip(np.r_[0, change], np.r_[change - 1, slabs]):
            if np.any(a[k0] > b[k0]):
                continue
            ii, jj, kk = (np.arange(a[k0, d], b[k0, d] + 1) for d in range(3))
            cells = ((ii[:, None, None] * ny + jj[None, :, None]) * nz + kk[None, None, :]).ravel().astype(np.int64)
            runs.append((cells, np.full(len(cells), k0), np.full(len(cells), k1)))
    return tuple(np.concatenate([r[n] for r in runs]).astype(np.int64) if runs else np.zeros(0, dtype=np.int64)
                 for n in range(3))


def safe_intervals(g, dyn: Dynamics, extra=None, slabs: int | None = None) -> SafeIntervals:
    """The safe intervals of every cell of grid ``g`` against the moving obstacles (see the module docstring).

    ``extra``: further unsafe runs ``(cell, first slab, last slab)`` (a UAV's reservations and constraints,
    :mod:`planner.multi`); ``slabs``: the horizon in slabs (default :func:`horizon_slabs`)."""
    slabs = horizon_slabs(g, dyn) if slabs is None else slabs
    cell, k0, k1 = moving_runs(g, dyn, slabs)
    if extra is not None:
        cell, k0, k1 = (np.concatenate([a, np.asarray(b, dtype=np.int64)]) for a, b in zip((cell, k0, k1), extra))
    return _intervals(cell, k0, k1, slabs, dyn.time_step_s, g.shape)


def prune_timed(path: np.ndarray, times: np.ndarray, tol: float = 1e-9) -> tuple[np.ndarray, np.ndarray]:
    """Drop repeated waypoints at one time, and interior points of a straight run flown without a stop (at one
    speed: the timing of the run is unchanged); a wait (two waypoints at one place) is kept."""
    kp, kt = [path[0]], [times[0]]
    for p, t in zip(path[1:], times[1:]):
        b = p - kp[-1]
        if np.linalg.norm(b) <= tol and t - kt[-1] <= tol:
            continue
        if len(kp) >= 2 and np.linalg.norm(b) > tol:
            a = kp[-1] - kp[-2]
            if np.linalg.norm(a) > tol and a @ b > 0 and \
                    np.linalg.norm(np.cross(a, b)) <= tol * np.linalg.norm(a) * np.linalg.norm(b):
                kp[-1], kt[-1] = p, t
                continue
        kp.append(p)
        kt.append(t)
    return np.array(kp), np.array(kt)


@njit(cache=True)
def sipp_kernel(free, dist, obs, cstart, cindex, origin, radius, nx, ny, nz, res, offsets, istart, ilo, ihi, icell,
                start, goal, lead, tail, speed, stay, best, parent, depart, closed, hpos, heap, hf, hh):
    """SIPP-A* over the padded grid (see the module docstring): a node is a safe interval (an index into
    ``ilo``/``ihi``, its cell ``icell``), node ``len(ilo)`` the arrival at the goal point.

    ``start`` is the start cell's first interval, reached at ``lead``; ``goal`` the goal's padded cell (with
    ``stay``, reached only in an interval that lasts for ever: the UAV hovers there after it).  The
    moves and their static checks are A*'s (:func:`planner.search.astar_kernel`).  Returns (arrival time or
    inf, expanded node count); ``parent`` and ``depart`` (the time each node's move left its parent) hold the
    tree.
    """
    sy, sz = (ny + 2) * (nz + 2), nz + 2
    delta = np.empty(26, dtype=np.int64)
    cost = np.empty(26)
    for m in range(26):
        delta[m] = offsets[m, 0] * sy + offsets[m, 1] * sz + offsets[m, 2]
        cost[m] = res * math.sqrt(offsets[m, 0] ** 2 + offsets[m, 1] ** 2 + offsets[m, 2] ** 2)
    done = len(ilo)
    gi, gj, gk = goal // sy, (goal // sz) % (ny + 2), goal % sz
    c = icell[start]
    h0 = res * math.sqrt((c // sy - gi) ** 2 + ((c // sz) % (ny + 2) - gj) ** 2 + (c % sz - gk) ** 2) / speed + tail
    best[start] = lead
    size = heap_push_or_decrease(heap, hf, hh, hpos, 0, start, lead + h0, h0)
    expanded = 0
    while size > 0:
        st, size = heap_pop(heap, hf, hh, hpos, size)
        if st == done:
            return best[done], expanded
        closed[st] = 1
        expanded += 1
        c, at, hi = icell[st], best[st], ihi[st]
        if c == goal and at + tail <= hi + EPS and at + tail < best[done] and (stay == 0 or hi == np.inf):
            best[done], parent[done], depart[done] = at + tail, st, at
            size = heap_push_or_decrease(heap, hf, hh, hpos, size, done, at + tail, 0.0)
        ci, cj, ck = c // sy, (c // sz) % (ny + 2), c % sz
        for m in range(26):
            nb = c + delta[m]
            if free[nb] == 0:
                continue
            tau = cost[m] / speed
            checked = 0  # the static check, made once a move can matter
            for j in range(istart[nb], istart[nb + 1]):
                if ilo[j] + tau > hi + EPS:
                    break
                if closed[j] == 1:
                    continue
                dep = max(at, ilo[j])
                arr = dep + tau
                if arr > min(hi, ihi[j]) + EPS or arr >= best[j]:
                    continue
                if checked == 0:
                    checked = 1
                    if dist[c] + dist[nb] - cost[m] < 2.0 * radius and not _move_clear(
                            obs, cstart, cindex, origin, res, ny, nz, ci, cj, ck, offsets[m], dist[c], dist[nb],
                            cost[m], radius):
                        checked = 2
                if checked == 2:
                    break
                best[j], parent[j], depart[j] = arr, st, dep
                di, dj, dk = ci + offsets[m, 0] - gi, cj + offsets[m, 1] - gj, ck + offsets[m, 2] - gk
                hv = res * math.sqrt(di * di + dj * dj + dk * dk) / speed + tail
                size = heap_push_or_decrease(heap, hf, hh, hpos, size, j, arr + hv, hv)
    return np.inf, expanded


def _centre(g, p: int) -> np.ndarray:
    ny, nz = g.shape[1], g.shape[2]
    idx = np.array([p // ((ny + 2) * (nz + 2)), (p // (nz + 2)) % (ny + 2), p % (nz + 2)], dtype=float)
    return g.origin + (idx - 0.5) * g.resolution


def _path_back(g, si: SafeIntervals, parent, depart, best, start, goal, lead: float, prune: bool = True):
    """The timed waypoints of the tree's branch to the goal: start, the cells' centres (twice where it waits), goal."""
    nodes = chain(parent, len(si.lo))
    path, times = [np.asarray(start, float), _centre(g, si.cell[nodes[0]])], [0.0, lead]
    for prev, node in zip(nodes, nodes[1:]):
        if depart[node] > best[prev] + EPS:
            path.append(_centre(g, si.cell[prev]))
            times.append(depart[node])
        path.append(_centre(g, si.cell[node]))
        times.append(best[node])
    path.append(np.asarray(goal, float))
    times.append(best[len(si.lo)])
    return prune_timed(np.array(path), np.array(times)) if prune else (np.array(path), np.array(times))


def search(g, start, goal, dyn: Dynamics, si: SafeIntervals, stay: bool = False) -> dict:
    """Run :func:`sipp_kernel`: a dict of the tree (``parent``, ``depart``, ``best``), ``arrival`` (inf: none),
    ``expanded``, ``lead`` and ``reason`` (why there is no path, or "")."""
    nx, ny, nz = g.shape
    v = dyn.speed_mps
    pad = [int(np.ravel_multi_index(np.add(g.cell_of(p), 1), (nx + 2, ny + 2, nz + 2))) for p in (start, goal)]
    lead = float(np.linalg.norm(np.asarray(start, float) - _centre(g, pad[0]))) / v
    tail = float(np.linalg.norm(np.asarray(goal, float) - _centre(g, pad[1]))) / v
    first = si.start[pad[0]]
    if si.start[pad[0] + 1] == first or si.lo[first] > 0.0 or si.hi[first] < lead - EPS:
        return {"arrival": np.inf, "expanded": 0, "reason": "a moving obstacle is at the start at t = 0"}
    n = len(si.lo) + 1
    best, parent, depart = np.full(n, np.inf), np.full(n, -1, dtype=np.int64), np.zeros(n)
    closed, hpos = np.zeros(n, dtype=np.uint8), np.full(n, -1, dtype=np.int64)
    heap, hf, hh = np.empty(n, dtype=np.int64), np.empty(n), np.empty(n)
    cstart, cindex = g.near_obstacles()
    arrival, expanded = sipp_kernel(g.padded_free().ravel(), g.padded_distance().ravel(),
                                    planning_obstacles(g.workshop), cstart, cindex, g.origin, g.workshop.uav_radius,
                                    nx, ny, nz, g.resolution, OFFSETS, si.start, si.lo, si.hi, si.cell, int(first),
                                    pad[1], lead, tail, v, int(stay), best, parent, depart, closed, hpos, heap, hf,
                                    hh)
    return {"arrival": float(arrival), "expanded": int(expanded), "parent": parent, "depart": depart, "best": best,
            "lead": lead, "reason": "" if np.isfinite(arrival) else "no safe timed path"}


def chain(parent: np.ndarray, done: int) -> list[int]:
    """The intervals (nodes) of the tree's branch to the goal node ``done``, from the start's."""
    out, node = [], parent[done]
    while node >= 0:
        out.append(int(node))
        node = parent[node]
    return out[::-1]


def sipp(g, start, goal, dyn: Dynamics, si: SafeIntervals, prune: bool = True):
    """SIPP-A* on grid ``g`` against the safe intervals ``si`` (:func:`safe_intervals`; see the module docstring);
    without ``prune``, every cell's centre on the path is a waypoint.

    Returns
    -------
    tuple
        ``(path (N x 3), times (N), status, expanded nodes, reason)``; status ``ok`` or ``no_path``.
    """
    tree = search(g, start, goal, dyn, si)
    if not np.isfinite(tree["arrival"]):
        return np.array([start]), np.array([0.0]), "no_path", tree["expanded"], tree["reason"]
    path, times = _path_back(g, si, tree["parent"], tree["depart"], tree["best"], start, goal, tree["lead"], prune)
    return path, times, "ok", tree["expanded"], ""
