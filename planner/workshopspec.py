"""The workshop file's schema: pydantic models of its keys and obstacle entries, and their limits.

:func:`planner.workshop.parse_workshop` validates a mapping against :class:`_WorkshopSpec` and names a
failing field with :func:`_field_name`; :mod:`planner.dynamic` builds its moving obstacles' specs on the
box and cylinder specs here.
"""
from __future__ import annotations

from typing import Annotated, Any, Optional, Union

from pydantic import AfterValidator, BaseModel, ConfigDict, Discriminator, Field, Tag, model_validator

DEFAULT_MAX_VOXELS = 20_000_000
#: the largest ``max_voxels`` a workshop may set: a grid holds some 20 bytes a voxel over its fields (4 GB here);
#: a file asking for 10^12 voxels met numpy's MemoryError instead of an input error
MAX_VOXELS = 200_000_000
#: the most entries a workshop's ``obstacles`` list may hold (a mesh, a world or a map is one entry): each
#: box or cylinder is rasterised on its own, so 200,000 of them (an anchor repeated in YAML) took minutes
MAX_OBSTACLES = 10_000


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True, allow_inf_nan=False)


class _Bounds(_Strict):
    min: tuple[float, float, float]
    max: tuple[float, float, float]

    @model_validator(mode="after")
    def _ordered(self):
        for axis, lo, hi in zip("xyz", self.min, self.max):
            if lo >= hi:
                raise ValueError(f"min >= max on axis {axis} ({lo:g} >= {hi:g})")
        return self


class _Uav(_Strict):
    radius: float = Field(gt=0)


class _Altitude(_Strict):
    min: float
    max: float

    @model_validator(mode="after")
    def _ordered(self):
        if self.min >= self.max:
            raise ValueError(f"min >= max ({self.min:g} >= {self.max:g})")
        return self


class _BoxSpec(_Strict):
    name: str
    min: tuple[float, float, float]
    max: tuple[float, float, float]
    clearance: float = Field(default=0.0, ge=0)
    kind: str = "equipment"

    @model_validator(mode="after")
    def _ordered(self):
        for axis, lo, hi in zip("xyz", self.min, self.max):
            if lo >= hi:
                raise ValueError(f"min >= max on axis {axis}")
        return self


class _CylinderSpec(_Strict):
    name: str
    center: tuple[float, float]
    radius: float = Field(gt=0)
    z: tuple[float, float]
    clearance: float = Field(default=0.0, ge=0)
    kind: str = "column"

    @model_validator(mode="after")
    def _ordered(self):
        if self.z[0] >= self.z[1]:
            raise ValueError("z[0] >= z[1]")
        return self


def _no_nul(text: str) -> str:
    if "\0" in text:
        raise ValueError(f"{text!r}: a file name with a NUL byte")
    return text


#: a file or folder name in a workshop (a NUL byte in one made pathlib raise ValueError)
_PathText = Annotated[str, AfterValidator(_no_nul)]


class _MeshSpec(_Strict):
    mesh: _PathText
    name: str = ""
    pose: tuple[float, float, float, float, float, float] = (0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
    scale: Union[float, tuple[float, float, float]] = 1.0


class _WorldSpec(_Strict):
    world: _PathText
    model_path: list[_PathText] = Field(default_factory=list)


class _MapSpec(_Strict):
    map: _PathText
    height: float = Field(default=2.0, gt=0)


#: the keys that make an obstacle entry a file of geometry, and their specs
_FILE_ENTRIES = {"mesh": _MeshSpec, "world": _WorldSpec, "map": _MapSpec}


def _obstacle_kind(value) -> str:
    """A cylinder has a centre; anything else is validated as a box (so errors speak of the right shape)."""
    if isinstance(value, dict):
        for key in _FILE_ENTRIES:
            if key in value:
                return key
    return "cylinder" if isinstance(value, dict) and "center" in value else "box"


_Entry = Annotated[Union[Annotated[_BoxSpec, Tag("box")], Annotated[_CylinderSpec, Tag("cylinder")],
                         Annotated[_MeshSpec, Tag("mesh")], Annotated[_WorldSpec, Tag("world")],
                         Annotated[_MapSpec, Tag("map")]], Discriminator(_obstacle_kind)]


class _WorkshopSpec(_Strict):
    name: str = ""
    bounds: Optional[_Bounds] = None
    resolution: float = Field(default=0.25, gt=0)
    uav: _Uav = _Uav(radius=0.3)
    altitude: Optional[_Altitude] = None
    safety_distance: float = Field(default=1.0, gt=0)
    start: Optional[tuple[float, float, float]] = None
    goal: Optional[tuple[float, float, float]] = None
    obstacles: list[_Entry] = Field(default_factory=list, max_length=MAX_OBSTACLES)
    max_voxels: int = Field(default=DEFAULT_MAX_VOXELS, gt=0, le=MAX_VOXELS)
    description: str = ""
    # moving obstacles and the flight's timing (validated in planner.dynamic)
    moving: list[Any] = Field(default_factory=list)
    speed_mps: float = Field(default=1.0, gt=0)
    time_step_s: float = Field(default=0.1, gt=0)
    dynamic_margin_m: float = Field(default=0.0, ge=0)
    # several UAVs' flights (issue 40; validated in planner.multi)
    flights: Optional[list[Any]] = None
    separation_m: Any = None


def _field_name(loc: tuple) -> str:
    parts = []
    for item in loc:
        if isinstance(item, int):
            parts.append(f"[{item}]")
        elif item in ("_BoxSpec", "_CylinderSpec", "box", "cylinder", "mesh", "world", "map"):
            continue
        else:
            parts.append(("." if parts else "") + str(item))
    return "".join(parts) or "(top level)"
