"""OMPL's planners behind planner.plan: collision-free paths checked against the boxes themselves, seeds,
budgets, the missing extra, and a random planner's real pure error in a campaign."""
import json
import sqlite3
import subprocess
import sys
import time

import numpy as np
import pandas as pd
import pytest
import yaml

import planner
from planner import ompl as po
from tests.campaign_helpers import toy_campaign
from tests.conftest import run_cli, small_workshop
from tests.test_search import _random_boxes

pytest.importorskip("ompl")

METHODS = list(po.OMPL_METHODS)


def _clear_of_boxes(ws, path, step=0.01) -> float:
    """The least distance from the path (sampled every ``step`` m) to the boxes raised by their clearance,
    computed in numpy from the workshop's own boxes."""
    pts = [path[0]]
    for a, b in zip(path[:-1], path[1:]):
        n = max(1, int(np.ceil(np.linalg.norm(b - a) / step)))
        pts.extend(a + (b - a) * t for t in np.linspace(0, 1, n + 1)[1:])
    pts = np.array(pts)
    d = np.full(len(pts), np.inf)
    for o in ws.obstacles:
        lo, hi = np.array(o.min), np.array([o.max[0], o.max[1], o.top + o.clearance])
        d = np.minimum(d, np.sqrt((np.maximum(np.maximum(lo - pts, pts - hi), 0) ** 2).sum(axis=1)))
    assert np.all(pts[:, 2] >= ws.altitude_min - 1e-9) and np.all(pts[:, 2] <= ws.altitude_max + 1e-9)
    return float(d.min())


@pytest.mark.parametrize("method", METHODS)
@pytest.mark.parametrize("seed", range(3))
def test_paths_are_collision_free_on_random_workshops(method, seed):
    rng = np.random.default_rng(100 + seed)
    ws = planner.parse_workshop(small_workshop(obstacles=_random_boxes(rng, 8), start=[0.7, 0.7, 1.2],
                                               goal=[9.3, 9.3, 1.2]))
    r = planner.plan(ws, method=method, params={"seed": seed, "max_iterations": 1500})
    if r.status != "ok":
        assert r.reason and len(r.path) == 1
        pytest.skip(f"{method} found no path on map {seed} within its budget")
    assert np.allclose(r.path[0], ws.start) and np.allclose(r.path[-1], ws.goal)
    assert _clear_of_boxes(ws, r.path) >= ws.uav_radius - 1e-9
    m = r.metrics
    assert m["runtime_s"] > 0 and m["expanded_nodes"] > 0 and m["violations"]["collision"] == 0
    assert m["length_m"] == pytest.approx(np.linalg.norm(np.diff(r.path, axis=0), axis=1).sum())


@pytest.mark.parametrize("method", METHODS)
def test_a_seed_reproduces_its_path_and_another_seed_another(method):
    ws = planner.parse_workshop(small_workshop())
    a = planner.plan(ws, method=method, params={"seed": 1, "max_iterations": 600})
    b = planner.plan(ws, method=method, params={"seed": 1, "max_iterations": 600})
    c = planner.plan(ws, method=method, params={"seed": 2, "max_iterations": 600})
    assert a.ok and b.ok and c.ok
    assert np.array_equal(a.path, b.path)
    assert a.path.shape != c.path.shape or not np.allclose(a.path, c.path)


def _enclosed():
    room = [{"name": "floor", "min": [6, 6, 0], "max": [9, 9, 1.0]},
            {"name": "roof", "min": [6, 6, 4], "max": [9, 9, 4.5]},
            {"name": "w1", "min": [6, 6, 1], "max": [6.3, 9, 4]}, {"name": "w2", "min": [8.7, 6, 1], "max": [9, 9, 4]},
            {"name": "w3", "min": [6, 6, 1], "max": [9, 6.3, 4]}, {"name": "w4", "min": [6, 8.7, 1], "max": [9, 9, 4]}]
    return planner.parse_workshop(small_workshop(obstacles=room, goal=[7.5, 7.5, 2.5]))


@pytest.mark.parametrize("method", METHODS)
def test_an_enclosed_goal_is_no_path_within_the_budget(method):
    ws = _enclosed()
    r = planner.plan(ws, method=method, params={"max_iterations": 300})
    assert r.status == "no_path" and "no exact solution" in r.reason and len(r.path) == 1
    timed = planner.plan(ws, method=method, params={"time_limit_s": 0.2})
    assert timed.status == "no_path" and timed.metrics["runtime_s"] < 2.0


def test_a_path_that_fails_the_exact_check_is_never_ok(monkeypatch):
    ws = planner.parse_workshop(small_workshop())
    checked = []

    def fails(path, checks):  # the planner's own path and the simplified one both fail the final check
        checked.append(len(path))
        return False

    monkeypatch.setattr(po, "_exact", fails)
    r = planner.plan(ws, method="rrtconnect", params={"max_iterations": 500})
    assert r.status == "no_path" and "exact segment check" in r.reason and len(checked) >= 2  # (and a warm-up)


def test_parameters_are_checked():
    ws = planner.parse_workshop(small_workshop())
    for bad, name in (({"goal_bias": 1.5}, "goal_bias"), ({"rewire_factor": 0}, "rewire_factor"),
                      ({"max_iterations": 0}, "max_iterations")):
        with pytest.raises(planner.PlanInputError, match=name):
            planner.plan(ws, method="rrtstar", params=bad)


def test_without_the_extra_a_method_that_needs_it_exits_2(tmp_path):
    ws = tmp_path / "ws.yaml"
    ws.write_text(yaml.safe_dump(small_workshop()))
    code = ("import sys; sys.modules['ompl'] = None; from rsm_tune.cli import main; "
            f"sys.exit(main(['plan', {str(ws)!r}, '--method', 'rrtstar']))")
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert proc.returncode == 2 and "Traceback" not in proc.stderr
    assert proc.stderr.strip() == "error: method rrtstar needs the ompl extra: pip install 'rsm-tune[ompl]'"
    done = run_cli("plan", ws, "--method", "bitstar", "--format", "json")  # with the extra
    assert done.returncode == 0 and json.loads(done.stdout)["status"] == "ok" and "leaked" not in done.stderr


def test_a_replicated_rrtstar_campaign_has_pure_error_and_a_lack_of_fit_test(tmp_path):
    (tmp_path / "ws.yaml").write_text(yaml.safe_dump(small_workshop()))
    path = toy_campaign(tmp_path, "rrt.yaml", target="planner.adapter:evaluate",
                        fixed={"workshop": "ws.yaml", "method": "rrtstar", "max_iterations": 300,
                               "failure": "record"},
                        factors=[{"name": "range", "low": 1.0, "high": 4.0}, {"name": "goal_bias", "low": 0.02,
                                                                               "high": 0.2}],
                        design={"type": "ccd", "alpha": "face", "center": 1, "seed": 4}, replicates=3,
                        responses=[{"name": "path_length", "goal": "minimize"}], analysis={"model": "quadratic"})
    done = run_cli("run", path, "--quiet")
    assert done.returncode == 0, done.stderr
    fit = json.loads((tmp_path / "out" / "analysis.json").read_text())["responses"]["path_length"]
    assert fit["lack_of_fit"] is not None and fit["lack_of_fit"]["pure_error_ss"] > 0
    runs = pd.read_csv(tmp_path / "out" / "runs.csv")
    ok = runs[runs.path_length.notna()].groupby(["range_coded", "goal_bias_coded"]).size()
    assert len(ok) == 9 and fit["lack_of_fit"]["pure_error_df"] == int((ok - 1).sum())  # 3 replicates a point
    rows = json.loads(run_cli("analyze", tmp_path / "out", "--format", "json").stdout)["responses"]
    assert rows["path_length"]["lack_of_fit"]["p"] == pytest.approx(fit["lack_of_fit"]["p"])
    con = sqlite3.connect(tmp_path / "out" / "runs.sqlite")
    seeds = [json.loads(p)["seed"] for (p,) in con.execute("SELECT params FROM runs WHERE kind = 'design'")]
    con.close()
    assert len(set(seeds)) == len(seeds) == 27  # a seed per run, none repeated
    again = run_cli("run", path, "--quiet")
    assert again.returncode == 0 and "0 run(s) executed now, 27 reused" in again.stdout


def test_a_full_collection_runs_at_most_one_part_in_gc_spacing_of_the_time(tmp_path, monkeypatch):
    """A collection after every plan of milliseconds scanned the whole process (0.1 to 0.3 s) each time."""
    ws = tmp_path / "ws.yaml"
    ws.write_text(yaml.safe_dump(small_workshop()))
    calls = []
    monkeypatch.setattr(po.gc, "collect", lambda *a: calls.append(time.perf_counter()) or 0)
    monkeypatch.setattr(po, "_GC", {"last": time.perf_counter(), "cost": 3600.0})  # one just now, of an hour
    for _ in range(3):
        assert planner.plan(ws, method="rrtconnect").ok
    assert calls == []
    monkeypatch.setattr(po, "_GC", {"last": time.perf_counter() - 10.0, "cost": 0.1})  # 10 s ago, 0.1 s long
    assert planner.plan(ws, method="rrtconnect").ok
    assert len(calls) == 1 and po._GC["last"] >= calls[0]
