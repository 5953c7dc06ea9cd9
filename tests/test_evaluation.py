"""A design's evaluation before it runs (rsm_tune.evaluation, and `rsm-tune evaluate`): every number computed
here again from numpy and scipy, and a published example (R's AlgDesign)."""
import itertools
import json
from pathlib import Path

import numpy as np
import pytest
from scipy import stats

from rsm_tune.evaluation import evaluate_design
from rsm_tune.region import Region
from tests.conftest import run_cli

NAMES = ["A", "B", "C"]
# the quadratic model's columns for three factors, written out here in the package's term order
TERMS = ["Intercept", "A", "B", "C", "A:B", "A:C", "B:C", "A^2", "B^2", "C^2"]


def _quadratic(Z):
    a, b, c = Z.T
    return np.column_stack([np.ones(len(Z)), a, b, c, a * b, a * c, b * c, a ** 2, b ** 2, c ** 2])


def _ccd_campaign(write_yaml, tmp_path):
    (tmp_path / "toy_eval.py").write_text("def evaluate(p):\n    return {'y': 1.0}\n")
    return write_yaml({"name": "ccd3", "target": "toy_eval:evaluate",
                       "factors": [{"name": n, "low": 0, "high": 10} for n in NAMES],
                       "design": {"type": "ccd", "alpha": "rotatable", "center": 6, "randomize": False},
                       "responses": [{"name": "y"}], "output": "out"}, "ccd3.yaml")


def test_evaluate_on_a_rotatable_ccd_matches_numpy_and_scipy(write_yaml, tmp_path):
    path = _ccd_campaign(write_yaml, tmp_path)
    res = run_cli("evaluate", path, "--format", "json")
    assert res.returncode == 0, res.stderr
    got = json.loads(res.stdout)
    runs = json.loads(run_cli("design", path, "--format", "json").stdout)["runs"]
    Z = np.array([[r[f"{n}_coded"] for n in NAMES] for r in runs])
    # the design, by hand: 8 corners, 6 axial points at (2^3)^(1/4), 6 centre points
    a = 8 ** 0.25
    hand = [list(c) for c in itertools.product((-1, 1), repeat=3)]
    hand += [[s * a if j == i else 0 for j in range(3)] for i in range(3) for s in (-1, 1)] + [[0, 0, 0]] * 6
    assert sorted(map(tuple, np.round(Z, 9))) == sorted(map(tuple, np.round(hand, 9)))
    X = _quadratic(Z)
    n, p = X.shape
    C = np.linalg.inv(X.T @ X)
    assert got["terms"] == TERMS and got["runs"] == 20
    assert got["df"] == {"model": 9, "residual": 10, "pure_error": 5, "lack_of_fit": 5}
    assert got["leverage"] == pytest.approx(list(np.diag(X @ C @ X.T)), abs=1e-12)
    R = np.corrcoef(X[:, 1:], rowvar=False)
    assert [got["vif"][t] for t in TERMS[1:]] == pytest.approx(list(np.diag(np.linalg.inv(R))), rel=1e-10)
    assert [got["std_error"][t] for t in TERMS] == pytest.approx(list(np.sqrt(np.diag(C))), rel=1e-12)
    crit = stats.f.ppf(0.95, 1, 10)
    for j, t in enumerate(TERMS[1:], start=1):
        span = 1.0 if "^2" in t else 2.0  # a square's column runs from 0 to 1, the others' from -1 to 1
        for ratio in (0.5, 1.0, 2.0):
            lam = (ratio / span) ** 2 / C[j, j]
            assert got["power"][t][f"{ratio:g}"] == pytest.approx(stats.ncf.sf(crit, 1, 10, lam), rel=1e-9)
    assert got["d_efficiency"] == pytest.approx(100 * np.linalg.det(X.T @ X) ** (1 / p) / n, rel=1e-10)
    assert got["a_efficiency"] == pytest.approx(100 * p / (n * np.trace(C)), rel=1e-10)
    # the values a rotatable CCD is known for: the linear terms orthogonal (VIF 1), the squares' VIF just above 1
    assert got["vif"]["A"] == pytest.approx(1.0) and 1.0 < got["vif"]["A^2"] < 1.05
    # the FDS curve: standard errors of the mean over the sphere of radius alpha, rising from the centre's
    fds = got["fds"]
    assert fds["fractions"][0] == 0 and fds["fractions"][-1] == 1 and np.all(np.diff(fds["std_error"]) >= 0)
    rng = np.random.default_rng(1)
    ball = rng.uniform(-a, a, (60000, 3))
    ball = _quadratic(ball[np.sum(ball ** 2, axis=1) <= a ** 2])
    se = np.sqrt(np.einsum("ij,jk,ik->i", ball, C, ball))
    for frac, value in zip(fds["fractions"], fds["std_error"]):
        if 0.1 <= frac <= 0.9:
            assert value == pytest.approx(np.quantile(se, frac), rel=0.02)
    # I: p over the mean of n x the variance over the ball; G: p over its worst, on the sphere's surface
    assert got["i_efficiency"] == pytest.approx(100 * p / (n * np.mean(se ** 2)), rel=0.02)
    surface = rng.standard_normal((20000, 3))
    surface = _quadratic(a * surface / np.linalg.norm(surface, axis=1, keepdims=True))
    worst = n * np.einsum("ij,jk,ik->i", surface, C, surface).max()
    assert got["g_efficiency"] == pytest.approx(100 * p / worst, rel=0.01) and got["g_efficiency"] <= 100
    text = run_cli("evaluate", path)
    assert text.returncode == 0
    assert "degrees of freedom: model 9, residual 10, lack of fit 5, pure error 5" in text.stdout


def test_the_algdesign_vignette_s_central_composite_is_evaluated_as_algdesign_prints_it():
    """R AlgDesign's vignette (cran/AlgDesign, vignettes/AlgDesign.Rnw, "Central composite"): optFederov's
    14-trial design for ~quad(A,B,C) from gen.factorial(3,3,center=TRUE), the 8 corners and the 6 face centres
    (rows 1, 3, ..., 27), "D and G efficiencies ... 98% and 89%"; its printed eval values, in the r-help post
    https://stat.ethz.ch/pipermail/r-help/2011-November/296625.html: $D 0.4630447, $A 3.22, $I 9.945833,
    $Ge 0.893, $Dea 0.887 (X, the prediction space, the 27 candidates).  AlgDesign's definitions (eval.design):
    D = |M|^(1/k), M = Z'Z/N; A = trace(M^-1)/k; I = mean over X of x'M^-1 x; Ge = k / max over X of x'M^-1 x."""
    grid = np.array([(a, b, c) for c in (-1, 0, 1) for b in (-1, 0, 1) for a in (-1, 0, 1)], dtype=float)
    design = grid[0::2]  # rows 1, 3, 5, ..., 27
    ev = evaluate_design(design, NAMES, "quadratic", points=grid)
    assert ev.d_efficiency == pytest.approx(100 * 0.4630447, abs=1e-5)
    assert ev.a_efficiency == pytest.approx(100 / 3.22, abs=1e-3)
    assert ev.i_efficiency == pytest.approx(100 * 10 / 9.945833, abs=1e-4)
    assert ev.g_efficiency == pytest.approx(89.3, abs=0.05)
    assert np.exp(1 - 100 / ev.g_efficiency) == pytest.approx(0.887, abs=5e-4)  # Dea = exp(1 - 1/Ge)
    assert ev.df == {"model": 9, "residual": 4, "pure_error": 0, "lack_of_fit": 4}


def test_warnings_as_design_expert_gives_them():
    corners = np.array(list(itertools.product((-1, 1), repeat=3)), dtype=float)
    aliased = evaluate_design(corners, NAMES, "quadratic")  # a 2^3 cannot tell the squares from the intercept
    assert aliased.aliased == ("A^2", "B^2", "C^2")
    assert any(w.startswith("aliased terms: ") for w in aliased.warnings)
    saturated = evaluate_design(np.array([[-1, -1], [1, -1], [-1, 1], [1, 1], [0, 0], [1, 0]]), ["x", "y"], "quadratic")
    assert any("leverage of 1 at run(s) 1, 2, 3, 4, 5, 6 (in run order)" in w for w in saturated.warnings)
    assert any("no residual degrees of freedom" in w for w in saturated.warnings)
    assert all(v is None for v in saturated.power.values())
    small = evaluate_design(np.vstack([corners, np.zeros((1, 3))]), NAMES, "linear")
    assert small.power["A"]["2"] == pytest.approx(stats.ncf.sf(stats.f.ppf(0.95, 1, 5), 1, 5, 1.0 / (1 / 8)))
    assert any(w.startswith("power below 80 % for a signal-to-noise ratio of 2") for w in
               evaluate_design(corners[:5], NAMES, "linear").warnings)
    skewed = np.array([[-1, -1], [-0.9, -0.8], [1, 1], [0.9, 0.95], [0, 0.1], [0.1, 0]])
    assert any(w.startswith("VIF above 10: x ") for w in evaluate_design(skewed, ["x", "y"], "linear").warnings)


def test_the_fds_curve_samples_the_constrained_region():
    from rsm_tune.factors import Factor
    from rsm_tune.region import parse_constraint

    f = [Factor("x", 0, 1), Factor("y", 0, 1)]
    region = Region.box(2, [parse_constraint("x + y <= 1", ["x", "y"])], f)  # coded: zx + zy <= 0
    design = np.array([[-1, -1], [1, -1], [-1, 1], [0, -1], [-1, 0], [0, 0], [-0.5, -0.5]])
    ev = evaluate_design(design, ["x", "y"], "quadratic", region, seed=4)
    assert ev.to_dict() == evaluate_design(design, ["x", "y"], "quadratic", region, seed=4).to_dict()
    rng = np.random.default_rng(0)
    Z = rng.uniform(-1, 1, (40000, 2))
    Z = Z[Z.sum(axis=1) <= 0]
    X = np.column_stack([np.ones(len(Z)), Z[:, 0], Z[:, 1], Z[:, 0] * Z[:, 1], Z[:, 0] ** 2, Z[:, 1] ** 2])
    D = np.column_stack([np.ones(7), design[:, 0], design[:, 1], design[:, 0] * design[:, 1], design[:, 0] ** 2,
                         design[:, 1] ** 2])
    se = np.sqrt(np.einsum("ij,jk,ik->i", X, np.linalg.inv(D.T @ D), X))
    q = dict(zip(ev.fds["fractions"], ev.fds["std_error"]))
    for frac in (0.25, 0.5, 0.75):
        assert q[frac] == pytest.approx(np.quantile(se, frac), rel=0.03)


def test_evaluate_refuses_bad_input_in_one_line(write_yaml, tmp_path):
    res = run_cli("evaluate", tmp_path / "missing.yaml")
    assert res.returncode == 2 and res.stderr.count("\n") == 1 and "missing.yaml: file not found" in res.stderr
    path = write_yaml({"name": "x", "target": "m:f", "factors": [{"name": "a", "low": 0, "high": 1}],
                       "design": {"type": "optimal", "constraints": ["a ** 2 <= 1"]}, "responses": [{"name": "y"}]})
    res = run_cli("evaluate", path)
    assert res.returncode == 2 and res.stderr.count("\n") == 1 and "design.constraints[0]" in res.stderr


def test_a_campaign_whose_model_the_fit_summary_suggests_is_designed_and_evaluated_as_quadratic(tmp_path):
    import shutil

    import yaml

    shutil.copy(Path(__file__).with_name("toy_targets.py"), tmp_path / "toy_targets.py")
    spec = {"name": "s", "target": "toy_targets:quad",
            "factors": [{"name": "x", "low": -1, "high": 1}, {"name": "y", "low": -1, "high": 1}],
            "design": {"type": "optimal", "criterion": "D", "constraints": ["x + y <= 1.5"], "seed": 3},
            "responses": [{"name": "out", "goal": "maximize"}], "analysis": {"model": "suggested"}, "output": "out"}
    (tmp_path / "s.yaml").write_text(yaml.safe_dump(spec))
    out = run_cli("evaluate", tmp_path / "s.yaml", "--format", "json")
    assert out.returncode == 0, out.stderr
    ev = json.loads(out.stdout)
    assert ev["model"] == "quadratic" and ev["df"]["model"] == 5  # x, y, xy, x², y²
    assert len(ev["leverage"]) == 11  # 6 terms + 5 runs for error, Design-Expert's default


def test_lack_of_fit_df_of_a_ccd_give_stat_ease_s_critical_f():
    """Stat-Ease's blog, "The Importance of Center Points in Central Composite Designs" (Pat Whitcomb, March 10,
    2023, https://www.statease.com/blog/category/intermediate/): for a three-factor CCD "the 6 center point design
    will require a critical F-value for lack of fit of 5.05, while the 3 center point design uses a critical
    F-value of 19.30" (5 % risk).  The critical values follow from the evaluation's lack-of-fit and pure-error df."""
    corners = [list(c) for c in itertools.product((-1, 1), repeat=3)]
    a = 8 ** 0.25
    axial = [[s * a if j == i else 0 for j in range(3)] for i in range(3) for s in (-1, 1)]
    for centre, printed in ((6, 5.05), (3, 19.30)):
        df = evaluate_design(np.array(corners + axial + [[0, 0, 0]] * centre), NAMES, "quadratic").df
        assert df["lack_of_fit"] == 5 and df["pure_error"] == centre - 1
        assert round(stats.f.ppf(0.95, df["lack_of_fit"], df["pure_error"]), 2) == printed
