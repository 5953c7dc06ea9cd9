"""The campaign file's ``design`` section (:class:`DesignSpec`) and its second block (:class:`AugmentSpec`).

An axial distance is a number or a name (:func:`_check_alpha`); :data:`TWO_LEVEL` are the designs
that can be augmented into a CCD, :data:`OPTIMAL_FIELDS` the fields of an optimal design.  The campaign
file's other models are in :mod:`rsm_tune.campaignspec`.
"""
from __future__ import annotations

import math
from typing import Literal, Optional, Union

from pydantic import Field, StrictInt, field_validator, model_validator

from .design import ALPHAS
from .errors import excerpt
from .specfile import Seed, Strict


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

