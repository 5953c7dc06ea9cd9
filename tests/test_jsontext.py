"""An output file's JSON text: the standard library's ``json.dumps(data, indent=1, default=float)``, to the byte."""
import json
import math

import numpy as np
import pytest

from rsm_tune.jsontext import json_text


def _standard(data) -> str:
    return json.dumps(data, indent=1, default=float) + "\n"


def test_a_table_of_runs_by_hand():
    assert json_text({"rows": [{"a": 1, "b": 0.5}, {}], "n": []}) == (
        '{\n "rows": [\n  {\n   "a": 1,\n   "b": 0.5\n  },\n  {}\n ],\n "n": []\n}\n')


@pytest.mark.parametrize("data", [
    {}, [], 0, -0.0, "text", None, True, np.float64(2.5), np.int64(3), np.bool_(False),
    {"a": [1, 2.5, np.float64(3.1), np.int64(4), np.bool_(True), None, True, "é\n\"x", math.nan, -math.inf]},
    {3: {}, 2.5: [], None: [[]], True: {"x": math.nan, "y": -0.0}, False: (1, 2)},
    {"deep": {"er": [{"k": np.float32(0.1)}, {}, [[], [{}]]]}, "big": 10 ** 30, "tiny": -1e-300},
    [{"run": i, "value": i / 7, "ok": i % 2 == 0, "note": None} for i in range(50)],
])
def test_the_standard_text(data):
    assert json_text(data) == _standard(data)


def test_random_nested_values():
    rng = np.random.default_rng(5)

    def value(depth):
        kind = rng.integers(0, 7 if depth < 4 else 4)
        if kind == 0:
            return float(rng.normal() * 10.0 ** rng.integers(-5, 6))
        if kind == 1:
            return int(rng.integers(-1000, 1000))
        if kind == 2:
            return [None, True, False, "s\u00e9\t", math.inf][rng.integers(0, 5)]
        if kind == 3:
            return np.float64(rng.normal())
        if kind in (4, 5):
            return {f"k{i}": value(depth + 1) for i in range(rng.integers(0, 5))}
        return [value(depth + 1) for _ in range(rng.integers(0, 5))]

    for _ in range(200):
        data = value(0)
        assert json_text(data) == _standard(data)


def test_what_the_standard_encoder_refuses():
    with pytest.raises(TypeError):
        json_text({"a": object()})
    with pytest.raises(TypeError):
        json_text({(1, 2): 3})


@pytest.mark.parametrize("rows", [
    [{"run": i, "x": i / 7, "ok": i % 3 == 0, "note": None, "w": "a,b" if i % 2 else "c"} for i in range(5000)],
    [{"a%s": i, "b": math.nan if i % 2 else -0.0} for i in range(3)],  # a key with %, NaN and -0.0 in one column
    [{"a": "x"}, {"a": 1.5}, {"a": None}],  # a column of strings and numbers
    [{"a": 1, "b": 2}, {"b": 2, "a": 1}],  # the same keys in another order: not a table
    [{"a": 1}, {"a": np.float64(2.0)}],  # a numpy number: not a table (default=float, one value at a time)
    [{"a": 1}, {"a": [1]}], [{"a": 1}, []], [{"\u00e9": "\u00fc\n"}] * 2,
])
def test_a_table_of_rows_written_a_column_at_a_time(rows):
    data = {"responses": {"y": {"diagnostics": rows}}}
    assert json_text(data) == _standard(data)
