"""Desirability optimisation on models whose optimum is known in closed form."""
import concurrent.futures as cf
import multiprocessing as mp
import os

import numpy as np
import pytest
from scipy import optimize as sopt

from rsm_tune.design import ccd
from rsm_tune.errors import InputError
from rsm_tune.factors import Factor
from rsm_tune.goals import Goal, desirability
from rsm_tune.model import fit
from rsm_tune.optimize import optimize
from rsm_tune.optimum import Optimum
from rsm_tune.pareto import pareto_front
from rsm_tune.slsqp import map_starts

F2 = [Factor("a", 0, 10), Factor("b", -2, 2)]


def _fit(truth, name="y", alpha="face"):
    """A quadratic model equal to ``truth`` (noise kept in the residual space only)."""
    d = ccd(F2, alpha=alpha, center=5)
    X = d[["a_coded", "b_coded"]].to_numpy()
    M = np.column_stack([np.ones(len(X)), X, X[:, 0] * X[:, 1], X ** 2])
    z = np.random.default_rng(1).normal(0, 0.05, len(X))
    d[name] = truth(X) + z - M @ np.linalg.lstsq(M, z, rcond=None)[0]
    return fit(d, F2, name)


def test_concave_maximum_inside_and_on_the_boundary():
    inside = _fit(lambda X: 10 - (X[:, 0] - 0.3) ** 2 - 2 * (X[:, 1] + 0.2) ** 2)
    best = optimize({"y": inside}, [Goal("y", "maximize")], single=True).best
    assert best.factors_coded["a"] == pytest.approx(0.3, abs=1e-4)
    assert best.factors_coded["b"] == pytest.approx(-0.2, abs=1e-4)
    assert best.factors_actual["a"] == pytest.approx(5 + 0.3 * 5, abs=1e-3)
    assert best.predicted["y"]["mean"] == pytest.approx(10.0, abs=1e-6)
    edge = _fit(lambda X: 10 - (X[:, 0] - 2) ** 2 - X[:, 1] ** 2)
    best = optimize({"y": edge}, [Goal("y", "maximize")], single=True).best
    assert best.factors_coded["a"] == pytest.approx(1.0, abs=1e-6)
    assert best.factors_coded["b"] == pytest.approx(0.0, abs=1e-4)
    # by desirability with an upper limit reachable only on the boundary: D = 1 there
    opt = optimize({"y": edge}, [Goal("y", "maximize", lower=0, upper=9)])
    assert opt.best.desirability["overall"] == pytest.approx(1.0)
    assert opt.best.factors_coded["a"] == pytest.approx(1.0, abs=1e-3)


def _conflict():
    y1 = _fit(lambda X: (X[:, 0] - 0.5) ** 2, "y1")
    y2 = _fit(lambda X: (X[:, 0] + 0.5) ** 2, "y2")
    return {"y1": y1, "y2": y2}


def _hand_optimum(r1, r2, w1=1.0, w2=1.0):
    d1 = lambda x: (1 - (x - 0.5) ** 2) ** w1  # noqa: E731
    d2 = lambda x: (1 - (x + 0.5) ** 2) ** w2  # noqa: E731
    obj = lambda x: -(r1 * np.log(d1(x)) + r2 * np.log(d2(x)))  # noqa: E731
    x = sopt.minimize_scalar(obj, bounds=(-0.49, 0.49), method="bounded", options={"xatol": 1e-10}).x
    return x, (d1(x) ** r1 * d2(x) ** r2) ** (1 / (r1 + r2))


@pytest.mark.parametrize("r1,r2,w1", [(3, 3, 1.0), (5, 1, 1.0), (1, 4, 1.0), (3, 3, 3.0)])
def test_two_conflicting_minima_against_the_hand_optimum(r1, r2, w1):
    fits = _conflict()
    goals = [Goal("y1", "minimize", lower=0, upper=1, importance=r1, weight=w1),
             Goal("y2", "minimize", lower=0, upper=1, importance=r2)]
    best = optimize(fits, goals).best
    x, D = _hand_optimum(r1, r2, w1)
    assert best.factors_coded["a"] == pytest.approx(x, abs=2e-4)
    assert best.desirability["overall"] == pytest.approx(D, abs=1e-6)
    if r1 > r2:
        assert best.factors_coded["a"] > 0  # towards y1's minimum at +0.5
    if w1 > 1:
        assert best.factors_coded["a"] > 0  # a steeper ramp for y1 pulls the same way


def test_sphere_versus_cube():
    m = _fit(lambda X: X[:, 0] + X[:, 1], alpha="rotatable")
    cube = optimize({"y": m}, [Goal("y", "maximize")], single=True).best
    np.testing.assert_allclose(list(cube.factors_coded.values()), [1, 1], atol=1e-6)
    sph = optimize({"y": m}, [Goal("y", "maximize")], radius=1.2, single=True).best
    np.testing.assert_allclose(list(sph.factors_coded.values()), [1.2 / np.sqrt(2)] * 2, atol=1e-4)
    # a = 2.5 is coded -0.5: the free factor's share of the 1.2 sphere is sqrt(1.44 - 0.25)
    held = optimize({"y": m}, [Goal("y", "maximize")], radius=1.2, fixed={"a": 2.5}, single=True).best
    assert held.factors_coded["b"] == pytest.approx(np.sqrt(1.44 - 0.25), abs=1e-4)
    fixed = optimize({"y": m}, [Goal("y", "maximize")], fixed={"a": 2.5}, ranges={"b": (-1, 1)}, single=True).best
    assert fixed.factors_actual["a"] == pytest.approx(2.5) and fixed.factors_actual["b"] == pytest.approx(1.0)


def test_seeded_search_is_reproducible_and_intervals_reported():
    fits = _conflict()
    goals = [Goal("y1", "minimize"), Goal("y2", "minimize")]
    opt = optimize(fits, goals, starts=15, seed=4)
    a = opt.to_dict()
    again = type(opt).from_dict(a)
    assert again.to_dict() == a
    y = np.linspace(0, 3, 7)
    for name, g in opt.goals.items():
        np.testing.assert_array_equal(desirability(again.goals[name], y), desirability(g, y))
    b = optimize(fits, goals, starts=15, seed=4).to_dict()
    assert a == b
    s = a["solutions"][0]
    assert s["rank"] == 1 and set(s["predicted"]["y1"]) == {"mean", "ci", "pi"}
    lo, hi = s["predicted"]["y1"]["pi"]
    assert lo < s["predicted"]["y1"]["mean"] < hi
    assert s["predicted"]["y1"]["ci"][0] >= lo
    ranks = [x["desirability"]["overall"] for x in a["solutions"]]
    assert ranks == sorted(ranks, reverse=True)


def test_bad_goals():
    fits = _conflict()
    with pytest.raises(InputError, match="no model for response 'y3'"):
        optimize(fits, [Goal("y3", "minimize")])
    with pytest.raises(InputError, match="target 5 lies outside its limits"):
        optimize(fits, [Goal("y1", "target", lower=0, upper=1, target=5)])
    with pytest.raises(InputError, match="importance"):
        optimize(fits, [Goal("y1", "minimize", importance=7)])
    with pytest.raises(InputError, match="weight must be from 0.1 to 10"):
        optimize(fits, [Goal("y1", "minimize", weight=20)])
    with pytest.raises(InputError, match="unknown factor 'c'"):
        optimize(fits, [Goal("y1", "minimize")], fixed={"c": 1})
    with pytest.raises(InputError, match="response 'y1' .* cannot be satisfied"):
        optimize(fits, [Goal("y1", "in_range", lower=50, upper=60), Goal("y2", "minimize")])


class _PoolSpy:
    """Records the worker count of every process pool the optimiser opens."""

    def __init__(self, real):
        self.real, self.opened = real, []

    def __call__(self, *args, **kw):
        self.opened.append(kw["max_workers"] if "max_workers" in kw else args[0])
        return self.real(*args, **kw)


def _spy_pools(monkeypatch, cpus):
    monkeypatch.setattr(os, "cpu_count", lambda: cpus)
    spy = _PoolSpy(cf.ProcessPoolExecutor)
    monkeypatch.setattr(cf, "ProcessPoolExecutor", spy)
    return spy


def _pid_and_start(z):
    return np.r_[os.getpid(), z]


def test_the_start_pool_splits_the_starts_over_worker_processes_in_order(monkeypatch):
    if "fork" not in mp.get_all_start_methods():
        pytest.skip("the pool needs fork")
    starts = [np.array([i, -i], float) for i in range(48)]
    spy = _spy_pools(monkeypatch, cpus=8)
    out = np.array(map_starts(_pid_and_start, starts))
    assert spy.opened == [3]  # min(cpus, 4, 48 // 16) workers
    np.testing.assert_array_equal(out[:, 1:], np.array(starts))  # every start solved once, in order
    assert os.getpid() not in set(out[:, 0])  # solved in the workers, not here
    spy.opened.clear()
    few = np.array(map_starts(_pid_and_start, starts[:31]))  # 31 // 16 = 1 worker: no pool
    assert spy.opened == [] and set(few[:, 0]) == {os.getpid()}
    monkeypatch.setattr(os, "cpu_count", lambda: 1)  # one core: no pool however many starts
    assert set(np.array(map_starts(_pid_and_start, starts))[:, 0]) == {os.getpid()} and spy.opened == []


def test_the_process_pool_finds_what_the_serial_search_finds(monkeypatch):
    if "fork" not in mp.get_all_start_methods():
        pytest.skip("the pool needs fork")
    fits = _conflict()
    goals = [Goal("y1", "minimize", lower=0, upper=1, importance=4),
             Goal("y2", "minimize", lower=0, upper=1, importance=1)]
    spy = _spy_pools(monkeypatch, cpus=1)
    serial = optimize(fits, goals, starts=40, seed=2).to_dict()
    assert spy.opened == []
    monkeypatch.setattr(os, "cpu_count", lambda: 4)
    pooled = optimize(fits, goals, starts=40, seed=2).to_dict()
    assert spy.opened == [3]  # 40 random starts and the 9 design points: 49 // 16 = 3 workers
    assert pooled == serial
    x, D = _hand_optimum(4, 1)
    assert pooled["solutions"][0]["factors_coded"]["a"] == pytest.approx(x, abs=2e-4)
    assert pooled["solutions"][0]["desirability"]["overall"] == pytest.approx(D, abs=1e-6)


def _bowl(factors, centre):
    """An exact quadratic (a bowl whose top is at ``centre``, actual units) fitted on a rotatable CCD."""
    d = ccd(factors, alpha="face", center=3)
    d["y"] = 100 - sum(((d[f.name] - c) / f.half_range) ** 2 for f, c in zip(factors, centre))
    return fit(d, factors, "y")


def test_the_optimiser_never_leaves_the_linear_constraints():
    from rsm_tune.region import parse_constraint

    factors = [Factor("x", 0, 10), Factor("z", 0, 10)]
    cons = [parse_constraint("x + z <= 10", ["x", "z"])]
    found = optimize({"y": _bowl(factors, (8, 8))}, ["y=max"], constraints=cons, starts=30, seed=1)
    for s in found.solutions:
        assert s.factors_actual["x"] + s.factors_actual["z"] <= 10 + 1e-6
    # by hand: the top of the bowl at (8, 8) is outside; on the plane x + z = 10 the best is its nearest point
    assert found.best.factors_actual["x"] == pytest.approx(5, abs=1e-3)
    assert found.best.factors_actual["z"] == pytest.approx(5, abs=1e-3)
    assert found.region["constraints"] == ["x + z <= 10"]
    free = optimize({"y": _bowl(factors, (8, 8))}, ["y=max"], starts=30, seed=1)
    assert free.best.factors_actual["x"] == pytest.approx(8, abs=1e-3)


def test_a_discrete_factor_s_optimum_is_rounded_and_predicted_there():
    from rsm_tune.optimize import round_to_allowed

    allowed = tuple(float(v) for v in range(100, 2001, 100))
    factors = [Factor("max_iterations", 100, 2000, values=allowed), Factor("range", 0, 10)]
    model = _bowl(factors, (1234.5, 7))
    found = round_to_allowed(optimize({"y": model}, ["y=max"], starts=10, seed=0), {"y": model})
    best = found.best
    assert found.rounded["max_iterations"]["from"] == pytest.approx(1234.5, abs=0.5)
    assert found.rounded["max_iterations"]["to"] == 1200 and best.factors_actual["max_iterations"] == 1200
    assert best.factors_actual["range"] == pytest.approx(7, abs=1e-3)
    # re-predicted at the allowed value: the model's value there, by hand
    by_hand = 100 - ((1200 - 1234.5) / 950) ** 2 - ((best.factors_actual["range"] - 7) / 5) ** 2
    assert best.predicted["y"]["mean"] == pytest.approx(by_hand, abs=1e-9)
    assert found.to_dict()["rounded"] == found.rounded and "rounded to allowed values" in found.summary()


def _segment_distance(P, a, b):
    """Distances of points ``P`` (n x 2) from the segment a-b."""
    t = np.clip((P - a) @ (b - a) / ((b - a) @ (b - a)), 0, 1)
    return np.linalg.norm(P - (a + t[:, None] * (b - a)), axis=1)


def test_the_pareto_front_is_the_non_dominated_set_of_the_predictions_on_a_grid():
    truths = {"y1": lambda X: (X[:, 0] - 0.5) ** 2 + X[:, 1] ** 2, "y2": lambda X: -(X[:, 0] + 0.5) ** 2
              - (X[:, 1] - 0.3) ** 2, "y3": lambda X: X[:, 0] + X[:, 1]}
    fits = {r: _fit(t, r) for r, t in truths.items()}
    goals = [Goal("y1", "minimize", 0, 2), Goal("y2", "maximize", -4, 0), Goal("y3", "in_range", -1, 0.3)]
    # the models' own predictions on a grid, and the non-dominated set by brute force (y2 maximised)
    u = np.linspace(-1, 1, 31)
    G = np.column_stack([g.ravel() for g in np.meshgrid(u, u)])
    preds = {r: m.predict(G, coded=True).mean for r, m in fits.items()}
    for r, t in truths.items():
        assert preds[r] == pytest.approx(t(G), abs=1e-9)
    F = np.column_stack([preds["y1"], -preds["y2"]])
    ok = (preds["y3"] >= -1) & (preds["y3"] <= 0.3)
    dominates = np.all(F[:, None, :] <= F[None, :, :], axis=2) & np.any(F[:, None, :] < F[None, :, :], axis=2)
    dominated = np.any(dominates & ok[:, None], axis=0)  # [j, i]: j dominates i
    expected = set(np.flatnonzero(ok & ~dominated).tolist())
    assert set(pareto_front(goals, preds).tolist()) == expected and len(expected) > 5
    # the optimiser's front (samples and solutions): predictions as the truth, the constraint met, none dominated
    opt = optimize(fits, goals, starts=4, seed=3, pareto=500)
    pts = opt.to_dict()["pareto"]
    assert len(pts) >= 5 and Optimum.from_dict(opt.to_dict()).pareto == opt.pareto
    X = np.array([[F2[0].code(p["factors"]["a"]), F2[1].code(p["factors"]["b"])] for p in pts])
    for r, t in truths.items():
        assert [p["responses"][r] for p in pts] == pytest.approx(t(X), abs=1e-9)
    assert np.all((truths["y3"](X) >= -1 - 1e-9) & (truths["y3"](X) <= 0.3 + 1e-9))
    Fp = np.column_stack([truths["y1"](X), -truths["y2"](X)])
    assert not np.any(np.all(Fp[:, None] <= Fp[None], axis=2) & np.any(Fp[:, None] < Fp[None], axis=2))
    # the two bowls' Pareto set is the segment between their minima, cut by a + b <= 0.3 at q, then that line
    # down to (0.4, -0.1), nearest y1's minimum: the sampled front lies along them
    q = np.array([-0.5, 0.3]) + 5 / 7 * np.array([1.0, -0.3])
    near = np.minimum(_segment_distance(X, np.array([-0.5, 0.3]), q), _segment_distance(X, q, np.array([0.4, -0.1])))
    # 500 samples: near it, not on it (the median was below 0.05 while the starts' solutions, all at one optimum,
    # differed in their last digits and entered the front a dozen times; polished, they are one point)
    assert near.max() < 0.2 and np.median(near) < 0.08
    assert "Pareto front of y1, y2" in opt.summary()
    assert optimize(fits, goals[:1] + goals[2:], starts=2).pareto == ()  # one objective: no front


def test_a_categorical_factor_s_pareto_front_pools_its_levels():
    """The front of a campaign with a categorical factor is taken over every level's points together: a point's
    level is its text, and no point of the pooled front dominates another (the models' own predictions)."""
    import pandas as pd

    factors = [Factor("x1", -1, 1), Factor("lv", 0.0, 1.0, levels=("a", "b"))]
    g = np.linspace(-1, 1, 5)
    frame = pd.concat([pd.DataFrame({"x1": g, "lv": lv, "y1": off + g - g ** 2 + 0.01 * np.sin(7 * g),
                                     "y2": off2 + (g - 0.5) ** 2 + 0.01 * np.cos(5 * g)})
                       for lv, off, off2 in (("a", 0.0, 0.0), ("b", 0.5, 0.4))], ignore_index=True)
    fits = {r: fit(frame, factors, r) for r in ("y1", "y2")}
    opt = optimize(fits, [Goal("y1", "maximize", -2, 1), Goal("y2", "minimize", 0, 2)], starts=2, pareto=200)
    pts = opt.to_dict()["pareto"]
    assert {p["factors"]["lv"] for p in pts} == {"a", "b"} and len(pts) >= 3  # b: higher y1, higher y2
    X = np.array([[factors[0].code(p["factors"]["x1"]), factors[1].code(p["factors"]["lv"])] for p in pts])
    F = np.column_stack([-fits["y1"].predict(X, coded=True).mean, fits["y2"].predict(X, coded=True).mean])
    assert F[:, 0] == pytest.approx([-p["responses"]["y1"] for p in pts], abs=1e-9)
    assert not np.any(np.all(F[:, None] <= F[None], axis=2) & np.any(F[:, None] < F[None], axis=2))


def test_a_solution_a_rounding_error_from_a_bound_is_on_it():
    """A BLAS build's last digits once turned k_att = 50 (coded 1) into 49.99999999999999 and new confirmation
    runs: within 1e-9 coded units a bound is the bound, farther a value is kept as it is."""
    from rsm_tune.slsqp import on_bounds
    lo, hi = np.array([-1.0, -1.0, -1.0, -1.0]), np.array([1.0, 1.0, 1.0, 1.0])
    z = np.array([1.0 - 1e-15, -1.0 + 5e-10, 1.0 - 2e-9, 1.3])
    assert list(on_bounds(z, lo, hi)) == [1.0, -1.0, 1.0 - 2e-9, 1.0]
    factors = [Factor("k_att", 10, 50), Factor("k_rep", 6, 30)]
    assert float(factors[0].decode(on_bounds(np.array([1.0 - 1e-15]), lo[:1], hi[:1])[0])) == 50.0
    assert float(factors[0].decode(1.0 - 1e-15)) != 50.0  # the test can fail: decoding keeps the ulp


def _perturbed_starts(monkeypatch, eps, seed):
    """Every start of the optimiser moved by ``eps`` (coded) in a seeded random direction."""
    import importlib
    module = importlib.import_module("rsm_tune.optimize")
    original = module.start_points

    def starts(*args, **kwargs):
        rng = np.random.default_rng(seed)
        return [z + eps * rng.standard_normal(z.shape) for z in original(*args, **kwargs)]

    monkeypatch.setattr(module, "start_points", starts)


def test_starts_1e9_apart_write_the_same_optimum(monkeypatch):
    """Issue 34: the optimum differed in its 8th digit between machines (SLSQP's last steps), so that confirmation
    and validation runs were called made at an earlier optimum. Polished (Newton steps, then the POLISH grid)
    the optimum is the same to the last digit from starts 1e-9 apart, and within POLISH of the true one."""
    from rsm_tune.slsqp import POLISH
    truth = lambda X: 10 - (X[:, 0] - 0.3123456789) ** 2 - 2 * (X[:, 1] + 0.2345678912) ** 2  # noqa: E731
    fits = {"y": _fit(truth)}
    goals = [Goal("y", "maximize", 5, 10.5)]
    found = []
    for seed in range(3):
        _perturbed_starts(monkeypatch, 1e-9 if seed else 0.0, seed)
        found.append(optimize(fits, goals, starts=3, pareto=0).best.factors_actual)
    assert found[0] == found[1] == found[2]  # exactly: every digit
    coded = np.array([F2[0].code(found[0]["a"]), F2[1].code(found[0]["b"])])
    assert np.allclose(coded / POLISH, np.round(coded / POLISH), atol=1e-6)  # on the grid
    # the truth's maximum of desirability (y rising to 10.5) is its maximum of y, at (0.3123.., -0.2346..)
    assert coded == pytest.approx([0.3123456789, -0.2345678912], abs=POLISH)


def test_a_polished_optimum_keeps_the_constraint_it_lies_on():
    """Issue 34: an optimum on a constraint's plane is rounded toward the region, never out of it."""
    from rsm_tune.region import parse_constraint
    fits = {"y": _fit(lambda X: X[:, 0] + 0.7 * X[:, 1])}
    c = parse_constraint("a + 3.3333333 * b <= 7.1234567", ["a", "b"])
    best = optimize(fits, [Goal("y", "maximize")], constraints=[c], single=True, starts=3, pareto=0).best
    a, b = best.factors_actual["a"], best.factors_actual["b"]
    assert a + 3.3333333 * b <= 7.1234567 + 1e-12
    assert a + 3.3333333 * b == pytest.approx(7.1234567, abs=1e-4)  # on the plane, within the polish


def test_points_within_the_tolerance_are_one_point():
    """Issue 34: within POINT_TOL coded units (times each factor's half range) two settings are one point; a
    level is compared as text; without factors the old 1e-12 holds."""
    from rsm_tune.optimum import POINT_TOL, same_point
    a = {"a": 7.0, "b": 0.5}
    near = {"a": 7.0 + 0.9 * POINT_TOL * 5, "b": 0.5 - 0.9 * POINT_TOL * 2}  # half ranges 5 and 2
    far = {"a": 7.0 + 1.1 * POINT_TOL * 5, "b": 0.5}
    assert same_point(a, near, F2) and not same_point(a, far, F2)
    assert not same_point(a, near) and same_point(a, {"a": 7.0 + 1e-13, "b": 0.5})
