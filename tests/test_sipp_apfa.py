"""SIPP-APFA* (issue 40): APFA* over safe intervals.  Static workshops give APFA*'s paths exactly; among moving
boxes every path keeps the radius at every millisecond (an independent numpy computation); the potential term
sees the moving obstacles where they are when the UAV arrives."""
import json

import numpy as np
import pytest

from planner import grid, plan
from planner.dynamic import Dynamics
from planner.params import resolve_params
from planner.sipp import safe_intervals
from planner.sipp_apfa import crossings, sipp_apfa
from planner.workshop import parse_workshop
from tests.conftest import EXPERIMENTS, ROOT, small_workshop
from tests.test_dynamic import RADIUS, SPEED, _box, _box_distance, _flown_distance, _random_map


def test_with_no_moving_obstacle_the_kernel_gives_apfa_s_reference_path():
    """tests/data/reference_paths.json: the APFA* path commit b8c3795 planned (before moving obstacles)."""
    ref = np.array(json.loads((ROOT / "tests" / "data" / "reference_paths.json").read_text())["paths"]["apfa"])
    from planner import load_workshop
    ws = load_workshop(EXPERIMENTS / "workshop.yaml")
    g = grid(ws)
    dyn = Dynamics(speed_mps=2.0)
    path, times, status, _, _ = sipp_apfa(g, ws.start, ws.goal, resolve_params({}), dyn, safe_intervals(g, dyn))
    assert status == "ok" and np.array_equal(path, ref)
    length = np.concatenate([[0], np.cumsum(np.linalg.norm(np.diff(path, axis=0), axis=1))])
    assert np.allclose(times, length / 2.0)


def test_a_moving_box_that_never_comes_near_leaves_apfa_s_path_unchanged():
    far = [_box("far", (8.5, 0.2, 0.0), (9.5, 1.0, 1.0), [[0, 0, 0, 0], [3, 0, 0.5, 0.5]], "pingpong")]
    static = plan(parse_workshop(small_workshop(), source="s"), method="apfa", params={"raise_pitch": 0})
    timed = plan(parse_workshop({**small_workshop(), "moving": far}, source="m"), method="apfa",
                 params={"raise_pitch": 0})
    assert timed.ok and np.array_equal(timed.path, static.path) and timed.metrics["wait_s"] == 0.0
    assert timed.metrics["arrival_s"] == pytest.approx(static.metrics["length_m"], abs=1e-9)


def test_the_crossings_of_a_step_by_hand():
    """A step from (0.2, 0.2, 0.2) to (1.2, 0.7, 0.2) over 0.5 m cells at 2 m/s: x crosses 0.5 and 1.0 at u/L =
    0.3, 0.8; y crosses 0.5 at 0.6; cells (0,0) -> (1,0) -> (1,1) -> (2,1), each window its share of L/2 s."""
    cells, ta, tb, cuts = np.zeros(20, np.int64), np.zeros(20), np.zeros(20), np.zeros(21)
    p, q = np.array([0.2, 0.2, 0.2]), np.array([1.2, 0.7, 0.2])
    n = crossings(p, q, np.zeros(3), 0.5, 4, 4, 1, 2.0, cells, ta, tb, cuts)
    tt = np.linalg.norm(q - p) / 2.0

    def padded(i, j, k):
        return ((i + 1) * 6 + j + 1) * 3 + k + 1
    assert list(cells[:n]) == [padded(0, 0, 0), padded(1, 0, 0), padded(1, 1, 0), padded(2, 1, 0)]
    assert np.allclose(ta[:n], np.array([0, 0.3, 0.6, 0.8]) * tt)
    assert np.allclose(tb[:n], np.array([0.3, 0.6, 0.8, 1]) * tt)


@pytest.mark.parametrize("seed", range(12))
def test_sipp_apfa_keeps_the_radius_every_millisecond_on_random_maps(seed):
    data, blocked = _random_map(seed)
    r = plan(parse_workshop(data, source=f"random-{seed}"), method="apfa")
    if not r.ok:
        assert r.status == "no_path" and r.reason
        return
    assert np.allclose(r.path[0], data["start"]) and np.allclose(r.path[-1], data["goal"])
    assert np.all(np.diff(r.times) >= 0) and len(r.times) == len(r.path)
    steps, dt = np.linalg.norm(np.diff(r.path, axis=0), axis=1), np.diff(r.times)
    moving = steps > 1e-12
    assert np.allclose(steps[moving] / dt[moving], SPEED)  # flown at the speed, hovering in between
    assert r.metrics["wait_s"] == pytest.approx(dt[~moving].sum())
    flown = _flown_distance(data, r.path, r.times)
    assert flown >= RADIUS - 1e-9
    assert r.metrics["min_dynamic_clearance_m"] == pytest.approx(flown, abs=0.02)
    t = np.arange(0.0, r.times[-1] + 1e-12, 1e-3)  # and the static blocks, every millisecond
    p = np.stack([np.interp(t, r.times, r.path[:, k]) for k in range(3)], axis=1)
    static = min(_box_distance(p, np.array(o["min"]), np.array(o["max"])).min() for o in data["obstacles"])
    assert static >= RADIUS - 1e-9


def test_on_random_maps_sipp_apfa_waits_or_detours():
    """The test above is not vacuous: the moving boxes change SIPP-APFA*'s plans."""
    changed = planned = 0
    for seed in range(12):
        data, _ = _random_map(seed)
        r = plan(parse_workshop(data, source="x"), method="apfa")
        still = plan(parse_workshop({**data, "moving": []}, source="x"), method="apfa", params={"raise_pitch": 0})
        planned += r.ok
        changed += r.ok and (r.metrics["wait_s"] > 0 or r.path.shape != still.path.shape
                             or not np.allclose(r.path, still.path))
    assert planned >= 6 and changed >= 3, (planned, changed)


def _passer(delay):
    """A 10 x 10 x 6 m hall, no static obstacle, flight (1, 5, 3) -> (9, 5, 3); a 1 m box passes 0.5 m beside the
    line (y 5.5..6.5) at x 4.5..5.5, there from ``delay`` to ``delay`` + 3 s, coming from and going back to x 12.5
    at 4 m/s."""
    rows = [[0, 8, 0, 0], [delay - 2, 8, 0, 0], [delay, 0, 0, 0], [delay + 3, 0, 0, 0], [delay + 5, 8, 0, 0]]
    return parse_workshop({**small_workshop(obstacles=[], start=[1, 5, 3], goal=[9, 5, 3]),
                           "moving": [_box("passer", (4.5, 5.5, 2.5), (5.5, 6.5, 3.5), rows)]}, source="p")


def test_the_repulsion_sees_the_moving_box_where_it_is_at_the_arrival():
    """With rho0 = 2 m, a box 0.5 m beside the straight line repels the path only when it is there as the UAV
    passes (t 3 to 5 s at x 4 to 6); the same box there at t 20 to 23 s leaves APFA*'s straight path."""
    params = {"rho0": 2.0, "k_rep": 60.0, "raise_pitch": 0}
    static = plan(parse_workshop(small_workshop(obstacles=[], start=[1, 5, 3], goal=[9, 5, 3]), source="s"),
                  method="apfa", params=params)
    late = plan(_passer(20.0), method="apfa", params=params)
    met = plan(_passer(3.0), method="apfa", params=params)
    assert static.ok and late.ok and met.ok
    assert np.array_equal(late.path, static.path)
    assert np.allclose(static.path[:, 1], 5.0)  # the straight line
    assert met.path[:, 1].min() < 5.0 - 0.1  # pushed away from the box (towards lower y) while it is there
