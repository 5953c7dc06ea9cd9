"""Obstacles from outside files: Gazebo worlds (SDF), mesh files and ROS occupancy maps.

Every loader returns a :class:`Scene`: triangle :class:`Part` s in the world frame, in metres, with all
poses, scales and file units applied; axis-aligned boxes (from occupancy maps); the floor (a ``<plane>``);
and every file read, so that a caller can hash their contents.  :func:`load_scene` chooses the loader by
the file's suffix.

One module a format, on what they share:

* :mod:`~planner.worlds.common`: the suffixes and limits, :class:`Part` and :class:`Scene`, one-line errors,
  bounded numbers, pose transforms;
* :mod:`~planner.worlds.primitives`: boxes and the circumscribed round shapes, outlines extruded;
* :mod:`~planner.worlds.mesh`: mesh files (:func:`load_mesh`), their units and sizes;
* :mod:`~planner.worlds.sdf` (Gazebo worlds: frames, poses, includes, models) on
  :mod:`~planner.worlds.sdf_files` (the search path, ``model://`` URIs, each file parsed once) and
  :mod:`~planner.worlds.sdf_geometry` (a collision's shapes, the world's unit check);
* :mod:`~planner.worlds.occupancy`: ROS map_server maps (:func:`load_occupancy_map`);
* and, beside this package, :mod:`planner.movingai`: MovingAI's 3D voxel maps (a ``.3dmap``).

A new format is a module here whose loader returns a :class:`Scene` and its suffix in :func:`load_scene`;
a workshop entry of its own is a spec in :mod:`planner.workshopspec` (``_FILE_ENTRIES``) and a branch in
:func:`planner.obstacles._file_obstacles`.

Every bad input raises :class:`~planner.errors.PlanInputError` with one line naming the file and the
element.  trimesh is imported only when a mesh is loaded (it is the ``worlds`` extra).
"""
from __future__ import annotations

from pathlib import Path

from .common import (
    MAP_SUFFIXES,
    MAX_NUMBER,
    MAX_UNSCALED_EXTENT,
    MAX_WORLD_TRIANGLES,
    MESH_SUFFIXES,
    MIN_SIZE,
    ROUND_EXCESS,
    UNIT_RATIO,
    WORLD_SUFFIXES,
    Part,
    Scene,
    _fail,
    _require_file,
    _show,
)
from .mesh import MAX_MESH_INSTANCES, load_mesh
from .occupancy import DEFAULT_MAP_HEIGHT, MAX_MAP_PIXELS, load_occupancy_map
from .primitives import (
    box_triangles,
    capsule_triangles,
    circle_segments,
    cylinder_triangles,
    polyline_triangles,
    sphere_points,
    sphere_triangles,
    triangulate_polygon,
)
from .sdf import MAX_WORLD_MODELS, _load_world
from .sdf_geometry import MAX_POLYLINE_POINTS

__all__ = ["DEFAULT_MAP_HEIGHT", "MAP_SUFFIXES", "MAX_MAP_PIXELS", "MAX_MESH_INSTANCES", "MAX_NUMBER",
           "MAX_POLYLINE_POINTS", "MAX_UNSCALED_EXTENT", "MAX_WORLD_MODELS", "MAX_WORLD_TRIANGLES", "MESH_SUFFIXES",
           "MIN_SIZE", "ROUND_EXCESS", "UNIT_RATIO", "WORLD_SUFFIXES", "Part", "Scene", "box_triangles",
           "capsule_triangles", "circle_segments", "cylinder_triangles", "load_mesh", "load_occupancy_map",
           "load_scene", "polyline_triangles", "sphere_points", "sphere_triangles", "triangulate_polygon"]


def load_scene(path, *, model_path=(), height=None) -> Scene:
    """Obstacles from a Gazebo world, a mesh file or a ROS occupancy map, chosen by the file's suffix.

    Parameters
    ----------
    path : str or Path
        A ``.world`` / ``.sdf`` file (SDF 1.4 to 1.9), a mesh (:data:`MESH_SUFFIXES`, the whole scene, in
        metres but for COLLADA's unit), or a map_server ``.yaml``.
    model_path : sequence of str or Path
        Folders searched for ``model://`` URIs after the world's own folders and before
        ``GAZEBO_MODEL_PATH`` and ``GZ_SIM_RESOURCE_PATH``.
    height : float, optional
        For occupancy maps: the obstacles' height (default 2.0 m); ignored otherwise.

    Returns
    -------
    Scene

    Raises
    ------
    PlanInputError
        Any bad input, with one line naming the file and the element.
    """
    path = Path(path)
    suffix = path.suffix.lower()
    if suffix in WORLD_SUFFIXES:
        return _load_world(_require_file(path), model_path)
    if suffix in MESH_SUFFIXES:
        parts = load_mesh(path, check_unit=True)
        return Scene(parts, (), None, (str(_require_file(path).resolve()),), ())
    if suffix in MAP_SUFFIXES:
        return load_occupancy_map(path, height=DEFAULT_MAP_HEIGHT if height is None else height)
    raise _fail(_show(path), f"unsupported file type {path.suffix or '(none)'!r}: expected a Gazebo world "
                             f"({', '.join(WORLD_SUFFIXES)}), a mesh ({', '.join(MESH_SUFFIXES)}) or a ROS "
                             "map_server .yaml")
