"""Compiled path sampling for the metrics: every sample's true distance to the obstacles, in one pass.

The path is sampled exactly as :func:`planner.metrics.sample_path` does (each
segment split into ``ceil(length / spacing)`` equal parts, both ends included)
and each sample's distance is the exact Euclidean distance to every box,
cylinder and triangle, so the result equals the NumPy reference computation;
only the loops run compiled, and nothing is stored per sample.

Every obstacle is one or more rows of one float array (:data:`ROW`): a box or a
cylinder is one row, a mesh one row per triangle (after the primitives), so that
every kernel (distances, candidate lists, segment checks) treats them alike.
"""
from __future__ import annotations

import math

import numpy as np
from numba import njit

#: obstacle rows: kind (0 box, 1 cylinder, 2 triangle), then box min xyz, max xyz, or cylinder cx, cy, r,
#: z0, z1, 0, or a triangle's vertices a and b; then top, clearance, floor-standing (1/0), then the
#: bounding box (min xyz, max xyz), then a triangle's vertex c, its plane's unit normal and offset
#: (``n . p = offset``; zeros for the others and for a degenerate triangle)
ROW = 23
TRIANGLE = 2.0


def _primitive_row(o, floor: float) -> list[float]:
    if hasattr(o, "center"):
        geo = [1.0, o.center[0], o.center[1], o.radius, o.z[0], o.z[1], 0.0]
    else:
        geo = [0.0, *o.min, *o.max]
    return geo + [o.top, o.clearance, 1.0 if o.min[2] <= floor else 0.0, *o.min, *o.max] + [0.0] * 7


def triangle_rows(tris: np.ndarray) -> np.ndarray:
    """Rows (see :data:`ROW`) of an (n, 3, 3) array of triangles."""
    tris = np.asarray(tris, dtype=float).reshape(-1, 3, 3)
    out = np.zeros((len(tris), ROW))
    out[:, 0] = TRIANGLE
    out[:, 1:4], out[:, 4:7], out[:, 16:19] = tris[:, 0], tris[:, 1], tris[:, 2]
    out[:, 7] = tris[:, :, 2].max(axis=1)
    out[:, 10:13], out[:, 13:16] = tris.min(axis=1), tris.max(axis=1)
    normal = np.cross(tris[:, 1] - tris[:, 0], tris[:, 2] - tris[:, 0])
    norm = np.linalg.norm(normal, axis=1)
    unit = np.divide(normal, norm[:, None], out=np.zeros_like(normal), where=norm[:, None] > 0)
    out[:, 19:22] = unit
    out[:, 22] = (unit * tris[:, 0]).sum(axis=1)
    return out


def obstacle_array(workshop) -> np.ndarray:
    """The workshop's obstacles as one float array (see :data:`ROW`), cached on the workshop.

    Primitives come first, in the order of ``workshop.obstacles``, then each mesh's triangles;
    :func:`row_owner` maps a row back to its obstacle.
    """
    cached = workshop.__dict__.get("_obstacle_array")
    if cached is not None:
        return cached
    floor = workshop.bounds_min[2] + 1e-9
    prims = [o for o in workshop.obstacles if not hasattr(o, "triangles")]
    meshes = [o for o in workshop.obstacles if hasattr(o, "triangles")]
    parts = [np.array([_primitive_row(o, floor) for o in prims], dtype=float).reshape(-1, ROW)]
    parts += [triangle_rows(o.triangles) for o in meshes]
    arr = np.ascontiguousarray(np.concatenate(parts))
    index = {id(o): i for i, o in enumerate(workshop.obstacles)}
    owner = [index[id(o)] for o in prims] + [index[id(o)] for o in meshes for _ in range(len(o.triangles))]
    workshop.__dict__["_obstacle_array"] = arr  # a frozen dataclass: cache beside its fields
    workshop.__dict__["_row_owner"] = np.asarray(owner, dtype=np.int64)
    return arr


def row_owner(workshop) -> np.ndarray:
    """For each row of :func:`obstacle_array`, the index of its obstacle in ``workshop.obstacles``."""
    obstacle_array(workshop)
    return workshop.__dict__["_row_owner"]


@njit(cache=True)
def _triangle_distance(obs, i, px, py, pz):
    """Distance from a point to triangle row ``i`` (Ericson, Real-Time Collision Detection, 5.1.5)."""
    ax, ay, az = obs[i, 1], obs[i, 2], obs[i, 3]
    abx, aby, abz = obs[i, 4] - ax, obs[i, 5] - ay, obs[i, 6] - az
    acx, acy, acz = obs[i, 16] - ax, obs[i, 17] - ay, obs[i, 18] - az
    apx, apy, apz = px - ax, py - ay, pz - az
    d1 = abx * apx + aby * apy + abz * apz
    d2 = acx * apx + acy * apy + acz * apz
    if d1 <= 0.0 and d2 <= 0.0:
        return math.sqrt(apx * apx + apy * apy + apz * apz)
    bpx, bpy, bpz = px - obs[i, 4], py - obs[i, 5], pz - obs[i, 6]
    d3 = abx * bpx + aby * bpy + abz * bpz
    d4 = acx * bpx + acy * bpy + acz * bpz
    if d3 >= 0.0 and d4 <= d3:
        return math.sqrt(bpx * bpx + bpy * bpy + bpz * bpz)
    vc = d1 * d4 - d3 * d2
    if vc <= 0.0 and d1 >= 0.0 and d3 <= 0.0:
        v = d1 / (d1 - d3)
        qx, qy, qz = apx - v * abx, apy - v * aby, apz - v * abz
        return math.sqrt(qx * qx + qy * qy + qz * qz)
    cpx, cpy, cpz = px - obs[i, 16], py - obs[i, 17], pz - obs[i, 18]
    d5 = abx * cpx + aby * cpy + abz * cpz
    d6 = acx * cpx + acy * cpy + acz * cpz
    if d6 >= 0.0 and d5 <= d6:
        return math.sqrt(cpx * cpx + cpy * cpy + cpz * cpz)
    vb = d5 * d2 - d1 * d6
    if vb <= 0.0 and d2 >= 0.0 and d6 <= 0.0:
        w = d2 / (d2 - d6)
        qx, qy, qz = apx - w * acx, apy - w * acy, apz - w * acz
        return math.sqrt(qx * qx + qy * qy + qz * qz)
    va = d3 * d6 - d5 * d4
    if va <= 0.0 and d4 - d3 >= 0.0 and d5 - d6 >= 0.0:
        w = (d4 - d3) / ((d4 - d3) + (d5 - d6))
        qx = bpx - w * (obs[i, 16] - obs[i, 4])
        qy = bpy - w * (obs[i, 17] - obs[i, 5])
        qz = bpz - w * (obs[i, 18] - obs[i, 6])
        return math.sqrt(qx * qx + qy * qy + qz * qz)
    denom = 1.0 / (va + vb + vc)
    v = vb * denom
    w = vc * denom
    qx, qy, qz = apx - v * abx - w * acx, apy - v * aby - w * acy, apz - v * abz - w * acz
    return math.sqrt(qx * qx + qy * qy + qz * qz)


@njit(cache=True, inline="always")
def _distance(obs, i, x, y, z):
    if obs[i, 0] == TRIANGLE:
        return _triangle_distance(obs, i, x, y, z)
    if obs[i, 0] == 0.0:
        dx = max(max(obs[i, 1] - x, x - obs[i, 4]), 0.0)
        dy = max(max(obs[i, 2] - y, y - obs[i, 5]), 0.0)
        dz = max(max(obs[i, 3] - z, z - obs[i, 6]), 0.0)
        return math.sqrt(dx * dx + dy * dy + dz * dz)
    radial = max(np.hypot(x - obs[i, 1], y - obs[i, 2]) - obs[i, 3], 0.0)
    vertical = max(max(obs[i, 4] - z, z - obs[i, 5]), 0.0)
    return np.hypot(radial, vertical)


@njit(cache=True, inline="always")
def _over(obs, i, x, y):
    if obs[i, 0] == TRIANGLE:
        return False
    if obs[i, 0] == 0.0:
        return obs[i, 1] <= x <= obs[i, 4] and obs[i, 2] <= y <= obs[i, 5]
    return np.hypot(x - obs[i, 1], y - obs[i, 2]) <= obs[i, 3]


@njit(cache=True)
def sample_kernel(path, spacing, obs, uav_radius, alt_min, alt_max):
    """Min sample distance, and per-kind counts of segments with a colliding, out-of-band or device sample."""
    best = np.inf
    collision = 0
    altitude = 0
    device = 0
    m = obs.shape[0]
    near = np.empty(m, dtype=np.bool_)
    dev = np.empty(m, dtype=np.bool_)
    for s in range(path.shape[0] - 1):
        ax, ay, az = path[s, 0], path[s, 1], path[s, 2]
        ex, ey, ez = path[s + 1, 0] - ax, path[s + 1, 1] - ay, path[s + 1, 2] - az
        n = max(1, int(math.ceil(math.sqrt(ex * ex + ey * ey + ez * ez) / spacing)))
        step = 1.0 / n
        # which obstacles can matter to this segment: the gap between its bounding box and theirs bounds
        # every sample's distance from below, so an obstacle beyond the best distance so far is skipped
        lo0, hi0 = min(ax, ax + ex), max(ax, ax + ex)
        lo1, hi1 = min(ay, ay + ey), max(ay, ay + ey)
        lo2, hi2 = min(az, az + ez), max(az, az + ez)
        for i in range(m):
            gx = max(max(obs[i, 10] - hi0, lo0 - obs[i, 13]), 0.0)
            gy = max(max(obs[i, 11] - hi1, lo1 - obs[i, 14]), 0.0)
            gz = max(max(obs[i, 12] - hi2, lo2 - obs[i, 15]), 0.0)
            gap = math.sqrt(gx * gx + gy * gy + gz * gz)
            near[i] = gap <= best or gap < uav_radius
            dev[i] = obs[i, 9] == 1.0 and gx == 0.0 and gy == 0.0 and lo2 < obs[i, 7] + obs[i, 8]
        hit_c = False
        hit_a = False
        hit_d = False
        for k in range(n + 1):
            t = 1.0 if k == n else k * step
            x, y, z = ax + t * ex, ay + t * ey, az + t * ez
            if z < alt_min - 1e-9 or z > alt_max + 1e-9:
                hit_a = True
            for i in range(m):
                if near[i]:
                    d = _distance(obs, i, x, y, z)
                    if d < best:
                        best = d
                    if d < uav_radius - 1e-9:
                        hit_c = True
                if dev[i] and z < obs[i, 7] + obs[i, 8] and _over(obs, i, x, y):
                    hit_d = True
        collision += hit_c
        altitude += hit_a
        device += hit_d
    return best, collision, altitude, device


@njit(cache=True)
def point_distances(pts, obs):
    """True distance of each point to the nearest obstacle."""
    out = np.empty(pts.shape[0])
    for p in range(pts.shape[0]):
        out[p] = exact_distance(obs, pts[p, 0], pts[p, 1], pts[p, 2])
    return out


@njit(cache=True)
def inflated_hit(p, obs, uav_radius):
    """Index of the first obstacle whose UAV-inflated shape or clearance zone holds point ``p``, or -1."""
    for i in range(obs.shape[0]):
        if _distance(obs, i, p[0], p[1], p[2]) <= uav_radius:
            return i
        if _over(obs, i, p[0], p[1]) and obs[i, 7] <= p[2] < obs[i, 7] + obs[i, 8]:
            return i
    return -1


def planning_obstacles(workshop) -> np.ndarray:
    """The obstacles as planning sees them (see :data:`ROW`): each extended upwards by its clearance."""
    cached = workshop.__dict__.get("_planning_array")
    if cached is not None:
        return cached
    arr = obstacle_array(workshop).copy()
    for i in np.flatnonzero(arr[:, 0] != TRIANGLE):
        top = arr[i, 7] + arr[i, 8]
        if arr[i, 0] == 0.0:
            arr[i, 6] = top
        else:
            arr[i, 5] = top
        arr[i, 15] = top
        arr[i, 8] = 0.0
    workshop.__dict__["_planning_array"] = arr
    return arr


@njit(cache=True)
def exact_distance(obs, x, y, z):
    """True distance of a point to the nearest obstacle."""
    best = np.inf
    for i in range(obs.shape[0]):
        d = _distance(obs, i, x, y, z)
        if d < best:
            best = d
    return best
