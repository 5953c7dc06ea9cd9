"""Verdicts on a model and an optimum, against the rules by hand (issue 24: an answer that says whether to
trust it)."""
import json

import pytest

from rsm_tune.confirm import ResponseCheck
from rsm_tune.factors import Factor
from rsm_tune.goals import Goal
from rsm_tune.modelfit import FitStatistics, LackOfFit
from rsm_tune.optimum import Optimum, Solution
from rsm_tune.storedanalysis import StoredFit
from rsm_tune.verdicts import at_limits, heldout_verdict, model_trust, optimum_verdict
from tests.campaign_helpers import toy_campaign
from tests.conftest import run_cli


def _resp(adj=0.9, pred=0.85, adeq=12.0, lof_p=None, perfect=False, r2=0.95):
    """A response's stored model with these statistics (the rest of its entry empty)."""
    fit = FitStatistics(1.0, 10.0, 10.0, r2, adj, pred, 5.0, adeq, perfect)
    lof = None if lof_p is None else LackOfFit(2.0, lof_p, 3, 4, 1.0, 0.5)
    return StoredFit("quadratic", "none", [], [], [], [], lof, None, [], "textbook", fit, [], "", "", {}, None,
                     None, [], [])


@pytest.mark.parametrize("resp, trust, words", [
    (_resp(), "use", []),
    (_resp(lof_p=0.2), "use", []),
    (_resp(lof_p=0.01), "use with care", ["lack of fit is significant (p 0.01)"]),
    (_resp(lof_p=0.04999), "use with care", ["lack of fit is significant"]),
    (_resp(adj=0.6, pred=0.45), "use with care", ["predicted R² 0.45 is below 0.5"]),
    (_resp(adj=0.9, pred=0.65), "use with care", ["adjusted R² 0.9 exceeds predicted R² 0.65 by more than 0.2"]),
    (_resp(adj=0.85, pred=0.651), "use", []),  # a gap of 0.199 is within Design-Expert's 0.2
    (_resp(adeq=3.9), "do not use", ["adequate precision 3.9 is below 4"]),
    (_resp(adj=0.0, pred=-0.15), "do not use", ["predicted R² -0.15 is negative"]),
    (_resp(perfect=True), "use with care", ["a perfect fit"]),
])
def test_model_trust_follows_the_rules(resp, trust, words):
    v = model_trust(resp, alpha=0.05)
    assert v["trust"] == trust
    assert len(v["reasons"]) == len(words) and all(w in r for w, r in zip(words, v["reasons"]))


def test_a_failed_confirmation_makes_a_good_model_one_to_use_with_care():
    outside = ResponseCheck(3, 0, 12.0, 10.0, (9.0, 11.0), False, False, 0.1, "outside: worse than predicted")
    v = model_trust(_resp(), 0.05, outside)
    assert v == {"trust": "use with care",
                 "reasons": ["the confirmation runs fell outside the 95 % PI (outside: worse than predicted)"]}
    inside = ResponseCheck(3, 0, 10.5, 10.0, (9.0, 11.0), True, False, 0.1, "within the 95 % PI")
    assert model_trust(_resp(), 0.05, inside).trust == "use"


def test_a_constant_response_and_an_undefined_statistic():
    """R² undefined (None, or NaN in a fit not yet written to JSON) is a constant response; a NaN predicted R²
    or lack-of-fit p is no evidence either way."""
    for r2 in (None, float("nan")):
        assert model_trust(_resp(r2=r2)).reasons[0].startswith("a constant response")
    assert model_trust(_resp(pred=float("nan"), lof_p=float("nan"))).trust == "use"


def _optimum(coded, actual, region=None):
    return Optimum({"y": Goal("y", "maximize"), "z": Goal("z")}, [Solution(1, actual, coded, {}, {"overall": 1.0})],
                   region or {"shape": "cube"})


F = [Factor("a", 10, 50), Factor("b", 6, 30), Factor("c", 0.2, 1.2)]


def test_factors_at_a_limit_of_the_cube_and_of_given_ranges():
    opt = _optimum({"a": 1.0, "b": -0.9999999999, "c": 0.3}, {"a": 50.0, "b": 6.0000000012, "c": 0.85})
    assert at_limits(opt, F) == [{"factor": "a", "value": 50.0, "limit": "high"},
                                 {"factor": "b", "value": 6.0000000012, "limit": "low"}]
    ranged = _optimum({"a": 0.5, "b": 0.0, "c": 0.0}, {"a": 40.0, "b": 18.0, "c": 0.7},
                      {"shape": "cube", "ranges": {"a": [10, 40]}, "fixed": {"c": 0.7}})
    assert at_limits(ranged, F) == [{"factor": "a", "value": 40.0, "limit": "high"}]
    inside = _optimum({"a": 0.2, "b": 0.1, "c": -0.5}, {"a": 34.0, "b": 19.2, "c": 0.45})
    assert at_limits(inside, F) == [] and optimum_verdict(inside, F) == {"at_limits": [], "meaning": None,
                                                                         "next": []}


def test_a_sphere_counts_its_surface_as_the_limit():
    r = 1.5
    on = _optimum({"a": 1.2, "b": -0.9, "c": 0.0}, {"a": 54.0, "b": 7.2, "c": 0.7}, {"shape": "sphere", "radius": r})
    assert (1.2 ** 2 + 0.9 ** 2) ** 0.5 == pytest.approx(r)
    assert [(e["factor"], e["limit"]) for e in at_limits(on, F)] == [("a", "high"), ("b", "low")]
    within = _optimum({"a": 1.0, "b": -0.9, "c": 0.0}, {"a": 50.0, "b": 7.2, "c": 0.7},
                      {"shape": "sphere", "radius": r})
    assert at_limits(within, F) == []


def test_the_optimum_verdict_names_the_next_commands():
    opt = _optimum({"a": 1.0, "b": 0.0, "c": 0.0}, {"a": 50.0, "b": 18.0, "c": 0.7})
    v = optimum_verdict(opt, F, "reports/x")
    assert v["meaning"].startswith("a at its high limit (50): the optimum may lie outside the region searched")
    assert v["next"] == ["rsm-tune recentre reports/x --at optimum --out NEXT.yaml",
                         "rsm-tune steepest reports/x --response y --goal max"]


def test_the_heldout_gain_is_said_significant_or_not():
    def val(p, diff=0.14):
        return {"desirability": {"tests": [{"against": "defaults", "n": 20, "mean_diff": diff, "p_t": p}]}}
    assert heldout_verdict(val(0.0837)) == ("held-out D gain over the defaults +0.14 on 20 flights: not significant "
                                            "at 0.05 (paired t-test p 0.0837)")
    assert "gain over the defaults +0.14 on 20 flights: significant at 0.05" in heldout_verdict(val(0.01))
    assert "loss" in heldout_verdict(val(0.01, -0.1)) and heldout_verdict(None) is None
    sized = val(0.0837)
    sized["desirability"]["tests"][0].update({"ci95": [-0.02, 0.3], "effect_size": 0.4})
    assert heldout_verdict(sized) == ("held-out D gain over the defaults +0.14 (95 % CI -0.02 to +0.3, effect size "
                                      "d_z 0.40) on 20 flights: not significant at 0.05 (paired t-test p 0.0837)")


def test_a_campaign_whose_optimum_lies_on_the_edge_says_so_everywhere(tmp_path, monkeypatch):
    """The toy's response ``other = x + y`` is maximised at the corner (1, 1) of the box; optimum.json, the
    run's summary and the report say so and name the next commands; the exact fit is one to use with care."""
    monkeypatch.setenv("RSM_TUNE_FIGURES", "off")
    path = toy_campaign(tmp_path, responses=[{"name": "other", "goal": "maximize"}])
    done = run_cli("optimize", tmp_path / "out") if run_cli("run", path, "--quiet").returncode == 0 else None
    assert done is not None and done.returncode == 0, done and done.stderr
    assert "x at its high limit (1), y at its high limit (1)" in done.stdout and "rsm-tune recentre" in done.stdout
    out = tmp_path / "out"
    verdict = json.loads((out / "optimum.json").read_text())["verdict"]
    assert {(e["factor"], e["limit"]) for e in verdict["at_limits"]} == {("x", "high"), ("y", "high")}
    md = (out / "report.md").read_text()
    assert "**At the edge of the box:** x at its high limit (1), y at its high limit (1)" in md
    assert "`rsm-tune steepest DIR --response other --goal max`" in md
    analysis = json.loads((out / "analysis.json").read_text())
    assert analysis["responses"]["other"]["verdict"]["trust"] == "use with care"
    assert "**other: use with care** (a perfect fit" in md


def test_verdicts_are_typed_and_their_json_reads_back():
    """Issue 37, typed results: a model's Verdict and the optimum's OptimumVerdict round-trip through their JSON
    and say themselves in a line."""
    from rsm_tune.verdicts import OptimumVerdict, Verdict
    v = model_trust(_resp(lof_p=0.01), 0.05)
    assert isinstance(v, Verdict) and Verdict.from_dict(json.loads(json.dumps(v.to_dict()))) == v
    assert v.summary() == "use with care (lack of fit is significant (p 0.01): the model misses structure the " \
                          "replicates see)"
    assert model_trust(_resp(), 0.05).summary() == "use"
    opt = _optimum({"a": 1.0, "b": 0.0, "c": 0.0}, {"a": 50.0, "b": 18.0, "c": 0.7})
    o = optimum_verdict(opt, F, "D")
    assert isinstance(o, OptimumVerdict) and OptimumVerdict.from_dict(json.loads(json.dumps(o.to_dict()))) == o
    assert list(o.to_dict()) == ["at_limits", "meaning", "next"]
    assert o.summary().endswith("; next: rsm-tune recentre D --at optimum --out NEXT.yaml or rsm-tune steepest D "
                                "--response y --goal max")
    assert OptimumVerdict().summary() == "no factor at a limit of the region searched"
