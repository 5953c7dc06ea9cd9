"""Steepest ascent and descent and ridge analysis, against paths computed by hand and by brute force."""
import numpy as np
import pandas as pd
import pytest
from scipy import optimize as sopt

from rsm_tune.design import ccd
from rsm_tune.errors import InputError
from rsm_tune.factors import Factor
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
    assert set(js["path"][1]) == {"step", "coded", "actual", "predicted", "extrapolated"}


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


def _constraints(texts, names):
    from rsm_tune.region import parse_constraint
    return [parse_constraint(t, names, f"design.constraints[{i}]") for i, t in enumerate(texts)]


def test_a_constraint_ends_a_first_order_path_as_a_hard_limit_does():
    """y = x1 + 0.1 x2 over x1 in [0, 2], x2 in [10, 30]: coded b = (1, 1), so by the largest effect a step of
    0.25 moves both 0.25 coded units, to x1 = 1 + 0.25 s and x2 = 20 + 2.5 s, where x1 + 0.1 x2 = 3 + 0.5 s:
    x1 + 0.1 x2 <= 3.5 holds to step 1 (on the plane) and breaks at step 2."""
    x1, x2 = np.array([0, 2, 0, 2, 1, 1]), np.array([10, 10, 30, 30, 20, 20])
    factors = [Factor("x1", 0, 2), Factor("x2", 10, 30)]
    m = fit(pd.DataFrame({"x1": x1, "x2": x2, "y": x1 + 0.1 * x2}), factors, "y", model="linear")
    free = steepest_path(m, "max", steps=10, step_size=0.25)
    assert len(free.path) == 11 and free.ended is None and "ended" not in free.to_dict()
    cons = _constraints(["x1 <= 100", "x1 + 0.1 * x2 <= 3.5"], ["x1", "x2"])
    p = steepest_path(m, "max", steps=10, step_size=0.25, constraints=cons)
    assert [s.step for s in p.path] == [0, 1]
    assert [s.actual["x1"] for s in p.path] == pytest.approx([1.0, 1.25])
    assert [s.actual["x2"] for s in p.path] == pytest.approx([20.0, 22.5])
    why = "at step 2 it would break the constraint x1 + 0.1 * x2 <= 3.5"
    assert p.ended == why and p.to_dict()["ended"] == why
    assert f"the path ends at step 1: {why}" in p.warnings and f"warning: the path ends at step 1: {why}" in p.summary()
    # a hard limit that comes first still ends it first, in the same words as before
    lim = steepest_path(m, "max", steps=10, step_size=0.25, limits={"x1": (None, 1.1)}, constraints=cons)
    assert len(lim.path) == 1 and lim.ended == "at step 1 x1 would rise above its max 1.1"


def test_a_constraint_ends_a_ridge_path():
    """y = 5 + a + b - a^2 - b^2: on the circle of radius r the best point is r (1, 1) / sqrt(2), where
    a + b = sqrt(2) r; with r = 0.25 s, a + b <= 0.6 keeps steps 0 and 1 (0.354) and breaks at step 2 (0.707)."""
    m = _quadratic_fit(np.array([1.0, 1.0]), -np.eye(2))
    p = steepest_path(m, "max", steps=4, step_size=0.25, constraints=_constraints(["a + b <= 0.6"], ["a", "b"]))
    assert p.method == "ridge"
    kept = [s for s in range(5) if np.sqrt(2) * 0.25 * s <= 0.6]
    assert [s.step for s in p.path] == kept == [0, 1]
    for s in p.path:
        assert [s.coded["a"], s.coded["b"]] == pytest.approx([0.25 * s.step / np.sqrt(2)] * 2, abs=1e-9)
    assert p.ended == "at step 2 it would break the constraint a + b <= 0.6"


def test_a_constraint_ends_a_canonical_path_and_may_leave_no_step():
    """y = 5 + 0.5 b - a^2 + b^2: stationary point (0, -0.25), eigenvalues -1 (a) and 1 (b); the canonical path
    along the second eigenvector moves b by 0.25 a step from -0.25 (either sense: the surface is symmetric
    about the stationary point), and -0.6 <= b <= 0.3 ends it where the sense taken first leaves it."""
    m = _quadratic_fit(np.array([0.0, 0.5]), np.diag([-1.0, 1.0]))
    cons = _constraints(["b <= 0.3", "b >= -0.6"], ["a", "b"])
    p = steepest_path(m, "max", steps=6, step_size=0.25, canonical=2, constraints=cons)
    assert p.path[0].coded["b"] == pytest.approx(-0.25) and p.path[0].coded["a"] == pytest.approx(0.0, abs=1e-12)
    sense = np.sign(p.direction_coded["b"])
    assert abs(sense) == 1 and p.direction_coded["a"] == pytest.approx(0.0, abs=1e-12)
    inside = [-0.6 <= -0.25 + sense * 0.25 * s <= 0.3 for s in range(7)]
    first_out = inside.index(False)
    assert [s.step for s in p.path] == list(range(first_out))
    assert p.ended.startswith(f"at step {first_out} it would break the constraint b ")
    none = steepest_path(m, "max", steps=6, step_size=0.25, canonical=2,
                         constraints=_constraints(["b >= 0"], ["a", "b"]))
    assert none.path == () and none.warnings[-1] == ("the path has no step: at step 0 it would break the "
                                                     "constraint b >= 0 (its start)")
    assert "steepest ascent of y" in none.summary()


def test_steps_outside_the_design_region_are_marked_extrapolated():
    """Issue 34: steepest and ridge walked far outside the box with no word.  Montgomery's path moves time 1
    coded unit a step: step 1 is on the cube's face, steps 2 on outside it; the ridge path of a known quadratic
    in steps of 0.5 leaves the sphere of radius sqrt(2) at step 3 (radius 1.5)."""
    p = steepest_path(_first_order(), "max", steps=4)
    assert [s.extrapolated for s in p.path] == [max(abs(v) for v in s.coded.values()) > 1 for s in p.path]
    assert [s.extrapolated for s in p.path] == [False, False, True, True, True]
    assert any(w.startswith("from step 2 on the path lies outside the design region (the coded cube [-1, 1])")
               for w in p.warnings)
    assert [s["extrapolated"] for s in p.to_dict()["path"]] == [False, False, True, True, True]
    lines = p.summary().splitlines()
    assert sum("(extrapolated)" in line for line in lines) == 3
    assert "(extrapolated)" not in next(line for line in lines if line.startswith("1 "))
    ridge = steepest_path(_quadratic_fit(np.array([1.0, -2.0]), np.array([[-1.0, 0.5], [0.5, 2.0]])), "max",
                          steps=4, step_size=0.5, radius=2 ** 0.5)
    assert [s.extrapolated for s in ridge.path] == [0.5 * s.step > 2 ** 0.5 for s in ridge.path]
    assert [s.extrapolated for s in ridge.path] == [False, False, False, True, True]
    assert any("from step 3 on" in w and "sphere of coded radius 1.41421" in w for w in ridge.warnings)
    inside = steepest_path(_first_order(), "max", steps=1)
    assert not any(s.extrapolated for s in inside.path) and not any("outside" in w for w in inside.warnings)


def test_a_steepest_json_with_steps_of_the_wrong_shape_is_damaged(tmp_path):
    """steepest.json is checked on read-back, its path steps too (``extrapolated`` a bool where given; a path
    written before steps were marked, as the committed reports' are until re-made, is read as it is)."""
    import json

    from rsm_tune.errors import InputError as Damaged
    from rsm_tune.outputs import read_json
    good = steepest_path(_first_order(), "max", steps=2).to_dict()
    (tmp_path / "steepest.json").write_text(json.dumps(good))
    assert read_json(tmp_path / "steepest.json")["path"][2]["extrapolated"] is True
    old = {**good, "path": [{k: v for k, v in st.items() if k != "extrapolated"} for st in good["path"]]}
    (tmp_path / "steepest.json").write_text(json.dumps(old))
    assert read_json(tmp_path / "steepest.json")["path"][1]["step"] == 1
    for step in ({k: v for k, v in good["path"][1].items() if k != "step"}, {**good["path"][1], "extrapolated": 1},
                 {**good["path"][1], "predicted": "high"}, 3):
        (tmp_path / "steepest.json").write_text(json.dumps({**good, "path": [good["path"][0], step]}))
        with pytest.raises(Damaged, match=r"steepest.json: damaged \('path'\[1\]"):
            read_json(tmp_path / "steepest.json")
