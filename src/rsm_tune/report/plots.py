"""The report's figures by name, and the PNG bytes of one: each figure function returns a matplotlib Figure
(Agg backend), drawn by the modules of its kind: :mod:`rsm_tune.report.diagnostics` (a model's diagnostics,
the design's FDS curve), :mod:`rsm_tune.report.surfaces` (perturbation, surfaces, contours) and
:mod:`rsm_tune.report.goalplots` (desirability, overlay, Pareto front, the tuners' held-out desirability),
on what :mod:`rsm_tune.report.drawing` and :mod:`rsm_tune.report.slices` share.

A figure is named by its function's name (a report's figure task, drawn in a worker process, carries the
name); :func:`png` draws it.  This module's import closure is the drawing code of every figure
(:func:`rsm_tune.report.figuretasks.drawing_code`).
"""
from __future__ import annotations

import io

from matplotlib.layout_engine import PlaceHolderLayoutEngine

from . import diagnostics, goalplots, surfaces

#: every figure function by its name: a module's public functions that draw a figure
DRAWN = {fn.__name__: fn for fn in (
    diagnostics.normal_probability, diagnostics.residuals_vs_predicted, diagnostics.residuals_vs_run,
    diagnostics.predicted_vs_actual, diagnostics.box_cox_plot, diagnostics.cooks_distance, diagnostics.fds,
    surfaces.perturbation, surfaces.surface, surfaces.contour,
    goalplots.desirability_ramp, goalplots.desirability_contour, goalplots.overlay, goalplots.pareto_plot,
    goalplots.tuner_desirability)}


def png(fn: str, args: tuple) -> bytes:
    """The PNG bytes of the figure that the function named ``fn`` (a key of :data:`DRAWN`) draws from ``args``.

    A figure laid out by ``tight_layout`` keeps a placeholder layout engine, for which ``savefig`` draws the
    whole figure once more before it renders it (a layout pass that does nothing for a placeholder); the
    engine is dropped first, and the figure is drawn once, to the same bytes.
    """
    fig = DRAWN[fn](*args)
    if isinstance(fig.get_layout_engine(), PlaceHolderLayoutEngine):
        fig.set_layout_engine(None)
    buf = io.BytesIO()
    fig.savefig(buf, format="png")
    return buf.getvalue()
