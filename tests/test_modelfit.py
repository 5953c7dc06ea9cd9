"""ModelFit's typed parts: the stationary point of a known quadratic, predictions by hand, JSON shapes."""
import json

import numpy as np
import pytest
from scipy import stats

from rsm_tune.design import ccd
from rsm_tune.factors import Factor
from rsm_tune.model import fit
from rsm_tune.modelfit import FitStatistics, LackOfFit, Prediction
from rsm_tune.stationary import StationaryPoint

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
    assert list(sp.to_dict()) == ["coded", "actual", "predicted", "predicted_model_scale", "eigenvalues",
                                  "eigenvectors", "nature", "inside_region"]
    # the eigenvectors are numpy's eigh of the B matrix computed here, up to sign, one per eigenvalue
    lam, U = np.linalg.eigh(B)
    assert list(sp.eigenvalues) == pytest.approx(lam.tolist(), rel=1e-9)
    for i, v in enumerate(sp.to_dict()["eigenvectors"]):
        assert abs(float(np.dot(v, U[:, i]))) == pytest.approx(1.0, rel=1e-9)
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


def _exact(f, factors=F2, alpha="rotatable"):
    d = ccd(factors, alpha=alpha, center=5)
    X = d[[f"{g.name}_coded" for g in factors]].to_numpy()
    d["y"] = f(X)
    return d


@pytest.mark.parametrize("alpha", ["rotatable", "face"])
def test_an_exact_ridge_reads_flat_along_its_direction(alpha):
    """issue 23 item 10: y = 5 - (a - b)^2 (coded): B = [[-1, 1], [1, -1]], eigenvalues -2 and 0, flat along a + b."""
    sp = fit(_exact(lambda X: 5 - (X[:, 0] - X[:, 1]) ** 2, alpha=alpha), F2, "y").stationary_point
    assert sp.nature == "ridge" and sp.coded is None and sp.actual is None and sp.predicted is None
    assert sorted(sp.eigenvalues) == [pytest.approx(-2.0), 0.0]
    assert sp.note == "no unique stationary point (the fitted surface is flat along a + b, in coded units)"
    assert sp.to_dict()["note"] == sp.note


def test_a_perfect_plane_has_no_stationary_point_far_away():
    """issue 23 item 10: y = 5 + a - 2 b fitted with squares: B is rounding noise (about 1e-16), so zero."""
    sp = fit(_exact(lambda X: 5 + X[:, 0] - 2 * X[:, 1]), F2, "y").stationary_point
    assert sp.nature == "ridge" and sp.coded is None and sp.eigenvalues == (0.0, 0.0)
    assert sp.note == "no stationary point (the fitted surface has no curvature in any direction: it is a plane)"


def test_a_ridge_in_three_factors_names_a_basis_of_its_flat_plane():
    """issue 23 item 10: y = 5 - (x1 - x2)^2 + x3: B's null space is spanned by (1, 1, 0) and (0, 0, 1), and the
    surface slopes along x3."""
    F3 = [Factor("x1", 0, 1), Factor("x2", 0, 1), Factor("x3", 0, 1)]
    sp = fit(_exact(lambda X: 5 - (X[:, 0] - X[:, 1]) ** 2 + X[:, 2], F3), F3, "y").stationary_point
    assert sp.nature == "ridge" and sorted(sp.eigenvalues) == [pytest.approx(-2.0), 0.0, 0.0]
    assert sp.note == "no stationary point (the fitted surface has no curvature along x1 + x2 and x3, in coded " \
                      "units, and slopes)"


def test_an_exact_maximum_is_where_numpy_puts_it():
    """issue 23 item 10: a regular perfect fit keeps its stationary point, -B^-1 b / 2 by numpy."""
    d = _exact(lambda X: 5 - (X[:, 0] - 0.4) ** 2 - 2 * (X[:, 1] + 0.3) ** 2 + 0.5 * X[:, 0] * X[:, 1])
    X = d[["a_coded", "b_coded"]].to_numpy()
    M = np.column_stack([np.ones(len(X)), X, X[:, 0] * X[:, 1], X ** 2])
    beta, *_ = np.linalg.lstsq(M, d.y.to_numpy(), rcond=None)
    B = np.array([[beta[4], beta[3] / 2], [beta[3] / 2, beta[5]]])
    xs = -0.5 * np.linalg.solve(B, beta[1:3])
    sp = fit(d, F2, "y").stationary_point
    assert sp.nature == "maximum" and sp.note is None and "note" not in sp.to_dict()
    assert [sp.coded["a"], sp.coded["b"]] == pytest.approx(xs.tolist(), rel=1e-9)
    np.testing.assert_allclose(sorted(sp.eigenvalues), np.linalg.eigvalsh(B), rtol=1e-9)
