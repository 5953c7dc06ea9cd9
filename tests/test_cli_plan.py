"""`rsm-tune plan` through the real console script."""
import json

import pytest
import yaml

from tests.conftest import EXPERIMENTS, ROOT, assert_input_error, run_cli, small_workshop

REF = EXPERIMENTS / "workshop.yaml"


def test_plan_json_and_plot(tmp_path):
    png = tmp_path / "p.png"
    proc = run_cli("plan", REF, "--method", "astar", "--format", "json", "--plot", png)
    assert proc.returncode == 0, proc.stderr
    out = json.loads(proc.stdout)
    assert set(out) == {"status", "method", "params", "path", "times", "metrics", "world"}
    assert out["world"]["bounds"] == [[0, 0, 0], [20, 30, 15]]  # experiments/workshop.yaml's own
    assert out["world"]["obstacles"] == 23 and out["world"]["triangles"] == 0 and out["world"]["uav_radius"] == 0.3
    assert out["status"] == "ok" and out["method"] == "astar"
    assert out["path"][0] == [1, 2, 2] and out["path"][-1] == [19, 28, 9]
    assert png.stat().st_size > 10_000 and png.read_bytes()[:4] == b"\x89PNG"


def test_plan_text_params_file_and_override(tmp_path):
    tuned = tmp_path / "tuned.yaml"
    tuned.write_text(yaml.safe_dump({"params": {"k_att": 45.0, "step": 0.9}, "provenance": {"x": 1}}))
    proc = run_cli("plan", REF, "--params", tuned, "--param", "step=0.5", "--format", "json")
    assert proc.returncode == 0, proc.stderr
    params = json.loads(proc.stdout)["params"]
    assert params["k_att"] == 45.0 and params["step"] == 0.5
    text = run_cli("plan", REF, "--start", "1,2,2", "--goal", "19,28,9")
    assert text.returncode == 0 and text.stdout.startswith("APFA*: ok")
    # issue 24: the summary prints the parameters the method used: the file's, the override, the defaults
    used = run_cli("plan", REF, "--params", tuned, "--param", "step=0.5").stdout.splitlines()[1]
    assert used.startswith("  parameters: k_att 45, k_rep 18, step 0.5, rho0 4, w1 0.4, w2 0.6, sense_radius 1.5")
    assert "apf_window" not in used and "range" not in used  # APF's and OMPL's own are not APFA*'s
    rrt = run_cli("plan", REF, "--method", "astar").stdout.splitlines()[1]
    assert rrt == "  parameters: max_pitch_deg 45, max_turn_deg 90, raise_pitch 1"
    # a tuned file whose planner a categorical factor chose plans with that method (--method may only agree)
    chosen = tmp_path / "chosen.yaml"
    chosen.write_text(yaml.safe_dump({"params": {"planner": "astar", "max_turn_deg": 80.0}}))
    assert run_cli("plan", REF, "--params", chosen).stdout.startswith("A*: ok")
    assert run_cli("plan", REF, "--params", chosen, "--method", "astar").stdout.startswith("A*: ok")
    assert_input_error(run_cli("plan", REF, "--params", chosen, "--method", "apfa"),
                       "--method apfa", "chosen.yaml", "astar", "params.planner")


def test_plan_params_plans_with_the_method_the_campaign_fixed(tmp_path):
    """Issue 34 ("the planner the file names"): a tuned file whose campaign fixed the method
    (provenance.fixed.method, as every campaign tuning one planner writes it) plans with that method, not
    APFA* at its defaults; an explicit --method that disagrees is exit 2 naming both."""
    tuned = tmp_path / "tuned.yaml"
    tuned.write_text(yaml.safe_dump({"params": {"max_turn_deg": 80.0},
                                     "provenance": {"fixed": {"workshop": "w.yaml", "method": "astar"}}}))
    out = json.loads(run_cli("plan", REF, "--params", tuned, "--format", "json").stdout)
    assert out["method"] == "astar" and out["params"]["max_turn_deg"] == 80.0
    assert_input_error(run_cli("plan", REF, "--params", tuned, "--method", "apf"),
                       "--method apf", "tuned.yaml", "astar", "provenance.fixed.method")
    # the committed RRT* campaign's file: RRT* with its tuned range, goal bias and rewire factor
    pytest.importorskip("ompl")
    committed = ROOT / "reports" / "rrtstar-ccd" / "tuned.yaml"
    written = yaml.safe_load(committed.read_text())
    out = json.loads(run_cli("plan", REF, "--params", committed, "--format", "json").stdout)
    assert out["method"] == written["provenance"]["fixed"]["method"] == "rrtstar"
    assert {k: out["params"][k] for k in written["params"]} == written["params"]


def test_param_the_method_does_not_read_is_refused(tmp_path):
    """Issue 34: --param range=3 for APFA* (which has no range) is refused like an unknown name, and a tuned
    file's parameter the method does not read (a categorical campaign's, tuned for another level) is said."""
    assert_input_error(run_cli("plan", REF, "--param", "range=3"), "--param", "unknown parameter 'range'", "apfa")
    assert_input_error(run_cli("plan", REF, "--method", "astar", "--param", "k_att=3"),
                       "unknown parameter 'k_att' for astar")
    assert run_cli("plan", REF, "--method", "astar", "--param", "energy_turn_weight=2").returncode == 0
    chosen = tmp_path / "chosen.yaml"
    chosen.write_text(yaml.safe_dump({"params": {"planner": "astar", "k_att": 20.0}}))
    done = run_cli("plan", REF, "--params", chosen)
    assert done.returncode == 0 and done.stdout.startswith("A*: ok")
    assert done.stderr == f"warning: {chosen}: params.k_att: astar does not read it (ignored)\n"


def test_no_path_exits_3_with_json(write_yaml):
    walls = [{"name": "wall", "min": [5, 0, 0], "max": [5.5, 10, 6]}]
    ws = write_yaml(small_workshop(obstacles=walls))
    proc = run_cli("plan", ws, "--method", "astar", "--format", "json")
    assert proc.returncode == 3
    assert json.loads(proc.stdout)["status"] == "no_path"


BAD_WORKSHOPS = [
    ({"colour": "red"}, "colour: unknown key"),
    ({"bounds": None}, "bounds"),
    ({"bounds": {"min": [0, 0, 0], "max": [10, 0, 6]}}, "bounds: min >= max on axis y"),
    ({"resolution": 0}, "resolution"),
    ({"resolution": -0.5}, "resolution"),
    ({"uav": {"radius": 0}}, "uav.radius"),
    ({"obstacles": [{"name": "far", "min": [8, 8, 0], "max": [12, 9, 2]}]},
     "obstacles[0] ('far'): lies outside the bounds"),
    ({"start": [11, 1, 1]}, "start"),
    ({"goal": [9, 9, -1]}, "goal"),
    ({"start": [5, 5, 2]}, "start: (5.0, 5.0, 2.0) lies inside inflated obstacle 'block'"),
    ({"goal": [4.1, 5, 4.2]}, "inflated obstacle 'block'"),  # inside the clearance zone above it
    ({"resolution": 0.001}, "max_voxels"),
]


@pytest.mark.parametrize("over,needle", BAD_WORKSHOPS)
def test_bad_workshops(write_yaml, over, needle):
    data = small_workshop(**over)
    if over.get("bounds", 1) is None:
        del data["bounds"]
    path = write_yaml(data, "shop.yaml")
    assert_input_error(run_cli("plan", path), "shop.yaml", needle)


@pytest.mark.parametrize("args,needle", [
    (["--method", "dijkstra"], "method: unknown method 'dijkstra'"),
    (["--param", "gain=3"], "unknown parameter 'gain'"),
    (["--param", "step=fast"], "'step' must be a number"),
    (["--param", "step=0"], "'step' = 0.0 is out of range"),
    (["--param", "k_att=-5"], "'k_att'"),
    (["--start", "1,2"], "--start"),
    (["--goal", "30,2,2"], "goal"),
    (["--params", "missing.yaml"], "missing.yaml: file not found"),
])
def test_bad_options(args, needle):
    assert_input_error(run_cli("plan", REF, *args), needle)


def test_missing_and_non_yaml_files(write_yaml):
    assert_input_error(run_cli("plan", "nowhere.yaml"), "nowhere.yaml: file not found")
    bad = write_yaml("name: [unclosed", "broken.yaml")
    assert_input_error(run_cli("plan", bad), "broken.yaml: not valid YAML")


def test_bad_params_file(write_yaml):
    f = write_yaml({"params": {"k_att": "high"}}, "tuned.yaml")
    assert_input_error(run_cli("plan", REF, "--params", f), "tuned.yaml: params", "'k_att'")


def test_plan_with_a_schedule_flies_the_flights_own_gains(tmp_path):
    """Issue 36: `plan --params tuned.yaml` with a `schedule:` section computes the flight's features, flies the
    gains they look up (checked against a bilinear interpolation made here), and says so in one line."""
    import itertools

    from planner import load_workshop
    from planner.features import flight_features

    grid = {"distance_m": [10.0, 15.0, 20.0, 25.0, 30.0], "clutter": [0.0, 0.1, 0.2, 0.3, 0.4]}
    table = [{"features": {"distance_m": d, "clutter": c}, "params": {"step": 0.2 + 0.02 * d + c, "k_rep": 6 + 60 * c,
                                                                      "planner": "apfa" if d < 22 else "astar"},
              "desirability": 0.8} for d, c in itertools.product(grid["distance_m"], grid["clutter"])]
    tuned = tmp_path / "tuned.yaml"
    tuned.write_text(yaml.safe_dump({"params": {"step": 0.7}, "schedule": {
        "features": ["distance_m", "clutter"], "grid": grid, "table": table}}))
    start, goal = [1, 2, 2], [15.0, 12.0, 4.0]
    z = flight_features(load_workshop(REF), start, goal)
    assert 15 < z["distance_m"] < 20 and 0 < z["clutter"] < 0.4  # inside the grid: plain bilinear weights
    proc = run_cli("plan", REF, "--params", tuned, "--start", "1,2,2", "--goal", "15,12,4", "--format", "json")
    assert proc.returncode == 0, proc.stderr
    out = json.loads(proc.stdout)
    # both gains are linear in each feature, so the bilinear interpolation is the formula itself
    assert out["params"]["step"] == pytest.approx(0.2 + 0.02 * z["distance_m"] + z["clutter"], abs=1e-9)
    assert out["params"]["k_rep"] == pytest.approx(6 + 60 * z["clutter"], abs=1e-9)
    assert out["method"] == "apfa"  # nearest distance level 15 or 20: below 22
    note = proc.stderr.strip().splitlines()
    assert len(note) == 1 and note[0].startswith(f"note: {tuned}: scheduled gains for the flight (distance_m=")
    far = run_cli("plan", REF, "--params", tuned, "--start", "1,2,2", "--goal", "19,28,9")  # 32.4 m: past the grid
    assert far.returncode == 0 and far.stdout.startswith("A*: ok")
    assert "clamped to the schedule's grid: distance_m 32.39 -> 30" in far.stderr


def test_plan_several_flights(tmp_path):
    """Issue 40: a workshop with flights plans them together; --multi chooses CBS, --order the priorities."""
    from tests.test_multi import _team_map
    (tmp_path / "team.yaml").write_text(yaml.safe_dump(_team_map(3, 2)))
    out = {}
    for extra in ([], ["--multi", "cbs"], ["--order", "1,0"]):
        proc = run_cli("plan", tmp_path / "team.yaml", "--format", "json", *extra)
        assert proc.returncode == 0, proc.stderr
        out[tuple(extra)] = json.loads(proc.stdout)
    assert out[()]["mode"] == "prioritised" and out[("--multi", "cbs")]["mode"] == "cbs"
    assert out[("--order", "1,0")]["order"] == [1, 0]
    for o in out.values():
        assert len(o["flights"]) == 2 and o["status"] == "ok" and "world" in o
        assert {"makespan_s", "sum_of_arrivals_s", "min_separation_m", "failures"} <= set(o["metrics"])
        assert all(len(f["times"]) == len(f["path"]) for f in o["flights"])
    text = run_cli("plan", tmp_path / "team.yaml")
    assert text.returncode == 0 and "min separation" in text.stdout and "uav-2" in text.stdout


def test_plan_several_flights_refusals_and_figure(tmp_path):
    """Issue 40: --multi and --order need a workshop's flights (and no --start/--goal); the team plans with
    SIPP-A*, so another --method or a --param is refused, as is an order for CBS; --plot draws every flight."""
    from tests.test_multi import _team_map
    (tmp_path / "team.yaml").write_text(yaml.safe_dump(_team_map(3, 2)))
    team = tmp_path / "team.yaml"
    assert_input_error(run_cli("plan", REF, "--multi", "cbs"), "--multi", "declares no flights")
    assert_input_error(run_cli("plan", REF, "--order", "1,0"), "--order", "declares no flights")
    assert_input_error(run_cli("plan", team, "--start", "0.25,2.25,0.75", "--goal", "5.75,2.25,0.75", "--multi",
                               "cbs"), "--multi", "not a --start/--goal flight")
    assert_input_error(run_cli("plan", team, "--method", "apfa"), "--method apfa", "SIPP-A*")
    assert_input_error(run_cli("plan", team, "--param", "step=0.5"), "--param", "no planner parameters")
    assert_input_error(run_cli("plan", team, "--multi", "cbs", "--order", "1,0"), "--order", "CBS")
    png = tmp_path / "team.png"
    proc = run_cli("plan", team, "--method", "astar", "--plot", png)
    assert proc.returncode == 0, proc.stderr
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
