"""``rsm-tune design``, ``evaluate`` and ``run``: a campaign file shown before it runs (:mod:`rsm_tune.preview`),
and run (:func:`rsm_tune.workflow.run_campaign`)."""
from __future__ import annotations

import json
import sys

from .common import (
    DEFAULT_COMPARE_SAMPLER,
    EXIT_CONFIRMATION,
    EXIT_NO_PATH,
    emit,
    executor_options,
    force_option,
    format_option,
    require_file,
    strict_option,
)

TEXT_ROWS = 1000  # the most runs `rsm-tune design` prints as text


def cmd_design(args) -> int:
    require_file(args.campaign)
    from ..preview import design_preview

    preview = design_preview(args.campaign)
    if args.format == "csv":
        sys.stdout.write(preview.to_csv())
    else:
        print(json.dumps(preview.to_dict(), indent=1) if args.format == "json" else preview.summary(TEXT_ROWS))
    return 0


def cmd_evaluate(args) -> int:
    require_file(args.campaign)
    from ..preview import evaluate_preview

    emit(evaluate_preview(args.campaign), args.format)
    return 0


def cmd_run(args) -> int:
    require_file(args.campaign)
    from ..workflow import run_campaign

    summary = run_campaign(args.campaign, out=args.out, executor=args.executor, workers=args.workers,
                           address=args.address, fresh=args.fresh, quiet=args.quiet, force=args.force,
                           default_sampler=DEFAULT_COMPARE_SAMPLER)
    emit(summary, args.format)
    if summary.compared is False:  # held-out validation compared nothing: the tuned point's or the others' runs failed
        return EXIT_NO_PATH
    return EXIT_CONFIRMATION if args.strict and summary.confirmed is False else 0


def add_commands(sub) -> None:
    sp = sub.add_parser("design", help="print a campaign's design without running anything")
    sp.add_argument("campaign", help="campaign YAML file")
    format_option(sp, ("table", "csv", "json"), "table")
    sp.set_defaults(func=cmd_design)

    sp = sub.add_parser("evaluate", help="evaluate a campaign's design before it runs: df, leverage, VIF, power, "
                                         "efficiencies, the fraction of design space")
    sp.add_argument("campaign", help="campaign YAML file")
    format_option(sp)
    sp.set_defaults(func=cmd_evaluate)

    sp = sub.add_parser("run", help="run a campaign (resumable), then analyse, optimise and report")
    sp.add_argument("campaign", help="campaign YAML file")
    sp.add_argument("--out", help="output folder (default: the campaign's output)")
    executor_options(sp, fresh=True)
    force_option(sp)
    strict_option(sp)
    format_option(sp)
    sp.set_defaults(func=cmd_run)
