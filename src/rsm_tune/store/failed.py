"""The runs of which not one succeeded (a part of :mod:`rsm_tune.store`): :class:`AllFailed`, what
validation.json, comparison.json and tuners.json hold under ``failed``."""
from __future__ import annotations

from dataclasses import dataclass

import pandas as pd

from ..contracts import RunStatus
from ..records import Shaped
from .reading import first_error


@dataclass(frozen=True, eq=False)
class AllFailed(Shaped):
    """A set of runs of which not one succeeded (a point's held-out runs, an arm's, a tuner's training or held-out
    runs): what validation.json, comparison.json and tuners.json hold under ``failed``.

    Attributes
    ----------
    runs : int
        How many runs there were (every one failed).
    error : str or None
        The first error (:func:`first_error`).
    text : str
        What a report row says in place of a number: ``failed: N of N runs (stage); the first error: ...``.
    stage : str, optional
        Which runs (``training``, ``held-out``), when the caller names them.
    """

    runs: int
    error: str | None
    text: str
    stage: str | None = None

    @classmethod
    def from_dict(cls, data) -> "AllFailed":
        """The failure of a file's ``failed`` entry (its :meth:`to_dict`), or ``data`` itself when typed already."""
        if isinstance(data, AllFailed):
            return data
        return cls(data["runs"], data.get("error"), data["text"], data.get("stage"))

    def to_dict(self) -> dict:
        return {"runs": self.runs, **({"stage": self.stage} if self.stage else {}), "error": self.error,
                "text": self.text}

    def summary(self) -> str:
        return self.text


def every_run_failed(runs: pd.DataFrame, stage: str | None = None) -> AllFailed | None:
    """The :class:`AllFailed` of ``runs`` (a store frame's rows) when there are some and not one of them
    succeeded, else None (``stage`` names them in its text).  A set of failed runs is never a number."""
    if runs.empty or (runs.status == RunStatus.OK).any():
        return None
    n, error = int(len(runs)), first_error(runs)
    text = f"failed: {n} of {n} runs" + (f" ({stage})" if stage else "") + (
        f"; the first error: {error}" if error else "")
    return AllFailed(n, error, text, stage)


def failures(data) -> dict:
    """Name -> :class:`AllFailed` of a file's ``failed`` mapping (typed or not; empty for none)."""
    return {k: AllFailed.from_dict(v) for k, v in (data or {}).items()}
