"""Held-out validation on a toy target whose held-out truth is known in closed form."""
import json

import numpy as np
import pytest
import yaml
from scipy import stats

from rsm_tune.campaign import load_campaign
from rsm_tune.heldout import validation_points
from rsm_tune.pairedtests import paired_test, pairs_needed
from tests.campaign_helpers import toy_campaign
from tests.conftest import assert_input_error, run_cli
from tests.test_targets import assert_seeded


def truth(x, y, shift):
    return 10 - (x - 0.5) ** 2 - 2 * (y + 0.25) ** 2 + 0.5 * x * y + shift


HELDOUT = [{"name": "h1", "shift": 0.5}, {"name": "h2", "shift": -1.0}, {"name": "h3", "shift": 2.0}]


def _campaign(tmp_path, name="toy.yaml", **over):
    spec = {"target": "toy_targets:quad_defaults", "confirm": {"runs": 2},
            "responses": [{"name": "out", "goal": "maximize"}],
            "validation": {"scenarios": HELDOUT, "baselines": {"corner": {"x": 1.0, "y": 1.0}}}}
    spec.update(over)
    return toy_campaign(tmp_path, name, **spec)


def test_heldout_values_tests_gap_and_desirability_by_hand(tmp_path):
    path = _campaign(tmp_path)
    proc = run_cli("run", path, "--quiet", "--format", "json")
    assert proc.returncode == 0, proc.stderr
    # 27 runs: 13 design, 2 confirmation, 3 points x 3 held-out flights
    assert json.loads(proc.stdout)["executed"] == 13 + 2 + 9
    out = tmp_path / "out"
    v = json.loads((out / "validation.json").read_text())
    best = json.loads((out / "optimum.json").read_text())["solutions"][0]["factors_actual"]
    shifts = np.array([s["shift"] for s in HELDOUT])
    tuned = truth(best["x"], best["y"], shifts)
    defaults = truth(-0.5, 0.5, shifts)
    corner = truth(1.0, 1.0, shifts)
    r = v["responses"]["out"]
    np.testing.assert_allclose(r["per_scenario"]["tuned"], tuned, rtol=1e-12)
    np.testing.assert_allclose(r["per_scenario"]["defaults"], defaults, rtol=1e-12)
    np.testing.assert_allclose(r["per_scenario"]["corner"], corner, rtol=1e-12)
    assert r["summary"]["tuned"]["mean"] == pytest.approx(tuned.mean(), rel=1e-12)
    assert r["summary"]["tuned"]["sd"] == pytest.approx(tuned.std(ddof=1), rel=1e-12)
    assert v["points"]["tuned"]["params"] == best and v["points"]["defaults"]["params"] == {}
    # the shift cancels in each difference: the same number on every flight, so no t test, Wilcoxon only
    t = {x["against"]: x for x in r["tests"]}["defaults"]
    assert t["n"] == 3 and t["mean_diff"] == pytest.approx(truth(best["x"], best["y"], 0) - truth(-0.5, 0.5, 0))
    assert t["t"] is None and "every difference is" in t["note"]
    assert t["p_wilcoxon"] == pytest.approx(stats.wilcoxon(tuned, defaults).pvalue)
    # the model is exact: it predicts the training flight (shift 0); held out, the mean shift is the gap
    g = r["gap"]
    assert g["predicted"] == pytest.approx(truth(best["x"], best["y"], 0), abs=1e-9)
    assert g["gap"] == pytest.approx(shifts.mean(), abs=1e-9) and g["inside_pi"] is False
    # desirability per flight with the optimum's limits, by hand
    goal = json.loads((out / "optimum.json").read_text())["goals"]["out"]
    lo, hi = goal["lower"], goal["upper"]
    d = {k: np.clip((vals - lo) / (hi - lo), 0, 1) for k, vals in (("tuned", tuned), ("defaults", defaults))}
    np.testing.assert_allclose(v["desirability"]["per_scenario"]["tuned"], d["tuned"], rtol=1e-12)
    assert v["desirability"]["summary"]["defaults"]["mean"] == pytest.approx(d["defaults"].mean(), rel=1e-12)
    assert v["success_rate"] == {"tuned": 1.0, "defaults": 1.0, "corner": 1.0}
    report = (out / "report.md").read_text()
    assert "## 5. Held-out validation (3 scenarios the tuning never saw)" in report and "corner" in report
    html = (out / "report.html").read_text()
    assert 'id="validation"' in html


def test_resume_and_only_changed_points_run_again(tmp_path):
    path = _campaign(tmp_path)
    assert run_cli("run", path, "--quiet").returncode == 0
    again = run_cli("run", path, "--quiet", "--format", "json")
    assert json.loads(again.stdout)["executed"] == 0
    assert any(s.startswith("validation.json: up to date") for s in json.loads(again.stdout)["steps"])
    spec = yaml.safe_load(path.read_text())
    spec["validation"]["baselines"]["corner"] = {"x": -1.0, "y": 1.0}
    path.write_text(yaml.safe_dump(spec))
    moved = run_cli("run", path, "--quiet", "--format", "json")
    assert moved.returncode == 0, moved.stderr
    assert json.loads(moved.stdout)["executed"] == 3  # the changed baseline on the 3 flights, nothing else
    v = json.loads((tmp_path / "out" / "validation.json").read_text())
    np.testing.assert_allclose(v["responses"]["out"]["per_scenario"]["corner"],
                               truth(-1.0, 1.0, np.array([0.5, -1.0, 2.0])), rtol=1e-12)
    text = run_cli("validate", tmp_path / "out")
    assert text.returncode == 0, text.stderr
    assert "3 held-out flight(s)" in text.stdout and "out: tuned vs corner" in text.stdout


def test_overlapping_heldout_scenarios_are_refused(tmp_path):
    path = _campaign(tmp_path, scenarios=[{"name": "train", "shift": 0.5}],
                     validation={"scenarios": [{"name": "new", "shift": 0.7}, {"name": "again", "shift": 0.5}]})
    assert_input_error(run_cli("run", path, "--quiet"), "validation.scenarios[1] ('again')",
                       "coincides with the training scenario 'train'")
    assert not (tmp_path / "out").exists()
    plain = _campaign(tmp_path, "p.yaml", output="o2", validation={"scenarios": [{"name": "same"}]})
    assert_input_error(run_cli("run", plain, "--quiet"), "coincides with the training scenario "
                       "(the campaign's fixed values); held-out scenarios must be new")  # a function's words
    for bad, needle in (({"scenarios": []}, "at least one held-out scenario"),
                        ({"scenarios": [{"shift": 1}]}, "missing key 'name'"),
                        ({"scenarios": HELDOUT, "baselines": {"tuned": {}}}, "'tuned' is reserved"),
                        ({"scenarios": {"random": {"count": 0}}}, "validation.scenarios.random.count")):
        p = _campaign(tmp_path, "b.yaml", output="o3", validation=bad)
        assert_input_error(run_cli("run", p, "--quiet"), "b.yaml", needle)


def test_a_failed_heldout_flight_counts_against_its_point(tmp_path):
    path = _campaign(tmp_path, validation={"scenarios": [*HELDOUT, {"name": "walled", "shift": 9.0}]})
    proc = run_cli("run", path, "--quiet")
    assert proc.returncode == 0, proc.stderr
    v = json.loads((tmp_path / "out" / "validation.json").read_text())
    assert v["responses"]["out"]["per_scenario"]["tuned"][3] is None
    assert v["success_rate"]["tuned"] == 0.75 and v["desirability"]["per_scenario"]["tuned"][3] == 0.0
    assert v["responses"]["out"]["tests"][0]["n"] == 3
    again = run_cli("run", path, "--quiet", "--format", "json")
    assert json.loads(again.stdout)["executed"] == 0  # a failed held-out flight is final, not retried


def test_random_heldout_scenarios_are_drawn_once(tmp_path):
    path = _campaign(tmp_path, validation={"sampler": "toy_targets:shift_sampler",
                                           "scenarios": {"random": {"count": 4, "seed": 5}}})
    assert run_cli("run", path, "--quiet").returncode == 0
    v = json.loads((tmp_path / "out" / "validation.json").read_text())
    assert [s["name"] for s in v["scenarios"]] == ["heldout-1", "heldout-2", "heldout-3", "heldout-4"]
    assert run_cli("run", path, "--quiet").returncode == 0
    assert (tmp_path / "sampler_calls.log").read_text().splitlines() == ["4 5"]


def test_validate_command_refuses_what_it_cannot_do(tmp_path):
    path = toy_campaign(tmp_path)
    assert run_cli("run", path, "--quiet").returncode == 0
    assert_input_error(run_cli("validate", tmp_path / "out"), "no validation section")
    assert_input_error(run_cli("validate", tmp_path / "nowhere"), "not a campaign output folder")


def test_paired_test_against_scipy():
    a = np.array([1.0, 2.5, 3.0, 4.2, 5.1])
    b = np.array([1.2, 2.0, 3.3, 3.9, 4.0])
    t = paired_test(a, b)
    assert t.t == pytest.approx(stats.ttest_rel(a, b).statistic) and t.p_t == pytest.approx(
        stats.ttest_rel(a, b).pvalue)
    assert t.p_wilcoxon == pytest.approx(stats.wilcoxon(a, b).pvalue) and t.note is None
    assert t.mean_diff == pytest.approx((a - b).mean())
    same = paired_test(a, a.copy())
    assert same.t is None and "all zero" in same.note
    assert "too few" in paired_test(np.array([1.0, np.nan]), np.array([2.0, 3.0])).note


def _power_by_nct(dz: float, n: int) -> float:
    """The two-sided paired t-test's power at alpha 0.05 from scipy's noncentral t (independent of statsmodels)."""
    df, tc = n - 1, stats.t.ppf(0.975, n - 1)
    nc = dz * np.sqrt(n)
    return float(stats.nct.sf(tc, df, nc) + stats.nct.cdf(-tc, df, nc))


def test_each_difference_has_its_confidence_interval_effect_size_and_power():
    d = np.array([0.31, -0.12, 0.52, 0.18, 0.44, 0.02, 0.27, 0.36, -0.05, 0.21])
    a = np.linspace(1.0, 2.0, len(d))
    got = paired_test(a + d, a)
    ci = stats.ttest_1samp(d, 0.0).confidence_interval(0.95)
    assert got.effect.ci95 == pytest.approx((ci.low, ci.high), rel=1e-12)
    dz = d.mean() / d.std(ddof=1)
    assert got.effect.effect_size == pytest.approx(dz, rel=1e-12)
    assert got.effect.power == pytest.approx(_power_by_nct(dz, len(d)), rel=1e-6)
    # the fewest pairs with 80 % power, by counting up with the noncentral t
    need = next(n for n in range(2, 10_000) if _power_by_nct(dz, n) >= 0.8)
    assert got.effect.n_needed == need
    small = 0.2  # a small effect: hundreds of pairs
    assert pairs_needed(small) == next(n for n in range(2, 10_000) if _power_by_nct(small, n) >= 0.8)
    assert pairs_needed(0.0) is None and pairs_needed(1e-6) is None  # no effect, or beyond a million pairs
    # every difference the same: the interval is the point, no SD, no effect size
    same = paired_test(a + 0.5, a)
    assert same.effect.ci95 == pytest.approx((0.5, 0.5)) and same.effect.effect_size is None
    assert same.effect.n_needed is None


def test_random_heldout_scenarios_without_a_sampler_name_the_key_to_add(tmp_path):
    """issue 23 item 11: the planner's default sampler serves the planner's targets only; for another target
    a missing sampler is an input error naming validation.sampler, before anything runs."""
    path = _campaign(tmp_path, validation={"scenarios": {"random": {"count": 3, "seed": 1}}})
    assert_input_error(run_cli("run", path, "--quiet"), "toy.yaml: validation.sampler: missing",
                       "toy_targets:quad_defaults", "planner.adapter:random_scenarios")
    assert not (tmp_path / "out").exists()


def test_a_baseline_sets_factors_or_fixed_values_unless_the_target_validates(tmp_path):
    """issue 23 minor: a baseline parameter that is no factor and no fixed key is refused before anything runs
    when the target has no validate hook (it would be ignored silently); with the hook, the hook decides."""
    path = _campaign(tmp_path, fixed={"shift": 0.0},
                     validation={"scenarios": HELDOUT, "baselines": {"corner": {"x": 1.0, "tilt": 2.0}}})
    assert_input_error(run_cli("run", path, "--quiet"), "toy.yaml: validation.baselines.corner",
                       "unknown parameter 'tilt'", "shift, x, y")
    assert not (tmp_path / "out").exists()
    fixed = _campaign(tmp_path, "f.yaml", fixed={"shift": 0.0},
                      validation={"scenarios": HELDOUT, "baselines": {"up": {"shift": 0.5, "x": 1.0}}})
    f = load_campaign(fixed)
    assert validation_points(f.frozen, f.import_target, {})["up"] == {"shift": 0.5, "x": 1.0}
    checked = _campaign(tmp_path, "c.yaml", target="toy_targets:quad_checked",
                        validation={"scenarios": HELDOUT, "baselines": {"corner": {"x": 1.0, "tilt": 2.0}}})
    k = load_campaign(checked)
    assert validation_points(k.frozen, k.import_target, {})["corner"] == {"x": 1.0, "tilt": 2.0}


def test_a_random_target_gets_a_stable_seed_in_every_validation_run(tmp_path):
    """issue 24: with a target that declares ``seeded`` (KeyError without a seed), every run of `rsm-tune run`
    is ok, the design's with run_seed(design seed, ("design", std_order, replicate, scenario)) and the
    held-out runs with ("validate", point, scenario); a re-run reuses them all."""
    path = _campaign(tmp_path, target="toy_targets:quad_seeded")
    proc = run_cli("run", path, "--quiet", "--format", "json")
    assert proc.returncode == 0, proc.stderr
    ids = {"design": lambda r: ["design", r["std_order"], r["replicate"], ""],
           "validate": lambda r: ["validate", r["arm"], r["scenario"]]}
    runs = assert_seeded(tmp_path / "out", lambda r: (7, ids[r["kind"]](r)) if r["kind"] in ids else None)
    held = [r for r in runs if r["kind"] == "validate"]
    assert len(held) == 9 and {r["arm"] for r in held} == {"tuned", "defaults", "corner"}
    assert json.loads((tmp_path / "out" / "validation.json").read_text())["responses"]["out"]["summary"]
    again = run_cli("run", path, "--quiet", "--format", "json")
    assert again.returncode == 0 and json.loads(again.stdout)["executed"] == 0
    assert run_cli("validate", tmp_path / "out", "--quiet").returncode == 0
    assert assert_seeded(tmp_path / "out", lambda r: None) == runs  # `rsm-tune validate` reused every run


def test_a_point_whose_every_heldout_run_failed_is_no_number(tmp_path):
    """Issue 24: the defaults fail on every flight (the target has no default for x): their row says
    'failed: 3 of 3 runs' with the first error, they have no D (not 0) and no paired test, and the
    answer box says the gain over them is not known; tuned against corner is still compared (exit 0)."""
    path = _campaign(tmp_path, target="toy_targets:raises_at_defaults")
    proc = run_cli("run", path, "--quiet")
    assert proc.returncode == 0, proc.stderr
    assert "defaults failed (3 of 3 runs)" in proc.stdout
    out = tmp_path / "out"
    v = json.loads((out / "validation.json").read_text())
    text = "failed: 3 of 3 runs; the first error: RuntimeError: no default for x"
    assert v["failed"] == {"defaults": {"runs": 3, "error": "RuntimeError: no default for x", "text": text}}
    assert v["compared"] is True
    assert v["desirability"]["summary"]["defaults"] == {"mean": None, "sd": None, "at_means": None}
    assert v["desirability"]["per_scenario"]["defaults"] == [None, None, None]
    assert [t["against"] for t in v["desirability"]["tests"]] == ["corner"]
    assert [t["against"] for t in v["responses"]["out"]["tests"]] == ["corner"]
    # tuned against corner by hand: D per flight with the optimum's limits, then scipy's paired t-test
    best = json.loads((out / "optimum.json").read_text())["solutions"][0]["factors_actual"]
    goal = json.loads((out / "optimum.json").read_text())["goals"]["out"]
    shifts = np.array([s["shift"] for s in HELDOUT])

    def d(x, y):
        return np.clip((truth(x, y, shifts) - goal["lower"]) / (goal["upper"] - goal["lower"]), 0, 1)

    t = v["desirability"]["tests"][0]
    assert t["p_t"] == pytest.approx(stats.ttest_rel(d(best["x"], best["y"]), d(1.0, 1.0)).pvalue, rel=1e-9)
    table = run_cli("validate", out)
    assert table.returncode == 0, table.stderr
    row = next(line for line in table.stdout.splitlines() if line.startswith("defaults"))
    assert text in row and "0.00" in row  # the failure in place of the numbers; success rate 0
    md = (out / "report.md").read_text()
    assert f"| defaults | {text} |  | 0 |" in md
    assert "D tuned " in md and "defaults failed (3 of 3 runs)" in md
    assert "The held-out D gain over the defaults is not known: the defaults point failed on every scenario" in md
    html = (out / "report.html").read_text()
    assert f'<td>defaults</td><td colspan="2">{text}</td>' in html


def test_nothing_compared_on_heldout_flights_exits_3(tmp_path):
    """Issue 24: every held-out flight is walled (shift above 5: no path), so every point fails: the tuned
    point has no D, nothing is compared, and run and validate exit 3 after their summary."""
    walled = [{"name": "w1", "shift": 6.0}, {"name": "w2", "shift": 7.0}]
    path = _campaign(tmp_path, validation={"scenarios": walled})
    proc = run_cli("run", path, "--quiet")
    assert proc.returncode == 3, (proc.stdout, proc.stderr)
    assert "tuned failed (2 of 2 runs), defaults failed (2 of 2 runs); nothing could be compared" in proc.stdout
    v = json.loads((tmp_path / "out" / "validation.json").read_text())
    assert v["compared"] is False and set(v["failed"]) == {"tuned", "defaults"}
    assert v["failed"]["tuned"]["error"] == "RuntimeError: planner status no_path"
    assert v["desirability"]["tests"] == [] and v["responses"]["out"]["tests"] == []
    assert v["responses"]["out"]["gap"] is None
    again = run_cli("validate", tmp_path / "out")
    assert again.returncode == 3 and "nothing could be compared" in again.stdout
    assert "**Nothing could be compared:** the tuned point failed on every scenario." in \
        (tmp_path / "out" / "report.md").read_text()


def test_validation_result_is_validation_json_and_says_its_numbers():
    """Issue 37, typed results: validation_stats returns a ValidationResult whose to_dict is validation.json (its
    keys in the class's order, read back as the same result), and whose summary and line say the numbers worked
    here by hand."""
    import pandas as pd

    from rsm_tune.validation import validation_stats
    from rsm_tune.validationresult import ValidationResult
    tuned, defaults = np.array([3.0, 4.5, 2.0, 5.0]), np.array([2.0, 4.0, 2.5, 3.0])
    names = [f"h{i}" for i in range(4)]
    frame = pd.DataFrame([{"arm": p, "scenario": s, "status": "ok", "error": None, "out": v}
                          for p, vals in (("tuned", tuned), ("defaults", defaults)) for s, v in zip(names, vals)])
    r = validation_stats(frame, {"tuned": {"x": 1.0}, "defaults": {}}, [{"name": n} for n in names], ["out"], [], {},
                         {"x": 1.0})
    assert isinstance(r, ValidationResult)
    data = r.to_dict()
    assert list(data) == ["points", "scenarios", "responses", "failed", "compared", "units", "success_rate"]
    back = ValidationResult.from_dict(json.loads(json.dumps(data)))
    assert back == r and back.to_dict() == data and set(ValidationResult.KEYS) >= set(data)
    d = tuned - defaults
    t = d.mean() / (d.std(ddof=1) / np.sqrt(4))
    test = r.responses["out"]["tests"][0]
    assert test["t"] == pytest.approx(t, rel=1e-12) and test["p_t"] == pytest.approx(2 * stats.t.sf(abs(t), 3))
    text = r.summary()
    assert f"out: tuned vs defaults: mean difference {d.mean():+.4g} over 4 flights: t = {t:.4g}" in text
    assert r.line() == f"held-out mean out: tuned {tuned.mean():.5g}, defaults {defaults.mean():.5g}"
    assert r.compared is True and r.success_rate == {"tuned": 1.0, "defaults": 1.0}


def test_heldout_tests_are_typed_and_keep_validation_json_s_shape():
    """Issue 37: a held-out paired test is a HeldoutTest (against, PairedTest, Tost) read from validation.json's
    entry, and its to_dict() is that entry again, key for key and in order; validation_stats holds them so, each
    TOST's p the larger of the two one-sided p values worked here with scipy."""
    import pandas as pd

    from rsm_tune.goals import Goal
    from rsm_tune.validation import validation_stats
    from rsm_tune.validationresult import HeldoutTest
    entry = {"against": "defaults", "n": 3, "mean_diff": 0.5, "t": 2.0, "p_t": 0.18, "w": 0.0, "p_wilcoxon": 0.25,
             "note": None, "ci95": [-0.5, 1.5], "sd_diff": 0.4, "effect_size": 1.25, "power": 0.3, "n_needed": 8,
             "tost": {"margin": 0.1, "n": 3, "p": 0.6, "p_lower": 0.01, "p_upper": 0.6, "equivalent": False,
                      "note": None}}
    h = HeldoutTest.from_dict(entry)
    assert (h.against, h.test.n, h.test.p_t, h.test.effect.ci95, h.test.effect.n_needed) == \
        ("defaults", 3, 0.18, (-0.5, 1.5), 8)
    assert (h.tost.margin, h.tost.p, h.tost.equivalent) == (0.1, 0.6, False)
    assert json.dumps(h.to_dict()) == json.dumps(entry)
    plain = {k: v for k, v in entry.items() if k != "tost"}
    assert HeldoutTest.from_dict(plain).tost is None and json.dumps(HeldoutTest.from_dict(plain).to_dict()) == \
        json.dumps(plain)
    tuned, defaults = np.array([0.9, 0.8, 1.2, 1.0]), np.array([0.2, 0.6, 0.4, 0.3])
    names = [f"h{i}" for i in range(4)]
    frame = pd.DataFrame([{"arm": p, "scenario": s, "status": "ok", "error": None, "out": v}
                          for p, vals in (("tuned", tuned), ("defaults", defaults)) for s, v in zip(names, vals)])
    goal = Goal("out", "maximize", lower=0.0, upper=2.0)  # D = out / 2 on each flight
    r = validation_stats(frame, {"tuned": {"x": 1.0}, "defaults": {}}, [{"name": n} for n in names], ["out"],
                         [goal], {}, {"x": 1.0}, margin=0.05)
    (dt,) = r.desirability_tests
    assert isinstance(dt, HeldoutTest) and isinstance(r.responses["out"]["tests"][0], HeldoutTest)
    d = (tuned - defaults) / 2
    se = d.std(ddof=1) / np.sqrt(4)
    want = max(stats.t.sf((d.mean() + 0.05) / se, 3), stats.t.cdf((d.mean() - 0.05) / se, 3))
    assert dt.test.mean_diff == pytest.approx(d.mean()) and dt.tost.p == pytest.approx(want)
    back = json.loads(json.dumps(r.to_dict()))
    assert back["desirability"]["tests"][0]["tost"]["p"] == pytest.approx(want)
    assert list(back["desirability"]["tests"][0]) == ["against", "n", "mean_diff", "t", "p_t", "w", "p_wilcoxon",
                                                      "note", "ci95", "sd_diff", "effect_size", "power", "n_needed",
                                                      "tost"]
