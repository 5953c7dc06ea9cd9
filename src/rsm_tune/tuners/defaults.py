"""``defaults``: the target's own defaults (no factor value set); uses no budget.

It is evaluated once on the training scenarios, for its training desirability,
outside the budget.
"""
from __future__ import annotations

from ._base import Problem, Tuned


def tune(problem: Problem, budget: int, seed: int) -> Tuned:
    e = problem.evaluate({}, "defaults", 0, 0)
    if problem.all_failed([e]):
        return problem.failed_answer([e], calls=0)
    return Tuned({}, 0, e.desirability, (e,), note="the defaults of the target: no budget")
