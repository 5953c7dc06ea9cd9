"""The campaign file's pydantic models: what ``load_campaign`` validates (see :mod:`rsm_tune.campaign`).

Whole-number fields (``replicates``, ``seed``, ``runs``, ...) are strict: ``true`` or ``3.0`` is no count.
"""
from __future__ import annotations

import math
from typing import Annotated, Any, ClassVar, Literal, Optional, Union

from pydantic import BaseModel, ConfigDict, Discriminator, Field, StrictInt, Tag, field_validator, model_validator

from .command import TargetRef
from .design import ALPHAS, design_size
from .errors import InputError, excerpt
from .factors import MAX_LEVELS, span_error
from .goals import GoalKind, parse_goal
from .heldout import ValidationSpec
from .makedesign import optimal_runs
from .region import parse_constraint
from .specfile import RunSections, Seed, Strict
from .transforms import logit_bounds, parse_transform

#: column names of the run table and the model's own words: no factor or response may take them
RESERVED_NAMES = {"run_id", "std_order", "run_order", "point_type", "replicate", "scenario", "status", "error",
                  "params", "kind", "arm", "key", "coded", "actual", "responses", "started", "finished",
                  "duration", "duration_s", "worker", "attempts", "block", "Intercept"}


def _check_name(v: str) -> str:
    if not v or v != v.strip():
        raise ValueError(f"name {excerpt(v)}: must be non-empty, without leading or trailing spaces")
    bad = [c for c in (":", "^", "[", "]", "\0") if c in v]
    if bad:
        raise ValueError(f"name {excerpt(v)}: '{bad[0]}' is reserved (model terms are written x:y, x^2 and c[1])")
    if v in RESERVED_NAMES or v.endswith("_coded"):
        raise ValueError(f"name {excerpt(v)} is reserved (a run-table column); choose another")
    return v


def _finite(v, what: str = "value"):
    if v is not None and not math.isfinite(v):
        raise ValueError(f"{what} must be a finite number, got {v}")
    return v


class FactorSpec(Strict):
    """A factor's factorial levels ``low`` and ``high``; ``min`` and ``max`` are hard limits (a gain that must
    stay positive, say) that ``rsm-tune recentre`` clips new ranges to and a steepest path stops at."""

    model_config = ConfigDict(extra="forbid", populate_by_name=True)
    name: str
    low: float
    high: float
    symbol: str = ""
    units: str = ""
    min_: Optional[float] = Field(default=None, alias="min")
    max_: Optional[float] = Field(default=None, alias="max")
    step: Optional[float] = None  # a discrete factor: the allowed values are low, low + step, ..., high
    values: Optional[list[float]] = None  # a discrete factor: its allowed values (low and high default to the ends)
    categorical: ClassVar[bool] = False

    _name = field_validator("name")(classmethod(lambda cls, v: _check_name(v)))

    @model_validator(mode="before")
    @classmethod
    def _levels_from_values(cls, data):
        vals = data.get("values") if isinstance(data, dict) else None
        if isinstance(vals, list) and vals and all(isinstance(v, (int, float)) and not isinstance(v, bool)
                                                   for v in vals):
            data = {"low": min(vals), "high": max(vals), **data}
        return data

    @model_validator(mode="after")
    def _ordered(self):
        for what, v in (("low", self.low), ("high", self.high), ("min", self.min_), ("max", self.max_)):
            _finite(v, what)
        self._discrete()
        if self.low >= self.high:
            raise ValueError(f"low >= high ({self.low:g} >= {self.high:g})")
        if (why := span_error(self.low, self.high)) is not None:
            raise ValueError(why)
        if self.min_ is not None and self.min_ > self.low:
            raise ValueError(f"min {self.min_:g} lies above low {self.low:g}")
        if self.max_ is not None and self.max_ < self.high:
            raise ValueError(f"max {self.max_:g} lies below high {self.high:g}")
        return self

    def _discrete(self) -> None:
        if self.step is not None and self.values is not None:
            raise ValueError("give step or values, not both")
        if self.step is not None:
            _finite(self.step, "step")
            n = (self.high - self.low) / self.step if self.step > 0 else -1
            if self.step <= 0 or abs(n - round(n)) > 1e-9 * max(1.0, n):
                raise ValueError(f"step {self.step:g} must be positive and divide high - low "
                                 f"({self.high - self.low:g}) into whole steps")
            if n > 10_000:
                raise ValueError(f"step {self.step:g} gives {round(n) + 1:,} allowed values (at most 10,001)")
        if self.values is not None:
            for v in self.values:
                _finite(v, "values")
            if len(set(self.values)) < 2:
                raise ValueError("values: give at least two distinct allowed values")
            if len(set(self.values)) < len(self.values):  # by value: 1 and 1.0 are one allowed value
                seen = [v for i, v in enumerate(self.values) if v in self.values[:i]]
                raise ValueError(f"values: duplicate allowed value {seen[0]:g} (each value once; 1 and 1.0 are one)")

    def allowed(self) -> tuple | None:
        """A discrete factor's allowed values (ascending), or None (a continuous factor)."""
        if self.step is not None:
            n = round((self.high - self.low) / self.step)
            return tuple(float(self.low + i * self.step) for i in range(n + 1))
        return None if self.values is None else tuple(sorted({float(v) for v in self.values}))

    def identity(self) -> dict:
        """What the runs depend on (the hard limits do not enter a campaign's hash, nor unset discrete levels)."""
        out = self.model_dump(exclude={"min_", "max_"})
        for k in ("step", "values"):
            if out[k] is None:
                del out[k]
        return out


#: the longest text of a categorical factor's level, and the largest number one may be
MAX_LEVEL_TEXT = 100
MAX_LEVEL_NUMBER = 1e15


class CategoricalFactorSpec(Strict):
    """A categorical factor: its ``levels`` (text or numbers, at least two, distinct as text), passed to the
    target as the factor's value, each as it was declared (``[1, 2]`` as the numbers 1 and 2); the model, the
    tables and the stored runs name a level by its text (:attr:`texts`) and code the levels with effect
    (sum-to-zero) contrasts (:mod:`rsm_tune.terms`)."""

    name: str
    levels: list[Union[str, int, float]] = Field(min_length=2, max_length=MAX_LEVELS)
    symbol: str = ""
    units: str = ""

    _name = field_validator("name")(classmethod(lambda cls, v: _check_name(v)))

    @field_validator("levels", mode="after")
    @classmethod
    def _distinct(cls, v):
        if any(isinstance(x, bool) for x in v):
            raise ValueError("a level is text (or a number), not true/false")
        if any(isinstance(x, (int, float)) and not (abs(x) <= MAX_LEVEL_NUMBER) for x in v):
            raise ValueError(f"a level that is a number must be finite and at most {MAX_LEVEL_NUMBER:g} in size")
        text = [str(x) for x in v]
        if any(not t.strip() for t in text):
            raise ValueError("a level must be non-empty text")
        if any(len(t) > MAX_LEVEL_TEXT or not t.isprintable() for t in text):
            raise ValueError(f"a level is one line of at most {MAX_LEVEL_TEXT} printable characters (it names a "
                             "model term and a column value)")
        if len(set(text)) < len(text):
            raise ValueError(f"duplicate level '{next(t for t in text if text.count(t) > 1)}'")
        numbers = [x for x in v if isinstance(x, (int, float))]
        if len(set(numbers)) < len(numbers):  # by value: 1 and 1.0 are one level, though their text differs
            twice = next(x for i, x in enumerate(numbers) if x in numbers[:i])
            raise ValueError(f"duplicate level {twice!r}: the levels "
                             f"{', '.join(repr(x) for x in numbers if x == twice)} are one number")
        return v  # as declared: a number stays a number for the target (text names it everywhere else)

    @property
    def texts(self) -> list[str]:
        """The levels as text, the names the model, the tables and the stored runs give them."""
        return [str(x) for x in self.levels]

    categorical: ClassVar[bool] = True
    min_: ClassVar[None] = None
    max_: ClassVar[None] = None

    def allowed(self) -> None:
        return None

    def identity(self) -> dict:
        return self.model_dump()


def _factor_kind(v) -> str:
    return "categorical-factor" if isinstance(v, dict) and "levels" in v else "numeric-factor"


#: a factor: categorical when it has ``levels``, else numeric (the tags are left out of error messages)
AnyFactorSpec = Annotated[Union[Annotated[FactorSpec, Tag("numeric-factor")],
                                Annotated[CategoricalFactorSpec, Tag("categorical-factor")]],
                          Discriminator(_factor_kind)]


class AugmentSpec(Strict):
    """A second block: a two-level factorial augmented into a central composite design (``to: ccd``), or
    ``runs`` points added D-optimally for ``model`` to any design's (``to: optimal``, seeded)."""

    to: Literal["ccd", "optimal"] = "ccd"
    alpha: Union[float, str] = "rotatable"
    center: StrictInt = Field(default=2, ge=0, le=1000)
    runs: Optional[StrictInt] = Field(default=None, ge=1, le=10_000)  # optimal: the points added
    model: Optional[Literal["linear", "2fi", "quadratic", "cubic"]] = None  # optimal: default quadratic
    seed: Optional[Seed] = None  # optimal: default the design's seed

    @field_validator("alpha", mode="before")
    @classmethod
    def _alpha(cls, v):
        return _check_alpha(v)

    @model_validator(mode="after")
    def _kind(self):
        if self.to == "optimal" and self.runs is None:
            raise ValueError("an optimal augmentation needs runs (the number of points to add)")
        if self.to == "ccd" and (self.runs, self.model, self.seed) != (None, None, None):
            raise ValueError("runs, model and seed belong to an optimal augmentation (to: optimal), not a ccd")
        return self


#: the largest numeric axial distance (coded units), far beyond any design's (a rotatable CCD on 2^20
#: corners has 32)
MAX_ALPHA = 100.0


def _check_alpha(v):
    if isinstance(v, bool) or not isinstance(v, (int, float, str)):
        raise ValueError(f"a number or one of {', '.join(ALPHAS)}, got {excerpt(v)}")
    if isinstance(v, str) and v not in ALPHAS:
        raise ValueError(f"unknown alpha '{v}' (known: {', '.join(ALPHAS)} or a number)")
    if not isinstance(v, str) and not (math.isfinite(v) and 0 < v <= MAX_ALPHA):
        raise ValueError(f"must be a positive number up to {MAX_ALPHA:g} (the axial points' distance from the "
                         f"centre in coded units), got {v:g}")
    return v


#: the two-level designs that can be augmented into a CCD and have a curvature test
TWO_LEVEL = ("factorial", "fracfact", "pb")


#: the fields of an optimal design (see :mod:`rsm_tune.optimal`); unset, they leave a design's hash as it was
OPTIMAL_FIELDS = ("criterion", "runs", "model", "constraints", "candidates", "grid_levels",
                  "replicates_for_lack_of_fit")


class DesignSpec(Strict):
    type: Literal["ccd", "bbd", "factorial", "fracfact", "pb", "optimal"] = "ccd"
    criterion: Optional[Literal["D", "I", "A"]] = None  # optimal: default D
    runs: Optional[StrictInt] = Field(default=None, ge=1, le=100_000)  # optimal: default p + 5 + replicates
    model: Optional[Literal["linear", "2fi", "quadratic", "cubic"]] = None  # optimal: default the analysis model
    constraints: list[str] = Field(default_factory=list, max_length=100)  # optimal: linear inequalities in actual units
    candidates: Optional[Literal["grid", "points"]] = None  # optimal: default grid
    grid_levels: Optional[StrictInt] = Field(default=None, ge=2, le=21)
    replicates_for_lack_of_fit: Optional[StrictInt] = Field(default=None, ge=0, le=1000)
    alpha: Union[float, str] = "rotatable"
    center: Optional[Union[int, tuple[int, int]]] = None  # default: ccd 6, bbd 3, the screening designs 0
    levels: Literal[2, 3] = 2
    generators: Optional[str] = None  # fracfact: pyDOE3's generators, "a b c abc"
    resolution: Optional[StrictInt] = Field(default=None, ge=3, le=12)  # fracfact: instead of generators
    randomize: bool = True
    seed: Seed = 0
    augment: Optional[AugmentSpec] = None  # block 2, added by `rsm-tune augment` (or written here)

    @field_validator("alpha", mode="before")
    @classmethod
    def _alpha(cls, v):
        return _check_alpha(v)

    @model_validator(mode="after")
    def _screening(self):
        if self.type == "fracfact" and (self.generators is None) == (self.resolution is None):
            raise ValueError("a fracfact design needs either generators (such as 'a b c abc') or a resolution")
        if self.type != "fracfact" and (self.generators is not None or self.resolution is not None):
            raise ValueError(f"generators and resolution belong to a fracfact design, not a {self.type}")
        given = [k for k in OPTIMAL_FIELDS if getattr(self, k) not in (None, [])]
        if self.type != "optimal" and given:
            raise ValueError(f"{given[0]} belongs to an optimal design (type: optimal), not a {self.type}")
        if self.type == "optimal" and self.center is not None:
            raise ValueError("an optimal design takes no center; replicates_for_lack_of_fit repeats its points")
        if isinstance(self.center, tuple) and self.type != "ccd":
            raise ValueError(f"a pair of centre-point counts is for a ccd; a {self.type} takes one number")
        if self.augment is not None and self.augment.to == "ccd" and not (
                self.type in TWO_LEVEL and (self.type != "factorial" or self.levels == 2)):
            raise ValueError(f"augment: only a two-level factorial design can be augmented into a CCD "
                             f"(factorial with levels 2, fracfact or pb), not a {self.type}"
                             + (" with 3 levels" if self.type == "factorial" else ""))
        return self

    def identity(self) -> dict:
        """What the base design's runs depend on: the spec without the augmentation (and without
        the fracfact fields when unset, so that campaigns made before them keep their hash)."""
        out = self.model_dump(exclude={"augment"})
        for k in ("generators", "resolution", *OPTIMAL_FIELDS):
            if out[k] in (None, []):
                del out[k]
        return out

    @field_validator("center", mode="before")
    @classmethod
    def _center(cls, v):
        values = v if isinstance(v, (list, tuple)) else [v]
        if v is not None and any(isinstance(n, bool) or not isinstance(n, int) or n < 0 for n in values):
            raise ValueError(f"a whole number of centre points (0 or more), or a pair of them; got {excerpt(v)}")
        if isinstance(v, (list, tuple)) and len(v) != 2:
            raise ValueError(f"a number or a pair [factorial, axial]; got {excerpt(v)}")
        return v


class ResponseSpec(Strict):
    name: str
    symbol: str = ""
    units: str = ""
    goal: GoalKind = "none"
    target: Optional[float] = None
    lower: Optional[float] = None
    upper: Optional[float] = None
    weight: float = Field(default=1.0, ge=0.1, le=10)
    lower_weight: Optional[float] = Field(default=None, ge=0.1, le=10)
    upper_weight: Optional[float] = Field(default=None, ge=0.1, le=10)
    importance: StrictInt = Field(default=3, ge=1, le=5)
    transform: str = "none"
    ratio_of: Optional[str] = None  # derived: the target's response of this name over the reference's, per flight
    spread_of: Optional[str] = None  # derived: the SD across the scenarios of this response, per design point
    bounds: Optional[list[float]] = None  # [LO, HI] the response cannot leave (rsm_tune.model.fit's bounds)
    poe_of: Optional[str] = None  # derived: the propagation of error of this response over the flights' features
    over: Union[Literal["mean", "all"], Annotated[float, Field(gt=0, le=1)]] = "mean"  # where its limits hold

    _name = field_validator("name")(classmethod(lambda cls, v: _check_name(v)))

    @model_validator(mode="after")
    def _goal(self):
        for what in ("target", "lower", "upper"):
            _finite(getattr(self, what), what)
        if self.lower is not None and self.upper is not None and self.lower >= self.upper:
            raise ValueError(f"lower limit {self.lower:g} must be below upper limit {self.upper:g}")
        if self.goal == "target":
            if self.target is None:
                raise ValueError("a target goal needs a target value")
            if (self.lower is not None and self.target <= self.lower) or (
                    self.upper is not None and self.target >= self.upper):
                lims = ", ".join("observed" if v is None else f"{v:g}" for v in (self.lower, self.upper))
                raise ValueError(f"target {self.target:g} lies outside its limits [{lims}]")
        if self.goal == "in_range" and (self.lower is None or self.upper is None):
            raise ValueError("an in_range goal needs both lower and upper")
        try:
            parse_transform(self.transform)
        except InputError as exc:
            raise ValueError(str(exc).removeprefix("transform: ")) from None
        self._bounded()
        return self

    def _bounded(self) -> None:
        """``bounds`` two finite numbers LO < HI, agreeing with a ``logit:LO:HI`` transform's."""
        if self.bounds is None:
            return
        if len(self.bounds) != 2 or not all(math.isfinite(b) for b in self.bounds) or self.bounds[0] >= self.bounds[1]:
            raise ValueError(f"bounds: expected [LO, HI], finite with LO < HI, got {self.bounds}")
        own = logit_bounds(self.transform) if self.transform != "logit" else None
        if own is not None and tuple(own) != tuple(self.bounds):
            raise ValueError(f"bounds {self.bounds} and transform {self.transform} disagree (transform: logit "
                             "takes the bounds)")


class AnalysisSpec(Strict):
    """The analysis section: ``model: suggested`` fits the fit summary's suggestion (:mod:`rsm_tune.fitsummary`);
    ``conventions`` picks the curvature test's denominator and predicted R2's total (:func:`rsm_tune.model.fit`)."""

    model: Literal["linear", "2fi", "quadratic", "cubic", "suggested"] = "quadratic"
    reduce: Literal["none", "backward", "forward", "stepwise"] = "none"
    alpha: float = Field(default=0.05, gt=0, lt=1)
    alpha_in: Optional[float] = Field(default=None, gt=0, lt=1)
    alpha_out: Optional[float] = Field(default=None, gt=0, lt=1)
    hierarchy: bool = True
    average_scenarios: bool = True
    scenarios: Optional[Literal["mean", "block", "all", "features"]] = None  # average_scenarios's new spelling
    conventions: Literal["textbook", "design-expert"] = "textbook"

    @model_validator(mode="after")
    def _one_spelling(self):
        if self.scenarios is not None and "average_scenarios" in self.model_fields_set:
            raise ValueError("give scenarios or average_scenarios (its old spelling), not both")
        return self


class OptimizeSpec(Strict):
    starts: StrictInt = Field(default=20, ge=0, le=10_000)
    seed: Seed = 0
    region: Literal["cube", "sphere", "auto"] = "auto"
    ranges: dict[str, tuple[float, float]] = Field(default_factory=dict)
    fixed: dict[str, Union[float, str]] = Field(default_factory=dict)  # text: a categorical factor's level
    goals: dict[str, str] = Field(default_factory=dict)
    schedule: bool = False  # the optimum as a function of the flights' features (a features model)

    @model_validator(mode="after")
    def _limits(self):
        for k, (a, b) in self.ranges.items():
            _finite(a, f"ranges.{k}")
            _finite(b, f"ranges.{k}")
            if a >= b:
                raise ValueError(f"ranges.{k}: low {a:g} must be below high {b:g}")
        for k, v in self.fixed.items():
            if not isinstance(v, str):
                _finite(v, f"fixed.{k}")
        for k, v in self.goals.items():
            try:
                parse_goal(v, k, f"goals.{k}")
            except InputError as exc:
                raise ValueError(str(exc)) from None
        return self


class ClaimSpec(Strict):
    """A stated effect to check the fitted model against: ``response`` changes by ``change_pct`` percent
    when ``factor`` goes from ``from`` to ``to`` (actual units), other factors at ``at`` or their centre."""

    model_config = ConfigDict(extra="forbid", populate_by_name=True)
    response: str
    factor: str
    from_: float = Field(alias="from", allow_inf_nan=False)
    to: float = Field(allow_inf_nan=False)
    at: dict[str, float] = Field(default_factory=dict)
    change_pct: float = Field(allow_inf_nan=False)
    source: str = ""


class ConfirmSpec(Strict):
    runs: StrictInt = Field(default=3, ge=1, le=10_000)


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
