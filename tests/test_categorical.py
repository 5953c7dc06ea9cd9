"""Categorical factors end to end: design crossing, effect coding, the ANOVA's categorical rows, per-level optima.

Mirrors the categorical parts of terms.py, design.py, optimal.py, model.py and optimize.py (one file, so that
their shared fixtures are built once).
"""
import json

import numpy as np
import pandas as pd
import pytest
import yaml

from rsm_tune.factors import Factor
from rsm_tune.makedesign import make_design
from rsm_tune.model import fit
from rsm_tune.terms import effect_codes, model_matrix, model_terms, term_columns
from rsm_tune.workflow import RunSummary
from tests.campaign_helpers import toy_campaign
from tests.conftest import assert_input_error, run_cli

LV = Factor("c", 0.0, 2.0, levels=("a", "b", "c3"))


def test_effect_coding_is_design_experts():
    # level j: +1 in column j, the last level -1 in every column (Design-Expert's and statsmodels' Sum)
    np.testing.assert_array_equal(effect_codes(3), [[1, 0], [0, 1], [-1, -1]])
    assert effect_codes(4).sum(axis=0).tolist() == [0, 0, 0]
    terms = model_terms(["x", "c"], "quadratic", {"c": 3})
    assert terms == ["Intercept", "x", "c", "x:c", "x^2"]  # no c^2: a level is not a number
    assert term_columns("x:c", ["x", "c"], {"c": 3}) == ["x:c[1]", "x:c[2]"]
    X = np.array([[0.5, 0], [0.5, 1], [-1, 2]])
    M, cols, owner = model_matrix(X, terms, ["x", "c"], {"c": 3})
    assert cols == ["Intercept", "x", "c[1]", "c[2]", "x:c[1]", "x:c[2]", "x^2"]
    assert owner == ["Intercept", "x", "c", "c", "x:c", "x:c", "x^2"]
    np.testing.assert_array_equal(M[2], [1, -1, -1, -1, 1, 1, 1])


def test_a_classical_design_is_crossed_with_every_level():
    x, y = Factor("x", 10, 20), Factor("y", 0, 1)
    d = make_design([x, LV, y], {"type": "ccd", "alpha": "face", "center": 2})
    assert len(d) == 3 * (4 + 4 + 2) and list(d["std_order"]) == list(range(1, 31))
    for i, level in enumerate(LV.levels):  # the whole CCD at each level, first level first
        rows = d.iloc[10 * i:10 * (i + 1)]
        assert set(rows["c"]) == {level} and set(rows["c_coded"]) == {float(i)}
        assert sorted(zip(rows["x"], rows["y"])) == sorted(zip(d["x"][:10], d["y"][:10]))
    two = make_design([x, y, LV], {"type": "factorial", "levels": 2})  # 2^2 corners at each of 3 levels
    assert len(two) == 12 and sorted(two.groupby("c").size().tolist()) == [4, 4, 4]
    assert set(map(tuple, two[["x_coded", "y_coded"]].to_numpy())) == {(-1, -1), (-1, 1), (1, -1), (1, 1)}


def test_an_optimal_design_chooses_points_at_every_level():
    x, y = Factor("x", -1, 1), Factor("y", -1, 1)
    d = make_design([x, y, LV], {"type": "optimal", "criterion": "D", "model": "2fi", "runs": 16,
                                 "constraints": ["x + y <= 1"], "seed": 1})
    assert len(d) == 16 and set(d["c"]) == set(LV.levels)
    assert np.all(d["x"] + d["y"] <= 1 + 1e-9)
    # the 2fi model with c has 1 + 2 + 2 + 1 + 2 + 2 = 10 columns, all estimable from the chosen points
    M = model_matrix(d[["x_coded", "y_coded", "c_coded"]].to_numpy(float), model_terms(["x", "y", "c"], "2fi",
                                                                                       {"c": 3}), ["x", "y", "c"],
                     {"c": 3})[0]
    assert M.shape[1] == 10 and np.linalg.matrix_rank(M) == 10


def _noisy_frame(seed=4):
    rng = np.random.default_rng(seed)
    g = np.array([-1.0, 0.0, 1.0])
    X1, X2 = [a.ravel() for a in np.meshgrid(g, g)]
    rows = []
    for _ in range(2):
        for lv, off, slope in (("a", 0.0, 0.3), ("b", 1.5, -0.4), ("c3", 0.4, 0.0)):
            y = 5 + off + (1 + slope) * X1 - 0.7 * X2 + 0.5 * X1 * X2 - 0.8 * X1 ** 2 + rng.normal(0, 0.3, X1.size)
            rows.append(pd.DataFrame({"x1": X1, "x2": X2, "c": lv, "y": y}))
    return pd.concat(rows, ignore_index=True)


def test_the_anovas_categorical_rows_match_statsmodels_sum_coding():
    smf = pytest.importorskip("statsmodels.formula.api")
    from statsmodels.stats.anova import anova_lm
    df = _noisy_frame()
    m = fit(df, [Factor("x1", -1, 1), Factor("x2", -1, 1), LV], "y", model="quadratic")
    ours = m.anova.set_index("source")
    ref = smf.ols("y ~ x1 + x2 + C(c, Sum) + x1:x2 + x1:C(c, Sum) + x2:C(c, Sum) + I(x1**2) + I(x2**2)",
                  data=df).fit()
    table = anova_lm(ref, typ=3)  # partial SS with sum-to-zero coding: the Type III of Design-Expert
    for our, theirs in (("x1", "x1"), ("c", "C(c, Sum)"), ("x1:c", "x1:C(c, Sum)"), ("x2:c", "x2:C(c, Sum)"),
                        ("x1^2", "I(x1 ** 2)"), ("Residual", "Residual")):
        assert ours.loc[our, "df"] == table.loc[theirs, "df"]
        assert ours.loc[our, "ss"] == pytest.approx(table.loc[theirs, "sum_sq"], rel=1e-9)
        if our != "Residual":
            assert ours.loc[our, "p"] == pytest.approx(table.loc[theirs, "PR(>F)"], rel=1e-7)
    assert ours.loc["c", "df"] == 2 and ours.loc["Model", "df"] == 11
    assert ours.loc["Model", "ss"] == pytest.approx(ref.ess, rel=1e-9)
    # the effect coefficients are statsmodels' Sum coefficients
    coef = dict(zip(m.coefficients.term, m.coefficients.coef))
    assert coef["c[1]"] == pytest.approx(ref.params["C(c, Sum)[S.a]"], rel=1e-9)
    assert coef["x1:c[2]"] == pytest.approx(ref.params["x1:C(c, Sum)[S.b]"], rel=1e-9)
    # a prediction at a level, by its name, is statsmodels' prediction there
    at = pd.DataFrame({"x1": [0.3], "x2": [-0.5], "c": ["c3"]})
    assert m.predict({"x1": 0.3, "x2": -0.5, "c": "c3"}).mean == pytest.approx(float(ref.predict(at)[0]), rel=1e-9)
    # the one prediction path: the stored entry's spec (levels read from its terms) and the fit's agree
    from rsm_tune.modelspec import ModelSpec
    X = np.array([[0.3, -0.5, 2.0], [-1.0, 1.0, 0.0], [0.2, 0.1, 1.0]])
    stored = ModelSpec.from_stored(m.to_dict(), ["x1", "x2", "c"])
    assert dict(stored.levels) == {"c": 3}
    np.testing.assert_allclose(stored.mean(X), m.predict(X, coded=True).mean, rtol=1e-12)
    np.testing.assert_allclose(stored.mean(X[:1]), float(ref.predict(at)[0]), rtol=1e-9)


def test_backward_elimination_drops_a_categorical_term_whole():
    df = _noisy_frame()
    m = fit(df, [Factor("x1", -1, 1), Factor("x2", -1, 1), LV], "y", model="quadratic", reduce="backward")
    assert "x2:c" in m.removed_terms and "x2:c[1]" not in list(m.coefficients.term)
    assert {"c", "x1:c"} <= set(m.terms)  # the level shifts and slopes are real


def test_steepest_paths_refuse_a_categorical_model():
    from rsm_tune.errors import InputError
    from rsm_tune.steepest import steepest_path
    m = fit(_noisy_frame(), [Factor("x1", -1, 1), Factor("x2", -1, 1), LV], "y", model="2fi")
    assert m.stationary_point is None  # canonical analysis is not conditioned on a level (README)
    with pytest.raises(InputError, match="categorical factor"):
        steepest_path(m, "max")


def test_the_design_evaluation_is_per_model_column():
    from rsm_tune.evaluation import evaluate_design
    # a 2^2 factorial at each of 3 levels (12 runs), the 2fi model: 1 + 2 + 2 + 1 + 2 + 2 = 10 columns
    corners = np.array([[-1, -1], [1, -1], [-1, 1], [1, 1]], float)
    coded = np.vstack([np.column_stack([corners, np.full(4, i)]) for i in range(3)])
    ev = evaluate_design(coded, ["x", "y", "c"], "2fi", levels={"c": 3})
    E = {0: [1, 0], 1: [0, 1], 2: [-1, -1]}  # effect coding, written out by hand
    X = np.array([[1, x, y, *E[int(c)], x * y, *(x * np.array(E[int(c)])), *(y * np.array(E[int(c)]))]
                  for x, y, c in coded])
    H = X @ np.linalg.inv(X.T @ X) @ X.T
    np.testing.assert_allclose(ev.leverage, np.diag(H), atol=1e-12)
    assert ev.df["model"] == 9 and ev.df["residual"] == 2
    assert set(ev.vif) == {"x", "y", "c[1]", "c[2]", "x:y", "x:c[1]", "x:c[2]", "y:c[1]", "y:c[2]"}
    R = np.corrcoef(X[:, 1:], rowvar=False)
    np.testing.assert_allclose([ev.vif[t] for t in ["x", "c[1]", "x:c[2]"]], np.diag(np.linalg.inv(R))[[0, 2, 6]],
                               rtol=1e-9)


def test_a_campaign_finds_the_best_level_and_its_optimum(tmp_path, monkeypatch):
    monkeypatch.setenv("RSM_TUNE_FIGURES", "off")
    path = toy_campaign(tmp_path, target="toy_targets:levels",
                        factors=[{"name": "x", "low": -1, "high": 1}, {"name": "lv", "levels": ["a", "b", "c"]},
                                 {"name": "y", "low": -1, "high": 1}],
                        design={"type": "ccd", "alpha": "face", "center": 2, "seed": 2},
                        optimize={"starts": 0, "seed": 0})
    done = run_cli("run", path, "--quiet")
    assert done.returncode == 0, done.stderr
    out = tmp_path / "out"
    best = json.loads((out / "optimum.json").read_text())
    # by hand: level b's surface 3 - (x - 0.3)^2 - (y + 0.2)^2 + 0.5 x peaks at x = 0.3 + 0.25, y = -0.2
    top = best["solutions"][0]
    assert top["factors_actual"]["lv"] == "b"
    assert top["factors_actual"]["x"] == pytest.approx(0.55, abs=1e-4)
    assert top["factors_actual"]["y"] == pytest.approx(-0.2, abs=1e-4)
    assert top["predicted"]["out"]["mean"] == pytest.approx(3.2125, abs=1e-6)
    per = {s["factors_actual"]["lv"]: s for s in best["per_level"]}
    assert [s["factors_actual"]["lv"] for s in best["per_level"]] == ["b", "c", "a"]  # best first
    for lv, peak in (("a", 0.0), ("c", 1.0)):  # the others peak at x = 0.3, y = -0.2
        assert per[lv]["predicted"]["out"]["mean"] == pytest.approx(peak, abs=1e-6)
        assert per[lv]["factors_actual"]["x"] == pytest.approx(0.3, abs=1e-4)
    tuned = yaml.safe_load((out / "tuned.yaml").read_text())
    assert tuned["params"]["lv"] == "b"
    anova = {r["source"]: r for r in json.loads((out / "analysis.json").read_text())["responses"]["out"]["anova"]}
    assert anova["lv"]["df"] == 2 and anova["x:lv"]["df"] == 2 and anova["Model"]["df"] == 11
    runs = pd.read_csv(out / "runs.csv")
    assert sorted(set(runs["lv"])) == ["a", "b", "c"] and len(runs) == 3 * 10
    assert "best solution at each level" in (out / "report.md").read_text()
    said = run_cli("predict", out, "--at", "x=0.3,y=-0.2,lv=c")  # level c's peak, 1 by hand
    assert said.returncode == 0 and "out: 1," in said.stdout, said.stdout + said.stderr
    assert_input_error(run_cli("predict", out, "--at", "x=0.3,y=-0.2,lv=q"), "--at lv", "unknown level")


@pytest.mark.parametrize("factor, field", [
    ({"name": "lv", "levels": ["a"]}, "factors[1]"),
    ({"name": "lv", "levels": ["a", "a"]}, "factors[1]"),
    ({"name": "lv[1]", "levels": ["a", "b"]}, "factors[1]"),
])
def test_bad_categorical_factors_are_refused(tmp_path, factor, field):
    path = toy_campaign(tmp_path, target="toy_targets:levels", factors=[{"name": "x", "low": -1, "high": 1}, factor,
                                                                      {"name": "y", "low": -1, "high": 1}])
    assert_input_error(run_cli("design", path), field)
    assert not (tmp_path / "out").exists()


def test_the_tuner_comparison_refuses_a_categorical_campaign(tmp_path):
    toy_campaign(tmp_path, target="toy_targets:levels", factors=[{"name": "x", "low": -1, "high": 1},
                                                               {"name": "lv", "levels": ["a", "b", "c"]},
                                                               {"name": "y", "low": -1, "high": 1}])
    spec = {"name": "t", "campaign": "toy.yaml", "budget": 30, "seeds": [1, 2, 3, 4, 5], "methods": ["random"],
            "heldout": [{"name": "h1", "shift": 1.0}], "output": "tout"}
    (tmp_path / "tuners.yaml").write_text(yaml.safe_dump(spec))
    assert_input_error(run_cli("tuners", tmp_path / "tuners.yaml"), "tuners.yaml: campaign", "categorical")
    assert not (tmp_path / "tout").exists()


def test_a_failed_run_at_a_level_is_reported_with_its_level(tmp_path, monkeypatch):
    monkeypatch.setenv("RSM_TUNE_FIGURES", "off")
    path = toy_campaign(tmp_path, target="toy_targets:levels_or_fail",
                        factors=[{"name": "x", "low": -1, "high": 1}, {"name": "lv", "levels": ["a", "b"]},
                                 {"name": "y", "low": -1, "high": 1}],
                        design={"type": "factorial", "center": 2}, analysis={"model": "2fi"})
    done = run_cli("run", path, "--quiet", "--format", "json")
    assert done.returncode == 0, done.stderr
    failed = json.loads(done.stdout)["failed"]
    assert [f["settings"] for f in failed] == [{"x": 1.0, "lv": "a", "y": 1.0}]
    text = RunSummary(tmp_path / "out", {"ok": 9, "failed": 1}, 10, 0, failed=failed).summary()
    assert "(x = 1, lv = a, y = 1) failed: RuntimeError: no path at this corner" in text
