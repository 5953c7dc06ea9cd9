"""The tuner comparison on a toy problem: budgets, held-out judging, resume, and the GP surrogate."""
import json
import os
import signal
import sqlite3
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
import yaml
from scipy.stats import qmc

from rsm_tune.tuners import fit_gp
from tests.campaign_helpers import HERE
from tests.conftest import assert_input_error, run_cli
from tests.test_targets import assert_seeded, seed_by_hand

HELDOUT = [{"name": "h1", "shift": 0.5}, {"name": "h2", "shift": -1.0}, {"name": "h3", "shift": 2.0}]


def truth(x, y, shift=0.0):
    return 10 - (x - 0.5) ** 2 - 2 * (y + 0.25) ** 2 + 0.5 * x * y + shift


def _files(tmp_path, budget=14, target="toy_targets:quad_defaults", fixed=None, **over):
    (tmp_path / "toy_targets.py").write_text((HERE / "toy_targets.py").read_text())
    campaign = {"name": "toy", "target": target, "fixed": fixed or {},
                "factors": [{"name": "x", "low": -1, "high": 1}, {"name": "y", "low": -1, "high": 1}],
                "design": {"type": "ccd", "alpha": "face", "center": 3, "seed": 1},
                "responses": [{"name": "out", "goal": "maximize"}], "output": "out"}
    (tmp_path / "toy.yaml").write_text(yaml.safe_dump(campaign))
    spec = {"name": "toy-tuners", "campaign": "toy.yaml", "budget": budget, "seeds": [1, 2, 3, 4, 5],
            "heldout": HELDOUT, "output": "tout"}
    spec.update(over)
    path = tmp_path / "tuners.yaml"
    path.write_text(yaml.safe_dump(spec))
    return path


def test_every_method_within_budget_judged_on_heldout_flights(tmp_path):
    path = _files(tmp_path)
    proc = run_cli("tuners", path, "--quiet", "--format", "json")
    assert proc.returncode == 0, proc.stderr
    assert "Warning" not in proc.stderr
    res = json.loads(proc.stdout)
    out = tmp_path / "tout"
    saved = json.loads((out / "tuners.json").read_text())
    assert saved["budget"] == 14 and saved["heldout_scenarios"] == HELDOUT
    assert set(saved["methods"]) == {"rsm", "random", "lhs-gp", "tpe", "defaults"}
    con = sqlite3.connect(out / "runs.sqlite")
    stored = dict(con.execute("SELECT arm, COUNT(*) FROM runs WHERE kind = 'tune' GROUP BY arm").fetchall())
    con.close()
    # the design's 11 points and 3 confirmation runs make rsm's 14; every other method 14 a seed, 5 seeds
    assert saved["methods"]["rsm"]["calls"] == [14] and stored["rsm"] == 14
    for m in ("random", "lhs-gp", "tpe"):
        assert saved["methods"][m]["calls"] == [14] * 5 and stored[m] == 70
    assert saved["methods"]["defaults"]["calls"] == [0] and saved["methods"]["defaults"]["points"] == [{}]
    for e in saved["methods"].values():
        assert all(c <= 14 for c in e["calls"])
        for k in ("out", "desirability"):
            assert len(e["heldout"][k]) == len(e["seeds"]) and all(len(v) == 3 for v in e["heldout"][k])
        # the held-out truth, from each chosen point
        for point, values in zip(e["points"], e["heldout"]["out"]):
            x, y = point.get("x", -0.5), point.get("y", 0.5)
            np.testing.assert_allclose(values, truth(x, y, np.array([0.5, -1.0, 2.0])), rtol=1e-12)
        lo, hi = saved["limits"]["out"]
        for values, ds in zip(e["heldout"]["out"], e["heldout"]["desirability"]):
            np.testing.assert_allclose(ds, np.clip((np.array(values) - lo) / (hi - lo), 0, 1), rtol=1e-12)
    # the limits are the observed range of the design (the face CCD's 11 points), as RSM's optimisation uses
    pts = [(a, b) for a in (-1, 0, 1) for b in (-1, 0, 1)]
    assert saved["limits"]["out"] == pytest.approx([min(truth(a, b) for a, b in pts), max(truth(a, b) for a, b in pts)])
    # the true optimum is inside: rsm's quadratic model is exact here, so it finds it
    opt = np.linalg.solve([[-2, 0.5], [0.5, -4]], [-1, 1])
    assert [saved["methods"]["rsm"]["points"][0][n] for n in "xy"] == pytest.approx(opt, abs=1e-3)
    assert saved["verdict"]["method"] in saved["methods"] and saved["verdict"]["statement"].startswith(
        saved["verdict"]["method"] + " wins")
    assert len(saved["tests"]) == 10 and res["executed"] > 0
    md = (out / "report.md").read_text()
    assert saved["verdict"]["statement"] in md and (out / "figures" / "heldout_desirability.png").exists()
    again = run_cli("tuners", path, "--quiet", "--format", "json")
    assert again.returncode == 0 and json.loads(again.stdout)["executed"] == 0
    assert json.loads(again.stdout)["steps"] == ["tuners.json: up to date", "report.html, report.md: up to date"]


def test_an_interrupted_comparison_resumes_without_running_anything_twice(tmp_path):
    log = tmp_path / "calls.log"
    path = _files(tmp_path, target="toy_targets:quad_logged", fixed={"log": str(log), "sleep": 0.01},
                  methods=["tpe", "random"])
    proc = subprocess.Popen([str(Path(sys.executable).with_name("rsm-tune")), "tuners", str(path), "--quiet"],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    deadline = time.time() + 120
    while time.time() < deadline and (not log.exists() or len(log.read_text().splitlines()) < 60):
        time.sleep(0.05)
    os.kill(proc.pid, signal.SIGKILL)
    proc.wait()
    before = len(log.read_text().splitlines())
    assert 60 <= before < 11 + 140 + 3 * 11
    resumed = run_cli("tuners", path, "--quiet")
    assert resumed.returncode == 0, resumed.stderr
    con = sqlite3.connect(tmp_path / "tout" / "runs.sqlite")
    total, ok = con.execute("SELECT COUNT(*), SUM(status = 'ok') FROM runs").fetchone()
    con.close()
    calls = len(log.read_text().splitlines())
    assert ok == total
    assert calls <= total + 1  # every stored run once; at most the one in flight at the kill twice
    saved = json.loads((tmp_path / "tout" / "tuners.json").read_text())
    assert saved["methods"]["tpe"]["calls"] == [14] * 5


def test_bad_tuners_files(tmp_path):
    path = _files(tmp_path, budget=11)
    assert_input_error(run_cli("tuners", path), "budget: rsm needs the campaign's 11 design points")
    for over, needle in (({"seeds": [1, 2]}, "seeds"), ({"methods": ["annealing"]}, "methods[0]"),
                         ({"heldout": [{"name": "a", "shift": 1.0}, {"name": "b"}], "methods": ["random"]},
                          "heldout.scenarios[1] ('b'): coincides with the training scenario"),
                         ({"campaign": "missing.yaml"}, "campaign: ")):
        p = _files(tmp_path, **over)
        assert_input_error(run_cli("tuners", p), "tuners.yaml", needle)


def test_the_gp_surrogate_reproduces_a_smooth_function_at_unseen_points():
    def f(X):
        return np.sin(2 * X[:, 0]) + 0.5 * np.cos(3 * X[:, 1]) + X[:, 0] * X[:, 1]

    X = 2 * qmc.LatinHypercube(d=2, seed=3).random(30) - 1
    gp = fit_gp(X, f(X), 0)
    np.testing.assert_allclose(gp.predict(X), f(X), atol=1e-5)  # near-zero noise: it interpolates
    T = np.random.default_rng(9).uniform(-0.8, 0.8, (200, 2))
    err = np.abs(gp.predict(T) - f(T))
    assert err.max() < 0.05 * np.ptp(f(T)) and err.mean() < 0.01


def test_random_heldout_flights_from_a_sampler(tmp_path):
    path = _files(tmp_path, methods=["random", "defaults"], heldout={"random": {"count": 3, "seed": 4}},
                  sampler="toy_targets:shift_sampler")
    proc = run_cli("tuners", path, "--quiet")
    assert proc.returncode == 0, proc.stderr
    saved = json.loads((tmp_path / "tout" / "tuners.json").read_text())
    assert [s["name"] for s in saved["heldout_scenarios"]] == ["heldout-1", "heldout-2", "heldout-3"]
    shifts = np.array([s["shift"] for s in saved["heldout_scenarios"]])
    e = saved["methods"]["defaults"]
    np.testing.assert_allclose(e["heldout"]["out"][0], truth(-0.5, 0.5, shifts), rtol=1e-12)
    assert "Held-out desirability" in (tmp_path / "tout" / "report.md").read_text()


def test_the_whole_tuners_file_is_checked_before_any_run(tmp_path):
    """issue 23 item 12: seeds outside 0 to 2**32 - 1 (NumPy's RandomState, which TPE and the GP use) and a
    budget too small for a method are refused before the design runs, and nothing is written."""
    for over, needles in (({"seeds": [-1, 2, 3, 4, 5]}, ("seeds[0]", "greater than or equal to 0")),
                          ({"seeds": [1, 2, 3, 4, 2 ** 32]}, ("seeds[4]", "less than or equal to 4294967295")),
                          ({"seeds": [1, 2, 3, 4, True]}, ("seeds[4]", "valid integer")),
                          ({"budget": 11}, ("budget: rsm needs the campaign's 11 design points",)),
                          ({"budget": 2, "methods": ["lhs-gp"]}, ("budget: lhs-gp needs at least 3 evaluations",))):
        path = _files(tmp_path, **over)
        assert_input_error(run_cli("tuners", path, "--quiet"), "tuners.yaml", *needles)
        assert not (tmp_path / "tout").exists()


def test_random_heldout_flights_without_a_sampler_name_the_key_to_add(tmp_path):
    """issue 23 item 11: the planner's default sampler does not serve another target's held-out flights."""
    path = _files(tmp_path, heldout={"random": {"count": 3, "seed": 4}})
    assert_input_error(run_cli("tuners", path, "--quiet"), "tuners.yaml: sampler: missing", "toy_targets:quad_defaults")
    assert not (tmp_path / "tout").exists()


def test_a_changed_campaign_file_is_refused_before_any_run(tmp_path):
    """issue 23 item 8: tuners checks its folder's campaign hash with the same check as confirm, and says how
    to start afresh with the options tuners has (it has no --fresh)."""
    (tmp_path / "data.txt").write_text("0.5\n")
    path = _files(tmp_path, budget=2, methods=["random"], target="toy_targets:from_file",
                  fixed={"data_file": "data.txt"})
    assert run_cli("tuners", path, "--quiet").returncode == 0
    store = (tmp_path / "tout" / "runs.sqlite").read_bytes()
    (tmp_path / "data.txt").write_text("0.9\n")
    assert_input_error(run_cli("tuners", path, "--quiet"), "its runs were made for another version of toy.yaml",
                       "fixed.data_file = data.txt", "--out")
    assert (tmp_path / "tout" / "runs.sqlite").read_bytes() == store


def test_run_counts_add_up_between_a_first_run_and_a_rerun(tmp_path):
    """issue 23 minor: a re-run reuses every run the first one made or reused (TPE's finished trials too), and
    a run asked for twice in one call (rsm's design, which also fills the limits) counts once."""
    for i, (budget, methods) in enumerate(((2, ["tpe", "defaults"]), (12, ["rsm"]))):
        path = _files(tmp_path, budget=budget, methods=methods, output=f"tout{i}")
        first = run_cli("tuners", path, "--quiet", "--format", "json")
        assert first.returncode == 0, first.stderr
        again = run_cli("tuners", path, "--quiet", "--format", "json")
        a, b = json.loads(first.stdout), json.loads(again.stdout)
        con = sqlite3.connect(tmp_path / f"tout{i}" / "runs.sqlite")
        (stored,) = con.execute("SELECT COUNT(*) FROM runs").fetchone()
        con.close()
        assert (a["executed"], a["reused"]) == (stored, 0) and (b["executed"], b["reused"]) == (0, stored)


def test_a_design_whose_every_run_failed_names_the_campaign_file(tmp_path):
    """issue 23 minor: not "goals: no model for response 'out' (models: )" but the campaign file, that every
    run failed, and the first error."""
    path = _files(tmp_path, budget=12, methods=["rsm"], fixed={"shift": 9.0})
    assert_input_error(run_cli("tuners", path, "--quiet"), "toy.yaml: every run of the campaign's 11 design points",
                       "failed", "the first error: RuntimeError: planner status no_path")



def test_a_random_target_gets_a_stable_seed_in_every_tuners_run(tmp_path):
    """issue 24: a target that declares ``seeded`` gets run_seed(the campaign's design seed, the run's identity)
    in every method's evaluations (identity ("tune", method, tuner seed, evaluation index, scenario)) and in
    the held-out runs (("heldout", the point's sorted [factor, value] pairs, scenario)); it failed with
    KeyError 'seed'.  A re-run reuses every run: the seeds are part of the stored runs' keys."""
    def identity(r):  # the campaign's design seed is 1; rsm and defaults run with tuner seed 0
        if r["kind"] == "heldout":
            return 1, ["heldout", sorted([k, r["params"][k]] for k in ("x", "y") if k in r["params"]), r["scenario"]]
        return (1, ["tune", r["arm"], 0, r["replicate"] - 1, ""]) if r["arm"] in ("rsm", "defaults") else None

    for i, (budget, methods) in enumerate(((12, ["rsm", "defaults"]), (3, ["random", "lhs-gp", "tpe"]))):
        path = _files(tmp_path, budget=budget, methods=methods, target="toy_targets:quad_seeded", output=f"s{i}")
        proc = run_cli("tuners", path, "--quiet", "--format", "json")
        assert proc.returncode == 0, proc.stderr
        runs = assert_seeded(tmp_path / f"s{i}", identity)
        tune = [r for r in runs if r["kind"] == "tune"]
        assert {r["arm"] for r in tune} == {"rsm", *methods}  # rsm's design fills the goals' limits
        for m in methods if i else ():  # one run a tuner seed and evaluation index: the seeds of all of them
            assert sorted(r["params"]["seed"] for r in tune if r["arm"] == m) == sorted(
                seed_by_hand(1, ["tune", m, s, k, ""]) for s in (1, 2, 3, 4, 5) for k in range(budget))
        held = [r for r in runs if r["kind"] == "heldout"]
        assert len(held) >= 3 and len({r["params"]["seed"] for r in held}) == len(held)
        if not i:
            assert {r["scenario"] for r in held if "x" not in r["params"]} == {"h1", "h2", "h3"}  # the defaults
        again = run_cli("tuners", path, "--quiet", "--format", "json")
        assert again.returncode == 0 and json.loads(again.stdout)["executed"] == 0


def _given_limits(tmp_path, lower=0.0, upper=12.0):
    """Give the toy campaign's goal both its limits, so that a failed design is not needed to fill them."""
    campaign = yaml.safe_load((tmp_path / "toy.yaml").read_text())
    campaign["responses"] = [{"name": "out", "goal": "maximize", "lower": lower, "upper": upper}]
    (tmp_path / "toy.yaml").write_text(yaml.safe_dump(campaign))


def test_a_method_whose_every_run_failed_is_left_out_of_the_verdict(tmp_path):
    """issue 24: the defaults' every run fails; its row says so with the first error, it has no desirability,
    and the verdict and the paired tests name only the methods with successful runs."""
    path = _files(tmp_path, budget=12, methods=["rsm", "random", "defaults"], target="toy_targets:raises_at_defaults")
    proc = run_cli("tuners", path, "--quiet")
    assert proc.returncode == 0, proc.stderr
    text = "failed: 1 of 1 runs (training); the first error: RuntimeError: no default for x"
    assert text in proc.stdout
    saved = json.loads((tmp_path / "tout" / "tuners.json").read_text())
    d = saved["methods"]["defaults"]
    assert d["failed"]["text"] == text and d["failed"]["runs"] == 1
    assert d["summary"]["desirability"]["mean"] is None and d["summary"]["training_desirability"]["mean"] is None
    assert all("failed" not in saved["methods"][m] for m in ("rsm", "random"))
    v = saved["verdict"]
    assert v["compared"] and {v["method"], v["runner_up"]} == {"rsm", "random"}
    assert v["statement"].startswith(v["method"] + " wins") and "Left out, every run failed: defaults (" in v[
        "statement"]
    assert [{t["a"], t["b"]} for t in saved["tests"]] == [{"rsm", "random"}]
    for report in ("report.md", "report.html"):
        assert text in (tmp_path / "tout" / report).read_text()


def test_every_run_failed_exits_3_with_the_first_error(tmp_path):
    """issue 24: a target that always raises, with the goal's limits given: every method fails (rsm's design
    too, named as such and not as a later symptom), the summary says so with the first error, and it exits 3."""
    path = _files(tmp_path, budget=12, methods=["rsm", "random", "lhs-gp", "tpe", "defaults"],
                  target="toy_targets:always_raises")
    _given_limits(tmp_path)
    proc = run_cli("tuners", path, "--quiet")
    assert proc.returncode == 3, (proc.stdout, proc.stderr)
    assert "Traceback" not in proc.stderr and "error:" not in proc.stderr
    assert "Nothing could be compared: no method has a successful run" in proc.stdout
    assert "failed: 11 of 11 runs (training); the first error: RuntimeError: toy failure at x = " in proc.stdout
    assert "held-out desirability 0.000" not in proc.stdout
    saved = json.loads((tmp_path / "tout" / "tuners.json").read_text())
    runs = {m: e["failed"]["runs"] for m, e in saved["methods"].items()}
    # lhs-gp stops after its 11 space-filling points: no surrogate to fit, so no confirmation run
    assert runs == {"rsm": 11, "random": 60, "lhs-gp": 55, "tpe": 60, "defaults": 1}
    assert saved["tests"] == [] and saved["verdict"]["method"] is None and not saved["verdict"]["compared"]
    assert saved["methods"]["random"]["points"] == [None] * 5  # no point chosen, none flown
    assert "(none: every evaluation failed)" in (tmp_path / "tout" / "report.md").read_text()
    con = sqlite3.connect(tmp_path / "tout" / "runs.sqlite")
    assert con.execute("SELECT COUNT(*) FROM runs WHERE kind = 'heldout'").fetchone() == (0,)  # nothing to fly
    con.close()


def test_every_heldout_run_failed_exits_3(tmp_path):
    """issue 24: the training runs succeed but every held-out flight fails: each method's row says so, and with
    one method left the command exits 3 naming it alone."""
    heldout = [{"name": "h1", "shift": 6.0}, {"name": "h2", "shift": 7.0}, {"name": "h3", "shift": 8.0}]
    path = _files(tmp_path, methods=["random", "defaults"], heldout=heldout)
    proc = run_cli("tuners", path, "--quiet", "--format", "json")
    assert proc.returncode == 3, (proc.stdout, proc.stderr)
    saved = json.loads((tmp_path / "tout" / "tuners.json").read_text())
    for m, n in (("random", 15), ("defaults", 3)):
        assert saved["methods"][m]["failed"]["text"] == (
            f"failed: {n} of {n} runs (held-out); the first error: RuntimeError: planner status no_path")
    assert saved["verdict"]["statement"].startswith("Nothing could be compared: no method has a successful run")


def test_a_failed_heldout_run_has_no_desirability(tmp_path):
    """issue 34: a held-out run that failed has a null desirability in tuners.json (it was 0.0 beside its null
    responses); a method's mean is over the flights it flew, and the paired tests pair the flights both flew."""
    heldout = [{"name": "h1", "shift": 0.5}, {"name": "h2", "shift": -1.0}, {"name": "h3", "shift": 6.0},
               {"name": "h4", "shift": 1.0}]  # h3: quad_defaults finds no path
    path = _files(tmp_path, budget=12, methods=["random", "defaults"], heldout=heldout)
    _given_limits(tmp_path, 0.0, 12.0)
    proc = run_cli("tuners", path, "--quiet", "--format", "json")
    assert proc.returncode == 0, (proc.stdout, proc.stderr)
    saved = json.loads((tmp_path / "tout" / "tuners.json").read_text())
    per_flight = {}
    for m, e in saved["methods"].items():
        assert "failed" not in e
        for out, d in zip(e["heldout"]["out"], e["heldout"]["desirability"]):
            assert out[2] is None and d[2] is None  # no response, no desirability
            by_hand = [min(max(y / 12.0, 0.0), 1.0) for y in out[:2] + out[3:]]  # maximize over [0, 12]
            assert d[:2] + d[3:] == pytest.approx(by_hand, abs=1e-12)
        seeds = [np.mean([min(max(y / 12.0, 0.0), 1.0) for y in out if y is not None]) for out in e["heldout"]["out"]]
        assert e["summary"]["desirability"]["mean"] == pytest.approx(np.mean(seeds), abs=1e-12)
        per_flight[m] = np.mean([[x for x in d if x is not None] for d in e["heldout"]["desirability"]], axis=0)
    test = saved["tests"][0]
    assert test["n"] == 3 and test["mean_diff"] == pytest.approx(
        float(np.mean(per_flight[test["a"]] - per_flight[test["b"]])), abs=1e-12)


def test_the_figure_draws_no_failed_flight_as_zero():
    """issue 24: in the held-out figure a failed method, and a seed whose every flight failed, are no dot at
    D = 0; the failed method's column says "failed".  The result is tuners.json's shape, written by hand."""
    import matplotlib.pyplot as plt

    from rsm_tune.report.goalplots import tuner_desirability
    from rsm_tune.tunerresult import MethodEntry, TunerResult, TunerVerdict

    def entry(out, d, failed=False):
        return MethodEntry(seeds=list(range(len(d))), calls=[], points=[], training_desirability=[],
                           heldout={"out": out, "desirability": d}, note=None, stats={},
                           failed={"runs": 2, "text": "failed: 2 of 2 runs (held-out)"} if failed else None)

    methods = {"rsm": entry([[9.0, 7.0], [None, None]], [[0.8, 0.4], [None, None]]),  # seed 2: both failed
               "random": entry([[8.0, None]], [[0.5, None]]),  # a failed flight has no D
               "defaults": entry([[None, None]], [[None, None]], failed=True)}
    result = TunerResult(name="toy", campaign="toy.yaml", budget=4, workshop=None, seeds=[1], responses=["out"],
                         units={}, limits={}, goals={}, heldout_scenarios=[{"name": "h1"}, {"name": "h2"}],
                         methods=methods, tests=[], verdict=TunerVerdict(None, None, False, ""))
    fig = tuner_desirability(result)
    ax = fig.axes[0]
    from matplotlib.collections import PathCollection

    dots = [tuple(xy) for c in ax.collections if isinstance(c, PathCollection) for xy in c.get_offsets()]
    # rsm: one dot, the mean of 0.8 and 0.4; random: 0.5 (its failed flight has no D); defaults: none
    assert sorted((round(x), round(y, 12)) for x, y in dots) == [(0, 0.6), (1, 0.5)]
    assert [t.get_text() for t in ax.texts] == ["failed"] and ax.texts[0].get_position()[0] == 2
    assert ax.get_title() == "Each seed's chosen point on 2 held-out scenarios (budget 4)"  # no workshop: no flights
    plt.close(fig)


def test_a_plain_function_is_told_in_its_own_words(tmp_path):
    """issue 24: for a target that is no planner (its fixed values name no workshop) the tuners' summary, verdict,
    report and figure speak of held-out scenarios, never of flights; a workshop in the fixed values makes them
    flights again."""
    path = _files(tmp_path, budget=12, methods=["random", "defaults"])
    proc = run_cli("tuners", path, "--quiet")
    assert proc.returncode == 0, proc.stderr
    assert "toy-tuners: budget 12 evaluations, 3 held-out scenarios" in proc.stdout
    statement = json.loads((tmp_path / "tout" / "tuners.json").read_text())["verdict"]["statement"]
    assert "paired over 3 scenarios" in statement and "over 3 held-out scenarios." in statement
    assert "flight" not in proc.stdout
    for report in ("report.md", "report.html"):
        text = (tmp_path / "tout" / report).read_text()
        assert "3 held-out scenarios" in text and "per-scenario D" in text and "flight" not in text.lower()
    (tmp_path / "shop.yaml").write_text("name: a workshop the toy target ignores\n")
    path = _files(tmp_path, budget=12, methods=["random", "defaults"], fixed={"workshop": "shop.yaml"}, output="t2")
    proc = run_cli("tuners", path, "--quiet")
    assert proc.returncode == 0, proc.stderr
    assert "3 held-out flights" in proc.stdout and "3 held-out flights" in (tmp_path / "t2" / "report.md").read_text()


def test_tuners_on_responses_relative_to_a_reference_with_the_power_of_each_difference(tmp_path, monkeypatch):
    """The toy flights (tests/test_reference.py): ratios to the reference on every training and held-out flight,
    the spread across the training flights in each evaluation's D, and every paired difference with its CI,
    effect size and the flights 80 % power would need."""
    from tests.test_reference import HELD, _campaign, m, v
    monkeypatch.setenv("RSM_TUNE_FIGURES", "off")
    _campaign(tmp_path, validation=None)
    spec = {"name": "flight-tuners", "campaign": "flights.yaml", "budget": 12, "seeds": [1, 2, 3, 4, 5],
            "methods": ["rsm", "defaults"], "heldout": HELD, "output": "tout"}
    (tmp_path / "tuners.yaml").write_text(yaml.safe_dump(spec))
    proc = run_cli("tuners", tmp_path / "tuners.yaml", "--quiet")
    assert proc.returncode == 0, proc.stderr
    saved = json.loads((tmp_path / "tout" / "tuners.json").read_text())
    con = sqlite3.connect(tmp_path / "tout" / "runs.sqlite")
    assert con.execute("SELECT COUNT(*) FROM runs WHERE kind = 'reference'").fetchone()[0] == 3 + len(HELD)
    con.close()
    zh = np.array([s["z"] for s in HELD])
    for e in saved["methods"].values():
        for point, ratios, ds in zip(e["points"], e["heldout"]["path_length_ratio"], e["heldout"]["desirability"]):
            x, y = point.get("x", 0.0), point.get("y", 0.0)
            np.testing.assert_allclose(ratios, 1 + m(x, y) + zh * v(x), rtol=1e-9)
            # per flight, D is the ratio's alone (limits 1 and 2): a spread has no value per flight
            np.testing.assert_allclose(ds, np.clip(2.0 - np.array(ratios), 0, 1), rtol=1e-9)
        sds = [v(p.get("x", 0.0)) * np.std(zh, ddof=1) for p in e["points"]]
        assert e["summary"]["path_length_ratio_sd"]["mean"] == pytest.approx(np.mean(sds), rel=1e-9)
    for t in saved["tests"]:
        assert len(t["ci95"]) == 2 and t["ci95"][0] <= t["mean_diff"] <= t["ci95"][1]
        assert "effect_size" in t and "n_needed" in t and "power" in t
    assert "95 % CI" in saved["verdict"]["statement"] and "80 % power needs" in saved["verdict"]["statement"]


# --- issue 36: SMAC3 with the training flights as instances ------------------------------------------------

VALLEY_TRAINING = [{"name": "a", "z": 0.1}, {"name": "b", "z": 0.5}, {"name": "c", "z": 0.9}]
VALLEY_HELDOUT = [{"name": "h1", "z": 0.2}, {"name": "h2", "z": 0.45}, {"name": "h3", "z": 0.7}, {"name": "h4",
                                                                                                 "z": 0.95}]


def _valley_files(tmp_path, budget=3):
    (tmp_path / "toy_targets.py").write_text((HERE / "toy_targets.py").read_text())
    campaign = {"name": "valley", "target": "toy_targets:valley", "factors": [{"name": "x", "low": -1, "high": 2}],
                "design": {"type": "factorial", "levels": 3, "seed": 1}, "scenarios": VALLEY_TRAINING,
                "responses": [{"name": "y", "goal": "minimize", "lower": 0, "upper": 1}], "output": "out"}
    (tmp_path / "valley.yaml").write_text(yaml.safe_dump(campaign))
    spec = {"name": "valley-tuners", "campaign": "valley.yaml", "budget": budget, "seeds": [1, 2, 3, 4, 5],
            "methods": ["smac"], "heldout": VALLEY_HELDOUT, "executor": {"kind": "serial"}, "output": "tout"}
    path = tmp_path / "tuners.yaml"
    path.write_text(yaml.safe_dump(spec))
    return path


def test_smac_within_budget_reproducible_and_replanned_exactly(tmp_path):
    """SMAC3's AC facade (the flights as instances, their feature z as instance features): at most budget x
    flights target calls a seed, the same trials under the same seed in another process (another string hash),
    and held-out values that the toy's formula gives at its chosen points."""
    import random

    pytest.importorskip("smac")
    path = _valley_files(tmp_path)
    proc = run_cli("tuners", path, "--quiet", "--format", "json")
    assert proc.returncode == 0, proc.stderr
    saved = json.loads((tmp_path / "tout" / "tuners.json").read_text())
    smac = saved["methods"]["smac"]
    con = sqlite3.connect(tmp_path / "tout" / "runs.sqlite")
    runs = [(json.loads(p), json.loads(r), f) for p, r, f in con.execute(
        "SELECT params, responses, scenario FROM runs WHERE kind = 'tune' AND arm = 'smac'")]
    con.close()
    assert smac["seeds"] == [1, 2, 3, 4, 5] and all(c <= 3 for c in smac["calls"])
    assert len(runs) <= 5 * 3 * 3  # budget 3 evaluations of 3 flights, 5 seeds
    assert (tmp_path / "tout" / "smac").is_dir()  # SMAC's own files stay in the output folder
    z = {sc["name"]: sc["z"] for sc in VALLEY_TRAINING + VALLEY_HELDOUT}
    for params, responses, _ in runs:  # every trial is the toy's formula at its x, z and seed
        want = (params["x"] - params["z"]) ** 2 + random.Random(params["seed"]).gauss(0.0, 0.01)
        assert responses["y"] == pytest.approx(want, abs=1e-12)
    for seed, point, ys, d in zip(smac["seeds"], smac["points"], smac["heldout"]["y"], smac["training_desirability"]):
        x = point["x"]
        # held out: (x - z)^2 plus the noise of each run's seed, from the seed's documented formula
        for sc, y in zip(VALLEY_HELDOUT, ys):
            run_seed = seed_by_hand(1, ["heldout", [["x", x]], sc["name"]])
            assert y == pytest.approx((x - z[sc["name"]]) ** 2 + random.Random(run_seed).gauss(0.0, 0.01), abs=1e-12)
        # training D: of the mean y over the three training flights at the chosen x (limits 0 and 1), its runs
        # those of some evaluation index k of this tuner seed (identity ("tune", "smac", seed, k, flight))
        for k in range(len(runs)):
            want = {f: seed_by_hand(1, ["tune", "smac", seed, k, f]) for f in ("a", "b", "c")}
            if sum(p["x"] == x and p["seed"] == want[f] for p, _, f in runs) == 3:
                break
        mean = np.mean([(x - z[f]) ** 2 + random.Random(want[f]).gauss(0.0, 0.01) for f in ("a", "b", "c")])
        assert d == pytest.approx(float(np.clip(1 - mean, 0, 1)), abs=1e-9)
    # another process, another PYTHONHASHSEED, --force: SMAC asks for the same trials, every run reused
    env = {**os.environ, "PYTHONHASHSEED": "12345", "PYTHONPATH": os.pathsep.join(sys.path)}
    again = subprocess.run([sys.executable, "-m", "rsm_tune.cli", "tuners", str(path), "--quiet", "--force"],
                           capture_output=True, text=True, env=env, cwd=tmp_path, timeout=600)
    assert again.returncode == 0, again.stderr
    assert "0 run(s) executed now" in again.stdout + again.stderr
    assert json.loads((tmp_path / "tout" / "tuners.json").read_text())["methods"]["smac"]["points"] == smac["points"]


def test_rsm_schedule_flies_each_heldout_flight_at_its_own_gains(tmp_path):
    """Issue 36's method rsm-schedule on the toy y = (x - z)^2: the schedule's x at each grid point is within
    0.05 of z, each held-out flight flies the gains its z looks up (linear between the grid's levels), its
    values are the toy's formula there, and it beats the single optimum rsm flies everywhere."""
    import random

    (tmp_path / "toy_targets.py").write_text((HERE / "toy_targets.py").read_text())
    training = [{"name": n, "z": z} for n, z in zip("abcde", (0.0, 0.25, 0.5, 0.75, 1.0))]
    heldout = [{"name": f"h{i}", "z": z} for i, z in enumerate((0.1, 0.3, 0.6, 0.9, 0.45, 0.8))]
    campaign = {"name": "valley", "target": "toy_targets:valley", "factors": [{"name": "x", "low": -1, "high": 2}],
                "design": {"type": "factorial", "levels": 3, "seed": 1}, "replicates": 2, "scenarios": training,
                "analysis": {"model": "quadratic"},
                "responses": [{"name": "y", "goal": "minimize", "lower": 0, "upper": 1}], "output": "out"}
    (tmp_path / "valley.yaml").write_text(yaml.safe_dump(campaign))
    spec = {"campaign": "valley.yaml", "budget": 7, "seeds": [1, 2, 3, 4, 5], "methods": ["rsm", "rsm-schedule"],
            "heldout": heldout, "executor": {"kind": "serial"}, "output": "tout"}
    (tmp_path / "tuners.yaml").write_text(yaml.safe_dump(spec))
    proc = run_cli("tuners", tmp_path / "tuners.yaml", "--quiet")
    assert proc.returncode == 0, proc.stderr
    saved = json.loads((tmp_path / "tout" / "tuners.json").read_text())
    e = saved["methods"]["rsm-schedule"]
    assert e["calls"] == [7] and e["seeds"] == [0]
    table = e["schedule"][0]["table"]
    assert [r["features"]["z"] for r in table] == [0.0, 0.25, 0.5, 0.75, 1.0]
    for r in table:
        assert abs(r["params"]["x"] - r["features"]["z"]) < 0.05
    for sc, flown, y in zip(heldout, e["heldout_points"][0], e["heldout"]["y"][0]):
        i = int(sc["z"] // 0.25)  # the grid cell [z_i, z_i+1] holding the flight, and its linear weight
        t = (sc["z"] - 0.25 * i) / 0.25
        assert flown["x"] == pytest.approx((1 - t) * table[i]["params"]["x"] + t * table[i + 1]["params"]["x"],
                                           abs=1e-12)
        seed = seed_by_hand(1, ["heldout", [["x", flown["x"]]], sc["name"]])
        assert y == pytest.approx((flown["x"] - sc["z"]) ** 2 + random.Random(seed).gauss(0.0, 0.01), abs=1e-12)
    rsm_y = (saved["methods"]["rsm"]["points"][0]["x"] - np.array([sc["z"] for sc in heldout])) ** 2
    assert np.mean(e["heldout"]["y"][0]) < np.mean(rsm_y) - 0.05
    assert saved["verdict"]["method"] == "rsm-schedule"
    # a campaign whose flights have no features has no schedule: refused before any run
    plain = {**campaign, "target": "toy_targets:quad_defaults", "scenarios": [{"name": "a"}, {"name": "b"}]}
    (tmp_path / "valley.yaml").write_text(yaml.safe_dump(plain))
    assert_input_error(run_cli("tuners", tmp_path / "tuners.yaml", "--quiet"), "rsm-schedule needs two training "
                       "flights or more with features")
