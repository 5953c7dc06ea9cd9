"""A point's prediction: every model's mean with its 95 % CI and PI at a setting, the desirability where goals
are known, and whether the setting lies outside the design region (``rsm-tune predict``)."""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .errors import InputError
from .goals import Goal, default_limits, desirability, overall
from .records import Record
from .summary import human


@dataclass(frozen=True)
class PointPrediction(Record):
    """Design-Expert's point prediction: each response's mean with its 95 % CI and PI at ``at`` (actual
    units, original scale), the desirability where goals are known, and whether ``at`` lies outside the
    design region (the cube of the factorial levels, or the design's sphere)."""

    at: dict
    responses: dict
    desirability: dict | None
    outside: bool
    units: dict = field(default_factory=dict)  # response -> units, where known (a campaign's)

    def summary(self) -> str:
        at = ", ".join(f"{k} = {v if isinstance(v, str) else format(v, '.6g')}" for k, v in self.at.items())
        lines = [f"at {at}" + (" (outside the design region: an extrapolation)" if self.outside else "")]
        for r, p in self.responses.items():
            u = self.units.get(r, "")
            lines.append(f"{r}: {human(p['mean'], u, 6)}, 95% CI [{human(p['ci'][0], u, 6)}, "
                         f"{human(p['ci'][1], u, 6)}], 95% PI [{human(p['pi'][0], u, 6)}, {human(p['pi'][1], u, 6)}]")
        if self.desirability:
            lines.append("desirability: " + ", ".join(f"{k} {v:.4f}" for k, v in self.desirability.items()))
        return "\n".join(lines)


def point_prediction(fits: dict, at: dict, goals: list[Goal] | None = None,
                     radius: float | None = None, units: dict | None = None,
                     constraints: list | None = None) -> PointPrediction:
    """Every model's prediction at ``at`` (every factor, actual units; an unknown or missing factor is an
    InputError naming it), D with ``goals`` (their limits filled from the data), and whether ``at`` is
    outside the cube (or the sphere of coded ``radius``) or breaks one of the linear ``constraints``."""
    factors = list(next(iter(fits.values())).factors)
    names = [f.name for f in factors]
    for k in at:
        if k not in names:
            raise InputError(f"--at: unknown factor '{k}' (factors: {', '.join(names)})")
    missing = [n for n in names if n not in at]
    if missing:
        raise InputError(f"--at: give a value for every factor; missing: {', '.join(missing)}")
    at = {f.name: _at_value(f, at[f.name]) for f in factors}
    x = np.array([[at[n] for n in names]], dtype=object)
    coded = np.array([f.code(x[0, j]) for j, f in enumerate(factors) if not f.categorical])
    outside = bool(np.linalg.norm(coded) > radius + 1e-9) if radius else bool(np.any(np.abs(coded) > 1 + 1e-9))
    outside = outside or not all(c.holds(at) for c in constraints or ())
    out = {}
    for r, m in fits.items():
        p = m.predict(x)
        out[r] = {"mean": float(p.mean[0]), "ci": [float(v) for v in p.ci[0]], "pi": [float(v) for v in p.pi[0]]}
    des = None
    counted = [g for g in goals or [] if g.goal != "none" and g.response in fits]
    if counted:
        counted = [default_limits(g, fits[g.response].observed) for g in counted]
        ds = {g.response: desirability(g, np.array([out[g.response]["mean"]])) for g in counted}
        des = {**{k: float(v[0]) for k, v in ds.items()}, "overall": float(overall(counted, ds)[0])}
    return PointPrediction(at, out, des, outside, dict(units or {}))


def _at_value(f, v):
    """A point's value of factor ``f``: a number, or a categorical factor's level (text)."""
    if f.categorical:
        if str(v) not in map(str, f.levels):
            raise InputError(f"--at {f.name}: unknown level {v!r} (levels: {', '.join(map(str, f.levels))})")
        return str(v)
    try:
        value = float(v)
    except (TypeError, ValueError, OverflowError):
        raise InputError(f"--at {f.name}: expected a number, got {v!r}") from None
    if not np.isfinite(value):  # a prediction at inf is NaN, with numpy's warnings
        raise InputError(f"--at {f.name}: expected a finite number, got {v!r}")
    return value
