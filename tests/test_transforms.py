"""The power, log10 and sqrt response transforms: the model is fitted to the transformed response (numpy least
squares on it by hand) and its predictions and intervals are transformed back."""
import numpy as np
import pandas as pd
import pytest
from scipy import stats

from rsm_tune.design import ccd
from rsm_tune.errors import InputError
from rsm_tune.factors import Factor
from rsm_tune.model import fit

F2 = [Factor("a", 0, 10), Factor("b", 100, 200)]

# each transform by hand: forward, backward, and whether it reverses order (interval ends swap)
HAND = {
    "log10": (np.log10, lambda z: 10.0 ** z, False),
    "sqrt": (np.sqrt, lambda z: z ** 2, False),
    "power:2": (lambda y: y ** 2, lambda z: z ** 0.5, False),
    "power:0.25": (lambda y: y ** 0.25, lambda z: z ** 4, False),
    "power:-0.5": (lambda y: y ** -0.5, lambda z: z ** -2, True),
}


def _cols(X):
    a, b = X.T
    return np.column_stack([np.ones(len(X)), a, b, a * b, a ** 2, b ** 2])


def _data(seed=0):
    """A positive response on a rotatable CCD (13 runs, 5 centre points), log-normal noise."""
    d = ccd(F2, alpha="rotatable", center=5)
    X = d[["a_coded", "b_coded"]].to_numpy()
    rng = np.random.default_rng(seed)
    d["y"] = np.exp(1.5 + 0.4 * X[:, 0] - 0.25 * X[:, 1] + 0.1 * X[:, 0] * X[:, 1] - 0.15 * X[:, 0] ** 2
                    - 0.1 * X[:, 1] ** 2 + rng.normal(0, 0.05, len(X)))
    return d, X


@pytest.mark.parametrize("transform", list(HAND))
def test_coefficients_are_least_squares_on_the_transformed_response(transform):
    fwd, _, _ = HAND[transform]
    d, X = _data()
    m = fit(d, F2, "y", transform=transform)
    M, z = _cols(X), fwd(d["y"].to_numpy())
    beta, *_ = np.linalg.lstsq(M, z, rcond=None)
    assert list(m.terms) == ["Intercept", "a", "b", "a:b", "a^2", "b^2"]
    np.testing.assert_allclose(m.coefficients.coef, beta, rtol=1e-9, atol=1e-12)
    e = z - M @ beta
    n, p = M.shape
    a = m.anova.set_index("source")
    assert a.loc["Residual", "ss"] == pytest.approx(e @ e, rel=1e-9)
    assert a.loc["Cor Total", "ss"] == pytest.approx(((z - z.mean()) ** 2).sum(), rel=1e-10)
    assert m.fit["std_dev"] == pytest.approx(np.sqrt(e @ e / (n - p)), rel=1e-9)
    assert m.transform == transform
    np.testing.assert_allclose(m.observed, d["y"].to_numpy())  # the observations stay in the response's units


@pytest.mark.parametrize("transform", list(HAND))
def test_predictions_and_intervals_are_transformed_back(transform):
    fwd, back, decreasing = HAND[transform]
    d, X = _data(1)
    m = fit(d, F2, "y", transform=transform)
    M, z = _cols(X), fwd(d["y"].to_numpy())
    n, p = M.shape
    xtx_inv = np.linalg.inv(M.T @ M)
    beta = xtx_inv @ M.T @ z
    mse = ((z - M @ beta) ** 2).sum() / (n - p)
    t = stats.t.ppf(0.975, n - p)
    x0c = np.array([0.4, -0.7])
    m0 = _cols(x0c[None, :])[0]
    z0, h0 = m0 @ beta, m0 @ xtx_inv @ m0
    ci_z = np.array([z0 - t * np.sqrt(mse * h0), z0 + t * np.sqrt(mse * h0)])
    pi_z = np.array([z0 - t * np.sqrt(mse * (1 + h0)), z0 + t * np.sqrt(mse * (1 + h0))])
    # on the model's scale
    raw = m.predict(x0c[None, :], coded=True, original=False)
    assert raw["mean"][0] == pytest.approx(z0, rel=1e-10)
    np.testing.assert_allclose(raw["ci"][0], ci_z, rtol=1e-9)
    np.testing.assert_allclose(raw["pi"][0], pi_z, rtol=1e-9)
    # in the response's units: every number transformed back, low end first
    order = slice(None, None, -1) if decreasing else slice(None)
    out = m.predict({"a": 5 + 0.4 * 5, "b": 150 - 0.7 * 50})
    assert out.mean == pytest.approx(back(z0), rel=1e-9)
    np.testing.assert_allclose(out.ci, back(ci_z)[order], rtol=1e-9)
    np.testing.assert_allclose(out.pi, back(pi_z)[order], rtol=1e-9)
    assert out.ci[0] < out.mean < out.ci[1] and out.pi[0] < out.ci[0] and out.ci[1] < out.pi[1]
    # at the runs: the fitted values transformed back
    np.testing.assert_allclose(m.predict(X, coded=True)["mean"], back(M @ beta), rtol=1e-9)


@pytest.mark.parametrize("transform,label", [("log10", "log10(y)"), ("sqrt", "sqrt(y)"), ("power:2", "(y)^2"),
                                             ("power:-0.5", "(y)^-0.5")])
def test_the_equations_name_the_transformed_response(transform, label):
    d, _ = _data(2)
    m = fit(d, F2, "y", transform=transform)
    assert m.equation_coded.startswith(f"{label} = ") and m.equation_actual.startswith(f"{label} = ")


def test_the_transforms_domains():
    d, X = _data(3)
    zero = d.assign(y=d["y"] - d["y"].min())  # one run at exactly 0
    m = fit(zero, F2, "y", transform="sqrt")  # sqrt accepts 0
    beta, *_ = np.linalg.lstsq(_cols(X), np.sqrt(zero["y"].to_numpy()), rcond=None)
    np.testing.assert_allclose(m.coefficients.coef, beta, rtol=1e-9, atol=1e-12)
    for transform in ("log10", "power:2", "power:-0.5"):
        with pytest.raises(InputError, match=f"the {transform} transform needs positive values"):
            fit(zero, F2, "y", transform=transform)
    with pytest.raises(InputError, match="the sqrt transform needs non-negative values"):
        fit(zero.assign(y=zero["y"] - 1.0), F2, "y", transform="sqrt")
    with pytest.raises(InputError, match="power needs a number"):
        fit(d, F2, "y", transform="power:x")


def test_power_one_is_the_untransformed_model():
    d, _ = _data(4)
    plain, power = fit(d, F2, "y"), fit(d, F2, "y", transform="power:1")
    np.testing.assert_allclose(power.coefficients.coef, plain.coefficients.coef, rtol=1e-12)
    at = pd.DataFrame({"a": [2.0, 8.0], "b": [120.0, 190.0]}).to_numpy()
    np.testing.assert_allclose(power.predict(at)["pi"], plain.predict(at)["pi"], rtol=1e-10)


def test_box_cox_says_when_lambda_sits_at_the_edge_of_its_grid():
    from rsm_tune.transforms import box_cox
    x = np.linspace(-1, 1, 15)
    X = np.column_stack([np.ones(15), x])
    # y^-4 is exactly linear in x: the likelihood rises past the grid's lower end, -3
    low = box_cox((2 + x) ** -0.25, X)
    assert low.edge == "lower" and low.lam == pytest.approx(-3, abs=1e-4)
    assert "lower edge of the grid [-3, 3]" in low.note
    high = box_cox((2 + x) ** 0.25, X)  # y^4 linear: past the upper end
    assert high.edge == "upper" and "at least 3" in high.note
    inside = box_cox(np.exp(x + 0.1 * np.sin(7 * x)), X)  # a log-linear response: lambda near 0
    assert inside.edge is None and inside.note is None and abs(inside.lam) < 0.5
    m = fit(pd.DataFrame({"x": x, "y": (2 + x) ** -0.25}), ["x"], "y", model="linear")
    assert m.to_dict()["box_cox"]["edge"] == "lower" and "lower edge" in m.summary()


def _rate(seed=0, lo=0.0, hi=1.0):
    """A success rate on the rotatable CCD: near its upper bound over much of the region, 1 exactly at two runs."""
    d = ccd(F2, alpha="rotatable", center=5)
    X = d[["a_coded", "b_coded"]].to_numpy()
    rng = np.random.default_rng(seed)
    u = 1 / (1 + np.exp(-(1.5 + 1.2 * X[:, 0] - 0.5 * X[:, 1] - 0.3 * X[:, 0] ** 2 + rng.normal(0, 0.1, len(X)))))
    u[np.argsort(X[:, 0])[-2:]] = 1.0  # all flights succeeded at the two runs of highest a
    d["s"] = lo + (hi - lo) * u
    return d, X


@pytest.mark.parametrize("lo,hi,name", [(0.0, 1.0, "logit"), (0.0, 100.0, "logit:0:100")])
def test_the_logit_fit_is_statsmodels_ols_on_the_logit(lo, hi, name):
    """Issue 34: the logit of a bounded response, ln((y - LO) / (HI - y)), values at a bound moved inside by
    0.005 of the span; the fit is statsmodels' OLS on that (computed here by hand), its back-transformed
    predictions and interval ends lie strictly inside the bounds, even far outside the design region."""
    import statsmodels.api as sm
    d, X = _rate(lo=lo, hi=hi)
    m = fit(d, F2, "s", transform=name)
    eps = 0.005 * (hi - lo)
    y = np.clip(d["s"].to_numpy(), lo + eps, hi - eps)
    z = np.log((y - lo) / (hi - y))
    ols = sm.OLS(z, _cols(X)).fit()
    np.testing.assert_allclose(m.coefficients.coef, ols.params, rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(m.coefficients.std_err, ols.bse, rtol=1e-9)
    assert m.fit["r2"] == pytest.approx(ols.rsquared, rel=1e-10)
    assert any("2 run(s) at a bound of its logit transform" in w for w in m.warnings)
    far = np.array([[x, yy] for x in np.linspace(-3, 3, 7) for yy in np.linspace(-3, 3, 7)])
    pr = m.predict(far, coded=True)
    zf = ols.get_prediction(_cols(far)).summary_frame(alpha=0.05)
    np.testing.assert_allclose(pr.mean, lo + (hi - lo) / (1 + np.exp(-zf["mean"].to_numpy())), rtol=1e-9)
    np.testing.assert_allclose(pr.pi[:, 1], lo + (hi - lo) / (1 + np.exp(-zf["obs_ci_upper"].to_numpy())),
                               rtol=1e-9)
    for v in (pr.mean, pr.ci, pr.pi):
        assert np.all((v >= lo) & (v <= hi))
    assert m.transform == name and m.equation_coded.startswith("logit(s)" if hi == 1 else "logit((s - 0) / 100)")


def test_logit_bounds_and_domain():
    d, _ = _rate()
    with pytest.raises(InputError, match=r"needs values within its bounds \[0, 0.9\]"):
        fit(d, F2, "s", transform="logit:0:0.9")
    for bad in ("logit:1:0", "logit:0", "logit:a:b", "logit:0:inf"):
        with pytest.raises(InputError, match="logit:LO:HI with finite LO < HI"):
            fit(d, F2, "s", transform=bad)


def test_bounds_without_a_logit_clip_predictions_and_say_so():
    """Issue 34 (a success rate predicted as 1.035 [0.88, 1.19]): with bounds but no logit the model is the
    untransformed least squares, and its predictions and interval ends are clipped to the bounds, with a flag."""
    d, X = _rate()
    free, bounded = fit(d, F2, "s"), fit(d, F2, "s", bounds=(0, 1))
    np.testing.assert_allclose(bounded.coefficients.coef, free.coefficients.coef)
    pts = np.array([[1.4, -1.4], [0.0, 0.0], [-3.0, 3.0]])
    raw, clipped = free.predict(pts, coded=True), bounded.predict(pts, coded=True)
    assert raw.pi[0, 1] > 1  # the unbounded model's interval leaves [0, 1] there
    for a, b in ((raw.mean, clipped.mean), (raw.ci, clipped.ci), (raw.pi, clipped.pi)):
        np.testing.assert_allclose(b, np.clip(a, 0, 1))
    assert any("clipped to its bounds [0, 1]" in f for f in bounded.flags)
    assert bounded.to_dict()["clipped_to"] == [0.0, 1.0] and "clipped_to" not in free.to_dict()
    from rsm_tune.modelspec import ModelSpec
    stored = ModelSpec.from_stored(bounded.to_dict(), F2)  # a stored analysis predicts within them too
    assert stored.mean(pts).max() <= 1.0
    with pytest.raises(InputError, match=r"s: run \d+: value [\d.]+ lies outside its bounds \[0, 0.95\]"):
        fit(d, F2, "s", bounds=(0, 0.95))


def test_box_cox_is_a_typed_result_whose_lambda_is_scipys():
    """issue 37, typed results: box_cox returns a frozen BoxCox; with the intercept alone its best lambda is
    scipy.stats.boxcox's maximum-likelihood lambda (the normalised transform's SS is the profile likelihood)."""
    import dataclasses

    from rsm_tune.transforms import BoxCox, BoxCoxCurve, box_cox
    rng = np.random.default_rng(11)
    y = np.exp(rng.normal(1.0, 0.8, 40))
    X = np.ones((40, 1))
    bc = box_cox(y, X)
    assert isinstance(bc, BoxCox) and isinstance(bc.curve, BoxCoxCurve)
    _, lam = stats.boxcox(y)
    assert bc.lam == pytest.approx(lam, abs=1e-4)
    gm = np.exp(np.log(y).mean())

    def sse(L):  # the normalised transform's residual SS about its mean, by hand
        z = gm * np.log(y) if L == 0 else (y ** L - 1) / (L * gm ** (L - 1))
        return float(((z - z.mean()) ** 2).sum())
    assert bc.sse_min == pytest.approx(sse(bc.lam), rel=1e-9)
    limit = sse(bc.lam) * (1 + stats.t.ppf(0.975, 39) ** 2 / 39)
    assert bc.curve.limit == pytest.approx(np.log(limit), rel=1e-9)
    assert sse(bc.ci[0]) == pytest.approx(limit, rel=1e-6) and sse(bc.ci[1]) == pytest.approx(limit, rel=1e-6)
    assert bc.curve.lambdas == pytest.approx(np.linspace(-3, 3, 121).tolist())
    assert bc.curve.ln_sse[60] == pytest.approx(np.log(sse(0.0)), rel=1e-9)  # the grid's middle: lambda 0
    assert bc.recommended == "log" and bc.edge is None and bc.note is None
    with pytest.raises(dataclasses.FrozenInstanceError):
        bc.lam = 1.0


def test_box_cox_json_keeps_todays_keys_and_the_summary_its_line():
    from rsm_tune.transforms import BoxCox, box_cox
    x = np.linspace(-1, 1, 15)
    X = np.column_stack([np.ones(15), x])
    bc = box_cox(np.exp(x + 0.1 * np.sin(7 * x)), X)
    data = bc.to_dict()
    assert list(data) == ["lambda", "ci", "recommended", "sse_min", "edge", "note", "curve"]
    assert list(data["curve"]) == ["lambda", "ln_sse", "limit"]
    assert data["lambda"] == bc.lam and data["ci"] == list(bc.ci) and isinstance(data["ci"], list)
    assert BoxCox.from_dict(data).to_dict() == data
    assert bc.summary() == (f"Box-Cox: best lambda {bc.lam:.3f}, 95% CI [{bc.ci[0]:.3f}, {bc.ci[1]:.3f}], "
                            f"recommended transform: {bc.recommended}")
    low = box_cox((2 + x) ** -0.25, X)
    assert low.summary().endswith(f" ({low.note})") and "lower edge" in low.note
    without = BoxCox(0.5, (0.1, 0.9), "sqrt", 1.0)  # no curve (SS_min 0): the key is left out
    assert list(without.to_dict()) == ["lambda", "ci", "recommended", "sse_min", "edge", "note"]
