"""The tuned-parameter file: which fixed values travel, the provenance, and whether a confirmation belongs."""
import json

import pytest
import yaml

from rsm_tune.campaign import load_campaign
from rsm_tune.confirm import Confirmation, ResponseCheck
from rsm_tune.goals import Goal
from rsm_tune.optimum import Optimum, Solution
from rsm_tune.tuned import RUN_SETTINGS, confirms, tuned_params, tuned_text
from tests.campaign_helpers import toy_campaign
from tests.conftest import run_cli


def _campaign(tmp_path):
    return load_campaign(toy_campaign(tmp_path, fixed={"shift": 0.5, "timeout_s": 3, "label": "a", "flag": True}))


def test_fixed_values_that_are_target_parameters_travel(tmp_path):
    c = _campaign(tmp_path)
    # without declared names: numeric, not a bool, not a run setting
    assert tuned_params(c.frozen, {"x": 0.25, "y": -1}, names=None, target=c.import_target) == {"shift": 0.5, "x": 0.25,
                                                                                            "y": -1.0}
    assert "timeout_s" in RUN_SETTINGS
    # with declared names: exactly those
    assert tuned_params(c.frozen, {"x": 1, "y": 2}, names=["label", "x", "y"]) == {"label": "a", "x": 1.0, "y": 2.0}


def _optimum(x):
    sol = Solution(1, {"x": x, "y": 0.0}, {"x": x, "y": 0.0}, {"out": {"mean": 9.0, "ci": [8, 10], "pi": [7, 11]}},
                   {"out": 0.9, "overall": 0.9})
    return Optimum({"out": Goal("out", "maximize", lower=0, upper=10)}, [sol])


def test_text_and_whether_a_confirmation_belongs(tmp_path):
    c = _campaign(tmp_path)
    conf = Confirmation({"x": 0.5, "y": 0.0}, 2, {"out": ResponseCheck(2, 0, 9.1, 9.0, (7.0, 11.0), True, True, 0.0)})
    assert confirms(conf, _optimum(0.5)) and not confirms(conf, _optimum(0.6)) and not confirms(None, _optimum(0.5))
    data = yaml.safe_load(tuned_text(c.frozen, _optimum(0.5), conf, "2026-01-02T03:04:05", names=["x", "y"]))
    assert data["params"] == {"x": 0.5, "y": 0.0}
    prov = data["provenance"]
    assert prov["campaign"] == "toy" and prov["campaign_hash"] == c.content_hash()
    assert prov["date"] == "2026-01-02T03:04:05" and prov["desirability"] == 0.9
    assert prov["predicted"] == {"out": {"mean": 9.0, "pi": [7, 11]}}
    assert prov["confirmation"]["passed"] is True and prov["confirmation"]["responses"]["out"]["pass"] is True
    made = yaml.safe_load(tuned_text(c.frozen, _optimum(0.5), None, target=c.import_target))
    assert made["provenance"]["confirmation"] is None


def test_numbers_are_written_without_float_noise(tmp_path):
    """issue 24: tuned.yaml's numbers have at most 10 significant digits; the optimum itself is not rounded."""
    c = _campaign(tmp_path)
    x, y = 3.9999999999999996, 1.23456789012345
    sol = Solution(1, {"x": x, "y": y}, {"x": x, "y": y},
                   {"out": {"mean": 9.000000000000002, "ci": [8, 10], "pi": [6.999999999999999, 11.00000000000001]}},
                   {"out": 0.30000000000000004, "overall": 0.30000000000000004})
    text = tuned_text(c.frozen, Optimum({"out": Goal("out", "maximize", lower=0, upper=10)}, [sol]), names=["x", "y"])
    assert "x: 4.0\n" in text and "y: 1.23456789\n" in text and "desirability: 0.3\n" in text
    data = yaml.safe_load(text)
    assert data["params"] == {"x": 4.0, "y": 1.23456789}
    assert data["provenance"]["predicted"] == {"out": {"mean": 9.0, "pi": [7.0, 11.0]}}
    assert sol.factors_actual == {"x": 3.9999999999999996, "y": 1.23456789012345}


def test_a_numeric_level_reaches_the_target_and_the_exports_as_a_number(tmp_path, monkeypatch):
    """Issue 35 item 11: a categorical factor's levels [1, 2, 3] reached the target as the text "1" (the spec
    turned every level into text), and rsm-tune's own tuned.yaml from a categorical campaign could not be
    exported (a level is no number). The target gets the level as declared, tuned.yaml holds it so, and
    json and ros2 export what tuned.yaml holds."""
    monkeypatch.setenv("RSM_TUNE_FIGURES", "off")
    path = toy_campaign(tmp_path, target="toy_targets:gears",
                        factors=[{"name": "x", "low": -1, "high": 1}, {"name": "gear", "levels": [1, 2, 3]},
                                 {"name": "y", "low": -1, "high": 1}],
                        design={"type": "ccd", "alpha": "face", "center": 2, "seed": 2},
                        optimize={"starts": 0, "seed": 0})
    done = run_cli("run", path, "--quiet")
    assert done.returncode == 0, done.stderr
    tuned = yaml.safe_load((tmp_path / "out" / "tuned.yaml").read_text())["params"]
    # by hand: 2 g - (x - 0.2 g)^2 - y^2 peaks at g = 3 (the largest), x = 0.6, y = 0
    assert tuned["gear"] == 3 and type(tuned["gear"]) is int
    assert tuned["x"] == pytest.approx(0.6, abs=1e-4) and tuned["y"] == pytest.approx(0.0, abs=1e-4)
    out = json.loads(run_cli("export", tmp_path / "out" / "tuned.yaml", "--to", "json").stdout)
    assert out["params"] == tuned and type(out["params"]["gear"]) is int
    ros2 = run_cli("export", tmp_path / "out" / "tuned.yaml", "--to", "ros2", "--name", "gearbox")
    assert ros2.returncode == 0, ros2.stderr
    assert yaml.safe_load(ros2.stdout) == {"gearbox": {"ros__parameters": tuned}}


def test_a_text_level_is_written_as_text(tmp_path):
    """Issue 35 item 11: a level declared as text stays text in tuned.yaml, a number a number (int or float)."""
    c = load_campaign(toy_campaign(tmp_path, factors=[{"name": "x", "low": -1, "high": 1},
                                                      {"name": "y", "low": -1, "high": 1},
                                                      {"name": "mode", "levels": ["fast", 2, 0.5]}]))
    assert tuned_params(c.frozen, {"x": 0.5, "mode": "fast"}, names=[]) == {"x": 0.5, "mode": "fast"}
    assert tuned_params(c.frozen, {"x": 0.5, "mode": "2"}, names=[])["mode"] == 2
    assert tuned_params(c.frozen, {"x": 0.5, "mode": "0.5"}, names=[])["mode"] == 0.5
    assert c.declared({"mode": "2", "x": 1.0, "other": "2"}) == {"mode": 2, "x": 1.0, "other": "2"}


def test_tuned_yaml_follows_the_campaigns_content_hash_when_nothing_else_moved(tmp_path, monkeypatch):
    """tuned.yaml's provenance holds the campaign's content hash, which a world's or a fixed file's content (or
    how it is read) moves while the campaign file and its runs stay the same: the committed warehouse-ccd
    tuned.yaml kept a hash its store no longer had, its step up to date. The step's inputs hold the hash."""
    import rsm_tune.steps
    import rsm_tune.tuned

    monkeypatch.setenv("RSM_TUNE_FIGURES", "off")
    path = toy_campaign(tmp_path, optimize={"starts": 0, "seed": 0})
    assert run_cli("run", path, "--quiet").returncode == 0
    tuned = tmp_path / "out" / "tuned.yaml"
    first = yaml.safe_load(tuned.read_text())["provenance"]["campaign_hash"]
    assert first == load_campaign(path).content_hash()
    for module in (rsm_tune.steps, rsm_tune.tuned):  # the hash moves; the file, the runs and the store do not
        monkeypatch.setattr(module, "content_hash", lambda spec: "0123456789abcdef")
    again = run_cli("run", path, "--quiet", "--format", "json")
    assert again.returncode == 0, again.stderr
    assert json.loads(again.stdout)["executed"] == 0
    assert yaml.safe_load(tuned.read_text())["provenance"]["campaign_hash"] == "0123456789abcdef"
