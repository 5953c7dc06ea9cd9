"""The statistics tables of a fitted model: the ANOVA (with the curvature test and the lack of fit), the fit
statistics, the per-run diagnostics, the coefficients with their VIF, the flags and the fit summary.

Every statistic is defined in :mod:`rsm_tune.model`'s docstring; :func:`rsm_tune.model.fit` makes the
tables of the model it fitted to the runs (:class:`rsm_tune.modeldata.FitData`).
"""
from __future__ import annotations

import numpy as np
import pandas as pd
from scipy import stats
from statsmodels.stats.outliers_influence import variance_inflation_factor

from .factors import is_two_level
from .fitsummary import FitSummary, GroupRow, fit_summary, grouped_anova
from .modeldata import FitData
from .modelfit import Curvature, FitStatistics, LackOfFit
from .terms import MAX_MODEL_ENTRIES, MODELS, model_terms, term_columns

#: residual SS at or below this share of the total SS is a perfect fit (rounding error only: a relative
#: residual of 1e-10 in standard-deviation terms)
PERFECT_FIT = 1e-20


PERFECT_FIT_NOTE = ("perfect fit: the model reproduces every run to rounding error (the response is an exact "
                    "polynomial of the factors); F, p and adequate precision are not meaningful and are not given")


def _sse(X, y):
    beta, *_ = np.linalg.lstsq(X, y, rcond=None)
    r = y - X @ beta
    return float(r @ r)


def _pure_error(keys: np.ndarray, y: np.ndarray) -> tuple[float, int]:
    """The pure-error sum of squares and degrees of freedom of ``y`` over the runs of equal ``keys`` rows: each
    group's squares about its mean, added up group by group in the keys' sorted order.

    The groups are found in one sort (``np.unique`` of the rows; a pandas groupby of each row's tuple took 8 ms
    for 10,000 runs), and only those of two runs or more are summed (a lone run adds exactly 0), each as a
    pandas Series sums it (numpy's sum), so that the figures are those of a groupby to the last digit.
    """
    if len(y) == 0:
        return 0.0, 0
    _, inverse, counts = np.unique(np.asarray(keys), axis=0, return_inverse=True, return_counts=True)
    inverse = inverse.reshape(-1)
    ss = 0
    for g in np.flatnonzero(counts > 1):
        v = y[inverse == g]
        ss += ((v - v.sum() / len(v)) ** 2).sum()
    return float(ss), int(len(y) - len(counts))



def curvature_column(data: FitData, model: str) -> np.ndarray | None:
    """The centred centre-point indicator, where the curvature test applies (see :mod:`rsm_tune.model`'s docstring)."""
    centre = np.all(np.abs(data.numeric) < 1e-9, axis=1)
    if model not in ("linear", "2fi") or data.B.shape[1] or not centre.any() or not is_two_level(data.numeric) \
            or not data.numeric.shape[1]:  # categorical factors only: no run is a centre point
        return None
    c = centre.astype(float)
    return (c - c.mean())[:, None]


def _curvature(data: FitData, pure_error: tuple[float, int], residual: tuple[float, int], alpha: float,
               conventions: str, res) -> Curvature:
    """The curvature test of a curvature-adjusted model: against pure error (``textbook``) or the residual
    (``design-expert``), with the centre-point coefficient and its standard error (the last base column's)."""
    centre = np.all(np.abs(data.numeric) < 1e-9, axis=1)
    yf, yc = data.y[~centre], data.y[centre]
    nf, nc = len(yf), len(yc)
    ss = nf * nc * (yf.mean() - yc.mean()) ** 2 / (nf + nc)
    f = p = None
    sst = float(((data.y - data.y.mean()) ** 2).sum())
    (ss_pe, df_pe), (sse, dfr) = pure_error, residual
    de = conventions == "design-expert"
    ss_d, df_d = (sse, dfr) if de else (ss_pe, df_pe)
    if df_d == 0:
        note = "curvature is not testable: no design point is replicated, so there is no pure error"
    elif ss_d <= 1e-12 * max(sst, 1e-300):
        note = ("curvature is not testable: the residual is zero" if de else
                "curvature is not testable: pure error is zero (the replicated runs repeat exactly)")
    else:
        note = None
        f = float(ss / (ss_d / df_d))
        p = float(stats.f.sf(f, 1, df_d))
    j = data.base.shape[1] - 1
    return Curvature(float(ss), 1, f, p, nf, nc, float(yf.mean()), float(yc.mean()), int(df_pe),
                     None if p is None else bool(p < alpha), note, float(res.params[j]), float(res.bse[j]),
                     "residual" if de else "pure error", int(df_d))


def _anova_rows(data: FitData, X: np.ndarray, terms: list, sse: float, res, perfect: bool) -> list:
    """Block, Model, each term (partial SS) and Residual rows: (source, ss, df, ms, f, p).

    A term's partial SS is ``b_j^2 / [(X'X)^-1]_jj`` (the rise in residual SS when it
    alone is dropped, computed without subtracting two residual sums), so that its
    F is the coefficient's t squared and its p the coefficient's p, also for
    nearly degenerate data.  For a perfect fit no F or p is given.
    """
    n, p = X.shape
    dfr = n - p
    mse = sse / dfr
    sst = float(((data.y - data.y.mean()) ** 2).sum())
    sse_base = _sse(data.base, data.y)
    ss_block, ss_model = max(sst - _sse(data.base[:, :1 + data.B.shape[1]], data.y), 0.0), sse_base - sse
    df_model = p - data.base.shape[1]  # model columns (a categorical term has several)
    nb = data.base.shape[1] - 1
    rows = []
    if data.B.shape[1]:
        rows.append(("Block", ss_block, nb, ss_block / nb, None, None))
    f_model = (ss_model / df_model) / mse if df_model and not perfect else None
    rows.append(("Model", ss_model, df_model, ss_model / df_model if df_model else None, f_model,
                 float(stats.f.sf(f_model, df_model, dfr)) if f_model is not None else None))
    j = 1 + nb
    for t in terms[1:]:
        w = len(term_columns(t, data.names, data.levels))
        if w == 1 and mse > 0:
            tval = float(res.tvalues[j])
            ss_t, df_t, f_t, p_t = tval ** 2 * mse, 1, tval ** 2, float(res.pvalues[j])
        else:  # a categorical term (or a constant response's): the rise in residual SS when its w columns are dropped
            ss_t, df_t = _group_ss(res, X, range(j, j + w)), w
            f_t = ss_t / w / mse if mse > 0 else np.inf
            p_t = float(stats.f.sf(f_t, w, dfr))
        rows.append((t, ss_t, df_t, ss_t / df_t, None if perfect else f_t, None if perfect else p_t))
        j += w
    rows.append(("Residual", sse, dfr, mse, None, None))
    return rows


def _group_ss(res, X: np.ndarray, cols) -> float:
    """The partial SS of the columns ``cols`` together: b' [(X'X)^-1 restricted to them]^-1 b."""
    cols = list(cols)
    b = np.asarray(res.params)[cols]
    V = np.linalg.inv(X.T @ X)[np.ix_(cols, cols)]
    return float(b @ np.linalg.solve(V, b))


def _lack_of_fit(data: FitData, sse: float, dfr: int) -> tuple[LackOfFit | None, str | None, list]:
    """The lack-of-fit test (or the note why it is not estimable) and its ANOVA rows."""
    ss_pe, df_pe = _pure_error(np.column_stack([data.X_coded.round(9), data.block_keys]), data.y)
    df_lof, ss_lof = dfr - df_pe, sse - ss_pe
    sst = float(((data.y - data.y.mean()) ** 2).sum())
    note = None
    if df_pe == 0:
        note = "lack of fit is not estimable: no design point is replicated, so there is no pure error"
    elif df_lof <= 0:
        note = "lack of fit is not estimable: the residual has no degrees of freedom beyond pure error"
    elif ss_pe <= 1e-12 * max(sst, 1e-300):
        note = ("lack of fit is not estimable: pure error is zero (the replicated runs repeat exactly, "
                "as a deterministic simulator does)")
    if df_pe == 0:
        return None, note, []
    pe_row = ("Pure Error", ss_pe, df_pe, ss_pe / df_pe, None, None)
    if note is not None:
        return None, note, [("Lack of Fit", ss_lof, df_lof, ss_lof / df_lof if df_lof > 0 else None, None, None),
                            pe_row]
    f_lof = (ss_lof / df_lof) / (ss_pe / df_pe)
    p_lof = float(stats.f.sf(f_lof, df_lof, df_pe))
    lof = LackOfFit(float(f_lof), p_lof, int(df_lof), int(df_pe), float(ss_lof), float(ss_pe))
    return lof, None, [("Lack of Fit", ss_lof, df_lof, ss_lof / df_lof, f_lof, p_lof), pe_row]


def fit_statistics(data: FitData, res, anova: pd.DataFrame, p: int, press: float, perfect: bool,
                    ss_curvature: float = 0.0) -> FitStatistics:
    """The fit statistics; predicted R2 divides PRESS by SS_model + SS_res, plus ``ss_curvature`` (Design-Expert's
    whole total of a curvature-adjusted model; 0 for the textbook convention)."""
    y, n = data.y, data.n
    ss_model = float(anova.loc[anova.source == "Model", "ss"].iloc[0])
    df_model = int(anova.loc[anova.source == "Model", "df"].iloc[0])
    sse, dfr = float(res.ssr), n - p
    mse = sse / dfr
    ss_fit = ss_model + sse
    defined = ss_fit > 0  # a constant response has nothing to explain
    return FitStatistics(
        std_dev=float(np.sqrt(mse)), mean=float(y.mean()),
        cv_percent=float(100 * np.sqrt(mse) / abs(y.mean())) if y.mean() != 0 else None,
        r2=ss_model / ss_fit if defined else None, adj_r2=1 - mse / (ss_fit / (df_model + dfr)) if defined else None,
        pred_r2=1 - press / (ss_fit + ss_curvature) if np.isfinite(press) and defined else None,
        press=press if np.isfinite(press) else None,
        adeq_precision=float(np.ptp(res.fittedvalues) / np.sqrt(p * mse / n)) if mse > 0 and not perfect else None,
        perfect_fit=perfect)


def diagnostics(data: FitData, res, p: int) -> tuple[pd.DataFrame, float]:
    """Per-run diagnostics of :mod:`rsm_tune.model`'s docstring, and PRESS."""
    n, dfr = data.n, data.n - p
    mse = float(res.ssr) / dfr
    h = res.get_influence().hat_matrix_diag
    e = res.resid
    with np.errstate(divide="ignore", invalid="ignore"):
        r_int = e / np.sqrt(mse * (1 - h))
        r_ext = r_int * np.sqrt((dfr - 1) / (dfr - r_int ** 2))
        cooks = r_int ** 2 * h / (p * (1 - h))
        dffits = r_ext * np.sqrt(h / (1 - h))
        press = float(np.sum((e / (1 - h)) ** 2)) if np.all(h < 1 - 1e-10) else np.inf
    diag = pd.DataFrame({"run": data.labels, "actual": data.y, "predicted": res.fittedvalues, "residual": e,
                         "leverage": h, "int_studentized": r_int, "ext_studentized": r_ext, "cooks_d": cooks,
                         "dffits": dffits})
    diag["outlier"] = np.abs(r_ext) > 3
    diag["high_leverage"] = h > 2 * p / n
    return diag, press


def fit_flags(s: FitStatistics, diag: pd.DataFrame, p: int, curvature: Curvature | None = None) -> list[str]:
    """Warnings about the fit: curvature, prediction R2, adequate precision, outliers and high-leverage runs."""
    flags = []
    if s.perfect_fit:
        flags.append(PERFECT_FIT_NOTE)
    if curvature is not None and curvature.significant:
        flags.append(f"curvature is significant (p = {curvature.p:.4g}): the first-order model cannot locate an "
                     "optimum; augment the design into a CCD (rsm-tune augment) and fit the second-order model")
    if s.pred_r2 is None:
        flags.append("pred_r2 undefined: a run has leverage 1")
    else:
        if abs(s.adj_r2 - s.pred_r2) > 0.2:
            flags.append(f"adj_r2 ({s.adj_r2:.4f}) and pred_r2 ({s.pred_r2:.4f}) differ by more than 0.2")
        if s.pred_r2 < 0:
            flags.append("pred_r2 is negative: the overall mean predicts better than this model")
    if s.adeq_precision is not None and s.adeq_precision < 4:
        flags.append(f"adeq_precision {s.adeq_precision:.3f} < 4: too little signal to navigate the design")
    def runs(mask) -> str:
        labels = [str(v) for v in diag.loc[mask, "run"]]
        return f"{len(labels)} run(s) ({', '.join(labels[:10])}{', ...' if len(labels) > 10 else ''})"

    if diag["outlier"].any() and not s.perfect_fit:
        flags.append(f"{runs(diag['outlier'])} with |externally studentized residual| > 3")
    if diag["high_leverage"].any():
        flags.append(f"{runs(diag['high_leverage'])} with leverage > 2p/n = {2 * p / len(diag):.3f}")
    return flags


def coefficient_table(res, X: np.ndarray, terms: list, nbase: int, perfect: bool = False) -> pd.DataFrame:
    """Estimate, standard error, t, p, 95 % interval and VIF of each model term (block columns left out);
    no t or p for a perfect fit."""
    ci = res.conf_int(0.05)
    rows = []
    for i, t in enumerate(terms):
        j = 0 if i == 0 else nbase + i - 1
        vif = None
        if i > 0 and X.shape[1] > 2:
            vif = float(variance_inflation_factor(X, j))
        elif i > 0:
            vif = 1.0
        rows.append({"term": t, "coef": float(res.params[j]), "std_err": float(res.bse[j]),
                     "t": None if perfect else float(res.tvalues[j]), "p": None if perfect else float(res.pvalues[j]),
                     "ci_low": float(ci[j, 0]), "ci_high": float(ci[j, 1]), "vif": vif})
    return pd.DataFrame(rows)


def runs_fit_summary(data: FitData, alpha: float) -> FitSummary:
    """The fit summary of the data (intercept and blocks in every order; orders too large to build left out)."""
    pe = _pure_error(np.column_stack([data.X_coded.round(9), data.block_keys]), data.y)
    orders = [m for m in MODELS if data.n * len(model_terms(data.names, m)) <= MAX_MODEL_ENTRIES]
    return fit_summary(data.X_coded, data.y, data.names, data.base, pe, alpha, orders, data.levels)


def model_tables(data: FitData, X: np.ndarray, terms: list, columns: dict, res, alpha: float, conventions: str):
    """The ANOVA, the curvature test, the lack of fit and its note, the grouped ANOVA rows of a fitted model, and
    whether it fits perfectly."""
    n, p = X.shape
    sse = float(res.ssr)
    perfect = sse <= PERFECT_FIT * float(((data.y - data.y.mean()) ** 2).sum())
    lof, note, lof_rows = _lack_of_fit(data, sse, n - p)
    rows = _anova_rows(data, X, terms, sse, res, perfect)
    curv = None
    if data.C is not None:
        pe = (lof_rows[-1][1], lof_rows[-1][2]) if lof_rows else (0.0, 0)
        curv = _curvature(data, pe, (sse, n - p), alpha, conventions, res)
        rows.insert(len(rows) - 1, ("Curvature", curv.ss, 1, curv.ss, curv.f, curv.p))
    groups = grouped_anova(data.base, {t: columns[t] for t in terms[1:]}, data.names, data.y, (sse, n - p),
                           data.B.shape[1])
    groups += [GroupRow(*r) for r in rows if r[0] in ("Curvature", "Residual")] + [GroupRow(*r) for r in lof_rows]
    rows += lof_rows
    rows.append(("Cor Total", float(((data.y - data.y.mean()) ** 2).sum()), n - 1, None, None, None))
    anova = pd.DataFrame(rows, columns=["source", "ss", "df", "ms", "f", "p"])
    return anova, curv, lof, note, groups, perfect
