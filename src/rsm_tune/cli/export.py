"""``rsm-tune export``: a tuned-parameter file as a MoveIt planner configuration, ROS 2 parameters or JSON
(:mod:`rsm_tune.export`)."""
from __future__ import annotations

import sys

from .common import say_warnings


def cmd_export(args) -> int:
    from ..export import export_tuned, write_export

    done = export_tuned(args.tuned, args.to, method=args.method, name=args.name, at=args.at)
    say_warnings(done.warnings)
    if args.output:
        print(f"{write_export(done, args.output, force=args.force)}: written ({args.to})", file=sys.stderr)
    else:
        print(done.text, end="")
    return 0


def add_commands(sub) -> None:
    sp = sub.add_parser("export", help="a tuned.yaml as a MoveIt planner configuration, ROS 2 parameters or JSON")
    sp.add_argument("tuned", metavar="TUNED.yaml", help="a tuned-parameter file (DIR/tuned.yaml)")
    sp.add_argument("--to", required=True, metavar="moveit|ros2|json",
                    help="moveit: an ompl_planning.yaml planner_configs entry (OMPL methods); ros2: a parameters "
                         "file; json: the parameters and their provenance")
    sp.add_argument("--method", help="the planner's method, e.g. rrtstar (default: the one tuned.yaml records)")
    sp.add_argument("--name", help="moveit: the planner configuration's name (default: e.g. RRTstarTuned); "
                                   "ros2: the node's, as it runs (required)")
    sp.add_argument("--at", metavar="FEATURE=VALUE,...", help="a tuned file with a gain schedule: export the gains "
                                                                "of this flight class (e.g. distance_m=12,clutter=0.3)")
    sp.add_argument("-o", "--output", metavar="FILE", help="write FILE instead of printing (never over a file)")
    sp.add_argument("--force", action="store_true", help="with --output: replace an existing FILE")
    sp.set_defaults(func=cmd_export)
