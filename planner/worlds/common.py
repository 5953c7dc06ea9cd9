"""What every world format shares: the file suffixes and limits, :class:`Part` and :class:`Scene`, one-line
errors, bounded numbers and the pose transforms.

Every bad input raises :class:`~planner.errors.PlanInputError` with one line naming the file and the
element (:func:`_fail`); paths in messages are relative to the working folder when inside it (:func:`_show`).
"""
from __future__ import annotations

import math
import os
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path

import numpy as np

from ..errors import PlanInputError

MESH_SUFFIXES = (".stl", ".obj", ".ply", ".dae", ".glb", ".gltf")
WORLD_SUFFIXES = (".world", ".sdf")
MAP_SUFFIXES = (".yaml", ".yml")
#: the largest amount by which a tessellated round shape may stand out, as a fraction of its radius
ROUND_EXCESS = 0.01
#: the most triangles a world (every instance of every mesh and primitive) or one mesh file may expand to
MAX_WORLD_TRIANGLES = 5_000_000
#: the smallest size (m) of a primitive's dimension; a triangle of less area than its square is dropped
MIN_SIZE = 1e-6
#: a world whose geometry spans more than this (m), or a mesh more than :data:`UNIT_RATIO` times larger than
#: the median model, is taken for a mesh in the wrong unit (millimetres) when that mesh has no ``<scale>``
MAX_UNSCALED_EXTENT = 200.0
UNIT_RATIO = 100.0
#: the largest magnitude of a number in a world, a mesh or a map (metres, or a factor): the products of a few
#: such (a scale times a vertex times COLLADA's unit, a triangle's area) stay far from float overflow
MAX_NUMBER = 1e9


@dataclass(frozen=True, eq=False)
class Part:
    """One connected triangle surface, in the world frame, in metres.

    Attributes
    ----------
    name : str
        Where it came from: ``model/link/collision`` (nested models joined by ``/``), or a mesh file's stem.
    triangles : numpy.ndarray
        ``(n, 3, 3)`` float64, C-contiguous: the corners of each triangle.
    closed : bool
        True when the surface is watertight and consistently (outward) oriented, so a point inside it is
        inside an obstacle; False for an open surface (a wall plane, a single quad).
    source : str
        The file (or the URI as written) it came from.
    """

    name: str
    triangles: np.ndarray
    closed: bool
    source: str


@dataclass(frozen=True)
class Scene:
    """Everything one file contributes: triangle parts, axis-aligned boxes, the floor, the files read.

    Attributes
    ----------
    parts : tuple of Part
    boxes : tuple of (name, min, max)
        Axis-aligned boxes in metres (occupancy maps).
    floor : float or None
        z of the ground plane, if the file has one (``0.0`` for occupancy maps).
    files : tuple of str
        Every file read, absolute, sorted, unique.
    warnings : tuple of str
        Things used with doubt (a URI matched in another letter case, planes at several heights).
    """

    parts: tuple[Part, ...]
    boxes: tuple[tuple[str, tuple[float, float, float], tuple[float, float, float]], ...] = ()
    floor: float | None = None
    files: tuple[str, ...] = ()
    warnings: tuple[str, ...] = ()


def _show(path) -> str:
    """A path for a message: relative to the working folder when inside it."""
    return _shown(str(path), os.getcwd())


@lru_cache(maxsize=4096)  # a world of thousands of models names its few files thousands of times
def _shown(path: str, cwd: str) -> str:
    p = Path(path)
    try:
        return str(p.resolve().relative_to(Path(cwd).resolve()))
    except (ValueError, OSError):
        return str(p)


def _fail(where, what: str) -> PlanInputError:
    text = f"{where}: {what}" if where else what
    return PlanInputError(" ".join(text.split()))


def _require_file(path: Path) -> Path:
    if not path.exists():
        raise _fail(_show(path), "file not found")
    if path.is_dir():
        raise _fail(_show(path), "is a folder, not a file")
    if not path.is_file():  # a FIFO named x.stl would be read until someone wrote to it
        raise _fail(_show(path), "not a regular file (a device or a pipe)")
    return path


def _rotation(roll: float, pitch: float, yaw: float) -> np.ndarray:
    """``Rz(yaw) @ Ry(pitch) @ Rx(roll)``: SDF's roll, pitch and yaw (extrinsic X, Y, Z)."""
    cr, sr, cp, sp, cy, sy = math.cos(roll), math.sin(roll), math.cos(pitch), math.sin(pitch), \
        math.cos(yaw), math.sin(yaw)
    rx = np.array([[1, 0, 0], [0, cr, -sr], [0, sr, cr]])
    ry = np.array([[cp, 0, sp], [0, 1, 0], [-sp, 0, cp]])
    rz = np.array([[cy, -sy, 0], [sy, cy, 0], [0, 0, 1]])
    return rz @ ry @ rx


def _matrix(pose, scale=(1.0, 1.0, 1.0)) -> np.ndarray:
    """The 4 x 4 transform of a pose ``(x, y, z, roll, pitch, yaw)`` applied after a scale."""
    m = np.eye(4)
    m[:3, :3] = _rotation(*pose[3:6]) @ np.diag(np.asarray(scale, dtype=float))
    m[:3, 3] = pose[:3]
    return m


def _quaternion(qx, qy, qz, qw) -> np.ndarray:
    n = math.sqrt(qx * qx + qy * qy + qz * qz + qw * qw)
    if n == 0:
        raise ValueError("a zero quaternion")
    x, y, z, w = qx / n, qy / n, qz / n, qw / n
    return np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                     [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                     [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]])


def _bounded(value) -> bool:
    """Whether ``value`` is a number (not a bool) whose magnitude is at most :data:`MAX_NUMBER` (so finite)."""
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        return False
    return abs(value) <= MAX_NUMBER  # False for NaN; an integer of any size compares exactly


def _numbers(text, count, where, what, *, positive=False, nonzero=False) -> list[float]:
    """``count`` finite numbers of magnitude at most :data:`MAX_NUMBER` separated by white space, or a
    one-line error naming ``what``."""
    words = (text or "").split()
    try:
        values = [float(w) for w in words]
    except ValueError:
        raise _fail(where, f"{what}: expected {count} numbers, got {' '.join(words)!r}") from None
    if len(values) != count:
        raise _fail(where, f"{what}: expected {count} numbers, got {len(values)} ({' '.join(words)!r})")
    if not all(math.isfinite(v) for v in values):
        raise _fail(where, f"{what}: numbers must be finite, got {' '.join(words)!r}")
    if not all(_bounded(v) for v in values):
        raise _fail(where, f"{what}: numbers must lie within +-{MAX_NUMBER:g}, got {' '.join(words)!r}")
    if positive and not all(v > 0 for v in values):
        raise _fail(where, f"{what}: must be positive, got {' '.join(words)!r}")
    if nonzero and not all(v != 0 for v in values):
        raise _fail(where, f"{what}: must not be zero, got {' '.join(words)!r}")
    return values


def _triangles_of(vertices: np.ndarray, faces) -> np.ndarray:
    return np.ascontiguousarray(np.asarray(vertices, dtype=float)[np.asarray(faces)], dtype=np.float64)


def _transform(tris: np.ndarray, m: np.ndarray) -> np.ndarray:
    """Triangles ``(n, 3, 3)`` through a 4 x 4 transform, their winding kept outward under a mirror."""
    out = tris @ m[:3, :3].T + m[:3, 3]
    if np.linalg.det(m[:3, :3]) < 0:
        out = out[:, ::-1]
    return np.ascontiguousarray(out, dtype=np.float64)


def _tag(elem) -> str:
    """An XML element's tag without its namespace (SDF's, COLLADA's)."""
    return elem.tag.rpartition("}")[2]
