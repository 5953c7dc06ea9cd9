"""Gazebo actors as moving obstacles (issue 40).

An ``<actor>`` of a world (directly in its ``<world>``) with a ``<script>`` holding ``<trajectory>`` waypoints
(``<waypoint><time>T</time><pose>x y z roll pitch yaw</pose></waypoint>``) is read as one moving obstacle of
the workshop, in the form of a workshop's ``moving:`` entry (:mod:`planner.dynamic`):

* its shape is a standing person, as an actor's skin has no collision geometry: a vertical cylinder of radius
  :data:`ACTOR_RADIUS` from the floor (z = 0 in the world frame) to :data:`ACTOR_HEIGHT`, about the first
  waypoint's x, y;
* its trajectory is the waypoints' positions (world frame, their orientation ignored) less the first one's,
  linear between them; several ``<trajectory>`` elements are played one after another in file order (by
  ``id`` when every one has one), each from where the previous one ended in time; ``<delay_start>`` holds it at
  its first waypoint that long first;
* ``<loop>`` (default true, as in Gazebo) makes it ``repeat: loop`` (its trajectory must then end where it
  starts: a workshop's obstacle does not jump), else ``once``; ``<auto_start>false`` leaves it standing at its
  first waypoint; waypoint times must increase (a trajectory may start where and when the one before ended).

An actor without a trajectory (an animation played in place, or one moved by a plugin) stays skipped, and is
said in the world's warning with the lights and plugins.
"""
from __future__ import annotations

from pathlib import Path

from .common import _fail, _numbers, _show, _tag
from .sdf_files import _child, _children, _Loader, _parse_xml, _text

#: a walking person's radius and height (m): the shape an actor is given
ACTOR_RADIUS = 0.35
ACTOR_HEIGHT = 1.9


def has_trajectory(actor) -> bool:
    """Whether an ``<actor>`` element moves by a script's trajectory waypoints (read as a moving obstacle)."""
    script = _child(actor, "script")
    return script is not None and any(_children(t, "waypoint") for t in _children(script, "trajectory"))


def world_actors(path) -> list[dict]:
    """The actors with a trajectory of the world file ``path`` as workshop ``moving`` entries (see the module
    docstring), in file order.

    Raises
    ------
    PlanInputError
        Naming the file and the actor for a waypoint without a time or a pose, a time that is not a number
        or goes back, or bad numbers.
    """
    path = Path(path)
    where = _show(path)
    root = _parse_xml(path, _Loader([]))
    out = []
    for world in _children(root, "world") if _tag(root) == "sdf" else []:
        for actor in _children(world, "actor"):
            if has_trajectory(actor):
                out.append(_actor(actor, where))
    return out


def _actor(actor, where: str) -> dict:
    """One actor as a moving cylinder entry."""
    name = actor.get("name") or "actor"
    what = f"actor {name!r}"
    script = _child(actor, "script")
    tracks = _children(script, "trajectory")
    if all(t.get("id") is not None for t in tracks):
        try:
            tracks = sorted(tracks, key=lambda t: int(t.get("id")))
        except ValueError:
            raise _fail(where, f"{what}: <trajectory id=...> must be whole numbers") from None
    points: list[tuple[float, float, float, float]] = []
    start = _seconds(_text(script, "delay_start", "0"), where, f"{what}: delay_start")
    for track in tracks:
        offset = points[-1][0] if points else start
        for k, wp in enumerate(_children(track, "waypoint")):
            label = f"{what}: trajectory {track.get('id', '')} waypoint {k}".replace("  ", " ")
            if _child(wp, "time") is None or _child(wp, "pose") is None:
                raise _fail(where, f"{label}: needs a <time> and a <pose>")
            t = offset + _seconds(_text(wp, "time", ""), where, f"{label}: time")
            x, y, z = _numbers(_text(wp, "pose", ""), 6, where, f"{label}: pose")[:3]
            if points and t == points[-1][0] and (x, y, z) == points[-1][1:]:
                continue  # a trajectory starting where and when the one before ended
            if points and t <= points[-1][0]:
                raise _fail(where, f"{label}: time {t:g} s is not after the waypoint before ({points[-1][0]:g} s; "
                                   "times must increase, or the actor would jump)")
            points.append((t, x, y, z))
    if start > 0:
        points.insert(0, (0.0, *points[0][1:]))
    x0, y0, z0 = points[0][1:]
    rows = [[t, x - x0, y - y0, z - z0] for t, x, y, z in points]
    if (_text(script, "auto_start", "true") or "").strip().lower() in ("false", "0"):
        rows = [[0.0, 0.0, 0.0, 0.0]]
    loop = (_text(script, "loop", "true") or "").strip().lower() not in ("false", "0") and len(rows) > 1
    if loop and rows[-1][1:] != rows[0][1:]:
        raise _fail(where, f"{what}: <loop> with a trajectory that ends away from its start (the actor would jump "
                           "back); end it where it starts, or give <loop>false</loop>")
    return {"name": name, "kind": "person", "center": [x0, y0], "radius": ACTOR_RADIUS, "z": [0.0, ACTOR_HEIGHT],
            "trajectory": rows, "repeat": "loop" if loop else "once"}


def _seconds(text, where: str, what: str) -> float:
    value = _numbers(text, 1, where, what)[0]
    if value < 0:
        raise _fail(where, f"{what}: must not be negative, got {value:g}")
    return value
