"""Path metrics: pure functions of a path, the workshop and the parameters.

Angles: yaw = atan2(dy, dx) of a segment, pitch = atan2(dz, horizontal length);
yaw differences are wrapped to (-180, 180]; a vertical segment has no yaw and is
skipped in the yaw sums.  The turning angle at an interior waypoint is the angle
between its incoming and outgoing segment vectors.

* ``energy = length_m + energy_turn_weight * sum(turning angles in radians)``
  (paper constraint 3: energy grows with the length and with the turns).
* ``min_clearance_m``: the true distance from the path to the nearest obstacle
  surface, from the geometry itself, sampled every 2 cm along the segments
  (compiled: :mod:`planner.sampling`; :func:`sample_path` is the same sampling in NumPy).
* ``risk_points``: waypoints closer than the workshop's ``safety_distance``.
* ``violations``: ``collision`` (segments coming closer than the UAV radius),
  ``altitude`` (segments leaving the altitude band), ``device_clearance``
  (segments over the footprint of floor-standing equipment below its top plus
  its clearance), ``pitch`` (segments steeper than ``max_pitch_deg``) and
  ``turn`` (waypoints turning more than ``max_turn_deg``).
* ``objective``: the paper's six-term weighted sum (section 3) of normalised
  terms, each 0 or 1 for a perfect path: length / straight-line distance,
  risk points / waypoints, energy / straight-line distance, max turn / limit,
  (altitude + device-clearance violations) / segments, max pitch / limit, with
  the weights of :data:`OBJECTIVE_WEIGHTS` (the paper's values were lost; these
  favour length and safety).
"""
from __future__ import annotations

import math

import numpy as np

from .sampling import obstacle_array, point_distances, sample_kernel

OBJECTIVE_WEIGHTS = {"length": 0.25, "safety": 0.20, "energy": 0.15, "turn": 0.15,
                     "height": 0.15, "pitch": 0.10}
SAMPLE_SPACING = 0.02
#: the slack the certified static bound refines its pieces down to (m), as planner.dynamic's RESOLVED_M
RESOLVED_M = 1e-6


def segment_angles(path: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Per segment: yaw (deg, nan for vertical segments), pitch (deg) and length."""
    d = np.diff(path, axis=0)
    horiz = np.hypot(d[:, 0], d[:, 1])
    yaw = np.where(horiz > 1e-9, np.degrees(np.arctan2(d[:, 1], d[:, 0])), np.nan)
    pitch = np.degrees(np.arctan2(d[:, 2], horiz))
    return yaw, pitch, np.linalg.norm(d, axis=1)


def wrap_deg(a: np.ndarray) -> np.ndarray:
    """Wrap angles in degrees to (-180, 180]."""
    w = np.mod(a + 180.0, 360.0) - 180.0
    return np.where(w == -180.0, 180.0, w)


def turn_angles(path: np.ndarray) -> np.ndarray:
    """Turning angle (deg) at each interior waypoint."""
    d = np.diff(path, axis=0)
    a, b = d[:-1], d[1:]
    na, nb = np.linalg.norm(a, axis=1), np.linalg.norm(b, axis=1)
    cos = np.einsum("ij,ij->i", a, b) / np.maximum(na * nb, 1e-300)
    return np.degrees(np.arccos(np.clip(cos, -1.0, 1.0)))


def sample_path(path: np.ndarray, spacing: float = SAMPLE_SPACING):
    """Points every ``spacing`` metres along each segment; returns (points, segment index)."""
    pts, seg = [], []
    for i in range(len(path) - 1):
        n = max(1, int(math.ceil(np.linalg.norm(path[i + 1] - path[i]) / spacing)))
        t = np.linspace(0.0, 1.0, n + 1)[:, None]
        pts.append(path[i] + t * (path[i + 1] - path[i]))
        seg.append(np.full(n + 1, i))
    if not pts:
        return np.atleast_2d(path), np.zeros(1, dtype=int)
    return np.vstack(pts), np.concatenate(seg)


def compute_metrics(path: np.ndarray, workshop, params: dict, runtime_s: float, expanded: int) -> dict:
    """Every metric of a path (see the module docstring)."""
    path = np.atleast_2d(np.asarray(path, dtype=float))
    nseg = len(path) - 1
    yaw, pitch, seg_len = segment_angles(path) if nseg else (np.array([]),) * 3
    yv = yaw[~np.isnan(yaw)]
    turns = turn_angles(path) if nseg >= 2 else np.array([])
    length = float(seg_len.sum())
    ws = workshop
    obs = obstacle_array(ws)
    wp_dist = point_distances(path, obs)
    if nseg:
        min_dist, collision, altitude, device = sample_kernel(path, SAMPLE_SPACING, obs, ws.uav_radius,
                                                              ws.altitude_min, ws.altitude_max)
    else:
        min_dist, collision, altitude, device = float(wp_dist.min()) if len(wp_dist) else np.inf, 0, 0, 0
    violations = {
        "collision": int(collision),
        "altitude": int(altitude),
        "device_clearance": int(device),
        "pitch": int(np.sum(np.abs(pitch) > params["max_pitch_deg"] + 1e-6)) if nseg else 0,
        "turn": int(np.sum(turns > params["max_turn_deg"] + 1e-6)),
    }
    turn_rad = float(np.radians(turns).sum())
    energy = length + params["energy_turn_weight"] * turn_rad
    straight = float(np.linalg.norm(path[-1] - path[0])) or 1.0
    risk = int(np.sum(wp_dist < ws.safety_distance))
    max_turn = float(turns.max()) if len(turns) else 0.0
    max_pitch = float(np.abs(pitch).max()) if nseg else 0.0
    terms = {
        "length": length / straight,
        "safety": risk / len(path),
        "energy": energy / straight,
        "turn": max_turn / params["max_turn_deg"],
        "height": (violations["altitude"] + violations["device_clearance"]) / max(nseg, 1),
        "pitch": max_pitch / params["max_pitch_deg"],
    }
    return {
        "length_m": length,
        "runtime_s": float(runtime_s),
        "expanded_nodes": int(expanded),
        "waypoints": int(len(path)),
        "max_turn_deg": max_turn,
        "total_yaw_change_deg": float(np.abs(wrap_deg(np.diff(yv))).sum()) if len(yv) > 1 else 0.0,
        "total_pitch_change_deg": float(np.abs(np.diff(pitch)).sum()) if nseg > 1 else 0.0,
        "max_pitch_deg": max_pitch,
        "max_altitude_m": float(path[:, 2].max()),
        "min_altitude_m": float(path[:, 2].min()),
        "min_clearance_m": float(min_dist) if np.isfinite(min_dist) else 1e9,
        "risk_points": risk,
        "energy": float(energy),
        "objective": float(sum(OBJECTIVE_WEIGHTS[k] * v for k, v in terms.items())),
        "violations": violations,
    }


def static_bound(path: np.ndarray, workshop, radius: float) -> float:
    """A certified lower bound of the distance from every point of the polyline ``path`` to the workshop's
    static obstacles (exact distances, :func:`planner.sampling.point_distances`).

    The distance is 1-Lipschitz along a segment, so on a piece of length L whose ends lie at d_a and d_b every
    point is at least ``(d_a + d_b - L) / 2`` away; pieces start at :data:`SAMPLE_SPACING` and are halved
    wherever that bound is under ``radius``, until their slack ``L / 2`` is under :data:`RESOLVED_M`.  So the
    bound is at least ``radius - RESOLVED_M`` wherever the true distance keeps ``radius``, and under it
    wherever the path comes nearer.  Infinite when the workshop has no obstacles.
    """
    obs = obstacle_array(workshop)
    path = np.atleast_2d(np.asarray(path, dtype=float))
    if not obs.shape[0]:
        return np.inf
    lower = float(point_distances(path, obs).min())
    for p, q in zip(path[:-1], path[1:]):
        length = float(np.linalg.norm(q - p))
        if length <= 1e-12:
            continue
        ts = np.linspace(0.0, 1.0, max(1, int(math.ceil(length / SAMPLE_SPACING))) + 1)

        def f(t, p=p, q=q):
            return point_distances(p + t[:, None] * (q - p), obs)

        d = f(ts)
        a, b, da, db = ts[:-1], ts[1:], d[:-1], d[1:]
        while len(a):
            lb = (da + db - length * (b - a)) / 2.0
            done = (lb >= radius) | (length * (b - a) / 2.0 <= RESOLVED_M)
            if done.any():
                lower = min(lower, float(lb[done].min()))
            a, b, da, db = a[~done], b[~done], da[~done], db[~done]
            if len(a):
                m = (a + b) / 2.0
                dm = f(m)
                a, b = np.concatenate([a, m]), np.concatenate([m, b])
                da, db = np.concatenate([da, dm]), np.concatenate([dm, db])
    return lower


def in_band(workshop, path: np.ndarray) -> bool:
    """Whether every waypoint lies in the altitude band and the bounds (both convex: so does every segment)."""
    path = np.atleast_2d(np.asarray(path, dtype=float))
    lo, hi = np.asarray(workshop.bounds_min), np.asarray(workshop.bounds_max)
    return bool(np.all(path >= lo - 1e-9) and np.all(path <= hi + 1e-9)
                and np.all(path[:, 2] >= workshop.altitude_min - 1e-9)
                and np.all(path[:, 2] <= workshop.altitude_max + 1e-9))
