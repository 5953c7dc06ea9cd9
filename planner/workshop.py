"""Workshop maps: loading and validating the YAML file, and the voxel grid.

A workshop is a box of space with axis-aligned box obstacles (machine tools,
racks, conveyors, beams) and vertical cylinders (columns).  A box may carry a
``clearance``: the safe height above its top that the UAV must keep while over
its footprint (paper constraint 5).  For planning, that clearance extends the
box upwards.

The grid (:func:`grid`) holds, for all cells at once:

* ``occ``: cells that overlap an obstacle (its clearance zone included), for the
  obstacle density of the variable step;
* ``edt``: the exact Euclidean distance (metres) from each cell centre to the
  nearest obstacle surface, computed from the boxes and cylinders themselves
  (each extended upwards by its clearance; :func:`planner.sampling.centre_distances`);
* ``free``: the cells a UAV centre may use: ``edt(c) >= radius`` with the centre
  in the altitude band.  Moves between cells are checked separately and
  exactly: a segment is clear when, on every piece of at most one cell, the
  Lipschitz bound ``(d_a + d_b - length) / 2`` of the distance keeps the radius
  (:func:`planner.search.segment_clear`; A*'s unit moves use the same bound on
  the centres' distances).  A clear segment is provably safe, and the check
  refuses only segments that come within half a cell of the radius.
* ``density(sense_radius)``: the fraction of occupied cells in a cube of side
  ``2 * sense_radius`` around each cell (a box filter), for the variable step.

Built grids are cached per process, keyed by the file's content and the
resolution, so a campaign worker builds each map once.
"""
from __future__ import annotations

import hashlib
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Annotated, Any, Optional, Union

import numpy as np
import yaml
from pydantic import AfterValidator, BaseModel, ConfigDict, Discriminator, Field, Tag, ValidationError, model_validator
from scipy import ndimage

from .errors import PlanInputError, read_yaml

DEFAULT_MAX_VOXELS = 20_000_000
#: the largest ``max_voxels`` a workshop may set: a grid holds some 20 bytes a voxel over its fields (4 GB here);
#: a file asking for 10^12 voxels met numpy's MemoryError instead of an input error
MAX_VOXELS = 200_000_000
#: the most entries a workshop's ``obstacles`` list may hold (a mesh, a world or a map is one entry): each
#: box or cylinder is rasterised on its own, so 200,000 of them (an anchor repeated in YAML) took minutes
MAX_OBSTACLES = 10_000
#: triangles farther than this outside the bounds are left out (m)
OUTSIDE_KEPT = 2.0


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True, allow_inf_nan=False)


class _Bounds(_Strict):
    min: tuple[float, float, float]
    max: tuple[float, float, float]

    @model_validator(mode="after")
    def _ordered(self):
        for axis, lo, hi in zip("xyz", self.min, self.max):
            if lo >= hi:
                raise ValueError(f"min >= max on axis {axis} ({lo:g} >= {hi:g})")
        return self


class _Uav(_Strict):
    radius: float = Field(gt=0)


class _Altitude(_Strict):
    min: float
    max: float

    @model_validator(mode="after")
    def _ordered(self):
        if self.min >= self.max:
            raise ValueError(f"min >= max ({self.min:g} >= {self.max:g})")
        return self


class _BoxSpec(_Strict):
    name: str
    min: tuple[float, float, float]
    max: tuple[float, float, float]
    clearance: float = Field(default=0.0, ge=0)
    kind: str = "equipment"

    @model_validator(mode="after")
    def _ordered(self):
        for axis, lo, hi in zip("xyz", self.min, self.max):
            if lo >= hi:
                raise ValueError(f"min >= max on axis {axis}")
        return self


class _CylinderSpec(_Strict):
    name: str
    center: tuple[float, float]
    radius: float = Field(gt=0)
    z: tuple[float, float]
    clearance: float = Field(default=0.0, ge=0)
    kind: str = "column"

    @model_validator(mode="after")
    def _ordered(self):
        if self.z[0] >= self.z[1]:
            raise ValueError("z[0] >= z[1]")
        return self


def _no_nul(text: str) -> str:
    if "\0" in text:
        raise ValueError(f"{text!r}: a file name with a NUL byte")
    return text


#: a file or folder name in a workshop (a NUL byte in one made pathlib raise ValueError)
_PathText = Annotated[str, AfterValidator(_no_nul)]


class _MeshSpec(_Strict):
    mesh: _PathText
    name: str = ""
    pose: tuple[float, float, float, float, float, float] = (0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
    scale: Union[float, tuple[float, float, float]] = 1.0


class _WorldSpec(_Strict):
    world: _PathText
    model_path: list[_PathText] = Field(default_factory=list)


class _MapSpec(_Strict):
    map: _PathText
    height: float = Field(default=2.0, gt=0)


#: the keys that make an obstacle entry a file of geometry, and their specs
_FILE_ENTRIES = {"mesh": _MeshSpec, "world": _WorldSpec, "map": _MapSpec}


def _obstacle_kind(value) -> str:
    """A cylinder has a centre; anything else is validated as a box (so errors speak of the right shape)."""
    if isinstance(value, dict):
        for key in _FILE_ENTRIES:
            if key in value:
                return key
    return "cylinder" if isinstance(value, dict) and "center" in value else "box"


_Entry = Annotated[Union[Annotated[_BoxSpec, Tag("box")], Annotated[_CylinderSpec, Tag("cylinder")],
                         Annotated[_MeshSpec, Tag("mesh")], Annotated[_WorldSpec, Tag("world")],
                         Annotated[_MapSpec, Tag("map")]], Discriminator(_obstacle_kind)]


class _WorkshopSpec(_Strict):
    name: str = ""
    bounds: Optional[_Bounds] = None
    resolution: float = Field(default=0.25, gt=0)
    uav: _Uav = _Uav(radius=0.3)
    altitude: Optional[_Altitude] = None
    safety_distance: float = Field(default=1.0, gt=0)
    start: Optional[tuple[float, float, float]] = None
    goal: Optional[tuple[float, float, float]] = None
    obstacles: list[_Entry] = Field(default_factory=list, max_length=MAX_OBSTACLES)
    max_voxels: int = Field(default=DEFAULT_MAX_VOXELS, gt=0, le=MAX_VOXELS)
    description: str = ""
    # moving obstacles and the flight's timing (validated in planner.dynamic)
    moving: list[Any] = Field(default_factory=list)
    speed_mps: float = Field(default=1.0, gt=0)
    time_step_s: float = Field(default=0.1, gt=0)
    dynamic_margin_m: float = Field(default=0.0, ge=0)
    # several UAVs' flights (issue 40; validated in planner.multi)
    flights: Optional[list[Any]] = None
    separation_m: Any = None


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


@dataclass(frozen=True)
class Workshop:
    """A validated workshop map.  Build one with :func:`load_workshop`."""

    name: str
    bounds_min: tuple[float, float, float]
    bounds_max: tuple[float, float, float]
    resolution: float
    uav_radius: float
    altitude_min: float
    altitude_max: float
    safety_distance: float
    start: tuple[float, float, float] | None
    goal: tuple[float, float, float] | None
    obstacles: tuple[Obstacle, ...]
    max_voxels: int = DEFAULT_MAX_VOXELS
    source: str = "<workshop>"
    content_hash: str = ""
    files: tuple[str, ...] = ()  # the mesh, world and map files it was built from (besides ``source``)
    warnings: tuple[str, ...] = ()
    speed_mps: float = 1.0
    dynamics: Any = None  # a planner.dynamic.Dynamics when the workshop has moving obstacles
    flights: Any = None  # a planner.multi.Team when the workshop declares several flights
    #: ``(file, "geometry:<hex>")`` for each mesh, world and map entry: the obstacles it loaded to
    geometry: tuple[tuple[str, str], ...] = ()

    def distance(self, pts: np.ndarray) -> np.ndarray:
        """True distance from each point (N x 3) to the nearest obstacle surface."""
        pts = np.atleast_2d(np.asarray(pts, dtype=float))
        if not self.obstacles:
            return np.full(len(pts), np.inf)
        return np.min([o.distance(pts) for o in self.obstacles], axis=0)

    def describe(self, resolution: float | None = None) -> dict:
        """JSON-ready: ``bounds`` ([[x0, y0, z0], [x1, y1, z1]]), ``resolution``, ``uav_radius``,
        ``altitude``, ``obstacles`` (their count), ``triangles`` (the meshes' count) and ``files``."""
        return {"source": self.source, "bounds": [list(self.bounds_min), list(self.bounds_max)],
                "resolution": float(resolution if resolution is not None else self.resolution),
                "uav_radius": self.uav_radius, "altitude": [self.altitude_min, self.altitude_max],
                "obstacles": len(self.obstacles),
                "triangles": int(sum(len(o.triangles) for o in self.obstacles if isinstance(o, Mesh))),
                "files": list(self.files)}

    def nearest_inflated(self, point) -> Obstacle | None:
        """The obstacle whose UAV-inflated shape (clearance zone included) holds ``point``."""
        from .sampling import inflated_hit, obstacle_array, row_owner

        p = np.asarray(point, dtype=float).reshape(3)
        i = inflated_hit(p, obstacle_array(self), self.uav_radius)
        if i >= 0:
            return self.obstacles[row_owner(self)[i]]
        return next((o for o in self.obstacles if isinstance(o, Mesh) and o.contains(p[None, :])[0]), None)


def _field_name(loc: tuple) -> str:
    parts = []
    for item in loc:
        if isinstance(item, int):
            parts.append(f"[{item}]")
        elif item in ("_BoxSpec", "_CylinderSpec", "box", "cylinder", "mesh", "world", "map"):
            continue
        else:
            parts.append(("." if parts else "") + str(item))
    return "".join(parts) or "(top level)"


def _validated(data: Any, source: str) -> _WorkshopSpec:
    if not isinstance(data, dict):
        raise PlanInputError(f"{source}: a workshop file must be a mapping of keys")
    if "obstacles" in data and isinstance(data["obstacles"], list):
        if len(data["obstacles"]) > MAX_OBSTACLES:  # before thousands of entries are validated one by one
            raise PlanInputError(f"{source}: obstacles: {len(data['obstacles']):,} entries, more than "
                                 f"{MAX_OBSTACLES:,} (a mesh, a world or a map is one entry)")
        for i, ob in enumerate(data["obstacles"]):
            if isinstance(ob, dict) and not ({"min", "max"} <= set(ob) or {"center", "radius", "z"} <= set(ob)
                                             or set(_FILE_ENTRIES) & set(ob)):
                raise PlanInputError(f"{source}: obstacles[{i}]: give min and max (a box), center, radius and z "
                                     "(a cylinder), or mesh, world or map (a file of geometry)")
    try:
        return _WorkshopSpec.model_validate(data)
    except ValidationError as exc:
        err = exc.errors()[0]
        loc = _field_name(err["loc"])
        msg = err["msg"].removeprefix("Value error, ")
        if err["type"] == "extra_forbidden":
            msg = "unknown key"
        raise PlanInputError(f"{source}: {loc}: {msg}") from None


def _file_obstacles(ob, folder: Path) -> tuple[list[Obstacle], float | None, tuple, tuple]:
    """The obstacles of one ``mesh``, ``world`` or ``map`` entry: (obstacles, floor, files, warnings)."""
    from . import movingai, world

    key = next(k for k in _FILE_ENTRIES if isinstance(ob, _FILE_ENTRIES[k]))
    path = (folder / getattr(ob, key)).resolve()
    if isinstance(ob, _MeshSpec):
        scale = (ob.scale,) * 3 if isinstance(ob.scale, (int, float)) else ob.scale
        parts = world.load_mesh(path, pose=ob.pose, scale=scale, name=ob.name or None,
                                check_unit="scale" not in ob.model_fields_set)
        scene = world.Scene(parts=tuple(parts), boxes=(), floor=None, files=(str(path),), warnings=())
    elif isinstance(ob, _WorldSpec):
        scene = world.load_scene(path, model_path=[str((folder / m).resolve()) for m in ob.model_path])
    elif path.suffix.lower() == movingai.VOXEL_SUFFIX:
        scene = movingai.load_voxel_map(path)
    else:
        scene = world.load_occupancy_map(path, height=ob.height)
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


def parse_workshop(data: Any, source: str = "<workshop>", content_hash: str = "", folder: str | Path | None = None
                   ) -> Workshop:
    """Validate a workshop mapping (as read from YAML) and build a :class:`Workshop`.

    Obstacles are boxes, vertical cylinders, or files of geometry: ``{mesh: FILE, pose: [x, y, z,
    roll, pitch, yaw], scale: s or [sx, sy, sz], name: ...}``, ``{world: FILE, model_path: [...]}``
    (a Gazebo world) and ``{map: FILE, height: H}`` (a ROS occupancy map), with paths relative to
    ``folder`` (the workshop file's folder).  Every key but ``obstacles`` has a default: ``bounds``
    the extent of the geometry (from the floor of a world up), ``resolution`` 0.25 m, ``uav.radius``
    0.3 m, ``altitude`` the floor to the ceiling less the radius, ``safety_distance`` 1 m, and no
    ``start`` or ``goal`` (a plan must then give them).

    Raises
    ------
    PlanInputError
        Naming the source and the offending field.
    """
    spec = _validated(data, source)
    folder = Path(folder) if folder is not None else Path.cwd()
    obstacles: list[Obstacle] = []
    entries: list[int] = []  # each obstacle's index among the file's obstacles (a file entry gives several)
    floors, files, warnings, geometry = [], [], [], []
    for i, ob in enumerate(spec.obstacles):
        if isinstance(ob, _BoxSpec):
            found = [Box(ob.name, ob.min, ob.max, ob.clearance, ob.kind)]
        elif isinstance(ob, _CylinderSpec):
            found = [Cylinder(ob.name, ob.center, ob.radius, ob.z, ob.clearance, ob.kind)]
        else:
            found, floor, read, said = _file_obstacles(ob, folder)
            geometry.append((str((folder / getattr(ob, next(k for k in _FILE_ENTRIES if isinstance(
                ob, _FILE_ENTRIES[k])))).resolve()), _geometry_digest(found, floor)))
            floors += [floor] if floor is not None else []
            files += read
            warnings += said
        obstacles += found
        entries += [i] * len(found)
    if spec.bounds is not None:
        lo, hi = np.array(spec.bounds.min, dtype=float), np.array(spec.bounds.max, dtype=float)
    else:
        lo, hi = _extent(obstacles, max(floors) if floors else None, source)
    obstacles = _inside_bounds(obstacles, entries, lo, hi, source)
    radius = spec.uav.radius
    band = (spec.altitude.min, spec.altitude.max) if spec.altitude else (lo[2] + radius, hi[2] - radius)
    if band[0] >= band[1]:
        raise PlanInputError(f"{source}: altitude: the bounds leave no altitude band for a UAV of radius {radius:g} m")
    files = sorted(set(files))
    if files:
        h = hashlib.sha256(content_hash.encode())
        for f in files:
            h.update(f.encode() + b"\0" + hashlib.sha256(Path(f).read_bytes()).digest())
        content_hash = h.hexdigest()
    ws = Workshop(
        name=spec.name or Path(source).stem, bounds_min=tuple(lo.tolist()), bounds_max=tuple(hi.tolist()),
        resolution=spec.resolution, uav_radius=radius, altitude_min=float(band[0]), altitude_max=float(band[1]),
        safety_distance=spec.safety_distance, start=spec.start, goal=spec.goal, obstacles=tuple(obstacles),
        max_voxels=spec.max_voxels, source=source, content_hash=content_hash, files=tuple(files),
        warnings=tuple(warnings), geometry=_merged(geometry), speed_mps=spec.speed_mps,
        dynamics=_dynamics(spec, source), flights=_flights(spec, source))
    for label in ("start", "goal"):
        if getattr(ws, label) is not None:
            check_endpoint(ws, getattr(ws, label), label)
    return ws


def _dynamics(spec: _WorkshopSpec, source: str):
    """The moving obstacles of a workshop (:func:`planner.dynamic.parse_dynamics`), None when it has none."""
    if not spec.moving:
        return None
    from .dynamic import parse_dynamics  # planner.dynamic builds on this module's shapes
    return parse_dynamics(spec.moving, source, spec.speed_mps, spec.time_step_s, spec.dynamic_margin_m)


def _flights(spec: _WorkshopSpec, source: str):
    """The workshop's several flights (:func:`planner.multi.parse_flights`), None when it declares none."""
    if spec.flights is None:
        if spec.separation_m is not None:
            raise PlanInputError(f"{source}: separation_m: given without flights")
        return None
    from .multi import parse_flights  # planner.multi plans on this module's grids
    return parse_flights(spec.flights, source, spec.separation_m)


def _merged(geometry: list[tuple[str, str]]) -> tuple[tuple[str, str], ...]:
    """One digest per file (a file named by two entries: the digest of both, in order)."""
    out: dict[str, str] = {}
    for f, d in geometry:
        out[f] = d if f not in out else f"geometry:{hashlib.sha256((out[f] + d).encode()).hexdigest()}"
    return tuple(sorted(out.items()))


def check_endpoint(ws: Workshop, point, label: str) -> None:
    """Raise :class:`PlanInputError` if ``point`` is outside the bounds, the band or an inflated obstacle."""
    p = np.asarray(point, dtype=float)
    if p.shape != (3,) or not np.all(np.isfinite(p)):
        raise PlanInputError(f"{ws.source}: {label}: must be three finite numbers")
    if np.any(p < ws.bounds_min) or np.any(p > ws.bounds_max):
        raise PlanInputError(f"{ws.source}: {label}: {tuple(p.tolist())} lies outside the bounds")
    if not ws.altitude_min <= p[2] <= ws.altitude_max:
        raise PlanInputError(f"{ws.source}: {label}: z = {p[2]:g} lies outside the altitude band "
                             f"[{ws.altitude_min:g}, {ws.altitude_max:g}]")
    hit = ws.nearest_inflated(p)
    if hit is not None:
        raise PlanInputError(f"{ws.source}: {label}: {tuple(p.tolist())} lies inside inflated obstacle '{hit.name}'")


#: file suffixes of geometry that :func:`load_workshop` reads as the whole workshop
WORLD_SUFFIXES = (".world", ".sdf")
MESH_SUFFIXES = (".stl", ".obj", ".ply", ".dae", ".glb", ".gltf")


def load_workshop(path: str | Path, **options: Any) -> Workshop:
    """Load and validate a workshop: a YAML workshop, a Gazebo world, a mesh file or an occupancy map.

    Parameters
    ----------
    path : str or Path
        A workshop YAML file (see :func:`parse_workshop`); a Gazebo world (``.world``, ``.sdf``); a
        mesh file (STL, OBJ, PLY, COLLADA, glTF) whose triangles are the obstacles; or a ROS
        map_server YAML (``image``, ``resolution``, ``origin``, ...), extruded to ``height``.
    **options
        Top-level workshop keys that replace the file's own or the defaults: ``bounds`` (``{min,
        max}`` or six numbers), ``resolution``, ``uav`` (``{radius}``) or ``uav_radius``,
        ``altitude`` (``{min, max}`` or two numbers), ``start``, ``goal``, ``safety_distance``,
        ``max_voxels``, ``name``; ``model_path`` (a world's extra model folders) and ``height``
        (an occupancy map's obstacle height, 2 m by default).

    Returns
    -------
    Workshop
        Loaded once per file version and options in a process: a campaign's thousands of runs
        read a world's meshes once.

    Raises
    ------
    PlanInputError
        For a missing file, a file that is not YAML or does not load, or any invalid field.
    """
    path = Path(path)
    key = _load_key(path, options)
    cached = _LOADED.get(key) if key is not None else None
    if cached is not None and _unchanged(cached):
        return cached
    ws = _load(path, dict(options))
    if key is not None:
        _LOADED[key] = ws
    return ws


_LOADED: dict = {}
#: MovingAI's 3D voxel maps (planner.movingai)
VOXEL_SUFFIX = ".3dmap"


def _stamp(path: str) -> tuple:
    try:
        st = Path(path).stat()
    except OSError:
        return ()
    return (st.st_mtime_ns, st.st_size)


def _load_key(path: Path, options: dict):
    stamp = _stamp(str(path))
    if not stamp:
        return None
    try:
        return (str(path.resolve()), stamp, yaml.safe_dump(options, sort_keys=True))
    except yaml.YAMLError:
        return None


def _unchanged(ws: Workshop) -> bool:
    return all(_stamp(f) == stamp for f, stamp in ws.__dict__.get("_stamps", ()))


def _normal_options(options: dict) -> dict:
    out = dict(options)
    if "uav_radius" in out:
        out["uav"] = {"radius": out.pop("uav_radius")}
    if isinstance(out.get("bounds"), (list, tuple)) and len(out["bounds"]) == 6:
        b = list(out["bounds"])
        out["bounds"] = {"min": b[:3], "max": b[3:]}
    if isinstance(out.get("altitude"), (list, tuple)) and len(out["altitude"]) == 2:
        out["altitude"] = {"min": out["altitude"][0], "max": out["altitude"][1]}
    return {k: v for k, v in out.items() if v is not None}


def _load(path: Path, options: dict) -> Workshop:
    suffix = path.suffix.lower()
    entry: dict[str, Any] = {}
    for name in ("model_path", "height"):
        if name in options:
            entry[name] = options.pop(name)
    options = _normal_options(options)
    if suffix in WORLD_SUFFIXES + MESH_SUFFIXES:
        if not path.is_file():
            raise PlanInputError(f"{path}: file not found" if not path.exists() else f"{path}: is a folder, not a file"
                                 if path.is_dir() else f"{path}: not a regular file (a device or a pipe)")
        kind = "world" if suffix in WORLD_SUFFIXES else "mesh"
        entry = {kind: path.name, **({"model_path": entry["model_path"]} if kind == "world" and "model_path" in entry
                                     else {})}
        data, raw = {"name": path.stem, "obstacles": [entry]}, b""
    elif suffix == VOXEL_SUFFIX:  # a MovingAI voxel map: its header gives the bounds, a cell is a voxel
        from .movingai import map_bounds
        lo, hi = map_bounds(path)
        data, raw = {"name": path.stem, "bounds": {"min": lo, "max": hi}, "resolution": 1.0,
                     "obstacles": [{"map": path.name}]}, b""
    else:
        data, raw = read_yaml(path)
        if isinstance(data, dict) and "image" in data and "obstacles" not in data:
            data, raw = {"name": path.stem, "obstacles": [{"map": path.name, **entry}]}, b""
    if isinstance(data, dict):
        data = {**data, **options}
    ws = parse_workshop(data, source=str(path), content_hash=hashlib.sha256(raw).hexdigest(), folder=path.parent)
    ws.__dict__["_stamps"] = tuple((f, _stamp(f)) for f in (str(path), *ws.files))
    return ws


@dataclass(eq=False)
class Grid:
    """The voxel fields of one workshop at one resolution (see the module docstring)."""

    workshop: Workshop
    resolution: float
    origin: np.ndarray
    shape: tuple[int, int, int]
    occ: np.ndarray
    edt: np.ndarray
    free: np.ndarray
    margin: float
    surface: np.ndarray | None = None
    _cache: dict = field(default_factory=dict)
    _work: dict = field(default_factory=dict)

    def workspace(self, padded: bool = False):
        """The search arrays of this grid (see planner.search.GridSearch), built on first use: A*'s over the
        padded free cells, or APFA*'s (with points) over every cell."""
        if padded not in self._work:
            from .search import GridSearch
            free = self.padded_free() if padded else np.ones(self.occ.size, dtype=np.uint8)
            self._work[padded] = GridSearch(free, points=not padded)
        return self._work[padded]

    def padded_distance(self) -> np.ndarray:
        """The centre-distance field with a border of zeros one cell wide (matches :meth:`padded_free`)."""
        if "padded_distance" not in self._cache:
            self._cache["padded_distance"] = np.pad(self.edt, 1, constant_values=0.0)
        return self._cache["padded_distance"]

    def near_obstacles(self):
        """Per cell near an obstacle, the obstacles (rows of :func:`planner.sampling.planning_obstacles`)
        that can be nearest to a point of the cell (CSR arrays, see :func:`planner.sampling.near_obstacles`),
        built on first use.

        Every check takes an exact distance only where the centre's bound (the centre's distance less
        the offset) is under ``radius + res``, so only at points of cells within ``radius + res + h``
        (``h``: half a cell's diagonal) of an obstacle: those cells get lists.
        """
        if "near" not in self._cache:
            from .sampling import candidate_bound, near_obstacles, planning_obstacles
            h = self.resolution * math.sqrt(3.0) / 2.0
            ws, obs = self.workshop, planning_obstacles(self.workshop)
            args = (self.origin, self.resolution, *self.shape, check_reach(ws.uav_radius, self.resolution), h * 1.001)
            bound = candidate_bound(obs, *args)
            if bound > ws.max_voxels:  # overlapping copies of the same obstacles: each visits the same cells
                raise PlanInputError(f"{ws.source}: obstacles: {len(obs):,} obstacle rows would visit up to "
                                     f"{bound:,} cells near them, over the budget max_voxels = {ws.max_voxels:,} "
                                     "(obstacles repeated or overlapping?)")
            self._cache["near"] = near_obstacles(self.surface.ravel(), obs, *args)
        return self._cache["near"]

    def checks(self) -> tuple:
        """``(distance field, obstacle rows, candidate start, candidate index)``: the arguments every
        compiled clearance check takes (see :func:`planner.search.segment_clear`)."""
        from .sampling import planning_obstacles
        cstart, cindex = self.near_obstacles()
        return self.edt.ravel(), planning_obstacles(self.workshop), cstart, cindex

    def padded_free(self) -> np.ndarray:
        """The free mask with a blocked border one cell wide (for bounds-check-free search)."""
        if "padded" not in self._cache:
            self._cache["padded"] = np.pad(self.free, 1, constant_values=0)
        return self._cache["padded"]

    def density(self, sense_radius: float) -> np.ndarray:
        """Fraction of occupied cells in a cube of side ``2 * sense_radius`` around each cell."""
        half = max(1, int(round(sense_radius / self.resolution)))  # cube half-width in cells
        if half not in self._cache:
            self._cache[half] = ndimage.uniform_filter(
                self.occ.astype(np.float32), size=2 * half + 1, mode="constant", cval=0.0)
        return self._cache[half]

    def cell_of(self, p) -> tuple[int, int, int]:
        idx = np.floor((np.asarray(p, dtype=float) - self.origin) / self.resolution).astype(int)
        return tuple(np.clip(idx, 0, np.array(self.shape) - 1).tolist())

    def centre(self, idx) -> np.ndarray:
        return self.origin + (np.asarray(idx, dtype=float) + 0.5) * self.resolution


_GRID_CACHE: dict[tuple[str, float, str], Grid] = {}


def _rasterize(ws: Workshop, origin: np.ndarray, res: float, shape: tuple[int, int, int]) -> np.ndarray:
    from .sampling import open_span

    occ = np.zeros(shape, dtype=bool)
    for o in ws.obstacles:
        if isinstance(o, Mesh):
            continue  # see _mesh_fields
        top = o.top + o.clearance
        z0, z1 = open_span(o.min[2], top, origin[2], res, shape[2])
        if isinstance(o, Box):
            x0, x1 = open_span(o.min[0], o.max[0], origin[0], res, shape[0])
            y0, y1 = open_span(o.min[1], o.max[1], origin[1], res, shape[1])
            occ[x0:x1, y0:y1, z0:z1] = True
        else:
            x0, x1 = open_span(o.min[0], o.max[0], origin[0], res, shape[0])
            y0, y1 = open_span(o.min[1], o.max[1], origin[1], res, shape[1])
            xs = origin[0] + np.arange(x0, x1) * res
            ys = origin[1] + np.arange(y0, y1) * res
            # nearest point of each cell's xy square to the axis
            nx = np.clip(o.center[0], xs, xs + res)
            ny = np.clip(o.center[1], ys, ys + res)
            hit = np.hypot(nx[:, None] - o.center[0], ny[None, :] - o.center[1]) < o.radius
            occ[x0:x1, y0:y1, z0:z1] |= hit[:, :, None]
    return occ


def check_reach(radius: float, res: float) -> float:
    """How far from an obstacle a clearance check may take an exact distance: ``radius + res`` and half a
    cell's diagonal (with a margin of 1 %).  Candidate lists reach this far, and a mesh's distance field is
    exact within it (:func:`_mesh_fields`)."""
    return radius + res + 1.01 * res * math.sqrt(3.0) / 2.0


def _mesh_fields(ws: Workshop, rows: np.ndarray, origin, res: float, shape
                 ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The triangles' part of the fields: (distance to the triangles, cells they cross, cells inside).

    A cell is crossed when a triangle meets its open cube (:func:`planner.sampling.crossed_cells`), so a
    closed mesh marks in ``occ`` exactly the cells that the rasterisation of the same solid as a primitive
    marks: those its interior overlaps.

    The distance from each cell centre to the nearest triangle is exact within ``band`` of the
    triangles (:func:`check_reach`: where every clearance check takes its exact distances).  Beyond it, each cell
    takes the nearest of its neighbours' nearest triangles (:func:`planner.sampling.propagate_nearest`):
    a distance to a real triangle, so never below the truth, and never below ``band`` there, so every
    check built on it stays safe; it is the exact distance wherever the nearest triangle's region is
    connected in the grid (what the potential fields of APF and APFA* read).
    """
    from .sampling import TRIANGLE, crossed_cells, inside_cells, nearest_in_band, propagate_nearest, row_owner

    tri = rows[:, 0] == TRIANGLE
    obs, owner = np.ascontiguousarray(rows[tri]), row_owner(ws)[tri]
    band = check_reach(ws.uav_radius, res)
    d, arg = nearest_in_band(obs, origin, res, *shape, band)
    fixed = d < band
    propagate_nearest(obs, d, arg, fixed, origin, res, *shape, 1)
    closed = np.array([ws.obstacles[i].closed for i in owner], dtype=bool)
    inside = (inside_cells(np.ascontiguousarray(obs[closed]), owner[closed], origin, res, shape).ravel()
              if closed.any() else np.zeros(d.size, dtype=bool))
    return d, crossed_cells(obs, origin, res, *shape), inside


def _fields(ws: Workshop, origin, res: float, shape) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``occ``, the distance to the obstacles' surfaces, and ``edt`` (that distance, 0 inside closed meshes)."""
    from .sampling import TRIANGLE, centre_distances, planning_obstacles

    occ = _rasterize(ws, origin, res, shape)
    rows = planning_obstacles(ws)
    prims = np.ascontiguousarray(rows[rows[:, 0] != TRIANGLE])
    surface = centre_distances(prims, origin, res, *shape, 1e6)
    if len(prims) < len(rows):
        d, crossed, inside = _mesh_fields(ws, rows, origin, res, shape)
        surface = np.minimum(surface, d)
        occ |= (crossed | inside).reshape(shape)
        edt = np.where(inside, 0.0, surface)
    else:
        edt = surface
    return occ, surface.reshape(shape), edt.reshape(shape)


def _farthest(ws: Workshop) -> str:
    """``; the farthest model ...`` of a workshop whose bounds came from its geometry, or ''."""
    if len(ws.obstacles) < 2:
        return ""
    centres = np.array([(np.array(o.min) + np.array(o.max)) / 2 for o in ws.obstacles])
    far = int(np.argmax(np.linalg.norm(centres - np.median(centres, axis=0), axis=1)))
    o = ws.obstacles[far]
    at = ", ".join(f"{v:.3g}" for v in centres[far])
    return (f"; the model farthest from the others is '{o.name}' (centre {at}): give bounds that leave it out, "
            "or a coarser resolution")


def grid(workshop: Workshop, resolution: float | None = None) -> Grid:
    """Build (once per process) the occupancy, distance and free-space fields.

    Parameters
    ----------
    workshop : Workshop
    resolution : float, optional
        Voxel edge in metres; the workshop's own resolution by default.

    Returns
    -------
    Grid
    """
    res = float(resolution if resolution is not None else workshop.resolution)
    if not res > 0 or not math.isfinite(res):
        raise PlanInputError(f"{workshop.source}: resolution: must be a positive finite number, got {res!r}")
    key = (workshop.content_hash or str(id(workshop)), res, workshop.source)
    cached = _GRID_CACHE.get(key)
    if cached is not None and cached.workshop == workshop:
        return cached
    origin = np.array(workshop.bounds_min, dtype=float)
    extent = np.array(workshop.bounds_max) - origin
    shape = tuple(int(max(1, math.ceil(e / res - 1e-9))) for e in extent)
    n = shape[0] * shape[1] * shape[2]
    if n > workshop.max_voxels:
        raise PlanInputError(f"{workshop.source}: resolution: {res:g} m needs {n:,} voxels, "
                             f"over the budget max_voxels = {workshop.max_voxels:,}{_farthest(workshop)}")
    occ, surface, edt = _fields(workshop, origin, res, shape)
    margin = workshop.uav_radius
    zc = origin[2] + (np.arange(shape[2]) + 0.5) * res
    band = (zc >= workshop.altitude_min) & (zc <= workshop.altitude_max)
    free = (edt >= margin) & band[None, None, :]
    if not free.any():
        raise PlanInputError(f"{workshop.source}: no free cell: at {res:g} m no cell centre in the altitude band "
                             f"[{workshop.altitude_min:g}, {workshop.altitude_max:g}] keeps the UAV radius "
                             f"{workshop.uav_radius:g} m from the obstacles")
    g = Grid(workshop, res, origin, shape, occ, edt, free.astype(np.uint8), margin, surface)
    _GRID_CACHE[key] = g
    return g
