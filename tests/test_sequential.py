"""Sequential RSM on campaign folders: steepest --run, augment and recentre, through the real console script."""
import csv
import json
import shutil
import sqlite3

import numpy as np
import pytest
import yaml

from tests.campaign_helpers import toy_campaign
from tests.conftest import assert_input_error, run_cli
from tests.test_targets import assert_seeded


def _screen(tmp_path, **over):
    log = tmp_path / "calls.log"
    spec = dict(target="toy_targets:hill_logged",
                factors=[{"name": "x1", "low": -1, "high": 1, "min": -4, "max": 4},
                         {"name": "x2", "low": -1, "high": 1}],
                design={"type": "factorial", "levels": 2, "center": 3, "seed": 3},
                responses=[{"name": "y", "goal": "maximize"}], analysis={"model": "linear"})
    spec.update(over)
    return toy_campaign(tmp_path, "screen.yaml", **spec), log


def _calls(log) -> int:
    return len(log.read_text().splitlines()) if log.exists() else 0


@pytest.fixture(scope="module")
def _screened(tmp_path_factory):
    """The default screen, run once: a 2^2 factorial with 3 centre points on the hill (7 runs)."""
    base = tmp_path_factory.mktemp("screen")
    path, _ = _screen(base)
    done = run_cli("run", path, "--quiet")
    assert done.returncode == 0, done.stderr
    return base


@pytest.fixture
def screened(_screened, tmp_path):
    """A copy of the run screen: (campaign file, call log, output folder)."""
    work = tmp_path / "w"
    shutil.copytree(_screened, work)
    return work / "screen.yaml", work / "calls.log", work / "out"


def test_augment_after_confirmation_runs_takes_new_run_ids(tmp_path):
    path, log = _screen(tmp_path, confirm={"runs": 2})
    assert run_cli("run", path, "--quiet").returncode == 0
    before = {r["run_id"]: r for r in csv.DictReader(open(tmp_path / "out" / "runs.csv"))}
    assert len(before) == 7 and _calls(log) == 9  # 7 design runs and 2 confirmation runs (ids 8 and 9)
    done = run_cli("augment", tmp_path / "out", "--quiet")
    assert done.returncode == 0, done.stderr
    after = {r["run_id"]: r for r in csv.DictReader(open(tmp_path / "out" / "runs.csv"))}
    assert all(after[k]["y"] == before[k]["y"] and after[k]["block"] == "1" for k in before)
    second = [int(k) for k, r in after.items() if r["block"] == "2"]
    assert len(second) == 6 and min(second) == 10  # after the confirmation runs, none of them overwritten
    confirmed = json.loads((tmp_path / "out" / "confirmation.json").read_text())
    assert confirmed["runs"] == 2 and _calls(log) == 9 + 6 + 2  # block 2, and the new optimum's confirmation


def test_augment_runs_only_the_new_block(screened):
    path, log, out = screened
    assert _calls(log) == 7  # 2^2 + 3 centre runs
    analysis = json.loads((out / "analysis.json").read_text())["responses"]["y"]
    assert "curvature" in analysis and [r["source"] for r in analysis["anova"]].count("Curvature") == 1
    done = run_cli("augment", out, "--alpha", "orthogonal", "--center", "2", "--quiet")
    assert done.returncode == 0, done.stderr
    assert _calls(log) == 7 + 6  # 4 axial + 2 centre runs, nothing stored ran again
    assert "6 run(s) executed now, 7 reused" in done.stdout
    rows = list(csv.DictReader(open(out / "runs.csv")))
    assert [r["block"] for r in sorted(rows, key=lambda r: int(r["run_id"]))] == ["1"] * 7 + ["2"] * 6
    # orthogonal blocking by hand: sqrt(n_F (2k + n_a0) / (2 (n_F + n_f0))) = sqrt(4 * 6 / (2 * 7))
    alpha = np.sqrt(4 * 6 / 14)
    axial = [float(r["x1_coded"]) for r in rows if r["block"] == "2" and float(r["x1_coded"]) != 0]
    assert sorted(axial) == pytest.approx([-alpha, alpha])
    analysis = json.loads((out / "analysis.json").read_text())["responses"]["y"]
    sources = [r["source"] for r in analysis["anova"]]
    assert analysis["model"] == "quadratic" and sources[:2] == ["Block", "Model"] and "x1^2" in sources
    assert "curvature" not in analysis
    con = sqlite3.connect(out / "runs.sqlite")
    spec = json.loads(con.execute("SELECT value FROM meta WHERE key = 'campaign'").fetchone()[0])["spec"]
    con.close()
    assert spec["design"]["augment"] == {"to": "ccd", "alpha": "orthogonal", "center": 2}
    assert yaml.safe_load((out / "campaign.yaml").read_text())["design"]["augment"]["center"] == 2
    again = run_cli("run", path, "--quiet")  # the campaign file, without the augmentation: nothing to run
    assert again.returncode == 0 and "0 run(s) executed now, 13 reused" in again.stdout and _calls(log) == 13
    assert_input_error(run_cli("augment", out), "already augmented")


def test_augment_refusals(tmp_path):
    toy_campaign(tmp_path)
    assert run_cli("run", tmp_path / "toy.yaml", "--quiet").returncode == 0
    assert_input_error(run_cli("augment", tmp_path / "out"), "a ccd design is not a two-level factorial")
    assert_input_error(run_cli("augment", tmp_path / "nowhere"), "not a campaign output folder")
    (tmp_path / "half").mkdir()
    half, _ = _screen(tmp_path / "half", factors=[{"name": f"x{i}", "low": -1, "high": 1} for i in range(1, 5)],
                      design={"type": "fracfact", "generators": "a b c abc", "center": 2})
    assert run_cli("run", half, "--quiet").returncode == 0
    assert_input_error(run_cli("augment", tmp_path / "half" / "out"), "cannot augment", "aliased terms",
                       "full factorial")


def test_augment_no_run_stores_block_two_for_the_next_run(screened):
    path, log, out = screened
    done = run_cli("augment", out, "--alpha", "face", "--no-run")
    assert done.returncode == 0 and _calls(log) == 7 and "pending 6" in done.stdout
    again = run_cli("run", path, "--quiet")
    assert again.returncode == 0 and "6 run(s) executed now" in again.stdout and _calls(log) == 13


def test_steepest_run_is_resumable_and_stops(screened):
    path, log, out = screened
    plan = run_cli("steepest", out, "--response", "y", "--goal", "max", "--format", "json")
    assert plan.returncode == 0 and _calls(log) == 7
    js = json.loads(plan.stdout)
    assert js["method"] == "first-order" and "best_step" not in js and len(js["path"]) == 5  # x1 max 4
    # hill: y = 100 - (x1 - 3)^2 - 0.5 (x2 - 2)^2 on the corners gives b1 = 6, b2 = 2 (by hand)
    assert js["direction_coded"]["x1"] == pytest.approx(6 / np.hypot(6, 2))
    ran = run_cli("steepest", out, "--response", "y", "--goal", "max", "--run", "--quiet",
                  "--format", "json")
    assert ran.returncode == 0, ran.stderr
    js = json.loads(ran.stdout)
    observed = [s.get("observed") for s in js["path"]]
    # steps (x1, x2) = (s, s/3): y = 100 - (s - 3)^2 - 0.5 (s/3 - 2)^2, best at s = 3, and s = 4 is worse
    want = [100 - (s - 3) ** 2 - 0.5 * (s / 3 - 2) ** 2 for s in range(5)]
    assert observed[:4] == pytest.approx(want[:4]) and js["best_step"] == 3
    n = _calls(log)
    assert n == 7 + 5 and json.loads((out / "steepest.json").read_text())["best_step"] == 3
    report = (out / "report.md").read_text()
    assert "## 6. Path of steepest ascent of y" in report and f"| **{want[3]:.6g}** |" in report
    assert 'id="steepest"' in (out / "report.html").read_text()
    again = run_cli("steepest", out, "--response", "y", "--goal", "max", "--run", "--quiet")
    assert again.returncode == 0 and _calls(log) == n and "best step: 3" in again.stdout


def test_steepest_stops_after_two_steps_without_improvement(tmp_path):
    path, log = _screen(tmp_path, factors=[{"name": "x1", "low": -1, "high": 1},
                                           {"name": "x2", "low": -1, "high": 1}])
    assert run_cli("run", path, "--quiet").returncode == 0
    ran = run_cli("steepest", tmp_path / "out", "--response", "y", "--goal", "max", "--run", "--quiet",
                  "--steps", "10", "--format", "json")
    js = json.loads(ran.stdout)
    run_steps = [s["step"] for s in js["path"] if "observed" in s]
    assert run_steps == [0, 1, 2, 3, 4, 5] and js["best_step"] == 3 and "steps 4 and 5" in js["stopped"]
    assert len(js["path"]) == 11 and _calls(log) == 7 + 6


def _plane(tmp_path, constraint: str):
    """A 6-run D-optimal linear design on out = x + y (toy_targets:counted, which logs every x, y it runs)
    over [-1, 1]^2 cut by ``constraint``, run; its output folder and the log."""
    log = tmp_path / "calls.log"
    path = toy_campaign(tmp_path, target="toy_targets:counted", fixed={"sleep": 0, "log": str(log)},
                        design={"type": "optimal", "model": "linear", "runs": 6, "constraints": [constraint],
                                "seed": 1}, analysis={"model": "linear"})
    done = run_cli("run", path, "--quiet")
    assert done.returncode == 0, done.stderr
    return tmp_path / "out", log


def test_steepest_on_a_folder_ends_at_its_campaign_s_constraint_and_runs_no_step_past_it(tmp_path):
    """out = x + y, coded = actual: by the largest effect a step of 0.25 goes to (0.25 s, 0.25 s), where
    x + y = 0.5 s; x + y <= 1.5 keeps steps 0 to 3 and breaks at step 4, which is never run."""
    out, log = _plane(tmp_path, "x + y <= 1.5")
    design_calls = len(log.read_text().splitlines())
    args = ("steepest", out, "--response", "out", "--goal", "max", "--step-size", "0.25", "--steps", "8")
    plan = json.loads(run_cli(*args, "--format", "json").stdout)
    assert [s["step"] for s in plan["path"]] == [0, 1, 2, 3]
    assert [s["actual"]["x"] + s["actual"]["y"] for s in plan["path"]] == pytest.approx([0, 0.5, 1.0, 1.5])
    why = "at step 4 it would break the constraint x + y <= 1.5"
    assert plan["ended"] == why and f"the path ends at step 3: {why}" in plan["warnings"]
    ran = run_cli(*args, "--run", "--quiet", "--format", "json")
    assert ran.returncode == 0, ran.stderr
    js = json.loads(ran.stdout)
    assert js["best_step"] == 3 and js["stopped"] == f"the path ran to its last step ({why})"
    calls = [tuple(map(float, line.split(","))) for line in log.read_text().splitlines()]
    assert len(calls) == design_calls + 4 and all(x + y <= 1.5 + 1e-9 for x, y in calls)
    assert [x + y for x, y in calls[design_calls:]] == pytest.approx([0, 0.5, 1.0, 1.5])


def test_recentre_writes_a_campaign_around_the_best_step(screened):
    path, _, out = screened
    here = path.parent
    assert_input_error(run_cli("recentre", out, "--at", "best-path", "--out", here / "n.yaml"),
                       "--at best-path", "no path")
    assert run_cli("steepest", out, "--response", "y", "--goal", "max", "--run",
                   "--quiet").returncode == 0
    new = here / "next_round.yaml"
    done = run_cli("recentre", out, "--at", "best-path", "--shrink", "1.5", "--design", "ccd", "--out", new)
    assert done.returncode == 0, done.stderr
    spec = yaml.safe_load(new.read_text())
    # best step 3: x1 = 3, x2 = 1; half-ranges 1 x 1.5; x1 clipped to its max 4
    assert spec["factors"][0] == {"name": "x1", "low": 1.5, "high": 4.0, "min": -4, "max": 4}
    assert (spec["factors"][1]["low"], spec["factors"][1]["high"]) == (-0.5, 2.5)
    assert spec["name"] == "next-round" and spec["design"]["type"] == "ccd"
    assert spec["analysis"]["model"] == "quadratic" and spec["provenance"]["from"] == "out"
    assert spec["provenance"]["point"] == {"x1": 3.0, "x2": 1.0} and spec["output"] == "next-round"
    assert new.read_text().startswith("# Recentred by rsm-tune recentre from out at best-path")
    shown = run_cli("design", new)  # it loads as it is written: 4 corners, 4 axial points, the 3 centre runs
    assert shown.returncode == 0 and "next-round: ccd design, 11 runs" in shown.stdout
    at = run_cli("recentre", out, "--at", "x1=0.5", "--out", here / "p.yaml")
    assert at.returncode == 0
    assert yaml.safe_load((here / "p.yaml").read_text())["factors"][0]["low"] == -0.5
    assert_input_error(run_cli("recentre", out, "--at", "x9=1", "--out", here / "q.yaml"), "--at", "x9")


def test_design_prints_the_alias_structure(tmp_path):
    path, _ = _screen(tmp_path, factors=[{"name": f"x{i}", "low": -1, "high": 1} for i in range(1, 5)],
                      design={"type": "fracfact", "generators": "a b c abc", "center": 4})
    table = run_cli("design", path)
    assert table.returncode == 0 and "12 runs" in table.stdout
    assert "I = ABCD" in table.stdout and "AB = CD" in table.stdout and "D = ABC" in table.stdout
    js = json.loads(run_cli("design", path, "--format", "json").stdout)
    assert js["aliases"]["defining_relation"] == ["ABCD"] and js["aliases"]["resolution"] == 4


def test_bad_sequential_input(screened, tmp_path):
    path, _, out = screened
    assert_input_error(run_cli("augment", out, "--alpha", "5"),  # x1 = -5 and 5 lie beyond its min -4, max 4
                       "cannot augment with alpha 5.0: an axial point puts x1 at -5, below its min -4")
    assert_input_error(run_cli("steepest", out, "--goal", "max"), "--response")
    assert_input_error(run_cli("steepest", out, "--response", "z", "--goal", "max"),
                       "no response 'z'")
    assert_input_error(run_cli("steepest", out, "--response", "y", "--goal", "up"), "--goal")
    (tmp_path / "d.csv").write_text("a,y\n-1,1\n1,2\n0,1.4\n")
    assert_input_error(run_cli("steepest", tmp_path / "d.csv", "--factor", "a", "--response", "y", "--goal",
                               "max", "--run"), "--run")
    csv_path = run_cli("steepest", tmp_path / "d.csv", "--factor", "a:0:10", "--response", "y", "--model",
                       "linear", "--goal", "max", "--steps", "2")
    assert csv_path.returncode == 0 and "first-order path" in csv_path.stdout
    bad = toy_campaign(tmp_path, "bad.yaml", design={"type": "fracfact", "center": 2})
    assert_input_error(run_cli("design", bad), "bad.yaml", "generators")
    squares = toy_campaign(tmp_path, "sq.yaml", design={"type": "factorial", "levels": 2, "center": 2})
    assert_input_error(run_cli("design", squares), "sq.yaml", "the quadratic model", "analysis.model linear or 2fi")


def test_recentre_at_the_optimum_centres_on_the_best_solution(screened):
    """`recentre --at optimum` takes optimum.json's first (best) solution.  The linear model of the hill has slopes
    6 and 2 at the centre (dy/dx1 = -2 (x1 - 3), dy/dx2 = -(x2 - 2)), so y is maximised at the corner (1, 1)."""
    path, _, out = screened
    new = path.parent / "around_optimum.yaml"
    done = run_cli("recentre", out, "--at", "optimum", "--shrink", "0.5", "--out", new)
    assert done.returncode == 0, done.stderr
    spec = yaml.safe_load(new.read_text())
    assert spec["provenance"]["point"] == pytest.approx({"x1": 1.0, "x2": 1.0}, abs=1e-6)
    lows_highs = [(f["low"], f["high"]) for f in spec["factors"]]
    assert lows_highs == [pytest.approx((0.5, 1.5), abs=1e-6)] * 2
    (out / "optimum.json").write_text('{"goals": {}, "solutions": []}')
    assert_input_error(run_cli("recentre", out, "--at", "optimum", "--out", path.parent / "x.yaml"),
                       "optimum.json", "damaged", "no solution")


def test_a_random_target_gets_a_stable_seed_in_every_path_run(tmp_path):
    """issue 24: `steepest --run` on a target that declares ``seeded`` (KeyError without a seed) runs every
    step, each run with run_seed(design seed, ("path", step, scenario)); running it again reuses them."""
    path, _ = _screen(tmp_path, target="toy_targets:quad_seeded", responses=[{"name": "out", "goal": "maximize"}],
                      factors=[{"name": "x", "low": -1, "high": 1}, {"name": "y", "low": -1, "high": 1}])
    assert run_cli("run", path, "--quiet").returncode == 0
    args = ("steepest", tmp_path / "out", "--response", "out", "--goal", "max", "--run", "--quiet", "--steps", "3",
            "--format", "json")
    ran = run_cli(*args)
    assert ran.returncode == 0, ran.stderr
    assert all("observed" in s for s in json.loads(ran.stdout)["path"][:3])

    def identity(r):  # the screen's design seed is 3; a step's std_order is its number
        return (3, ["path", r["std_order"], ""]) if r["kind"] == "path" else None

    runs = assert_seeded(tmp_path / "out", identity)
    assert len([r for r in runs if r["kind"] == "path"]) >= 3
    again = run_cli(*args)
    assert again.returncode == 0 and assert_seeded(tmp_path / "out", identity) == runs


def _rows(Z):
    """The quadratic model's columns in two factors, written out here."""
    a, b = Z[..., 0], Z[..., 1]
    return np.stack([np.ones_like(a), a, b, a * b, a ** 2, b ** 2], axis=-1)


def _log_det(Z) -> float:
    X = _rows(np.asarray(Z, dtype=float))
    return float(np.linalg.slogdet(X.T @ X)[1])


def _log_dets(prior: np.ndarray, grid: np.ndarray, n: int) -> np.ndarray:
    """log det(X'X) of the quadratic model for the runs ``prior`` with every multiset of ``n`` rows of ``grid``
    added (the brute force)."""
    import itertools
    sets = np.array(list(itertools.combinations_with_replacement(range(len(grid)), n)))
    X0, new = _rows(prior), _rows(grid[sets])
    sign, logdet = np.linalg.slogdet(X0.T @ X0 + np.einsum("sni,snj->sij", new, new))
    return np.where(sign > 0, logdet, -np.inf)


def test_optimal_augmentation_maximises_det_against_brute_force():
    """Three runs added to four, over x + y <= 15 (coded zx + zy <= 1) with y discrete (0, 2.5, ..., 10): the
    exchange's choice reaches the largest det(X'X) of old + new among all 2,024 multisets of the 22 grid points
    (found here by enumeration); the same seed gives the same runs, another seed the same det."""
    from rsm_tune.factors import Factor
    from rsm_tune.optimal import augment_points
    from rsm_tune.region import Region, parse_constraint

    factors = [Factor("x", 0, 10), Factor("y", 0, 10, values=(0.0, 2.5, 5.0, 7.5, 10.0))]
    region = Region.box(2, [parse_constraint("x + y <= 15", ["x", "y"])], factors)
    prior = np.array([[-1.0, -1.0], [1.0, -1.0], [-1.0, 1.0], [0.0, 0.0]])
    levels = np.linspace(-1, 1, 5)
    grid = np.array([(a, b) for a in levels for b in levels if a + b <= 1 + 1e-12])
    assert len(grid) == 22
    best = _log_dets(prior, grid, 3).max()
    got = augment_points(region, ["x", "y"], "quadratic", 3, prior, candidates=grid, seed=5)
    assert _log_det(np.vstack([prior, got])) == pytest.approx(best, abs=1e-9)
    assert np.array_equal(got, augment_points(region, ["x", "y"], "quadratic", 3, prior, candidates=grid, seed=5))
    other = augment_points(region, ["x", "y"], "quadratic", 3, prior, candidates=grid, seed=11)
    assert _log_det(np.vstack([prior, other])) == pytest.approx(best, abs=1e-9)
    # over the region's own candidates (the grid, its vertices and centroids): at least as good, and inside
    own = augment_points(region, ["x", "y"], "quadratic", 3, prior, [None, factors[1].allowed_coded], seed=5)
    assert _log_det(np.vstack([prior, own])) >= best - 1e-9
    assert np.all(own.sum(axis=1) <= 1 + 1e-9) and np.all(np.isin(own[:, 1], [-1, -0.5, 0, 0.5, 1]))


def test_a_campaign_s_optimal_block_keeps_its_constraints_and_discrete_values(tmp_path):
    from rsm_tune.campaign import parse_campaign

    spec = {"name": "c", "target": "toy_targets:quad",
            "factors": [{"name": "x", "low": 0, "high": 10}, {"name": "y", "low": 0, "high": 10, "step": 2.5}],
            "design": {"type": "optimal", "runs": 8, "constraints": ["x + y <= 15"], "seed": 2,
                       "augment": {"to": "optimal", "runs": 3, "model": "cubic"}},
            "responses": [{"name": "out"}]}
    c = parse_campaign(spec, tmp_path / "c.yaml", check_target=False)
    d = c.design()
    second = d[d.block == 2]
    assert len(second) == 3 and set(second.point_type) == {"optimal"} and c.analysis_model == "cubic"
    assert list(second.std_order) == [9, 10, 11]
    assert np.all(second.x + second.y <= 15 + 1e-9) and set(second.y) <= {0, 2.5, 5, 7.5, 10}


def test_augment_optimal_adds_a_d_optimal_block_to_the_runs_made(screened, tmp_path):
    """The screen (2^2 and 3 centre runs) gains 4 runs for the quadratic model: det(X'X) of the 7 runs and the
    4 is the largest over every multiset of 4 points of the 5 x 5 grid (20,475, enumerated here)."""
    from rsm_tune.campaignfolder import load_stored_campaign

    path, log, out = screened
    twin = tmp_path / "twin" / "out"
    shutil.copytree(out.parent, twin.parent)
    done = run_cli("augment", out, "--optimal", "4", "--no-run")
    assert done.returncode == 0, done.stderr
    assert "pending 4" in done.stdout and _calls(log) == 7
    d = load_stored_campaign(out).design()
    assert list(d.block) == [1] * 7 + [2] * 4
    Z = d[["x1_coded", "x2_coded"]].to_numpy()
    levels = np.linspace(-1, 1, 5)
    grid = np.array([(a, b) for a in levels for b in levels])
    assert _log_det(Z) == pytest.approx(_log_dets(Z[:7], grid, 4).max(), abs=1e-9)
    assert run_cli("augment", twin, "--optimal", "4", "--no-run").returncode == 0
    assert np.array_equal(load_stored_campaign(twin).design()[["x1_coded", "x2_coded"]].to_numpy(), Z)


def test_bad_optimal_augmentation_exits_2_in_one_line(screened):
    out = screened[2]
    assert_input_error(run_cli("augment", out, "--optimal", "0"), "argument --optimal: must be from 1")
    assert_input_error(run_cli("augment", out, "--optimal", "two"), "argument --optimal: expected a whole number")
    assert_input_error(run_cli("augment", out, "--optimal", "2", "--model", "cubic"),
                       "--optimal: 2 run(s): give at least 5 (the 7 design points estimate 5 of the cubic")
    assert_input_error(run_cli("augment", out, "--seed", "3"), "--seed: belongs to --optimal N")
