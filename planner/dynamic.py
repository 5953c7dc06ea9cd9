"""Moving obstacles and time along a path (issue 40): the workshop's ``moving:`` entries, timed paths and the
exact check of a timed path against the moving obstacles.

A moving obstacle is a box, a vertical cylinder or a mesh (``{mesh: FILE, pose, scale, name}``, its triangles
as one obstacle), declared where a static one would be, plus a
``trajectory`` ``[[t, dx, dy, dz], ...]``: its displacement from the declared position at time ``t``
seconds, linear between the rows, the first row's displacement before its time.  ``repeat`` says what
follows the last row: ``once`` (it stays there), ``loop`` (the rows again from the first, which needs the
last displacement equal to the first: the obstacle would otherwise jump) or ``pingpong`` (the rows
backwards, then forwards again).  Its ``clearance`` extends it upwards, as a static obstacle's does
for planning; here it counts as part of the obstacle everywhere (the safe intervals and
``min_dynamic_clearance_m``).  A moving mesh's distance at time t is the declared mesh's at ``p - d(t)`` (0
inside a closed one), a distance to a set like the others', so the check below holds for it unchanged; the safe
intervals take its bounds, as they take a cylinder's.

The UAV flies its path at the workshop's ``speed_mps`` (default 1 m/s), from t = 0, and may hover.
A timed path is waypoints with one time each, non-decreasing; a wait is two waypoints at one place.

Exact safety between samples (:func:`clearance_bound`): for one obstacle with shape S and displacement
d(t), the distance of the UAV's centre p(t) to it is ``f(t) = dist(p(t) - d(t), S)``; a distance to a
set is 1-Lipschitz, so ``|f(a) - f(b)| <= |(p(a) - p(b)) - (d(a) - d(b))| <= (v + w) |a - b|`` with v
the UAV's and w the obstacle's largest speed.  On a piece [a, b] of the flight, every moment is
therefore at least ``(f(a) + f(b) - (v + w)(b - a)) / 2`` away (the least value of a function that
falls at most at that rate from both ends), the same bound the static segment check uses with the
relative speed in place of 1.  The check samples the flight at ``SPACING / (v + w)`` seconds (2 cm of
relative motion) and halves every piece whose bound does not keep the radius, down to a slack of
``RESOLVED_M``; a flight it passes keeps the radius at every moment, up to that slack.
"""
from __future__ import annotations

import math
import re
from dataclasses import dataclass
from typing import Any, Literal, Union

import numpy as np
from pydantic import Field, ValidationError, model_validator

from .errors import PlanInputError
from .obstacles import Mesh
from .workshop import Box, Cylinder, _BoxSpec, _CylinderSpec, _field_name
from .workshopspec import _MeshSpec

#: the most moving obstacles a workshop may declare, and the most rows a trajectory may hold
MAX_MOVING = 1_000
MAX_ROWS = 100_000
#: relative motion between two samples of the exact check (m), and the slack it refines pieces down to (m)
SPACING = 0.02
RESOLVED_M = 1e-6
#: displacement rows a swept-bounds computation may unroll (periodic obstacles) before it takes the whole range
MAX_BREAKPOINTS = 2_000_000


class _Moving:
    """The fields a moving entry adds to a box or a cylinder, and their checks."""

    @model_validator(mode="after")
    def _trajectory(self):
        rows = self.trajectory
        if rows[0][0] < 0:
            raise ValueError(f"trajectory[0]: t = {rows[0][0]:g} is before 0 (the flight starts at t = 0)")
        for i in range(1, len(rows)):
            if not rows[i][0] > rows[i - 1][0]:
                raise ValueError(f"trajectory[{i}]: t = {rows[i][0]:g} is not after the row before "
                                 f"({rows[i - 1][0]:g}); times must increase strictly")
        if self.repeat != "once" and len(rows) < 2:
            raise ValueError(f"repeat: {self.repeat} needs at least two trajectory rows")
        if self.repeat == "loop" and tuple(rows[0][1:]) != tuple(rows[-1][1:]):
            raise ValueError("repeat: loop needs the last row's displacement equal to the first's (else the obstacle "
                             "would jump back); add a row that returns, or use pingpong")
        return self


_Row = tuple[float, float, float, float]
_Trajectory = list[_Row]


class _MovingBox(_Moving, _BoxSpec):
    trajectory: _Trajectory = Field(min_length=1, max_length=MAX_ROWS)
    repeat: Literal["once", "loop", "pingpong"] = "once"


class _MovingCylinder(_Moving, _CylinderSpec):
    trajectory: _Trajectory = Field(min_length=1, max_length=MAX_ROWS)
    repeat: Literal["once", "loop", "pingpong"] = "once"


class _MovingMesh(_Moving, _MeshSpec):
    trajectory: _Trajectory = Field(min_length=1, max_length=MAX_ROWS)
    repeat: Literal["once", "loop", "pingpong"] = "once"




@dataclass(frozen=True)
class MovingObstacle:
    """A box, cylinder or mesh (``shape``, at its declared position, a box's or cylinder's clearance folded into
    its top) that moves by ``trajectory`` rows ``(t, dx, dy, dz)`` and ``repeat`` (see the module docstring)."""

    shape: Union[Box, Cylinder, Mesh]
    trajectory: tuple[tuple[float, float, float, float], ...]
    repeat: str = "once"

    @property
    def name(self) -> str:
        return self.shape.name

    @property
    def period(self) -> float:
        """The length of one cycle after the first row (0 for ``once``)."""
        span = self.trajectory[-1][0] - self.trajectory[0][0]
        return 0.0 if self.repeat == "once" else span * (2.0 if self.repeat == "pingpong" else 1.0)

    @property
    def end_time(self) -> float:
        """The last row's time."""
        return float(self.trajectory[-1][0])

    @property
    def max_speed(self) -> float:
        """The largest speed (m/s) between two rows (the bound of the exact check)."""
        rows = np.asarray(self.trajectory, dtype=float)
        if len(rows) < 2:
            return 0.0
        return float(np.max(np.linalg.norm(np.diff(rows[:, 1:], axis=0), axis=1) / np.diff(rows[:, 0])))

    def local_time(self, t) -> np.ndarray:
        """Times ``t`` mapped into the trajectory's rows (the cycle for loop and pingpong)."""
        t = np.asarray(t, dtype=float)
        t0, span = self.trajectory[0][0], self.trajectory[-1][0] - self.trajectory[0][0]
        if self.repeat == "once" or span <= 0:
            return t
        u = np.maximum(t - t0, 0.0)
        if self.repeat == "loop":
            return t0 + np.mod(u, span)
        v = np.mod(u, 2.0 * span)
        return t0 + np.where(v <= span, v, 2.0 * span - v)

    def displacement(self, t) -> np.ndarray:
        """The displacement (N x 3) at times ``t`` (N)."""
        rows = np.asarray(self.trajectory, dtype=float)
        tau = np.atleast_1d(self.local_time(t))
        return np.stack([np.interp(tau, rows[:, 0], rows[:, 1 + k]) for k in range(3)], axis=1)

    def distance(self, pts: np.ndarray, t) -> np.ndarray:
        """Distance from each point (N x 3) at its time (N) to the obstacle's surface (0 inside; a mesh's compiled,
        :func:`planner.dynamic_kernels.mesh_distances`)."""
        q = np.atleast_2d(np.asarray(pts, dtype=float)) - self.displacement(t)
        if not isinstance(self.shape, Mesh):
            return self.shape.distance(q)
        from .dynamic_kernels import mesh_distances
        from .sampling import triangle_rows

        if "_rows" not in self.__dict__:  # a frozen dataclass: cached beside its fields
            self.__dict__["_rows"] = triangle_rows(self.shape.triangles)
        return mesh_distances(np.ascontiguousarray(q), self.__dict__["_rows"], bool(self.shape.closed))

    def bounds(self) -> tuple[np.ndarray, np.ndarray]:
        """The shape's axis-aligned bounds at its declared position."""
        return np.asarray(self.shape.min, dtype=float), np.asarray(self.shape.max, dtype=float)

    def breakpoints(self, horizon: float) -> np.ndarray | None:
        """Every time in [0, horizon] where the motion turns (rows, unrolled over the cycles), or None when
        there are more than :data:`MAX_BREAKPOINTS`."""
        times = np.asarray([r[0] for r in self.trajectory], dtype=float)
        if self.repeat == "once" or self.period <= 0:
            return times[times <= horizon]
        cycles = int(math.ceil(max(horizon - times[0], 0.0) / self.period)) + 1
        if cycles * len(times) * 2 > MAX_BREAKPOINTS:
            return None
        rel = times - times[0]
        one = rel if self.repeat == "loop" else np.concatenate([rel, 2.0 * rel[-1] - rel])
        out = (times[0] + np.arange(cycles)[:, None] * self.period + one[None, :]).ravel()
        return out[out <= horizon]

    def whole_range(self) -> tuple[np.ndarray, np.ndarray]:
        """The bounds of every place it will ever be from its last row on (the last place for once)."""
        lo, hi = self.bounds()
        rows = np.asarray(self.trajectory, dtype=float)[:, 1:]
        d = rows[-1:] if self.repeat == "once" else rows
        return lo + d.min(axis=0), hi + d.max(axis=0)


@dataclass(frozen=True)
class Dynamics:
    """A workshop's moving obstacles, the UAV's speed, the time step of the safe intervals and their margin."""

    moving: tuple[MovingObstacle, ...] = ()
    speed_mps: float = 1.0
    time_step_s: float = 0.1
    margin_m: float = 0.0


def _entry_error(source: str, i: int, exc: ValidationError) -> PlanInputError:
    err = exc.errors()[0]
    loc = list(err["loc"])
    msg = err["msg"].removeprefix("Value error, ")
    if err["type"] == "extra_forbidden":
        msg = "unknown key"
    field = _field_name(tuple(loc))
    if field == "(top level)" and re.match(r"(trajectory\[\d+\]|repeat): ", msg):  # a check across the fields
        field, msg = msg.split(": ", 1)
    return PlanInputError(f"{source}: moving[{i}]{'' if field == '(top level)' else '.' + field}: {msg}")


def parse_dynamics(entries: Any, source: str, speed_mps: float, time_step_s: float, margin_m: float,
                   folder=None) -> Dynamics:
    """Validate a workshop's ``moving`` entries (see the module docstring) into :class:`Dynamics`; a mesh
    entry's file is relative to ``folder`` (default: the working directory).

    Raises
    ------
    PlanInputError
        Naming the source and the field (``moving[i].trajectory[j]``, ``moving[i].repeat``, ``moving[i].mesh``
        for a file that does not load, ...).
    """
    if not isinstance(entries, list):
        raise PlanInputError(f"{source}: moving: must be a list of obstacles with a trajectory")
    if len(entries) > MAX_MOVING:
        raise PlanInputError(f"{source}: moving: {len(entries):,} entries, more than {MAX_MOVING:,}")
    out = []
    for i, entry in enumerate(entries):
        if not isinstance(entry, dict):
            raise PlanInputError(f"{source}: moving[{i}]: must be a mapping (a box or a cylinder with a trajectory)")
        if not ({"min", "max"} <= set(entry) or {"center", "radius", "z"} <= set(entry) or "mesh" in entry):
            raise PlanInputError(f"{source}: moving[{i}]: give min and max (a box), center, radius and z "
                                 "(a cylinder) or mesh (a file), and a trajectory (a moving obstacle is a box, a "
                                 "cylinder or a mesh)")
        if "trajectory" not in entry:
            raise PlanInputError(f"{source}: moving[{i}].trajectory: missing ([[t, dx, dy, dz], ...])")
        kind = _MovingMesh if "mesh" in entry else _MovingCylinder if "center" in entry else _MovingBox
        try:
            spec = kind.model_validate(entry)
        except ValidationError as exc:
            raise _entry_error(source, i, exc) from None
        if isinstance(spec, _MovingMesh):
            shape = _moving_mesh(spec, folder, f"{source}: moving[{i}].mesh")
        elif isinstance(spec, _MovingBox):
            shape = Box(spec.name, spec.min, (*spec.max[:2], spec.max[2] + spec.clearance), 0.0, spec.kind)
        else:
            shape = Cylinder(spec.name, spec.center, spec.radius, (spec.z[0], spec.z[1] + spec.clearance), 0.0,
                             spec.kind)
        out.append(MovingObstacle(shape, tuple(tuple(float(v) for v in r) for r in spec.trajectory), spec.repeat))
    return Dynamics(tuple(out), float(speed_mps), float(time_step_s), float(margin_m))


def _moving_mesh(spec: _MovingMesh, folder, where: str) -> Mesh:
    """A moving mesh entry's triangles (world frame, at its declared pose) as one Mesh, closed when every part is."""
    from pathlib import Path

    from . import worlds

    path = (Path(folder) if folder is not None else Path.cwd()) / spec.mesh
    scale = (spec.scale,) * 3 if isinstance(spec.scale, (int, float)) else spec.scale
    try:
        parts = worlds.load_mesh(path.resolve(), pose=spec.pose, scale=scale, name=spec.name or None,
                                 check_unit="scale" not in spec.model_fields_set)
    except PlanInputError as exc:
        raise PlanInputError(f"{where}: {exc}") from None
    tris = np.ascontiguousarray(np.concatenate([p.triangles for p in parts]), dtype=float)
    return Mesh(spec.name or path.stem, tris, all(p.closed for p in parts), str(path.resolve()))


def timed(path: np.ndarray, speed: float) -> np.ndarray:
    """The times of a path flown at ``speed`` from t = 0, without waits."""
    path = np.atleast_2d(np.asarray(path, dtype=float))
    return np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(path, axis=0), axis=1)) / speed])


def position(path: np.ndarray, times: np.ndarray, t) -> np.ndarray:
    """Where a timed path is at times ``t`` (N x 3): linear between waypoints, at the last after the end."""
    t = np.atleast_1d(np.asarray(t, dtype=float))
    return np.stack([np.interp(t, times, path[:, k]) for k in range(3)], axis=1)


def _top_speed(path: np.ndarray, times: np.ndarray) -> float:
    dt = np.diff(times)
    d = np.linalg.norm(np.diff(path, axis=0), axis=1)
    if np.any((dt <= 0) & (d > 0)):
        raise ValueError("a timed path moves in no time")
    return float(np.max(np.where(dt > 0, d / np.where(dt > 0, dt, 1.0), 0.0))) if len(dt) else 0.0


def clearance_bound(path: np.ndarray, times: np.ndarray, ob: MovingObstacle, radius: float
                    ) -> tuple[float, float]:
    """(least sampled distance, certified lower bound of the distance at every moment) of a timed path to one
    moving obstacle, over the flight [times[0], times[-1]] (the Lipschitz argument of the module docstring).

    The lower bound is refined (pieces halved) wherever it is under ``radius``, until the piece's slack is
    under :data:`RESOLVED_M`; so it is at least ``radius - RESOLVED_M`` wherever the true distance keeps
    ``radius``.
    """
    path, times = np.asarray(path, dtype=float), np.asarray(times, dtype=float)
    rate = _top_speed(path, times) + ob.max_speed
    t0, t1 = float(times[0]), float(times[-1])
    if rate == 0.0 or t1 <= t0:
        d = float(ob.distance(path[:1], [t0])[0])
        return d, d
    n = max(1, int(math.ceil((t1 - t0) * rate / SPACING)))
    ts = np.linspace(t0, t1, n + 1)

    def f(t):
        return ob.distance(position(path, times, t), t)

    d = f(ts)
    sampled = float(d.min())
    a, b, da, db = ts[:-1], ts[1:], d[:-1], d[1:]
    lower = np.inf
    while len(a):
        lb = (da + db - rate * (b - a)) / 2.0
        done = (lb >= radius) | (rate * (b - a) / 2.0 <= RESOLVED_M)
        if done.any():
            lower = min(lower, float(lb[done].min()))
        a, b, da, db = a[~done], b[~done], da[~done], db[~done]
        if not len(a):
            break
        m = (a + b) / 2.0
        dm = f(m)
        sampled = min(sampled, float(dm.min()))
        a, b = np.concatenate([a, m]), np.concatenate([m, b])
        da, db = np.concatenate([da, dm]), np.concatenate([dm, db])
    return sampled, min(lower, sampled)


def dynamic_metrics(path: np.ndarray, times: np.ndarray, dyn: Dynamics, radius: float,
                    near_miss_m: float | None = None) -> dict:
    """``arrival_s``, ``wait_s``, ``min_dynamic_clearance_m`` (the least distance of the UAV's centre to a moving
    obstacle's surface over the flight, sampled as :func:`clearance_bound` does), ``dynamic_collision`` (1
    when the certified bound falls under the radius by more than :data:`RESOLVED_M`, else 0) and ``collisions``
    (the moving obstacles whose certified bound does, so that every flight among moving obstacles has it, a
    plan told the trajectories as well as one flown blind); with ``near_miss_m``, ``near_misses`` too (the
    other obstacles it passes within ``near_miss_m`` of the radius).  The receding-horizon simulation's
    metrics are these (:func:`planner.receding.simulate`)."""
    path, times = np.atleast_2d(np.asarray(path, dtype=float)), np.asarray(times, dtype=float)
    still = np.linalg.norm(np.diff(path, axis=0), axis=1) <= 1e-12
    sampled, lower = [], []
    for ob in dyn.moving:
        s, lo = clearance_bound(path, times, ob, radius)
        sampled.append(s)
        lower.append(lo)
    least = min(sampled) if sampled else 1e9
    hit = [lo < radius - RESOLVED_M for lo in lower]
    out = {"arrival_s": float(times[-1]), "wait_s": float(np.diff(times)[still].sum()) if len(still) else 0.0,
           "min_dynamic_clearance_m": float(least), "dynamic_collision": int(any(hit)), "collisions": float(sum(hit))}
    if near_miss_m is not None:
        out["near_misses"] = sum(not h and s < radius + near_miss_m for h, s in zip(hit, sampled))
    return out
