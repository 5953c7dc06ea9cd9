"""The base of the small frozen result types: ``to_dict()`` for JSON, and read access by key.

Results were plain dicts before 0.3 (``fit.lack_of_fit["p"]``, ``confirm(...)["passed"]``);
``record[key]`` and ``record.get(key)`` keep that code working by reading the
record's JSON shape, while new code reads attributes.
"""
from __future__ import annotations

from dataclasses import fields, is_dataclass
from math import isfinite

import numpy as np


def plain(value):
    """``value`` in JSON's terms: records as dicts, tuples as lists, numpy scalars as numbers, NaN/inf as None."""
    if isinstance(value, Record):
        return value.to_dict()
    if isinstance(value, dict):
        return {k: plain(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        if all(type(v) is float for v in value):  # a value a run (leverage): no call a value
            return [v if isfinite(v) else None for v in value]
        return [plain(v) for v in value]
    if isinstance(value, (bool, np.bool_)):
        return bool(value)
    if isinstance(value, (np.integer,)):
        return int(value)
    if isinstance(value, (float, np.floating)):
        return float(value) if np.isfinite(value) else None
    return value


def plain_records(df) -> list[dict]:
    """``[{k: plain(v) for k, v in r.items()} for r in df.to_dict("records")]``, worked out a column at a time
    (a numeric or boolean column in one ``tolist``): the same values, without a call a cell.

    Parameters
    ----------
    df : DataFrame
        A table of results (a fit's coefficients, ANOVA or diagnostics); a repeated column name is read as
        ``to_dict`` reads it (the last one).

    Returns
    -------
    list of dict
        A row's column names and values in JSON's terms, for each row.
    """
    cols = list(df.columns)
    if len(set(cols)) < len(cols):  # the last of a repeated name wins, as in to_dict
        return [{k: plain(v) for k, v in r.items()} for r in df.to_dict("records")]
    return [dict(zip(cols, row)) for row in zip(*(_plain_column(df[c]) for c in cols))] if len(df) else []


def _plain_column(s) -> list:
    """One column's values as :func:`plain_records` gives them."""
    kind = s.dtype.kind if isinstance(s.dtype, np.dtype) else ""
    if kind in "biu" and kind:
        return s.to_numpy().tolist()
    if kind == "f":
        a = s.to_numpy()
        values = a.tolist()
        return values if np.isfinite(a).all() else [v if np.isfinite(v) else None for v in values]
    return [plain(r[s.name]) for r in s.to_frame().to_dict("records")]


class Record:
    """A frozen dataclass result whose ``to_dict()`` is its fields in JSON's terms (override to reshape)."""

    def to_dict(self) -> dict:
        assert is_dataclass(self)
        return {f.name: plain(getattr(self, f.name)) for f in fields(self)}

    def __getitem__(self, key: str):
        return self.to_dict()[key]

    def get(self, key: str, default=None):
        return self.to_dict().get(key, default)

    def __contains__(self, key: str) -> bool:
        return key in self.to_dict()

    def keys(self):
        """The JSON shape's keys (so that ``dict(record)`` and ``{**record}`` read it as the mapping it was)."""
        return self.to_dict().keys()


class Shaped(Record):
    """A :class:`Record` that equals its JSON shape too: ``record == record.to_dict()`` (for the results that
    were dicts: code that compared them with a dict keeps working).  Declare it with
    ``@dataclass(frozen=True, eq=False)`` so that this ``__eq__`` is the one used."""

    def __eq__(self, other):
        if isinstance(other, (dict, Record)):
            return self.to_dict() == (other if isinstance(other, dict) else other.to_dict())
        return NotImplemented

    __hash__ = None
