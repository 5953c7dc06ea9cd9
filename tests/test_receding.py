"""Receding-horizon planning (issue 40): the planner sees the moving obstacles' current positions and velocities
only and predicts them at constant velocity; the simulation flies the true trajectories.  A forklift that turns
into the UAV's lane gives the collision constant-velocity prediction cannot avoid when the UAV replans seldom,
and replanning more often avoids it (checked every millisecond by an independent numpy distance)."""
import numpy as np
import pytest

from planner import PlanInputError, plan
from planner.receding import predicted, simulate
from planner.workshop import parse_workshop

START, GOAL, RADIUS = [0.75, 1.25, 0.5], [7.25, 1.25, 0.5], 0.1
FORK_MIN, FORK_MAX = np.array([6, 2.6, 0.0]), np.array([7, 3.4, 1.0])


def _hall(turn=True):
    """An 8 x 4 x 1 m hall of 0.5 m cells; the UAV flies along y = 1.25 from x 0.75 to 7.25 at 1 m/s.  A forklift
    (x 6..7, y 2.6..3.4, the hall's height) comes down the next lane at 1 m/s in -x; with ``turn``, at t = 2 s
    (at x 4..5) it turns into the UAV's lane and crosses the hall in -y at 1 m/s, out of it by t = 5.4 s."""
    rows = [[0, 0, 0, 0], [2, -2, 0, 0]] + ([[5.4, -2, -3.4, 0]] if turn else [[8, -8, 0, 0]])
    return parse_workshop({"name": "hall", "bounds": {"min": [0, 0, 0], "max": [8, 4, 1]}, "resolution": 0.5,
                           "uav": {"radius": RADIUS}, "altitude": {"min": 0.15, "max": 0.85}, "time_step_s": 0.25,
                           "moving": [{"name": "forklift", "min": FORK_MIN.tolist(), "max": FORK_MAX.tolist(),
                                       "trajectory": rows}]}, source="hall"), np.array(rows, float)


def _flown_distance(result, rows):
    """The least distance from the flown path to the true forklift, every millisecond (numpy)."""
    t = np.arange(0.0, result.times[-1] + 1e-12, 1e-3)
    p = np.stack([np.interp(t, result.times, result.path[:, k]) for k in range(3)], axis=1)
    d = np.stack([np.interp(t, rows[:, 0], rows[:, k]) for k in (1, 2, 3)], axis=1)
    gap = np.maximum(np.maximum(FORK_MIN - (p - d), (p - d) - FORK_MAX), 0.0)
    return float(np.sqrt((gap * gap).sum(axis=1)).min())


@pytest.mark.parametrize("method", ["astar", "apfa"])
def test_a_turning_forklift_hits_a_uav_that_replans_seldom_and_misses_one_that_replans_often(method):
    ws, rows = _hall(turn=True)
    once = simulate(ws, START, GOAL, method=method, replan_every_s=20.0)  # planned at t = 0 only
    slow = simulate(ws, START, GOAL, method=method, replan_every_s=1.0)
    fast = simulate(ws, START, GOAL, method=method, replan_every_s=0.5)
    assert once.ok and slow.ok and fast.ok
    # the prediction at t = 0 has the forklift stay in its lane: planned once, the UAV meets it
    assert _flown_distance(once, rows) < RADIUS and once.metrics["collisions"] == 1
    # replanning every second, the replannings at 3 and 4 s see the turned forklift on the UAV and find no path:
    # the UAV hovers (planner.receding.fall_back) and passes it closer than the near miss's 0.5 m
    assert [how for _, how in slow.fallbacks] == ["hovered", "hovered"] and slow.metrics["wait_s"] > 0
    assert RADIUS <= _flown_distance(slow, rows) < RADIUS + 0.5
    assert slow.metrics["collisions"] == 0 and slow.metrics["near_misses"] == 1
    assert _flown_distance(fast, rows) >= RADIUS and fast.metrics["collisions"] == 0
    assert fast.metrics["min_dynamic_clearance_m"] == pytest.approx(_flown_distance(fast, rows), abs=0.02)
    assert fast.metrics["arrival_s"] > once.metrics["arrival_s"]  # it waited or went round
    assert len(fast.replans) > len(slow.replans) > len(once.replans) == 1
    assert np.allclose(fast.path[0], START) and np.allclose(fast.path[-1], GOAL)
    assert np.all(np.diff(fast.times) >= 0)


def test_a_forklift_that_keeps_its_course_is_predicted_right():
    """Constant velocity is the truth here: the UAV flies past at the earliest arrival SIPP-A* finds knowing the
    trajectory, whatever the period; the forklift keeps 1.35 m (lane y 2.6 against the UAV's 1.25), a near miss
    only for a margin over 1.25 m."""
    ws, _ = _hall(turn=False)
    known = plan(ws, start=START, goal=GOAL, method="astar")
    for period in (0.5, 3.0):
        r = simulate(ws, START, GOAL, method="astar", replan_every_s=period)
        assert r.ok and r.metrics["arrival_s"] == pytest.approx(known.metrics["arrival_s"])
        assert r.metrics["collisions"] == 0 and r.metrics["min_dynamic_clearance_m"] == pytest.approx(1.35)
    assert simulate(ws, START, GOAL, replan_every_s=3.0, near_miss_m=1.3).metrics["near_misses"] == 1
    assert simulate(ws, START, GOAL, replan_every_s=3.0, near_miss_m=1.2).metrics["near_misses"] == 0


def test_the_prediction_by_hand():
    """At t = 3 s the turning forklift is at displacement (-2, -1, 0), moving (0, -1, 0) m/s; predicted over 5 s
    from a plan starting at 3.5 s: (-2, -1.5, 0) then, 5 s on, (-2, -6.5, 0)."""
    ws, _ = _hall(turn=True)
    p = predicted(ws.dynamics.moving[0], 3.0, 5.0, 3.5)
    assert np.allclose(np.array(p.trajectory), [[0, -2, -1.5, 0], [5, -2, -6.5, 0]], atol=1e-6)
    assert p.repeat == "once"
    at0 = predicted(ws.dynamics.moving[0], 0.0, 2.0)  # at t = 0, the motion it starts with
    assert np.allclose(np.array(at0.trajectory), [[0, 0, 0, 0], [2, -2, 0, 0]], atol=1e-6)


def test_bad_receding_inputs():
    ws, _ = _hall()
    with pytest.raises(PlanInputError, match="replan_every_s"):
        simulate(ws, START, GOAL, replan_every_s=0)
    with pytest.raises(PlanInputError, match="plans with astar, apfa or rrtconnect"):
        simulate(ws, START, GOAL, method="apf")
    static = parse_workshop({"bounds": {"min": [0, 0, 0], "max": [8, 4, 1]}, "resolution": 0.5,
                             "uav": {"radius": RADIUS}, "altitude": {"min": 0.15, "max": 0.85}}, source="s")
    with pytest.raises(PlanInputError, match="needs moving obstacles"):
        simulate(static, START, GOAL)


def test_the_simulation_counts_a_flown_path_through_the_static_geometry():
    """A constructed flown path (not a plan) through a static crate at x 3..3.5 counts one collision, the same
    path at y 0.25 beside it (0.35 m from the crate's face y 0.6) none; the forklift is never near either."""
    from planner.receding import _result

    data = {"name": "hall", "bounds": {"min": [0, 0, 0], "max": [8, 4, 1]}, "resolution": 0.5,
            "uav": {"radius": RADIUS}, "altitude": {"min": 0.15, "max": 0.85}, "time_step_s": 0.25,
            "obstacles": [{"name": "crate", "min": [3, 0.6, 0], "max": [3.5, 1.9, 1]}],
            "moving": [{"name": "forklift", "min": FORK_MIN.tolist(), "max": FORK_MAX.tolist(),
                        "trajectory": [[0, 0, 0, 0]]}]}
    ws = parse_workshop(data, source="hall")
    times = np.array([0.0, 6.5])
    through = _result("ok", "astar", np.array([START, GOAL], float), times, [0.0], ws, 1.0, 0.5)
    beside = _result("ok", "astar", np.array([[0.75, 0.25, 0.5], [7.25, 0.25, 0.5]]), times, [0.0], ws, 1.0, 0.5)
    assert through.metrics["collisions"] == 1 and beside.metrics["collisions"] == 0


def test_the_warehouse_traffic_campaign_s_flights_are_valid_and_its_held_out_traffic_unseen():
    """experiments/warehouse_dynamic.yaml (issue 40) loads; every training and held-out flight passes the
    adapter's checks at the design centre; the held-out traffic speeds are none of the training ones; and
    its comparison names the four arms."""
    import yaml

    from planner.adapter import validate
    from rsm_tune.campaign import load_campaign
    from tests.conftest import EXPERIMENTS

    campaign = load_campaign(EXPERIMENTS / "warehouse_dynamic.yaml")
    assert {f.name for f in campaign.factors} >= {"speed_mps", "replan_every_s", "k_att", "rho0"}
    spec = yaml.safe_load((EXPERIMENTS / "warehouse_dynamic.yaml").read_text())
    centre = {f["name"]: (f["low"] + f["high"]) / 2 for f in spec["factors"]}
    fixed = {**spec["fixed"], "workshop": str(EXPERIMENTS / spec["fixed"]["workshop"])}
    held = spec["validation"]["scenarios"]
    for s in spec["scenarios"] + held:
        validate({**fixed, **centre, **{k: v for k, v in s.items() if k != "name"}})
    assert not {s["moving_speed"] for s in held} & {s["moving_speed"] for s in spec["scenarios"]}
    compare = yaml.safe_load((EXPERIMENTS / "warehouse_dynamic_compare.yaml").read_text())
    assert [a["name"] for a in compare["arms"]] == ["APFA* static", "SIPP-APFA*", "APFA* receding", "A* receding",
                                                       "RRTConnect", "RRTConnect receding"]


@pytest.mark.parametrize("method", ["astar", "apfa"])
def test_replanning_keeps_no_prediction_s_arrays_with_the_grid(method):
    """A campaign flies hundreds of receding-horizon flights in one worker on one cached grid: each replan's safe
    intervals and search arrays must not stay in the grid's cache (they did, 200-400 MB a warehouse flight)."""
    from planner import grid

    ws, _ = _hall(turn=True)
    simulate(ws, START, GOAL, method=method, replan_every_s=0.5)
    kept = set(grid(ws)._cache)
    again = simulate(ws, START, GOAL, method=method, replan_every_s=0.25)
    assert len(again.replans) > 10 and set(grid(ws)._cache) == kept
