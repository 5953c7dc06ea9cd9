"""The canonical analysis of a second-order model: :class:`StationaryPoint` (where the fitted surface's gradient
is zero, and what kind of point that is: a maximum, minimum, saddle or ridge) and R rsm's near-stationary
point on a ridge (:func:`near_stationary`).

:func:`rsm_tune.model.fit` makes it of the coded coefficients (:func:`rsm_tune.equations.quadratic_parts`);
a ridge's note names its flat directions in coded units.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .equations import quadratic_parts
from .records import Record, plain

FLAT_RTOL = 1e-8
"""An eigenvalue of B (the canonical analysis) is zero when its size is at most this times the coefficient
scale: the largest size of an eigenvalue of B or of a first-order coefficient (coded units)."""


@dataclass(frozen=True)
class StationaryPoint(Record):
    """Canonical analysis of a second-order model: where its gradient is zero, and what kind of point that is.

    ``nature`` is maximum, minimum, saddle or ridge: an eigenvalue of B at or
    below :data:`FLAT_RTOL` times the coefficient scale counts as zero (it is
    reported as 0), so that a perfect fit's rounding noise makes no stationary
    point far away.  A ridge has no single stationary point: ``coded``,
    ``actual`` and ``predicted`` are None and ``note`` names the directions
    (coded units) along which the fitted surface is flat.  ``inside_region``:
    inside the cube of the factorial levels, or the design's sphere.

    ``eigenvectors`` holds one unit vector (coded units) per eigenvalue, in the
    same order, its largest component positive.  ``ridge`` is R rsm's
    ``canonical()`` threshold (:func:`near_stationary`): when an eigenvalue's
    size is below :data:`RIDGE_THRESHOLD` times the largest, the stationary
    point is far and unstable, and ``ridge`` gives the near-stationary point
    on the ridge (``coded``, ``actual``, ``predicted``) with ``warning``; the
    exact stationary point above is kept as it was.
    """

    coded: dict | None
    actual: dict | None
    predicted: float | None
    eigenvalues: tuple
    nature: str
    inside_region: bool | None
    predicted_model_scale: float | None = None
    note: str | None = None
    eigenvectors: tuple = ()
    ridge: dict | None = None
    warning: str | None = None

    @classmethod
    def of_model(cls, coded: dict, factors, radius: float | None = None, back=None) -> "StationaryPoint | None":
        """The canonical analysis of a model's coded coefficients (see :mod:`rsm_tune.equations`).

        Parameters
        ----------
        coded : dict
            Term name -> coefficient, coded units.
        factors : sequence of Factor
        radius : float, optional
            None for the cube of the factorial levels, else the coded radius of the design's sphere.
        back : callable, optional
            Transforms a prediction back to the response's units.

        Returns
        -------
        StationaryPoint or None
            None when the model has no squares, or cubic terms.
        """
        names = [f.name for f in factors]
        parts = quadratic_parts(coded, names)
        if parts is None:
            return None
        b0, b, B = parts
        eig, vecs = np.linalg.eigh(B)
        vecs = vecs * np.where(vecs[np.abs(vecs).argmax(axis=0), np.arange(len(eig))] < 0, -1.0, 1.0)
        vectors = tuple(tuple(float(v) for v in vecs[:, i]) for i in range(len(eig)))
        scale = max(float(np.abs(eig).max()), float(np.abs(b).max()))
        flat = np.abs(eig) <= FLAT_RTOL * scale
        eig = np.where(flat, 0.0, eig)
        if flat.any():
            return cls(None, None, None, tuple(eig.tolist()), "ridge", None,
                       note=_ridge_note(vecs[:, flat], b, FLAT_RTOL * scale, names), eigenvectors=vectors)
        xs = -0.5 * np.linalg.solve(B, b)
        ys = float(b0 + 0.5 * xs @ b)
        nature = "maximum" if np.all(eig < 0) else "minimum" if np.all(eig > 0) else "saddle"
        inside = bool(np.all(np.abs(xs) <= 1 + 1e-9)) if radius is None else bool(np.linalg.norm(xs) <= radius + 1e-9)
        ridge, warning = near_stationary(b0, b, eig, vecs, factors, back, xs)
        return cls(dict(zip(names, xs.tolist())), {f.name: float(f.decode(x)) for f, x in zip(factors, xs)},
                   float(back(np.array([ys]))[0]) if back else ys, tuple(eig.tolist()), nature, inside, ys,
                   eigenvectors=vectors, ridge=ridge, warning=warning)

    def to_dict(self) -> dict:
        out = {"coded": plain(self.coded), "actual": plain(self.actual), "predicted": plain(self.predicted)}
        if self.predicted_model_scale is not None:  # a ridge has no stationary point to predict at
            out["predicted_model_scale"] = plain(self.predicted_model_scale)
        out.update({"eigenvalues": list(self.eigenvalues), "eigenvectors": plain(self.eigenvectors),
                    "nature": self.nature, "inside_region": self.inside_region})
        if self.note is not None:
            out["note"] = self.note
        if self.ridge is not None:
            out["ridge"] = plain(self.ridge)
            out["warning"] = self.warning
        return out


RIDGE_THRESHOLD = 0.1
"""R rsm's ``canonical(threshold = 0.1 * max.eigen)``: an eigenvalue whose size is below this times the largest
size is taken as zero for the near-stationary point (rsm keeps those at or above the threshold)."""


def near_stationary(b0: float, b: np.ndarray, eig: np.ndarray, vecs: np.ndarray, factors, back, xs: np.ndarray):
    """R rsm's thresholded canonical analysis: ``(ridge, warning)``, or ``(None, None)`` when no eigenvalue is small.

    With ``U*`` and ``L*`` the eigenvectors and eigenvalues at or above the
    threshold, the near-stationary point is ``x* = -1/2 U* L*^-1 U*' b``: the
    point nearest the design centre where the gradient has no component along
    the kept eigenvectors (Lenth, rsm's vignette "Response-surface methods in
    R", technical details of the stationary-ridge section).
    """
    threshold = RIDGE_THRESHOLD * float(np.abs(eig).max())
    active = np.abs(eig) >= threshold
    if active.all():
        return None, None
    U = vecs[:, active]
    x = -0.5 * U @ ((U.T @ b) / eig[active])
    y = float(b0 + b @ x + x @ ((vecs * eig) @ vecs.T) @ x)  # the fitted surface there (its whole B)
    names = [f.name for f in factors]
    ridge = {"threshold": threshold, "eigenvalues": [float(e) if a else 0.0 for e, a in zip(eig, active)],
             "coded": dict(zip(names, x.tolist())), "actual": {f.name: float(f.decode(v)) for f, v in zip(factors, x)},
             "predicted": float(back(np.array([y]))[0]) if back else y, "predicted_model_scale": y}
    small = ", ".join(f"{e:.4g}" for e in eig[~active])
    where = ", ".join(f"{n} = {v:.4g}" for n, v in zip(names, x))
    warning = (f"near-stationary ridge: eigenvalue(s) {small} below {RIDGE_THRESHOLD:g} x the largest |eigenvalue| "
               f"({threshold / RIDGE_THRESHOLD:.4g}), as R rsm's canonical() takes them; the stationary point lies "
               f"{np.linalg.norm(xs):.3g} coded units from the centre and is unstable; the nearest point on the "
               f"ridge is {where} (coded)")
    return ridge, warning


def _ridge_note(V: np.ndarray, b: np.ndarray, tol: float, names) -> str:
    """What a ridge reads: the flat directions (the columns of ``V``, orthonormal) and whether it slopes there."""
    k, d = V.shape
    sloped = bool(np.any(np.abs(V.T @ b) > tol))
    if d == k:
        return ("no stationary point (the fitted surface has no curvature in any direction: it is a plane)" if sloped
                else "no unique stationary point (the fitted surface is flat in every direction)")
    where = " and ".join(_combination(r, names) for r in _echelon(V.T))
    if sloped:
        return f"no stationary point (the fitted surface has no curvature along {where}, in coded units, and slopes)"
    return f"no unique stationary point (the fitted surface is flat along {where}, in coded units)"


def _echelon(A: np.ndarray) -> np.ndarray:
    """The reduced row echelon form of ``A`` (full row rank): a basis of its row space that does not depend
    on which basis ``A`` was (eigenvectors of a repeated eigenvalue are any basis of their space)."""
    A = np.array(A, dtype=float)
    row = 0
    for col in range(A.shape[1]):
        if row == len(A):
            break
        piv = row + int(np.argmax(np.abs(A[row:, col])))
        if abs(A[piv, col]) < 1e-6:
            continue
        A[[row, piv]] = A[[piv, row]]
        A[row] /= A[row, col]
        others = np.arange(len(A)) != row
        A[others] -= np.outer(A[others, col], A[row])
        row += 1
    return A


def _combination(coefs: np.ndarray, names) -> str:
    """``x1 - 0.5 x2`` from the coefficients of a direction (its leading one 1)."""
    out = ""
    for c, n in zip(coefs, names):
        if abs(c) < 1e-6:
            continue
        size = "" if abs(abs(c) - 1) < 1e-6 else f"{abs(c):.3g} "
        out += (f"{'-' if c < 0 else ''}{size}{n}" if not out else f" {'-' if c < 0 else '+'} {size}{n}")
    return out
