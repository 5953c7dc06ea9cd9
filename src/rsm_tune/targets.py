"""Targets (see :class:`rsm_tune.contracts.Target`): importing ``"module:function"``, the parameters of
one run, the checks a target declares, and the seeds of random targets.

A target that is random under a ``seed`` parameter says so with a ``seeded(params) -> bool``
hook (``planner.adapter.evaluate`` does, for OMPL's planners).  A target whose input files name
others (a world its meshes) says which with an ``input_files(key, path) -> [paths]`` hook, and
they enter the hashes by content (:func:`rsm_tune.paths.add_input_files`).  Every run of such a
target then gets its own stable seed, :func:`run_seed` of the campaign's (or
comparison's) seed and the run's identity, unless its parameters already fix
``seed``: replicates differ, and a resumed run gets the seed it had.

A target may describe each scenario (a flight) by named numbers with a ``features(scenario, fixed) ->
{name: float}`` hook (``planner.adapter.evaluate``: a flight's distance, climb, clutter), and a scenario
may give ``features: {name: value}`` itself (those win): :func:`scenario_features`.  rsm_tune knows
features only as named numbers; they are never parameters of a run (:func:`target_params` leaves the
scenario's ``features`` key out).
"""
from __future__ import annotations

import hashlib
import importlib
import json
import math
import sys
from pathlib import Path

from .command import is_command, load_command
from .errors import InputError
from .paths import add_input_digests, add_input_files


def import_target(ref: str, search_dir: Path | str | None = None, label: str = "target"):
    """Import ``module:function`` (with ``search_dir`` on sys.path) and check it is callable; a ``command:``
    reference (:mod:`rsm_tune.command`) is loaded as a program run once a run, its ``cwd`` in ``search_dir``."""
    if is_command(ref):
        try:
            return load_command(ref, search_dir)
        except InputError as exc:
            raise InputError(f"{label}: {str(exc).removeprefix('target: ')}") from None
    mod_name, _, fn_name = ref.partition(":")
    if search_dir is not None and str(search_dir) not in sys.path:
        sys.path.insert(0, str(search_dir))
    try:
        mod = importlib.import_module(mod_name)
    except Exception as exc:  # noqa: BLE001 - any import failure is the user's input
        raise InputError(f"{label}: cannot import module '{mod_name}' ({type(exc).__name__}: {exc})") from None
    fn = getattr(mod, fn_name, None)
    if fn is None:
        raise InputError(f"{label}: module '{mod_name}' has no attribute '{fn_name}'")
    if not callable(fn):
        raise InputError(f"{label}: '{ref}' is not callable")
    if callable(getattr(fn, "input_files", None)):
        add_input_files(fn.input_files)
    if callable(getattr(fn, "input_digests", None)):
        add_input_digests(fn.input_digests)
    return fn


#: a scenario's key that gives its features itself (never a parameter of its runs)
FEATURES = "features"


def _feature_values(values, where: str) -> dict[str, float]:
    """``values`` (a mapping name -> number) checked: text names, finite numbers; an InputError names ``where``."""
    if not isinstance(values, dict):
        raise InputError(f"{where}: expected a mapping of feature names to numbers, got {type(values).__name__}")
    out = {}
    for k, v in values.items():
        if not isinstance(k, str) or not k.strip():
            raise InputError(f"{where}: a feature's name must be text, got {k!r}")
        if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(float(v)):
            raise InputError(f"{where}.{k}: a feature must be a finite number, got {v!r}")
        out[k] = float(v)
    return out


def feature_hook(fn):
    """The target's ``features(scenario, fixed)`` hook, or None when it declares none."""
    hook = getattr(fn, FEATURES, None) if fn is not None else None
    return hook if callable(hook) else None


def scenario_features(target, scenario: dict, fixed: dict, where: str = "scenario") -> dict[str, float]:
    """A scenario's features: the target's ``features(scenario, fixed)`` hook's, then the scenario's own
    ``features`` mapping over them (those win).

    Parameters
    ----------
    target : callable or None
        The target function (None, or one without the hook: the scenario's own features only).
    scenario : dict
        The scenario (its ``name``, its parameters, perhaps ``features``); the hook gets it without
        ``features``.
    fixed : dict
        The campaign's fixed values (paths resolved).
    where : str
        The scenario's place in the file, for errors.

    Returns
    -------
    dict
        Feature name -> float, in the hook's order then the scenario's new ones (empty: no features).

    Raises
    ------
    InputError
        A feature that is not a finite number, or a hook that fails on the scenario, naming ``where``.
    """
    own = _feature_values(scenario[FEATURES], f"{where}.{FEATURES}") if scenario.get(FEATURES) is not None else {}
    hook = feature_hook(target)
    if hook is None:
        return own
    try:
        computed = hook({k: v for k, v in scenario.items() if k != FEATURES}, dict(fixed))
    except Exception as exc:  # noqa: BLE001 - whatever the hook raises is about this scenario's input
        msg = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
        raise InputError(f"{where}: the target's features: {msg}") from None
    return {**_feature_values(computed, f"{where}: the target's features"), **own}


def target_params(fixed: dict, scenario: dict | None = None, point: dict | None = None) -> dict:
    """The parameters of one run: the ``fixed`` values, then the scenario's keys (not its ``name``), then
    the design point's factor values, each overriding the one before."""
    params = dict(fixed)
    params.update({k: v for k, v in (scenario or {}).items() if k not in ("name", FEATURES)})
    params.update(point or {})
    return params


def check_runs(fn, responses, runs, source: str) -> None:
    """Check runs against what a target declares, before any of them runs.

    A target may declare ``response_names`` (every response it returns: an
    unknown response or metric is refused) and ``validate(params)`` (raises on a
    run it cannot make: an unknown method, a missing workshop, a start inside an
    obstacle).  ``runs`` are ``(label, params)`` pairs; each distinct parameter
    set is checked once.

    Raises
    ------
    InputError
        Naming ``source`` and the run's label.
    """
    names = getattr(fn, "response_names", None)
    if names is not None:
        unknown = [r for r in responses if r not in names]
        if unknown:
            raise InputError(f"{source}: '{unknown[0]}' is not among the target's responses "
                             f"(known: {', '.join(sorted(names))})")
    hook = getattr(fn, "validate", None)
    if not callable(hook):
        return
    seen = set()
    for label, params in runs:
        key = json.dumps(params, sort_keys=True, default=str)
        if key in seen:
            continue
        seen.add(key)
        try:
            hook(dict(params))
        except Exception as exc:  # noqa: BLE001 - whatever the hook raises is about this run's input
            msg = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
            raise InputError(f"{source}: {label}: {msg}") from None


def run_seed(base_seed: int, identity) -> int:
    """A stable seed in [0, 2^31): the first 8 hex digits of SHA-256 of the base seed and the run's identity
    (a JSON-serialisable tuple such as ``("design", std_order, replicate, scenario)``)."""
    text = json.dumps([int(base_seed), list(identity)], default=str)
    return int(hashlib.sha256(text.encode()).hexdigest()[:8], 16) % 2 ** 31


def seeding(fn):
    """The target's ``seeded(params)`` hook, or None when it declares none (it is not random)."""
    hook = getattr(fn, "seeded", None)
    return hook if callable(hook) else None


def declared(level_values: dict, values: dict) -> dict:
    """``values`` with each categorical factor's level (its text) as the campaign declared it (``level_values``:
    factor -> {text: level}, :attr:`rsm_tune.frozen.FrozenSpec.level_values`)."""
    return {k: level_values[k].get(str(v), v) if k in level_values else v for k, v in values.items()}


def seeded(hook, params: dict, base_seed: int, identity) -> dict:
    """``params`` with the run's seed (:func:`run_seed`) when ``hook`` says the run is random and the
    parameters do not fix ``seed`` themselves; else ``params`` unchanged."""
    if hook is None or "seed" in params or not hook(dict(params)):
        return params
    return {**params, "seed": run_seed(base_seed, identity)}
