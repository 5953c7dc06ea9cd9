"""A*: optimality against an independent Dijkstra, and collision safety on random maps."""
import dataclasses

import numpy as np
import pytest
from scipy.sparse import csr_matrix
from scipy.sparse.csgraph import dijkstra

import planner
from planner.search import OFFSETS
from tests.conftest import small_workshop


def _dijkstra_cost(free: np.ndarray, res: float, s, t) -> float:
    idx = -np.ones(free.shape, dtype=int)
    cells = np.argwhere(free)
    idx[tuple(cells.T)] = np.arange(len(cells))
    rows, cols, w = [], [], []
    for off in OFFSETS:
        nb = cells + off
        ok = np.all((nb >= 0) & (nb < free.shape), axis=1)
        a, b = cells[ok], nb[ok]
        keep = free[tuple(b.T)]
        rows.append(idx[tuple(a[keep].T)])
        cols.append(idx[tuple(b[keep].T)])
        w.append(np.full(keep.sum(), res * np.linalg.norm(off)))
    graph = csr_matrix((np.concatenate(w), (np.concatenate(rows), np.concatenate(cols))),
                       shape=(len(cells), len(cells)))
    d = dijkstra(graph, indices=idx[s])
    return d[idx[t]]


def _random_boxes(rng, n, lo=(0, 0, 0), hi=(10, 10, 6)):
    boxes = []
    for i in range(n):
        c = rng.uniform([1, 1, 0], [9, 9, 3])
        size = rng.uniform([0.5, 0.5, 1.0], [3, 3, 5])
        bmin = np.maximum(c - size / 2, lo)
        bmin[2] = 0.0 if rng.random() < 0.7 else bmin[2]
        bmax = np.minimum(c + size / 2, hi)
        near_corner = any(np.linalg.norm(np.maximum(np.maximum(bmin - c0, c0 - bmax), 0)) < 1.5
                          for c0 in (np.array([0.7, 0.7, 1.2]), np.array([9.3, 9.3, 1.2])))
        if np.all(bmax > bmin + 0.1) and not near_corner:
            boxes.append({"name": f"b{i}", "min": bmin.round(2).tolist(), "max": bmax.round(2).tolist()})
    return boxes


def _free_centre(g, rng):
    cells = np.argwhere(g.free.astype(bool))
    return g.centre(cells[rng.integers(len(cells))])


def _centre_distances(ws, g):
    """Exact distance from every cell centre to the boxes (each raised by its clearance), in numpy."""
    idx = np.argwhere(np.ones(g.shape, dtype=bool))
    pts = g.centre(idx)
    d = np.full(len(pts), np.inf)
    for o in ws.obstacles:
        lo, hi = np.array(o.min), np.array([o.max[0], o.max[1], o.top + o.clearance])
        d = np.minimum(d, np.sqrt((np.maximum(np.maximum(lo - pts, pts - hi), 0) ** 2).sum(axis=1)))
    return d.reshape(g.shape)


@pytest.mark.parametrize("seed", range(8))
def test_astar_is_near_optimal_among_cells_that_keep_the_radius(seed):
    # cell centres at 0.25 m: the start and goal sit on centres, so path length is the grid cost
    rng = np.random.default_rng(seed)
    ws = planner.parse_workshop(small_workshop(obstacles=_random_boxes(rng, 8), resolution=0.25,
                                               start=[0.875, 0.875, 1.125], goal=[9.125, 9.125, 1.125]))
    g = planner.grid(ws)
    zc = g.centre(np.argwhere(np.ones(g.shape, dtype=bool)))[:, 2].reshape(g.shape)
    keeps = (_centre_distances(ws, g) >= ws.uav_radius) & (zc >= ws.altitude_min) & (zc <= ws.altitude_max)
    np.testing.assert_array_equal(keeps, g.free.astype(bool))  # the free cells are exactly these
    s, t = g.cell_of(ws.start), g.cell_of(ws.goal)
    if not (keeps[s] and keeps[t]):
        pytest.skip("end point blocked by this random map")
    expected = _dijkstra_cost(keeps, g.resolution, s, t)
    r = planner.plan(ws, method="astar", params={"raise_pitch": 0})
    if not np.isfinite(expected):
        assert r.status == "no_path"
    else:
        assert r.status == "ok"
        # never shorter than the grid optimum (which may cut corners), and within 3 % of it
        assert expected - 1e-9 <= r.metrics["length_m"] <= 1.03 * expected


@pytest.mark.parametrize("method", ["astar", "apfa"])
def test_an_aisle_as_wide_as_the_uav_plus_a_cell_is_open_and_a_narrower_one_closed(method):
    r, res = 0.2, 0.25
    for width, passable in ((2 * (r + res), True), (2 * r - res, False)):
        x0 = 5.0 - width / 2
        walls = [{"name": "west", "min": [0, 4, 0], "max": [x0, 6, 6]},
                 {"name": "east", "min": [x0 + width, 4, 0], "max": [10, 6, 6]}]
        ws = planner.parse_workshop(small_workshop(obstacles=walls, start=[5.1, 2.1, 2.1], goal=[5.1, 7.9, 2.1]))
        result = planner.plan(ws, method=method)
        assert result.ok is passable, (width, result.status)
        if passable:
            assert result.metrics["min_clearance_m"] >= r


@pytest.mark.parametrize("seed", range(8))
@pytest.mark.parametrize("method", ["astar", "apfa", "apf"])
def test_paths_are_collision_free_against_the_geometry(seed, method):
    rng = np.random.default_rng(100 + seed)
    boxes = _random_boxes(rng, 10)
    ws = planner.parse_workshop(small_workshop(obstacles=boxes, start=[0.6, 0.6, 1.0], goal=[9.4, 9.4, 1.0]))
    g = planner.grid(ws)
    start, goal = _free_centre(g, rng), _free_centre(g, rng)
    r = planner.plan(ws, start=start, goal=goal, method=method)
    if not r.ok:
        assert r.status in ("no_path", "local_minimum")
        return
    np.testing.assert_allclose(r.path[0], start)
    np.testing.assert_allclose(r.path[-1], goal)
    # sample every centimetre and measure against the boxes themselves
    pts = np.vstack([a + np.linspace(0, 1, max(2, int(np.linalg.norm(b - a) / 0.01)))[:, None] * (b - a)
                     for a, b in zip(r.path[:-1], r.path[1:])])
    for box in boxes:
        lo, hi = np.array(box["min"]), np.array(box["max"])
        d = np.sqrt((np.maximum(np.maximum(lo - pts, pts - hi), 0) ** 2).sum(axis=1))
        assert d.min() >= ws.uav_radius, (box["name"], d.min())
    assert np.all(pts[:, 2] >= ws.altitude_min - 1e-9) and np.all(pts[:, 2] <= ws.altitude_max + 1e-9)
    assert r.metrics["violations"]["collision"] == 0


def test_enclosed_goal_ends_with_no_path():
    room = [
        {"name": "floor", "min": [6, 6, 0], "max": [9, 9, 1.0]},
        {"name": "roof", "min": [6, 6, 4], "max": [9, 9, 4.5]},
        {"name": "w1", "min": [6, 6, 1], "max": [6.3, 9, 4]},
        {"name": "w2", "min": [8.7, 6, 1], "max": [9, 9, 4]},
        {"name": "w3", "min": [6, 6, 1], "max": [9, 6.3, 4]},
        {"name": "w4", "min": [6, 8.7, 1], "max": [9, 9, 4]},
    ]
    ws = planner.parse_workshop(small_workshop(obstacles=room, goal=[7.5, 7.5, 2.5]))
    for method in ("astar", "apfa"):
        r = planner.plan(ws, method=method)
        assert r.status == "no_path"
        assert len(r.path) == 1
    assert planner.plan(ws, method="apf").status == "local_minimum"


def _mesh_and_boxes(rng):
    """The small workshop with random boxes beside a closed mesh (a box given as its 12 triangles)."""
    from planner.obstacles import Mesh
    from planner.workshop import parse_workshop
    from planner.worlds import box_triangles

    ws = parse_workshop(small_workshop(obstacles=_random_boxes(rng, 6)))
    mesh = Mesh("slab", box_triangles((2.0, 6.5, 0.0), (3.5, 8.0, 2.5)), closed=True)
    return dataclasses.replace(ws, obstacles=(*ws.obstacles, mesh), content_hash=f"mesh-{rng.random()}")


@pytest.mark.parametrize("seed", range(3))
def test_the_segment_check_that_skips_points_proven_clear_answers_as_the_full_one(seed):
    """issue 39 (APFA* in mesh worlds at the cost of boxes): APFA*'s segment check skips the points that the
    clear-run field proves clear; on random segments among boxes and a mesh it answers exactly as the
    check that visits every point, and the field's runs reach no cell whose bound fails to clear."""
    from planner.apfa import clear_run
    from planner.segments import clear_along, segment_clear

    rng = np.random.default_rng(seed)
    ws = _mesh_and_boxes(rng)
    g = planner.grid(ws)
    field = clear_run(g)
    dist, obs, cstart, cindex = g.checks()
    np.testing.assert_array_equal(field[:, 0], dist)
    # an independent check of the runs: each cell's run stops short of every cell that does not clear
    h = 0.5 * np.sqrt(3) * g.resolution
    centres = g.centre(np.argwhere(np.ones(g.shape, dtype=bool)))
    blocked = centres[dist - 1.001 * h < ws.uav_radius + g.resolution]
    for c in rng.choice(len(centres), 200, replace=False):
        nearest = np.sqrt(((blocked - centres[c]) ** 2).sum(axis=1)).min()
        assert field[c, 1] <= nearest + 1e-9
    pts = rng.uniform(ws.bounds_min, ws.bounds_max, (4000, 3))
    # steps of a cell or two, and long ones whose last point's run proves the points before it
    ends = pts + rng.normal(0.0, 1.0, pts.shape) * rng.choice([0.5, 2.0, 4.0], (len(pts), 1))
    args = (g.origin, g.resolution, *g.shape, ws.altitude_min, ws.altitude_max, ws.uav_radius)
    full = [segment_clear(p, q, dist, obs, cstart, cindex, *args) for p, q in zip(pts, ends)]
    skipping = [clear_along(p, q, field, obs, cstart, cindex, *args) for p, q in zip(pts, ends)]
    assert 0.2 < np.mean(full) < 0.9  # both answers occur
    long = np.linalg.norm(ends - pts, axis=1) > 4.0
    assert np.sum(np.array(full)[long]) >= 30  # long clear segments occur
    assert skipping == full


def test_a_search_puts_back_every_cell_it_reaches():
    """issue 39 (A* at a fifth of Dijkstra): the search arrays live with the grid between plans, blocked and
    closed cells as -inf in the cost array; after each plan every cell is as before the first, so plans in
    any order find what a fresh grid finds."""
    rng = np.random.default_rng(7)
    ws = planner.parse_workshop(small_workshop(obstacles=_random_boxes(rng, 8)))
    g = planner.grid(ws)
    flights = [(_free_centre(g, rng), _free_centre(g, rng)) for _ in range(4)]
    for method, padded in (("astar", True), ("apfa", False)):
        first = [planner.plan(ws, start=a, goal=b, method=method) for a, b in flights]
        state = g.workspace(padded=padded)
        free = (np.pad(g.free, 1) if padded else np.ones(g.free.shape, dtype=np.uint8)).ravel()
        np.testing.assert_array_equal(state.g, np.where(free == 1, np.inf, -np.inf))
        assert (state.hpos == -1).all()
        if not padded:  # APFA*'s records hold the distance field beside the costs: never written by a search
            np.testing.assert_array_equal(state.field[:, 0], g.edt.ravel())
        again = [planner.plan(ws, start=a, goal=b, method=method) for a, b in reversed(flights)][::-1]
        for p, q in zip(first, again):
            assert p.status == q.status and p.metrics["expanded_nodes"] == q.metrics["expanded_nodes"]
            np.testing.assert_array_equal(p.path, q.path)
