"""MovingAI's 3D voxel benchmark maps (Brewer and Sturtevant, SoCS 2018: the Warframe set) as workshops.

A ``.3dmap`` file is a header ``voxel X Y Z`` (the listed voxels are blocked) or ``rev_voxel X Y Z``
(the listed voxels are free, every other one blocked), then one ``x y z`` line a voxel, indices from 0.
Voxel ``(x, y, z)`` is the cube ``[x, x + 1] x [y, y + 1] x [z, z + 1]`` times the voxel size (1 m unless
given), inside the bounds ``[0, X] x [0, Y] x [0, Z]``.  Blocked voxels are merged into boxes (runs
along x, identical runs along y, identical rectangles along z): the same solid as one unit box a voxel,
so the grid, the distance fields and every planner see exactly what a YAML workshop of unit boxes gives.

A ``.3dscen`` file (``version 1`` or ``version 2``, the map's name, then one problem a line: ``sx sy sz
tx ty tz cost ...``) lists start and goal voxels; :func:`load_voxel_scenarios` gives them as flights
between voxel centres, with the benchmark's optimal cost (in voxels) kept as ``optimal_cost``.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np

from .errors import PlanInputError
from .worlds.common import Scene, _require_file, _show
from .worlds.occupancy import _merge_cells

VOXEL_SUFFIX = ".3dmap"
#: the most voxels (X * Y * Z) a voxel map may have: its occupancy is held as one byte a voxel
MAX_MAP_VOXELS = 200_000_000
#: the largest voxel map file read (a blocked voxel is one short line)
MAX_MAP_BYTES = 2 ** 30


def _lines(path: Path):
    _require_file(path)
    if path.stat().st_size > MAX_MAP_BYTES:
        raise PlanInputError(f"{_show(path)}: larger than {MAX_MAP_BYTES // 2 ** 20} MiB")
    with path.open("rb") as fh:
        for number, raw in enumerate(fh, start=1):
            try:
                text = raw.decode("ascii").strip()
            except UnicodeDecodeError:
                raise PlanInputError(f"{_show(path)}: line {number}: not ASCII text") from None
            if text:
                yield number, text


def _header(path: Path, number: int, text: str) -> tuple[bool, tuple[int, int, int]]:
    words = text.split()
    if len(words) != 4 or words[0] not in ("voxel", "rev_voxel"):
        raise PlanInputError(f"{_show(path)}: line {number}: expected the header 'voxel X Y Z' or 'rev_voxel X Y Z', "
                             f"got {text[:60]!r}")
    try:
        shape = tuple(int(w) for w in words[1:])
    except ValueError:
        raise PlanInputError(f"{_show(path)}: line {number}: the map's size must be three whole numbers") from None
    if min(shape) < 1 or np.prod(shape, dtype=float) > MAX_MAP_VOXELS:
        raise PlanInputError(f"{_show(path)}: line {number}: a map of {shape[0]} x {shape[1]} x {shape[2]} voxels: "
                             f"each size must be at least 1 and the map at most {MAX_MAP_VOXELS:,} voxels")
    return words[0] == "rev_voxel", shape


def read_voxel_map(path) -> np.ndarray:
    """The blocked voxels of a ``.3dmap`` file: a bool array ``(X, Y, Z)``.

    Raises
    ------
    PlanInputError
        A missing or non-regular file, a bad header, a line that is not three whole numbers within the
        map (naming its line number).
    """
    path = Path(path)
    lines = _lines(path)
    first = next(lines, None)
    if first is None:
        raise PlanInputError(f"{_show(path)}: empty: expected the header 'voxel X Y Z'")
    reverse, shape = _header(path, *first)
    listed = np.zeros(shape, dtype=bool)
    for number, text in lines:
        words = text.split()
        try:
            x, y, z = (int(w) for w in words)
        except ValueError:
            raise PlanInputError(f"{_show(path)}: line {number}: expected a voxel 'x y z' (three whole numbers), "
                                 f"got {text[:60]!r}") from None
        if not (0 <= x < shape[0] and 0 <= y < shape[1] and 0 <= z < shape[2]):
            raise PlanInputError(f"{_show(path)}: line {number}: voxel ({x}, {y}, {z}) lies outside the map "
                                 f"({shape[0]} x {shape[1]} x {shape[2]})")
        listed[x, y, z] = True
    return ~listed if reverse else listed


def voxel_boxes(blocked: np.ndarray) -> list[tuple[int, int, int, int, int, int]]:
    """Boxes ``(x0, x1, y0, y1, z0, z1)`` (voxel indices, ends exclusive) whose union is exactly the blocked
    voxels: each z slice's rectangles (runs along x merged along y), then identical rectangles in
    consecutive slices merged along z."""
    out, open_ = [], {}
    depth = blocked.shape[2]
    for z in range(depth + 1):
        rects = set()
        if z < depth:  # _merge_cells works on rows (here y) of columns (here x)
            rects = {(c0, c1, r0, r1) for r0, r1, c0, c1 in _merge_cells(blocked[:, :, z].T)}
        for rect in [r for r in open_ if r not in rects]:
            out.append((*rect, open_.pop(rect), z))
        for rect in rects:
            open_.setdefault(rect, z)
    return sorted(out)


def map_bounds(path, voxel: float = 1.0) -> tuple[list[float], list[float]]:
    """The bounds ``(min, max)`` in metres of a ``.3dmap`` (from its header alone)."""
    path = Path(path)
    first = next(_lines(path), None)
    if first is None:
        raise PlanInputError(f"{_show(path)}: empty: expected the header 'voxel X Y Z'")
    _, shape = _header(path, *first)
    return [0.0, 0.0, 0.0], [float(s * voxel) for s in shape]


def load_voxel_map(path, voxel: float = 1.0) -> Scene:
    """A ``.3dmap`` as a :class:`planner.worlds.Scene` of axis-aligned boxes (metres: voxel indices x ``voxel``)."""
    path = Path(path)
    if not (np.isfinite(voxel) and 0 < voxel <= 1e3):
        raise PlanInputError(f"{_show(path)}: voxel: the voxel size must be a positive number of metres, got {voxel!r}")
    blocked = read_voxel_map(path)
    boxes = tuple((f"{path.stem}[{x0}:{x1},{y0}:{y1},{z0}:{z1}]", (x0 * voxel, y0 * voxel, z0 * voxel),
                   (x1 * voxel, y1 * voxel, z1 * voxel)) for x0, x1, y0, y1, z0, z1 in voxel_boxes(blocked))
    return Scene((), boxes, None, (str(path.resolve()),), ())


def load_voxel_scenarios(path, voxel: float = 1.0) -> list[dict]:
    """The problems of a MovingAI ``.3dscen`` file: ``{name, start, goal, optimal_cost}`` a line, start and goal
    at voxel centres in metres, ``optimal_cost`` the benchmark's optimal path cost in voxel units."""
    path = Path(path)
    out = []
    for number, text in _lines(path):
        words = text.split()
        if number <= 2 and (words[0] == "version" or (len(words) == 1 and words[0].endswith(VOXEL_SUFFIX))):
            continue
        try:
            values = [float(w) for w in words]
        except ValueError:
            raise PlanInputError(f"{_show(path)}: line {number}: expected 'sx sy sz tx ty tz cost ...', "
                                 f"got {text[:60]!r}") from None
        if len(values) < 7 or not all(v == int(v) and v >= 0 for v in values[:6]):
            raise PlanInputError(f"{_show(path)}: line {number}: expected six voxel indices and the optimal cost")
        start, goal = ([(v + 0.5) * voxel for v in values[i:i + 3]] for i in (0, 3))
        out.append({"name": f"{path.stem}#{len(out) + 1}", "start": start, "goal": goal,
                    "optimal_cost": values[6]})
    return out
