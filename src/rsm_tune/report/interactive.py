"""Interactive 3D response surfaces for the HTML report, drawn by plotly.js (the ``plotly`` extra).

plotly.js is written once per report, figures/plotly.min.js (no CDN: the report works offline); each surface is a JSON
figure (a grid of the stored model's predictions, :func:`rsm_tune.report.modelgrid.evaluate`) in a
``<script type="application/json">`` beside its ``<div>``.  Without plotly the report keeps its
static PNG surfaces and has no script at all.
"""
from __future__ import annotations

import json

import numpy as np
from markupsafe import Markup

from . import modelgrid, slices

GRID = 41  # points along each axis of an interactive surface, as the static one's


def plotly_js() -> str | None:
    """The plotly.js bundle that the installed plotly ships, or None when plotly is not installed."""
    try:
        from plotly.offline import get_plotlyjs  # the optional extra: absent, the report keeps its PNGs
    except ImportError:
        return None
    return get_plotlyjs()


def _safe_json(value) -> Markup:
    """JSON that can stand inside a ``<script>`` element: ``<``, ``>`` and ``&`` written as escapes, so that no
    name can close the element or open a tag."""
    text = json.dumps(value, allow_nan=False, separators=(",", ":"))
    return Markup(text.replace("<", "\\u003c").replace(">", "\\u003e").replace("&", "\\u0026"))


def _values(Z: np.ndarray) -> list:
    """Rows of 6-significant-digit floats (None where a prediction is not finite: plotly leaves a gap)."""
    return [[float(f"{v:.6g}") if np.isfinite(v) else None for v in row] for row in np.asarray(Z, float)]


def _outside_traces(resp: dict, factors, i: int, j: int, ref_coded, A, B, Z, ok, constraints) -> list:
    """The part of a surface outside the constraints (grey, translucent) and each constraint's boundary on it."""
    grey = [[0, "#bfbfbf"], [1, "#bfbfbf"]]
    out = [{"type": "surface", "x": _values(A[:1])[0], "y": _values(B[:, :1].T)[0],
            "z": _values(np.where(ok, np.nan, Z)), "colorscale": grey, "showscale": False, "opacity": 0.4,
            "name": modelgrid.OUTSIDE}]
    names = [f.name for f in factors]
    for L in slices.constraint_boundaries(constraints, factors, i, j, ref_coded):
        out.append({"type": "scatter3d", "mode": "lines", "name": "constraint boundary",
                    "x": _values(factors[i].decode(L[:, i])[None, :])[0],
                    "y": _values(factors[j].decode(L[:, j])[None, :])[0],
                    "z": _values(modelgrid.evaluate(resp, names, L)[None, :])[0],
                    "line": {"color": modelgrid.LIMIT, "width": 4, "dash": "dash"}})
    return out


def surface_figure(resp: dict, name: str, factors, i: int, j: int, ref_coded: np.ndarray, units: str = "",
                   optimum: bool = False, constraints=()) -> Markup:
    """The plotly figure (JSON, safe in a script element) of one response's surface over factors ``i`` and ``j``.

    Parameters
    ----------
    resp : dict
        The response's analysis.json entry.
    name, units : str
        The response and its units.
    factors : sequence of Factor
    i, j : int
        The factors of the x and y axes; the others are held at ``ref_coded``.
    ref_coded : numpy.ndarray
        Every factor's coded value.
    optimum : bool
        ``ref_coded`` is the optimum: mark it on the surface.
    constraints : sequence of LinearConstraint, optional
        The campaign's linear constraints: the surface outside them is drawn grey and translucent, apart
        from the coloured one, and their boundaries dashed on it (:func:`rsm_tune.report.slices.constraint_mask`).

    Returns
    -------
    markupsafe.Markup
        ``{"data": [surface, (optimum marker)], "layout": ...}`` as JSON.
    """
    X, A, B = modelgrid._grid(factors, i, j, ref_coded, n=GRID)
    names = [f.name for f in factors]
    Z = modelgrid.evaluate(resp, names, X).reshape(A.shape)
    label = modelgrid._resp_label(name, units)
    ok = slices.constraint_mask(constraints, factors, X, A.shape)
    data = [{"type": "surface", "x": _values(A[:1])[0], "y": _values(B[:, :1].T)[0],
             "z": _values(Z if ok is None else np.where(ok, Z, np.nan)),
             "colorscale": "Viridis", "colorbar": {"title": {"text": label}}, "name": name}]
    if ok is not None:
        data += _outside_traces(resp, factors, i, j, ref_coded, A, B, Z, ok, constraints)
    if optimum:
        z = float(modelgrid.evaluate(resp, names, np.asarray(ref_coded, float)[None, :])[0])
        data.append({"type": "scatter3d", "mode": "markers", "name": "optimum",
                     "x": [float(factors[i].decode(ref_coded[i]))], "y": [float(factors[j].decode(ref_coded[j]))],
                     "z": [z], "marker": {"size": 6, "color": "cyan", "line": {"color": "black", "width": 1}}})
    scene = {"xaxis": {"title": {"text": modelgrid.axis_label(factors[i])}},
             "yaxis": {"title": {"text": modelgrid.axis_label(factors[j])}}, "zaxis": {"title": {"text": label}}}
    where = modelgrid.at_levels(factors, ref_coded)
    layout = {"title": {"text": f"{name}: response surface over {factors[i].name} and {factors[j].name}{where}",
                        "font": {"size": 13}},
              "scene": scene, "width": 560, "height": 460, "margin": {"l": 0, "r": 0, "t": 40, "b": 0},
              "showlegend": False}
    return _safe_json({"data": data, "layout": layout})
