"""Issue 36, gain schedules: the lookup rule (multilinear interpolation, clamping, nearest level) and
`rsm-tune schedule DIR --at ...`."""
import json
from itertools import product

import pytest

from rsm_tune.errors import InputError
from rsm_tune.schedule import Schedule
from tests.conftest import assert_input_error, run_cli

#: the least optimum.json that reads as one
OPTIMUM = {"goals": {}, "solutions": [{"rank": 1, "factors_actual": {"k": 1.0}, "factors_coded": {"k": 0.0},
                                       "predicted": {}, "desirability": {"overall": 0.5}}]}


def _schedule():
    ga, gb = [0.0, 1.0, 2.0, 3.0, 4.0], [10.0, 20.0, 30.0, 40.0, 50.0]
    table = [{"features": {"a": a, "b": b}, "params": {"k": a * a + 0.1 * b * a, "m": b - a,
                                                       "mode": "x" if a < 2 else "y"}, "desirability": 0.5}
             for a, b in product(ga, gb)]
    return Schedule.from_dict({"features": ["a", "b"], "grid": {"a": ga, "b": gb}, "table": table}), ga, gb


def test_lookup_interpolates_multilinearly_clamps_and_takes_a_level_from_the_nearest_point():
    s, ga, gb = _schedule()
    def k(a, b):
        return a * a + 0.1 * b * a
    got = s.lookup({"a": 1.25, "b": 37.0})
    ta, tb = 0.25, 0.7  # by hand: the cell [1, 2] x [30, 40]
    want = ((1 - ta) * (1 - tb) * k(1, 30) + ta * (1 - tb) * k(2, 30) + (1 - ta) * tb * k(1, 40)
            + ta * tb * k(2, 40))
    assert got.params["k"] == pytest.approx(want) and got.params["m"] == pytest.approx(37.0 - 1.25)
    assert got.params["mode"] == "x" and s.lookup({"a": 1.6, "b": 37}).params["mode"] == "y"
    assert got.clamped == {}
    at_grid = s.lookup({"a": 3.0, "b": 20.0})
    assert at_grid.params["k"] == pytest.approx(k(3, 20))
    out = s.lookup({"a": -5, "b": 99})
    assert out.clamped == {"a": (-5.0, 0.0), "b": (99.0, 50.0)} and out.params["k"] == pytest.approx(k(0, 50))
    assert "clamped" in out.summary()
    with pytest.raises(InputError, match="missing feature 'b'"):
        s.lookup({"a": 1})
    assert Schedule.from_dict(s.to_dict()) == s


def test_schedule_command_prints_a_flights_gains(tmp_path):
    s, _, _ = _schedule()
    (tmp_path / "optimum.json").write_text(json.dumps({**OPTIMUM, "schedule": s.to_dict()}))
    proc = run_cli("schedule", tmp_path, "--at", "a=1.25,b=37", "--format", "json")
    assert proc.returncode == 0, proc.stderr
    assert json.loads(proc.stdout)["params"]["k"] == pytest.approx(s.lookup({"a": 1.25, "b": 37}).params["k"])
    assert "scheduled gains" in run_cli("schedule", tmp_path, "--at", "a=1,b=20").stdout
    assert_input_error(run_cli("schedule", tmp_path, "--at", "a=1"), "missing feature 'b'")
    (tmp_path / "optimum.json").write_text(json.dumps(OPTIMUM))
    assert_input_error(run_cli("schedule", tmp_path, "--at", "a=1"), "no schedule")


def test_a_schedule_is_optimum_jsons_and_tuned_yamls_schedule():
    """Issue 37, typed results: the Optimum holds its Schedule; optimum.json's schedule is its to_dict (with
    ``held``), tuned.yaml's its to_dict without it; the summary says the grid and the range of D."""
    from rsm_tune.optimum import Optimum
    s, ga, gb = _schedule()
    table = [{**e, "desirability": 0.25 + 0.01 * i} for i, e in enumerate(s.to_dict()["table"])]
    held = Schedule.from_dict({**s.to_dict(), "table": table, "held": {"c": 2.5}})
    opt = Optimum.from_dict({**OPTIMUM, "schedule": held.to_dict()})
    assert opt.schedule == held and opt.to_dict()["schedule"] == held.to_dict()
    assert held.to_dict()["held"] == {"c": 2.5} and list(held.to_dict(held=False)) == ["features", "grid", "table"]
    assert Schedule.from_dict(json.loads(json.dumps(held.to_dict()))) == held
    assert held.summary() == ("gain schedule over a, b (25 grid points: a: 0, 1, 2, 3, 4; b: 10, 20, 30, 40, 50); "
                              f"D from 0.250 to {0.25 + 0.01 * 24:.3f}")
    assert Optimum.from_dict(OPTIMUM).schedule is None and "schedule" not in Optimum.from_dict(OPTIMUM).to_dict()
