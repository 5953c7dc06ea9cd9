"""Several UAVs (issue 40): prioritised planning and CBS over SIPP-A*.  Every plan keeps the separation between
the UAVs and the radius from the static pillars and the moving box at every millisecond (an independent numpy
computation); CBS's sum of arrival times is never above prioritised planning's on the same flights; the order is
a parameter; a plan that fails the exact check is refused."""
import functools

import numpy as np
import pytest

from planner import PlanInputError
from planner.multi import min_separation, plan_team
from planner.workshop import parse_workshop

RES, RADIUS = 0.5, 0.1


def _team_map(seed, n):
    """A 6 x 6 x 1.5 m hall of 0.5 m cells: four static pillars, a box moving to and fro across the middle;
    n flights from the west wall to the east wall, two of them swapping their lanes (their paths cross)."""
    rng = np.random.default_rng(seed)
    blocks = {(int(i), int(j)) for i, j in zip(rng.integers(3, 9, 4), rng.integers(1, 11, 4))}
    static = [{"name": f"s{k}", "min": [i * RES, j * RES, 0], "max": [(i + 1) * RES, (j + 1) * RES, 1.5]}
              for k, (i, j) in enumerate(sorted(blocks))]
    y0 = float(rng.uniform(0, 5.5))
    moving = [{"name": "m", "min": [2.5, y0, 0], "max": [3.0, y0 + 0.5, 1.5], "repeat": "pingpong",
               "trajectory": [[0, 0, 0, 0], [4, 0, 5.5 - 2 * y0 if y0 < 2.75 else -y0, 0]]}]
    ys = 3 * rng.choice(4, n, replace=False) + 1
    gs = ys.copy()
    swap = rng.choice(n, 2, replace=False)
    gs[swap] = gs[swap[::-1]]
    flights = [{"start": [0.25, float(y + 0.5) * RES, 0.75],
                "goal": [5.75, float(g + 0.5) * RES, 0.75 + 0.5 * (k % 3 - 1)]} for k, (y, g) in enumerate(zip(ys, gs))]
    return {"name": f"team-{seed}", "bounds": {"min": [0, 0, 0], "max": [6, 6, 1.5]}, "resolution": RES,
            "uav": {"radius": RADIUS}, "altitude": {"min": 0.15, "max": 1.35}, "obstacles": static,
            "moving": moving, "time_step_s": 0.5, "flights": flights}


def _box_distance(p, lo, hi):
    d = np.maximum(np.maximum(lo - p, p - hi), 0.0)
    return np.sqrt((d * d).sum(axis=-1))


def _check_every_millisecond(data, result, separation):
    """The least distance between two UAVs and from a UAV to the moving box, every millisecond until the last
    arrival (a UAV that has arrived hovers at its goal); returns the least separation."""
    plans = [p for p in result.plans if p.ok]
    end = max(p.times[-1] for p in plans)
    t = np.arange(0.0, end + 1e-12, 1e-3)
    pos = [np.stack([np.interp(t, p.times, p.path[:, k]) for k in range(3)], axis=1) for p in plans]
    m = data["moving"][0]
    rows = np.array(m["trajectory"], float)
    span = rows[-1, 0] - rows[0, 0]
    u = span - np.abs(np.mod(t - rows[0, 0], 2 * span) - span)  # pingpong, by hand
    disp = np.stack([np.interp(rows[0, 0] + u, rows[:, 0], rows[:, k]) for k in (1, 2, 3)], axis=1)
    least = np.inf
    for a, p in enumerate(pos):
        for ob in data["obstacles"]:  # the static pillars, and the altitude band
            assert _box_distance(p, np.array(ob["min"]), np.array(ob["max"])).min() >= RADIUS - 1e-9
        assert data["altitude"]["min"] - 1e-9 <= p[:, 2].min() and p[:, 2].max() <= data["altitude"]["max"] + 1e-9
        flying = t <= plans[a].times[-1]
        assert _box_distance(p[flying] - disp[flying], np.array(m["min"]), np.array(m["max"])).min() >= RADIUS - 1e-9
        for q in pos[a + 1:]:
            least = min(least, float(np.linalg.norm(p - q, axis=1).min()))
    assert least >= separation - 1e-9
    return least


#: seeded instances (seed, UAVs) on which CBS ends within its default budget
CASES = [(1, 2), (3, 2), (4, 2), (7, 2), (1, 3), (3, 3), (7, 3), (11, 4)]


@functools.lru_cache(maxsize=None)
def _solved(seed, n):
    """The instance's map, prioritised and CBS plans, and the sum of its UAVs' arrivals each alone."""
    data = _team_map(seed, n)
    ws = parse_workshop(data, source=f"team-{seed}")
    alone = sum(plan_team(parse_workshop({**data, "flights": [f]}, source="a")).metrics["sum_of_arrivals_s"]
                for f in data["flights"])
    return data, plan_team(ws, mode="prioritised"), plan_team(ws, mode="cbs"), alone


@pytest.mark.parametrize("seed,n", CASES)
def test_prioritised_and_cbs_keep_the_separation_and_cbs_costs_no_more(seed, n):
    data, pp, cbs, _ = _solved(seed, n)
    assert pp.ok and cbs.ok, (pp.summary(), cbs.summary())
    for result in (pp, cbs):
        least = _check_every_millisecond(data, result, 2 * RADIUS)
        assert result.metrics["min_separation_m"] == pytest.approx(least, abs=1e-3)
        arrivals = [p.times[-1] for p in result.plans]
        assert result.metrics["sum_of_arrivals_s"] == pytest.approx(sum(arrivals))
        assert result.metrics["makespan_s"] == pytest.approx(max(arrivals)) and result.metrics["failures"] == 0
        for f, p in zip(data["flights"], result.plans):
            assert np.allclose(p.path[0], f["start"]) and np.allclose(p.path[-1], f["goal"])
    assert cbs.metrics["sum_of_arrivals_s"] <= pp.metrics["sum_of_arrivals_s"] + 1e-9


def test_the_teams_interact_and_cbs_is_sometimes_cheaper():
    """Not vacuous: on these instances the UAVs delay or divert each other (a team's sum of arrivals is above its
    UAVs' alone), and CBS beats prioritised planning on some."""
    delayed = cheaper = 0
    for seed, n in CASES:
        _, pp, cbs, alone = _solved(seed, n)
        delayed += pp.metrics["sum_of_arrivals_s"] > alone + 1e-9
        cheaper += cbs.metrics["sum_of_arrivals_s"] < pp.metrics["sum_of_arrivals_s"] - 1e-9
    assert delayed >= 4 and cheaper >= 3, (delayed, cheaper)


def test_the_order_is_a_parameter():
    data = _team_map(3, 2)
    ws = parse_workshop(data, source="t")
    first, second = plan_team(ws, order=[0, 1]), plan_team(ws, order="1,0")
    assert first.order == (0, 1) and second.order == (1, 0)
    # whoever plans first flies as it would alone
    alone = [plan_team(parse_workshop({**data, "flights": [f]}, source="a")).plans[0] for f in data["flights"]]
    assert first.plans[0].times[-1] == pytest.approx(alone[0].times[-1])
    assert second.plans[1].times[-1] == pytest.approx(alone[1].times[-1])
    with pytest.raises(PlanInputError, match="order"):
        plan_team(ws, order=[0, 0])


def test_min_separation_is_exact_between_waypoints():
    """Two UAVs crossing: A from (0, 0, 0) to (2, 0, 0), B from (1, -1, 0.3) to (1, 1, 0.3), both over 0..2 s:
    at t = 1 both are at x = 1, y = 0, 0.3 m apart in z; by hand the least distance is 0.3 m."""
    from planner.multi import FlightPlan
    a = FlightPlan("a", "ok", np.array([[0, 0, 0], [2, 0, 0.0]]), np.array([0.0, 2.0]))
    b = FlightPlan("b", "ok", np.array([[1, -1, 0.3], [1, 1, 0.3]]), np.array([0.0, 2.0]))
    assert min_separation([a, b]) == pytest.approx(0.3, abs=1e-12)


def test_goals_nearer_than_the_separation_cannot_both_be_kept():
    data = _team_map(1, 2)
    data["flights"][1]["goal"] = [data["flights"][0]["goal"][0], data["flights"][0]["goal"][1] + 0.5,
                                  data["flights"][0]["goal"][2]]
    cbs = plan_team(parse_workshop(data, source="t"), mode="cbs")
    assert not cbs.ok and "goals lie nearer than the separation" in cbs.plans[0].reason
    pp = plan_team(parse_workshop(data, source="t"))
    assert pp.metrics["failures"] == 1 and pp.plans[0].ok  # the second cannot end beside the first


def test_a_plan_that_fails_the_exact_check_is_refused():
    """The team's plans are checked against the geometry itself: constructed plans through a pillar, into the
    moving box's way, or 0.3 m from another UAV (under the 0.5 m separation asked) become no_path."""
    from planner.flights import FlightPlan
    from planner.multi import _Setup, _verified

    data = _team_map(1, 2)
    data["obstacles"] = [{"name": "pillar", "min": [2.0, 0.0, 0.0], "max": [2.5, 1.0, 1.5]}]
    data["moving"] = [{"name": "m", "min": [4.0, 5.0, 0.0], "max": [4.5, 5.5, 1.5], "trajectory": [[0, 0, 0, 0]]}]
    ws = parse_workshop(data, source="t")
    setup = _Setup(ws, ws.flights, None)
    setup.sep = 0.5

    def flight(name, a, b, t1=4.0):
        return FlightPlan(name, "ok", np.array([a, b], float), np.array([0.0, t1]))

    clear = flight("clear", [0.25, 3.25, 0.75], [5.75, 3.25, 0.75])
    through = flight("through", [0.25, 0.75, 0.75], [5.75, 0.75, 0.75])  # y 0.75: inside the pillar's 0..1
    into = flight("into", [3.25, 5.25, 0.75], [5.75, 5.25, 0.75])  # meets the (still) moving box at x 4..4.5
    beside = flight("beside", [0.25, 3.55, 0.75], [5.75, 3.55, 0.75])  # 0.3 m from "clear" all the way
    out = _verified(setup, (clear, through, into, beside))
    assert [p.status for p in out] == ["ok", "no_path", "no_path", "no_path"]
    assert "static" in out[1].reason and "moving" in out[2].reason and "from clear" in out[3].reason
    apart = flight("apart", [0.25, 3.85, 0.75], [5.75, 3.85, 0.75])  # 0.6 m: kept
    assert [p.status for p in _verified(setup, (clear, apart))] == ["ok", "ok"]


def test_the_team_figure_draws_time_as_colour():
    """The plan figure of timed paths: each flight's waypoints as dots coloured by their times, on one scale
    from 0 to the last arrival, with a colour bar; without times, no dots (the static figure as before)."""
    import matplotlib.pyplot as plt

    from planner.figures import paths_figure

    data, pp, _, _ = _solved(1, 2)
    ws = parse_workshop(data, source="t")
    paths = {p.name: p.path for p in pp.plans}
    fig = paths_figure(ws, paths, "t", {p.name: p.times for p in pp.plans})
    dots = [c for c in fig.axes[0].collections if c.get_array() is not None]
    assert len(dots) == 2
    for c, p in zip(dots, pp.plans):
        assert np.array_equal(np.asarray(c.get_array()), p.times)
        assert c.norm.vmin == 0.0 and c.norm.vmax == max(q.times[-1] for q in pp.plans)
    assert fig.axes[-1].get_ylabel() == "time (s)"
    plt.close(fig)
    fig = paths_figure(ws, paths, "t")
    assert not [c for c in fig.axes[0].collections if c.get_array() is not None] and len(fig.axes) == 1
    plt.close(fig)
