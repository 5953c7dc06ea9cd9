"""Post-processing for paper constraint 6 (maximum pitch angle).

When a segment climbs or descends more steeply than ``max_pitch_deg``, the
lower of its two points is raised until the segment's pitch equals the limit,
as the paper describes; raising one point can make the previous or next segment
too steep, so passes repeat until nothing changes.  The start and goal points
are never moved, and a raise whose new segments would not be collision-free is
not made: such segments stay too steep and are counted as pitch violations in
the metrics.
"""
from __future__ import annotations

import math
from typing import Callable

import numpy as np


def dedupe(path: np.ndarray, tol: float = 1e-9) -> np.ndarray:
    """Remove consecutive repeated points."""
    keep = [0]
    for i in range(1, len(path)):
        if np.linalg.norm(path[i] - path[keep[-1]]) > tol:
            keep.append(i)
    if keep[-1] != len(path) - 1:
        keep[-1] = len(path) - 1
    return path[keep]


def raise_pitch(path: np.ndarray, max_pitch_deg: float,
                clear: Callable[[np.ndarray, np.ndarray], bool]) -> tuple[np.ndarray, int]:
    """Raise the lower point of every too-steep segment.

    Parameters
    ----------
    path : (N, 3) array
    max_pitch_deg : float
        The pitch limit, degrees.
    clear : callable
        ``clear(p, q)`` is True when the segment p-q is collision-free.

    Returns
    -------
    path : (M, 3) array
        The raised path, with repeated points removed.
    raised : int
        How many raises were made.
    """
    path = np.array(path, dtype=float)
    tan_max = math.tan(math.radians(max_pitch_deg))
    last = len(path) - 1
    raised = 0
    for _ in range(4 * len(path) + 4):
        changed = False
        for i in range(last):
            a, b = path[i], path[i + 1]
            horiz = math.hypot(b[0] - a[0], b[1] - a[1])
            dz = b[2] - a[2]
            if abs(dz) <= tan_max * horiz + 1e-9:
                continue
            lo, hi = (i, i + 1) if dz > 0 else (i + 1, i)
            if lo in (0, last):
                continue
            cand = path[lo].copy()
            cand[2] = path[hi, 2] - tan_max * horiz
            if clear(path[lo - 1], cand) and clear(cand, path[lo + 1]):
                path[lo] = cand
                raised += 1
                changed = True
        if not changed:
            break
    return dedupe(path), raised
