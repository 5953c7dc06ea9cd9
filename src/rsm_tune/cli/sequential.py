"""``rsm-tune steepest``, ``augment`` and ``recentre``: the next experiment after a first one
(:mod:`rsm_tune.sequential`; a steepest path from a table of runs too, :mod:`rsm_tune.tables`)."""
from __future__ import annotations

from ..errors import InputError
from .common import (
    DEFAULT_COMPARE_SAMPLER,
    MAX_SEED,
    analysis_options,
    count,
    data_request,
    emit,
    executor_options,
    format_option,
    number,
    require_folder,
)


def _one_response(args, command: str) -> str:
    if not args.response or len(args.response) != 1:
        raise InputError(f"--response: {command} follows one response; give --response NAME once")
    return args.response[0]


def cmd_steepest(args) -> int:
    response = _one_response(args, "steepest")
    from ..tables import steepest_data

    result = steepest_data(*data_request(args), response, args.goal, run=args.run, executor=args.executor,
                           workers=args.workers, address=args.address, quiet=args.quiet, steps=args.steps,
                           step_size=args.step_size, by=args.by, canonical=args.canonical)
    emit(result, args.format)
    return 0


def cmd_augment(args) -> int:
    from ..sequential import augment_folder

    require_folder(args.folder)
    if args.optimal is None and (args.model or args.seed is not None):
        raise InputError(f"{'--model' if args.model else '--seed'}: belongs to --optimal N (D-optimal augmentation)")
    summary = augment_folder(args.folder, args.to, args.alpha, args.center, run=not args.no_run,
                             quiet=args.quiet, default_sampler=DEFAULT_COMPARE_SAMPLER, optimal=args.optimal,
                             model=args.model, seed=args.seed)
    emit(summary, args.format)
    return 0


def cmd_recentre(args) -> int:
    from ..sequential import recentre

    require_folder(args.folder)
    out = recentre(args.folder, args.at, args.out, args.shrink, args.design)
    print(f"{out}: written (rsm-tune design {out} shows it; rsm-tune run {out} runs it)")
    return 0


def add_commands(sub) -> None:
    sp = sub.add_parser("steepest", help="the path of steepest ascent or descent (ridge analysis for a "
                                         "second-order model), and running it")
    sp.add_argument("data", help="DATA.csv or a campaign output folder")
    analysis_options(sp)
    sp.add_argument("--goal", choices=["max", "min"], required=True, help="ascent (max) or descent (min)")
    sp.add_argument("--steps", type=count(1, 1000), default=10, help="steps beyond the design centre")
    sp.add_argument("--step-size", type=float, default=1.0, help="coded units per step (see --by)")
    sp.add_argument("--by", choices=["largest", "distance"], default="largest",
                    help="largest: the largest effect's factor moves D per step; distance: D of Euclidean distance")
    sp.add_argument("--canonical", type=count(1, 1000), metavar="K",
                    help="R rsm's canonical path instead: from the stationary point (rsm's near-stationary point on "
                         "a ridge) along eigenvector K (1-based, in the order of the eigenvalues, ascending)")
    sp.add_argument("--run", action="store_true", help="run the path (a campaign folder) until it stops improving")
    executor_options(sp)
    format_option(sp)
    sp.set_defaults(func=cmd_steepest)

    sp = sub.add_parser("augment", help="augment a two-level factorial campaign into a CCD, or any design by N "
                                        "D-optimal runs (block 2)")
    sp.add_argument("folder", help="a campaign output folder (of a two-level factorial design, for --to ccd)")
    sp.add_argument("--to", choices=["ccd"], default="ccd", help="the design to augment into")
    sp.add_argument("--optimal", type=count(1, 10_000), metavar="N",
                    help="add N runs chosen D-optimally given the runs already made, over the design region "
                         "(its constraints; discrete factors on their allowed values), instead of a CCD block")
    sp.add_argument("--model", choices=["linear", "2fi", "quadratic", "cubic"],
                    help="--optimal: the model the runs are chosen for (default quadratic, or the campaign's cubic)")
    sp.add_argument("--seed", type=count(0, MAX_SEED),
                    help="--optimal: seed of the exchange's starts (default: the design's)")
    sp.add_argument("--alpha", type=number, default="rotatable",
                    help="rotatable, orthogonal, spherical, face, practical or a number")
    sp.add_argument("--center", type=count(0, 1000), default=2, help="centre runs in block 2")
    sp.add_argument("--no-run", action="store_true", help="record the new block without running it")
    sp.add_argument("--quiet", action="store_true", help="no progress bar")
    format_option(sp)
    sp.set_defaults(func=cmd_augment)

    sp = sub.add_parser("recentre", help="write a new campaign file centred on a better region")
    sp.add_argument("folder", help="a campaign output folder")
    sp.add_argument("--at", required=True, metavar="optimum|best-path|X=V,...", help="the new centre")
    sp.add_argument("--shrink", type=float, default=1.0, help="scale the factors' half-ranges by F")
    sp.add_argument("--design", choices=["ccd", "bbd", "factorial", "fracfact", "pb"],
                    help="a new design type (default: the folder's)")
    sp.add_argument("--out", required=True, metavar="NEW.yaml", help="the campaign file to write")
    sp.set_defaults(func=cmd_recentre)
