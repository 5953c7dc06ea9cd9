"""Planner parameters: names, defaults, ranges, and the tuned-parameter file.

Every planner takes the same parameter set; each method reads the entries it
needs and reports the full effective set in its result.  The names ``k_att``,
``k_rep``, ``step``, ``rho0``, ``w1``, ``w2`` and ``sense_radius`` are fixed:
campaigns and tuned-parameter files use them.
"""
from __future__ import annotations

import math
from pathlib import Path
from typing import Any, Mapping

import yaml

from .errors import PlanInputError, read_input

#: name -> (default, lower bound, lower bound inclusive, upper bound, description)
PARAMS: dict[str, tuple[float, float, bool, float, str]] = {
    "k_att": (30.0, 0.0, False, math.inf, "attractive gain"),
    "k_rep": (18.0, 0.0, True, math.inf, "repulsive gain"),
    "step": (0.7, 0.0, False, 50.0, "base step length, m"),
    "rho0": (4.0, 0.0, False, 50.0, "obstacle influence distance, m"),
    "w1": (0.4, 0.0, True, math.inf, "APFA* weight of the path cost g + potential"),
    "w2": (0.6, 0.0, True, math.inf, "APFA* weight of the heuristic h"),
    "sense_radius": (1.5, 0.0, False, 20.0, "radius for the obstacle density, m"),
    "vss_min": (0.5, 0.0, False, 100.0, "step scale in the densest clutter"),
    "vss_max": (2.0, 0.0, False, 100.0, "step scale in open space"),
    "density_ref": (0.25, 0.0, False, 1.0, "density at which the step reaches vss_min"),
    "max_pitch_deg": (45.0, 0.0, False, 90.0, "maximum pitch angle, degrees"),
    "max_turn_deg": (90.0, 0.0, False, 180.0, "maximum turning angle, degrees"),
    "raise_pitch": (1.0, 0.0, True, 1.0, "1: raise the lower point of too steep segments"),
    "apf_max_iter": (6000.0, 1.0, True, 1e7, "APF iteration limit"),
    "apf_window": (40.0, 2.0, True, 1e6, "APF stagnation window, iterations"),
    "apf_max_escapes": (4.0, 0.0, True, 1000.0, "APF random escapes before giving up"),
    "apf_escape_steps": (12.0, 1.0, True, 1e5, "APF steps per random escape"),
    "seed": (0.0, 0.0, True, 2.0**31, "seed of the APF escape directions and of OMPL's sampling"),
    "energy_turn_weight": (1.0, 0.0, True, math.inf, "energy: metres charged per radian turned"),
    # OMPL's planners (planner.ompl), with OMPL's documented defaults
    "range": (0.0, 0.0, True, 1e3, "RRT-family step, m (0: OMPL's, a fifth of the longest extent)"),
    "goal_bias": (0.05, 0.0, True, 1.0, "RRT* and Informed RRT*: probability of sampling the goal"),
    "rewire_factor": (1.1, 0.0, False, 100.0, "RRT*, Informed RRT*, BIT*: rewiring radius factor"),
    "samples_per_batch": (100.0, 1.0, True, 1e6, "BIT*: samples per batch"),
    "max_nearest_neighbors": (0.0, 0.0, True, 1e4, "PRM*: 0 = its k* rule, else PRM with this k"),
    "max_iterations": (2000.0, 1.0, True, 1e8, "OMPL: planner iterations (the termination by default)"),
    "time_limit_s": (0.0, 0.0, True, 3600.0, "OMPL: a wall-clock budget instead of max_iterations (0: none)"),
    "simplify": (1.0, 0.0, True, 1.0, "OMPL: 1 to simplify the solution (PathSimplifier.simplifyMax)"),
}

DEFAULTS: dict[str, float] = {name: spec[0] for name, spec in PARAMS.items()}


def resolve_params(params: Mapping[str, Any] | None, source: str = "params") -> dict[str, float]:
    """Merge ``params`` over the defaults and validate every entry.

    Parameters
    ----------
    params : mapping or None
        Parameter overrides by name.
    source : str
        Where the parameters came from, used in error messages.

    Returns
    -------
    dict
        The full effective parameter set, every value a float.

    Raises
    ------
    PlanInputError
        For an unknown name, a non-numeric value or a value out of range.
    """
    out = dict(DEFAULTS)
    for name, value in (params or {}).items():
        if name not in PARAMS:
            raise PlanInputError(f"{source}: unknown parameter '{name}' (known: {', '.join(PARAMS)})")
        if isinstance(value, bool):
            value = float(value)
        try:
            v = float(value)
        except OverflowError:  # an integer beyond any float (a YAML 10**400)
            v = math.inf if value > 0 else -math.inf
        except (TypeError, ValueError):
            raise PlanInputError(f"{source}: parameter '{name}' must be a number, got {value!r}") from None
        _, lo, lo_incl, hi, _desc = PARAMS[name]
        if not math.isfinite(v) or v < lo or (v == lo and not lo_incl) or v > hi:
            bound = f"{'>=' if lo_incl else '>'} {lo:g}" + (f" and <= {hi:g}" if math.isfinite(hi) else "")
            shown = f"{v:g}" if isinstance(value, int) else repr(value)
            raise PlanInputError(f"{source}: parameter '{name}' = {shown} is out of range (must be {bound})")
        out[name] = v
    if out["w1"] + out["w2"] <= 0:
        raise PlanInputError(f"{source}: parameters 'w1' and 'w2' cannot both be 0")
    if out["vss_min"] > out["vss_max"]:
        raise PlanInputError(f"{source}: parameter 'vss_min' must not exceed 'vss_max'")
    return out


#: keys under a tuned file's ``params`` that name the planning method (a campaign's categorical factor
#: ``planner`` chose it), not a parameter: :func:`load_method` reads them, :func:`load_params` leaves them out
METHOD_KEYS = ("planner", "method")


def load_method(path: str | Path) -> str | None:
    """The planning method a tuned-parameter file records under ``params`` (``planner`` or ``method``), or None."""
    return _read_params(Path(path))[1]


def load_params(path: str | Path) -> dict[str, float]:
    """Read a tuned-parameter file ``{params: {k_att: ..., ...}}``.

    Other top-level keys (``provenance``, ...) are ignored.  Only planner
    parameter names are kept under ``params``; an unknown name is an error.
    A method named there (``planner: rrtconnect``, see :data:`METHOD_KEYS`) is
    left out (:func:`load_method` reads it).

    Parameters
    ----------
    path : str or Path
        The YAML file.

    Returns
    -------
    dict
        The parameters found in the file (not merged with the defaults).
    """
    params = _read_params(Path(path))[0]
    resolve_params(params, source=f"{path}: params")
    return params


def _read_params(path: Path) -> tuple[dict, str | None]:
    """A tuned file's ``params`` without the method keys, and the method they name (or None)."""
    try:
        data = yaml.safe_load(read_input(path))
    except yaml.YAMLError as exc:
        raise PlanInputError(f"{path}: not valid YAML ({str(exc).splitlines()[0]})") from None
    except RecursionError:
        raise PlanInputError(f"{path}: nested too deeply to read") from None
    if not isinstance(data, dict) or not isinstance(data.get("params"), dict):
        raise PlanInputError(f"{path}: field 'params' is missing or not a mapping")
    params = dict(data["params"])
    named = {k: params.pop(k) for k in METHOD_KEYS if k in params}
    if any(not isinstance(v, str) for v in named.values()) or len(set(named.values())) > 1:
        raise PlanInputError(f"{path}: params: {' and '.join(named)} must name one method (text), got "
                             f"{', '.join(repr(v) for v in named.values())}")
    return params, next(iter(named.values()), None)
