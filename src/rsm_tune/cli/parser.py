"""The command line's parser: argparse's, whose errors are one line that exits 2 and names the near miss of a
mistyped command, choice or option; each option's default said in its help; negative coordinates taken as
values."""
from __future__ import annotations

import argparse
import ast
import difflib
import re

from .common import EXIT_INPUT


class Parser(argparse.ArgumentParser):
    """argparse's parser, whose errors are one line and exit 2, and name the near miss of a mistyped word.

    ``commands`` (set by :func:`rsm_tune.cli.build_parser` on the top parser) are the subcommands' parsers: an
    unrecognized option is matched against the options of the command it was given to.
    """

    commands: dict | None = None

    def error(self, message):  # one line, exit 2, as for every other input error
        self.exit(EXIT_INPUT, f"error: {self.prog}: {_choice_hint(message)}\n")

    def parse_args(self, args=None, namespace=None):
        parsed, extras = self.parse_known_args(args, namespace)
        if extras:
            command = (self.commands or {}).get(getattr(parsed, "command", None), self)
            self.error(f"unrecognized arguments: {' '.join(extras)}{_option_hint(extras, command)}")
        return parsed


class DefaultsFormatter(argparse.HelpFormatter):
    """Each option's help ends with its default, where it has one worth saying (not None or off)."""

    def _get_help_string(self, action):
        text = action.help or ""
        if action.default not in (None, False, argparse.SUPPRESS) and action.option_strings and \
                "default" not in text:
            text += " (default: %(default)s)"
        return text


_INVALID_CHOICE = re.compile(r"invalid choice: (?P<value>.+?) \(choose from (?P<choices>.*)\)$")


def _literal(text: str, fallback):
    try:
        return ast.literal_eval(text)
    except (ValueError, SyntaxError):
        return fallback


def _choice_hint(message: str) -> str:
    """argparse's ``message``, its "(choose from ...)" turned into "(did you mean 'X'?)" when a choice is close.

    "argument command: " goes: the subcommand's destination is no word the user typed.
    """
    message = message.removeprefix("argument command: ")
    found = _INVALID_CHOICE.search(message)
    if not found:
        return message
    value = _literal(found["value"], found["value"])
    choices = _literal(f"[{found['choices']}]", found["choices"].split(", "))  # reprs in 3.11; else split
    near = difflib.get_close_matches(str(value), [str(c) for c in choices], n=1)
    if not near:
        return message
    return f"{message[:found.start()]}invalid choice: {found['value']} (did you mean {near[0]!r}?)"


def _option_hint(extras: list[str], parser: argparse.ArgumentParser) -> str:
    """`` (did you mean --X?)`` naming the options of ``parser`` closest to the unrecognized ones, or ``""``.

    Names are compared without their dashes, which would make ``--colour`` look like ``--out``.
    """
    options = {s.lstrip("-"): s for action in parser._actions for s in action.option_strings}
    near = []
    for extra in extras:
        if extra.startswith("-"):
            near += [options[m] for m in difflib.get_close_matches(extra.partition("=")[0].lstrip("-"), options, n=1)]
    return f" (did you mean {', '.join(dict.fromkeys(near))}?)" if near else ""


#: options whose value may start with a minus sign (coordinates: Gazebo worlds are centred on the origin)
_SIGNED_OPTIONS = ("--start", "--goal", "--bounds", "--altitude", "--at")
_NEGATIVE = re.compile(r"^-[0-9.]")


def attach_signed(argv: list[str]) -> list[str]:
    """``--start -3.2,1,1`` as ``--start=-3.2,1,1``: argparse takes a value that starts with a minus sign
    and is not a single number for an option."""
    out: list[str] = []
    i = 0
    while i < len(argv):
        if argv[i] in _SIGNED_OPTIONS and i + 1 < len(argv) and _NEGATIVE.match(argv[i + 1]):
            out.append(f"{argv[i]}={argv[i + 1]}")
            i += 2
        else:
            out.append(argv[i])
            i += 1
    return out
