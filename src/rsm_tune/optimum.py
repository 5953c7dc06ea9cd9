"""The optimiser's results: :class:`Solution` (one optimum) and :class:`Optimum` (the ranked solutions, as
optimum.json holds them), and when two settings are one point (:func:`same_point`).

:func:`rsm_tune.optimize.optimize` makes them; confirmation, validation and tuned.yaml compare points with
:func:`same_point`.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

from .flightlimits import FlightCheck
from .goals import Goal
from .pareto import pareto_objectives
from .schedule import Schedule
from .summary import human
from .verdicts import OptimumVerdict

#: two points closer than this in every coded factor are one point (for confirmation, validation and tuned.yaml):
#: SLSQP's ftol of 1e-10 fixes a smooth optimum's position to about its square root
POINT_TOL = 1e-5


@dataclass(frozen=True)
class Solution:
    """One optimum: factor settings, predicted responses with intervals, desirabilities."""

    rank: int
    factors_actual: dict
    factors_coded: dict
    predicted: dict
    desirability: dict

    def to_dict(self) -> dict:
        return {"rank": self.rank, "factors_actual": self.factors_actual, "factors_coded": self.factors_coded,
                "predicted": self.predicted, "desirability": self.desirability}



@dataclass(frozen=True)
class Optimum:
    """The ranked solutions of one optimisation."""

    goals: dict
    solutions: list
    region: dict = field(default_factory=dict)
    verdict: OptimumVerdict | None = None  # factors at a limit, and the next step (rsm_tune.verdicts.optimum_verdict)
    rounded: dict = field(default_factory=dict)  # discrete factor -> {from, to}: the best solution's rounding
    per_level: list = field(default_factory=list)  # categorical factors: the best solution at each level combination
    units: dict = field(default_factory=dict, compare=False)  # response -> units, for summary(); not in its JSON
    pareto: tuple = ()  # the Pareto front of the fitted responses (pareto_points): {factors, responses, desirability}
    flights: dict = field(default_factory=dict)  # response -> its FlightCheck on the training flights (issue 36)
    schedule: Schedule | None = None  # a gain schedule (rsm_tune.scheduling.build_schedule)

    @property
    def best(self) -> Solution:
        return self.solutions[0]

    @classmethod
    def from_dict(cls, data: dict) -> "Optimum":
        """Rebuild an Optimum from its ``to_dict()`` JSON (optimum.json)."""
        goals = {name: Goal(name, **g) for name, g in data["goals"].items()}
        verdict = OptimumVerdict.from_dict(data["verdict"]) if data.get("verdict") else None
        return cls(goals, [Solution(**s) for s in data["solutions"]], data.get("region", {}), verdict,
                   data.get("rounded", {}), [Solution(**s) for s in data.get("per_level", [])],
                   pareto=tuple(data.get("pareto", ())),
                   flights={r: FlightCheck.from_dict(f) for r, f in (data.get("flights") or {}).items()},
                   schedule=Schedule.from_dict(data["schedule"], "schedule") if data.get("schedule") else None)

    def to_dict(self) -> dict:
        out = {"goals": {k: g.to_dict() for k, g in self.goals.items()}, "region": self.region,
               "solutions": [s.to_dict() for s in self.solutions]}
        if self.verdict is not None:
            out["verdict"] = self.verdict.to_dict()
        if self.rounded:
            out["rounded"] = self.rounded
        if self.per_level:
            out["per_level"] = [s.to_dict() for s in self.per_level]
        if self.pareto:
            out["pareto"] = list(self.pareto)
        if self.flights:
            out["flights"] = {r: f.to_dict() for r, f in self.flights.items()}
        if self.schedule is not None:
            out["schedule"] = self.schedule.to_dict()
        return out

    def summary(self, top: int = 5) -> str:
        lines = ["Goals: " + ", ".join(f"{k} {g.goal}" + (f" (importance {g.importance})" if g.goal != "none" else "")
                                       for k, g in self.goals.items())]
        for s in self.solutions[:top]:
            fx = ", ".join(f"{k} = {shown(v)}" for k, v in s.factors_actual.items())
            u = self.units
            pr = ", ".join(f"{k} = {human(v['mean'], u.get(k), 5)} [PI {human(v['pi'][0], u.get(k))}, "
                           f"{human(v['pi'][1], u.get(k))}]" for k, v in s.predicted.items())
            lines.append(f"#{s.rank}: D = {s.desirability['overall']:.4f}; {fx}; {pr}")
        for s in self.per_level:
            at = ", ".join(f"{k} = {v:.5g}" for k, v in s.factors_actual.items() if not isinstance(v, str))
            lines.append("best at " + ", ".join(f"{k} = {v}" for k, v in s.factors_actual.items() if isinstance(v, str))
                         + f": D = {s.desirability['overall']:.4f}" + (f" at {at}" if at else ""))
        if self.rounded:
            lines.append("rounded to allowed values (#1 re-predicted there): " + ", ".join(
                f"{k} {v['from']:.6g} -> {v['to']:.6g}" for k, v in self.rounded.items()))
        if self.verdict is not None and self.verdict.meaning:
            lines.append(f"note: {self.verdict.summary()}")
        lines += [f.summary() for f in self.flights.values()]
        if self.schedule is not None:
            lines.append(f"gain schedule over {', '.join(self.schedule.features)}: {len(self.schedule.table)} "
                         "grid points (optimum.json's schedule; rsm-tune schedule DIR --at ...)")
        if self.pareto:
            lines.append(f"Pareto front of {', '.join(pareto_objectives(self.goals.values()))}: "
                         f"{len(self.pareto)} non-dominated predicted points (optimum.json's pareto)")
        return "\n".join(lines)


def same_point(a: dict | None, b: dict, factors=None) -> bool:
    """Whether the setting ``a`` holds every factor of ``b`` at the same value: a level the same text, a number
    within :data:`POINT_TOL` coded units of a factor in ``factors`` (its half range times it), else within 1e-12.
    Points that close are one point for confirmation, validation and tuned.yaml: an optimum found again on
    another machine, or from starts 1e-9 apart, keeps the runs made at it."""
    half = {f.name: abs(float(f.half_range)) for f in factors or () if not getattr(f, "categorical", False)}

    def same(k, x, y):
        if isinstance(x, str) or isinstance(y, str):
            return str(x) == str(y)
        return math.isclose(x, y, rel_tol=0, abs_tol=max(1e-12, POINT_TOL * half.get(k, 0.0)))

    return bool(a) and all(k in a and same(k, a[k], v) for k, v in b.items())


def shown(v) -> str:
    """A factor's value as text: a categorical factor's level as it is, a number to 5 significant digits."""
    return v if isinstance(v, str) else f"{v:.5g}"
