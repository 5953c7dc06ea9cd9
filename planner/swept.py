"""The predicted moving obstacles as static boxes, for OMPL's validity checks (issue 40's RRTConnect with
replanning, :mod:`planner.receding`).

RRTConnect grows a tree from the goal as well as from the start, so a state has no time of arrival to check a
moving obstacle at.  The receding-horizon loop therefore hands it, as extra static obstacles, each predicted
obstacle's *sweep*: the axis-aligned box that bounds every place it takes in the prediction.  A prediction
(:func:`planner.receding.predicted`) moves at constant velocity from displacement d0 to d1 over the horizon and
then stays still, and between trajectory rows every motion is linear, so the box ``[lo + min(rows),
hi + max(rows)]`` (``lo``, ``hi``: the shape's bounds at its declared position, a box's, a cylinder's or a
mesh's; ``rows``: the trajectory's displacements) holds the obstacle at every moment from the plan's start on.
A path that keeps ``reach`` (the UAV radius plus ``dynamic_margin_m``) from every sweep keeps it from the
predicted obstacles at every moment, whenever the UAV flies it: no timing is assumed.

The checks (:class:`Sweeps`): a state keeps ``reach`` from every box (exact box distances); a motion a-b is
sampled every ``SPACING`` (``n = ceil(|b - a| / SPACING)`` equal pieces of length h), and passes when every
piece's bound ``(d_i + d_(i+1) - h) / 2`` (the distance to a set is 1-Lipschitz along the segment) keeps
``reach``: a motion that passes keeps it at every point, and one is refused only when it comes within
``h / 2 <= 1 cm`` of ``reach``.
"""
from __future__ import annotations

import math

import numpy as np

#: the sample spacing of a motion check (m)
SPACING = 0.02


class Sweeps:
    """Boxes ``lo``/``hi`` (K x 3) that states and motions must keep ``reach`` from (see the module docstring)."""

    def __init__(self, lo: np.ndarray, hi: np.ndarray, reach: float):
        self.lo = np.asarray(lo, dtype=float).reshape(-1, 3)
        self.hi = np.asarray(hi, dtype=float).reshape(-1, 3)
        self.reach = float(reach)

    @classmethod
    def of(cls, moving, reach: float) -> "Sweeps":
        """The sweeps of moving obstacles ``moving`` (each with ``bounds()`` and ``trajectory`` rows)."""
        lo, hi = [], []
        for ob in moving:
            b0, b1 = ob.bounds()
            d = np.asarray(ob.trajectory, dtype=float)[:, 1:]
            lo.append(b0 + d.min(axis=0))
            hi.append(b1 + d.max(axis=0))
        return cls(np.asarray(lo).reshape(-1, 3), np.asarray(hi).reshape(-1, 3), reach)

    def distance(self, pts) -> np.ndarray:
        """The least distance of each point (N x 3) to the boxes (0 inside; inf without boxes)."""
        pts = np.atleast_2d(np.asarray(pts, dtype=float))
        if not len(self.lo):
            return np.full(len(pts), np.inf)
        gap = np.maximum(np.maximum(self.lo[None] - pts[:, None], pts[:, None] - self.hi[None]), 0.0)
        return np.sqrt((gap * gap).sum(axis=2)).min(axis=1)

    def state(self, p) -> bool:
        """Whether point ``p`` keeps ``reach`` from every box."""
        return bool(self.distance([p])[0] >= self.reach)

    def segment(self, a, b) -> bool:
        """Whether every point of segment a-b keeps ``reach`` from every box (the sampled bound)."""
        if not len(self.lo):
            return True
        a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
        length = float(np.linalg.norm(b - a))
        n = max(1, int(math.ceil(length / SPACING)))
        d = self.distance(a + np.linspace(0.0, 1.0, n + 1)[:, None] * (b - a))
        return bool(np.all((d[:-1] + d[1:] - length / n) / 2.0 >= self.reach))
