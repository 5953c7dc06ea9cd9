"""The constrained design region: the safe constraint parser, the region's vertices and its samples."""
import numpy as np
import pytest

from rsm_tune.errors import InputError
from rsm_tune.factors import Factor
from rsm_tune.region import Region, parse_constraint

NAMES = ["k_att", "k_rep", "step"]


def test_a_linear_inequality_becomes_coefficients_and_a_bound():
    c = parse_constraint("k_rep <= 0.8 * k_att + 2", NAMES)  # the row halved: its largest |coefficient| 0.5
    assert dict(c.coef) == pytest.approx({"k_att": -0.4, "k_rep": 0.5}) and c.bound == pytest.approx(1.0)
    g = parse_constraint("2 * (k_att - step) / 4 >= -1 + k_rep", NAMES)  # >= is stored negated, <= b
    assert dict(g.coef) == pytest.approx({"k_att": -0.25, "step": 0.25, "k_rep": 0.5}) and g.bound == pytest.approx(0.5)
    assert parse_constraint("k_att + 2*step > 1", NAMES).holds({"k_att": 1, "k_rep": 0, "step": 0.1})
    assert not c.holds({"k_att": 0, "k_rep": 3, "step": 0})


@pytest.mark.parametrize("text, says", [
    ("k_att * k_rep <= 3", "not linear"),
    ("k_att / k_rep <= 3", "not linear"),
    ("k_att ** 2 <= 3", "only numbers"),
    ("k_att <= 1 <= 2", "one comparison"),
    ("k_att == 1", "one comparison"),
    ("k_att", "one comparison"),
    ("__import__('os').system('true') <= 1", "only numbers"),
    ("k_att.real <= 1", "only numbers"),
    ("[k_att][0] <= 1", "only numbers"),
    ("(lambda: 1)() <= k_att", "only numbers"),
    ("open <= 1", "unknown factor 'open'"),
    ("k_at <= 1", "unknown factor 'k_at'"),
    ("1 <= 2", "names no factor"),
    ("k_att - k_att <= 2", "names no factor"),
    ("k_att <= 1 / 0", "division by zero"),
    ("True <= k_att", "only numbers"),
    ("k_att <= 1e999", "not a finite"),
    ("k_att <=", "cannot read"),
    ("x" * 600, "longer than"),
])
def test_anything_but_a_linear_inequality_in_the_factors_is_refused(text, says):
    with pytest.raises(InputError) as err:
        parse_constraint(text, NAMES, "design.constraints[2]")
    assert str(err.value).startswith("design.constraints[2]: ") and says in str(err.value)


def test_the_region_s_vertices_are_where_the_planes_meet_inside_the_box():
    f = [Factor("x", 0, 10), Factor("y", 0, 10)]
    cons = [parse_constraint("y <= 0.8 * x + 2", ["x", "y"]), parse_constraint("x + y <= 14", ["x", "y"])]
    V, _ = Region.box(2, cons, f).vertices()
    actual = {(round(5 + 5 * a, 6), round(5 + 5 * b, 6)) for a, b in V}
    # by hand: the corners (0, 0) and (10, 0); y = 0.8 x + 2 meets x = 0 at y = 2 and x + y = 14 at x = 20/3;
    # x + y = 14 meets x = 10 at y = 4
    assert actual == {(0, 0), (10, 0), (0, 2), (10, 4), (round(20 / 3, 6), round(14 - 20 / 3, 6))}


def test_samples_are_uniform_over_the_constrained_region_and_seeded():
    f = [Factor("x", 0, 1), Factor("y", 0, 1)]
    r = Region.box(2, [parse_constraint("x + y <= 1", ["x", "y"])], f)
    s = r.sample(4000, seed=3)
    assert np.array_equal(s, r.sample(4000, seed=3))
    x, y = (s[:, 0] + 1) / 2, (s[:, 1] + 1) / 2
    assert np.all(x + y <= 1 + 1e-12)
    assert np.mean(x) == pytest.approx(1 / 3, abs=0.02)  # the triangle's centroid
    empty = Region.box(2, [parse_constraint("x + y >= 3", ["x", "y"])], f)
    assert len(empty.vertices()[0]) == 0


def test_kept_and_the_slack_test_the_constraints_alone_past_the_box():
    """x in [0, 2] (coded u: x = 1 + u), y in [10, 30] (v: y = 20 + 10 v); x + 0.1 y <= 3.5 is u + v <= 0.5
    in coded units, and y >= 15 is v >= -0.5; points past the box are tested too."""
    from rsm_tune.region import constraint_slack, kept

    factors = [Factor("x", 0, 2), Factor("y", 10, 30)]
    cons = [parse_constraint(t, ["x", "y"]) for t in ("x + 0.1 * y <= 3.5", "y >= 15")]
    Z = np.array([[0.0, 0.0], [0.25, 0.25], [0.3, 0.3], [-2.0, -0.4], [-2.0, -0.6], [1.5, -1.0]])
    s = constraint_slack(cons, factors, Z)
    # each row normalised by a power of two (issue 35 item 10): x + 0.1 y <= 3.5 halved in actual units is
    # 0.5 u + 0.5 v <= 0.25; -y <= -15 halved is -5 v <= 2.5 in coded units, divided by 8
    assert s == pytest.approx(np.column_stack([(Z[:, 0] + Z[:, 1] - 0.5) / 2, (-10 * Z[:, 1] - 5) / 16]))
    assert kept(cons, factors, Z).tolist() == [True, True, False, True, False, False]


@pytest.mark.parametrize("text, point, keeps", [
    ("1e308 * k_att + 1e308 * k_rep <= 1e308", {"k_att": 0.5, "k_rep": 0.4}, True),
    ("1e308 * k_att + 1e308 * k_rep <= 1e308", {"k_att": 0.5, "k_rep": 0.6}, False),
    ("1e-320 * k_att <= 0", {"k_att": -0.1}, True),
    ("1e-320 * k_att <= 0", {"k_att": 0.1}, False),
])
def test_huge_and_tiny_coefficients_are_normalised_not_lost(text, point, keeps):
    """Issue 35 item 10: 1e308 coefficients overflowed in coded units (times a half range of 2) and 1e-320 ones
    vanished, and the constraint was silently ignored: the design then held points that broke it."""
    factors = [Factor("k_att", -2, 2), Factor("k_rep", -2, 2), Factor("step", 0, 1)]
    c = parse_constraint(text, NAMES, "design.constraints[0]")
    assert 0.5 <= max(abs(v) for _, v in c.coef) < 1
    values = {"step": 0.5, "k_rep": 0.0, **point}
    assert c.holds(values) is keeps
    region = Region.box(3, [c], factors)
    z = np.array([[factors[j].code(values[f.name]) for j, f in enumerate(factors)]])
    assert bool(region.contains(z)[0]) is keeps  # the coded row says what the actual one says
    assert np.all(np.isfinite(region.A)) and np.all(np.isfinite(region.b))


def test_a_constraint_whose_coded_coefficients_vanish_is_refused_by_its_field():
    """Issue 35 item 10: the normalised row's coefficients (0.5) times a half range of 5e-324 underflow to 0 in
    coded units; and 1e-320 * k_att <= 1 normalised is k_att <= 1e320, which says nothing."""
    c = parse_constraint("k_att + k_rep <= 0", ["k_att", "k_rep"], "design.constraints[2]")
    tiny = [Factor("k_att", 0, 1e-323), Factor("k_rep", 0, 1e-323)]
    with pytest.raises(InputError, match=r"design.constraints\[2\]: .* coefficients in coded units are all zero"):
        Region.box(2, [c], tiny)
    with pytest.raises(InputError, match=r"design.constraints\[0\]: .*the bound overflows"):
        parse_constraint("1e-320 * k_att <= 1", NAMES, "design.constraints[0]")
