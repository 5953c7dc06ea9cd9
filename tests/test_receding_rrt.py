"""Issue 40's RRTConnect with replanning (planner.receding, planner.swept): OMPL's RRTConnect replans every
``replan_every_s`` around the predicted moving obstacles' sweeps over the horizon.  A box coming head-on down the
UAV's lane meets the path static RRTConnect flies; replanning RRTConnect keeps the radius, checked every
millisecond by an independent numpy distance, and a seed reproduces its flight."""
import numpy as np
import pytest

from planner import plan
from planner.receding import simulate
from planner.swept import Sweeps
from planner.workshop import parse_workshop

pytest.importorskip("ompl")

START, GOAL, RADIUS = [0.75, 1.25, 0.5], [7.25, 1.25, 0.5], 0.1
BOX_MIN, BOX_MAX = np.array([6, 0.85, 0.0]), np.array([7, 1.65, 1.0])
ROWS = np.array([[0, 0, 0, 0], [3, -3, 0, 0]], float)  # 1 m/s in -x for 3 s, then still at x 3..4


def _hall():
    """An 8 x 4 x 1 m hall of 0.5 m cells; the box fills the UAV's lane (y 0.85..1.65) to the ceiling."""
    return parse_workshop({"name": "hall", "bounds": {"min": [0, 0, 0], "max": [8, 4, 1]}, "resolution": 0.5,
                           "uav": {"radius": RADIUS}, "altitude": {"min": 0.15, "max": 0.85}, "time_step_s": 0.25,
                           "moving": [{"name": "box", "min": BOX_MIN.tolist(), "max": BOX_MAX.tolist(),
                                       "trajectory": ROWS.tolist()}]}, source="hall")


def _flown_distance(path, times):
    """The least distance from the timed path to the true box, every millisecond (numpy)."""
    t = np.arange(0.0, times[-1] + 1e-12, 1e-3)
    p = np.stack([np.interp(t, times, path[:, k]) for k in range(3)], axis=1)
    d = np.stack([np.interp(t, ROWS[:, 0], ROWS[:, k]) for k in (1, 2, 3)], axis=1)
    gap = np.maximum(np.maximum(BOX_MIN - (p - d), (p - d) - BOX_MAX), 0.0)
    return float(np.sqrt((gap * gap).sum(axis=1)).min())


def _static_distance(path):
    """The least distance from the path to the hall's walls and the altitude band's limits, every millimetre."""
    pts = np.concatenate([a + np.linspace(0, 1, 1 + int(np.linalg.norm(b - a) / 1e-3))[:, None] * (b - a)
                          for a, b in zip(path[:-1], path[1:])])
    return float(min(pts[:, 0].min(), (8 - pts[:, 0]).min(), pts[:, 1].min(),
                     (4 - pts[:, 1]).min()))


def test_static_rrtconnect_meets_the_box_and_replanning_rrtconnect_keeps_the_radius():
    ws = _hall()
    static = plan(ws, start=START, goal=GOAL, method="rrtconnect", params={"seed": 3})
    assert static.ok and _flown_distance(static.path, static.times) < RADIUS
    assert static.metrics["violations"]["dynamic_collision"] == 1
    for seed in (0, 1, 2, 3):
        r = simulate(ws, START, GOAL, method="rrtconnect", params={"seed": seed}, replan_every_s=1.0, horizon_s=5.0)
        assert r.ok and np.allclose(r.path[0], START) and np.allclose(r.path[-1], GOAL)
        least = _flown_distance(r.path, r.times)
        assert least >= RADIUS and r.metrics["collisions"] == 0
        assert r.metrics["min_dynamic_clearance_m"] == pytest.approx(least, abs=0.02)
        assert _static_distance(r.path) >= RADIUS
        assert np.all((r.path[:, 2] >= 0.15) & (r.path[:, 2] <= 0.85))
        speeds = np.linalg.norm(np.diff(r.path, axis=0), axis=1) / np.diff(r.times)
        assert np.allclose(speeds, 1.0)  # it never hovers: each plan is flown at speed_mps
        assert len(r.replans) >= 2


def test_a_seed_reproduces_a_replanning_flight():
    ws = _hall()
    runs = [simulate(ws, START, GOAL, method="rrtconnect", params={"seed": s}, replan_every_s=1.0) for s in (5, 5, 6)]
    assert np.array_equal(runs[0].path, runs[1].path) and np.array_equal(runs[0].times, runs[1].times)
    assert runs[0].replans == runs[1].replans
    assert not (len(runs[0].path) == len(runs[2].path) and np.allclose(runs[0].path, runs[2].path))


def test_a_sweep_by_hand():
    """The box predicted from displacement (0, 0, 0) to (-5, 0, 0) sweeps x 1..7; a point at x 0.75 is 0.25 m
    from it, one at (4, 2, 0.5) 0.35 m; a segment across the lane at x 0.5 keeps 0.5 m, one along y = 1.25
    meets it; a motion is refused within the check's 1 cm of 0.3 m."""
    ws = _hall()
    from planner.dynamic import MovingObstacle

    ob = MovingObstacle(ws.dynamics.moving[0].shape, ((0.0, 0.0, 0.0, 0.0), (5.0, -5.0, 0.0, 0.0)))
    sw = Sweeps.of([ob], 0.3)
    assert np.allclose(sw.lo, [[1, 0.85, 0]]) and np.allclose(sw.hi, [[7, 1.65, 1]])
    assert sw.distance([[0.75, 1.25, 0.5], [4, 2, 0.5]]) == pytest.approx([0.25, 0.35])
    assert sw.state([4, 2, 0.5]) and not sw.state([0.75, 1.25, 0.5])
    assert sw.segment([0.5, 0.2, 0.5], [0.5, 3.8, 0.5]) and not sw.segment([0.5, 1.25, 0.5], [7.5, 1.25, 0.5])
    # one 2 cm piece along the lane 0.305 m away is refused (its bound 0.305 - 0.01 m), 0.315 m away kept
    assert not sw.segment([4, 1.955, 0.5], [4.02, 1.955, 0.5]) and sw.segment([4, 1.965, 0.5], [4.02, 1.965, 0.5])
    assert Sweeps.of([], 0.3).segment([0, 0, 0], [1, 1, 1])
