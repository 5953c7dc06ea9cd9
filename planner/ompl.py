"""OMPL's sampling-based planners on the workshop model: rrtconnect, rrtstar, informedrrtstar, prmstar, bitstar.

``ompl`` (OMPL 2.x wheels, ``pip install 'rsm-tune[ompl]'``) is imported on first
use; without it, such a method is a :class:`PlanInputError` that names the extra.

The problem, for every method:

* a ``RealVectorStateSpace(3)`` bounded by the workshop in x and y and by the
  altitude band (within the workshop) in z;
* a state is valid when it keeps the UAV radius from every planning obstacle
  (clearance zones included): the cell's exact centre distance less the offset
  from the centre where that already clears the radius, else the exact distance
  (:func:`point_clear`, compiled);
* a motion is valid when :func:`planner.segments.segment_clear` passes the whole
  segment: one compiled call per motion (a ``MotionValidator``), exact, instead of
  OMPL's default of a validity call every ``resolution`` along it;
* ``PathLengthOptimizationObjective`` for the optimising planners.

Parameters (typed setters; OMPL's documented defaults): ``range`` (RRTConnect,
RRT*, Informed RRT*; 0 = OMPL's own, a fifth of the space's longest extent),
``goal_bias`` (RRT*, Informed RRT*; 0.05), ``rewire_factor`` (RRT*, Informed RRT*,
BIT*; 1.1), ``samples_per_batch`` (BIT*; 100), ``max_nearest_neighbors`` (PRM*;
0 = PRM*'s own k* connection rule, a number turns it into PRM with that k),
``seed`` (OMPL's is ``seed + 1``: OMPL refuses 0), ``max_iterations`` (the
default termination, so that a seed reproduces a path: a planner iteration is one
evaluation of the termination condition) or ``time_limit_s`` (> 0: a wall-clock
budget instead), and ``simplify`` (OMPL's ``PathSimplifier.simplifyMax``).

PRM* grows its roadmap in a second thread inside ``solve``; so that a seed
reproduces its answer, the roadmap is grown here in the calling thread
(``growRoadmap`` for ``max_iterations`` iterations), ``solve`` with no time left
adds the start and the goal, and the answer is the shortest start-goal path in
the roadmap (Dijkstra, scipy), which is what PRM* returns.

Every returned path is checked segment by segment with ``segment_clear``; a
simplified path that fails falls back to the planner's own, and one that still
fails is ``no_path`` with the reason, never ``ok``.  ``runtime_s`` is the solve
time (with simplification), ``expanded_nodes`` the planner data's vertex count (for BIT*,
the states it checked: its planner data leaks in ompl 2.0.1's bindings).
"""
from __future__ import annotations

import atexit
import gc
import time

import numpy as np
from numba import njit

from .errors import PlanInputError
from .segments import cell_index, centre_bound, near_distance, segment_clear

#: method -> (OMPL class, the parameters it takes)
OMPL_METHODS = {
    "rrtconnect": ("RRTConnect", ("range",)),
    "rrtstar": ("RRTstar", ("range", "goal_bias", "rewire_factor")),
    "informedrrtstar": ("InformedRRTstar", ("range", "goal_bias", "rewire_factor")),
    "prmstar": ("PRMstar", ("max_nearest_neighbors",)),
    "bitstar": ("BITstar", ("rewire_factor", "samples_per_batch")),
}
OPTIMISING = {"rrtstar", "informedrrtstar", "prmstar", "bitstar"}


def load_ompl(method: str):
    """``(base, geometric, util)`` of OMPL, or a PlanInputError naming the extra."""
    try:
        from ompl import base, geometric, util
    except ImportError:
        raise PlanInputError(f"method {method} needs the ompl extra: pip install 'rsm-tune[ompl]'") from None
    util.setLogLevel(util.LOG_NONE)  # OMPL logs to stdout; its outcome is in the result
    return base, geometric, util


@njit(cache=True)
def point_clear(x, y, z, dist, obs, cstart, cindex, origin, res, nx, ny, nz, zmin, zmax, radius):
    """True when (x, y, z) lies in the grid and the altitude band and keeps ``radius`` from every obstacle."""
    if z < zmin or z > zmax:
        return False
    c = cell_index(x, y, z, origin, res, nx, ny, nz)
    if c < 0:
        return False
    d = centre_bound(x, y, z, c, dist, origin, res, ny, nz)
    if d >= radius:
        return True
    return near_distance(obs, cstart, cindex, c, x, y, z, dist[c] - d) >= radius


class _Checks:
    """The free space of one grid as OMPL callbacks, counting the calls."""

    def __init__(self, g, extra=None):
        ws = g.workshop
        self.extra = extra  # further obstacles (``state(p)``, ``segment(a, b)``): planner.swept.Sweeps
        self.args = (*g.checks(), g.origin, float(g.resolution), *g.shape,
                     float(ws.altitude_min), float(ws.altitude_max), float(ws.uav_radius))
        self.states = 0
        self.motions = 0

    def state(self, s) -> bool:
        self.states += 1
        ok = bool(point_clear(s[0], s[1], s[2], *self.args))
        return ok and (self.extra is None or self.extra.state((s[0], s[1], s[2])))

    def segment(self, a, b) -> bool:
        ok = bool(segment_clear(np.asarray(a, dtype=float), np.asarray(b, dtype=float), *self.args))
        return ok and (self.extra is None or self.extra.segment(a, b))

    def motion(self, s1, s2) -> bool:
        self.motions += 1
        return self.segment((s1[0], s1[1], s1[2]), (s2[0], s2[1], s2[2]))


def _space(ob, g):
    ws = g.workshop
    space = ob.RealVectorStateSpace(3)
    bounds = ob.RealVectorBounds(3)
    lo = [ws.bounds_min[0], ws.bounds_min[1], max(ws.bounds_min[2], ws.altitude_min)]
    hi = [ws.bounds_max[0], ws.bounds_max[1], min(ws.bounds_max[2], ws.altitude_max)]
    for i in range(3):
        bounds.setLow(i, float(lo[i]))
        bounds.setHigh(i, float(hi[i]))
    space.setBounds(bounds)
    return space


_VALIDATOR: list = []


def _motion_validator(ob, si, checks: _Checks):
    """A ``MotionValidator`` that checks a whole segment in one compiled call (one class per process)."""
    if not _VALIDATOR:
        class SegmentValidator(ob.MotionValidator):
            def checkMotion(self, s1, s2):
                return self.checks.motion(s1, s2)

        _VALIDATOR.append(SegmentValidator)
    v = _VALIDATOR[0](si)
    v.checks = checks
    return v


def _planner(og, si, method: str, p: dict):
    cls, names = OMPL_METHODS[method]
    pl = getattr(og, cls)(si)
    if "range" in names and p["range"] > 0:
        pl.setRange(float(p["range"]))
    if "goal_bias" in names:
        pl.setGoalBias(float(p["goal_bias"]))
    if "rewire_factor" in names:
        pl.setRewireFactor(float(p["rewire_factor"]))
    if "samples_per_batch" in names:
        pl.setSamplesPerBatch(int(p["samples_per_batch"]))
    if "max_nearest_neighbors" in names and p["max_nearest_neighbors"] > 0:
        pl.setMaxNearestNeighbors(int(p["max_nearest_neighbors"]))
    return pl


def _termination(ob, p: dict):
    if p["time_limit_s"] > 0:
        return ob.timedPlannerTerminationCondition(float(p["time_limit_s"]))
    left = [int(p["max_iterations"])]

    def done() -> bool:
        left[0] -= 1
        return left[0] < 0

    return ob.PlannerTerminationCondition(done)


def _states(path) -> np.ndarray:
    return np.array([[s[0], s[1], s[2]] for s in path.getStates()], dtype=float).reshape(-1, 3)


def _roadmap_path(ob, si, pl) -> np.ndarray | None:
    """The shortest start-goal path in PRM*'s roadmap (edge weights: Euclidean lengths), or None."""
    from scipy.sparse import csr_matrix
    from scipy.sparse.csgraph import dijkstra

    pd = ob.PlannerData(si)
    pl.getPlannerData(pd)
    n = pd.numVertices()
    if not n or not pd.numStartVertices() or not pd.numGoalVertices():
        return None
    pts = np.array([[v[0], v[1], v[2]] for v in (pd.getVertex(i).getState() for i in range(n))])
    rows, cols = [], []
    for i in range(n):
        for j in pd.getEdges(i):
            rows.append(i)
            cols.append(int(j))
    w = np.linalg.norm(pts[rows] - pts[cols], axis=1) + 1e-300  # an explicit zero would read as no edge
    graph = csr_matrix((w, (rows, cols)), shape=(n, n))
    start, goal = pd.getStartIndex(0), pd.getGoalIndex(0)
    dist, pred = dijkstra(graph, directed=False, indices=start, return_predecessors=True)
    if not np.isfinite(dist[goal]):
        return None
    order = [goal]
    while order[-1] != start:
        order.append(int(pred[order[-1]]))
    return pts[order[::-1]]


def _vertices(ob, si, pl, method: str, checks: _Checks) -> int:
    """The planner data's vertex count; for BIT*, the states it checked (in ompl 2.0.1 BIT*'s planner data
    keeps the space information alive past exit, which the bindings then report as a leak)."""
    if method == "bitstar":
        return checks.states
    pd = ob.PlannerData(si)
    pl.getPlannerData(pd)
    return int(pd.numVertices())


def _solve(ob, og, si, pdef, pl, method: str, p: dict) -> tuple[np.ndarray | None, np.ndarray | None]:
    """Run the planner; (the simplified path, the planner's own path), or (None, None) without one."""
    if method == "prmstar":
        pl.growRoadmapPtc(_termination(ob, p))
        pl.solve(ob.timedPlannerTerminationCondition(0.0))
        raw = _roadmap_path(ob, si, pl)
        if raw is None:
            return None, None
        path = og.PathGeometric(si)
        for x in raw:
            st = si.allocState()
            st[0], st[1], st[2] = float(x[0]), float(x[1]), float(x[2])
            path.append(st)
    else:
        status = pl.solve(_termination(ob, p))
        if not pdef.hasExactSolution() or "Exact" not in str(status):
            return None, None
        path = pdef.getSolutionPath()
        raw = _states(path)
    if p["simplify"] >= 0.5:
        og.PathSimplifier(si).simplifyMax(path)
        return _states(path), raw
    return raw, raw




#: when the last full collection ran and what it cost (perf_counter seconds)
_GC = {"last": -float("inf"), "cost": 0.0}
#: a full collection at most this many times its own cost apart
GC_SPACING = 20.0


def _collect_cycles() -> None:
    """Collect the reference cycles of finished plans (each a handful of OMPL objects), at most one part in
    :data:`GC_SPACING` of the time: a full collection scans every object of the process, 0.1 to 0.3 s
    once pandas and statsmodels are loaded, which a collection after every plan of a few milliseconds
    made most of a campaign's time.  What is left in between is small and the next collection (or the
    one at exit, registered once) frees it before OMPL's bindings check for leaked objects."""
    now = time.perf_counter()
    if now - _GC["last"] < GC_SPACING * _GC["cost"]:
        return
    if _GC["last"] == -float("inf"):
        atexit.register(gc.collect)
    gc.collect()
    done = time.perf_counter()
    _GC["last"], _GC["cost"] = done, done - now


def _exact(path: np.ndarray | None, checks: _Checks) -> bool:
    return path is not None and len(path) >= 2 and all(checks.segment(a, b) for a, b in zip(path[:-1], path[1:]))


def ompl_plan(g, start, goal, params: dict, method: str, motion: str = "segment", extra=None
              ) -> tuple[np.ndarray, str, int, float, str]:
    """Plan with an OMPL method on grid ``g``: (path, status, expanded, solve seconds, reason).

    ``motion="discrete"`` (for benchmarks/planners.py) leaves motions to OMPL's own validator, a state
    check every half cell along each motion, instead of one exact segment check a motion.  ``extra``:
    further obstacles every state, motion and the returned path must keep clear of (``state(p)`` and
    ``segment(a, b)``, :class:`planner.swept.Sweeps`: the predicted moving obstacles of a replanning).
    """
    ob, og, ou = load_ompl(method)
    checks = _Checks(g, extra)
    space = _space(ob, g)
    si = ob.SpaceInformation(space)
    si.setStateValidityChecker(checks.state)
    if motion == "segment":
        si.setMotionValidator(_motion_validator(ob, si, checks))
    else:
        si.setStateValidityCheckingResolution(0.5 * g.resolution / space.getMaximumExtent())
    si.setup()
    ends = []
    for point in (start, goal):
        st = space.allocState()
        st[0], st[1], st[2] = (float(v) for v in point)
        ends.append(st)
    pdef = ob.ProblemDefinition(si)
    pdef.setStartAndGoalStates(ends[0], ends[1])
    if method in OPTIMISING:
        pdef.setOptimizationObjective(ob.PathLengthOptimizationObjective(si))
    ou.RNG.setSeed(int(params["seed"]) + 1)
    pl = _planner(og, si, method, params)
    pl.setProblemDefinition(pdef)
    pl.setup()
    t0 = time.perf_counter()
    try:
        best, raw = _solve(ob, og, si, pdef, pl, method, params)
        runtime = time.perf_counter() - t0
        expanded = _vertices(ob, si, pl, method, checks)
    finally:
        pl.clear()
        del pl, pdef, si
        _collect_cycles()  # the planner, the space information and the validator hold each other
    if best is None:
        return np.asarray(start, float)[None, :], "no_path", expanded, runtime, "no exact solution within the budget"
    for path in (best, raw):
        if _exact(path, checks):
            return path, "ok", expanded, runtime, ""
    return np.asarray(start, float)[None, :], "no_path", expanded, runtime, "the path fails the exact segment check"
