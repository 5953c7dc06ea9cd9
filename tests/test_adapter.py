import numpy as np
import pytest
import yaml

import planner
from planner.adapter import evaluate, validate
from tests.conftest import EXPERIMENTS, small_workshop


def test_evaluate_returns_every_metric_as_float():
    out = evaluate({"workshop": str(EXPERIMENTS / "workshop.yaml"), "method": "apfa", "k_att": 40,
                    "timing_repeats": 3})
    assert all(isinstance(v, float) for v in out.values())
    assert out["path_length"] == out["length_m"] > 0
    assert out["runtime"] == out["runtime_s"] > 0
    assert out["violations"] == sum(v for k, v in out.items() if k.startswith("violations_"))
    direct = planner.plan(EXPERIMENTS / "workshop.yaml", method="apfa", params={"k_att": 40})
    assert out["length_m"] == direct.metrics["length_m"]


def test_a_planner_key_selects_the_method_as_method_does():
    # a campaign's categorical factor named `planner` chooses the method (experiments/ompl_planner_choice.yaml)
    ws = str(EXPERIMENTS / "workshop.yaml")
    by_planner = evaluate({"workshop": ws, "planner": "astar"})
    assert by_planner["length_m"] == evaluate({"workshop": ws, "method": "astar"})["length_m"]
    assert by_planner["length_m"] != evaluate({"workshop": ws})["length_m"]  # not APFA*, the default
    with pytest.raises(ValueError, match="disagree"):
        evaluate({"workshop": ws, "planner": "astar", "method": "apfa"})
    with pytest.raises(ValueError, match="unknown method 'nope'"):
        evaluate.validate({"workshop": ws, "planner": "nope"})


def test_evaluate_failure_names_the_status(write_yaml):
    walls = [{"name": "wall", "min": [5, 0, 0], "max": [5.5, 10, 6]}]
    ws = write_yaml(small_workshop(obstacles=walls))
    with pytest.raises(RuntimeError, match="no_path"):
        evaluate({"workshop": str(ws), "method": "astar"})


def test_evaluate_rejects_unknown_keys():
    with pytest.raises(ValueError, match="bogus"):
        evaluate({"workshop": str(EXPERIMENTS / "workshop.yaml"), "bogus": 1})


def test_load_params_round_trip(write_yaml):
    f = write_yaml({"params": {"k_att": 12.5, "rho0": 2.5}, "provenance": {"campaign": "x"}})
    assert planner.load_params(f) == {"k_att": 12.5, "rho0": 2.5}


def test_load_params_names_the_method_and_plan_uses_it(write_yaml):
    """Issue 34 ("the planner the file names"): load_params returns the method the file was tuned for
    (Params.method: provenance.fixed.method, or a categorical level params.planner), and plan(params=...)
    plans with it when given no method; a method given explicitly wins, and no method at all is APFA*."""
    fixed = planner.load_params(write_yaml({"params": {"max_turn_deg": 80.0},
                                            "provenance": {"fixed": {"method": "astar", "workshop": "w.yaml"}}}))
    assert fixed == {"max_turn_deg": 80.0} and fixed.method == "astar"
    assert fixed.method_field == "provenance.fixed.method"
    chosen = planner.load_params(write_yaml({"params": {"planner": "apf", "k_att": 9.0}}, "chosen.yaml"))
    assert chosen == {"k_att": 9.0} and chosen.method == "apf" and chosen.method_field == "params.planner"
    assert planner.load_params(write_yaml({"params": {"k_att": 9.0}}, "plain.yaml")).method is None
    ws = EXPERIMENTS / "workshop.yaml"
    assert planner.plan(ws, params=fixed).method == "astar"
    assert planner.plan(ws, params=fixed, method="apfa").method == "apfa"
    assert planner.plan(ws, params={"k_att": 9.0}).method == "apfa"
    both = write_yaml({"params": {"planner": "apf"}, "provenance": {"fixed": {"method": "astar"}}}, "both.yaml")
    with pytest.raises(planner.PlanInputError, match="params.planner 'apf' and provenance.fixed.method 'astar'"):
        planner.load_params(both)


def test_failure_record_returns_success_zero_and_undefined_responses(write_yaml):
    walls = [{"name": "wall", "min": [5, 0, 0], "max": [5.5, 10, 6]}]
    ws = write_yaml(small_workshop(obstacles=walls))
    out = evaluate({"workshop": str(ws), "method": "astar", "failure": "record"})
    assert out["success"] == 0.0 and out["path_length"] is None and out["runtime"] is None
    assert set(out) == set(evaluate.response_names)
    ok = evaluate({"workshop": str(EXPERIMENTS / "workshop.yaml"), "method": "apfa", "failure": "record"})
    assert ok["success"] == 1.0 and ok["path_length"] > 0
    with pytest.raises(ValueError, match="failure"):
        evaluate.validate({"workshop": str(EXPERIMENTS / "workshop.yaml"), "failure": "ignore"})
    assert evaluate.seeded({"method": "rrtstar"}) and not evaluate.seeded({"method": "apfa"})
    assert not evaluate.seeded({})


def test_input_files_name_a_worlds_meshes(tmp_path):
    trimesh = pytest.importorskip("trimesh")
    from planner.adapter import input_files

    trimesh.creation.box(extents=[1, 1, 1]).export(tmp_path / "box.stl")
    (tmp_path / "w.yaml").write_text("bounds: {min: [-3, -3, -3], max: [3, 3, 3]}\nobstacles: [{mesh: box.stl}]\n")
    assert input_files("workshop", str(tmp_path / "w.yaml")) == [str((tmp_path / "box.stl").resolve())]
    assert input_files("params", str(tmp_path / "w.yaml")) == []
    assert input_files("workshop", str(EXPERIMENTS / "workshop.yaml")) == []
    assert evaluate.input_files is input_files


# --- issue 40: the timed responses ------------------------------------------------------------------------------

def _write(tmp_path, data, name="w.yaml"):
    import yaml
    (tmp_path / name).write_text(yaml.safe_dump(data))
    return str(tmp_path / name)


def test_a_flight_among_moving_obstacles_returns_its_timed_responses(tmp_path):
    from tests.test_dynamic import _random_map
    data, _ = _random_map(1)
    ws = _write(tmp_path, data)
    for method in ("astar", "apfa"):
        out = evaluate({"workshop": ws, "method": method})
        direct = planner.plan(ws, method=method)
        for name in ("arrival_s", "wait_s", "min_dynamic_clearance_m", "violations_dynamic_collision"):
            assert out[name] == float(direct.metrics[name] if name in direct.metrics
                                      else direct.metrics["violations"]["dynamic_collision"])
            assert name in evaluate.response_names
    fast = evaluate({"workshop": ws, "method": "astar", "speed_mps": 2.0})  # the speed as a control factor
    assert fast["arrival_s"] == pytest.approx(planner.plan(planner.parse_workshop({**data, "speed_mps": 2.0},
                                                                                   source="x"),
                                                            method="astar").metrics["arrival_s"])



def test_the_moving_obstacles_speed_is_a_run_key(tmp_path):
    """``moving_speed: 2`` flies the traffic twice as fast: the same as a workshop whose trajectory times are
    halved by hand; a factor not positive, or a workshop without moving obstacles, is refused."""
    from tests.test_dynamic import _random_map
    data, _ = _random_map(1)
    ws = _write(tmp_path, data)
    halved = {**data, "moving": [{**m, "trajectory": [[r[0] / 2, *r[1:]] for r in m["trajectory"]]}
                                 for m in data["moving"]]}
    (tmp_path / "halved.yaml").write_text(yaml.safe_dump(halved))
    for method in ("astar", "apfa"):
        fast = evaluate({"workshop": ws, "method": method, "moving_speed": 2})
        by_hand = evaluate({"workshop": str(tmp_path / "halved.yaml"), "method": method})
        for name in ("arrival_s", "wait_s", "min_dynamic_clearance_m", "length_m", "violations_dynamic_collision"):
            assert fast[name] == by_hand[name], name
    same = evaluate({"workshop": ws, "method": "astar", "moving_speed": 1})
    assert same["arrival_s"] == evaluate({"workshop": ws, "method": "astar"})["arrival_s"]
    fast = evaluate({"workshop": ws, "method": "astar", "moving_speed": 2})
    assert fast["arrival_s"] != same["arrival_s"]  # on this map the traffic's speed changes the flight
    for bad in (0, -1, float("nan"), "fast"):
        with pytest.raises(ValueError, match="moving_speed"):
            validate({"workshop": ws, "method": "astar", "moving_speed": bad})
    static = {k: v for k, v in data.items() if k != "moving"}
    (tmp_path / "static.yaml").write_text(yaml.safe_dump(static))
    with pytest.raises(ValueError, match="no moving obstacles"):
        validate({"workshop": str(tmp_path / "static.yaml"), "method": "astar", "moving_speed": 2})

def test_several_flights_return_the_team_s_responses(tmp_path):
    from planner.multi import plan_team
    from tests.test_multi import _team_map
    data = _team_map(3, 2)
    ws = _write(tmp_path, data)
    for mode in ("prioritised", "cbs"):
        out = evaluate({"workshop": ws, "method": "astar", "multi": mode})
        ref = plan_team(planner.load_workshop(ws), mode=mode)
        for name in ("makespan_s", "sum_of_arrivals_s", "min_separation_m", "failures", "min_dynamic_clearance_m"):
            assert out[name] == pytest.approx(ref.metrics[name]) and name in evaluate.response_names
        assert out["arrival_s"] == out["makespan_s"] and out["success"] == 1.0
    flights = [{"start": f["start"], "goal": f["goal"]} for f in data["flights"]][::-1]
    given = evaluate({"workshop": ws, "flights": flights, "order": "1,0"})  # flights and order as run keys
    assert given["sum_of_arrivals_s"] == pytest.approx(evaluate({"workshop": ws})["sum_of_arrivals_s"])
    with pytest.raises(ValueError, match="multi"):
        evaluate.validate({"workshop": ws, "multi": "democracy"})


def test_a_receding_horizon_run_returns_its_collisions(tmp_path):
    rows = [[0, 0, 0, 0], [2, -2, 0, 0], [5.4, -2, -3.4, 0]]  # tests/test_receding.py's turning forklift
    ws = _write(tmp_path, {"name": "hall", "bounds": {"min": [0, 0, 0], "max": [8, 4, 1]}, "resolution": 0.5,
                           "uav": {"radius": 0.1}, "altitude": {"min": 0.15, "max": 0.85}, "time_step_s": 0.25,
                           "start": [0.75, 1.25, 0.5], "goal": [7.25, 1.25, 0.5],
                           "moving": [{"name": "f", "min": [6, 2.6, 0], "max": [7, 3.4, 1], "trajectory": rows}]})
    seldom = evaluate({"workshop": ws, "method": "astar", "replan_every_s": 20.0})
    often = evaluate({"workshop": ws, "method": "astar", "replan_every_s": 0.5})
    assert seldom["collisions"] == 1.0 and often["collisions"] == 0.0 and seldom["success"] == often["success"] == 1
    assert often["arrival_s"] > seldom["arrival_s"] and often["plans"] > seldom["plans"] == 1.0
    assert {"collisions", "near_misses", "plans"} <= evaluate.response_names


def test_every_flight_among_moving_obstacles_counts_its_collisions(tmp_path):
    """``collisions`` (the moving obstacles a flown path meets) for a plan that is not replanned, as for the
    receding-horizon simulation: flown blind (static_plan) past a head-on box and a box parked out of the way,
    the count is the boxes whose distance, by numpy every millisecond along the path flown at 1 m/s, falls
    under the radius (one); SIPP-APFA*, told the boxes, meets none."""
    from planner import plan
    from planner.workshop import load_workshop
    from tests.test_dynamic import _box, _box_distance, _random_map
    data, _ = _random_map(3)
    static = _write(tmp_path, {k: v for k, v in data.items() if k != "moving"}, "static.yaml")
    boxes = [((2.4, 2.4, 0.0), (3.0, 3.0, 1.0), [[0, 0, 0, 0], [4, -2.4, -2.4, 0]]),
             ((0.0, 2.6, 0.0), (0.4, 3.0, 0.4), [[0, 0, 0, 0], [1, 0, 0, 0]])]
    data["moving"] = [_box(f"b{k}", lo, hi, rows) for k, (lo, hi, rows) in enumerate(boxes)]
    ws = _write(tmp_path, data)
    path = plan(load_workshop(static), method="apfa").path
    times = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(path, axis=0), axis=1))])
    t = np.arange(0.0, times[-1], 1e-3)
    p = np.stack([np.interp(t, times, path[:, k]) for k in range(3)], axis=1)
    met = 0
    for lo, hi, rows in boxes:
        rows = np.array(rows, float)
        d = np.stack([np.interp(t, rows[:, 0], rows[:, k]) for k in (1, 2, 3)], axis=1)
        met += int(_box_distance(p - d, np.array(lo), np.array(hi)).min() < data["uav"]["radius"])
    assert met == 1
    assert evaluate({"workshop": ws, "method": "apfa", "static_plan": True})["collisions"] == met
    assert evaluate({"workshop": ws, "method": "apfa"})["collisions"] == 0


def test_a_static_plan_is_flown_among_the_moving_obstacles(tmp_path):
    """``static_plan: true``: APFA* plans as on the workshop without its moving obstacles (the same path
    length) and the flown path meets the head-on box (as planner.plan's APF does; the distance by numpy
    every millisecond in tests/test_dynamic.py); SIPP-APFA*, told the box, keeps the radius."""
    from tests.test_dynamic import _box, _random_map
    data, _ = _random_map(3)
    static = _write(tmp_path, {k: v for k, v in data.items() if k != "moving"}, "static.yaml")
    data["moving"] = [_box("oncoming", (2.4, 2.4, 0.0), (3.0, 3.0, 1.0), [[0, 0, 0, 0], [4, -2.4, -2.4, 0]])]
    ws = _write(tmp_path, data)
    blind = evaluate({"workshop": ws, "method": "apfa", "static_plan": True})
    alone = evaluate({"workshop": static, "method": "apfa"})
    told = evaluate({"workshop": ws, "method": "apfa"})
    assert blind["length_m"] == alone["length_m"] and blind["waypoints"] == alone["waypoints"]
    assert blind["violations_dynamic_collision"] == 1 and blind["min_dynamic_clearance_m"] < 0.1
    assert blind["arrival_s"] == pytest.approx(alone["length_m"])  # 1 m/s, no waiting
    assert told["violations_dynamic_collision"] == 0 and told["min_dynamic_clearance_m"] >= 0.1 - 1e-9
    with pytest.raises(ValueError, match="static_plan"):
        validate({"workshop": ws, "method": "apfa", "static_plan": "yes"})
    with pytest.raises(ValueError, match="static_plan"):
        validate({"workshop": ws, "method": "apfa", "static_plan": True, "replan_every_s": 1.0})
