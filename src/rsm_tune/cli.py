"""The ``rsm-tune`` command line: parse, call the library, format.

This is the one module that imports both ``rsm_tune`` and ``planner``.  Input
errors of either package print ``error: <message>`` on one line and exit 2; a
planner that finds no path exits 3; anything else is a bug and exits 1 with its
traceback.
"""
from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from .errors import InputError

EXIT_INPUT = 2
EXIT_NO_PATH = 3


class _Parser(argparse.ArgumentParser):
    def error(self, message):  # one line, exit 2, as for every other input error
        self.exit(EXIT_INPUT, f"error: {self.prog}: {message}\n")


def _point(text: str, label: str):
    try:
        vals = [float(v) for v in text.split(",")]
    except ValueError:
        raise InputError(f"--{label}: expected X,Y,Z, got {text!r}") from None
    if len(vals) != 3:
        raise InputError(f"--{label}: expected X,Y,Z, got {text!r}")
    return vals


def _assignments(items, option: str) -> dict:
    out = {}
    for item in items or []:
        name, sep, value = item.partition("=")
        if not sep or not name:
            raise InputError(f"{option}: expected NAME=VALUE, got {item!r}")
        out[name.strip()] = value.strip()
    return out


def _number(value: str):
    try:
        return float(value)
    except ValueError:
        return value


def cmd_plan(args) -> int:
    import planner
    from planner.figures import paths_figure

    params = {}
    if args.params:
        params.update(planner.load_params(args.params))
    params.update({k: _number(v) for k, v in _assignments(args.param, "--param").items()})
    start = _point(args.start, "start") if args.start else None
    goal = _point(args.goal, "goal") if args.goal else None
    result = planner.plan(args.workshop, start=start, goal=goal, method=args.method, params=params,
                          resolution=args.resolution)
    if args.format == "json":
        print(json.dumps(result.to_dict(), indent=1))
    else:
        print(result.summary())
    if args.plot and len(result.path) > 1:
        import matplotlib.pyplot as plt
        fig = paths_figure(planner.load_workshop(args.workshop),
                           {planner.METHOD_LABELS[args.method]: result.path},
                           f"{planner.METHOD_LABELS[args.method]}: {result.status}")
        fig.savefig(args.plot, dpi=100)
        plt.close(fig)
    return 0 if result.ok else EXIT_NO_PATH


def build_parser() -> argparse.ArgumentParser:
    p = _Parser(prog="rsm-tune", description="Tune path planners by response surface methodology.")
    sub = p.add_subparsers(dest="command", required=True, parser_class=_Parser)

    sp = sub.add_parser("plan", help="plan one path through a workshop")
    sp.add_argument("workshop", help="workshop YAML file")
    sp.add_argument("--method", default="apfa", help="apfa | astar | apf (default apfa)")
    sp.add_argument("--start", help="X,Y,Z in metres (default: the workshop's)")
    sp.add_argument("--goal", help="X,Y,Z in metres (default: the workshop's)")
    sp.add_argument("--param", action="append", metavar="NAME=VALUE", help="a planner parameter (repeatable)")
    sp.add_argument("--params", metavar="FILE.yaml", help="a tuned-parameter file {params: {...}}")
    sp.add_argument("--resolution", type=float, help="grid resolution in metres")
    sp.add_argument("--format", choices=["text", "json"], default="text")
    sp.add_argument("--plot", metavar="FILE.png", help="write a 3D figure of the path")
    sp.set_defaults(func=cmd_plan)

    for extra in _EXTRA_COMMANDS:
        extra(sub)
    return p


_EXTRA_COMMANDS: list = []


def main(argv=None) -> int:
    """Entry point of the ``rsm-tune`` console script."""
    from planner.errors import PlanInputError

    args = build_parser().parse_args(argv)
    try:
        code = args.func(args)
    except (InputError, PlanInputError) as exc:
        print(f"error: {exc}", file=sys.stderr)
        return EXIT_INPUT
    except BrokenPipeError:
        return 0
    sys.stdout.flush()
    return code


def run() -> None:
    """Console-script wrapper: exit with :func:`main`'s code."""
    sys.exit(main())


if __name__ == "__main__":
    run()
