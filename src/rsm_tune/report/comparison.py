"""The comparison report: DIR/report.html and DIR/report.md of a planner comparison."""
from __future__ import annotations

import re
from pathlib import PurePosixPath

from ..comparison import ComparisonResult
from ..contracts import RunStatus
from ..summary import note_numbers
from .templating import _env


def caption(path: str) -> str:
    """A figure's caption in words from its file name: ``figures/path_3_APFA__tuned.png`` -> ``Path 3 APFA tuned``."""
    words = re.sub(r"[_\s]+", " ", PurePosixPath(path).stem).strip()
    return words[:1].upper() + words[1:]


def render_comparison(study, frame, result: ComparisonResult, figures: list[str]) -> dict:
    """The comparison's HTML and Markdown reports (file name -> text) of ``result`` (or comparison.json's mapping,
    read as one); figures are paths relative to the folder."""
    if isinstance(result, dict):
        result = ComparisonResult.from_dict(result)
    counts = frame.groupby(["arm", "status"]).size().unstack(fill_value=0).to_dict("index") if len(frame) else {}
    failed = frame[frame.status != RunStatus.OK][["run_id", "arm", "scenario", "status", "error"]].to_dict("records") \
        if len(frame) else []
    notes, note_ids = note_numbers({"metrics": result.metrics})
    # a metric named ..._s is in seconds: below one, its cells read in ms (summary.human)
    metric_units = {m: "s" if m.endswith("_s") else "" for m in result.metrics}
    ctx = {"study": study, "spec": study.spec, "result": result, "counts": counts, "metric_units": metric_units,
           "figures": [{"path": f, "caption": caption(f)} for f in figures],
           "failed": failed[:50], "n_failed": len(failed), "n_runs": len(frame), "notes": notes, "note_ids": note_ids}
    return {"report.html": _env().get_template("compare.html.j2").render(**ctx),
            "report.md": _env(markdown=True).get_template("compare.md.j2").render(**ctx)}
