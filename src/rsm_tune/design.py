"""Experimental designs: central composite, Box-Behnken, factorials, fractional factorials, Plackett-Burman.

This is the only module that calls pyDOE3.  Every design function returns a
DataFrame with one row per design point in standard order (factorial points,
then axial points, then centre points, as Design-Expert lists them):
``std_order``, ``point_type``, each factor in actual units, and
``<factor>_coded``.  Coding: ``coded = (x - mid) / half_range`` with ``mid``
and ``half_range`` taken from the factorial levels ``low`` and ``high``.

CCD alphas: ``rotatable`` = (2^k)^(1/4), ``orthogonal`` (pyDOE3's: Box and
Hunter's alpha for orthogonal blocking of the factorial and axial parts,
sqrt(k (1 + n_a0 / 2k) / (1 + n_f0 / 2^k)) with n_f0 and n_a0 the centre points
in each part), ``face`` = 1 (three levels), ``spherical`` =
sqrt(k), ``practical`` = k^(1/4), or a number.  pyDOE3 offers rotatable,
orthogonal and face-centred designs; the others are made by scaling its axial
points.

Screening designs (two levels, +-1, with optional centre points): ``factorial``
(2^k), ``fracfact`` (2^(k-p), by pyDOE3 generators such as ``"a b c abc"``, whose
words name the base factors a, b, c, ... and give one column per factor, or by the
smallest design of a ``resolution``) and ``pb`` (Plackett-Burman, the smallest
multiple of 4 runs above k).  :func:`rsm_tune.aliases.alias_structure` lists which
effects a two-level design confounds; :func:`rsm_tune.makedesign.axial_block` is the second block that
augments a two-level factorial into a central composite design.

The factors are :mod:`rsm_tune.factors`'s; a campaign's design (the type dispatched, discrete factors
moved to allowed values, categorical factors crossed, optimal designs and augmentation) is
:mod:`rsm_tune.makedesign`'s.
"""
from __future__ import annotations

import math

import numpy as np
import pandas as pd

from .errors import InputError
from .factors import Factor


def _pydoe3():
    """pyDOE3, imported on first use: it imports scipy.stats (most of a second), which only building a
    design needs, not ``--help``, a missing file or ``rsm-tune plan``."""
    import pyDOE3

    return pyDOE3


ALPHAS = ("rotatable", "orthogonal", "face", "spherical", "practical")


def split_center(center, k: int | None = None) -> tuple[int, int]:
    """Centre points as (in the factorial part, in the axial part)."""
    if isinstance(center, (list, tuple)):
        if len(center) != 2:
            raise InputError("design.center: give a number or a pair [factorial, axial]")
        return int(center[0]), int(center[1])
    n = int(center)
    return n - n // 2, n // 2


def alpha_value(k: int, alpha, center=(4, 4)) -> float:
    """The axial distance for ``k`` factors (see the module docstring)."""
    if isinstance(alpha, (int, float)) and not isinstance(alpha, bool):
        if alpha <= 0:
            raise InputError(f"design.alpha: must be positive, got {alpha}")
        return float(alpha)
    if alpha == "rotatable":
        return (2.0 ** k) ** 0.25
    if alpha == "face":
        return 1.0
    if alpha == "spherical":
        return math.sqrt(k)
    if alpha == "practical":
        return k ** 0.25
    if alpha == "orthogonal":
        d = _pydoe3().ccdesign(k, center=split_center(center), alpha="orthogonal", face="ccc")
        return float(np.abs(d).max())
    raise InputError(f"design.alpha: unknown alpha '{alpha}' (known: {', '.join(ALPHAS)} or a number)")


def design_frame(coded: np.ndarray, types: list[str], factors: list[Factor]) -> pd.DataFrame:
    columns = {"std_order": np.arange(1, len(coded) + 1), "point_type": types}
    columns.update({f.name: (list(f.decode(coded[:, j])) if f.categorical else f.decode(coded[:, j]))
                    for j, f in enumerate(factors)})
    columns.update({f"{f.name}_coded": coded[:, j] + 0.0 for j, f in enumerate(factors)})
    return pd.DataFrame(columns)


def _classify(coded: np.ndarray) -> list[str]:
    nz = (np.abs(coded) > 1e-12).sum(axis=1)
    k = coded.shape[1]
    return ["center" if n == 0 else "axial" if n == 1 and k > 1 else "factorial" for n in nz]


def _standard_order(coded: np.ndarray) -> np.ndarray:
    """Factorial points, axial points, centre points (stable within each group)."""
    rank = {"factorial": 0, "axial": 1, "center": 2}
    types = _classify(coded)
    order = sorted(range(len(coded)), key=lambda i: rank[types[i]])
    return coded[order]


def ccd(factors: list[Factor], alpha="rotatable", center=6) -> pd.DataFrame:
    """Central composite design.

    Parameters
    ----------
    factors : list of Factor
    alpha : str or float
        ``rotatable``, ``orthogonal``, ``face``, ``spherical``, ``practical`` or a number.
    center : int or (int, int)
        Total centre points, or (in the factorial part, in the axial part).

    Returns
    -------
    DataFrame
        2^k + 2k + centre rows.
    """
    k = len(factors)
    if k < 2:
        raise InputError("factors: a central composite design needs at least 2 factors")
    c = split_center(center)
    if alpha == "face":
        d = _pydoe3().ccdesign(k, center=c, alpha="orthogonal", face="ccf")
    elif alpha == "orthogonal":
        d = _pydoe3().ccdesign(k, center=c, alpha="orthogonal", face="ccc")
    else:
        a = alpha_value(k, alpha, c)
        d = _pydoe3().ccdesign(k, center=c, alpha="rotatable", face="ccc")
        axial = (np.abs(d) > 1e-12).sum(axis=1) == 1
        d[axial] = np.sign(d[axial]) * a
    d = _standard_order(np.asarray(d, dtype=float))
    return design_frame(d, _classify(d), factors)


def bbd(factors: list[Factor], center=3) -> pd.DataFrame:
    """Box-Behnken design (at least 3 factors) with ``center`` centre points."""
    k = len(factors)
    if k < 3:
        raise InputError("factors: a Box-Behnken design needs at least 3 factors")
    d = np.asarray(_pydoe3().bbdesign(k, center=int(center)), dtype=float)
    d = _standard_order(d)
    types = ["center" if t == "center" else "edge" for t in _classify(d)]
    return design_frame(d, types, factors)


def factorial(factors: list[Factor], levels: int = 2, center: int = 0) -> pd.DataFrame:
    """Full factorial at 2 levels (+-1) or 3 levels (-1, 0, 1), plus optional centre points."""
    k = len(factors)
    if levels == 2:
        d = np.asarray(_pydoe3().ff2n(k), dtype=float)
    elif levels == 3:
        d = np.asarray(_pydoe3().fullfact([3] * k), dtype=float) - 1.0
    else:
        raise InputError(f"design.levels: must be 2 or 3, got {levels}")
    if center:
        d = np.vstack([d, np.zeros((int(center), k))])
    types = ["center" if not np.any(row) else "factorial" for row in d]
    return design_frame(d, types, factors)


def _with_center(d: np.ndarray, center: int, factors: list[Factor]) -> pd.DataFrame:
    d = np.asarray(d, dtype=float)
    if center:
        d = np.vstack([d, np.zeros((int(center), d.shape[1]))])
    return design_frame(d, ["center" if not np.any(row) else "factorial" for row in d], factors)


def fracfact(factors: list[Factor], generators: str | None = None, resolution: int | None = None,
             center: int = 0) -> pd.DataFrame:
    """Two-level fractional factorial 2^(k-p) with ``center`` centre points.

    Parameters
    ----------
    factors : list of Factor
    generators : str, optional
        pyDOE3's generator string, one word per factor: ``"a b c abc"`` is the
        2^(4-1) design with D = ABC.  Upper-case letters are accepted.
    resolution : int, optional
        Instead of generators: the smallest design of this resolution (3 to 5 or more).
    center : int
        Centre points.

    Returns
    -------
    DataFrame
    """
    k = len(factors)
    if (generators is None) == (resolution is None):
        raise InputError("design: a fracfact design needs either generators or resolution (not both)")
    if generators is not None:
        words = str(generators).lower().split()
        if len(words) != k:
            raise InputError(f"design.generators: {len(words)} word(s) for {k} factors; give one word per factor")
        bad = [w for w in words if not w.lstrip("+-").isalpha()]
        if bad:
            raise InputError(f"design.generators: '{bad[0]}' is not a word of factor letters (such as abc)")
        base = sorted({ch for w in words for ch in w.lstrip("+-")})
        singles = {w.lstrip("+-") for w in words if len(w.lstrip("+-")) == 1}
        if set(base) - singles:
            raise InputError(f"design.generators: '{sorted(set(base) - singles)[0]}' is used in a generator but "
                             "is not itself one of the base factors (give it a word of its own)")
        d = _pydoe3().fracfact(" ".join(words))
    else:
        if not 3 <= int(resolution) <= k:
            raise InputError(f"design.resolution: must be from 3 to the number of factors ({k}), got {resolution}")
        try:
            d = _pydoe3().fracfact_by_res(k, int(resolution))
        except ValueError:
            raise InputError(f"design.resolution: pyDOE3 builds no fraction of resolution {resolution} in {k} "
                             "factors; give generators instead (such as 'a b c d abcd')") from None
    return _with_center(d, center, factors)


def pb(factors: list[Factor], center: int = 0) -> pd.DataFrame:
    """Plackett-Burman screening design (the smallest multiple of 4 runs above k) with centre points."""
    return _with_center(_pydoe3().pbdesign(len(factors)), center, factors)


def design_size(kind: str, k: int, levels: int = 2, center=None, generators: str | None = None,
                resolution: int | None = None) -> int:
    """How many runs a design of ``kind`` in ``k`` factors has (the screening fractions are built to count)."""
    if center is None:
        center = {"ccd": 6, "bbd": 3}.get(kind, 0)
    c = sum(center) if isinstance(center, (list, tuple)) else int(center)
    if kind == "ccd":
        return 2 ** k + 2 * k + c
    if kind == "bbd":
        return 2 * k * (k - 1) + c
    if kind == "fracfact":
        return len(fracfact([Factor(f"x{i}", -1, 1) for i in range(k)], generators, resolution)) + c
    if kind == "pb":
        return len(_pydoe3().pbdesign(k)) + c
    return levels ** k + c
