"""The comparison report: DIR/report.html and DIR/report.md of a planner comparison."""
from __future__ import annotations

from ..contracts import RunStatus
from .render import _env


def render_comparison(study, frame, result: dict, figures: list[str]) -> dict:
    """The comparison's HTML and Markdown reports (file name -> text); figures are paths relative to the folder."""
    counts = frame.groupby(["arm", "status"]).size().unstack(fill_value=0).to_dict("index") if len(frame) else {}
    failed = frame[frame.status != RunStatus.OK][["run_id", "arm", "scenario", "status", "error"]].to_dict("records") \
        if len(frame) else []
    ctx = {"study": study, "spec": study.spec, "result": result, "figures": figures, "counts": counts,
           "failed": failed[:50], "n_failed": len(failed), "n_runs": len(frame)}
    return {"report.html": _env().get_template("compare.html.j2").render(**ctx),
            "report.md": _env(markdown=True).get_template("compare.md.j2").render(**ctx)}
