"""Compiled inner loops (numba) shared by the grid planners, and the A* kernel.

All kernels take plain arrays: ``free`` is the flattened uint8 free-cell mask
of a :class:`planner.voxelgrid.Grid` (C order, index ``(i * ny + j) * nz + k``).
The open list is an indexed binary heap keyed by ``(f, h)``: ties on ``f`` go to
the node nearer the goal.  A node, once moved to the closed list, is never
reopened (paper section 4.2, step 3).
"""
from __future__ import annotations

import math

import numpy as np
from numba import njit

from .segments import _move_clear, cell_index, clear_along

# The 26 neighbour offsets of a cell.
OFFSETS = np.array([(di, dj, dk) for di in (-1, 0, 1) for dj in (-1, 0, 1) for dk in (-1, 0, 1)
                    if (di, dj, dk) != (0, 0, 0)], dtype=np.int64)
DIRECTIONS = OFFSETS / np.linalg.norm(OFFSETS, axis=1)[:, None]


class GridSearch:
    """A search's arrays for one grid, kept between searches so that a plan touches only the cells it visits.

    ``g`` is the open cost of every cell: ``inf`` for a free cell not yet reached, ``-inf`` for a
    blocked one and for a closed one, so that one read (``g[nb] <= new cost``) refuses a neighbour that is
    blocked, closed or not improved.  A search records the cells it reaches in ``touched`` and puts them
    back before it returns.  With ``points``, also each node's point (``pos``) and, beside the cost, the
    cell's distance field and clear run (``field``, :func:`clear_runs`, filled by APFA*), so that the cell a
    step lands on costs one cache line: its cost, its point and the distance its repulsion and its segment
    check read.
    """

    def __init__(self, free: np.ndarray, points: bool = False):
        free = np.ascontiguousarray(free, dtype=np.uint8).ravel()
        n = free.size
        self.free = free
        # np.full writes every page now (np.zeros would leave them to fault in during a timed search)
        if points:
            # one cache line a cell: cost, distance field and clear run, point, parent, heap position (APFA*'s
            # steps land on cells scattered a step apart, each a cold line per array otherwise)
            record = np.full((n, 8), -1, dtype=np.int64)
            values = record.view(np.float64)
            self.g, self.field, self.pos = values[:, 0], values[:, 1:3], values[:, 3:6]
            self.parent, self.hpos = record[:, 6], record[:, 7]
            self.g[:] = np.where(free != 0, np.inf, -np.inf)
        else:
            self.g = np.where(free != 0, np.inf, -np.inf)
            self.parent = np.full(n, -1, dtype=np.int64)
            self.hpos = np.full(n, -1, dtype=np.int64)
            self.field = np.full((0, 2), 0.0)
            self.pos = np.full((0, 3), 0.0)
        self.heap = np.full(n, 0, dtype=np.int64)
        self.hf = np.full(n, 0.0)
        self.hh = np.full(n, 0.0)
        self.touched = np.full(n + 1, 0, dtype=np.int64)

    def arrays(self):
        return self.free, self.g, self.parent, self.hpos, self.heap, self.hf, self.hh, self.touched


@njit(cache=True)
def _put_back(free, g, hpos, touched, nt):
    """Restore the cells a search reached (``touched[:nt]``): free and open, out of the heap."""
    for t in range(nt):
        c = touched[t]
        g[c] = np.inf if free[c] != 0 else -np.inf
        hpos[c] = -1


@njit(cache=True)
def heap_push_or_decrease(heap, hf, hh, hpos, size, node, fv, hv):
    """Insert ``node`` with key (fv, hv), or lower its key; returns the new size.

    The keys live in the heap arrays ``hf`` and ``hh`` beside the nodes, so that
    sifting reads contiguous memory.
    """
    i = hpos[node]
    if i < 0:
        i = size
        size += 1
    while i > 0:
        up = (i - 1) >> 1
        if fv < hf[up] or (fv == hf[up] and hv < hh[up]):
            heap[i], hf[i], hh[i] = heap[up], hf[up], hh[up]
            hpos[heap[i]] = i
            i = up
        else:
            break
    heap[i], hf[i], hh[i] = node, fv, hv
    hpos[node] = i
    return size


@njit(cache=True)
def heap_pop(heap, hf, hh, hpos, size):
    """Remove and return the node with the smallest key, and the new size."""
    top = heap[0]
    hpos[top] = -1
    size -= 1
    if size > 0:
        node, fv, hv = heap[size], hf[size], hh[size]
        i = 0
        while True:
            c = 2 * i + 1
            if c >= size:
                break
            if c + 1 < size and (hf[c + 1] < hf[c] or (hf[c + 1] == hf[c] and hh[c + 1] < hh[c])):
                c += 1
            if hf[c] < fv or (hf[c] == fv and hh[c] < hv):
                heap[i], hf[i], hh[i] = heap[c], hf[c], hh[c]
                hpos[heap[i]] = i
                i = c
            else:
                break
        heap[i], hf[i], hh[i] = node, fv, hv
        hpos[node] = i
    return top, size


@njit(cache=True)
def astar_kernel(dist, obs, cstart, cindex, origin, radius, nx, ny, nz, res, start, goal, offsets,
                 free, g, parent, hpos, heap, hf, hh, touched):
    """A* over the 26-connected grid with the Euclidean heuristic.

    The grid is padded (a blocked border one cell wide, shape (nx + 2, ny + 2, nz + 2)
    flattened), so neighbours need no bounds checks; ``start`` and ``goal`` are padded
    flat indices; ``free``, ``g`` ... are a :class:`GridSearch`'s arrays.  Returns (path
    cost in metres or inf, expanded node count); ``parent`` holds the search tree.
    """
    sy, sz = (ny + 2) * (nz + 2), nz + 2
    delta = np.empty(26, dtype=np.int64)
    cost = np.empty(26)
    for m in range(26):
        delta[m] = offsets[m, 0] * sy + offsets[m, 1] * sz + offsets[m, 2]
        cost[m] = res * math.sqrt(offsets[m, 0] ** 2 + offsets[m, 1] ** 2 + offsets[m, 2] ** 2)
    gi, gj, gk = goal // sy, (goal // sz) % (ny + 2), goal % sz
    g[start] = 0.0
    parent[start] = -1
    touched[0] = start
    nt = 1
    si, sj, sk = start // sy, (start // sz) % (ny + 2), start % sz
    h0 = res * math.sqrt((si - gi) ** 2 + (sj - gj) ** 2 + (sk - gk) ** 2)
    size = heap_push_or_decrease(heap, hf, hh, hpos, 0, start, h0, h0)
    expanded = 0
    found = np.inf
    while size > 0:
        c, size = heap_pop(heap, hf, hh, hpos, size)
        if c == goal:
            found = g[goal]
            break
        gc = g[c]
        g[c] = -np.inf  # closed: never reopened (paper section 4.2, step 3)
        expanded += 1
        ci, cj, ck = c // sy, (c // sz) % (ny + 2), c % sz
        for m in range(26):
            nb = c + delta[m]
            ng = gc + cost[m]
            gn = g[nb]
            if ng >= gn:
                continue  # blocked, closed or no better: whether the move is clear cannot matter
            if dist[c] + dist[nb] - cost[m] < 2.0 * radius:
                # the centres' Lipschitz bound (see segment_clear) does not clear the move: refine it
                # with exact distances inside it (see _move_clear), which leaves a margin of an eighth of a move
                if not _move_clear(obs, cstart, cindex, origin, res, ny, nz, ci, cj, ck, offsets[m],
                                   dist[c], dist[nb], cost[m], radius):
                    continue
            if gn == np.inf:
                touched[nt] = nb
                nt += 1
            g[nb] = ng
            parent[nb] = c
            di = ci + offsets[m, 0] - gi
            dj = cj + offsets[m, 1] - gj
            dk = ck + offsets[m, 2] - gk
            hv = res * math.sqrt(di * di + dj * dj + dk * dk)
            size = heap_push_or_decrease(heap, hf, hh, hpos, size, nb, ng + hv, hv)
    _put_back(free, g, hpos, touched, nt)
    return found, expanded


@njit(cache=True, inline="always")
def _attracted(hq, att_gain, d0):
    """Cost of a straight run of length ``hq`` to the goal under the attractive term (its heuristic).

    Each unit of length costs ``1 + att_gain * min(r / d0, 1)`` at distance ``r``
    from the goal; integrated from the goal out to ``hq``.
    """
    if hq <= d0:
        return hq + att_gain * hq * hq / (2.0 * d0)
    return hq + att_gain * (hq - 0.5 * d0)


@njit(cache=True)
def apfa_kernel(field, obs, cstart, cindex, radius, nx, ny, nz, origin, res, zmin, zmax, density, start, goal,
                directions, k_att, k_rep, step, rho0, w1, w2, vss_min, vss_max, density_ref, k_ref,
                free, G, parent, hpos, heap, hf, hh, touched, pos):
    """APFA*: A* with a variable step and a potential-enhanced cost (see planner.apfa).

    ``field`` is :func:`clear_runs` of the distance field (the segment checks skip the points it proves clear),
    a :class:`GridSearch`'s ``field`` beside its costs.  ``free`` ... ``pos`` are that search's arrays (with
    points).  Returns (the goal's parent node or -1, expanded count); ``pos`` and ``parent`` hold the tree.
    A node's distance to the goal is computed again from its point when it is expanded (the same
    arithmetic as when it was reached, so the same value).
    """
    rep_gain = k_rep / k_ref
    att_gain = k_att / k_ref
    d0 = max(math.sqrt((start[0] - goal[0]) ** 2 + (start[1] - goal[1]) ** 2 + (start[2] - goal[2]) ** 2), res)
    s0 = cell_index(start[0], start[1], start[2], origin, res, nx, ny, nz)
    G[s0] = 0.0
    parent[s0] = -1
    touched[0] = s0
    nt = 1
    pos[s0, 0], pos[s0, 1], pos[s0, 2] = start[0], start[1], start[2]
    h0 = math.sqrt((start[0] - goal[0]) ** 2 + (start[1] - goal[1]) ** 2 + (start[2] - goal[2]) ** 2)
    size = heap_push_or_decrease(heap, hf, hh, hpos, 0, s0, w2 * _attracted(h0, att_gain, d0), h0)
    q = np.empty(3)
    expanded = 0
    found = -1
    while size > 0:
        c, size = heap_pop(heap, hf, hh, hpos, size)
        gc = G[c]
        G[c] = -np.inf  # closed
        expanded += 1
        p = pos[c]
        scale = vss_max - (vss_max - vss_min) * min(density[c] / density_ref, 1.0)
        s = max(step * scale, res)
        hc = math.sqrt((p[0] - goal[0]) ** 2 + (p[1] - goal[1]) ** 2 + (p[2] - goal[2]) ** 2)
        if hc <= s and clear_along(p, goal, field, obs, cstart, cindex, origin, res, nx, ny, nz, zmin, zmax, radius):
            found = c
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
            gq = G[cq]
            if cq == c or gq == -np.inf:
                continue  # the node itself, or closed
            rho = max(field[cq, 0], 1e-3)
            rep = 0.0
            if rho < rho0:
                rep = rep_gain * (1.0 - rho / rho0) ** 2
            hq = math.sqrt((q[0] - goal[0]) ** 2 + (q[1] - goal[1]) ** 2 + (q[2] - goal[2]) ** 2)
            nG = gc + length * (1.0 + att_gain * min(hq / d0, 1.0) + rep)
            if nG < gq:
                if gq == np.inf:
                    touched[nt] = cq
                    nt += 1
                G[cq] = nG
                pos[cq, 0], pos[cq, 1], pos[cq, 2] = q[0], q[1], q[2]
                parent[cq] = c
                size = heap_push_or_decrease(heap, hf, hh, hpos, size, cq,
                                             w1 * nG + w2 * _attracted(hq, att_gain, d0), hq)
    _put_back(free, G, hpos, touched, nt)
    return found, expanded


@njit(cache=True)
def tree_path(parent, pos, last, start, goal):
    """The points from ``start`` through the tree's nodes back from ``last`` (``parent``, ``pos``) to ``goal``;
    the root's point is replaced by ``start`` itself."""
    n = 1
    c = last
    while parent[c] >= 0:
        c = parent[c]
        n += 1
    out = np.empty((n + 1, 3))
    c = last
    for i in range(n - 1, -1, -1):
        out[i] = pos[c]
        c = parent[c]
    out[0] = start
    out[n] = goal
    return out
