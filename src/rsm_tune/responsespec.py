"""The campaign file's responses and what is done with them: the ``responses`` (:class:`ResponseSpec`), and
the ``analysis``, ``optimize``, ``claims`` and ``confirm`` sections.

The checks across sections (derived responses, POEs, spreads) are in :mod:`rsm_tune.campaignspec`.
"""
from __future__ import annotations

import math
from typing import Annotated, Literal, Optional, Union

from pydantic import ConfigDict, Field, StrictInt, field_validator, model_validator

from .errors import InputError
from .factorspec import _check_name, _finite
from .goals import GoalKind, parse_goal
from .specfile import Seed, Strict
from .transforms import logit_bounds, parse_transform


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

