"""ROS map_server occupancy maps (a YAML and its PGM/PNG image) as obstacles extruded from z = 0: see
:func:`load_occupancy_map`.  An image has at most :data:`MAX_MAP_PIXELS` pixels.
"""
from __future__ import annotations

import warnings
from pathlib import Path

import numpy as np

from ..errors import excerpt, read_yaml
from .common import MAX_NUMBER, Part, Scene, _bounded, _fail, _matrix, _require_file, _show, _transform
from .primitives import box_triangles

DEFAULT_MAP_HEIGHT = 2.0
#: the most pixels an occupancy map's image may have (7071 x 7071): its cells are read as float64 (400 MB)
MAX_MAP_PIXELS = 50_000_000


def _map_number(spec, key, where, default=None, lo=None, hi=None, positive=False) -> float:
    value = spec.get(key, default)
    ok = _bounded(value)
    if ok and lo is not None:
        ok = lo <= value <= hi
    if ok and positive:
        ok = value > 0
    if not ok:
        need = (f"a number in [{lo:g}, {hi:g}]" if lo is not None else "a positive number" if positive else "a number")
        need += f" of magnitude at most {MAX_NUMBER:g}" if lo is None else ""
        raise _fail(where, f"{key}: must be {need}, got {excerpt(value)}")
    return float(value)


def _map_spec(path: Path) -> dict:
    """The map YAML's fields, checked: image path, resolution, origin, negate, thresholds, mode."""
    where = _show(path)
    spec = read_yaml(path)[0]  # the planner's one bounded YAML reader (an alias bomb is refused)
    if not isinstance(spec, dict):
        raise _fail(where, "not a map_server map: expected a mapping with image, resolution and origin")
    for key in ("image", "resolution", "origin"):
        if key not in spec:
            raise _fail(where, f"{key}: missing (a map_server map needs image, resolution and origin)")
    if not isinstance(spec["image"], str) or not spec["image"].strip():
        raise _fail(where, f"image: must be a file name, got {excerpt(spec['image'])}")
    origin = spec["origin"]
    if not (isinstance(origin, (list, tuple)) and len(origin) == 3 and all(_bounded(v) for v in origin)):
        raise _fail(where, f"origin: must be [x, y, yaw], three numbers within +-{MAX_NUMBER:g}, got {excerpt(origin)}")
    negate = spec.get("negate", 0)
    if negate not in (0, 1) or (not isinstance(negate, (bool, int))):
        raise _fail(where, f"negate: must be 0 or 1, got {excerpt(negate)}")
    mode = spec.get("mode", "trinary")
    if mode not in ("trinary", "scale", "raw"):
        raise _fail(where, f"mode: must be trinary, scale or raw, got {excerpt(mode)}")
    occ = _map_number(spec, "occupied_thresh", where, 0.65, 0.0, 1.0)
    free = _map_number(spec, "free_thresh", where, 0.196, 0.0, 1.0)
    return {"image": (path.parent / spec["image"]), "resolution": _map_number(spec, "resolution", where,
            positive=True), "origin": [float(v) for v in origin], "negate": bool(negate), "mode": mode,
            "occupied": occ, "free": free}


def _map_size(image: Path, size) -> None:
    """Refuse an image of more than :data:`MAX_MAP_PIXELS` pixels (its header may claim any size)."""
    width, height = size
    if width * height > MAX_MAP_PIXELS:
        raise _fail(_show(image), f"the image is {width:,} x {height:,} pixels, more than {MAX_MAP_PIXELS:,}")


def _map_occupied(image: Path, spec: dict) -> np.ndarray:
    """The occupied cells (unknown ones included), as a boolean array whose row 0 is the map's BOTTOM (least y)."""
    try:
        from PIL import Image, UnidentifiedImageError
    except ImportError:
        raise _fail(_show(image), "reading a map image needs Pillow: pip install pillow") from None
    try:
        with warnings.catch_warnings():  # Pillow's own bomb check warns above 89 M pixels: ours refuses first
            warnings.simplefilter("error", Image.DecompressionBombWarning)
            with Image.open(image) as img:  # reads the header only: the size is known before any pixel
                _map_size(image, img.size)
                img.load()
                mode = img.mode
                if mode == "P":
                    img, mode = img.convert("RGBA"), "RGBA"
                pixels = np.asarray(img.convert("L") if mode == "1" else img, dtype=float)
    except (Image.DecompressionBombError, Image.DecompressionBombWarning):
        raise _fail(_show(image), f"the image has more than {MAX_MAP_PIXELS:,} pixels") from None
    except (UnidentifiedImageError, OSError, ValueError, SyntaxError) as exc:
        raise _fail(_show(image), f"does not load as an image ({type(exc).__name__}: {exc})") from None
    if mode not in ("1", "L", "LA", "RGB", "RGBA"):
        raise _fail(_show(image), f"image mode {mode!r} is not supported (8-bit grey or colour images only)")
    if pixels.ndim == 3:  # colour: the mean of the colour channels, as map_server does; alpha is dropped
        pixels = pixels[..., : 1 if mode == "LA" else 3].mean(axis=2)
    if pixels.size == 0:
        raise _fail(_show(image), "the image has no pixels")
    if spec["mode"] == "raw":
        value = pixels / 100.0  # raw: the pixel value is the occupancy in percent (255 = unknown)
    else:
        value = pixels / 255.0 if spec["negate"] else (255.0 - pixels) / 255.0
    occupied = value > spec["occupied"]
    free = (value < spec["free"]) & ~occupied
    return (~free)[::-1]  # unknown counts as occupied; image row 0 is the top of the map


def _merge_cells(cells: np.ndarray) -> list[tuple[int, int, int, int]]:
    """Rectangles ``(row0, row1, col0, col1)`` (end exclusive) covering the True cells: runs along a row
    (x), then identical runs in consecutive rows merged (y)."""
    out = []
    open_: dict[tuple[int, int], int] = {}
    rows = cells.shape[0]
    for r in range(rows + 1):
        runs = set()
        if r < rows:
            padded = np.concatenate([[False], cells[r], [False]]).astype(np.int8)
            edges = np.flatnonzero(np.diff(padded))
            runs = set(zip(edges[::2].tolist(), edges[1::2].tolist()))
        for run in [k for k in open_ if k not in runs]:
            out.append((open_.pop(run), r, *run))
        for run in runs:
            open_.setdefault(run, r)
    return sorted(out)


def load_occupancy_map(path, *, height=DEFAULT_MAP_HEIGHT) -> Scene:
    """A ROS map_server occupancy map (YAML and PGM/PNG image) as obstacles extruded from z = 0 to ``height``.

    map_server's rule: ``p = (255 - v) / 255`` (``v / 255`` with ``negate: 1``); a cell is occupied when
    ``p > occupied_thresh``, free when ``p < free_thresh``, unknown otherwise, and unknown cells are taken as
    occupied (conservative).  ``mode: scale`` classifies the same way (its in-between values count as
    occupied); ``mode: raw`` reads the pixel value as percent occupancy (no negate; 255 = unknown).  Colour
    images are averaged over their colour channels.  Row 0 of the image is the top of the map (largest y):
    the image's lower-left corner is at ``origin`` ``[x, y, yaw]``.  Occupied cells are merged greedily into
    rectangles (runs along x, then identical runs along y).  With ``yaw == 0`` they are returned as
    axis-aligned :attr:`Scene.boxes`; otherwise each rectangle, turned by ``yaw`` about the origin, is a closed
    12-triangle :class:`Part`.  :attr:`Scene.floor` is ``0.0``.

    Parameters
    ----------
    path : str or Path
        The map's YAML file; its ``image`` is relative to the YAML's folder.
    height : float
        The obstacles' height in metres (default :data:`DEFAULT_MAP_HEIGHT`, 2.0).

    Returns
    -------
    Scene

    Raises
    ------
    PlanInputError
        A missing or malformed YAML field, a missing or unreadable image, a bad height.
    """
    path = _require_file(Path(path))
    where = _show(path)
    if height is None:
        height = DEFAULT_MAP_HEIGHT
    if not (_bounded(height) and height > 0):
        raise _fail(where, f"height: must be a positive number of metres (at most {MAX_NUMBER:g}), got {height!r}")
    spec = _map_spec(path)
    image = spec["image"]
    if not image.is_file():
        raise _fail(where, f"image: file not found: {_show(image)}")
    cells = _map_occupied(image, spec)
    res, (ox, oy, yaw) = spec["resolution"], spec["origin"]
    rows = cells.shape[0]
    boxes, parts = [], []
    for r0, r1, c0, c1 in _merge_cells(cells):
        name = f"{path.stem}[{rows - r1}:{rows - r0},{c0}:{c1}]"  # the image's own rows and columns
        lo, hi = (c0 * res, r0 * res, 0.0), (c1 * res, r1 * res, float(height))
        if yaw == 0:
            boxes.append((name, (ox + lo[0], oy + lo[1], 0.0), (ox + hi[0], oy + hi[1], float(height))))
        else:
            tris = _transform(box_triangles(lo, hi), _matrix((ox, oy, 0.0, 0.0, 0.0, yaw)))
            parts.append(Part(name, tris, True, str(path)))
    files = tuple(sorted({str(path.resolve()), str(image.resolve())}))
    return Scene(tuple(parts), tuple(boxes), 0.0, files, ())
