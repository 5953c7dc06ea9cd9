"""Desirability optimisation on models whose optimum is known in closed form."""
import numpy as np
import pytest
from scipy import optimize as sopt

from rsm_tune.design import Factor, ccd
from rsm_tune.errors import InputError
from rsm_tune.goals import Goal, desirability
from rsm_tune.model import fit
from rsm_tune.optimize import optimize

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
