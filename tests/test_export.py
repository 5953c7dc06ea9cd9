"""rsm-tune export (issue 25, tuned gains out): MoveIt planner configurations, ROS 2 parameter files and JSON.

The MoveIt keys of every OMPL method are checked against the table kept in rsm_tune.moveit_ompl, and the
table against OMPL's own declared parameters (the installed bindings' printSettings), an independent source.
Expected values are read from the tuned files with yaml, never from the export's own output.
"""
import importlib.util
import json
import re

import pytest
import yaml

import planner
from planner.ompl import OMPL_METHODS
from rsm_tune import moveit_ompl
from rsm_tune.moveit_ompl import MOVEIT_KEYS, OMPL_PARAMS, PLANNERS
from tests.conftest import ROOT, assert_input_error, run_cli

RRTSTAR = ROOT / "reports" / "rrtstar-ccd" / "tuned.yaml"
APFA = ROOT / "reports" / "apfa-ccd" / "tuned.yaml"
HAS_OMPL = importlib.util.find_spec("ompl") is not None


def _tuned(tmp_path, params, method=None, name="tuned.yaml", **provenance):
    prov = {"campaign": "shop-ccd", "campaign_hash": "0123456789abcdef", "date": "2026-12-17T10:00:00",
            "desirability": 0.5, **provenance}
    if method is not None:
        prov["fixed"] = {"workshop": "workshop.yaml", "method": method}
    path = tmp_path / name
    path.write_text(yaml.safe_dump({"params": params, "provenance": prov}, sort_keys=False))
    return path


def _export(*args):
    done = run_cli("export", *args)
    assert done.returncode == 0, done.stderr
    return done, yaml.safe_load(done.stdout)


def _warnings(done) -> list[str]:
    return [line for line in done.stderr.splitlines() if line.startswith("warning: ")]


# --- the table and MoveIt's keys -------------------------------------------------------------------------

def test_the_table_covers_every_ompl_method_of_the_planner():
    assert set(PLANNERS) == set(OMPL_METHODS)
    for method, (cls, names) in OMPL_METHODS.items():
        row = PLANNERS[method]
        assert row.ompl_class == cls and row.type == f"geometric::{cls}"
        assert set(row.moveit) <= set(moveit_ompl.MOVEIT_SOURCES)
        assert set(row.moveit_entry) <= set(row.params)
        # every parameter the planner sets through OMPL's setters is one OMPL declares, but PRM*'s k
        assert set(names) - set(row.params) == ({"max_nearest_neighbors"} if method == "prmstar" else set())
    # the table names its sources: the repositories at a commit, and the OMPL release
    doc = moveit_ompl.__doc__
    for repo in ("moveit/moveit2", "moveit/moveit"):
        assert re.search(rf"{repo} at [0-9a-f]{{40}}", doc), repo
    assert "planning_context_manager.cpp" in doc and "model_based_planning_context.cpp" in doc
    assert "ompl_defaults.yaml" in doc and "OMPL 2.0.1" in doc


def _declared(cls: str) -> dict[str, float]:
    """OMPL's own list: ``printSettings()`` of a planner on a 3D box, parsed here."""
    from ompl import base as ob
    from ompl import geometric as og
    from ompl import util

    util.setLogLevel(util.LOG_NONE)
    space = ob.RealVectorStateSpace(3)
    bounds = ob.RealVectorBounds(3)
    bounds.setLow(0.0)
    bounds.setHigh(10.0)
    space.setBounds(bounds)
    text = getattr(og, cls)(ob.SpaceInformation(space)).printSettings()
    lines = text.strip().splitlines()
    assert lines[0].startswith("Declared parameters for planner"), text
    return {k.strip(): float(v) for k, v in (line.split("=") for line in lines[1:])}


@pytest.mark.skipif(not HAS_OMPL, reason="needs the ompl extra")
@pytest.mark.parametrize("cls", sorted(OMPL_PARAMS))
def test_the_table_matches_ompls_own_declared_parameters(cls):
    assert {k: float(v) for k, v in OMPL_PARAMS[cls].items()} == _declared(cls)


def _one_tuned(method: str) -> dict:
    """Values for each parameter the planner sets for ``method`` (planner.ompl), plus the iteration budget."""
    values = {"range": 2.5, "goal_bias": 0.125, "rewire_factor": 1.375, "samples_per_batch": 150.0,
              "max_nearest_neighbors": 0.0}
    params = {name: values[name] for name in OMPL_METHODS[method][1]}
    params["max_iterations"] = 300
    return params


@pytest.mark.parametrize("method", sorted(OMPL_METHODS))
def test_moveit_keys_of_every_ompl_method_are_the_tables(tmp_path, method):
    params = _one_tuned(method)
    f = _tuned(tmp_path, params, method=method)
    row = PLANNERS[method]
    if not row.moveit:  # InformedRRTstar: neither MoveIt registers it
        assert_input_error(run_cli("export", f, "--to", "moveit"), "provenance.fixed.method", method,
                           f"geometric::{OMPL_METHODS[method][0]}")
        return
    done, doc = _export(f, "--to", "moveit")
    cls = OMPL_METHODS[method][0]
    (name, entry), = doc["planner_configs"].items()
    assert name == f"{cls}Tuned" and entry["type"] == f"geometric::{cls}"
    for key in entry:
        assert key in MOVEIT_KEYS or key in OMPL_PARAMS[cls], (method, key)
    for key, value in params.items():
        if key in OMPL_PARAMS[cls]:
            assert entry[key] == value, key
    assert entry["termination_condition"] == "Iteration[300]"
    # the rest of MoveIt's own default entry, at OMPL's defaults: what the tuning ran with
    defaults = {"rrtconnect": {"range"}, "rrtstar": {"range", "goal_bias", "delay_collision_checking"}}
    untuned = defaults.get(method, set()) - set(params)
    assert {k: entry[k] for k in untuned} == {k: OMPL_PARAMS[cls][k] for k in untuned}
    assert set(entry) == {"type", "termination_condition"} | (set(params) & set(OMPL_PARAMS[cls])) | untuned
    warned = " ".join(_warnings(done))
    if method == "prmstar":
        assert "max_nearest_neighbors dropped" in warned
    if method == "bitstar":  # registered in MoveIt 1 only
        assert "MoveIt 1 only" in warned
    if method in ("rrtconnect", "rrtstar"):  # issue 34: only the word on range's units
        assert _warnings(done) == [_RANGE_WARNING.format(range="2.5")]


#: issue 34: a tuned range is in the units of the space the campaign planned in (the workshop's metres)
_RANGE_WARNING = ("warning: range {range} is in the units of the state space the campaign planned in (workshop.yaml: "
                  "metres of x, y and z for rsm-tune's planner), not a MoveIt group's joint space (radians, metres "
                  "per joint): scale it to the group's space, or leave range out for OMPL's default (a fifth of the "
                  "space's longest extent)")


def test_the_committed_rrtstar_campaign_exports_for_moveit():
    """The committed RRT* campaign's entry; issue 34: with a warning that its range is in the units of the
    space the campaign planned in (the workshop's metres), not a joint space."""
    tuned = yaml.safe_load(RRTSTAR.read_text())["params"]
    done, doc = _export(RRTSTAR, "--to", "moveit", "--method", "rrtstar", "--name", "RRTstarShop")
    assert done.stdout.startswith("# rsm-tune export --to moveit of ")
    assert doc == {"planner_configs": {"RRTstarShop": {
        "type": "geometric::RRTstar", "range": tuned["range"], "goal_bias": tuned["goal_bias"],
        "delay_collision_checking": 1, "termination_condition": f"Iteration[{tuned['max_iterations']}]",
        "rewire_factor": tuned["rewire_factor"]}}}
    assert _warnings(done) == [_RANGE_WARNING.format(range="1")]


def test_run_settings_map_or_drop_with_a_warning(tmp_path):
    f = _tuned(tmp_path, {"range": 1.5, "simplify": 0.0, "seed": 7.0, "max_iterations": 500}, method="rrtconnect")
    done, doc = _export(f, "--to", "moveit")
    entry = doc["planner_configs"]["RRTConnectTuned"]
    assert entry == {"type": "geometric::RRTConnect", "range": 1.5, "simplify_solutions": False,
                     "termination_condition": "Iteration[500]"}
    assert _warnings(done) == ["warning: seed dropped: a geometric::RRTConnect configuration in MoveIt has no such key",
                               _RANGE_WARNING.format(range="1.5")]
    # a wall-clock budget: no planner_configs key, and the iteration budget it overrode goes too
    f = _tuned(tmp_path, {"range": 1.5, "time_limit_s": 0.25, "max_iterations": 500}, method="rrtconnect")
    done, doc = _export(f, "--to", "moveit")
    assert doc["planner_configs"]["RRTConnectTuned"] == {"type": "geometric::RRTConnect", "range": 1.5}
    warned = _warnings(done)
    assert len(warned) == 3 and "allowed_planning_time to 0.25 s" in warned[0] + warned[1]


def test_a_planner_chosen_by_a_categorical_factor_is_the_method(tmp_path):
    # experiments/ompl_planner_choice.yaml: tuned.yaml's params hold the level, planner: rrtconnect
    f = _tuned(tmp_path, {"planner": "rrtconnect", "range": 1.5, "max_iterations": 500}, method=None)
    done, doc = _export(f, "--to", "moveit")
    assert doc["planner_configs"]["RRTConnectTuned"] == {"type": "geometric::RRTConnect", "range": 1.5,
                                                         "termination_condition": "Iteration[500]"}
    out = json.loads(run_cli("export", f, "--to", "json").stdout)
    assert out["method"] == "rrtconnect" and out["params"] == {"range": 1.5, "max_iterations": 500}
    assert planner.load_method(f) == "rrtconnect" and planner.load_params(f) == {"range": 1.5,
                                                                                 "max_iterations": 500}
    assert planner.load_method(_tuned(tmp_path, {"range": 1.5}, name="plain.yaml")) is None


# --- ROS 2 and JSON --------------------------------------------------------------------------------------

def test_ros2_parameters_file_for_any_target(tmp_path):
    params = yaml.safe_load(APFA.read_text())["params"]
    done, doc = _export(APFA, "--to", "ros2", "--name", "apfa_planner")
    assert doc == {"apfa_planner": {"ros__parameters": params}}
    _, doc = _export(APFA, "--to", "ros2", "--name", "/uav/planner")
    assert doc == {"/uav/planner": {"ros__parameters": params}}
    _, doc = _export(APFA, "--to", "ros2", "--name", "/**")
    assert list(doc) == ["/**"]
    assert_input_error(run_cli("export", APFA, "--to", "ros2", "--name", "9 lives"), "--name", "ros2")


def test_json_holds_the_parameters_and_where_they_came_from(tmp_path):
    data = yaml.safe_load(RRTSTAR.read_text())
    done = run_cli("export", RRTSTAR, "--to", "json", "--method", "rrtstar")
    assert done.returncode == 0, done.stderr
    out = json.loads(done.stdout)
    assert out["params"] == data["params"] and out["provenance"] == data["provenance"]
    assert out["method"] == "rrtstar" and out["source"] == str(RRTSTAR)
    # the method a tuned file records
    f = _tuned(tmp_path, {"k_att": 20.0}, method="apfa")
    assert json.loads(run_cli("export", f, "--to", "json").stdout)["method"] == "apfa"


def test_a_tuned_file_that_a_run_wrote_records_its_fixed_values(toy_run):
    _, out = toy_run
    tuned = yaml.safe_load((out / "tuned.yaml").read_text())
    assert "fixed" in tuned["provenance"]
    done = run_cli("export", out / "tuned.yaml", "--to", "json")
    assert json.loads(done.stdout)["params"] == tuned["params"]
    _, doc = _export(out / "tuned.yaml", "--to", "ros2", "--name", "toy")
    assert doc == {"toy": {"ros__parameters": tuned["params"]}}


def test_provenance_fixed_holds_the_method_and_relative_paths(tmp_path):
    from rsm_tune.campaign import load_campaign
    from rsm_tune.goals import Goal
    from rsm_tune.optimum import Optimum, Solution
    from rsm_tune.tuned import tuned_text
    from tests.campaign_helpers import toy_campaign

    (tmp_path / "maps").mkdir()
    (tmp_path / "maps" / "shop.yaml").write_text("x: 1\n")
    c = load_campaign(toy_campaign(tmp_path, fixed={"workshop": "maps/shop.yaml", "method": "rrtstar",
                                                    "shift": 0.5, "timeout_s": 3}))
    sol = Solution(1, {"x": 0.5, "y": 0.0}, {"x": 0.5, "y": 0.0}, {"out": {"mean": 9.0, "ci": [8, 10], "pi": [7, 11]}},
                   {"out": 0.9, "overall": 0.9})
    text = tuned_text(c.frozen, Optimum({"out": Goal("out", "maximize", lower=0, upper=10)}, [sol]),
                      names=["x", "y", "shift"])
    data = yaml.safe_load(text)
    assert data["params"] == {"shift": 0.5, "x": 0.5, "y": 0.0}
    assert data["provenance"]["fixed"] == {"workshop": "maps/shop.yaml", "method": "rrtstar", "timeout_s": 3}
    assert str(tmp_path) not in text
    # the planner still reads such a file (it ignores provenance), and export finds the method
    (tmp_path / "tuned.yaml").write_text(yaml.safe_dump({**data, "params": {"k_att": 20.0}}, sort_keys=False))
    assert planner.load_params(tmp_path / "tuned.yaml") == {"k_att": 20.0}
    assert json.loads(run_cli("export", tmp_path / "tuned.yaml", "--to", "json").stdout)["method"] == "rrtstar"


def test_ros2_needs_the_nodes_name(tmp_path):
    """Issue 34: the node was named after the campaign (apfa_ccd), which matches no real node, so ROS 2 would
    ignore the file silently: --name is required for ros2, exit 2 naming it."""
    assert_input_error(run_cli("export", APFA, "--to", "ros2"), "--name", "--to ros2", "node")


CHOICE = ROOT / "reports" / "ompl-planner-choice" / "tuned.yaml"


def test_a_categorical_campaigns_own_tuned_file_exports_to_every_format(tmp_path):
    """Issue 35 items 11 and 13: rsm-tune's own tuned.yaml from a campaign with a categorical factor exports to
    json, ros2 and moveit. ROS 2 keeps the chosen planner (it was dropped silently); MoveIt drops, with a
    warning, a parameter tuned for the factor's other levels (goal_bias beside RRTConnect); a level of another
    categorical factor (text) goes to json and ros2 as tuned.yaml holds it, and MoveIt refuses it by name."""
    written = yaml.safe_load(CHOICE.read_text())["params"]
    assert written["planner"] == "rrtconnect"
    done, doc = _export(CHOICE, "--to", "ros2", "--name", "planner_node")
    assert doc == {"planner_node": {"ros__parameters": written}}
    out = json.loads(run_cli("export", CHOICE, "--to", "json").stdout)
    assert out["method"] == "rrtconnect" and out["params"] == {k: v for k, v in written.items() if k != "planner"}
    done, doc = _export(CHOICE, "--to", "moveit")
    assert doc == {"planner_configs": {"RRTConnectTuned": {
        "type": "geometric::RRTConnect", "range": written["range"],
        "termination_condition": f"Iteration[{written['max_iterations']}]"}}}
    assert _warnings(done)[0] == ("warning: goal_bias dropped: geometric::RRTConnect has no such parameter; the "
                                  "campaign's planner factor chose rrtconnect, and goal_bias was tuned for its other "
                                  "levels")
    # a fixed method keeps refusing it: nothing says goal_bias belonged to another planner
    fixed = _tuned(tmp_path, {"range": 1.0, "goal_bias": 0.1}, method="rrtconnect", name="fixed.yaml")
    assert_input_error(run_cli("export", fixed, "--to", "moveit"), "fixed.yaml", "params.goal_bias")
    mode = _tuned(tmp_path, {"range": 1.0, "mode": "fast", "gear": 2}, method="rrtconnect", name="mode.yaml")
    assert json.loads(run_cli("export", mode, "--to", "json").stdout)["params"] == {"range": 1.0, "mode": "fast",
                                                                                   "gear": 2}
    _, doc = _export(mode, "--to", "ros2", "--name", "n")
    assert doc["n"]["ros__parameters"] == {"range": 1.0, "mode": "fast", "gear": 2}
    assert_input_error(run_cli("export", mode, "--to", "moveit"), "mode.yaml", "params.mode")


def _no_constant(name):
    raise AssertionError(f"{name} is not JSON")


def test_json_writes_null_for_nan_and_infinity(tmp_path):
    """Issue 35 item 13: --to json wrote NaN and Infinity, which are not JSON; a non-finite provenance number is
    written as null, with one warning naming the fields."""
    f = tmp_path / "tuned.yaml"
    f.write_text("params: {range: 1.0}\nprovenance: {desirability: .nan, predicted: {t: {mean: 1.0, pi: [-.inf, "
                 ".inf]}}}\n")
    done = run_cli("export", f, "--to", "json")
    assert done.returncode == 0, done.stderr
    out = json.loads(done.stdout, parse_constant=_no_constant)
    assert out["provenance"] == {"desirability": None, "predicted": {"t": {"mean": 1.0, "pi": [None, None]}}}
    assert _warnings(done) == ["warning: provenance.desirability, provenance.predicted.t.pi[0], "
                               "provenance.predicted.t.pi[1]: NaN or infinite, written as null (JSON has no such "
                               "number)"]


@pytest.mark.parametrize("key", ["null", "true", "~", "1", "no"])
def test_a_parameter_name_yaml_reads_as_no_text_is_refused(tmp_path, key):
    """Issue 35 item 13: params {null: 1} and {true: 1} went through to ROS 2 as the names null and true, which
    YAML reads back as a null and a bool key; a name that is not text is refused, and one that is text is written
    quoted, so that it reads back as the same text."""
    f = tmp_path / "tuned.yaml"
    f.write_text(f"params: {{{key}: 1.0, range: 2.0}}\n")
    assert_input_error(run_cli("export", f, "--to", "ros2", "--name", "n"), "tuned.yaml", "params",
                       "a parameter's name must be text")
    if key.isalpha():  # quoted, it is text: a valid ROS name that must read back as text
        f.write_text(f"params: {{'{key}': 1.0, range: 2.0}}\n")
        _, doc = _export(f, "--to", "ros2", "--name", "n")
        assert doc == {"n": {"ros__parameters": {key: 1.0, "range": 2.0}}}


# --- files and bad input ---------------------------------------------------------------------------------

def test_output_file_is_written_once_unless_forced(tmp_path):
    target = tmp_path / "ompl_planning.yaml"
    done = run_cli("export", RRTSTAR, "--to", "moveit", "--method", "rrtstar", "-o", target)
    assert done.returncode == 0 and done.stdout == "" and "written" in done.stderr
    first = yaml.safe_load(target.read_text())
    assert first["planner_configs"]["RRTstarTuned"]["type"] == "geometric::RRTstar"
    assert_input_error(run_cli("export", APFA, "--to", "ros2", "--name", "n", "-o", target), str(target), "--force")
    assert yaml.safe_load(target.read_text()) == first
    assert run_cli("export", APFA, "--to", "ros2", "--name", "apfa_ccd", "-o", target, "--force").returncode == 0
    assert "apfa_ccd" in yaml.safe_load(target.read_text())
    assert_input_error(run_cli("export", APFA, "--to", "ros2", "--name", "n", "-o", tmp_path), "--output", "folder")


def test_bad_input_is_one_line_naming_the_file_and_the_field(tmp_path, write_yaml):
    assert_input_error(run_cli("export", tmp_path / "missing.yaml", "--to", "json"), "missing.yaml: file not found")
    assert_input_error(run_cli("export", tmp_path, "--to", "json"), "is a folder")
    campaign = ROOT / "experiments" / "workshop.yaml"
    assert_input_error(run_cli("export", campaign, "--to", "ros2", "--name", "n"), "workshop.yaml", "'params'")
    bad = write_yaml({"params": {"k_att": [1, 2]}}, "bad.yaml")  # a level (text) passes: a categorical factor's
    assert_input_error(run_cli("export", bad, "--to", "json"), "bad.yaml", "params.k_att")
    broken = write_yaml("params: [\n", "broken.yaml")
    assert_input_error(run_cli("export", broken, "--to", "json"), "broken.yaml")
    assert_input_error(run_cli("export", APFA, "--to", "xml"), "--to xml", "moveit, ros2, json")
    # MoveIt: no method, an unknown or non-OMPL method, a parameter MoveIt does not know
    unrecorded = yaml.safe_load(RRTSTAR.read_text())
    unrecorded["provenance"].pop("fixed", None)  # a tuned.yaml from before provenance.fixed
    (tmp_path / "old.yaml").write_text(yaml.safe_dump(unrecorded))
    assert_input_error(run_cli("export", tmp_path / "old.yaml", "--to", "moveit"), "--method",
                       "provenance.fixed.method")
    recorded = run_cli("export", RRTSTAR, "--to", "moveit")  # the committed file records rrtstar
    assert recorded.returncode == 0, recorded.stderr
    assert yaml.safe_load(recorded.stdout)["planner_configs"]["RRTstarTuned"]["type"] == "geometric::RRTstar"
    assert_input_error(run_cli("export", RRTSTAR, "--to", "moveit", "--method", "rrtsharp"), "--method rrtsharp")
    apfa = _tuned(tmp_path, {"k_att": 20.0}, method="apfa", name="apfa.yaml")
    assert_input_error(run_cli("export", apfa, "--to", "moveit"), "apfa.yaml", "provenance.fixed.method 'apfa'")
    mixed = _tuned(tmp_path, {"range": 2.0, "k_att": 20.0}, method="rrtstar", name="mixed.yaml")
    assert_input_error(run_cli("export", mixed, "--to", "moveit"), "mixed.yaml", "params.k_att", "geometric::RRTstar")
    wrong = _tuned(tmp_path, {"goal_bias": 0.1}, method="rrtconnect", name="wrong.yaml")
    assert_input_error(run_cli("export", wrong, "--to", "moveit"), "wrong.yaml", "params.goal_bias")
    k = _tuned(tmp_path, {"max_nearest_neighbors": 8.0}, method="prmstar", name="k.yaml")
    assert_input_error(run_cli("export", k, "--to", "moveit"), "k.yaml", "params.max_nearest_neighbors")
    half = _tuned(tmp_path, {"range": 2.0, "max_iterations": 2.5}, method="rrtstar", name="half.yaml")
    assert_input_error(run_cli("export", half, "--to", "moveit"), "half.yaml", "params.max_iterations")
    assert_input_error(run_cli("export", RRTSTAR, "--to", "moveit", "--method", "rrtstar", "--name", "a b"), "--name")
    # the same files go to ROS 2 and JSON, which keep every parameter
    assert run_cli("export", mixed, "--to", "ros2", "--name", "n").returncode == 0


def test_export_help_has_its_example():
    done = run_cli("export", "--help")
    assert done.returncode == 0 and "example: rsm-tune export " in done.stdout and "--to" in done.stdout


# --- issue 36: a tuned file with a gain schedule -----------------------------------------------------------

def _scheduled(tmp_path, method="rrtstar", name="sched.yaml"):
    """A schedule over distance_m (10..30) x clutter (0..0.4): range = 1 + 0.1 distance + 5 clutter (bilinear
    interpolation is exact on it), goal_bias 0.05 + 0.1 clutter, and a planner level by distance."""
    import itertools

    grid = {"distance_m": [10.0, 15.0, 20.0, 25.0, 30.0], "clutter": [0.0, 0.1, 0.2, 0.3, 0.4]}
    table = [{"features": {"distance_m": d, "clutter": c},
              "params": {"range": 1 + 0.1 * d + 5 * c, "goal_bias": 0.05 + 0.1 * c,
                         "planner": "rrtstar" if d < 20 else "rrtconnect"}, "desirability": 0.7 + 0.01 * d}
             for d, c in itertools.product(grid["distance_m"], grid["clutter"])]
    path = _tuned(tmp_path, {"range": 3.0, "goal_bias": 0.05}, method=method, name=name)
    data = yaml.safe_load(path.read_text())
    data["schedule"] = {"features": ["distance_m", "clutter"], "grid": grid, "table": table}
    path.write_text(yaml.safe_dump(data, sort_keys=False))
    return path, data


def test_ros2_and_json_write_the_schedules_table(tmp_path):
    path, data = _scheduled(tmp_path)
    table = data["schedule"]["table"]
    _, doc = _export(path, "--to", "ros2", "--name", "shop_ccd")
    ros = doc["shop_ccd"]["ros__parameters"]
    assert ros["range"] == 3.0 and ros["goal_bias"] == 0.05  # the single optimum, as before
    sched = ros["schedule"]
    assert sched["features"] == ["distance_m", "clutter"] and sched["grid"] == data["schedule"]["grid"]
    assert sched["table"]["features"]["clutter"] == [r["features"]["clutter"] for r in table]
    assert sched["table"]["params"]["range"] == [r["params"]["range"] for r in table]
    assert sched["table"]["params"]["planner"] == [r["params"]["planner"] for r in table]
    assert sched["table"]["desirability"] == [r["desirability"] for r in table]
    for column in (sched["table"]["features"], sched["table"]["params"]):  # ROS 2: lists of one primitive type
        assert all(len({type(v) for v in values}) == 1 and len(values) == 25 for values in column.values())
    out = json.loads(run_cli("export", path, "--to", "json").stdout)
    assert out["schedule"] == data["schedule"] and out["params"] == data["params"]


def test_moveit_refuses_a_schedule_unless_at_picks_a_flight_class(tmp_path):
    path, _ = _scheduled(tmp_path)
    assert_input_error(run_cli("export", path, "--to", "moveit"), "sched.yaml", "schedule", "MoveIt takes one",
                       "--at distance_m=...,clutter=...")
    done, doc = _export(path, "--to", "moveit", "--at", "distance_m=12,clutter=0.3")
    entry = doc["planner_configs"]["RRTstarTuned"]
    assert entry["type"] == "geometric::RRTstar"  # nearest distance level 10: rrtstar
    assert entry["range"] == pytest.approx(1 + 0.1 * 12 + 5 * 0.3, abs=1e-12)
    assert entry["goal_bias"] == pytest.approx(0.05 + 0.1 * 0.3, abs=1e-12)
    # a flight class nearest the distance level 25 flies rrtconnect, which has no goal_bias: a categorical planner
    # chose it, so the gain tuned for the other level is dropped with a warning naming it
    done = run_cli("export", path, "--to", "moveit", "--at", "distance_m=24,clutter=0.1")
    assert done.returncode == 0 and "goal_bias" in done.stderr and "geometric::RRTConnect" in done.stdout
    assert "goal_bias" not in yaml.safe_load(done.stdout)["planner_configs"]["RRTConnectTuned"]
    # outside the grid: clamped, and said so
    done, doc = _export(path, "--to", "moveit", "--at", "distance_m=5,clutter=0.2")
    assert doc["planner_configs"]["RRTstarTuned"]["range"] == pytest.approx(1 + 0.1 * 10 + 5 * 0.2, abs=1e-12)
    assert any("distance_m=5 lies outside the schedule's grid [10, 30]" in w for w in _warnings(done))
    # --at with ros2 or json: that flight class's gains alone
    out = json.loads(run_cli("export", path, "--to", "json", "--at", "distance_m=17.5,clutter=0.05").stdout)
    assert out["params"] == pytest.approx({"range": 1 + 1.75 + 0.25, "goal_bias": 0.055}, abs=1e-12)
    assert "schedule" not in out and out["method"] == "rrtconnect"  # halfway from 15 to 20: the upper level's
    assert out["provenance"]["scheduled_at"] == {"distance_m": 17.5, "clutter": 0.05}


def test_bad_schedules_and_bad_at_are_one_line(tmp_path, write_yaml):
    path, data = _scheduled(tmp_path)
    for at, needle in (("distance_m=12", "no value for feature(s) clutter"), ("distance_m=x,clutter=1", "name=number"),
                       ("distance_m=1,clutter=1,height=2", "unknown feature 'height'"),
                       ("distance_m=1,distance_m=2", "given twice")):
        assert_input_error(run_cli("export", path, "--to", "moveit", "--at", at), "--at", needle)
    plain = _tuned(tmp_path, {"range": 2.0}, method="rrtstar", name="plain.yaml")
    assert_input_error(run_cli("export", plain, "--to", "moveit", "--at", "distance_m=1"), "plain.yaml",
                       "no schedule section")
    broken = dict(data, schedule={**data["schedule"], "table": data["schedule"]["table"][:3] + [{"features": {}}]})
    assert_input_error(run_cli("export", write_yaml(broken, "b.yaml"), "--to", "ros2"), "b.yaml",
                       "schedule.table[3].features")
    off = dict(data, schedule={**data["schedule"], "grid": {"distance_m": [1, 2]}})
    assert_input_error(run_cli("export", write_yaml(off, "g.yaml"), "--to", "json"), "g.yaml", "schedule.grid")
