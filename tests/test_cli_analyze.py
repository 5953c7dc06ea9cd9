"""`rsm-tune analyze` through the real console script."""
import json

import numpy as np
import pandas as pd
import pytest

from rsm_tune.design import ccd
from rsm_tune.factors import Factor
from tests.campaign_helpers import toy_campaign
from tests.conftest import assert_input_error, run_cli


@pytest.fixture
def csv_file(tmp_path):
    d = ccd([Factor("time", 80, 90), Factor("temp", 170, 180)], alpha="rotatable", center=5)
    rng = np.random.default_rng(0)
    xc = d[["time_coded", "temp_coded"]].to_numpy()
    d["y"] = (80 + 1.0 * xc[:, 0] + 0.5 * xc[:, 1] - 1.4 * xc[:, 0] ** 2 - 1.0 * xc[:, 1] ** 2
              + rng.normal(0, .3, len(d)))
    d["y2"] = d["y"] * 2
    d = d.drop(columns=["time_coded", "temp_coded"])
    path = tmp_path / "data.csv"
    d.to_csv(path, index=False)
    return path


def test_analyze_csv_json_shape(csv_file):
    proc = run_cli("analyze", csv_file, "--factor", "time:80:90", "--factor", "temp:170:180", "--response", "y",
                   "--reduce", "backward", "--format", "json")
    assert proc.returncode == 0, proc.stderr
    out = json.loads(proc.stdout)["responses"]["y"]
    assert out["model"] == "quadratic" and out["transform"] == "none"
    assert [a["source"] for a in out["anova"]][:1] == ["Model"]
    assert out["lack_of_fit"]["pure_error_df"] == 4 and out["stationary_point"]["nature"] == "maximum"
    assert set(out["coefficients_actual"]) >= {"Intercept", "time", "temp", "time^2", "temp^2"}
    assert out["diagnostics"][0]["run"] == 1 and "ext_studentized" in out["diagnostics"][0]


def test_analyze_csv_text_and_coded_columns(csv_file, tmp_path):
    text = run_cli("analyze", csv_file, "--factor", "time:80:90", "--factor", "temp:170:180", "--response", "y",
                   "--response", "y2", "--transform", "y2=log")
    assert text.returncode == 0, text.stderr
    assert "ANOVA" in text.stdout and "Lack of Fit" in text.stdout and "ln(y2) =" in text.stdout
    d = pd.read_csv(csv_file)
    d["a"] = (d.time - 85) / 5
    d["b"] = (d.temp - 175) / 5
    coded = tmp_path / "coded.csv"
    d.to_csv(coded, index=False)
    a = json.loads(run_cli("analyze", coded, "--factor", "a", "--factor", "b", "--response", "y",
                           "--format", "json").stdout)["responses"]["y"]
    b = json.loads(run_cli("analyze", csv_file, "--factor", "time:80:90", "--factor", "temp:170:180",
                           "--response", "y", "--format", "json").stdout)["responses"]["y"]
    assert [t["coef"] for t in a["terms"]] == pytest.approx([t["coef"] for t in b["terms"]])


def test_analyze_campaign_folder_matches_analysis_json(tmp_path):
    path = toy_campaign(tmp_path, analysis={"reduce": "backward"})
    assert run_cli("run", path, "--quiet").returncode == 0
    stored = json.loads((tmp_path / "out" / "analysis.json").read_text())
    again = json.loads(run_cli("analyze", tmp_path / "out", "--format", "json").stdout)
    assert stored["responses"]["out"]["terms"] == again["responses"]["out"]["terms"]


def test_failed_runs_are_left_out_with_a_warning(csv_file, tmp_path):
    d = pd.read_csv(csv_file)
    d.loc[[2, 5], "y"] = np.nan
    p = tmp_path / "holes.csv"
    d.to_csv(p, index=False)
    proc = run_cli("analyze", p, "--factor", "time:80:90", "--factor", "temp:170:180", "--response", "y")
    assert proc.returncode == 0 and "warning: y: 2 run(s) with an empty response left out" in proc.stderr


def _bad(tmp_path, df, name="bad.csv"):
    p = tmp_path / name
    df.to_csv(p, index=False)
    return p


def test_bad_inputs(csv_file, tmp_path):
    fac = ["--factor", "time:80:90", "--factor", "temp:170:180"]
    assert_input_error(run_cli("analyze", tmp_path / "none.csv", *fac, "--response", "y"), "none.csv: file not found")
    assert_input_error(run_cli("analyze", csv_file, *fac, "--response", "zzz"), "data.csv", "no column 'zzz'")
    twice = tmp_path / "twice.csv"
    twice.write_text(csv_file.read_text().replace("temp", "time", 1))  # two columns named time
    assert_input_error(run_cli("analyze", twice, *fac, "--response", "y"), "twice.csv",
                       "column 'time' is named 2 times in the header")
    d = pd.read_csv(csv_file).astype({"temp": object})
    d.loc[3, "temp"] = "hot"
    assert_input_error(run_cli("analyze", _bad(tmp_path, d), *fac, "--response", "y"),
                       "bad.csv", "column 'temp' row 4: non-numeric value 'hot'")
    small = pd.read_csv(csv_file).iloc[:5]
    assert_input_error(run_cli("analyze", _bad(tmp_path, small, "small.csv"), *fac, "--response", "y"),
                       "small.csv", "needs at least 7")
    sing = pd.read_csv(csv_file)
    sing = sing[(sing.time - 85).abs() < 5.01]
    sing = sing[(sing.temp - 175).abs() < 5.01]
    sing = pd.concat([sing] * 2)
    assert_input_error(run_cli("analyze", _bad(tmp_path, sing, "sing.csv"), *fac, "--response", "y"),
                       "sing.csv", "singular", "aliased terms: temp^2")
    const = pd.read_csv(csv_file).assign(y=3.0)  # fitted as a constant (issue 35, item 7), no longer refused
    proc = run_cli("analyze", _bad(tmp_path, const, "const.csv"), *fac, "--response", "y")
    assert proc.returncode == 0 and "flag: y is constant (3 in every run)" in proc.stdout, proc.stderr
    neg = pd.read_csv(csv_file).assign(y=lambda x: x.y - 100)
    assert_input_error(run_cli("analyze", _bad(tmp_path, neg, "neg.csv"), *fac, "--response", "y",
                               "--transform", "y=log"), "neg.csv", "log transform needs positive values")
    assert_input_error(run_cli("analyze", csv_file, "--factor", "time:90:80", "--response", "y"), "low >= high")
    assert_input_error(run_cli("analyze", csv_file, *fac, "--response", "y", "--transform", "y=cube"),
                       "unknown transform")


def test_predict_against_a_hand_computation(csv_file, tmp_path):
    from scipy import stats

    d = pd.read_csv(csv_file)
    proc = run_cli("predict", csv_file, "--factor", "time:80:90", "--factor", "temp:170:180", "--response", "y",
                   "--at", "time=86", "--at", "temp=174", "--format", "json")
    assert proc.returncode == 0, proc.stderr
    js = json.loads(proc.stdout)
    x1, x2 = (d.time.to_numpy() - 85) / 5, (d.temp.to_numpy() - 175) / 5
    M = np.column_stack([np.ones(len(d)), x1, x2, x1 * x2, x1 ** 2, x2 ** 2])
    beta, *_ = np.linalg.lstsq(M, d.y.to_numpy(), rcond=None)
    mse = float(((d.y.to_numpy() - M @ beta) ** 2).sum()) / (len(d) - 6)
    m0 = np.array([1, 0.2, -0.2, -0.04, 0.04, 0.04])
    h = m0 @ np.linalg.inv(M.T @ M) @ m0
    t = stats.t.ppf(0.975, len(d) - 6)
    y0 = m0 @ beta
    r = js["responses"]["y"]
    assert js["at"] == {"time": 86.0, "temp": 174.0} and js["outside"] is False and js["desirability"] is None
    assert r["mean"] == pytest.approx(y0, rel=1e-10)
    assert r["ci"] == pytest.approx([y0 - t * np.sqrt(mse * h), y0 + t * np.sqrt(mse * h)], rel=1e-9)
    assert r["pi"] == pytest.approx([y0 - t * np.sqrt(mse * (1 + h)), y0 + t * np.sqrt(mse * (1 + h))], rel=1e-9)
    far = run_cli("predict", csv_file, "--factor", "time:80:90", "--factor", "temp:170:180", "--response", "y",
                  "--at", "time=95", "--at", "temp=175")
    assert far.returncode == 0 and "outside the design region" in far.stderr and far.stdout.startswith("at time = 95")
    assert_input_error(run_cli("predict", csv_file, "--factor", "time:80:90", "--factor", "temp:170:180",
                               "--response", "y", "--at", "time=86"), "--at", "missing: temp")
    assert_input_error(run_cli("predict", csv_file, "--factor", "time:80:90", "--factor", "temp:170:180",
                               "--response", "y", "--at", "time=86", "--at", "temp=x"), "--at temp")


def test_predict_in_a_campaign_folder_with_its_goals(tmp_path):
    path = toy_campaign(tmp_path)
    assert run_cli("run", path, "--quiet").returncode == 0
    proc = run_cli("predict", tmp_path / "out", "--at", "x=0.2", "--at", "y=-0.1", "--format", "json")
    assert proc.returncode == 0, proc.stderr
    js = json.loads(proc.stdout)
    truth = 10 - (0.2 - 0.5) ** 2 - 2 * (-0.1 + 0.25) ** 2 + 0.5 * 0.2 * -0.1  # the toy target is exact
    assert js["responses"]["out"]["mean"] == pytest.approx(truth, rel=1e-9)
    goal = json.loads((tmp_path / "out" / "optimum.json").read_text())["goals"]["out"]
    d = min(max((truth - goal["lower"]) / (goal["upper"] - goal["lower"]), 0), 1)
    assert js["desirability"]["overall"] == pytest.approx(d, rel=1e-9) and js["outside"] is False
    # the rotatable design's region is the sphere of radius 2^(2/4) = 1.414 in coded units
    assert json.loads(run_cli("predict", tmp_path / "out", "--at", "x=1", "--at", "y=1.1",
                              "--format", "json").stdout)["outside"] is True


def test_predict_at_takes_a_comma_separated_list(csv_file):
    """issue 24: --at time=86,temp=174 is --at time=86 --at temp=174; a malformed item names --at."""
    fac = ["--factor", "time:80:90", "--factor", "temp:170:180", "--response", "y"]
    listed = run_cli("predict", csv_file, *fac, "--at", "time=86,temp=174", "--format", "json")
    assert listed.returncode == 0, listed.stderr
    repeated = run_cli("predict", csv_file, *fac, "--at", "time=86", "--at", "temp=174", "--format", "json")
    assert json.loads(listed.stdout)["at"] == {"time": 86.0, "temp": 174.0}
    assert json.loads(listed.stdout) == json.loads(repeated.stdout)
    mixed = run_cli("predict", csv_file, *fac, "--at", " time = 86 ", "--at", "temp=174", "--format", "json")
    assert json.loads(mixed.stdout)["at"] == {"time": 86.0, "temp": 174.0}
    assert_input_error(run_cli("predict", csv_file, *fac, "--at", "time=86,temp"),
                       "--at: expected NAME=VALUE, got 'temp' in 'time=86,temp'")
    assert_input_error(run_cli("predict", csv_file, *fac, "--at", "time=86,,temp=174"),
                       "--at: expected NAME=VALUE, got '' in 'time=86,,temp=174'")
    assert_input_error(run_cli("predict", csv_file, *fac, "--at", "time=86,temp=1,5"), "--at", "got '5'")


def test_analyze_csv_fit_summary_suggested_model_and_conventions(csv_file):
    proc = run_cli("analyze", csv_file, "--factor", "time:80:90", "--factor", "temp:170:180", "--response", "y",
                   "--model", "suggested", "--conventions", "design-expert", "--format", "json")
    assert proc.returncode == 0, proc.stderr
    out = json.loads(proc.stdout)["responses"]["y"]
    assert out["model"] == "quadratic" and out["model_requested"] == "suggested"
    assert out["conventions"] == "design-expert"
    rows = out["fit_summary"]
    assert [r["model"] for r in rows] == ["linear", "2fi", "quadratic", "cubic"]
    assert set(rows[0]) == {"model", "sequential", "lack_of_fit", "std_dev", "r2", "adj_r2", "pred_r2", "press",
                            "suggested", "aliased"}
    assert set(rows[0]["sequential"]) == {"source", "ss", "df", "f", "p"}
    assert [r["suggested"] for r in rows] == [False, False, True, False] and rows[3]["aliased"]
    assert [g["source"] for g in out["grouped_anova"]][:3] == ["First-order", "Two-way interaction", "Pure quadratic"]
    assert len(out["stationary_point"]["eigenvectors"]) == 2
    text = run_cli("analyze", csv_file, "--factor", "time:80:90", "--factor", "temp:170:180", "--response", "y")
    assert "Fit summary (sequential model sums of squares; suggested: quadratic)" in text.stdout
    assert "Grouped ANOVA" in text.stdout and "eigenvector of" in text.stdout
    bad = run_cli("analyze", csv_file, "--factor", "time:80:90", "--response", "y", "--conventions", "minitab")
    assert bad.returncode == 2


def test_steepest_canonical_on_a_csv(csv_file):
    proc = run_cli("steepest", csv_file, "--factor", "time:80:90", "--factor", "temp:170:180", "--response", "y",
                   "--goal", "min", "--canonical", "2", "--steps", "3", "--format", "json")
    assert proc.returncode == 0, proc.stderr
    out = json.loads(proc.stdout)
    analysed = json.loads(run_cli("analyze", csv_file, "--factor", "time:80:90", "--factor", "temp:170:180",
                                  "--response", "y", "--format", "json").stdout)["responses"]["y"]
    sp = analysed["stationary_point"]
    assert out["method"] == "canonical" and len(out["path"]) == 4
    assert out["path"][0]["coded"] == pytest.approx(sp["coded"])  # a maximum: no ridge, the stationary point
    u = [out["direction_coded"][n] for n in ("time", "temp")]
    assert abs(np.dot(u, sp["eigenvectors"][1])) == pytest.approx(1.0)
    assert run_cli("steepest", csv_file, "--factor", "time:80:90", "--factor", "temp:170:180", "--response", "y",
                   "--goal", "min", "--canonical", "0").returncode == 2


def _vignette_csv(tmp_path):
    """R desirability's vignette (cran/desirability, vignettes/desirability.Rnw, "An Example"): Derringer and
    Suich's percent conversion and thermal activity over time, temperature and catalyst, as the vignette's fitted
    second-order models (conversionPred, activityPred), on their rotatable CCD with axial points at +-1.682 and
    six centre runs; noise is added orthogonal to the model's columns, so that least squares returns the
    vignette's coefficients exactly and the fit is not perfect."""
    corners = [[a, b, c] for a in (-1, 1) for b in (-1, 1) for c in (-1, 1)]
    axial = [[s * 1.682 if j == i else 0.0 for j in range(3)] for i in range(3) for s in (-1, 1)]
    Z = np.array(corners + axial + [[0.0] * 3] * 6)
    x1, x2, x3 = Z.T
    X = np.column_stack([np.ones(20), x1, x2, x3, x1 ** 2, x2 ** 2, x3 ** 2, x1 * x2, x1 * x3, x2 * x3])
    conversion = X @ [81.09, 1.0284, 4.043, 6.2037, -1.8366, 2.9382, -5.1915, 2.2150, 11.375, -3.875]
    activity = X @ [59.85, 3.583, 0.2546, 2.2298, 0.83479, 0.07484, 0.05716, -0.3875, -0.375, 0.3125]
    rng = np.random.default_rng(7)
    resid = np.eye(20) - X @ np.linalg.pinv(X)
    frame = pd.DataFrame({"time": x1, "temperature": x2, "catalyst": x3,
                          "conversion": conversion + resid @ rng.normal(0, 1.0, 20),
                          "activity": activity + resid @ rng.normal(0, 0.5, 20)})
    path = tmp_path / "derringer.csv"
    frame.to_csv(path, index=False, float_format="%.12g")
    return path


VIGNETTE_FACTORS = ["--factor", "time:-1:1", "--factor", "temperature:-1:1", "--factor", "catalyst:-1:1",
                    "--response", "conversion", "--response", "activity"]


def test_the_desirability_vignette_is_reproduced_from_the_command_line(tmp_path):
    """The vignette's optima: D 0.9425094 in the cube +-1.682 and 0.8581525 in the sphere of radius 1.682
    (its printed best$value), with dMax(80, 97) and dTarget(55, 57.5, 60); the goals written in full, one from
    --goal and one from a --goals file."""
    csv = _vignette_csv(tmp_path)
    (tmp_path / "goals.yaml").write_text("conversion: {goal: max, low: 80, high: 97, weight: 1}\n")
    got = {}
    for region in ("alpha", "sphere"):
        proc = run_cli("optimize", csv, *VIGNETTE_FACTORS, "--goals", tmp_path / "goals.yaml",
                       "--goal", "activity=target:57.5:low=55:high=60:importance=3", "--region", region,
                       "--starts", "0", "--format", "json")
        assert proc.returncode == 0, proc.stderr
        got[region] = json.loads(proc.stdout)
    cube, sphere = (got[r]["solutions"][0] for r in ("alpha", "sphere"))
    assert cube["desirability"]["overall"] == pytest.approx(0.9425094, abs=5e-7)
    assert sphere["desirability"]["overall"] == pytest.approx(0.8581525, abs=5e-7)
    assert max(abs(v) for v in cube["factors_coded"].values()) <= 1.682 + 1e-6
    assert np.linalg.norm(list(sphere["factors_coded"].values())) <= 1.682 + 1e-6
    assert got["sphere"]["region"]["radius"] == pytest.approx(1.682)
    g = got["sphere"]["goals"]
    assert (g["conversion"]["lower"], g["conversion"]["upper"]) == (80, 97)
    assert (g["activity"]["lower"], g["activity"]["target"], g["activity"]["upper"]) == (55, 57.5, 60)


def test_a_csv_s_hard_limits_are_kept_by_optimize(tmp_path):
    csv = _vignette_csv(tmp_path)
    factors = [a.replace("temperature:-1:1", "temperature:-1:1::1.2") for a in VIGNETTE_FACTORS]
    proc = run_cli("optimize", csv, *factors, "--goal", "conversion=max:low=80:high=97",
                   "--goal", "activity=target:57.5:low=55:high=60", "--region", "alpha", "--starts", "0",
                   "--format", "json")
    assert proc.returncode == 0, proc.stderr
    best = json.loads(proc.stdout)["solutions"][0]
    assert best["factors_actual"]["temperature"] <= 1.2 + 1e-9  # the unlimited optimum has it at 1.682
    assert best["desirability"]["overall"] < 0.9425094


@pytest.mark.parametrize("option, value, needle", [
    ("--goal", "conversion=max:low=90:high=80", "--goal conversion: low 90 must be below high 80"),
    ("--goal", "conversion=max:heigh=80", "--goal conversion: unknown setting 'heigh'"),
    ("--goal", "conversion=max:importance=7", "--goal conversion: importance must be"),
    ("--goal", "conversion=upward", "--goal conversion: expected min, max"),
    ("--region", "ball", "--region"),
    ("--factor", "time:-1:1:0", "--factor: expected NAME, NAME:LOW:HIGH, NAME:LOW:HIGH:MIN:MAX or NAME=LEVEL1"),
    ("--factor", "time:-1:1:x:2", "--factor time: MIN must be a finite number"),
    ("--factor", "time:-1:1:0:2", "--factor time: the hard limits"),
])
def test_bad_goal_region_and_limit_text_exits_2_naming_the_option(tmp_path, option, value, needle):
    csv = _vignette_csv(tmp_path)
    args = [*VIGNETTE_FACTORS, "--goal", "activity=target:57.5:low=55:high=60"]
    if option == "--factor":
        args = [value if a == "time:-1:1" else a for a in args]
    else:
        args = [*args, option, value]
    assert_input_error(run_cli("optimize", csv, *args), needle)


def test_a_goals_file_names_its_field(tmp_path):
    csv = _vignette_csv(tmp_path)
    (tmp_path / "g.yaml").write_text("conversion: {goal: max, low: x}\n")
    assert_input_error(run_cli("optimize", csv, *VIGNETTE_FACTORS, "--goals", tmp_path / "g.yaml"),
                       "g.yaml: conversion: low must be a number")


OFFSETS = {"a": 1.0, "b": 3.0, "c": 2.0}  # y = offset[level] - (x - 0.3)^2: best at level b, x = 0.3, y = 3


def _toy_levels_csv(tmp_path, column="c", offsets=None, name="levels.csv"):
    offsets = offsets or OFFSETS
    x = np.tile(np.linspace(-1, 1, 5), len(offsets))
    lv = np.repeat(list(offsets), 5)
    y = [offsets[k] - (v - 0.3) ** 2 for k, v in zip(lv, x)]
    return _bad(tmp_path, pd.DataFrame({"x": x, column: lv, "y": y}), name)


def test_a_categorical_csv_s_anova_is_statsmodels_sum_coding_type_iii(tmp_path):
    smf = pytest.importorskip("statsmodels.formula.api")
    from statsmodels.stats.anova import anova_lm

    from rsm_tune import fit
    g = np.array([-1.0, 0.0, 1.0])
    x1, x2, c = (a.ravel() for a in np.meshgrid(g, g, ["lo", "hi", "mid"], indexing="ij"))
    rng = np.random.default_rng(3)
    off, slope = {"lo": -1.0, "hi": 0.8, "mid": 0.2}, {"lo": 0.0, "hi": 0.6, "mid": -0.3}
    y = [5 + off[k] + (1 + slope[k]) * a - 0.7 * b + 0.5 * a * b - 0.8 * a * a + e
         for k, a, b, e in zip(c, x1, x2, rng.normal(0, 0.3, c.size))]
    df = pd.DataFrame({"x1": x1, "x2": x2, "c": c, "y": y})
    proc = run_cli("analyze", _bad(tmp_path, df, "cat.csv"), "--factor", "x1:-1:1", "--factor", "x2:-1:1",
                   "--factor", "c=lo,hi,mid", "--response", "y", "--format", "json")
    assert proc.returncode == 0, proc.stderr
    out = json.loads(proc.stdout)["responses"]["y"]
    ours = {r["source"]: r for r in out["anova"]}
    coding = "C(c, Sum, levels=['lo', 'hi', 'mid'])"  # the order given: c[1] is lo's column, mid is -1 in each
    ref = smf.ols(f"y ~ {coding} * (x1 + x2) + x1:x2 + I(x1**2) + I(x2**2)", data=df).fit()
    table = anova_lm(ref, typ=3)
    for our, theirs in (("x1", "x1"), ("c", coding), ("x1:c", f"{coding}:x1"), ("x2:c", f"{coding}:x2"),
                        ("x1^2", "I(x1 ** 2)"), ("Residual", "Residual")):
        assert ours[our]["df"] == table.loc[theirs, "df"]
        assert ours[our]["ss"] == pytest.approx(table.loc[theirs, "sum_sq"], rel=1e-9)
        if our != "Residual":
            assert ours[our]["p"] == pytest.approx(table.loc[theirs, "PR(>F)"], rel=1e-9)
    coef = {t["term"]: t["coef"] for t in out["terms"]}
    assert coef["c[1]"] == pytest.approx(ref.params[f"{coding}[S.lo]"], rel=1e-9)
    assert coef["c[2]"] == pytest.approx(ref.params[f"{coding}[S.hi]"], rel=1e-9)
    # and a campaign's categorical factor (campaign.py's Factor) on the same rows gives the same table
    camp = fit(df, [Factor("x1", -1, 1), Factor("x2", -1, 1), Factor("c", 0, 2, levels=("lo", "hi", "mid"))], "y")
    assert [r["ss"] for r in out["anova"]] == pytest.approx(camp.anova.ss.tolist(), rel=1e-12)


def test_optimize_a_categorical_csv_searches_every_level(tmp_path):
    from rsm_tune.optimum import Optimum

    csv = _toy_levels_csv(tmp_path)
    args = ["--factor", "x:-1:1", "--factor", "c=a,b,c", "--response", "y", "--goal", "y=max:low=-1:high=4"]
    proc = run_cli("optimize", csv, *args, "--starts", "2", "--format", "json")
    assert proc.returncode == 0, proc.stderr
    out = json.loads(proc.stdout)
    # each level's best is x = 0.3, y = offset; D = (y + 1) / 5: b 0.8, c 0.6, a 0.4
    assert [s["factors_actual"]["c"] for s in out["per_level"]] == ["b", "c", "a"]
    for s, d in zip(out["per_level"], (0.8, 0.6, 0.4)):
        assert s["factors_actual"]["x"] == pytest.approx(0.3, abs=1e-6)
        assert s["desirability"]["overall"] == pytest.approx(d, abs=1e-9)
    best = out["solutions"][0]
    assert best["factors_actual"]["c"] == "b" and best["predicted"]["y"]["mean"] == pytest.approx(3.0, abs=1e-9)
    text = Optimum.from_dict(out).summary()  # what the text format prints
    assert "best at c = b: D = 0.8000 at x = 0.3" in text and "best at c = a: D = 0.4000" in text
    assert_input_error(run_cli("optimize", csv, *args, "--region", "sphere"),
                       "--region sphere: the categorical factor c")
    assert_input_error(run_cli("steepest", csv, *args[:6], "--goal", "max"), "categorical factor(s) c")


def test_numeric_looking_levels_are_text_in_the_order_given(tmp_path):
    csv = _toy_levels_csv(tmp_path, "gear", {1: 1.0, 2: 3.0, 3: 5.0}, "gear.csv")  # the column reads 1, 2, 3
    fac = ["--factor", "x:-1:1", "--factor", "gear=3,1,2", "--response", "y"]
    out = json.loads(run_cli("analyze", csv, *fac, "--format", "json").stdout)["responses"]["y"]
    coef = {t["term"]: t["coef"] for t in out["terms"]}
    # effects about the mean offset 3: gear[1] is level "3"'s (+2), gear[2] level "1"'s (-2)
    assert (coef["gear[1]"], coef["gear[2]"]) == pytest.approx((2.0, -2.0), abs=1e-9)
    pred = json.loads(run_cli("predict", csv, *fac, "--at", "x=0.3,gear=3", "--format", "json").stdout)
    assert pred["at"]["gear"] == "3" and pred["responses"]["y"]["mean"] == pytest.approx(5.0, abs=1e-9)
    # 0 is an index of the coding, not a level
    assert_input_error(run_cli("predict", csv, *fac, "--at", "x=0.3,gear=0"), "--at gear: unknown level '0'")
    # a level is the cell's text: NA and None are levels, not empty cells; spaces around a level are ignored
    d = pd.read_csv(_toy_levels_csv(tmp_path)).replace({"c": {"a": "NA", "b": " None"}})
    proc = run_cli("analyze", _bad(tmp_path, d, "na.csv"), "--factor", "x:-1:1", "--factor", "c=NA, None ,c",
                   "--response", "y", "--format", "json")
    assert proc.returncode == 0, proc.stderr
    assert {r["source"]: r["df"] for r in json.loads(proc.stdout)["responses"]["y"]["anova"]}["c"] == 2


@pytest.mark.parametrize("factor, needles", [
    ("c=a", ["--factor c: a categorical factor needs at least two levels"]),
    ("c=a,,b", ["--factor c: level 2 is empty"]),
    ("c=a,b,a", ["--factor c: duplicate level 'a'"]),
    ("=a,b", ["--factor: expected NAME=LEVEL1,LEVEL2,..."]),
    ("c=a,b", ["levels.csv", "column 'c' row 11: unknown level 'c' (levels: a, b)"]),
    ("c=a,b,c,d", ["levels.csv", "column 'c' has no run with a response at level 'd'"]),
])
def test_bad_categorical_factors_exit_2_naming_the_field(tmp_path, factor, needles):
    csv = _toy_levels_csv(tmp_path)
    assert_input_error(run_cli("analyze", csv, "--factor", "x:-1:1", "--factor", factor, "--response", "y"),
                       *needles)
    if factor == "c=a,b,c,d":
        assert_input_error(run_cli("predict", csv, "--factor", "x:-1:1", "--factor", "c=a,b,c", "--response", "y",
                                   "--at", "x=0,c=d"), "--at c: unknown level 'd' (levels: a, b, c)")


def test_categorical_factors_only_are_a_two_way_anova(tmp_path):
    smf = pytest.importorskip("statsmodels.formula.api")
    from statsmodels.stats.anova import anova_lm

    a, b = (np.tile(v.ravel(), 3) for v in np.meshgrid(["p", "q", "r"], ["u", "v"], indexing="ij"))
    df = pd.DataFrame({"a": a, "b": b, "y": np.random.default_rng(0).normal(size=a.size) + (a == "q")})
    proc = run_cli("analyze", _bad(tmp_path, df, "two.csv"), "--factor", "a=p,q,r", "--factor", "b=u,v",
                   "--response", "y", "--model", "2fi", "--format", "json")
    assert proc.returncode == 0, proc.stderr  # no centre-point column: with no numeric factor no run is one
    ours = {r["source"]: r for r in json.loads(proc.stdout)["responses"]["y"]["anova"]}
    table = anova_lm(smf.ols("y ~ C(a, Sum) * C(b, Sum)", data=df).fit(), typ=3)
    for our, theirs in (("a", "C(a, Sum)"), ("b", "C(b, Sum)"), ("a:b", "C(a, Sum):C(b, Sum)"),
                        ("Residual", "Residual")):
        assert ours[our]["df"] == table.loc[theirs, "df"]
        assert ours[our]["ss"] == pytest.approx(table.loc[theirs, "sum_sq"], rel=1e-9)


@pytest.mark.parametrize("command", [["analyze"], ["predict", "--at", "x1=0"], ["optimize", "--goal", "y=max"]])
def test_a_campaign_file_given_for_data_names_its_output_folder(tmp_path, command):
    """issue 34: analyze, predict (and optimize) given a campaign YAML, as run, design and evaluate take, said so
    in one line naming the output folder the file names (it was pandas' tokeniser error over two lines)."""
    (tmp_path / "mine.yaml").write_text("name: mine\ntarget: x:y\nfactors:\n  - {name: x1, low: 0, high: 1}\n"
                                        "output: ../reports/mine\n")
    proc = run_cli(command[0], tmp_path / "mine.yaml", *command[1:])
    assert_input_error(proc, "mine.yaml: a campaign file, not a CSV: give its output folder (",
                       str(tmp_path.parent / "reports" / "mine"))
    (tmp_path / "bare.YML").write_text("a: [1, 2\n")  # not even YAML: still no tokeniser message
    assert_input_error(run_cli(command[0], tmp_path / "bare.YML", *command[1:]),
                       "bare.YML: a campaign file, not a CSV: give its output folder, or a CSV of runs")
