"""Confirmation runs, tuned parameters and `rsm-tune optimize` / `confirm` through the CLI."""
import json

import numpy as np
import pandas as pd
import pytest
import yaml

import planner
from tests.campaign_helpers import toy_campaign
from tests.conftest import assert_input_error, run_cli, small_workshop
from tests.test_targets import assert_seeded


def test_confirmation_passes_then_fails_on_a_shifted_target(tmp_path):
    path = toy_campaign(tmp_path, confirm={"runs": 3}, fixed={"shift": 0.0})
    proc = run_cli("run", path, "--quiet")
    assert proc.returncode == 0, proc.stderr
    out = tmp_path / "out"
    conf = json.loads((out / "confirmation.json").read_text())
    assert conf["passed"] and conf["responses"]["out"]["n"] == 3
    tuned = yaml.safe_load((out / "tuned.yaml").read_text())
    assert set(tuned["params"]) == {"x", "y", "shift"}  # numeric fixed values travel along
    assert tuned["provenance"]["confirmation"]["passed"] is True
    opt = json.loads((out / "optimum.json").read_text())
    best = opt["solutions"][0]
    # the toy's true maximum: d/dx = -2(x - .5) + .5y = 0, d/dy = -4(y + .25) + .5x = 0
    A = np.array([[-2, 0.5], [0.5, -4]])
    xs = np.linalg.solve(A, [-1, 1])
    assert best["factors_actual"]["x"] == pytest.approx(xs[0], abs=1e-3)
    assert best["factors_actual"]["y"] == pytest.approx(xs[1], abs=1e-3)
    # the target drifts: confirmation runs now see +0.5
    src = (tmp_path / "toy_targets.py").read_text().replace('p.get("shift", 0.0)', 'p.get("shift", 0.0) + 0.5')
    (tmp_path / "toy_targets.py").write_text(src)
    proc = run_cli("confirm", out, "--runs", "2", "--format", "json", "--quiet")
    assert proc.returncode == 0, proc.stderr
    res = json.loads(proc.stdout)
    r = res["responses"]["out"]
    assert res["passed"] is False and r["pass"] is False
    assert r["observed_mean"] == pytest.approx(r["predicted"] + 0.5)
    assert yaml.safe_load((out / "tuned.yaml").read_text())["provenance"]["confirmation"]["passed"] is False


def test_optimize_folder_and_csv(tmp_path):
    path = toy_campaign(tmp_path)
    assert run_cli("run", path, "--quiet").returncode == 0
    out = tmp_path / "out"
    proc = run_cli("optimize", out, "--goal", "out=min", "--format", "json", "--seed", "3")
    assert proc.returncode == 0, proc.stderr
    js = json.loads(proc.stdout)
    assert js["goals"]["out"]["goal"] == "minimize"
    assert json.loads((out / "optimum.json").read_text())["solutions"] == js["solutions"]
    assert js["solutions"][0]["predicted"]["out"]["mean"] <= js["solutions"][-1]["predicted"]["out"]["mean"]
    pd.read_csv(out / "runs.csv").to_csv(tmp_path / "data.csv", index=False)
    text = run_cli("optimize", tmp_path / "data.csv", "--factor", "x:-1:1", "--factor", "y:-1:1",
                   "--response", "out", "--goal", "out=target:9.5", "--importance", "out=5")
    assert text.returncode == 0, text.stderr
    assert text.stdout.startswith("Goals: out target (importance 5)") and "#1: D = 1.0000" in text.stdout


def test_optimize_bad_input(tmp_path):
    path = toy_campaign(tmp_path)
    assert run_cli("run", path, "--quiet").returncode == 0
    out = tmp_path / "out"
    assert_input_error(run_cli("optimize", out, "--goal", "zz=min"), "unknown response 'zz'")
    assert_input_error(run_cli("optimize", out, "--goal", "out=sideways"), "--goal out")
    assert_input_error(run_cli("optimize", out, "--importance", "out=9"), "importance must be from 1 to 5")
    assert_input_error(run_cli("optimize", out, "--goal", "out=range:100:200"),
                       "D is 0 everywhere", "'out'", "cannot be satisfied")
    pd.read_csv(out / "runs.csv").to_csv(tmp_path / "data.csv", index=False)
    assert_input_error(run_cli("optimize", tmp_path / "data.csv", "--factor", "x:-1:1", "--factor", "y:-1:1",
                               "--response", "out", "--goal", "other=min"), "no model for response 'other'")
    bad = toy_campaign(tmp_path, "w.yaml", responses=[{"name": "out", "goal": "minimize", "weight": 20}])
    assert_input_error(run_cli("run", bad), "w.yaml", "responses[0].weight")
    tgt = toy_campaign(tmp_path, "t.yaml", output="o2",
                       responses=[{"name": "out", "goal": "target", "target": 50, "lower": 0, "upper": 10}])
    assert_input_error(run_cli("run", tgt, "--quiet"), "target 50 lies outside its limits")


def test_planner_campaign_tuned_file_goes_into_plan(tmp_path):
    ws = tmp_path / "shop.yaml"
    ws.write_text(yaml.safe_dump(small_workshop()))
    spec = {"name": "mini", "target": "planner.adapter:evaluate",
            "fixed": {"workshop": "shop.yaml", "method": "apfa", "timing_repeats": 1, "w1": 0.4},
            "factors": [{"name": "k_att", "low": 10, "high": 50}, {"name": "step", "low": 0.3, "high": 1.0}],
            "design": {"type": "ccd", "alpha": "face", "center": 3, "seed": 1},
            "responses": [{"name": "path_length", "goal": "minimize"}, {"name": "expanded_nodes"}],
            "output": "out"}
    (tmp_path / "mini.yaml").write_text(yaml.safe_dump(spec))
    proc = run_cli("run", tmp_path / "mini.yaml", "--quiet")
    assert proc.returncode == 0, proc.stderr
    tuned = yaml.safe_load((tmp_path / "out" / "tuned.yaml").read_text())
    assert set(tuned["params"]) == {"k_att", "step", "w1"}  # the planner's own parameter names only
    assert planner.load_params(tmp_path / "out" / "tuned.yaml") == tuned["params"]
    plan = run_cli("plan", ws, "--params", tmp_path / "out" / "tuned.yaml", "--format", "json")
    assert plan.returncode == 0, plan.stderr
    got = json.loads(plan.stdout)["params"]
    assert got["k_att"] == pytest.approx(tuned["params"]["k_att"])
    assert got["step"] == pytest.approx(tuned["params"]["step"])


def test_scenario_spread_at_the_tuned_point(tmp_path):
    path = toy_campaign(tmp_path, confirm={"runs": 2},
                        scenarios=[{"name": "low", "shift": 0.0}, {"name": "high", "shift": 2.0}])
    proc = run_cli("run", path, "--quiet")
    assert proc.returncode == 0, proc.stderr
    conf = json.loads((tmp_path / "out" / "confirmation.json").read_text())
    x, y = conf["point"]["x"], conf["point"]["y"]
    base = 10 - (x - 0.5) ** 2 - 2 * (y + 0.25) ** 2 + 0.5 * x * y
    spread = conf["scenario_spread"]["out"]
    assert list(spread["per_scenario"]) == ["low", "high"]
    assert spread["per_scenario"]["low"] == pytest.approx(base)
    assert spread["per_scenario"]["high"] == pytest.approx(base + 2)
    assert spread["sd"] == pytest.approx(np.std([base, base + 2], ddof=1))
    assert spread["min"] == pytest.approx(base) and spread["max"] == pytest.approx(base + 2)
    # the model was fitted to scenario means, which the confirmation compares with
    assert conf["responses"]["out"]["observed_mean"] == pytest.approx(base + 1)
    assert "Spread across scenarios" in (tmp_path / "out" / "report.md").read_text()


@pytest.mark.parametrize("shift, verdict", [(0.5, "outside: better than predicted"),
                                            (-0.5, "outside: worse than predicted")])
def test_confirmation_verdicts_in_words_and_strict_exit_codes(tmp_path, shift, verdict):
    path = toy_campaign(tmp_path, confirm={"runs": 2}, fixed={"shift": 0.0})
    first = run_cli("run", path, "--quiet", "--strict", "--format", "json")
    assert first.returncode == 0, first.stderr
    assert json.loads(first.stdout)["confirmed"] is True
    out = tmp_path / "out"
    conf = json.loads((out / "confirmation.json").read_text())
    assert conf["responses"]["out"]["verdict"] == "within the 95 % PI"
    assert "| within the 95 % PI |" in (out / "report.md").read_text()
    src = (tmp_path / "toy_targets.py").read_text().replace('p.get("shift", 0.0)', f'p.get("shift", 0.0) + {shift}')
    (tmp_path / "toy_targets.py").write_text(src)
    proc = run_cli("confirm", out, "--runs", "3", "--quiet")  # out is maximised: above the PI is better
    assert proc.returncode == 0, proc.stderr
    assert "out: observed mean" in proc.stdout and proc.stdout.strip().endswith(verdict)
    strict = run_cli("confirm", out, "--runs", "3", "--quiet", "--strict", "--format", "json")
    assert strict.returncode == 4 and json.loads(strict.stdout)["responses"]["out"]["verdict"] == verdict


def test_commands_that_make_runs_refuse_a_changed_file_or_campaign(tmp_path):
    """issue 23 item 8: confirm (and validate, steepest --run, augment) check the folder's campaign hash, as
    run does, before any run: a changed data file or campaign file leaves a passing confirmation as it was."""
    (tmp_path / "data.txt").write_text("0.5\n")
    path = toy_campaign(tmp_path, target="toy_targets:from_file", fixed={"data_file": "data.txt"}, confirm={"runs": 2})
    assert run_cli("run", path, "--quiet").returncode == 0
    out = tmp_path / "out"
    saved = {n: (out / n).read_bytes() for n in ("confirmation.json", "runs.sqlite", "tuned.yaml")}
    (tmp_path / "data.txt").write_text("0.9\n")
    for cmd in (["confirm", out, "--runs", "3"], ["validate", out],
                ["steepest", out, "--response", "out", "--goal", "max", "--run"], ["augment", out]):
        assert_input_error(run_cli(*cmd, "--quiet"), "data.txt: its content changed since the runs in", "--fresh")
    assert {n: (out / n).read_bytes() for n in saved} == saved
    (tmp_path / "data.txt").write_text("0.5\n")
    spec = yaml.safe_load(path.read_text())
    path.write_text(yaml.safe_dump({**spec, "design": {**spec["design"], "seed": 8}}))
    assert_input_error(run_cli("confirm", out, "--quiet"), "toy.yaml: changed since the runs in", "--fresh")
    assert {n: (out / n).read_bytes() for n in saved} == saved
    path.write_text(yaml.safe_dump({**spec, "confirm": {"runs": 5}}))  # no run depends on it: not a change
    proc = run_cli("confirm", out, "--quiet", "--format", "json")
    assert proc.returncode == 0, proc.stderr
    assert json.loads(proc.stdout)["passed"] is True


def test_a_random_target_gets_a_stable_seed_in_every_confirmation_run(tmp_path):
    """issue 24: confirmation runs of a target that declares ``seeded`` (KeyError without a seed) are ok, each
    with run_seed(design seed, ("confirm", replicate, scenario)), in `rsm-tune run` and `rsm-tune confirm`;
    a repeated confirm reuses them."""
    path = toy_campaign(tmp_path, target="toy_targets:quad_seeded", confirm={"runs": 2})
    proc = run_cli("run", path, "--quiet")
    assert proc.returncode == 0, proc.stderr
    out = tmp_path / "out"

    def identity(r):
        return (7, ["confirm", r["replicate"], ""]) if r["kind"] == "confirm" else None

    assert len([r for r in assert_seeded(out, identity) if r["kind"] == "confirm"]) == 2
    assert json.loads((out / "confirmation.json").read_text())["responses"]["out"]["n"] == 2
    for _ in range(2):
        done = run_cli("confirm", out, "--runs", "3", "--format", "json", "--quiet")
        assert done.returncode == 0, done.stderr
        assert json.loads(done.stdout)["responses"]["out"]["n"] == 3
        runs = assert_seeded(out, identity)
    confirm = [r for r in runs if r["kind"] == "confirm"]
    assert sorted(r["replicate"] for r in confirm) == [1, 1, 2, 2, 3]  # 2 from `run`, 3 from `confirm`, once


def test_an_optimum_found_again_within_the_tolerance_keeps_its_confirmation(tmp_path, monkeypatch):
    """Issue 34: an optimum 1e-8 away (another machine) was "made at an earlier optimum": new confirmation
    runs, and the report and tuned.yaml left the confirmation out. Within POINT_TOL coded units the stored
    confirmation stands (no run, its point kept); beyond it the confirmation is made again."""
    import importlib
    import json

    from rsm_tune.optimum import POINT_TOL
    from tests.campaign_helpers import toy_campaign
    from tests.conftest import run_cli
    module = importlib.import_module("rsm_tune.slsqp")
    path = toy_campaign(tmp_path, confirm={"runs": 2})
    assert run_cli("run", path, "--quiet").returncode == 0
    out = tmp_path / "out"
    made = json.loads((out / "confirmation.json").read_text())["point"]
    polish = module.polish

    for shift, new_runs in ((0.3 * POINT_TOL, 0), (3 * POINT_TOL, 2)):
        monkeypatch.setattr(module, "polish", lambda *a, s=shift: polish(*a) + s)
        assert run_cli("optimize", out, "--force").returncode == 0
        res = run_cli("run", path, "--quiet", "--format", "json")
        assert res.returncode == 0, res.stderr
        assert json.loads(res.stdout)["executed"] == new_runs
        point = json.loads((out / "confirmation.json").read_text())["point"]
        assert (point == made) is (new_runs == 0)
        assert ("confirmation:" in (out / "tuned.yaml").read_text()) and "earlier optimum" not in res.stdout
