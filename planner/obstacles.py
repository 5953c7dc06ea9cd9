"""A workshop's obstacles: boxes, vertical cylinders and triangle meshes; the obstacles a ``mesh``,
``world`` or ``map`` entry loads to (:mod:`planner.worlds`, :mod:`planner.movingai`) and their
``geometry:`` digest; the bounds they span and what of them the bounds keep.

A box may carry a ``clearance``: the safe height above its top that the UAV must keep while over its
footprint (paper constraint 5).  For planning, that clearance extends the box upwards.
"""
from __future__ import annotations

import hashlib
from dataclasses import dataclass, field
from pathlib import Path
from typing import Union

import numpy as np

from .errors import PlanInputError
from .workshopspec import _FILE_ENTRIES, _MeshSpec, _WorldSpec

#: triangles farther than this outside the bounds are left out (m)
OUTSIDE_KEPT = 2.0


@dataclass(frozen=True)
class Box:
    """An axis-aligned box obstacle; ``clearance`` is its safe height above the top."""

    name: str
    min: tuple[float, float, float]
    max: tuple[float, float, float]
    clearance: float = 0.0
    kind: str = "equipment"

    @property
    def top(self) -> float:
        return self.max[2]

    def distance(self, pts: np.ndarray) -> np.ndarray:
        """Euclidean distance from each point (N x 3) to the box (0 inside)."""
        lo, hi = np.asarray(self.min), np.asarray(self.max)
        d = np.maximum(np.maximum(lo - pts, pts - hi), 0.0)
        return np.sqrt((d * d).sum(axis=1))

    def over_footprint(self, pts: np.ndarray) -> np.ndarray:
        """True where a point lies over the box's vertical projection."""
        return ((pts[:, 0] >= self.min[0]) & (pts[:, 0] <= self.max[0])
                & (pts[:, 1] >= self.min[1]) & (pts[:, 1] <= self.max[1]))


@dataclass(frozen=True)
class Cylinder:
    """A vertical cylinder (a column) from ``z[0]`` to ``z[1]``."""

    name: str
    center: tuple[float, float]
    radius: float
    z: tuple[float, float]
    clearance: float = 0.0
    kind: str = "column"

    @property
    def top(self) -> float:
        return self.z[1]

    @property
    def min(self) -> tuple[float, float, float]:
        return (self.center[0] - self.radius, self.center[1] - self.radius, self.z[0])

    @property
    def max(self) -> tuple[float, float, float]:
        return (self.center[0] + self.radius, self.center[1] + self.radius, self.z[1])

    def distance(self, pts: np.ndarray) -> np.ndarray:
        """Euclidean distance from each point (N x 3) to the cylinder (0 inside)."""
        radial = np.maximum(np.hypot(pts[:, 0] - self.center[0], pts[:, 1] - self.center[1]) - self.radius, 0.0)
        vertical = np.maximum(np.maximum(self.z[0] - pts[:, 2], pts[:, 2] - self.z[1]), 0.0)
        return np.hypot(radial, vertical)

    def over_footprint(self, pts: np.ndarray) -> np.ndarray:
        return np.hypot(pts[:, 0] - self.center[0], pts[:, 1] - self.center[1]) <= self.radius


@dataclass(frozen=True, eq=False)
class Mesh:
    """Triangles (n x 3 x 3, metres, world frame) from a mesh file or a Gazebo world.

    ``closed`` marks a watertight surface: a point inside it is inside the obstacle (a cell inside
    is occupied); an open surface (a wall, a floor plate) is only its triangles.  Distances are to
    the triangles themselves (:func:`planner.sampling.triangle_rows`).  Two meshes are equal only
    when they are the same object (a loaded world is cached per file version, see
    :func:`load_workshop`).
    """

    name: str
    triangles: np.ndarray = field(repr=False)
    closed: bool = False
    source: str = ""
    kind: str = "mesh"
    clearance: float = 0.0

    @property
    def min(self) -> tuple[float, float, float]:
        return tuple(float(v) for v in self.triangles.reshape(-1, 3).min(axis=0))

    @property
    def max(self) -> tuple[float, float, float]:
        return tuple(float(v) for v in self.triangles.reshape(-1, 3).max(axis=0))

    @property
    def top(self) -> float:
        return self.max[2]

    def distance(self, pts: np.ndarray) -> np.ndarray:
        """Euclidean distance from each point (N x 3) to the triangles (0 inside a closed mesh)."""
        from .sampling import point_distances, triangle_rows

        pts = np.ascontiguousarray(np.atleast_2d(np.asarray(pts, dtype=float)))
        d = point_distances(pts, triangle_rows(self.triangles))
        return np.where(self.contains(pts), 0.0, d)

    def contains(self, pts: np.ndarray) -> np.ndarray:
        """True where a point (N x 3) lies inside the closed mesh (an odd number of triangles above it)."""
        pts = np.atleast_2d(np.asarray(pts, dtype=float))
        if not self.closed:
            return np.zeros(len(pts), dtype=bool)
        t = self.triangles
        a, b, c = t[:, 0], t[:, 1], t[:, 2]
        area = (b[:, 0] - a[:, 0]) * (c[:, 1] - a[:, 1]) - (c[:, 0] - a[:, 0]) * (b[:, 1] - a[:, 1])
        ok = area != 0
        a, b, c, area = a[ok], b[ok], c[ok], area[ok]
        out = np.zeros(len(pts), dtype=bool)
        for n, (x, y, z) in enumerate(pts + np.array([1.2345678e-7, 2.3456789e-7, 0.0])):
            u = ((b[:, 0] - x) * (c[:, 1] - y) - (c[:, 0] - x) * (b[:, 1] - y)) / area
            v = ((c[:, 0] - x) * (a[:, 1] - y) - (a[:, 0] - x) * (c[:, 1] - y)) / area
            w = 1 - u - v
            hit = (u >= 0) & (v >= 0) & (w >= 0)
            zs = u * a[:, 2] + v * b[:, 2] + w * c[:, 2]
            out[n] = np.count_nonzero(hit & (zs > z)) % 2 == 1
        return out

    def over_footprint(self, pts: np.ndarray) -> np.ndarray:
        return np.zeros(len(np.atleast_2d(pts)), dtype=bool)


Obstacle = Union[Box, Cylinder, Mesh]


def _file_obstacles(ob, folder: Path) -> tuple[list[Obstacle], float | None, tuple, tuple]:
    """The obstacles of one ``mesh``, ``world`` or ``map`` entry: (obstacles, floor, files, warnings)."""
    from . import movingai, worlds

    key = next(k for k in _FILE_ENTRIES if isinstance(ob, _FILE_ENTRIES[k]))
    path = (folder / getattr(ob, key)).resolve()
    if isinstance(ob, _MeshSpec):
        scale = (ob.scale,) * 3 if isinstance(ob.scale, (int, float)) else ob.scale
        parts = worlds.load_mesh(path, pose=ob.pose, scale=scale, name=ob.name or None,
                                check_unit="scale" not in ob.model_fields_set)
        scene = worlds.Scene(parts=tuple(parts), boxes=(), floor=None, files=(str(path),), warnings=())
    elif isinstance(ob, _WorldSpec):
        scene = worlds.load_scene(path, model_path=[str((folder / m).resolve()) for m in ob.model_path])
    elif path.suffix.lower() == movingai.VOXEL_SUFFIX:
        scene = movingai.load_voxel_map(path)
    else:
        scene = worlds.load_occupancy_map(path, height=ob.height)
    out: list[Obstacle] = [Box(name, tuple(lo), tuple(hi), 0.0, "map") for name, lo, hi in scene.boxes]
    out += [Mesh(part.name, np.ascontiguousarray(part.triangles, dtype=float), bool(part.closed), part.source)
            for part in scene.parts if len(part.triangles)]
    return out, scene.floor, tuple(scene.files), tuple(scene.warnings)


def _geometry_digest(obstacles: list[Obstacle], floor: float | None) -> str:
    """``geometry:<hex>``: SHA-256 of what a file loaded to (each obstacle's name, its triangles or box in the
    world frame, whether it is closed; the floor), not of its bytes."""
    h = hashlib.sha256(repr(floor).encode())
    for o in obstacles:
        h.update(f"\0{type(o).__name__}\0{o.name}\0".encode())
        if isinstance(o, Mesh):
            h.update(b"closed" if o.closed else b"open")
            h.update(np.ascontiguousarray(o.triangles, dtype="<f8").tobytes())
        else:
            h.update(np.asarray([*o.min, *o.max], dtype="<f8").tobytes())
    return f"geometry:{h.hexdigest()}"


def _extent(obstacles: list[Obstacle], floor: float | None, source: str) -> tuple[np.ndarray, np.ndarray]:
    """The bounds of the geometry (the floor, where a world has one, is their bottom)."""
    if not obstacles:
        raise PlanInputError(f"{source}: bounds: no obstacles to take the bounds from; give bounds")
    lo = np.min([o.min for o in obstacles], axis=0)
    hi = np.max([o.max for o in obstacles], axis=0)
    if floor is not None:
        lo[2] = min(floor, hi[2] - 1e-6)
    if np.any(hi - lo <= 0):
        raise PlanInputError(f"{source}: bounds: the geometry is flat; give bounds")
    return lo, hi


def _inside_bounds(obstacles: list[Obstacle], entries: list[int], lo, hi, source: str) -> list[Obstacle]:
    """Primitives must lie in the bounds, but a map's boxes are cut to them; triangles wholly outside them (by
    more than :data:`OUTSIDE_KEPT`) are left out, and a mesh left with none is dropped.  ``entries`` holds each
    obstacle's index among the file's ``obstacles``, for the message."""
    kept: list[Obstacle] = []
    for i, o in zip(entries, obstacles):
        if isinstance(o, Mesh):
            t = o.triangles
            keep = np.all(t.max(axis=1) >= lo - OUTSIDE_KEPT, axis=1) & np.all(t.min(axis=1) <= hi + OUTSIDE_KEPT,
                                                                              axis=1)
            if keep.all():
                kept.append(o)
            elif keep.any():
                kept.append(Mesh(o.name, np.ascontiguousarray(t[keep]), False, o.source))  # no longer closed
            continue
        if np.any(np.array(o.min) < lo - 1e-9) or np.any(np.array(o.max) > hi + 1e-9):
            if isinstance(o, Box) and o.kind == "map":
                kept.extend(_clipped(o, lo, hi))
                continue
            raise PlanInputError(f"{source}: obstacles[{i}] ('{o.name}'): lies outside the bounds")
        kept.append(o)
    return kept


def _clipped(box: Box, lo, hi) -> list[Box]:
    """A map's box cut to the bounds (nothing when none of it is inside).  Every point in the bounds keeps its
    distance to the box: its nearest point of the box lies in the bounds too."""
    a, b = np.maximum(box.min, lo), np.minimum(box.max, hi)
    if np.any(b - a <= 1e-9):
        return []
    return [Box(box.name, tuple(map(float, a)), tuple(map(float, b)), box.clearance, box.kind)]
