"""SIPP-APFA*: APFA* (:mod:`planner.apfa`) over safe intervals (issue 40).

The search is APFA*'s: the same variable step (scaled by the density of occupied cells, halved while the static
check refuses it), the same static clearance checks along every step, the same cost and heuristic, and, as in
APFA*, at most one node per cell, the best found; only a node is now a cell *and one of its safe intervals*
(:mod:`planner.sipp`), holding a point, the time the UAV reaches it and the time it left its parent.

**A step in time.**  A step from p to q is flown straight at ``speed_mps``; it crosses a run of cells, each
for the time the UAV's centre is inside its closed cube (the step cut at the cells' faces).  The UAV may hover
at p first.  The step enters a safe interval of q's cell at the earliest departure for which every cell it
crosses is safe for the whole time the centre is in it, p's cell from the arrival at p on (the hover); found by
pushing the departure to the next interval's start of the first cell that is not safe, until all are (any
departure before the pushed one fails for that cell).  A cell safe during a time span keeps the UAV radius
from every moving obstacle during it (:mod:`planner.sipp`), so a timed path built of such steps keeps it at
every moment.  The goal is connected, as in APFA*, once it is within a step and in line of sight, and now also
reachable in time from the node (nothing is asked of the goal's cell after the arrival).

**The potential in time.**  The repulsive term of a step (APFA*'s ``U_rep`` of the distance from the end's
cell centre to the nearest obstacle) takes the nearer of the static obstacles and the moving obstacles *at the
time of arrival there* (:func:`planner.dynamic_kernels.moving_distance`).  A hover costs what the length flown in
its time would (``speed_mps`` x the wait, in metres, at APFA*'s unit weight), so that of two arrivals in one
interval the search keeps the cheaper, as it keeps the cheaper of two points in a cell.  With no moving
obstacles every cell has one interval, [0, inf), no step waits and no term changes: the search makes
APFA*'s moves in APFA*'s order, and its path is APFA*'s exactly.
"""
from __future__ import annotations

import math

import numpy as np
from numba import njit

from .apfa import GAIN_REF, _grid_args
from .dynamic import Dynamics
from .dynamic_kernels import moving_arrays, moving_distance
from .search import DIRECTIONS, _attracted, _put_back, heap_pop, heap_push_or_decrease
from .segments import cell_index, clear_along
from .sipp import EPS, SafeIntervals


@njit(cache=True)
def _padded(c, ny, nz):
    """The padded flat index of unpadded cell ``c``."""
    i, j, k = c // (ny * nz), (c // nz) % ny, c % nz
    return ((i + 1) * (ny + 2) + j + 1) * (nz + 2) + k + 1


@njit(cache=True)
def crossings(p, q, origin, res, nx, ny, nz, speed, cells, ta, tb, cuts):
    """The cells a straight flight p -> q at ``speed`` crosses, in order, with the time (from the departure)
    the centre enters and leaves each closed cube: into ``cells`` (padded indices), ``ta``, ``tb``; returns
    their count (``cuts``: a buffer one longer than ``cells``).  The first is p's cell (from 0), the last q's
    (until the arrival); a piece of no length is dropped (its instant is in both neighbours' closed windows)."""
    dx, dy, dz = q[0] - p[0], q[1] - p[1], q[2] - p[2]
    length = math.sqrt(dx * dx + dy * dy + dz * dz)
    n = 0
    if length > 0.0:
        for axis in range(3):
            d = (dx, dy, dz)[axis] / length
            if abs(d) < 1e-15:
                continue
            a = p[axis] - origin[axis]
            m = math.floor(a / res) + (1 if d > 0 else 0)
            if d < 0 and m * res >= a:
                m -= 1
            while n < cuts.shape[0] - 2:
                u = (m * res - a) / d
                if u >= length:
                    break
                if u > 0.0:
                    cuts[n] = u
                    n += 1
                m += 1 if d > 0 else -1
    cuts[:n].sort()
    cuts[n] = length
    cells[0] = _padded(cell_index(p[0], p[1], p[2], origin, res, nx, ny, nz), ny, nz)
    ta[0], tb[0] = 0.0, 0.0
    count = 1
    prev = 0.0
    for i in range(n + 1):
        u = cuts[i]
        if u - prev <= 1e-12:
            continue
        s = 0.5 * (prev + u) / length
        c = _padded(cell_index(p[0] + s * dx, p[1] + s * dy, p[2] + s * dz, origin, res, nx, ny, nz), ny, nz)
        if c == cells[count - 1]:
            tb[count - 1] = u / speed
        else:
            cells[count], ta[count], tb[count] = c, prev / speed, u / speed
            count += 1
        prev = u
    c = _padded(cell_index(q[0], q[1], q[2], origin, res, nx, ny, nz), ny, nz)
    if c != cells[count - 1]:
        cells[count], ta[count], tb[count] = c, length / speed, length / speed
        count += 1
    else:
        tb[count - 1] = length / speed
    return count


@njit(cache=True)
def earliest_departure(dep, hold, cells, ta, tb, count, istart, ilo, ihi, last):
    """The earliest departure from ``dep`` on for which every crossed cell (:func:`crossings`) is safe during
    its window, the first one's safe until ``hold`` (the end of the interval the UAV hovers in) and the last
    one's window in interval ``last`` (-1: any); -1.0 when there is none."""
    for _ in range(100_000):
        if dep + tb[0] > hold + EPS:
            return -1.0
        moved = False
        for w in range(1, count):
            t0, t1 = dep + ta[w], dep + tb[w]
            if w == count - 1 and last >= 0:
                if t1 > ihi[last] + EPS:
                    return -1.0
                if t0 < ilo[last] - EPS:
                    dep, moved = ilo[last] - ta[w], True
                    break
                continue
            p = cells[w]
            k = istart[p]
            while k < istart[p + 1] and ihi[k] < t1 - EPS:
                k += 1
            if k == istart[p + 1]:
                return -1.0
            if ilo[k] > t0 + EPS:
                dep, moved = ilo[k] - ta[w], True
                break
        if not moved:
            return dep
    return -1.0


@njit(cache=True)
def sipp_apfa_kernel(field, obs, cstart, cindex, radius, nx, ny, nz, origin, res, zmin, zmax, density, start, goal,
                     directions, k_att, k_rep, step, rho0, w1, w2, vss_min, vss_max, density_ref, k_ref,
                     istart, ilo, ihi, first, speed, geom, reach_lo, reach_hi, rows, rstart, mode,
                     G, parent, hpos, heap, hf, hh, touched, h, pos, arrive, depart, free):
    """APFA*'s kernel (:func:`planner.search.apfa_kernel`) over safe intervals (see the module docstring).

    A node is an interval (an index into ``ilo``/``ihi``, over the padded grid); ``first`` is the start cell's
    interval that holds t = 0.  ``G`` ... ``depart`` are the search's arrays, one entry a node (``free``: all
    ones, for :func:`planner.search._put_back`).  Returns (the goal's parent node or -1, the departure from it
    to the goal, expanded count).
    """
    rep_gain = k_rep / k_ref
    att_gain = k_att / k_ref
    d0 = max(math.sqrt((start[0] - goal[0]) ** 2 + (start[1] - goal[1]) ** 2 + (start[2] - goal[2]) ** 2), res)
    longest = max(step * max(vss_max, vss_min), res) + 3.0 * res
    size_buf = 3 * (int(longest / res) + 3) + 4
    cells = np.empty(size_buf, dtype=np.int64)
    ta, tb, cuts = np.empty(size_buf), np.empty(size_buf), np.empty(size_buf + 1)
    s0 = first
    G[s0] = 0.0
    parent[s0] = -1
    touched[0] = s0
    nt = 1
    pos[s0, 0], pos[s0, 1], pos[s0, 2] = start[0], start[1], start[2]
    arrive[s0], depart[s0] = 0.0, 0.0
    h[s0] = math.sqrt((start[0] - goal[0]) ** 2 + (start[1] - goal[1]) ** 2 + (start[2] - goal[2]) ** 2)
    size = heap_push_or_decrease(heap, hf, hh, hpos, 0, s0, w2 * _attracted(h[s0], att_gain, d0), h[s0])
    q = np.empty(3)
    expanded = 0
    found, leave = -1, 0.0
    while size > 0:
        st, size = heap_pop(heap, hf, hh, hpos, size)
        gc = G[st]
        G[st] = -np.inf  # closed
        expanded += 1
        p = pos[st]
        at, hold = arrive[st], ihi[st]
        c = cell_index(p[0], p[1], p[2], origin, res, nx, ny, nz)
        scale = vss_max - (vss_max - vss_min) * min(density[c] / density_ref, 1.0)
        s = max(step * scale, res)
        if h[st] <= s and clear_along(p, goal, field, obs, cstart, cindex, origin, res, nx, ny, nz, zmin, zmax,
                                      radius):
            count = crossings(p, goal, origin, res, nx, ny, nz, speed, cells, ta, tb, cuts)
            dep = earliest_departure(at, hold, cells, ta, tb, count, istart, ilo, ihi, -1)
            if dep >= 0.0:
                found, leave = st, dep
                break
        for m in range(26):
            length = s
            ok = False
            while length >= res - 1e-12:
                q[0] = p[0] + length * directions[m, 0]
                q[1] = p[1] + length * directions[m, 1]
                q[2] = p[2] + length * directions[m, 2]
                if clear_along(p, q, field, obs, cstart, cindex, origin, res, nx, ny, nz, zmin, zmax, radius):
                    ok = True
                    break
                length *= 0.5
            if not ok:
                continue
            cq = cell_index(q[0], q[1], q[2], origin, res, nx, ny, nz)
            if cq == c:
                continue  # the node itself
            pq = _padded(cq, ny, nz)
            hq = math.sqrt((q[0] - goal[0]) ** 2 + (q[1] - goal[1]) ** 2 + (q[2] - goal[2]) ** 2)
            count = 0
            for j in range(istart[pq], istart[pq + 1]):
                gq = G[j]
                if gq == -np.inf:
                    continue  # closed
                if count == 0:
                    count = crossings(p, q, origin, res, nx, ny, nz, speed, cells, ta, tb, cuts)
                if ilo[j] - ta[count - 1] > hold - tb[0] + EPS:
                    break  # this interval and the later ones open after the UAV must have left
                dep = earliest_departure(max(at, ilo[j] - ta[count - 1]), hold, cells, ta, tb, count, istart,
                                         ilo, ihi, j)
                if dep < 0.0:
                    continue
                arr = dep + tb[count - 1]
                rho = field[cq, 0]
                if geom.shape[0] > 0:
                    cx = origin[0] + (cq // (ny * nz) + 0.5) * res
                    cy = origin[1] + ((cq // nz) % ny + 0.5) * res
                    cz = origin[2] + (cq % nz + 0.5) * res
                    rho = min(rho, moving_distance(geom, reach_lo, reach_hi, rows, rstart, mode, cx, cy, cz, arr,
                                                   max(rho0, 1e-3)))
                rho = max(rho, 1e-3)
                rep = 0.0
                if rho < rho0:
                    rep = rep_gain * (1.0 - rho / rho0) ** 2
                nG = gc + length * (1.0 + att_gain * min(hq / d0, 1.0) + rep)
                if dep > at:
                    nG += speed * (dep - at)
                if nG < gq:
                    if gq == np.inf:
                        touched[nt] = j
                        nt += 1
                    G[j] = nG
                    pos[j, 0], pos[j, 1], pos[j, 2] = q[0], q[1], q[2]
                    parent[j] = st
                    h[j] = hq
                    arrive[j], depart[j] = arr, dep
                    size = heap_push_or_decrease(heap, hf, hh, hpos, size, j,
                                                 w1 * nG + w2 * _attracted(hq, att_gain, d0), hq)
    _put_back(free, G, hpos, touched, nt)
    return found, leave, expanded


class _Work:
    """The search arrays of one set of safe intervals, kept between plans (a plan resets what it touched)."""

    def __init__(self, n: int):
        record = np.full((n, 8), -1, dtype=np.int64)  # one cache line a node, as APFA*'s
        values = record.view(np.float64)
        values[:, 0] = np.inf
        self.G, self.h, self.pos = values[:, 0], values[:, 1], values[:, 2:5]
        self.parent, self.hpos = record[:, 5], record[:, 6]
        self.arrive, self.depart = np.zeros(n), np.zeros(n)
        self.heap, self.hf, self.hh = np.zeros(n, dtype=np.int64), np.zeros(n), np.zeros(n)
        self.touched = np.zeros(n + 1, dtype=np.int64)
        self.free = np.ones(n, dtype=np.uint8)


def _timed_branch(work: _Work, last: int, leave: float, start, goal, speed: float):
    """The timed waypoints back from node ``last``: start, each node's point (twice where the UAV hovers), goal."""
    chain = [last]
    while work.parent[chain[-1]] >= 0:
        chain.append(int(work.parent[chain[-1]]))
    chain.reverse()
    path, times = [np.asarray(start, float)], [0.0]
    for prev, node in zip(chain, chain[1:]):
        if work.depart[node] > work.arrive[prev] + EPS:
            path.append(path[-1])
            times.append(float(work.depart[node]))
        path.append(work.pos[node].copy())
        times.append(float(work.arrive[node]))
    if leave > times[-1] + EPS:
        path.append(path[-1])
        times.append(leave)
    goal = np.asarray(goal, float)
    path.append(goal)
    times.append(leave + float(np.linalg.norm(goal - path[-2])) / speed)
    return np.array(path), np.array(times)


def workspace(g, si: SafeIntervals) -> _Work:
    """The search arrays for the safe intervals ``si`` of grid ``g``, built on first use and kept with the grid."""
    # one slot: receding-horizon replanning makes new intervals at every replan, and a slot a set of
    # intervals would keep every one of them alive with the grid (hundreds of MB a flight)
    cached = g._cache.get("sipp-apfa work")
    if cached is None or cached[0] is not si:
        g._cache["sipp-apfa work"] = cached = (si, _Work(len(si.lo)))
    return cached[1]


def sipp_apfa(g, start, goal, params, dyn: Dynamics, si: SafeIntervals):
    """Plan with SIPP-APFA* on grid ``g`` against the safe intervals ``si`` (see the module docstring).

    Returns
    -------
    tuple
        ``(path (N x 3), times (N), status, expanded nodes, reason)``; status ``ok`` or ``no_path``.
    """
    start, goal = np.asarray(start, float), np.asarray(goal, float)
    ny, nz = g.shape[1], g.shape[2]
    c = np.floor((start - g.origin) / g.resolution).astype(int)
    cell = ((c[0] + 1) * (ny + 2) + c[1] + 1) * (nz + 2) + c[2] + 1
    first = int(si.start[cell])
    if si.start[cell + 1] == first or si.lo[first] > 0.0:
        return np.array([start]), np.array([0.0]), "no_path", 0, "a moving obstacle is at the start at t = 0"
    work = workspace(g, si)
    cached = g._cache.get("moving arrays")  # one slot, as the workspace's
    if cached is None or not (cached[0] is dyn or cached[0] == dyn):
        g._cache["moving arrays"] = cached = (dyn, moving_arrays(dyn))
    arrays = cached[1]
    last, leave, expanded = sipp_apfa_kernel(
        *_grid_args(g), g.density(params["sense_radius"]).ravel(), start, goal, DIRECTIONS,
        params["k_att"], params["k_rep"], params["step"], params["rho0"], params["w1"], params["w2"],
        params["vss_min"], params["vss_max"], params["density_ref"], GAIN_REF, si.start, si.lo, si.hi, first,
        dyn.speed_mps, *arrays, work.G, work.parent, work.hpos, work.heap, work.hf, work.hh, work.touched, work.h,
        work.pos, work.arrive, work.depart, work.free)
    if last < 0:
        return np.array([start]), np.array([0.0]), "no_path", int(expanded), "no safe timed path"
    path, times = _timed_branch(work, int(last), float(leave), start, goal, dyn.speed_mps)
    return path, times, "ok", int(expanded), ""
