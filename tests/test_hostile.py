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
import math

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
    ("responses", [{"name": "out", "bounds": [1, 0]}], "bounds: expected [LO, HI]"),
    ("responses", [{"name": "out", "bounds": [0, 1], "transform": "logit:0:2"}], "disagree"),
    ("responses", [{"name": "out", "transform": "logit:0"}], "logit:LO:HI"),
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


# ---- the newer interfaces: export, worlds, meshes and maps, constraints, categorical levels, seeds ----
# Each case failed before its fix (an exit 1 with a traceback, numpy's warnings on stderr, minutes of work or
# gigabytes asked for, or an export whose comment line broke into the YAML); none may write anything.

def _refused(tmp_path, argv, *needles):
    """``argv`` (run in ``tmp_path``) exits 2 with one line naming every needle, and writes nothing there or
    beside it."""
    before, beside = _tree(tmp_path), sorted(p.name for p in tmp_path.parent.iterdir())
    assert_input_error(run_cli(*argv, cwd=tmp_path), *needles)
    assert _tree(tmp_path) == before
    assert sorted(p.name for p in tmp_path.parent.iterdir()) == beside


HUGE = "9" * 400  # a YAML integer that no float holds: float() raises OverflowError
EXPORT_CASES = [
    ("params: {range: " + HUGE + "}\n", "moveit", "params.range: expected a finite number"),
    ("params: {range: " + HUGE + "}\n", "json", "params.range: expected a finite number"),
    ('params: {range: 1.0}\nprovenance: {campaign: "x\\nplanner_configs: {evil: 1}"}\n', "ros2",
     "provenance.campaign: expected one line of text"),
    ("params: {range: 1.0}\nprovenance: {campaign_hash: {a: 1}}\n", "json", "provenance.campaign_hash"),
    ("params: {max_iterations: 1.0e+300}\nprovenance: {fixed: {method: rrtstar}}\n", "moveit",
     "params.max_iterations: expected a whole number from 1 to 4,294,967,295"),
]


@pytest.mark.parametrize("text,to,needle", EXPORT_CASES, ids=[f"export{i}" for i in range(len(EXPORT_CASES))])
def test_hostile_tuned_files_are_refused_by_export(tmp_path, text, to, needle):
    (tmp_path / "tuned.yaml").write_text(text)
    _refused(tmp_path, ["export", tmp_path / "tuned.yaml", "--to", to], "tuned.yaml", needle)


def test_an_export_output_name_with_a_nul_byte(tmp_path):
    (tmp_path / "tuned.yaml").write_text("params: {range: 1.0}\n")
    _refused(tmp_path, ["export", tmp_path / "tuned.yaml", "--to", "json", "-o", "a\0b"], "--output", "NUL byte")


def test_a_params_file_with_an_integer_beyond_any_float(tmp_path):
    (tmp_path / "p.yaml").write_text("params: {k_att: " + HUGE + "}\n")
    _refused(tmp_path, ["plan", EXPERIMENTS / "workshop.yaml", "--params", tmp_path / "p.yaml"],
             "p.yaml", "parameter 'k_att' = inf is out of range")


def _sdf(models: str) -> str:
    return f'<?xml version="1.0"?><sdf version="1.6"><world name="w">{models}</world></sdf>'


def _box(pose="0 0 0 0 0 0", size="1 1 1", inner=""):
    return (f'<model name="m"><pose>{pose}</pose>{inner}<link name="l"><collision name="c"><geometry><box>'
            f'<size>{size}</size></box></geometry></collision></link></model>')


_CUBE = "".join(f"v {x} {y} {z}\n" for x in (0, 1) for y in (0, 1) for z in (0, 1)) + "".join(
    f"f {a} {b} {c}\n" for a, b, c in [(1, 2, 4), (1, 4, 3), (5, 7, 8), (5, 8, 6), (1, 5, 6), (1, 6, 2),
                                       (3, 4, 8), (3, 8, 7), (1, 3, 7), (1, 7, 5), (2, 6, 8), (2, 8, 4)])
_MESH = ('<model name="m"><link name="l"><collision name="c"><geometry><mesh><uri>c.obj</uri><scale>{}</scale>'
         '</mesh></geometry></collision></link></model>')
_MAP = "image: m.pgm\nresolution: {}\norigin: {}\n"
WORLD_CASES = [  # (files, the file planned, needles): numbers whose products overflow, images too large
    ({"w.world": _sdf(_box(pose="1e308 1e308 1e308 0 0 0"))}, "w.world", ["model 'm'", "<pose>", "+-1e+09"]),
    ({"w.world": _sdf(_box(size="1e300 1 1"))}, "w.world", ["collision 'c'", "box <size>", "+-1e+09"]),
    ({"w.world": _sdf(_MESH.format("1e300 1e300 1e300")), "c.obj": _CUBE}, "w.world", ["mesh <scale>", "+-1e+09"]),
    ({"c.obj": _CUBE.replace("v 1 1 1", "v 1e308 1e308 1e308")}, "c.obj", ["c.obj", "vertices beyond +-1e+09"]),
    ({"map.yaml": _MAP.format(HUGE, "[0, 0, 0]"), "m.pgm": b"P5\n2 2\n255\n\0\0\0\0"}, "map.yaml",
     ["map.yaml", "resolution: must be a positive number"]),
    ({"map.yaml": _MAP.format(0.1, "[1.0e+308, 0, 0]"), "m.pgm": b"P5\n2 2\n255\n\0\0\0\0"}, "map.yaml",
     ["map.yaml", "origin: must be [x, y, yaw]"]),
    # a header claims the size: a million squared (Pillow's bomb error), 10,000 squared (its warning) and 8,000
    # squared (ours); none is read past its header
    ({"map.yaml": _MAP.format(0.1, "[0, 0, 0]"), "m.pgm": b"P5\n1000000 1000000\n255\n\0"}, "map.yaml",
     ["m.pgm", "more than 50,000,000 pixels"]),
    ({"map.yaml": _MAP.format(0.1, "[0, 0, 0]"), "m.pgm": b"P5\n10000 10000\n255\n\0"}, "map.yaml",
     ["m.pgm", "more than 50,000,000 pixels"]),
    ({"map.yaml": _MAP.format(0.1, "[0, 0, 0]"), "m.pgm": b"P5\n8000 8000\n255\n\0"}, "map.yaml",
     ["m.pgm", "8,000 x 8,000 pixels, more than 50,000,000"]),
]


@pytest.mark.parametrize("files,planned,needles", WORLD_CASES, ids=[f"world{i}" for i in range(len(WORLD_CASES))])
def test_hostile_worlds_meshes_and_maps(tmp_path, files, planned, needles):
    for name, content in files.items():
        (tmp_path / name).write_bytes(content if isinstance(content, bytes) else content.encode())
    _refused(tmp_path, ["plan", tmp_path / planned, "--start", "1,1,1", "--goal", "2,2,1"], *needles)


def test_repeated_obstacles_are_refused_before_they_are_rasterised(tmp_path):
    from tests.conftest import small_workshop

    ws = small_workshop()
    del ws["obstacles"]
    box = "{name: b, min: [4, 3, 0], max: [6, 7, 4]}"
    (tmp_path / "many.yaml").write_text(yaml.safe_dump(ws) + f"obstacles: [&o {box}" + ", *o" * 10_000 + "]\n")
    _refused(tmp_path, ["plan", tmp_path / "many.yaml"], "many.yaml", "obstacles: 10,001 entries, more than 10,000")
    # four copies of one box on a 38,400-cell grid: their nearest-obstacle lists would outgrow max_voxels
    (tmp_path / "copies.yaml").write_text(yaml.safe_dump({**ws, "max_voxels": 40_000}) + f"obstacles: [&o {box}"
                                          + ", *o" * 3 + "]\n")
    _refused(tmp_path, ["plan", tmp_path / "copies.yaml", "--method", "astar"], "copies.yaml",
             "obstacles: 4 obstacle rows would visit up to", "over the budget max_voxels = 40,000")


_F2 = [{"name": "x", "low": -1, "high": 1}, {"name": "y", "low": -1, "high": 1}]
_OPTIMAL = {"type": "optimal", "runs": 10, "model": "quadratic"}
_F5 = [{"name": f"x{i}", "low": -1, "high": 1} for i in range(5)]
# k planes meet at a vertex: s of the 40 constraints and k - s of the 10 box faces (a factor at one bound)
_VERTEX_TRIES = sum(math.comb(40, s) * math.comb(5, s) * 2 ** (5 - s) for s in range(6))
# the quadratic in x, y and two 50-level factors a, b: 1 + x, y + a, b (49 each) + x^2, y^2 + x:y + x:a, x:b,
# y:a, y:b (49 each) + a:b (49 x 49); a 13-run CCD crossed with the 2,500 level pairs
_TERMS = 1 + 2 + 2 * 49 + 2 + 1 + 4 * 49 + 49 * 49
SPEC_CASES = [  # (the campaign's keys replaced, needles)
    ({"factors": _F2 + [{"name": "c", "levels": [float("nan"), 1.0]}]}, ["factors[2].levels", "finite"]),
    ({"factors": _F2 + [{"name": "c", "levels": [int(HUGE), 1]}]}, ["factors[2].levels", "finite"]),
    ({"factors": _F2 + [{"name": "c", "levels": ["a" * 10_000, "b"]}]}, ["factors[2].levels", "100 printable"]),
    ({"factors": _F2 + [{"name": "c", "levels": ["a\nb", "b"]}]}, ["factors[2].levels", "one line"]),
    ({"design": {**_OPTIMAL, "constraints": ["x <= 1"] * 101}}, ["design.constraints", "at most 100 items"]),
    ({"factors": _F2 + [{"name": c, "levels": [f"l{i}" for i in range(50)]} for c in "ab"]},
     [f"design: the model matrix would have {13 * 50 * 50:,} runs x {_TERMS:,} terms"]),
    ({"factors": _F5, "design": {**_OPTIMAL, "model": "linear", "runs": 30,
                                 "constraints": [f"x0 + {0.01 * (i + 1):g} * x1 <= 3" for i in range(40)]}},
     [f"design.constraints: 40 constraint(s) on 5 factor(s) need {_VERTEX_TRIES:,} plane combinations"]),
    ({"design": {"seed": -1}}, ["design.seed", "greater than or equal to 0"]),
    ({"design": {"seed": 2 ** 63}}, ["design.seed", "less than or equal to 9223372036854775807"]),
    ({"optimize": {"seed": -1}}, ["optimize.seed"]),
    ({"validation": {"scenarios": {"random": {"count": 3, "seed": -1}}}}, ["validation.scenarios.random.seed"]),
    ({"validation": {"scenarios": [{"name": [1]}]}}, ["validation", "scenarios[0].name: expected text"]),
]


@pytest.mark.parametrize("over,needles", SPEC_CASES, ids=[f"spec{i}" for i in range(len(SPEC_CASES))])
def test_hostile_levels_constraints_seeds_and_scenarios(tmp_path, over, needles):
    toy_campaign(tmp_path, **over)
    _refused(tmp_path, ["design", tmp_path / "toy.yaml"], "toy.yaml", *needles)


@pytest.mark.parametrize("argv", [["optimize", "out", "--seed", "-1"], ["augment", "out", "--optimal", "3",
                                                                      "--seed", str(2 ** 63)]])
def test_seeds_on_the_command_line(tmp_path, argv):
    _refused(tmp_path, argv, "--seed", "must be from 0 to 9,223,372,036,854,775,807")


def test_a_ratio_over_a_zero_base_is_refused_without_numpy_warnings(tmp_path):
    """Every ratio is undefined (the reference's other_time is 0): one line, not numpy's warnings first."""
    path = toy_campaign(tmp_path, scenarios=[{"name": "a", "shift": 0.0}, {"name": "b", "shift": 1.0}],
                        reference={"x": 0.5}, responses=[{"name": "r", "ratio_of": "other_time"}])
    assert_input_error(run_cli("run", path, "--quiet"), "toy.yaml", "r: 0 run(s) with a value")


@pytest.mark.parametrize("argv,needles", [
    (["steepest", "out", "--response", "out", "--goal", "max", "--step-size", "1e308"],
     ["--step-size", "up to 1000 coded units"]),
    (["predict", "out", "--at", "x=1e400,y=0"], ["--at x", "expected a finite number"]),
    (["predict", "out", "--at", "x=nan,y=0"], ["--at x", "expected a finite number"]),
    (["analyze", "out", "--transform", "out=power:nan"], ["transform", "'power:nan'", "non-zero number"]),
    (["analyze", "out", "--transform", "out=power:1e400"], ["transform", "non-zero number from -10 to 10"]),
    (["analyze", "out", "--transform", "out=power:0"], ["transform", "log is the power 0"]),
    (["recentre", "out", "--at", "optimum", "--out", "a\0b.yaml"], ["--out", "NUL byte"]),
])
def test_hostile_numbers_on_a_campaign_folder(toy_run, argv, needles):
    """Each was an exit 1 (OverflowError, ZeroDivisionError, ValueError) or a NaN prediction with warnings."""
    out = toy_run[1]
    _refused(out.parent, argv, *needles)


_DEEP = "[" * 100_000 + "]" * 100_000  # JSON nested beyond Python's stack: json.loads raises RecursionError


def _deep_store(out, sql):
    import sqlite3
    con = sqlite3.connect(out / "runs.sqlite")
    con.execute(sql, (_DEEP,))
    con.commit()
    con.close()


@pytest.mark.parametrize("damage,argv,needles", [
    (lambda out: (out / "analysis.json").write_text(_DEEP), ["report", "out"], ["analysis.json", "damaged"]),
    (lambda out: (out / "manifest.json").write_text(_DEEP), ["report", "out"], ["manifest.json", "damaged"]),
    (lambda out: _deep_store(out, "UPDATE meta SET value = ? WHERE key = 'campaign'"), ["analyze", "out"],
     ["runs.sqlite", "meta 'campaign' is not JSON"]),
    (lambda out: _deep_store(out, "UPDATE runs SET responses = ? WHERE run_id = 3"), ["analyze", "out"],
     ["runs.sqlite", "a run's responses is not JSON"]),
])
def test_json_nested_too_deeply_is_damage(toy_run, damage, argv, needles):
    """Each was an exit 1 (RecursionError); the file is kept as it is."""
    damage(toy_run[1])
    _refused(toy_run[1].parent, argv, *needles)


@pytest.mark.parametrize("over,argv,needles", [
    ({"max_voxels": 10 ** 12, "resolution": 0.002}, [], ["w.yaml", "max_voxels", "less than or equal to 200000000"]),
    ({"obstacles": [{"world": "w.world", "model_path": ["a\0b"]}]}, [],
     ["w.yaml", "obstacles[0].model_path[0]", "NUL byte"]),
    ({"obstacles": [{"mesh": "a\0b.stl"}]}, [], ["w.yaml", "obstacles[0]", "NUL byte"]),
    ({}, ["--model-path", "a\0b"], ["--model-path", "NUL byte"]),
])
def test_workshop_budgets_and_names(tmp_path, over, argv, needles):
    """max_voxels = 10^12 asked numpy for 70 GB (MemoryError, exit 1); a NUL in a path was pathlib's ValueError."""
    from tests.conftest import small_workshop

    (tmp_path / "w.yaml").write_text(yaml.safe_dump(small_workshop(**over)))
    _refused(tmp_path, ["plan", tmp_path / "w.yaml", "--method", "astar", *argv], *needles)


def test_a_nul_byte_in_a_path_value(tmp_path):
    """pathlib's ValueError (exit 1) when a fixed value, a scenario's file or a comparison's workshop held a NUL."""
    toy_campaign(tmp_path, fixed={"workshop": "a\0b.yaml"})
    _refused(tmp_path, ["design", tmp_path / "toy.yaml"], "toy.yaml", "fixed.workshop: the path holds a NUL byte")
    toy_campaign(tmp_path, scenarios=[{"name": "s", "map_file": "x\0y"}])
    _refused(tmp_path, ["design", tmp_path / "toy.yaml"], "toy.yaml", "scenarios[0].map_file: the path holds a NUL")
    _study(tmp_path, workshop="a\0b.yaml")
    _refused(tmp_path, ["compare", tmp_path / "c.yaml", "--quiet"], "c.yaml: workshop: the path holds a NUL byte")


def test_held_out_and_compared_points_of_hostile_numbers(tmp_path):
    """A tuners file's heldout seed was named as `scenarios.random.seed`; a start of 400 digits was OverflowError's
    text without the field."""
    toy_campaign(tmp_path)
    spec = {"name": "t", "campaign": "toy.yaml", "budget": 14, "seeds": [1, 2, 3, 4, 5], "methods": ["rsm", "random"],
            "heldout": {"random": {"count": 3, "seed": -1}}, "output": "tout"}
    (tmp_path / "t.yaml").write_text(yaml.safe_dump(spec))
    _refused(tmp_path, ["tuners", tmp_path / "t.yaml"], "t.yaml", "heldout.random.seed: Input should be greater")
    _study(tmp_path, scenarios=[{"name": "s", "start": [int(HUGE), 2, 2], "goal": [19, 28, 9]}])
    _refused(tmp_path, ["compare", tmp_path / "c.yaml", "--quiet"], "c.yaml", "start: must be three numbers")


@pytest.mark.parametrize("argv", [
    ["design", "{dev}"], ["run", "{fifo}", "--quiet"], ["export", "{dev}", "--to", "json"], ["plan", "{fifo}"],
    ["plan", str(EXPERIMENTS / "workshop.yaml"), "--params", "{dev}"], ["analyze", "{dev}", "--factor", "x",
                                                                       "--response", "y"],
    ["plan", "{stl}", "--start", "1,1,1", "--goal", "2,2,1"],
])
def test_devices_and_pipes_are_not_read(tmp_path, argv):
    """/dev/zero was read until memory ran out (MemoryError, exit 1), a FIFO until someone wrote to it."""
    import os
    fifo, stl = tmp_path / "in.yaml", tmp_path / "in.stl"
    os.mkfifo(fifo)
    os.mkfifo(stl)
    argv = [a.format(dev="/dev/zero", fifo=fifo, stl=stl) for a in argv]
    _refused(tmp_path, argv, "not a regular file (a device or a pipe)")


_F3 = [{"name": f"x{i}", "low": -1, "high": 1} for i in range(3)]
OPTIMAL_CASES = [  # issue 35: (the campaign's keys replaced, needles)
    ({"factors": _F3, "design": {**_OPTIMAL, "runs": 10_000, "grid_levels": 21}},  # item 5
     ["design.runs: 10,000 runs over 9,261 candidate points for 10 model columns exceed the exchange's bound"]),
    ({"design": {**_OPTIMAL, "runs": 6}},  # item 15: saturated
     ["design.runs: 6 runs leave no degree of freedom for error", "needs at least 7 (6 columns and 1 for error)"]),
]


@pytest.mark.parametrize("over,needles", OPTIMAL_CASES, ids=["runs-beyond-the-bound", "saturated"])
@pytest.mark.parametrize("command", ["design", "run"])
def test_an_optimal_design_that_cannot_answer_is_refused_before_its_first_run(tmp_path, over, needles, command):
    """Issue 35 item 5 (10,000 optimal runs of 8 factors gave no answer in 2 minutes) and item 15 (a saturated
    design ran all its runs before the analysis refused it): refused at once, nothing written."""
    toy_campaign(tmp_path, **over)
    _refused(tmp_path, [command, tmp_path / "toy.yaml"] + (["--quiet"] if command == "run" else []), "toy.yaml",
             *needles)


@pytest.mark.parametrize("factor,needles", [
    ({"name": "c", "levels": [1, 1.0]}, ["factors[2].levels", "duplicate level 1.0: the levels 1, 1.0 are one number"]),
    ({"name": "c", "levels": [2, "a", 2.0]}, ["factors[2].levels", "duplicate level 2"]),
    ({"name": "d", "low": 0, "high": 2, "values": [0, 1, 1.0, 2]}, ["factors[2]", "duplicate allowed value 1"]),
])
def test_levels_equal_by_value_are_one_level(tmp_path, factor, needles):
    """Issue 35 item 15: levels [1, 1.0] were two distinct levels (their text differs), and so were the allowed
    values [0, 1, 1.0, 2] of a discrete factor."""
    toy_campaign(tmp_path, factors=_F2 + [factor])
    _refused(tmp_path, ["design", tmp_path / "toy.yaml"], "toy.yaml", *needles)


# ---- issue 35, round three: YAML bombs everywhere, and messages that quote no more than an excerpt ----

def _bomb(levels: int, key: str = "value") -> str:
    """Anchors a0..a{levels}, each a list of nine of the one before: 9**(levels + 1) numbers once expanded,
    then ``key: *a{levels}`` (nothing of it is built until it is used)."""
    lines = ["a0: &a0 [1, 1, 1, 1, 1, 1, 1, 1, 1]"]
    lines += [f"a{i}: &a{i} [" + ", ".join([f"*a{i - 1}"] * 9) + "]" for i in range(1, levels + 1)]
    return "\n".join(lines) + f"\n{key}: *a{levels}\n"


def test_alias_bombs_in_a_map_and_a_params_file(tmp_path):
    """Issue 35 item 3: a map YAML and a --params file were read with plain yaml.safe_load, so an alias bomb
    was built, and the message then quoted the whole expanded value (megabytes; a nine-level bomb never
    finished). Both go through the planner's bounded reader, as campaign files go through rsm-tune's."""
    bomb = _bomb(6)  # 9**7 numbers: beyond the planner's 1,000,000 nodes
    (tmp_path / "map.yaml").write_text("image: m.png\nresolution: 0.1\n" + bomb.replace("value:", "origin:"))
    _refused(tmp_path, ["plan", tmp_path / "map.yaml"], "map.yaml", "more than 1,000,000 YAML nodes")
    (tmp_path / "p.yaml").write_text(bomb.replace("value: *a6", "params: {k_att: *a6}"))
    _refused(tmp_path, ["plan", EXPERIMENTS / "workshop.yaml", "--params", tmp_path / "p.yaml"],
             "p.yaml", "more than 1,000,000 YAML nodes")
    (tmp_path / "shop.yaml").write_text(bomb.replace("value: *a6", "name: *a6"))
    _refused(tmp_path, ["plan", tmp_path / "shop.yaml"], "shop.yaml", "more than 1,000,000 YAML nodes")


def _short_refusal(tmp_path, argv, *needles):
    """``argv`` exits 2 with one line naming every needle, of under 400 characters: the words, the file's path
    and an excerpt of the value (at most 80 characters), never the value whole; nothing is written."""
    before = _tree(tmp_path)
    done = run_cli(*argv, cwd=tmp_path)
    assert_input_error(done, *needles)
    assert len(done.stderr) < 400, done.stderr[:400]
    assert _tree(tmp_path) == before


def test_messages_quote_an_excerpt_of_a_long_value(tmp_path):
    """Issue 35 item 3: a value within the node bound (6,561 numbers, 100,000 characters, a constraint of 450)
    was quoted whole in its error; a message quotes at most 80 characters of a value, with an ellipsis."""
    value = _bomb(3)  # 9**4 numbers, some 16,000 nodes with the anchors' own: within the bound
    (tmp_path / "map.yaml").write_text("image: m.png\nresolution: 0.1\n" + value.replace("value:", "origin:"))
    _short_refusal(tmp_path, ["plan", tmp_path / "map.yaml"], "map.yaml", "origin: must be [x, y, yaw]", "...")
    (tmp_path / "p.yaml").write_text(value.replace("value: *a3", "params: {k_att: *a3}"))
    _short_refusal(tmp_path, ["plan", EXPERIMENTS / "workshop.yaml", "--params", tmp_path / "p.yaml"],
                   "p.yaml", "parameter 'k_att' must be a number, got [[[[1, 1,")
    (tmp_path / "t.yaml").write_text(value.replace("value: *a3", "params: {planner: *a3}"))
    _short_refusal(tmp_path, ["export", tmp_path / "t.yaml", "--to", "json"], "t.yaml", "params.planner")
    long = "x" * 100_000
    optimal = {"type": "optimal", "runs": 10, "model": "quadratic", "constraints": ["x + (" * 90]}  # 450 characters
    for field, bad, needle in [("design.center", [[1] * 300], "design.center"),
                               ("responses", [{"name": "out", "transform": long}], "unknown transform 'xxx"),
                               ("design", optimal, "cannot read 'x + (x + (")]:
        spec = _spec(tmp_path)
        _nested(spec, field, bad)
        (tmp_path / "bad.yaml").write_text(yaml.safe_dump(spec, sort_keys=False))
        _short_refusal(tmp_path, ["run", tmp_path / "bad.yaml", "--quiet"], "bad.yaml", needle)


_FORKLIFT = {"name": "forklift", "min": [2, 14, 0], "max": [4, 15, 2], "trajectory": [[0, 0, 0, 0], [10, 10, 0, 0]]}
MOVING_CASES = [
    ({**_FORKLIFT, "trajectory": [[0, 0, 0, 0], [0, 1, 0, 0]]}, "moving[0].trajectory[1]", "increase strictly"),
    ({**_FORKLIFT, "trajectory": [[-1, 0, 0, 0]]}, "moving[0].trajectory[0]", "before 0"),
    ({**_FORKLIFT, "trajectory": [[0, 0, 0]]}, "moving[0].trajectory[0]", "Field required"),
    ({**_FORKLIFT, "trajectory": [[0, 0, 0, float("nan")]]}, "moving[0].trajectory[0]", "finite"),
    ({**_FORKLIFT, "trajectory": []}, "moving[0].trajectory", "at least 1"),
    ({**_FORKLIFT, "repeat": "sometimes"}, "moving[0].repeat", "'once', 'loop' or 'pingpong'"),
    ({**_FORKLIFT, "repeat": "loop"}, "moving[0].repeat", "loop needs the last row's displacement"),
    ({**_FORKLIFT, "trajectory": [[0, 0, 0, 0]], "repeat": "pingpong"}, "moving[0].repeat", "at least two"),
    ({k: v for k, v in _FORKLIFT.items() if k != "trajectory"}, "moving[0].trajectory", "missing"),
    ({**_FORKLIFT, "colour": "red"}, "moving[0].colour", "unknown key"),
    ({"name": "m", "mesh": "forklift.stl", "trajectory": [[0, 0, 0, 0]]}, "moving[0].mesh", "forklift.stl"),
    ({"name": "m", "world": "hall.world", "trajectory": [[0, 0, 0, 0]]}, "moving[0]", "a box, a cylinder or a mesh"),
    ({"name": "m", "mesh": "forklift.stl", "clearance": 1, "trajectory": [[0, 0, 0, 0]]}, "moving[0].clearance",
     "unknown key"),
    ({**_FORKLIFT, "min": [5, 14, 0]}, "moving[0]", "min >= max on axis x"),
    ("forklift", "moving[0]", "must be a mapping"),
]


@pytest.mark.parametrize("entry,field,needle", MOVING_CASES)
def test_moving_obstacle_errors_name_the_file_and_field(tmp_path, entry, field, needle):
    """Issue 40 item 1: every field of a moving obstacle is checked, in one line naming the file and the field."""
    ws = yaml.safe_load((EXPERIMENTS / "workshop.yaml").read_text())
    ws["moving"] = [entry]
    (tmp_path / "w.yaml").write_text(yaml.safe_dump(ws))
    assert_input_error(run_cli("plan", tmp_path / "w.yaml", "--method", "astar"), "w.yaml", field, needle)


def test_bad_speed_and_timing(tmp_path):
    """Issue 40 item 1: the flight's speed (the file's speed_mps, or --speed) and the time step are positive."""
    ws = yaml.safe_load((EXPERIMENTS / "workshop.yaml").read_text())
    ws["moving"] = [_FORKLIFT]
    (tmp_path / "w.yaml").write_text(yaml.safe_dump(ws))
    assert_input_error(run_cli("plan", tmp_path / "w.yaml", "--speed", "0"), "w.yaml", "speed_mps", "greater than 0")
    assert_input_error(run_cli("plan", tmp_path / "w.yaml", "--speed", "nan"), "w.yaml", "speed_mps", "finite")
    for key, value in (("time_step_s", 0), ("dynamic_margin_m", -1), ("moving", {"a": 1})):
        (tmp_path / "w.yaml").write_text(yaml.safe_dump({**ws, key: value}))
        assert_input_error(run_cli("plan", tmp_path / "w.yaml"), "w.yaml", key)


_TEAM = [{"start": [1, 2, 2], "goal": [19, 28, 9]}, {"start": [1, 5, 9], "goal": [18, 26, 5]}]
FLIGHT_CASES = [
    ({"flights": "two"}, "flights", "valid list"),
    ({"flights": []}, "flights", "non-empty list"),
    ({"flights": [{"start": [1, 2, 2]}]}, "flights[0].goal", "Field required"),
    ({"flights": [{**_TEAM[0], "colour": "red"}]}, "flights[0].colour", "unknown key"),
    ({"flights": [{**_TEAM[0], "start": [1, 2]}]}, "flights[0].start", ""),
    ({"flights": [{**_TEAM[0], "name": "a"}, {**_TEAM[1], "name": "a"}]}, "flights", "given twice"),
    ({"flights": _TEAM, "separation_m": -1}, "separation_m", "positive"),
    ({"separation_m": 1}, "separation_m", "without flights"),
    ({"flights": [{**_TEAM[0], "goal": [5, 5, 1]}, _TEAM[1]]}, "flights[0].goal", ""),
]


@pytest.mark.parametrize("extra,field,needle", FLIGHT_CASES)
def test_flight_errors_name_the_file_and_field(tmp_path, extra, field, needle):
    """Issue 40, several UAVs: a workshop's flights and separation are checked, in one line naming the field."""
    ws = yaml.safe_load((EXPERIMENTS / "workshop.yaml").read_text())
    (tmp_path / "w.yaml").write_text(yaml.safe_dump({**ws, **extra}))
    assert_input_error(run_cli("plan", tmp_path / "w.yaml"), field, needle)


def test_a_bad_flight_order(tmp_path):
    """Issue 40, several UAVs: --order lists each flight once."""
    ws = yaml.safe_load((EXPERIMENTS / "workshop.yaml").read_text())
    (tmp_path / "w.yaml").write_text(yaml.safe_dump({**ws, "flights": _TEAM}))
    for bad in ("0,0", "0,x", "2,0,1"):
        assert_input_error(run_cli("plan", tmp_path / "w.yaml", "--order", bad), "order")


def _constant_csv(tmp_path):
    """A rotatable CCD in coded x1, x2 with a quadratic y, a response c that is 5 on every run, a response near
    1e200 and a success rate near 1 (issue 35, items 7 and 9)."""
    r = 2 ** 0.5
    pts = [(-1, -1), (1, -1), (-1, 1), (1, 1), (-r, 0), (r, 0), (0, -r), (0, r), (0, 0), (0, 0), (0, 0)]
    rows = ["x1,x2,y,c,big"] + [f"{a},{b},{10 - a * a - b * b + 0.1 * a + 0.01 * (i % 3)},5,{1e200 * (2 + a)}"
                                for i, (a, b) in enumerate(pts)]
    (tmp_path / "d.csv").write_text("\n".join(rows) + "\n")
    return tmp_path / "d.csv"


def test_a_constant_response_is_fitted_as_such_and_the_others_go_on(tmp_path):
    """Issue 35, item 7: a response constant in every run was a ZeroDivisionError (exit 1) in CSV analyze and
    optimize; it is fitted as a constant (every effect zero, R2 undefined and said so) beside the others."""
    data = _constant_csv(tmp_path)
    proc = run_cli("analyze", data, "--factor", "x1", "--factor", "x2", "--response", "c", "--response", "y",
                   "--format", "json")
    assert proc.returncode == 0, proc.stderr
    fits = json.loads(proc.stdout)["responses"]
    c = fits["c"]
    assert c["fit"]["r2"] is None and c["fit"]["adj_r2"] is None and c["fit"]["pred_r2"] is None
    assert c["fit"]["mean"] == 5.0 and c["fit"]["std_dev"] == 0.0
    assert c["coefficients_actual"] == {"Intercept": 5.0, "x1": 0.0, "x2": 0.0, "x1:x2": 0.0, "x1^2": 0.0,
                                        "x2^2": 0.0}
    assert all(row["ss"] == 0.0 and row["f"] is None for row in c["anova"])
    assert any("c is constant (5 in every run)" in f and "R2" in f for f in c["flags"])
    assert c["verdict"]["trust"] == "use with care"
    assert 0.9 < fits["y"]["fit"]["r2"] < 1  # the other response is fitted as ever
    # optimize: a goal on the constant response, with limits from the runs, is set aside; y's still steers
    proc = run_cli("optimize", data, "--factor", "x1", "--factor", "x2", "--response", "c", "--response", "y",
                   "--goal", "y=max", "--goal", "c=max", "--starts", "2", "--format", "json")
    assert proc.returncode == 0, proc.stderr
    out = json.loads(proc.stdout)
    assert out["solutions"][0]["factors_coded"]["x1"] == pytest.approx(0.05, abs=1e-3)  # 10 - x1^2 + 0.1 x1's top
    assert out["goals"]["c"]["goal"] == "none" and out["goals"]["y"]["goal"] == "maximize"


def test_a_constant_response_and_spread_in_a_campaign_run(tmp_path):
    """Issue 35, item 7: `run` of a campaign whose response c is 5 on every run and whose spread of c across two
    flights (log-transformed) is 0 everywhere: both are fitted as constants, out as ever."""
    path = toy_campaign(tmp_path, target="toy_targets:constant",
                        scenarios=[{"name": "a", "shift": 0.0}, {"name": "b", "shift": 1.0}],
                        responses=[{"name": "out", "goal": "maximize"}, {"name": "c", "goal": "maximize"},
                                   {"name": "c_sd", "spread_of": "c", "transform": "log", "goal": "minimize"}])
    proc = run_cli("run", path, "--quiet")
    assert proc.returncode == 0, proc.stderr
    fits = json.loads((tmp_path / "out" / "analysis.json").read_text())["responses"]
    assert fits["c"]["fit"]["r2"] is None and fits["c"]["fit"]["mean"] == 5.0
    assert fits["c_sd"]["fit"]["r2"] is None and fits["c_sd"]["fit"]["mean"] == 0.0
    assert fits["c_sd"]["transform"] == "none"  # a spread of 0 has no log: fitted untransformed, and said so
    assert "fitted untransformed (not log)" in proc.stderr
    assert fits["out"]["fit"]["r2"] == pytest.approx(1.0)
    optimum = json.loads((tmp_path / "out" / "optimum.json").read_text())
    assert optimum["solutions"][0]["factors_coded"]["y"] == pytest.approx(0.0, abs=1e-4)  # out's own optimum


@pytest.mark.parametrize("argv,needles", [
    (["analyze", "d.csv", "--factor", "x1", "--factor", "x2", "--response", "big"],
     ["d.csv: big: run 1", "1e+40", "MAX_RESPONSE"]),
    (["analyze", "d.csv", "--factor", "x1", "--factor", "x2", "--response", "y", "--transform", "y=power:10",
      "--response", "big"], ["d.csv: big"]),
    (["analyze", "d.csv", "--factor", "x1:-1e-320:1e-320", "--factor", "x2", "--response", "y"],
     ["--factor x1", "too small to code", "MIN_FACTOR_SPAN"]),
    (["analyze", "d.csv", "--factor", "x1:-1e60:1e60", "--factor", "x2", "--response", "y"],
     ["--factor x1", "MAX_FACTOR_MAGNITUDE"]),
    (["analyze", "d.csv", "--factor", "x1:1:1.0000000000001", "--factor", "x2", "--response", "y"],
     ["--factor x1", "too small to code"]),
    (["optimize", "d.csv", "--factor", "x1", "--factor", "x2", "--response", "y", "--goal", "y=range:nan:5"],
     ["--goal y", "range needs finite numbers", "'nan'"]),
    (["optimize", "d.csv", "--factor", "x1", "--factor", "x2", "--response", "y", "--goal", "y=max:low=1:low=2"],
     ["--goal y", "low is given twice"]),
    (["optimize", "d.csv", "--factor", "x1", "--factor", "x2", "--response", "y", "--goal",
      "y=max:low=1:lower=2"], ["--goal y", "lower is given twice"]),
])
def test_extreme_numbers_and_goals_are_refused_by_name(tmp_path, argv, needles, recwarn):
    """Issue 35, item 9: responses near 1e200 were a Box-Cox ValueError after some 20 overflow warnings, and
    `--factor x1:-1e-320:1e-320` a LinAlgError; item 15: `--goal range:nan:5` and a repeated `low=` passed the
    goal parser.  Each is one line naming the field, exit 2, and no warning."""
    _constant_csv(tmp_path)
    _refused(tmp_path, argv, *needles)
    assert not [w for w in recwarn if issubclass(w.category, RuntimeWarning)]


def test_a_campaign_factor_too_narrow_to_code(tmp_path):
    """Issue 35, item 9: a campaign's factor of span 2e-320 is refused when the campaign is read."""
    path = toy_campaign(tmp_path, factors=[{"name": "x", "low": -1e-320, "high": 1e-320},
                                           {"name": "y", "low": -1, "high": 1}])
    assert_input_error(run_cli("design", path), "factors", "too small to code")


# ---- issue 35: worlds and meshes that explode or block, degenerate geometry, readers' own failures ----


def _fan_out_models(tmp_path, levels=24):
    """``levels`` model folders, each including the next twice: 2^levels models."""
    for i in range(levels):
        inner = "" if i == levels - 1 else "".join(
            f"<include><uri>model://m{i + 1}</uri><name>c{k}</name><pose>{k} 0 0 0 0 0</pose></include>"
            for k in range(2))
        folder = tmp_path / "models" / f"m{i}"
        folder.mkdir(parents=True)
        (folder / "model.sdf").write_text(f'<?xml version="1.0"?><sdf version="1.6"><model name="m{i}">{inner}'
                                          '<link name="l"><collision name="c"><geometry><box><size>0.1 0.1 0.1'
                                          '</size></box></geometry></collision></link></model></sdf>')
    (tmp_path / "w.world").write_text(_sdf("<include><uri>model://m0</uri></include>"))


def test_includes_that_fan_out_are_refused_with_their_chain(tmp_path, monkeypatch):
    """issue 35 item 1: 24 model folders each including the next twice (2^24 models) gave no answer in 60 s;
    the models a world expands to are bounded (the bound lowered here to keep the test fast), each file is
    parsed once, and the refusal names the include chain."""
    import xml.etree.ElementTree as ET

    from planner.worlds import sdf as world

    _fan_out_models(tmp_path)
    monkeypatch.setattr(world, "MAX_WORLD_MODELS", 300)
    parsed = []
    real = ET.parse
    monkeypatch.setattr(ET, "parse", lambda f, *a, **k: parsed.append(str(f)) or real(f, *a, **k))
    _refused(tmp_path, ["plan", "w.world", "--start", "1,1,1", "--goal", "2,2,1"],
             "the world expands to more than 300 models", "include chain: w.world -> model://m0 -> model://m1 ->")
    assert len(parsed) == len(set(parsed)) <= 25, parsed  # the world and each model's SDF at most once


def test_a_world_of_too_many_triangles_is_refused(tmp_path, monkeypatch):
    """issue 35 item 1: the triangles a world expands to are bounded too (lowered here: 9 models of 12)."""
    from planner.worlds import sdf_files as world

    _fan_out_models(tmp_path, levels=4)  # 1 + 2 + 4 + 8 = 15 boxes of 12 triangles
    monkeypatch.setattr(world, "MAX_WORLD_TRIANGLES", 100)
    _refused(tmp_path, ["plan", "w.world", "--start", "1,1,1", "--goal", "2,2,1"],
             "the world expands to more than 100 triangles", "include chain: w.world -> model://m0")


def _dae_fan_out(levels, per=10):
    """A COLLADA file whose nodes instance the next level's node ``per`` times: per^levels triangles."""
    tri = ('<geometry id="g"><mesh><source id="p"><float_array id="pa" count="9">0 0 0 1 0 0 0 1 0</float_array>'
           '<technique_common><accessor source="#pa" count="3" stride="3"><param name="X" type="float"/>'
           '<param name="Y" type="float"/><param name="Z" type="float"/></accessor></technique_common></source>'
           '<vertices id="v"><input semantic="POSITION" source="#p"/></vertices><triangles count="1">'
           '<input semantic="VERTEX" source="#v" offset="0"/><p>0 1 2</p></triangles></mesh></geometry>')
    nodes = [f'<node id="n{levels}"><instance_geometry url="#g"/></node>']
    nodes += [f'<node id="n{i}">' + f'<instance_node url="#n{i + 1}"/>' * per + "</node>" for i in range(levels)]
    return ('<?xml version="1.0"?><COLLADA xmlns="http://www.collada.org/2005/11/COLLADASchema" version="1.4.1">'
            f'<asset><unit meter="1"/></asset><library_geometries>{tri}</library_geometries>'
            f'<library_nodes>{"".join(nodes)}</library_nodes><library_visual_scenes><visual_scene id="s">'
            '<node id="root"><instance_node url="#n0"/></node></visual_scene></library_visual_scenes>'
            '<scene><instance_visual_scene url="#s"/></scene></COLLADA>')


@pytest.mark.parametrize("levels", [5, 7])
def test_collada_instances_that_fan_out_are_counted_before_they_are_built(tmp_path, levels):
    """issue 35 item 2: a small DAE whose <instance_node>s multiply ten-fold per level gave 10^5 copies (no
    answer in 90 s) or 10^7 (3 GiB, then SystemError): counted while reading, before trimesh builds any."""
    (tmp_path / "bomb.dae").write_text(_dae_fan_out(levels))
    assert (tmp_path / "bomb.dae").stat().st_size < 8000
    _refused(tmp_path, ["plan", "bomb.dae", "--start", "1,1,1", "--goal", "2,2,1"],
             "bomb.dae", "instances", "more than 100,000 instances")


def test_a_small_collada_fan_out_still_loads():
    """The count is of the expanded scene: 10^2 instanced triangles load as 100 triangles."""
    import tempfile
    from pathlib import Path

    from planner.worlds import load_mesh

    with tempfile.TemporaryDirectory() as d:
        (Path(d) / "ok.dae").write_text(_dae_fan_out(2))
        parts = load_mesh(Path(d) / "ok.dae")
    assert sum(len(p.triangles) for p in parts) == 100


@pytest.mark.parametrize("kind", ["dae", "gltf"])
def test_a_fifo_behind_a_world_s_mesh_is_not_read(tmp_path, kind):
    """issue 35 item 4: a FIFO as a world's mesh (.dae) or as a glTF's buffer blocked for ever; every mesh
    path, and every file a mesh refers to, passes the regular-file check."""
    import os

    if kind == "dae":
        os.mkfifo(tmp_path / "m.dae")
        uri, needle = "m.dae", "not a regular file (a device or a pipe)"
    else:
        os.mkfifo(tmp_path / "buf.bin")
        (tmp_path / "m.gltf").write_text(json.dumps({
            "asset": {"version": "2.0"}, "buffers": [{"uri": "buf.bin", "byteLength": 36}],
            "bufferViews": [{"buffer": 0, "byteLength": 36}],
            "accessors": [{"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3"}],
            "meshes": [{"primitives": [{"attributes": {"POSITION": 0}}]}], "nodes": [{"mesh": 0}],
            "scenes": [{"nodes": [0]}], "scene": 0}))
        uri, needle = "m.gltf", "refers to 'buf.bin', which is not a regular file"
    (tmp_path / "w.world").write_text(_sdf(_MESH.replace("c.obj", uri).format("1 1 1")))
    _refused(tmp_path, ["plan", "w.world", "--start", "1,1,1", "--goal", "2,2,1"], needle)


DEGENERATE = [  # issue 35 item 8: ZeroDivisionError and QhullError before
    (_sdf(_box(size="1 1 1e-300")), ["model 'm', link 'l', collision 'c'", "box <size>", "below 1e-06 m"]),
    (_sdf(_box(size="1 1 1e-300").replace("<box><size>1 1 1e-300</size></box>",
                                          "<cylinder><radius>1</radius><length>1e-300</length></cylinder>")),
     ["collision 'c'", "cylinder <length>", "below 1e-06 m"]),
    (_sdf(_box(size="1 1 1e-300").replace("<box><size>1 1 1e-300</size></box>",
                                          "<sphere><radius>1e-300</radius></sphere>")),
     ["collision 'c'", "sphere <radius>", "below 1e-06 m"]),
    (_sdf(_MESH.format("1e-300 1e-300 1e-300")), ["c.obj", "after its scale no triangle has an area"]),
]


@pytest.mark.parametrize("text,needles", DEGENERATE, ids=[f"degenerate{i}" for i in range(len(DEGENERATE))])
def test_degenerate_geometry_is_an_input_error(tmp_path, text, needles):
    """issue 35 item 8: a box 1e-300 m thick gave ZeroDivisionError, a cylinder 1e-300 long a QhullError."""
    (tmp_path / "w.world").write_text(text)
    (tmp_path / "c.obj").write_text(_CUBE)
    _refused(tmp_path, ["plan", "w.world", "--start", "1,1,1", "--goal", "2,2,1", "--bounds", "-3,-3,0,4,4,3"],
             *needles)


def test_a_mesh_scaled_to_zero_thickness_plans_as_a_sheet(tmp_path):
    """issue 35 item 8: a cube scaled to 1e-300 m thick gave ZeroDivisionError when planning; the triangles
    the scale flattened (its sides) are dropped after the scale is applied, and the sheet left is planned
    around: the path keeps the UAV's radius from the sheet at z = 0."""
    (tmp_path / "w.world").write_text(_sdf(_MESH.format("1 1 1e-300")))
    (tmp_path / "c.obj").write_text(_CUBE)
    proc = run_cli("plan", tmp_path / "w.world", "--start", "0.5,0.5,1", "--goal", "0.5,0.5,2", "--bounds",
                   "-2,-2,-1,3,3,3", "--format", "json", cwd=tmp_path)
    assert proc.returncode == 0 and proc.stderr == "", proc.stderr
    out = json.loads(proc.stdout)
    assert out["world"]["triangles"] == 4  # the top and the bottom, two each; the eight sides dropped


MESH_FAULTS = [  # issue 35 item 15
    # 10^9 m vertices times a scale of 10^9: "the geometry is flat" before (hi - 1e-6 == hi at 10^18)
    ({"w.world": _sdf(_MESH.format("1e9 1e9 1e9")), "c.obj": _CUBE.replace("v 1 1 1", "v 1e9 1e9 1e9")},
     "w.world", ["c.obj", "after its scale and pose the mesh reaches beyond +-1e+09 m"]),
    # an infinite vertex: a numpy RuntimeWarning was printed before the error line
    ({"c.obj": _CUBE.replace("v 1 1 1", "v inf 1 1")}, "c.obj", ["c.obj", "not finite"]),
    # a binary STL whose header claims 5 triangles and holds one: "needs the worlds extra (charset_normalizer)"
    ({"lie.stl": b"\0" * 80 + (5).to_bytes(4, "little") + b"\0" * 50}, "lie.stl",
     ["lie.stl", "nor a binary one (its header gives 5 triangles", "the file has 134 bytes"]),
]


@pytest.mark.filterwarnings("error")  # a warning printed before the error line fails the case
@pytest.mark.parametrize("files,planned,needles", MESH_FAULTS, ids=[f"mesh{i}" for i in range(len(MESH_FAULTS))])
def test_mesh_faults_are_one_line(tmp_path, files, planned, needles):
    """issue 35 item 15: each is exactly one line, and none blames a missing extra."""
    for name, content in files.items():
        (tmp_path / name).write_bytes(content if isinstance(content, bytes) else content.encode())
    _refused(tmp_path, ["plan", planned, "--start", "0.5,0.5,2", "--goal", "0.6,0.6,2", "--bounds",
                        "-2,-2,0,3,3,3"], *needles)


def test_a_latin_1_obj_loads(tmp_path):
    """issue 35 item 15: an OBJ with a Latin-1 comment was refused as "needs the worlds extra (No module
    named 'charset_normalizer')"; it is read as Latin-1 text, without that library."""
    (tmp_path / "c.obj").write_bytes(("# caf\xe9, r\xe9gl\xe9 \xe0 1 mm\n" + _CUBE).encode("latin-1"))
    proc = run_cli("plan", tmp_path / "c.obj", "--start", "0.5,0.5,2", "--goal", "0.6,0.6,2", "--bounds",
                   "-2,-2,0,3,3,3", "--format", "json", cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr
    assert json.loads(proc.stdout)["world"]["triangles"] == 12


def test_only_a_missing_trimesh_or_pycollada_is_a_missing_extra(tmp_path, monkeypatch):
    """issue 35 item 15: any ImportError inside a reader was called a missing worlds extra; a module that
    trimesh reaches for is named as such."""
    import trimesh

    def load(*a, **k):
        raise ModuleNotFoundError("No module named 'rare_codec'", name="rare_codec")

    monkeypatch.setattr(trimesh, "load", load)
    (tmp_path / "c.obj").write_text(_CUBE)
    _refused(tmp_path, ["plan", "c.obj", "--start", "0.5,0.5,2", "--goal", "0.6,0.6,2"],
             "c.obj: does not load as a mesh (its reader needs rare_codec, which is not installed)")
    assert "worlds extra" not in run_cli("plan", tmp_path / "c.obj", cwd=tmp_path).stderr


@pytest.mark.parametrize("schedule, needle", [
    ({"features": "distance_m", "grid": {}, "table": []}, "schedule: field 'features' must be a non-empty list"),
    ({"features": ["distance_m"], "grid": {"distance_m": [10, "far", 30]}, "table": []},
     "schedule: grid: 'distance_m' must be a list of numbers"),
    ({"features": ["distance_m"], "grid": {"distance_m": [10, 20]},
      "table": [{"features": {"distance_m": 10}, "params": {"step": 0.5}}]}, "no row for the grid point distance_m=20"),
    ({"features": ["distance_m"], "grid": {"distance_m": [10, 20]},
      "table": [{"features": {"distance_m": 10}, "params": {"step": 0.5}},
                {"features": {"distance_m": 20}, "params": {"step": [1]}}]}, "table[1]: params: 'step' must be a"),
    ({"features": ["distance_m"], "grid": {"distance_m": [10, 20]},
      "table": [{"features": {"distance_m": 10}, "params": {"step": 0.5}},
                {"features": {"distance_m": 20}, "params": {"step": 99.0}}]},
     "schedule: parameter 'step' = 99.0 is out of range"),
])
def test_plan_with_a_broken_schedule_is_one_line(tmp_path, schedule, needle):
    """Issue 36: `plan --params` reads a tuned file's schedule; a broken one is refused before any planning,
    naming the file and the field."""
    tuned = tmp_path / "tuned.yaml"
    tuned.write_text(yaml.safe_dump({"params": {"step": 0.7}, "schedule": schedule}))
    _refused(tmp_path, ["plan", EXPERIMENTS / "workshop.yaml", "--params", tuned], "tuned.yaml", needle)


def test_noise_options_refused_where_they_cannot_mean_anything(tmp_path):
    """Issue 36 (flights as noise variables): poe_of, over and optimize.schedule without what they need, a
    feature that is no number, the features model without features: one line each, exit 2, no run made."""
    base = dict(target="toy_targets:valley", factors=[{"name": "x", "low": -1, "high": 2}],
                design={"type": "factorial", "levels": 3, "seed": 1},
                scenarios=[{"name": "a", "z": 0.1}, {"name": "b", "z": 0.9}])
    cases = [
        (dict(responses=[{"name": "y"}, {"name": "p", "poe_of": "y", "goal": "minimize"}]),
         ("responses[1].poe_of", "features model")),
        (dict(responses=[{"name": "y", "goal": "minimize", "over": "all"}]), ("responses[0].over", "lower or upper")),
        (dict(responses=[{"name": "y", "goal": "minimize", "upper": 1, "over": 1.5}]), ("responses[0].over",)),
        (dict(responses=[{"name": "y", "goal": "minimize"}], optimize={"schedule": True}),
         ("optimize.schedule", "features model")),
        (dict(responses=[{"name": "y"}], analysis={"scenarios": "features", "average_scenarios": False}),
         ("analysis", "not both")),
        (dict(responses=[{"name": "y"}, {"name": "s", "spread_of": "y"}], analysis={"scenarios": "features"}),
         ("responses[1].spread_of", "poe_of")),
        (dict(responses=[{"name": "y"}], scenarios=[{"name": "a", "z": 0.1, "features": {"z": True}}, {"name": "b"}]),
         ("scenarios[0]", "features.z")),
        (dict(responses=[{"name": "y"}], analysis={"scenarios": "features"},
              scenarios=[{"name": "a", "z": 0.1, "features": {"x": 1}}, {"name": "b", "z": 0.2, "features": {"x": 2}}]),
         ("scenario 'a'", "feature 'x' is a factor's")),
    ]
    for i, (over, needles) in enumerate(cases):
        path = toy_campaign(tmp_path, f"c{i}.yaml", **{**base, **over, "output": f"out{i}"})
        assert_input_error(run_cli("run", path, "--quiet"), f"c{i}.yaml", *needles)
        assert not (tmp_path / f"out{i}" / "runs.sqlite").exists()
    path = toy_campaign(tmp_path, "flat.yaml", **{**base, "target": "toy_targets:quad_defaults", "output": "flat",
                                                  "factors": [{"name": "x", "low": -1, "high": 1},
                                                              {"name": "y", "low": -1, "high": 1}],
                                                  "design": {"type": "ccd", "alpha": "face", "center": 2},
                                                  "scenarios": [{"name": "a", "shift": 0.1},
                                                                {"name": "b", "shift": 0.2}],
                                                  "responses": [{"name": "out"}],
                                                  "analysis": {"scenarios": "features"}})
    assert_input_error(run_cli("run", path, "--quiet"), "flat.yaml", "features model needs two flights")
    assert not (tmp_path / "flat" / "runs.sqlite").exists()
