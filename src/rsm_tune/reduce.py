"""Model reduction: backward elimination, forward selection and stepwise.

A term's p-value is its t test in the current model (the same as its partial
F test with 1 df); a categorical term's (several columns) is its partial F test, and it is
removed or added whole.  With ``hierarchy`` on, a term stays while any higher-order
term containing it stays (``x1`` while ``x1:x2`` or ``x1^2`` is in), and
forward selection offers a term only once every lower-order term it contains
is in.  Every step is recorded as ``{"action": "remove"|"add", "term", "p"}``.
"""
from __future__ import annotations

import numpy as np
from scipy import stats

from .terms import contains


def term_pvalues(X: np.ndarray, y: np.ndarray, cols: list[int]) -> np.ndarray:
    """Two-sided t-test p-values of the coefficients at ``cols`` of the OLS fit of y on X."""
    n, p = X.shape
    df = n - p
    XtX_inv = np.linalg.pinv(X.T @ X)
    beta = XtX_inv @ X.T @ y
    r = y - X @ beta
    if df <= 0:
        return np.full(len(cols), np.nan)
    mse = float(r @ r) / df
    se = np.sqrt(np.maximum(np.diag(XtX_inv)[cols] * mse, 0.0))
    with np.errstate(divide="ignore", invalid="ignore"):
        t = np.where(se > 0, beta[cols] / se, np.inf)
    return 2.0 * stats.t.sf(np.abs(t), df)


def _p_of(base: np.ndarray, columns: dict, current: list[str], y: np.ndarray) -> dict:
    model_terms = [t for t in current if t != "Intercept"]
    blocks = [np.asarray(columns[t], dtype=float).reshape(len(y), -1) for t in model_terms]
    X = np.column_stack([base] + blocks) if model_terms else base
    widths = [b.shape[1] for b in blocks]
    if all(w == 1 for w in widths):
        ps = term_pvalues(X, y, list(range(base.shape[1], X.shape[1])))
        return dict(zip(model_terms, ps))
    starts = base.shape[1] + np.cumsum([0] + widths[:-1])
    return {t: group_pvalue(X, y, list(range(s, s + w))) for t, s, w in zip(model_terms, starts, widths)}


def group_pvalue(X: np.ndarray, y: np.ndarray, cols: list[int]) -> float:
    """The partial F test's p-value of the coefficients at ``cols`` together (a categorical term's columns);
    for one column the same as its t test's."""
    n, p = X.shape
    if n - p <= 0:
        return float("nan")
    if len(cols) == 1:
        return float(term_pvalues(X, y, cols)[0])
    XtX_inv = np.linalg.pinv(X.T @ X)
    beta = XtX_inv @ X.T @ y
    r = y - X @ beta
    mse = float(r @ r) / (n - p)
    b = beta[cols]
    ss = float(b @ np.linalg.pinv(XtX_inv[np.ix_(cols, cols)]) @ b)
    if mse <= 0:
        return 0.0 if ss > 0 else 1.0
    return float(stats.f.sf(ss / len(cols) / mse, len(cols), n - p))


def _removable(term, current, names, hierarchy):
    return not hierarchy or not any(contains(term, other, names) for other in current if other != term)


def _backward_step(base, columns, current, y, names, hierarchy, alpha_out, protect=()):
    ps = _p_of(base, columns, current, y)
    cands = [t for t in ps if t not in protect and _removable(t, current, names, hierarchy) and np.isfinite(ps[t])]
    if not cands:
        return None
    worst = max(cands, key=lambda t: ps[t])
    if ps[worst] > alpha_out:
        return worst, float(ps[worst])
    return None


def _forward_step(base, columns, current, y, names, hierarchy, alpha_in, full):
    best, best_p = None, 1.0
    for t in full:
        if t in current or t == "Intercept":
            continue
        if hierarchy and not all(p in current for p in full if contains(p, t, names)):
            continue
        p = _p_of(base, columns, current + [t], y)[t]
        if np.isfinite(p) and (best is None or p < best_p):
            best, best_p = t, float(p)
    if best is not None and best_p < alpha_in:
        return best, best_p
    return None


def select_terms(base: np.ndarray, columns: dict, full: list[str], y: np.ndarray, names: list[str],
                 method: str = "none", alpha_in: float = 0.05, alpha_out: float = 0.05,
                 hierarchy: bool = True) -> tuple[list[str], list[dict]]:
    """Reduce the model ``full`` (term names, ``Intercept`` first).

    Parameters
    ----------
    base : array
        Columns always in the model (the intercept, and block columns if any).
    columns : dict
        Term name -> column of the model matrix.
    full : list of str
        The starting model's terms.
    method : {"none", "backward", "forward", "stepwise"}

    Returns
    -------
    terms : list of str
        The kept terms, in the order of ``full``.
    steps : list of dict
        The reduction steps.
    """
    steps: list[dict] = []
    if method == "none":
        return list(full), steps
    if method == "backward":
        current = list(full)
        while (step := _backward_step(base, columns, current, y, names, hierarchy, alpha_out)) is not None:
            current.remove(step[0])
            steps.append({"action": "remove", "term": step[0], "p": step[1]})
    elif method in ("forward", "stepwise"):
        current = ["Intercept"]
        for _ in range(4 * len(full) + 4):
            add = _forward_step(base, columns, current, y, names, hierarchy, alpha_in, full)
            if add is None:
                break
            current.append(add[0])
            steps.append({"action": "add", "term": add[0], "p": add[1]})
            if method == "stepwise":
                while (rm := _backward_step(base, columns, current, y, names, hierarchy, alpha_out,
                                            protect=(add[0],))) is not None:
                    current.remove(rm[0])
                    steps.append({"action": "remove", "term": rm[0], "p": rm[1]})
    else:
        raise ValueError(f"unknown reduction '{method}'")
    return [t for t in full if t in current], steps
