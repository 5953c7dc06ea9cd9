"""The path of steepest ascent (or descent) of a fitted model, and ridge analysis.

``steepest_path(fit, goal, ...) -> SteepestPath``.  Definitions (Myers,
Montgomery and Anderson-Cook, *Response Surface Methodology*, 5.1 and 6.4;
R's rsm ``steepest()`` and ``canonical.path()``):

* First-order: the path leaves the design centre along the main-effect
  coefficients b (negated for ``min``; also negated when the response's
  transform reverses order, so that the path improves the response itself).
  ``by="largest"`` (Montgomery's procedure): the factor with the largest |b_j|
  moves ``step_size`` coded units per step and the others in proportion,
  Delta_i = step_size b_i / |b_j|.  ``by="distance"`` (R rsm): each step moves
  ``step_size`` coded units of Euclidean distance along b / ||b||.  A model with
  interactions but no squares (2FI) is followed along its linear part, with a
  warning.
* Second-order (a model with squares): ridge analysis.  At each radius
  r = s step_size the path holds the point that optimises the fitted response
  on the sphere ||x|| = r in coded units: x(mu) = -(1/2) (B - mu I)^-1 b with mu
  above B's largest eigenvalue (max) or below its smallest (min), mu found so
  that ||x(mu)|| = r (and, in the hard case where b has no component along that
  eigenvector, the eigenvector's share added to reach r).
* Canonical path (``canonical=K``, R rsm's ``canonical.path()``): from the
  stationary point (rsm's near-stationary point on a ridge, see
  :func:`rsm_tune.stationary.near_stationary`) along the K-th eigenvector of B
  (1-based, in the order of ``stationary_point.eigenvalues``, ascending),
  ``step_size`` coded units a step, in the sense whose first step predicts the
  better response for the goal (rsm's path runs both ways, ``dist`` -5 to 5).
* A factor's hard limits (``min``/``max`` in actual units) and the campaign's
  linear constraints (``design.constraints``, in actual units, checked as
  :meth:`rsm_tune.region.LinearConstraint.holds` checks them) end the path at
  the last step inside them: the first step that would leave a limit or break a
  constraint, and every step after it, is dropped, a warning says which and why,
  and ``ended`` holds the reason.  This holds for first-order, ridge and
  canonical paths alike, so ``steepest --run`` never runs a step outside them.
* A step outside the design region (the coded cube ``|x_j| <= 1``, or the
  sphere of the design's coded radius, as ``rsm-tune predict`` judges a point)
  is kept but marked ``extrapolated``: its prediction is an extrapolation, and a
  warning says from which step on the path leaves the region.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy import optimize as sopt

from .equations import quadratic_parts
from .errors import InputError
from .factors import limit_breach
from .records import Record, plain
from .summary import table
from .transforms import decreasing

GOALS = ("max", "min")
BY = ("largest", "distance")
#: the longest step, in coded units (the design's box is 2 wide): a path of 1e308 a step overflowed
MAX_STEP = 1000.0


@dataclass(frozen=True)
class PathStep(Record):
    """One point of the path: its step number, settings (coded and actual), the model's prediction, whether
    it lies outside the design region (``extrapolated``) and, once run, the observed mean over its runs (``ok``
    of ``runs`` succeeded)."""

    step: int
    coded: dict
    actual: dict
    predicted: float
    observed: float | None = None
    runs: int = 0
    ok: int = 0
    extrapolated: bool = False

    def to_dict(self) -> dict:
        out = {"step": self.step, "coded": plain(self.coded), "actual": plain(self.actual),
               "predicted": plain(self.predicted), "extrapolated": self.extrapolated}
        if self.runs:
            out.update(observed=plain(self.observed), runs=self.runs, ok=self.ok)
        return out

    @classmethod
    def from_dict(cls, data: dict) -> "PathStep":
        """The step of its :meth:`to_dict` (one of steepest.json's ``path``)."""
        return cls(data["step"], data["coded"], data["actual"], data["predicted"], data.get("observed"),
                   data.get("runs", 0), data.get("ok", 0), data.get("extrapolated", False))


@dataclass(frozen=True)
class SteepestPath(Record):
    """A path of steepest ascent or descent (or a ridge path), and what running it observed.

    ``method`` is ``first-order``, ``ridge`` or ``canonical``; ``direction_coded`` the unit
    step of a first-order or canonical path (of the first step of a ridge path);
    ``best_step`` and ``stopped`` are set once the path has been run; ``ended`` says why the path ends before
    its last step (a hard limit or a constraint the next step would leave), None when it does not.
    """

    response: str
    goal: str
    method: str
    by: str
    step_size: float
    direction_coded: dict
    path: tuple
    curvature: dict | None
    model: dict
    warnings: tuple = ()
    best_step: int | None = None
    stopped: str | None = None
    ended: str | None = None

    def to_dict(self) -> dict:
        out = {"response": self.response, "goal": self.goal, "method": self.method, "by": self.by,
               "step_size": self.step_size, "direction_coded": plain(self.direction_coded),
               "path": [s.to_dict() for s in self.path], "curvature": plain(self.curvature),
               "model": plain(self.model), "warnings": list(self.warnings)}
        if self.ended:
            out["ended"] = self.ended
        if any(s.runs for s in self.path):
            out.update(best_step=self.best_step, stopped=self.stopped)
        return out

    @classmethod
    def from_dict(cls, data: dict) -> "SteepestPath":
        """The path of its :meth:`to_dict` (steepest.json)."""
        return cls(data["response"], data["goal"], data["method"], data["by"], data["step_size"],
                   data["direction_coded"], tuple(PathStep.from_dict(s) for s in data["path"]),
                   data.get("curvature"), data["model"], tuple(data.get("warnings") or ()), data.get("best_step"),
                   data.get("stopped"), data.get("ended"))

    @property
    def best(self) -> PathStep | None:
        """The best step run, or None."""
        return next((s for s in self.path if s.step == self.best_step), None)

    def summary(self) -> str:
        kind = {"ridge": "ridge analysis", "canonical": "canonical path from the stationary point"}.get(
            self.method, f"first-order path (by {self.by})")
        word = "ascent" if self.goal == "max" else "descent"
        lines = [f"steepest {word} of {self.response}: {kind}, step {self.step_size:g} coded unit(s)"]
        lines.append("direction (coded): " + ", ".join(f"{k} {v:+.4f}" for k, v in self.direction_coded.items()))
        if self.curvature:
            c = self.curvature
            test = (f"F = {c['f']:.4g}, p = {c['p']:.4g}" if c.get("p") is not None else c.get("note") or "")
            lines.append(f"curvature: SS = {c['ss']:.6g} ({test})")
        ran = any(s.runs for s in self.path)
        names = list(self.path[0].actual) if self.path else []
        head = ["step", *names, "predicted"] + (["observed", "ok/runs"] if ran else [])
        rows = []
        for s in self.path:
            row = [str(s.step), *[f"{s.actual[n]:.5g}" for n in names],
                   f"{s.predicted:.6g}" + (" (extrapolated)" if s.extrapolated else "")]
            if ran:
                row += ["" if s.observed is None else f"{s.observed:.6g}", f"{s.ok}/{s.runs}" if s.runs else ""]
            rows.append(row)
        lines.append(table(head, rows))
        if self.best_step is not None:
            lines.append(f"best step: {self.best_step}" + (f" ({self.stopped})" if self.stopped else ""))
        lines += [f"warning: {w}" for w in self.warnings]
        return "\n".join(lines)


def _linear_part(fit) -> np.ndarray:
    coded = dict(zip(fit.coefficients.term, fit.coefficients.coef))
    b = np.array([float(coded.get(n, 0.0)) for n in fit.names])
    b[np.abs(b) <= 1e-10 * np.abs(b).max(initial=0.0)] = 0.0  # rounding error of an exact fit is no direction
    return b


def ridge_point(b: np.ndarray, B: np.ndarray, radius: float, maximise: bool) -> np.ndarray:
    """The point of the sphere ||x|| = ``radius`` that maximises (or minimises) b'x + x'Bx."""
    k = len(b)
    if radius <= 0:
        return np.zeros(k)
    sgn = 1.0 if maximise else -1.0
    b, B = sgn * b, sgn * B  # minimising f is maximising -f
    lam, vec = np.linalg.eigh(B)
    top = lam[-1]

    def x_of(mu):
        return -0.5 * np.linalg.solve(B - mu * np.eye(k), b)

    def excess(mu):
        return np.linalg.norm(x_of(mu)) - radius

    scale = max(np.abs(lam).max(), np.linalg.norm(b), 1e-12)
    lo = top + 1e-9 * scale
    if excess(lo) <= 0:  # the hard case: b has (almost) no share along the top eigenvector
        xp = -0.5 * np.linalg.pinv(B - top * np.eye(k)) @ b
        t = np.sqrt(max(radius ** 2 - xp @ xp, 0.0))
        return xp + t * vec[:, -1]
    hi = top + scale
    while excess(hi) > 0:
        hi = top + 2 * (hi - top)
    mu = sopt.brentq(excess, lo, hi, xtol=1e-14 * scale, rtol=1e-14, maxiter=500)
    return x_of(mu)


def _direction(fit, goal: str) -> float:
    """+1 to raise the model's scale, -1 to lower it (a decreasing transform reverses the goal)."""
    sgn = 1.0 if goal == "max" else -1.0
    return -sgn if decreasing(fit.transform) else sgn


def _canonical_points(fit, k: int, steps: int, step_size: float, sgn: float) -> tuple[list, np.ndarray]:
    """The canonical path's points (coded) and its unit direction: from the (near-)stationary point along the
    ``k``-th eigenvector (1-based), the sense that improves the goal first."""
    sp = fit.stationary_point
    if sp is None or not sp.eigenvectors:
        raise InputError(f"--canonical: the {fit.model} model of {fit.response} has no canonical analysis "
                         "(it needs squares and no cubic terms)")
    if not 1 <= k <= len(sp.eigenvectors):
        raise InputError(f"--canonical: expected an eigenvector from 1 to {len(sp.eigenvectors)}, got {k}")
    origin = (sp.ridge or {}).get("coded") or sp.coded
    if origin is None:
        raise InputError(f"--canonical: {fit.response} has no unique stationary point ({sp.note})")
    x0 = np.array([origin[n] for n in fit.names])
    u = np.array(sp.eigenvectors[k - 1])
    ahead = fit.predict(np.array([x0 + step_size * u, x0 - step_size * u]), coded=True, original=False).mean
    if sgn * (ahead[1] - ahead[0]) > 0:
        u = -u
    return [x0 + s * step_size * u for s in range(steps + 1)], u


def _breach(actual: dict, limits: dict | None, constraints) -> str | None:
    """Why a step at ``actual`` may not be taken: the hard limit it leaves or the first constraint it breaks
    (:class:`rsm_tune.region.LinearConstraint`); None when it keeps them all."""
    breach = limit_breach(actual, limits or {})
    if breach:
        name, _, side, bound = breach
        return f"{name} would {'fall below its min' if side == 'min' else 'rise above its max'} {bound:g}"
    broken = next((c for c in constraints or () if not c.holds(actual)), None)
    return None if broken is None else f"it would break the constraint {broken.text}"


#: how far (coded units) past the cube or sphere a step may lie and still be inside the design region, as predict
#: judges a point
REGION_TOL = 1e-9


def outside_region(x: np.ndarray, radius: float | None) -> bool:
    """Whether the coded point ``x`` lies outside the cube ``|x_j| <= 1`` (or the sphere of coded ``radius``)."""
    x = np.asarray(x, float)
    return bool(np.linalg.norm(x) > radius + REGION_TOL) if radius else bool(np.any(np.abs(x) > 1 + REGION_TOL))


def _kept_steps(fit, points, pred, limits, constraints, radius) -> tuple[list, str | None]:
    """The path's steps up to the last one inside the hard limits and the constraints, each marked when it lies
    outside the design region, and why the next one is not taken (``at step S ...``; None when every step is
    inside)."""
    path = []
    for s, (x, y) in enumerate(zip(points, pred)):
        actual = {f.name: float(f.decode(v)) for f, v in zip(fit.factors, x)}
        why = _breach(actual, limits, constraints)
        if why:
            return path, f"at step {s} {why}"
        path.append(PathStep(s, dict(zip(fit.names, map(float, x))), actual, float(y),
                             extrapolated=outside_region(x, radius)))
    return path, None


def _extrapolation_warning(path: list, radius: float | None) -> list[str]:
    """The warning of a path that leaves the design region: from which step on (every later step is outside too
    on a path that moves away from the centre; the steps are named when they are not)."""
    out = [s.step for s in path if s.extrapolated]
    if not out:
        return []
    region = f"the sphere of coded radius {radius:g}" if radius else "the coded cube [-1, 1]"
    tail = all(s.extrapolated for s in path if s.step >= out[0])
    where = (f"from step {out[0]} on" if tail else f"at steps {', '.join(map(str, out))}")
    return [f"{where} the path lies outside the design region ({region}): its predictions there are "
            "extrapolations (marked extrapolated)"]


def steepest_path(fit, goal: str, steps: int = 10, step_size: float = 1.0, by: str = "largest",
                  limits: dict | None = None, canonical: int | None = None, constraints=(),
                  radius: float | None = None) -> SteepestPath:
    """The path of steepest ascent (``goal="max"``) or descent (``"min"``) of a fitted model.

    Parameters
    ----------
    fit : ModelFit
    goal : {"max", "min"}
    steps : int
        Steps beyond the centre (step 0).
    step_size : float
        Coded units per step (see ``by``; the radius increment of a ridge path).
    by : {"largest", "distance"}
        The step convention of a first-order path (see the module docstring).
    limits : dict, optional
        ``{factor: (min, max)}`` hard limits in actual units (None for none).
    canonical : int, optional
        The canonical path along this eigenvector (1-based) from the stationary point, instead of the
        steepest path (see the module docstring).
    constraints : sequence of LinearConstraint, optional
        The campaign's linear constraints (:func:`rsm_tune.region.parse_constraint`, actual units): the path
        ends at the last step that keeps them all, as at a hard limit.
    radius : float, optional
        The coded radius of a spherical design region (default: the cube): steps outside the region are marked
        ``extrapolated``.

    Returns
    -------
    SteepestPath
    """
    if goal not in GOALS:
        raise InputError(f"--goal: expected max or min, got {goal!r}")
    cats = [f.name for f in fit.factors if getattr(f, "categorical", False)]
    if cats:
        raise InputError(f"{fit.response}: the model has the categorical factor(s) {', '.join(cats)}: a steepest "
                         "path moves numeric factors only; fix the level (a campaign's optimize.fixed, or a CSV's "
                         "rows of that level alone)")
    if by not in BY:
        raise InputError(f"--by: expected largest or distance, got {by!r}")
    if not (np.isfinite(step_size) and 0 < step_size <= MAX_STEP):  # 1e308 overflowed the ridge's radius
        raise InputError(f"--step-size: must be a positive number up to {MAX_STEP:g} coded units, got {step_size}")
    if steps < 1:
        raise InputError(f"--steps: must be at least 1, got {steps}")
    sgn, warnings = _direction(fit, goal), []
    coded = dict(zip(fit.coefficients.term, fit.coefficients.coef))
    parts = quadratic_parts(coded, fit.names)
    if canonical is not None:
        points, first = _canonical_points(fit, canonical, steps, step_size, sgn)
        method = "canonical"
    elif parts is not None:
        _, b, B = parts
        points = [ridge_point(b, B, s * step_size, sgn > 0) for s in range(steps + 1)]
        first = points[1] / np.linalg.norm(points[1])
        method = "ridge"
    else:
        b = _linear_part(fit)
        if not np.any(b):
            raise InputError(f"{fit.response}: the model has no main effect, so there is no direction to move in")
        if any(sum(e) > 1 for e in fit.predictor.exponents.astype(int).tolist()):
            warnings.append(f"the {fit.model} model has interaction terms: the path follows its linear part only")
        d = sgn * b
        delta = step_size * d / (np.abs(d).max() if by == "largest" else np.linalg.norm(d))
        points = [s * delta for s in range(steps + 1)]
        first = d / np.linalg.norm(d)
        method = "first-order"
    if fit.curvature is not None and fit.curvature.significant:
        warnings.append("curvature is significant: the first-order model may mislead beyond the design region")
    pred = fit.predict(np.array(points), coded=True).mean
    path, ended = _kept_steps(fit, points, pred, limits, constraints, radius)
    if ended:
        warnings.append(f"the path ends at step {len(path) - 1}: {ended}" if path else
                        f"the path has no step: {ended} (its start)")
    warnings += _extrapolation_warning(path, radius)
    model = {"model": fit.model, "transform": fit.transform, "terms": list(fit.terms),
             "coefficients": {t: float(c) for t, c in coded.items()}, "r2": fit.stats.r2,
             "adj_r2": fit.stats.adj_r2}
    return SteepestPath(fit.response, goal, method, by, float(step_size), dict(zip(fit.names, map(float, first))),
                        tuple(path), plain(fit.curvature), model, tuple(warnings), ended=ended)
