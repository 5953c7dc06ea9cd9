"""The voxel grid of a workshop and its fields.

The grid (:func:`grid`) holds, for all cells at once:

* ``occ``: cells that overlap an obstacle (its clearance zone included), for the
  obstacle density of the variable step;
* ``edt``: the exact Euclidean distance (metres) from each cell centre to the
  nearest obstacle surface, computed from the boxes and cylinders themselves
  (each extended upwards by its clearance; :func:`planner.gridkernels.centre_distances`);
* ``free``: the cells a UAV centre may use: ``edt(c) >= radius`` with the centre
  in the altitude band.  Moves between cells are checked separately and
  exactly: a segment is clear when, on every piece of at most one cell, the
  Lipschitz bound ``(d_a + d_b - length) / 2`` of the distance keeps the radius
  (:func:`planner.segments.segment_clear`; A*'s unit moves use the same bound on
  the centres' distances).  A clear segment is provably safe, and the check
  refuses only segments that come within half a cell of the radius.
* ``density(sense_radius)``: the fraction of occupied cells in a cube of side
  ``2 * sense_radius`` around each cell (a box filter), for the variable step.

Built grids are cached per process, keyed by the file's content and the
resolution, so a campaign worker builds each map once.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from scipy import ndimage

from .errors import PlanInputError
from .obstacles import Box, Mesh
from .workshop import Workshop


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
        that can be nearest to a point of the cell (CSR arrays, see :func:`planner.gridkernels.near_obstacles`),
        built on first use.

        Every check takes an exact distance only where the centre's bound (the centre's distance less
        the offset) is under ``radius + res``, so only at points of cells within ``radius + res + h``
        (``h``: half a cell's diagonal) of an obstacle: those cells get lists.
        """
        if "near" not in self._cache:
            from .gridkernels import candidate_bound, near_obstacles
            from .sampling import planning_obstacles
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
        compiled clearance check takes (see :func:`planner.segments.segment_clear`)."""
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
    from .gridkernels import open_span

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

    A cell is crossed when a triangle meets its open cube (:func:`planner.gridkernels.crossed_cells`), so a
    closed mesh marks in ``occ`` exactly the cells that the rasterisation of the same solid as a primitive
    marks: those its interior overlaps.

    The distance from each cell centre to the nearest triangle is exact within ``band`` of the
    triangles (:func:`check_reach`: where every clearance check takes its exact distances).  Beyond it, each cell
    takes the nearest of its neighbours' nearest triangles (:func:`planner.gridkernels.propagate_nearest`):
    a distance to a real triangle, so never below the truth, and never below ``band`` there, so every
    check built on it stays safe; it is the exact distance wherever the nearest triangle's region is
    connected in the grid (what the potential fields of APF and APFA* read).
    """
    from .gridkernels import crossed_cells, inside_cells, nearest_in_band, propagate_nearest
    from .sampling import TRIANGLE, row_owner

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
    from .gridkernels import centre_distances
    from .sampling import TRIANGLE, planning_obstacles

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
