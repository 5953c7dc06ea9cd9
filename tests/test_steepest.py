"""Steepest ascent and descent and ridge analysis, against paths computed by hand and by brute force."""
import numpy as np
import pandas as pd
import pytest
from scipy import optimize as sopt

from rsm_tune.design import Factor, ccd
from rsm_tune.errors import InputError
from rsm_tune.model import fit
from rsm_tune.steepest import ridge_point, steepest_path

# Montgomery, Design and Analysis of Experiments, Example 11.1: time 35 +- 5 min, temperature 155 +- 5 F
_T = [30, 40, 30, 40, 35, 35, 35, 35, 35]
_F = [150, 150, 160, 160, 155, 155, 155, 155, 155]
_Y = [39.3, 40.9, 40.0, 41.5, 40.3, 40.5, 40.7, 40.2, 40.6]
_FACTORS = [Factor("time", 30, 40), Factor("temp", 150, 160)]


def _first_order():
    return fit(pd.DataFrame({"time": _T, "temp": _F, "y": _Y}), _FACTORS, "y", model="linear")


def _b():
    X = np.column_stack([np.ones(9), (np.array(_T) - 35) / 5, (np.array(_F) - 155) / 5])
    return np.linalg.lstsq(X, np.array(_Y), rcond=None)[0]


def test_first_order_path_by_largest_effect_is_montgomerys():
    b0, b1, b2 = _b()
    p = steepest_path(_first_order(), "max", steps=4)
    assert p.method == "first-order" and p.goal == "max"
    for s, st in enumerate(p.path):
        # x1 (the larger effect) moves 1 coded unit a step, x2 by b2 / b1 = 0.42 of it
        assert st.coded["time"] == pytest.approx(s) and st.coded["temp"] == pytest.approx(s * b2 / b1)
        assert st.actual["time"] == pytest.approx(35 + 5 * s)
        assert st.predicted == pytest.approx(b0 + b1 * s + b2 * s * b2 / b1)
    assert b2 / b1 == pytest.approx(0.42, abs=0.005)  # the textbook's ratio
    assert [round(st.actual["temp"]) for st in p.path] == [155, 157, 159, 161, 163]  # its Table 11.3
    d = np.array(list(p.direction_coded.values()))
    assert d == pytest.approx(np.array([b1, b2]) / np.hypot(b1, b2))


def test_first_order_path_by_distance_and_descent():
    _, b1, b2 = _b()
    u = -np.array([b1, b2]) / np.hypot(b1, b2)
    p = steepest_path(_first_order(), "min", steps=3, step_size=0.5, by="distance")
    for s, st in enumerate(p.path):
        x = np.array([st.coded["time"], st.coded["temp"]])
        assert x == pytest.approx(0.5 * s * u)
        assert np.linalg.norm(x) == pytest.approx(0.5 * s)
    js = p.to_dict()
    assert set(js) >= {"response", "goal", "direction_coded", "path", "curvature", "model"}
    assert js["curvature"]["ss"] == pytest.approx(4 * 5 * (np.mean(_Y[:4]) - np.mean(_Y[4:])) ** 2 / 9)
    assert set(js["path"][1]) == {"step", "coded", "actual", "predicted"}


def test_hard_limits_end_the_path():
    p = steepest_path(_first_order(), "max", steps=10, limits={"time": (None, 52)})
    assert [st.actual["time"] for st in p.path] == [35, 40, 45, 50]
    assert any("time would rise above its max 52" in w for w in p.warnings)


def test_decreasing_transform_and_interactions():
    y = 1.0 / np.array(_Y)
    df = pd.DataFrame({"time": _T, "temp": _F, "y": y})
    inv = fit(df, _FACTORS, "y", model="linear", transform="inverse")  # the model's scale is 1/y: yield again
    p = steepest_path(inv, "min", steps=2)  # y = 1/yield falls where yield rises: time goes up
    assert p.path[1].coded["time"] > 0 and p.path[2].predicted < p.path[1].predicted < p.path[0].predicted
    tfi = fit(pd.DataFrame({"time": _T, "temp": _F, "y": _Y}), _FACTORS, "y", model="2fi")
    assert any("linear part only" in w for w in steepest_path(tfi, "max").warnings)


def _quadratic_fit(b, B, b0=5.0):
    d = ccd([Factor("a", -1, 1), Factor("b", -1, 1)], "rotatable", 3)
    X = d[["a_coded", "b_coded"]].to_numpy()
    y = b0 + X @ b + np.einsum("ij,jk,ik->i", X, B, X)
    return fit(d.assign(y=y), ["a", "b"], "y", model="quadratic")


def _on_sphere(b, B, r, sign):
    """The best point of the circle of radius r, by a fine grid of angles and a polish."""
    th = np.linspace(0, 2 * np.pi, 20001)
    P = r * np.column_stack([np.cos(th), np.sin(th)])
    f = sign * (P @ b + np.einsum("ij,jk,ik->i", P, B, P))
    t0 = th[f.argmax()]
    res = sopt.minimize_scalar(lambda t: -sign * (r * np.array([np.cos(t), np.sin(t)]) @ b
                                                  + r ** 2 * np.array([np.cos(t), np.sin(t)]) @ B
                                                  @ np.array([np.cos(t), np.sin(t)])),
                               bounds=(t0 - 1e-3, t0 + 1e-3), method="bounded", options={"xatol": 1e-12})
    return r * np.array([np.cos(res.x), np.sin(res.x)])


@pytest.mark.parametrize("goal,sign", [("max", 1.0), ("min", -1.0)])
def test_ridge_path_of_a_known_quadratic(goal, sign):
    b, B = np.array([1.0, -2.0]), np.array([[-1.0, 0.5], [0.5, 2.0]])  # a saddle
    p = steepest_path(_quadratic_fit(b, B), goal, steps=4, step_size=0.5)
    assert p.method == "ridge"
    assert p.path[0].coded == {"a": 0.0, "b": 0.0}
    for st in p.path[1:]:
        x = np.array([st.coded["a"], st.coded["b"]])
        r = 0.5 * st.step
        assert np.linalg.norm(x) == pytest.approx(r, rel=1e-9)
        assert x == pytest.approx(_on_sphere(b, B, r, sign), abs=1e-6)
        assert st.predicted == pytest.approx(5.0 + x @ b + x @ B @ x, rel=1e-9)


def test_ridge_point_hard_case():
    # b has no share along B's top eigenvector (e2): the path turns onto it once the radius passes |x_p|
    b, B = np.array([1.0, 0.0]), np.diag([-1.0, 0.5])
    x = ridge_point(b, B, 2.0, True)
    assert np.linalg.norm(x) == pytest.approx(2.0)
    best = _on_sphere(b, B, 2.0, 1.0)
    f = lambda v: v @ b + v @ B @ v  # noqa: E731
    assert f(x) == pytest.approx(f(best), abs=1e-9)


def test_bad_options():
    m = _first_order()
    with pytest.raises(InputError, match="--goal"):
        steepest_path(m, "up")
    with pytest.raises(InputError, match="--step-size"):
        steepest_path(m, "max", step_size=0)
    with pytest.raises(InputError, match="--by"):
        steepest_path(m, "max", by="longest")


def test_canonical_path_from_rsm_near_stationary_point_of_codata():
    """R rsm's canonical.path on codata (its vignette): from the thresholded near-stationary point
    (-0.06302658, -0.05997463) along the eigenvector (0.6893497, -0.7244288) of the eigenvalue set to zero, up
    the rising ridge; each step's prediction is the model's there."""
    from tests.test_fitsummary import CODATA
    m = fit(CODATA, ["x1", "x2"], "y")
    k = 1 + int(np.argmax(m.stationary_point.eigenvalues))  # the ridge's eigenvector, 0.187 before the threshold
    path = steepest_path(m, "max", steps=4, step_size=0.5, canonical=k)
    assert path.method == "canonical"
    x0 = np.array([path.path[0].coded["x1"], path.path[0].coded["x2"]])
    assert x0 == pytest.approx([-0.06302658, -0.05997463], abs=5e-8)
    u = np.array([path.direction_coded["x1"], path.direction_coded["x2"]])
    assert abs(u @ [0.6893497, -0.7244288]) == pytest.approx(1.0, abs=1e-6)
    for s in path.path:
        x = np.array([s.coded["x1"], s.coded["x2"]])
        assert x == pytest.approx(x0 + 0.5 * s.step * u, abs=1e-12)
        assert s.predicted == pytest.approx(float(m.predict(x[None, :], coded=True).mean[0]), rel=1e-12)
    ys = [s.predicted for s in path.path]
    assert ys == sorted(ys) and ys[-1] > ys[0] + 10  # up the ridge (descent would take the other sense)
    down = steepest_path(m, "min", steps=4, step_size=0.5, canonical=k)
    assert down.direction_coded["x1"] == pytest.approx(-u[0]) and "canonical path" in down.summary()
    with pytest.raises(InputError, match="from 1 to 2"):
        steepest_path(m, "max", canonical=3)
    with pytest.raises(InputError, match="no canonical analysis"):
        steepest_path(fit(CODATA, ["x1", "x2"], "y", model="linear"), "max", canonical=1)


# R rsm's "illus" vignette (cran/rsm, vignettes/illus.rmd): the baking experiment's cube (expt3), its foldover
# (expt4) and the star block (expt5, alpha orthogonal = 1.414214), flour, sugar and butter in cups, coded
# (flour - 1.25)/0.1, (sugar - 0.45)/0.1, (butter - 0.25)/0.1; its anal5 is rating ~ Block + SO(x1, x2, x3)
_A = 1.4142136
BAKING = pd.DataFrame(
    [(1, 1.25, .45, .25, 26.6), (1, 1.35, .35, .15, 25.3), (1, 1.35, .55, .35, 23.7), (1, 1.15, .55, .15, 26.0),
     (1, 1.25, .45, .25, 27.8), (1, 1.25, .45, .25, 26.2), (1, 1.15, .35, .35, 27.3), (1, 1.25, .45, .25, 27.2),
     (2, 1.15, .35, .15, 34.0), (2, 1.25, .45, .25, 35.1), (2, 1.35, .55, .15, 31.0), (2, 1.15, .55, .35, 34.6),
     (2, 1.25, .45, .25, 35.5), (2, 1.25, .45, .25, 34.9), (2, 1.25, .45, .25, 35.1), (2, 1.35, .35, .35, 33.3),
     (3, 1.25, .45 + .1 * _A, .25, 26.0), (3, 1.25 + .1 * _A, .45, .25, 23.9), (3, 1.25, .45, .25 + .1 * _A, 27.6),
     (3, 1.25, .45, .25, 26.7), (3, 1.25 - .1 * _A, .45, .25, 26.7), (3, 1.25, .45, .25 - .1 * _A, 27.3),
     (3, 1.25, .45 - .1 * _A, .25, 29.3), (3, 1.25, .45, .25, 27.4)],
    columns=["block", "flour", "sugar", "butter", "rating"])


def test_the_baking_ridge_path_keeps_sugar_s_hard_limit_from_the_command_line(tmp_path):
    """rsm's steepest(anal5) prints the ridge path to dist 5 in steps of 0.5, reaching sugar -0.0461 cups at
    dist 5 (x = 0.339, -4.961, 0.525) and 0.0041 at 4.5 (0.258, -4.459, 0.538); with sugar's hard limit
    MIN 0 the same path ends at dist 4.5 and says why.  rsm finds its points on a grid of the multiplier (its
    printed point at dist 4.5 lies at distance 4.4988), hence the tolerance of 2.5e-3 coded units."""
    from tests.conftest import run_cli
    csv = tmp_path / "baking.csv"
    BAKING.to_csv(csv, index=False)
    args = ["steepest", csv, "--factor", "flour:1.15:1.35", "--factor", "sugar:0.35:0.55", "--factor",
            "butter:0.15:0.35", "--response", "rating", "--block", "block", "--goal", "max", "--steps", "10",
            "--step-size", "0.5", "--format", "json"]
    free = run_cli(*args)
    assert free.returncode == 0, free.stderr
    import json
    path = json.loads(free.stdout)["path"]
    assert json.loads(free.stdout)["method"] == "ridge" and len(path) == 11
    for step, coded, sugar in ((9, (0.258, -4.459, 0.538), 0.0041), (10, (0.339, -4.961, 0.525), -0.0461)):
        assert [path[step]["coded"][n] for n in ("flour", "sugar", "butter")] == pytest.approx(coded, abs=2.5e-3)
        assert path[step]["actual"]["sugar"] == pytest.approx(sugar, abs=2.5e-4)
    limited = run_cli(*[a if a != "sugar:0.35:0.55" else "sugar:0.35:0.55:0:" for a in args])
    assert limited.returncode == 0, limited.stderr
    out = json.loads(limited.stdout)
    assert len(out["path"]) == 10 and min(s["actual"]["sugar"] for s in out["path"]) > 0
    assert any("at step 10 sugar would fall below its min 0" in w for w in out["warnings"])
    text = run_cli(*[a if a != "sugar:0.35:0.55" else "sugar:0.35:0.55:0:" for a in args[:-2]])
    assert "warning: the path ends at step 9" in text.stdout
