"""The paired tests' typed results (issue 37, typed results): PairedTest, PairedEffect and Tost hold values
computed independently (scipy.stats.ttest_rel and wilcoxon, numpy by hand, statsmodels' ttost_paired), are
frozen, and their to_dict() is the JSON that validation.json and tuners.json keep, key for key."""
import dataclasses
import json

import numpy as np
import pytest
from scipy import stats

from rsm_tune.pairedtests import PairedEffect, PairedTest, Tost, paired_effect, paired_test, tost_paired

A = np.array([1.0, 2.5, 3.0, 4.2, 5.1, 3.3, np.nan])
B = np.array([1.2, 2.0, 3.3, 3.9, 4.0, 2.1, 7.0])  # the last pair has no a: left out
TEST_KEYS = ["n", "mean_diff", "t", "p_t", "w", "p_wilcoxon", "note", "ci95", "sd_diff", "effect_size", "power",
             "n_needed"]


def test_the_paired_test_holds_scipys_numbers_and_the_interval_by_hand():
    got = paired_test(A, B)
    x, y = A[:6], B[:6]
    d = x - y
    assert isinstance(got, PairedTest) and isinstance(got.effect, PairedEffect)
    assert got.n == 6 and got.mean_diff == pytest.approx(d.mean(), rel=1e-12)
    t = stats.ttest_rel(x, y)
    w = stats.wilcoxon(x, y)
    assert (got.t, got.p_t) == pytest.approx((t.statistic, t.pvalue), rel=1e-12)
    assert (got.w, got.p_wilcoxon) == pytest.approx((w.statistic, w.pvalue), rel=1e-12)
    sd = np.sqrt(((d - d.mean()) ** 2).sum() / (len(d) - 1))
    half = stats.t.ppf(0.975, len(d) - 1) * sd / np.sqrt(len(d))
    assert got.effect.sd_diff == pytest.approx(sd, rel=1e-12)
    assert got.effect.ci95 == pytest.approx((d.mean() - half, d.mean() + half), rel=1e-12)
    assert got.effect.effect_size == pytest.approx(d.mean() / sd, rel=1e-12)
    assert got.note is None and got.significant is False  # both p about 0.15


def test_the_paired_tests_json_is_todays_keys_and_round_trips():
    got = paired_test(A, B)
    data = got.to_dict()
    assert list(data) == TEST_KEYS
    assert isinstance(data["ci95"], list) and data["ci95"] == list(got.effect.ci95)
    assert data["t"] == got.t and data["n_needed"] == got.effect.n_needed
    back = PairedTest.from_dict(json.loads(json.dumps(data)))
    assert back.to_dict() == data and back == got
    assert list(paired_effect(A[:6] - B[:6]).to_dict()) == TEST_KEYS[7:]


def test_the_results_are_frozen():
    got = paired_test(A, B)
    for obj, name in ((got, "t"), (got.effect, "power"), (tost_paired(A, B, 0.5), "p")):
        with pytest.raises(dataclasses.FrozenInstanceError):
            setattr(obj, name, 0.0)


def test_a_test_left_out_says_why_in_its_note_and_summary():
    few = paired_test(np.array([1.0, np.nan]), np.array([2.0, 3.0]))
    assert few.n == 1 and few.t is None and few.w is None and "too few" in few.note
    assert few.effect == PairedEffect() and few.to_dict()["ci95"] is None
    a = np.array([1.0, 2.0, 4.0, 3.0])
    same = paired_test(a, a.copy(), "scenario")
    assert same.t is None and same.p_wilcoxon is None and "same result on every scenario" in same.note
    shifted = paired_test(a + 0.5, a)  # every difference 0.5: t infinite, Wilcoxon alone
    assert shifted.t is None and shifted.p_wilcoxon == pytest.approx(stats.wilcoxon(a + 0.5, a).pvalue)
    assert shifted.effect.ci95 == pytest.approx((0.5, 0.5)) and shifted.effect.effect_size is None
    assert shifted.significant is False  # Wilcoxon on four pairs cannot go below 0.05
    assert "every difference is 0.5" in shifted.summary() and "Wilcoxon p = " in shifted.summary()


def test_the_summary_says_the_difference_both_ps_and_the_effect():
    got = paired_test(A, B)
    text = got.summary()
    assert text.startswith(f"mean difference {got.mean_diff:+.4g} over 6 pairs: t = {got.t:.4g}, p = ")
    assert f"d_z {got.effect.effect_size:.2f}" in text and f"power {got.effect.power:.2f}" in text
    lo, hi = got.effect.ci95
    assert f"95 % CI {lo:+.3g} to {hi:+.3g}" in got.effect.summary()


def test_the_tost_is_typed_and_its_json_keeps_todays_keys():
    from statsmodels.stats.weightstats import ttost_paired

    rng = np.random.default_rng(5)
    a = rng.normal(0.6, 0.1, 30)
    b = a + 0.01 + rng.normal(0, 0.03, 30)
    got = tost_paired(a, b, 0.05)
    p, lower, upper = ttost_paired(a, b, -0.05, 0.05)
    assert isinstance(got, Tost) and got.n == 30 and got.margin == 0.05
    assert (got.p, got.p_lower, got.p_upper) == pytest.approx((p, lower[1], upper[1]), rel=1e-9)
    assert got.equivalent is bool(p < 0.05)
    assert list(got.to_dict()) == ["margin", "n", "p", "p_lower", "p_upper", "equivalent", "note"]
    assert Tost.from_dict(got.to_dict()) == got
    assert got.summary() == f"TOST within ±0.05: p = {'< 0.0001' if p < 1e-4 else f'{p:.4f}'} (" + (
        "equivalent)" if p < 0.05 else "not shown equivalent)")
    none = tost_paired(np.array([1.0, 2.0]), np.array([1.0, 2.0]), 0.1)  # no spread: no test
    assert none.p is None and list(none.to_dict()) == ["margin", "n", "p", "equivalent", "note"]
    assert none.summary() == none.note
