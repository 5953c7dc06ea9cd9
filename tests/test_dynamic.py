"""Moving obstacles and SIPP-A* (issue 40): the trajectory model, SIPP's earliest arrival against an independent
space-time Dijkstra, safety at every millisecond of the flight, the exact (Lipschitz) check between samples, and
static workshops unchanged."""
import heapq
import json
import math

import numpy as np
import pytest
import yaml

from planner import plan
from planner.dynamic import clearance_bound, dynamic_metrics, parse_dynamics
from planner.workshop import parse_workshop
from tests.conftest import EXPERIMENTS, ROOT, run_cli

RES, RADIUS, TICK, SPEED = 0.5, 0.1, 0.5, 1.0
NX, NY, NZ = 6, 6, 2


def _box(name, lo, hi, rows, repeat="once"):
    return {"name": name, "min": list(lo), "max": list(hi), "trajectory": rows, "repeat": repeat}


# --- the trajectory model -------------------------------------------------------------------------------------

def test_displacement_once_loop_pingpong_by_hand():
    rows = [[1, 0, 0, 0], [3, 2, 0, 0], [4, 2, 1, 0]]
    dyn = parse_dynamics([_box("a", (0, 0, 0), (1, 1, 1), rows),
                          _box("b", (0, 0, 0), (1, 1, 1), rows + [[6, 0, 0, 0]], "loop"),
                          _box("c", (0, 0, 0), (1, 1, 1), rows, "pingpong")], "w.yaml", 1.0, 0.1, 0.0)
    once, loop, ping = dyn.moving
    t = [0.0, 1.0, 2.0, 3.5, 4.0, 10.0]
    # before the first row: the first row's displacement; linear between; the last row's after
    assert np.allclose(once.displacement(t), [[0, 0, 0], [0, 0, 0], [1, 0, 0], [2, .5, 0], [2, 1, 0], [2, 1, 0]])
    # loop: the cycle 1..6 s again from t = 6 (6 -> 1, 8 -> 3, 8.5 -> 3.5, 13 -> 3)
    assert np.allclose(loop.displacement([6.0, 8.0, 8.5, 13.0]), [[0, 0, 0], [2, 0, 0], [2, .5, 0], [2, 0, 0]])
    # pingpong: back from 4 s to 1 s over 4..7 s, then forwards again (4.5 -> 3.5, 6 -> 2, 7 -> 1, 8 -> 2)
    assert np.allclose(ping.displacement([4.5, 6.0, 7.0, 8.0]), [[2, .5, 0], [1, 0, 0], [0, 0, 0], [1, 0, 0]])
    assert once.max_speed == pytest.approx(1.0) and loop.max_speed == pytest.approx(math.hypot(2, 1) / 2)
    assert ping.period == pytest.approx(6.0) and loop.period == pytest.approx(5.0) and once.period == 0.0


def test_a_moving_box_keeps_its_clearance_as_part_of_it():
    dyn = parse_dynamics([{**_box("f", (0, 0, 0), (1, 1, 1), [[0, 0, 0, 0]]), "clearance": 0.5}], "w", 1, 0.1, 0)
    assert dyn.moving[0].shape.max == (1, 1, 1.5)
    assert dyn.moving[0].distance(np.array([[0.5, 0.5, 2.0]]), [0.0])[0] == pytest.approx(0.5)


# --- random small maps: SIPP against a space-time Dijkstra ------------------------------------------------------

def _random_map(seed):
    """A 3 x 3 x 1 m map of 0.5 m cells: cell-aligned static blocks and two or three boxes moving on the 0.5 s
    tick lattice (rows at whole ticks, then still); start and goal near opposite corners."""
    rng = np.random.default_rng(seed)
    blocked = {(int(i), int(j), int(k)) for i, j, k in zip(rng.integers(1, NX - 1, 4), rng.integers(1, NY - 1, 4),
                                                         rng.integers(0, NZ, 4))}
    static = [{"name": f"s{n}", "min": [i * RES, j * RES, k * RES],
               "max": [(i + 1) * RES, (j + 1) * RES, (k + 1) * RES]} for n, (i, j, k) in enumerate(sorted(blocked))]
    moving = []
    for n in range(int(rng.integers(2, 4))):
        size = rng.uniform(0.3, 0.9, 3)
        lo = rng.uniform([0, 0, 0], [NX * RES - size[0], NY * RES - size[1], NZ * RES - size[2]])
        steps = rng.uniform(-0.7, 0.7, (8, 3)) * [1, 1, 0.3]
        disp = np.vstack([[0, 0, 0], np.cumsum(steps, axis=0)])
        ticks = np.sort(rng.choice(np.arange(0, 14), len(disp), replace=False))
        rows = [[float(t * TICK), *map(float, d)] for t, d in zip(ticks, disp)]
        moving.append(_box(f"m{n}", lo.tolist(), (lo + size).tolist(), rows))
    jitter = rng.uniform(-0.05, 0.05, (2, 3))
    start = np.array([0.25, 0.25, 0.25]) + jitter[0]
    goal = np.array([NX * RES - 0.25, NY * RES - 0.25, 0.75]) + jitter[1]
    data = {"name": f"random-{seed}", "bounds": {"min": [0, 0, 0], "max": [NX * RES, NY * RES, NZ * RES]},
            "resolution": RES, "uav": {"radius": RADIUS}, "altitude": {"min": 0.15, "max": NZ * RES - 0.15},
            "start": start.tolist(), "goal": goal.tolist(), "obstacles": static, "moving": moving,
            "speed_mps": SPEED, "time_step_s": TICK}
    return data, blocked


def _box_distance(p, lo, hi):
    d = np.maximum(np.maximum(lo - p, p - hi), 0.0)
    return np.sqrt((d * d).sum(axis=-1))


class _SpaceTime:
    """The test's own model of the flight: cells, ticks, and a Dijkstra over (cell, time) with waiting."""

    def __init__(self, data, blocked):
        self.blocked = blocked
        self.static = [(np.array(o["min"]), np.array(o["max"])) for o in data["obstacles"]]
        self.moving = [(np.array(m["min"]), np.array(m["max"]), np.array(m["trajectory"], float))
                       for m in data["moving"]]
        self.last = max(int(round(m[2][-1, 0] / TICK)) for m in self.moving)
        self.table = {(c, k): self.unsafe(c, k) for c in np.ndindex(NX, NY, NZ) for k in range(self.last + 2)}
        self.moves = {}

    def _disp(self, rows, tick):
        t = tick * TICK
        return np.array([np.interp(t, rows[:, 0], rows[:, k]) for k in (1, 2, 3)])

    def unsafe(self, cell, k):
        """Whether the cube of ``cell`` meets, during tick k, the box bounding a moving obstacle grown by the radius."""
        lo_c = np.array(cell) * RES
        hi_c = lo_c + RES
        for lo, hi, rows in self.moving:
            a, b = self._disp(rows, k), self._disp(rows, k + 1)
            blo, bhi = lo + np.minimum(a, b) - RADIUS, hi + np.maximum(a, b) + RADIUS
            if all(lo_c[d] < bhi[d] and hi_c[d] > blo[d] for d in range(3)):
                return True
        return False

    def safe(self, cell, a, b):
        k0, k1 = int(math.floor(a / TICK + 1e-9)), int(math.ceil(b / TICK - 1e-9))
        return not any(self.table[cell, min(k, self.last + 1)] for k in range(k0, max(k1, k0 + 1)))

    def move_ok(self, c, n):
        if (c, n) not in self.moves:
            self.moves[c, n] = self._move_ok(c, n)
        return self.moves[c, n]

    def _move_ok(self, c, n):
        if not all(0 <= n[d] < s for d, s in enumerate((NX, NY, NZ))) or n in self.blocked:
            return False
        p, q = (np.array(c) + 0.5) * RES, (np.array(n) + 0.5) * RES
        pts = p + np.linspace(0, 1, 81)[:, None] * (q - p)
        d = min(_box_distance(pts, lo, hi).min() for lo, hi in self.static)
        assert not RADIUS <= d < RADIUS + 0.11, "an ambiguous move: the planner's margin could refuse it"
        return d >= RADIUS

    def earliest(self, start, goal):
        cs, cg = tuple(int(v) for v in start // RES), tuple(int(v) for v in goal // RES)
        lead = np.linalg.norm(start - (np.array(cs) + 0.5) * RES) / SPEED
        tail = np.linalg.norm(goal - (np.array(cg) + 0.5) * RES) / SPEED
        if not self.safe(cs, 0.0, lead):
            return None
        heap, last = [(lead, cs)], {}
        offsets = [(i, j, k) for i in (-1, 0, 1) for j in (-1, 0, 1) for k in (-1, 0, 1) if (i, j, k) != (0, 0, 0)]
        while heap:
            t, c = heapq.heappop(heap)
            if c == "done":
                return t
            if c in last and self.safe(c, last[c], t):
                continue  # an earlier visit can wait here until t
            last[c] = t
            if c == cg and self.safe(c, t, t + tail):
                heapq.heappush(heap, (t + tail, "done"))
            deps = [t]  # leave now, or after waiting a whole number of ticks while the cell stays safe
            for k in range(int(math.floor(t / TICK + 1e-9)) + 1, self.last + 2):
                if not self.safe(c, t, k * TICK):
                    break
                deps.append(k * TICK)
            for o in offsets:
                n = (c[0] + o[0], c[1] + o[1], c[2] + o[2])
                if not self.move_ok(c, n):
                    continue
                tau = RES * math.sqrt(o[0] ** 2 + o[1] ** 2 + o[2] ** 2) / SPEED
                for d in deps:
                    if self.safe(c, d, d + tau) and self.safe(n, d, d + tau):
                        heapq.heappush(heap, (d + tau, n))
        return None


def _flown_distance(data, path, times):
    """The least distance from the UAV's centre to the moving boxes, every millisecond of the flight (numpy)."""
    t = np.arange(0.0, times[-1] + 1e-12, 1e-3)
    p = np.stack([np.interp(t, times, path[:, k]) for k in range(3)], axis=1)
    best = np.inf
    for m in data["moving"]:
        rows = np.array(m["trajectory"], float)
        d = np.stack([np.interp(t, rows[:, 0], rows[:, k]) for k in (1, 2, 3)], axis=1)
        best = min(best, float(_box_distance(p - d, np.array(m["min"]), np.array(m["max"])).min()))
    return best


@pytest.mark.parametrize("seed", range(12))
def test_sipp_arrival_equals_a_space_time_dijkstra_and_keeps_the_radius(seed):
    data, blocked = _random_map(seed)
    ws = parse_workshop(data, source=f"random-{seed}")
    r = plan(ws, method="astar")
    expected = _SpaceTime(data, blocked).earliest(np.array(data["start"]), np.array(data["goal"]))
    if expected is None:
        assert r.status == "no_path"
        return
    assert r.ok, r.reason
    assert r.metrics["arrival_s"] == pytest.approx(expected, abs=1e-9)
    assert r.times[-1] == pytest.approx(expected, abs=1e-9)
    assert np.all(np.diff(r.times) >= 0) and len(r.times) == len(r.path)
    assert np.allclose(r.path[0], data["start"]) and np.allclose(r.path[-1], data["goal"])
    steps = np.linalg.norm(np.diff(r.path, axis=0), axis=1)
    dt = np.diff(r.times)
    moving = steps > 1e-12
    assert np.allclose(steps[moving] / dt[moving], SPEED)  # flown at the speed, hovering in between
    assert r.metrics["wait_s"] == pytest.approx(dt[~moving].sum())
    flown = _flown_distance(data, r.path, r.times)
    assert flown >= RADIUS - 1e-9
    assert r.metrics["min_dynamic_clearance_m"] == pytest.approx(flown, abs=0.02)
    assert r.metrics["violations"]["dynamic_collision"] == 0


def test_some_random_maps_need_a_wait_and_a_detour():
    """The comparison above is not vacuous: on these maps the moving boxes change the plan."""
    waits = arrivals = 0
    for seed in range(12):
        data, _ = _random_map(seed)
        r = plan(parse_workshop(data, source="x"), method="astar")
        still = plan(parse_workshop({**data, "moving": []}, source="x"), method="astar")
        if r.ok:
            waits += r.metrics["wait_s"] > 0
            arrivals += r.metrics["arrival_s"] > still.times[-1] + 1e-9
    assert waits >= 2 and arrivals >= 4, (waits, arrivals)


# --- exact safety between samples (the Lipschitz bound) ---------------------------------------------------------

def _crossing(speed_x):
    """A UAV hovering at the origin's side for 2 s while a 0.2 m box crosses near it at ``speed_x``."""
    dyn = parse_dynamics([_box("fast", (-5.0, 0.3, -0.1), (-4.8, 0.5, 0.1), [[0, 0, 0, 0], [1, 10 * speed_x, 0, 0]])],
                         "w", 1.0, 0.1, 0.0)
    path, times = np.array([[0.0, 0.0, 0.0], [0.0, 0.0, 0.0], [0.1, 0.0, 0.0]]), np.array([0.0, 2.0, 2.1])
    return dyn, path, times


def test_the_lipschitz_bound_is_below_the_true_distance_and_close_to_it():
    dyn, path, times = _crossing(1.0)
    ob = dyn.moving[0]
    # by hand: the box (y 0.3..0.5, z -0.1..0.1) covers x = 0 from 0.48 s to 0.5 s, 0.3 m from the hovering UAV
    true = 0.3
    t = np.linspace(0, 2.1, 100_001)
    p = np.stack([np.interp(t, times, path[:, k]) for k in range(3)], axis=1)
    assert _box_distance(p - ob.displacement(t), np.array(ob.shape.min), np.array(ob.shape.max)).min() == \
        pytest.approx(true, abs=1e-9)
    sampled, lower = clearance_bound(path, times, ob, radius=0.35)
    assert lower <= true + 1e-12 and true - lower <= 1e-5 and sampled >= true - 1e-12
    sampled, lower = clearance_bound(path, times, ob, radius=0.1)  # no refinement needed: within SPACING / 2
    assert lower <= true and true - lower <= 0.0101


def test_the_exact_check_says_a_collision_between_samples():
    dyn, path, times = _crossing(1.0)
    assert dynamic_metrics(path, times, dyn, radius=0.29)["dynamic_collision"] == 0
    assert dynamic_metrics(path, times, dyn, radius=0.31)["dynamic_collision"] == 1
    m = dynamic_metrics(path, times, dyn, radius=0.31)
    assert m["arrival_s"] == pytest.approx(2.1) and m["wait_s"] == pytest.approx(2.0)


def test_a_static_planner_among_moving_obstacles_reports_the_collision():
    data, _ = _random_map(3)
    data["moving"] = [_box("oncoming", (2.4, 2.4, 0.0), (3.0, 3.0, 1.0), [[0, 0, 0, 0], [4, -2.4, -2.4, 0]])]
    # APF plans around the static geometry only (a half-metre step, a short reach of repulsion on this tiny map)
    r = plan(parse_workshop(data, source="x"), method="apf", params={"step": 0.5, "rho0": 0.3})
    flown = _flown_distance(data, r.path, r.times)
    assert flown < RADIUS  # head on
    assert r.metrics["min_dynamic_clearance_m"] == pytest.approx(flown, abs=0.02)
    assert r.metrics["violations"]["dynamic_collision"] == 1
    for method in ("astar", "apfa"):  # SIPP-A* and SIPP-APFA* plan around it
        sipp = plan(parse_workshop(data, source="x"), method=method)
        assert sipp.ok and _flown_distance(data, sipp.path, sipp.times) >= RADIUS - 1e-9


# --- static workshops are unchanged, and the command line -----------------------------------------------------

def test_the_reference_workshop_gives_the_paths_of_before_issue_40():
    """tests/data/reference_paths.json holds the paths commit b8c3795 (before moving obstacles) planned."""
    ref = json.loads((ROOT / "tests" / "data" / "reference_paths.json").read_text())
    for method, path in ref["paths"].items():
        r = plan(EXPERIMENTS / "workshop.yaml", method=method)
        assert np.array_equal(r.path, np.array(path)), method
        length = np.concatenate([[0], np.cumsum(np.linalg.norm(np.diff(r.path, axis=0), axis=1))])
        assert np.allclose(r.times, length / 1.0) and "arrival_s" not in r.metrics


def test_plan_json_has_times_and_the_dynamic_metrics_and_speed_scales_them(tmp_path):
    data, _ = _random_map(1)
    f = tmp_path / "moving.yaml"
    f.write_text(yaml.safe_dump(data))
    out = {}
    for speed in ("1", "2"):
        proc = run_cli("plan", f, "--method", "astar", "--format", "json", "--speed", speed)
        assert proc.returncode == 0, proc.stderr
        out[speed] = json.loads(proc.stdout)
        assert len(out[speed]["times"]) == len(out[speed]["path"])
        assert {"arrival_s", "wait_s", "min_dynamic_clearance_m"} <= set(out[speed]["metrics"])
        assert out[speed]["metrics"]["arrival_s"] == out[speed]["times"][-1]
    fast = parse_workshop({**data, "speed_mps": 2.0}, source="x")
    assert out["2"]["metrics"]["arrival_s"] == pytest.approx(plan(fast, method="astar").times[-1])
    proc = run_cli("plan", f, "--method", "astar", "--format", "text")
    assert "arrival" in proc.stdout and "moving obstacles" in proc.stdout


def _cylinder_distance(p, centre, radius, z):
    radial = np.maximum(np.hypot(p[:, 0] - centre[0], p[:, 1] - centre[1]) - radius, 0.0)
    return np.hypot(radial, np.maximum(np.maximum(z[0] - p[:, 2], p[:, 2] - z[1]), 0.0))


def _periodic_displacement(rows, repeat, t):
    """The test's own unrolling of loop and pingpong: time folded into the rows' span."""
    t0, span = rows[0, 0], rows[-1, 0] - rows[0, 0]
    u = np.maximum(t - t0, 0.0)
    u = np.mod(u, span) if repeat == "loop" else span - np.abs(np.mod(u, 2 * span) - span)
    return np.stack([np.interp(t0 + u, rows[:, 0], rows[:, k]) for k in (1, 2, 3)], axis=1)


def _cycling_map(seed):
    """A random map whose boxes loop or ping-pong, with a walking cylinder."""
    data, _ = _random_map(100 + seed)
    rng = np.random.default_rng(seed)
    for n, m in enumerate(data["moving"]):
        m["repeat"] = ["loop", "pingpong"][n % 2]
        if m["repeat"] == "loop":
            m["trajectory"].append([m["trajectory"][-1][0] + 1.0, 0.0, 0.0, 0.0])
    c = rng.uniform(0.8, 2.2, 2).tolist()
    data["moving"].append({"name": "walker", "center": c, "radius": 0.2, "z": [0.0, 0.8], "repeat": "pingpong",
                           "trajectory": [[0, 0, 0, 0], [2, 0.8, -0.6, 0]]})
    return data


def test_sipp_keeps_the_radius_from_cycling_boxes_and_cylinders_every_millisecond():
    planned = 0
    for seed in range(6):
        data = _cycling_map(seed)
        r = plan(parse_workshop(data, source="x"), method="astar")
        if not r.ok:
            assert r.status == "no_path" and r.reason
            continue
        planned += 1
        t = np.arange(0.0, r.times[-1] + 1e-12, 1e-3)
        p = np.stack([np.interp(t, r.times, r.path[:, k]) for k in range(3)], axis=1)
        least = np.inf
        for m in data["moving"]:
            d = _periodic_displacement(np.array(m["trajectory"], float), m["repeat"], t)
            if "center" in m:
                least = min(least, _cylinder_distance(p - d, m["center"], m["radius"], m["z"]).min())
            else:
                least = min(least, _box_distance(p - d, np.array(m["min"]), np.array(m["max"])).min())
        assert least >= RADIUS - 1e-9
        assert r.metrics["min_dynamic_clearance_m"] == pytest.approx(least, abs=0.02)
    assert planned >= 3


def test_safe_intervals_of_a_box_sweeping_along_x_by_hand():
    """A 0.5 m box over the whole y and z extent moves +x at 1 m/s from t = 0 to 3 s (then stays), radius 0.1 m,
    slabs of 0.5 s.  In slab k it sweeps x in [0.5 k, 0.5 k + 1], grown to (0.5 k - 0.1, 0.5 k + 1.1): the cell
    x in [2, 2.5] meets it for k = 2..5 (t 1 to 3 s), the cell x in [3.5, 4] from k = 5 on, for ever (the box
    stops at x 3..3.5)."""
    from planner.sipp import safe_intervals
    from planner.voxelgrid import grid

    ws = parse_workshop({"bounds": {"min": [0, 0, 0], "max": [4, 1, 1]}, "resolution": 0.5, "uav": {"radius": 0.1},
                         "altitude": {"min": 0.2, "max": 0.8}, "time_step_s": 0.5,
                         "moving": [_box("sweeper", (0, 0, 0), (0.5, 1, 1), [[0, 0, 0, 0], [3, 3, 0, 0]])]},
                        source="sweep")
    si = safe_intervals(grid(ws), ws.dynamics)

    def padded(i, j, k):  # the padded grid is (8 + 2) x (2 + 2) x (2 + 2)
        return ((i + 1) * 4 + j + 1) * 4 + k + 1

    for j in (0, 1):
        assert si.of(padded(4, j, 1)) == [(0.0, 1.0), (3.0, math.inf)]
        assert si.of(padded(7, j, 0)) == [(0.0, 2.5)]
        assert si.of(padded(0, j, 0)) == [(1.0, math.inf)]  # x 0..0.5: k = 0, 1 (grown box reaches 0.5 k + 1.1)


def test_sipp_matches_a_star_where_the_moving_obstacles_stay_away():
    """On a map with a real static obstacle, SIPP's moves, costs and static checks are A*'s: with a box moving in a
    far corner, the arrival is A*'s optimal length over the speed, with no wait."""
    from tests.conftest import small_workshop

    moving = [_box("far", (8.5, 0.2, 0.0), (9.5, 1.0, 1.0), [[0, 0, 0, 0], [3, 0, 0.5, 0.5]], "pingpong")]
    static = plan(parse_workshop(small_workshop(), source="s"), method="astar", params={"raise_pitch": 0})
    timed = plan(parse_workshop({**small_workshop(), "moving": moving, "speed_mps": 2.0}, source="m"),
                 method="astar", params={"raise_pitch": 0})
    assert timed.ok and timed.metrics["wait_s"] == 0.0
    assert timed.metrics["arrival_s"] == pytest.approx(static.metrics["length_m"] / 2.0, abs=1e-9)
    assert timed.metrics["length_m"] == pytest.approx(static.metrics["length_m"], abs=1e-9)
