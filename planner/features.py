"""A flight's features: named numbers that describe a start/goal pair in a workshop.

rsm-tune treats the flights of a building as noise variables (instances): a
campaign's model and a gain schedule see each flight through these numbers.
Every feature is a deterministic function of the workshop's geometry and the
two end points (from the cached grid: some 50 ms a flight in the reference workshop):

* ``distance_m``: the straight-line distance from start to goal;
* ``climb_m``: ``|goal z - start z|``;
* ``clutter``: the fraction of occupied cells (``grid.occ``, clearance zones
  included) among the cells whose centres lie within :data:`CLUTTER_RADIUS_M`
  of the straight segment (0 when no cell centre does);
* ``mean_clearance_m``: the mean, over points every :data:`CLEARANCE_STEP_M` along
  the straight segment (both ends included), of the distance to the nearest
  obstacle surface (0 inside an obstacle), each capped at
  :data:`CLEARANCE_CAP_M` (APFA*'s default influence distance ``rho0``: farther
  obstacles do not push).  Of the candidates measured on the reference
  workshop's 50 random held-out flights (seed 23; README, "Flight features"),
  it predicts the best gains best: Spearman +0.37 with the best step and -0.40
  with the best ``k_rep`` (an open line of sight wants a long step and a weak
  repulsion), against -0.31/+0.31 for ``clutter``, -0.03/-0.06 for A*'s detour
  ratio and +0.10/-0.10 for the segment's minimum clearance.
"""
from __future__ import annotations

from typing import Any, Mapping

import numpy as np

from .voxelgrid import grid
from .workshop import Workshop, load_workshop

#: how far from the straight segment a cell counts towards ``clutter`` (m)
CLUTTER_RADIUS_M = 1.0
#: the spacing of the points along the straight segment at which ``mean_clearance_m`` is taken (m)
CLEARANCE_STEP_M = 0.05
#: the distance beyond which an obstacle no longer counts towards ``mean_clearance_m`` (m)
CLEARANCE_CAP_M = 4.0
#: the feature names, in the order they are returned
FEATURE_NAMES = ("distance_m", "climb_m", "clutter", "mean_clearance_m")


def clutter(ws: Workshop, a, b, resolution: float | None = None, radius: float = CLUTTER_RADIUS_M) -> float:
    """The fraction of occupied cells among those whose centres lie within ``radius`` of segment ``a``-``b``.

    Only the cells in the segment's bounding box grown by ``radius`` are looked at (those are the only ones
    that can be that close).
    """
    g = grid(ws, resolution)
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    lo = np.floor((np.minimum(a, b) - radius - g.origin) / g.resolution).astype(int)
    hi = np.ceil((np.maximum(a, b) + radius - g.origin) / g.resolution).astype(int)
    lo, hi = np.clip(lo, 0, g.shape), np.clip(hi, 0, g.shape)
    if (hi <= lo).any():
        return 0.0
    # each axis's cell centres less the start, broadcast over the box (no N x 3 array of the cells)
    c = [(g.origin[i] + (np.arange(lo[i], hi[i]) + 0.5) * g.resolution - a[i]) for i in range(3)]
    x, y, z = c[0][:, None, None], c[1][None, :, None], c[2][None, None, :]
    ab = b - a
    denom = float(ab @ ab)
    t = np.zeros(1) if denom == 0 else np.clip((x * ab[0] + y * ab[1] + z * ab[2]) / denom, 0.0, 1.0)
    near = (x - t * ab[0]) ** 2 + (y - t * ab[1]) ** 2 + (z - t * ab[2]) ** 2 <= radius * radius
    if not near.any():
        return 0.0
    return float(g.occ[lo[0]:hi[0], lo[1]:hi[1], lo[2]:hi[2]][near].mean())


def mean_clearance(ws: Workshop, a, b, step: float = CLEARANCE_STEP_M, cap: float = CLEARANCE_CAP_M) -> float:
    """The mean of ``min(distance to the nearest obstacle, cap)`` over points every ``step`` (at most) along the
    segment from ``a`` to ``b``, both ends included."""
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    n = max(2, int(np.ceil(np.linalg.norm(b - a) / step)) + 1)
    return float(np.minimum(ws.distance(np.linspace(a, b, n)), cap).mean())


def flight_features(ws: Workshop, start=None, goal=None, resolution: float | None = None) -> dict[str, float]:
    """Every feature of :data:`FEATURE_NAMES` of the flight from ``start`` to ``goal`` (the workshop's own
    ends by default) in ``ws``."""
    a = np.asarray(ws.start if start is None else start, dtype=float).reshape(3)
    b = np.asarray(ws.goal if goal is None else goal, dtype=float).reshape(3)
    return {"distance_m": float(np.linalg.norm(b - a)), "climb_m": float(abs(b[2] - a[2])),
            "clutter": clutter(ws, a, b, resolution), "mean_clearance_m": mean_clearance(ws, a, b)}


def features(scenario: Mapping[str, Any], fixed: Mapping[str, Any]) -> dict[str, float]:
    """A campaign scenario's features (what rsm-tune calls ``target.features(scenario, fixed)``).

    Parameters
    ----------
    scenario : mapping
        The scenario's keys (``start``, ``goal``, optionally ``workshop`` and ``resolution``); missing ends are
        the workshop's own.
    fixed : mapping
        The campaign's fixed values (``workshop``, optionally ``resolution``); a scenario's keys win.

    Returns
    -------
    dict
        ``{name: float}`` for every name of :data:`FEATURE_NAMES`.
    """
    merged = {**dict(fixed), **{k: v for k, v in dict(scenario).items() if k != "name"}}
    if "workshop" not in merged:
        raise ValueError("params: 'workshop' (a path) is required")
    ws = merged["workshop"] if isinstance(merged["workshop"], Workshop) else load_workshop(merged["workshop"])
    return flight_features(ws, merged.get("start"), merged.get("goal"), merged.get("resolution"))
