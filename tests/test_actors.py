"""A Gazebo <actor> with a <script><trajectory> is read as a moving obstacle (issue 40): a standing person's
cylinder following its waypoints; the trajectory worked by hand from the file, and SIPP-A*'s path through a
world with a walking actor keeps the radius from it every millisecond (numpy)."""
import numpy as np
import pytest
import yaml

from planner import load_workshop, plan
from planner.errors import PlanInputError
from planner.worlds import load_scene
from planner.worlds.actors import ACTOR_HEIGHT, ACTOR_RADIUS, world_actors
from tests.conftest import assert_input_error, run_cli
from tests.test_world import box_model, world, write

#: a walker crossing the hall in +y after a 1 s delay (4 s), then walking back in -x for 2 s
WALKER = ('<actor name="walker"><skin><filename>walk.dae</filename></skin><script><loop>false</loop>'
          '<delay_start>1</delay_start><trajectory id="0" type="walking">'
          '<waypoint><time>0</time><pose>4 0.5 1 0 0 0</pose></waypoint>'
          '<waypoint><time>4</time><pose>4 3.5 1 0 0 1.57</pose></waypoint></trajectory>'
          '<trajectory id="1" type="walking"><waypoint><time>0</time><pose>4 3.5 1 0 0 0</pose></waypoint>'
          '<waypoint><time>2</time><pose>2 3.5 1 0 0 0</pose></waypoint></trajectory></script></actor>')


def _world(tmp_path, actor=WALKER):
    return write(tmp_path / "hall.world", world(box_model("crate", "1 1 1", "8 3.5 0.5 0 0 0") + actor))


def test_an_actor_s_trajectory_by_hand(tmp_path):
    """Rows from the file: held at (4, 0.5) until t = 1 (the delay), at (4, 3.5) at t = 5, at (2, 3.5) at t = 7
    (the second trajectory from where the first ended); displacements from the first waypoint."""
    (entry,) = world_actors(_world(tmp_path))
    assert entry["center"] == [4.0, 0.5] and entry["radius"] == ACTOR_RADIUS and entry["z"] == [0.0, ACTOR_HEIGHT]
    assert entry["trajectory"] == [[0, 0, 0, 0], [1, 0, 0, 0], [5, 0, 3, 0], [7, -2, 3, 0]]
    assert entry["repeat"] == "once"
    ws = load_workshop(_world(tmp_path))  # the world as the whole workshop: the actor moves in it
    (ob,) = ws.dynamics.moving
    assert np.allclose(ob.displacement([0.5, 3.0, 6.0, 9.0]), [[0, 0, 0], [0, 1.5, 0], [-1, 3, 0], [-2, 3, 0]])
    assert not any("actor" in w for w in ws.warnings)  # read, not skipped
    assert [p.name for p in load_scene(_world(tmp_path)).parts] == ["crate/l/c"]  # no geometry of its own


def test_an_actor_in_a_workshop_s_world_entry_is_avoided_every_millisecond(tmp_path):
    _world(tmp_path)
    spec = {"name": "hall", "bounds": {"min": [0, 0, 0], "max": [9, 4, 2.5]}, "resolution": 0.5,
            "uav": {"radius": 0.1}, "altitude": {"min": 0.25, "max": 1.75}, "obstacles": [{"world": "hall.world"}],
            "time_step_s": 0.25, "start": [0.75, 1.75, 1.25], "goal": [6.75, 1.75, 1.25]}
    (tmp_path / "hall.yaml").write_text(yaml.safe_dump(spec))
    ws = load_workshop(tmp_path / "hall.yaml")
    assert len(ws.dynamics.moving) == 1
    r = plan(ws, method="astar")
    assert r.ok, r.reason
    t = np.arange(0.0, r.times[-1] + 1e-12, 1e-3)
    p = np.stack([np.interp(t, r.times, r.path[:, k]) for k in range(3)], axis=1)
    rows = np.array([[0, 0, 0, 0], [1, 0, 0, 0], [5, 0, 3, 0], [7, -2, 3, 0]], float)
    cx = 4.0 + np.interp(t, rows[:, 0], rows[:, 1])
    cy = 0.5 + np.interp(t, rows[:, 0], rows[:, 2])
    radial = np.hypot(p[:, 0] - cx, p[:, 1] - cy) - ACTOR_RADIUS  # the cylinder is taller than the band
    assert radial.min() >= 0.1 - 1e-9
    # the straight line at 1 m/s would meet the walker (at t = 3 s it is at x 3.75, the walker at (4, 2)), so
    # the plan waits or goes round: later than the straight line's 6 s
    line_x = 0.75 + np.minimum(t, 6.0)
    assert (np.hypot(line_x - cx, 1.75 - cy) - ACTOR_RADIUS).min() < 0.1
    assert r.metrics["arrival_s"] > 6.0 + 1e-9


@pytest.mark.parametrize("actor,needle", [
    (WALKER.replace("<time>4</time>", "<time>x</time>"), "actor 'walker': trajectory 0 waypoint 1: time"),
    (WALKER.replace("<time>2</time>", "<time>0</time>"), "not after the waypoint before"),
    (WALKER.replace("<loop>false</loop>", "<loop>true</loop>"), "ends away from its start"),
    (WALKER.replace("<pose>4 3.5 1 0 0 1.57</pose>", "<pose>4 3.5</pose>"), "pose: expected 6 numbers"),
    (WALKER.replace('<trajectory id="1" type="walking"><waypoint><time>0</time><pose>4 3.5 1',
                    '<trajectory id="1" type="walking"><waypoint><time>0</time><pose>5 3.5 1'), "would jump"),
])
def test_bad_actors_name_the_file_and_the_actor(tmp_path, actor, needle):
    path = _world(tmp_path, actor)
    with pytest.raises(PlanInputError, match="hall.world"):
        world_actors(path)
    assert_input_error(run_cli("plan", path), "hall.world", needle)


def test_an_actor_without_a_trajectory_is_still_skipped(tmp_path):
    path = _world(tmp_path, '<actor name="idle"><skin><filename>stand.dae</filename></skin></actor>')
    assert world_actors(path) == []
    ws = load_workshop(path)
    assert ws.dynamics is None and any("1 actor" in w for w in ws.warnings)
