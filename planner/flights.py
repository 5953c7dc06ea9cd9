"""Several UAVs' flights in a workshop (issue 40): the ``flights: [{name, start, goal}, ...]`` entries and
``separation_m`` checked, each error naming the file and the field; and what planning them gives (a
:class:`FlightPlan` each, a :class:`TeamResult`).  :mod:`planner.multi` plans them.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any, Optional

import numpy as np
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


@dataclass(frozen=True)
class FlightPlan:
    """One UAV's plan in a team: status, timed path, and why it failed."""

    name: str
    status: str
    path: np.ndarray
    times: np.ndarray
    reason: str = ""

    @property
    def ok(self) -> bool:
        return self.status == "ok"

    def to_dict(self) -> dict:
        out = {"name": self.name, "status": self.status, "path": [[float(v) for v in p] for p in self.path],
               "times": [float(t) for t in self.times]}
        return {**out, "reason": self.reason} if self.reason else out


@dataclass(frozen=True)
class TeamResult:
    """The plans of several UAVs: ``mode`` (prioritised or cbs), the ``order`` planned in, each flight's plan,
    the team's metrics and (CBS) the constraint-tree nodes expanded."""

    mode: str
    order: tuple[int, ...]
    plans: tuple[FlightPlan, ...]
    metrics: dict = field(default_factory=dict)
    nodes: int = 0

    @property
    def ok(self) -> bool:
        return self.metrics.get("failures", 1) == 0

    def to_dict(self) -> dict:
        """JSON-ready."""
        return {"mode": self.mode, "order": list(self.order), "status": "ok" if self.ok else "no_path",
                "metrics": dict(self.metrics), "nodes": self.nodes, "flights": [p.to_dict() for p in self.plans]}

    def summary(self) -> str:
        """A few lines for people."""
        m = self.metrics
        lines = [f"{'Prioritised planning' if self.mode == 'prioritised' else 'CBS'} over SIPP-A*, "
                 f"{len(self.plans)} flights: {'ok' if self.ok else 'no_path'}"
                 + (f" (order {', '.join(str(i) for i in self.order)})" if self.mode == "prioritised" else
                    f" ({self.nodes} nodes)"),
                 f"  makespan {m['makespan_s']:.2f} s, sum of arrivals {m['sum_of_arrivals_s']:.2f} s, min separation "
                 f"{m['min_separation_m']:.3f} m, failures {m['failures']}"]
        for p in self.plans:
            lines.append(f"  {p.name}: {p.status}" + (f", arrival {p.times[-1]:.2f} s" if p.ok else f" ({p.reason})"))
        return "\n".join(lines)
