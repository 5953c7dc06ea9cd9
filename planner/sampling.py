"""Compiled path sampling for the metrics: every sample's true distance to the obstacles, in one pass.

The path is sampled exactly as :func:`planner.metrics.sample_path` does (each
segment split into ``ceil(length / spacing)`` equal parts, both ends included)
and each sample's distance is the exact Euclidean distance to every box and
cylinder, so the result equals the NumPy reference computation; only the
loops run compiled, and nothing is stored per sample.
"""
from __future__ import annotations

import math

import numpy as np
from numba import njit

#: obstacle rows: kind (0 box, 1 cylinder), then box min xyz, max xyz, or cylinder cx, cy, r, z0, z1, 0;
#: then top, clearance, floor-standing (1/0), then the bounding box (min xyz, max xyz)
ROW = 16


def obstacle_array(workshop) -> np.ndarray:
    """The workshop's obstacles as one float array (see :data:`ROW`), cached on the workshop."""
    cached = workshop.__dict__.get("_obstacle_array")
    if cached is not None:
        return cached
    floor = workshop.bounds_min[2] + 1e-9
    rows = []
    for o in workshop.obstacles:
        if hasattr(o, "center"):
            geo = [1.0, o.center[0], o.center[1], o.radius, o.z[0], o.z[1], 0.0]
        else:
            geo = [0.0, *o.min, *o.max]
        rows.append(geo + [o.top, o.clearance, 1.0 if o.min[2] <= floor else 0.0, *o.min, *o.max])
    arr = np.array(rows, dtype=float).reshape(-1, ROW)
    workshop.__dict__["_obstacle_array"] = arr  # a frozen dataclass: cache beside its fields
    return arr


@njit(cache=True, inline="always")
def _distance(obs, i, x, y, z):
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
    for i, o in enumerate(workshop.obstacles):
        top = o.top + o.clearance
        if arr[i, 0] == 0.0:
            arr[i, 6] = top
        else:
            arr[i, 5] = top
        arr[i, 15] = top
        arr[i, 8] = 0.0
    workshop.__dict__["_planning_array"] = arr
    return arr


@njit(cache=True)
def centre_distances(obs, origin, res, nx, ny, nz, cap):
    """Exact distance from every cell centre to the nearest obstacle (at most ``cap``), C order.

    Each obstacle touches only the cells within ``cap`` of its bounding box.
    """
    out = np.full(nx * ny * nz, cap)
    for i in range(obs.shape[0]):
        lo0 = max(0, int(math.floor((obs[i, 10] - cap - origin[0]) / res)))
        hi0 = min(nx, int(math.ceil((obs[i, 13] + cap - origin[0]) / res)) + 1)
        lo1 = max(0, int(math.floor((obs[i, 11] - cap - origin[1]) / res)))
        hi1 = min(ny, int(math.ceil((obs[i, 14] + cap - origin[1]) / res)) + 1)
        lo2 = max(0, int(math.floor((obs[i, 12] - cap - origin[2]) / res)))
        hi2 = min(nz, int(math.ceil((obs[i, 15] + cap - origin[2]) / res)) + 1)
        for a in range(lo0, hi0):
            x = origin[0] + (a + 0.5) * res
            for b in range(lo1, hi1):
                y = origin[1] + (b + 0.5) * res
                base = (a * ny + b) * nz
                for c in range(lo2, hi2):
                    d = _distance(obs, i, x, y, origin[2] + (c + 0.5) * res)
                    if d < out[base + c]:
                        out[base + c] = d
    return out


@njit(cache=True)
def exact_distance(obs, x, y, z):
    """True distance of a point to the nearest obstacle."""
    best = np.inf
    for i in range(obs.shape[0]):
        d = _distance(obs, i, x, y, z)
        if d < best:
            best = d
    return best


@njit(cache=True)
def near_obstacles(dist, obs, origin, res, nx, ny, nz, reach, slack):
    """Per cell within ``reach`` of an obstacle: the obstacles that can be nearest within ``slack`` of its centre.

    Returns CSR arrays ``(start, index)``: cell ``c``'s candidates are
    ``index[start[c]:start[c + 1]]``.  A point ``q`` within ``slack`` of centre
    ``c`` has its nearest obstacle among those with ``d_i(c) <= dist(c) + 2 slack``
    (``d_i(q) >= d_i(c) - slack`` and ``dist(q) <= dist(c) + slack``).  Cells
    farther than ``reach`` get no list (their moves clear by the centres' bound).
    """
    n = nx * ny * nz
    start = np.zeros(n + 1, dtype=np.int64)
    for c in range(n):
        start[c + 1] = start[c]
        if dist[c] < reach:
            ci, cj, ck = c // (ny * nz), (c // nz) % ny, c % nz
            x, y, z = origin[0] + (ci + 0.5) * res, origin[1] + (cj + 0.5) * res, origin[2] + (ck + 0.5) * res
            for i in range(obs.shape[0]):
                if _distance(obs, i, x, y, z) <= dist[c] + 2.0 * slack:
                    start[c + 1] += 1
    index = np.empty(start[n], dtype=np.int64)
    for c in range(n):
        if start[c + 1] > start[c]:
            ci, cj, ck = c // (ny * nz), (c // nz) % ny, c % nz
            x, y, z = origin[0] + (ci + 0.5) * res, origin[1] + (cj + 0.5) * res, origin[2] + (ck + 0.5) * res
            k = start[c]
            for i in range(obs.shape[0]):
                if _distance(obs, i, x, y, z) <= dist[c] + 2.0 * slack:
                    index[k] = i
                    k += 1
    return start, index


@njit(cache=True)
def distance_among(obs, cand, x, y, z):
    """Distance of a point to the nearest of the candidate obstacles ``cand``."""
    best = np.inf
    for i in cand:
        d = _distance(obs, i, x, y, z)
        if d < best:
            best = d
    return best
