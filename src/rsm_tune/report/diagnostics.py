"""A fitted model's diagnostic figures, one response at a time (normal probability, residuals against the
prediction and the run order, predicted against actual, Box-Cox, Cook's distance), and the design's
fraction-of-design-space curve.
"""
from __future__ import annotations

import numpy as np
from matplotlib.collections import LineCollection
from scipy import stats

from ..transforms import parse_transform
from .drawing import _model_label, _scaled_label, _subplots
from .modelgrid import LIMIT, POINT


def normal_probability(resp: dict, name: str):
    r = np.array([d["ext_studentized"] for d in resp["diagnostics"]], dtype=float)
    r = r[np.isfinite(r)]
    fig, ax = _subplots((5, 4))
    (osm, osr), (slope, icept, _) = stats.probplot(r, dist="norm")
    ax.plot(osr, osm, "o", color=POINT)
    xs = np.linspace(osr.min(), osr.max(), 2) if len(osr) else np.array([0, 1])
    ax.plot(xs, (xs - icept) / slope if slope else xs, color="0.4", linewidth=1)
    ax.set_xlabel("externally studentized residual")
    ax.set_ylabel("normal quantile")
    ax.set_title(f"{name}: normal probability plot of residuals")
    fig.tight_layout()
    return fig


def _residual_axes(ax, x, r, xlabel, title):
    ax.plot(x, r, "o", color=POINT)
    finite = np.abs(np.asarray(r, float))[np.isfinite(r)]  # a constant response's are all undefined (0 / 0)
    lim = max(3.5, finite.max() * 1.1 if len(finite) else 3.5)
    for v in (-3, 3):
        ax.axhline(v, color=LIMIT, linestyle="--", linewidth=1)
    ax.axhline(0, color="0.5", linewidth=0.8)
    ax.set_ylim(-lim, lim)
    ax.set_xlabel(xlabel)
    ax.set_ylabel("externally studentized residual")
    ax.set_title(title)


def residuals_vs_predicted(resp: dict, name: str, units: str = ""):
    d = resp["diagnostics"]
    fig, ax = _subplots((5, 4))
    _residual_axes(ax, [x["predicted"] for x in d], np.array([x["ext_studentized"] for x in d], float),
                   f"predicted {_model_label(resp, name, units)}", f"{name}: residuals vs predicted (limits +-3)")
    fig.tight_layout()
    return fig


def residuals_vs_run(resp: dict, name: str):
    d = sorted(resp["diagnostics"], key=lambda x: x["run"])
    fig, ax = _subplots((5, 4))
    _residual_axes(ax, [x["run"] for x in d], np.array([x["ext_studentized"] for x in d], float),
                   "run order", f"{name}: residuals vs run order (limits +-3)")
    ax.plot([x["run"] for x in d], [x["ext_studentized"] for x in d], color=POINT, alpha=0.3)
    fig.tight_layout()
    return fig


def predicted_vs_actual(resp: dict, name: str, units: str = ""):
    """Predicted against actual on the scale the model was fitted on, which the axis labels name."""
    d = resp["diagnostics"]
    a = np.array([x["actual"] for x in d])
    p = np.array([x["predicted"] for x in d])
    fig, ax = _subplots((5, 4))
    ax.plot(a, p, "o", color=POINT)
    lo, hi = min(a.min(), p.min()), max(a.max(), p.max())
    ax.plot([lo, hi], [lo, hi], color="0.4", linewidth=1)
    label = _scaled_label(resp, name, units)
    ax.set_xlabel(f"actual {label}")
    ax.set_ylabel(f"predicted {label}")
    ax.set_title(f"{name}: predicted vs actual")
    fig.tight_layout()
    return fig


def _transform_lambda(transform: str) -> float | None:
    """The Box-Cox lambda of a transform: 1 for none, 0 for log, ln and log10, L for power:L; None for logit
    (of no power)."""
    kind, lam = parse_transform(transform)
    return {"none": 1.0, "log": 0.0, "ln": 0.0, "log10": 0.0, "sqrt": 0.5, "inverse": -1.0}.get(kind, lam)


def box_cox_plot(resp: dict, name: str):
    """The Box-Cox curve, its 95 % interval, the best lambda and the transform in use, marked by name."""
    bc = resp.get("box_cox")
    fig, ax = _subplots((5, 4))
    if not bc or "curve" not in bc:
        ax.text(0.5, 0.5, "Box-Cox needs a positive response", ha="center", va="center", transform=ax.transAxes)
        ax.set_title(f"{name}: Box-Cox")
        ax.set_xlabel("lambda")
        ax.set_ylabel("ln(residual SS)")
        return fig
    c = bc["curve"]
    ax.plot(c["lambda"], c["ln_sse"], color=POINT)
    ax.axhline(c["limit"], color=LIMIT, linestyle="--", linewidth=1, label="95% limit")
    ax.axvline(bc["lambda"], color="green", linewidth=1, label=f"best lambda {bc['lambda']:.2f}")
    t = resp.get("transform", "none")
    lam = _transform_lambda(t)
    if lam is None:  # a logit is no power: named, with no line
        ax.plot([], [], " ", label=f"current: {t} (no Box-Cox lambda)")
    else:
        ax.axvline(lam, color="0.3", linestyle=":", linewidth=1, label=f"current: {t} (lambda {lam:g})")
    ax.axvspan(bc["ci"][0], bc["ci"][1], color="green", alpha=0.08)
    ax.set_xlabel("lambda")
    ax.set_ylabel("ln(residual SS)")
    ax.set_title(f"{name}: Box-Cox (recommended: {bc['recommended']})")
    ax.legend()
    fig.tight_layout()
    return fig


def cooks_distance(resp: dict, name: str):
    d = sorted(resp["diagnostics"], key=lambda x: x["run"])
    runs = [x["run"] for x in d]
    cd = [x["cooks_d"] if x["cooks_d"] is not None else 0.0 for x in d]
    fig, ax = _subplots((5, 4))
    # the stems ax.vlines(runs, 0, cd) draws, made from one array: vlines makes each from a masked array (a
    # tenth of a second for 10,000 runs); the same lines, limits and pixels
    stems = np.zeros((len(runs), 2, 2))
    stems[:, :, 0] = np.asarray(runs, dtype=float)[:, None]
    stems[:, 1, 1] = cd
    if runs:  # vlines of no runs adds no limits
        ax.add_collection(LineCollection(stems, colors=POINT))
    ax.plot(runs, cd, "o", color=POINT)
    ax.axhline(1.0, color=LIMIT, linestyle="--", linewidth=1, label="D = 1")
    ax.set_xlabel("run order")
    ax.set_ylabel("Cook's distance")
    ax.set_title(f"{name}: Cook's distance")
    ax.legend()
    fig.tight_layout()
    return fig


def fds(evaluation: dict):
    """The design's fraction-of-design-space curve (evaluation.json's ``fds``): the standard error of the
    predicted mean, in units of sigma, against the fraction of the design region at or below it."""
    curve = evaluation["fds"]
    fig, ax = _subplots((5, 4))
    ax.plot(curve["fractions"], curve["std_error"], "-", color=POINT)
    ax.set_xlabel("fraction of the design space")
    ax.set_ylabel("standard error of the mean (sigma)")
    ax.set_xlim(0, 1)
    ax.set_title(f"fraction of design space: {evaluation['model']} model, {evaluation['runs']} runs")
    ax.grid(True, linewidth=0.3)
    fig.tight_layout()
    return fig
