"""Planner benchmark on the reference workshop: `python benchmarks/planners.py`.

Everything is measured in this one run, and the targets are ratios against a
reference measured beside them (this machine is shared and noisy):

* A* against scikit-image's compiled Dijkstra (MCP_Geometric, fully connected)
  on the same occupancy grid: the same grid path length in at most 0.2 of its time, at 0.25 m
  and at 0.125 m;
* APFA* at its default parameters: at most 0.1 of A*'s time and a path at most 1.05 x A*'s length;
* APFA* with the gains the paper's method tunes (reports/apfa-ccd/tuned.yaml, made by
  experiments/apfa_ccd.yaml): a min clearance no smaller than A*'s and no smaller than the clearance
  that campaign demands (its ``min_clearance_m`` lower bound, 0.5 m). Why the tuned gains and not the
  defaults: the paper's clearance claim (section 6.1, with 6.3 on altitude) is that A* "sometimes
  approaches obstacles too closely, thereby violating the safety guidelines" while APFA*'s path "meets
  the performance constraints", and the APFA* of its section 6 is the one whose parameters section 5.4
  optimised under those constraints. The defaults are the centre of the paper's factor ranges, not a
  tuned point: nothing in the paper makes them keep more clearance than A*, and they do not here
  (0.402 m against A*'s 0.475 m; 16 of 38 waypoints within the 1 m safety distance against A*'s 3 of
  40): their repulsion enters a cost that also prices length, so their path passes 0.40 m from the
  storage tank's rim (0.1 m beyond the UAV's radius) where a detour costs more. That is the gains'
  trade-off, which the tuning exists to set. Both paths have been the same since free space became
  exact (every later commit plans them byte for byte alike), so no planner change moved either value;
  the defaults' clearance is printed in the table beside the tuned gains';
* each planner's time at 0.5, 0.25 and 0.125 m, to show how cost grows;
* among moving obstacles (issue 40): the reference workshop with a forklift, a walking person and two
  drones, SIPP-APFA* against static APFA* on the same flights of the same map without them: at most 5 x its
  time per plan (the fastest of plans timed back to back, the geometric mean over the flights);
* with the ompl extra, OMPL's five planners over seeds (median time, length and
  expanded states, success), the cost of the Python callbacks (calls per second
  of the state check and of the one-call segment check, against the compiled
  check alone), and RRT* with the one-call segment validator against OMPL's own
  (a state check every half cell, not exact between its checks): at most 0.75 of its time;
* with the worlds extra, the AWS RoboMaker small warehouse (a Gazebo world of COLLADA meshes) beside
  the reference workshop at the same number of cells: loading each file, and building its grid (the
  distance field, the free cells, the candidate lists) at most 3 x the reference's; and planning on
  meshes at the speed of boxes: the reference workshop written as one STL of its obstacles (each
  raised by its clearance zone; columns as circumscribed prisms) against the workshop itself, A* and
  APFA* at most 1.5 x its time per plan on the same flights (the fastest of plans timed back to back,
  with the number of flights whose paths are identical: all of them, for both); and APFA*'s time per
  expanded node in the warehouse at most 1.3 x its time on the reference workshop's boxes (the
  warehouse's own planning times are printed beside the reference's, per plan and per node; the two
  worlds interleaved round by round, each flight's second of two plans back to back timed, the fastest of
  the rounds for each flight, the median over the flights).

``--write-readme`` writes this run's output into the page that quotes it (docs/benchmarks.md), between
``<!-- generated: benchmark-planners -->`` and ``<!-- end: benchmark-planners -->`` (tools/readme.py leaves
that block to this script).
"""
from __future__ import annotations

import argparse
import contextlib
import importlib.util
import io
import math
import statistics
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

import planner  # noqa: E402

METHODS = ["astar", "apf", "apfa"]


def median_time(fn, repeats):
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        out = fn()
        times.append(time.perf_counter() - t0)
    return statistics.median(times), out


def dijkstra(g, ws, repeats):
    from skimage.graph import MCP_Geometric

    cost = np.where(g.free.astype(bool), 1.0, np.inf)
    s, t = g.cell_of(ws.start), g.cell_of(ws.goal)

    def run():
        costs, _ = MCP_Geometric(cost, fully_connected=True).find_costs([s], [t], find_all_ends=False)
        return costs[t] * g.resolution
    return median_time(run, repeats)


def planner_runs(ws, method, resolution, repeats):
    runs = [planner.plan(ws, method=method, resolution=resolution) for _ in range(repeats)]
    return statistics.median(r.metrics["runtime_s"] for r in runs), runs[0]


class _Tee(io.StringIO):
    """Everything printed, kept as well as shown."""

    def __init__(self, out):
        super().__init__()
        self.out = out

    def write(self, text):
        self.out.write(text)
        return super().write(text)

    def flush(self):
        self.out.flush()


def write_readme(output: str) -> Path:
    """Put ``output`` (a run's printed lines) into the benchmark-planners block, as a code block, in the page
    that holds it (docs/benchmarks.md); that page's path."""
    spec = importlib.util.spec_from_file_location("readme_tool", ROOT / "tools" / "readme.py")
    tool = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(tool)
    page = tool.holding("benchmark-planners")
    page.write_text(tool.write_block(page.read_text(), "benchmark-planners", f"```\n{output.rstrip()}\n```",
                                     page.relative_to(ROOT).as_posix()))
    return page


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=7)
    ap.add_argument("--workshop", default=str(ROOT / "experiments" / "workshop.yaml"))
    ap.add_argument("--write-readme", action="store_true",
                    help="write this run's output into the benchmark-planners block of docs/benchmarks.md")
    args = ap.parse_args(argv)
    if not args.write_readme:
        return run(args)
    tee = _Tee(sys.stdout)
    with contextlib.redirect_stdout(tee):
        code = run(args)
    page = write_readme(tee.getvalue())
    print(f"{page.relative_to(ROOT).as_posix()}: block benchmark-planners written "
          f"({len(tee.getvalue().splitlines())} lines)")
    return code


def run(args):
    """The whole benchmark, printed; 0 when every target is met, else 1."""
    ws = planner.load_workshop(args.workshop)
    g = planner.grid(ws, 0.25)
    for m in METHODS:  # compile and build everything before timing
        planner.plan(ws, method=m)
    t_mcp, mcp_len = dijkstra(g, ws, max(3, args.repeats // 2))
    rows = {}
    for m in METHODS:
        rows[m] = planner_runs(ws, m, 0.25, args.repeats)
    # A*'s grid path length: the plan without pitch raising, less the two end-point links
    tuned = tuned_apfa(ws)
    raw = planner.plan(ws, method="astar", params={"raise_pitch": 0})
    ends = (np.linalg.norm(np.subtract(ws.start, g.centre(g.cell_of(ws.start))))
            + np.linalg.norm(np.subtract(ws.goal, g.centre(g.cell_of(ws.goal)))))
    astar_grid_len = raw.metrics["length_m"] - ends

    print(f"Reference workshop '{ws.name}' at 0.25 m: grid {g.shape}, {g.occ.size:,} cells; "
          f"median of {args.repeats} plans")
    print(f"{'planner':<22}{'time (ms)':>11}{'length (m)':>12}{'expanded':>10}{'waypoints':>10}{'min clr (m)':>12}")
    print(f"{'skimage MCP Dijkstra':<22}{t_mcp * 1e3:>11.2f}{mcp_len:>12.3f}{'-':>10}{'-':>10}{'-':>12}")
    for m in METHODS:
        t, r = rows[m]
        if r.ok:
            mm = r.metrics
            print(f"{planner.METHOD_LABELS[m]:<22}{t * 1e3:>11.2f}{mm['length_m']:>12.3f}{mm['expanded_nodes']:>10}"
                  f"{mm['waypoints']:>10}{mm['min_clearance_m']:>12.3f}")
        else:
            print(f"{planner.METHOD_LABELS[m]:<22}{t * 1e3:>11.2f}{r.status:>12}")
    tm = tuned["plan"].metrics
    print(f"{'APFA* (tuned)':<22}{tm['runtime_s'] * 1e3:>11.2f}{tm['length_m']:>12.3f}{tm['expanded_nodes']:>10}"
          f"{tm['waypoints']:>10}{tm['min_clearance_m']:>12.3f}  ({tuned['source']}, one plan)")
    print(f"A* grid path length {astar_grid_len:.6f} m vs Dijkstra {mcp_len:.6f} m over the same free cells "
          "(Dijkstra's moves may cut corners; A*'s keep the UAV radius along their whole length)")

    print("\nScaling: median planning time (ms) by resolution")
    print(f"{'planner':<22}" + "".join(f"{r:>12}" for r in ("0.5 m", "0.25 m", "0.125 m")))
    fine = {}
    for m in METHODS:
        cells = []
        for res in (0.5, 0.25, 0.125):
            planner.plan(ws, method=m, resolution=res)
            t, r = planner_runs(ws, m, res, max(3, args.repeats // 2))
            fine[m, res] = t
            cells.append(f"{t * 1e3:.2f}" + ("" if r.ok else f" ({r.status})"))
        print(f"{planner.METHOD_LABELS[m]:<22}" + "".join(f"{c:>12}" for c in cells))
    t_fine, _ = dijkstra(planner.grid(ws, 0.125), ws, max(3, args.repeats // 2))
    print(f"{'skimage MCP Dijkstra':<22}{'':>12}{t_mcp * 1e3:>12.2f}{t_fine * 1e3:>12.2f}")

    t_a, a = rows["astar"]
    t_f, f = rows["apfa"]
    checks = [
        ("A* length / Dijkstra length <= 1.03", mcp_len - 1e-9 <= astar_grid_len <= 1.03 * mcp_len,
         f"{astar_grid_len / mcp_len:.4f}"),
        ("A* time / Dijkstra time <= 0.2", t_a / t_mcp <= 0.2, f"{t_a / t_mcp:.3f}"),
        ("A* / Dijkstra at 0.125 m <= 0.2", fine["astar", 0.125] / t_fine <= 0.2,
         f"{fine['astar', 0.125] / t_fine:.3f}"),
        ("APFA* time / A* time <= 0.1", t_f / t_a <= 0.1, f"{t_f / t_a:.4f}"),
        ("APFA* length / A* length <= 1.05", f.ok and f.metrics["length_m"] / a.metrics["length_m"] <= 1.05,
         f"{f.metrics['length_m'] / a.metrics['length_m']:.4f}"),
        ("tuned APFA* min clearance >= A*'s", tm["min_clearance_m"] >= a.metrics["min_clearance_m"],
         f"{tm['min_clearance_m']:.3f} vs {a.metrics['min_clearance_m']:.3f} m"),
        (f"tuned APFA* min clearance >= {tuned['lower']:g} m", tm["min_clearance_m"] >= tuned["lower"],
         f"{tm['min_clearance_m']:.3f} m"),
    ]
    checks += dynamic_section(args.workshop, args.repeats)
    checks += ompl_section(ws, g, args.repeats)
    checks += mesh_section(args.workshop, args.repeats)
    print("\nTargets")
    for name, ok, value in checks:
        print(f"  {'PASS' if ok else 'FAIL'}  {name:<46} {value}")
    return 0 if all(ok for _, ok, _ in checks) else 1


#: the tuned gains of the paper's method on the reference flight, and the campaign that made them
TUNED = ROOT / "reports" / "apfa-ccd" / "tuned.yaml"
TUNING_CAMPAIGN = ROOT / "experiments" / "apfa_ccd.yaml"


def tuned_apfa(ws) -> dict:
    """APFA* with :data:`TUNED`'s gains on ``ws``'s flight: the plan, the file's name and the clearance that
    :data:`TUNING_CAMPAIGN` demands (its ``min_clearance_m`` response's lower bound)."""
    import yaml

    from planner.params import load_params

    responses = yaml.safe_load(TUNING_CAMPAIGN.read_text())["responses"]
    lower = next(float(r["lower"]) for r in responses if r["name"] == "min_clearance_m")
    plan = planner.plan(ws, method="apfa", params=dict(load_params(TUNED)))
    return {"plan": plan, "source": TUNED.relative_to(ROOT).as_posix(), "lower": lower}


#: the moving obstacles of the dynamic section: a forklift across the rack aisle's exit, a person walking along
#: the aisle, a drone looping over the middle bay and one patrolling through the rack aisle
MOVING = [
    {"name": "forklift", "min": [4, 12, 0], "max": [6.5, 13.5, 2.5], "repeat": "pingpong",
     "trajectory": [[0, 0, 0, 0], [6, 8, 0, 0]]},
    {"name": "person", "center": [9.5, 7.5], "radius": 0.4, "z": [0, 1.9], "repeat": "pingpong",
     "trajectory": [[0, 0, 0, 0], [8, 0, 6, 0]]},
    {"name": "drone", "min": [8.5, 18, 4], "max": [9.5, 19, 4.6], "repeat": "loop",
     "trajectory": [[0, 0, 0, 0], [4, 4, 0, 0], [8, 4, 4, 0], [12, 0, 4, 0], [16, 0, 0, 0]]},
    {"name": "aisle-drone", "min": [7, 10.4, 3.6], "max": [7.6, 11.2, 4.6], "repeat": "pingpong",
     "trajectory": [[0, 0, 0, 0], [4, 4, 0, 0]]},
]


def dynamic_section(reference, repeats) -> list:
    """SIPP-APFA* among :data:`MOVING` against static APFA* on the same map without them, on the workshop's flight
    and four random ones (seeded): time per plan, measured as :func:`_paired_times` does."""
    import yaml

    data = yaml.safe_load(Path(reference).read_text())
    ws = planner.load_workshop(reference)
    dws = planner.parse_workshop({**data, "moving": MOVING}, source="reference+moving",
                                 folder=Path(reference).parent)
    from planner.adapter import random_scenarios
    flights = [(ws.start, ws.goal)] + [(s["start"], s["goal"]) for s in random_scenarios({"workshop": reference}, 4, 3)]
    static, timed, ratio, _ = _paired_times(ws, dws, flights, "apfa", max(5, repeats))
    plans = [(planner.plan(ws, start=a, goal=b, method="apfa"), planner.plan(dws, start=a, goal=b, method="apfa"))
             for a, b in flights]
    from planner.dynamic import dynamic_metrics
    hit = sum(dynamic_metrics(p.path, p.times, dws.dynamics, ws.uav_radius)["dynamic_collision"] for p, _ in plans)
    print(f"\nMoving obstacles: the reference workshop with a forklift, a walking person and two drones, "
          f"{len(flights)} flights, ms per plan (the median over the flights of the fastest of plans timed back to "
          "back; the ratio: the geometric mean of the flights' ratios)")
    print(f"  APFA* static {static * 1e3:8.2f}  SIPP-APFA* {timed * 1e3:8.2f}  ratio {ratio:.2f}")
    for n, (p, q) in enumerate(plans):
        if q.ok:
            m = q.metrics
            print(f"  flight {n + 1}: static {p.metrics['length_m']:.2f} m; timed {m['length_m']:.2f} m, arrival "
                  f"{m['arrival_s']:.2f} s, waiting {m['wait_s']:.2f} s, {m['expanded_nodes']} nodes (static "
                  f"{p.metrics['expanded_nodes']}), min clearance to moving {m['min_dynamic_clearance_m']:.3f} m")
        else:
            print(f"  flight {n + 1}: SIPP-APFA* {q.status} ({q.reason})")
    print(f"  static APFA*'s paths, flown among the moving obstacles, meet one on {hit} of {len(plans)} flights")
    return [("SIPP-APFA* time / static APFA* time <= 5", ratio <= 5, f"{ratio:.2f}"),
            ("SIPP-APFA* plans every flight", all(q.ok for _, q in plans), f"{sum(q.ok for _, q in plans)} of "
                                                                           f"{len(plans)}")]


def _calls_per_second(fn, states, repeats=3) -> float:
    best = np.inf
    for _ in range(repeats):
        t0 = time.perf_counter()
        for st in states:
            fn(st)
        best = min(best, time.perf_counter() - t0)
    return len(states) / best


def ompl_section(ws, g, repeats) -> list:
    """OMPL's planners, their callbacks' cost and the segment validator's gain; [] without the extra."""
    try:
        import ompl  # noqa: F401
    except ImportError:
        print("\nOMPL: not installed (pip install 'rsm-tune[ompl]'); its lines are skipped")
        return []
    from planner import ompl as po
    from planner.segments import segment_clear

    seeds = range(max(5, repeats))
    print(f"\nOMPL planners ({len(seeds)} seeds, 2000 iterations, simplified): medians over the seeds that succeed")
    print(f"{'planner':<16}{'time (ms)':>11}{'length (m)':>12}{'expanded':>10}{'success':>9}")
    for m in po.OMPL_METHODS:
        runs = [planner.plan(ws, method=m, params={"seed": s}) for s in seeds]
        ok = [r for r in runs if r.ok]
        med = {k: statistics.median(r.metrics[k] for r in ok) if ok else float("nan")
               for k in ("runtime_s", "length_m", "expanded_nodes")}
        print(f"{planner.METHOD_LABELS[m]:<16}{med['runtime_s'] * 1e3:>11.2f}{med['length_m']:>12.3f}"
              f"{med['expanded_nodes']:>10.0f}{len(ok) / len(runs):>9.2f}")
    checks = po._Checks(g)
    rng = np.random.default_rng(0)
    lo = np.array([0.0, 0.0, ws.altitude_min])
    hi = np.array([ws.bounds_max[0], ws.bounds_max[1], ws.altitude_max])
    pts = rng.uniform(lo, hi, size=(20000, 3))
    pairs = [(pts[i], pts[i] + rng.normal(0, 1.0, 3)) for i in range(5000)]
    state_rate = _calls_per_second(checks.state, pts)
    compiled = np.inf
    for _ in range(3):
        t0 = time.perf_counter()
        for p in pts:
            po.point_clear(p[0], p[1], p[2], *checks.args)
        compiled = min(compiled, time.perf_counter() - t0)
    seg_rate = _calls_per_second(lambda ab: checks.segment(*ab), pairs)
    raw = np.inf
    for _ in range(3):
        t0 = time.perf_counter()
        for a, b in pairs:
            segment_clear(a, b, *g.checks(), g.origin, g.resolution, *g.shape, ws.altitude_min,
                          ws.altitude_max, ws.uav_radius)
        raw = min(raw, time.perf_counter() - t0)
    print(f"callbacks: state check {state_rate:,.0f} calls/s through the callback, {len(pts) / compiled:,.0f} "
          f"calls/s compiled alone; segment check {seg_rate:,.0f} calls/s ({len(pairs) / raw:,.0f} compiled)")
    params = planner.resolve_params({"seed": 1})
    s, t = np.array(ws.start), np.array(ws.goal)
    times = {}
    for motion in ("segment", "discrete"):
        po.ompl_plan(g, s, t, params, "rrtstar", motion)
        runs = [po.ompl_plan(g, s, t, params, "rrtstar", motion) for _ in range(max(3, repeats // 2))]
        times[motion] = statistics.median(r[3] for r in runs)
        why = f": {runs[0][4]}" if runs[0][4] else ""
        print(f"RRT* motion validation {motion:<8}: {times[motion] * 1e3:8.2f} ms ({runs[0][1]}{why})")
    ratio = times["segment"] / times["discrete"]
    return [("RRT* segment validator / OMPL's own <= 0.75", ratio <= 0.75, f"{ratio:.3f}")]


def _fresh_build(path, resolution, repeats):
    """Median (load seconds, build seconds, grid) of loading ``path`` and building its grid from nothing."""
    from planner import voxelgrid, workshop

    loads, builds, g = [], [], None
    for _ in range(repeats):
        workshop._LOADED.clear()
        voxelgrid._GRID_CACHE.clear()
        t0 = time.perf_counter()
        ws = planner.load_workshop(path)
        t1 = time.perf_counter()
        g = planner.grid(ws, resolution)
        g.near_obstacles()
        loads.append(t1 - t0)
        builds.append(time.perf_counter() - t1)
    return statistics.median(loads), statistics.median(builds), g


def _per_node(worlds, method, repeats):
    """For each world ``(name, workshop, resolution, flights)``: the median over its flights of the fastest plan's
    time per expanded node (s), and of the fastest plan's time.  The worlds are interleaved round by round (every
    flight of every world, then again), so that a busy spell of this shared machine falls on both worlds rather
    than on the one timed then; within a round a flight is planned twice back to back and the second plan timed
    (the first brings its world's arrays back into the processor's caches, as in a campaign's runs of one
    world; a plan right after the other world's reads them cold, and the warehouse's are the larger); the
    fastest of the rounds, as timeit advises."""
    times = {(name, k): [] for name, _, _, flights in worlds for k in range(len(flights))}
    nodes = {}
    for _ in range(repeats):
        for name, ws, r, flights in worlds:
            for k, (a, b) in enumerate(flights):
                planner.plan(ws, start=a, goal=b, method=method, resolution=r)
                run = planner.plan(ws, start=a, goal=b, method=method, resolution=r)
                times[name, k].append(run.metrics["runtime_s"])
                nodes[name, k] = max(1, run.metrics["expanded_nodes"])
    out = {}
    for name, _, _, flights in worlds:
        fastest = [min(times[name, k]) for k in range(len(flights))]
        out[name] = (statistics.median(t / nodes[name, k] for k, t in enumerate(fastest)), statistics.median(fastest))
    return out


def mesh_section(reference, repeats) -> list:
    """The warehouse (meshes) against the reference workshop (boxes) at the same number of cells."""
    try:
        import trimesh  # noqa: F401
    except ImportError:
        print("\n(the worlds extra is not installed: no mesh-world benchmark)")
        return []
    from planner.adapter import random_scenarios

    world = ROOT / "experiments" / "warehouse.yaml"
    w_load, w_build, wg = _fresh_build(world, 0.25, max(3, repeats // 2))
    ref_cells = planner.grid(planner.load_workshop(reference), 0.25).occ.size
    res = 0.25 * (ref_cells / wg.occ.size) ** (1 / 3)
    r_load, r_build, rg = _fresh_build(reference, res, max(3, repeats // 2))
    worlds = [(name, ws, r, [(s["start"], s["goal"]) for s in
                             random_scenarios({"workshop": ws.source, "resolution": r}, 5, 3)])
              for name, ws, r in (("warehouse", wg.workshop, 0.25), ("reference", rg.workshop, res))]
    rows = {}
    for m in ("astar", "apfa"):
        for _, ws, r, flights in worlds:
            planner.plan(ws, start=flights[0][0], goal=flights[0][1], method=m, resolution=r)
        for name, row in _per_node(worlds, m, max(5, repeats)).items():
            rows[name, m] = row
    tris = sum(len(o.triangles) for o in wg.workshop.obstacles if hasattr(o, "triangles"))
    print(f"\nMesh world: the small warehouse ({len(wg.workshop.obstacles)} parts, {tris:,} triangles) at 0.25 m, "
          f"{wg.occ.size:,} cells; the reference workshop at {res:.3f} m, {rg.occ.size:,} cells")
    print(f"{'':<12}{'load (ms)':>11}{'build (ms)':>12}{'A* (us/node)':>14}{'APFA* (us/node)':>17}"
          f"{'A* (ms)':>9}{'APFA* (ms)':>12}")
    for name, load, build in (("warehouse", w_load, w_build), ("reference", r_load, r_build)):
        (a_node, a_plan), (f_node, f_plan) = rows[name, "astar"], rows[name, "apfa"]
        print(f"{name:<12}{load * 1e3:>11.1f}{build * 1e3:>12.1f}{a_node * 1e6:>14.2f}{f_node * 1e6:>17.2f}"
              f"{a_plan * 1e3:>9.2f}{f_plan * 1e3:>12.2f}")
    build_ratio = w_build / r_build
    node_ratio = rows["warehouse", "apfa"][0] / rows["reference", "apfa"][0]
    out = [("warehouse build / reference build <= 3", build_ratio <= 3, f"{build_ratio:.2f}"),
           ("APFA* per node, warehouse / reference <= 1.3", node_ratio <= 1.3, f"{node_ratio:.2f}")]
    return out + _boxes_as_meshes(reference, repeats)


def _boxes_as_meshes(reference, repeats) -> list:
    """The reference workshop against the same obstacles as one STL mesh: planning time per plan."""
    import tempfile

    import trimesh
    import yaml

    from planner.worlds import box_triangles, cylinder_triangles

    ws = planner.load_workshop(reference)
    tris = []
    for o in ws.obstacles:
        top = o.top + o.clearance
        if hasattr(o, "center"):
            t = cylinder_triangles(o.radius, top - o.z[0]) + [o.center[0], o.center[1], (o.z[0] + top) / 2]
        else:
            t = box_triangles(o.min, (*o.max[:2], top))
        tris.append(t)
    tris = np.concatenate(tris)
    with tempfile.TemporaryDirectory() as tmp:
        mesh = trimesh.Trimesh(vertices=tris.reshape(-1, 3), faces=np.arange(len(tris) * 3).reshape(-1, 3))
        mesh.export(Path(tmp) / "obstacles.stl")
        spec = {"name": "reference-as-mesh", "bounds": {"min": list(ws.bounds_min), "max": list(ws.bounds_max)},
                "resolution": ws.resolution, "uav": {"radius": ws.uav_radius},
                "altitude": {"min": ws.altitude_min, "max": ws.altitude_max}, "safety_distance": ws.safety_distance,
                "start": list(ws.start), "goal": list(ws.goal), "obstacles": [{"mesh": "obstacles.stl"}]}
        (Path(tmp) / "w.yaml").write_text(yaml.safe_dump(spec))
        mws = planner.load_workshop(Path(tmp) / "w.yaml")
        from planner.adapter import random_scenarios
        flights = [(ws.start, ws.goal)] + [(s["start"], s["goal"]) for s in random_scenarios({"workshop": reference},
                                                                                                  4, 3)]
        print(f"\nBoxes as a mesh: the reference workshop's {len(ws.obstacles)} obstacles as {len(tris)} triangles "
              f"(one STL) against the boxes and cylinders themselves, {len(flights)} flights, ms per plan (the median "
              "over the flights of the fastest of plans timed back to back)")
        out = []
        for m, label in (("astar", "A*"), ("apfa", "APFA*")):
            boxes, mesh, ratio, same = _paired_times(ws, mws, flights, m, max(5, repeats))
            print(f"  {label:<6} boxes {boxes * 1e3:8.2f}  mesh {mesh * 1e3:8.2f}  ratio {ratio:.2f}"
                  f"  (the same path on {same} of {len(flights)} flights)")
            out.append((f"{label} on the mesh / on the boxes <= 1.5", ratio <= 1.5, f"{ratio:.2f}"))
            out.append((f"{label} the same path on every flight", same == len(flights), f"{same} of {len(flights)}"))
    return out


def _paired_times(ws, mws, flights, method, repeats):
    """Median over flights of the fastest plan on the boxes and on the mesh, the geometric mean over flights of
    the ratio of those fastest plans (plans timed back to back, the fastest of each, as timeit advises: a busy
    spell of this shared machine inflates single plans of a millisecond ten-fold), and the number of flights
    whose paths are identical."""
    boxes, mesh, logs, same = [], [], [], 0
    for a, b in flights:
        planner.plan(ws, start=a, goal=b, method=method), planner.plan(mws, start=a, goal=b, method=method)
        pairs = []
        for _ in range(repeats):
            p = planner.plan(ws, start=a, goal=b, method=method)
            q = planner.plan(mws, start=a, goal=b, method=method)
            pairs.append((p.metrics["runtime_s"], q.metrics["runtime_s"]))
        same += int(p.path.shape == q.path.shape and np.array_equal(p.path, q.path))
        fast_boxes, fast_mesh = min(t for t, _ in pairs), min(t for _, t in pairs)
        boxes.append(fast_boxes)
        mesh.append(fast_mesh)
        logs.append(math.log(fast_mesh / fast_boxes))
    return statistics.median(boxes), statistics.median(mesh), math.exp(statistics.mean(logs)), same


if __name__ == "__main__":
    sys.exit(main())
