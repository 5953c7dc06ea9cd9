"""The campaign file's factors: a numeric factor (:class:`FactorSpec`), a categorical one
(:class:`CategoricalFactorSpec`), either (:data:`AnyFactorSpec`), and the names no factor, response or
feature may take (:data:`RESERVED_NAMES`, :func:`_check_name`).

The campaign file's other models are in :mod:`rsm_tune.campaignspec`.
"""
from __future__ import annotations

import math
from typing import Annotated, ClassVar, Optional, Union

from pydantic import ConfigDict, Discriminator, Field, Tag, field_validator, model_validator

from .errors import excerpt
from .factors import MAX_LEVELS, span_error
from .specfile import Strict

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

