"""Shapes as closed triangle surfaces: boxes, and the round shapes circumscribed.

A box is its 12 triangles; cylinders, spheres, ellipsoids and capsules are CIRCUMSCRIBED polyhedra (the
polyhedron contains the true shape, so a clearance to it is conservative), fine enough that they stand out
by less than :data:`ROUND_EXCESS` (1 %) of the radius.  A cylinder's and a capsule's axis is z.  A 2D outline
(convex or not) is ear-clipped (:func:`triangulate_polygon`) and extruded (:func:`polyline_triangles`).
"""
from __future__ import annotations

import math
from functools import lru_cache

import numpy as np

from .common import MIN_SIZE, ROUND_EXCESS, _triangles_of

_BOX_FACES = [(0, 2, 1), (0, 3, 2), (4, 5, 6), (4, 6, 7), (0, 1, 5), (0, 5, 4),
              (2, 3, 7), (2, 7, 6), (1, 2, 6), (1, 6, 5), (0, 4, 7), (0, 7, 3)]


def box_triangles(lo, hi) -> np.ndarray:
    """The 12 outward triangles of the axis-aligned box ``lo``..``hi``.

    Parameters
    ----------
    lo, hi : sequence of 3 floats

    Returns
    -------
    numpy.ndarray
        ``(12, 3, 3)`` float64.
    """
    (x0, y0, z0), (x1, y1, z1) = lo, hi
    v = np.array([[x0, y0, z0], [x1, y0, z0], [x1, y1, z0], [x0, y1, z0],
                  [x0, y0, z1], [x1, y0, z1], [x1, y1, z1], [x0, y1, z1]], dtype=float)
    return _triangles_of(v, _BOX_FACES)


def _hull_triangles(points: np.ndarray) -> np.ndarray:
    """The convex hull of ``points`` as outward triangles."""
    from scipy.spatial import ConvexHull

    hull = ConvexHull(points)
    tris = points[hull.simplices]
    normals = np.cross(tris[:, 1] - tris[:, 0], tris[:, 2] - tris[:, 0])
    flip = np.einsum("ij,ij->i", normals, hull.equations[:, :3]) < 0
    tris[flip] = tris[flip][:, ::-1]
    return np.ascontiguousarray(tris, dtype=np.float64)


def circle_segments(excess: float = ROUND_EXCESS) -> int:
    """The fewest sides of a polygon circumscribing a circle that stand out by at most ``excess`` (fraction)."""
    n = 3
    while 1.0 / math.cos(math.pi / n) - 1.0 > excess:
        n += 1
    return n


def cylinder_triangles(radius: float, length: float) -> np.ndarray:
    """A prism circumscribing the cylinder of ``radius`` along z from ``-length/2`` to ``length/2``.

    Its side faces touch the cylinder; its corners stand out by less than :data:`ROUND_EXCESS` of the radius.

    Parameters
    ----------
    radius, length : float

    Returns
    -------
    numpy.ndarray
        ``(m, 3, 3)`` outward triangles.
    """
    n = circle_segments()
    a = 2 * math.pi * (np.arange(n) + 0.5) / n
    r = radius / math.cos(math.pi / n)
    ring = np.column_stack([r * np.cos(a), r * np.sin(a)])
    pts = np.vstack([np.column_stack([ring, np.full(n, -length / 2)]), np.column_stack([ring, np.full(n, length / 2)])])
    return _hull_triangles(pts)


def _subdivide(verts: list, faces: list) -> list:
    """Each triangle split in four, the new corners (appended to ``verts``) pushed out to the unit sphere."""
    mid: dict[tuple[int, int], int] = {}

    def midpoint(i, j):
        key = (min(i, j), max(i, j))
        if key not in mid:
            p = verts[i] + verts[j]
            verts.append(p / np.linalg.norm(p))
            mid[key] = len(verts) - 1
        return mid[key]

    new = []
    for a, b, c in faces:
        ab, bc, ca = midpoint(a, b), midpoint(b, c), midpoint(c, a)
        new += [(a, ab, ca), (b, bc, ab), (c, ca, bc), (ab, bc, ca)]
    return new


@lru_cache(maxsize=1)
def _unit_polyhedron() -> tuple[np.ndarray, float]:
    """Icosphere vertices (on the unit sphere) fine enough for :data:`ROUND_EXCESS`, and its inradius."""
    t = (1 + 5 ** 0.5) / 2
    v = [(-1, t, 0), (1, t, 0), (-1, -t, 0), (1, -t, 0), (0, -1, t), (0, 1, t), (0, -1, -t), (0, 1, -t),
         (t, 0, -1), (t, 0, 1), (-t, 0, -1), (-t, 0, 1)]
    verts = [np.array(p, dtype=float) / np.linalg.norm(p) for p in v]
    faces = [(0, 11, 5), (0, 5, 1), (0, 1, 7), (0, 7, 10), (0, 10, 11), (1, 5, 9), (5, 11, 4), (11, 10, 2),
             (10, 7, 6), (7, 1, 8), (3, 9, 4), (3, 4, 2), (3, 2, 6), (3, 6, 8), (3, 8, 9), (4, 9, 5),
             (2, 4, 11), (6, 2, 10), (8, 6, 7), (9, 8, 1)]
    while True:
        pts = np.array(verts)
        tris = pts[np.array(faces)]
        normals = np.cross(tris[:, 1] - tris[:, 0], tris[:, 2] - tris[:, 0])
        inradius = float(np.min(np.abs(np.einsum("ij,ij->i", normals, tris[:, 0])) / np.linalg.norm(normals, axis=1)))
        if 1.0 / inradius - 1.0 <= ROUND_EXCESS:
            return pts, inradius
        faces = _subdivide(verts, faces)


def sphere_points(radius: float) -> np.ndarray:
    """Vertices of a polyhedron circumscribing the sphere of ``radius`` about the origin.

    Parameters
    ----------
    radius : float

    Returns
    -------
    numpy.ndarray
        ``(k, 3)``: their convex hull contains the sphere and stands out by at most :data:`ROUND_EXCESS`.
    """
    pts, inradius = _unit_polyhedron()
    return pts * (radius / inradius)


def sphere_triangles(radius: float) -> np.ndarray:
    """A convex polyhedron circumscribing the sphere of ``radius`` (see :func:`sphere_points`).

    Parameters
    ----------
    radius : float

    Returns
    -------
    numpy.ndarray
        ``(m, 3, 3)`` outward triangles.
    """
    return _hull_triangles(sphere_points(radius))


def capsule_triangles(radius: float, length: float) -> np.ndarray:
    """A convex polyhedron circumscribing the capsule: a cylinder of ``length`` along z with hemispherical ends.

    The hull of the circumscribing sphere polyhedron moved to both ends contains the capsule (the capsule is
    the hull of the two end spheres) and stands out by no more than the sphere polyhedron does.

    Parameters
    ----------
    radius, length : float

    Returns
    -------
    numpy.ndarray
        ``(m, 3, 3)`` outward triangles.
    """
    pts = sphere_points(radius)
    shift = np.array([0.0, 0.0, length / 2])
    return _hull_triangles(np.vstack([pts + shift, pts - shift]))


def _cross2(o, a, b):
    """The z of ``(a - o) x (b - o)`` (arrays broadcast)."""
    return (a[..., 0] - o[..., 0]) * (b[..., 1] - o[..., 1]) - (a[..., 1] - o[..., 1]) * (b[..., 0] - o[..., 0])


def _check_outline(xy: np.ndarray) -> None:
    """Raise ValueError unless ``xy`` is a simple polygon: at least 3 points, some area, and no edge meeting
    another but its neighbours at their shared corners."""
    n = len(xy)
    if n < 3:
        raise ValueError(f"an outline needs at least 3 distinct points, got {n}")
    area = 0.5 * float(np.sum(xy[:, 0] * np.roll(xy[:, 1], -1) - np.roll(xy[:, 0], -1) * xy[:, 1]))
    if abs(area) < MIN_SIZE ** 2:
        raise ValueError("the outline encloses no area")
    p1, p2 = xy[:, None, :], np.roll(xy, -1, axis=0)[:, None, :]  # edge i, against every edge j
    q1, q2 = xy[None, :, :], np.roll(xy, -1, axis=0)[None, :, :]
    d1, d2, d3, d4 = _cross2(q1, q2, p1), _cross2(q1, q2, p2), _cross2(p1, p2, q1), _cross2(p1, p2, q2)
    proper = (np.sign(d1) * np.sign(d2) < 0) & (np.sign(d3) * np.sign(d4) < 0)

    def on(a, b, c, d):  # c lies on segment ab (d: its cross product)
        return (d == 0) & np.all((np.minimum(a, b) <= c) & (c <= np.maximum(a, b)), axis=-1)

    touch = on(q1, q2, p1, d1) | on(q1, q2, p2, d2) | on(p1, p2, q1, d3) | on(p1, p2, q2, d4)
    i, j = np.indices((n, n))
    apart = (j > i + 1) & ~((i == 0) & (j == n - 1))  # not the same edge, nor neighbours
    hit = np.argwhere((proper | touch) & apart)
    if len(hit):
        raise ValueError(f"the outline crosses itself (its edges {hit[0][0] + 1} and {hit[0][1] + 1})")


def triangulate_polygon(xy) -> np.ndarray:
    """Ear-clipping triangulation of a simple polygon (convex or not).

    Parameters
    ----------
    xy : array_like
        ``(n, 2)`` corners in order (either winding), no corner repeated.

    Returns
    -------
    numpy.ndarray
        ``(n - 2, 3)`` corner indices, each triangle counter-clockwise.

    Raises
    ------
    ValueError
        When no ear is found (the polygon crosses itself).
    """
    xy = np.asarray(xy, dtype=float)
    idx = list(range(len(xy)))
    if np.sum(xy[:, 0] * np.roll(xy[:, 1], -1) - np.roll(xy[:, 0], -1) * xy[:, 1]) < 0:
        idx.reverse()  # counter-clockwise
    out = []
    while len(idx) > 3:
        ring = np.array(idx)
        a, b, c = xy[np.roll(ring, 1)], xy[ring], xy[np.roll(ring, -1)]
        convex = np.flatnonzero(_cross2(a, b, c) > 0)  # a reflex (or straight) corner is no ear
        for k in convex:
            pa, pb, pc = a[k], b[k], c[k]
            others = xy[np.delete(ring, [(k - 1) % len(ring), k, (k + 1) % len(ring)])]
            inside = (_cross2(pa, pb, others) >= 0) & (_cross2(pb, pc, others) >= 0) & (_cross2(pc, pa, others) >= 0)
            if not inside.any():  # no other corner inside (or on) the ear
                out.append((idx[k - 1], idx[k], idx[(k + 1) % len(idx)]))
                del idx[k]
                break
        else:
            raise ValueError("the outline crosses itself (no ear to cut)")
    out.append(tuple(idx))
    return np.array(out, dtype=int)


def polyline_triangles(xy, height: float) -> np.ndarray:
    """The closed prism of a 2D outline extruded from z = 0 to ``height``, as Gazebo extrudes a ``<polyline>``.

    Parameters
    ----------
    xy : array_like
        ``(n, 2)`` a simple polygon's corners (convex or not; see :func:`triangulate_polygon`).
    height : float

    Returns
    -------
    numpy.ndarray
        ``(4n - 4, 3, 3)`` outward triangles: the caps and two per side.
    """
    xy = np.asarray(xy, dtype=float)
    n = len(xy)
    caps = triangulate_polygon(xy)
    lo = np.column_stack([xy, np.zeros(n)])
    hi = np.column_stack([xy, np.full(n, float(height))])
    ccw = np.sum(xy[:, 0] * np.roll(xy[:, 1], -1) - np.roll(xy[:, 0], -1) * xy[:, 1]) > 0
    order = list(range(n)) if ccw else list(range(n))[::-1]
    sides = []
    for i, j in zip(order, order[1:] + order[:1]):  # outward for a counter-clockwise walk
        sides += [(lo[i], lo[j], hi[j]), (lo[i], hi[j], hi[i])]
    tris = np.concatenate([hi[caps], lo[caps][:, ::-1], np.array(sides)])
    return np.ascontiguousarray(tris, dtype=np.float64)
