"""The tuned-parameter file, DIR/tuned.yaml: the optimum's parameters and where they came from.

``params`` are the factor values at the optimum plus the fixed values that are
the target's own parameters (``rsm-tune plan --params`` loads them);
``provenance`` names the campaign and its hash, the campaign's other fixed
values (``fixed``: the method, the workshop, run settings; file paths relative
to the campaign's folder, so that ``rsm-tune export`` knows the method), when
the results were made, the desirability, the predictions and, when it was made
at this point, the confirmation.  With a gain schedule (:mod:`rsm_tune.schedule`) a ``schedule`` section
follows: ``{features: [names], grid: {name: [5 floats]}, table: [{features, params, desirability}]}``, the
gains at each grid point of the flights' features (``params`` the single optimum's, for any flight).
"""
from __future__ import annotations

import os
from pathlib import Path

import yaml

from .errors import InputError
from .frozen import content_hash
from .optimum import same_point

#: fixed settings that are never planner/target parameters when the target does not say which are
RUN_SETTINGS = {"timing_repeats", "repeats", "resolution", "timeout_s"}


def target_parameter_names(target) -> list[str] | None:
    """The target's ``parameter_names`` attribute (sorted), or None when it has none or cannot be imported
    (``target()`` imports it: :meth:`rsm_tune.runtime.Runtime.target`)."""
    try:
        names = getattr(target(), "parameter_names", None)
    except InputError:
        return None
    return None if names is None else sorted(names)


def tuned_params(spec, point: dict, names=None, target=None) -> dict:
    """The factor values plus the fixed values that are target parameters (not paths or run settings).

    A target may declare its parameter names as an attribute ``parameter_names``
    (``names``: given, or found by importing the target, ``target()``, when it is given); otherwise numeric
    fixed values not in :data:`RUN_SETTINGS` are kept.  ``spec`` is the campaign's
    :class:`rsm_tune.frozen.FrozenSpec`.
    """
    if names is None and target is not None:
        names = target_parameter_names(target)
    params = {}
    for k, v in spec.fixed.items():
        if names is not None:
            keep = k in names
        else:
            keep = isinstance(v, (int, float)) and not isinstance(v, bool) and k not in RUN_SETTINGS
        if keep:
            params[k] = v
    levels = spec.level_values  # a level as declared: text, or the number it was
    params.update({k: levels[k].get(str(v), v) if k in levels else float(v) for k, v in point.items()})
    return params


def other_fixed(spec, params: dict) -> dict:
    """The campaign's fixed values that are not in ``params``, absolute paths written relative to its folder."""
    out = {}
    for k, v in spec.fixed.items():
        if k in params:
            continue
        if isinstance(v, str) and os.path.isabs(v):
            try:
                v = Path(os.path.relpath(v, spec.folder)).as_posix()
            except ValueError:  # another drive (Windows): the name alone, never the checkout's path
                v = Path(v).name
        out[k] = v
    return out


def tuned_text(spec, optimum, confirmation=None, date: str | None = None,
               names=None, target=None) -> str:
    """The text of DIR/tuned.yaml: ``params`` and ``provenance``.

    ``date`` is when the results were made (the last stored run's finish time),
    so that the file's text depends on the results only.  Numbers are written
    with :data:`TUNED_DIGITS` significant digits (the optimum itself is not rounded).  ``names`` and
    ``target``: see :func:`tuned_params`.
    """
    best = optimum.best
    params = tuned_params(spec, best.factors_actual, names, target)
    data = {
        "params": params,
        "provenance": {
            "campaign": spec.name, "campaign_hash": content_hash(spec),
            "fixed": other_fixed(spec, params),
            "date": date,
            "desirability": best.desirability["overall"],
            "predicted": {k: {"mean": v["mean"], "pi": v["pi"]} for k, v in best.predicted.items()},
            "confirmation": None if confirmation is None else {
                "passed": confirmation.passed, "runs": confirmation.runs,
                "responses": {k: v.to_dict() for k, v in confirmation.responses.items()}},
        },
    }
    if optimum.schedule is not None:  # the planner's reader relies on exactly these three keys
        data["schedule"] = optimum.schedule.to_dict(held=False)
    return yaml.safe_dump(_rounded(data), sort_keys=False)


#: significant digits of the numbers written to tuned.yaml: enough for any planner setting, and no float
#: noise (3.9999999999999996 is written 4.0)
TUNED_DIGITS = 10


def _rounded(value):
    """``value`` with every float, in nested dicts and lists, rounded to :data:`TUNED_DIGITS` significant digits."""
    if isinstance(value, float):
        return float(f"{value:.{TUNED_DIGITS}g}")
    if isinstance(value, dict):
        return {k: _rounded(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_rounded(v) for v in value]
    return value


def confirms(confirmation, optimum, factors=None) -> bool:
    """True when ``confirmation`` (a Confirmation, or None) was made at ``optimum``'s best point (within
    :data:`rsm_tune.optimum.POINT_TOL` coded units of each of ``factors``)."""
    if not confirmation:
        return False
    return same_point(confirmation.point, optimum.best.factors_actual, factors)
