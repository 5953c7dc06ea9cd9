"""A tuned file as one entry of MoveIt's ``planner_configs`` (an ``ompl_planning.yaml``): the OMPL method, its
row of :data:`rsm_tune.moveit_ompl.PLANNERS`, the planner's parameters in MoveIt's names over MoveIt's own
default entry, and a warning for each parameter dropped or changed.

``max_iterations`` becomes ``termination_condition: Iteration[N]`` and ``simplify`` ``simplify_solutions``;
``seed`` and ``time_limit_s``, for which a planner configuration has no key, are dropped with a warning; any
other parameter the planner does not declare is refused (an :class:`~rsm_tune.errors.InputError`), since
MoveIt would ignore it silently.
"""
from __future__ import annotations

from .errors import InputError, excerpt
from .moveit_ompl import MOVEIT_SOURCES, PLANNERS, RUN_EQUIVALENTS, Planner
from .tunedfile import TunedFile

#: OMPL's IterationTerminationCondition counts in an unsigned int: termination_condition Iteration[N] at most this
MAX_ITERATIONS = 2 ** 32 - 1


def _planner(tuned: TunedFile, method: str | None) -> tuple[str, Planner]:
    """The method to export for MoveIt and its table row; an InputError naming the option or the field."""
    known = ", ".join(PLANNERS)
    if method is None:
        method = tuned.method
        field_ = "params.planner" if tuned.chosen is not None else "provenance.fixed.method"
        where = f"{tuned.path}: {field_} {excerpt(method)}"
        if method is None:
            raise InputError(f"--method: {tuned.path} records no method (provenance.fixed.method); "
                             f"give --method {'|'.join(PLANNERS)}")
    else:
        where = f"--method {method}"
    if method not in PLANNERS:
        raise InputError(f"{where}: not an OMPL method MoveIt can run (OMPL methods: {known})")
    row = PLANNERS[method]
    if not row.moveit:
        raise InputError(f"{where}: MoveIt registers no {row.type} (moveit2 and moveit1 "
                         f"planning_context_manager.cpp); use --to ros2 or json, or a method MoveIt has")
    return method, row


def _run_setting(name: str, value: float, tuned: TunedFile, row: Planner) -> tuple[dict, str | None]:
    """MoveIt's keys for one of our run settings (:data:`RUN_EQUIVALENTS`) and the warning, if any."""
    timed = tuned.params.get("time_limit_s", 0) > 0
    if isinstance(value, str):
        raise InputError(f"{tuned.path}: params.{name}: expected a number for MoveIt's {name}, got the level "
                         f"{excerpt(value)}")
    if name == "max_iterations" and not timed:
        if value != int(value) or not 1 <= value <= MAX_ITERATIONS:
            raise InputError(f"{tuned.path}: params.max_iterations: expected a whole number from 1 to "
                             f"{MAX_ITERATIONS:,} (OMPL's IterationTerminationCondition), got {excerpt(value)}")
        return {"termination_condition": f"Iteration[{int(value)}]"}, None
    if name == "max_iterations":
        return {}, "max_iterations dropped: time_limit_s > 0 made it unused by the tuning's planner"
    if name == "simplify":
        return {"simplify_solutions": bool(value >= 0.5)}, None
    if name == "time_limit_s":
        return {}, (None if value <= 0 else
                    f"time_limit_s dropped: MoveIt has no planner_configs key for it; set the request's "
                    f"allowed_planning_time to {value:g} s")
    return {}, f"{name} dropped: a {row.type} configuration in MoveIt has no such key"


def moveit_entry(tuned: TunedFile, method: str | None = None) -> tuple[str, Planner, dict, list[str]]:
    """The keys of a MoveIt planner_configs entry for the tuned parameters.

    Parameters
    ----------
    tuned : TunedFile
    method : str, optional
        The planner's OMPL method; default: the one tuned.yaml records.

    Returns
    -------
    (method, planner, entry, warnings)
        The method, its row of :data:`rsm_tune.moveit_ompl.PLANNERS`, the entry (``type`` first, then
        MoveIt's own default keys, then the rest) and one sentence for each parameter dropped.

    Raises
    ------
    InputError
        No method, one MoveIt cannot run, or a parameter the planner does not declare.
    """
    method, row = _planner(tuned, method)
    entry: dict = {"type": row.type}
    entry.update({k: row.params[k] for k in row.moveit_entry})
    warnings = []
    if "moveit2" not in row.moveit:
        warnings.append(f"{row.type} is registered in MoveIt 1 only ({MOVEIT_SOURCES['moveit1']}); MoveIt 2 "
                        f"must register it in planning_context_manager.cpp")
    for name, value in tuned.params.items():
        if name in row.params:
            entry[name] = value
        elif name in RUN_EQUIVALENTS:
            keys, warning = _run_setting(name, value, tuned, row)
            entry.update(keys)
            warnings += [warning] if warning else []
        elif method == "prmstar" and name == "max_nearest_neighbors" and value == 0:
            warnings.append("max_nearest_neighbors dropped: 0 is PRM*'s own k* rule, which geometric::PRMstar uses")
        elif method == tuned.chosen and any(name in r.params for r in PLANNERS.values()):
            warnings.append(f"{name} dropped: {row.type} has no such parameter; the campaign's {tuned.chosen_key} "
                            f"factor chose {method}, and {name} was tuned for its other levels")
        else:
            declared = ", ".join(row.params) or "none"
            raise InputError(f"{tuned.path}: params.{name}: MoveIt's {row.type} has no such parameter "
                             f"(OMPL's {row.ompl_class} declares: {declared}); --to ros2 or json keeps it")
    if isinstance(tuned.params.get("range"), (int, float)) and tuned.params["range"] > 0 and "range" in row.params:
        warnings.append(_range_warning(tuned))
    return method, row, entry, warnings


def _range_warning(tuned: TunedFile) -> str:
    """What a tuned ``range`` is measured in: the state space the campaign planned in, not a robot's joints."""
    fixed = tuned.provenance.get("fixed") or {}
    space = fixed.get("workshop") if isinstance(fixed.get("workshop"), str) else None
    where = f" ({space[:80]}: metres of x, y and z for rsm-tune's planner)" if space and space.isprintable() else ""
    return (f"range {tuned.params['range']:g} is in the units of the state space the campaign planned in{where}, "
            "not a MoveIt group's joint space (radians, metres per joint): scale it to the group's space, or "
            "leave range out for OMPL's default (a fifth of the space's longest extent)")
