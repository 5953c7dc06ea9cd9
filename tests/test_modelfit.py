"""ModelFit's typed parts: the stationary point of a known quadratic, predictions by hand, JSON shapes."""
import json

import numpy as np
import pytest
from scipy import stats

from rsm_tune.design import Factor, ccd
from rsm_tune.model import fit
from rsm_tune.modelfit import FitStatistics, LackOfFit, Prediction, StationaryPoint

F2 = [Factor("a", 0, 10), Factor("b", -2, 2)]


def _data(noise=0.1, seed=3):
    d = ccd(F2, alpha="rotatable", center=5)
    X = d[["a_coded", "b_coded"]].to_numpy()
    d["y"] = 5 - (X[:, 0] - 0.4) ** 2 - 2 * (X[:, 1] + 0.3) ** 2 + np.random.default_rng(seed).normal(0, noise,
                                                                                                       len(d))
    return d, X


def test_parts_are_typed_and_match_numpy():
    d, X = _data()
    m = fit(d, F2, "y")
    assert isinstance(m.stats, FitStatistics) and m.fit is m.stats
    assert isinstance(m.lack_of_fit, LackOfFit) and isinstance(m.stationary_point, StationaryPoint)
    M = np.column_stack([np.ones(len(X)), X, X[:, 0] * X[:, 1], X ** 2])
    beta, *_ = np.linalg.lstsq(M, d.y.to_numpy(), rcond=None)
    r = d.y.to_numpy() - M @ beta
    mse = float(r @ r) / (len(X) - 6)
    assert m.stats.std_dev == pytest.approx(np.sqrt(mse), rel=1e-10) and m.df_resid == len(X) - 6
    # the stationary point of b0 + b'x + x'Bx: xs = -B^-1 b / 2, by hand from the coefficients
    b = beta[1:3]
    B = np.array([[beta[4], beta[3] / 2], [beta[3] / 2, beta[5]]])
    xs = -0.5 * np.linalg.solve(B, b)
    sp = m.stationary_point
    assert sp.nature == "maximum" and sp.inside_region
    assert [sp.coded["a"], sp.coded["b"]] == pytest.approx(xs.tolist(), rel=1e-9)
    assert sp.actual["a"] == pytest.approx(5 + 5 * xs[0], rel=1e-9)
    assert list(sp.to_dict()) == ["coded", "actual", "predicted", "predicted_model_scale", "eigenvalues", "nature",
                                  "inside_region"]
    # a prediction and its intervals at one point, by hand
    x0 = np.array([0.2, -0.1])
    m0 = np.array([1, *x0, x0[0] * x0[1], *(x0 ** 2)])
    h = m0 @ np.linalg.inv(M.T @ M) @ m0
    t = stats.t.ppf(0.975, len(X) - 6)
    p = m.predict(x0[None, :], coded=True, m=2)
    assert isinstance(p, Prediction) and p.mean.shape == (1,)
    assert p.mean[0] == pytest.approx(m0 @ beta, rel=1e-10)
    half = t * np.sqrt(mse * (0.5 + h))
    assert p.pi[0] == pytest.approx([m0 @ beta - half, m0 @ beta + half], rel=1e-9)
    assert p["ci"] is p.ci and json.dumps(p.to_dict())
    js = m.to_dict()
    assert js["fit"] == m.stats.to_dict() and js["lack_of_fit"]["df"] == m.lack_of_fit.df
    json.dumps(js)


def test_a_ridge_has_no_stationary_point():
    d = ccd(F2, alpha="face", center=3)
    X = d[["a_coded", "b_coded"]].to_numpy()
    # a ridge: B has a zero eigenvalue (the response depends on a + b only, squared)
    d["y"] = 3 - (X[:, 0] + X[:, 1]) ** 2 + np.random.default_rng(0).normal(0, 1e-9, len(d))
    sp = fit(d, F2, "y").stationary_point
    assert sp.nature == "ridge" and sp.coded is None
    assert "predicted_model_scale" not in sp.to_dict() and sp["nature"] == "ridge"
