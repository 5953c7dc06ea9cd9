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
def exact_distance(obs, x, y, z):
    """True distance of a point to the nearest obstacle."""
    best = np.inf
    for i in range(obs.shape[0]):
        d = _distance(obs, i, x, y, z)
        if d < best:
            best = d
    return best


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
    from the centre (for :func:`planner.search.near_distance`'s early stop).  A point ``q`` within ``slack`` of centre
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
