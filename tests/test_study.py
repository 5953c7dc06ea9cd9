"""The comparison study: statistics against scipy and statsmodels, zero variance, the CLI."""
import csv
import json

import numpy as np
import pandas as pd
import pytest
import statsmodels.formula.api as smf
import yaml
from scipy import stats
from statsmodels.stats.anova import anova_lm
from statsmodels.stats.multicomp import pairwise_tukeyhsd

from rsm_tune.comparison import metric_stats
from tests.campaign_helpers import HERE
from tests.conftest import assert_input_error, run_cli
from tests.test_targets import assert_seeded


def _frame(seed=0, scenarios=("s1", "s2", "s3")):
    rng = np.random.default_rng(seed)
    rows = []
    for sc_i, sc in enumerate(scenarios):
        for arm, mu in (("A", 10.0), ("B", 11.0), ("C", 10.2)):
            for rep in range(4):
                rows.append({"arm": arm, "scenario": sc, "replicate": rep + 1, "status": "ok",
                             "m": mu + 2 * sc_i + rng.normal(0, 0.5)})
    rows.append({"arm": "C", "scenario": "s1", "replicate": 9, "status": "failed", "m": np.nan})
    return pd.DataFrame(rows)


def test_statistics_match_scipy_and_statsmodels():
    df = _frame()
    r = metric_stats(df, "m", ["A", "B", "C"])
    ok = df[df.status == "ok"]
    groups = [ok.loc[ok.arm == a, "m"].to_numpy() for a in "ABC"]
    f, p = stats.f_oneway(*groups)
    assert r["anova"]["f"] == pytest.approx(f) and r["anova"]["p"] == pytest.approx(p)
    for a, g in zip("ABC", groups):
        s = r["summary"][a]
        assert s["mean"] == pytest.approx(g.mean()) and s["std"] == pytest.approx(g.std(ddof=1))
        assert s["n"] == len(g)
    assert r["summary"]["C"]["success_rate"] == pytest.approx(12 / 13)
    t = pairwise_tukeyhsd(ok.m.to_numpy(), ok.arm.to_numpy())
    assert [(x["a"], x["b"]) for x in r["tukey"]] == [("A", "B"), ("A", "C"), ("B", "C")]
    np.testing.assert_allclose([x["diff"] for x in r["tukey"]], t.meandiffs)
    np.testing.assert_allclose([x["p_adj"] for x in r["tukey"]], t.pvalues)
    # the family-wise 95 % interval by hand: diff +- q(0.95; k, N - k) / sqrt 2 * sqrt(MSE (1/n_a + 1/n_b))
    mse = sum(((g - g.mean()) ** 2).sum() for g in groups) / (sum(map(len, groups)) - 3)
    q = stats.studentized_range.ppf(0.95, 3, sum(map(len, groups)) - 3)
    for x, (i, j) in zip(r["tukey"], [(0, 1), (0, 2), (1, 2)]):
        half = q / np.sqrt(2) * np.sqrt(mse * (1 / len(groups[i]) + 1 / len(groups[j])))
        assert x["ci"] == pytest.approx([x["diff"] - half, x["diff"] + half], rel=1e-6)
    fit = smf.ols("m ~ C(arm) + C(scenario)", data=ok).fit()
    table = anova_lm(fit, typ=2)
    assert r["blocked"]["f"] == pytest.approx(table.loc["C(arm)", "F"])
    assert r["blocked"]["p"] == pytest.approx(table.loc["C(arm)", "PR(>F)"])


def test_zero_variance_is_said_not_divided():
    df = _frame(scenarios=("s1",))
    df["m"] = df.arm.map({"A": 1.0, "B": 2.0, "C": 3.0})
    r = metric_stats(df, "m", ["A", "B", "C"])
    assert r["anova"]["f"] is None and "no variance within arms" in r["anova"]["note"]
    assert r["tukey"] == [] and r["blocked"] is None
    assert r["summary"]["A"]["std"] == 0.0
    df["m"] = 4.0
    assert "same value" in metric_stats(df, "m", ["A", "B", "C"])["anova"]["note"]


def _study(tmp_path, **over):
    (tmp_path / "toy_targets.py").write_text((HERE / "toy_targets.py").read_text())
    (tmp_path / "tuned.yaml").write_text(yaml.safe_dump({"params": {"kind": "slow", "offset": 0.5}}))
    spec = {"name": "toy-compare", "target": "toy_targets:arm_metric",
            "arms": [{"name": "fast", "kind": "fast"}, {"name": "tuned", "params_file": "tuned.yaml"},
                     {"name": "tuned mid", "params_file": "tuned.yaml", "params": {"kind": "mid"}}],
            "scenarios": [{"name": "s1"}, {"name": "s2", "offset": 1.0}],
            "replicates": 2, "metrics": ["m", "const"], "output": "cmp"}
    spec.update(over)
    (tmp_path / "compare.yaml").write_text(yaml.safe_dump(spec, sort_keys=False))
    return tmp_path / "compare.yaml"


def test_compare_cli_json_csv_and_resume(tmp_path):
    path = _study(tmp_path)
    proc = run_cli("compare", path, "--format", "json", "--quiet")
    assert proc.returncode == 0, proc.stderr
    out = json.loads(proc.stdout)
    keys = ("arms", "scenarios", "metrics", "verdicts", "failed", "compared", "left_out")
    assert {k: out[k] for k in keys} == json.loads((tmp_path / "cmp" / "comparison.json").read_text())
    assert out["executed"] == 12 and out["reused"] == 0 and out["out"].endswith("cmp")
    assert out["arms"] == ["fast", "tuned", "tuned mid"]
    m = out["metrics"]["m"]
    # params_file then inline params: tuned = slow + 0.5 offset (scenario s2's offset is overridden by it)
    assert m["summary"]["tuned"]["mean"] == pytest.approx(3.5)
    assert m["summary"]["tuned mid"]["mean"] == pytest.approx(2.5)
    assert m["summary"]["fast"]["mean"] == pytest.approx(1.5)  # offsets 0 and 1
    assert m["summary"]["fast"]["n"] == 4 and m["summary"]["fast"]["success_rate"] == 1.0
    assert m["blocked"] is not None
    assert out["metrics"]["const"]["anova"]["note"].startswith("every run of every arm gives the same value")
    rows = list(csv.DictReader((tmp_path / "cmp" / "runs.csv").open()))
    assert len(rows) == 12 and list(rows[0])[:6] == ["run_id", "arm", "scenario", "replicate", "status", "error"]
    assert {"m", "const"} <= set(rows[0])
    html = (tmp_path / "cmp" / "report.html").read_text()
    assert 'class="anova"' in html and "tuned mid" in html
    again = run_cli("compare", path, "--quiet")
    assert again.returncode == 0 and "0 run(s) executed now, 12 reused" in again.stdout
    assert "comparison.json: up to date" in again.stdout and "report.html, report.md: up to date" in again.stdout


def test_compare_bad_input(tmp_path):
    path = _study(tmp_path, arms=[{"name": "a", "params_file": "nowhere.yaml"}, {"name": "b", "kind": "fast"}])
    assert_input_error(run_cli("compare", path), "nowhere.yaml: file not found")
    path = _study(tmp_path, arms=[{"name": "a", "kind": "fast"}])
    assert_input_error(run_cli("compare", path), "compare.yaml", "arms")
    path = _study(tmp_path, colour="red")
    assert_input_error(run_cli("compare", path), "colour: unknown key")
    path = _study(tmp_path, target="toy_targets:nothing")
    assert_input_error(run_cli("compare", path), "has no attribute 'nothing'")


def test_verdicts_name_the_best_arm_its_margin_and_its_test():
    from rsm_tune.comparison import readable, verdict

    stats_ = {"summary": {"a": {"mean": 2.0e-3}, "b": {"mean": 1.5e-3}, "c": {"mean": 3.0e-3}},
              "anova": {"f": 9.0, "p": 0.01, "note": None}, "blocked": None,
              "tukey": [{"a": "a", "b": "b", "diff": -5e-4, "p_adj": 0.2, "reject": False}]}
    v = verdict("runtime_s", stats_, "min")
    assert (v["best"], v["runner_up"]) == ("b", "a") and v["margin"] == pytest.approx(-5e-4)
    assert v["margin_pct"] == pytest.approx(-25.0) and v["p"] == 0.2 and v["significant"] is False
    assert v["statement"] == ("runtime_s: best (lowest) b, 1.5 ms; next a, 2 ms (-0.5 ms, -25.0 %); last c, 3 ms; "
                              "Tukey HSD, b against a p = 0.2: not significant")
    high = verdict("min_clearance_m", {**stats_, "blocked": {"f": 12.0, "p": 0.001, "note": None}}, "max")
    assert high["best"] == "c" and high["test"].startswith("blocked") and high["significant"] is True
    flat = verdict("length_m", {"summary": {"a": {"mean": 3.0}, "b": {"mean": 4.0}},
                                "anova": {"f": None, "p": None, "note": "no variance within arms: exact"},
                                "blocked": None, "tukey": []}, None)
    assert flat["statement"].startswith("length_m: lowest a, 3 m") and "untested (no variance within arms)" in \
        flat["statement"]
    assert readable("total_yaw_change_deg", 12.5) == "12.5 degrees" and readable("runtime_s", 2.5) == "2.5 s"


def test_notes_are_said_once_and_captions_are_words():
    from rsm_tune.report.comparison import caption
    from rsm_tune.summary import note_numbers

    same = "no variance within arms: the F ratio is infinite"
    result = {"metrics": {"a": {"anova": {"note": same}, "blocked": None},
                          "b": {"anova": {"note": same}, "blocked": {"note": "no error left"}},
                          "c": {"anova": {"note": None}, "blocked": {"note": None}}}}
    notes, ids = note_numbers(result)
    assert notes == [same, "no error left"] and ids == {"a": [1], "b": [1, 2], "c": []}
    assert caption("figures/path_3_APFA__tuned.png") == "Path 3 APFA tuned"
    assert caption("figures/paths_3d.png") == "Paths 3d"


def test_random_scenarios_without_a_sampler_name_the_key_to_add(tmp_path):
    """Issue 23 item 11, in `compare`: random scenarios on a target that is not the planner's, with no sampler,
    are one line naming the key (before: the planner's sampler ran and failed with KeyError: 'workshop')."""
    path = _study(tmp_path, scenarios={"random": {"count": 3, "seed": 1}})
    assert_input_error(run_cli("compare", path), "compare.yaml: sampler: missing", "toy_targets:arm_metric")
    assert not (tmp_path / "cmp").exists()


def test_a_random_target_gets_a_stable_seed_in_every_comparison_run(tmp_path):
    """issue 24: every comparison run of a target that declares ``seeded`` (KeyError without a seed) is ok, with
    run_seed(0, ("compare", arm, scenario, replicate)) (a comparison file has no seed of its own: 0), but for
    an arm whose parameters fix ``seed``, which keeps it; a re-run reuses every run."""
    path = _study(tmp_path, target="toy_targets:quad_seeded", metrics=["out"],
                  arms=[{"name": "low", "x": -0.5}, {"name": "fixed", "x": 0.5, "seed": 42}])

    def identity(r):
        return None if r["arm"] == "fixed" else (0, ["compare", r["arm"], r["scenario"], r["replicate"]])

    proc = run_cli("compare", path, "--quiet")
    assert proc.returncode == 0, proc.stderr
    runs = assert_seeded(tmp_path / "cmp", identity)
    assert len(runs) == 8 and {r["params"]["seed"] for r in runs if r["arm"] == "fixed"} == {42}
    again = run_cli("compare", path, "--quiet")
    assert again.returncode == 0 and "0 run(s) executed now, 8 reused" in again.stdout


def test_an_arm_whose_every_run_failed_is_no_number(tmp_path):
    """Issue 24: arm 'broken' (kind 'nope': arm_metric raises KeyError) fails all of its 2 x 2 runs: its row
    says so with the first error, it is in no verdict, and the other two arms are still compared (exit 0)."""
    path = _study(tmp_path, arms=[{"name": "fast", "kind": "fast"}, {"name": "broken", "kind": "nope"},
                                  {"name": "tuned", "params_file": "tuned.yaml"}])
    proc = run_cli("compare", path, "--quiet")
    assert proc.returncode == 0, proc.stderr
    text = "failed: 4 of 4 runs; the first error: KeyError: 'nope'"
    result = json.loads((tmp_path / "cmp" / "comparison.json").read_text())
    assert result["failed"] == {"broken": {"runs": 4, "error": "KeyError: 'nope'", "text": text}}
    assert result["compared"] is True
    assert result["left_out"] == f"Left out, every run failed: broken ({text})."
    v = result["verdicts"]["m"]
    # fast: 1 on s1 and 2 on s2 (offset 1), mean 1.5; tuned: slow 3 + its own offset 0.5 on both, 3.5
    assert (v["best"], v["runner_up"]) == ("fast", "tuned") and v["margin"] == pytest.approx(1.5 - 3.5)
    assert "broken" not in v["statement"]
    row = next(line for line in proc.stdout.splitlines() if line.startswith("broken"))
    assert text in row
    md = (tmp_path / "cmp" / "report.md").read_text()
    assert f"- Left out, every run failed: broken ({text})." in md
    assert "| m | 1.5 ± 0.577 | failed (4 of 4 runs) | 3.5 ± 0 |" in md
    assert "<td>failed (4 of 4 runs)</td>" in (tmp_path / "cmp" / "report.html").read_text()


def test_a_comparison_with_one_arm_left_exits_3(tmp_path):
    """Issue 24: with every run of one of two arms failed (and, separately, of both) nothing is compared:
    the summary says so first, then exit 3."""
    path = _study(tmp_path, arms=[{"name": "fast", "kind": "fast"}, {"name": "broken", "kind": "nope"}])
    proc = run_cli("compare", path, "--quiet")
    assert proc.returncode == 3, (proc.stdout, proc.stderr)
    assert "Nothing could be compared: fast alone has successful runs. Left out, every run failed: broken" \
        in proc.stdout
    assert json.loads((tmp_path / "cmp" / "comparison.json").read_text())["compared"] is False
    path = _study(tmp_path, target="toy_targets:always_raises", output="none")
    proc = run_cli("compare", path, "--quiet", "--format", "json")
    assert proc.returncode == 3, proc.stderr
    result = json.loads(proc.stdout)
    assert result["compared"] is False and set(result["failed"]) == {"fast", "tuned", "tuned mid"}
    assert result["failed"]["fast"]["error"] == "RuntimeError: toy failure at x = None"
    assert result["left_out"].startswith("Nothing could be compared: no arm has a successful run.")
    assert result["verdicts"]["m"]["best"] is None


def test_a_metric_in_seconds_reads_in_ms(tmp_path):
    """issue 24: a metric named ..._s reads in ms below one second in the comparison's console tables and its
    report; arm_metric's m becomes seconds here as m / 1000 (fast: 1 ms on s1 and 2 ms on s2)."""
    path = _study(tmp_path, target="toy_targets:arm_seconds", metrics=["m_s"])
    (tmp_path / "toy_targets.py").write_text((HERE / "toy_targets.py").read_text() + (
        "\n\ndef arm_seconds(p):\n    return {'m_s': arm_metric(p)['m'] / 1000}\n"))
    proc = run_cli("compare", path, "--quiet")
    assert proc.returncode == 0, proc.stderr
    row = next(line for line in proc.stdout.splitlines() if line.startswith("fast"))
    # fast: 1 and 2 ms, twice each: mean 1.5 ms, SD of (1, 1, 2, 2) ms = sqrt(1/3) ms
    assert "1.5 ms" in row and f"{(1 / 3) ** 0.5:.4g} ms" in row
    assert "m_s: lowest fast, 1.5 ms; next tuned mid, 2.5 ms" in proc.stdout
    md = (tmp_path / "cmp" / "report.md").read_text()
    assert f"| m_s | 1.5 ms ± {(1 / 3) ** 0.5:.3g} ms |" in md
    assert "| fast | tuned | 2 ms |" in md  # Tukey's difference, b - a: 3.5 - 1.5 ms
