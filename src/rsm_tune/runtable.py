"""The run table of a frozen campaign (:class:`rsm_tune.frozen.FrozenSpec`): its design points in run order,
and each run's params and seed.

Runs (points x replicates) are shuffled together with the design seed when
``randomize`` is on; a point's scenarios run one after another.  An augmented
design's second block follows the first, shuffled within itself with the seed + 1.
"""
from __future__ import annotations

import numpy as np
import pandas as pd

from .frozen import FrozenSpec
from .makedesign import randomized_order
from .paths import digest
from .targets import declared, seeded, target_params


def ordered_points(spec: FrozenSpec, design: pd.DataFrame, seed: int) -> pd.DataFrame:
    """The design's points x replicates in their run order (a seeded shuffle when ``randomize``), one row a
    point and replicate (before scenarios and params): the order :func:`build_runs` runs them in."""
    reps, n = spec.spec.replicates, len(design)
    block = design.iloc[np.tile(np.arange(n), reps)].reset_index(drop=True)  # the design once a replicate
    block["replicate"] = np.repeat(np.arange(1, reps + 1), n)
    block["point_order"] = randomized_order(len(block), spec.spec.design.randomize, seed)
    return block.sort_values("point_order", kind="stable").reset_index(drop=True)


def run_points(spec: FrozenSpec) -> pd.DataFrame:
    """Every design point x replicate in run order (an augmented design's second block after the first)."""
    design, seed = spec.design, spec.spec.design.seed
    if "block" not in design:
        return ordered_points(spec, design, seed)
    return pd.concat([ordered_points(spec, design[design.block == b], seed + b - 1) for b in (1, 2)],
                     ignore_index=True)


def _block_columns(spec: FrozenSpec, hook, design: pd.DataFrame, seed: int) -> dict[str, list]:
    """A block's runs in run order (a design point's scenarios one after another), a column at a time."""
    block = ordered_points(spec, design, seed)
    names = spec.factor_names
    scenarios = spec.scenarios or [{"name": ""}]
    common = [target_params(spec.fixed, sc) for sc in scenarios]  # a run's params: these, then its factor values
    columns = [c for n in names for c in (n, f"{n}_coded")]
    cols = {c: block[c].tolist() for c in ("std_order", "point_type", "replicate", *columns)}
    std_orders, replicates = [int(v) for v in cols["std_order"]], [int(v) for v in cols["replicate"]]
    points: dict = {}  # a design point's settings and each scenario's params, made once for all its replicates
    settings, params = [], []
    for i, (std_order, replicate) in enumerate(zip(std_orders, replicates)):
        key = (std_order, *(cols[c][i] for c in columns))
        made = points.get(key)
        if made is None:
            actual = {f.name: cols[f.name][i] if f.categorical else float(cols[f.name][i]) for f in spec.factors}
            made = points[key] = ([actual[c] if c in actual else float(cols[c][i]) for c in columns],
                                  [declared(spec.level_values, {**fixed, **actual}) for fixed in common])
        settings.append(made[0])
        params += [seeded(hook, dict(base), spec.spec.design.seed, ("design", std_order, replicate, sc["name"]))
                   for sc, base in zip(scenarios, made[1])]
    k = len(scenarios)

    def each(values):  # a point's value for each of its scenarios' runs
        return list(values) if k == 1 else [v for v in values for _ in range(k)]

    out = {"std_order": each(std_orders), "point_type": each(cols["point_type"]), "replicate": each(replicates),
           "scenario": [sc["name"] for sc in scenarios] * len(std_orders)}
    if "block" in block:
        out["block"] = each(int(v) for v in block["block"].tolist())
    out.update((c, each(row[j] for row in settings)) for j, c in enumerate(columns))
    out["params"] = params
    return out


def build_runs(spec: FrozenSpec, hook=None) -> pd.DataFrame:
    """The run table: design point x replicate x scenario, with run order and params (each run's seed where the
    target's ``seeded`` ``hook`` says it is random: :func:`rsm_tune.targets.seeded`).

    An augmented design's block-2 runs carry a ``key`` (their block, standard order,
    replicate and scenario), and their run ids here are provisional: the store gives
    them the next free ids (:func:`rsm_tune.workflow.store_design_runs`), so that no stored run changes.
    """
    design = spec.design
    seed = spec.spec.design.seed
    blocks = [(design, seed)] if "block" not in design else [(design[design.block == b], seed + b - 1) for b in (1, 2)]
    parts = [_block_columns(spec, hook, part, s) for part, s in blocks]
    runs = pd.DataFrame({c: [v for p in parts for v in p[c]] for c in parts[0]})
    runs.insert(0, "run_order", np.arange(1, len(runs) + 1))
    runs.insert(0, "run_id", np.arange(1, len(runs) + 1))
    if "block" in runs:  # block 2 is keyed: the store gives it run ids after every run it holds
        second = runs["block"] == 2
        runs["key"] = None
        runs.loc[second, "key"] = [digest({"block": 2, "std_order": int(r.std_order), "replicate": int(r.replicate),
                                           "scenario": r.scenario}) for r in runs[second].itertuples()]
    return runs
