"""``random``: uniform random points in the factor box; the best observed desirability wins."""
from __future__ import annotations

import numpy as np

from ._base import Problem, Tuned


def tune(problem: Problem, budget: int, seed: int) -> Tuned:
    """``budget`` seeded uniform points in ``[low, high]``; the point with the highest observed D
    (ties broken by how far past their limits the min/max goals go)."""
    rng = np.random.default_rng(seed)
    X = rng.uniform(problem.low, problem.high, size=(budget, len(problem.names)))
    evals = problem.evaluate_many([problem.point(x) for x in X], "random", seed)
    if problem.all_failed(evals):
        return problem.failed_answer(evals)
    scores = [problem.score(e) for e in evals]
    best = evals[int(np.argmax(scores))]
    return Tuned(best.point, budget, best.desirability, tuple(evals))
