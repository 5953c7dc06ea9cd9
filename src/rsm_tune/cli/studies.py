"""``rsm-tune compare`` and ``tuners``: planners compared arm by arm (:func:`rsm_tune.study.run_study`), and
tuning methods at an equal budget (:func:`rsm_tune.tuning.run_tuners`)."""
from __future__ import annotations

from .common import (
    DEFAULT_COMPARE_SAMPLER,
    DEFAULT_COMPARE_TARGET,
    EXIT_NO_PATH,
    emit,
    executor_options,
    force_option,
    format_option,
    require_file,
)


def cmd_compare(args) -> int:
    require_file(args.compare)
    from ..study import run_study

    done = run_study(args.compare, out=args.out, executor=args.executor, workers=args.workers,
                     address=args.address, fresh=args.fresh, quiet=args.quiet, force=args.force,
                     default_target=DEFAULT_COMPARE_TARGET, default_sampler=DEFAULT_COMPARE_SAMPLER)
    emit(done, args.format)
    return 0 if done.result.get("compared", True) else EXIT_NO_PATH


def cmd_tuners(args) -> int:
    require_file(args.tuners)
    from ..tuning import run_tuners

    done = run_tuners(args.tuners, out=args.out, executor=args.executor, workers=args.workers,
                      address=args.address, quiet=args.quiet, force=args.force,
                      default_sampler=DEFAULT_COMPARE_SAMPLER)
    emit(done, args.format)
    return 0 if done.result["verdict"]["compared"] else EXIT_NO_PATH


def add_commands(sub) -> None:
    sp = sub.add_parser("compare", help="compare planners (arms x scenarios x replicates) with ANOVA and Tukey HSD")
    sp.add_argument("compare", help="comparison YAML file")
    sp.add_argument("--out", help="output folder (default: the file's output)")
    executor_options(sp, fresh=True)
    force_option(sp)
    format_option(sp)
    sp.set_defaults(func=cmd_compare)

    sp = sub.add_parser("tuners", help="tuners (rsm, random, lhs-gp, tpe, defaults) at an equal budget, "
                                       "judged on held-out flights")
    sp.add_argument("tuners", help="tuners YAML file")
    sp.add_argument("--out", help="output folder (default: the file's output)")
    executor_options(sp)
    force_option(sp)
    format_option(sp)
    sp.set_defaults(func=cmd_tuners)
