"""Tuned gains out: DIR/tuned.yaml as a MoveIt planner configuration, a ROS 2 parameters file or JSON.

``rsm-tune export TUNED.yaml --to moveit|ros2|json`` calls :func:`export_tuned`:

* ``moveit``: one ``planner_configs`` entry of a MoveIt ``ompl_planning.yaml`` for
  an OMPL method, in MoveIt's names (:mod:`rsm_tune.moveit_ompl`, with its
  sources): ``type`` and the planner's OMPL parameters that were tuned or fixed,
  with the other keys of MoveIt's own default entry for that planner at OMPL's
  defaults (what the tuning ran with).  ``max_iterations`` becomes
  ``termination_condition: Iteration[N]`` and ``simplify`` ``simplify_solutions``;
  ``seed`` and ``time_limit_s``, for which a planner configuration has no key, are
  dropped with a warning; any other parameter the planner does not declare is
  refused (an :class:`InputError`), since MoveIt would ignore it silently;
  When a categorical factor chose the method, a parameter that another OMPL planner declares (tuned for
  the factor's other levels, such as ``goal_bias`` beside RRTConnect) is dropped with a warning; a tuned
  ``range`` is said to be in the units of the space the campaign planned in;
* ``ros2``: ``NODE: {ros__parameters: {...}}`` with every parameter, the chosen level (``planner``) too, for
  any target; ``--name`` (the node's name) is required: nothing in tuned.yaml names a real node;
* ``json``: the parameters, the method and the provenance, as tuned.yaml has it; a NaN or infinity in the
  provenance (which JSON has no word for) is written as null, with a warning.

A parameter is a number or, from a categorical factor, a level: text (or the number it was declared as).
The method is ``--method``, else the one a categorical factor ``planner`` (or ``method``) chose (tuned.yaml's
``params.planner``, not a MoveIt parameter), else the one the campaign fixed (``provenance.fixed.method``).
Nothing here imports the planner.

A tuned file with a gain schedule (its ``schedule`` section: ``{features, grid, table}``, the gains as a
function of a flight's features) exports the whole table with ``ros2`` (``schedule.features``,
``schedule.grid.<feature>`` and the table column by column, ``schedule.table.features.<feature>``,
``schedule.table.params.<name>`` and ``schedule.table.desirability``, since a ROS 2 parameter is a number,
a name or a list of one of them) and ``json`` (``schedule`` as the file has it), beside the single
optimum's ``params``.  ``moveit`` takes one configuration, so it refuses a schedule unless ``--at``
picks a flight class (``--at distance_m=12,clutter=0.3``), whose looked-up gains it exports
(:func:`rsm_tune.tunedfile.scheduled_at`, with rsm-tune's own lookup rule, :mod:`rsm_tune.schedule`).

The file is read and checked by :mod:`rsm_tune.tunedfile` and the MoveIt entry made by
:mod:`rsm_tune.moveitentry`; this module writes the three formats.
"""
from __future__ import annotations

import json
import math
import re
from dataclasses import dataclass, replace
from pathlib import Path

import yaml

from .errors import InputError, excerpt
from .moveitentry import moveit_entry
from .records import Record
from .tunedfile import TunedFile, _is_number, read_tuned, scheduled_at

FORMATS = ("moveit", "ros2", "json")
#: a ROS name (node, parameter) part, as rcl validates it: a letter or underscore, then letters, digits, underscores
_ROS_NAME = r"[A-Za-z_][A-Za-z0-9_]*"


@dataclass(frozen=True)
class Export(Record):
    """One export of a tuned file.

    Attributes
    ----------
    to : str
        ``moveit``, ``ros2`` or ``json``.
    name : str or None
        The planner configuration's name (moveit) or the node's (ros2).
    method : str or None
        The planner method, when known.
    document : dict
        What the file holds.
    text : str
        The file's text: YAML with a comment of its origin, or JSON.
    warnings : tuple of str
        The parameters dropped or changed, one sentence each.
    """

    to: str
    name: str | None
    method: str | None
    document: dict
    text: str
    warnings: tuple[str, ...] = ()


def _header(tuned: TunedFile, to: str) -> str:
    prov = tuned.provenance
    said = [f"campaign {prov['campaign']}" if prov.get("campaign") else None,
            f"hash {prov['campaign_hash']}" if prov.get("campaign_hash") else None,
            f"results of {prov['date']}" if prov.get("date") else None,
            f"desirability {prov['desirability']:.4g}" if isinstance(prov.get("desirability"), (int, float))
            and not isinstance(prov["desirability"], bool) else None]
    origin = "; ".join(s for s in said if s)
    path = tuned.path if tuned.path.isprintable() else repr(tuned.path)  # a file name with a line break in it
    return f"# rsm-tune export --to {to} of {path}" + (f" ({origin})" if origin else "") + "\n"


def _check_name(name: str, to: str, pattern: str) -> str:
    if not re.fullmatch(pattern, name):
        raise InputError(f"--name {name!r}: not a valid {'planner configuration' if to == 'moveit' else 'node'} "
                         f"name for --to {to} (letters, digits and underscores, not starting with a digit"
                         f"{'; a /namespace/node or /**' if to == 'ros2' else ''})")
    return name


def _moveit(tuned: TunedFile, method: str | None, name: str | None) -> Export:
    method, row, entry, warnings = moveit_entry(tuned, method)
    name = _check_name(name or f"{row.ompl_class}Tuned", "moveit", _ROS_NAME)
    doc = {"planner_configs": {name: entry}}
    text = (_header(tuned, "moveit")
            + "# merge into the planner_configs of config/ompl_planning.yaml in a MoveIt config package, and list\n"
            + f"# {name} in a group's planner_configs there (GROUP: {{planner_configs: [{name}, ...]}})\n"
            + yaml.safe_dump(doc, sort_keys=False))
    return Export("moveit", name, method, doc, text, tuple(warnings))


def _ros2(tuned: TunedFile, method: str | None, name: str | None) -> Export:
    if not name:  # a campaign's name matches no node: a parameters file for another name is ignored silently
        raise InputError("--name: --to ros2 needs the node's name, as it runs (the name=... of its launch file's "
                         "Node, e.g. --name apfa_planner), or /** for every node")
    node = _check_name(name, "ros2", rf"/\*\*|/?{_ROS_NAME}(/{_ROS_NAME})*")
    for key in tuned.params:
        if not re.fullmatch(rf"{_ROS_NAME}(\.{_ROS_NAME})*", key):
            raise InputError(f"{tuned.path}: params.{excerpt(key)}: not a valid ROS 2 parameter name")
    chosen = {tuned.chosen_key: tuned.chosen} if tuned.chosen is not None else {}
    doc = {node: {"ros__parameters": {**chosen, **tuned.params}}}
    if tuned.schedule is not None:
        doc[node]["ros__parameters"]["schedule"] = _ros2_schedule(tuned.schedule)
    text = (_header(tuned, "ros2")
            + "# a ROS 2 parameters file: config/params.yaml, loaded by the node's parameters=[...] in a launch file\n"
            + yaml.safe_dump(doc, sort_keys=False))
    return Export("ros2", node, method or tuned.method, doc, text)


def _ros2_schedule(schedule: dict) -> dict:
    """A schedule as ROS 2 parameters: lists of numbers or of names, the table column by column."""
    table = schedule["table"]
    names = list(table[0]["params"])
    return {"features": list(schedule["features"]), "grid": {n: [float(x) for x in schedule["grid"][n]]
                                                             for n in schedule["features"]},
            "table": {"features": {n: [float(r["features"][n]) for r in table] for n in schedule["features"]},
                      "params": {k: [r["params"][k] if isinstance(r["params"][k], str) else float(r["params"][k])
                                     for r in table] for k in names},
                      "desirability": [float(r["desirability"]) if _is_number(r.get("desirability")) else float("nan")
                                       for r in table]}}


def _json(tuned: TunedFile, method: str | None) -> Export:
    nulled: list[str] = []
    doc = {"source": tuned.path, "method": method or tuned.method, "params": dict(tuned.params),
           "provenance": _finite(tuned.provenance, "provenance", nulled)}
    if tuned.schedule is not None:
        doc["schedule"] = _finite(tuned.schedule, "schedule", nulled)
    warnings = [f"{', '.join(nulled[:3])}{f' and {len(nulled) - 3} more' if len(nulled) > 3 else ''}: "
                f"NaN or infinite, written as null (JSON has no such number)"] if nulled else []
    text = json.dumps(doc, indent=1, default=str, allow_nan=False) + "\n"
    return Export("json", None, doc["method"], doc, text, tuple(warnings))


def _finite(value, where: str, nulled: list):
    """``value`` with every NaN or infinite float, in nested dicts and lists, None; their fields in ``nulled``."""
    if isinstance(value, float) and not math.isfinite(value):
        nulled.append(where)
        return None
    if isinstance(value, dict):
        return {k: _finite(v, f"{where}.{k}", nulled) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_finite(v, f"{where}[{i}]", nulled) for i, v in enumerate(value)]
    return value


def export_tuned(path, to: str, method: str | None = None, name: str | None = None, at: str | None = None
                 ) -> Export:
    """Export a tuned-parameter file for MoveIt, ROS 2 or as JSON.

    Parameters
    ----------
    path : str or Path
        The tuned.yaml.
    to : {"moveit", "ros2", "json"}
    method : str, optional
        The planner method (moveit needs one); default: the one the file records.
    name : str, optional
        moveit: the planner configuration's name (default ``<OMPL class>Tuned``, e.g. ``RRTstarTuned``);
        ros2: the node's (required); json: unused.
    at : str, optional
        A flight class, ``name=value,...`` for every feature of the file's schedule: export the gains the
        schedule gives it (:func:`rsm_tune.tunedfile.scheduled_at`) instead of the file's ``params`` (and no table).

    Returns
    -------
    Export

    Raises
    ------
    InputError
        An unknown format, a bad file, no or an unknown method for moveit, a parameter MoveIt does not know,
        a bad name, or no --name for ros2.
    """
    if to not in FORMATS:
        raise InputError(f"--to {to}: unknown format (choose from {', '.join(FORMATS)})")
    tuned, said = read_tuned(path), ()
    if at is not None:
        tuned, said = scheduled_at(tuned, at)
    elif to == "moveit" and tuned.schedule is not None:
        names = ",".join(f"{n}=..." for n in tuned.schedule["features"])
        raise InputError(f"{path}: schedule: MoveIt takes one planner configuration and this file holds a gain "
                         f"schedule; give --at {names} to export one flight class's gains, or use --to ros2 or json")
    done = _moveit(tuned, method, name) if to == "moveit" else _ros2(tuned, method, name) if to == "ros2" else (
        _json(tuned, method))
    return replace(done, warnings=said + done.warnings) if said else done


def write_export(export: Export, output, force: bool = False) -> Path:
    """Write ``export.text`` to ``output``; an existing file is kept (an InputError) unless ``force``.

    A MoveIt or ROS 2 package's config file holds more than one export, so an export never replaces one
    by accident.
    """
    if "\0" in str(output):
        raise InputError(f"--output {output!r}: the file name holds a NUL byte")
    out = Path(output)
    if out.is_dir():
        raise InputError(f"--output {out}: is a folder; give a file name")
    if out.exists() and not force:
        raise InputError(f"--output {out}: exists; merge the export into it by hand, or give --force to replace it")
    try:
        out.write_text(export.text)
    except OSError as exc:
        raise InputError(f"--output {out}: cannot write ({exc.strerror or exc})") from None
    return out
