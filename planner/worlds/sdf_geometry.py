"""A collision's geometry in an SDF world: primitives, polylines and meshes as triangles, and the world's
check of mesh units (see :mod:`planner.worlds.mesh`: a mesh with no ``<scale>`` and no unit of its own that
makes the world span more than :data:`MAX_UNSCALED_EXTENT` m, or is :data:`UNIT_RATIO` times the median
model, is refused as a mesh in millimetres).  A ``<heightmap>`` is refused; a primitive's dimension is at
least :data:`MIN_SIZE`.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np

from ..errors import PlanInputError
from .common import (
    MAX_UNSCALED_EXTENT,
    MESH_SUFFIXES,
    MIN_SIZE,
    UNIT_RATIO,
    _fail,
    _numbers,
    _require_file,
    _show,
    _transform,
)
from .mesh import _components, _file_triangles, _placed, _span
from .primitives import (
    _check_outline,
    _hull_triangles,
    box_triangles,
    capsule_triangles,
    cylinder_triangles,
    sphere_points,
    sphere_triangles,
)
from .sdf_files import _child, _children, _Loader, _resolve_uri, _text

#: the most points of one ``<polyline>``
MAX_POLYLINE_POINTS = 1_000


def _polyline(shape, where, what) -> tuple[np.ndarray, float]:
    """A ``<polyline>``'s outline ``(n, 2)`` and height, checked."""
    points = _children(shape, "point")
    if len(points) > MAX_POLYLINE_POINTS:
        raise _fail(where, f"{what}: <polyline> has {len(points):,} points, more than {MAX_POLYLINE_POINTS:,}")
    xy = np.array([_numbers(pt.text, 2, where, f"{what}: <polyline> <point>") for pt in points]).reshape(-1, 2)
    height = _text(shape, "height", "1")
    h = _numbers(height, 1, where, f"{what}: <polyline> <height>", positive=True)[0]
    if h < MIN_SIZE:
        raise _fail(where, f"{what}: <polyline> <height> {h:g} m is below {MIN_SIZE:g} m")
    keep = np.ones(len(xy), dtype=bool)  # repeated points (a closing point equal to the first) dropped
    keep[1:] = np.any(xy[1:] != xy[:-1], axis=1)
    xy = xy[keep]
    if len(xy) > 1 and np.all(xy[0] == xy[-1]):
        xy = xy[:-1]
    try:
        _check_outline(xy)
    except ValueError as exc:
        raise _fail(where, f"{what}: <polyline>: {exc}") from None
    return xy, h


def _primitive(shape, kind, where, what) -> np.ndarray:
    """A box, cylinder, sphere, capsule or ellipsoid as triangles in its collision frame."""
    def need(tag, count=1):
        text = _text(shape, tag)
        if text is None:
            raise _fail(where, f"{what}: {kind} without <{tag}>")
        values = _numbers(text, count, where, f"{what}: {kind} <{tag}>", positive=True)
        if min(values) < MIN_SIZE:  # thinner than this, its faces' normals and its hull are lost to rounding
            raise _fail(where, f"{what}: {kind} <{tag}> {text.strip()!r}: below {MIN_SIZE:g} m")
        return values

    if kind == "box":
        size = np.asarray(need("size", 3))
        return box_triangles(-size / 2, size / 2)
    if kind == "cylinder":
        return cylinder_triangles(need("radius")[0], need("length")[0])
    if kind == "sphere":
        return sphere_triangles(need("radius")[0])
    if kind == "capsule":
        return capsule_triangles(need("radius")[0], need("length")[0])
    if kind == "ellipsoid":
        radii = need("radii", 3)
        return _hull_triangles(sphere_points(1.0) * np.asarray(radii))
    if kind == "heightmap":
        raise _fail(where, f"{what}: <heightmap> is not supported (give the terrain's collision as a <mesh>)")
    raise _fail(where, f"{what}: unsupported geometry <{kind}> (supported: box, cylinder, sphere, capsule, "
                       "ellipsoid, polyline, plane, mesh)")


def _mesh_collision(shape, frame, name, file: Path, what, loader: _Loader) -> None:
    where = _show(file)
    uri = _text(shape, "uri")
    if uri is None:
        raise _fail(where, f"{what}: mesh without <uri>")
    uri = uri.strip()
    if _child(shape, "submesh") is not None:
        raise _fail(where, f"{what} ({uri}): <submesh> is not supported")
    scaled = _text(shape, "scale") is not None
    scale = _numbers(_text(shape, "scale", "1 1 1"), 3, where, f"{what}: mesh <scale>", nonzero=True)
    path = _resolve_uri(uri, file, f"{where}: {what}", loader)
    if path.is_dir():
        raise _fail(where, f"{what} ({uri}): is a folder, not a mesh file")
    if path.suffix.lower() not in MESH_SUFFIXES:
        raise _fail(where, f"{what} ({uri}): not a mesh file (expected one of {', '.join(MESH_SUFFIXES)})")
    key = str(path.resolve())
    try:
        if key not in loader.meshes:  # a mesh used by many models is read once
            _require_file(path)
            loader.read(path)
            loader.meshes[key] = _file_triangles(path, up_axis=False)
        tris, unit = loader.meshes[key]
    except PlanInputError as exc:  # the mesh's own error, and which collision uses it
        raise _fail(None, f"{exc} (the mesh of {where}: {what})") from None
    placed = _placed(_transform(tris, frame @ np.diag([*scale, 1.0])), path, f"{what} ({uri})")
    if not scaled and not unit:
        loader.unscaled.append((name.partition("/")[0], uri, _show(path), _span(placed)))
    loader.add(_components(placed, name, uri), where, what)


def _check_units(loader: _Loader) -> None:
    """Refuse a mesh with no ``<scale>`` and no unit of its own that makes the world span more than
    :data:`MAX_UNSCALED_EXTENT`, or is :data:`UNIT_RATIO` times larger than the median model: a mesh in
    millimetres (or centimetres) read as metres."""
    if not loader.unscaled or not loader.parts:
        return
    models: dict[str, list] = {}
    for part in loader.parts:
        models.setdefault(part.name.partition("/")[0], []).append(part.triangles.reshape(-1, 3))
    spans = {m: float(np.max(np.ptp(np.concatenate(v), axis=0))) for m, v in models.items()}
    every = np.concatenate([p.triangles.reshape(-1, 3) for p in loader.parts])
    world = float(np.max(np.ptp(every, axis=0)))
    median = float(np.median(list(spans.values())))
    model, uri, file, span = max(loader.unscaled, key=lambda u: u[3])
    if world > MAX_UNSCALED_EXTENT and span > MAX_UNSCALED_EXTENT / 2:
        why = f"the world spans {world:,.4g} m"
    elif len(spans) > 2 and span > UNIT_RATIO * median:
        why = f"{span / median:,.0f} times the median model's {median:.3g} m"
    else:
        return
    raise _fail(file, f"model {model!r} ({uri}): this mesh is {span:,.4g} m across ({why}): is it in millimetres? "
                      "Give its <mesh> a <scale>0.001 0.001 0.001</scale> (or the file a <unit>); a <scale> "
                      "of 1 1 1 says it is in metres")
