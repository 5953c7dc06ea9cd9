"""What every report figure shares: the style, a figure on its own Agg canvas, the labels and titles, the
layout with its legend below, the grid a two-factor slice predicts on, the stored model evaluated there and
the colour scale of its contours.

Figures are drawn from stored results (analysis.json entries, optimum.json, the runs table); model
surfaces are evaluated from the stored coefficients (each entry's :class:`rsm_tune.modelspec.ModelSpec`),
never refitted.  Importing this module selects matplotlib's Agg backend and sets the figures' style
(:data:`STYLE`), which every figure module imports it for.
"""
from __future__ import annotations

import textwrap

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.backends.backend_agg import FigureCanvasAgg  # noqa: E402
from matplotlib.colors import LogNorm  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402

from ..transforms import label as transform_label  # noqa: E402
from ..transforms import parse_transform  # noqa: E402
from .modelgrid import _resp_label  # noqa: E402

STYLE = {"figure.dpi": 90, "axes.grid": True, "grid.alpha": 0.3, "axes.titlesize": 11, "axes.labelsize": 10,
         "font.size": 9, "axes.spines.top": False, "axes.spines.right": False, "legend.fontsize": 8}
plt.rcParams.update(STYLE)


def _figure(figsize) -> Figure:
    """A figure on its own Agg canvas, outside pyplot: no figure manager to make and close, the same pixels."""
    fig = Figure(figsize=figsize)
    FigureCanvasAgg(fig)
    return fig


def _subplots(figsize, nrows: int = 1, ncols: int = 1, **kw):
    """``(figure, axes)`` as ``plt.subplots`` makes them, on :func:`_figure`'s figure."""
    fig = _figure(figsize)
    return fig, fig.subplots(nrows, ncols, **kw)


def _model_label(resp: dict, name: str, units: str = "") -> str:
    """The response as the model sees it: ``ln(runtime)`` on the log scale, else with its units."""
    t = resp.get("transform", "none")
    return _resp_label(name, units) if t == "none" else transform_label(t, name)


def _scaled_label(resp: dict, name: str, units: str = "") -> str:
    """The response on the model's scale, naming it: ``ln(t) (log scale)``, or ``t (ms)`` untransformed."""
    t = resp.get("transform", "none")
    if t == "none":
        return _resp_label(name, units)
    kind, lam = parse_transform(t)
    return f"{_model_label(resp, name, units)} ({kind if lam is None else f'power {lam:g}'} scale)"


def _title(ax, text: str, width: int = 48) -> None:
    """A title wrapped onto lines of at most ``width`` characters, so that it is never clipped."""
    ax.set_title("\n".join(textwrap.wrap(text, width)) or text)


def _colour_scale(resp: dict, Z: np.ndarray, n: int = 14):
    """Contour levels and colour norm for ``Z``, in the response's units.

    Parameters
    ----------
    resp : dict
        The response's stored analysis entry (its ``transform`` is read).
    Z : numpy.ndarray
        The back-transformed model over the grid.
    n : int
        The number of levels.

    Returns
    -------
    tuple
        ``(levels, norm)``: for a log-transformed, positive response, ``n`` geometrically spaced levels and a
        ``LogNorm``; otherwise ``(n, None)``, linear levels chosen by matplotlib.
    """
    kind, _ = parse_transform(resp.get("transform", "none"))
    lo, hi = float(np.nanmin(Z)), float(np.nanmax(Z))
    if kind in ("log", "log10") and np.all(np.isfinite(Z)) and 0 < lo < hi:
        return np.geomspace(lo, hi, n), LogNorm(lo, hi)
    return n, None


def _layout(fig, ax, legend: bool = False) -> None:
    """Lay the figure out; with ``legend``, the axes' legend goes below the plot, outside every axes.

    Parameters
    ----------
    fig : matplotlib.figure.Figure
        The figure.
    ax : matplotlib.axes.Axes
        The axes whose labelled artists the legend names.
    legend : bool
        Draw the legend: outside the axes, so that it never covers the optimum or a run, wherever they lie.
    """
    if not legend:
        fig.tight_layout()
        return
    handles, labels = ax.get_legend_handles_labels()
    rows = -(-len(handles) // 3)  # at most three entries a row
    fig.legend(handles, labels, loc="lower center", ncol=min(len(handles), 3), frameon=False, fontsize=8)
    fig.tight_layout(rect=(0, 0.07 * rows, 1, 1))
