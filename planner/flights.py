"""Several UAVs' flights in a workshop (issue 40): the ``flights: [{name, start, goal}, ...]`` entries and
``separation_m`` checked, each error naming the file and the field.  :mod:`planner.multi` plans them.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Optional

from pydantic import BaseModel, ConfigDict, ValidationError

from .errors import PlanInputError
from .workshopspec import _field_name

#: the most flights a workshop may declare
MAX_FLIGHTS = 64


class _FlightSpec(BaseModel):
    model_config = ConfigDict(extra="forbid")
    name: str = ""
    start: tuple[float, float, float]
    goal: tuple[float, float, float]


@dataclass(frozen=True)
class Flight:
    """One UAV's flight: a name, a start and a goal (metres)."""

    name: str
    start: tuple[float, float, float]
    goal: tuple[float, float, float]


@dataclass(frozen=True)
class Team:
    """A workshop's ``flights`` and their ``separation_m`` (None: twice the UAV radius)."""

    flights: tuple[Flight, ...]
    separation_m: Optional[float] = None


def parse_flights(entries: Any, source: str, separation_m: Any = None) -> Team:
    """Validate a workshop's ``flights`` entries and ``separation_m``.

    Raises
    ------
    PlanInputError
        Naming the source and the field (``flights[i].start``, ``separation_m``, ...).
    """
    if not isinstance(entries, list) or not entries:
        raise PlanInputError(f"{source}: flights: must be a non-empty list of {{name, start, goal}}")
    if len(entries) > MAX_FLIGHTS:
        raise PlanInputError(f"{source}: flights: {len(entries):,} flights, more than {MAX_FLIGHTS}")
    out = []
    for i, entry in enumerate(entries):
        try:
            spec = _FlightSpec.model_validate(entry)
        except ValidationError as exc:
            err = exc.errors()[0]
            msg = "unknown key" if err["type"] == "extra_forbidden" else err["msg"]
            where = _field_name(tuple(err["loc"]))
            raise PlanInputError(f"{source}: flights[{i}]{'' if where == '(top level)' else '.' + where}: {msg}") \
                from None
        out.append(Flight(spec.name or f"uav-{i + 1}", spec.start, spec.goal))
    names = [f.name for f in out]
    if len(set(names)) < len(names):
        dup = next(n for n in names if names.count(n) > 1)
        raise PlanInputError(f"{source}: flights: the name '{dup}' is given twice")
    if separation_m is not None and (isinstance(separation_m, bool) or not isinstance(separation_m, (int, float))
                                     or not math.isfinite(separation_m) or separation_m <= 0):
        raise PlanInputError(f"{source}: separation_m: must be a positive number of metres, got {separation_m!r}")
    return Team(tuple(out), None if separation_m is None else float(separation_m))
