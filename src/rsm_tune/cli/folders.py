"""``rsm-tune analyze``, ``optimize``, ``predict``, ``schedule``, ``confirm``, ``validate`` and ``report``: the
commands on a campaign output folder (:mod:`rsm_tune.folders`), the first three on a table of runs too
(:mod:`rsm_tune.tables`)."""
from __future__ import annotations

import json
import sys

from ..errors import InputError
from .common import (
    DEFAULT_COMPARE_SAMPLER,
    EXIT_CONFIRMATION,
    EXIT_NO_PATH,
    MAX_SEED,
    analysis_options,
    assignments,
    count,
    data_request,
    emit,
    executor_options,
    force_option,
    format_option,
    require_folder,
    say_notes,
    say_warnings,
    strict_option,
)


def cmd_analyze(args) -> int:
    from ..tables import analyze_data

    result = analyze_data(*data_request(args))
    say_warnings(result.warnings)
    emit(result, args.format)
    return 0


def _goal_texts(args) -> dict:
    """Goal texts by response: ``--goals FILE.yaml``'s, then ``--goal NAME=TEXT``'s (which win)."""
    from ..goals import goals_file, parse_goal

    texts = goals_file(args.goals) if args.goals else {}
    given = assignments(args.goal, "--goal")
    for name, text in given.items():
        parse_goal(text, name)
    return {**texts, **given}


def _importances(items, option) -> dict:
    out = {}
    for k, v in assignments(items, option).items():
        try:
            out[k] = int(v)
        except ValueError:
            raise InputError(f"{option} {k}: expected a whole number from 1 to 5, got {v!r}") from None
        if not 1 <= out[k] <= 5:
            raise InputError(f"{option} {k}: importance must be from 1 to 5, got {out[k]}")
    return out


def cmd_optimize(args) -> int:
    from ..tables import optimize_data

    goals, importance = _goal_texts(args), _importances(args.importance, "--importance")
    result, notes = optimize_data(*data_request(args), goals, importance, region=args.region, starts=args.starts,
                                  seed=args.seed, force=args.force)
    say_notes(notes, args.format)
    emit(result, args.format)
    return 0


def cmd_predict(args) -> int:
    at = assignments(args.at, "--at", commas=True)  # text: point_prediction reads a number or a level
    from ..tables import predict_data

    result = predict_data(*data_request(args), at)
    if result.outside:
        print("warning: the point lies outside the design region: the prediction is an extrapolation",
              file=sys.stderr)
    emit(result, args.format)
    return 0


def cmd_schedule(args) -> int:
    from ..folders import schedule_folder

    gains = schedule_folder(args.folder, assignments(args.at, "--at", commas=True))
    for k, (given, used) in gains.clamped.items():
        print(f"note: {k} = {given:.6g} lies outside the schedule's grid: clamped to {used:.6g}", file=sys.stderr)
    emit(gains, args.format)
    return 0


def cmd_confirm(args) -> int:
    from ..folders import confirm_folder

    require_folder(args.folder)
    result = confirm_folder(args.folder, runs=args.runs, executor=args.executor, workers=args.workers,
                            address=args.address, quiet=args.quiet)
    emit(result, args.format)
    return EXIT_CONFIRMATION if args.strict and not result.passed else 0


def cmd_validate(args) -> int:
    from ..folders import validate_folder

    require_folder(args.folder)
    data, notes = validate_folder(args.folder, executor=args.executor, workers=args.workers, address=args.address,
                                  quiet=args.quiet, force=args.force, default_sampler=DEFAULT_COMPARE_SAMPLER)
    say_notes(notes, args.format)
    print(json.dumps(data.to_dict(), indent=1) if args.format == "json" else data.summary())
    return 0 if data.compared is not False else EXIT_NO_PATH


def cmd_report(args) -> int:
    from ..folders import report_folder

    require_folder(args.folder)
    formats = ("html", "md") if args.format == "both" else (args.format,)
    print(f"{args.folder}: {report_folder(args.folder, force=args.force, formats=formats)}")
    return 0


def add_commands(sub) -> None:
    sp = sub.add_parser("analyze", help="fit response-surface models to a CSV or a campaign folder")
    sp.add_argument("data", help="DATA.csv or a campaign output folder")
    analysis_options(sp)
    format_option(sp)
    sp.set_defaults(func=cmd_analyze)

    sp = sub.add_parser("optimize", help="desirability optimisation of the fitted models")
    sp.add_argument("data", help="a campaign output folder or DATA.csv")
    analysis_options(sp)
    sp.add_argument("--goal", action="append", metavar="NAME=GOAL",
                    help="min, max, target:V or range:LO:HI, then any of :low=L :high=H :weight=W :importance=R "
                         "(e.g. y=max:low=70:high=85:weight=1:importance=3); repeatable")
    sp.add_argument("--goals", metavar="FILE.yaml",
                    help="goals by response, each a goal's text or a mapping {goal, low, high, target, weight, "
                         "importance}; --goal wins for its response")
    sp.add_argument("--region", choices=["cube", "sphere", "alpha"],
                    help="a CSV's search region (coded): cube [-1, 1] (default), sphere of radius alpha or the cube "
                         "[-alpha, alpha], alpha the design's largest coded distance along a factor (a CCD's axial)")
    sp.add_argument("--importance", action="append", metavar="NAME=1..5",
                    help="a goal's weight in the overall desirability, 1 (least) to 5 (most) (default: 3)")
    sp.add_argument("--starts", type=count(0), help="random starts besides the design points (default 20)")
    sp.add_argument("--seed", type=count(0, MAX_SEED),
                    help="seed of the random starts (default: the campaign's, else 0)")
    force_option(sp)
    format_option(sp)
    sp.set_defaults(func=cmd_optimize)

    sp = sub.add_parser("predict", help="the models' predictions with 95%% CI and PI at one setting")
    sp.add_argument("data", help="a campaign output folder or DATA.csv")
    analysis_options(sp)
    sp.add_argument("--at", action="append", metavar="NAME=V[,NAME=V...]",
                    help="factors' values in actual units (one for each; repeatable)")
    format_option(sp)
    sp.set_defaults(func=cmd_predict)

    sp = sub.add_parser("schedule", help="a flight's gains from a campaign's gain schedule (optimize.schedule)")
    sp.add_argument("folder", help="a campaign output folder")
    sp.add_argument("--at", action="append", metavar="NAME=V[,NAME=V...]",
                    help="the flight's features (one for each of the schedule's; repeatable)")
    format_option(sp)
    sp.set_defaults(func=cmd_schedule)

    sp = sub.add_parser("confirm", help="confirmation runs at a campaign's optimum")
    sp.add_argument("folder", help="a campaign output folder")
    sp.add_argument("--runs", type=count(1), help="number of confirmation runs (default: the campaign's, or 3)")
    executor_options(sp)
    strict_option(sp)
    format_option(sp)
    sp.set_defaults(func=cmd_confirm)

    sp = sub.add_parser("validate", help="plan the tuned point, the defaults and the baselines on held-out flights")
    sp.add_argument("folder", help="a campaign output folder whose campaign has a validation section")
    executor_options(sp)
    force_option(sp)
    format_option(sp)
    sp.set_defaults(func=cmd_validate)

    sp = sub.add_parser("report", help="write report.html and report.md for a campaign folder")
    sp.add_argument("folder", help="a campaign output folder")
    format_option(sp, ("html", "md", "both"), "both", "which report to write")
    force_option(sp)
    sp.set_defaults(func=cmd_report)
