"""The report templates' Jinja2 environments: HTML autoescaped, Markdown with every piece of text made inert,
their filters (numbers, p values, table cells, equations), and the file cache of compiled templates.

Every report renders through :func:`_env`: the campaign report (:mod:`rsm_tune.report.render`), the
comparison's and the tuner comparison's.
"""
from __future__ import annotations

import re
from math import isfinite

import numpy as np
from jinja2 import Environment, FileSystemBytecodeCache, PackageLoader, select_autoescape

from ..equations import equation
from ..summary import human, number, pvalue, tidy

#: what makes Markdown text live: links and images ([...](...), [x]: url), inline HTML and autolinks
#: (<...>), code spans (`); each becomes its escaped, inert form
_MD_LIVE = str.maketrans({"[": "\\[", "]": "\\]", "`": "\\`", "<": "&lt;", ">": "&gt;"})
#: GitHub's extended autolinks (and schemes a link could carry), broken by escaping their colon or dot
_MD_AUTOLINK = re.compile(r"(?i)\b(https?|ftp|mailto|javascript|data|file|vbscript)(:)|\b(www)(\.)")


def _md_text(value):
    """Every piece of text the Markdown templates print, inert: no link, image, tag or code span of its own.

    Markdown is not HTML-escaped (no ``&amp;gt;``); brackets, backticks and angle brackets are
    escaped, and ``http:``, ``javascript:`` or ``www.`` become ``http\\:`` and ``www\\.``, which render
    as text (a name such as ``![x](http://a)`` shows as itself)."""
    if not isinstance(value, str):
        return value
    text = value.translate(_MD_LIVE)
    return _MD_AUTOLINK.sub(lambda m: f"{m.group(1)}\\:" if m.group(1) else f"{m.group(3)}\\.", text)


class _TemplateCache(FileSystemBytecodeCache):
    """Jinja2's file cache of compiled templates, which a full or read-only disk only leaves unwritten."""

    def dump_bytecode(self, bucket) -> None:
        try:
            super().dump_bytecode(bucket)
        except OSError:
            pass


def _bytecode_cache(kind: str):
    """Jinja2's cache of compiled templates, in its own folder under the temporary directory (made private to
    this user, or not used), one file a template and environment ``kind``: compiling the report's templates
    costs a command more than rendering them.  A template whose source changed is compiled again."""
    try:
        return _TemplateCache(pattern=f"rsm-tune-{kind}-%s.cache")
    except (OSError, RuntimeError):  # no private temporary folder: compile every time
        return None


def _env(markdown: bool = False):
    """The templates' environment: HTML autoescaped; Markdown with tags neutralised and nothing else."""
    if markdown:
        env = Environment(loader=PackageLoader("rsm_tune.report", "templates"), autoescape=False,
                          finalize=_md_text, bytecode_cache=_bytecode_cache("md"))
    else:
        env = Environment(loader=PackageLoader("rsm_tune.report", "templates"),
                          autoescape=select_autoescape(["html", "j2"], default_for_string=True),
                          bytecode_cache=_bytecode_cache("html"))
    env.filters["num"] = _num
    env.filters["pval"] = pvalue
    env.filters["mdcell"] = _mdcell
    env.filters["human"] = human
    env.filters["cell"] = lambda v, units="", digits=4: human(v, units, digits, suffix=False)  # seconds in ms
    env.filters["tidy"] = lambda terms: tidy({t["term"]: t["coef"] for t in terms})  # noise printed as 0
    env.filters["equation"] = lambda coefs, stored: equation(tidy(coefs), stored.split(" = ")[0])
    return env


def _num(v, digits=6):
    if isinstance(v, (int, np.integer)) and not isinstance(v, bool):
        return str(v)
    try:
        return number(None if v is None else float(v), f".{digits}g")
    except (TypeError, ValueError):
        return str(v)


def _num_cells(values, digits=6) -> list[str]:
    """Each of ``values`` as the templates' ``num(digits)`` writes it (a column of floats or of ints: no call
    a value)."""
    kinds = set(map(type, values))
    if kinds <= {float}:
        spec = f".{digits}g"
        return [format(v, spec) if isfinite(v) else "" for v in values]
    if kinds <= {int}:
        return list(map(str, values))
    return [_num(v, digits) for v in values]


def _nums(values, digits=6) -> str:
    """``values`` as the templates' ``num(digits)`` writes each, joined by ``", "``."""
    return ", ".join(_num_cells(values, digits))


def _mdcell(v):
    # the templates are autoescaped (markup in names shows as text in Markdown too): only table syntax here
    return str(v).replace("|", "\\|").replace("\n", " ")
