import itertools
import math

import numpy as np
import pytest

from rsm_tune.aliases import alias_structure
from rsm_tune.design import alpha_value, bbd, ccd, factorial, fracfact, pb
from rsm_tune.errors import InputError
from rsm_tune.factors import Factor, outside_levels
from rsm_tune.makedesign import augment_alpha, axial_block, randomized_order
from tests.campaign_helpers import toy_campaign
from tests.conftest import assert_input_error, run_cli


def _factors(k):
    return [Factor(f"x{i + 1}", 10.0 * i, 10.0 * i + 4.0) for i in range(k)]


def _coded(df, k):
    return df[[f"x{i + 1}_coded" for i in range(k)]].to_numpy()


@pytest.mark.parametrize("k", [2, 3, 4, 5])
@pytest.mark.parametrize("alpha,expected", [
    ("rotatable", lambda k: (2 ** k) ** 0.25), ("spherical", lambda k: math.sqrt(k)),
    ("practical", lambda k: k ** 0.25), ("face", lambda k: 1.0), (1.3, lambda k: 1.3)])
def test_ccd_structure_and_alpha(k, alpha, expected):
    df = ccd(_factors(k), alpha=alpha, center=6)
    assert len(df) == 2 ** k + 2 * k + 6
    X = _coded(df, k)
    fact, axial, centre = X[:2 ** k], X[2 ** k:2 ** k + 2 * k], X[2 ** k + 2 * k:]
    assert set(np.unique(fact)) == {-1.0, 1.0} and len(np.unique(fact, axis=0)) == 2 ** k
    assert np.all((np.abs(axial) > 0).sum(axis=1) == 1)
    np.testing.assert_allclose(np.abs(axial).max(axis=1), expected(k))
    assert np.all(centre == 0)
    assert list(df["point_type"]) == ["factorial"] * 2 ** k + ["axial"] * 2 * k + ["center"] * 6
    assert df["std_order"].tolist() == list(range(1, len(df) + 1))


def test_face_centred_has_three_levels():
    df = ccd(_factors(4), alpha="face", center=6)
    for i in range(4):
        assert sorted(df[f"x{i + 1}_coded"].unique()) == [-1.0, 0.0, 1.0]
    assert outside_levels(df, _factors(4)) == []
    assert outside_levels(ccd(_factors(4), alpha="rotatable"), _factors(4)) == ["x1", "x2", "x3", "x4"]


@pytest.mark.parametrize("k,center", [(2, (4, 4)), (3, (3, 3)), (4, (2, 1)), (4, 6)])
def test_orthogonal_blocking_alpha(k, center):
    nf0, na0 = center if isinstance(center, tuple) else (center - center // 2, center // 2)
    expected = math.sqrt(k * (1 + na0 / (2 * k)) / (1 + nf0 / 2 ** k))
    assert alpha_value(k, "orthogonal", center) == pytest.approx(expected)
    df = ccd(_factors(k), alpha="orthogonal", center=center)
    assert np.abs(_coded(df, k)).max() == pytest.approx(expected)
    assert (df["point_type"] == "center").sum() == nf0 + na0


def test_coded_actual_round_trip():
    f = Factor("t", 80, 90)
    c = np.array([-1.682, -1, 0, 0.3, 1, 1.682])
    np.testing.assert_allclose(f.code(f.decode(c)), c)
    np.testing.assert_allclose(f.decode([-1, 0, 1]), [80, 85, 90])
    df = ccd([f, Factor("p", 1, 3)], alpha="rotatable", center=3)
    np.testing.assert_allclose(df["t"], 85 + 5 * df["t_coded"])
    np.testing.assert_allclose(df["p"], 2 + df["p_coded"])


def test_box_behnken_and_factorials():
    df = bbd(_factors(3), center=3)
    X = _coded(df, 3)
    assert len(df) == 12 + 3
    edges = X[:12]
    assert np.all((edges != 0).sum(axis=1) == 2) and set(np.unique(edges)) == {-1.0, 0.0, 1.0}
    assert len(factorial(_factors(3), levels=2)) == 8
    f3 = factorial(_factors(2), levels=3, center=2)
    assert len(f3) == 11 and sorted(set(map(tuple, _coded(f3, 2)[:9]))) == \
        sorted((a, b) for a in (-1.0, 0.0, 1.0) for b in (-1.0, 0.0, 1.0))
    with pytest.raises(InputError, match="levels"):
        factorial(_factors(2), levels=4)
    with pytest.raises(InputError, match="at least 3"):
        bbd(_factors(2))


def test_randomized_order_is_seeded_permutation():
    a = randomized_order(30, True, 1)
    assert sorted(a) == list(range(1, 31))
    np.testing.assert_array_equal(a, randomized_order(30, True, 1))
    assert not np.array_equal(a, randomized_order(30, True, 2))
    np.testing.assert_array_equal(randomized_order(5, False, 1), [1, 2, 3, 4, 5])


def test_bad_alpha():
    with pytest.raises(InputError, match="unknown alpha"):
        alpha_value(3, "wild")


# -- screening designs, aliases and augmentation ------------------------------------------------------------

def _codes(df, k):
    return df[[c for c in df.columns if c.endswith("_coded")]].to_numpy()[:, :k]


def test_fracfact_by_generators_is_the_half_fraction_with_d_abc():
    fs = [Factor(n, 0, 10) for n in "abcd"]
    d = fracfact(fs, "a b c abc", center=3)
    X = _codes(d, 4)
    corners = X[:8]
    assert len(d) == 11 and list(d.point_type) == ["factorial"] * 8 + ["center"] * 3
    assert np.array_equal(corners[:, 3], corners[:, 0] * corners[:, 1] * corners[:, 2])  # D = ABC
    full = {tuple(r) for r in itertools.product([-1.0, 1.0], repeat=3)}
    assert {tuple(r) for r in corners[:, :3]} == full  # a full 2^3 in A, B, C
    assert np.all(X[8:] == 0) and np.allclose(d["a"][8:], 5.0)


def test_aliases_of_the_2_4_1_design_with_d_abc():
    d = fracfact([Factor(n, -1, 1) for n in "abcd"], "a b c abc", center=2)
    a = alias_structure(_codes(d, 4), list("ABCD"))
    assert a.defining_relation == ("ABCD",) and a.resolution == 4 and a.runs == 8
    # by hand: I = ABCD, so each effect times ABCD: A = BCD, ..., AB = CD, AC = BD, AD = BC
    assert set(a.chains) == {("A", "BCD"), ("B", "ACD"), ("C", "ABD"), ("D", "ABC"), ("AB", "CD"),
                             ("AC", "BD"), ("AD", "BC")}
    assert "I = ABCD" in a.summary() and "resolution IV" in a.summary()


def test_aliases_carry_signs_and_full_factorials_have_none():
    d = fracfact([Factor(n, -1, 1) for n in "abc"], "a b -ab")
    a = alias_structure(_codes(d, 3), list("ABC"))
    assert a.defining_relation == ("-ABC",) and a.resolution == 3
    assert ("C", "-AB") in a.chains
    full = alias_structure(_codes(factorial([Factor(n, -1, 1) for n in "abc"], 2), 3), list("ABC"))
    assert full.defining_relation == () and full.chains == () and "no effect is aliased" in full.summary()


def test_fracfact_by_resolution_and_plackett_burman():
    d = fracfact([Factor(f"x{i}", -1, 1) for i in range(6)], resolution=4)
    a = alias_structure(_codes(d, 6), list("ABCDEF"))
    assert len(d) == 16 and a.resolution == 4  # 2^(6-2), IV
    p = pb([Factor(f"x{i}", -1, 1) for i in range(7)], center=2)
    X = _codes(p, 7)[:-2]
    assert len(p) == 10 and X.shape == (8, 7)
    assert np.allclose(X.T @ X, 8 * np.eye(7))  # orthogonal main effects
    p11 = _codes(pb([Factor(f"x{i}", -1, 1) for i in range(11)]), 11)
    part = alias_structure(p11, list("ABCDEFGHJKL"))
    assert len(p11) == 12 and part.defining_relation == () and part.partial
    assert all(abs(abs(r) - 1 / 3) < 1e-12 for _, _, r in part.partial)  # the 12-run design's +-1/3


def test_bad_screening_specs():
    fs = [Factor(n, -1, 1) for n in "abcd"]
    with pytest.raises(InputError, match="one word per factor"):
        fracfact(fs, "a b c")
    with pytest.raises(InputError, match="either generators or resolution"):
        fracfact(fs)
    with pytest.raises(InputError, match="'d' is used in a generator"):
        fracfact(fs, "a b c ad")  # 'ad' names d, which has no word of its own
    with pytest.raises(InputError, match="resolution"):
        fracfact(fs, resolution=5)


def test_augment_alpha_by_hand():
    # rotatable: n_F^(1/4); a 2^(5-1) fraction has 16 corner runs: alpha 2, not 32^(1/4)
    assert augment_alpha(5, 16, "rotatable", 4, 2) == pytest.approx(2.0)
    # orthogonal blocking, Montgomery 11.4.3: k = 2, n_F = 4, 3 centre runs in each block:
    # sqrt(4 (4 + 3) / (2 (4 + 3))) = sqrt(2)
    assert augment_alpha(2, 4, "orthogonal", 3, 3) == pytest.approx(math.sqrt(2))
    # k = 4, n_F = 16, n_f0 = 4, n_a0 = 2: sqrt(16 * 10 / (2 * 20)) = 2
    assert augment_alpha(4, 16, "orthogonal", 4, 2) == pytest.approx(2.0)
    assert augment_alpha(3, 8, "face", 0, 0) == 1.0 and augment_alpha(3, 8, 1.5, 0, 0) == 1.5
    assert augment_alpha(3, 8, "spherical", 0, 0) == pytest.approx(math.sqrt(3))


def test_axial_block():
    b = axial_block([Factor("a", 0, 2), Factor("b", 10, 20)], 1.5, 2)
    X = _codes(b, 2)
    assert X.tolist() == [[-1.5, 0], [1.5, 0], [0, -1.5], [0, 1.5], [0, 0], [0, 0]]
    assert list(b.point_type) == ["axial"] * 4 + ["center"] * 2
    assert b["b"].tolist() == [15, 15, 7.5, 22.5, 15, 15]


def _wide(k):
    return [{"name": f"x{i + 1}", "low": 0, "high": 1} for i in range(k)]


def test_a_12_factor_ccd_is_shown(tmp_path):
    """issue 23 item 5: 2^12 + 24 + 6 runs; its 91-term estimability check no longer takes an SVD per term."""
    proc = run_cli("design", toy_campaign(tmp_path, factors=_wide(12)), "--format", "csv")
    assert proc.returncode == 0, proc.stderr
    assert len(proc.stdout.splitlines()) == 1 + 2 ** 12 + 2 * 12 + 5


def test_designs_too_large_to_model_are_refused(tmp_path):
    """issue 23 item 5: a 16-factor CCD (5 centre points) with the cubic model (65,573 runs x 969 terms) and the
    largest BBD that max_runs allows (224 factors: 99,907 runs x 25,425 quadratic terms) are refused, not built."""
    path = toy_campaign(tmp_path, factors=_wide(16), analysis={"model": "cubic"})
    assert_input_error(run_cli("design", path), "65,573 runs x 969 terms", "over the bound of 12,000,000",
                       "fewer factors or a smaller model")
    path = toy_campaign(tmp_path, factors=_wide(224), design={"type": "bbd"})
    assert_input_error(run_cli("design", path), "99,907 runs x 25,425 terms", "over the bound")


def test_a_discrete_factor_s_design_values_are_allowed_and_a_moved_point_is_said(tmp_path):
    from rsm_tune.campaign import load_campaign

    path = toy_campaign(tmp_path, factors=[{"name": "x", "low": -1, "high": 1, "step": 0.5},
                                           {"name": "y", "low": -1, "high": 1}])
    c = load_campaign(path)
    d = c.design()
    assert set(np.round(d.x, 12)) <= {-1.0, -0.5, 0.0, 0.5, 1.0}
    assert np.allclose(d.x_coded, d.x)  # coded columns follow the moved values
    axial = d[d.point_type == "axial"]
    assert sorted(set(axial.x)) == [-1.0, 0.0, 1.0]  # +-1.414 moved to the ends of the allowed values
    (warning,) = c.design_warnings()
    assert warning.startswith("x: 2 design point(s) moved to allowed values") and "-1.41421 -> -1" in warning
    res = run_cli("design", path)
    assert res.returncode == 0 and "warning: x: 2 design point(s) moved" in res.stderr
    first, again = run_cli("run", path, "--quiet"), run_cli("run", path, "--quiet")
    assert first.returncode == 0 and "warning: x: 2 design point(s) moved" in first.stderr
    assert again.returncode == 0 and "moved" not in again.stderr  # nothing ran: said by the run that did


def test_an_optimal_design_uses_only_a_discrete_factor_s_values(tmp_path):
    from rsm_tune.makedesign import optimal

    values = (100.0, 400.0, 700.0, 1000.0, 2000.0)
    factors = [Factor("max_iterations", 100, 2000, values=values), Factor("range", 0, 5)]
    d = optimal(factors, {"type": "optimal", "runs": 10, "model": "quadratic", "seed": 3,
                          "constraints": ["range <= 0.002 * max_iterations + 1"]})
    assert set(d.max_iterations) <= set(values)
    assert np.all(d.range <= 0.002 * d.max_iterations + 1 + 1e-9)
