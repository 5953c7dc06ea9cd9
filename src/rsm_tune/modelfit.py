"""The result of :func:`rsm_tune.model.fit`: ``ModelFit`` and its parts, each a small frozen type.

Definitions of every statistic are in :mod:`rsm_tune.model`'s docstring.
``Predictor`` is a fitted model's :class:`rsm_tune.modelspec.ModelSpec` (what predicts) with what its
intervals need;
``Prediction`` holds means and intervals at N settings; the canonical analysis (``StationaryPoint``)
is :mod:`rsm_tune.stationary`'s.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import pandas as pd
from scipy import stats

from .fitsummary import FitSummary
from .modelspec import ModelSpec
from .records import Record, plain, plain_records
from .stationary import StationaryPoint
from .summary import model_summary
from .transforms import BoxCox, decreasing


@dataclass(frozen=True)
class Predictor:
    """A fitted model's :class:`rsm_tune.modelspec.ModelSpec` with what its intervals need.

    ``spec`` predicts (the model terms' coefficients; block columns dropped:
    predictions average over blocks), ``xtx_inv`` is the matching block of
    (X'X)^-1, ``t95`` the two-sided 95 % t quantile with the residual degrees of
    freedom.
    """

    spec: ModelSpec
    xtx_inv: np.ndarray
    mse: float
    df_resid: int
    t95: float

    @property
    def exponents(self) -> np.ndarray:
        """The terms' powers (p x k)."""
        return self.spec.exponents

    @property
    def beta(self) -> np.ndarray:
        """The model terms' coefficients (coded units, the model's scale)."""
        return self.spec.coef

    @property
    def transform(self) -> str:
        return self.spec.transform

    def matrix(self, X: np.ndarray) -> np.ndarray:
        """Model matrix (n x p) of coded points ``X`` (n x k)."""
        return self.spec.matrix(X)

    def linear(self, X: np.ndarray) -> np.ndarray:
        """Predictions on the model's (transformed) scale."""
        return self.spec.linear(X)

    def mean(self, X: np.ndarray) -> np.ndarray:
        """Predictions in the response's own units."""
        return self.spec.mean(X)


@dataclass(frozen=True)
class FitStatistics(Record):
    """The fit statistics of the module docstring (``None`` where undefined)."""

    std_dev: float
    mean: float
    cv_percent: float | None
    r2: float | None
    adj_r2: float | None
    pred_r2: float | None
    press: float | None
    adeq_precision: float | None
    perfect_fit: bool = False


@dataclass(frozen=True)
class LackOfFit(Record):
    """The lack-of-fit test: F = MS_lof / MS_pe with its p-value, degrees of freedom and sums of squares."""

    f: float
    p: float
    df: int
    pure_error_df: int
    ss: float
    pure_error_ss: float


@dataclass(frozen=True)
class Curvature(Record):
    """Design-Expert's curvature test of a two-level design with centre points.

    ``ss`` = n_F n_C (mean_F - mean_C)^2 / (n_F + n_C) with 1 df (means of the
    factorial and the centre runs, on the model's scale); F = ss / MS_pure_error
    (the textbook convention) or ss / MS_residual (``denominator`` "residual",
    Design-Expert's), on ``df_denominator`` df, with its p-value (None, with
    ``note``, when there is no pure error or it is zero, under the textbook
    convention).  ``coef`` and ``std_err`` are the centre-point term's: the
    coefficient of the centred centre-point indicator, mean_C - mean_F, and its
    standard error sqrt(MS_res (1/n_F + 1/n_C)).  A significant curvature means
    that a first-order model cannot locate an optimum: the design should be
    augmented into a CCD.
    """

    ss: float
    df: int
    f: float | None
    p: float | None
    n_factorial: int
    n_center: int
    mean_factorial: float
    mean_center: float
    pure_error_df: int
    significant: bool | None
    note: str | None = None
    coef: float | None = None
    std_err: float | None = None
    denominator: str = "pure error"
    df_denominator: int | None = None



@dataclass(frozen=True)
class Prediction(Record):
    """Predictions at N settings: ``mean`` (N,), ``ci`` and ``pi`` (N x 2) confidence and prediction intervals;
    at one named setting (a mapping), ``mean`` a float and ``ci`` and ``pi`` pairs."""

    mean: np.ndarray
    ci: np.ndarray
    pi: np.ndarray

    def to_dict(self) -> dict:
        return {"mean": np.asarray(self.mean).tolist(), "ci": np.asarray(self.ci).tolist(),
                "pi": np.asarray(self.pi).tolist()}

    def __getitem__(self, key: str) -> np.ndarray:
        return getattr(self, key)


@dataclass(frozen=True)
class ModelFit:
    """A fitted response-surface model with its ANOVA, statistics, equations and diagnostics.

    ``coded_runs`` holds the coded factor settings of the runs fitted and
    ``observed`` their responses in the original units; ``predictor`` holds the
    model's :class:`rsm_tune.modelspec.ModelSpec` (``spec``) and its intervals' parts.
    """

    response: str
    model: str
    transform: str
    factors: tuple
    terms: tuple
    removed_terms: tuple
    reduction_steps: tuple
    coefficients: pd.DataFrame
    anova: pd.DataFrame
    lack_of_fit: LackOfFit | None
    lack_of_fit_note: str | None
    stats: FitStatistics
    flags: tuple
    equation_coded: str
    equation_actual: str
    coefficients_actual: dict
    stationary_point: StationaryPoint | None
    box_cox: BoxCox | None
    diagnostics: pd.DataFrame
    predictor: Predictor = field(repr=False)
    coded_runs: np.ndarray = field(repr=False)
    observed: np.ndarray = field(repr=False)
    warnings: tuple = ()
    alpha: float = 0.05
    curvature: Curvature | None = None
    fit_summary: FitSummary | None = None
    grouped_anova: tuple = ()
    model_requested: str | None = None
    conventions: str = "textbook"

    @property
    def names(self) -> list[str]:
        """The factor names, in order."""
        return [f.name for f in self.factors]

    @property
    def fit(self) -> FitStatistics:
        """The fit statistics (``stats``), under the name of its JSON key."""
        return self.stats

    @property
    def spec(self) -> ModelSpec:
        """What the model predicts with (terms, coefficients, coding, transform)."""
        return self.predictor.spec

    @property
    def mse(self) -> float:
        """The residual mean square, MS_res = std_dev^2."""
        return self.stats.std_dev ** 2

    @property
    def df_resid(self) -> int:
        """The residual degrees of freedom."""
        return self.predictor.df_resid

    def predict(self, x, coded: bool = False, level: float = 0.95, m: int = 1, original: bool = True) -> Prediction:
        """Prediction with confidence and prediction intervals at one or more settings.

        Parameters
        ----------
        x : mapping or (N, k) array
            Factor settings (actual units unless ``coded``); a mapping is one point
            and gives scalars.
        level : float
            Interval level.
        m : int
            Prediction interval for the mean of ``m`` future runs.
        original : bool
            Transform mean and intervals back to the response's units.

        Returns
        -------
        Prediction
            ``mean`` (N,), ``ci`` (N x 2) and ``pi`` (N x 2) arrays; for a mapping, a
            float and two pairs.
        """
        one = isinstance(x, dict)
        if one:
            x = [[x[n] for n in self.names]]
        if coded:
            X = np.atleast_2d(np.asarray(x, dtype=float))
        else:  # a categorical factor's values are its levels (text)
            A = np.atleast_2d(np.asarray(x, dtype=object))
            X = np.column_stack([np.asarray(f.code(A[:, j]), dtype=float) for j, f in enumerate(self.factors)])
        pr = self.predictor
        M = pr.spec.matrix(X)
        mean = (M * pr.spec.coef).sum(axis=1)  # spec.linear, with M kept for the intervals
        h = np.einsum("ij,jk,ik->i", M, pr.xtx_inv, M)
        t = pr.t95 if level == 0.95 else stats.t.ppf(0.5 + level / 2, self.df_resid)
        se_ci = np.sqrt(self.mse * h)
        se_pi = np.sqrt(self.mse * (1.0 / m + h))
        ci = np.column_stack([mean - t * se_ci, mean + t * se_ci])
        pi = np.column_stack([mean - t * se_pi, mean + t * se_pi])
        if original and (self.transform != "none" or pr.spec.bounds):
            b = pr.spec.back  # the transform's inverse, then a clip to the response's bounds where it has them
            mean, ci, pi = b(mean), b(ci), b(pi)
            if decreasing(self.transform):
                ci, pi = ci[:, ::-1], pi[:, ::-1]
        return Prediction(float(mean[0]), ci[0], pi[0]) if one else Prediction(mean, ci, pi)

    def to_dict(self) -> dict:
        """The JSON shape of ``rsm-tune analyze --format json`` for this response (``curvature`` only where
        the design has two levels and centre points)."""
        return {
            "model": self.model, "transform": self.transform,
            **({"clipped_to": list(self.predictor.spec.bounds)} if self.predictor.spec.bounds else {}),
            "terms": plain_records(self.coefficients),
            "removed_terms": list(self.removed_terms),
            "reduction_steps": [dict(s) for s in self.reduction_steps],
            "anova": plain_records(self.anova),
            "lack_of_fit": plain(self.lack_of_fit), "lack_of_fit_note": self.lack_of_fit_note,
            **({"curvature": self.curvature.to_dict()} if self.curvature is not None else {}),
            "grouped_anova": [g.to_dict() for g in self.grouped_anova],
            **({"fit_summary": self.fit_summary.to_dict()} if self.fit_summary is not None else {}),
            **({"model_requested": self.model_requested} if self.model_requested not in (None, self.model) else {}),
            "conventions": self.conventions,
            "fit": self.stats.to_dict(),
            "flags": list(self.flags),
            "equation_coded": self.equation_coded, "equation_actual": self.equation_actual,
            "coefficients_actual": self.coefficients_actual,
            "stationary_point": plain(self.stationary_point),
            "box_cox": None if self.box_cox is None else self.box_cox.to_dict(),
            "diagnostics": plain_records(self.diagnostics),
            "warnings": list(self.warnings),
        }

    def summary(self) -> str:
        """Design-Expert-like tables as text."""
        return model_summary(self)
