"""Response transforms and the Box-Cox plot's numbers.

Transforms: ``none``, ``log`` (natural), ``log10``, ``sqrt``, ``inverse``
(1/y), ``power:L`` (y^L) and ``logit:LO:HI`` (``logit`` alone is
``logit:0:1``).  All but ``none`` and ``logit`` need positive responses
(``sqrt`` accepts zero).  Models are fitted and tested on the transformed
scale, as Design-Expert does; predictions can be transformed back.

The logit of a response bounded to [LO, HI] (a success rate in [0, 1]) is
``ln((y - LO) / (HI - y))``, and back ``LO + (HI - LO) / (1 + exp(-z))``, so
that every back-transformed prediction and interval end lies inside the
bounds.  A value outside the bounds is refused; a value at a bound (a success
rate of 1, common) has no logit, and is moved inside by :data:`LOGIT_OFFSET`
of the span, ``LO + 0.005 (HI - LO)`` or ``HI - 0.005 (HI - LO)`` (Design-Expert
offers such a constant for the same reason; the fit's warning says how many
were moved).

Box-Cox (Box and Cox 1964, as in Montgomery's *Design and Analysis of
Experiments*): for each lambda the model is refitted to the normalised
transform ``y(L) = (y^L - 1) / (L * g^(L - 1))`` (``g * ln y`` at L = 0, with
``g`` the geometric mean of y), whose residual sum of squares SS(L) is
comparable across L.  The best lambda minimises SS(L); its approximate 95 %
interval is ``{L : SS(L) <= SS_min * (1 + t^2(0.025, df) / df)}``, df the
residual degrees of freedom.  The recommended transform is the standard power
(-1, -0.5, 0, 0.5, 1, 2, 3) inside the interval nearest the best lambda, and
``none`` whenever 1 is inside it.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Callable

import numpy as np
from scipy import optimize, stats

from .errors import InputError, excerpt
from .records import Shaped

STANDARD = {-1.0: "inverse", -0.5: "power:-0.5", 0.0: "log", 0.5: "sqrt", 1.0: "none", 2.0: "power:2",
            3.0: "power:3"}


#: the largest power ``power:L`` may raise a response to (Box-Cox's lambdas lie within -3 and 3)
MAX_POWER = 10.0
#: the share of its span by which a value at a bound of ``logit:LO:HI`` is moved inside (module docstring)
LOGIT_OFFSET = 0.005


def logit_bounds(name: str) -> tuple[float, float] | None:
    """The bounds (LO, HI) of a ``logit`` transform, or None for any other."""
    base, _, arg = str(name).partition(":")
    if base != "logit":
        return None
    if not arg:
        return 0.0, 1.0
    parts = arg.split(":")
    try:
        lo, hi = (float(v) for v in parts) if len(parts) == 2 else (None, None)
    except ValueError:
        lo = hi = None
    if lo is None or not (math.isfinite(lo) and math.isfinite(hi) and lo < hi):
        raise InputError(f"transform: logit takes its bounds as logit:LO:HI with finite LO < HI (logit alone is "
                         f"logit:0:1), got {name!r}")
    return lo, hi


def parse_transform(name: str) -> tuple[str, float | None]:
    """``'power:0.3'`` -> ('power', 0.3); other names -> (name, None)."""
    base, _, arg = str(name).partition(":")
    if base == "power":
        try:
            lam = float(arg)
        except ValueError:
            raise InputError(f"transform: power needs a number, e.g. power:0.5, got {excerpt(name)}") from None
        if not (abs(lam) <= MAX_POWER and lam != 0):  # NaN, inf and 1e300 overflowed the fits; y^0 is constant
            raise InputError(f"transform: {excerpt(name)}: the power must be a non-zero number from -{MAX_POWER:g} to "
                             f"{MAX_POWER:g} (log is the power 0 of Box-Cox)")
        return "power", lam
    if base == "logit":
        logit_bounds(name)
        return "logit", None
    if base not in ("none", "log", "ln", "log10", "sqrt", "inverse"):
        raise InputError(f"transform: unknown transform {excerpt(name)} "
                         "(known: none, log, log10, sqrt, inverse, power:L, logit:LO:HI)")
    return ("log" if base == "ln" else base), None


def _logit(lo: float, hi: float) -> Callable[[np.ndarray], np.ndarray]:
    """``ln((y - lo) / (hi - y))``, a value at a bound first moved inside by :data:`LOGIT_OFFSET` of the span."""
    eps = LOGIT_OFFSET * (hi - lo)

    def f(y):
        y = np.clip(np.asarray(y, dtype=float), lo + eps, hi - eps)
        return np.log((y - lo) / (hi - y))
    return f


def _expit(lo: float, hi: float) -> Callable[[np.ndarray], np.ndarray]:
    """The logit's inverse, ``lo + (hi - lo) / (1 + exp(-z))`` (inside [lo, hi] for every z)."""
    def f(z):
        with np.errstate(over="ignore"):
            return lo + (hi - lo) / (1.0 + np.exp(-np.asarray(z, dtype=float)))
    return f


def forward(name: str) -> Callable[[np.ndarray], np.ndarray]:
    kind, lam = parse_transform(name)
    if kind == "logit":
        return _logit(*logit_bounds(name))
    return {"none": lambda y: y, "log": np.log, "log10": np.log10, "sqrt": np.sqrt,
            "inverse": lambda y: 1.0 / y, "power": lambda y: np.power(y, lam)}[kind]


def backward(name: str) -> Callable[[np.ndarray], np.ndarray]:
    kind, lam = parse_transform(name)
    if kind == "logit":
        return _expit(*logit_bounds(name))
    return {"none": lambda z: z, "log": np.exp, "log10": lambda z: np.power(10.0, z),
            "sqrt": lambda z: np.square(np.maximum(z, 0.0)), "inverse": lambda z: 1.0 / z,
            "power": lambda z: np.power(np.maximum(z, 0.0), 1.0 / lam)}[kind]


def decreasing(name: str) -> bool:
    """True when the transform reverses order (so interval ends swap on the way back)."""
    kind, lam = parse_transform(name)
    return kind == "inverse" or (kind == "power" and lam < 0)


def check_domain(name: str, y: np.ndarray, label: str) -> None:
    kind, _ = parse_transform(name)
    if kind == "none":
        return
    if kind == "logit":
        lo, hi = logit_bounds(name)
        if np.any((y < lo) | (y > hi)):
            bad = y[(y < lo) | (y > hi)][0]
            raise InputError(f"{label}: the {name} transform needs values within its bounds [{lo:g}, {hi:g}] "
                             f"(got {bad:g})")
        return
    if kind == "sqrt" and np.any(y < 0):
        raise InputError(f"{label}: the sqrt transform needs non-negative values (min {y.min():g})")
    if kind != "sqrt" and np.any(y <= 0):
        raise InputError(f"{label}: the {name} transform needs positive values (min {y.min():g})")


def label(name: str, response: str) -> str:
    kind, lam = parse_transform(name)
    if kind == "power":
        return f"({response})^{lam:g}"
    if kind == "logit":
        lo, hi = logit_bounds(name)
        return f"logit({response})" if (lo, hi) == (0.0, 1.0) else f"logit(({response} - {lo:g}) / {hi - lo:g})"
    return {"none": response, "log": f"ln({response})", "log10": f"log10({response})",
            "sqrt": f"sqrt({response})", "inverse": f"1/({response})"}[kind]


def _boxcox_sse(lam: float, y: np.ndarray, X: np.ndarray, gm: float) -> float:
    if abs(lam) < 1e-12:
        z = gm * np.log(y)
    else:
        z = (np.power(y, lam) - 1.0) / (lam * gm ** (lam - 1.0))
    beta, *_ = np.linalg.lstsq(X, z, rcond=None)
    r = z - X @ beta
    return float(r @ r)


@dataclass(frozen=True, eq=False)
class BoxCoxCurve(Shaped):
    """The Box-Cox plot's numbers: JSON ``{"lambda", "ln_sse", "limit"}``.

    Attributes
    ----------
    lambdas : list of float
        The searched grid of lambdas (JSON ``lambda``).
    ln_sse : list of float
        ln SS(L) at each.
    limit : float
        ln of the 95 % interval's limit on SS(L).
    """

    lambdas: list
    ln_sse: list
    limit: float

    @classmethod
    def from_dict(cls, data: dict) -> "BoxCoxCurve":
        return cls(data["lambda"], data["ln_sse"], data["limit"])

    def to_dict(self) -> dict:
        return {"lambda": self.lambdas, "ln_sse": self.ln_sse, "limit": self.limit}

    def summary(self) -> str:
        return f"ln SS over {len(self.lambdas)} lambdas from {self.lambdas[0]:g} to {self.lambdas[-1]:g}"


@dataclass(frozen=True, eq=False)
class BoxCox(Shaped):
    """A Box-Cox search (:func:`box_cox`): analysis.json's ``box_cox`` of a response, ``{"lambda", "ci",
    "recommended", "sse_min", "edge", "note", "curve"}`` in this order (``curve`` absent when SS_min is 0).

    Attributes
    ----------
    lam : float
        The best lambda (JSON ``lambda``).
    ci : tuple of float
        Its approximate 95 % interval ``(left, right)`` (the grid's ends when SS_min is 0).
    recommended : str
        The transform recommended (see the module docstring).
    sse_min : float
        SS at the best lambda.
    edge : {"lower", "upper"} or None
        The end of the searched grid the best lambda sits at (within 1e-4), else None.
    note : str or None
        ``edge`` in words.
    curve : BoxCoxCurve or None
        The plot's numbers.
    """

    lam: float
    ci: tuple
    recommended: str
    sse_min: float
    edge: str | None = None
    note: str | None = None
    curve: BoxCoxCurve | None = None

    @classmethod
    def from_dict(cls, data: dict) -> "BoxCox":
        """The search of analysis.json's ``box_cox`` (its :meth:`to_dict`)."""
        curve = data.get("curve")
        return cls(data["lambda"], tuple(data["ci"]), data["recommended"], data["sse_min"], data.get("edge"),
                   data.get("note"), None if curve is None else BoxCoxCurve.from_dict(curve))

    def to_dict(self) -> dict:
        out = {"lambda": self.lam, "ci": list(self.ci), "recommended": self.recommended, "sse_min": self.sse_min,
               "edge": self.edge, "note": self.note}
        if self.curve is not None:
            out["curve"] = self.curve.to_dict()
        return out

    def summary(self) -> str:
        """``Box-Cox: best lambda 0.021, 95% CI [-0.412, 0.455], recommended transform: log`` (and the note)."""
        return (f"Box-Cox: best lambda {self.lam:.3f}, 95% CI [{self.ci[0]:.3f}, {self.ci[1]:.3f}], "
                f"recommended transform: {self.recommended}" + (f" ({self.note})" if self.note else ""))


def box_cox(y: np.ndarray, X: np.ndarray, lo: float = -3.0, hi: float = 3.0) -> BoxCox | None:
    """Best lambda, its 95 % interval and the recommended transform; None unless y > 0.

    ``edge`` is ``"lower"`` or ``"upper"`` when the best lambda sits at that end of the searched grid
    ``[lo, hi]`` (within 1e-4: the likelihood may rise beyond it, so the best lambda is not known), else None;
    ``note`` says so in words.

    Parameters
    ----------
    y : array
        The response, untransformed.
    X : array
        The model matrix (n x p).
    lo, hi : float
        The ends of the grid of lambdas searched.

    Returns
    -------
    BoxCox or None
        None for a response not all positive, or without residual degrees of freedom.
    """
    y = np.asarray(y, dtype=float)
    n, p = X.shape
    df = n - p
    if np.any(y <= 0) or df < 1:
        return None
    gm = float(np.exp(np.mean(np.log(y))))
    grid = np.linspace(lo, hi, 121)
    sse = np.array([_boxcox_sse(lam, y, X, gm) for lam in grid])
    i = int(np.argmin(sse))
    a, b = grid[max(i - 1, 0)], grid[min(i + 1, len(grid) - 1)]
    res = optimize.minimize_scalar(_boxcox_sse, bounds=(a, b), args=(y, X, gm), method="bounded",
                                   options={"xatol": 1e-8})
    best, smin = float(res.x), float(res.fun)
    edge = "lower" if best - lo <= 1e-4 else "upper" if hi - best <= 1e-4 else None
    note = None if edge is None else (
        f"the best lambda sits at the {edge} edge of the grid [{lo:g}, {hi:g}]: the likelihood may keep rising "
        f"beyond it, so the best lambda is {'at most' if edge == 'lower' else 'at least'} {best:.3g}")
    if smin <= 0:
        return BoxCox(best, (lo, hi), "none", smin, edge, note)
    limit = smin * (1.0 + stats.t.ppf(0.975, df) ** 2 / df)

    def excess(lam):
        return _boxcox_sse(lam, y, X, gm) - limit

    left = lo if excess(lo) <= 0 else optimize.brentq(excess, lo, best, xtol=1e-10)
    right = hi if excess(hi) <= 0 else optimize.brentq(excess, best, hi, xtol=1e-10)
    inside = [s for s in STANDARD if left <= s <= right]
    if 1.0 in inside:
        rec = "none"
    else:  # the standard power nearest the best lambda, inside the interval when one is
        rec = STANDARD[min(inside or STANDARD, key=lambda s: abs(s - best))]
    curve = BoxCoxCurve(grid.tolist(), np.log(np.maximum(sse, 1e-300)).tolist(), math.log(limit))
    return BoxCox(best, (float(left), float(right)), rec, smin, edge, note, curve)

