"""Issue 38: MovingAI's 3D voxel benchmark maps (.3dmap) and scenarios (.3dscen) as workshops.

Maps are generated in the test; a map must plan exactly as the same blocked voxels written as a YAML
workshop of one unit box a voxel (same occupied and free cells, same A* path).
"""
import re

import numpy as np
import pytest
import yaml

import planner
from planner.errors import PlanInputError
from planner.movingai import load_voxel_scenarios, read_voxel_map, voxel_boxes
from planner.voxelgrid import grid
from planner.workshop import load_workshop
from tests.conftest import assert_input_error, run_cli


def _map(seed=3, shape=(12, 9, 6), p=0.18):
    rng = np.random.default_rng(seed)
    blocked = rng.random(shape) < p
    blocked[0, 0, :] = blocked[-1, -1, :] = False  # the corners' columns stay open for start and goal
    return blocked


def _write(tmp_path, blocked, name="m.3dmap", reverse=False):
    cells = np.argwhere(~blocked if reverse else blocked)
    text = f"{'rev_voxel' if reverse else 'voxel'} {' '.join(map(str, blocked.shape))}\n"
    text += "".join(f"{x} {y} {z}\n" for x, y, z in cells)
    path = tmp_path / name
    path.write_text(text)
    return path


def _unit_boxes(tmp_path, blocked, **extra):
    boxes = [{"name": f"v{x}_{y}_{z}", "min": [int(x), int(y), int(z)], "max": [int(x) + 1, int(y) + 1, int(z) + 1]}
             for x, y, z in np.argwhere(blocked)]
    spec = {"name": "units", "bounds": {"min": [0, 0, 0], "max": [int(s) for s in blocked.shape]},
            "resolution": 1.0, "obstacles": boxes, **extra}
    path = tmp_path / "units.yaml"
    path.write_text(yaml.safe_dump(spec))
    return path


def test_merged_boxes_cover_exactly_the_blocked_voxels():
    blocked = _map()
    boxes = voxel_boxes(blocked)
    covered = np.zeros(blocked.shape, dtype=int)
    for x0, x1, y0, y1, z0, z1 in boxes:
        covered[x0:x1, y0:y1, z0:z1] += 1
    assert np.array_equal(covered, blocked.astype(int))  # every blocked voxel once, no free one
    assert len(boxes) < blocked.sum()  # merging made fewer boxes than voxels


@pytest.mark.parametrize("reverse", [False, True])
def test_a_voxel_map_plans_like_its_unit_boxes(tmp_path, reverse):
    blocked = _map()
    mapped = load_workshop(_write(tmp_path, blocked, reverse=reverse))
    assert np.array_equal(read_voxel_map(tmp_path / "m.3dmap"), blocked)
    units = load_workshop(_unit_boxes(tmp_path, blocked))
    assert mapped.bounds_min == units.bounds_min and mapped.bounds_max == units.bounds_max
    for res in (1.0, 0.5):
        a, b = grid(mapped, res), grid(units, res)
        assert np.array_equal(a.occ, b.occ) and np.array_equal(a.free, b.free)
        assert np.allclose(a.edt, b.edt)
    start, goal = (0.5, 0.5, 1.5), (11.5, 8.5, 4.5)
    for method in ("astar", "apfa"):
        pa = planner.plan(mapped, start, goal, method=method)
        pb = planner.plan(units, start, goal, method=method)
        assert pa.status == pb.status and (pa.status == "ok" or method == "apfa")
        assert np.array_equal(pa.path, pb.path) and pa.metrics == {**pb.metrics, "runtime_s": pa.metrics["runtime_s"]}


def test_scenarios_and_the_command_line(tmp_path):
    blocked = _map()
    path = _write(tmp_path, blocked)
    scen = tmp_path / "m.3dmap.3dscen"
    scen.write_text("version 2\nm.3dmap\n0 0 1 11 8 4 14.9 1.0 1.0\n0 0 2 11 8 3 13.1 1.0 1.0\n")
    problems = load_voxel_scenarios(scen)
    assert problems[0] == {"name": "m.3dmap#1", "start": [0.5, 0.5, 1.5], "goal": [11.5, 8.5, 4.5],
                           "optimal_cost": 14.9}
    assert len(problems) == 2
    proc = run_cli("plan", path, "--start", "0.5,0.5,1.5", "--goal", "11.5,8.5,4.5", "--method", "astar")
    assert proc.returncode == 0, proc.stderr
    assert "A*: ok" in proc.stdout


def test_bad_voxel_maps_are_refused_by_line(tmp_path):
    cases = {"voxels 3 3 3\n": "expected the header", "voxel 3 3\n": "expected the header",
             "voxel 0 3 3\n": "at least 1", "voxel 100000 100000 100000\n": "at most 200,000,000",
             "voxel 3 3 3\n1 1 3\n": "line 2: voxel (1, 1, 3) lies outside", "voxel 3 3 3\n1 1\n": "line 2: expected",
             "": "empty"}
    for i, (text, said) in enumerate(cases.items()):
        bad = tmp_path / f"bad{i}.3dmap"
        bad.write_text(text)
        with pytest.raises(PlanInputError, match=re.escape(said)):
            read_voxel_map(bad)
        if i == 0:
            assert_input_error(run_cli("plan", bad, "--start", "0.5,0.5,0.5", "--goal", "1.5,1.5,1.5"),
                               f"bad{i}.3dmap", "line 1")
