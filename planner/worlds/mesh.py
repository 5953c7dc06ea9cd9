"""Mesh files (STL, OBJ, PLY, COLLADA, glTF/GLB) as :class:`~planner.worlds.common.Part` s in metres.

* **Meshes** load with trimesh (pycollada for COLLADA), through the file's own scene graph.  trimesh keeps
  a COLLADA file's coordinates in the file's unit (it only notes the unit in its metadata) and ignores
  ``<up_axis>``; this module scales by ``<asset><unit meter>``, as Gazebo's ColladaLoader does.  Gazebo
  (gz-common's ColladaLoader) ignores ``<up_axis>``, so by default so does this module; ``load_mesh(...,
  up_axis=True)`` turns Y_UP and X_UP files to Z_UP instead (Y_UP: ``(x, y, z) -> (x, -z, y)``, a +90 degree
  turn about x).  glTF/GLB are Y-up by their specification, but Gazebo (assimp) and trimesh both take their
  coordinates (after the file's node transforms) as they are, so no turn is applied.  STL, OBJ and PLY
  carry no unit: metres are assumed.  Each mesh is welded (vertices at the same position merged) and split
  into connected components (faces sharing an edge); each component is a :class:`Part`, ``closed`` when
  it is watertight with a consistent winding (its winding is then turned outward), else an open surface.
* **Units**: a mesh with no ``<scale>`` and no unit of its own (STL, OBJ, PLY; COLLADA without ``<unit>``)
  that makes the world span more than :data:`MAX_UNSCALED_EXTENT` m, or is :data:`UNIT_RATIO` times the
  median model, is refused as a mesh in millimetres, naming the fix (here for a mesh alone, in
  :mod:`planner.worlds.sdf_geometry` for a world's).
* **Size**: a mesh expands to at most :data:`MAX_WORLD_TRIANGLES` triangles and a COLLADA scene to at most
  :data:`MAX_MESH_INSTANCES` node instances, counted before trimesh builds any.

trimesh is imported only when a mesh is loaded (it is the ``worlds`` extra).
"""
from __future__ import annotations

import math
import warnings
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np

from ..errors import PlanInputError
from .common import (
    MAX_NUMBER,
    MAX_UNSCALED_EXTENT,
    MAX_WORLD_TRIANGLES,
    MESH_SUFFIXES,
    MIN_SIZE,
    Part,
    _fail,
    _matrix,
    _numbers,
    _require_file,
    _show,
    _tag,
    _transform,
)

#: the most node instances a COLLADA scene may expand to (``<instance_node>`` inside nodes multiply)
MAX_MESH_INSTANCES = 100_000
_EXTRA_HINT = "loading meshes needs the worlds extra: pip install 'rsm-tune[worlds]'"


def _trimesh(where):
    try:
        import trimesh  # the worlds extra, imported only when a mesh is loaded
    except ImportError:
        raise _fail(where, _EXTRA_HINT) from None
    return trimesh


def _collada_asset(path: Path) -> tuple[float | None, str, ET.Element]:
    """``(unit in metres or None when the file gives none, up axis, root)`` from a COLLADA file's top
    ``<asset>``."""
    try:
        root = ET.parse(path).getroot()
    except (ET.ParseError, OSError) as exc:
        raise _fail(_show(path), f"does not load as a mesh (not valid XML: {exc})") from None
    except RecursionError:
        raise _fail(_show(path), "does not load as a mesh (nested too deeply)") from None
    meter, up = None, "Y_UP"
    asset = next((c for c in root if c.tag.rpartition("}")[2] == "asset"), None)
    for child in asset if asset is not None else ():
        tag = child.tag.rpartition("}")[2]
        if tag == "unit" and child.get("meter") is not None:
            meter = _numbers(child.get("meter"), 1, _show(path), "<unit meter>", positive=True)[0]
        elif tag == "up_axis":
            up = (child.text or "").strip().upper() or "Y_UP"
    return meter, up, root


def _collada_size(root: ET.Element, path: Path) -> None:
    """Refuse a COLLADA scene whose nodes expand (``<instance_node>`` within nodes multiply) to more than
    :data:`MAX_MESH_INSTANCES` instances or :data:`MAX_WORLD_TRIANGLES` triangles, counted before trimesh
    builds any."""
    where = _show(path)
    tri: dict[str, int] = {}
    nodes: dict[str, ET.Element] = {}
    for el in root.iter():
        tag = _tag(el)
        if tag == "geometry" and el.get("id"):
            tri[el.get("id")] = sum(_prim_count(p) for p in el.iter() if _tag(p) in ("triangles", "polylist",
                                                                                       "polygons", "trifans",
                                                                                       "tristrips"))
        elif tag == "node" and el.get("id"):
            nodes.setdefault(el.get("id"), el)
    memo: dict[int, tuple[int, int]] = {}
    busy: set[int] = set()

    def size(node) -> tuple[int, int]:
        key = id(node)
        if key in memo:
            return memo[key]
        if key in busy:
            raise _fail(where, "does not load as a mesh (<instance_node>s refer to each other in a cycle)")
        busy.add(key)
        count, tris = 1, 0
        for child in node:
            tag = _tag(child)
            ref = (child.get("url") or "").lstrip("#")
            if tag == "node":
                c, t = size(child)
            elif tag == "instance_node" and ref in nodes:
                c, t = size(nodes[ref])
            elif tag == "instance_geometry":
                c, t = 1, tri.get(ref, 0)
            else:
                continue
            count, tris = count + c, tris + t
        busy.discard(key)
        memo[key] = (count, tris)
        if count > MAX_MESH_INSTANCES or tris > MAX_WORLD_TRIANGLES:
            raise _fail(where, f"its <node>s expand to {count:,} instances and {tris:,} triangles, more than "
                               f"{MAX_MESH_INSTANCES:,} instances or {MAX_WORLD_TRIANGLES:,} triangles")
        return memo[key]

    try:
        for scene in (el for el in root.iter() if _tag(el) == "visual_scene"):
            size(scene)
    except RecursionError:
        raise _fail(where, "does not load as a mesh (its nodes are nested too deeply)") from None


def _prim_count(prim) -> int:
    try:
        return max(int(prim.get("count") or 0), 0)
    except ValueError:
        return 0


def _referenced(path: Path, uris) -> None:
    """Refuse a file a mesh refers to (a glTF buffer, a COLLADA image) that exists but is not a regular
    file: a FIFO would block the reader for ever."""
    from urllib.parse import unquote

    for uri in uris:
        if not isinstance(uri, str) or not uri or uri.startswith("data:") or "://" in uri and \
                not uri.startswith("file://"):
            continue
        ref = Path(unquote(uri[len("file://"):] if uri.startswith("file://") else uri))
        ref = ref if ref.is_absolute() else path.parent / ref
        try:
            bad = ref.exists() and not ref.is_file()
        except (OSError, ValueError):
            bad = False
        if bad:
            raise _fail(_show(path), f"refers to {uri!r}, which is not a regular file (a folder, a device or a pipe)")


def _gltf_uris(path: Path) -> list:
    """The ``uri`` of every buffer and image of a glTF (JSON) or GLB (its JSON chunk) file."""
    import json
    import struct

    try:
        data = path.read_bytes()
        if path.suffix.lower() == ".glb":
            if len(data) < 20 or data[:4] != b"glTF":
                return []
            length, kind = struct.unpack_from("<I4s", data, 12)
            if kind != b"JSON":
                return []
            data = data[20:20 + length]
        doc = json.loads(data)
    except (OSError, ValueError, RecursionError, struct.error):
        return []  # trimesh then says what is wrong with it
    if not isinstance(doc, dict):
        return []
    return [item.get("uri") for key in ("buffers", "images") for item in (doc.get(key) or [])
            if isinstance(doc.get(key), list) and isinstance(item, dict)]


def _stl_binary(path: Path, data: bytes) -> bool:
    """Whether an STL is binary (84 + 50 n bytes for the n triangles its header gives); refuse one that is
    neither that nor text."""
    if len(data) >= 84 and len(data) == 84 + 50 * int.from_bytes(data[80:84], "little"):
        if int.from_bytes(data[80:84], "little") > MAX_WORLD_TRIANGLES:
            raise _fail(_show(path), f"{int.from_bytes(data[80:84], 'little'):,} triangles, more than "
                                     f"{MAX_WORLD_TRIANGLES:,}")
        return True
    if data.lstrip()[:5].lower() == b"solid" and b"\0" not in data:
        return False
    said = f"its header gives {int.from_bytes(data[80:84], 'little'):,} triangles" if len(data) >= 84 else "too short"
    raise _fail(_show(path), f"does not load as a mesh: not an ASCII STL, nor a binary one ({said}, which needs "
                             f"84 + 50 bytes each; the file has {len(data):,} bytes)")


_UP_TURNS = {"Y_UP": (math.pi / 2, 0.0, 0.0), "X_UP": (0.0, -math.pi / 2, 0.0), "Z_UP": (0.0, 0.0, 0.0)}


def _load_source(path: Path, trimesh):
    """What trimesh.load reads: the path, or (for text formats not in UTF-8) the text re-encoded so that
    trimesh needs no encoding detector."""
    suffix = path.suffix.lower()
    if suffix not in (".stl", ".obj", ".ply"):
        return {"file_obj": str(path)}
    import io

    data = path.read_bytes()
    if (suffix == ".stl" and _stl_binary(path, data)) or (suffix == ".ply" and b"binary" in data[:200]):
        return {"file_obj": str(path)}
    try:
        data.decode("utf-8")
        return {"file_obj": str(path)}
    except UnicodeDecodeError:
        pass
    text = data.decode("latin-1").encode("utf-8")  # every byte is a Latin-1 character: names and comments
    return {"file_obj": io.BytesIO(text), "file_type": suffix[1:],
            "resolver": trimesh.resolvers.FilePathResolver(str(path))}


def _file_triangles(path: Path, *, up_axis: bool) -> tuple[np.ndarray, bool]:
    """All triangles of a mesh file, through its scene graph, in metres (COLLADA's unit applied); and
    whether the file gives its unit (COLLADA's ``<unit>``; glTF is in metres by its specification)."""
    trimesh = _trimesh(_show(path))
    suffix = path.suffix.lower()
    frame = np.eye(4)
    unit = suffix in (".glb", ".gltf")
    if suffix == ".dae":
        meter, up, root = _collada_asset(path)
        unit = meter is not None
        _collada_size(root, path)
        _referenced(path, [(e.text or "").strip() for e in root.iter() if _tag(e) == "init_from"])
        if up_axis:
            if up not in _UP_TURNS:
                raise _fail(_show(path), f"<up_axis>: unknown value {up!r} (expected X_UP, Y_UP or Z_UP)")
            frame = _matrix((0.0, 0.0, 0.0, *_UP_TURNS[up]))
        frame = frame @ np.diag([meter or 1.0] * 3 + [1.0])
    elif unit:
        _referenced(path, _gltf_uris(path))
    try:
        with warnings.catch_warnings(), np.errstate(all="ignore"):  # a bad file is said in one line, below
            warnings.simplefilter("ignore")
            scene = trimesh.load(**_load_source(path, trimesh), force="scene", process=False)
            pieces = []
            for node in scene.graph.nodes_geometry:
                matrix, name = scene.graph[node]
                geom = scene.geometry.get(name)
                if isinstance(geom, trimesh.Trimesh) and len(geom.faces):
                    pieces.append(_transform(np.asarray(geom.triangles, dtype=float), frame @ matrix))
    except PlanInputError:
        raise
    except ImportError as exc:
        if (exc.name or "").partition(".")[0] in ("trimesh", "collada"):
            raise _fail(_show(path), f"{_EXTRA_HINT} ({exc})") from None
        raise _fail(_show(path), f"does not load as a mesh (its reader needs {exc.name or exc}, which is not "
                                 "installed)") from None
    except Exception as exc:  # any reader's failure on a bad file is bad input
        raise _fail(_show(path), f"does not load as a mesh ({type(exc).__name__}: {exc})") from None
    tris = np.concatenate(pieces) if pieces else np.zeros((0, 3, 3))
    if len(tris) > MAX_WORLD_TRIANGLES:
        raise _fail(_show(path), f"{len(tris):,} triangles, more than {MAX_WORLD_TRIANGLES:,}")
    if not np.all(np.isfinite(tris)):
        raise _fail(_show(path), "does not load as a mesh (vertices that are not finite numbers)")
    if len(tris) and np.abs(tris).max() > MAX_NUMBER:
        raise _fail(_show(path), f"vertices beyond +-{MAX_NUMBER:g} m (the coordinate {np.abs(tris).max():.3g})")
    area = np.linalg.norm(np.cross(tris[:, 1] - tris[:, 0], tris[:, 2] - tris[:, 0]), axis=1)
    tris = tris[area > 0]
    if not len(tris):
        raise _fail(_show(path), "does not load as a mesh (it holds no triangles)")
    return tris, unit


def _components(tris: np.ndarray, name: str, source: str) -> list[Part]:
    """Welded, split into connected components, each a Part (closed ones turned outward)."""
    import trimesh  # the worlds extra; _file_triangles checked it is there

    with warnings.catch_warnings(), np.errstate(all="ignore"):  # a flat closed part: its volume is 0 / 0
        warnings.simplefilter("ignore")
        return _split(trimesh, tris, name, source)


def _split(trimesh, tris: np.ndarray, name: str, source: str) -> list[Part]:
    from scipy.sparse import coo_matrix
    from scipy.sparse.csgraph import connected_components

    mesh = trimesh.Trimesh(vertices=tris.reshape(-1, 3), faces=np.arange(len(tris) * 3).reshape(-1, 3),
                           process=True, validate=False)
    # components over shared edges (trimesh's own split gives some faces twice at non-manifold edges)
    adj = np.asarray(mesh.face_adjacency).reshape(-1, 2)
    n = len(mesh.faces)
    graph = coo_matrix((np.ones(len(adj)), (adj[:, 0], adj[:, 1])), shape=(n, n))
    _, labels = connected_components(graph, directed=False)
    parts = []
    for label in np.unique(labels):
        comp = trimesh.Trimesh(vertices=mesh.vertices, faces=mesh.faces[labels == label], process=False)
        closed = bool(comp.is_watertight and comp.is_winding_consistent)
        t = np.asarray(comp.triangles, dtype=float)
        if closed and comp.volume < 0:
            t = t[:, ::-1]
        parts.append(Part(name, np.ascontiguousarray(t, dtype=np.float64), closed, source))
    return parts


def load_mesh(path, *, pose=(0, 0, 0, 0, 0, 0), scale=(1, 1, 1), name=None, up_axis=False,
              check_unit=False) -> tuple[Part, ...]:
    """One mesh file as Parts in the world frame: scaled, then turned by roll-pitch-yaw, then moved.

    Parameters
    ----------
    path : str or Path
        An STL, OBJ, PLY, DAE (COLLADA), GLB or glTF file.
    pose : sequence of 6 floats
        ``x y z roll pitch yaw`` (radians); the rotation is ``Rz(yaw) Ry(pitch) Rx(roll)``.
    scale : sequence of 3 floats
        Non-zero factors along the mesh's own axes (a negative one mirrors it).
    name : str, optional
        The Parts' name; by default the file's stem.
    up_axis : bool
        Turn a COLLADA file declaring Y_UP or X_UP to Z_UP; by default the axes are kept, as Gazebo does.
    check_unit : bool
        Refuse a mesh that spans more than :data:`MAX_UNSCALED_EXTENT` metres when its file gives no unit
        (an STL in millimetres): for a mesh given without a scale.

    Returns
    -------
    tuple of Part
        One per connected component.

    Raises
    ------
    PlanInputError
        A missing file, a file that does not load as a mesh, one with no triangles, a bad pose or scale.
    """
    path = Path(path)
    where = _show(path)
    pose = _numbers(" ".join(map(str, pose)), 6, where, "pose")
    scale = _numbers(" ".join(map(str, scale)), 3, where, "scale", nonzero=True)
    if path.suffix.lower() not in MESH_SUFFIXES:
        raise _fail(where, f"not a mesh file (expected one of {', '.join(MESH_SUFFIXES)})")
    tris, unit = _file_triangles(_require_file(path), up_axis=up_axis)
    placed = _placed(_transform(tris, _matrix(pose, scale)), path, "mesh")
    if check_unit and not unit and _span(placed) > MAX_UNSCALED_EXTENT:
        raise _fail(where, f"this mesh is {_span(placed):,.4g} m across, more than {MAX_UNSCALED_EXTENT:g} m: is it "
                           "in millimetres? Give it a scale of 0.001 (a workshop's `scale: 0.001`, a world's "
                           "<scale>0.001 0.001 0.001</scale>) or the file a <unit>; a scale of 1 says it is in metres")
    return tuple(_components(placed, name or path.stem, str(path)))


def _span(tris: np.ndarray) -> float:
    """The largest side of the triangles' bounding box."""
    flat = tris.reshape(-1, 3)
    return float(np.max(flat.max(axis=0) - flat.min(axis=0)))


def _placed(tris: np.ndarray, path: Path, what: str) -> np.ndarray:
    """A mesh's triangles after its scale and pose: within :data:`MAX_NUMBER`, triangles of less area than
    :data:`MIN_SIZE` squared dropped (those a scale flattened), some left."""
    where = _show(path)
    with np.errstate(over="ignore", invalid="ignore"):
        if not np.all(np.isfinite(tris)) or np.abs(tris).max() > MAX_NUMBER:
            raise _fail(where, f"{what}: after its scale and pose the mesh reaches beyond +-{MAX_NUMBER:g} m")
        area = np.linalg.norm(np.cross(tris[:, 1] - tris[:, 0], tris[:, 2] - tris[:, 0]), axis=1) / 2
    tris = tris[area >= MIN_SIZE ** 2]
    if not len(tris):
        raise _fail(where, f"{what}: after its scale no triangle has an area of {MIN_SIZE:g} m squared or more "
                           "(a scale of zero thickness?)")
    return np.ascontiguousarray(tris)
