"""Issue 36: flights as noise variables: the combined-array model, POE, limits on every flight, schedules."""
import json

import numpy as np
import pytest
import statsmodels.api as sm

from rsm_tune.analysis import analyze_campaign
from rsm_tune.campaign import load_campaign
from rsm_tune.reference import relative_frame
from rsm_tune.store import Store
from tests.campaign_helpers import toy_campaign
from tests.conftest import run_cli

#: the training flights' feature z: six flights over [0, 1]
ZS = (0.0, 0.2, 0.4, 0.6, 0.8, 1.0)


def valley_campaign(folder, name="valley.yaml", responses=None, analysis=None, optimize=None, **over):
    """The toy y = (x - z)^2 + noise on six flights (x in [-1, 2], three levels, two replicates)."""
    spec = dict(target="toy_targets:valley", factors=[{"name": "x", "low": -1, "high": 2}],
                design={"type": "factorial", "levels": 3, "seed": 1}, replicates=2,
                scenarios=[{"name": f"z{i}", "z": z} for i, z in enumerate(ZS)],
                responses=responses or [{"name": "y", "goal": "minimize"}],
                analysis=analysis or {"model": "quadratic", "scenarios": "features"},
                optimize=optimize or {"starts": 5, "seed": 1}, output=over.pop("output", "out"))
    spec.update(over)
    return toy_campaign(folder, name, **spec)


@pytest.fixture(scope="module")
def valley_runs(tmp_path_factory):
    """The valley campaign's runs, made once (`run --no-analysis`... through the CLI's run)."""
    folder = tmp_path_factory.mktemp("valley")
    path = valley_campaign(folder)
    proc = run_cli("run", path, "--quiet")
    assert proc.returncode == 0, proc.stderr
    return path


def _frame(path):
    c = load_campaign(path)
    with Store(c.output_dir()) as store:
        return c, relative_frame(c.frozen, c.seeded, store)


def test_the_combined_array_model_is_ols_on_controls_features_and_their_interactions(valley_runs):
    c, frame = _frame(valley_runs)
    a = analyze_campaign(c.frozen, frame, features=c.flight_features)
    m = a.combined["y"]
    ok = frame[frame.status == "ok"]
    x = (ok["x"].to_numpy() - 0.5) / 1.5
    z = (ok["scenario"].map({f"z{i}": v for i, v in enumerate(ZS)}).to_numpy() - 0.5) / 0.5
    X = np.column_stack([np.ones(len(x)), x, z, x ** 2, x * z])
    ref = sm.OLS(ok["y"].to_numpy(), X).fit()
    got = dict(zip(m.coefficients.term, m.coefficients.coef))
    for term, b in zip(["Intercept", "x", "z", "x^2", "x:z"], ref.params):
        assert got[term] == pytest.approx(b, rel=1e-9, abs=1e-12)
    assert "x:z" in set(m.anova.source)  # the ANOVA shows the control x noise row
    # the mean model is the combined one at z = mean(z): same prediction, same interval
    mean = a.fits["y"]
    zbar = (np.mean(ZS) - 0.5) / 0.5
    for xc in (-1.0, 0.0, 0.7):
        row = np.array([1, xc, zbar, xc ** 2, xc * zbar])
        assert float(mean.predict(np.array([[xc]]), coded=True).mean[0]) == pytest.approx(row @ ref.params)
        var = row @ np.linalg.inv(X.T @ X) @ row * ref.mse_resid
        ci = mean.predict(np.array([[xc]]), coded=True).ci[0]
        assert (ci[1] - ci[0]) / 2 == pytest.approx(ref.t_test(row).conf_int()[0][1] - row @ ref.params)
        assert var > 0
    data = a.to_dict()
    noise = data["noise"]
    assert noise["features"] == ["z"] and noise["mean"]["z"] == pytest.approx(np.mean(ZS))
    assert noise["sd"]["z"] == pytest.approx(np.std(ZS, ddof=1))
    (i,) = [r for r in noise["interactions"] if r["term"] == "x:z"]
    assert i["coef"] == pytest.approx(ref.params[4]) and i["p"] == pytest.approx(ref.pvalues[4])
    json.dumps(data)


@pytest.fixture(scope="module")
def scheduled(tmp_path_factory):
    """The valley campaign with a schedule and 30 held-out flights (a TOST margin too), run once."""
    folder = tmp_path_factory.mktemp("scheduled")
    path = valley_campaign(folder, optimize={"starts": 5, "seed": 1, "schedule": True},
                           validation={"scenarios": {"random": {"count": 30, "seed": 5}},
                                       "sampler": "toy_targets:valley_sampler", "equivalence": 0.02})
    proc = run_cli("run", path, "--quiet")
    assert proc.returncode == 0, proc.stderr
    return folder / "out"


def test_the_schedule_follows_z_and_the_single_optimum_sits_near_its_mean(scheduled):
    """Issue 36, done when: x*(z) within 0.05 of z at every grid point; the single optimum near mean z."""
    out = scheduled
    optimum = json.loads((out / "optimum.json").read_text())
    sched = optimum["schedule"]
    assert sched["features"] == ["z"] and sched["grid"]["z"] == pytest.approx(list(np.linspace(0, 1, 5)))
    for e in sched["table"]:
        assert abs(e["params"]["x"] - e["features"]["z"]) < 0.05, e
    assert optimum["solutions"][0]["factors_actual"]["x"] == pytest.approx(np.mean(ZS), abs=0.05)
    import yaml
    tuned = yaml.safe_load((out / "tuned.yaml").read_text())
    assert set(tuned["schedule"]) == {"features", "grid", "table"}
    assert [e["features"]["z"] for e in tuned["schedule"]["table"]] == pytest.approx(sched["grid"]["z"])


def test_poe_is_the_formula_by_finite_differences_on_the_fitted_model(tmp_path):
    """Issue 36, done when: POE(x) = sqrt((dy/dz)^2 s_z^2 + s^2) by finite differences, at five points."""
    path = valley_campaign(tmp_path, responses=[{"name": "y"}, {"name": "y_poe", "poe_of": "y", "goal": "minimize"}])
    assert run_cli("run", path, "--quiet").returncode == 0
    c, frame = _frame(path)
    a = analyze_campaign(c.frozen, frame, features=c.flight_features)
    ok = frame[frame.status == "ok"]
    x = (ok["x"].to_numpy() - 0.5) / 1.5
    z = (ok["scenario"].map({f"z{i}": v for i, v in enumerate(ZS)}).to_numpy() - 0.5) / 0.5
    ref = sm.OLS(ok["y"].to_numpy(), np.column_stack([np.ones(len(x)), x, z, x ** 2, x * z])).fit()
    combined = a.combined["y"]
    sz, h = np.std(ZS, ddof=1), 1e-5
    for xa in (-1.0, -0.3, 0.5, 1.2, 2.0):
        up, down = (float(combined.predict({"x": xa, "z": np.mean(ZS) + s}).mean) for s in (h, -h))
        want = np.sqrt(((up - down) / (2 * h)) ** 2 * sz ** 2 + ref.mse_resid)
        assert float(a.fits["y_poe"].predict({"x": xa}).mean) == pytest.approx(want, rel=1e-6)
    optimum = json.loads((tmp_path / "out" / "optimum.json").read_text())
    assert "y_poe" in optimum["goals"]


def _over_campaign(folder, over, name):
    return valley_campaign(folder, f"{name}.yaml", output=name, responses=[
        {"name": "y", "goal": "minimize"},
        {"name": "clear", "goal": "in_range", "lower": 0.7, "upper": 2.0, "over": over}],
        validation={"scenarios": {"random": {"count": 30, "seed": 5}}, "sampler": "toy_targets:valley_sampler"})


def test_over_all_holds_a_limit_on_every_training_flight_and_a_fraction_on_that_share(tmp_path):
    """Issue 36, done when: the mean flight meets clear >= 0.7 where the flight z = 1 breaks it; over: all moves
    the optimum so that every training flight's prediction meets it, over: 0.5 lets half of them break it; the
    held-out counts match a count made here."""
    counts = {}
    for over in ("mean", "all", 0.5):
        path = _over_campaign(tmp_path, over, f"o{over}")
        proc = run_cli("run", path, "--quiet")
        assert proc.returncode == 0, proc.stderr
        c, frame = _frame(path)
        a = analyze_campaign(c.frozen, frame, features=c.flight_features)
        optimum = json.loads((tmp_path / f"o{over}" / "optimum.json").read_text())
        xa = optimum["solutions"][0]["factors_actual"]["x"]
        per_flight = [float(a.combined["clear"].predict({"x": xa, "z": zz}).mean) for zz in ZS]
        counts[over] = sum(v >= 0.7 for v in per_flight)
        if over == "mean":
            assert float(a.fits["clear"].predict({"x": xa}).mean) >= 0.7 and counts[over] < len(ZS)
        else:
            held = optimum["flights"]["clear"]
            assert held["held"] == counts[over] and held["of"] == len(ZS)
        validation = json.loads((tmp_path / f"o{over}" / "validation.json").read_text())
        got = validation["limits"]["clear"]["points"]
        for p, v in validation["responses"]["clear"]["per_scenario"].items():
            assert got[p]["held"] == sum(1 for y in v if y is not None and 0.7 <= y <= 2.0) and got[p]["of"] == 30
    assert counts["all"] == len(ZS)
    assert len(ZS) / 2 <= counts[0.5] < len(ZS)


def test_the_scheduled_arm_beats_the_single_tuned_gains_on_held_out_flights(scheduled):
    """Issue 36, done when: on 30 held-out flights the scheduled arm beats the single tuned one (paired p < 0.01);
    each flight's scheduled gains are the lookup of its own z."""
    from scipy import stats

    from rsm_tune.schedule import Schedule
    out = scheduled
    v = json.loads((out / "validation.json").read_text())
    schedule = Schedule.from_dict(json.loads((out / "optimum.json").read_text())["schedule"])
    zs = {s["name"]: s["z"] for s in v["scenarios"]}
    for name, gains in v["points"]["scheduled"]["per_scenario"].items():
        assert gains["x"] == pytest.approx(schedule.lookup({"z": zs[name]}).params["x"])
    y = v["responses"]["y"]["per_scenario"]
    tuned, sched = np.array(y["tuned"]), np.array(y["scheduled"])
    assert len(tuned) == 30 and stats.ttest_rel(sched, tuned).pvalue < 0.01 and sched.mean() < tuned.mean()
    (t,) = [t for t in v["responses"]["y"]["tests"] if t["against"] == "scheduled"]
    assert t["p_t"] == pytest.approx(stats.ttest_rel(tuned, sched).pvalue)
    assert all("tost" in t for t in v["desirability"]["tests"])
    report = (out / "report.md").read_text()
    assert "the gain schedule beats the single tuned gains on the held-out flights" in report
    assert "the effect of x depends on z" in report


def test_the_tost_is_statsmodels_ttost_paired():
    from statsmodels.stats.weightstats import ttost_paired

    from rsm_tune.pairedtests import tost_paired
    rng = np.random.default_rng(3)
    a = rng.normal(0.6, 0.1, 40)
    for shift, margin in ((0.0, 0.05), (0.03, 0.02), (-0.01, 0.1)):
        b = a + shift + rng.normal(0, 0.05, 40)
        p, lower, upper = ttost_paired(a, b, -margin, margin)
        got = tost_paired(a, b, margin)
        assert got.p == pytest.approx(p) and got.p_lower == pytest.approx(lower[1])
        assert got.p_upper == pytest.approx(upper[1]) and got.equivalent == (p < 0.05)


def test_over_all_with_the_flights_averaged_uses_one_model_per_flight(tmp_path):
    """Issue 36: with scenarios: mean, a limit over: all holds on each flight's own model (fitted to its runs)."""
    path = valley_campaign(tmp_path, analysis={"model": "quadratic"}, responses=[
        {"name": "y", "goal": "minimize"}, {"name": "clear", "goal": "in_range", "lower": 0.7, "upper": 2.0,
                                            "over": "all"}])
    proc = run_cli("run", path, "--quiet")
    assert proc.returncode == 0, proc.stderr
    c, frame = _frame(path)
    optimum = json.loads((tmp_path / "out" / "optimum.json").read_text())
    xa = optimum["solutions"][0]["factors_actual"]["x"]
    ok = frame[frame.status == "ok"]
    per_flight = {s: np.polyval(np.polyfit(g["x"], g["clear"], 2), xa) for s, g in ok.groupby("scenario")}
    fits = analyze_campaign(c.frozen, frame, features=c.flight_features).flight_fits("clear")
    for s, v in per_flight.items():
        assert float(fits[s].predict({"x": xa}).mean) == pytest.approx(v, rel=1e-9)
    assert min(per_flight.values()) >= 0.7 - 1e-9
    assert optimum["flights"]["clear"]["held"] == sum(v >= 0.7 for v in per_flight.values()) == len(ZS)


def test_a_limit_no_gains_keep_on_every_flight_is_named_with_the_flights_that_break_it(tmp_path):
    """Issue 36: clear = 1 - x z >= 1.05 cannot hold on the flight z = 0 (clear = 1 whatever x): the answer says
    so, names that flight and by how much, and the optimum is of the rest."""
    path = valley_campaign(tmp_path, responses=[
        {"name": "y", "goal": "minimize"},
        {"name": "clear", "goal": "in_range", "lower": 1.05, "upper": 2.0, "over": "all"}])
    proc = run_cli("run", path, "--quiet")
    assert proc.returncode == 0, proc.stderr
    c, frame = _frame(path)
    a = analyze_campaign(c.frozen, frame, features=c.flight_features)
    optimum = json.loads((tmp_path / "out" / "optimum.json").read_text())
    xa = optimum["solutions"][0]["factors_actual"]["x"]
    f = optimum["flights"]["clear"]
    per = {f"z{i}": float(a.combined["clear"].predict({"x": xa, "z": z}).mean) for i, z in enumerate(ZS)}
    broken = {n: 1.05 - v for n, v in per.items() if v < 1.05}
    assert not f["kept"] and "z0" in broken and f["held"] == len(ZS) - len(broken)
    assert {b["flight"]: b["by"] for b in f["broken"]} == pytest.approx(broken)
    assert float(a.fits["clear"].predict({"x": xa}).mean) >= 1.05 - 1e-6  # the rest: the mean model's limit holds
    assert "no gains in the box keep clear &gt;= 1.05" in (tmp_path / "out" / "report.md").read_text()
