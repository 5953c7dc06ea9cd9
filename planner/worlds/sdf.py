"""Gazebo worlds (SDF 1.4 to 1.9): frames and poses, includes, models and their collisions, as a :class:`Scene`.

Conventions, chosen to match what Gazebo shows:

* **Poses** ``x y z roll pitch yaw`` (SDF): rotation ``R = Rz(yaw) Ry(pitch) Rx(roll)`` (extrinsic X, Y,
  Z), child poses relative to their parent frame (collision in link, link in model, nested model in its
  parent), or to the sibling frame named by ``relative_to`` (SDF 1.7+: a model, link, ``<frame>`` or
  include of the same scope; ``__model__`` is the enclosing model, ``world`` the world).  SDF 1.9's
  ``degrees="true"`` and ``rotation_format="quat_xyzw"`` are honoured; ``placement_frame`` is refused; a
  ``<frame>``'s pose is relative to its ``attached_to`` frame unless ``relative_to`` says otherwise; SDF
  1.5/1.6's ``<pose frame="NAME">`` (rarely non-empty) is read as ``relative_to``.  An ``<include>``'s
  ``<pose>`` and ``<name>`` replace those of the included model; ``<static>``, joints and visuals are
  ignored.  What has no collision geometry (a light, an actor, a plugin, a model of visuals, an include
  whose file holds a light, as Gazebo's ``model://sun`` does) is skipped and said once, by kind and count;
  ``model://sun`` and ``model://ground_plane`` missing from the search path are Gazebo's stock models (a
  light; a plane, the floor), said in one line.  A ``.sdf`` file holding models but no ``<world>`` is read
  as a world.  A world expands to at most :data:`MAX_WORLD_MODELS` models and
  :data:`~planner.worlds.common.MAX_WORLD_TRIANGLES` triangles; each file is parsed, each mesh read, once.
* **Shapes**: primitives and ``<polyline>`` s are closed triangle surfaces (:mod:`planner.worlds.primitives`;
  a polyline, one or several in a geometry, is each outline extruded from z = 0 to its ``<height>``), meshes
  load through :mod:`planner.worlds.mesh` (:mod:`planner.worlds.sdf_geometry`).
* **Planes** are not obstacles: the highest plane's z is :attr:`Scene.floor`.  A plane whose normal, after
  the poses, is not vertical and upwards is refused.
* **URIs** resolve as :mod:`planner.worlds.sdf_files` says.
"""
from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .actors import has_trajectory
from .common import WORLD_SUFFIXES, Part, Scene, _fail, _numbers, _quaternion, _rotation, _show, _tag, _transform
from .primitives import polyline_triangles
from .sdf_files import (
    _child,
    _children,
    _is_model_folder,
    _Loader,
    _locate,
    _model_sdf,
    _name,
    _parse_xml,
    _resolve_uri,
    _search_path,
    _text,
)
from .sdf_geometry import _check_units, _mesh_collision, _polyline, _primitive

_MAX_INCLUDE_DEPTH = 32
#: the most models (nested and included ones counted) a world may expand to: includes that include others
#: twice over a few levels multiply without bound
MAX_WORLD_MODELS = 10_000


def _pose(elem, where, what) -> tuple[np.ndarray, str | None]:
    """The ``<pose>`` child of ``elem`` as a 4 x 4 matrix (identity when absent), and its ``relative_to``."""
    pose = _child(elem, "pose") if elem is not None else None
    if pose is None:
        return np.eye(4), None
    rel = pose.get("relative_to") or pose.get("frame") or None
    fmt = (pose.get("rotation_format") or "euler_rpy").strip()
    degrees = (pose.get("degrees") or "false").strip().lower() in ("true", "1")
    label = f"{what}: <pose>"
    if not (pose.text or "").strip():
        return np.eye(4), rel
    m = np.eye(4)
    if fmt == "quat_xyzw":
        v = _numbers(pose.text, 7, where, label)
        try:
            m[:3, :3] = _quaternion(*v[3:])
        except ValueError as exc:
            raise _fail(where, f"{label}: {exc}") from None
    elif fmt == "euler_rpy":
        v = _numbers(pose.text, 6, where, label)
        angles = [math.radians(a) for a in v[3:]] if degrees else v[3:]
        m[:3, :3] = _rotation(*angles)
    else:
        raise _fail(where, f"{label}: unknown rotation_format {fmt!r} (expected euler_rpy or quat_xyzw)")
    m[:3, 3] = v[:3]
    return m, rel


@dataclass
class _Entry:
    """A named frame of a scope: a link, model, include or frame, with the file it is written in."""

    kind: str
    elem: ET.Element
    file: Path
    pose_elem: ET.Element | None = None  # where its pose is written (an include's own <pose> wins)
    pose_file: Path | None = None
    uri: str = ""  # an include's URI


class _Scope:
    """The frames of one model (or the world): each sibling's pose in the world, resolved lazily."""

    def __init__(self, frame: np.ndarray, entries: dict[str, _Entry], where: str, root: str):
        self.frame, self.entries, self.where, self.root = frame, entries, where, root
        self.done: dict[str, np.ndarray] = {}
        self.busy: set[str] = set()

    def world(self, name: str | None, what: str) -> np.ndarray:
        """The world transform of the frame called ``name`` (the scope's own frame when None)."""
        if name is None or name in ("", self.root):
            return self.frame
        if name in self.done:
            return self.done[name]
        if name not in self.entries:
            known = ", ".join(sorted(self.entries)) or "none"
            raise _fail(self.where, f"{what}: relative_to {name!r}: no such frame in this scope (known: {known})")
        if name in self.busy:
            raise _fail(self.where, f"{what}: relative_to {name!r}: the poses refer to each other in a cycle")
        self.busy.add(name)
        entry = self.entries[name]
        where = _show(entry.pose_file or entry.file)
        m, rel = _pose(entry.pose_elem, where, f"{entry.kind} {name!r}")
        if rel is None and entry.kind == "frame":
            rel = entry.elem.get("attached_to") or None
        out = self.world(rel, f"{entry.kind} {name!r}") @ m
        self.busy.discard(name)
        self.done[name] = out
        return out


def _scope(elem, file: Path, frame, loader: _Loader, root: str, owner: str | None = None) -> _Scope:
    """The frames named in a ``<model>`` or ``<world>``: links, nested models, includes and frames."""
    where = _show(file)
    entries: dict[str, _Entry] = {}
    for child in elem:
        kind = _tag(child)
        if kind in ("link", "model", "frame"):
            entry = _Entry(kind, child, file, child)
            name = _name(child, where, kind)
        elif kind == "include":
            given = (_text(child, "name") or "").strip()
            label = f"model {given!r}" if given else f"model {owner!r}: include" if owner else "include"
            model, model_file = _include(child, file, loader, label)
            if model is None:  # a light or an actor: no collision geometry
                continue
            own = _child(child, "pose") is not None
            entry = _Entry("model", model, model_file, child if own else model, file if own else model_file,
                           (_text(child, "uri") or "").strip())
            name = given or _name(model, _show(model_file), "model")
        else:
            if kind in _SKIPPED and root == "world" and not (kind == "actor" and has_trajectory(child)):
                loader.skip(kind)  # an actor with a trajectory is a moving obstacle (planner.worlds.actors)
            continue
        if name in entries:
            raise _fail(where, f"{kind} {name!r}: the name is used twice in one scope")
        entries[name] = entry
    return _Scope(frame, entries, where, root)


#: what a world may hold that has no collision geometry: skipped, and counted in one warning
_SKIPPED = ("light", "actor", "plugin", "population", "road", "audio_source")
#: Gazebo's stock models, as gazebo_models writes them, for when they are not on the search path: the sun is a
#: light (skipped), the ground plane a plane (the floor)
_STOCK = {
    "sun": '<sdf version="1.6"><light type="directional" name="sun"/></sdf>',
    "ground_plane": '<sdf version="1.6"><model name="ground_plane"><static>true</static><link name="link">'
                    '<collision name="collision"><geometry><plane><normal>0 0 1</normal><size>100 100</size>'
                    '</plane></geometry></collision></link></model></sdf>',
}


def _stock(uri: str, loader: _Loader) -> ET.Element | None:
    """Gazebo's stock ``model://sun`` or ``model://ground_plane`` when no such model folder is found."""
    name = uri[len("model://"):].strip("/") if uri.startswith("model://") else ""
    if name not in _STOCK or _locate(loader.search, name, "", uri, want=_is_model_folder)[0] is not None:
        return None
    loader.stock.add(name)
    return ET.fromstring(_STOCK[name])


def _include(inc, file: Path, loader: _Loader, label: str) -> tuple[ET.Element | None, Path]:
    """The ``<model>`` element an ``<include>`` brings in, and the file it is written in; None for a light or
    an actor (counted as skipped)."""
    where = _show(file)
    uri_el = _child(inc, "uri")
    uri = (uri_el.text or "").strip() if uri_el is not None else ""
    if not uri:
        raise _fail(where, f"{label}: <include> without a <uri>")
    if inc.get("placement_frame") or _child(inc, "placement_frame") is not None:
        raise _fail(where, f"{label} ({uri}): placement_frame is not supported")
    key = (uri, str(file))
    if key in loader.includes:  # a model included many times is found and parsed once
        root, sdf = loader.includes[key]
    else:
        root, sdf = _included(uri, file, loader, label)
        loader.includes[key] = root, sdf
    model = _child(root, "model") if _tag(root) == "sdf" else None
    if model is None:
        other = next((_tag(c) for c in root if _tag(c) in _SKIPPED), None) if _tag(root) == "sdf" else None
        if other is not None:
            if sdf is not file:  # the stock sun is said in its own line
                loader.skip(other)
            return None, sdf
        raise _fail(_show(sdf), f"included by {where} ({uri}): no <model> in it")
    return model, sdf


def _included(uri: str, file: Path, loader: _Loader, label: str) -> tuple[ET.Element, Path]:
    """The root element of the file an include's URI names, and that file (``file`` for a stock model)."""
    where = _show(file)
    root, sdf = _stock(uri, loader), file
    if root is None:
        target = _resolve_uri(uri, file, f"{where}: {label}", loader)
        sdf = _model_sdf(target, f"{where}: {label} ({uri})", loader) if target.is_dir() else target
        if sdf.suffix.lower() not in WORLD_SUFFIXES:
            raise _fail(where, f"{label} ({uri}): {_show(sdf)} is not an SDF file (expected a model folder or .sdf)")
        root = _parse_xml(sdf, loader)
    return root, sdf


def _collision(col, link_frame, scope: _Scope, prefix: str, file: Path, loader: _Loader) -> None:
    """One ``<collision>``: its geometry in the world frame, a Part (or the floor, for a plane)."""
    where = _show(file)
    cname = _name(col, where, "collision")
    model, _, link = prefix.rstrip("/").rpartition("/")
    what = f"model {model!r}, link {link!r}, collision {cname!r}"
    m, rel = _pose(col, where, what)
    frame = (scope.world(rel, what) if rel is not None else link_frame) @ m
    geom = _child(col, "geometry")
    shapes = [g for g in geom] if geom is not None else []
    kinds = {_tag(g) for g in shapes}
    if len(shapes) != 1 and kinds != {"polyline"}:  # SDF lets a geometry hold several polylines
        raise _fail(where, f"{what}: <geometry> must hold exactly one shape, found {len(shapes)}")
    shape = shapes[0]
    kind = _tag(shape)
    name = f"{prefix}{cname}"
    if kind == "empty":
        return
    if kind == "plane":
        normal = _numbers(_text(shape, "normal", "0 0 1"), 3, where, f"{what}: plane <normal>")
        n = frame[:3, :3] @ np.asarray(normal)
        if np.linalg.norm(n) == 0 or n[2] / np.linalg.norm(n) < 1 - 1e-9:
            raise _fail(where, f"{what}: a plane whose normal ({', '.join(f'{c:.3g}' for c in n)}) is not vertical "
                               "and upward; only a floor plane is supported")
        loader.floors.append(float(frame[2, 3]))
        return
    if kind == "mesh":
        _mesh_collision(shape, frame, name, file, what, loader)
        return
    if kind == "polyline":
        tris = np.concatenate([polyline_triangles(*_polyline(g, where, what)) for g in shapes])
    else:
        tris = _primitive(shape, kind, where, what)
    loader.add([Part(name, _transform(tris, frame), True, str(file))], where, what)


def _model(elem, file: Path, frame, prefix: str, loader: _Loader, uri: str = "") -> None:
    """A ``<model>``: its links' collisions and its nested models and includes, recursively."""
    where = _show(file)
    label = f"model {prefix.rstrip('/')!r}"
    loader.chain.append(uri or prefix.rstrip("/").rpartition("/")[2])
    loader.models += 1
    if loader.models > MAX_WORLD_MODELS:
        raise _fail(where, f"{label}: the world expands to more than {MAX_WORLD_MODELS:,} models{loader.via()}")
    if len(loader.stack) > _MAX_INCLUDE_DEPTH:
        raise _fail(where, f"{label}: models nested deeper than {_MAX_INCLUDE_DEPTH} (an include cycle?)")
    if elem.get("placement_frame"):
        raise _fail(where, f"{label}: placement_frame is not supported")
    scope = _scope(elem, file, frame, loader, "__model__", prefix.rstrip("/").rpartition("/")[2])
    loader.stack.append(prefix)
    for name, entry in scope.entries.items():
        if entry.kind == "link":
            link_frame = scope.world(name, f"link {name!r}")
            for col in _children(entry.elem, "collision"):
                _collision(col, link_frame, scope, f"{prefix}{name}/", file, loader)
        elif entry.kind == "model":
            _model(entry.elem, entry.file, scope.world(name, f"model {name!r}"), f"{prefix}{name}/", loader,
                   entry.uri)
    loader.stack.pop()
    loader.chain.pop()


def _skipped_line(where: str, loader: _Loader) -> None:
    """One warning for everything skipped (by kind and count), one for Gazebo's stock models used."""
    if loader.stock:
        names = ", ".join(f"model://{n}" for n in sorted(loader.stock))
        loader.warn(f"{where}: {names} not found on the model path: taken as Gazebo's stock models (the sun a "
                    "light, skipped; the ground plane the floor at its pose)")
    if loader.skipped:
        kinds = ", ".join(f"{n} {k.partition(' ')[0]}{'s' if n > 1 else ''}{k.partition(' ')[1]}{k.partition(' ')[2]}"
                          for k, n in sorted(loader.skipped.items()))
        loader.warn(f"{where}: skipped what has no collision geometry: {kinds}")


def _load_world(path: Path, model_path) -> Scene:
    loader = _Loader(_search_path(path, model_path))
    root = _parse_xml(path, loader)
    where = _show(path)
    if _tag(root) != "sdf":
        raise _fail(where, f"not an SDF file: the root element is <{_tag(root)}>, not <sdf>")
    worlds = _children(root, "world")
    if not worlds and _child(root, "model") is None:
        raise _fail(where, "<sdf> holds neither a <world> nor a <model>")
    for holder in worlds or [root]:
        scope = _scope(holder, path, np.eye(4), loader, "world")
        for name, entry in scope.entries.items():
            if entry.kind == "model":
                before = (len(loader.parts), len(loader.floors))
                loader.chain.append(where)
                _model(entry.elem, entry.file, scope.world(name, f"model {name!r}"), f"{name}/", loader, entry.uri)
                loader.chain.pop()
                if (len(loader.parts), len(loader.floors)) == before:
                    loader.skip("model without collision geometry")
            elif entry.kind == "link":
                raise _fail(where, f"link {name!r}: a link outside any model")
    _skipped_line(where, loader)
    _check_units(loader)
    floors = sorted(set(loader.floors))
    if len(floors) > 1:
        loader.warn(f"{where}: planes at several heights ({', '.join(f'{z:g}' for z in floors)}); "
                    f"the highest, {floors[-1]:g}, is the floor")
    return Scene(tuple(loader.parts), (), floors[-1] if floors else None, tuple(sorted(loader.files)),
                 tuple(loader.warnings))
