"""Polynomial model terms in coded factors.

A term is an exponent vector over the factors; its name joins the factors
with ``:`` (in the order the factors were given) and writes powers as ``^2``:
``x1``, ``x1:x2``, ``x1^2``, ``x1^2:x2``.  ``Intercept`` is the zero vector.
"""
from __future__ import annotations

from itertools import combinations_with_replacement

import numpy as np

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
    """Model matrix (n x p) of coded settings ``X`` (n x k) for ``terms``."""
    X = np.atleast_2d(np.asarray(X, dtype=float))
    cols = []
    for t in terms:
        e = parse_term(t, names)
        col = np.ones(len(X))
        for j, p in enumerate(e):
            if p:
                col = col * X[:, j] ** p
        cols.append(col)
    return np.column_stack(cols)


def contains(parent: str, child: str, names) -> bool:
    """True when ``parent`` is a lower-order term contained in ``child`` (hierarchy)."""
    a, b = parse_term(parent, names), parse_term(child, names)
    return a != b and any(a) and all(x <= y for x, y in zip(a, b))


def aliased_terms(M: np.ndarray, terms) -> list[str]:
    """Terms whose columns are linear combinations of earlier ones (a singular design)."""
    out = []
    basis = np.zeros((M.shape[0], 0))
    for j, t in enumerate(terms):
        cand = np.column_stack([basis, M[:, j]])
        if np.linalg.matrix_rank(cand, tol=1e-8 * max(1.0, np.abs(M).max()) * M.shape[0]) > basis.shape[1]:
            basis = cand
        else:
            out.append(t)
    return out

