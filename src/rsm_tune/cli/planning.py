"""``rsm-tune plan``: one path through a workshop, a Gazebo world, a mesh or a map, or a workshop's several
flights (:mod:`planner.request`).

The command line is the one place where rsm_tune meets planner: this module imports planner, no module of
the library does.
"""
from __future__ import annotations

import sys
from pathlib import Path

from ..errors import InputError
from .common import EXIT_NO_PATH, emit, format_option, point, say_warnings


def _world_options(args) -> dict:
    """The workshop options of ``rsm-tune plan`` (those given) for :func:`planner.load_workshop`."""
    out: dict = {}
    if args.bounds:
        b = point(args.bounds, "bounds", 6, "X0,Y0,Z0,X1,Y1,Z1")
        out["bounds"] = {"min": b[:3], "max": b[3:]}
    if args.altitude:
        out["altitude"] = dict(zip(("min", "max"), point(args.altitude, "altitude", 2, "ZMIN,ZMAX")))
    if args.uav_radius is not None:
        out["uav"] = {"radius": args.uav_radius}
    if args.model_path:
        if any("\0" in m for m in args.model_path):
            raise InputError("--model-path: a folder name holds a NUL byte")
        out["model_path"] = [str(Path(m).resolve()) for m in args.model_path]
    if args.height is not None:
        out["height"] = args.height
    if args.speed is not None:
        out["speed_mps"] = args.speed
    return out


def cmd_plan(args) -> int:
    from planner.request import plan_request  # planner (numba's kernels) loads for the command that plans

    start = point(args.start, "start") if args.start else None
    goal = point(args.goal, "goal") if args.goal else None
    if args.plot and (Path(args.plot).is_dir() or not Path(args.plot).parent.is_dir()):
        raise InputError(f"--plot: {args.plot} is a folder or lies in no existing folder; give a FILE.png path")
    planned = plan_request(args.workshop, start, goal, args.method, args.params, args.param, _world_options(args),
                           args.resolution, say=lambda line: print(line, file=sys.stderr), multi=args.multi,
                           order=args.order)
    say_warnings(planned.workshop.warnings)  # after the plan: a refused flight is one error line
    emit(planned, args.format)
    if args.plot:
        planned.write_figure(args.plot)
    return 0 if planned.result.ok else EXIT_NO_PATH


def add_commands(sub) -> None:
    sp = sub.add_parser("plan", help="plan one path through a workshop, a Gazebo world, a mesh or a map")
    sp.add_argument("workshop", help="a workshop YAML file, a Gazebo world (.world, .sdf), a mesh (STL, OBJ, PLY, "
                                     "DAE, GLB) or a ROS occupancy map (its YAML)")
    sp.add_argument("--method",
                    help="apfa | astar | apf; with the ompl extra also rrtconnect | rrtstar | informedrrtstar | "
                         "prmstar | bitstar (default: the one --params was tuned for, else apfa)")
    sp.add_argument("--start", help="X,Y,Z in metres (default: the workshop's)")
    sp.add_argument("--goal", help="X,Y,Z in metres (default: the workshop's)")
    sp.add_argument("--param", action="append", metavar="NAME=VALUE", help="a planner parameter (repeatable)")
    sp.add_argument("--params", metavar="FILE.yaml", help="a tuned-parameter file {params: {...}}")
    sp.add_argument("--resolution", type=float, help="grid resolution in metres")
    sp.add_argument("--bounds", metavar="X0,Y0,Z0,X1,Y1,Z1",
                    help="the box to plan in; geometry outside it is ignored (default: the workshop's, or the "
                         "extent of the geometry)")
    sp.add_argument("--altitude", metavar="ZMIN,ZMAX", help="the altitude band (default: the workshop's, or the "
                                                           "floor to the ceiling less the UAV radius)")
    sp.add_argument("--uav-radius", type=float, help="the UAV's radius in metres (default: the workshop's, or 0.3)")
    sp.add_argument("--model-path", action="append", metavar="FOLDER",
                    help="a folder of Gazebo models (repeatable; also GAZEBO_MODEL_PATH, GZ_SIM_RESOURCE_PATH)")
    sp.add_argument("--height", type=float, help="an occupancy map's obstacle height in metres (default 2)")
    sp.add_argument("--speed", type=float, help="the flight's speed in m/s (default: the workshop's speed_mps, or 1)")
    sp.add_argument("--multi", choices=["prioritised", "cbs"],
                    help="a workshop's several flights (its flights:, no --start/--goal): prioritised planning "
                         "(default) or CBS, over SIPP-A*")
    sp.add_argument("--order", metavar="I,J,...",
                    help="prioritised planning's order of the flights, by index (default: as listed)")
    format_option(sp)
    sp.add_argument("--plot", metavar="FILE.png", help="write a 3D figure of the path")
    sp.set_defaults(func=cmd_plan)
