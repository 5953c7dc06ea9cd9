"""``lhs-gp``: a Latin hypercube, Gaussian-process surrogates, the optimum of their desirability, one confirmation.

``budget - 1`` points of a seeded Latin hypercube (``scipy.stats.qmc``) in the
factor box are evaluated; each goal's response gets a Gaussian process
(scikit-learn) on the coded factors, on the response's transformed scale when
the campaign gives a transform: a constant times a Matern kernel (nu = 2.5)
with one length scale per factor, and a near-zero noise (``alpha`` 1e-8 on the
normalised response) because the target is deterministic; the kernel's
hyper-parameters are fitted by maximum likelihood with 5 seeded restarts.  The
desirability of the GP means is maximised over 4,096 Sobol points (seeded) and
the evaluated points, the best 8 polished by L-BFGS-B in the box; the winner is
evaluated once more (the confirmation, the last evaluation of the budget) and
is the method's answer, with the D observed there.
"""
from __future__ import annotations

import importlib.util
import warnings

import numpy as np
from scipy import optimize as sopt
from scipy.stats import qmc

from ..errors import InputError
from ..transforms import backward, forward
from ._base import Problem, Tuned

NO_SKLEARN = "method lhs-gp needs scikit-learn: pip install 'rsm-tune[tuners]'"


def fit_gp(X: np.ndarray, y: np.ndarray, seed: int = 0):
    """A Gaussian process on coded points ``X`` (n x k) with the kernel of the module docstring."""
    try:
        from sklearn.gaussian_process import GaussianProcessRegressor
        from sklearn.gaussian_process.kernels import ConstantKernel, Matern
    except ImportError:
        raise InputError(NO_SKLEARN) from None
    from sklearn.exceptions import ConvergenceWarning

    k = X.shape[1]
    kernel = ConstantKernel(1.0, (1e-3, 1e5)) * Matern(length_scale=np.ones(k), length_scale_bounds=(1e-2, 1e3),
                                                       nu=2.5)
    gp = GaussianProcessRegressor(kernel=kernel, alpha=1e-8, normalize_y=True, n_restarts_optimizer=5,
                                  random_state=seed)
    with warnings.catch_warnings():  # a hyper-parameter at its bound is not the user's to act on
        warnings.simplefilter("ignore", ConvergenceWarning)
        return gp.fit(X, y)


class _Surrogate:
    """Each goal's GP, and the desirability (with its tie-break) of their means at coded points."""

    def __init__(self, problem: Problem, coded: np.ndarray, evals, seed: int):
        self.problem = problem
        transforms = dict(problem.campaign.transforms)  # logit:LO:HI
        self.models = {}
        for g in problem.goals:
            rows = [i for i, e in enumerate(evals) if g.response in e.means and not e.failed]
            if len(rows) < 2:
                raise InputError(f"lhs-gp: fewer than 2 successful evaluations of '{g.response}' to fit a surrogate")
            t = transforms.get(g.response, "none")
            y = forward(t)(np.array([evals[i].means[g.response] for i in rows]))
            self.models[g.response] = (fit_gp(coded[rows], y, seed), backward(t) if t != "none" else None)

    def means(self, Z: np.ndarray) -> dict:
        out = {}
        for r, (gp, back) in self.models.items():
            m = gp.predict(np.atleast_2d(Z))
            out[r] = back(m) if back else m
        return out

    def score(self, Z: np.ndarray) -> np.ndarray:
        m = self.means(Z)
        return np.array([self.problem.value({r: v[i] for r, v in m.items()}, tie=True) for i in range(len(Z))])


def check(campaign, budget: int, features=None) -> None:
    """Refuse a budget below 3 evaluations (2 to fit, 1 to confirm), or a missing scikit-learn, before any run."""
    if budget < 3:
        raise InputError(f"budget: lhs-gp needs at least 3 evaluations, got {budget}")
    if importlib.util.find_spec("sklearn") is None:
        raise InputError(NO_SKLEARN)


def tune(problem: Problem, budget: int, seed: int) -> Tuned:
    """The surrogate's answer within ``budget`` evaluations (see the module docstring)."""
    check(problem.campaign, budget)
    k = len(problem.names)
    n = budget - 1
    low, high = problem.low, problem.high
    X = qmc.scale(qmc.LatinHypercube(d=k, seed=seed).random(n), low, high)
    evals = problem.evaluate_many([problem.point(x) for x in X], "lhs-gp", seed)
    if problem.all_failed(evals):  # nothing to fit a surrogate to: the failure, not a later symptom of it
        return problem.failed_answer(evals)
    coded = 2 * (X - low) / (high - low) - 1
    surrogate = _Surrogate(problem, coded, evals, seed)
    cand = np.vstack([2 * qmc.Sobol(d=k, seed=seed).random(4096) - 1, coded])
    scores = surrogate.score(cand)
    best_z, best_s = cand[int(np.argmax(scores))], float(scores.max())
    for z0 in cand[np.argsort(-scores)[:8]]:
        res = sopt.minimize(lambda z: -surrogate.score(z[None, :])[0], z0, method="L-BFGS-B",
                            bounds=[(-1.0, 1.0)] * k, options={"maxiter": 100})
        if -res.fun > best_s:
            best_z, best_s = np.clip(res.x, -1, 1), float(-res.fun)
    point = problem.point(low + (best_z + 1) * (high - low) / 2)
    confirmed = problem.evaluate(point, "lhs-gp", seed, n)
    return Tuned(point, budget, confirmed.desirability, tuple(evals) + (confirmed,))
