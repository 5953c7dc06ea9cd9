"""A campaign's design made from its spec (:func:`make_design`): the design type dispatched, discrete factors
moved to their allowed values, a classical design crossed with the categorical factors' levels; optimal
designs (:func:`optimal`, :mod:`rsm_tune.optimal`) and their augmentation, the axial block that augments a
two-level factorial into a CCD, the run order and the design region's radius.

The classical designs themselves are :mod:`rsm_tune.design`'s (the only pyDOE3 caller).
"""
from __future__ import annotations

import math

import numpy as np
import pandas as pd

from .design import alpha_value, bbd, ccd, design_frame, factorial, fracfact, pb
from .errors import InputError
from .factors import Factor, category_levels
from .optimal import OptimalOptions, augment_points, check_region, cross_levels, optimal_points
from .region import Region, parse_constraint
from .terms import model_matrix, model_terms


def snap_to_allowed(design: pd.DataFrame, factors: list[Factor]) -> tuple[pd.DataFrame, list[dict]]:
    """The design with each discrete factor's values moved to its nearest allowed value (coded columns
    recomputed), and the moves (``{factor, std_order, from, to}``, actual units)."""
    out, moved = design.copy(), []
    for f in factors:
        if f.values is None:
            continue
        snapped = f.nearest(out[f.name].to_numpy(dtype=float))
        for i in np.flatnonzero(np.abs(snapped - out[f.name].to_numpy(dtype=float)) > 1e-9 * max(1.0, f.half_range)):
            moved.append({"factor": f.name, "std_order": int(out["std_order"].iloc[i]),
                          "from": float(out[f.name].iloc[i]), "to": float(snapped[i])})
        out[f.name] = snapped
        out[f"{f.name}_coded"] = f.code(snapped) + 0.0
    return out, moved


def optimal(factors: list[Factor], spec: dict) -> pd.DataFrame:
    """An optimal design (see :mod:`rsm_tune.optimal`) over the factors' box cut by ``spec['constraints']``.

    Parameters
    ----------
    factors : list of Factor
        Discrete factors (``values``) give the candidates only allowed values; categorical ones
        (``levels``) cross the numeric candidates with every combination of their levels.
    spec : dict
        ``runs``, ``model``, ``criterion``, ``constraints`` (text), ``candidates``,
        ``grid_levels``, ``replicates_for_lack_of_fit``, ``seed``.

    Returns
    -------
    DataFrame
        The chosen points (point type ``optimal``) in candidate order, then the replicates (``replicate``).
    """
    numeric = [f for f in factors if not f.categorical]
    names, levels = [f.name for f in factors], category_levels(factors)
    num_names = [f.name for f in numeric]
    constraints = [parse_constraint(t, num_names, f"design.constraints[{i}]")
                   for i, t in enumerate(spec.get("constraints") or [])]
    model = spec.get("model") or "quadratic"
    allowed = [f.allowed_coded for f in numeric]
    kind, levels_n = spec.get("candidates") or "grid", spec.get("grid_levels")
    reps = int(spec.get("replicates_for_lack_of_fit") or 0)
    runs = spec.get("runs") or optimal_runs(len(numeric), model, reps, list(levels.values()))
    work = int(runs) * (optimal_runs(len(numeric), model, 0, list(levels.values())) - 5) * math.prod(levels.values())
    cand = check_region(constraints, numeric, num_names, model, kind, levels_n, allowed, work)
    opts = OptimalOptions(runs=int(runs), model=model, criterion=spec.get("criterion") or "D", replicates=reps,
                          candidates=kind, grid_levels=levels_n, seed=int(spec.get("seed") or 0))
    coded, types = optimal_points(Region.box(len(numeric), constraints, numeric), names, opts, allowed, cand,
                                  levels)
    return design_frame(coded, types, factors)


def optimal_augmentation(factors: list[Factor], base: pd.DataFrame, constraints: list, model: str, runs: int,
                         seed: int = 0) -> pd.DataFrame:
    """``runs`` points added D-optimally for ``model`` to the points of ``base`` (a design frame), over the
    factors' box cut by ``constraints`` (:class:`rsm_tune.region.LinearConstraint`), discrete factors on their
    allowed values (see :func:`rsm_tune.optimal.augment_points`); point type ``optimal``, std order 1 on."""
    names = [f.name for f in factors]
    prior = base[[f"{n}_coded" for n in names]].to_numpy(dtype=float)
    region = Region.box(len(factors), constraints, factors)
    coded = augment_points(region, names, model, runs, prior, [f.allowed_coded for f in factors], seed)
    return design_frame(coded, ["optimal"] * len(coded), factors)


def optimal_runs(k: int, model: str, replicates: int = 0, levels=()) -> int:
    """An optimal design's default size: the model's columns, 5 more points for lack of fit, and the replicates;
    ``levels`` are the level counts of any categorical factors besides the ``k`` numeric ones."""
    names = [f"x{i}" for i in range(k)] + [f"c{i}" for i in range(len(levels))]
    cats = {f"c{i}": n for i, n in enumerate(levels)}
    return len(model_matrix(np.zeros((1, len(names))), model_terms(names, model, cats), names, cats)[1]) + 5 \
        + int(replicates)


def cross_design(design: pd.DataFrame, factors: list[Factor]) -> pd.DataFrame:
    """A classical design of the numeric factors crossed by a full factorial of the categorical factors' levels:
    the whole design at the first level combination, then at the next (standard order renumbered)."""
    numeric = [f for f in factors if not f.categorical]
    coded = cross_levels(design[[f"{f.name}_coded" for f in numeric]].to_numpy(dtype=float),
                         [f.name for f in factors], category_levels(factors))
    copies = len(coded) // max(len(design), 1)
    out = design_frame(coded, list(design["point_type"]) * copies, factors)
    for f in numeric:  # keep the snapped actual values exactly (no decode round trip)
        out[f.name] = np.tile(design[f.name].to_numpy(dtype=float), copies)
    return out


def make_design(factors: list[Factor], spec: dict) -> pd.DataFrame:
    """Dispatch on ``spec['type']``, then move discrete factors to allowed values (:func:`snap_to_allowed`;
    the moves are in ``attrs["moved"]``); a classical design is crossed with the categorical factors' levels
    (:func:`cross_design`)."""
    numeric = [f for f in factors if not f.categorical]
    if not numeric:
        raise InputError("factors: a design needs at least one numeric factor besides the categorical ones")
    optimal_type = spec.get("type", "ccd") == "optimal"
    design = _make_design(factors if optimal_type else numeric, spec)
    moved = []
    if any(f.values is not None for f in numeric):
        design, moved = snap_to_allowed(design, numeric)
    if len(numeric) < len(factors) and not optimal_type:
        design = cross_design(design, factors)
    if moved:
        design.attrs["moved"] = moved
    return design


def _make_design(factors: list[Factor], spec: dict) -> pd.DataFrame:
    """Dispatch on ``spec['type']`` (``ccd``, ``bbd``, ``factorial``, ``fracfact``, ``pb`` or ``optimal``)."""
    kind = spec.get("type", "ccd")
    if kind == "optimal":
        return optimal(factors, spec)
    center = spec.get("center")
    if kind == "ccd":
        return ccd(factors, spec.get("alpha", "rotatable"), 6 if center is None else center)
    if kind == "bbd":
        return bbd(factors, 3 if center is None else center)
    if kind == "factorial":
        return factorial(factors, spec.get("levels", 2), center or 0)
    if kind == "fracfact":
        return fracfact(factors, spec.get("generators"), spec.get("resolution"), center or 0)
    if kind == "pb":
        return pb(factors, center or 0)
    raise InputError(f"design.type: unknown design type '{kind}' (known: ccd, bbd, factorial, fracfact, pb, optimal)")


def augment_alpha(k: int, n_factorial: int, alpha, center_factorial: int, center_axial: int) -> float:
    """The axial distance that augments a two-level factorial of ``n_factorial`` corner runs to a CCD.

    ``rotatable`` = n_F^(1/4) (so a 2^(k-p) fraction's own, not 2^k's);
    ``orthogonal`` blocks the factorial and the axial part orthogonally (Montgomery,
    *Design and Analysis of Experiments*, 11.4.3):
    sqrt(n_F (2k + n_a0) / (2 (n_F + n_f0))), with n_f0 and n_a0 the centre runs in each
    block; ``spherical`` = sqrt(k); ``face`` = 1; ``practical`` = k^(1/4); or a number.
    """
    if alpha == "rotatable":
        return n_factorial ** 0.25
    if alpha == "orthogonal":
        return math.sqrt(n_factorial * (2 * k + center_axial) / (2.0 * (n_factorial + center_factorial)))
    return alpha_value(k, alpha)


def axial_block(factors: list[Factor], alpha: float, center: int) -> pd.DataFrame:
    """The 2k axial points at +-``alpha`` coded units and ``center`` centre points (standard order)."""
    k = len(factors)
    d = np.vstack([np.eye(k)[j] * s * alpha for j in range(k) for s in (-1.0, 1.0)] + [np.zeros((center, k))])
    return design_frame(d, ["axial"] * (2 * k) + ["center"] * int(center), factors)


def randomized_order(n: int, randomize: bool, seed: int) -> np.ndarray:
    """Run order (1-based) for ``n`` runs: a seeded shuffle, or the standard order."""
    if not randomize:
        return np.arange(1, n + 1)
    perm = np.random.default_rng(seed).permutation(n)
    order = np.empty(n, dtype=int)
    order[perm] = np.arange(1, n + 1)
    return order


def region_radius(design_spec: dict, k: int) -> float | None:
    """The coded radius of a spherical design region (rotatable and spherical CCDs), else None (the cube)."""
    if design_spec.get("type") == "ccd" and design_spec.get("alpha") in ("rotatable", "spherical"):
        return alpha_value(k, design_spec["alpha"])
    return None
