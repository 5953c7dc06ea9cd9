"""Campaign analysis: claims from the literature checked against the fitted model."""
import math

import numpy as np
import pytest

from rsm_tune.analysis import ZERO_BASE_RTOL, analyze_campaign, check_claims
from rsm_tune.campaign import load_campaign
from rsm_tune.design import ccd
from rsm_tune.factors import Factor
from rsm_tune.model import fit
from rsm_tune.responsespec import ClaimSpec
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
    result = analyze_campaign(load_campaign(path).frozen, store.frame())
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


F2 = [Factor("a", 0, 10), Factor("b", -2, 2)]


def _claim_fits():
    """Exact quadratics on a rotatable CCD (coded a, b within +-sqrt 2): z < 0 everywhere, w = 0 at the centre."""
    d = ccd(F2, alpha="rotatable", center=5)
    a, b = d["a_coded"].to_numpy(), d["b_coded"].to_numpy()
    d["z"] = -5 + a + 0.5 * b ** 2
    d["w"] = 3 * a + b ** 2
    return {r: fit(d, F2, r) for r in ("z", "w")}, d


def _claims(*items):
    return [ClaimSpec.model_validate(c) for c in items]


def test_a_negative_responses_change_keeps_its_sign():
    """issue 23 item 7: z from -6 to -4 (a 0 -> 10, coded -1 -> 1) rises by 2, +33.3 % of |-6|, not -33 %."""
    fits, _ = _claim_fits()
    up, down = check_claims(fits, F2, _claims({"response": "z", "factor": "a", "from": 0, "to": 10, "change_pct": 20},
                                               {"response": "z", "factor": "a", "from": 10, "to": 0, "change_pct": 20}))
    assert up["predicted_from"] == pytest.approx(-6.0) and up["predicted_to"] == pytest.approx(-4.0)
    assert up["predicted_pct"] == pytest.approx(100 * 2 / 6) and up["agrees"] is True and up["note"] is None
    assert down["predicted_pct"] == pytest.approx(100 * -2 / 4) and down["agrees"] is False
    assert {"response", "factor", "from", "to", "at", "change_pct", "source", "predicted_from", "predicted_to",
            "predicted_pct", "agrees", "note"} == set(up)


def test_a_base_at_zero_gives_no_percentage():
    """issue 23 item 7: w(a = 5) = 0 (the centre) to w(a = 10) = 3; the sign still agrees with +10 %."""
    fits, d = _claim_fits()
    (got,) = check_claims(fits, F2, _claims({"response": "w", "factor": "a", "from": 5, "to": 10, "change_pct": 10}))
    assert got["predicted_from"] == pytest.approx(0.0, abs=1e-9) and got["predicted_to"] == pytest.approx(3.0)
    assert got["predicted_pct"] is None and got["agrees"] is True
    scale = np.abs(d["w"]).max()  # 3 sqrt 2 at the axial points of a
    assert scale == pytest.approx(3 * math.sqrt(2))
    assert "at or near zero" in got["note"] and f"{ZERO_BASE_RTOL:g} x the largest |w| observed, 4.243" in got["note"]


def test_a_base_just_above_the_tolerance_gets_its_percentage():
    """issue 23 item 7: w(a) at b = 0 is 3 (a - 5) / 5; a base of 2 x the tolerance is not flagged."""
    fits, _ = _claim_fits()
    base = 2 * ZERO_BASE_RTOL * 3 * math.sqrt(2)
    a0 = 5 + 5 * base / 3
    (got,) = check_claims(fits, F2, _claims({"response": "w", "factor": "a", "from": a0, "to": 10, "change_pct": 10}))
    assert got["predicted_from"] == pytest.approx(base, rel=1e-6)
    assert got["predicted_pct"] == pytest.approx(100 * (3 - base) / base, rel=1e-6) and got["note"] is None


def test_a_claim_outside_the_runs_is_flagged_as_extrapolated():
    """issue 23 item 7: the runs cover a in 5 +- 5 sqrt 2 and b in +-2 sqrt 2; a = 15 and b = 4 lie outside."""
    fits, _ = _claim_fits()
    (got,) = check_claims(fits, F2, _claims({"response": "z", "factor": "a", "from": 0, "to": 15, "at": {"b": 4},
                                             "change_pct": 5}))
    # coded a -1 -> 2, b 2: z = -5 - 1 + 2 = -4 -> -5 + 2 + 2 = -1
    assert got["predicted_pct"] == pytest.approx(100 * 3 / 4) and got["agrees"] is True
    lo, hi = 5 - 5 * math.sqrt(2), 5 + 5 * math.sqrt(2)
    assert f"to = 15 lies outside the runs' a range [{lo:.6g}, {hi:.6g}]" in got["note"]
    assert f"at.b = 4 lies outside the runs' b range [{-2 * math.sqrt(2):.6g}, {2 * math.sqrt(2):.6g}]" in got["note"]
    assert "from = 0" not in got["note"]
