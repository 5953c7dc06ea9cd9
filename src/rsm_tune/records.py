"""The base of the small frozen result types: ``to_dict()`` for JSON, and read access by key.

Results were plain dicts before 0.3 (``fit.lack_of_fit["p"]``, ``confirm(...)["passed"]``);
``record[key]`` and ``record.get(key)`` keep that code working by reading the
record's JSON shape, while new code reads attributes.
"""
from __future__ import annotations

from dataclasses import fields, is_dataclass

import numpy as np


def plain(value):
    """``value`` in JSON's terms: records as dicts, tuples as lists, numpy scalars as numbers, NaN/inf as None."""
    if isinstance(value, Record):
        return value.to_dict()
    if isinstance(value, dict):
        return {k: plain(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [plain(v) for v in value]
    if isinstance(value, (bool, np.bool_)):
        return bool(value)
    if isinstance(value, (np.integer,)):
        return int(value)
    if isinstance(value, (float, np.floating)):
        return float(value) if np.isfinite(value) else None
    return value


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
