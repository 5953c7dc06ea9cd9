"""Polynomial model terms in coded factors.

A term is an exponent vector over the factors; its name joins the factors
with ``:`` (in the order the factors were given) and writes powers as ``^2``:
``x1``, ``x1:x2``, ``x1^2``, ``x1^2:x2``.  ``Intercept`` is the zero vector.
"""
from __future__ import annotations

from itertools import combinations_with_replacement

import numpy as np
import scipy.linalg

from .errors import InputError

MAX_MODEL_ENTRIES = 12_000_000
"""Largest model matrix (runs x terms) that :func:`design_matrix` builds: 96 MB of float64, and the
estimability check of one that size takes a few seconds.  A 16-factor CCD's quadratic model (65,574 x 153)
fits; a 224-factor BBD's (99,907 x 25,425, inside max_runs) would need 20 GB and hours."""
_BLOCK = 64  # columns projected together (matrix-matrix products) in aliased_terms

MODELS = ("linear", "2fi", "quadratic", "cubic")


def term_name(exps, names) -> str:
    if not any(exps):
        return "Intercept"
    return ":".join(n if e == 1 else f"{n}^{e}" for n, e in zip(names, exps) if e)


def parse_term(term: str, names) -> tuple[int, ...]:
    """Exponent vector of a term name; raises KeyError for an unknown factor."""
    exps = [0] * len(names)
    if term == "Intercept":
        return tuple(exps)
    for part in term.split(":"):
        base, _, power = part.partition("^")
        exps[list(names).index(base) if base in names else _missing(base)] += int(power or 1)
    return tuple(exps)


def _missing(base):
    raise KeyError(base)


def model_terms(names, model: str = "quadratic") -> list[str]:
    """Term names (intercept first) of a ``linear``, ``2fi``, ``quadratic`` or ``cubic`` model."""
    if model not in MODELS:
        raise ValueError(f"unknown model '{model}' (known: {', '.join(MODELS)})")
    k = len(names)
    order = MODELS.index(model)
    degree = {0: 1, 1: 2, 2: 2, 3: 3}[order]
    out = [tuple([0] * k)]
    for d in range(1, degree + 1):
        for combo in combinations_with_replacement(range(k), d):
            e = [0] * k
            for i in combo:
                e[i] += 1
            if order == 1 and max(e) > 1:  # 2FI: no squares
                continue
            out.append(tuple(e))
    # hierarchical order: by degree, then main effects in factor order, interactions, powers
    def key(e):
        deg = sum(e)
        pure = max(e) == deg
        return (deg, pure and deg > 1, [-x for x in e])
    out.sort(key=key)
    return [term_name(e, names) for e in out]


def design_matrix(X: np.ndarray, terms, names) -> np.ndarray:
    """Model matrix (n x p) of coded settings ``X`` (n x k) for ``terms``.

    Raises
    ------
    InputError
        When n x p exceeds :data:`MAX_MODEL_ENTRIES` (checked before anything is allocated).
    """
    X = np.atleast_2d(np.asarray(X, dtype=float))
    check_model_size(len(X), len(terms))
    cols = []
    for t in terms:
        e = parse_term(t, names)
        col = np.ones(len(X))
        for j, p in enumerate(e):
            if p:
                col = col * X[:, j] ** p
        cols.append(col)
    return np.column_stack(cols)


def check_model_size(n_runs: int, n_terms: int) -> None:
    """Refuse a model matrix of more than :data:`MAX_MODEL_ENTRIES` entries (runs x terms).

    Parameters
    ----------
    n_runs, n_terms : int
        The matrix's rows (runs) and columns (model terms).

    Raises
    ------
    InputError
        Saying the size, the bound and what to do.
    """
    if n_runs * n_terms > MAX_MODEL_ENTRIES:
        raise InputError(f"the model matrix would have {n_runs:,} runs x {n_terms:,} terms = {n_runs * n_terms:,} "
                         f"entries, over the bound of {MAX_MODEL_ENTRIES:,} (runs x terms); use fewer factors or "
                         f"a smaller model (analysis.model linear or 2fi)")


def contains(parent: str, child: str, names) -> bool:
    """True when ``parent`` is a lower-order term contained in ``child`` (hierarchy)."""
    a, b = parse_term(parent, names), parse_term(child, names)
    return a != b and any(a) and all(x <= y for x, y in zip(a, b))


def aliased_terms(M: np.ndarray, terms) -> list[str]:
    """Terms whose columns are linear combinations of earlier ones (a singular design).

    Column ``j`` is aliased when its residual, after projecting it on the columns
    kept before it, has a norm of at most ``1e-8 * max(1, max|M|) * n``.  That is
    the tolerance of the rank test this replaces (``numpy.linalg.matrix_rank`` of
    ``[kept columns, column j]``, one SVD a term), and the answer is the same on
    designs, whose kept columns are well conditioned; here it takes O(n p rank) in
    all.  One Householder QR of ``M`` answers when no diagonal element of R is
    at or below the tolerance (none is aliased; an aliased column's noise could
    only make later diagonals smaller, never hide one).  Otherwise the columns are
    orthogonalized in order: blocks of them are projected off the kept ones twice
    (for stability) and factored by a QR; a block with a column at or below the
    tolerance is redone column by column, so that the noise left of an aliased
    column never becomes a direction that later columns are projected on.

    Parameters
    ----------
    M : ndarray (n x p)
        Model matrix, one column a term, in hierarchical order.
    terms : sequence of str
        The columns' names.

    Returns
    -------
    list of str
        The aliased terms, in order.
    """
    M = np.asarray(M, dtype=float)
    n, p = M.shape
    tol = 1e-8 * max(1.0, float(np.abs(M).max(initial=0.0))) * n
    if p <= n and np.all(np.abs(np.diag(scipy.linalg.qr(M, mode="r", check_finite=False)[0])) > tol):
        return []
    Q = np.empty((n, min(n, p)), order="F")  # the kept columns, orthonormal; contiguous by column
    rank, out = 0, []
    for start in range(0, p, _BLOCK):
        W = np.array(M[:, start:start + _BLOCK], order="F")
        W -= Q[:, :rank] @ (Q[:, :rank].T @ W)
        live = np.linalg.norm(W, axis=0) > tol  # a projection only shrinks a column: the others are aliased
        W[:, live] -= Q[:, :rank] @ (Q[:, :rank].T @ W[:, live])
        b = W.shape[1]
        if live.all() and rank + b <= n:
            Qb, R = scipy.linalg.qr(W, mode="economic", check_finite=False)
            if np.all(np.abs(np.diag(R)) > tol):
                Q[:, rank:rank + b] = Qb
                rank += b
                continue
        kept = _orthogonalize_columns(W, np.flatnonzero(live), Q, rank, tol)
        out += [terms[start + i] for i in range(b) if i not in kept]
        rank += len(kept)
    return out


def _orthogonalize_columns(W: np.ndarray, cols, Q: np.ndarray, rank: int, tol: float) -> set[int]:
    """Append to ``Q[:, rank:]`` those columns ``cols`` of ``W`` (already orthogonal to ``Q[:, :rank]``) whose
    residual on the ones appended before them exceeds ``tol``; the indices appended."""
    first, kept = rank, set()
    for i in cols:
        w = W[:, i]
        for _ in range(2):
            w -= Q[:, first:rank] @ (Q[:, first:rank].T @ w)
        norm = float(np.linalg.norm(w))
        if norm > tol and rank < Q.shape[1]:
            Q[:, rank] = w / norm
            rank += 1
            kept.add(int(i))
    return kept
