"""``tpe``: Optuna's TPESampler (seeded), maximising the same desirability, ``budget`` trials.

The study lives in ``DIR/optuna.sqlite`` (one study per seed and set of goals with their limits: a study's
values are desirabilities under those goals, so changed goals start a new study), so an
interrupted comparison resumes: finished trials are kept, and a trial that was
under way is finished first, its evaluation reusing the runs already stored
(only the run in flight at the interruption runs again).  The trials an
earlier call finished are evaluated again from their stored runs, so that a
re-run reuses (and counts) every run the first one made.  The best trial is
the answer (ties broken as for random search).
"""
from __future__ import annotations

import importlib.util

from ..errors import InputError
from ..paths import digest
from ._base import Problem, Tuned

NO_OPTUNA = "method tpe needs optuna: pip install 'rsm-tune[tuners]'"


def check(campaign, budget: int, features=None) -> None:
    """Refuse a missing optuna before any run (any budget of 1 or more will do)."""
    if importlib.util.find_spec("optuna") is None:
        raise InputError(NO_OPTUNA)


def tune(problem: Problem, budget: int, seed: int) -> Tuned:
    """Ask and tell ``budget`` trials of a seeded TPE study stored beside the problem's run store."""
    try:
        import optuna
        from optuna.distributions import FloatDistribution
        from optuna.trial import TrialState
    except ImportError:
        raise InputError(NO_OPTUNA) from None
    optuna.logging.set_verbosity(optuna.logging.WARNING)
    storage = f"sqlite:///{problem.store.folder / 'optuna.sqlite'}"
    goals = digest([g.to_dict() for g in problem.goals])[:12]  # a study's values are D under these goals only
    study = optuna.create_study(study_name=f"tpe-seed-{seed}-{goals}", storage=storage, direction="maximize",
                                sampler=optuna.samplers.TPESampler(seed=seed), load_if_exists=True)
    dists = {f.name: FloatDistribution(f.low, f.high) for f in problem.factors}
    evals = {}

    def complete() -> list:
        return study.get_trials(deepcopy=False, states=(TrialState.COMPLETE,))

    def run(number: int, params: dict) -> None:
        e = problem.evaluate(problem.point([params[n] for n in problem.names]), "tpe", seed, number)
        evals[number] = e
        study.tell(number, problem.score(e))

    for t in study.get_trials(deepcopy=False, states=(TrialState.RUNNING,)):
        # interrupted mid-evaluation: finish it (its stored runs are reused), unless the budget is spent
        if len(complete()) >= budget or set(t.params) != set(dists):
            study.tell(t.number, state=TrialState.FAIL)
        else:
            run(t.number, t.params)
    while len(complete()) < budget:
        trial = study.ask(dists)
        run(trial.number, trial.params)
    done = complete()
    for t in done:  # trials an earlier call finished: their runs are stored, reused (and counted so)
        if t.number not in evals:
            evals[t.number] = problem.evaluate(problem.point([t.params[n] for n in problem.names]), "tpe", seed,
                                               t.number)
    best = max(done, key=lambda t: (t.value, -t.number))
    if problem.all_failed(list(evals.values())):
        return problem.failed_answer([evals[t.number] for t in done])
    point = problem.point([best.params[n] for n in problem.names])
    return Tuned(point, len(done), evals[best.number].desirability, tuple(evals[t.number] for t in done))
