"""APFA*: A* with a variable step size and a potential-enhanced cost (paper section 4.3).

Nodes are points in space, at most one per grid cell (the best one found).  From
node ``n`` the search tries the 26 grid directions with a step of length::

    s(n) = max(resolution, step * (vss_max - (vss_max - vss_min) * min(delta(n) / density_ref, 1)))

where ``delta(n)`` is the fraction of occupied cells within ``sense_radius`` of
``n`` (the grid's density field): ``vss_max * step`` in open space, falling
continuously to ``vss_min * step`` in clutter.  A step whose segment is not
clear is halved, down to one cell.  Every segment is collision-checked along
its whole length against the true geometry (``planner.segments.segment_clear``),
which guarantees the UAV radius of clearance.

The cost of a node (the paper's f(n) with w1 = 0.4, w2 = 0.6): the potential
field values enter the path cost (section 4.3.2), the attractive and the
repulsive one each with its own gain (section 4.1)::

    f(n)   = w1 * G(n) + w2 * H(n)
    G(n)   = sum over the path's steps e of  len(e) * (1 + a * U_att(e) + b * U_rep(e))
    U_att  = min(r_e / r_0, 1)                 the conic attractive potential, normalised
    U_rep  = (1 - rho_e / rho0)^2  for rho_e < rho0, else 0
    H(n)   = the cost of a straight run from n to the goal under the attractive term:
             r + a r^2 / (2 r_0) for r <= r_0, where r = |n - goal|
    a = k_att / K,  b = k_rep / K,  K = GAIN_REF = 30 (the centre of the paper's k_att range)

``r_e`` is the distance from the end of step ``e`` to the goal, ``r_0`` the
start's (so ``U_att`` falls from 1 at the start to 0 at the goal), ``rho_e`` the
exact distance from the end's cell centre to the nearest obstacle.  Both
potentials are bounded by 1, so a step costs at most ``1 + a + b`` times its
length: Khatib's unbounded repulsion ``(1/rho - 1/rho0)^2`` made a step next to
an obstacle cost 25 times its length at the paper's levels, and path length too
jumpy a function of the gains to model (predicted R^2 0.50 against 0.80, measured
with the earlier ratio-only cost).
A larger ``k_att`` makes steps far from the goal dearer, so the search pulls
towards the goal early, and weighs repulsion less against it (closer to
obstacles); a larger ``k_rep`` or ``rho0`` pushes the path away from obstacles.
Each gain acts on its own: scaling both by one factor changes the balance
between the potentials and the length itself, and so the search.  The
heuristic ``H`` is the straight-line cost under the attraction, so the search
stays as directed as A*'s Euclidean heuristic for every ``k_att`` (with ``w2 *
Euclidean`` alone it expanded 84,000 nodes and took 1 s at ``k_att = 50``; with
the gain on the heuristic instead, 330,000 nodes and 2.8 s at ``k_att = 10``).
The goal is connected as soon as it is within one step of the expanded node and
in line of sight.
"""
from __future__ import annotations

import numpy as np

from .search import DIRECTIONS, apfa_kernel, tree_path
from .segments import clear_runs

#: the gains' common reference (the centre of the paper's k_att range): each gain enters divided by it
GAIN_REF = 30.0


def clear_run(g) -> np.ndarray:
    """The grid's distance field beside its clear runs for the UAV radius (:func:`planner.segments.clear_runs`),
    built on first use into the field of APFA*'s search arrays (beside each cell's cost and point)."""
    state = g.workspace()
    if "clear_run" not in g._cache:
        state.field[:] = clear_runs(g.edt, g.workshop.uav_radius, g.resolution)
        g._cache["clear_run"] = True
    return state.field


def apfa(g, start, goal, params):
    """Plan with APFA* on grid ``g``.  Returns (path, status, expanded)."""
    start = np.asarray(start, float)
    goal = np.asarray(goal, float)
    density = g.density(params["sense_radius"]).ravel()
    state = g.workspace()
    last, expanded = apfa_kernel(
        *_grid_args(g), density, start, goal, DIRECTIONS,
        params["k_att"], params["k_rep"], params["step"], params["rho0"], params["w1"], params["w2"],
        params["vss_min"], params["vss_max"], params["density_ref"], GAIN_REF, *state.arrays(), state.pos)
    if last < 0:
        return np.array([start]), "no_path", int(expanded)
    return tree_path(state.parent, state.pos, last, start, goal), "ok", int(expanded)


def _grid_args(g) -> tuple:
    """The kernel's arguments that belong to the grid, gathered once (a plan of a few nodes is mostly
    the Python around the kernel)."""
    if "apfa_args" not in g._cache:
        _, obs, cstart, cindex = g.checks()
        ws = g.workshop
        g._cache["apfa_args"] = (clear_run(g), obs, cstart, cindex, ws.uav_radius, *g.shape, g.origin, g.resolution,
                                 ws.altitude_min, ws.altitude_max)
    return g._cache["apfa_args"]
