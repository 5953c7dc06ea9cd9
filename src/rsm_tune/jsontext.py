"""The JSON text of an output file: ``json.dumps(data, indent=1, default=float)``, made faster.

With an indent, the standard library encodes in Python, a generator call for every value (the analysis
of 10,000 runs holds a table of 110,000 numbers: a quarter of a second).  Its compiled encoder takes no
indent but any separators: a container whose values hold no container is that encoder's text with
``",\\n" + the item's indent`` between the items, and only its brackets to place.  :func:`json_text`
writes every such container so and walks the others itself, in the standard encoder's order, so that
the text is the same to the byte.
"""
from __future__ import annotations

import json
from json.encoder import encode_basestring_ascii

#: values that hold no container, as the compiled encoder writes them (their exact types: a subclass, a
#: numpy number for one, goes the long way, one value at a time, as the standard encoder sees it too)
_LEAVES = frozenset((str, int, float, bool, type(None)))
#: one value of no container (``default=float``: a numpy integer is written as a float, as before)
_value = json.JSONEncoder(default=float).encode
#: indent level -> the compiled encoder of a container of leaves at that level (its items' separator)
_FLAT: dict = {}


def json_text(data) -> str:
    """The JSON text of an output file (indented by one space, then a newline).

    Parameters
    ----------
    data : dict, list or JSON value
        What the file holds; numpy numbers are written as floats (``default=float``).

    Returns
    -------
    str
        ``json.dumps(data, indent=1, default=float) + "\\n"``, byte for byte.
    """
    parts: list[str] = []
    _write(data, 0, parts)
    parts.append("\n")
    return "".join(parts)


def _flat(level: int):
    enc = _FLAT.get(level)
    if enc is None:
        enc = _FLAT[level] = json.JSONEncoder(separators=(",\n" + " " * level, ": "), default=float).encode
    return enc


def _write(o, level: int, parts: list[str]) -> None:
    """Append the text of ``o`` at indent ``level`` to ``parts`` (the standard encoder's order of checks)."""
    if isinstance(o, str) or o is None or o is True or o is False or isinstance(o, (int, float)):
        parts.append(_value(o))
        return
    if isinstance(o, dict):
        if not o:
            parts.append("{}")
            return
        inner = "\n" + " " * (level + 1)
        if all(type(k) is str for k in o) and all(type(v) in _LEAVES for v in o.values()):
            parts.append("{" + inner + _flat(level + 1)(o)[1:-1] + "\n" + " " * level + "}")
            return
        parts.append("{")
        for i, (k, v) in enumerate(o.items()):
            parts.append(("," if i else "") + inner + encode_basestring_ascii(_key(k)) + ": ")
            _write(v, level + 1, parts)
        parts.append("\n" + " " * level + "}")
        return
    if isinstance(o, (list, tuple)):
        if not o:
            parts.append("[]")
            return
        inner = "\n" + " " * (level + 1)
        if all(type(v) in _LEAVES for v in o):
            parts.append("[" + inner + _flat(level + 1)(list(o))[1:-1] + "\n" + " " * level + "]")
            return
        table = _table(o)
        if table is not None:
            keys, cols = table
            row = _row_format(keys, level + 1)
            parts.append("[" + inner)
            for start in range(0, len(o), _TABLE_ROWS):  # a few rows at a time: their texts' memory stays small
                texts = [_column_texts(c[start:start + _TABLE_ROWS]) for c in cols]
                parts.append(("," + inner if start else "") + ("," + inner).join(row % v for v in zip(*texts)))
            parts.append("\n" + " " * level + "]")
            return
        parts.append("[")
        for i, v in enumerate(o):
            parts.append(("," if i else "") + inner)
            _write(v, level + 1, parts)
        parts.append("\n" + " " * level + "]")
        return
    _write(float(o), level, parts)  # default=float, then that value's text


#: a table's rows written together (their column texts are held until then)
_TABLE_ROWS = 2048


def _table(o) -> tuple[tuple, list[list]] | None:
    """The keys and columns of the non-empty list ``o`` when its items are dicts of the same string keys, in the
    same order, whose values hold no container (analysis.json's table of a row a run); else None."""
    first = o[0]
    if type(first) is not dict or not first or any(type(k) is not str for k in first):
        return None
    keys = tuple(first)
    if not all(type(d) is dict and tuple(d) == keys for d in o):
        return None
    cols = [[d[k] for d in o] for k in keys]
    return (keys, cols) if all(set(map(type, c)) <= _LEAVES for c in cols) else None


def _row_format(keys: tuple, level: int) -> str:
    """A table row's text at indent ``level``, a ``%s`` for each value."""
    inner = "\n" + " " * (level + 1)
    return "{" + inner + ("," + inner).join(encode_basestring_ascii(k).replace("%", "%%") + ": %s" for k in keys) \
        + "\n" + " " * level + "}"


#: a list of numbers, true, false or null, as the compiled encoder writes it with no spaces (split at its commas,
#: each value's text: no such value's text holds a comma)
_numbers = json.JSONEncoder(separators=(",", ":")).encode


def _column_texts(values: list) -> list[str]:
    """Each value's text (none is a container)."""
    kinds = set(map(type, values))
    if str not in kinds:
        return _numbers(values)[1:-1].split(",")
    if kinds == {str}:
        return list(map(encode_basestring_ascii, values))
    return list(map(_value, values))


def _key(k) -> str:
    """A dict key as the standard encoder writes it (str, float, bool, None or int; else TypeError)."""
    if isinstance(k, str):
        return k
    if isinstance(k, float):
        return _value(k)
    if k is True:
        return "true"
    if k is False:
        return "false"
    if k is None:
        return "null"
    if isinstance(k, int):
        return int.__repr__(k)
    raise TypeError(f"keys must be str, int, float, bool or None, not {k.__class__.__name__}")
