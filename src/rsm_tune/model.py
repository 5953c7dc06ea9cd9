"""Response-surface regression: ``fit(df, factors, response, ...) -> ModelFit``.

Models are polynomials in coded factors (see :mod:`rsm_tune.terms`) fitted by
ordinary least squares with statsmodels.  Definitions (Montgomery, *Design and
Analysis of Experiments*; Myers, Montgomery and Anderson-Cook, *Response
Surface Methodology*; Design-Expert's conventions):

* ANOVA rows: Block (if any; sequential SS of the block columns, not tested),
  Model (SS of the terms given the blocks), each term (partial, Type III:
  the rise in residual SS when that term alone is dropped), Residual, Lack of
  Fit, Pure Error, Cor Total.  F = MS / MS_residual; lack of fit
  F = MS_lof / MS_pe.  A 1-df term's partial SS is b^2 / [(X'X)^-1]_jj, so that
  its F is its coefficient's t^2 and both tables give the same p.
* A perfect fit (SS_res <= 1e-20 SS Cor Total: the model reproduces every run to
  rounding error) is said (``fit.perfect_fit``, and a flag); F, p, t and adequate
  precision are then left out, as they would only measure rounding.
* Pure error: the spread within groups of runs with identical factor settings
  (and block).  Lack of fit is not estimable, and is null with a note, when no
  point is replicated, when the residual has no df beyond pure error, or when
  pure error is zero.
* std_dev = sqrt(MS_res); cv_percent = 100 std_dev / mean;
  r2 = SS_model / (SS_model + SS_res); adj_r2 = 1 - MS_res / ((SS_model + SS_res) / (df_model + df_res));
  press = sum (e_i / (1 - h_ii))^2; pred_r2 = 1 - press / (SS_model + SS_res);
  adeq_precision = (max yhat - min yhat) / sqrt(p MS_res / n) over the runs, p the
  number of model parameters.  Without blocks SS_model + SS_res is SS Cor Total.
* Diagnostics: leverage h_ii; internally studentized r_i = e_i / sqrt(MS_res (1 - h_ii));
  externally studentized t_i = r_i sqrt((n - p - 1) / (n - p - r_i^2));
  Cook's D = r_i^2 h_ii / (p (1 - h_ii)); DFFITS = t_i sqrt(h_ii / (1 - h_ii)).
* VIF_j = 1 / (1 - R_j^2), R_j^2 from regressing term j's column on the others.
* Blocks use sum-to-zero columns, so predictions are averaged over blocks.
* Curvature (Design-Expert; Montgomery 6.8): a linear or 2FI model of a two-level
  design with centre points (no blocks) is adjusted for curvature.  A centred
  centre-point indicator joins the intercept, so the Residual, and the Lack of
  Fit within it, exclude SS_curvature = n_F n_C (mean_F - mean_C)^2 / (n_F + n_C)
  (1 df; the indicator is orthogonal to every factorial column, so the
  coefficients and predictions do not change).  Its row is ``Curvature``, tested
  against pure error as the sequential-RSM texts do: F = SS_curvature / MS_pe.
"""
from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Sequence

import numpy as np
import pandas as pd
from scipy import stats
from statsmodels.regression.linear_model import OLS  # not statsmodels.api: its graphics and time series cost 0.15 s

from .analysisoptions import AnalysisOptions
from .equations import actual_coefficients, equation
from .errors import InputError
from .factors import Factor
from .modeldata import FitData, as_factors, constant_level, fit_data
from .modelfit import FitStatistics, ModelFit, Predictor
from .modelspec import ModelSpec
from .modeltables import (
    coefficient_table,
    curvature_column,
    diagnostics,
    fit_flags,
    fit_statistics,
    model_tables,
    runs_fit_summary,
)
from .noise import combined_terms
from .reduce import select_terms
from .stationary import StationaryPoint
from .terms import aliased_terms, model_matrix, model_terms, reduced_cubic, term_columns
from .transforms import backward, box_cox, label, logit_bounds


def constant_note(response: str, value: float) -> str:
    """The flag of a constant response's fit."""
    return (f"{response} is constant ({value:.6g} in every run): every effect is zero; R2, adjusted and predicted "
            "R2, F, p and adequate precision are undefined (there is no variation to explain), and the model predicts "
            f"{value:.6g} everywhere")


def _full_model(data: FitData, response: str, model: str, source: str, terms=None) -> tuple[list, dict, list]:
    """The full model's terms (``terms``, else the ``model`` of every factor), each one's columns (n x its
    df) and the cubic terms left out (a reduced cubic), after checking there are runs enough and nothing
    else is aliased."""
    full = list(terms) if terms is not None else model_terms(data.names, model, data.levels)
    M, cols, owner = model_matrix(data.X_coded, full, data.names, data.levels)
    p_full = len(cols) + data.base.shape[1] - 1
    if data.n < p_full + 1:
        raise InputError(f"{source}: {response}: {data.n} runs are too few for the {model} model, which needs at "
                         f"least {p_full + 1} ({p_full} parameters and 1 for error)")
    labels = ["Intercept"] + [f"Block{j + 2}" for j in range(data.B.shape[1])] + cols[1:]
    aliased = aliased_terms(np.column_stack([M[:, :1], data.B, M[:, 1:]]), labels)
    dropped = reduced_cubic(full, aliased, dict(zip(cols, owner))) if model == "cubic" else []
    if dropped:  # Design-Expert's reduced cubic: the aliased cubic terms left out, the rest fitted
        keep = [i for i, t in enumerate(owner) if t not in dropped]
        full, M, cols, owner = [t for t in full if t not in dropped], M[:, keep], [cols[i] for i in keep], \
            [owner[i] for i in keep]
        aliased = []
    if aliased:
        raise InputError(f"{source}: {response}: the design is singular for the {model} model; aliased terms: "
                         f"{', '.join(aliased)}")
    owner = np.asarray(owner)
    return full, {t: M[:, owner == t] for t in full}, dropped


def _predictor(data: FitData, X: np.ndarray, beta: np.ndarray, columns: list, transform: str, mse: float,
               dfr: int, factors, bounds: tuple = ()) -> Predictor:
    """The model's spec and its intervals' parts: ``columns`` are the model columns' names
    (:func:`rsm_tune.terms.model_matrix`); predictions are clipped to ``bounds`` where given."""
    keep = np.r_[0, np.arange(data.base.shape[1], len(beta))]
    xtx_inv = np.linalg.inv(X.T @ X)
    spec = ModelSpec.of(data.names, columns, np.asarray(beta, float)[keep], transform, factors, bounds)
    return Predictor(spec, xtx_inv[np.ix_(keep, keep)], mse, dfr, float(stats.t.ppf(0.975, dfr)))


def _column_factors(factors) -> list:
    """The factors of the model's columns: each numeric factor, and for a categorical one its effect columns
    (coded as they are, so that the actual-units equation leaves them as they are)."""
    return [g for f in factors for g in ([f] if not f.categorical else
                                         [Factor(f"{f.name}[{j}]", -1.0, 1.0) for j in range(1, len(f.levels))])]


def fit(df: pd.DataFrame, factors: Sequence[Factor], response: str, options: AnalysisOptions | None = None, *,
        block: str | None = None, run_labels: Sequence | None = None, region_radius: float | None = None,
        source: str = "data", transform: str | None = None, bounds: Sequence | None = None,
        noise: Sequence[Factor] = (), **changes) -> ModelFit:
    """Fit a response-surface model to ``df``.

    Parameters
    ----------
    df : DataFrame
        One row per run, factor columns in actual units.
    factors : sequence of Factor, mapping or str
        The factors with their factorial levels (low, high): Factor objects,
        campaign-style mappings ``{"name": ..., "low": ..., "high": ...}``, or
        strings ``"name"`` (a column already coded) and ``"name:low:high"``.
    response : str
        The response column.
    options : AnalysisOptions, optional
        How the model is fitted: its order (``suggested``: the fit summary's suggestion,
        :mod:`rsm_tune.fitsummary`), reduction, significance levels, hierarchy, conventions (a
        curvature-adjusted model's curvature test against pure error and predicted R2 over the total less
        the curvature SS, ``textbook``, or against the residual and over the whole total,
        ``design-expert``) and the response's transform.  Default: ``AnalysisOptions()``.
    block : str, optional
        A block column, entered as a fixed effect.
    run_labels : sequence, optional
        Run numbers for the diagnostics (default 1..n).
    region_radius : float, optional
        Coded radius of a spherical design region (default: the cube).
    source : str
        Where the data came from, for error messages.
    transform : str, optional
        This response's transform (``none``, ``log``, ``log10``, ``sqrt``, ``inverse`` or ``power:L``), for
        ``options.transforms`` naming it.
    bounds : (float, float), optional
        The range the response cannot leave (a success rate's [0, 1]): a value outside it is refused, and
        without a ``logit`` transform (which keeps predictions inside by itself) every prediction and interval
        end is clipped to it, with a flag saying so.
    noise : sequence of Factor
        Noise variables (a flight's features, coded over the training flights' range; columns of ``df``):
        the combined-array model (:mod:`rsm_tune.noise`), the factors' model plus each noise variable's
        main effect and every numeric factor x noise interaction.  The fit's factors are then the
        factors and the noise variables; the fit summary orders the factors' model alone.
    **changes
        Fields of :class:`AnalysisOptions` changed for this fit, a notebook's shorthand
        (``fit(df, factors, "y", reduce="backward")``).

    Returns
    -------
    ModelFit
    """
    try:
        options = (options or AnalysisOptions()).updated(
            **changes, **({"transforms": {response: transform}} if transform is not None else {}))
    except InputError as exc:
        raise InputError(f"{source}: {exc}") from None
    return _fit(df, factors, response, options, block, run_labels, region_radius, source, _bounds(bounds, source),
                noise)


def _bounds(bounds, source: str) -> tuple:
    """``bounds`` checked: two finite numbers, the first below the second (empty for none)."""
    if bounds is None or len(bounds) == 0:
        return ()
    try:
        lo, hi = (float(b) for b in bounds)
    except (TypeError, ValueError):
        raise InputError(f"{source}: bounds: expected two numbers [LO, HI], got {bounds!r}") from None
    if not (np.isfinite(lo) and np.isfinite(hi) and lo < hi):
        raise InputError(f"{source}: bounds: expected finite LO < HI, got [{lo:g}, {hi:g}]")
    return lo, hi


def _back(transform: str, bounds: tuple):
    """The transform's inverse, clipped to ``bounds`` where they are given and the transform is not a logit."""
    back = backward(transform)
    if not bounds or logit_bounds(transform) is not None:
        return back
    return lambda z: np.clip(back(z), *bounds)


def _clip_note(response: str, bounds: tuple, transform: str) -> tuple:
    """The flag of a bounded response fitted without a logit transform (its predictions are clipped)."""
    if not bounds or logit_bounds(transform) is not None:
        return ()
    return (f"predictions and intervals of {response} are clipped to its bounds [{bounds[0]:g}, {bounds[1]:g}] "
            "(the model itself is not bounded; transform: logit would keep it inside them)",)


def _fit(df, factors, response: str, options: AnalysisOptions, block, run_labels, region_radius,
         source: str, bounds: tuple = (), noise=()) -> ModelFit:
    """:func:`fit` with its options made."""
    transform, alpha, conventions = options.transform(response), options.alpha, options.conventions
    controls = as_factors(factors)
    noise = as_factors(noise) if len(noise) else ()
    factors = controls + noise
    if response in [f.name for f in factors]:
        raise InputError(f"{source}: '{response}' is both a factor and the response")
    data = fit_data(df, factors, response, transform, block, run_labels, source)
    outside = (data.y_raw < bounds[0]) | (data.y_raw > bounds[1]) if bounds else np.zeros(data.n, bool)
    if outside.any():
        i = int(np.flatnonzero(outside)[0])
        raise InputError(f"{source}: {response}: run {data.labels[i]}: value {data.y_raw[i]:g} lies outside its "
                         f"bounds [{bounds[0]:g}, {bounds[1]:g}]")
    if data.n < 2:  # before the fit summary, whose sums over no runs are NaN with numpy's warnings
        raise InputError(f"{source}: {response}: {data.n} run(s) with a value (the others failed or gave none), "
                         "too few to fit any model")
    level = constant_level(data.y)
    if level is not None:  # fitted to y - level (exact zeros, so every sum of squares and effect is exactly 0)
        data, options = replace(data, y=np.zeros(data.n)), options.updated(reduce="none")
        transform = "none"  # as _data made it
    k = len(controls)
    summary = runs_fit_summary(replace(data, names=data.names[:k], X_coded=data.X_coded[:, :k]) if noise else data,
                           alpha)
    requested = options.model
    model = summary.suggested if requested == "suggested" else requested
    data = replace(data, C=None if noise else curvature_column(data, model))
    full, columns, dropped = _full_model(data, response, model, source,
                                         combined_terms(controls, model, data.levels, [f.name for f in noise])
                                         if noise else None)
    if dropped:
        data = replace(data, warnings=data.warnings + (
            f"{response}: a reduced cubic: {', '.join(dropped)} left out, aliased with lower-order terms",))
    terms, steps = select_terms(data.base, columns, full, data.y, data.names, options.reduce, options.enter,
                                options.leave, options.hierarchy)
    X = np.column_stack([data.base] + [columns[t] for t in terms[1:]])
    res = OLS(data.y, X).fit()
    anova, curv, lof, note, groups, perfect = model_tables(data, X, terms, columns, res, alpha, conventions)
    n, p = X.shape
    diag, press = diagnostics(data, res, p)
    fit_stats = fit_statistics(data, res, anova, p, press, perfect,
                                curv.ss if curv is not None and conventions == "design-expert" else 0.0)
    kept = [c for t in terms for c in term_columns(t, data.names, data.levels)]
    coef_df = coefficient_table(res, X, kept, data.base.shape[1], perfect)
    if level is not None:
        data, res, coef_df, diag, fit_stats = _level_back(level, data, res, coef_df, diag, fit_stats)
    coded = dict(zip(coef_df.term, coef_df.coef))
    actual = actual_coefficients(coded, _column_factors(factors))
    lhs = label(transform, response)
    sp = None if model == "cubic" or data.levels or noise or level is not None else \
        StationaryPoint.of_model(coded, factors, region_radius, _back(transform, bounds))
    return ModelFit(
        response=response, model=model, transform=transform, factors=factors, terms=tuple(terms),
        removed_terms=tuple(t for t in full if t not in terms), reduction_steps=tuple(steps),
        coefficients=coef_df, anova=anova, lack_of_fit=lof, lack_of_fit_note=note, stats=fit_stats,
        flags=tuple([constant_note(lhs, level)] if level is not None else fit_flags(fit_stats, diag, p, curv))
        + _clip_note(response, bounds, transform),
        equation_coded=equation(coded, lhs),
        equation_actual=equation(actual, lhs), coefficients_actual=actual,
        stationary_point=sp, box_cox=None if level is not None else box_cox(data.y_raw, X), diagnostics=diag,
        predictor=_predictor(data, X, np.asarray(res.params), kept, transform, float(res.ssr) / (n - p), n - p,
                             factors, () if logit_bounds(transform) is not None else bounds),
        coded_runs=data.X_coded, observed=data.y_raw,
        warnings=data.warnings + ((sp.warning,) if sp is not None and sp.warning else ())
        + _constant_warnings(response, level, options.transform(response)), alpha=alpha,
        curvature=curv, fit_summary=summary, grouped_anova=tuple(groups), model_requested=requested,
        conventions=conventions)


def _constant_warnings(response: str, level: float | None, transform: str) -> tuple:
    """What a constant response's fit warns of: the optimiser sets its goal aside; its transform is not applied."""
    if level is None:
        return ()
    untransformed = "" if transform == "none" else f"; it is fitted untransformed (not {transform})"
    return (f"{response} is constant ({level:.6g} in every run): a goal on it without limits of its own is set aside "
            f"by the optimiser{untransformed}",)


def _level_back(level: float, data: FitData, res, coef_df: pd.DataFrame, diag: pd.DataFrame, s: FitStatistics):
    """A constant response's fit (made to y - level) put back on its level: the intercept, its interval, the
    fitted values and the statistics that depend on it (R2 and its kin undefined)."""
    coef_df = coef_df.copy()
    for col in ("coef", "ci_low", "ci_high"):
        coef_df.loc[0, col] += level
    params = np.asarray(res.params, float).copy()
    params[0] += level
    diag = diag.assign(actual=diag.actual + level, predicted=diag.predicted + level)
    s = replace(s, mean=level, cv_percent=0.0 if level != 0 else None, r2=None, adj_r2=None, pred_r2=None,
                adeq_precision=None, perfect_fit=False)
    return replace(data, y=np.full(data.n, level)), _Params(params), coef_df, diag, s


@dataclass(frozen=True)
class _Params:
    """What the rest of :func:`_fit` reads of a statsmodels result (a constant response's, put back on its level)."""

    params: np.ndarray
    ssr: float = 0.0
