"""What the command families share: the parser class whose errors are one line, the options several commands
take, the parsing of option values, the output formats, and the wrapper that turns errors into exit codes.

Nothing here imports numpy, pandas or the statistics: ``--help`` and a bad option stay fast.
"""
from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from ..errors import InputError

EXIT_INPUT = 2
EXIT_NO_PATH = 3
EXIT_CONFIRMATION = 4  # with --strict: a confirmation verdict outside its prediction interval
MAX_SEED = 2 ** 63 - 1  # specfile.MAX_SEED, without importing pydantic to parse the command line

#: The planner is the default subject of a comparison file that names no target or sampler (and the
#: default sampler of a campaign's random held-out scenarios).
DEFAULT_COMPARE_TARGET = "planner.adapter:evaluate"
DEFAULT_COMPARE_SAMPLER = "planner.adapter:random_scenarios"


def point(text: str, label: str, count: int = 3, shape: str = "X,Y,Z"):
    """``--label``'s ``count`` comma-separated numbers."""
    try:
        vals = [float(v) for v in text.split(",")]
    except ValueError:
        raise InputError(f"--{label}: expected {shape}, got {text!r}") from None
    if len(vals) != count:
        raise InputError(f"--{label}: expected {shape}, got {text!r}")
    return vals


def assignments(items, option: str, commas: bool = False) -> dict:
    """The NAME=VALUE items of a repeatable option; with ``commas`` an item may hold several, NAME=V,NAME=V."""
    out = {}
    for item in items or []:
        for part in item.split(",") if commas else [item]:
            name, sep, value = part.partition("=")
            if not sep or not name.strip():
                within = f" in {item!r}" if part != item else ""
                raise InputError(f"{option}: expected NAME=VALUE, got {part!r}{within}")
            out[name.strip()] = value.strip()
    return out


def number(value: str):
    """A number where ``value`` reads as one, else the text."""
    try:
        return float(value)
    except ValueError:
        return value


def count(minimum: int, maximum: int = 10_000):
    """An argparse type: a whole number from ``minimum`` to ``maximum`` (bad values exit 2 before anything runs)."""
    def parse(text: str) -> int:
        try:
            value = int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"expected a whole number, got {text!r}") from None
        if not minimum <= value <= maximum:
            raise argparse.ArgumentTypeError(f"must be from {minimum} to {maximum:,}, got {value}")
        return value
    return parse


def require_file(path) -> None:
    """A command's input file checked before its libraries are imported: a missing one exits 2 at once."""
    from ..specfile import require_file as check  # pydantic and yaml only: the statistics load after it

    check(path)


def require_folder(path) -> None:
    """A campaign output folder, as a command on one needs."""
    if not Path(path).is_dir():
        raise InputError(f"{path}: not a campaign output folder")


def analysis_changes(args):
    """The command's analysis options as one :class:`rsm_tune.analysisoptions.AnalysisChanges` (None where an
    option is not given: the campaign's value stands, else :class:`AnalysisOptions`' default)."""
    from ..analysisoptions import AnalysisChanges

    values = {"model": args.model, "reduce": args.reduce, "alpha": args.alpha, "alpha_in": args.alpha_in,
              "alpha_out": args.alpha_out, "hierarchy": False if args.no_hierarchy else None,
              "conventions": args.conventions, "transforms": assignments(args.transform, "--transform") or None,
              "scenarios": args.scenarios}
    try:
        return AnalysisChanges(**values)
    except InputError as exc:  # named by its field: say the option's name
        field, _, rest = str(exc).partition(": ")
        option = "--transform" if field == "transforms" else "--" + field.replace("_", "-")
        raise InputError(f"{option}: {rest}") from None


def data_request(args):
    """The DATA of a command on a table or a folder (:mod:`rsm_tune.tables`): its columns, and its analysis
    options, read when the library asks for them (a table's errors come first)."""
    from ..tables import Columns

    columns = Columns(tuple(args.factor or ()), tuple(args.response or ()), args.block, args.scenarios)
    return Path(args.data), columns, lambda: analysis_changes(args)


def emit(result, fmt: str) -> None:
    """A result on stdout: its ``to_dict()`` as JSON (``--format json``), else its ``summary()``."""
    print(json.dumps(result.to_dict(), indent=1) if fmt == "json" else result.summary())


def say_notes(notes, fmt: str) -> None:
    """A folder step's notes: on stderr when stdout is JSON, else on stdout before the summary."""
    for note in notes:
        print(note, file=sys.stderr if fmt == "json" else sys.stdout)


def say_warnings(warnings) -> None:
    for warning in warnings:
        print(f"warning: {warning}", file=sys.stderr)


def analysis_options(sp) -> None:
    """The options of a command that fits models: a table's columns and the analysis options."""
    sp.add_argument("--factor", action="append", metavar="NAME[:LOW:HIGH[:MIN:MAX]]|NAME=LEVEL1,LEVEL2,...",
                    help="a factor column: NAME if already coded, NAME:LOW:HIGH in actual units, and a CSV's hard "
                         "limits MIN:MAX (either empty for none), kept by steepest, ridge and optimize; "
                         "NAME=LEVEL1,LEVEL2,... a categorical one (its levels, text, in the order given)")
    sp.add_argument("--response", action="append", metavar="NAME", help="a response column (repeatable)")
    sp.add_argument("--model", choices=["linear", "2fi", "quadratic", "cubic", "suggested"],
                    help="model order, or the fit summary's suggestion (default: the campaign's analysis section, "
                         "else quadratic)")
    sp.add_argument("--conventions", choices=["textbook", "design-expert"],
                    help="curvature test against pure error and predicted R2 over the total less the curvature SS "
                         "(textbook), or against the residual and over the whole total (design-expert); default: "
                         "the campaign's, else textbook")
    sp.add_argument("--reduce", choices=["none", "backward", "forward", "stepwise"],
                    help="term elimination by p-value (default: the campaign's, else none)")
    sp.add_argument("--alpha", type=float, help="significance level (default: the campaign's, else 0.05)")
    sp.add_argument("--alpha-in", type=float, help="p to enter in forward and stepwise selection (default: alpha)")
    sp.add_argument("--alpha-out", type=float, help="p to leave in backward and stepwise selection (default: alpha)")
    sp.add_argument("--no-hierarchy", action="store_true", help="allow non-hierarchical reduced models")
    sp.add_argument("--transform", action="append", metavar="NAME=T",
                    help="response transform: none, log, log10, sqrt, inverse, power:L")
    sp.add_argument("--block", metavar="COLUMN", help="a block column (fixed effect, not tested)")
    sp.add_argument("--scenarios", choices=["mean", "block", "all", "features"],
                    help="campaign folders: average scenarios per design point, block on them, keep each a row, or "
                         "keep each a row with the flights' features as noise variables (default: the campaign's "
                         "analysis.scenarios, else mean)")


def executor_options(sp, fresh: bool = False) -> None:
    """Where a command's runs execute, and whether it shows their progress."""
    sp.add_argument("--executor", choices=["serial", "process", "dask"],
                    help="where runs execute (default: the file's executor section, else serial)")
    sp.add_argument("--workers", type=count(1),
                    help="parallel workers for process and dask (default: the file's, else 2)")
    sp.add_argument("--address", help="dask scheduler address, tcp://host:port")
    if fresh:
        sp.add_argument("--fresh", action="store_true",
                        help="put the old store and outputs aside (in DIR/.superseded/TIME/) and start again")
    sp.add_argument("--quiet", action="store_true", help="no progress bar")


def strict_option(sp) -> None:
    sp.add_argument("--strict", action="store_true",
                    help="exit 4 when a confirmation verdict lies outside its 95%% prediction interval")


def force_option(sp) -> None:
    sp.add_argument("--force", action="store_true",
                    help="recompute every output, even those whose inputs did not change")


def format_option(sp, choices=("text", "json"), default="text", text="output format") -> None:
    sp.add_argument("--format", choices=list(choices), default=default, help=text)


def _is_input_error(exc: BaseException) -> bool:
    """An input error of either package (the planner's is checked only if it was imported)."""
    planner_errors = sys.modules.get("planner.errors")
    return isinstance(exc, InputError) or (
        planner_errors is not None and isinstance(exc, planner_errors.PlanInputError))


class Interrupted(KeyboardInterrupt):
    """SIGTERM, turned into an exception so that locks are released and workers stopped on the way out."""


def _on_sigterm(signum, frame):
    raise Interrupted()


def guarded(command, args) -> int:
    """``command(args)``'s exit code: an input error of either package is one line ``error: ...`` and 2, an
    interruption one line and 130 (Ctrl-C) or 143 (SIGTERM), a closed pipe 0; anything else is a bug and
    raises."""
    import signal
    previous = signal.signal(signal.SIGTERM, _on_sigterm)
    try:
        code = command(args)
    except BrokenPipeError:
        return 0
    except KeyboardInterrupt as exc:
        sig = "SIGTERM" if isinstance(exc, Interrupted) else "Ctrl-C"
        stored = getattr(exc, "stored", None)  # (finished, total) of the store, set by the runner
        runs = f"{stored[0]} of {stored[1]} runs stored" if stored else "finished runs are stored"
        print(f"error: interrupted ({sig}): {runs}; run the same command again to resume", file=sys.stderr)
        return 143 if isinstance(exc, Interrupted) else 130
    except Exception as exc:
        if not _is_input_error(exc):
            raise
        print(f"error: {exc}", file=sys.stderr)
        return EXIT_INPUT
    finally:
        signal.signal(signal.SIGTERM, previous)
    sys.stdout.flush()
    return code
