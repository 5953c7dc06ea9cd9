import math

import numpy as np

from planner.constraints import raise_pitch


def test_raise_lower_point_to_the_limit():
    path = np.array([[0, 0, 1], [4, 0, 1], [5, 0, 3], [8, 0, 3]], float)
    out, n = raise_pitch(path, 45.0, lambda a, b: True)
    assert n == 1
    np.testing.assert_allclose(out, [[0, 0, 1], [4, 0, 2], [5, 0, 3], [8, 0, 3]])
    # the code's segments: the raised one climbs at exactly the limit, the one before it at atan(1 / 4)
    d = np.diff(out, axis=0)
    pitch = np.degrees(np.arctan2(d[:, 2], np.hypot(d[:, 0], d[:, 1])))
    np.testing.assert_allclose(pitch, [math.degrees(math.atan(1 / 4)), 45.0, 0.0], atol=1e-9)
    assert pitch.max() <= 45.0 + 1e-9


def test_vertical_climb_becomes_a_ramp():
    path = np.array([[0, 0, 1], [4, 0, 1], [4, 0, 3], [8, 0, 3]], float)
    out, _ = raise_pitch(path, 45.0, lambda a, b: True)
    np.testing.assert_allclose(out, [[0, 0, 1], [4, 0, 3], [8, 0, 3]])


def test_descent_raises_the_point_after():
    path = np.array([[0, 0, 3], [1, 0, 3], [1.5, 0, 1], [6, 0, 1], [8, 0, 1]], float)
    out, _ = raise_pitch(path, 30.0, lambda a, b: True)
    t = math.tan(math.radians(30))
    # (1.5, 0) is raised to 3 - 0.5 t; the next segment then descends at atan(1.71 / 4.5) < 30 deg
    np.testing.assert_allclose(out[2], [1.5, 0, 3 - 0.5 * t])
    np.testing.assert_allclose(out[3], [6, 0, 1])
    assert math.degrees(math.atan2(out[2, 2] - 1, 4.5)) < 30


def test_blocked_raise_is_not_made_and_end_points_stay():
    path = np.array([[0, 0, 1], [1, 0, 1], [1.2, 0, 3], [3, 0, 3]], float)
    out, n = raise_pitch(path, 45.0, lambda a, b: False)
    assert n == 0
    np.testing.assert_allclose(out, path)
    steep_start = np.array([[0, 0, 1], [0.1, 0, 3], [3, 0, 3]], float)
    out, n = raise_pitch(steep_start, 45.0, lambda a, b: True)
    np.testing.assert_allclose(out[0], [0, 0, 1])
