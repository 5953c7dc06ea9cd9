"""Receding-horizon RRTConnect when a replanning finds no path (planner.receding.fall_back): it keeps the plan it
flies while the prediction says that plan stays clear, else hovers where it is and retries at the next
replanning.  A sliding door closes a hall's only corridor from 0.7 s to 4 s: the UAV hovers from 1 s to 5 s and
arrives after the door has opened; a box chasing it from behind makes the replannings fail while the plan it
flies stays ahead, so it flies on.  Every flight is checked every millisecond by numpy distances written here."""
import importlib.util

import numpy as np
import pytest

import planner.receding as receding
from planner.dynamic import Dynamics, MovingObstacle
from planner.receding import fall_back, simulate
from planner.workshop import Box, parse_workshop

START, GOAL, RADIUS = np.array([0.75, 2.0, 0.5]), np.array([9.25, 2.0, 0.5]), 0.1
#: a wall across the 10 x 4 x 1 m hall at x 4.5..5.5, with one gap (the corridor) at y 1.5..2.5
WALLS = [(np.array([4.5, 0.0, 0.0]), np.array([5.5, 1.5, 1.0])), (np.array([4.5, 2.5, 0.0]), np.array([5.5, 4.0, 1.0]))]
#: the door, in the north wall at first: at rest until 0.2 s, slides 1 m south into the gap by 0.7 s, stays there
#: until 4 s, back in the wall by 4.5 s
DOOR_MIN, DOOR_MAX = np.array([4.5, 2.5, 0.0]), np.array([5.5, 3.5, 1.0])
DOOR = np.array([[0, 0, 0, 0], [0.2, 0, 0, 0], [0.7, 0, -1, 0], [4.0, 0, -1, 0], [4.5, 0, 0, 0]], float)
#: the chaser, behind the start: at rest until 0.5 s, then east at 0.5 m/s (the UAV flies at 1 m/s)
CHASER_MIN, CHASER_MAX = np.array([0.0, 1.6, 0.0]), np.array([0.3, 2.4, 1.0])
CHASER = np.array([[0, 0, 0, 0], [0.5, 0, 0, 0], [20.5, 10, 0, 0]], float)


def _hall(walls, lo, hi, rows):
    return parse_workshop({"name": "hall", "bounds": {"min": [0, 0, 0], "max": [10, 4, 1]}, "resolution": 0.25,
                           "uav": {"radius": RADIUS}, "altitude": {"min": 0.15, "max": 0.85}, "time_step_s": 0.25,
                           "obstacles": [{"name": f"wall-{k}", "min": a.tolist(), "max": b.tolist()}
                                         for k, (a, b) in enumerate(walls)],
                           "moving": [{"name": "mover", "min": lo.tolist(), "max": hi.tolist(),
                                       "trajectory": rows.tolist()}]}, source="hall")


def _box_distance(p, lo, hi):
    gap = np.maximum(np.maximum(lo - p, p - hi), 0.0)
    return np.sqrt((gap * gap).sum(axis=1))


def _every_ms(r):
    """The flown positions every millisecond (numpy interpolation of the timed path) and their times."""
    t = np.arange(0.0, r.times[-1] + 1e-12, 1e-3)
    return t, np.stack([np.interp(t, r.times, r.path[:, k]) for k in range(3)], axis=1)


def _clearances(r, lo, hi, rows, walls):
    """The least distance every millisecond to the moving box, and to the walls and the hall's faces."""
    t, p = _every_ms(r)
    d = np.stack([np.interp(t, rows[:, 0], rows[:, k]) for k in (1, 2, 3)], axis=1)
    moving = _box_distance(p - d, lo, hi).min()
    static = min([_box_distance(p, a, b).min() for a, b in walls]
                 + [p[:, 0].min(), (10 - p[:, 0]).min(), p[:, 1].min(), (4 - p[:, 1]).min()])
    return float(moving), float(static)


needs_ompl = pytest.mark.skipif(importlib.util.find_spec("ompl") is None, reason="needs the ompl extra")


@needs_ompl
@pytest.mark.parametrize("seed", [0, 1, 2, 3])
def test_rrtconnect_hovers_while_the_door_closes_the_corridor_and_arrives_after_it_opens(seed):
    """By hand: at t = 0 the door is open and still, and the straight line is clear: the UAV flies it at 1 m/s,
    at (1.75, 2, 0.5) at 1 s.  At 1, 2, 3 and 4 s the door stands still in the gap (predicted to stay): no path,
    and the line's rest runs into the door, so the UAV hovers there until 5 s (wait 4 s).  At 5 s the door has
    been open for 0.5 s: the line again, 7.5 m, arrival 12.5 s.  The door keeps 4.5 - 1.75 m from the hover and
    2.5 - 2 m from the UAV passing the gap (the door back in the wall)."""
    ws = _hall(WALLS, DOOR_MIN, DOOR_MAX, DOOR)
    r = simulate(ws, START, GOAL, method="rrtconnect", params={"seed": seed}, replan_every_s=1.0, horizon_s=5.0)
    assert r.ok and r.fallbacks == tuple((float(t), "hovered") for t in (1, 2, 3, 4))
    assert r.replans[:2] == (0.0, 5.0)
    assert r.metrics["wait_s"] == pytest.approx(4.0, abs=1e-9)
    assert r.metrics["arrival_s"] == pytest.approx(5.0 + 7.5, abs=1e-9)
    t, p = _every_ms(r)
    hover = (t >= 1.0) & (t <= 5.0)
    assert np.allclose(p[hover], [1.75, 2.0, 0.5], atol=1e-9)
    assert np.allclose(p[t <= 1.0], START + np.outer(t[t <= 1.0], [1.0, 0.0, 0.0]), atol=1e-9)
    moving, static = _clearances(r, DOOR_MIN, DOOR_MAX, DOOR, WALLS)
    assert moving == pytest.approx(2.5 - 2.0, abs=1e-6) and r.metrics["collisions"] == 0
    door = np.stack([np.interp(t, DOOR[:, 0], DOOR[:, k]) for k in (1, 2, 3)], axis=1)
    assert _box_distance(p[hover] - door[hover], DOOR_MIN, DOOR_MAX).min() == pytest.approx(4.5 - 1.75, abs=1e-6)
    assert r.metrics["min_dynamic_clearance_m"] == pytest.approx(moving, abs=0.02)
    assert static >= RADIUS and np.all((r.path[:, 2] >= 0.15) & (r.path[:, 2] <= 0.85))
    assert np.allclose(r.path[-1], GOAL) and np.all(np.diff(r.times) >= 0)
    assert r.to_dict()["fallbacks"] == [[float(t), "hovered"] for t in (1, 2, 3, 4)]
    assert "4 replannings found no path: hovered 4 (waiting 4.00 s)" in r.summary()


@needs_ompl
def test_without_the_fallback_rrtconnect_flies_on_into_the_door(monkeypatch):
    """What the fallback changes: keeping the plan whatever the prediction says, the UAV meets the door."""
    monkeypatch.setattr(receding, "HOVER_FALLBACK", ())
    ws = _hall(WALLS, DOOR_MIN, DOOR_MAX, DOOR)
    r = simulate(ws, START, GOAL, method="rrtconnect", params={"seed": 0}, replan_every_s=1.0, horizon_s=5.0)
    assert r.metrics["wait_s"] == 0.0 and r.fallbacks == ()
    assert _clearances(r, DOOR_MIN, DOOR_MAX, DOOR, WALLS)[0] < RADIUS and r.metrics["collisions"] == 1


@needs_ompl
@pytest.mark.parametrize("seed", [0, 1])
def test_rrtconnect_flies_on_when_the_plan_stays_clear_of_what_blocks_the_replanning(seed):
    """By hand: at the k-th second the UAV is at x = 0.75 + k on the straight line; the chaser's front is at
    0.05 + 0.5 k and predicted at 2.55 + 0.5 k by the 5 s horizon, so its sweep holds the UAV (within 0.1 m of
    0.75 + k) for k = 1, 2, 3: no path.  The plan flown pulls away at 1 m/s against 0.5: kept.  At 4 s the sweep
    ends 0.2 m behind the UAV: a plan.  No hover: arrival 8.5 s; the least distance 0.75 - 0.3 m, at the start."""
    ws = _hall([], CHASER_MIN, CHASER_MAX, CHASER)
    r = simulate(ws, START, GOAL, method="rrtconnect", params={"seed": seed}, replan_every_s=1.0, horizon_s=5.0)
    assert r.ok and r.fallbacks == tuple((float(t), "kept") for t in (1, 2, 3)) and r.replans[:2] == (0.0, 4.0)
    assert r.metrics["wait_s"] == 0.0 and r.metrics["arrival_s"] == pytest.approx(8.5, abs=1e-9)
    moving, static = _clearances(r, CHASER_MIN, CHASER_MAX, CHASER, [])
    assert moving == pytest.approx(0.45, abs=1e-6) and r.metrics["collisions"] == 0 and static >= RADIUS


@pytest.mark.parametrize("method", ["apfa", "astar"])
def test_receding_sipp_planners_hover_at_the_door_too(method):
    """SIPP-APFA* and SIPP-A* plan their own waits, but a replanning that finds no path (the door predicted
    closed on the corridor) falls back as RRTConnect's does: without it both flew into the door."""
    ws = _hall(WALLS, DOOR_MIN, DOOR_MAX, DOOR)
    r = simulate(ws, START, GOAL, method=method, replan_every_s=1.0, horizon_s=5.0)
    assert r.ok and any(how == "hovered" for _, how in r.fallbacks) and r.metrics["collisions"] == 0
    assert r.metrics["wait_s"] > 0 and _clearances(r, DOOR_MIN, DOOR_MAX, DOOR, WALLS)[0] >= RADIUS


def _lane_plan():
    """A plan along y = 2 from x = 0 at 1 m/s (10 s), replanned at t0 = 1 s, the next replanning at 2 s."""
    return np.array([[0.0, 2.0, 0.5], [10.0, 2.0, 0.5]]), np.array([0.0, 10.0])


def _seen(*obstacles):
    """A prediction of boxes (lo, hi, rows: times from the replanning's start, 1 s)."""
    return Dynamics(tuple(MovingObstacle(Box(f"b{k}", tuple(lo), tuple(hi)), tuple(map(tuple, rows)), "once")
                          for k, (lo, hi, rows) in enumerate(obstacles)), 1.0, 0.1, 0.0)


STILL = [[0, 0, 0, 0], [5, 0, 0, 0]]
ACROSS = ([6, 0, 0], [7, 4, 1], STILL)  # across the lane 5 m ahead of the UAV, still


def test_fall_back_keeps_a_plan_the_prediction_leaves_clear():
    plan = _lane_plan()
    out, how = fall_back(plan, 1.0, 2.0, _seen(([0, 3, 0], [10, 4, 1], STILL)), RADIUS)  # 1 m beside the lane
    assert how == "kept" and out is plan


def test_fall_back_hovers_where_the_uav_is_when_the_plan_runs_into_the_prediction():
    out, how = fall_back(_lane_plan(), 1.0, 2.0, _seen(ACROSS), RADIUS)
    assert how == "hovered"
    assert np.allclose(out[0], [[0, 2, 0.5], [1, 2, 0.5], [1, 2, 0.5], [10, 2, 0.5]])
    assert np.allclose(out[1], [0, 1, 2, 11])  # the hover's second, then the rest of the plan a second later


def test_fall_back_flies_on_when_the_prediction_comes_onto_the_hover_too():
    """Besides the box across the lane, one chasing from behind at 1 m/s, its front 1 m behind the UAV (at x = 0 at
    t0): by the next replanning it reaches the hovering UAV (x 1), while the plan flown keeps 1 m ahead of it."""
    chaser = ([-0.5, 1.6, 0], [0, 2.4, 1], [[0, 0, 0, 0], [5, 5, 0, 0]])
    plan = _lane_plan()
    out, how = fall_back(plan, 1.0, 2.0, _seen(ACROSS, chaser), RADIUS)
    assert how == "flew on" and out is plan
