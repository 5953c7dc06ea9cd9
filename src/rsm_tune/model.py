"""Response-surface regression: ``fit(df, factors, response, ...) -> ModelFit``.

Models are polynomials in coded factors (see :mod:`rsm_tune.terms`) fitted by
ordinary least squares with statsmodels.  Definitions (Montgomery, *Design and
Analysis of Experiments*; Myers, Montgomery and Anderson-Cook, *Response
Surface Methodology*; Design-Expert's conventions):

* ANOVA rows: Block (if any; sequential SS of the block columns, not tested),
  Model (SS of the terms given the blocks), each term (partial, Type III:
  the rise in residual SS when that term alone is dropped), Residual, Lack of
  Fit, Pure Error, Cor Total.  F = MS / MS_residual; lack of fit
  F = MS_lof / MS_pe.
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
"""
from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property
from typing import Sequence

import numpy as np
import pandas as pd
import statsmodels.api as sm
from scipy import stats
from statsmodels.stats.outliers_influence import variance_inflation_factor

from .design import Factor
from .equations import actual_coefficients, canonical, equation
from .errors import InputError
from .reduce import select_terms
from .terms import aliased_terms, design_matrix, model_terms, parse_term
from .transforms import backward, box_cox, check_domain, decreasing, forward, label, parse_transform


@dataclass(frozen=True)
class Predictor:
    """A fitted model reduced to arrays, for fast predictions at many coded points.

    ``exponents`` (p x k) are the terms' powers, ``beta`` the coefficients of the
    model terms (block columns dropped: predictions average over blocks),
    ``xtx_inv`` the matching block of (X'X)^-1, ``t95`` the two-sided 95 %
    t quantile with the residual degrees of freedom.  Each row's mean is summed
    term by term in one fixed order, so a point gets the same value alone or
    in a batch (finite differences rely on it).
    """

    exponents: np.ndarray
    beta: np.ndarray
    xtx_inv: np.ndarray
    mse: float
    df_resid: int
    t95: float
    transform: str

    def matrix(self, X: np.ndarray) -> np.ndarray:
        """Model matrix (n x p) of coded points ``X`` (n x k)."""
        X = np.atleast_2d(np.asarray(X, dtype=float))
        return np.prod(X[:, None, :] ** self.exponents[None, :, :], axis=2)

    def linear(self, X: np.ndarray) -> np.ndarray:
        """Predictions on the model's (transformed) scale."""
        return (self.matrix(X) * self.beta).sum(axis=1)

    def mean(self, X: np.ndarray) -> np.ndarray:
        """Predictions in the response's own units."""
        z = self.linear(X)
        return z if self.transform == "none" else backward(self.transform)(z)


@dataclass(frozen=True)
class ModelFit:
    """A fitted response-surface model with its ANOVA, statistics, equations and diagnostics.

    ``coded_runs`` holds the coded factor settings of the runs fitted and
    ``observed`` their responses in the original units.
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
    lack_of_fit: dict | None
    lack_of_fit_note: str | None
    fit: dict
    flags: tuple
    equation_coded: str
    equation_actual: str
    coefficients_actual: dict
    stationary_point: dict | None
    box_cox: dict | None
    diagnostics: pd.DataFrame
    warnings: tuple = ()
    alpha: float = 0.05
    _X: np.ndarray = field(default=None, repr=False)
    _beta: np.ndarray = field(default=None, repr=False)
    _xtx_inv: np.ndarray = field(default=None, repr=False)
    _nblock: int = 0
    coded_runs: np.ndarray = field(default=None, repr=False)
    observed: np.ndarray = field(default=None, repr=False)

    @property
    def names(self) -> list[str]:
        return [f.name for f in self.factors]

    @property
    def mse(self) -> float:
        return self.fit["std_dev"] ** 2

    @cached_property
    def df_resid(self) -> int:
        return int(self.anova.loc[self.anova.source == "Residual", "df"].iloc[0])

    @cached_property
    def predictor(self) -> Predictor:
        """The model as arrays (see :class:`Predictor`), built once."""
        keep = np.r_[0, np.arange(1 + self._nblock, len(self._beta))]
        exps = np.array([parse_term(t, self.names) for t in self.terms], dtype=float).reshape(len(self.terms), -1)
        return Predictor(exps, np.asarray(self._beta, float)[keep], self._xtx_inv[np.ix_(keep, keep)], self.mse,
                         self.df_resid, float(stats.t.ppf(0.975, self.df_resid)), self.transform)

    def predict(self, x, coded: bool = False, level: float = 0.95, m: int = 1, original: bool = True) -> dict:
        """Prediction with confidence and prediction intervals at one or more settings.

        Parameters
        ----------
        x : mapping or (N, k) array
            Factor settings (actual units unless ``coded``).
        level : float
            Interval level.
        m : int
            Prediction interval for the mean of ``m`` future runs.
        original : bool
            Transform mean and intervals back to the response's units.

        Returns
        -------
        dict
            ``mean``, ``ci`` (N x 2) and ``pi`` (N x 2) arrays.
        """
        if isinstance(x, dict):
            x = [[x[n] for n in self.names]]
        X = np.atleast_2d(np.asarray(x, dtype=float))
        if not coded:
            X = np.column_stack([f.code(X[:, j]) for j, f in enumerate(self.factors)])
        pr = self.predictor
        M = pr.matrix(X)
        mean = (M * pr.beta).sum(axis=1)
        h = np.einsum("ij,jk,ik->i", M, pr.xtx_inv, M)
        t = pr.t95 if level == 0.95 else stats.t.ppf(0.5 + level / 2, self.df_resid)
        se_ci = np.sqrt(self.mse * h)
        se_pi = np.sqrt(self.mse * (1.0 / m + h))
        ci = np.column_stack([mean - t * se_ci, mean + t * se_ci])
        pi = np.column_stack([mean - t * se_pi, mean + t * se_pi])
        if original and self.transform != "none":
            b = backward(self.transform)
            mean, ci, pi = b(mean), b(ci), b(pi)
            if decreasing(self.transform):
                ci, pi = ci[:, ::-1], pi[:, ::-1]
        return {"mean": mean, "ci": ci, "pi": pi}

    def to_dict(self) -> dict:
        """The JSON shape of ``rsm-tune analyze --format json`` for this response."""
        def clean(v):
            if isinstance(v, (np.floating, float)):
                return None if not np.isfinite(v) else float(v)
            if isinstance(v, (np.integer,)):
                return int(v)
            return v

        def records(df):
            return [{k: clean(v) for k, v in r.items()} for r in df.to_dict("records")]

        return {
            "model": self.model, "transform": self.transform,
            "terms": records(self.coefficients),
            "removed_terms": list(self.removed_terms),
            "reduction_steps": [dict(s) for s in self.reduction_steps],
            "anova": records(self.anova),
            "lack_of_fit": self.lack_of_fit, "lack_of_fit_note": self.lack_of_fit_note,
            "fit": {k: clean(v) for k, v in self.fit.items()},
            "flags": list(self.flags),
            "equation_coded": self.equation_coded, "equation_actual": self.equation_actual,
            "coefficients_actual": self.coefficients_actual,
            "stationary_point": self.stationary_point,
            "box_cox": self.box_cox,
            "diagnostics": records(self.diagnostics),
            "warnings": list(self.warnings),
        }

    def summary(self) -> str:
        """Design-Expert-like tables as text."""
        from .summary import model_summary
        return model_summary(self)


def _as_factor(f) -> Factor:
    if isinstance(f, Factor):
        return f
    from .analysis import parse_factor_option
    return parse_factor_option(str(f))


def _numeric(df: pd.DataFrame, col: str, source: str) -> np.ndarray:
    if col not in df.columns:
        raise InputError(f"{source}: no column '{col}' (columns: {', '.join(map(str, df.columns))})")
    vals = pd.to_numeric(df[col], errors="coerce")
    bad = vals.isna() & df[col].notna() & (df[col].astype(str).str.strip() != "")
    if bad.any():
        i = int(np.flatnonzero(bad.to_numpy())[0])
        raise InputError(f"{source}: column '{col}' row {i + 1}: non-numeric value {df[col].iloc[i]!r}")
    out = vals.to_numpy(dtype=float)
    inf = np.isinf(out)
    if inf.any():
        i = int(np.flatnonzero(inf)[0])
        raise InputError(f"{source}: column '{col}' row {i + 1}: infinite value {out[i]:g}")
    return out


def _sse(X, y):
    beta, *_ = np.linalg.lstsq(X, y, rcond=None)
    r = y - X @ beta
    return float(r @ r)


def _blocks(values: np.ndarray) -> tuple[np.ndarray, list]:
    levels = list(pd.unique(values))
    B = np.zeros((len(values), max(len(levels) - 1, 0)))
    for j, lev in enumerate(levels[:-1]):
        B[values == lev, j] = 1.0
        B[values == levels[-1], j] = -1.0
    return B, levels


def _pure_error(keys: np.ndarray, y: np.ndarray) -> tuple[float, int]:
    groups = pd.Series(y).groupby(pd.Series([tuple(k) for k in keys]))
    ss = float(sum(((g - g.mean()) ** 2).sum() for _, g in groups))
    df = int(sum(len(g) - 1 for _, g in groups))
    return ss, df


def fit(df: pd.DataFrame, factors: Sequence[Factor], response: str, model: str = "quadratic",
        reduce: str = "none", alpha: float = 0.05, alpha_in: float | None = None,
        alpha_out: float | None = None, hierarchy: bool = True, transform: str = "none",
        block: str | None = None, run_labels: Sequence | None = None, region_radius: float | None = None,
        source: str = "data") -> ModelFit:
    """Fit a response-surface model to ``df``.

    Parameters
    ----------
    df : DataFrame
        One row per run, factor columns in actual units.
    factors : sequence of Factor or str
        The factors with their factorial levels (low, high): Factor objects, or
        strings ``"name"`` (a column already coded) and ``"name:low:high"``.
    response : str
        The response column.
    model : {"linear", "2fi", "quadratic", "cubic"}
    reduce : {"none", "backward", "forward", "stepwise"}
    alpha, alpha_in, alpha_out : float
        Significance levels (alpha_in/alpha_out default to alpha).
    hierarchy : bool
        Keep lower-order terms contained in kept terms.
    transform : str
        ``none``, ``log``, ``log10``, ``sqrt``, ``inverse`` or ``power:L``.
    block : str, optional
        A block column, entered as a fixed effect.
    run_labels : sequence, optional
        Run numbers for the diagnostics (default 1..n).
    region_radius : float, optional
        Coded radius of a spherical design region (default: the cube).
    source : str
        Where the data came from, for error messages.

    Returns
    -------
    ModelFit
    """
    factors = tuple(_as_factor(f) for f in factors)
    names = [f.name for f in factors]
    if response in names:
        raise InputError(f"{source}: '{response}' is both a factor and the response")
    for option, a in (("alpha", alpha), ("alpha_in", alpha_in), ("alpha_out", alpha_out)):
        if a is not None and not 0 < a < 1:
            raise InputError(f"{source}: {option} must lie strictly between 0 and 1, got {a}")
    parse_transform(transform)
    yall = _numeric(df, response, source)
    cols = {f.name: _numeric(df, f.name, source) for f in factors}
    keep = ~np.isnan(yall)
    warnings = []
    if (~keep).sum():
        warnings.append(f"{response}: {int((~keep).sum())} run(s) with an empty response left out")
    for n, v in cols.items():
        if np.isnan(v[keep]).any():
            raise InputError(f"{source}: column '{n}' has empty values in runs with a response")
    y_raw = yall[keep]
    X_coded = np.column_stack([f.code(cols[f.name][keep]) for f in factors])
    labels = np.asarray(run_labels)[keep] if run_labels is not None else np.arange(1, keep.sum() + 1)
    if block is not None:
        if block not in df.columns:
            raise InputError(f"{source}: no block column '{block}'")
        B, _ = _blocks(df[block].to_numpy()[keep])
    else:
        B = np.zeros((len(y_raw), 0))
    n = len(y_raw)
    full = model_terms(names, model)
    p_full = len(full) + B.shape[1]
    if n < p_full + 1:
        raise InputError(f"{source}: {response}: {n} runs are too few for the {model} model, which needs at "
                         f"least {p_full + 1} ({p_full} parameters and 1 for error)")
    check_domain(transform, y_raw, f"{source}: {response}")
    if np.ptp(y_raw) == 0:
        raise InputError(f"{source}: {response}: the response is constant ({y_raw[0]:g}); nothing to model")
    y = forward(transform)(y_raw)
    M = design_matrix(X_coded, full, names)
    aliased = aliased_terms(np.column_stack([M[:, :1], B, M[:, 1:]]), ["Intercept"] + [f"Block{j + 2}" for j in
                                                                                      range(B.shape[1])] + full[1:])
    if aliased:
        raise InputError(f"{source}: {response}: the design is singular for the {model} model; aliased terms: "
                         f"{', '.join(aliased)}")
    base = np.column_stack([np.ones(n), B])
    columns = {t: M[:, i] for i, t in enumerate(full)}
    terms, steps = select_terms(base, columns, full, y, names, reduce, alpha_in or alpha, alpha_out or alpha,
                                hierarchy)
    X = np.column_stack([base] + [columns[t] for t in terms[1:]])
    res = sm.OLS(y, X).fit()
    p = X.shape[1]
    dfr = n - p
    sse = float(res.ssr)
    mse = sse / dfr
    sst = float(((y - y.mean()) ** 2).sum())
    sse_base = _sse(base, y)
    ss_block = sst - sse_base
    ss_model = sse_base - sse
    df_model = len(terms) - 1
    rows = []
    if B.shape[1]:
        rows.append(("Block", ss_block, B.shape[1], ss_block / B.shape[1], None, None))
    f_model = (ss_model / df_model) / mse if df_model else None
    rows.append(("Model", ss_model, df_model, ss_model / df_model if df_model else None, f_model,
                 float(stats.f.sf(f_model, df_model, dfr)) if df_model else None))
    for i, t in enumerate(terms[1:]):
        j = base.shape[1] + i
        ss_t = _sse(np.delete(X, j, axis=1), y) - sse
        f_t = ss_t / mse
        rows.append((t, ss_t, 1, ss_t, f_t, float(stats.f.sf(f_t, 1, dfr))))
    rows.append(("Residual", sse, dfr, mse, None, None))
    keys = np.column_stack([X_coded.round(9), (df[block].to_numpy()[keep].astype(str)[:, None]
                                               if block else np.zeros((n, 0)))])
    ss_pe, df_pe = _pure_error(keys, y)
    df_lof = dfr - df_pe
    ss_lof = sse - ss_pe
    lof, note = None, None
    if df_pe == 0:
        note = "lack of fit is not estimable: no design point is replicated, so there is no pure error"
    elif df_lof <= 0:
        note = "lack of fit is not estimable: the residual has no degrees of freedom beyond pure error"
    elif ss_pe <= 1e-12 * max(sst, 1e-300):
        note = ("lack of fit is not estimable: pure error is zero (the replicated runs repeat exactly, "
                "as a deterministic simulator does)")
    if note is None:
        f_lof = (ss_lof / df_lof) / (ss_pe / df_pe)
        p_lof = float(stats.f.sf(f_lof, df_lof, df_pe))
        lof = {"f": float(f_lof), "p": p_lof, "df": int(df_lof), "pure_error_df": int(df_pe),
               "ss": float(ss_lof), "pure_error_ss": float(ss_pe)}
        rows.append(("Lack of Fit", ss_lof, df_lof, ss_lof / df_lof, f_lof, p_lof))
        rows.append(("Pure Error", ss_pe, df_pe, ss_pe / df_pe, None, None))
    elif df_pe > 0:
        rows.append(("Lack of Fit", ss_lof, df_lof, ss_lof / df_lof if df_lof > 0 else None, None, None))
        rows.append(("Pure Error", ss_pe, df_pe, ss_pe / df_pe, None, None))
    rows.append(("Cor Total", sst, n - 1, None, None, None))
    anova = pd.DataFrame(rows, columns=["source", "ss", "df", "ms", "f", "p"])

    infl = res.get_influence()
    h = infl.hat_matrix_diag
    e = res.resid
    with np.errstate(divide="ignore", invalid="ignore"):
        r_int = e / np.sqrt(mse * (1 - h))
        r_ext = r_int * np.sqrt((dfr - 1) / (dfr - r_int ** 2))
        cooks = r_int ** 2 * h / (p * (1 - h))
        dffits = r_ext * np.sqrt(h / (1 - h))
        press = float(np.sum((e / (1 - h)) ** 2)) if np.all(h < 1 - 1e-10) else np.inf
    ss_fit = ss_model + sse
    fitted = res.fittedvalues
    stats_ = {
        "std_dev": float(np.sqrt(mse)), "mean": float(y.mean()),
        "cv_percent": float(100 * np.sqrt(mse) / abs(y.mean())) if y.mean() != 0 else None,
        "r2": ss_model / ss_fit, "adj_r2": 1 - mse / (ss_fit / (df_model + dfr)),
        "pred_r2": 1 - press / ss_fit if np.isfinite(press) else None, "press": press if np.isfinite(press) else None,
        "adeq_precision": float(np.ptp(fitted) / np.sqrt(p * mse / n)) if mse > 0 else None,
    }
    flags = []
    if stats_["pred_r2"] is None:
        flags.append("pred_r2 undefined: a run has leverage 1")
    else:
        if abs(stats_["adj_r2"] - stats_["pred_r2"]) > 0.2:
            flags.append(f"adj_r2 ({stats_['adj_r2']:.4f}) and pred_r2 ({stats_['pred_r2']:.4f}) differ by more "
                         "than 0.2")
        if stats_["pred_r2"] < 0:
            flags.append("pred_r2 is negative: the overall mean predicts better than this model")
    if stats_["adeq_precision"] is not None and stats_["adeq_precision"] < 4:
        flags.append(f"adeq_precision {stats_['adeq_precision']:.3f} < 4: too little signal to navigate the design")
    diag = pd.DataFrame({"run": labels, "actual": y, "predicted": fitted, "residual": e, "leverage": h,
                         "int_studentized": r_int, "ext_studentized": r_ext, "cooks_d": cooks, "dffits": dffits})
    n_out = int(np.sum(np.abs(r_ext) > 3))
    n_lev = int(np.sum(h > 2 * p / n))
    if n_out:
        flags.append(f"{n_out} run(s) with |externally studentized residual| > 3")
    if n_lev:
        flags.append(f"{n_lev} run(s) with leverage > 2p/n = {2 * p / n:.3f}")
    diag["outlier"] = np.abs(r_ext) > 3
    diag["high_leverage"] = h > 2 * p / n

    ci = res.conf_int(0.05)
    coef_rows = []
    for i, t in enumerate(terms):
        j = 0 if i == 0 else base.shape[1] + i - 1
        vif = None
        if i > 0 and X.shape[1] > 2:
            vif = float(variance_inflation_factor(X, j))
        elif i > 0:
            vif = 1.0
        coef_rows.append({"term": t, "coef": float(res.params[j]), "std_err": float(res.bse[j]),
                          "t": float(res.tvalues[j]), "p": float(res.pvalues[j]),
                          "ci_low": float(ci[j, 0]), "ci_high": float(ci[j, 1]), "vif": vif})
    coef_df = pd.DataFrame(coef_rows)
    coded = dict(zip(coef_df.term, coef_df.coef))
    actual = actual_coefficients(coded, factors)
    lhs = label(transform, response)
    beta = np.asarray(res.params)
    return ModelFit(
        response=response, model=model, transform=transform, factors=factors, terms=tuple(terms),
        removed_terms=tuple(t for t in full if t not in terms), reduction_steps=tuple(steps),
        coefficients=coef_df, anova=anova, lack_of_fit=lof, lack_of_fit_note=note, fit=stats_, flags=tuple(flags),
        equation_coded=equation(coded, lhs), equation_actual=equation(actual, lhs), coefficients_actual=actual,
        stationary_point=None if model == "cubic" else canonical(coded, factors, region_radius, backward(transform)),
        box_cox=box_cox(y_raw, X), diagnostics=diag, warnings=tuple(warnings), alpha=alpha,
        _X=X, _beta=beta, _xtx_inv=np.linalg.inv(X.T @ X), _nblock=B.shape[1], coded_runs=X_coded,
        observed=y_raw)
