"""The function campaigns call: ``target: planner.adapter:evaluate``."""
from __future__ import annotations

import statistics
from typing import Any

from .core import plan
from .params import PARAMS

RUN_KEYS = {"workshop", "method", "start", "goal", "timing_repeats", "resolution"}


def evaluate(params: dict[str, Any]) -> dict[str, float]:
    """Plan once (or ``timing_repeats`` times) and return every metric as a float.

    Parameters
    ----------
    params : dict
        Planner parameters plus ``workshop`` (a path), ``method``, optionally
        ``start``, ``goal``, ``resolution`` and ``timing_repeats``.

    Returns
    -------
    dict
        Every metric of :func:`planner.plan` as a float (violations as
        ``violations_<name>`` and their total as ``violations``), with
        ``path_length`` = length_m and ``runtime`` = the median runtime_s.

    Raises
    ------
    RuntimeError
        When the planner finds no path; the message names the status.
    """
    unknown = set(params) - RUN_KEYS - set(PARAMS)
    if unknown:
        raise ValueError(f"unknown parameter(s): {', '.join(sorted(unknown))}")
    if "workshop" not in params:
        raise ValueError("params: 'workshop' (a path) is required")
    planner_params = {k: v for k, v in params.items() if k in PARAMS}
    repeats = max(1, int(params.get("timing_repeats", 1)))
    runtimes = []
    result = None
    for _ in range(repeats):
        result = plan(params["workshop"], start=params.get("start"), goal=params.get("goal"),
                      method=params.get("method", "apfa"), params=planner_params,
                      resolution=params.get("resolution"))
        if not result.ok:
            raise RuntimeError(f"planner status {result.status}")
        runtimes.append(result.metrics["runtime_s"])
    out: dict[str, float] = {}
    for k, v in result.metrics.items():
        if k == "violations":
            for name, count in v.items():
                out[f"violations_{name}"] = float(count)
            out["violations"] = float(sum(v.values()))
        else:
            out[k] = float(v)
    out["runtime_s"] = float(statistics.median(runtimes))
    out["path_length"] = out["length_m"]
    out["runtime"] = out["runtime_s"]
    return out


#: The planner parameters among evaluate's inputs: rsm-tune writes these into tuned.yaml.
evaluate.parameter_names = frozenset(PARAMS)
