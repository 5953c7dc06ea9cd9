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
    out = np.full(pts.shape[0], np.inf)
    for p in range(pts.shape[0]):
        for i in range(obs.shape[0]):
            d = _distance(obs, i, pts[p, 0], pts[p, 1], pts[p, 2])
            if d < out[p]:
                out[p] = d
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
