"""Result records: JSON's terms for numpy values, and read access by key."""
import math
from dataclasses import dataclass

import numpy as np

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
