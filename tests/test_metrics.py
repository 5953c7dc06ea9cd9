import math

import numpy as np
import pytest

from planner import DEFAULTS, parse_workshop
from planner.metrics import compute_metrics, in_band, static_bound, turn_angles, wrap_deg
from tests.conftest import small_workshop


def _ws(obstacles, **kw):
    return parse_workshop(small_workshop(obstacles=obstacles, bounds={"min": [-30, -10, 0], "max": [30, 20, 12]},
                                         altitude={"min": 0.5, "max": 11}, **kw))


def test_length_yaw_pitch_turn_by_hand():
    path = np.array([[0, 0, 1], [3, 4, 1], [3, 8, 4]], float)
    ws = _ws([{"name": "wall", "min": [5, 0, 0], "max": [6, 10, 10]}], safety_distance=2.5)
    m = compute_metrics(path, ws, DEFAULTS, 0.5, 7)
    assert m["length_m"] == pytest.approx(10.0)
    assert m["total_yaw_change_deg"] == pytest.approx(90 - math.degrees(math.atan2(4, 3)))
    assert m["max_pitch_deg"] == pytest.approx(math.degrees(math.atan2(3, 4)))
    assert m["total_pitch_change_deg"] == pytest.approx(math.degrees(math.atan2(3, 4)))
    turn = math.degrees(math.acos(16 / 25))
    assert m["max_turn_deg"] == pytest.approx(turn)
    assert m["energy"] == pytest.approx(10 + math.radians(turn))
    # nearest approach to the wall's face x = 5 is from x = 3
    assert m["min_clearance_m"] == pytest.approx(2.0, abs=1e-9)
    assert m["risk_points"] == 2  # (3,4,1) and (3,8,4) are 2 m from the wall
    assert m["max_altitude_m"] == 4 and m["min_altitude_m"] == 1
    assert m["waypoints"] == 3 and m["expanded_nodes"] == 7 and m["runtime_s"] == 0.5
    assert m["violations"] == {"collision": 0, "altitude": 0, "device_clearance": 0, "pitch": 0, "turn": 0}


def test_yaw_wraps_across_180():
    a = math.radians(170)
    p1 = np.array([10 * math.cos(a), 10 * math.sin(a), 1])
    p2 = p1 + np.array([10 * math.cos(-a), 10 * math.sin(-a), 0])
    m = compute_metrics(np.array([[0, 0, 1], p1, p2]), _ws([]), DEFAULTS, 0, 0)
    assert m["total_yaw_change_deg"] == pytest.approx(20.0)
    assert wrap_deg(np.array([-180.0, 190.0, 540.0])).tolist() == [180.0, -170.0, 180.0]


def test_clearance_to_cylinder_and_violations():
    ws = _ws([{"name": "col", "center": [0, 5], "radius": 1.0, "z": [0, 12]},
              {"name": "machine", "min": [10, 0, 0], "max": [12, 2, 3], "clearance": 1.0}])
    # passes 0.15 m from the column surface, then over the machine at 3.5 m (< 3 + 1)
    path = np.array([[-5, 3.85, 2], [5, 3.85, 2], [11, 1, 3.5], [14, 1, 3.5]])
    m = compute_metrics(path, ws, DEFAULTS, 0, 0)
    assert m["min_clearance_m"] == pytest.approx(0.15, abs=1e-3)
    assert m["violations"]["collision"] == 1  # radius 0.2 > 0.15
    assert m["violations"]["device_clearance"] == 2  # the segments arriving at and leaving (11, 1, 3.5)


def test_turn_and_pitch_violations_counted():
    path = np.array([[0, 0, 1], [4, 0, 1], [0, 0.5, 1], [0, 0.5, 5]])
    m = compute_metrics(path, _ws([]), DEFAULTS, 0, 0)
    expected = [math.degrees(math.acos(-16 / (4 * math.sqrt(16.25)))), 90.0]
    np.testing.assert_allclose(turn_angles(path), expected)
    assert m["violations"]["turn"] == 1  # the reversal; exactly 90 deg is allowed
    assert m["violations"]["pitch"] == 1  # vertical climb
    assert m["max_pitch_deg"] == pytest.approx(90.0)


def test_the_certified_static_bound_by_hand():
    """A wall x 5..6, y 0..10, z 0..10: a segment along x = 4.5 (0.5 m from its face) has distance 0.5 at
    every point; one crossing towards it from (0, 5, 1) to (5.2, 5, 1) comes within 0 (it enters the wall)."""
    ws = _ws([{"name": "wall", "min": [5, 0, 0], "max": [6, 10, 10]}])
    along = np.array([[4.5, 1, 1], [4.5, 9, 1]], float)
    assert static_bound(along, ws, 0.5) == pytest.approx(0.5, abs=1e-6)
    assert 0.5 - 1e-6 <= static_bound(along, ws, 0.5) <= 0.5
    assert static_bound(along, ws, 0.6) <= 0.5  # asked for more than there is: the bound says less
    into = np.array([[0, 5, 1], [5.2, 5, 1]], float)
    assert static_bound(into, ws, 0.1) <= 0.0 + 1e-12
    # a path passing the wall's corner (5, 0) at 0.3 m between its waypoints, not at them: the line x + y = 5 -
    # 0.3 sqrt 2 is 0.3 m from the corner, farther from both faces (by hand)
    c = 5 - 0.3 * math.sqrt(2)
    corner = np.array([[4.0, c - 4.0, 1], [5.5, c - 5.5, 1]], float)
    assert 0.3 - 0.01 <= static_bound(corner, ws, 0.1) <= 0.3 + 1e-12  # 2 cm pieces: 1 cm of slack at most
    assert 0.3 - 1e-6 <= static_bound(corner, ws, 0.3) <= 0.3 + 1e-12  # refined where it matters
    assert static_bound(corner, ws, 0.31) < 0.31 - 1e-6  # it comes nearer than 0.31 m
    assert in_band(ws, along) and not in_band(ws, np.array([[4.5, 1, 0.2]]))  # under the band's 0.5
