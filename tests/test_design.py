import math

import numpy as np
import pytest

from rsm_tune.design import Factor, alpha_value, bbd, ccd, factorial, outside_levels, randomized_order
from rsm_tune.errors import InputError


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
