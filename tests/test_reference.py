"""Responses relative to a reference per flight, and the dual response (mean and spread across flights), on the
toy target ``flights`` whose mean and spread surfaces are known:
ratio = 1 + m(x, y) + z v(x), m = 0.1 + 0.2 (x - 0.5)^2 + 0.1 y^2, v = 0.2 - 0.1 x."""
import json
import sqlite3

import numpy as np
import pytest
import yaml

from rsm_tune.analysis import analyze_campaign
from rsm_tune.campaign import load_campaign
from rsm_tune.reference import relative_frame
from rsm_tune.store import Store
from tests.campaign_helpers import HERE
from tests.conftest import assert_input_error, run_cli

TRAIN = [{"name": "short", "length": 14, "z": -1}, {"name": "mid", "length": 25, "z": 0},
         {"name": "long", "length": 36, "z": 1}]  # z: mean 0, SD (ddof 1) exactly 1
HELD = [{"name": "h1", "length": 10, "z": -1.5}, {"name": "h2", "length": 20, "z": -0.5},
        {"name": "h3", "length": 30, "z": 0.5}, {"name": "h4", "length": 40, "z": 1.5}]
SD_LIMIT = 0.12


def m(x, y):
    return 0.1 + 0.2 * (x - 0.5) ** 2 + 0.1 * y ** 2


def v(x):
    return 0.2 - 0.1 * x


def _campaign(tmp_path, **over) -> str:
    (tmp_path / "toy_targets.py").write_text((HERE / "toy_targets.py").read_text())
    spec = {"name": "flights", "target": "toy_targets:flights", "fixed": {"method": "toy"},
            "factors": [{"name": "x", "low": -1, "high": 1}, {"name": "y", "low": -1, "high": 1}],
            "design": {"type": "ccd", "alpha": "rotatable", "center": 3, "seed": 3},
            "scenarios": TRAIN, "reference": {"method": "ref"},
            "responses": [{"name": "path_length_ratio", "ratio_of": "path_length", "goal": "minimize",
                           "lower": 1.0, "upper": 2.0},
                          {"name": "path_length_ratio_sd", "spread_of": "path_length_ratio", "goal": "in_range",
                           "lower": 0.0, "upper": SD_LIMIT}],
            "optimize": {"starts": 0, "seed": 1}, "validation": {"scenarios": HELD},
            "executor": {"kind": "serial"}, "output": "out"}
    spec.update(over)
    path = tmp_path / "flights.yaml"
    path.write_text(yaml.safe_dump(spec, sort_keys=False))
    return str(path)


def test_ratios_to_the_reference_and_the_spread_across_flights_are_modelled_and_optimised(tmp_path, monkeypatch):
    monkeypatch.setenv("RSM_TUNE_FIGURES", "off")
    path = _campaign(tmp_path, confirm={"runs": 1})
    proc = run_cli("run", path, "--quiet")
    assert proc.returncode == 0, proc.stderr
    out = tmp_path / "out"
    con = sqlite3.connect(out / "runs.sqlite")
    kinds = dict(con.execute("SELECT kind, COUNT(*) FROM runs GROUP BY kind").fetchall())
    ref = {s: json.loads(r) for s, r in con.execute("SELECT scenario, responses FROM runs WHERE kind = 'reference'")}
    con.close()
    # the reference flies each training flight and each held-out one once; its path is the flight's length
    assert kinds["reference"] == len(TRAIN) + len(HELD)
    assert {s: r["path_length"] for s, r in ref.items()} == {s["name"]: s["length"] for s in TRAIN + HELD}
    fits = json.loads((out / "analysis.json").read_text())["responses"]
    # the two surfaces are recovered: mean over the flights 1 + m, SD across them v (the quadratic is exact)
    c = load_campaign(path)
    with Store(out) as store:
        frame = relative_frame(c.frozen, c.seeded, store)
    z = frame["scenario"].map({s["name"]: s["z"] for s in TRAIN})
    np.testing.assert_allclose(frame["path_length_ratio"], 1 + m(frame.x, frame.y) + z * v(frame.x), rtol=1e-12)
    a = analyze_campaign(c.frozen, frame, features=c.flight_features).fits
    xs, ys = np.array([-0.7, 0.2, 1.1]), np.array([0.4, -0.9, 0.0])
    pts = np.column_stack([xs, ys])
    np.testing.assert_allclose(a["path_length_ratio"].predict(pts).mean, 1 + m(xs, ys), atol=1e-9)
    np.testing.assert_allclose(a["path_length_ratio_sd"].predict(pts).mean, v(xs), atol=1e-9)
    assert set(fits) == {"path_length_ratio", "path_length_ratio_sd"}
    # mean minimised subject to SD <= 0.12: v(x) <= 0.12 needs x >= 0.8, and m falls towards x = 0.5, so x = 0.8
    best = json.loads((out / "optimum.json").read_text())["solutions"][0]["factors_actual"]
    assert best["x"] == pytest.approx(0.8, abs=2e-3) and best["y"] == pytest.approx(0.0, abs=2e-3)
    val = json.loads((out / "validation.json").read_text())
    zh = np.array([s["z"] for s in HELD])
    for p, (x, y) in {"tuned": (best["x"], best["y"]), "defaults": (0.0, 0.0)}.items():
        got = val["responses"]["path_length_ratio"]["per_scenario"][p]
        np.testing.assert_allclose(got, 1 + m(x, y) + zh * v(x), rtol=1e-9)
        assert val["spreads"]["path_length_ratio_sd"]["sd"][p] == pytest.approx(v(x) * np.std(zh, ddof=1), rel=1e-9)
    assert "path_length_ratio_sd" not in val["responses"]  # a spread has no value per flight: its own section
    manifest = (out / "manifest.json").read_bytes()
    again = run_cli("run", path, "--quiet")
    assert again.returncode == 0 and "0 run(s) executed now" in again.stdout
    # a later step's runs (the held-out flights' and their reference runs) left every earlier step up to date
    steps = [line for line in again.stdout.splitlines() if line.startswith("  ")]
    assert steps and all(": up to date" in line for line in steps), again.stdout
    assert (out / "manifest.json").read_bytes() == manifest


@pytest.mark.parametrize("over, needle", [
    ({"reference": None}, "responses[0].ratio_of: a ratio needs a reference section"),
    ({"responses": [{"name": "path_length"}]}, "reference: no response has ratio_of"),
    ({"scenarios": TRAIN[:1]}, "responses[1].spread_of: a spread across scenarios needs two scenarios or more"),
    ({"responses": [{"name": "r", "ratio_of": "path_length"}, {"name": "s", "spread_of": "nothing"}]},
     "responses[1].spread_of: 'nothing' is not a declared response"),
    ({"responses": [{"name": "r", "ratio_of": "r"}]}, "responses[0].ratio_of: 'r' must be a response the target"),
    ({"reference": {"methd": "ref"}}, "reference: unknown parameter 'methd' (the reference sets factors or fixed"),
])
def test_bad_reference_and_derived_responses_are_refused_before_any_run(tmp_path, over, needle):
    path = _campaign(tmp_path, **over)
    if over.get("reference", 1) is None:
        data = yaml.safe_load(open(path))
        del data["reference"]
        open(path, "w").write(yaml.safe_dump(data))
    assert_input_error(run_cli("run", path, "--quiet"), "flights.yaml", needle)
    assert not (tmp_path / "out").exists()


@pytest.mark.parametrize("length", [-25, 0])
def test_a_reference_of_zero_or_below_on_a_flight_is_refused_by_name(tmp_path, monkeypatch, length):
    """Issue 35, item 14: a negative reference value silently turned a ratio_of goal round (a minimised ratio
    over -25 m seeks the longest path), and a zero one left its flight out unsaid; both are refused, naming the
    ratio, the flight and the value, and the stored runs are kept."""
    monkeypatch.setenv("RSM_TUNE_FIGURES", "off")
    flights = [dict(TRAIN[0]), {**TRAIN[1], "length": length}, dict(TRAIN[2])]
    path = _campaign(tmp_path, scenarios=flights)
    assert_input_error(run_cli("run", path, "--quiet"), "flights.yaml", "responses.path_length_ratio.ratio_of",
                       "path_length is", f"{length:g} on flight 'mid'", "positive reference value")
    con = sqlite3.connect(tmp_path / "out" / "runs.sqlite")
    assert con.execute("SELECT COUNT(*) FROM runs WHERE kind = 'reference' AND status = 'ok'").fetchone()[0] == 3
    con.close()
    assert not (tmp_path / "out" / "analysis.json").exists()
