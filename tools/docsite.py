"""The documentation site's MkDocs hooks (mkdocs.yml ``hooks:``), and the references it makes at build time.

- Before the build, every block that tools/readme.py makes from the reports is checked in README.md and
  docs/*.md: a block that differs from the reports, or one missing or broken, fails the build.
- The committed reports (``reports/*/report.md`` with their figures) and the world sources that the pages
  link join the site at the same paths as in the checkout, so a page's ``../reports/...`` link (right on
  GitHub, from docs/) is written ``reports/...`` for the site, and no figure is copied into git.
- ``<!-- cli-reference -->`` in a page becomes the command line's reference, made from the parser that
  :data:`PARSER` names; ``<!-- api-reference -->`` the Python API's, one mkdocstrings entry for each name
  the two packages export.

Run by ``mkdocs build --strict`` and ``mkdocs serve`` from the checkout's root.
"""
from __future__ import annotations

import argparse
import importlib
import importlib.util
import os
import re
import sys
import textwrap
from pathlib import Path

import griffe  # the docs extra's, with mkdocstrings-python

ROOT = Path(__file__).resolve().parents[1]
#: the one function that assembles the command line's parser (module:function)
PARSER = "rsm_tune.cli:build_parser"
#: the files outside docs/ that join the site, as globs from the checkout's root
EXTERNAL = ("reports/*/report.md", "reports/*/figures/*", "worlds/*/SOURCE.md")
CLI_MARK = "<!-- cli-reference -->"
API_MARK = "<!-- api-reference -->"
#: a relative link that climbs out of docs/ to the checkout's root
UP = re.compile(r"\]\(\.\./(?=[^)]*\))")


def _checkout_first() -> None:
    for path in (ROOT, ROOT / "src"):
        if str(path) not in sys.path[:2]:
            sys.path.insert(0, str(path))


def _readme_tool():
    spec = importlib.util.spec_from_file_location("readme_tool", ROOT / "tools" / "readme.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


# --- the command line's reference ----------------------------------------------------------------------

def build_parser() -> argparse.ArgumentParser:
    """The parser that :data:`PARSER` names, from this checkout."""
    _checkout_first()
    module, _, name = PARSER.partition(":")
    return getattr(importlib.import_module(module), name)()


def _cell(text: str) -> str:
    """Text for a Markdown table cell: no line breaks, and nothing read as markup."""
    text = " ".join(str(text).split())
    for char in "\\`*_[]|":
        text = text.replace(char, "\\" + char)
    return text.replace("<", "&lt;")


def _code(text: str) -> str:
    """A code span (a table's cell separator inside one is the span's: Python-Markdown keeps it)."""
    return f"`{text}`" if text else ""


def _help(parser: argparse.ArgumentParser, action: argparse.Action) -> str:
    """An argument's help as ``--help`` prints it (its default added by the command's formatter)."""
    text = parser._get_formatter()._get_help_string(action) if action.help else ""  # --help's own wording
    params = {k: v for k, v in vars(action).items() if v is not argparse.SUPPRESS}
    if params.get("choices") is not None:
        params["choices"] = ", ".join(map(str, params["choices"]))
    return text % dict(params, prog=parser.prog) if "%" in text else text


def _value(action: argparse.Action) -> str:
    if action.nargs == 0 or not action.option_strings and action.choices is None:
        return ""
    if action.choices is not None:
        return " \\| ".join(_code(c) for c in action.choices)
    return _code(action.metavar or action.dest.upper())


def _arguments(parser: argparse.ArgumentParser) -> list[str]:
    rows = []
    for action in parser._actions:  # argparse keeps its arguments here, in the order they were added
        if isinstance(action, (argparse._HelpAction, argparse._SubParsersAction)):
            continue
        names = ", ".join(_code(s) for s in action.option_strings) or _code(action.dest)
        rows.append(f"| {names} | {_value(action)} | {_cell(_help(parser, action))} |")
    return ["| argument | value | what it does |", "|---|---|---|", *rows, ""] if rows else []


WIDTH = 100  # the columns a usage is wrapped at, whatever the terminal


def _usage(parser: argparse.ArgumentParser) -> str:
    """A parser's usage as ``--help`` prints it at :data:`WIDTH` columns, without its ``usage:``."""
    saved = os.environ.get("COLUMNS")
    os.environ["COLUMNS"] = str(WIDTH + 2)  # argparse wraps at the terminal's columns less two
    try:
        usage = parser.format_usage().strip()
    finally:
        if saved is None:
            del os.environ["COLUMNS"]
        else:
            os.environ["COLUMNS"] = saved
    return textwrap.dedent(" " * 7 + usage.removeprefix("usage: "))


def _epilog(text: str) -> str:
    """A command's epilog (``example: COMMAND``, and any words after two spaces), the example as code."""
    example, _, rest = text.removeprefix("example: ").partition("  ")
    return f"Example: `{example}`" + (f". {_cell(rest)}" if rest else "")


def cli_reference(parser: argparse.ArgumentParser | None = None) -> str:
    """The command line's reference in Markdown: the program's usage, then each command's usage, summary,
    arguments (with their defaults) and example, in the parser's order."""
    parser = build_parser() if parser is None else parser
    sub = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    summaries = {a.dest: a.help for a in sub._choices_actions}
    lines = [f"```\n{_usage(parser)}\n```", "", _cell(parser.description or ""), "", *_arguments(parser)]
    for name, command in sub.choices.items():
        lines += [f"### {parser.prog} {name}", "", _cell(summaries.get(name) or command.description or ""), "",
                  f"```\n{_usage(command)}\n```", "", *_arguments(command)]
        if command.epilog:
            lines += [_epilog(command.epilog) if command.epilog.startswith("example: ") else _cell(command.epilog),
                      ""]
    return "\n".join(lines)


# --- the Python API's reference ------------------------------------------------------------------------

def api_reference() -> str:
    """One mkdocstrings entry for each public name of ``rsm_tune`` and ``planner``, by the module that
    defines it (``rsm_tune``'s lazy exports name their modules; ``planner``'s are imported)."""
    _checkout_first()
    rsm_tune, planner = importlib.import_module("rsm_tune"), importlib.import_module("planner")
    modules: dict[str, list[str]] = {}
    for name in rsm_tune.__all__:
        module = "optimize" if name == "optimize" else rsm_tune._EXPORTS[name]  # the function, not its module
        modules.setdefault(f"rsm_tune.{module}", []).append(name)
    for name in planner.__all__:
        obj = getattr(planner, name)
        module = getattr(obj, "__module__", None) if callable(obj) else None
        modules.setdefault(module or "planner", []).append(name)
    lines = []
    for package in ("rsm_tune", "planner"):
        lines += [f"## `{package}`", "", f"::: {package}", "    options:", "      members: false",
                  "      show_root_heading: false", ""]
        for module in sorted(m for m in modules if m.split(".")[0] == package):
            lines += [f"::: {module}.{name}\n" for name in sorted(modules[module])]
    return "\n".join(lines)


#: a Sphinx role in a docstring (:func:`name`, :class:`~a.b.Name`), which Markdown does not know
ROLE = re.compile(r":(?:py:)?(?:func|class|meth|attr|mod|data|exc|obj|const):`~?([^`]+)`")


def plain_roles(text: str) -> str:
    """A docstring's Sphinx roles as Markdown code spans (``:func:`rsm_tune.fit``` reads ```rsm_tune.fit```)."""
    return ROLE.sub(r"`\1`", text)


class SphinxRoles(griffe.Extension):
    """A griffe extension (mkdocs.yml's ``extensions: [tools/docsite.py:SphinxRoles]``) that writes each
    docstring's Sphinx roles as code spans before mkdocstrings reads it."""

    def on_instance(self, *, obj, **kwargs) -> None:
        if obj.docstring is not None:
            obj.docstring.value = plain_roles(obj.docstring.value)


# --- the hooks -----------------------------------------------------------------------------------------

def on_pre_build(config) -> None:
    """Fail the build on a generated block that differs from the reports, or one missing or broken."""
    from mkdocs.exceptions import PluginError

    _checkout_first()
    tool = _readme_tool()
    try:
        stale = tool.stale(Path(config["docs_dir"]).parent)  # README.md beside docs/
    except tool.ReadmeError as exc:
        raise PluginError(f"tools/readme.py: {exc}") from None
    if stale:
        raise PluginError("; ".join(stale))


def on_files(files, config):
    """The committed reports, their figures and the world sources, at their checkout paths in the site."""
    from mkdocs.structure.files import File

    for pattern in EXTERNAL:
        for path in sorted(ROOT.glob(pattern)):
            if path.is_file():
                rel = path.relative_to(ROOT).as_posix()
                files.append(File(rel, str(ROOT), config["site_dir"], config["use_directory_urls"]))
    return files


#: a code span in a table row
ROW_CODE = re.compile(r"`[^`\n]*`")


def table_pipes(markdown: str) -> str:
    """GitHub's tables read ``\\|`` in a code span as the span's ``|``; Python-Markdown's keep the pipe in a
    code span and would show the backslash, so a table row's code spans lose it for the site."""
    return "\n".join(ROW_CODE.sub(lambda m: m[0].replace("\\|", "|"), line) if line.startswith("|") else line
                     for line in markdown.split("\n"))


def on_page_markdown(markdown: str, page, config, files) -> str:
    """A docs page's links out of docs/ as the site has them, tables' pipes as Python-Markdown reads them,
    and the references at their marks."""
    if page.file.abs_src_path and Path(page.file.abs_src_path).parent == Path(config["docs_dir"]):
        markdown = UP.sub("](", markdown.replace("](../docs/", "]("))
    markdown = table_pipes(markdown)
    if CLI_MARK in markdown:
        markdown = markdown.replace(CLI_MARK, cli_reference())
    if API_MARK in markdown:
        markdown = markdown.replace(API_MARK, api_reference())
    return markdown
