"""Limits on every flight (issue 36): a response's ``over: all | <fraction>``.

A response's limits hold, by default, on its model over the flights (``over: mean``: the mean model of
the features model, or the model of the flights' mean).  ``over: all`` holds them at every training
flight's predicted value, ``over: 0.9`` at 90 % of the flights (at least ``ceil(0.9 n)`` of ``n``); the
per-flight predictions are the features model at each flight's features, or, with the flights averaged,
one model per flight fitted to that flight's runs (:meth:`rsm_tune.analysis.Analysis.flight_fits`).

Which limits: an ``in_range`` or ``target`` goal's lower and upper; a ``maximize`` goal's lower (the
least acceptable); a ``minimize`` goal's upper (the most acceptable).  In the optimiser a point's D is
0 where too few flights keep a limit, and the search climbs the sum of the smallest shortfalls that
would have to close (how far, in spans of the response's observed range, the needed flights lie
outside).  Where no point keeps a limit, :func:`rsm_tune.optimize.optimize_campaign` says so, names the
flights that break it and by how much, and optimises the rest.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .modelspec import SpecStack
from .records import Shaped


@dataclass(frozen=True, eq=False)
class FlightCheck(Shaped):
    """One response's limits at the optimum, on the training flights' predictions (:meth:`FlightLimit.report`):
    optimum.json's ``flights`` entry, its JSON these keys in this order.

    Attributes
    ----------
    over : str or float
        ``all``, or the share of the flights that must keep the limit.
    limit : str
        The limit in words (``min_clearance_m >= 0.5 m``).
    lower, upper : float or None
    held, of, needed : int
        The flights that keep it, of all, and how many must.
    kept : bool
        Whether the optimiser held it (False: no gains in the box keep it on enough flights).
    met : bool
        ``held >= needed``.
    broken : tuple of dict
        ``{"flight", "predicted", "by"}`` of each flight that breaks it, the largest breach (``by``) first.
    text : str
        ``... on 7 of 8 training flights (predicted)``.
    """

    over: str | float
    limit: str
    lower: float | None
    upper: float | None
    held: int
    of: int
    needed: int
    kept: bool
    met: bool
    broken: tuple = ()
    text: str = ""

    @classmethod
    def from_dict(cls, data: dict) -> "FlightCheck":
        """The check of its :meth:`to_dict` (one of optimum.json's ``flights``)."""
        return cls(data["over"], data["limit"], data.get("lower"), data.get("upper"), data["held"], data["of"],
                   data["needed"], data["kept"], data["met"], tuple(data.get("broken") or ()), data.get("text", ""))

    def summary(self, shown: int = 5) -> str:
        """The text, and where it is not kept the flights that break it most (``shown`` of them)."""
        if self.kept:
            return self.text
        return self.text + "; no gains in the box keep it on enough flights: " + ", ".join(
            f"{b['flight']} by {b['by']:.3g}" for b in self.broken[:shown])


@dataclass(frozen=True)
class FlightLimit:
    """One response's limits held on the training flights' predictions.

    ``share`` is 1.0 for ``all``; ``flights`` maps a training flight's name to its model (a ModelFit on the
    control factors, coded as the optimiser's points).
    """

    response: str
    lower: float | None
    upper: float | None
    share: float
    flights: dict
    span: float = 1.0
    units: str = ""

    @property
    def over(self):
        return "all" if self.share >= 1.0 else self.share

    @property
    def needed(self) -> int:
        """How many flights must keep the limit: ``ceil(share n)`` (every one for ``all``)."""
        return max(1, math.ceil(self.share * len(self.flights) - 1e-9))

    def predictions(self, X: np.ndarray) -> np.ndarray:
        """The flights' predictions (n x flights) at coded points ``X``."""
        stack = self.__dict__.get("_stack")
        if stack is None:
            stack = SpecStack.of({n: f.spec for n, f in self.flights.items()})
            object.__setattr__(self, "_stack", stack)
        p = stack.predict(np.atleast_2d(X))
        return np.column_stack([p[n] for n in self.flights])

    def shortfall(self, Y: np.ndarray) -> np.ndarray:
        """How far each prediction lies outside the limits, in spans (0 where it keeps them)."""
        lo = 0.0 if self.lower is None else np.maximum(self.lower - Y, 0.0)
        hi = 0.0 if self.upper is None else np.maximum(Y - self.upper, 0.0)
        return (lo + hi) / self.span

    def met(self, X: np.ndarray) -> np.ndarray:
        """Whether enough flights keep the limit at each point of ``X``."""
        return (self.shortfall(self.predictions(X)) <= 0).sum(axis=1) >= self.needed

    def penalty(self, X: np.ndarray) -> np.ndarray:
        """The sum of the :attr:`needed` smallest shortfalls at each point (0 where enough flights keep it)."""
        s = np.sort(self.shortfall(self.predictions(X)), axis=1)
        return s[:, :self.needed].sum(axis=1)

    def words(self) -> str:
        u = f" {self.units}" if self.units else ""
        parts = ([f">= {self.lower:.4g}{u}"] if self.lower is not None else []) + (
            [f"<= {self.upper:.4g}{u}"] if self.upper is not None else [])
        return f"{self.response} {' and '.join(parts)}"

    def report(self, x: np.ndarray, kept: bool = True) -> FlightCheck:
        """At coded point ``x``: on how many training flights the limit holds (predicted), and each flight that
        breaks it with its prediction and by how much (``by``, in the response's units, positive)."""
        y = self.predictions(np.atleast_2d(x))[0]
        by = self.shortfall(y[None, :])[0] * self.span
        broken = [{"flight": n, "predicted": float(v), "by": float(b)}
                  for n, v, b in zip(self.flights, y, by) if b > 0]
        held = len(self.flights) - len(broken)
        return FlightCheck(self.over, self.words(), self.lower, self.upper, held, len(self.flights), self.needed,
                           bool(kept), held >= self.needed, tuple(sorted(broken, key=lambda b: -b["by"])),
                           f"{self.words()} on {held} of {len(self.flights)} training flights (predicted)")


def held_limits(goal_kind: str, lower, upper) -> tuple:
    """The limits ``over`` holds for a goal (see the module docstring): ``(lower, upper)``, None where open."""
    if goal_kind in ("in_range", "target"):
        return lower, upper
    if goal_kind == "maximize":
        return lower, None
    if goal_kind == "minimize":
        return None, upper
    return None, None


def campaign_limits(c) -> dict:
    """Response -> the limits its goal holds (:func:`held_limits`), for each per-run response with one; ``{}``
    for a campaign that neither reads features nor holds a limit ``over`` the flights (its outputs stay as
    they were before flights were counted)."""
    if not (c.uses_features or c.over):
        return {}
    out = {}
    for r in c.responses:
        lo, hi = held_limits(r.goal, r.lower, r.upper)
        if (lo is not None or hi is not None) and r.name in c.per_run_names:
            out[r.name] = (lo, hi)
    return out


@dataclass(frozen=True, eq=False)
class Held(Shaped):
    """On how many flights limits held (:func:`count_held`): ``held`` of ``of``; its JSON is ``{"held", "of"}``,
    which the JSON files splice into their limits' entries (with the entry's ``text``)."""

    held: int
    of: int

    def summary(self) -> str:
        """``42 of 50``."""
        return f"{self.held} of {self.of}"


def count_held(values, lower, upper) -> Held:
    """On how many of ``values`` (one a flight; NaN a failed flight, which breaks it) the limits hold."""
    v = np.asarray(values, dtype=float)
    ok = np.isfinite(v)
    if lower is not None:
        ok &= np.where(np.isfinite(v), v >= lower, False)
    if upper is not None:
        ok &= np.where(np.isfinite(v), v <= upper, False)
    return Held(int(ok.sum()), int(len(v)))
