
import csv
import json
from pathlib import Path

import numpy as np
import pytest

from rsm_tune.campaign import build_runs, load_campaign
from rsm_tune.errors import InputError
from tests.campaign_helpers import toy_campaign


def test_load_resolves_paths_against_the_file(tmp_path):
    sub = tmp_path / "exp"
    sub.mkdir()
    (tmp_path / "shop.yaml").write_text("x: 1\n")
    path = toy_campaign(sub, fixed={"workshop": "../shop.yaml", "method": "apfa", "log_file": "l.txt"},
                        output="../reports/x")
    c = load_campaign(path)
    assert c.fixed["workshop"] == str((tmp_path / "shop.yaml").resolve())
    assert c.fixed["log_file"] == str((sub / "l.txt").resolve())
    assert c.fixed["method"] == "apfa"
    assert c.output_dir() == (sub / "../reports/x").resolve()


def test_hash_follows_the_design_not_the_executor(tmp_path):
    a = load_campaign(toy_campaign(tmp_path, "a.yaml"))
    b = load_campaign(toy_campaign(tmp_path, "b.yaml", executor={"kind": "process", "workers": 2},
                                   analysis={"reduce": "backward"}))
    c = load_campaign(toy_campaign(tmp_path, "c.yaml", design={"type": "ccd", "alpha": "face", "center": 5}))
    assert a.content_hash() == b.content_hash() != c.content_hash()


def test_runs_cover_points_replicates_and_scenarios(tmp_path):
    path = toy_campaign(tmp_path, replicates=2, fixed={"shift": 1.0, "x": 99.0},
                        scenarios=[{"name": "s1", "shift": 2.0}, {"name": "s2"}])
    c = load_campaign(path)
    runs = build_runs(c)
    assert len(runs) == 13 * 2 * 2
    assert runs["run_order"].tolist() == list(range(1, 53))
    counts = runs.groupby(["std_order", "replicate"]).size()
    assert (counts == 2).all() and len(counts) == 26
    first = runs.iloc[0]
    # factors over scenario over fixed
    assert first["params"]["x"] == first["x"] != 99.0
    shifts = {r["scenario"]: r["params"]["shift"] for r in runs.to_dict("records")}
    assert shifts == {"s1": 2.0, "s2": 1.0}
    np.testing.assert_allclose(runs["x"], runs["x_coded"])  # low -1, high 1
    # randomized with the seed: same order twice, not the standard order
    again = build_runs(load_campaign(path))
    assert runs["std_order"].tolist() == again["std_order"].tolist()
    assert runs["std_order"].tolist() != sorted(runs["std_order"].tolist())


def test_too_few_runs_and_aliasing(tmp_path):
    with pytest.raises(InputError, match="needs at least 10"):
        load_campaign(toy_campaign(tmp_path, factors=[{"name": n, "low": 0, "high": 1} for n in "abc"],
                                   design={"type": "factorial", "levels": 2}))
    # 2^4 + centre: 17 distinct points for 15 terms, but every square has the same column
    with pytest.raises(InputError, match=r"aliased terms: b\^2, c\^2, d\^2"):
        load_campaign(toy_campaign(tmp_path, factors=[{"name": n, "low": 0, "high": 1} for n in "abcd"],
                                   design={"type": "factorial", "levels": 2, "center": 3}))


def test_content_hash_does_not_depend_on_the_checkout_place(tmp_path):
    hashes = []
    for where in ("a", "b c/deeper"):
        d = tmp_path / where
        d.mkdir(parents=True)
        (d / "data.txt").write_text("0.5\n")
        hashes.append(load_campaign(toy_campaign(d, fixed={"data_file": "data.txt"})).content_hash())
    assert hashes[0] == hashes[1]
    (tmp_path / "a" / "data.txt").write_text("0.7\n")
    assert load_campaign(tmp_path / "a" / "toy.yaml").content_hash() != hashes[0]


def test_a_changed_referenced_file_is_refused_like_a_changed_campaign(tmp_path):
    from tests.conftest import assert_input_error, run_cli
    (tmp_path / "data.txt").write_text("0.5\n")
    path = toy_campaign(tmp_path, target="toy_targets:from_file", fixed={"data_file": "data.txt"})
    assert run_cli("run", path, "--quiet").returncode == 0
    store = (tmp_path / "out" / "runs.sqlite").read_bytes()
    (tmp_path / "data.txt").write_text("0.9\n")
    # the store kept each named file's digest: the refusal names the one that changed, and both ways out
    assert_input_error(run_cli("run", path, "--quiet"), "data.txt: its content changed since the runs in",
                       "--fresh", "another output: folder")
    assert (tmp_path / "out" / "runs.sqlite").read_bytes() == store


def _whole_campaign(tmp_path, monkeypatch, k, design, model, **over):
    """Run a toy campaign on the hill (x1..x4; a factor beyond those has no effect) to its end; its JSON
    summary, its runs.csv and its analysis of y."""
    from tests.conftest import run_cli
    monkeypatch.setenv("RSM_TUNE_FIGURES", "off")  # the report without its figures: the runs and models matter here
    factors = [{"name": f"x{i}", "low": -1, "high": 1} for i in range(1, k + 1)]
    path = toy_campaign(tmp_path, target="toy_targets:hill", factors=factors, design=design,
                        responses=[{"name": "y", "goal": "maximize"}], analysis={"model": model}, **over)
    done = run_cli("run", path, "--quiet", "--format", "json")
    assert done.returncode == 0, done.stderr
    out = tmp_path / "out"
    analysis = json.loads((out / "analysis.json").read_text())["responses"]["y"]
    return json.loads(done.stdout), list(csv.DictReader(open(out / "runs.csv"))), analysis


def _lstsq_terms(rows, terms):
    """Least squares of y on the named terms of the coded columns of runs.csv (by hand)."""
    X = {t: np.array([float(r[f"{t}_coded"]) for r in rows]) for t in ("x1", "x2", "x3", "x4")
         if f"{t}_coded" in rows[0]}

    def column(term):
        col = np.ones(len(rows))
        for part in term.split(":"):
            name, _, power = part.partition("^")
            col = col * X[name] ** int(power or 1)
        return col
    M = np.column_stack([np.ones(len(rows))] + [column(t) for t in terms[1:]])
    return np.linalg.lstsq(M, np.array([float(r["y"]) for r in rows]), rcond=None)[0]


def test_a_plackett_burman_campaign_runs_through(tmp_path, monkeypatch):
    k, center, replicates, scenarios, confirm = 4, 3, 2, 2, 2
    js, rows, analysis = _whole_campaign(
        tmp_path, monkeypatch, k, {"type": "pb", "center": center}, "linear", replicates=replicates,
        scenarios=[{"name": f"s{i}"} for i in range(scenarios)], confirm={"runs": confirm})
    n_pb = 4 * (k // 4 + 1)  # the smallest multiple of 4 above k: 8 runs for 4 factors
    design_runs = (n_pb + center) * replicates * scenarios
    assert len(rows) == design_runs
    assert js["executed"] == design_runs + confirm * scenarios and js["reused"] == 0
    # two levels, balanced: each factor at +1 in half the corner runs
    corners = [r for r in rows if any(float(r[f"x{i}_coded"]) for i in range(1, k + 1))]
    assert len(corners) == n_pb * replicates * scenarios
    for i in range(1, k + 1):
        assert sorted({float(r[f"x{i}_coded"]) for r in corners}) == [-1.0, 1.0]
        assert sum(float(r[f"x{i}_coded"]) for r in corners) == 0
    terms = ["Intercept", "x1", "x2", "x3", "x4"]
    assert analysis["model"] == "linear" and [t["term"] for t in analysis["terms"]] == terms
    np.testing.assert_allclose([t["coef"] for t in analysis["terms"]], _lstsq_terms(rows, terms), atol=1e-9)
    # by hand: at the corners the squares are constant, so y = 86.25 + 6 x1 + 2 x2 there, 89 at the centre;
    # the intercept is the mean of 8 corners and 3 centre runs, (8 x 86.25 + 3 x 89) / 11 = 87
    np.testing.assert_allclose([t["coef"] for t in analysis["terms"]], [87, 6, 2, 0, 0], atol=1e-9)
    assert "curvature" in analysis  # a two-level design with centre points


def test_a_box_behnken_campaign_runs_through(tmp_path, monkeypatch):
    k, center, confirm = 3, 3, 2
    js, rows, analysis = _whole_campaign(tmp_path, monkeypatch, k, {"type": "bbd", "center": center}, "quadratic",
                                         confirm={"runs": confirm})
    edges = 4 * k * (k - 1) // 2  # each pair of factors at (+-1, +-1), the others at 0: 12 for 3 factors
    assert len(rows) == edges + center
    assert js["executed"] == edges + center + confirm and js["reused"] == 0
    coded = np.array([[float(r[f"x{i}_coded"]) for i in range(1, k + 1)] for r in rows])
    assert sorted((np.abs(coded).sum(axis=1)).tolist()) == [0.0] * center + [2.0] * edges  # no corner, no axial
    terms = ["Intercept", "x1", "x2", "x3", "x1:x2", "x1:x3", "x2:x3", "x1^2", "x2^2", "x3^2"]
    assert analysis["model"] == "quadratic" and [t["term"] for t in analysis["terms"]] == terms
    # the hill is a quadratic, y = 100 - (x1 - 3)^2 - 0.5 (x2 - 2)^2 - 0.25 x3^2: the model is the hill itself
    want = {"Intercept": 100 - 9 - 2, "x1": 6, "x2": 2, "x3": 0, "x1:x2": 0, "x1:x3": 0, "x2:x3": 0,
            "x1^2": -1, "x2^2": -0.5, "x3^2": -0.25}
    np.testing.assert_allclose([t["coef"] for t in analysis["terms"]], [want[t] for t in terms], atol=1e-9)
    np.testing.assert_allclose([t["coef"] for t in analysis["terms"]], _lstsq_terms(rows, terms), atol=1e-9)


def test_analysis_model_suggested_and_design_expert_conventions_in_a_campaign(tmp_path, monkeypatch):
    """``analysis: {model: suggested, conventions: design-expert}``: the fit summary picks the order, analysis.json
    says which was asked for; the default stays quadratic with the textbook conventions."""
    from rsm_tune.responsespec import AnalysisSpec
    assert (AnalysisSpec().model, AnalysisSpec().conventions) == ("quadratic", "textbook")
    from tests.conftest import run_cli
    monkeypatch.setenv("RSM_TUNE_FIGURES", "off")
    path = toy_campaign(tmp_path, target="toy_targets:hill", factors=[{"name": "x1", "low": -1, "high": 1},
                                                                     {"name": "x2", "low": -1, "high": 1}],
                        design={"type": "ccd", "alpha": "rotatable", "center": 3},
                        responses=[{"name": "y", "goal": "maximize"}],
                        analysis={"model": "suggested", "conventions": "design-expert"})
    done = run_cli("run", path, "--quiet")
    assert done.returncode == 0, done.stderr
    analysis = json.loads((tmp_path / "out" / "analysis.json").read_text())["responses"]["y"]
    assert analysis["model_requested"] == "suggested" and analysis["conventions"] == "design-expert"
    suggested = [r["model"] for r in analysis["fit_summary"] if r["suggested"]]
    assert suggested == [analysis["model"]] and analysis["model"] in ("2fi", "quadratic")


@pytest.mark.parametrize("transform", ["none", "logit"])
def test_a_success_rate_under_failure_record_is_bounded_to_0_1(tmp_path, monkeypatch, transform):
    """Issue 34: a success rate was predicted as 1.035 [0.88, 1.19].  A ``success`` response of a campaign whose
    fixed ``failure`` is ``record`` has bounds [0, 1] by default: without a transform its predictions and
    intervals are clipped to them (and said so), with ``transform: logit`` they are the logit's; the optimum's
    predictions and the answer box stay inside [0, 1]."""
    from tests.conftest import run_cli
    monkeypatch.setenv("RSM_TUNE_FIGURES", "off")
    path = toy_campaign(tmp_path, target="toy_targets:rate", fixed={"failure": "record"},
                        design={"type": "ccd", "alpha": "rotatable", "center": 3, "seed": 7},
                        responses=[{"name": "out", "goal": "maximize"},
                                   {"name": "success", "goal": "maximize", "transform": transform}])
    proc = run_cli("run", path, "--quiet")
    assert proc.returncode == 0, proc.stderr
    out = tmp_path / "out"
    fit = json.loads((out / "analysis.json").read_text())["responses"]["success"]
    if transform == "none":
        assert fit["clipped_to"] == [0.0, 1.0] and any("clipped to its bounds [0, 1]" in f for f in fit["flags"])
    else:
        assert fit["transform"] == "logit:0.0:1.0" and "clipped_to" not in fit
    pred = json.loads((out / "optimum.json").read_text())["solutions"][0]["predicted"]["success"]
    assert 0 <= pred["mean"] <= 1 and all(0 <= v <= 1 for v in pred["ci"] + pred["pi"])
    row = next(line for line in (out / "report.md").read_text().splitlines() if line.startswith("| success |"))
    numbers = [float(v) for v in row.replace("[", " ").replace("]", " ").replace(",", " ").replace("|", " ").split()
               if v.replace(".", "", 1).replace("e-", "", 1).isdigit()]
    assert numbers and all(0 <= v <= 1 for v in numbers), row


def test_flight_features_are_stored_with_the_runs_and_leave_the_run_hash_alone(tmp_path):
    """Issue 36, flight features: computed once per scenario (the hook's, the file's over them), kept in the
    store's meta, in the steps' inputs hashes, and never in the campaign's content hash (the runs do not
    depend on them)."""
    from rsm_tune.executors import executor_settings
    from rsm_tune.runtime import Runtime, flight_features
    from rsm_tune.stepcontext import StepContext
    from rsm_tune.store import Store
    from tests.campaign_helpers import toy_campaign
    scen = [{"name": "a", "z": 0.2}, {"name": "b", "z": 0.8, "features": {"z": 0.75}}]
    kw = dict(target="toy_targets:valley", factors=[{"name": "x", "low": -1, "high": 2}],
              design={"type": "factorial", "levels": 3, "seed": 1},
              responses=[{"name": "y"}])
    path = toy_campaign(tmp_path, scenarios=scen, analysis={"scenarios": "features"}, **kw)
    c = load_campaign(path)
    assert c.uses_features and c.flight_features() == {"a": {"z": 0.2}, "b": {"z": 0.75}}
    plain = load_campaign(toy_campaign(tmp_path, "plain.yaml", scenarios=[{"name": "a", "z": 0.2},
                                                                           {"name": "b", "z": 0.8}], **kw))
    assert not plain.uses_features and plain.content_hash() == c.content_hash()
    assert all("features" not in p for p in build_runs(c)["params"])
    out = tmp_path / "store"
    out.mkdir()
    with Store(out, write=True) as store:
        assert flight_features(Runtime(c.frozen), store) == {"a": {"z": 0.2}, "b": {"z": 0.75}}
        assert store.get_meta("features") == {"a": {"z": 0.2}, "b": {"z": 0.75}}
        ctx, ctx0 = (StepContext(x, store, out, executor_settings(x.spec.executor)) for x in (c, plain))
        assert ctx0.features == {} and ctx.features == {"a": {"z": 0.2}, "b": {"z": 0.75}}
        with_features = ctx.inputs("analysis")
        ctx._features = {}
        assert ctx.inputs("analysis") != with_features
    bad = toy_campaign(tmp_path, "bad.yaml", scenarios=[{"name": "a", "z": 0.2, "features": {"z": "high"}}], **kw)
    with pytest.raises(InputError, match=r"scenarios\[0\]: features\.z: a feature must be a finite number"):
        load_campaign(bad)


def test_a_committed_campaign_without_features_keeps_its_content_hash():
    """Issue 36: a campaign without features hashes as before (its committed store opens for it unchanged)."""
    import sqlite3
    root = Path(__file__).resolve().parents[1]
    for name, folder in (("apfa_ccd_robust.yaml", "apfa-ccd-robust"), ("apfa_ccd.yaml", "apfa-ccd")):
        c = load_campaign(root / "experiments" / name, check_target=False)
        con = sqlite3.connect(f"file:{root / 'reports' / folder / 'runs.sqlite'}?mode=ro&immutable=1", uri=True)
        stored = json.loads(con.execute("SELECT value FROM meta WHERE key = 'campaign_hash'").fetchone()[0])
        con.close()
        assert not c.uses_features and c.content_hash() == stored
