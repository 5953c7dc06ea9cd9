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
from scipy import ndimage

from .sampling import _distance, exact_distance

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
def cell_index(x, y, z, origin, res, nx, ny, nz):
    """Flat index of the cell holding (x, y, z), or -1 outside the grid."""
    i = int(math.floor((x - origin[0]) / res))
    j = int(math.floor((y - origin[1]) / res))
    k = int(math.floor((z - origin[2]) / res))
    if i < 0 or j < 0 or k < 0 or i >= nx or j >= ny or k >= nz:
        return -1
    return (i * ny + j) * nz + k


@njit(cache=True)
def centre_bound(x, y, z, c, dist, origin, res, ny, nz):
    """A lower bound of the distance from (x, y, z), in cell ``c``, to the obstacles: the cell centre's exact
    distance less the offset from the centre (distance is 1-Lipschitz)."""
    ci = c // (ny * nz)
    cj = (c // nz) % ny
    ck = c % nz
    ox = x - (origin[0] + (ci + 0.5) * res)
    oy = y - (origin[1] + (cj + 0.5) * res)
    oz = z - (origin[2] + (ck + 0.5) * res)
    return dist[c] - math.sqrt(ox * ox + oy * oy + oz * oz)


@njit(cache=True)
def near_distance(obs, cstart, cindex, c, x, y, z, off):
    """Exact distance of (x, y, z), a point of cell ``c`` at ``off`` from its centre, to the obstacles:
    among the cell's candidates (see :func:`planner.sampling.near_obstacles`), or all obstacles for a
    cell that has none.

    The candidates come nearest to the centre first, with that distance: none can be nearer the point
    than it less ``off``, so the scan stops at the first whose bound reaches the best distance so far.
    """
    a, b = cstart[c], cstart[c + 1]
    if a == b:
        return exact_distance(obs, x, y, z)
    best = np.inf
    for k in range(a, b):
        if cindex[k, 1] - off >= best:
            break
        r = int(cindex[k, 0])
        if abs(obs[r, 19] * x + obs[r, 20] * y + obs[r, 21] * z - obs[r, 22]) >= best:
            continue  # a triangle is no nearer than its plane (0 for the other obstacles)
        d = _distance(obs, r, x, y, z)
        if d < best:
            best = d
    return best


@njit(cache=True)
def segment_clear(p, q, dist, obs, cstart, cindex, origin, res, nx, ny, nz, zmin, zmax, radius):
    """True when the whole segment p-q keeps at least ``radius`` from every obstacle and stays in the band.

    The segment is split into ``n = ceil(length / res)`` equal pieces of length
    ``delta``.  Distance to the obstacles is 1-Lipschitz, so on a piece whose ends
    lie at distances ``d_a`` and ``d_b`` every point is at least
    ``(d_a + d_b - delta) / 2`` away: the segment is clear when that bound
    reaches ``radius`` on every piece.  An end's distance is the cell centre's
    exact distance less the offset from the centre (a lower bound) when that
    already clears ``radius + res`` by itself, else the exact distance to the
    obstacles.  So a clear segment is safe, and one refused comes within half a
    cell (``delta / 2 <= res / 2``) of the radius somewhere.  The band and the
    bounds are convex: both end points in them put the segment in them.  The
    exact distance is taken among the point's cell's candidate obstacles
    (``cstart``, ``cindex``: :meth:`planner.voxelgrid.Grid.near_obstacles`).
    """
    field = dist.reshape((dist.shape[0], 1))  # no clear-run column: every point is visited
    return clear_along(p, q, field, obs, cstart, cindex, origin, res, nx, ny, nz, zmin, zmax, radius)


@njit(cache=True, inline="always")
def _point_bound(x, y, z, field, origin, res, nx, ny, nz):
    """The cell of (x, y, z) (-1 outside the grid) and its :func:`centre_bound`, with the same arithmetic."""
    i = int(math.floor((x - origin[0]) / res))
    j = int(math.floor((y - origin[1]) / res))
    k = int(math.floor((z - origin[2]) / res))
    if i < 0 or j < 0 or k < 0 or i >= nx or j >= ny or k >= nz:
        return -1, 0.0
    c = (i * ny + j) * nz + k
    ox = x - (origin[0] + (i + 0.5) * res)
    oy = y - (origin[1] + (j + 0.5) * res)
    oz = z - (origin[2] + (k + 0.5) * res)
    return c, field[c, 0] - math.sqrt(ox * ox + oy * oy + oz * oz)


@njit(cache=True)
def clear_along(p, q, field, obs, cstart, cindex, origin, res, nx, ny, nz, zmin, zmax, radius):
    """:func:`segment_clear`, with the same answer, skipping points that a clear run proves clear.

    ``field`` holds per cell the distance field and, in a second column, the cell's clear run (see
    :func:`clear_runs`; one cache line serves both); with one column every point is visited.  A point in a cell whose
    run is ``R`` has every point within ``R - 2 h`` of it (``h``: half a cell's diagonal) in a cell whose
    bound clears ``radius + res`` wherever it lies in the cell: those points would take the centre's
    bound, at least ``radius + res``, and every piece between two of them passes, so they are not
    computed; the last of them is, as the previous end of the next piece.  The segment's last point proves
    the points within its own run the same way (its run is read when a point short of it is to be
    computed): once the walk reaches them, every piece left passes and so does the last point.
    """
    if p[2] < zmin or p[2] > zmax or q[2] < zmin or q[2] > zmax:
        return False
    if cell_index(p[0], p[1], p[2], origin, res, nx, ny, nz) < 0:
        return False
    if cell_index(q[0], q[1], q[2], origin, res, nx, ny, nz) < 0:
        return False
    dx, dy, dz = q[0] - p[0], q[1] - p[1], q[2] - p[2]
    length = math.sqrt(dx * dx + dy * dy + dz * dz)
    n = max(1, int(math.ceil(length / res)))
    delta = length / n
    reach = 2.0 * (0.5 * math.sqrt(3.0) * res)
    skip = field.shape[1] > 1
    prev = 0.0
    t = 0
    checked = True  # whether the piece ending at point t is checked (not when its start was skipped)
    end = n + 1  # the points from ``end`` on are proven clear by the last point's run (once read)
    read = not skip
    while t <= n:
        if t >= end and (not checked or t - 1 >= end):
            return True  # the piece ending here and all after it lie among proven points
        s = 1.0 if t == n else t / n
        x, y, z = p[0] + s * dx, p[1] + s * dy, p[2] + s * dz
        c, d = _point_bound(x, y, z, field, origin, res, nx, ny, nz)
        if c < 0:
            return False
        if d < radius + res:
            d = near_distance(obs, cstart, cindex, c, x, y, z, field[c, 0] - d)
        if checked and t > 0 and prev + d - delta < 2.0 * radius:
            return False
        prev = d
        if t == n:
            break
        if t >= end:
            return True  # every piece after this proven point lies among proven points
        jump = int((field[c, 1] - reach) / delta) if skip and field[c, 1] > reach else 0
        if jump > 1:
            t = min(t + jump, n)  # the points between are proven clear
            checked = False
        else:
            t += 1
            checked = True
        if t < n and not read:  # the last point (s = 1, as computed below): its run, once
            read = True
            ce, _ = _point_bound(p[0] + dx, p[1] + dy, p[2] + dz, field, origin, res, nx, ny, nz)
            if ce >= 0 and field[ce, 1] > reach:
                end = n - int((field[ce, 1] - reach) / delta)
    return prev >= radius


def clear_runs(dist: np.ndarray, radius: float, res: float) -> np.ndarray:
    """The (cells, 2) field of :func:`clear_along`: per cell (C order) the distance field ``dist`` (3-D), and
    the distance from its centre to the nearest centre of a cell that does not clear ``radius + res`` for
    every point in it (``dist - 1.001 h``, ``h`` half a cell's diagonal) or to the nearest centre outside
    the grid (0 for such a cell)."""
    h = 0.5 * math.sqrt(3.0) * res
    clear = np.pad(dist - 1.001 * h >= radius + res, 1, constant_values=False)
    run = ndimage.distance_transform_edt(clear)[1:-1, 1:-1, 1:-1] * res * (1.0 - 1e-9)
    return np.ascontiguousarray(np.column_stack([dist.ravel(), run.ravel()]), dtype=float)


#: pieces a unit move is split into when the centres' bound does not clear it (margin: an eighth of a move)
MOVE_PIECES = 4


@njit(cache=True)
def _move_clear(obs, cstart, cindex, origin, res, ny, nz, ci, cj, ck, off, da, db, length, radius):
    """Exact check of one move from padded cell (ci, cj, ck) by ``off``: the Lipschitz bound on each of
    :data:`MOVE_PIECES` pieces, with exact distances at the interior points among the candidates (see
    :func:`planner.sampling.near_obstacles`) of the nearer end's cell: a point of the move's first half
    lies within half a cell's diagonal of the start's centre, one of its second half of the end's."""
    x0 = origin[0] + (ci - 0.5) * res
    y0 = origin[1] + (cj - 0.5) * res
    z0 = origin[2] + (ck - 0.5) * res
    u = ((ci - 1) * ny + (cj - 1)) * nz + (ck - 1)  # the unpadded start cell, and the end cell
    v = ((ci - 1 + off[0]) * ny + (cj - 1 + off[1])) * nz + (ck - 1 + off[2])
    piece = length / MOVE_PIECES
    prev = da
    for i in range(1, MOVE_PIECES + 1):
        if i == MOVE_PIECES:
            d = db
        else:
            f = i / MOVE_PIECES
            x, y, z = x0 + f * off[0] * res, y0 + f * off[1] * res, z0 + f * off[2] * res
            if 2 * i <= MOVE_PIECES:
                d = near_distance(obs, cstart, cindex, u, x, y, z, f * length)
            else:
                d = near_distance(obs, cstart, cindex, v, x, y, z, (1.0 - f) * length)
        if prev + d - piece < 2.0 * radius:
            return False
        prev = d
    return True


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
