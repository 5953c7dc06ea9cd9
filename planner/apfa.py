"""APFA*: A* with a variable step size and a potential-enhanced cost (paper section 4.3).

Nodes are points in space, at most one per grid cell (the best one found).  From
node ``n`` the search tries the 26 grid directions with a step of length::

    s(n) = max(resolution, step * (vss_max - (vss_max - vss_min) * min(delta(n) / density_ref, 1)))

where ``delta(n)`` is the fraction of occupied cells within ``sense_radius`` of
``n`` (the grid's density field): ``vss_max * step`` in open space, falling
continuously to ``vss_min * step`` in clutter.  A step whose segment is not
clear is halved, down to one cell.  Every segment is collision-checked along
its whole length (a sample every half cell) against the free-space mask, which
guarantees the UAV radius of clearance (see planner.workshop).

The cost of a node (the paper's f(n) with w1 = 0.4, w2 = 0.6)::

    f(n) = w1 * (g(n) + Phi(n)) + w2 * h(n)
    g(n)   = path length from the start to n
    Phi(n) = sum over the path's steps e of  len(e) * (k_rep / k_att) * U(rho_e)
    U(rho) = (1 - rho / rho0)^2       for rho < rho0, else 0
    h(n)   = Euclidean distance from n to the goal

``rho_e`` is the distance field at the end of step ``e``.  ``U`` is a bounded
repulsive potential: like Khatib's ``(1/rho - 1/rho0)^2`` it is zero at the
influence distance ``rho0`` and grows towards the obstacle, but it stays below 1,
so a step never costs more than ``1 + k_rep / k_att`` times its length.  (With
Khatib's unbounded form the cost of a step next to the planning margin reached
25 times its length at the paper's factor levels: paths wandered off in long
detours and the path length became too jumpy a function of the gains to model.)
Dividing by ``k_att`` weighs repulsion against attraction: a strong attraction
pulls the path closer to obstacles (shorter), a strong repulsion or a wide
influence distance pushes it away (longer, safer).  In this cost the two gains
act only through their ratio ``k_rep / k_att``, as they do in the direction of
the APF force.  The
goal is connected as soon as it is within one step of the expanded node and in
line of sight.
"""
from __future__ import annotations

import numpy as np

from .search import DIRECTIONS, apfa_kernel


def apfa(g, start, goal, params):
    """Plan with APFA* on grid ``g``.  Returns (path, status, expanded)."""
    nx, ny, nz = g.shape
    start = np.asarray(start, float)
    goal = np.asarray(goal, float)
    density = g.density(params["sense_radius"]).ravel()
    arrays = g.workspace().arrays()
    pos, parent = arrays[6], arrays[7]
    last, expanded = apfa_kernel(
        g.free.ravel(), g.edt.ravel(), density, nx, ny, nz, g.origin, g.resolution,
        g.workshop.altitude_min, g.workshop.altitude_max, start, goal, DIRECTIONS,
        params["k_att"], params["k_rep"], params["step"], params["rho0"], params["w1"], params["w2"],
        params["vss_min"], params["vss_max"], params["density_ref"], *arrays)
    if last < 0:
        return np.array([start]), "no_path", int(expanded)
    nodes = [int(last)]
    while parent[nodes[-1]] >= 0:
        nodes.append(int(parent[nodes[-1]]))
    path = np.vstack([pos[nodes[::-1]], goal])
    path[0] = start
    return path, "ok", int(expanded)
