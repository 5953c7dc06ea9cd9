"""The frozen campaign: what a loaded campaign file says, as plain values, handed down to the modules below.

:class:`FrozenSpec` holds a campaign's parts (its factors, region, responses,
scenarios, design and analysis options) computed once when the file is loaded
(:attr:`rsm_tune.campaign.Campaign.frozen`).  Design, runner, validation,
reference, summary and the statistics receive it, or the parts of it they need,
and read its fields; they never call back up into :mod:`rsm_tune.campaign`.
What depends on the target (its import, its ``seeded`` and ``features`` hooks)
lives in :class:`rsm_tune.runtime.Runtime`, in the loops layer, which hands the
modules below the callables they need (a run's seed, the flights' features).

The functions here derive from a frozen spec what the store and the outputs
keep: :func:`content_hash`, :func:`input_marks`, :func:`named_files`,
:func:`check_estimable` and :func:`checked_features`.
"""
from __future__ import annotations

import os
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from .analysisoptions import AnalysisOptions
from .campaignspec import RESERVED_NAMES
from .command import command_identity
from .errors import InputError
from .factors import Factor
from .paths import digest, file_marks, fingerprint
from .targets import FEATURES, scenario_features
from .terms import aliased_terms, check_model_size, model_matrix, model_terms, reduced_cubic


@dataclass(frozen=True, eq=False)
class FrozenSpec:
    """A loaded campaign's parts, computed once (see :attr:`rsm_tune.campaign.Campaign.frozen`).

    The names are those of :class:`rsm_tune.campaign.Campaign`'s attributes; what
    the campaign computes by a method is a field here: ``design`` (the design
    points in standard order, both blocks), ``base_design`` (the first block),
    ``region_radius`` (the coded radius of a spherical region, or None) and
    ``design_warnings``.  The frames are shared: a reader that changes one copies it first.
    """

    spec: Any  #: the validated :class:`rsm_tune.campaignspec.CampaignSpec`
    path: Path
    folder: Path
    raw: dict
    name: str
    factors: list[Factor]
    factor_names: list[str]
    numeric_factors: list[Factor]
    levels: dict
    level_values: dict
    limits: dict
    fixed: dict
    scenarios: list[dict]
    reference: dict | None
    responses: list
    response_names: list[str]
    ratios: dict
    bounds: dict
    spreads: dict
    poes: dict
    over: dict
    recorded_names: list[str]
    per_run_names: list[str]
    response_units: dict
    transforms: dict  #: each response's name -> its transform (``logit:LO:HI`` for a logit)
    augmentation: Any
    design_model: str
    analysis_model: str
    analysis_options: AnalysisOptions
    constraints: list
    uses_features: bool
    design: pd.DataFrame
    base_design: pd.DataFrame
    region_radius: float | None
    design_warnings: list[str]


def content_hash(spec: FrozenSpec) -> str:
    """Hash of what the runs depend on: target, fixed, factors, design, replicates, scenarios, the responses
    the runs record (``recorded_names``).

    The design enters without its second block (``augmentation``), so that
    an augmented folder still belongs to its campaign file.  Files named in
    ``fixed`` or a scenario enter by their content and
    folders by their path relative to the campaign file (see
    :func:`rsm_tune.paths.fingerprint`), so the hash does not depend on
    where the checkout lives, and a changed workshop changes it.
    """
    s = spec.spec
    keep = {"target": command_identity(s.target, spec.folder), "fixed": fingerprint(spec.fixed, spec.folder),
            "factors": [f.identity() for f in s.factors],
            "design": s.design.identity(), "replicates": s.replicates,
            "scenarios": [fingerprint({k: v for k, v in sc.items() if k != FEATURES}, spec.folder)
                          for sc in spec.scenarios],  # a flight's features do not change its runs
            "responses": sorted(spec.recorded_names)}  # a ratio or spread needs no new design run
    return digest(keep)


def named_files(spec: FrozenSpec) -> list[str]:
    """The files that ``fixed`` and the scenarios name (what enters :func:`content_hash` by content), as
    ``fixed.workshop = workshop.yaml``."""
    out = []
    for where, values in [("fixed", spec.fixed)] + [(f"scenarios[{i}]", s) for i, s in enumerate(spec.scenarios)]:
        for key, mark in fingerprint(values, spec.folder).items():
            if str(mark).startswith("sha256:"):
                out.append(f"{where}.{key} = {Path(os.path.relpath(values[key], spec.folder)).as_posix()}")
    return out


def input_marks(spec: FrozenSpec) -> dict[str, str]:
    """Each input file that ``fixed`` and the scenarios name (and the files they make a run read),
    relative to the campaign's folder, with its digest: what the run store keeps beside the hash."""
    out: dict[str, str] = {}
    for values in [spec.fixed, *spec.scenarios]:
        out.update(file_marks(values, spec.folder))
    return out


def checked_features(spec: FrozenSpec, target, scenarios: list[dict], where: str, cache: dict) -> dict[str, dict]:
    """Scenario name -> its features (:func:`rsm_tune.targets.scenario_features` of ``target``, a callable that
    imports the target), each scenario's computed once (kept in ``cache``, by the scenario's fingerprint).

    Every scenario must have the same feature names; an empty mapping means no features at all.

    Raises
    ------
    InputError
        A feature that is not a number, a hook that fails, or scenarios whose feature names differ.
    """
    fn = None
    out = {}
    for i, sc in enumerate(scenarios):
        key = digest(fingerprint(sc, spec.folder))
        if key not in cache:
            if fn is None:
                fn = target()
            cache[key] = scenario_features(fn, sc, spec.fixed, f"{spec.path}: {where}[{i}] ('{sc['name']}')")
        out[sc["name"]] = cache[key]
    taken = set(spec.factor_names) | set(spec.response_names) | RESERVED_NAMES
    for name, v in out.items():
        bad = sorted(k for k in v if k in taken or k.endswith("_coded") or any(c in k for c in ":^[]"))
        if bad:
            raise InputError(f"{spec.path}: {where}: scenario '{name}': feature '{bad[0]}' is a factor's or "
                             "response's name, a run-table column or holds a model term's character (: ^ [ ])")
    names = [tuple(v) for v in out.values()]
    if names and any(set(n) != set(names[0]) for n in names):
        bad = next(name for name, v in out.items() if set(v) != set(names[0]))
        raise InputError(f"{spec.path}: {where}: scenario '{bad}' has features {', '.join(out[bad]) or 'none'}, "
                         f"scenario '{next(iter(out))}' has {', '.join(names[0]) or 'none'}: every flight needs "
                         "the same features")
    return out


def check_estimable(c: FrozenSpec) -> None:
    """Refuse a design that cannot estimate the campaign's analysis model: too few distinct points, or aliased
    terms (a cubic's are dropped, as the analysis does: :func:`rsm_tune.terms.reduced_cubic`).

    Raises
    ------
    InputError
        Naming the campaign file, the model and what is missing.
    """
    design = c.design
    names, model = c.factor_names, c.analysis_model
    model = "linear" if model == "suggested" else model  # the fit summary picks an order the design estimates
    terms = model_terms(names, model, c.levels)
    coded = design[[f"{n}_coded" for n in names]].to_numpy(dtype=float)
    try:  # the terms' columns: a categorical factor's term has one per level but one
        check_model_size(len(coded), len(terms))
        M, columns, owner = model_matrix(coded, terms, names, c.levels)
    except InputError as exc:
        raise InputError(f"{c.path}: design: {exc}") from None
    bad = aliased_terms(M, columns)
    dropped = reduced_cubic(terms, bad, dict(zip(columns, owner))) if model == "cubic" else []
    if dropped:  # the analysis fits the reduced cubic (model.fit leaves these terms out and says so)
        bad, columns = [], [col for col, t in zip(columns, owner) if t not in dropped]
    distinct = len(np.unique(coded.round(9), axis=0))
    hint = ("; a two-level screen estimates no squares: choose analysis.model linear or 2fi (and augment "
            "it into a CCD for the quadratic)" if c.augmentation is None and model in ("quadratic", "cubic")
            and c.spec.design.type in ("fracfact", "pb", "factorial") and c.spec.design.levels == 2 else "")
    if distinct < len(columns):
        raise InputError(f"{c.path}: design: {distinct} distinct design points are too few for the "
                         f"{model} model, which needs at least {len(columns)}{hint}")
    if bad:
        raise InputError(f"{c.path}: design: cannot estimate the {model} model"
                         + (" of the augmented design" if c.augmentation is not None else "")
                         + f"; aliased terms: {', '.join(bad)}{hint}")
