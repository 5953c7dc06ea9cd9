"""The campaign file's pydantic models: what ``load_campaign`` validates (see :mod:`rsm_tune.campaign`).

This module holds the whole file (:class:`CampaignSpec`), its ``scenarios`` (:class:`ScenarioSpec`) and the
checks across its sections (:func:`check_derived`: ratios, spreads, POEs and limits on every flight); the
sections are in :mod:`rsm_tune.factorspec` (factors, reserved names), :mod:`rsm_tune.designspec` (the
design and its augmentation) and :mod:`rsm_tune.responsespec` (responses, analysis, optimize, claims,
confirm).

Whole-number fields (``replicates``, ``seed``, ``runs``, ...) are strict: ``true`` or ``3.0`` is no count.
"""
from __future__ import annotations

import math
from typing import Any, Optional

from pydantic import BaseModel, ConfigDict, Field, StrictInt, model_validator

from .command import TargetRef
from .design import design_size
from .designspec import DesignSpec
from .errors import InputError, excerpt
from .factorspec import RESERVED_NAMES, AnyFactorSpec, _check_name  # noqa: F401 - RESERVED_NAMES: frozen.py's
from .heldout import ValidationSpec
from .makedesign import optimal_runs
from .region import parse_constraint
from .responsespec import AnalysisSpec, ClaimSpec, ConfirmSpec, OptimizeSpec, ResponseSpec
from .specfile import RunSections


class ScenarioSpec(BaseModel):
    model_config = ConfigDict(extra="allow")
    name: str

    @model_validator(mode="after")
    def _features(self):
        """A scenario's own ``features`` are a mapping of names to finite numbers (never a run's parameter)."""
        feats = (self.model_extra or {}).get("features")
        if feats is None:
            return self
        if not isinstance(feats, dict) or not feats:
            raise ValueError("features: a mapping of feature names to numbers, e.g. {distance_m: 12.5}")
        for k, v in feats.items():
            if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
                raise ValueError(f"features.{k}: a feature must be a finite number, got {v!r}")
            _check_name(str(k))
        return self


class CampaignSpec(RunSections):
    name: str
    target: TargetRef
    description: str = ""
    fixed: dict[str, Any] = Field(default_factory=dict)
    factors: list[AnyFactorSpec] = Field(min_length=1)
    design: DesignSpec = Field(default_factory=DesignSpec)
    replicates: StrictInt = Field(default=1, ge=1)
    scenarios: list[ScenarioSpec] = Field(default_factory=list)
    responses: list[ResponseSpec] = Field(min_length=1)
    analysis: AnalysisSpec = Field(default_factory=AnalysisSpec)
    optimize: Optional[OptimizeSpec] = None
    confirm: Optional[ConfirmSpec] = None
    claims: list[ClaimSpec] = Field(default_factory=list)
    validation: Optional[ValidationSpec] = None
    reference: Optional[dict[str, Any]] = None  # parameters over the fixed values: the runs the ratios divide by
    provenance: dict[str, Any] = Field(default_factory=dict)  # written by `rsm-tune recentre`: where it came from
    output: str = "output"

    def _categorical_options(self) -> None:
        """optimize.fixed holds a categorical factor at one of its levels (text), a numeric one at a number;
        optimize.ranges are for numeric factors."""
        kinds = {f.name: f for f in self.factors}
        for k, v in self.optimize.fixed.items():
            f = kinds[k]
            if f.categorical and str(v) not in f.texts:
                raise ValueError(f"optimize.fixed.{k}: unknown level {excerpt(v)} (levels: {', '.join(f.texts)})")
            if not f.categorical and isinstance(v, str):
                raise ValueError(f"optimize.fixed.{k}: a numeric factor is fixed at a number, got {excerpt(v)}")
        for k in self.optimize.ranges:
            if kinds[k].categorical:
                raise ValueError(f"optimize.ranges.{k}: '{k}' is categorical (fix it at a level in optimize.fixed)")

    @model_validator(mode="after")
    def _derived(self):
        check_derived(self)
        return self

    @model_validator(mode="after")
    def _unique(self):
        for label, items in (("factors", self.factors), ("responses", self.responses),
                             ("scenarios", self.scenarios)):
            seen = set()
            for i, it in enumerate(items):
                if it.name in seen:
                    raise ValueError(f"{label}[{i}]: duplicate name '{it.name}'")
                seen.add(it.name)
        clash = {f.name for f in self.factors} & {r.name for r in self.responses}
        if clash:
            raise ValueError(f"responses: '{sorted(clash)[0]}' is also a factor name")
        if ":" not in self.target:
            raise ValueError("target: must be 'module:function'")
        if self.optimize:
            names, responses = {f.name for f in self.factors}, {r.name for r in self.responses}
            for label, keys, known in (("ranges", self.optimize.ranges, names), ("fixed", self.optimize.fixed, names),
                                       ("goals", self.optimize.goals, responses)):
                for k in keys:
                    if k not in known:
                        raise ValueError(f"optimize.{label}: unknown {'response' if label == 'goals' else 'factor'} "
                                         f"'{k}' (known: {', '.join(sorted(known))})")
            self._categorical_options()
            for k, (a, b) in self.optimize.ranges.items():
                f = next(f for f in self.factors if f.name == k)
                if b < f.low or a > f.high:
                    raise ValueError(f"optimize.ranges.{k}: [{a:g}, {b:g}] lies outside the factor's "
                                     f"[{f.low:g}, {f.high:g}]")
        names, responses = {f.name for f in self.factors}, {r.name for r in self.responses}
        for i, cl in enumerate(self.claims):
            where = f"claims[{i}]"
            if cl.response not in responses:
                raise ValueError(f"{where}.response: unknown response '{cl.response}'")
            for k in [cl.factor, *cl.at]:
                if k not in names:
                    raise ValueError(f"{where}: unknown factor '{k}' (known: {', '.join(sorted(names))})")
            if any(f.categorical for f in self.factors if f.name == cl.factor):
                raise ValueError(f"{where}.factor: '{cl.factor}' is categorical; a claim is about a numeric factor")
            if cl.from_ == cl.to:
                raise ValueError(f"{where}: from and to are the same ({cl.to:g})")
        d = self.design
        numeric = [f.name for f in self.factors if not f.categorical]
        cats = [len(f.levels) for f in self.factors if f.categorical]
        for i, text in enumerate(d.constraints):
            try:
                parse_constraint(text, numeric, f"design.constraints[{i}]")
            except InputError as exc:
                raise ValueError(str(exc) + ("; a constraint is over the numeric factors" if cats else "")) from None
        if not numeric:
            raise ValueError("factors: a design needs at least one numeric factor besides the categorical ones")
        if cats and d.augment is not None:
            raise ValueError("design.augment: a design with categorical factors cannot be augmented (into a CCD "
                             "or optimally)")
        try:
            n = (design_size(d.type, len(numeric), d.levels, d.center, d.generators, d.resolution) * math.prod(cats)
                 if d.type != "optimal" else d.runs or optimal_runs(
                     len(numeric), d.model or ("quadratic" if self.analysis.model == "suggested"
                                               else self.analysis.model), d.replicates_for_lack_of_fit or 0, cats))
        except InputError as exc:
            raise ValueError(str(exc)) from None
        if d.augment is not None:
            n += d.augment.runs if d.augment.to == "optimal" else 2 * len(self.factors) + d.augment.center
        total = n * self.replicates * max(1, len(self.scenarios))
        if total > self.max_runs:
            raise ValueError(f"design: {total:,} runs exceed max_runs = {self.max_runs:,} (a {self.design.type} "
                             f"design in {len(self.factors)} factors, x {self.replicates} replicate(s) x "
                             f"{max(1, len(self.scenarios))} scenario(s)); raise max_runs to allow it")
        return self


# ---- responses relative to a reference, and spreads across scenarios (see rsm_tune.reference) ----

def check_derived(spec: CampaignSpec) -> None:
    """Check the derived responses: each ``ratio_of`` names a response the target returns (not a derived one)
    and needs the ``reference``; each ``spread_of`` names a declared per-run response and needs two scenarios
    or more, averaged; a ``reference`` serves at least one ratio.

    Raises
    ------
    ValueError
        Naming the field (pydantic turns it into the file's InputError).
    """
    derived = {r.name for r in spec.responses if r.ratio_of or r.spread_of}
    factors = {f.name for f in spec.factors}
    for i, r in enumerate(spec.responses):
        where = f"responses[{i}]"
        if r.ratio_of and r.spread_of:
            raise ValueError(f"{where}: give ratio_of or spread_of, not both")
        if r.ratio_of is not None:
            if spec.reference is None:
                raise ValueError(f"{where}.ratio_of: a ratio needs a reference section (the parameters of the "
                                 "runs it divides by, e.g. reference: {{method: astar}})")
            if r.ratio_of in derived or r.ratio_of in factors or r.ratio_of == r.name:
                raise ValueError(f"{where}.ratio_of: '{r.ratio_of}' must be a response the target returns, "
                                 "not a factor, a derived response or the ratio itself")
            _check_name(r.ratio_of)
        if r.spread_of is not None:
            _check_spread(spec, r, where)
        _check_noise(spec, r, where)
    if spec.reference is not None and not any(r.ratio_of for r in spec.responses):
        raise ValueError("reference: no response has ratio_of, so nothing is taken relative to the reference")


def analysis_scenarios(spec: CampaignSpec) -> str:
    """How the flights enter the fit: ``analysis.scenarios``, else its old spelling ``average_scenarios``."""
    a = spec.analysis
    return a.scenarios or ("mean" if a.average_scenarios else "all")


def _check_noise(spec: CampaignSpec, r: ResponseSpec, where: str) -> None:
    """A ``poe_of`` names a declared per-run response and needs the features model; ``over`` other than
    ``mean`` needs two flights or more and a limit to hold; a schedule needs the features model."""
    features = analysis_scenarios(spec) == "features"
    if r.poe_of is not None:
        plain = {x.name for x in spec.responses if not (x.spread_of or x.poe_of)}
        if r.poe_of not in plain:
            raise ValueError(f"{where}.poe_of: '{r.poe_of}' is not a declared per-run response (a POE is of one "
                             f"of: {', '.join(sorted(plain))})")
        if r.ratio_of or r.spread_of:
            raise ValueError(f"{where}: give one of ratio_of, spread_of and poe_of")
        if not features:
            raise ValueError(f"{where}.poe_of: a propagation of error needs the features model "
                             "(analysis: {scenarios: features})")
        if r.transform != "none" or next(x for x in spec.responses if x.name == r.poe_of).transform != "none":
            raise ValueError(f"{where}.poe_of: the POE is of an untransformed response and is not transformed "
                             "itself (its square is the polynomial the optimiser searches)")
    if r.spread_of is not None and features:
        raise ValueError(f"{where}.spread_of: a spread across the flights is of their mean per design point; the "
                         "features model keeps each flight a row (its propagation of error is poe_of)")
    if r.over != "mean":
        if len(spec.scenarios) < 2:
            raise ValueError(f"{where}.over: limits on every flight need two scenarios or more; this campaign "
                             f"has {len(spec.scenarios)}")
        if r.spread_of or r.poe_of:
            raise ValueError(f"{where}.over: a spread or a POE has one value per design point, not one per flight")
        if r.goal == "none" or (r.lower is None and r.upper is None):
            raise ValueError(f"{where}.over: '{r.over}' holds the response's limits on the flights; give it a goal "
                             "with lower or upper")
    if spec.optimize is not None and spec.optimize.schedule and not features:
        raise ValueError("optimize.schedule: a gain schedule needs the features model (analysis: {scenarios: "
                         "features})")


def _check_spread(spec: CampaignSpec, r: ResponseSpec, where: str) -> None:
    names = {x.name for x in spec.responses}
    spreads = {x.name for x in spec.responses if x.spread_of}
    if r.spread_of not in names or r.spread_of in spreads:
        raise ValueError(f"{where}.spread_of: '{r.spread_of}' is not a declared response (a spread is of one "
                         f"of: {', '.join(sorted(names - spreads))})")
    if len(spec.scenarios) < 2:
        raise ValueError(f"{where}.spread_of: a spread across scenarios needs two scenarios or more; this "
                         f"campaign has {len(spec.scenarios)}")

