"""The comparison's typed result (issue 37, typed results): ComparisonResult and MetricVerdict, their JSON round
trip, the shapes of a verdict, and the summary's numbers against a one-way ANOVA worked by hand."""
import json

import numpy as np
import pandas as pd
import pytest

from rsm_tune.comparison import ComparisonResult, MetricVerdict, comparison_stats

#: metric m per arm, scenario and replicate: A lowest, C highest, with spread within each arm
VALUES = {"A": [1.0, 1.2, 2.1, 1.9], "B": [2.0, 2.4, 3.0, 3.1], "C": [4.0, 3.6, 5.2, 4.9]}


def _frame(broken: bool = False) -> pd.DataFrame:
    rows = []
    for arm, vals in VALUES.items():
        for k, v in enumerate(vals):
            rows.append({"arm": arm, "scenario": "s1" if k < 2 else "s2", "status": "ok", "error": None, "m": v})
    if broken:
        rows += [{"arm": "D", "scenario": s, "status": "failed", "error": "RuntimeError: no path", "m": None}
                 for s in ("s1", "s2")]
    return pd.DataFrame(rows)


def _result(broken: bool = False) -> ComparisonResult:
    arms = list(VALUES) + (["D"] if broken else [])
    return comparison_stats(_frame(broken), arms, ["s1", "s2"], ["m"], {"m": "max"})


def test_the_json_is_the_to_dict_and_reads_back_as_the_same_result():
    r = _result()
    data = r.to_dict()
    assert list(data) == ["arms", "scenarios", "metrics", "verdicts", "failed", "compared", "left_out"]
    back = ComparisonResult.from_dict(json.loads(json.dumps(data)))
    assert back == r and back.to_dict() == data
    assert isinstance(back.verdicts["m"], MetricVerdict) and back.verdicts["m"].best == "C"


def test_the_summary_says_the_verdict_and_the_one_way_anova_worked_by_hand():
    r = _result()
    groups = [np.array(v) for v in VALUES.values()]
    grand = np.concatenate(groups).mean()
    between = sum(len(g) * (g.mean() - grand) ** 2 for g in groups)
    within = sum(((g - g.mean()) ** 2).sum() for g in groups)
    f = (between / 2) / (within / (12 - 3))
    assert r.metrics["m"]["anova"]["f"] == pytest.approx(f, rel=1e-12)
    text = r.summary()
    assert f"one-way ANOVA: F = {f:.4g}" in text
    c, b = np.mean(VALUES["C"]), np.mean(VALUES["B"])
    v = r.verdicts["m"]
    assert (v.best, v.runner_up, v.worst) == ("C", "B", "A")
    assert v.value == pytest.approx(c) and v.margin == pytest.approx(c - b)
    assert v.margin_pct == pytest.approx(100 * (c - b) / b)
    assert text.splitlines()[0] == v.statement and v.summary() == v.statement
    assert v.statement.startswith(f"m: best (highest) C, {c:.4g}; next B, {b:.4g} (+{c - b:.4g}, "
                                  f"{100 * (c - b) / b:+.1f} %); last A, {np.mean(VALUES['A']):.4g}; blocked")


def test_a_verdict_has_the_json_shape_of_its_case():
    full = _result().verdicts["m"].to_dict()
    assert list(full) == ["goal", "best", "value", "runner_up", "margin", "margin_pct", "test", "p", "significant",
                          "worst", "worst_value", "statement"]
    one = MetricVerdict("m: lowest a, 1 (the only arm with runs)", best="a", value=1.0)
    assert list(one.to_dict()) == ["goal", "best", "value", "runner_up", "margin", "margin_pct", "test", "p",
                                   "significant", "statement"]
    none = MetricVerdict("m: no arm has a successful run")
    assert none.to_dict() == {"best": None, "statement": "m: no arm has a successful run"}
    for v in (one, none):
        assert MetricVerdict.from_dict(v.to_dict()) == v


def test_a_failed_arm_is_left_out_and_said_so():
    r = _result(broken=True)
    assert set(r.failed) == {"D"} and r.compared is True
    assert r.left_out == "Left out, every run failed: D (failed: 2 of 2 runs; the first error: RuntimeError: no path)."
    assert r.left_out in r.summary().splitlines()
    assert ComparisonResult.from_dict(r.to_dict()) == r
