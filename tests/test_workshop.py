"""Workshops of meshes, worlds and maps (planner.workshop with planner.sampling's triangle kernels).

Every clearance here is checked against the triangles themselves by trimesh (its proximity query and its
inside test), a computation independent of the planner's compiled kernels.
"""
from __future__ import annotations

import heapq
import math
from pathlib import Path

import numpy as np
import pytest
import yaml

import planner
from planner.errors import PlanInputError
from planner.voxelgrid import grid
from planner.workshop import parse_workshop

from .conftest import run_cli

trimesh = pytest.importorskip("trimesh")
pytest.importorskip("rtree")

ROOT = Path(__file__).resolve().parents[1]
WAREHOUSE = ROOT / "worlds" / "aws-robomaker-small-warehouse" / "worlds" / "no_roof_small_warehouse.world"
GRID_METHODS = ["astar", "apfa", "apf"]
OMPL_METHODS = ["rrtconnect", "rrtstar", "informedrrtstar", "prmstar", "bitstar"]


def _trimesh_of(ws) -> "trimesh.Trimesh":
    tris = np.concatenate([o.triangles for o in ws.obstacles if hasattr(o, "triangles")])
    return trimesh.Trimesh(vertices=tris.reshape(-1, 3), faces=np.arange(3 * len(tris)).reshape(-1, 3), process=False)


def _closed_meshes(ws):
    return [trimesh.Trimesh(vertices=o.triangles.reshape(-1, 3), faces=np.arange(3 * len(o.triangles)).reshape(-1, 3))
            for o in ws.obstacles if getattr(o, "closed", False)]


_QUERIES: dict = {}


def _independent_distance(ws, pts: np.ndarray) -> np.ndarray:
    """Distance to the triangles by trimesh, 0 inside a closed mesh (trimesh's objects built once per workshop)."""
    if id(ws) not in _QUERIES:
        _QUERIES[id(ws)] = (ws, trimesh.proximity.ProximityQuery(_trimesh_of(ws)), _closed_meshes(ws))
    _, query, closed = _QUERIES[id(ws)]
    _, d, _ = query.on_surface(pts)
    for m in closed:
        d = np.where(m.contains(pts), 0.0, d)
    return d


def _samples(path: np.ndarray, spacing: float = 0.01) -> np.ndarray:
    out = [path[:1]]
    for a, b in zip(path[:-1], path[1:]):
        n = max(1, int(math.ceil(np.linalg.norm(b - a) / spacing)))
        out.append(a + (b - a) * (np.arange(1, n + 1) / n)[:, None])
    return np.concatenate(out)


def _box_stl(folder: Path, lo, hi, name="box.stl", transform=None) -> Path:
    m = trimesh.creation.box(extents=np.subtract(hi, lo))
    m.apply_translation((np.asarray(lo) + np.asarray(hi)) / 2)
    if transform is not None:
        m.apply_transform(transform)
    m.export(folder / name)
    return folder / name


BASE = {"name": "t", "bounds": {"min": [0, 0, 0], "max": [10, 12, 6]}, "resolution": 0.25, "uav": {"radius": 0.3},
        "altitude": {"min": 1, "max": 5}, "safety_distance": 1.0, "start": [1.125, 1.125, 2.125],
        "goal": [8.875, 10.875, 3.125]}


def test_a_box_as_an_stl_mesh_and_as_a_yaml_box_give_the_same_free_cells_and_a_star_path(tmp_path):
    # 2, 4 and 0.5 are exact in float32, so the STL holds the same box
    _box_stl(tmp_path, (2, 4, 0), (5, 7, 3.5))
    prim = parse_workshop({**BASE, "obstacles": [{"name": "b", "min": [2, 4, 0], "max": [5, 7, 3.5]}]}, source="p")
    mesh = parse_workshop({**BASE, "obstacles": [{"mesh": "box.stl"}]}, source="m", folder=tmp_path)
    assert mesh.obstacles[0].closed
    g1, g2 = grid(prim), grid(mesh)
    assert np.array_equal(g1.free, g2.free)
    inside = g1.edt == 0
    assert np.array_equal(inside, g2.edt == 0)
    near = g1.edt < 1.0  # within the exact band the fields agree to rounding
    np.testing.assert_allclose(g2.edt[near], g1.edt[near], atol=1e-9)
    assert np.array_equal(g1.occ, g2.occ)  # so APFA*'s obstacle density and variable step agree too
    for method in ("astar", "apfa"):
        a, b = planner.plan(prim, method=method), planner.plan(mesh, method=method)
        assert a.ok and b.ok
        np.testing.assert_array_equal(a.path, b.path)


def test_a_box_off_the_lattice_marks_the_same_occupied_cells_as_a_mesh(tmp_path):
    lo, hi = np.float32([2.1, 4.3, 0.0]), np.float32([5.05, 6.8, 3.4])  # the STL's float32 values
    _box_stl(tmp_path, lo, hi)
    prim = parse_workshop({**BASE, "obstacles": [{"name": "b", "min": lo.tolist(), "max": hi.tolist()}]},
                          source="p")
    mesh = parse_workshop({**BASE, "obstacles": [{"mesh": "box.stl"}]}, source="m", folder=tmp_path)
    assert np.array_equal(grid(prim).occ, grid(mesh).occ)


def _meets_open_cube(tri: np.ndarray, lo: np.ndarray, hi: np.ndarray) -> float:
    """How far inside the box (its nearest face) the centroid of the triangle clipped to the closed box lies
    (Sutherland-Hodgman clipping): > 0 exactly when the triangle meets the open box, since a convex polygon
    in the closed box that meets the open box has its relative interior there; -1 when nothing is left."""
    poly = list(tri)
    for k in range(3):
        for bound, sign in ((lo[k], 1.0), (hi[k], -1.0)):
            out = []
            for p, q in zip(poly, poly[1:] + poly[:1]):
                dp, dq = sign * (p[k] - bound), sign * (q[k] - bound)
                if dp >= 0:
                    out.append(p)
                if dp * dq < 0:
                    out.append(p + (q - p) * (dp / (dp - dq)))
            poly = out
            if not poly:
                return -1.0
    c = np.mean(poly, axis=0)
    return float(min((c - lo).min(), (hi - c).min()))


def test_crossed_cells_are_the_cells_whose_open_cube_a_triangle_meets():
    from planner.gridkernels import crossed_cells
    from planner.sampling import triangle_rows

    rng = np.random.default_rng(5)
    origin, res, shape = np.zeros(3), 0.5, (4, 4, 4)
    checked = 0
    for _ in range(60):
        tri = rng.uniform(-0.2, 2.2, (1, 3, 3))
        got = crossed_cells(triangle_rows(tri), origin, res, *shape).reshape(shape)
        for idx in np.ndindex(shape):
            lo = origin + np.array(idx) * res
            t = _meets_open_cube(tri[0], lo, lo + res)
            if abs(t) > 1e-7:  # leave out contacts within rounding of a face
                assert got[idx] == (t > 0), (tri, idx, t)
                checked += 1
    assert checked > 3000


def test_a_rotated_box_mesh_matches_its_analytic_distance(tmp_path):
    angle = math.radians(30)
    rot = trimesh.transformations.rotation_matrix(angle, [0, 0, 1], point=[5, 6, 0])
    _box_stl(tmp_path, (3.5, 4.5, 0), (6.5, 7.5, 3), transform=rot)
    ws = parse_workshop({**BASE, "obstacles": [{"mesh": "box.stl"}]}, source="m", folder=tmp_path)
    g = grid(ws)
    idx = np.argwhere(np.ones(g.shape, bool))
    centres = g.origin + (idx + 0.5) * g.resolution
    # into the box's frame: rotate by -30 degrees about (5, 6)
    c, s = math.cos(-angle), math.sin(-angle)
    x, y = centres[:, 0] - 5, centres[:, 1] - 6
    local = np.column_stack([c * x - s * y + 5, s * x + c * y + 6, centres[:, 2]])
    gap = np.maximum(np.maximum(np.array([3.5, 4.5, 0]) - local, local - np.array([6.5, 7.5, 3])), 0)
    analytic = np.sqrt((gap ** 2).sum(axis=1)).reshape(g.shape)
    exact = analytic < 1.0
    np.testing.assert_allclose(g.edt[exact], analytic[exact], atol=2e-6)  # STL stores float32
    # beyond the checks' band the field is a distance to a real triangle: never below the truth
    assert np.all(g.edt >= analytic - 2e-6)
    assert np.abs(g.edt - analytic).max() < 0.05
    free = (analytic >= 0.3) & (np.abs(analytic - 0.3) > 1e-5)
    zc = centres[:, 2].reshape(g.shape)
    band = (zc >= 1) & (zc <= 5)
    assert np.array_equal(g.free.astype(bool)[free | (analytic < 0.3)], (free & band)[free | (analytic < 0.3)])


def _random_mesh_world(folder: Path, seed: int) -> Path:
    rng = np.random.default_rng(seed)
    parts = []
    for _ in range(6):
        kind = rng.integers(3)
        if kind == 0:
            m = trimesh.creation.icosphere(subdivisions=2, radius=rng.uniform(0.4, 1.0))
        elif kind == 1:
            m = trimesh.creation.box(extents=rng.uniform(0.3, 2.0, 3))
        else:
            m = trimesh.creation.cylinder(radius=rng.uniform(0.2, 0.6), height=rng.uniform(1, 3), sections=14)
        m.apply_transform(trimesh.transformations.random_rotation_matrix(rng.random(3)))
        m.apply_translation(rng.uniform([1.5, 1.5, 0.5], [6.5, 6.5, 3.5]))
        parts.append(m)
    wall = trimesh.Trimesh(vertices=[[4, 0, 0], [4, 5, 0], [4, 5, 4], [4, 0, 4]], faces=[[0, 1, 2], [0, 2, 3]])
    parts.append(wall)  # an open surface: a wall, not a solid
    trimesh.util.concatenate(parts).export(folder / f"random-{seed}.stl")
    spec = {"name": f"random-{seed}", "bounds": {"min": [0, 0, 0], "max": [8, 8, 4]}, "resolution": 0.25,
            "uav": {"radius": 0.3}, "altitude": {"min": 0.5, "max": 3.5},
            "obstacles": [{"mesh": f"random-{seed}.stl"}]}
    (folder / f"random-{seed}.yaml").write_text(yaml.safe_dump(spec))
    return folder / f"random-{seed}.yaml"


def _free_pair(g, rng):
    cells = np.argwhere(g.free.astype(bool))
    while True:
        a, b = cells[rng.integers(len(cells))], cells[rng.integers(len(cells))]
        if np.linalg.norm(a - b) * g.resolution > 5:
            return g.centre(a), g.centre(b)


def _cells_that_keep_the_radius(ws, g):
    """Every cell centre's distance to the triangles (trimesh) and whether it keeps the radius in the band."""
    idx = np.argwhere(np.ones(g.shape, bool))
    centres = g.origin + (idx + 0.5) * g.resolution
    d = _independent_distance(ws, centres).reshape(g.shape)
    zc = centres[:, 2].reshape(g.shape)
    return d, (d >= ws.uav_radius) & (zc >= ws.altitude_min) & (zc <= ws.altitude_max)


@pytest.mark.parametrize("seed", [3, 4])
def test_free_cells_are_exactly_the_centres_that_keep_the_radius(tmp_path, seed):
    ws = planner.load_workshop(_random_mesh_world(tmp_path, seed))
    g = grid(ws)
    d, keeps = _cells_that_keep_the_radius(ws, g)
    decided = np.abs(d - ws.uav_radius) > 1e-6
    assert np.array_equal(g.free.astype(bool)[decided], keeps[decided])
    assert keeps.sum() > 0.5 * keeps.size  # the world is mostly open, and the test checks many cells


def _dijkstra(free: np.ndarray, res: float, s, t) -> float:
    """Shortest 26-connected path over the free cells (no check of the moves between them)."""
    offsets = [(i, j, k) for i in (-1, 0, 1) for j in (-1, 0, 1) for k in (-1, 0, 1) if (i, j, k) != (0, 0, 0)]
    best = {s: 0.0}
    heap = [(0.0, s)]
    while heap:
        d, c = heapq.heappop(heap)
        if c == t:
            return d
        if d > best[c]:
            continue
        for o in offsets:
            n = (c[0] + o[0], c[1] + o[1], c[2] + o[2])
            if min(n) < 0 or any(n[a] >= free.shape[a] for a in range(3)) or not free[n]:
                continue
            nd = d + res * math.sqrt(o[0] ** 2 + o[1] ** 2 + o[2] ** 2)
            if nd < best.get(n, math.inf):
                best[n] = nd
                heapq.heappush(heap, (nd, n))
    return math.inf


@pytest.mark.parametrize("seed", [3, 5])
def test_a_star_on_a_mesh_world_is_within_3_percent_of_dijkstra_over_the_cells_that_keep_the_radius(tmp_path, seed):
    ws = planner.load_workshop(_random_mesh_world(tmp_path, seed))
    g = grid(ws)
    _, keeps = _cells_that_keep_the_radius(ws, g)
    rng = np.random.default_rng(seed)
    for _ in range(3):
        a, b = _free_pair(g, rng)
        r = planner.plan(ws, start=a, goal=b, method="astar", params={"raise_pitch": 0})
        best = _dijkstra(keeps, g.resolution, g.cell_of(a), g.cell_of(b))
        assert r.ok and math.isfinite(best)
        assert best - 1e-9 <= r.metrics["length_m"] <= 1.03 * best


@pytest.mark.parametrize("method", GRID_METHODS + OMPL_METHODS)
def test_every_method_keeps_the_radius_from_the_triangles_of_random_meshes(tmp_path, method):
    if method in OMPL_METHODS:
        pytest.importorskip("ompl")
    ws = planner.load_workshop(_random_mesh_world(tmp_path, 7))
    g = grid(ws)
    rng = np.random.default_rng(11)
    planned = 0
    for _ in range(3):
        a, b = _free_pair(g, rng)
        r = planner.plan(ws, start=a, goal=b, method=method, params={"seed": 1, "max_iterations": 1500})
        if not r.ok:
            continue
        planned += 1
        d = _independent_distance(ws, _samples(r.path))
        assert d.min() >= ws.uav_radius - 1e-6, (method, d.min())
        assert abs(r.metrics["min_clearance_m"] - d.min()) < 0.02  # the metric samples at 5 cm, this at 1 cm
    assert planned >= 2


@pytest.mark.parametrize("method", GRID_METHODS + OMPL_METHODS)
def test_every_method_keeps_the_radius_in_the_warehouse(method):
    if method in OMPL_METHODS:
        pytest.importorskip("ompl")
    ws = planner.load_workshop(WAREHOUSE)
    flights = [((4.885, -7.328, 6.285), (-0.615, 3.172, 5.785)), ((-2.615, 4.422, 3.535), (-0.615, -10.328, 9.535))]
    for a, b in flights:
        r = planner.plan(ws, start=a, goal=b, method=method, params={"seed": 2})
        assert r.ok or (method == "apf" and r.status == "local_minimum"), (method, r.status)  # APF may stall
        d = _independent_distance(ws, _samples(r.path))
        assert d.min() >= ws.uav_radius - 1e-6


def test_an_open_surface_is_a_surface_and_a_closed_mesh_a_solid(tmp_path):
    quad = trimesh.Trimesh(vertices=[[5, 0, 0], [5, 12, 0], [5, 12, 6], [5, 0, 6]], faces=[[0, 1, 2], [0, 2, 3]])
    quad.export(tmp_path / "wall.stl")
    _box_stl(tmp_path, (1, 1, 0), (3, 3, 3), name="solid.stl")
    ws = parse_workshop({**BASE, "start": [1, 6, 2], "goal": [9, 6, 2],
                         "obstacles": [{"mesh": "wall.stl"}, {"mesh": "solid.stl"}]}, source="m", folder=tmp_path)
    g = grid(ws)
    assert [o.closed for o in ws.obstacles] == [False, True]
    deep_inside = g.cell_of((2, 2, 1.5))
    assert g.edt[deep_inside] == 0 and g.occ[deep_inside] and not g.free[deep_inside]
    assert g.free[g.cell_of((4.125, 6, 2))] and g.free[g.cell_of((5.875, 6, 2))]  # both sides of the wall
    assert not planner.plan(ws, method="astar").ok  # the wall spans the hall: no way around
    with pytest.raises(PlanInputError, match="solid"):
        planner.plan(ws, start=(2, 2, 1.5), goal=(9, 6, 2), method="astar")



def test_an_end_point_is_in_an_inflated_mesh_exactly_where_trimesh_puts_it(tmp_path):
    # the inside test counts triangles above a point only for the meshes whose box it lies in or under:
    # the answers are trimesh's (its distance to the triangles and its inside test of each closed part)
    ws = planner.load_workshop(_random_mesh_world(tmp_path, 6))
    parts = [o for o in ws.obstacles if getattr(o, "triangles", None) is not None]
    closed = [(o, trimesh.Trimesh(vertices=o.triangles.reshape(-1, 3), faces=np.arange(3 * len(o.triangles))
                                  .reshape(-1, 3))) for o in parts if o.closed]
    assert len(closed) >= 4
    rng = np.random.default_rng(11)
    pts = np.concatenate([rng.uniform(ws.bounds_min, ws.bounds_max, (1000, 3))]  # and about each closed part
                         + [rng.uniform(np.subtract(o.min, 0.3), np.add(o.max, 0.3), (400, 3)) for o, _ in closed])
    _, d, _ = trimesh.proximity.ProximityQuery(_trimesh_of(ws)).on_surface(pts)  # to the triangles
    inside = np.array([m.contains(pts) for _, m in closed])
    decided = np.abs(d - ws.uav_radius) > 1e-6
    counts = {"near": 0, "inside": 0, "clear": 0}
    for k in np.flatnonzero(decided):
        got = ws.nearest_inflated(pts[k])
        if d[k] <= ws.uav_radius:
            assert got is not None, pts[k]
            counts["near"] += 1
        elif inside[:, k].any():
            assert got is not None, pts[k]
            counts["inside"] += 1
        else:
            assert got is None, pts[k]
            counts["clear"] += 1
        if got is not None and d[k] > ws.uav_radius:  # beyond the radius of every triangle: the first part
            assert got is closed[int(np.argmax(inside[:, k]))][0]  # that holds it, by its inside test
    assert min(counts.values()) >= 20, counts

def test_the_world_json_and_a_start_with_a_leading_minus():
    out = run_cli("plan", WAREHOUSE, "--start", "-2.615,4.422,3.535", "--goal", "4.885,-7.328,6.285",
                  "--method", "astar", "--format", "json")
    assert out.returncode == 0, out.stderr
    import json
    world = json.loads(out.stdout)["world"]
    ws = planner.load_workshop(WAREHOUSE)
    tris = np.concatenate([o.triangles for o in ws.obstacles]).reshape(-1, 3)
    lo, hi = tris.min(axis=0), tris.max(axis=0)
    np.testing.assert_allclose(world["bounds"], [lo, hi])
    assert 13.9 < hi[0] - lo[0] < 14.1 and 20.8 < hi[1] - lo[1] < 21.0
    assert world["triangles"] == len(tris) // 3
    assert world["resolution"] == 0.25 and world["uav_radius"] == 0.3


@pytest.mark.parametrize("args, needle", [
    (["--start", "-2.615,4.422,3.535", "--goal", "30,0,2"], "goal"),
    (["--bounds", "-7,-11,0,0,0,10", "--start", "-2.615,4.422,3.535", "--goal", "-3,-4,2"], "start"),
    (["--start", "3.635,-7.328,2.535"], "ShelfD"),
    (["--start", "1,2"], "--start"),
    (["--bounds", "1,2,3"], "--bounds"),
])
def test_bad_flights_in_a_world_exit_2_naming_the_field(args, needle):
    out = run_cli("plan", WAREHOUSE, *args, *([] if "--goal" in args else ["--goal", "4.885,-7.328,6.285"]))
    assert out.returncode == 2, out.stderr
    assert needle in out.stderr and len(out.stderr.strip().splitlines()) == 1
    assert "Traceback" not in out.stderr


def test_a_yaml_workshop_names_a_missing_mesh_and_a_world_with_no_free_cell(tmp_path):
    (tmp_path / "w.yaml").write_text(yaml.safe_dump({**BASE, "obstacles": [{"mesh": "nowhere.stl"}]}))
    out = run_cli("plan", tmp_path / "w.yaml")
    assert out.returncode == 2 and "nowhere.stl" in out.stderr
    _box_stl(tmp_path, (-1, -1, -1), (11, 13, 7), name="all.stl")
    (tmp_path / "full.yaml").write_text(yaml.safe_dump({"bounds": BASE["bounds"], "obstacles": [{"mesh": "all.stl"}]}))
    with pytest.raises(PlanInputError, match=r"full.yaml: no free cell"):
        grid(planner.load_workshop(tmp_path / "full.yaml"))


def test_a_changed_mesh_changes_the_workshop_hash(tmp_path):
    _box_stl(tmp_path, (2, 4, 0), (5, 7, 3))
    (tmp_path / "w.yaml").write_text(yaml.safe_dump({**BASE, "obstacles": [{"mesh": "box.stl"}]}))
    first = planner.load_workshop(tmp_path / "w.yaml")
    assert str((tmp_path / "box.stl").resolve()) in first.files
    _box_stl(tmp_path, (2, 4, 0), (5, 7, 3.5))
    second = planner.load_workshop(tmp_path / "w.yaml")
    assert second.content_hash != first.content_hash
    assert second.obstacles[0].max[2] == pytest.approx(3.5)


def test_a_grid_over_the_voxel_limit_names_the_farthest_model(tmp_path):
    _box_stl(tmp_path, (0, 0, 0), (1, 1, 1), name="a.stl")
    _box_stl(tmp_path, (1.5, 0, 0), (2.5, 1, 1), name="b.stl")
    _box_stl(tmp_path, (400, 0, 0), (401, 1, 1), name="far.stl")
    (tmp_path / "w.yaml").write_text(yaml.safe_dump({"obstacles": [{"mesh": "a.stl"}, {"mesh": "b.stl"},
                                                                   {"mesh": "far.stl"}]}))
    with pytest.raises(PlanInputError, match=r"max_voxels.*'far'"):
        grid(planner.load_workshop(tmp_path / "w.yaml"), 0.01)


def test_geometry_outside_the_bounds_is_left_out(tmp_path):
    _box_stl(tmp_path, (2, 4, 0), (5, 7, 3), name="inside.stl")
    _box_stl(tmp_path, (40, 40, 0), (41, 41, 3), name="far.stl")
    _box_stl(tmp_path, (9, 4, 0), (11, 7, 3), name="edge.stl")  # crosses the bounds' x = 10 face
    ws = parse_workshop({**BASE, "obstacles": [{"mesh": "inside.stl"}, {"mesh": "far.stl"}, {"mesh": "edge.stl"}]},
                        source="m", folder=tmp_path)
    assert [o.name for o in ws.obstacles] == ["inside", "edge"]
    assert len(ws.obstacles[1].triangles) == 12  # within reach of the bounds: kept whole
    assert ws.bounds_max == (10.0, 12.0, 6.0)
    g = grid(ws)
    assert not g.free[g.cell_of((9.875, 5.5, 2))]  # the part of the edge box inside the bounds still counts


def test_the_figure_draws_a_meshs_triangles(tmp_path):
    import matplotlib.pyplot as plt
    from mpl_toolkits.mplot3d.art3d import Poly3DCollection

    from planner.figures import paths_figure

    _box_stl(tmp_path, (2, 4, 0), (5, 7, 3.5))
    ws = parse_workshop({**BASE, "obstacles": [{"mesh": "box.stl"}]}, source="m", folder=tmp_path)
    r = planner.plan(ws, method="astar")
    fig = paths_figure(ws, {"A*": r.path})
    try:
        fig.canvas.draw()  # 3D polygons are projected to paths when drawn
        polys = [c for c in fig.axes[0].collections if isinstance(c, Poly3DCollection)]
        assert sum(len(c.get_paths()) for c in polys) == 12
        labels = fig.axes[0].get_legend_handles_labels()[1]
        assert labels[:2] == ["start", "goal"] and "A*" in labels
    finally:
        plt.close(fig)


def test_a_box_outside_the_bounds_is_named_by_its_own_index_after_a_mesh_entry(tmp_path):
    two = [trimesh.creation.box(extents=[1, 1, 1]) for _ in range(2)]
    two[0].apply_translation([2, 5, 0.5])
    two[1].apply_translation([6, 5, 0.5])
    trimesh.util.concatenate(two).export(tmp_path / "two.stl")
    (tmp_path / "w.yaml").write_text(yaml.safe_dump({**BASE, "obstacles": [
        {"mesh": "two.stl"}, {"name": "stray", "min": [8, 8, 0], "max": [30, 9, 2]}]}))
    out = run_cli("plan", tmp_path / "w.yaml")
    # the mesh entry is two obstacles (two closed parts), but the message names the file's own entry
    assert out.returncode == 2 and "obstacles[1] ('stray'): lies outside the bounds" in out.stderr, out.stderr


def test_a_maps_boxes_are_cut_to_explicit_bounds_and_keep_their_distances(tmp_path):
    # a 3 x 1 map of 1 m pixels, all occupied, from x = -1 to 2 at y 0..1; the bounds start at x = 0.5
    (tmp_path / "m.pgm").write_bytes(b"P5\n3 1\n255\n" + bytes([0, 0, 0]))
    (tmp_path / "map.yaml").write_text(yaml.safe_dump({"image": "m.pgm", "resolution": 1.0, "origin": [-1, 0, 0],
                                                        "negate": 0, "occupied_thresh": 0.65, "free_thresh": 0.2}))
    spec = {"bounds": {"min": [0.5, -2, 0], "max": [5, 3, 3]}, "resolution": 0.25, "uav": {"radius": 0.3}}
    ws = parse_workshop({**spec, "obstacles": [{"map": "map.yaml", "height": 2.0}]}, source="w", folder=tmp_path)
    assert [(o.min, o.max) for o in ws.obstacles] == [((0.5, 0.0, 0.0), (2.0, 1.0, 2.0))]
    g = grid(ws)
    centres = g.origin + (np.argwhere(np.ones(g.shape, dtype=bool)) + 0.5) * g.resolution
    # the distance to the whole map box, x from -1, computed here
    d = np.linalg.norm(np.maximum(np.maximum([-1, 0, 0] - centres, centres - [2, 1, 2]), 0), axis=1)
    np.testing.assert_allclose(g.edt.ravel(), d, atol=1e-12)
    far = {**spec, "bounds": {"min": [3, -2, 0], "max": [5, 3, 3]}, "obstacles": [{"map": "map.yaml"}]}
    assert parse_workshop(far, source="w", folder=tmp_path).obstacles == ()
