"""Compiled kernels that build a grid's fields from the obstacle rows (:data:`planner.sampling.ROW`).

The exact distance from every cell centre within a band (:func:`nearest_in_band`, :func:`centre_distances`)
and its propagation to the rest (:func:`propagate_nearest`); each cell's candidate rows, the obstacles that
can be nearest to a point of it (:func:`near_obstacles`); the cells a triangle crosses
(:func:`crossed_cells`) and those inside a closed mesh (:func:`inside_cells`).  :mod:`planner.voxelgrid`
calls them; the distances themselves are :mod:`planner.sampling`'s.
"""
from __future__ import annotations

import math

import numpy as np
from numba import njit

from .sampling import _distance


def centre_distances(obs, origin, res, nx, ny, nz, cap):
    """Exact distance from every cell centre to the nearest obstacle (at most ``cap``), C order.

    Each obstacle touches only the cells within ``cap`` of its bounding box (:func:`nearest_in_band`).
    """
    return np.minimum(nearest_in_band(obs, origin, res, nx, ny, nz, cap)[0], cap)


@njit(cache=True)
def nearest_in_band(obs, origin, res, nx, ny, nz, band):
    """Exact distance from every cell centre within ``band`` of a row's bounding box to the nearest row,
    and that row (``inf`` and -1 elsewhere), C order."""
    out = np.full(nx * ny * nz, np.inf)
    arg = np.full(nx * ny * nz, -1, dtype=np.int64)
    for i in range(obs.shape[0]):
        a0, a1 = _cell_span(obs[i, 10], obs[i, 13], band, origin[0], res, nx)
        b0, b1 = _cell_span(obs[i, 11], obs[i, 14], band, origin[1], res, ny)
        c0, c1 = _cell_span(obs[i, 12], obs[i, 15], band, origin[2], res, nz)
        px, py, pz, off = _plane(obs, i)
        for a in range(a0, a1):
            x = origin[0] + (a + 0.5) * res
            for b in range(b0, b1):
                y = origin[1] + (b + 0.5) * res
                base = (a * ny + b) * nz
                for c in range(c0, c1):
                    z = origin[2] + (c + 0.5) * res
                    if abs(px * x + py * y + pz * z - off) >= out[base + c]:
                        continue
                    d = _distance(obs, i, x, y, z)
                    if d < out[base + c]:
                        out[base + c] = d
                        arg[base + c] = i
    return out, arg


#: the 13 neighbour offsets that precede a cell in C order
_HALF = np.array([(da, db, dc) for da in (-1, 0, 1) for db in (-1, 0, 1) for dc in (-1, 0, 1)
                  if (da, db, dc) < (0, 0, 0)], dtype=np.int64)


@njit(cache=True)
def propagate_nearest(obs, dist, arg, fixed, origin, res, nx, ny, nz, sweeps):
    """Fill the cells not ``fixed`` with the distance to the nearest row among their neighbours' nearest.

    Raster sweeps forward and back (``sweeps`` pairs), as vector distance transforms propagate
    their nearest sites: each value is the distance to a real row, so it is never below the true
    distance, and it equals it wherever the nearest rows' regions are connected in the grid.
    """
    for sweep in range(2 * sweeps):
        sign = 1 if sweep % 2 == 0 else -1
        for ia in range(nx):
            a = ia if sign == 1 else nx - 1 - ia
            x = origin[0] + (a + 0.5) * res
            for ib in range(ny):
                b = ib if sign == 1 else ny - 1 - ib
                y = origin[1] + (b + 0.5) * res
                for ic in range(nz):
                    c = ic if sign == 1 else nz - 1 - ic
                    cell = (a * ny + b) * nz + c
                    if fixed[cell]:
                        continue
                    z = origin[2] + (c + 0.5) * res
                    for k in range(13):  # the neighbours this sweep has already passed
                        i = a + sign * _HALF[k, 0]
                        j = b + sign * _HALF[k, 1]
                        m = c + sign * _HALF[k, 2]
                        if i < 0 or j < 0 or m < 0 or i >= nx or j >= ny or m >= nz:
                            continue
                        r = arg[(i * ny + j) * nz + m]
                        if r < 0 or r == arg[cell]:
                            continue
                        d = _distance(obs, r, x, y, z)
                        if d < dist[cell]:
                            dist[cell] = d
                            arg[cell] = r


@njit(cache=True)
def _plane(obs, i):
    """A triangle row's unit normal and offset (``n . p = off`` on its plane); zeros for other rows or a
    degenerate triangle, whose plane distance (0) then bounds nothing."""
    return obs[i, 19], obs[i, 20], obs[i, 21], obs[i, 22]


@njit(cache=True)
def _cell_span(lo, hi, pad, origin, res, n):
    """Cells ``[a, b)`` whose centres can lie within ``pad`` of the interval [lo, hi]."""
    return max(0, int(math.floor((lo - pad - origin) / res))), min(n, int(math.ceil((hi + pad - origin) / res)) + 1)


@njit(cache=True)
def _candidate_pairs(dist, obs, origin, res, nx, ny, nz, reach, slack, cells, rows, lower):
    """Every (cell, row) of :func:`near_obstacles`, in row order, into ``cells`` and ``rows``, with the row's
    distance from the cell centre in ``lower``; their count."""
    k = 0
    pad = reach + 2.0 * slack
    for i in range(obs.shape[0]):
        a0, a1 = _cell_span(obs[i, 10], obs[i, 13], pad, origin[0], res, nx)
        b0, b1 = _cell_span(obs[i, 11], obs[i, 14], pad, origin[1], res, ny)
        c0, c1 = _cell_span(obs[i, 12], obs[i, 15], pad, origin[2], res, nz)
        px, py, pz, off = _plane(obs, i)  # a triangle is no nearer than its plane: a cheap test first
        for a in range(a0, a1):
            x = origin[0] + (a + 0.5) * res
            for b in range(b0, b1):
                y = origin[1] + (b + 0.5) * res
                base = (a * ny + b) * nz
                for c in range(c0, c1):
                    cell = base + c
                    if dist[cell] >= reach:
                        continue
                    z = origin[2] + (c + 0.5) * res
                    if abs(px * x + py * y + pz * z - off) > dist[cell] + 2.0 * slack:
                        continue
                    d = _distance(obs, i, x, y, z)
                    if d <= dist[cell] + 2.0 * slack:
                        cells[k] = cell
                        rows[k] = i
                        lower[k] = d
                        k += 1
    return k


def candidate_bound(obs, origin, res, nx, ny, nz, reach, slack) -> int:
    """The most (cell, obstacle) pairs :func:`near_obstacles` can find: the cells within ``reach + 2 slack`` of
    each obstacle's bounding box, summed over the obstacles (the arrays it fills are this long)."""
    pad = reach + 2.0 * slack
    ext = np.minimum((obs[:, 13:16] - obs[:, 10:13] + 2.0 * pad) / res + 3.0, np.array([nx, ny, nz], dtype=float))
    return int(np.prod(np.maximum(ext, 1.0), axis=1).sum()) + 1


def near_obstacles(dist, obs, origin, res, nx, ny, nz, reach, slack):
    """Per cell within ``reach`` of an obstacle: the obstacles that can be nearest within ``slack`` of its centre.

    Returns CSR arrays ``(start, index)``: cell ``c``'s candidates are the rows
    ``index[start[c]:start[c + 1], 0]``, nearest first, beside ``index[..., 1]``, their distance
    from the centre (for :func:`planner.segments.near_distance`'s early stop).  A point ``q`` within ``slack`` of centre
    ``c`` has its nearest obstacle among those with ``d_i(c) <= dist(c) + 2 slack``
    (``d_i(q) >= d_i(c) - slack`` and ``dist(q) <= dist(c) + slack``), so ``dist`` must be the exact
    distance to the obstacles' surfaces wherever it is below ``reach``.  Each obstacle visits only
    the cells within ``reach + 2 slack`` of its bounding box, so a mesh of many small triangles costs
    what its area does.  Cells farther than ``reach`` get no list (their moves clear by the centres'
    bound).
    """
    n = nx * ny * nz
    bound = candidate_bound(obs, origin, res, nx, ny, nz, reach, slack)
    cells, rows, lower = np.empty(bound, dtype=np.int64), np.empty(bound, dtype=np.int64), np.empty(bound)
    k = _candidate_pairs(dist, obs, origin, res, nx, ny, nz, reach, slack, cells, rows, lower)
    cells, rows, lower = cells[:k], rows[:k], lower[:k]
    order = np.lexsort((rows, lower, cells))  # by cell, nearest first (ties by row)
    start = np.zeros(n + 1, dtype=np.int64)
    np.cumsum(np.bincount(cells, minlength=n), out=start[1:])
    return start, np.ascontiguousarray(np.column_stack([rows[order], lower[order]]).astype(float))


@njit(cache=True)
def _crossings(obs, part, origin, res, nx, ny, nz, fill, col, owner, level):
    """Where each triangle row crosses the vertical ray of each column's centre (nudged off the lattice).

    With ``fill`` False, returns the count; else writes column index, part and the first cell
    above the crossing into ``col``, ``owner`` and ``level``.
    """
    k = 0
    ex, ey = 1.2345678e-6 * res, 2.3456789e-6 * res  # keep rays off edges through cell centres
    for i in range(obs.shape[0]):
        ax, ay, bx, by = obs[i, 1], obs[i, 2], obs[i, 4], obs[i, 5]
        cx, cy = obs[i, 16], obs[i, 17]
        area = (bx - ax) * (cy - ay) - (cx - ax) * (by - ay)
        if area == 0.0:
            continue
        a0, a1 = _cell_span(obs[i, 10], obs[i, 13], 0.0, origin[0], res, nx)
        b0, b1 = _cell_span(obs[i, 11], obs[i, 14], 0.0, origin[1], res, ny)
        for a in range(a0, a1):
            x = origin[0] + (a + 0.5) * res + ex
            for b in range(b0, b1):
                y = origin[1] + (b + 0.5) * res + ey
                u = ((bx - x) * (cy - y) - (cx - x) * (by - y)) / area
                v = ((cx - x) * (ay - y) - (ax - x) * (cy - y)) / area
                w = 1.0 - u - v
                if u < 0.0 or v < 0.0 or w < 0.0:
                    continue
                z = u * obs[i, 3] + v * obs[i, 6] + w * obs[i, 18]
                if fill:
                    col[k] = a * ny + b
                    owner[k] = part[i]
                    level[k] = min(max(int(math.ceil((z - origin[2]) / res - 0.5)), 0), nz)
                k += 1
    return k


@njit(cache=True, inline="always")
def _separates(ax, ay, az, x0, y0, z0, x1, y1, z1, x2, y2, z2, h, eps):
    """Whether axis (ax, ay, az) separates a triangle (vertices relative to a cube's centre) from the open
    cube of half side ``h``: touching counts as separate; a zero axis separates nothing."""
    r = h * (abs(ax) + abs(ay) + abs(az))
    if r <= eps:
        return False
    p0, p1, p2 = ax * x0 + ay * y0 + az * z0, ax * x1 + ay * y1 + az * z1, ax * x2 + ay * y2 + az * z2
    return min(p0, p1, p2) >= r - eps * r or max(p0, p1, p2) <= -r + eps * r


@njit(cache=True)
def _crosses_cube(obs, i, cx, cy, cz, h, eps):
    """Whether triangle row ``i`` meets the open cube of half side ``h`` centred at (cx, cy, cz), once its
    bounding box overlaps the cube's: the separating-axis test of Akenine-Moller (2001), the plane's
    normal and the nine edge-axis cross products."""
    x0, y0, z0 = obs[i, 1] - cx, obs[i, 2] - cy, obs[i, 3] - cz
    x1, y1, z1 = obs[i, 4] - cx, obs[i, 5] - cy, obs[i, 6] - cz
    x2, y2, z2 = obs[i, 16] - cx, obs[i, 17] - cy, obs[i, 18] - cz
    nx, ny, nz = obs[i, 19], obs[i, 20], obs[i, 21]
    if _separates(nx, ny, nz, x0, y0, z0, x1, y1, z1, x2, y2, z2, h, eps):
        return False
    ex = (x1 - x0, x2 - x1, x0 - x2)
    ey = (y1 - y0, y2 - y1, y0 - y2)
    ez = (z1 - z0, z2 - z1, z0 - z2)
    for j in range(3):
        if (_separates(0.0, -ez[j], ey[j], x0, y0, z0, x1, y1, z1, x2, y2, z2, h, eps)
                or _separates(ez[j], 0.0, -ex[j], x0, y0, z0, x1, y1, z1, x2, y2, z2, h, eps)
                or _separates(-ey[j], ex[j], 0.0, x0, y0, z0, x1, y1, z1, x2, y2, z2, h, eps)):
            return False
    return True


@njit(cache=True)
def crossed_cells(obs, origin, res, nx, ny, nz):
    """Cells (C order) whose open cube meets a triangle row: what the rasterisation of a box marks when the
    box is given as its faces (a face on a cell boundary marks neither cell; the cells inside a closed
    mesh come from :func:`inside_cells`)."""
    out = np.zeros(nx * ny * nz, dtype=np.bool_)
    h, eps = 0.5 * res, 1e-9
    for i in range(obs.shape[0]):
        if obs[i, 0] != 2.0:
            continue
        a0, a1 = open_span(obs[i, 10], obs[i, 13], origin[0], res, nx)
        b0, b1 = open_span(obs[i, 11], obs[i, 14], origin[1], res, ny)
        c0, c1 = open_span(obs[i, 12], obs[i, 15], origin[2], res, nz)
        for a in range(a0, a1):
            for b in range(b0, b1):
                base = (a * ny + b) * nz
                for c in range(c0, c1):
                    if not out[base + c] and _crosses_cube(obs, i, origin[0] + (a + 0.5) * res,
                                                           origin[1] + (b + 0.5) * res,
                                                           origin[2] + (c + 0.5) * res, h, eps):
                        out[base + c] = True
    return out


@njit(cache=True)
def open_span(lo, hi, origin, res, n):
    """Cells ``[a, b)`` whose open interval meets [lo, hi] (none when it is one point on a cell boundary): the
    one rule of the workshop's rasterisation of boxes and cylinders and of :func:`crossed_cells`."""
    return (max(0, int(math.floor((lo - origin) / res + 1e-9))),
            min(n, int(math.ceil((hi - origin) / res - 1e-9))))


def inside_cells(obs, part, origin, res, shape) -> np.ndarray:
    """Cells whose centres lie inside a closed part: an odd number of its triangles below them.

    ``obs`` holds the triangle rows of the closed parts and ``part`` each row's part; parts are
    counted separately (two closed parts may overlap) and a column's crossings pair up from below.
    """
    nx, ny, nz = shape
    inside = np.zeros(nx * ny * nz, dtype=bool)
    empty = np.empty(0, dtype=np.int64)
    n = _crossings(obs, part, origin, res, nx, ny, nz, False, empty, empty, empty)
    col, owner, level = (np.empty(n, dtype=np.int64) for _ in range(3))
    _crossings(obs, part, origin, res, nx, ny, nz, True, col, owner, level)
    order = np.lexsort((level, owner, col))
    col, owner, level = col[order], owner[order], level[order]
    _fill_inside(col, owner, level, nz, inside)
    return inside.reshape(shape)


@njit(cache=True)
def _fill_inside(col, owner, level, nz, inside):
    i = 0
    n = col.shape[0]
    while i + 1 < n:
        if col[i + 1] == col[i] and owner[i + 1] == owner[i]:
            for c in range(level[i], level[i + 1]):
                inside[col[i] * nz + c] = True
            i += 2
        else:
            i += 1
