"""Campaign analysis: claims from the literature checked against the fitted model."""
import pytest

from rsm_tune.analysis import analyze_campaign
from rsm_tune.campaign import load_campaign
from rsm_tune.store import open_store
from rsm_tune.workflow import run_campaign
from tests.campaign_helpers import toy_campaign
from tests.conftest import assert_input_error, run_cli


def _truth(x, y):  # tests/toy_targets.py:quad, which the quadratic model reproduces exactly
    return 10 - (x - 0.5) ** 2 - 2 * (y + 0.25) ** 2 + 0.5 * x * y


def test_claims_get_the_models_own_change(tmp_path):
    claims = [{"response": "out", "factor": "x", "from": -1, "to": 1, "at": {"y": 0.5}, "change_pct": 20,
               "source": "a"},
              {"response": "out", "factor": "y", "from": -1, "to": 0.5, "change_pct": 5}]
    path = toy_campaign(tmp_path, claims=claims)
    run_campaign(path, quiet=True, analyse=False)
    store = open_store(tmp_path / "out")
    result = analyze_campaign(load_campaign(path), store.frame())
    store.close()
    got = result.to_dict()["claims"]
    want_1 = 100 * (_truth(1, 0.5) - _truth(-1, 0.5)) / _truth(-1, 0.5)
    want_2 = 100 * (_truth(0, 0.5) - _truth(0, -1)) / _truth(0, -1)  # x at its centre, 0
    assert got[0]["predicted_pct"] == pytest.approx(want_1, rel=1e-9) and got[0]["agrees"] is True
    assert got[1]["predicted_pct"] == pytest.approx(want_2, rel=1e-9)
    assert got[1]["agrees"] is (want_2 > 0)
    assert got[0]["predicted_from"] == pytest.approx(_truth(-1, 0.5), rel=1e-9)


def test_bad_claims_are_refused_before_running(tmp_path):
    path = toy_campaign(tmp_path, claims=[{"response": "nope", "factor": "x", "from": 0, "to": 1, "change_pct": 1}])
    assert_input_error(run_cli("run", path, "--quiet"), "claims[0].response", "unknown response 'nope'")
    path = toy_campaign(tmp_path, claims=[{"response": "out", "factor": "z", "from": 0, "to": 1, "change_pct": 1}])
    assert_input_error(run_cli("run", path, "--quiet"), "claims[0]", "unknown factor 'z'")
    assert not (tmp_path / "out").exists()
