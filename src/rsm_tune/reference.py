"""Responses relative to a reference on the same flight, and their spread across flights.

A campaign's ``reference`` section is a parameter set over the fixed values
(``{method: astar}``: another planner; or fixed factor values).  A response
with ``ratio_of: path_length`` is, per run, the target's ``path_length``
divided by the reference's ``path_length`` on the same scenario (the same
flight), so that flights of 14 m and 36 m average as one quantity and a limit
such as ``upper: 1.5`` means the same on each.  The reference is planned once
per scenario, as runs of kind ``reference`` in the campaign's store, keyed by
their parameters and scenario (:func:`reference_runs`): the training
scenarios for the design and the confirmation, the held-out ones for the
validation and the tuner comparison.  A reference run that fails is final;
the ratios on its flight are then NaN (no number).  A reference value of zero
or below is refused (:func:`reference_values`, an input error naming the
flight): a ratio over zero is no number, and one over a negative value turns
its goal round (a minimised ratio would seek the longest path).

The target is called with the reference's parameters as with any others, so
nothing here knows what a planner is: a target that takes ``method`` compares
with another method, one that takes only its factors compares with fixed
factor values.
"""
from __future__ import annotations

import numpy as np
import pandas as pd

from .contracts import RunStatus
from .errors import InputError
from .paths import digest, fingerprint
from .runner import run_pending
from .targets import target_params

#: the store's kind of the reference runs
REFERENCE = "reference"


def reference_runs(spec, seeded, scenarios: list[dict]) -> pd.DataFrame:
    """The reference's run table on ``scenarios`` (each ``{"name", ...}``): one keyed run a scenario.

    Parameters
    ----------
    spec : FrozenSpec
        With a ``reference`` section (:class:`rsm_tune.frozen.FrozenSpec`).
    seeded : callable
        A run's params with its seed (:meth:`rsm_tune.runtime.Runtime.seeded`).
    scenarios : list of dict
        The flights (``[{"name": ""}]`` for a campaign without scenarios).

    Returns
    -------
    pandas.DataFrame
        Columns run_id, std_order, run_order, point_type, arm, replicate, scenario, params and key
        (``digest`` of the parameters' fingerprint and the scenario's name).
    """
    rows = []
    for sc in scenarios:
        params = seeded(target_params(spec.fixed, sc, spec.reference), (REFERENCE, sc["name"]))
        key = digest({"point": REFERENCE, "params": fingerprint(params, spec.folder), "scenario": sc["name"]})
        rows.append({"run_id": 0, "std_order": 0, "run_order": 0, "point_type": REFERENCE, "arm": REFERENCE,
                     "replicate": 1, "scenario": sc["name"], "params": params, "key": key})
    return pd.DataFrame(rows)


def run_reference(spec, seeded, store, scenarios: list[dict], executor, quiet: bool = True) -> tuple[int, int]:
    """Make the reference's runs on ``scenarios`` that the store does not hold yet (a failure is final).

    Returns
    -------
    tuple of int
        How many runs were made now, and how many the reference has on these scenarios (0, 0 without a
        reference).
    """
    if spec.reference is None or not scenarios:
        return 0, 0
    table = reference_runs(spec, seeded, scenarios)
    ids = store.ensure_keyed(table, REFERENCE, spec.folder)
    pending = store.pending_runs(dict(zip(ids, table["params"])), REFERENCE, failed=False)
    run_pending(store, pending, spec.spec.target, str(spec.folder), spec.recorded_names, executor,
                spec.spec.timeout_s, spec.spec.retries, quiet=quiet, desc=REFERENCE)
    reference_values(spec, seeded, store, scenarios)  # a reference of zero or below is refused before the analysis
    return len(pending), len(table)


def reference_values(spec, seeded, store, scenarios: list[dict]) -> dict[str, dict[str, float]]:
    """Scenario name -> the reference's value of each response a ratio divides (NaN where its run failed or
    was not made)."""
    if spec.reference is None:
        return {}
    table = reference_runs(spec, seeded, scenarios)
    frame = store.frame(REFERENCE)
    sources = sorted(set(spec.ratios.values()))
    out = {sc: {s: float("nan") for s in sources} for sc in table["scenario"]}
    if frame.empty:
        return out
    ok = frame[frame.key.isin(set(table["key"])) & (frame.status == RunStatus.OK)]
    for row in ok.to_dict("records"):
        out[row["scenario"] or ""] = {s: float(row.get(s, np.nan)) for s in sources}
    _check_positive(spec, out)
    return out


def _check_positive(spec, values: dict[str, dict[str, float]]) -> None:
    """Refuse a reference value of zero or below (module docstring), naming the ratio, the flight and the value."""
    for flight, by_source in values.items():
        for name, source in spec.ratios.items():
            v = by_source.get(source, np.nan)
            if np.isfinite(v) and v <= 0:
                where = f"on flight '{flight}'" if flight else "on its flight"
                raise InputError(f"{spec.path}: responses.{name}.ratio_of: the reference's {source} is {v:g} "
                                 f"{where}; a ratio needs a positive reference value on every flight (over zero it "
                                 f"is no number, over a negative one its goal turns round)")


def with_ratios(spec, frame: pd.DataFrame, reference: dict[str, dict[str, float]]) -> pd.DataFrame:
    """``frame`` (a store's runs) with a column per ratio response: the run's ``ratio_of`` response over the
    reference's on the run's scenario (``reference`` from :func:`reference_values`); NaN where either is
    missing or the reference's is not positive."""
    if not spec.ratios or frame.empty:
        return frame
    frame = frame.copy()
    scen = frame["scenario"].fillna("").astype(str)
    for name, source in spec.ratios.items():
        mine = frame[source] if source in frame else pd.Series(np.nan, index=frame.index)
        ref = scen.map({k: v.get(source, np.nan) for k, v in reference.items()}).astype(float)
        ref = ref.where(ref > 0)  # reference_values refuses the others; a table given directly too
        frame[name] = pd.to_numeric(mine, errors="coerce") / ref
    return frame


def relative_frame(spec, seeded, store, kind: str = "design", scenarios: list[dict] | None = None,
                   keep: bool = True) -> pd.DataFrame:
    """The store's runs of ``kind`` with the ratio responses (against the reference on ``scenarios``, default
    the campaign's training scenarios); ``keep``: as :meth:`rsm_tune.store.Store.frame`'s."""
    frame = store.frame(kind, keep=keep)
    if spec.reference is None:
        return frame
    flights = scenarios if scenarios is not None else (spec.scenarios or [{"name": ""}])
    return with_ratios(spec, frame, reference_values(spec, seeded, store, flights))


def spreads_by(frame: pd.DataFrame, keys: list[str], spreads: dict[str, str]) -> pd.DataFrame:
    """Per group of ``keys`` (a design point and replicate), each spread response: the SD (``ddof=1``) of its
    ``spread_of`` response across the group's rows (its scenarios); NaN for a group of one row."""
    out = frame.groupby(keys, as_index=False).agg(**{name: (source, "std") for name, source in spreads.items()})
    return out


def flight_values(spec, outcomes: list, scenarios: list[dict], reference: dict) -> dict[str, np.ndarray]:
    """Each per-run response's value on each of ``scenarios`` from run ``outcomes`` (``(status, responses)``
    in scenario order), the ratios against ``reference`` (:func:`reference_values`); NaN where the run did
    not succeed."""
    rows = [dict(resp) if status == RunStatus.OK else {} for status, resp in outcomes]
    frame = pd.DataFrame(rows, index=range(len(rows))).assign(scenario=[sc["name"] for sc in scenarios])
    frame = with_ratios(spec, frame, reference)
    return {r: (pd.to_numeric(frame[r], errors="coerce").to_numpy(dtype=float) if r in frame
                else np.full(len(rows), np.nan)) for r in spec.per_run_names}


def suite_means(spec, values: dict[str, np.ndarray]) -> dict[str, float]:
    """Per-run responses' means over the flights where they are known, and each spread response's SD
    (``ddof=1``) of its response across them (two flights or more): one evaluation's responses over a suite."""
    out = {r: float(np.mean(v[np.isfinite(v)])) for r, v in values.items() if np.isfinite(v).any()}
    for name, source in spec.spreads.items():
        v = values.get(source, np.array([]))
        v = v[np.isfinite(v)]
        if len(v) > 1:
            out[name] = float(v.std(ddof=1))
    return out
