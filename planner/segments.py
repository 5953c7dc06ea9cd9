"""Compiled segment checks against the true geometry, for every planner's moves.

A cell's index and the certified lower bound of its centre's distance (:func:`cell_index`,
:func:`centre_bound`); the exact distance among a cell's candidate rows (:func:`near_distance`); whether a
segment keeps the UAV radius from every obstacle along its whole length (:func:`segment_clear`), the same
answer reading the grid's clear runs first (:func:`clear_along`, APFA*'s) and for A*'s unit moves
(:func:`_move_clear`).  The search kernels of :mod:`planner.search` and OMPL's validity checks call them.
"""
from __future__ import annotations

import math

import numpy as np
from numba import njit
from scipy import ndimage

from .sampling import _distance, exact_distance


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
    among the cell's candidates (see :func:`planner.gridkernels.near_obstacles`), or all obstacles for a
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
    :func:`planner.gridkernels.near_obstacles`) of the nearer end's cell: a point of the move's first half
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
