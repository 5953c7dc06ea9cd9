"""Workshop maps: loading and validating the YAML file (or a world, a mesh or a map as a whole workshop).

A workshop is a box of space with axis-aligned box obstacles (machine tools,
racks, conveyors, beams) and vertical cylinders (columns), and triangle meshes
from Gazebo worlds, mesh files and occupancy maps (:mod:`planner.obstacles`).
A box may carry a ``clearance``: the safe height above its top that the UAV
must keep while over its footprint (paper constraint 5).

The file's keys are checked against :mod:`planner.workshopspec`; the voxel grid
and its fields are :mod:`planner.voxelgrid`.  Loaded workshops are cached per
process, keyed by the file's version and the options.
"""
from __future__ import annotations

import hashlib
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import yaml
from pydantic import ValidationError

from .errors import PlanInputError, read_yaml
from .flights import parse_flights
from .obstacles import Box, Cylinder, Mesh, Obstacle, _extent, _file_obstacles, _geometry_digest, _inside_bounds
from .workshopspec import (
    _FILE_ENTRIES,
    DEFAULT_MAX_VOXELS,
    MAX_OBSTACLES,
    _BoxSpec,
    _CylinderSpec,
    _field_name,
    _WorkshopSpec,
    _WorldSpec,
)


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
    flights: Any = None  # a planner.flights.Team when the workshop declares several flights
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
        index, lo, hi = _closed_mesh_boxes(self)
        under = (lo[:, 0] <= p[0]) & (p[0] <= hi[:, 0]) & (lo[:, 1] <= p[1]) & (p[1] <= hi[:, 1]) & (p[2] <= hi[:, 2])
        return next((self.obstacles[k] for k in index[under] if self.obstacles[k].contains(p[None, :])[0]), None)


def _closed_mesh_boxes(ws: Workshop) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The indices in ``ws.obstacles`` of its closed meshes and their bounding boxes (min and max corners)
    widened by a millimetre, cached on the workshop.

    :meth:`Mesh.contains` counts the triangles above a point: a point beside a mesh's box in x or y, or
    above it, has none above it (the margin covers the ray's nudge and rounding), so only the meshes
    whose box it lies in or under need the count.
    """
    cached = ws.__dict__.get("_closed_mesh_boxes")
    if cached is None:
        index = [k for k, o in enumerate(ws.obstacles) if isinstance(o, Mesh) and o.closed]
        corners = [o.triangles.reshape(-1, 3) for o in (ws.obstacles[k] for k in index)]
        lo = np.array([c.min(axis=0) for c in corners]).reshape(-1, 3) - 1e-3
        hi = np.array([c.max(axis=0) for c in corners]).reshape(-1, 3) + 1e-3
        cached = (np.asarray(index, dtype=np.int64), lo, hi)
        ws.__dict__["_closed_mesh_boxes"] = cached  # a frozen dataclass: cache beside its fields
    return cached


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
    floors, files, warnings, geometry, actors = [], [], [], [], []
    for i, ob in enumerate(spec.obstacles):
        if isinstance(ob, _BoxSpec):
            found = [Box(ob.name, ob.min, ob.max, ob.clearance, ob.kind)]
        elif isinstance(ob, _CylinderSpec):
            found = [Cylinder(ob.name, ob.center, ob.radius, ob.z, ob.clearance, ob.kind)]
        else:
            found, floor, read, said = _file_obstacles(ob, folder)
            if isinstance(ob, _WorldSpec):  # its actors with a trajectory move (planner.worlds.actors)
                from .worlds.actors import world_actors
                actors += world_actors((folder / ob.world).resolve())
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
    dynamics = _dynamics(spec, source, actors, folder)
    for ob in dynamics.moving if dynamics is not None else ():
        if isinstance(ob.shape, Mesh):  # a moving mesh's file is read as a mesh entry's is
            files.append(ob.shape.source)
            geometry.append((ob.shape.source, _geometry_digest([ob.shape], None)))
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
        dynamics=dynamics, flights=_flights(spec, source))
    for label in ("start", "goal"):
        if getattr(ws, label) is not None:
            check_endpoint(ws, getattr(ws, label), label)
    return ws


def _dynamics(spec: _WorkshopSpec, source: str, actors: list | None = None, folder: Path | None = None):
    """The moving obstacles of a workshop (:func:`planner.dynamic.parse_dynamics`): its ``moving`` entries (mesh
    files relative to ``folder``), then its worlds' actors (``actors``, as such entries); None when it has none."""
    moving = list(spec.moving) + list(actors or [])
    if not moving:
        return None
    from .dynamic import parse_dynamics  # planner.dynamic builds on this module's shapes
    return parse_dynamics(moving, source, spec.speed_mps, spec.time_step_s, spec.dynamic_margin_m, folder)


def _flights(spec: _WorkshopSpec, source: str):
    """The workshop's several flights (:func:`planner.flights.parse_flights`), None when it declares none."""
    if spec.flights is None:
        if spec.separation_m is not None:
            raise PlanInputError(f"{source}: separation_m: given without flights")
        return None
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
