"""The tuner comparison's report: DIR/report.html, DIR/report.md and the held-out desirability figure."""
from __future__ import annotations

import io

import matplotlib.pyplot as plt

from ..summary import scenario_words
from ..tunerresult import TunerResult
from . import goalplots
from .templating import _env

FIGURE = "figures/heldout_desirability.png"


def render_tuners(result: TunerResult) -> dict:
    """File name -> content (text, or PNG bytes) of the report of ``result`` (or tuners.json's mapping, read as
    one)."""
    if isinstance(result, dict):
        result = TunerResult.from_dict(result)
    fig = goalplots.tuner_desirability(result)
    buf = io.BytesIO()
    fig.savefig(buf, format="png")
    plt.close(fig)
    ctx = {"r": result, "figure": FIGURE, "w": scenario_words({"workshop": result.workshop})}
    return {FIGURE: buf.getvalue(), "report.html": _env().get_template("tuners.html.j2").render(**ctx),
            "report.md": _env(markdown=True).get_template("tuners.md.j2").render(**ctx)}
