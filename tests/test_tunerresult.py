"""The tuner comparison's typed result (issue 37, typed results): TunerResult and TunerVerdict, their JSON round
trip, and the judgement's numbers against a paired t-test worked by hand."""
import json

import numpy as np
import pytest
from scipy import stats

from rsm_tune.tunerresult import MethodEntry, MethodTest, TunerResult, TunerVerdict, judge

#: each method's per-flight held-out D, per seed (two seeds, four flights)
D = {"rsm": [[0.80, 0.70, 0.90, 0.60], [0.80, 0.70, 0.90, 0.60]],
     "random": [[0.50, 0.55, 0.40, 0.45], [0.60, 0.45, 0.50, 0.35]]}
WORDS = {"flight": "flight", "flights": "flights"}


def _spread(v):
    v = np.asarray(v, dtype=float)
    return {"mean": float(v.mean()), "sd": float(v.std(ddof=1)), "n": len(v)}


def _entry(per_seed, failed=None):
    means = [float(np.mean(s)) for s in per_seed]
    return MethodEntry(seeds=[1, 2], calls=[10, 10], points=[{"x": 0.0}, {"x": 0.1}],
                       training_desirability=[0.7, 0.6], heldout={"desirability": per_seed}, note=None,
                       stats={"training_desirability": _spread([0.7, 0.6]), "calls": _spread([10, 10]),
                              "desirability": _spread(means)}, failed=failed)


def _result(methods, tests, verdict):
    return TunerResult(name="toy", campaign="toy.yaml", budget=10, workshop=None, seeds=[1, 2], responses=[],
                       units={}, limits={}, goals={}, heldout_scenarios=[{"name": f"h{i}"} for i in range(4)],
                       methods=methods, tests=tests, verdict=verdict)


def test_the_judgement_names_the_winner_with_a_paired_test_worked_by_hand():
    methods = {m: _entry(v) for m, v in D.items()}
    tests, verdict = judge(methods, 4, WORDS)
    a, b = np.mean(D["rsm"], axis=0), np.mean(D["random"], axis=0)
    d = a - b
    t = d.mean() / (d.std(ddof=1) / np.sqrt(len(d)))
    assert isinstance(tests[0], MethodTest) and (tests[0].a, tests[0].b) == ("rsm", "random")
    assert tests[0].test.t == pytest.approx(t, rel=1e-12)
    assert tests[0].test.p_t == pytest.approx(2 * stats.t.sf(abs(t), len(d) - 1), rel=1e-9)
    win, second = np.mean(np.mean(D["rsm"], axis=1)), np.mean(np.mean(D["random"], axis=1))
    assert (verdict.method, verdict.runner_up) == ("rsm", "random")
    assert verdict.by == pytest.approx(win - second) and verdict.heldout_desirability == pytest.approx(win)
    assert verdict.statement.startswith(f"rsm wins: held-out desirability {win:.3f} against {second:.3f} for random "
                                        f"(+{win - second:.3f}; paired over 4 flights: t-test p = ")
    assert verdict.summary() == verdict.statement


def test_the_json_is_the_to_dict_and_the_summary_tables_the_methods():
    methods = {m: _entry(v) for m, v in D.items()}
    tests, verdict = judge(methods, 4, WORDS)
    r = _result(methods, tests, verdict)
    data = r.to_dict()
    assert list(data) == ["name", "campaign", "budget", "workshop", "seeds", "responses", "units", "limits", "goals",
                          "heldout_scenarios", "methods", "tests", "verdict"]
    assert list(data["verdict"]) == ["method", "heldout_desirability", "compared", "runner_up", "by", "significant",
                                     "statement"]
    back = TunerResult.from_dict(json.loads(json.dumps(data)))
    assert back == r and isinstance(back.verdict, TunerVerdict) and back["verdict"]["method"] == "rsm"
    lines = r.summary().splitlines()
    assert lines[0] == "toy: budget 10 evaluations, 4 held-out scenarios"  # no workshop: scenarios
    means = np.mean(D["random"], axis=1)
    row = next(x for x in lines if x.startswith("random"))
    assert f"{means.mean():.3f} ± {means.std(ddof=1):.2g}" in row
    assert lines[-1] == verdict.statement


def test_with_a_method_failed_and_one_left_nothing_is_compared():
    failed = {"runs": 8, "stage": "held-out", "error": "RuntimeError: no path", "text": "failed: 8 of 8 runs"}
    methods = {"rsm": _entry(D["rsm"]), "random": _entry(D["random"], failed)}
    tests, verdict = judge(methods, 4, WORDS)
    assert tests == [] and verdict.compared is False and verdict.method is None
    assert list(verdict.to_dict()) == ["method", "heldout_desirability", "compared", "statement"]
    assert verdict.statement == (f"Nothing could be compared: rsm alone has successful runs, held-out desirability "
                                 f"{np.mean(np.mean(D['rsm'], axis=1)):.3f}. Left out, every run failed: random (8 of "
                                 "8 held-out runs); the first error: RuntimeError: no path.")
    assert TunerVerdict.from_dict(verdict.to_dict()) == verdict


def _campaign():
    """What method_entry reads of a campaign: one per-run response y, no spreads, no limits over flights."""
    from types import SimpleNamespace
    return SimpleNamespace(per_run_names=["y"], spreads={}, uses_features=False, over={}, responses=[], fixed={},
                           level_values={})


def _answers():
    from rsm_tune.tuners import Tuned
    return [(1, Tuned({"x": 0.5}, 10, 0.7, note="two seeds")), (2, Tuned({"x": 0.25}, 12, 0.6))]


#: per seed, each key's values on three held-out flights (the second seed's third flight failed)
HELD = [{"y": np.array([1.0, 2.0, 4.0]), "desirability": np.array([0.5, 0.6, 0.9])},
        {"y": np.array([3.0, 5.0, np.nan]), "desirability": np.array([0.2, 0.4, np.nan])}]


def test_a_method_entry_is_typed_with_its_summaries_by_hand():
    import dataclasses

    from rsm_tune.tunerresult import method_entry
    e = method_entry(_campaign(), _answers(), HELD, None)
    assert isinstance(e, MethodEntry) and e.seeds == [1, 2] and e.calls == [10, 12] and e.note == "two seeds"
    assert e.points == [{"x": 0.5}, {"x": 0.25}] and e.training_desirability == [0.7, 0.6]
    assert e.heldout == {"y": [[1.0, 2.0, 4.0], [3.0, 5.0, None]], "desirability": [[0.5, 0.6, 0.9], [0.2, 0.4, None]]}
    y = np.array([np.mean([1.0, 2.0, 4.0]), np.mean([3.0, 5.0])])  # each seed's mean over the flights it flew
    assert e.stats["y"] == {"mean": pytest.approx(y.mean()), "sd": pytest.approx(y.std(ddof=1)), "n": 2}
    assert e.stats["calls"] == {"mean": 11.0, "sd": pytest.approx(np.std([10, 12], ddof=1)), "n": 2}
    d = np.array([np.mean([0.5, 0.6, 0.9]), np.mean([0.2, 0.4])])
    assert e.stats["desirability"]["mean"] == pytest.approx(d.mean())
    assert e.limits is None and e.failed is None and e.schedule is None
    with pytest.raises(dataclasses.FrozenInstanceError):
        e.note = "changed"


def test_a_method_entrys_json_keeps_todays_keys_summary_under_its_name():
    from rsm_tune.tunerresult import method_entry
    e = method_entry(_campaign(), _answers(), HELD, None)
    data = e.to_dict()
    assert list(data) == ["seeds", "calls", "points", "training_desirability", "heldout", "note", "summary"]
    assert data["summary"] is e.stats and MethodEntry.from_dict(json.loads(json.dumps(data))) == e
    failed = {"runs": 6, "stage": "held-out", "error": None, "text": "failed: 6 of 6 runs (held-out)"}
    f = method_entry(_campaign(), _answers(), HELD, None, failed)
    assert list(f.to_dict()) == ["seeds", "calls", "points", "training_desirability", "heldout", "note", "summary",
                                 "failed"]
    assert f.stats["desirability"] == {"mean": None, "sd": None, "n": 0} == f.stats["training_desirability"]
    assert f.summary() == "failed: 6 of 6 runs (held-out)"
    d = e.stats["desirability"]
    assert e.summary() == f"held-out D {d['mean']:.3f} ± {d['sd']:.2g} over 2 seed(s)"


def test_a_method_test_is_tuners_jsons_a_b_and_the_paired_test():
    methods = {m: _entry(v) for m, v in D.items()}
    tests, _ = judge(methods, 4, WORDS)
    data = tests[0].to_dict()
    assert list(data)[:3] == ["a", "b", "n"] and data["t"] == tests[0].test.t
    assert MethodTest.from_dict(json.loads(json.dumps(data))) == tests[0]
    assert tests[0].summary().startswith("rsm vs random: mean difference ")


def test_the_statement_says_the_winner_minus_the_runner_up_whichever_was_tested_first():
    """The paired test of (random, rsm) is random - rsm; the statement of rsm's win gives rsm - random: the
    difference, its 95 % CI (t quantile, by scipy) and d_z by numpy, positive."""
    methods = {m: _entry(D[m]) for m in ("random", "rsm")}  # random first: the test is random - rsm
    tests, verdict = judge(methods, 4, WORDS)
    assert (tests[0].a, tests[0].b) == ("random", "rsm") and tests[0].test.mean_diff < 0
    d = np.mean(D["rsm"], axis=0) - np.mean(D["random"], axis=0)
    half = stats.t.ppf(0.975, len(d) - 1) * d.std(ddof=1) / np.sqrt(len(d))
    assert verdict.method == "rsm"
    assert (f"difference {d.mean():+.3g}, 95 % CI {d.mean() - half:+.3g} to {d.mean() + half:+.3g}, effect size "
            f"d_z {d.mean() / d.std(ddof=1):.2f}") in verdict.statement
