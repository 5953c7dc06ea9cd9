"""Issue 40's moving mesh entries: ``moving: [{mesh: FILE, pose, scale, trajectory, repeat}]``.  A box written as
its 12 triangles (an OBJ file written here by hand) and moving as the box does gives the box's safe intervals,
SIPP-A*'s and SIPP-APFA*'s paths, receding-horizon flights and metrics; the compiled distance to the moving
mesh equals a numpy box distance at random points and times (0 inside); and a bad mesh entry is a one-line
input error naming the file and the field."""
import numpy as np
import pytest

from planner import PlanInputError, plan
from planner.dynamic_kernels import moving_arrays, moving_distance
from planner.receding import simulate
from planner.sipp import safe_intervals
from planner.voxelgrid import grid
from planner.workshop import parse_workshop
from tests.test_dynamic import _random_map

#: a unit cube's corners and its 12 triangles, wound outwards
CORNERS = np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0], [0, 0, 1], [1, 0, 1], [1, 1, 1], [0, 1, 1]], float)
FACES = [(0, 2, 1), (0, 3, 2), (4, 5, 6), (4, 6, 7), (0, 1, 5), (0, 5, 4), (1, 2, 6), (1, 6, 5), (2, 3, 7),
         (2, 7, 6), (3, 0, 4), (3, 4, 7)]


def _obj(path, lo, hi):
    """The box lo..hi as an OBJ file of 8 vertices and 12 triangles."""
    v = np.asarray(lo) + CORNERS * (np.asarray(hi) - np.asarray(lo))
    path.write_text("".join(f"v {x!r} {y!r} {z!r}\n" for x, y, z in v.tolist())
                    + "".join(f"f {a + 1} {b + 1} {c + 1}\n" for a, b, c in FACES))
    return path


def _as_meshes(data, folder):
    """The map with each moving box replaced by its mesh (the same name, trajectory and repeat)."""
    moving = []
    for n, m in enumerate(data["moving"]):
        f = _obj(folder / f"m{n}.obj", m["min"], m["max"])
        moving.append({"mesh": f.name, "name": m["name"], "scale": 1.0, "trajectory": m["trajectory"],
                       "repeat": m["repeat"]})
    return {**data, "moving": moving}


@pytest.mark.parametrize("seed", [0, 1, 2, 3])
def test_a_moving_mesh_of_a_box_plans_as_the_moving_box(seed, tmp_path):
    data, _ = _random_map(seed)
    box = parse_workshop(data, source="box.yaml")
    mesh = parse_workshop(_as_meshes(data, tmp_path), source="mesh.yaml", folder=tmp_path)
    assert all(ob.shape.closed and len(ob.shape.triangles) == 12 for ob in mesh.dynamics.moving)
    assert set(mesh.files) == {str((tmp_path / f"m{n}.obj").resolve()) for n in range(len(data["moving"]))}
    a, b = safe_intervals(grid(box), box.dynamics), safe_intervals(grid(mesh), mesh.dynamics)
    for k in ("start", "lo", "hi", "cell"):
        assert np.array_equal(getattr(a, k), getattr(b, k))
    for method in ("astar", "apfa"):
        pa, pb = plan(box, method=method), plan(mesh, method=method)
        assert pa.status == pb.status
        if pa.ok:
            assert np.array_equal(pa.path, pb.path) and np.array_equal(pa.times, pb.times)
            assert pb.metrics["min_dynamic_clearance_m"] == pytest.approx(pa.metrics["min_dynamic_clearance_m"],
                                                                          abs=1e-9)
            assert pb.metrics["violations"]["dynamic_collision"] == 0
    for method in ("astar", "rrtconnect"):
        ra = simulate(box, box.start, box.goal, method=method, params={"seed": 2}, replan_every_s=1.0)
        rb = simulate(mesh, mesh.start, mesh.goal, method=method, params={"seed": 2}, replan_every_s=1.0)
        assert ra.status == rb.status and np.array_equal(ra.path, rb.path) and ra.replans == rb.replans
        assert ra.metrics.get("collisions") == rb.metrics.get("collisions")
        assert rb.metrics.get("min_dynamic_clearance_m", 0) == pytest.approx(ra.metrics.get("min_dynamic_clearance_m",
                                                                                            0), abs=1e-9)


def test_the_compiled_distance_to_a_moving_mesh_is_the_box_s(tmp_path):
    lo, hi = np.array([1.0, 0.5, 0.2]), np.array([1.8, 1.5, 0.9])
    rows = [[0, 0, 0, 0], [2, 1.0, 0.5, 0.1], [3, 0.2, 1.0, 0.0]]
    data = {"bounds": {"min": [0, 0, 0], "max": [4, 4, 2]}, "resolution": 0.5, "uav": {"radius": 0.1},
            "moving": [{"mesh": _obj(tmp_path / "b.obj", lo, hi).name, "trajectory": rows, "repeat": "pingpong"}]}
    ws = parse_workshop(data, source="m.yaml", folder=tmp_path)
    arrays = moving_arrays(ws.dynamics)
    assert arrays[0].shape == (1 + 12, 23)
    rng = np.random.default_rng(1)
    r = np.array(rows, float)
    for x, y, z, t in zip(*rng.uniform([0, 0, 0, 0], [4, 4, 2, 9], (300, 4)).T):
        u = t % 6.0
        tau = u if u <= 3 else 6.0 - u  # pingpong over the rows' 3 s
        d = np.array([np.interp(tau, r[:, 0], r[:, k]) for k in (1, 2, 3)])
        gap = np.maximum(np.maximum(lo + d - [x, y, z], [x, y, z] - hi - d), 0.0)
        want = float(np.sqrt((gap * gap).sum()))
        assert moving_distance(*arrays, x, y, z, t, 5.0) == pytest.approx(min(want, 5.0), abs=1e-12)
        assert ws.dynamics.moving[0].distance(np.array([[x, y, z]]), [t])[0] == pytest.approx(want, abs=1e-12)
    inside = (lo + hi) / 2
    assert moving_distance(*arrays, *inside, 0.0, 5.0) == 0.0
    assert ws.dynamics.moving[0].distance(inside[None], [0.0])[0] == 0.0
    assert ws.dynamics.moving[0].distance(np.array([[1.4, 1.0, 0.85]]), [0.0])[0] == pytest.approx(0.0)  # inside


def test_bad_moving_mesh_entries(tmp_path):
    base = {"bounds": {"min": [0, 0, 0], "max": [4, 4, 2]}, "resolution": 0.5, "uav": {"radius": 0.1}}
    with pytest.raises(PlanInputError, match=r"^m\.yaml: moving\[0\]\.mesh: .*nowhere\.obj"):
        parse_workshop({**base, "moving": [{"mesh": "nowhere.obj", "trajectory": [[0, 0, 0, 0]]}]}, source="m.yaml",
                       folder=tmp_path)
    _obj(tmp_path / "b.obj", [1, 1, 0], [2, 2, 1])
    with pytest.raises(PlanInputError, match=r"^m\.yaml: moving\[0\]\.clearance: unknown key"):
        parse_workshop({**base, "moving": [{"mesh": "b.obj", "clearance": 1, "trajectory": [[0, 0, 0, 0]]}]},
                       source="m.yaml", folder=tmp_path)
    with pytest.raises(PlanInputError, match=r"^m\.yaml: moving\[0\]\.trajectory: missing"):
        parse_workshop({**base, "moving": [{"mesh": "b.obj"}]}, source="m.yaml", folder=tmp_path)
