"""The committed reference reports: tuned gains that load and plan, and the paper targets they show."""
import json
from pathlib import Path

import numpy as np
import pytest

import planner
from tests.conftest import EXPERIMENTS, run_cli

REPORTS = Path(__file__).resolve().parents[1] / "reports"


def test_committed_tuned_yaml_loads_and_plans_shorter_than_astar():
    params = planner.load_params(REPORTS / "apfa-ccd" / "tuned.yaml")
    assert set(params) == {"k_att", "k_rep", "step", "rho0"}
    ws = planner.load_workshop(EXPERIMENTS / "workshop.yaml")
    tuned = planner.plan(ws, method="apfa", params=params)
    astar = planner.plan(ws, method="astar")
    assert tuned.ok and astar.ok
    assert tuned.metrics["length_m"] < astar.metrics["length_m"]
    assert tuned.metrics["min_clearance_m"] >= astar.metrics["min_clearance_m"]
    assert sum(tuned.metrics["violations"].values()) == 0
    proc = run_cli("plan", EXPERIMENTS / "workshop.yaml", "--params", REPORTS / "apfa-ccd" / "tuned.yaml",
                   "--format", "json")
    assert proc.returncode == 0
    assert json.loads(proc.stdout)["metrics"]["length_m"] == pytest.approx(tuned.metrics["length_m"])


def test_committed_reports_meet_the_paper_targets():
    fit = json.loads((REPORTS / "apfa-ccd" / "analysis.json").read_text())["responses"]["path_length"]["fit"]
    assert abs(fit["adj_r2"] - fit["pred_r2"]) <= 0.2 and fit["adeq_precision"] > 4
    cmp = json.loads((REPORTS / "planners" / "comparison.json").read_text())["metrics"]
    length, clear, runtime = (cmp[m]["summary"] for m in ("length_m", "min_clearance_m", "runtime_s"))
    assert length["APFA* tuned"]["mean"] < length["A*"]["mean"]
    assert clear["APFA* tuned"]["mean"] >= clear["A*"]["mean"]
    assert runtime["APFA* tuned"]["mean"] * 10 <= runtime["A*"]["mean"]
    conf = json.loads((REPORTS / "apfa-ccd" / "confirmation.json").read_text())
    assert conf["passed"]
    for name in ("report.html", "report.md", "optimum.json", "runs.csv"):
        assert (REPORTS / "apfa-ccd" / name).stat().st_size > 0
    html = (REPORTS / "apfa-ccd" / "report.html").read_text()
    import re
    for src in re.findall(r'<img src="([^"]+)"', html):
        assert (REPORTS / "apfa-ccd" / src).stat().st_size > 5000, src


def test_committed_store_still_analyses():
    proc = run_cli("analyze", REPORTS / "apfa-ccd", "--format", "json")
    assert proc.returncode == 0, proc.stderr
    again = json.loads(proc.stdout)["responses"]["path_length"]
    stored = json.loads((REPORTS / "apfa-ccd" / "analysis.json").read_text())["responses"]["path_length"]
    np.testing.assert_allclose([t["coef"] for t in again["terms"]], [t["coef"] for t in stored["terms"]])
