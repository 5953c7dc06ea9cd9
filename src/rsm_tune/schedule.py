"""Gain schedules (issue 36): the optimum as a function of a flight's features, and its lookup.

:mod:`rsm_tune.scheduling` builds one: with the features model (``analysis: {scenarios: features}``) and
``optimize: {schedule: true}``, the gains that maximise D are found at each point of a grid over the
features: 5 levels per feature, evenly spaced over the training flights' range, at most 3 features (with
more, the 3 whose control x feature interactions are most significant across the goals' responses; the
others are held at their mean and named in optimum.json's ``schedule.held``).  At a grid point the flight
is known, so each response is the features model at that point (:func:`rsm_tune.noise.conditional`), with
the optimum's goals and their limits; a POE goal, which averages over flights not known, is left out.
Each grid point is searched with at most :data:`rsm_tune.scheduling.GRID_STARTS` random starts besides the
design points.

:class:`Schedule` is the table, and its lookup rule for a flight between the grid points: each feature
clamped to the grid's range (and said so), numeric parameters interpolated multilinearly between the
grid's corners around the flight, a categorical parameter taken from the nearest grid point.  tuned.yaml
carries it as ``schedule: {features: [...], grid: {name: [5 floats]}, table: [{features, params,
desirability}]}``, the table in the grid's order (the last feature fastest).
"""
from __future__ import annotations

from dataclasses import dataclass
from itertools import product

import numpy as np

from .errors import InputError
from .records import Record


@dataclass(frozen=True)
class ScheduledGains(Record):
    """A flight's gains from a :class:`Schedule`: ``params``, the features it was looked up at (``at``,
    after clamping) and each feature clamped to the grid (name -> ``[given, used]``)."""

    params: dict
    at: dict
    clamped: dict

    def summary(self) -> str:
        gains = ", ".join(f"{k} = {v if isinstance(v, str) else format(v, '.5g')}" for k, v in self.params.items())
        at = ", ".join(f"{k} = {v:.4g}" for k, v in self.at.items())
        lines = [f"scheduled gains at {at}: {gains}"]
        for k, (given, used) in self.clamped.items():
            lines.append(f"note: {k} = {given:.4g} lies outside the schedule's grid; clamped to {used:.4g} "
                         "(the schedule does not extrapolate)")
        return "\n".join(lines)

    def to_dict(self) -> dict:
        return {"params": dict(self.params), "at": dict(self.at),
                "clamped": {k: list(v) for k, v in self.clamped.items()}}


@dataclass(frozen=True)
class Schedule(Record):
    """A gain schedule: ``features`` (names), ``grid`` (name -> its levels, ascending), ``table`` (one entry
    a grid point in the grid's order: ``{features, params, desirability}``) and ``held`` (features beyond
    the schedule's, held at their mean).

    optimum.json's ``schedule`` is its :meth:`to_dict` (``features``, ``grid``, ``table``, and ``held`` when
    a feature is held); tuned.yaml's is ``to_dict(held=False)``, the three keys the planner's reader takes.
    """

    features: tuple
    grid: dict
    table: tuple
    held: dict = None

    @classmethod
    def from_dict(cls, data: dict, source: str = "schedule") -> "Schedule":
        """A Schedule from its :meth:`to_dict` (optimum.json's or tuned.yaml's ``schedule``), checked."""
        try:
            features = tuple(str(f) for f in data["features"])
            grid = {f: tuple(float(v) for v in data["grid"][f]) for f in features}
            table = tuple({"features": {f: float(e["features"][f]) for f in features}, "params": dict(e["params"]),
                           "desirability": float(e["desirability"])} for e in data["table"])
        except (KeyError, TypeError, ValueError) as exc:
            raise InputError(f"{source}: not a schedule ({type(exc).__name__}: {exc})") from None
        n = int(np.prod([len(g) for g in grid.values()])) if grid else 0
        if not features or len(table) != n or any(np.any(np.diff(g) <= 0) for g in grid.values()):
            raise InputError(f"{source}: not a schedule (the table must hold one entry a grid point, {n}, and "
                             "each grid ascend)")
        return cls(features, grid, table, dict(data.get("held") or {}))

    def to_dict(self, held: bool = True) -> dict:
        out = {"features": list(self.features), "grid": {f: list(v) for f, v in self.grid.items()},
               "table": [dict(e) for e in self.table]}
        if self.held and held:
            out["held"] = dict(self.held)
        return out

    def summary(self) -> str:
        grid = "; ".join(f"{f}: {', '.join(format(v, '.4g') for v in g)}" for f, g in self.grid.items())
        ds = [e["desirability"] for e in self.table]
        return (f"gain schedule over {', '.join(self.features)} ({len(self.table)} grid points: {grid}); "
                f"D from {min(ds):.3f} to {max(ds):.3f}")

    def lookup(self, at: dict) -> ScheduledGains:
        """The gains for a flight with features ``at`` (name -> value; every schedule feature, others ignored):
        see the module docstring.

        Raises
        ------
        InputError
            A schedule feature missing from ``at``, or not a number.
        """
        missing = [f for f in self.features if f not in at]
        if missing:
            raise InputError(f"--at: missing feature '{missing[0]}' (the schedule's: {', '.join(self.features)})")
        used, clamped, cells = {}, {}, []
        for f in self.features:
            try:
                v = float(at[f])
            except (TypeError, ValueError):
                raise InputError(f"--at: {f}: expected a number, got {at[f]!r}") from None
            g = np.asarray(self.grid[f])
            u = float(np.clip(v, g[0], g[-1]))
            if u != v:
                clamped[f] = (v, u)
            used[f] = u
            i = int(min(np.searchsorted(g, u, side="right") - 1, len(g) - 2))
            cells.append((i, (u - g[i]) / (g[i + 1] - g[i])))
        return ScheduledGains(self._interpolate(cells), used, clamped)

    def _interpolate(self, cells) -> dict:
        sizes = [len(self.grid[f]) for f in self.features]
        strides = [int(np.prod(sizes[j + 1:])) for j in range(len(sizes))]
        first = self.table[0]["params"]
        out = {k: 0.0 for k, v in first.items() if not isinstance(v, str)}
        for corner in product((0, 1), repeat=len(cells)):
            w = float(np.prod([t if c else 1 - t for c, (_, t) in zip(corner, cells)]))
            idx = sum((i + c) * s for c, (i, _), s in zip(corner, cells, strides))
            for k in out:
                out[k] += w * float(self.table[idx]["params"][k])
        nearest = sum((i + int(t >= 0.5)) * s for (i, t), s in zip(cells, strides))
        return {k: (float(out[k]) if k in out else self.table[nearest]["params"][k]) for k in first}
