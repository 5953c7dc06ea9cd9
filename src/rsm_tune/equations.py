"""Equations in coded and actual units, and the parts (b0, b, B) of a second-order model.

The actual-units equation is the exact expansion of the coded model, with
``coded_j = (x_j - mid_j) / half_range_j`` substituted into every term and the
products multiplied out; it can hold lower-order terms that the coded model
dropped (without hierarchy).

Canonical analysis: writing the second-order part of the coded model as
``y = b0 + x'b + x'Bx`` (``B_jj`` the square coefficients, ``B_ij`` half the
interaction coefficients), the stationary point is ``x_s = -B^-1 b / 2`` with
``y_s = b0 + x_s'b / 2``; the eigenvalues of ``B`` say its nature: all
negative, a maximum; all positive, a minimum; mixed signs, a saddle; a
(near-)zero eigenvalue, a ridge with no unique stationary point.
"""
from __future__ import annotations

from math import comb

import numpy as np

from .terms import model_terms, parse_term, term_name


def _fmt(v: float) -> str:
    return f"{v:.6g}"


def equation(coefs: dict, lhs: str) -> str:
    """``lhs = b0 + b1 * x1 + ...`` from an ordered mapping term -> coefficient."""
    parts = []
    for t, b in coefs.items():
        body = "" if t == "Intercept" else " * " + t.replace(":", " * ")
        if not parts:
            parts.append(f"{_fmt(b)}{body}")
        else:
            parts.append(f"{'-' if b < 0 else '+'} {_fmt(abs(b))}{body}")
    return f"{lhs} = " + " ".join(parts)


def actual_coefficients(coded: dict, factors) -> dict:
    """Expand a coded model (term -> coefficient) into actual units (term -> coefficient)."""
    names = [f.name for f in factors]
    poly: dict[tuple, float] = {}
    for term, beta in coded.items():
        e = parse_term(term, names)
        acc = {tuple([0] * len(names)): float(beta)}
        for j, p in enumerate(e):
            if not p:
                continue
            m, h = factors[j].mid, factors[j].half_range
            uni = {a: comb(p, a) * (-m) ** (p - a) / h ** p for a in range(p + 1)}
            nxt: dict[tuple, float] = {}
            for exps, c in acc.items():
                for a, u in uni.items():
                    k = list(exps)
                    k[j] += a
                    nxt[tuple(k)] = nxt.get(tuple(k), 0.0) + c * u
            acc = nxt
        for exps, c in acc.items():
            poly[exps] = poly.get(exps, 0.0) + c
    degree = max((sum(e) for e in poly), default=0)
    order = model_terms(names, "cubic" if degree >= 3 else "quadratic")
    rank = {t: i for i, t in enumerate(order)}
    named = {term_name(e, names): c for e, c in poly.items()}
    return dict(sorted(named.items(), key=lambda kv: rank.get(kv[0], len(rank))))


def quadratic_parts(coded: dict, names) -> tuple[float, np.ndarray, np.ndarray] | None:
    """(b0, b, B) of a second-order model, or None when it has no squares or has cubic terms."""
    k = len(names)
    b0, b, B = 0.0, np.zeros(k), np.zeros((k, k))
    has_square = False
    for term, beta in coded.items():
        e = parse_term(term, names)
        deg = sum(e)
        if deg == 0:
            b0 = beta
        elif deg == 1:
            b[e.index(1)] = beta
        elif deg == 2 and max(e) == 2:
            j = e.index(2)
            B[j, j] = beta
            has_square = True
        elif deg == 2:
            i, j = [m for m, v in enumerate(e) if v]
            B[i, j] = B[j, i] = beta / 2.0
        else:
            return None
    return (b0, b, B) if has_square else None
