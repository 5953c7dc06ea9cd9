"""The model against independent computations: numpy least squares, the hat matrix, scipy's F and t."""
import re

import numpy as np
import pandas as pd
import pytest
from scipy import stats

from rsm_tune.design import ccd
from rsm_tune.errors import InputError
from rsm_tune.factors import Factor
from rsm_tune.model import fit

F3 = [Factor("x1", 10, 20), Factor("x2", 0, 1), Factor("x3", -5, 5)]


def _design(center=6, alpha="rotatable"):
    return ccd(F3, alpha=alpha, center=center)


def _cols(X):
    x1, x2, x3 = X.T
    return np.column_stack([np.ones(len(X)), x1, x2, x3, x1 * x2, x1 * x3, x2 * x3, x1 ** 2, x2 ** 2, x3 ** 2])


def _noisy(seed=0, sd=0.4):
    d = _design()
    X = d[["x1_coded", "x2_coded", "x3_coded"]].to_numpy()
    rng = np.random.default_rng(seed)
    d["y"] = (50 + 3 * X[:, 0] - 2 * X[:, 1] + 0.5 * X[:, 2] + 1.5 * X[:, 0] * X[:, 1] - 2.5 * X[:, 0] ** 2
              - 1 * X[:, 2] ** 2 + rng.normal(0, sd, len(X)))
    return d, X


def test_coefficients_anova_and_lack_of_fit():
    d, X = _noisy()
    m = fit(d, F3, "y")
    M = _cols(X)
    y = d["y"].to_numpy()
    beta, *_ = np.linalg.lstsq(M, y, rcond=None)
    np.testing.assert_allclose(m.coefficients.coef, beta, rtol=1e-10, atol=1e-12)
    n, p = M.shape
    e = y - M @ beta
    sse = e @ e
    mse = sse / (n - p)
    sst = ((y - y.mean()) ** 2).sum()
    a = m.anova.set_index("source")
    assert a.loc["Model", "ss"] == pytest.approx(sst - sse, rel=1e-10)
    assert a.loc["Model", "df"] == 9
    f_model = (sst - sse) / 9 / mse
    assert a.loc["Model", "f"] == pytest.approx(f_model, rel=1e-10)
    assert a.loc["Model", "p"] == pytest.approx(stats.f.sf(f_model, 9, n - p), rel=1e-8)
    assert a.loc["Residual", "ss"] == pytest.approx(sse, rel=1e-10) and a.loc["Residual", "df"] == 10
    assert a.loc["Cor Total", "ss"] == pytest.approx(sst) and a.loc["Cor Total", "df"] == 19
    names = ["Intercept", "x1", "x2", "x3", "x1:x2", "x1:x3", "x2:x3", "x1^2", "x2^2", "x3^2"]
    for j, t in enumerate(names[1:], start=1):
        reduced = np.delete(M, j, axis=1)
        b2, *_ = np.linalg.lstsq(reduced, y, rcond=None)
        ss_t = ((y - reduced @ b2) ** 2).sum() - sse
        assert a.loc[t, "ss"] == pytest.approx(ss_t, rel=1e-9)
        assert a.loc[t, "f"] == pytest.approx(ss_t / mse, rel=1e-9)
        assert a.loc[t, "p"] == pytest.approx(stats.f.sf(ss_t / mse, 1, n - p), rel=1e-7)
    # lack of fit from the six centre points
    yc = y[(np.abs(X) < 1e-12).all(axis=1)]
    ss_pe = ((yc - yc.mean()) ** 2).sum()
    f_lof = ((sse - ss_pe) / 5) / (ss_pe / 5)
    assert m.lack_of_fit["df"] == 5 and m.lack_of_fit["pure_error_df"] == 5
    assert m.lack_of_fit["f"] == pytest.approx(f_lof, rel=1e-9)
    assert m.lack_of_fit["p"] == pytest.approx(stats.f.sf(f_lof, 5, 5), rel=1e-8)
    assert a.loc["Pure Error", "ss"] == pytest.approx(ss_pe, rel=1e-10)
    assert m.lack_of_fit_note is None
    # t tests of the coefficients
    cov = mse * np.linalg.inv(M.T @ M)
    np.testing.assert_allclose(m.coefficients.std_err, np.sqrt(np.diag(cov)), rtol=1e-9)
    tcrit = stats.t.ppf(0.975, n - p)
    np.testing.assert_allclose(m.coefficients.ci_low, beta - tcrit * np.sqrt(np.diag(cov)), rtol=1e-9, atol=1e-12)


def test_fit_statistics_and_diagnostics():
    d, X = _noisy(1)
    m = fit(d, F3, "y")
    M = _cols(X)
    y = d["y"].to_numpy()
    n, p = M.shape
    H = M @ np.linalg.inv(M.T @ M) @ M.T
    h = np.diag(H)
    yhat = H @ y
    e = y - yhat
    mse = e @ e / (n - p)
    sst = ((y - y.mean()) ** 2).sum()
    press = np.sum((e / (1 - h)) ** 2)
    f = m.fit
    assert f["std_dev"] == pytest.approx(np.sqrt(mse), rel=1e-10)
    assert f["mean"] == pytest.approx(y.mean())
    assert f["cv_percent"] == pytest.approx(100 * np.sqrt(mse) / y.mean(), rel=1e-10)
    assert f["r2"] == pytest.approx(1 - (e @ e) / sst, rel=1e-10)
    assert f["adj_r2"] == pytest.approx(1 - mse / (sst / (n - 1)), rel=1e-10)
    assert f["press"] == pytest.approx(press, rel=1e-9)
    assert f["pred_r2"] == pytest.approx(1 - press / sst, rel=1e-9)
    assert f["adeq_precision"] == pytest.approx((yhat.max() - yhat.min()) / np.sqrt(p * mse / n), rel=1e-9)
    r = e / np.sqrt(mse * (1 - h))
    t = r * np.sqrt((n - p - 1) / (n - p - r ** 2))
    dg = m.diagnostics
    np.testing.assert_allclose(dg.leverage, h, rtol=1e-9)
    np.testing.assert_allclose(dg.residual, e, atol=1e-9)
    np.testing.assert_allclose(dg.int_studentized, r, rtol=1e-8)
    np.testing.assert_allclose(dg.ext_studentized, t, rtol=1e-8)
    np.testing.assert_allclose(dg.cooks_d, r ** 2 * h / (p * (1 - h)), rtol=1e-8)
    np.testing.assert_allclose(dg.dffits, t * np.sqrt(h / (1 - h)), rtol=1e-8)
    # VIF: 1 / (1 - R^2) of each column regressed on the others
    for j in range(1, p):
        others = np.delete(M, j, axis=1)
        b, *_ = np.linalg.lstsq(others, M[:, j], rcond=None)
        res = M[:, j] - others @ b
        r2 = 1 - res @ res / ((M[:, j] - M[:, j].mean()) ** 2).sum()
        assert m.coefficients.vif[j] == pytest.approx(1 / (1 - r2), rel=1e-8)


def test_predictions_with_confidence_and_prediction_intervals():
    d, X = _noisy(2)
    m = fit(d, F3, "y")
    M = _cols(X)
    y = d["y"].to_numpy()
    n, p = M.shape
    XtXi = np.linalg.inv(M.T @ M)
    beta = XtXi @ M.T @ y
    mse = ((y - M @ beta) ** 2).sum() / (n - p)
    x0c = np.array([[0.3, -0.7, 0.9]])
    x0 = np.array([[F3[j].decode(x0c[0, j]) for j in range(3)]])
    m0 = _cols(x0c)[0]
    h0 = m0 @ XtXi @ m0
    t = stats.t.ppf(0.975, n - p)
    out = m.predict(x0)
    assert out["mean"][0] == pytest.approx(m0 @ beta)
    np.testing.assert_allclose(out["ci"][0], [m0 @ beta - t * np.sqrt(mse * h0), m0 @ beta + t * np.sqrt(mse * h0)])
    np.testing.assert_allclose(out["pi"][0], [m0 @ beta - t * np.sqrt(mse * (1 + h0)),
                                              m0 @ beta + t * np.sqrt(mse * (1 + h0))])
    mean3 = m.predict(x0c, coded=True, m=3)
    np.testing.assert_allclose(mean3["pi"][0, 1] - mean3["mean"][0], t * np.sqrt(mse * (1 / 3 + h0)))


def _exact_with_orthogonal_noise(truth, seed=3):
    """y = truth + noise that lies in the full quadratic model's residual space."""
    d = _design()
    X = d[["x1_coded", "x2_coded", "x3_coded"]].to_numpy()
    M = _cols(X)
    z = np.random.default_rng(seed).normal(0, 0.3, len(X))
    e = z - M @ np.linalg.lstsq(M, z, rcond=None)[0]
    d["y"] = truth(X) + e
    return d


@pytest.mark.parametrize("hierarchy,expected", [
    (True, ["Intercept", "x1", "x2", "x2^2"]), (False, ["Intercept", "x1", "x2^2"])])
def test_backward_elimination_removes_exactly_the_null_terms(hierarchy, expected):
    d = _exact_with_orthogonal_noise(lambda X: 5 + 2 * X[:, 0] + 3 * X[:, 1] ** 2)
    m = fit(d, F3, "y", reduce="backward", hierarchy=hierarchy)
    assert list(m.terms) == expected
    assert {s["action"] for s in m.reduction_steps} == {"remove"}
    assert all(s["p"] == pytest.approx(1.0, abs=1e-6) for s in m.reduction_steps)
    assert set(m.removed_terms) == set(m.coefficients.term).symmetric_difference(
        {"Intercept", "x1", "x2", "x3", "x1:x2", "x1:x3", "x2:x3", "x1^2", "x2^2", "x3^2"})
    # the ANOVA follows the reduced model
    assert list(m.anova.source[1:len(expected)]) == expected[1:]


def test_forward_and_stepwise_find_the_true_terms():
    d = _exact_with_orthogonal_noise(lambda X: 5 + 2 * X[:, 0] + 3 * X[:, 1] ** 2 - 1.5 * X[:, 0] * X[:, 2])
    fw = fit(d, F3, "y", reduce="forward", hierarchy=False)
    assert set(fw.terms) == {"Intercept", "x1", "x2^2", "x1:x3"}
    assert [s["action"] for s in fw.reduction_steps] == ["add"] * 3
    sw = fit(d, F3, "y", reduce="stepwise", hierarchy=True)
    # with hierarchy x1:x3 needs x3 first, whose own effect is exactly zero: it is never offered
    assert "x1" in sw.terms and "x3" not in sw.terms


def test_coded_and_actual_equations_agree():
    d, X = _noisy(4)
    m = fit(d, F3, "y", reduce="backward")
    rng = np.random.default_rng(9)
    pts = np.column_stack([rng.uniform(f.low - 2, f.high + 2, 25) for f in F3])
    names = [f.name for f in F3]
    from rsm_tune.terms import parse_term
    actual = np.zeros(len(pts))
    for term, c in m.coefficients_actual.items():
        e = parse_term(term, names)
        actual += c * np.prod(pts ** np.array(e), axis=1)
    np.testing.assert_allclose(actual, m.predict(pts)["mean"], rtol=1e-9, atol=1e-8)
    assert m.equation_actual.startswith("y = ") and m.equation_coded.startswith("y = ")


@pytest.mark.parametrize("sign,nature", [(-1, "maximum"), (1, "minimum")])
def test_canonical_analysis_max_min(sign, nature):
    d = _exact_with_orthogonal_noise(lambda X: 10 + sign * ((X[:, 0] - 0.3) ** 2 + 2 * (X[:, 1] + 0.2) ** 2
                                                            + 0.5 * X[:, 2] ** 2))
    m = fit(d, F3, "y")
    sp = m.stationary_point
    assert sp["nature"] == nature and sp["inside_region"] is True
    np.testing.assert_allclose(list(sp["coded"].values()), [0.3, -0.2, 0.0], atol=1e-9)
    assert sp["actual"]["x1"] == pytest.approx(15 + 0.3 * 5)
    assert sp["predicted"] == pytest.approx(10.0)
    np.testing.assert_allclose(sorted(sp["eigenvalues"]), sorted(sign * np.array([1.0, 2.0, 0.5])), atol=1e-9)


def test_canonical_analysis_saddle_outside():
    d = _exact_with_orthogonal_noise(lambda X: (X[:, 0] - 3) ** 2 - X[:, 1] ** 2 + 0.5 * X[:, 2] ** 2)
    sp = fit(d, F3, "y").stationary_point
    assert sp["nature"] == "saddle" and sp["inside_region"] is False
    assert sp["coded"]["x1"] == pytest.approx(3.0)


def test_zero_pure_error_is_not_divided_by():
    d = _design()
    X = d[["x1_coded", "x2_coded", "x3_coded"]].to_numpy()
    d["y"] = 1 + X[:, 0] + X[:, 0] ** 3  # deterministic, with a cubic term the model misses
    m = fit(d, F3, "y")
    assert m.lack_of_fit is None and "pure error is zero" in m.lack_of_fit_note
    d2 = ccd(F3, alpha="rotatable", center=1)
    X2 = d2[["x1_coded", "x2_coded", "x3_coded"]].to_numpy()
    d2["y"] = X2[:, 0] + np.random.default_rng(0).normal(0, 1, len(X2))
    m2 = fit(d2, F3, "y")
    assert m2.lack_of_fit is None and "no design point is replicated" in m2.lack_of_fit_note


def test_blocks_enter_the_anova_but_are_not_tested():
    d, X = _noisy(5)
    d["day"] = ["a"] * 10 + ["b"] * 10
    d.loc[d.day == "b", "y"] += 4.0
    m = fit(d, F3, "y", block="day")
    a = m.anova.set_index("source")
    assert a.loc["Block", "df"] == 1 and pd.isna(a.loc["Block", "f"])
    total = a.loc["Block", "ss"] + a.loc["Model", "ss"] + a.loc["Residual", "ss"]
    assert total == pytest.approx(a.loc["Cor Total", "ss"])
    M = np.column_stack([_cols(X), np.where(d.day == "a", 1.0, -1.0)])
    y = d.y.to_numpy()
    sse = ((y - M @ np.linalg.lstsq(M, y, rcond=None)[0]) ** 2).sum()
    assert a.loc["Residual", "ss"] == pytest.approx(sse, rel=1e-10) and a.loc["Residual", "df"] == 20 - 11


def test_box_cox_on_a_log_normal_response():
    d = _design()
    X = d[["x1_coded", "x2_coded", "x3_coded"]].to_numpy()
    rng = np.random.default_rng(6)
    d["y"] = np.exp(2 + 0.8 * X[:, 0] + 0.5 * X[:, 1] + rng.normal(0, 0.05, len(X)))
    bc = fit(d, F3, "y", model="linear").box_cox
    lo, hi = bc.ci
    assert lo <= 0 <= hi and not lo <= 1 <= hi
    assert bc.recommended == "log"
    M = np.column_stack([np.ones(len(X)), X])
    y = d.y.to_numpy()
    gm = np.exp(np.log(y).mean())

    def sse(lam):
        z = gm * np.log(y) if lam == 0 else (y ** lam - 1) / (lam * gm ** (lam - 1))
        return ((z - M @ np.linalg.lstsq(M, z, rcond=None)[0]) ** 2).sum()
    assert sse(bc.lam) <= min(sse(bc.lam - 0.01), sse(bc.lam + 0.01))
    limit = sse(bc.lam) * (1 + stats.t.ppf(0.975, 20 - 4) ** 2 / 16)
    assert sse(lo) == pytest.approx(limit, rel=1e-6) and sse(hi) == pytest.approx(limit, rel=1e-6)
    logged = fit(d, F3, "y", model="linear", transform="log")
    assert logged.coefficients.coef[1] == pytest.approx(0.8, abs=0.05)
    pred = logged.predict(np.array([[15.0, 0.5, 0.0]]))
    assert pred["mean"][0] == pytest.approx(np.exp(logged.coefficients.coef[0]), rel=1e-9)
    assert pred["ci"][0, 0] < pred["mean"][0] < pred["ci"][0, 1]
    assert fit(d.assign(y=-d.y), F3, "y", model="linear").box_cox is None


def _hand_fit_statistics(d):
    """adj R2, pred R2 and adequate precision of the full quadratic, from the hat matrix (numpy)."""
    X = d[["x1_coded", "x2_coded", "x3_coded"]].to_numpy()
    M = _cols(X)
    y = d["y"].to_numpy()
    n, p = M.shape
    H = M @ np.linalg.inv(M.T @ M) @ M.T
    h, yhat = np.diag(H), H @ y
    e = y - yhat
    mse = e @ e / (n - p)
    sst = ((y - y.mean()) ** 2).sum()
    adj = 1 - mse / (sst / (n - 1))
    pred = 1 - np.sum((e / (1 - h)) ** 2) / sst
    return adj, pred, np.ptp(yhat) / np.sqrt(p * mse / n)


@pytest.mark.parametrize("seed", [7, 9])
def test_flags_for_weak_models(seed):
    d = _design()
    d["y"] = np.random.default_rng(seed).normal(0, 1, len(d))  # pure noise: nothing to model
    adj, pred, ap = _hand_fit_statistics(d)
    assert abs(adj - pred) > 0.2 and pred < 0  # both seeds: predicted R2 negative and far from adjusted R2
    assert (ap < 4) == (seed == 7)  # seed 7: too little signal; seed 9: adequate precision above 4
    m = fit(d, F3, "y")
    flags = set(m.flags)
    assert f"adj_r2 ({adj:.4f}) and pred_r2 ({pred:.4f}) differ by more than 0.2" in flags
    assert "pred_r2 is negative: the overall mean predicts better than this model" in flags
    adeq = f"adeq_precision {ap:.3f} < 4: too little signal to navigate the design"
    assert (adeq in flags) == (ap < 4)
    assert not any(f.startswith("adeq_precision") for f in flags - {adeq})
    js = m.to_dict()
    assert js["flags"] == list(m.flags)
    assert set(js) >= {"model", "transform", "terms", "removed_terms", "reduction_steps", "anova", "lack_of_fit",
                       "lack_of_fit_note", "fit", "flags", "equation_coded", "equation_actual",
                       "coefficients_actual", "stationary_point", "box_cox", "diagnostics"}
    assert set(js["fit"]) == {"std_dev", "mean", "cv_percent", "r2", "adj_r2", "pred_r2", "press", "adeq_precision",
                              "perfect_fit"}


def test_factors_given_as_strings():
    d, X = _noisy(8)
    a = fit(d, ["x1:10:20", "x2:0:1", "x3:-5:5"], "y")
    b = fit(d, F3, "y")
    np.testing.assert_allclose(a.coefficients.coef, b.coefficients.coef)
    coded = d.assign(x1=X[:, 0], x2=X[:, 1], x3=X[:, 2])
    np.testing.assert_allclose(fit(coded, ["x1", "x2", "x3"], "y").coefficients.coef, b.coefficients.coef)


def test_a_perfect_fit_is_said_and_not_tested():
    d = _design()
    X = d[["x1_coded", "x2_coded", "x3_coded"]].to_numpy()
    d["y"] = 50 + 3 * X[:, 0] - 2 * X[:, 1] ** 2 + 1.5 * X[:, 0] * X[:, 2]  # an exact quadratic
    m = fit(d, F3, "y")
    assert m.stats.perfect_fit and m.to_dict()["fit"]["perfect_fit"] is True
    assert m.stats.adeq_precision is None and any(f.startswith("perfect fit") for f in m.flags)
    a = m.anova.set_index("source")
    assert a.loc["Model", "f"] is None or np.isnan(a.loc["Model", "f"])
    assert all(v is None or np.isnan(v) for v in m.coefficients.p)
    assert not _noisy(2)[0].pipe(lambda d: fit(d, F3, "y")).stats.perfect_fit


@pytest.mark.parametrize("sd", [0.4, 1e-7])
def test_one_df_terms_have_the_same_p_in_both_tables(sd):
    d, X = _noisy(5, sd=sd)  # sd 1e-7: nearly degenerate, the residual a billionth of the response's spread
    m = fit(d, F3, "y")
    a = m.anova.set_index("source")
    c = m.coefficients.set_index("term")
    # by hand: F of a 1-df term is t^2 = b^2 / (MS_res [(X'X)^-1]_jj), its p the t-test's
    M = _cols(X)
    beta, *_ = np.linalg.lstsq(M, d.y.to_numpy(), rcond=None)
    mse = float(((d.y.to_numpy() - M @ beta) ** 2).sum()) / (len(X) - M.shape[1])
    diag = np.diag(np.linalg.inv(M.T @ M))
    for j, term in enumerate(["x1", "x2", "x3", "x1:x2", "x1:x3", "x2:x3", "x1^2", "x2^2", "x3^2"], start=1):
        assert a.loc[term, "p"] == c.loc[term, "p"]
        assert a.loc[term, "f"] == pytest.approx(c.loc[term, "t"] ** 2, rel=1e-12)
        assert a.loc[term, "f"] == pytest.approx(beta[j] ** 2 / (mse * diag[j]), rel=1e-6)
        assert a.loc[term, "ss"] == pytest.approx(beta[j] ** 2 / diag[j], rel=1e-6)


def test_factors_and_goals_in_every_form_and_errors_that_name_the_argument():
    d, _ = _noisy(8)
    dicts = [{"name": "x1", "low": 10, "high": 20}, {"name": "x2", "low": 0, "high": 1, "units": "m"},
             "x3:-5:5"]
    m = fit(d, dicts, "y")
    np.testing.assert_allclose(m.coefficients.coef, fit(d, F3, "y").coefficients.coef)
    assert m.factors[1].units == "m"
    for bad, needle in (([{"name": "x1", "low": 10}], "factors[0]: a factor mapping needs name, low and high"),
                        (["x1:20:10"], "factors[0] x1: low >= high"), ([3.5], "factors[0]: expected a Factor"),
                        (["x1:a:b"], "factors[0]: LOW and HIGH must be numbers")):
        with pytest.raises(InputError, match=re.escape(needle)):
            fit(d, bad, "y")
    # one named point gives scalars
    p = m.predict({"x1": 15.0, "x2": 0.5, "x3": 0.0})
    assert isinstance(p.mean, float) and len(p.ci) == 2 and p.ci[0] < p.mean < p.ci[1]
    from rsm_tune import optimize
    o1 = optimize({"y": m}, ["y=max"], starts=5, seed=1)
    o2 = optimize({"y": m}, [{"response": "y", "goal": "maximize"}], starts=5, seed=1)
    assert o1.to_dict() == o2.to_dict()
    with pytest.raises(InputError, match=re.escape("goals[0]: expected NAME=GOAL")):
        optimize({"y": m}, ["y=sideways"])


def test_flags_name_the_runs_they_are_about():
    d, X = _noisy(4, sd=0.2)
    d.loc[7, "y"] += 6.0  # one wild run
    m = fit(d, F3, "y", run_labels=np.arange(101, 101 + len(d)))
    flag = next(f for f in m.flags if "externally studentized" in f)
    assert flag == "1 run(s) (108) with |externally studentized residual| > 3"
    # here n = 20 = 2p: 2p/n is 1, which no leverage exceeds, so no run is flagged
    M = _cols(X)
    assert np.diag(M @ np.linalg.inv(M.T @ M) @ M.T).max() < 1
    assert not [f for f in m.flags if "leverage" in f]
    # a face-centred CCD with 12 centre points (n = 26, p = 10): the corners' leverage exceeds 2p/n = 0.769,
    # the axial and centre points' does not; the runs shuffled, so that the flagged ones are not the first
    d = ccd(F3, alpha="face", center=12).sample(frac=1.0, random_state=3).reset_index(drop=True)
    X = d[["x1_coded", "x2_coded", "x3_coded"]].to_numpy()
    d["y"] = 20 + X[:, 0] - 0.5 * X[:, 1] ** 2 + np.random.default_rng(12).normal(0, 0.3, len(d))
    labels = np.arange(201, 201 + len(d))
    m = fit(d, F3, "y", run_labels=labels)
    M = _cols(X)
    n, p = M.shape
    h = np.diag(M @ np.linalg.inv(M.T @ M) @ M.T)  # the hat matrix diagonal, by hand
    high = h > 2 * p / n
    assert 0 < high.sum() < n and high.sum() == 8  # the 8 corners, and only they
    np.testing.assert_array_equal(high, np.all(np.abs(X) == 1, axis=1))
    named = ", ".join(str(r) for r in labels[high])
    lev = [f for f in m.flags if "leverage" in f]
    assert lev == [f"8 run(s) ({named}) with leverage > 2p/n = {2 * p / n:.3f}"]
    np.testing.assert_array_equal(m.diagnostics.high_leverage.to_numpy(), high)


# -- the curvature test of a two-level design with centre points ---------------------------------------------

# Montgomery, Design and Analysis of Experiments, Example 11.1: a 2^2 with 5 centre points (yield)
_X1 = [-1, 1, -1, 1, 0, 0, 0, 0, 0]
_X2 = [-1, -1, 1, 1, 0, 0, 0, 0, 0]
_Y = [39.3, 40.9, 40.0, 41.5, 40.3, 40.5, 40.7, 40.2, 40.6]


def test_curvature_of_montgomery_example_11_1():
    df = pd.DataFrame({"x1": _X1, "x2": _X2, "y": _Y})
    m = fit(df, ["x1", "x2"], "y", model="linear")
    y = np.array(_Y)
    yf, yc = y[:4], y[4:]
    ss = 4 * 5 * (yf.mean() - yc.mean()) ** 2 / 9
    ms_pe = ((yc - yc.mean()) ** 2).sum() / 4
    assert m.curvature.ss == pytest.approx(ss, rel=1e-12)
    assert m.curvature.ss == pytest.approx(0.0027, abs=5e-5)  # the textbook's table
    assert m.curvature.f == pytest.approx(ss / ms_pe, rel=1e-12)
    assert m.curvature.p == pytest.approx(stats.f.sf(ss / ms_pe, 1, 4), rel=1e-10)
    assert m.curvature.significant is False and m.curvature.pure_error_df == 4
    # the SS is the drop in residual SS when a centre-point indicator joins the linear model
    X = np.column_stack([np.ones(9), _X1, _X2])
    Xc = np.column_stack([X, (np.abs(_X1) + np.abs(_X2) == 0).astype(float)])
    def sse(A):
        return float(((y - A @ np.linalg.lstsq(A, y, rcond=None)[0]) ** 2).sum())
    assert sse(X) - sse(Xc) == pytest.approx(ss, rel=1e-9)
    rows = m.anova.set_index("source")
    assert rows.loc["Residual", "ss"] == pytest.approx(sse(Xc), rel=1e-9) and rows.loc["Residual", "df"] == 5
    total = rows.loc["Model", "ss"] + rows.loc["Curvature", "ss"] + rows.loc["Residual", "ss"]
    assert total == pytest.approx(rows.loc["Cor Total", "ss"], rel=1e-12)
    assert list(rows.index).index("Curvature") == list(rows.index).index("Residual") - 1
    # the factorial effects and the intercept (the grand mean) are those of the plain linear fit
    beta = np.linalg.lstsq(X, y, rcond=None)[0]
    assert np.allclose(m.coefficients.coef, beta, rtol=1e-12)
    d = m.to_dict()["curvature"]
    assert set(d) >= {"ss", "f", "p"} and d["ss"] == pytest.approx(ss)


def test_significant_curvature_is_flagged_and_only_two_level_designs_have_the_test():
    y = np.array(_Y) + np.array([0, 0, 0, 0, 2, 2, 2, 2, 2])  # a hump at the centre
    m = fit(pd.DataFrame({"x1": _X1, "x2": _X2, "y": y}), ["x1", "x2"], "y", model="2fi")
    assert m.curvature.significant and m.curvature.p < 1e-3
    assert any(f.startswith("curvature is significant") for f in m.flags)
    one = fit(pd.DataFrame({"x1": _X1[:5], "x2": _X2[:5], "y": _Y[:5]}), ["x1", "x2"], "y", model="linear")
    assert one.curvature.f is None and "no design point is replicated" in one.curvature.note
    ccd = pd.DataFrame({"x1": _X1 + [-1.414, 1.414, 0, 0], "x2": _X2 + [0, 0, -1.414, 1.414],
                        "y": _Y + [39.0, 40.0, 40.2, 40.1]})
    assert fit(ccd, ["x1", "x2"], "y", model="linear").curvature is None
    assert "curvature" not in fit(ccd, ["x1", "x2"], "y", model="quadratic").to_dict()
    quad = fit(pd.DataFrame({"x1": _X1, "x2": _X2, "y": _Y, "b": [1, 2] * 4 + [1]}), ["x1", "x2"], "y",
               model="linear", block="b")
    assert quad.curvature is None  # blocks: no curvature adjustment


# -- the cubic model -----------------------------------------------------------------------------------------

F2 = [Factor("a", 0, 10), Factor("b", -2, 2)]


def _cubic_columns(A, B):
    """The full cubic model's columns in two coded factors, by hand."""
    return {"Intercept": np.ones_like(A), "a": A, "b": B, "a:b": A * B, "a^2": A ** 2, "b^2": B ** 2,
            "a^3": A ** 3, "a^2:b": A ** 2 * B, "a:b^2": A * B ** 2, "b^3": B ** 3}


def test_cubic_model_against_least_squares_on_a_hand_built_matrix():
    # a 5 x 5 grid (five levels a factor): every cubic term is estimable
    levels = np.array([-1, -0.5, 0, 0.5, 1])
    A, B = (g.ravel() for g in np.meshgrid(levels, levels, indexing="ij"))
    rng = np.random.default_rng(21)
    y = (3 + A - 2 * B + 0.5 * A * B + A ** 2 - B ** 2 + 1.5 * A ** 3 - 0.7 * A ** 2 * B + 0.4 * A * B ** 2
         + 0.8 * B ** 3 + rng.normal(0, 0.1, len(A)))
    df = pd.DataFrame({"a": 5 + 5 * A, "b": 2 * B, "y": y})  # actual units: a 0..10, b -2..2
    m = fit(df, F2, "y", model="cubic")
    hand = _cubic_columns(A, B)
    assert set(m.terms) == set(hand) and m.terms[0] == "Intercept"
    M = np.column_stack([hand[t] for t in m.terms])
    beta, *_ = np.linalg.lstsq(M, y, rcond=None)
    np.testing.assert_allclose(m.coefficients.coef, beta, rtol=1e-9, atol=1e-12)
    e = y - M @ beta
    a = m.anova.set_index("source")
    assert a.loc["Residual", "ss"] == pytest.approx(e @ e, rel=1e-9) and a.loc["Residual", "df"] == 25 - 10
    x0 = _cubic_columns(np.array([0.3]), np.array([-0.6]))  # coded; the prediction uses every cubic term
    m0 = np.array([x0[t][0] for t in m.terms])
    assert m.predict(np.array([[0.3, -0.6]]), coded=True)["mean"][0] == pytest.approx(m0 @ beta, rel=1e-12)
    assert m.predict({"a": 6.5, "b": -1.2}).mean == pytest.approx(m0 @ beta, rel=1e-12)  # the same in actual units
    assert m.stationary_point is None  # canonical analysis is for second-order models only


# -- backward elimination: alpha_out decides, alpha_in does not -------------------------------------------

_QUAD = ["x1", "x2", "x3", "x1:x2", "x1:x3", "x2:x3", "x1^2", "x2^2", "x3^2"]


def _backward_by_statsmodels(M, y, alpha_out):
    """Backward elimination without hierarchy: drop the term of largest t-test p while it exceeds alpha_out."""
    import statsmodels.api as sm
    kept, removed = list(range(1, M.shape[1])), []
    while kept:
        pv = sm.OLS(y, M[:, [0] + kept]).fit().pvalues[1:]
        worst = int(np.argmax(pv))
        if pv[worst] <= alpha_out:
            break
        removed.append((_QUAD[kept[worst] - 1], float(pv[worst])))
        kept.pop(worst)
    return ["Intercept"] + [_QUAD[j - 1] for j in kept], removed


def test_backward_elimination_uses_alpha_out_not_alpha_in():
    d = _design()
    X = d[["x1_coded", "x2_coded", "x3_coded"]].to_numpy()
    d["y"] = (50 + 2 * X[:, 0] + 0.6 * X[:, 1] + 0.45 * X[:, 0] * X[:, 2] - 0.5 * X[:, 1] ** 2
              + np.random.default_rng(10).normal(0, 0.5, len(X)))
    M, y = _cols(X), d["y"].to_numpy()
    strict, strict_steps = _backward_by_statsmodels(M, y, 0.01)
    loose, loose_steps = _backward_by_statsmodels(M, y, 0.2)
    assert strict != loose and set(strict) < set(loose)  # x1:x3 (p near 0.011) stays at 0.2 only
    a = fit(d, F3, "y", reduce="backward", hierarchy=False, alpha_in=0.2, alpha_out=0.01)
    b = fit(d, F3, "y", reduce="backward", hierarchy=False, alpha_in=0.01, alpha_out=0.2)
    assert list(a.terms) == strict and list(b.terms) == loose
    for m, steps in ((a, strict_steps), (b, loose_steps)):
        assert [s["term"] for s in m.reduction_steps] == [t for t, _ in steps]
        np.testing.assert_allclose([s["p"] for s in m.reduction_steps], [p for _, p in steps], rtol=1e-8)
    # alpha_out alone, with alpha_in left at its default, gives the same models
    assert list(fit(d, F3, "y", reduce="backward", hierarchy=False, alpha_out=0.01).terms) == strict
    assert list(fit(d, F3, "y", reduce="backward", hierarchy=False, alpha_out=0.2).terms) == loose


def test_an_aliased_cubic_term_is_left_out_a_reduced_cubic():
    """Issue 34 (Design-Expert's answers): a numeric factor at three levels crossed with a categorical one has
    x1^3 equal to x1, and `--model cubic` was refused (exit 2). As Design-Expert does, the aliased cubic term
    is left out (a "reduced cubic"), a warning names it, and the rest is statsmodels' fit of the same terms."""
    import pandas as pd
    smf = pytest.importorskip("statsmodels.formula.api")
    from statsmodels.stats.anova import anova_lm

    from rsm_tune.factors import Factor as F_
    from rsm_tune.factors import categorical_option
    rng = np.random.default_rng(5)
    x = np.tile([-1.0, 0.0, 1.0], 9)
    c = np.repeat(["a", "b", "c3"], 9)
    y = 4 + x - 0.6 * x ** 2 + 0.8 * (c == "b") * x ** 2 + 0.5 * (c == "c3") + rng.normal(0, 0.2, 27)
    df = pd.DataFrame({"x1": x, "c": c, "y": y})
    m = fit(df, [F_("x1", -1, 1), categorical_option("c=a,b,c3")], "y", model="cubic")
    assert "x1^3" not in m.terms and "x1^2:c" in m.terms
    assert any("reduced cubic: x1^3 left out" in w for w in m.warnings)
    ref = smf.ols("y ~ x1 * C(c, Sum) + I(x1**2) + I(x1**2):C(c, Sum)", data=df).fit()
    table = anova_lm(ref, typ=3)
    ours = m.anova.set_index("source")
    assert ours.loc["Residual", "ss"] == pytest.approx(ref.ssr, rel=1e-9) and ours.loc["Residual", "df"] == 18
    assert ours.loc["x1^2:c", "ss"] == pytest.approx(table.loc["I(x1 ** 2):C(c, Sum)", "sum_sq"], rel=1e-9)
    assert m.predict({"x1": 0.5, "c": "b"}).mean == pytest.approx(
        float(ref.predict(pd.DataFrame({"x1": [0.5], "c": ["b"]}))[0]), rel=1e-9)
    with pytest.raises(InputError, match="aliased terms"):  # a lower-order term aliased: nothing to reduce
        fit(df.assign(x2=df.x1), [F_("x1", -1, 1), F_("x2", -1, 1), categorical_option("c=a,b,c3")], "y",
            model="cubic")


def test_analyze_model_cubic_of_an_aliased_design_fits_the_reduced_cubic(tmp_path):
    """Issue 34: `rsm-tune analyze DATA.csv --model cubic` of a three-level factor crossed with a categorical one
    was exit 2 (x1^3 aliased); it fits the reduced cubic and warns once naming the term left out."""
    import pandas as pd

    from tests.conftest import run_cli
    x = np.tile([-1.0, 0.0, 1.0], 6)
    c = np.repeat(["a", "b"], 9)
    y = 2 + x - x ** 2 * (c == "a") + 0.1 * np.sin(np.arange(18))
    pd.DataFrame({"x1": x, "c": c, "y": y}).to_csv(tmp_path / "d.csv", index=False)
    res = run_cli("analyze", tmp_path / "d.csv", "--factor", "x1:-1:1", "--factor", "c=a,b", "--response", "y",
                  "--model", "cubic", "--format", "json")
    assert res.returncode == 0, res.stderr
    assert res.stderr.count("a reduced cubic: x1^3 left out") == 1
    import json as _json

    def terms(node):  # every "terms" list in the JSON
        if isinstance(node, dict):
            return [t for k, v in node.items() for t in (v if k == "terms" and isinstance(v, list) else terms(v))]
        return [t for v in node for t in terms(v)] if isinstance(node, list) else []

    found = terms(_json.loads(res.stdout))
    assert "x1^2:c" in found and "x1^3" not in found


@pytest.mark.parametrize("value", [5.0, 0.1, 0.0, -3.25])
def test_a_constant_response_is_fitted_as_a_constant(value):
    """Issue 35, item 7: a response constant in every run (0.1 averaged over flights, too, whose sums are not
    exact) was a ZeroDivisionError; its fit is the constant: intercept the value, every effect, standard error
    and sum of squares 0, R2 undefined (None) and said so, predictions the value with intervals of width 0."""
    d = ccd([Factor("a", 0, 10), Factor("b", 100, 200)], alpha="rotatable", center=3)
    d["y"] = value
    m = fit(d, [Factor("a", 0, 10), Factor("b", 100, 200)], "y", model="quadratic", reduce="backward")
    assert dict(zip(m.coefficients.term, m.coefficients.coef)) == {"Intercept": value, "a": 0.0, "b": 0.0,
                                                                   "a:b": 0.0, "a^2": 0.0, "b^2": 0.0}
    assert (m.coefficients.std_err == 0).all() and (m.anova.ss == 0).all()
    assert (m.fit["r2"], m.fit["adj_r2"], m.fit["pred_r2"], m.fit["adeq_precision"]) == (None, None, None, None)
    assert m.fit["mean"] == value and m.fit["std_dev"] == 0.0
    assert m.flags == (f"y is constant ({value:g} in every run): every effect is zero; R2, adjusted and predicted "
                       "R2, F, p and adequate precision are undefined (there is no variation to explain), and the "
                       f"model predicts {value:g} everywhere",)
    assert m.stationary_point is None and m.box_cox is None and not m.reduction_steps
    p = m.predict({"a": 13.0, "b": 90.0})
    assert (p.mean, list(p.ci), list(p.pi)) == (value, [value, value], [value, value])
    assert all(o.r2 is None for o in m.fit_summary.orders)
