"""Hostile but fair input, through the command line: one line naming file and field, exit 2,
no traceback, and nothing on disk changed.

Issue 23's items, each with a test that failed before its fix, live beside the module they concern; each
test's docstring names its item:

==========  ==================================================================================
item        tests
==========  ==================================================================================
1, 3        test_hostile_names.py: hostile names through run and compare, file_stem
2, 16       test_hostile_names.py: manifests outside the folder or of the wrong shape, outputs
            read back in the wrong shape
4           test_report.py: SIGKILL while drawing; test_executors.py: every pool's initializer
5           test_terms.py (the rank check, the bound), test_design.py (`rsm-tune design` of large designs)
6, 9        test_runner.py: Dask timeouts; a target's KeyboardInterrupt, a real SIGINT
7           test_analysis.py: claims on a negative response, a zero base, extrapolation
8           test_confirm.py, test_tuning.py: commands that make runs refuse a changed campaign
10          test_modelfit.py: a ridge, a plane, no stationary point at 1e15
11          test_validation.py, test_tuning.py, test_study.py: random scenarios without a sampler
12          test_tuning.py: the whole tuners file checked before any run
13, 14, 15  test_store.py: a full disk, a read-only folder, a dropped column, a renumbered run
17          test_executors.py: one dying pool worker, the others quiet
minor       test_specfile.py, test_validation.py, test_tuning.py
==========  ==================================================================================
"""
import hashlib
import json

import pytest
import yaml

from tests.campaign_helpers import toy_campaign
from tests.conftest import EXPERIMENTS, assert_input_error, run_cli


def _tree(folder):
    return {p.relative_to(folder).as_posix(): hashlib.sha256(p.read_bytes()).hexdigest()
            for p in sorted(folder.rglob("*")) if p.is_file() and p.name != ".lock"}


def _spec(tmp_path):
    return yaml.safe_load(toy_campaign(tmp_path).read_text())


def _nested(d, dotted, value):
    keys = dotted.split(".")
    for k in keys[:-1]:
        d = d.setdefault(k, {})
    d[keys[-1]] = value


CAMPAIGN_CASES = [
    ("design.alpha", True, "design.alpha"),
    ("design.alpha", float("nan"), "design.alpha"),
    ("design.alpha", float("inf"), "design.alpha"),
    ("design.center", -1, "design.center"),
    ("design.center", [-3, 1], "design.center"),
    ("optimize.ranges", {"x": [0.9, 0.8]}, "ranges.x"),
    ("optimize.fixed", {"zz": 1}, "optimize.fixed: unknown factor 'zz'"),
    ("optimize.goals", {"nope": "min"}, "optimize.goals: unknown response 'nope'"),
    ("optimize.goals", {"out": "sideways"}, "goals.out"),
    ("responses", [{"name": "out", "goal": "target"}], "a target goal needs a target value"),
    ("responses", [{"name": "out", "goal": "maximize", "lower": 5, "upper": 1}], "lower limit 5"),
    ("responses", [{"name": "out", "transform": "cube"}], "unknown transform 'cube'"),
    ("factors", [{"name": "x^2", "low": 0, "high": 1}, {"name": "y", "low": 0, "high": 1}], "'^' is reserved"),
    ("factors", [{"name": "a:b", "low": 0, "high": 1}, {"name": "y", "low": 0, "high": 1}], "':' is reserved"),
    ("factors", [{"name": "status", "low": 0, "high": 1}, {"name": "y", "low": 0, "high": 1}], "reserved"),
    ("factors", [{"name": "run_id", "low": 0, "high": 1}, {"name": "y", "low": 0, "high": 1}], "reserved"),
    ("factors", [{"name": "Intercept", "low": 0, "high": 1}, {"name": "y", "low": 0, "high": 1}], "reserved"),
    ("factors", [{"name": "x", "low": 0, "high": 1}, {"name": "x_coded", "low": 0, "high": 1}], "reserved"),
    ("factors", [{"name": "x", "low": float("nan"), "high": 1}, {"name": "y", "low": 0, "high": 1}], "finite"),
    ("factors", [{"name": f"x{i}", "low": 0, "high": 1} for i in range(20)], "exceed max_runs"),
    ("design.center", 10_000_000, "exceed max_runs"),
    ("timeout_s", float("inf"), "timeout_s"),
]


@pytest.mark.parametrize("field,value,needle", CAMPAIGN_CASES, ids=[f"{c[0]}={c[1]!r}"[:40] for c in CAMPAIGN_CASES])
def test_bad_campaign_fields(tmp_path, field, value, needle):
    spec = _spec(tmp_path)
    _nested(spec, field, value)
    path = tmp_path / "bad.yaml"
    path.write_text(yaml.safe_dump(spec, sort_keys=False))
    assert_input_error(run_cli("run", path, "--quiet"), "bad.yaml", needle)
    assert not (tmp_path / "out").exists()


def test_unreadable_yaml_files(tmp_path):
    (tmp_path / "latin.yaml").write_bytes(b"name: caf\xe9\n")
    assert_input_error(run_cli("run", tmp_path / "latin.yaml"), "latin.yaml", "not UTF-8")
    (tmp_path / "deep.yaml").write_text("name: " + "[" * 100_000 + "]" * 100_000 + "\n")
    assert_input_error(run_cli("design", tmp_path / "deep.yaml"), "deep.yaml", "nested too deeply")
    lines = ["a0: &a0 [1, 1, 1, 1, 1, 1, 1, 1, 1]"]
    lines += [f"a{i}: &a{i} [" + ", ".join([f"*a{i - 1}"] * 9) + "]" for i in range(1, 10)]
    (tmp_path / "bomb.yaml").write_text("\n".join(lines) + "\n")
    assert_input_error(run_cli("run", tmp_path / "bomb.yaml"), "bomb.yaml", "more than 100,000 YAML nodes")
    (tmp_path / "p.yaml").write_bytes(b"params: {k_att: 1}\n\xff\n")
    assert_input_error(run_cli("plan", EXPERIMENTS / "workshop.yaml", "--params", tmp_path / "p.yaml"), "p.yaml")


def test_output_paths_that_cannot_be_used(tmp_path):
    (tmp_path / "afile").write_text("x")
    for output, needle in (("afile", "is a file"), ("afile/sub", "lies under a file"),
                           ("/proc/rsm-tune-test", "cannot write"), ("a\0b", "NUL byte")):
        path = toy_campaign(tmp_path, "o.yaml", output=output)
        assert_input_error(run_cli("run", path, "--quiet"), "output", needle)


def test_damaged_store_and_outputs_are_kept(tmp_path):
    path = toy_campaign(tmp_path)
    assert run_cli("run", path, "--quiet").returncode == 0
    out = tmp_path / "out"
    (out / "analysis.json").write_text("{broken")
    before = _tree(out)  # the damaged folder, before the command that must leave it as it is
    assert_input_error(run_cli("report", out), "analysis.json", "damaged")
    assert _tree(out) == before
    (out / "optimum.json").write_text("[1, 2")
    before = _tree(out)
    assert_input_error(run_cli("confirm", out), "optimum.json", "damaged")
    assert _tree(out) == before
    (out / "runs.sqlite").write_bytes((out / "runs.sqlite").read_bytes()[:500])
    before = _tree(out)
    for args in (("run", path, "--quiet"), ("analyze", out), ("report", out)):
        assert_input_error(run_cli(*args), "runs.sqlite", "damaged run store")
        assert _tree(out) == before, args


def test_a_dropped_runs_table_is_not_recreated(tmp_path):
    import sqlite3
    path = toy_campaign(tmp_path)
    assert run_cli("run", path, "--quiet").returncode == 0
    con = sqlite3.connect(tmp_path / "out" / "runs.sqlite")
    con.execute("DROP TABLE runs")
    con.commit()
    con.close()
    before = _tree(tmp_path / "out")
    assert_input_error(run_cli("report", tmp_path / "out"), "runs table is missing")
    assert _tree(tmp_path / "out") == before


def test_bad_csv_and_analysis_options(tmp_path):
    rows = "x,y,out\n0,0,1\n1,0,inf\n0,1,2\n1,1,3\n-1,0,2\n0,-1,1\n-1,-1,1\n1,-1,2\n-1,1,0\n0,0,1.1\n"
    (tmp_path / "d.csv").write_text(rows)
    base = ("analyze", tmp_path / "d.csv", "--factor", "x", "--factor", "y", "--response", "out")
    assert_input_error(run_cli(*base), "d.csv", "column 'out' row 2: infinite value inf")
    (tmp_path / "d.csv").write_text(rows.replace("1,0,inf", "1,0,2"))
    assert_input_error(run_cli(*base, "--alpha", "5"), "--alpha: must lie strictly between 0 and 1")
    assert_input_error(run_cli(*base, "--alpha", "nan"), "--alpha: ")
    assert_input_error(run_cli("analyze", tmp_path / "d.csv", "--factor", "x:nan:90", "--factor", "y",
                               "--response", "out"), "--factor x", "finite")
    assert_input_error(run_cli("analyze", tmp_path / "d.csv", "--factor", "x", "--factor", "y",
                               "--response", "x"), "'x' is both a factor and the response")


WORKSHOP_CASES = [
    (("bounds", "max"), [float("nan"), 30, 15], "bounds.max[0]"),
    (("bounds", "max"), [float("inf"), 30, 15], "bounds.max[0]"),
    (("resolution",), float("inf"), "resolution"),
    (("altitude", "min"), float("nan"), "altitude.min"),
]


@pytest.mark.parametrize("keys,value,needle", WORKSHOP_CASES)
def test_non_finite_workshop_values(tmp_path, keys, value, needle):
    ws = yaml.safe_load((EXPERIMENTS / "workshop.yaml").read_text())
    d = ws
    for k in keys[:-1]:
        d = d[k]
    d[keys[-1]] = value
    (tmp_path / "w.yaml").write_text(yaml.safe_dump(ws))
    assert_input_error(run_cli("plan", tmp_path / "w.yaml"), "w.yaml", needle)


def test_obstacle_errors_speak_of_their_shape(tmp_path):
    ws = yaml.safe_load((EXPERIMENTS / "workshop.yaml").read_text())
    i = next(i for i, o in enumerate(ws["obstacles"]) if "center" in o)
    ws["obstacles"][i]["radius"] = -0.4
    ws["obstacles"][0]["clearance"] = float("inf")
    (tmp_path / "w.yaml").write_text(yaml.safe_dump(ws))
    assert_input_error(run_cli("plan", tmp_path / "w.yaml"), "obstacles[0].clearance")
    ws["obstacles"][0]["clearance"] = 0.5
    (tmp_path / "w.yaml").write_text(yaml.safe_dump(ws))
    assert_input_error(run_cli("plan", tmp_path / "w.yaml"), f"obstacles[{i}].radius", "greater than 0")


def test_plot_paths(tmp_path):
    assert_input_error(run_cli("plan", EXPERIMENTS / "workshop.yaml", "--plot", tmp_path), "--plot", "folder")
    assert not (tmp_path.parent / f"{tmp_path.name}.png").exists()
    assert_input_error(run_cli("plan", EXPERIMENTS / "workshop.yaml", "--plot", "/proc/x.png"), "--plot")


def _study(tmp_path, **over):
    spec = {"name": "c", "workshop": str(EXPERIMENTS / "workshop.yaml"),
            "arms": [{"name": "a", "method": "apfa"}, {"name": "b", "method": "astar"}],
            "scenarios": [{"name": "s", "start": [1, 2, 2], "goal": [19, 28, 9]}],
            "metrics": ["length_m"], "output": "cmp"}
    spec.update(over)
    path = tmp_path / "c.yaml"
    path.write_text(yaml.safe_dump(spec, sort_keys=False))
    return path


@pytest.mark.parametrize("over,needle", [
    ({"arms": [{"name": "a", "method": "apfa"}, {"name": "b", "method": "dijkstra"}]}, "unknown method 'dijkstra'"),
    ({"metrics": ["lenght"]}, "'lenght' is not among the target's responses"),
    ({"workshop": "nowhere.yaml"}, "nowhere.yaml: file not found"),
    ({"arms": [{"name": "a", "method": "apfa"}, {"name": "b", "method": "astar", "params": {"k_att": -5}}]},
     "k_att"),
    ({"scenarios": [{"name": "s", "start": [3, 5, 1.5], "goal": [19, 28, 9]}]}, "inside inflated obstacle"),
    ({"scenarios": {"random": {"count": 1_000_000_000}}}, "scenarios.random.count"),
])
def test_compare_validates_every_run_before_running(tmp_path, over, needle):
    assert_input_error(run_cli("compare", _study(tmp_path, **over), "--quiet"), "c.yaml", needle)
    assert not (tmp_path / "cmp").exists()


def test_bad_dask_addresses_are_one_line(tmp_path):
    path = toy_campaign(tmp_path)
    assert_input_error(run_cli("run", path, "--executor", "dask", "--address", "not an address", "--quiet"),
                       "executor.address", "cannot reach a Dask scheduler")


def test_extra_values_are_bounded(tmp_path):
    path = toy_campaign(tmp_path, target="toy_targets:many_keys")
    assert run_cli("run", path, "--quiet").returncode == 0
    import sqlite3
    con = sqlite3.connect(tmp_path / "out" / "runs.sqlite")
    stored = [json.loads(r[0]) for r in con.execute("SELECT responses FROM runs")]
    con.close()
    assert all("out" in r and len(r) == 1 + 64 for r in stored)


def test_malformed_json_in_the_store_is_an_input_error(tmp_path):
    import sqlite3
    path = toy_campaign(tmp_path)
    assert run_cli("run", path, "--quiet").returncode == 0
    out = tmp_path / "out"
    con = sqlite3.connect(out / "runs.sqlite")
    con.execute("UPDATE runs SET responses = '{oops' WHERE run_id = 3")
    con.commit()
    con.close()
    before = _tree(out)  # the damaged folder, before the command that must leave it as it is
    assert_input_error(run_cli("analyze", out), "runs.sqlite", "damaged run store", "responses")
    assert _tree(out) == before
    con = sqlite3.connect(out / "runs.sqlite")
    con.execute("UPDATE meta SET value = 'not json' WHERE key = 'campaign'")
    con.commit()
    con.close()
    before = _tree(out)
    for args in (("report", out), ("analyze", out), ("optimize", out)):
        assert_input_error(run_cli(*args), "runs.sqlite", "damaged run store", "meta 'campaign'")
        assert _tree(out) == before, args
