"""The analysis options as one typed object: checked where made, merged as documented, honoured by every
command that fits (analyze, predict, optimize, steepest) on a folder as on a CSV."""
import json

import numpy as np
import pandas as pd
import pytest

from rsm_tune.analysisoptions import AnalysisChanges, AnalysisOptions
from rsm_tune.errors import InputError
from tests.campaign_helpers import toy_campaign
from tests.conftest import assert_input_error, run_cli


@pytest.mark.parametrize("field, value", [
    ("model", "quartic"), ("reduce", "sideways"), ("conventions", "minitab"), ("scenarios", "some"),
    ("alpha", 0.0), ("alpha", 1.0), ("alpha", float("nan")), ("alpha", True), ("alpha_in", -0.1),
    ("alpha_out", 2), ("hierarchy", "yes"),
])
def test_a_bad_option_is_refused_with_its_name(field, value):
    for kind in (AnalysisOptions, AnalysisChanges):
        with pytest.raises(InputError, match=f"^{field}: "):
            kind(**{field: value})


def test_a_bad_transform_names_the_response():
    with pytest.raises(InputError, match="^transforms: y: unknown transform 'cube'"):
        AnalysisOptions(transforms={"y": "cube"})
    with pytest.raises(InputError, match="^transforms: y: power needs a number"):
        AnalysisChanges(transforms={"y": "power:x"})


def test_defaults_and_the_significance_levels_of_a_reduction():
    o = AnalysisOptions()
    assert (o.model, o.reduce, o.alpha, o.hierarchy, o.conventions, o.scenarios) == (
        "quadratic", "none", 0.05, True, "textbook", "mean")
    assert (o.enter, o.leave) == (0.05, 0.05)
    assert (AnalysisOptions(alpha=0.1, alpha_out=0.2).enter, AnalysisOptions(alpha=0.1, alpha_out=0.2).leave) == (
        0.1, 0.2)
    assert o.transform("y") == "none"
    with pytest.raises(InputError, match="^model: must be given"):
        AnalysisOptions(model=None)


def test_changes_replace_the_given_fields_and_merge_transforms_by_response():
    base = AnalysisOptions(reduce="backward", alpha=0.1, transforms={"t": "log", "q": "sqrt"})
    changes = AnalysisChanges(alpha_out=0.01, hierarchy=False, transforms={"q": "none", "r": "inverse"})
    assert changes.given() == {"alpha_out": 0.01, "hierarchy": False, "transforms": {"q": "none", "r": "inverse"}}
    new = base.updated(changes)
    assert (new.reduce, new.alpha, new.alpha_out, new.hierarchy) == ("backward", 0.1, 0.01, False)
    assert dict(new.transforms) == {"t": "log", "r": "inverse"}  # q back to none: not named
    assert base.updated(AnalysisChanges()) == base and not AnalysisChanges()
    assert base.updated(model="linear").model == "linear"
    assert dict(base.of_responses(["q"]).transforms) == {"q": "sqrt"}
    assert new.to_dict()["transforms"] == {"r": "inverse", "t": "log"}


def test_what_changes_enter_a_hash_are_the_values_they_move():
    base = AnalysisOptions(transforms={"t": "log"})
    assert AnalysisChanges(model="quadratic", alpha=0.1).against(base) == {"alpha": 0.1}
    assert AnalysisChanges(transforms={"t": "log", "q": "none"}, scenarios="mean").against(base) == {}
    assert AnalysisChanges(transforms={"t": "none"}).against(base) == {"transforms": {}}


def test_options_are_frozen_hashable_and_equal_by_value():
    a = AnalysisOptions(transforms={"b": "log", "a": "sqrt"})
    b = AnalysisOptions(transforms=(("a", "sqrt"), ("b", "log")))
    assert a == b and hash(a) == hash(b)
    with pytest.raises(AttributeError):
        a.alpha = 0.1


def test_the_campaign_file_makes_the_options(tmp_path):
    from rsm_tune.campaign import load_campaign
    path = toy_campaign(tmp_path, analysis={"reduce": "stepwise", "alpha": 0.1, "alpha_in": 0.15,
                                            "hierarchy": False, "conventions": "design-expert",
                                            "average_scenarios": False},
                        responses=[{"name": "out", "goal": "maximize", "transform": "log"},
                                   {"name": "other", "goal": "none"}])
    o = load_campaign(path).analysis_options
    assert o == AnalysisOptions(model="quadratic", reduce="stepwise", alpha=0.1, alpha_in=0.15, hierarchy=False,
                                conventions="design-expert", transforms={"out": "log"}, scenarios="all")


def test_fit_takes_the_options_object_or_its_fields_as_keywords():
    from rsm_tune.model import fit
    rng = np.random.default_rng(3)
    x = np.tile([-1.0, 0.0, 1.0], 6)
    z = np.repeat([-1.0, 1.0], 9)
    d = pd.DataFrame({"x": x, "z": z, "y": np.exp(1 + 0.5 * x + 0.02 * z + rng.normal(0, 0.05, 18))})
    by_object = fit(d, ["x", "z"], "y", AnalysisOptions(model="2fi", reduce="backward", alpha_out=0.01,
                                                        hierarchy=False, transforms={"y": "log"}))
    by_keywords = fit(d, ["x", "z"], "y", model="2fi", reduce="backward", alpha_out=0.01, hierarchy=False,
                      transform="log")
    assert by_object.terms == by_keywords.terms
    # log y on [1, x] by least squares: what a backward reduction at alpha_out 0.01 leaves
    X = np.column_stack([np.ones(18), x])
    beta = np.linalg.lstsq(X, np.log(d.y.to_numpy()), rcond=None)[0]
    assert by_object.terms == ("Intercept", "x")
    np.testing.assert_allclose(by_object.coefficients.coef, beta, rtol=1e-10)
    with pytest.raises(TypeError):
        fit(d, ["x", "z"], "y", reduction="backward")


@pytest.fixture(scope="module")
def ramp(tmp_path_factory):
    """A campaign on ``ramp_seeded``: out = 10 + x + 1e-4 y + noise 1e-3, rotatable CCD, 5 centre points."""
    tmp = tmp_path_factory.mktemp("ramp")
    path = toy_campaign(tmp, target="toy_targets:ramp_seeded", responses=[{"name": "out", "goal": "maximize"}])
    assert run_cli("run", path, "--quiet").returncode == 0
    runs = pd.read_csv(tmp / "out" / "runs.csv")
    return tmp / "out", runs[runs.kind == "design"] if "kind" in runs else runs


def _lstsq_at(runs: pd.DataFrame, columns, at: dict) -> float:
    """The least-squares prediction at ``at`` of ``out`` on ``columns`` (functions of the coded x, y)."""
    x, y = runs.x.to_numpy(), runs.y.to_numpy()
    X = np.column_stack([np.ones(len(x))] + [f(x, y) for f in columns])
    beta = np.linalg.lstsq(X, runs.out.to_numpy(), rcond=None)[0]
    return float(np.concatenate([[1.0], [f(np.array([at["x"]]), np.array([at["y"]]))[0] for f in columns]]) @ beta)


QUADRATIC = [lambda x, y: x, lambda x, y: y, lambda x, y: x * y, lambda x, y: x ** 2, lambda x, y: y ** 2]


def test_predict_and_optimize_on_a_folder_honour_alpha_out(ramp):
    """Before the options travelled as one object, predict and optimize on a folder dropped --alpha-out."""
    folder, runs = ramp
    at = {"x": 0.3, "y": -0.7}
    for alpha_out, columns in (("1e-9", QUADRATIC[:1]), ("0.999999", QUADRATIC)):
        opts = ["--reduce", "backward", "--alpha-out", alpha_out, "--format", "json"]
        p = json.loads(run_cli("predict", folder, "--at", "x=0.3,y=-0.7", *opts).stdout)
        assert p["responses"]["out"]["mean"] == pytest.approx(_lstsq_at(runs, columns, at), abs=1e-9)
        if alpha_out != "1e-9":
            continue
        best = json.loads(run_cli("optimize", folder, "--force", *opts).stdout)["solutions"][0]
        point = {k: best["factors_actual"][k] for k in ("x", "y")}
        assert best["predicted"]["out"]["mean"] == pytest.approx(_lstsq_at(runs, columns, point), abs=1e-9)


def test_an_option_that_changes_nothing_leaves_the_outputs_up_to_date(ramp):
    from rsm_tune.folders import folder_context
    folder, _ = ramp

    def optimum_hash(changes):
        ctx = folder_context(folder, analysis=changes)
        with ctx.store:
            return ctx.inputs("optimum")

    own = optimum_hash(None)
    assert optimum_hash(AnalysisChanges(model="quadratic", reduce="none", scenarios="mean")) == own
    assert optimum_hash(AnalysisChanges(alpha=0.1)) != own


def test_analyze_and_steepest_on_a_folder_take_the_same_options(ramp):
    folder, runs = ramp
    opts = ["--reduce", "backward", "--alpha-out", "1e-9"]
    a = json.loads(run_cli("analyze", folder, *opts, "--format", "json").stdout)["responses"]["out"]
    assert [t["term"] for t in a["terms"]] == ["Intercept", "x"]
    path = json.loads(run_cli("steepest", folder, "--response", "out", "--goal", "max", "--model", "linear",
                              *opts, "--format", "json").stdout)
    assert path["direction_coded"] == {"x": 1.0, "y": 0.0}  # y left the model: the path runs along x
    assert [s["coded"]["y"] for s in path["path"]] == [0.0] * len(path["path"])


def test_folder_refuses_the_options_its_campaign_decides(ramp):
    folder, _ = ramp
    for option in (["--factor", "x:-1:1"], ["--block", "b"]):
        proc = run_cli("analyze", folder, *option)
        assert_input_error(proc, f"{option[0]}: ", "campaign folder", "is for a CSV file")
    assert_input_error(run_cli("predict", folder, "--at", "x=0,y=0", "--alpha-in", "1.5"),
                       "--alpha-in: must lie strictly between 0 and 1")


def test_a_csv_refuses_scenarios(tmp_path):
    p = tmp_path / "d.csv"
    pd.DataFrame({"x": [-1, 1, -1, 1, 0], "y": [-1, -1, 1, 1, 0], "out": [1, 2, 3, 4, 2.4]}).to_csv(p, index=False)
    assert_input_error(run_cli("analyze", p, "--factor", "x", "--factor", "y", "--response", "out", "--model",
                               "linear", "--scenarios", "all"), "--scenarios: ", "d.csv", "campaign folder")


def test_average_scenarios_false_fits_every_flight(tmp_path):
    """The analysis section's average_scenarios: false (once accepted and ignored) keeps each flight a row."""
    flights = [{"name": "a", "shift": 0.0}, {"name": "b", "shift": 1.0}]
    path = toy_campaign(tmp_path, target="toy_targets:quad_defaults", scenarios=flights,
                        analysis={"average_scenarios": False})
    assert run_cli("run", path, "--quiet").returncode == 0
    anova = json.loads((tmp_path / "out" / "analysis.json").read_text())["responses"]["out"]["anova"]
    total = next(r for r in anova if r["source"] == "Cor Total")
    assert total["df"] == 13 * 2 - 1  # 13 design runs on 2 flights, each a row
    again = json.loads(run_cli("analyze", tmp_path / "out", "--scenarios", "mean", "--format", "json").stdout)
    assert next(r for r in again["responses"]["out"]["anova"] if r["source"] == "Cor Total")["df"] == 12
