"""Reading spec files (campaigns, comparisons): bounded YAML, pydantic errors as one line, shared sections.

:func:`read_yaml` reads UTF-8 text, refuses a document that expands to more
than :data:`MAX_YAML_NODES` nodes (aliases counted each time they are used) or
that is nested too deeply; :func:`validate` turns the first pydantic error into
one :class:`InputError` naming the file and the field.  The sections that
campaign and comparison files share (``executor``, random scenarios, ``output``)
are defined here once.
"""
from __future__ import annotations

import os
import re
from pathlib import Path
from typing import Annotated, Any, Literal, Optional

import yaml
from pydantic import BaseModel, ConfigDict, Field, StrictInt, ValidationError

from .errors import InputError

#: the most runs a spec may make (design x replicates x scenarios, or arms x scenarios x replicates),
#: checked before anything is built
DEFAULT_MAX_RUNS = 100_000
#: the largest seed a spec may give: numpy's generators refuse a negative one, and a seed is stored in SQLite
#: (a signed 64-bit integer) and JSON
MAX_SEED = 2 ** 63 - 1
#: a seed: a whole number in [0, MAX_SEED]
Seed = Annotated[StrictInt, Field(ge=0, le=MAX_SEED)]


class Strict(BaseModel):
    """A spec section that refuses unknown keys."""

    model_config = ConfigDict(extra="forbid")


class ExecutorSpec(Strict):
    """The ``executor`` section: ``kind``, ``workers`` and a Dask ``address``."""

    kind: Literal["serial", "process", "dask"] = "serial"
    workers: StrictInt = Field(default=2, ge=1, le=1024)
    address: Optional[str] = None


class RunSections(Strict):
    """The sections of every spec that runs things: ``executor``, ``timeout_s``, ``retries``, ``max_runs``."""

    executor: ExecutorSpec = Field(default_factory=ExecutorSpec)
    timeout_s: Optional[float] = Field(default=None, gt=0, allow_inf_nan=False)
    retries: StrictInt = Field(default=0, ge=0, le=100)
    max_runs: StrictInt = Field(default=DEFAULT_MAX_RUNS, ge=1)


class RandomScenarios(Strict):
    """``{random: {count, seed}}``: scenarios drawn by a sampler."""

    count: StrictInt = Field(ge=1, le=10_000)
    seed: Seed = 0


def output_dir(folder: Path, output: str, override: str | None = None, source: Path | str = "") -> Path:
    """The output folder: ``override`` (relative to the working folder) or ``output`` (relative to ``folder``)."""
    if "\0" in str(override or output):
        where = "--out" if override else f"{source}: output"
        raise InputError(f"{where}: the folder name holds a NUL byte: {str(override or output)!r}")
    out = Path(override) if override else Path(output)
    out = out if out.is_absolute() else (Path.cwd() / out if override else folder / out)
    return Path(os.path.normpath(out))


#: union tags that pydantic puts into an error's location: not field names
_TAGS = {"scenario-list", "random-scenarios", "numeric-factor", "categorical-factor"}


def _field(loc) -> str:
    parts = []
    for item in loc:
        if item in _TAGS:
            continue
        parts.append(f"[{item}]" if isinstance(item, int) else ("." if parts else "") + str(item))
    return "".join(parts)


#: the most YAML nodes a file may expand to, aliases counted each time they are used (an alias bomb
#: of nine levels would expand to billions)
MAX_YAML_NODES = 100_000
#: the largest spec file read (the node bound would refuse it after a parse of minutes)
MAX_YAML_BYTES = 64 * 2 ** 20


def _expanded_size(node, memo: dict) -> int:
    """Nodes in ``node`` with every alias expanded (shared nodes counted once per use, computed once)."""
    key = id(node)
    if key in memo:
        return memo[key]
    memo[key] = 1  # a cycle counts once; PyYAML's safe loader builds it as a shared object
    if isinstance(node, yaml.SequenceNode):
        n = 1 + sum(_expanded_size(v, memo) for v in node.value)
    elif isinstance(node, yaml.MappingNode):
        n = 1 + sum(_expanded_size(k, memo) + _expanded_size(v, memo) for k, v in node.value)
    else:
        n = 1
    memo[key] = n
    return n


def require_file(path, max_bytes: int | None = MAX_YAML_BYTES) -> Path:
    """``path`` if it names a regular file of at most ``max_bytes`` (None: any size); a missing path, a folder,
    a device or a pipe is an InputError.

    :func:`read_yaml` checks its file with this, and the command line calls it before it imports the
    statistics, so that a mistyped name costs nothing (and a CSV's, without the YAML bound).
    """
    path = Path(path)
    if not path.exists():
        raise InputError(f"{path}: file not found")
    if path.is_dir():
        raise InputError(f"{path}: is a folder, not a file")
    if not path.is_file():  # /dev/zero was read until memory ran out, a FIFO until someone wrote to it
        raise InputError(f"{path}: not a regular file (a device or a pipe)")
    if max_bytes is not None and path.stat().st_size > max_bytes:
        raise InputError(f"{path}: larger than {max_bytes // 2 ** 20} MiB")
    return path


class _Loader(yaml.SafeLoader):
    """PyYAML's safe loader, reading numbers with an exponent as YAML 1.2 does.

    YAML 1.1 (PyYAML) takes ``1e300`` and ``1.0e300`` for strings (its floats need a dot and a signed
    exponent, ``1.0e+300``); here they are floats, as anyone writing them means.
    """


_Loader.add_implicit_resolver("tag:yaml.org,2002:float",
                              re.compile(r"^[-+]?(?:[0-9][0-9_]*(?:\.[0-9_]*)?|\.[0-9_]+)[eE][-+]?[0-9]+$"),
                              list("-+0123456789."))


def yaml_error_text(exc: yaml.YAMLError, text: str = "") -> str:
    """One line for a PyYAML error: where it is (1-based line and column) and what is wrong.

    Parameters
    ----------
    exc : yaml.YAMLError
        The error PyYAML raised.
    text : str, optional
        The text that was read: it places a ``ReaderError`` (a character YAML refuses), which holds an
        offset rather than a line and column.

    Returns
    -------
    str
        ``YAML syntax error at line L, column C: PROBLEM`` when the error has a position
        (``YAML error ...`` for a value the safe loader cannot build, such as an unknown tag), else
        ``not valid YAML (FIRST LINE OF THE ERROR)``.
    """
    first = str(exc).splitlines()[0]
    if isinstance(exc, yaml.reader.ReaderError) and text and 0 <= exc.position <= len(text):
        line = text.count("\n", 0, exc.position)
        column = exc.position - (text.rfind("\n", 0, exc.position) + 1)
        return f"YAML syntax error at line {line + 1}, column {column + 1}: {first}"
    mark = getattr(exc, "problem_mark", None)
    if mark is None:
        return f"not valid YAML ({first})"
    problem = " ".join(str(exc.problem or exc.context or "not valid YAML").split())
    kind = "YAML error" if isinstance(exc, yaml.constructor.ConstructorError) else "YAML syntax error"
    return f"{kind} at line {mark.line + 1}, column {mark.column + 1}: {problem}"


def _document(loader: _Loader, path: Path) -> Any:
    """The one document ``loader`` holds, refused when it expands to more than :data:`MAX_YAML_NODES` nodes."""
    node = loader.get_single_node()
    if node is None:
        return None
    if _expanded_size(node, {}) > MAX_YAML_NODES:
        raise InputError(f"{path}: expands to more than {MAX_YAML_NODES:,} YAML nodes (anchors and aliases "
                         "counted each time they are used)")
    return loader.construct_document(node)


def read_yaml(path: Path) -> Any:
    """Read a YAML file (numbers such as ``1e300`` are floats, see :class:`_Loader`); a missing or unreadable
    file, bad YAML (named by line and column, see :func:`yaml_error_text`) or a file that expands too far is
    an InputError."""
    try:
        text = require_file(path).read_bytes().decode("utf-8")
    except UnicodeDecodeError as exc:
        raise InputError(f"{path}: not UTF-8 text (byte {exc.start})") from None
    except OSError as exc:
        raise InputError(f"{path}: cannot read ({exc.strerror})") from None
    try:
        loader = _Loader(text)  # refuses control characters here, before any parsing
        try:
            return _document(loader, path)
        finally:
            loader.dispose()
    except yaml.YAMLError as exc:
        raise InputError(f"{path}: {yaml_error_text(exc, text)}") from None
    except RecursionError:
        raise InputError(f"{path}: nested too deeply to read") from None


def validate(model: type[BaseModel], data: Any, path: Path, what: str = "campaign"):
    """Validate ``data`` with a pydantic model; the first error becomes one InputError naming file and field."""
    if not isinstance(data, dict):
        raise InputError(f"{path}: a {what} file must be a mapping of keys")
    try:
        return model.model_validate(data)
    except ValidationError as exc:
        err = exc.errors()[0]
        msg = "unknown key" if err["type"] == "extra_forbidden" else err["msg"].removeprefix("Value error, ")
        if err["type"] == "missing":
            msg = "missing key"
        where = _field(err["loc"])
        raise InputError(f"{path}: {where + ': ' if where else ''}{msg}") from None
