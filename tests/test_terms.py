"""Model terms: the estimability check against a rank-by-rank reference, and the bound on the model matrix."""
import numpy as np
import pytest

from rsm_tune.design import bbd, ccd, factorial, fracfact, pb
from rsm_tune.errors import InputError
from rsm_tune.factors import Factor
from rsm_tune.terms import MAX_MODEL_ENTRIES, aliased_terms, check_model_size, design_matrix, model_terms


def _rank_reference(M, terms):
    """Term by term: aliased when appending its column to the kept ones does not raise numpy's matrix rank
    (with the tolerance 1e-8 * max(1, max|M|) * n)."""
    tol = 1e-8 * max(1.0, np.abs(M).max()) * M.shape[0]
    kept, out = np.zeros((M.shape[0], 0)), []
    for j, t in enumerate(terms):
        cand = np.column_stack([kept, M[:, j]])
        if np.linalg.matrix_rank(cand, tol=tol) > kept.shape[1]:
            kept = cand
        else:
            out.append(t)
    return out


def _matrix(design, k, model):
    names = [f"x{i + 1}" for i in range(k)]
    terms = model_terms(names, model)
    return design_matrix(design[[f"{n}_coded" for n in names]].to_numpy(), terms, names), terms


def _f(k):
    return [Factor(f"x{i + 1}", 0.0, 1.0) for i in range(k)]


def test_a_half_fraction_aliases_its_interactions_with_main_effects():
    """issue 23 item 5: 2^(3-1) with x3 = x1 x2: each two-factor interaction is a main effect's alias."""
    M, terms = _matrix(fracfact(_f(3), "a b ab"), 3, "2fi")
    assert aliased_terms(M, terms) == ["x1:x2", "x1:x3", "x2:x3"] == _rank_reference(M, terms)


@pytest.mark.parametrize("make,k,model", [
    (lambda: ccd(_f(3)), 3, "quadratic"), (lambda: ccd(_f(3)), 3, "cubic"), (lambda: bbd(_f(4)), 4, "cubic"),
    (lambda: factorial(_f(3)), 3, "quadratic"), (lambda: factorial(_f(3), levels=3), 3, "cubic"),
    (lambda: fracfact(_f(5), "a b c ab ac"), 5, "2fi"), (lambda: pb(_f(7)), 7, "2fi"),
    (lambda: ccd(_f(4)).iloc[::2], 4, "quadratic"), (lambda: ccd(_f(7)), 7, "cubic")])
def test_aliased_terms_match_the_rank_reference(make, k, model):
    """issue 23 item 5: the same answer as appending columns one by one under numpy.linalg.matrix_rank."""
    M, terms = _matrix(make(), k, model)
    assert aliased_terms(M, terms) == _rank_reference(M, terms)


def test_aliased_columns_in_every_block_and_independent_ones_after_them():
    """issue 23 item 5: 150 columns (several blocks of the orthogonalization), known combinations among them."""
    rng = np.random.default_rng(4)
    M = rng.standard_normal((120, 150)).round(2)
    combos = {5: [0, 3], 40: [5, 7, 9], 64: [1], 65: [60, 63], 100: [64, 2], 101: [99], 149: [140, 120, 0]}
    for j, parts in combos.items():
        M[:, j] = M[:, parts].sum(axis=1)
    terms = [f"t{j}" for j in range(150)]
    got = aliased_terms(M, terms)
    # 120 rows: after 120 kept columns the rest are combinations too
    assert got == _rank_reference(M, terms)
    assert set(got) >= {f"t{j}" for j in combos}


def test_a_two_level_factorial_aliases_every_square_with_the_intercept():
    """issue 23 item 5: x^2 = 1 on +-1 levels; 1024 runs x 66 terms, past one block."""
    M, terms = _matrix(factorial(_f(10)), 10, "quadratic")
    assert aliased_terms(M, terms) == [f"x{i + 1}^2" for i in range(10)]


def test_a_12_factor_ccd_is_checked():
    """issue 23 item 5: 4,126 runs x 91 terms, each estimable (an SVD per term took seconds before)."""
    M, terms = _matrix(ccd(_f(12)), 12, "quadratic")
    assert M.shape == (2 ** 12 + 24 + 6, 91)
    assert aliased_terms(M, terms) == []


def test_the_model_matrix_is_bounded():
    """issue 23 item 5: more than MAX_MODEL_ENTRIES runs x terms is refused before it is allocated."""
    assert MAX_MODEL_ENTRIES >= (2 ** 16 + 32 + 6) * 153  # a 16-factor CCD's quadratic model still fits
    check_model_size(MAX_MODEL_ENTRIES, 1)
    with pytest.raises(InputError, match="over the bound of 12,000,000 .*fewer factors or a smaller model"):
        check_model_size(65_574, 969)
    rows = MAX_MODEL_ENTRIES // 1000 + 1
    with pytest.raises(InputError, match=f"{rows:,} runs x 1,000 terms"):
        design_matrix(np.zeros((rows, 1)), ["Intercept"] * 1000, ["x1"])
