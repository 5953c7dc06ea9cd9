"""``smac``: SMAC3's Algorithm Configuration facade (random forest, intensification over instances), seeded.

The training flights are SMAC's instances and their features
(:meth:`rsm_tune.runtime.Runtime.flight_features`, the target's ``features`` or
the scenarios' own) its instance features; a trial runs one point on one
flight, and its cost is 1 - that flight's desirability (the per-run goals, with
the same tie-break as the other methods; 1 for a failed flight).  A spread
response (an SD across flights) has no value on one flight, so it does not
enter a trial's cost; it enters the chosen point's training D as for every
method.

The budget is the other methods' in target calls: ``budget`` evaluations of
every training flight, ``budget * flights`` runs.  SMAC gets ``(budget - 1) *
flights`` trials; the incumbent is then evaluated on every training flight
(its runs already made are reused), for the training D every method reports,
within the last evaluation's worth of runs.  ``calls`` is the runs made over
the number of flights, rounded up.  The target is treated as deterministic
(``deterministic=True``): a random target's run gets its seed from its identity
(:func:`rsm_tune.tuners.evaluation_params`, the index a point's order of first
trial), so a point's run on a flight is the same whenever SMAC asks for it.
SMAC's own files go under ``DIR/smac/`` (overwritten on each call: the runs
are in the store, so a re-run asks for the same trials and reuses every one).
"""
from __future__ import annotations

import importlib.util
import math

from ..errors import InputError
from ..paths import digest
from ._base import Problem, Tuned

NO_SMAC = "method smac needs SMAC3: pip install 'rsm-tune[tuners]'"


def check(campaign, budget: int, features=None) -> None:
    """Refuse a missing SMAC3, or a budget without room for SMAC's trials and the incumbent's evaluation."""
    if importlib.util.find_spec("smac") is None:
        raise InputError(NO_SMAC)
    if budget < 2:
        raise InputError(f"budget: smac needs at least 2 evaluations (one for SMAC's trials, one to evaluate its "
                         f"incumbent on every training flight); the budget is {budget}")


def _space(problem: Problem, seed: int):
    from ConfigSpace import ConfigurationSpace, Float

    space = ConfigurationSpace(seed=seed)
    space.add([Float(f.name, (float(f.low), float(f.high))) for f in problem.factors])
    return space


def _forest(scenario, trials: int):
    """The AC facade's own random forest (its ``get_model`` arguments) with two settings that change no tree:
    one process (scikit-learn's default of every core spent a small comparison waiting on joblib's workers;
    the seed fixes the trees), and at most ``trials`` leaves instead of 2**20 (a tree on ``trials`` points never
    has more, and scikit-learn allocated room for a million leaves at every fit: 0.45 s a tree)."""
    from smac.model.random_forest import RandomForest

    return RandomForest(configspace=scenario.configspace, n_trees=10, ratio_features=5.0 / 6.0, min_samples_split=3,
                        min_samples_leaf=3, max_depth=20, bootstrapping=True, log_y=False,
                        instance_features=scenario.instance_features, pca_components=4, seed=scenario.seed, n_jobs=1,
                        max_leaf_nodes=max(2, trials))


def _ordered_parts(scenario):
    """The AC facade's acquisition maximizer and intensifier, each made independent of Python's string hashing.

    SMAC3 2.4.1 builds two lists from sets whose order follows the hash of text (``PYTHONHASHSEED``, random
    per process): the local search's start points (``list(set(configurations))``; a Configuration hashes its
    repr) and the incumbents' common instance keys.  So the same seed gave other configurations in another
    process.  Here both lists are sorted (the start points by their values, the keys by instance and seed),
    which changes nothing else: the same seed now gives the same trials in every process.
    """
    from smac.acquisition.maximizer import LocalAndSortedRandomSearch, LocalSearch
    from smac.intensifier import Intensifier

    class OrderedLocalSearch(LocalSearch):
        def _get_initial_points(self, *args, **kwargs):
            points = super()._get_initial_points(*args, **kwargs)
            return sorted(points, key=lambda c: tuple(float(v) for v in c.get_array()))

    class OrderedIntensifier(Intensifier):
        def get_incumbent_instance_seed_budget_keys(self, compare: bool = False):
            keys = super().get_incumbent_instance_seed_budget_keys(compare)
            return sorted(keys, key=lambda k: (str(k.instance), k.seed or 0, k.budget or 0.0))

    maximizer = LocalAndSortedRandomSearch(scenario.configspace, seed=scenario.seed)
    maximizer._local_search = OrderedLocalSearch(configspace=scenario.configspace, seed=scenario.seed)
    return maximizer, OrderedIntensifier(scenario=scenario, max_config_calls=2000, max_incumbents=10)


def _instances(problem: Problem) -> tuple[list[str], dict | None]:
    """SMAC's instances (the training flights' names, made unique strings) and their features (None without)."""
    names = [sc["name"] or f"flight-{i + 1}" for i, sc in enumerate(problem.scenarios)]
    feats = problem.flight_features() if problem.campaign.scenarios else {}
    if not feats or not any(feats.values()):
        return names, None
    keys = list(next(iter(feats.values())))
    return names, {n: [float(feats[sc["name"]][k]) for k in keys] for n, sc in zip(names, problem.scenarios)}


def tune(problem: Problem, budget: int, seed: int) -> Tuned:
    """SMAC3's AC facade within ``budget`` evaluations' worth of target calls (see the module docstring)."""
    try:
        from smac import AlgorithmConfigurationFacade, Scenario
    except ImportError:
        raise InputError(NO_SMAC) from None
    check(problem.campaign, budget)
    n = len(problem.scenarios)
    names, features = _instances(problem)
    by_name = dict(zip(names, problem.scenarios))
    index: dict[tuple, int] = {}  # a point's index: its order of first trial (stable under the same seed)
    trials: dict[tuple, object] = {}  # (index, flight) -> its one-flight Evaluation
    tuner_seed = seed  # SMAC calls cost with a seed of its own (0: the target is deterministic to it)

    def cost(config, instance: str, seed: int = 0) -> float:
        point = problem.point([config[k] for k in problem.names])
        i = index.setdefault(tuple(point.values()), len(index))
        trials[i, instance] = e = problem.evaluate_flight(point, by_name[instance], "smac", tuner_seed, i)
        return 1.0 - e.desirability

    goals = digest([g.to_dict() for g in problem.goals])[:12]
    scenario = Scenario(_space(problem, seed), name=f"seed-{seed}-{goals}", deterministic=True,
                        n_trials=(budget - 1) * n, instances=names, instance_features=features, seed=seed,
                        output_directory=problem.store.folder / "smac")
    maximizer, intensifier = _ordered_parts(scenario)
    facade = AlgorithmConfigurationFacade(scenario, cost, model=_forest(scenario, scenario.n_trials),
                                          acquisition_maximizer=maximizer, intensifier=intensifier, overwrite=True,
                                          logging_level=40)
    incumbent = facade.optimize()
    point = problem.point([incumbent[k] for k in problem.names])
    i = index.setdefault(tuple(point.values()), len(index))
    final = problem.evaluate(point, "smac", seed, i)
    made = set(trials) | {(i, name) for name in names}
    calls = math.ceil(len(made) / n)
    if problem.all_failed([final]) and all(e.failed for e in trials.values()):
        return problem.failed_answer([final], calls)
    return Tuned(point, calls, final.desirability, (final,),
                 note=f"SMAC3 AC facade: {len(trials)} trials over {n} training flights as instances")
