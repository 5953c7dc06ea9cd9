import numpy as np

import planner
from tests.conftest import small_workshop

CUP = [  # a cup open towards -x; the goal lies behind its back wall
    {"name": "back", "min": [5, 2, 0], "max": [5.5, 8, 6]},
    {"name": "south", "min": [1.5, 2, 0], "max": [5.5, 2.5, 6]},
    {"name": "north", "min": [1.5, 7.5, 0], "max": [5.5, 8, 6]},
]


def test_apf_in_a_classic_trap_ends_with_local_minimum():
    ws = planner.parse_workshop(small_workshop(obstacles=CUP, start=[3.5, 5, 3], goal=[9, 5, 3]))
    r = planner.plan(ws, method="apf")
    assert r.status == "local_minimum"
    assert r.metrics["expanded_nodes"] <= planner.DEFAULTS["apf_max_iter"]
    # the planners that search globally get out
    assert planner.plan(ws, method="astar").ok
    assert planner.plan(ws, method="apfa").ok


def test_apf_reaches_the_goal_in_open_space_along_the_gradient():
    ws = planner.parse_workshop(small_workshop(obstacles=[], start=[1, 1, 2], goal=[8, 8, 2]))
    r = planner.plan(ws, method="apf", params={"step": 0.5})
    assert r.ok
    # no obstacles within rho0 of the path, floor and ceiling symmetric enough: a straight line
    assert r.metrics["length_m"] < np.linalg.norm(np.subtract(ws.goal, ws.start)) * 1.02
    np.testing.assert_allclose(r.path[-1], ws.goal)


def test_apf_is_deterministic_for_a_seed():
    # in the cup the descent stalls and the planner escapes in seeded random directions (planner/apf.py)
    ws = planner.parse_workshop(small_workshop(obstacles=CUP, start=[3.5, 5, 3], goal=[9, 5, 3]))
    a = planner.plan(ws, method="apf", params={"seed": 3})
    b = planner.plan(ws, method="apf", params={"seed": 3})
    np.testing.assert_array_equal(a.path, b.path)
    assert a.metrics["expanded_nodes"] == b.metrics["expanded_nodes"]
    c = planner.plan(ws, method="apf", params={"seed": 4})
    assert c.path.shape != a.path.shape or not np.array_equal(c.path, a.path)
    # the descent before the first escape uses no randomness: both seeds share it, then part
    n = min(len(a.path), len(c.path))
    same = np.all(a.path[:n] == c.path[:n], axis=1)
    first_diff = int(np.argmin(same)) if not same.all() else n
    assert 1 < first_diff < n
    # in open space no escape is needed, so the seed changes nothing
    open_ws = planner.parse_workshop(small_workshop(obstacles=[], start=[1, 1, 2], goal=[8, 8, 2]))
    np.testing.assert_array_equal(planner.plan(open_ws, method="apf", params={"seed": 3}).path,
                                  planner.plan(open_ws, method="apf", params={"seed": 4}).path)
