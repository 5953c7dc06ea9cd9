"""A design's evaluation before it runs, as Design-Expert's Evaluation node gives it.

Everything is in coded units and in units of sigma (the response's standard
deviation, unknown before the runs): only the design and the model enter, no
response.  With ``X`` the n x p model matrix of the runs and ``C = (X'X)^-1``:

- degrees of freedom: model ``p - 1``, residual ``n - p``, pure error
  ``sum(n_i - 1)`` over the groups of runs with identical settings, lack of fit
  the residual's less pure error;
- leverage: the diagonal of the hat matrix ``X C X'``, one a run in run order;
- standard error of a coefficient: ``sqrt(C_jj)`` (sigma = 1);
- VIF: the diagonal of the inverse of the correlation matrix of the model's
  columns without the intercept;
- power (Design-Expert's): for a signal-to-noise ratio ``r`` the term changes the
  response by ``r sigma`` across the coded cube, so its coefficient is
  ``b = r sigma / span``, span 2 for a column that runs from -1 to 1 (a main effect,
  an interaction, a cube) and 1 for one that runs from 0 to 1 (a square); the
  noncentrality is ``lambda = b^2 / (sigma^2 C_jj)`` and the power at ``alpha``
  ``P(F'(1, df_res, lambda) > F_crit(1 - alpha; 1, df_res))``;
- efficiencies (in percent; AlgDesign's ``eval.design`` definitions, Wheeler 2004,
  with ``M = X'X / n`` and ``d(x) = f(x)' M^-1 f(x)``, the prediction variance
  times n / sigma^2): D ``100 det(M)^(1/p)``; A ``100 p / trace(M^-1)``;
  G ``100 p / max d(x)`` and I ``100 p / mean d(x)`` over the prediction space
  (given, or by default: for G the region's vertices, edge and facet centres, points
  on a spherical region's surface and the uniform samples; for I the samples).
  G is at most 100; I may exceed it (its reference, ``p``, is the
  mean of ``d`` over the design's own runs);
- the fraction of design space curve: quantiles of the standard error of the
  predicted mean, ``sqrt(f(x)' C f(x))``, over points drawn uniformly from the
  (constrained) region with a seed.
"""
from __future__ import annotations

from dataclasses import dataclass, fields

import numpy as np
from scipy import stats

from .optimal import cross_levels
from .records import Record
from .region import Region
from .runtable import run_points
from .summary import table
from .terms import aliased_terms, column_names, model_matrix, model_terms, parse_term

RATIOS = (0.5, 1.0, 2.0)
FDS_POINTS = 2000
FDS_FRACTIONS = tuple(np.round(np.linspace(0.0, 1.0, 21), 2))
VIF_LIMIT = 10.0
POWER_LIMIT = 0.8


def _ratio_key(r: float) -> str:
    return f"{r:g}"


@dataclass(frozen=True)
class DesignEvaluation(Record):
    """A design's evaluation (see the module docstring); ``to_dict()`` is ``rsm-tune evaluate --format json``."""

    model: str
    runs: int
    terms: tuple
    df: dict  # model, residual, lack_of_fit, pure_error
    leverage: tuple  # one a run, in run order
    vif: dict  # term -> VIF (terms without the intercept)
    std_error: dict  # term -> standard error of its coefficient, in units of sigma
    power: dict  # term -> {"0.5": p, "1": p, "2": p}; None without residual df
    alpha: float
    d_efficiency: float | None
    a_efficiency: float | None
    g_efficiency: float | None
    i_efficiency: float | None
    fds: dict  # fractions, std_error, points, seed
    aliased: tuple
    warnings: tuple

    def summary(self) -> str:
        """Design-Expert's evaluation as text: df, the terms' table, efficiencies, the FDS curve, warnings."""
        df = self.df
        lines = [f"{self.model} model, {self.runs} runs",
                 f"degrees of freedom: model {df['model']}, residual {df['residual']}, lack of fit "
                 f"{df['lack_of_fit']}, pure error {df['pure_error']}"]
        rows = []
        for t in self.terms:
            pw = self.power.get(t) or {}
            rows.append([t, f"{self.std_error[t]:.4g}", "" if t not in self.vif else _fmt(self.vif[t]),
                         *(_pct(pw.get(_ratio_key(r))) for r in RATIOS)])
        lines.append(table(["Term", "SE (sigma)", "VIF", *(f"power at {r:g} SD" for r in RATIOS)], rows))
        eff = ", ".join(f"{n} {_fmt(v)} %" for n, v in (("D", self.d_efficiency), ("A", self.a_efficiency),
                                                        ("G", self.g_efficiency), ("I", self.i_efficiency)))
        lines.append(f"efficiencies: {eff}")
        h = self.leverage
        lines.append(f"leverage: min {min(h):.4f}, mean {np.mean(h):.4f}, max {max(h):.4f}")
        q = dict(zip(self.fds["fractions"], self.fds["std_error"]))
        lines.append("fraction of design space (std error of the mean, sigma): "
                     + ", ".join(f"{f:g}: {q[f]:.4g}" for f in (0.0, 0.25, 0.5, 0.75, 0.95, 1.0) if f in q))
        lines += [f"warning: {w}" for w in self.warnings]
        return "\n".join(lines)

    @classmethod
    def from_dict(cls, data: dict) -> "DesignEvaluation":
        """The evaluation of its :meth:`to_dict` (evaluation.json, whose ``campaign`` it leaves out)."""
        tuples = {"terms", "leverage", "aliased", "warnings"}
        return cls(**{f.name: tuple(data[f.name]) if f.name in tuples else data[f.name] for f in fields(cls)})


def _fmt(v) -> str:
    return "" if v is None or not np.isfinite(v) else f"{v:.4g}"


def _pct(v) -> str:
    return "" if v is None else f"{100 * v:.1f} %"


def _pure_error_df(coded: np.ndarray) -> int:
    _, counts = np.unique(np.round(coded, 9), axis=0, return_counts=True)
    return int(np.sum(counts - 1))


def _vif(X: np.ndarray, terms: list[str]) -> dict:
    """Diagonal of the inverse correlation matrix of the columns without the intercept (inf for a constant one)."""
    cols = [j for j, t in enumerate(terms) if t != "Intercept"]
    if not cols:
        return {}
    Z = X[:, cols]
    sd = Z.std(axis=0)
    out = {terms[j]: float("inf") for j, s in zip(cols, sd) if s == 0}
    live = [j for j, s in zip(cols, sd) if s > 0]
    if live:
        R = np.atleast_2d(np.corrcoef(X[:, live], rowvar=False))
        diag = np.diag(np.linalg.pinv(R))
        out.update({terms[j]: float(v) for j, v in zip(live, diag)})
    return {t: out[t] for t in terms if t in out}


def _span(term: str, names) -> float:
    """The range of a term's column over the coded cube: 1 when every power is even (x^2), else 2."""
    return 1.0 if all(e % 2 == 0 for e in parse_term(term, names)) else 2.0


def term_power(C: np.ndarray, terms: list[str], names, df_resid: int, alpha: float = 0.05,
               ratios=RATIOS) -> dict:
    """Design-Expert's power of each term (not the intercept) for each signal-to-noise ratio; see the module
    docstring.  None for every term without residual degrees of freedom."""
    out = {}
    crit = stats.f.ppf(1 - alpha, 1, df_resid) if df_resid > 0 else None
    for j, t in enumerate(terms):
        if t == "Intercept":
            continue
        if crit is None:
            out[t] = None
            continue
        b = np.array(ratios) / _span(t, names)
        lam = b ** 2 / C[j, j]
        out[t] = {_ratio_key(r): float(stats.ncf.sf(crit, 1, df_resid, nc)) for r, nc in zip(ratios, lam)}
    return out


def _efficiencies(X: np.ndarray, C: np.ndarray, worst: np.ndarray, mean: np.ndarray) -> dict:
    """D and A from the design; G the worst over the model rows ``worst``, I the mean over the rows ``mean``."""
    n, p = X.shape
    sign, logdet = np.linalg.slogdet(X.T @ X / n)
    d_max = n * np.einsum("ij,jk,ik->i", worst, C, worst).max()
    d_mean = n * np.einsum("ij,jk,ik->i", mean, C, mean).mean()
    return {"d_efficiency": 100.0 * float(np.exp(logdet / p)) if sign > 0 else 0.0,
            "a_efficiency": 100.0 * p / float(n * np.trace(C)),
            "g_efficiency": 100.0 * p / float(d_max), "i_efficiency": 100.0 * p / float(d_mean)}


def _warnings(aliased, vif, leverage, power, df_resid) -> list[str]:
    out = []
    if aliased:
        out.append(f"aliased terms: {', '.join(aliased)} (the model cannot be estimated; they are left out here)")
    high = [f"{t} {v:.3g}" for t, v in vif.items() if not np.isfinite(v) or v > VIF_LIMIT]
    if high:
        out.append(f"VIF above {VIF_LIMIT:g}: {', '.join(high)} (the terms are correlated)")
    ones = [str(i + 1) for i, h in enumerate(leverage) if h > 1 - 1e-9]
    if ones:
        out.append(f"leverage of 1 at run(s) {', '.join(ones)} (in run order): the model passes through them, "
                   "and a wrong result there cannot be seen")
    if df_resid <= 0:
        out.append("no residual degrees of freedom: no ANOVA and no power")
    weak = [f"{t} {100 * pw[_ratio_key(2.0)]:.1f} %" for t, pw in power.items()
            if pw and pw[_ratio_key(2.0)] < POWER_LIMIT]
    if weak:
        out.append(f"power below {100 * POWER_LIMIT:g} % for a signal-to-noise ratio of 2: {', '.join(weak)}")
    return out


def evaluate_design(coded, names: list[str], model: str = "quadratic", region: Region | None = None,
                    points: np.ndarray | None = None, alpha: float = 0.05, seed: int = 0,
                    levels: dict | None = None) -> DesignEvaluation:
    """Evaluate a design before it runs.

    Parameters
    ----------
    coded : array-like (n x k)
        The runs' coded settings, in run order.
    names : list of str
        The factors' names.
    model : {"linear", "2fi", "quadratic", "cubic"}
    region : Region, optional
        The design region, for the FDS curve and the default prediction space
        (default: the coded cube).
    points : ndarray (m x k), optional
        The prediction space for the G and I efficiencies (default: see the module docstring).
    alpha : float
        The significance level of the power.
    seed : int
        Seed of the region's uniform samples.
    levels : dict, optional
        Categorical factor -> its number of levels (its coded column the level index): the statistics are
        per model column (``planner[1]``), ``region`` is over the numeric factors, and its samples are
        taken at every level.

    Returns
    -------
    DesignEvaluation
    """
    coded = np.atleast_2d(np.asarray(coded, dtype=float))
    region = region or Region.box(coded.shape[1] - len(levels or {}))
    full = model_terms(names, model, levels)
    M, columns, _ = model_matrix(coded, full, names, levels)
    aliased = aliased_terms(M, columns)
    keep = [i for i, t in enumerate(columns) if t not in aliased]
    terms = [columns[i] for i in keep]
    X = M[:, keep]

    def at(Z, cross=True):  # the model's columns at points (numeric points: at every level)
        return model_matrix(cross_levels(Z, names, levels) if cross else Z, full, names, levels)[0][:, keep]

    n, p = X.shape
    C = np.linalg.pinv(X.T @ X)
    leverage = np.einsum("ij,jk,ik->i", X, C, X)
    df_resid, pe = n - p, _pure_error_df(coded)
    df = {"model": p - 1, "residual": df_resid, "pure_error": pe if df_resid > 0 else 0,
          "lack_of_fit": max(df_resid - pe, 0) if df_resid > 0 else 0}
    vif = _vif(X, terms)
    power = term_power(C, terms, column_names(names, levels), df_resid, alpha)
    samples = region.sample(FDS_POINTS, seed)
    S = at(samples)
    se = np.sqrt(np.maximum(np.einsum("ij,jk,ik->i", S, C, S), 0.0))
    fds = {"fractions": list(FDS_FRACTIONS), "std_error": [float(v) for v in np.quantile(se, FDS_FRACTIONS)],
           "points": FDS_POINTS, "seed": seed}
    if points is None:  # G: the worst of the region's corners, sphere and samples; I: the samples' mean
        worst = at(np.vstack([region.geometric_points(), region.sphere_points(FDS_POINTS, seed), samples]))
        mean = S
    else:
        worst = mean = at(points, cross=False)
    return DesignEvaluation(model, n, tuple(terms), df, tuple(float(h) for h in leverage), vif,
                            {t: float(np.sqrt(C[j, j])) for j, t in enumerate(terms)}, power, alpha,
                            **_efficiencies(X, C, worst, mean), fds=fds, aliased=tuple(aliased),
                            warnings=tuple(_warnings(aliased, vif, leverage, power, df_resid)))


def evaluate_campaign(spec) -> DesignEvaluation:
    """:func:`evaluate_design` of a campaign's runs (design points x replicates, in run order; scenarios are
    averaged, as the analysis does by default) for its analysis model, over its region (the cube, a rotatable
    or spherical CCD's sphere, or the box cut by the design's constraints); imports no target, runs nothing.
    An augmented design is evaluated without its block effect.  ``spec``: the campaign's
    :class:`rsm_tune.frozen.FrozenSpec`."""
    c = spec
    names = c.factor_names
    pts = run_points(c)
    coded = pts[[f"{n}_coded" for n in names]].to_numpy(dtype=float)
    radius = c.region_radius
    region = Region.box(len(c.numeric_factors), c.constraints, c.numeric_factors, radius)
    return evaluate_design(coded, names, c.design_model, region, seed=c.spec.design.seed, levels=c.levels)

