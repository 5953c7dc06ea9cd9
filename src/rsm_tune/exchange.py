"""The point exchange of optimal designs: Cook and Nachtsheim's modified Fedorov algorithm (:func:`exchange`)
and D-optimal augmentation of runs already made (:func:`augment_exchange`), over a candidate model matrix.

From a seeded start (``p`` random candidates completed by the points of largest prediction
variance), each design point in turn is swapped for the candidate that improves the
criterion most, until a pass changes nothing; of :data:`STARTS` starts the best is
kept.  As in Fedorov's exact designs, a candidate may be chosen more than once.
Criteria (maximised): D ``log det(X'X)``; A ``-trace((X'X)^-1)``; I ``-trace(W (X'X)^-1)``,
with ``W`` the moment matrix of the model over the region.  The candidates and the
design around the exchange are :mod:`rsm_tune.optimal`'s.
"""
from __future__ import annotations

import numpy as np

STARTS = 4


def _value(M: np.ndarray, criterion: str, W: np.ndarray | None) -> float:
    sign, logdet = np.linalg.slogdet(M)
    if sign <= 0 or not np.isfinite(logdet):
        return -np.inf
    if criterion == "D":
        return float(logdet)
    Minv = np.linalg.inv(M)
    return float(-np.trace(Minv if criterion == "A" else W @ Minv))


def _first_max(scores: np.ndarray, tol: float) -> int:
    """The first index whose score lies within ``tol`` of the largest: ties between symmetric candidates are
    broken by their order, not by the last bits of the arithmetic (which differ between machines)."""
    top = np.max(scores)
    return int(np.argmax(scores >= top - tol)) if np.isfinite(top) else int(np.argmax(scores))


def _grow(F: np.ndarray, chosen: list[int], n: int, Minv: np.ndarray) -> list[int]:
    """``chosen`` completed to ``n`` points by the candidate of largest prediction variance ``f' M^-1 f``, each
    added point a rank-one (Sherman-Morrison) update of ``Minv``."""
    chosen = list(chosen)
    d = np.einsum("ij,jk,ik->i", F, Minv, F)
    while len(chosen) < n:
        c = _first_max(d, 1e-12 * max(1.0, float(np.max(d))))
        u = Minv @ F[c]
        g, scale = F @ u, 1.0 + d[c]
        Minv = Minv - np.outer(u, u) / scale
        d = d - g * g / scale
        chosen.append(c)
    return [int(i) for i in chosen]


def _start(F: np.ndarray, n: int, rng) -> list[int]:
    """``p`` random candidates, then the candidate of largest prediction variance until ``n`` points."""
    p = F.shape[1]
    chosen = list(rng.choice(len(F), size=min(p, n), replace=False))
    X = F[chosen]
    return _grow(F, chosen, n, np.linalg.inv(X.T @ X + 1e-6 * np.eye(p)))


class _Exchange:
    """The state of a modified Fedorov exchange: the information matrix's inverse ``Minv`` and, for every
    candidate, ``G = F Minv`` and ``d = f' Minv f`` (and for A and I, ``GW = G W``, ``q = f' Minv W Minv f``
    and the criterion's trace), kept by rank-two (Woodbury) updates at each swap."""

    def __init__(self, F, M, criterion, W):
        p = F.shape[1]
        self.F, self.criterion = F, criterion
        self.W = np.eye(p) if criterion == "A" else W
        singular = not np.isfinite(_value(M, "D", None))
        self.Minv = np.linalg.inv(M + (1e-6 * np.eye(p) if singular else 0.0))
        self.value = float(np.linalg.slogdet(M + (1e-6 * np.eye(p) if singular else 0.0))[1])
        self.G = F @ self.Minv
        self.d = np.einsum("ij,ij->i", self.G, F)
        if criterion != "D":
            self.GW = self.G @ self.W
            self.q = np.einsum("ij,ij->i", self.GW, self.G)
            self.value = -float(np.trace(self.W @ self.Minv))

    def scores(self, i: int):
        """The criterion after swapping candidate ``i`` (a design point) for each candidate, by Fedorov's
        determinant ratio ``(1 - d_i)(1 + d_j) + d_ij^2`` (the point is not removed first, so a saturated
        design, every ``d_i = 1``, can still exchange); and ``d_ij``."""
        dij = self.G @ self.F[i]
        di = self.d[i]
        delta = (1 - di) * (1 + self.d) + dij * dij
        ok = delta > 1e-12
        if self.criterion == "D":
            return np.where(ok, np.log(np.where(ok, delta, 1.0)), -np.inf) + self.value, delta, dij
        awb = self.GW @ self.G[i]
        change = ((di - 1) * self.q - 2 * dij * awb + (1 + self.d) * self.q[i]) / np.where(ok, delta, 1.0)
        return np.where(ok, self.value - change, -np.inf), delta, dij

    def swap(self, i: int, j: int, score: float, dij: np.ndarray) -> None:
        """Candidate ``i`` leaves the design and ``j`` enters it (``score`` the criterion after)."""
        K = np.array([[1 + self.d[j], dij[j]], [dij[j], self.d[i] - 1]])
        A = np.vstack([self.G[j], self.G[i]])  # (Minv f_j, Minv f_i) as rows
        KA = np.linalg.solve(K, A)
        FA = np.column_stack([self.G @ self.F[j], dij])
        self.Minv = self.Minv - A.T @ KA
        self.G = self.G - FA @ KA
        self.d = np.einsum("ij,ij->i", self.G, self.F)
        if self.criterion != "D":
            self.GW = self.GW - FA @ (KA @ self.W)
            self.q = np.einsum("ij,ij->i", self.GW, self.G)
        self.value = float(score)


def _exchange(F: np.ndarray, chosen: list[int], criterion: str, W, M0: np.ndarray | None = None,
              ) -> tuple[list[int], float]:
    """Modified Fedorov passes from ``chosen`` until no swap improves the criterion (of ``M0 + X'X``, ``M0``
    the information of runs already made, or none); the design and its value.

    Each pass starts from the exact inverse (rounding does not accumulate over passes); within a pass each
    swap is a rank-two update, and a point whose candidate was already tried since the last swap is not
    scored again (its scores are the same): a design of thousands of runs on few candidates costs a few
    scorings a candidate, not one a run."""
    chosen = list(chosen)
    base = np.zeros((F.shape[1], F.shape[1])) if M0 is None else M0
    for _ in range(100):
        state = _Exchange(F, base + F[chosen].T @ F[chosen], criterion, W)
        improved, tried = False, set()
        for pos in range(len(chosen)):
            i = chosen[pos]
            if i in tried:
                continue
            scores, delta, dij = state.scores(i)
            j = _first_max(scores, 1e-12 * max(1.0, abs(state.value)))
            if j != i and scores[j] - state.value > 1e-9 * max(1.0, abs(state.value)):
                state.swap(i, j, scores[j], dij)
                chosen[pos], improved, tried = j, True, set()
            else:
                tried.add(i)
        if not improved:
            break
    return chosen, _value(base + F[chosen].T @ F[chosen], criterion, W)


def exchange(F: np.ndarray, n: int, criterion: str = "D", W: np.ndarray | None = None, seed: int = 0,
             starts: int = STARTS) -> list[int]:
    """Indices of ``n`` rows (a row may repeat) of the candidate model matrix ``F`` that optimise ``criterion``.

    Parameters
    ----------
    F : ndarray (N x p)
        The candidates' model matrix.
    n : int
        Design points (at least p, at most N).
    criterion : {"D", "A", "I"}
    W : ndarray (p x p), optional
        The region's moment matrix (the I criterion).
    seed : int
        Seed of the starts: the same seed gives the same design.
    starts : int
        Random starts; the best design is kept (the first of equals).

    Returns
    -------
    list of int
        Sorted row indices.
    """
    rng = np.random.default_rng(seed)
    best, best_value = None, -np.inf
    for _ in range(starts):
        chosen, value = _exchange(F, _start(F, n, rng), criterion, W)
        if value > best_value + 1e-12 * max(1.0, abs(best_value)) or best is None:
            best, best_value = chosen, value
    return sorted(best)


def _augment_start(F: np.ndarray, n: int, M0: np.ndarray, rng) -> list[int]:
    """A seeded random candidate, then the candidate of largest prediction variance given ``M0`` and the
    points chosen so far, until ``n`` points."""
    first = int(rng.integers(len(F)))
    return _grow(F, [first], n, np.linalg.inv(M0 + np.outer(F[first], F[first]) + 1e-6 * np.eye(F.shape[1])))


def augment_exchange(F: np.ndarray, n: int, M0: np.ndarray, seed: int = 0, starts: int = STARTS) -> list[int]:
    """Indices of ``n`` rows (a row may repeat) of the candidate model matrix ``F`` that, added to the runs
    whose information matrix is ``M0``, maximise ``log det(M0 + X'X)``: D-optimal augmentation.

    Parameters
    ----------
    F : ndarray (N x p)
        The candidates' model matrix.
    n : int
        Runs to add (at least 1).
    M0 : ndarray (p x p)
        ``X0'X0`` of the runs already made (singular where they cannot estimate the model alone).
    seed : int
        Seed of the starts: the same seed gives the same runs.
    starts : int
        Random starts; the best is kept (the first of equals).

    Returns
    -------
    list of int
        Sorted row indices.
    """
    rng = np.random.default_rng(seed)
    found = [_exchange(F, _augment_start(F, n, M0, rng), "D", None, M0) for _ in range(starts)]
    top = max(value for _, value in found)
    return sorted(next(chosen for chosen, value in found if value >= top - 1e-12 * max(1.0, abs(top))))
