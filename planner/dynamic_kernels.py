"""The moving obstacles as plain arrays for the compiled kernels (issue 40): SIPP-APFA*'s potential in time
(:mod:`planner.sipp_apfa`) asks :func:`moving_distance` for the nearest moving obstacle at a cell centre at a time.

A box or a cylinder is one row of ``geom``; a mesh is one row that names its triangles, stored after the
obstacles' rows in the same array in :mod:`planner.sampling`'s row layout (:data:`planner.sampling.ROW`), so
that the triangle distance is that module's (:func:`planner.sampling._triangle_distance`).  A translated mesh's
distance at time t is the declared mesh's at ``p - d(t)``; inside a closed mesh it is 0 (an odd number of its
triangles above the point, nudged off the lattice as :meth:`planner.obstacles.Mesh.contains` does).
"""
from __future__ import annotations

import math

import numpy as np
from numba import njit

from .obstacles import Cylinder, Mesh
from .sampling import ROW, _triangle_distance, triangle_rows

#: the x and y nudge of the containment ray (as :meth:`planner.obstacles.Mesh.contains`)
NUDGE_X, NUDGE_Y = 1.2345678e-7, 2.3456789e-7

#: the modes of :func:`moving_arrays` (``repeat``)
_MODES = {"once": 0, "loop": 1, "pingpong": 2}


def moving_arrays(dyn) -> tuple[np.ndarray, ...]:
    """The moving obstacles of ``dyn`` (a :class:`planner.dynamic.Dynamics`) as plain arrays for
    :func:`moving_distance`: ``geom`` (M + T, ROW; row i < M obstacle i: kind 0 box, min xyz, max xyz; kind 1
    cylinder, cx, cy, r, z0, z1, 0; kind 2 mesh, its first and end triangle rows, closed 1/0; rows M on: the
    meshes' triangles), ``reach_lo``/``reach_hi`` (M, 3: the bounds of every place it ever is), ``rows`` (all
    trajectories stacked, R x 4), ``rstart`` (M + 1) and ``mode`` (M: once 0, loop 1, pingpong 2)."""
    m = len(dyn.moving)
    geom, tris, lo, hi, rows, starts, modes = [], [], [], [], [], [0], []
    end = m
    for ob in dyn.moving:
        s = ob.shape
        if isinstance(s, Mesh):
            tris.append(triangle_rows(s.triangles))
            geom.append([2.0, end, end + len(s.triangles), float(s.closed), 0.0, 0.0, 0.0])
            end += len(s.triangles)
        else:
            geom.append([1.0, s.center[0], s.center[1], s.radius, s.z[0], s.z[1], 0.0] if isinstance(s, Cylinder)
                        else [0.0, *s.min, *s.max])
        r = np.asarray(ob.trajectory, dtype=float)
        b0, b1 = ob.bounds()
        lo.append(b0 + r[:, 1:].min(axis=0))
        hi.append(b1 + r[:, 1:].max(axis=0))
        rows.append(r)
        starts.append(starts[-1] + len(r))
        modes.append(_MODES[ob.repeat])
    head = np.zeros((m, ROW))
    head[:, :7] = np.asarray(geom, dtype=float).reshape(m, 7)
    return (np.ascontiguousarray(np.vstack([head, *tris])), np.asarray(lo, dtype=float).reshape(m, 3),
            np.asarray(hi, dtype=float).reshape(m, 3),
            np.vstack(rows) if rows else np.zeros((0, 4)), np.asarray(starts, dtype=np.int64),
            np.asarray(modes, dtype=np.int64))


@njit(cache=True)
def displacement_at(rows, a, b, mode, t, out):
    """Into ``out`` (3): the displacement at time ``t`` of the trajectory ``rows[a:b]`` under ``mode`` (the
    arithmetic of :meth:`planner.dynamic.MovingObstacle.displacement`: the time folded into the cycle, then
    linear between rows)."""
    t0, span = rows[a, 0], rows[b - 1, 0] - rows[a, 0]
    tau = t
    if mode != 0 and span > 0:
        u = max(t - t0, 0.0)
        if mode == 1:
            tau = t0 + u % span
        else:
            v = u % (2.0 * span)
            tau = t0 + (v if v <= span else 2.0 * span - v)
    if tau <= rows[a, 0]:
        out[0], out[1], out[2] = rows[a, 1], rows[a, 2], rows[a, 3]
        return
    if tau >= rows[b - 1, 0]:
        out[0], out[1], out[2] = rows[b - 1, 1], rows[b - 1, 2], rows[b - 1, 3]
        return
    lo, hi = a, b - 1
    while hi - lo > 1:
        mid = (lo + hi) // 2
        if rows[mid, 0] <= tau:
            lo = mid
        else:
            hi = mid
    f = (tau - rows[lo, 0]) / (rows[hi, 0] - rows[lo, 0])
    for k in range(3):
        out[k] = rows[lo, 1 + k] + f * (rows[hi, 1 + k] - rows[lo, 1 + k])


@njit(cache=True)
def moving_distance(geom, reach_lo, reach_hi, rows, rstart, mode, x, y, z, t, cap):
    """The least distance from (x, y, z) at time ``t`` to the moving obstacles' surfaces (0 inside), or ``cap``
    when none is nearer than ``cap`` (an obstacle whose whole range is at least ``cap`` away is skipped)."""
    best = cap
    d = np.empty(3)
    for i in range(reach_lo.shape[0]):
        gx = max(reach_lo[i, 0] - x, x - reach_hi[i, 0], 0.0)
        gy = max(reach_lo[i, 1] - y, y - reach_hi[i, 1], 0.0)
        gz = max(reach_lo[i, 2] - z, z - reach_hi[i, 2], 0.0)
        if gx * gx + gy * gy + gz * gz >= best * best:
            continue
        displacement_at(rows, rstart[i], rstart[i + 1], mode[i], t, d)
        px, py, pz = x - d[0], y - d[1], z - d[2]
        if geom[i, 0] == 2.0:
            dist = mesh_distance(geom, int(geom[i, 1]), int(geom[i, 2]), geom[i, 3] > 0.5, px, py, pz, best)
        elif geom[i, 0] == 0.0:
            ex = max(geom[i, 1] - px, px - geom[i, 4], 0.0)
            ey = max(geom[i, 2] - py, py - geom[i, 5], 0.0)
            ez = max(geom[i, 3] - pz, pz - geom[i, 6], 0.0)
            dist = math.sqrt(ex * ex + ey * ey + ez * ez)
        else:
            radial = max(math.sqrt((px - geom[i, 1]) ** 2 + (py - geom[i, 2]) ** 2) - geom[i, 3], 0.0)
            vertical = max(geom[i, 4] - pz, pz - geom[i, 5], 0.0)
            dist = math.sqrt(radial * radial + vertical * vertical)
        if dist < best:
            best = dist
    return best


@njit(cache=True)
def mesh_distance(geom, a, b, closed, px, py, pz, cap):
    """The least distance from (px, py, pz) to the triangle rows ``geom[a:b]`` (at most ``cap``), 0 inside a
    ``closed`` mesh (an odd number of triangles above the nudged point)."""
    best = cap
    for j in range(a, b):
        if geom[j, 10] - px >= best or px - geom[j, 13] >= best or geom[j, 11] - py >= best \
                or py - geom[j, 14] >= best or geom[j, 12] - pz >= best or pz - geom[j, 15] >= best:
            continue  # its bounding box is at least the best so far away on one axis
        dist = _triangle_distance(geom, j, px, py, pz)
        if dist < best:
            best = dist
    if closed and best > 0.0 and _inside(geom, a, b, px + NUDGE_X, py + NUDGE_Y, pz):
        return 0.0
    return best


@njit(cache=True)
def _inside(geom, a, b, x, y, z):
    """Whether an odd number of the triangle rows ``geom[a:b]`` cross the vertical ray above (x, y, z)."""
    count = 0
    for j in range(a, b):
        ax, ay, bx, by, cx, cy = geom[j, 1], geom[j, 2], geom[j, 4], geom[j, 5], geom[j, 16], geom[j, 17]
        area = (bx - ax) * (cy - ay) - (cx - ax) * (by - ay)
        if area == 0.0:
            continue
        u = ((bx - x) * (cy - y) - (cx - x) * (by - y)) / area
        v = ((cx - x) * (ay - y) - (ax - x) * (cy - y)) / area
        w = 1.0 - u - v
        if u >= 0.0 and v >= 0.0 and w >= 0.0 and u * geom[j, 3] + v * geom[j, 6] + w * geom[j, 18] > z:
            count += 1
    return count % 2 == 1


@njit(cache=True)
def mesh_distances(pts, tri_rows, closed):
    """:func:`mesh_distance` (uncapped) of each point (N x 3) to all the triangle rows ``tri_rows``: the distance
    :meth:`planner.obstacles.Mesh.distance` gives, compiled."""
    out = np.empty(pts.shape[0])
    for n in range(pts.shape[0]):
        out[n] = mesh_distance(tri_rows, 0, tri_rows.shape[0], closed, pts[n, 0], pts[n, 1], pts[n, 2], np.inf)
    return out
