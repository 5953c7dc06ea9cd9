"""Result records: JSON's terms for numpy values, and read access by key."""
import math
from dataclasses import dataclass

import numpy as np
import pytest

from rsm_tune.records import Record, plain


@dataclass(frozen=True)
class _Pair(Record):
    a: float
    b: tuple


def test_plain_values():
    assert plain(np.float64(1.5)) == 1.5 and type(plain(np.float64(1.5))) is float
    assert plain(np.int64(3)) == 3 and type(plain(np.int64(3))) is int
    assert plain(np.bool_(True)) is True
    assert plain(math.nan) is None and plain(np.inf) is None
    assert plain({"k": (1, np.float32(2.0))}) == {"k": [1, 2.0]}


def test_record_to_dict_and_keys():
    r = _Pair(np.float64(2.0), (np.nan, 1))
    assert r.to_dict() == {"a": 2.0, "b": [None, 1]}
    assert r["a"] == 2.0 and r.get("missing", 7) == 7 and "b" in r
    assert plain({"inner": r}) == {"inner": {"a": 2.0, "b": [None, 1]}}


def _typed(rows):
    """Each value with its type (and a float's sign): equal only when the values are the same Python objects'
    kind, -0.0 apart from 0.0."""
    return [{k: (type(v).__name__, math.copysign(1, v) if isinstance(v, float) else None, v) for k, v in r.items()}
            for r in rows]


def test_plain_records_are_to_dict_records_made_plain():
    import pandas as pd

    from rsm_tune.records import plain_records

    df = pd.DataFrame({"x": [1.5, np.nan, -0.0, np.inf], "n": np.arange(4), "ok": [True, False, True, False],
                       "name": ["a", None, "c", "d"], "boxed": [np.float64(1), np.int64(2), np.bool_(True), (1, 2)],
                       "nullable": pd.array([1, None, 3, 4], dtype="Int64"), "single": np.ones(4, np.float32),
                       7: [1, 2, 3, 4]})
    by_hand = [{"x": 1.5, "n": 0, "ok": True, "name": "a", "boxed": 1.0, "single": 1.0, 7: 1},
               {"x": None, "n": 1, "ok": False, "name": None, "boxed": 2, "single": 1.0, 7: 2},
               {"x": -0.0, "n": 2, "ok": True, "name": "c", "boxed": True, "single": 1.0, 7: 3},
               {"x": None, "n": 3, "ok": False, "name": "d", "boxed": [1, 2], "single": 1.0, 7: 4}]
    got = plain_records(df)
    assert _typed([{k: v for k, v in r.items() if k != "nullable"} for r in got]) == _typed(by_hand)
    expected = [{k: plain(v) for k, v in r.items()} for r in df.to_dict("records")]
    assert _typed(got) == _typed(expected)
    assert plain_records(df.iloc[:0]) == []
    twice = pd.DataFrame([[1.0, 2.0]], columns=["a", "a"])
    with pytest.warns(UserWarning):  # pandas says that to_dict keeps one of them, the last
        assert plain_records(twice) == [{"a": 2.0}]


def test_a_list_of_floats_is_made_plain_as_each_float():
    values = (0.5, math.nan, -math.inf, 2.0)
    assert plain(values) == [0.5, None, None, 2.0]
    assert plain([0.5, np.float64(math.nan), 1]) == [0.5, None, 1]
