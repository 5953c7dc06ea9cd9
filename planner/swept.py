"""The predicted moving obstacles as static boxes, for OMPL's validity checks (issue 40's RRTConnect with
replanning, :mod:`planner.receding`).

RRTConnect grows a tree from the goal as well as from the start, so a state has no time of arrival to check a
moving obstacle at.  What a state does have is an *earliest* time: the UAV flies each plan from its start point
``p0`` at ``speed`` without hovering, so it cannot be at x before ``tau(x) = |x - p0| / speed`` (seconds from
the plan's start).  A prediction (:func:`planner.receding.predicted`) moves at constant velocity from
displacement d0 (at 0) to d1 (at the horizon H) and then stays still, so every place it takes from tau on lies
in the box

    ``A(tau) = [lo + min(d(tau), d1), hi + max(d(tau), d1)]``,  ``d(tau) = d0 + (d1 - d0) min(tau, H) / H``

(``lo``, ``hi``: the shape's bounds at its declared position, a box's, a cylinder's or a mesh's; between d(tau)
and d1 the motion is linear).  A state x is valid when ``g(x) = dist(x, A(tau(x)))`` keeps ``reach`` (the UAV
radius plus ``dynamic_margin_m``) for every predicted obstacle: then, whenever the UAV is at x, it keeps
``reach`` from the prediction.  A path of valid points is safe against the prediction at every moment, flown
at ``speed`` from ``p0``, whatever its length.  (With tau taken as 0 everywhere this is the obstacle's whole
sweep; the earliest time frees the places the obstacle leaves before the UAV can be there, the goal among them
when a person walks through it now.)  A trajectory that is not of that form (not two rows from 0) is taken as
its whole sweep, ``[lo + min(rows), hi + max(rows)]``, at every time.

``g`` is ``(1 + w / speed)``-Lipschitz (w: the largest predicted speed): moving x by e moves the box's faces by
at most ``w e / speed``.  A motion a-b is sampled in ``n = ceil(|b - a| (1 + w / speed) / SPACING)`` equal pieces
of length h and passes when every piece's bound ``(g_i + g_(i+1) - (1 + w / speed) h) / 2`` keeps ``reach``: a
motion that passes keeps it at every point, and one is refused only when it comes within ``SPACING / 2 = 1 cm``
of ``reach``.
"""
from __future__ import annotations

import math

import numpy as np

#: the sample spacing of a motion check, in the Lipschitz bound's units (m)
SPACING = 0.02


class Sweeps:
    """Predicted obstacles that states and motions must keep ``reach`` from (see the module docstring): bounds
    ``lo``/``hi`` (K x 3) displaced from ``d0`` to ``d1`` (K x 3) over ``horizon`` (K) seconds, seen from a plan
    that starts at ``p0`` flown at ``speed``."""

    def __init__(self, lo, hi, d0, d1, horizon, reach: float, p0, speed: float):
        self.lo, self.hi, self.d0, self.d1 = (np.asarray(a, dtype=float).reshape(-1, 3) for a in (lo, hi, d0, d1))
        self.horizon = np.asarray(horizon, dtype=float).reshape(-1)
        self.reach, self.p0, self.speed = float(reach), np.asarray(p0, dtype=float).reshape(3), float(speed)
        w = np.linalg.norm(self.d1 - self.d0, axis=1) / self.horizon if len(self.horizon) else np.zeros(0)
        self.rate = 1.0 + float(w.max(initial=0.0)) / self.speed

    @classmethod
    def of(cls, moving, reach: float, p0, speed: float) -> "Sweeps":
        """The predicted obstacles ``moving`` (each with ``bounds()`` and ``trajectory`` rows) from ``p0``."""
        out = [[], [], [], [], []]
        for ob in moving:
            lo, hi = ob.bounds()
            rows = np.asarray(ob.trajectory, dtype=float)
            if len(rows) == 2 and rows[0, 0] == 0.0:
                parts = (lo, hi, rows[0, 1:], rows[1, 1:], rows[1, 0])
            else:  # its whole sweep, at every time
                parts = (lo + rows[:, 1:].min(axis=0), hi + rows[:, 1:].max(axis=0), np.zeros(3), np.zeros(3), 1.0)
            for k, v in enumerate(parts):
                out[k].append(v)
        return cls(*out, reach, p0, speed)

    def boxes(self, pts) -> tuple[np.ndarray, np.ndarray]:
        """The boxes ``A(tau(x))`` (N x K x 3, min and max) each point (N x 3) must keep ``reach`` from."""
        pts = np.atleast_2d(np.asarray(pts, dtype=float))
        f = np.minimum(np.linalg.norm(pts - self.p0, axis=1)[:, None] / self.speed / self.horizon[None], 1.0)
        d = self.d0[None] + f[:, :, None] * (self.d1 - self.d0)[None]
        return self.lo[None] + np.minimum(d, self.d1[None]), self.hi[None] + np.maximum(d, self.d1[None])

    def distance(self, pts) -> np.ndarray:
        """``g``: the least distance of each point (N x 3) to its boxes (0 inside; inf without obstacles)."""
        pts = np.atleast_2d(np.asarray(pts, dtype=float))
        if not len(self.lo):
            return np.full(len(pts), np.inf)
        lo, hi = self.boxes(pts)
        gap = np.maximum(np.maximum(lo - pts[:, None], pts[:, None] - hi), 0.0)
        return np.sqrt((gap * gap).sum(axis=2)).min(axis=1)

    def state(self, p) -> bool:
        """Whether point ``p`` keeps ``reach`` from every predicted obstacle."""
        return bool(self.distance([p])[0] >= self.reach)

    def segment(self, a, b) -> bool:
        """Whether every point of segment a-b keeps ``reach`` (the sampled bound of the module docstring)."""
        if not len(self.lo):
            return True
        a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
        length = float(np.linalg.norm(b - a))
        n = max(1, int(math.ceil(length * self.rate / SPACING)))
        d = self.distance(a + np.linspace(0.0, 1.0, n + 1)[:, None] * (b - a))
        return bool(np.all((d[:-1] + d[1:] - self.rate * length / n) / 2.0 >= self.reach))
