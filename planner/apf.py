"""The artificial potential field planner (Khatib), paper section 4.1.

Potentials, with ``d`` the distance to the goal and ``rho`` the obstacle
distance (the grid's distance field; the altitude band's floor and ceiling
count as obstacles too):

* attraction, quadratic near the goal and conic beyond ``D_STAR`` = 1 m, so that
  the attractive force is bounded far away::

      U_att = k_att d^2 / 2                    (d <= D_STAR)
      U_att = k_att (D_STAR d - D_STAR^2 / 2)  (d >  D_STAR)

* repulsion within the influence distance ``rho0``::

      U_rep = k_rep (1/rho - 1/rho0)^2 / 2     (rho <= rho0), else 0
      F_rep = k_rep (1/rho - 1/rho0) / rho^2 * grad(rho)

The UAV moves ``step`` metres along ``F = -grad(U_att + U_rep)`` each iteration;
a blocked step is halved down to one cell, and a step still blocked
slides along the obstacle (the force component into it is dropped).  Escape from local minima: when the
best distance to the goal has not improved by 1 % of a step for ``apf_window``
iterations (stagnation or oscillation), the UAV walks ``apf_escape_steps``
steps in a random direction (seeded by ``seed``) and resumes descent.  After
``apf_max_escapes`` escapes, or ``apf_max_iter`` iterations, it gives up with
status ``local_minimum``.  The goal is reached once it is within one step and in
line of sight.
"""
from __future__ import annotations

import math

import numpy as np
from numba import njit

from .segments import cell_index, segment_clear

D_STAR = 1.0


@njit(cache=True)
def _try_step(p, direction, step, q, dist, obs, cstart, cindex, radius, origin, res, nx, ny, nz, zmin, zmax):
    """Move from p along ``direction`` by ``step``, halving down to one cell; the result is in q."""
    norm = math.sqrt((direction ** 2).sum())
    if norm <= 1e-12:
        return False
    length = step
    while length >= res - 1e-12:
        for a in range(3):
            q[a] = p[a] + length * direction[a] / norm
        if segment_clear(p, q, dist, obs, cstart, cindex, origin, res, nx, ny, nz, zmin, zmax, radius):
            return True
        length *= 0.5
    return False


@njit(cache=True)
def _edt_gradient(p, edt, nx, ny, nz, origin, res, grad):
    """Central-difference gradient of the distance field at p's cell (one-sided at the edges)."""
    c = cell_index(p[0], p[1], p[2], origin, res, nx, ny, nz)
    grad[:] = 0.0
    if c < 0:
        return
    i, j, k = c // (ny * nz), (c // nz) % ny, c % nz
    i0, i1 = max(i - 1, 0), min(i + 1, nx - 1)
    j0, j1 = max(j - 1, 0), min(j + 1, ny - 1)
    k0, k1 = max(k - 1, 0), min(k + 1, nz - 1)
    if i1 > i0:
        grad[0] = (edt[i1, j, k] - edt[i0, j, k]) / ((i1 - i0) * res)
    if j1 > j0:
        grad[1] = (edt[i, j1, k] - edt[i, j0, k]) / ((j1 - j0) * res)
    if k1 > k0:
        grad[2] = (edt[i, j, k1] - edt[i, j, k0]) / ((k1 - k0) * res)


@njit(cache=True)
def _force(p, goal, edt, nx, ny, nz, origin, res, zmin, zmax, k_att, k_rep, rho0, out):
    d = math.sqrt((p[0] - goal[0]) ** 2 + (p[1] - goal[1]) ** 2 + (p[2] - goal[2]) ** 2)
    scale = k_att if d <= D_STAR else k_att * D_STAR / d
    for a in range(3):
        out[a] = -scale * (p[a] - goal[a])
    c = cell_index(p[0], p[1], p[2], origin, res, nx, ny, nz)
    if c < 0:
        return
    rho = max(edt[c // (ny * nz), (c // nz) % ny, c % nz], 1e-3)
    if rho < rho0:
        grad = np.empty(3)
        _edt_gradient(p, edt, nx, ny, nz, origin, res, grad)
        mag = k_rep * (1.0 / rho - 1.0 / rho0) / (rho * rho)
        for a in range(3):
            out[a] += mag * grad[a]
    for rho_z, sign in ((p[2] - zmin, 1.0), (zmax - p[2], -1.0)):
        rho_z = max(rho_z, 1e-3)
        if rho_z < rho0:
            out[2] += sign * k_rep * (1.0 / rho_z - 1.0 / rho0) / (rho_z * rho_z)


@njit(cache=True)
def apf_kernel(dist, obs, cstart, cindex, radius, edt, nx, ny, nz, origin, res, zmin, zmax, start, goal, k_att,
               k_rep, step, rho0, max_iter, window, max_escapes, escape_steps, seed):
    """Gradient descent on the potential.  Returns (path array, status code, iterations).

    Status codes: 0 reached the goal, 1 local minimum, 2 iteration limit.
    """
    np.random.seed(seed)
    path = np.empty((max_iter + escape_steps * (max_escapes + 1) + 2, 3))
    p = start.copy()
    path[0] = p
    npts = 1
    best = math.sqrt(((p - goal) ** 2).sum())
    since = 0
    escapes = 0
    force = np.empty(3)
    grad = np.empty(3)
    q = np.empty(3)
    it = 0
    while it < max_iter:
        it += 1
        d = math.sqrt(((p - goal) ** 2).sum())
        if d <= step and segment_clear(p, goal, dist, obs, cstart, cindex, origin, res, nx, ny, nz, zmin, zmax, radius):
            path[npts] = goal
            return path[: npts + 1], 0, it
        _force(p, goal, edt, nx, ny, nz, origin, res, zmin, zmax, k_att, k_rep, rho0, force)
        norm = math.sqrt((force ** 2).sum())
        moved = False
        if norm > 1e-12:
            moved = _try_step(p, force, step, q, dist, obs, cstart, cindex, radius, origin, res, nx, ny, nz, zmin, zmax)
            if not moved:
                # slide: drop the force component that points into the nearest obstacle
                _edt_gradient(p, edt, nx, ny, nz, origin, res, grad)
                gn = math.sqrt((grad ** 2).sum())
                if gn > 1e-12:
                    dot = (force * grad).sum() / gn
                    if dot < 0:
                        for a in range(3):
                            force[a] -= dot * grad[a] / gn
                        moved = _try_step(p, force, step, q, dist, obs, cstart, cindex, radius, origin, res,
                                          nx, ny, nz, zmin, zmax)
        if moved:
            p = q.copy()
            path[npts] = p
            npts += 1
            d = math.sqrt(((p - goal) ** 2).sum())
        if d < best - 0.01 * step:
            best = d
            since = 0
        else:
            since += 1
        if since >= window:
            if escapes >= max_escapes:
                return path[:npts], 1, it
            escapes += 1
            since = 0
            u = np.random.normal(0.0, 1.0, 3)
            u /= math.sqrt((u ** 2).sum())
            for _ in range(escape_steps):
                for a in range(3):
                    q[a] = p[a] + step * u[a]
                if not segment_clear(p, q, dist, obs, cstart, cindex, origin, res, nx, ny, nz, zmin, zmax, radius):
                    break
                p = q.copy()
                path[npts] = p
                npts += 1
            best = min(best, math.sqrt(((p - goal) ** 2).sum()))
    return path[:npts], 2, it


def apf(g, start, goal, params):
    """Plan with the APF method on grid ``g``.  Returns (path, status, expanded)."""
    path, code, iters = apf_kernel(
        *g.checks(), g.workshop.uav_radius, g.edt, *g.shape, g.origin,
        g.resolution, g.workshop.altitude_min,
        g.workshop.altitude_max, np.asarray(start, float), np.asarray(goal, float),
        params["k_att"], params["k_rep"], params["step"], params["rho0"], int(params["apf_max_iter"]),
        int(params["apf_window"]), int(params["apf_max_escapes"]), int(params["apf_escape_steps"]),
        int(params["seed"]))
    status = {0: "ok", 1: "local_minimum", 2: "local_minimum"}[int(code)]
    return path, status, int(iters)
