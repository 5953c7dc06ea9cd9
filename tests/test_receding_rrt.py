"""Issue 40's RRTConnect with replanning (planner.receding, planner.swept): OMPL's RRTConnect replans every
``replan_every_s`` around the predicted moving obstacles' sweeps over the horizon.  A box coming head-on down
the UAV's lane meets the path static RRTConnect flies; replanning RRTConnect, predicting it right, keeps the
radius, checked every millisecond by an independent numpy distance, and a seed reproduces its flight."""
import numpy as np
import pytest

from planner import plan
from planner.receding import simulate
from planner.swept import Sweeps
from planner.workshop import parse_workshop

pytest.importorskip("ompl")

START, GOAL, RADIUS = [0.75, 1.25, 0.5], [7.25, 1.25, 0.5], 0.1
BOX_MIN, BOX_MAX = np.array([6, 0.85, 0.0]), np.array([7, 1.65, 1.0])
ROWS = np.array([[0, 0, 0, 0], [8, -8, 0, 0]], float)  # 1 m/s in -x, out of the hall by t = 7 s
STOPS = np.array([[0, 0, 0, 0], [3, -3, 0, 0]], float)  # the same, but it stops at x 3..4 at t = 3 s


def _hall(rows=ROWS):
    """An 8 x 4 x 1 m hall of 0.5 m cells; the box fills the UAV's lane (y 0.85..1.65) to the ceiling."""
    return parse_workshop({"name": "hall", "bounds": {"min": [0, 0, 0], "max": [8, 4, 1]}, "resolution": 0.5,
                           "uav": {"radius": RADIUS}, "altitude": {"min": 0.15, "max": 0.85}, "time_step_s": 0.25,
                           "moving": [{"name": "box", "min": BOX_MIN.tolist(), "max": BOX_MAX.tolist(),
                                       "trajectory": rows.tolist()}]}, source="hall")


def _flown_distance(path, times, rows=ROWS):
    """The least distance from the timed path to the true box, every millisecond (numpy)."""
    t = np.arange(0.0, times[-1] + 1e-12, 1e-3)
    p = np.stack([np.interp(t, times, path[:, k]) for k in range(3)], axis=1)
    d = np.stack([np.interp(t, rows[:, 0], rows[:, k]) for k in (1, 2, 3)], axis=1)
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


def test_a_box_that_stops_unpredicted_is_counted_honestly():
    """The box stops at t = 3 s where constant-velocity prediction had it go on: whether a flight meets it is what
    an independent numpy distance every millisecond says."""
    ws = _hall(STOPS)
    for seed in range(6):
        r = simulate(ws, START, GOAL, method="rrtconnect", params={"seed": seed}, replan_every_s=1.0, horizon_s=5.0)
        least = _flown_distance(r.path, r.times, STOPS)
        assert (r.metrics["collisions"] == 1) == (least < RADIUS - 1e-6)
        assert r.metrics["min_dynamic_clearance_m"] == pytest.approx(least, abs=0.02)


def test_a_seed_reproduces_a_replanning_flight():
    ws = _hall()
    runs = [simulate(ws, START, GOAL, method="rrtconnect", params={"seed": s}, replan_every_s=1.0) for s in (5, 5, 6)]
    assert np.array_equal(runs[0].path, runs[1].path) and np.array_equal(runs[0].times, runs[1].times)
    assert runs[0].replans == runs[1].replans
    assert not (len(runs[0].path) == len(runs[2].path) and np.allclose(runs[0].path, runs[2].path))


def test_a_sweep_by_hand():
    """The box predicted from displacement (0, 0, 0) to (-5, 0, 0) over 5 s, seen from p0 = (0.5, 3, 0.5) at 1 m/s:
    a point x at distance r from p0 must keep clear of [lo + min(d(r), d1), hi + max(d(r), d1)], x 1..7 - min(r, 5):
    at (4, 3, 0.5), r = 3.5, the box spans x 1..3.5 (y 0.85..1.65), hypot(0.5, 1.35) m away; at (0.75, 1.25, 0.5),
    r = 1.77, it spans x 1..5.23, 0.25 m away; beyond 5 m only the last place x 1..2 counts."""
    ws = _hall()
    from planner.dynamic import MovingObstacle

    ob = MovingObstacle(ws.dynamics.moving[0].shape, ((0.0, 0.0, 0.0, 0.0), (5.0, -5.0, 0.0, 0.0)))
    sw = Sweeps.of([ob], 0.3, [0.5, 3, 0.5], 1.0)
    assert sw.rate == pytest.approx(2.0)
    lo, hi = sw.boxes([[4, 3, 0.5], [0.75, 1.25, 0.5], [6, 0.5, 0.5]])
    r = np.hypot(0.25, 1.75)
    assert np.allclose(lo[:, 0], [[1, 0.85, 0]] * 3) and np.allclose(hi[:, 0], [[3.5, 1.65, 1], [7 - r, 1.65, 1],
                                                                               [2, 1.65, 1]])
    assert sw.distance([[4, 3, 0.5], [0.75, 1.25, 0.5]]) == pytest.approx([np.hypot(0.5, 1.35), 0.25])
    assert sw.state([4, 3, 0.5]) and not sw.state([0.75, 1.25, 0.5])
    assert sw.segment([0.5, 3, 0.5], [7.5, 3, 0.5]) and not sw.segment([0.5, 3, 0.5], [1.5, 1.25, 0.5])
    # a 2 cm piece along the lane 0.305 m from it is refused (two pieces of 1 cm at rate 2: bound 0.305 - 0.01),
    # 0.315 m away kept
    assert not sw.segment([1.5, 1.955, 0.5], [1.52, 1.955, 0.5]) and sw.segment([1.5, 1.965, 0.5], [1.52, 1.965, 0.5])
    whole = Sweeps.of([MovingObstacle(ob.shape, ((0.0, 0.0, 0.0, 0.0), (2.0, -2.0, 0.0, 0.0), (3.0, -2.0, 1.0, 0.0)))],
                      0.3, [0.5, 3, 0.5], 1.0)  # three rows: the whole sweep at every time
    assert np.allclose(whole.boxes([[9, 9, 9]])[0][0], [[4, 0.85, 0]]) and whole.rate == 1.0
    assert Sweeps.of([], 0.3, [0, 0, 0], 1.0).segment([0, 0, 0], [1, 1, 1])


def test_the_sweep_holds_the_prediction_whenever_the_uav_can_be_there():
    """For random points x and times s >= |x - p0| / speed, the predicted box at d(s) is at least the sweep's
    distance g(x) away (numpy box distances), and g is (1 + w / speed)-Lipschitz on random pairs."""
    from planner.dynamic import MovingObstacle
    from planner.workshop import Box

    rng = np.random.default_rng(4)
    lo0, hi0 = np.array([2.0, 1.0, 0.0]), np.array([3.0, 2.0, 1.0])
    d1 = np.array([-3.0, 4.0, 0.5])
    ob = MovingObstacle(Box("b", tuple(lo0), tuple(hi0)), ((0.0, 0.0, 0.0, 0.0), (2.5, *d1)))
    p0 = np.array([0.0, 0.0, 0.5])
    sw = Sweeps.of([ob], 0.1, p0, 1.5)
    x = rng.uniform(-2, 8, (400, 3))
    g = sw.distance(x)
    for _ in range(20):
        s = np.linalg.norm(x - p0, axis=1) / 1.5 + rng.exponential(2.0, len(x))
        d = d1 * np.minimum(s / 2.5, 1.0)[:, None]
        gap = np.maximum(np.maximum(lo0 + d - x, x - hi0 - d), 0.0)
        assert np.all(np.sqrt((gap * gap).sum(axis=1)) >= g - 1e-12)
    y = x + rng.normal(0, 0.3, x.shape)
    assert np.all(np.abs(sw.distance(y) - g) <= sw.rate * np.linalg.norm(y - x, axis=1) + 1e-12)
    assert sw.rate == pytest.approx(1 + np.linalg.norm(d1) / 2.5 / 1.5)


def test_the_adapter_flies_replanning_rrtconnect_and_refuses_other_sampling_planners(tmp_path):
    import yaml

    from planner.adapter import evaluate, validate

    ws = tmp_path / "hall.yaml"
    ws.write_text(yaml.safe_dump({"name": "hall", "bounds": {"min": [0, 0, 0], "max": [8, 4, 1]}, "resolution": 0.5,
                                  "uav": {"radius": RADIUS}, "altitude": {"min": 0.15, "max": 0.85},
                                  "time_step_s": 0.25, "moving": [{"name": "box", "min": BOX_MIN.tolist(),
                                                                   "max": BOX_MAX.tolist(),
                                                                   "trajectory": ROWS.tolist()}]}))
    run = {"workshop": str(ws), "method": "rrtconnect", "start": START, "goal": GOAL, "replan_every_s": 1.0,
           "seed": 1}
    validate(run)
    out = evaluate(run)
    direct = simulate(_hall(), START, GOAL, method="rrtconnect", params={"seed": 1}, replan_every_s=1.0)
    assert out["success"] == 1.0 and out["collisions"] == 0.0
    assert out["arrival_s"] == direct.metrics["arrival_s"] and out["plans"] == len(direct.replans)
    with pytest.raises(ValueError, match="^replan_every_s: receding-horizon planning plans with astar, apfa, "
                                         "rrtconnect, not 'rrtstar'"):
        validate({**run, "method": "rrtstar"})
