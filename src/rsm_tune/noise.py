"""Flights as noise variables: the combined-array model's parts (issue 36).

Robust parameter design's combined array (Myers, Montgomery and Anderson-Cook, *Response Surface
Methodology*, ch. 10; Montgomery, *Design and Analysis of Experiments*, ch. 12): each run is one row,
its flight described by its features ``z`` (named numbers, :func:`rsm_tune.targets.scenario_features`),
and the model is the control factors' model plus the features' main effects plus every numeric control
x feature interaction::

    y = b0 + f(x)'b + z'g + x'D z + e

The features are coded over the training flights' range (their lowest value -1, their highest +1), and
the model is reduced with the usual options (hierarchy keeps ``x`` and ``z`` beside ``x:z``).  A
categorical control factor enters the control model only (no interaction with a feature).

* :func:`conditional` is the model at fixed features, a polynomial in the controls: with ``z`` fixed, the
  full model row is ``A(z) g(x)`` for the conditional columns ``g(x)``, so the conditional coefficients
  are ``A' b`` and their ``(X'X)^-1`` block is ``A' V A`` (exact: same predictions, same intervals).  The
  *mean model* is the model at the features' mean over the training flights; it is what ``over: mean``
  optimises and what analysis.json's terms are.
* :func:`poe_fit` is Design-Expert's propagation of error, ``POE(x) = sqrt(sum_j (dy/dz_j)^2 s_j^2 +
  s^2)``, ``s_j`` the SD of feature ``j`` over the training flights (actual units, ``ddof=1``), ``s`` the
  residual SD, the derivative taken at the mean features.  Its square is a polynomial in the controls,
  which the optimiser searches as a model with the ``power:2`` transform (its back-transform is the
  square root); it has no interval of its own (its CI and PI are the point).
"""
from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np
import pandas as pd
from scipy import stats

from .equations import actual_coefficients, equation
from .errors import InputError
from .factors import Factor
from .modelfit import ModelFit, Predictor
from .modelspec import ModelSpec
from .stationary import StationaryPoint
from .terms import column_names, model_terms, parse_term, term_name
from .transforms import backward, label


@dataclass(frozen=True)
class NoiseFeatures:
    """The training flights' features as noise factors: each coded over the flights' range.

    ``factors`` (one :class:`Factor` a feature that varies), ``mean`` and ``sd`` (over the training
    flights, ``ddof=1``), ``values`` (flight name -> its features) and ``dropped`` (features equal on
    every flight: nothing to model).
    """

    factors: tuple
    mean: dict
    sd: dict
    values: dict
    dropped: tuple = ()

    @property
    def names(self) -> list[str]:
        return [f.name for f in self.factors]

    def coded(self, z: dict) -> np.ndarray:
        """The coded values of features ``z`` (name -> actual value), in :attr:`names` order."""
        return np.array([float(f.code(float(z[f.name]))) for f in self.factors])

    def to_dict(self) -> dict:
        return {"features": self.names, "mean": dict(self.mean), "sd": dict(self.sd),
                "range": {f.name: [float(f.low), float(f.high)] for f in self.factors},
                **({"dropped": list(self.dropped)} if self.dropped else {})}


def noise_features(features: dict, source: str = "features") -> NoiseFeatures:
    """The :class:`NoiseFeatures` of the training flights' ``features`` (flight name -> {feature: value}).

    Raises
    ------
    InputError
        Without features, with fewer than two flights, or when no feature varies between them.
    """
    flights = {k: v for k, v in features.items() if v}
    if len(flights) < 2:
        raise InputError(f"{source}: the features model needs two flights or more with features "
                         f"(a target's features hook, or a scenario's features); found {len(flights)}")
    names = list(next(iter(flights.values())))
    factors, dropped, mean, sd = [], [], {}, {}
    for n in names:
        v = np.array([float(f[n]) for f in flights.values()])
        if np.ptp(v) <= 1e-12 * max(1.0, float(np.abs(v).max())):
            dropped.append(n)
            continue
        factors.append(Factor(n, float(v.min()), float(v.max())))
        mean[n], sd[n] = float(v.mean()), float(v.std(ddof=1))
    if not factors:
        raise InputError(f"{source}: no feature varies between the training flights ({', '.join(names)}): "
                         "nothing to model")
    return NoiseFeatures(tuple(factors), mean, sd, dict(flights), tuple(dropped))


def combined_terms(controls, model: str, levels, noise_names) -> list[str]:
    """The combined-array model's terms: the controls' ``model``, each feature's main effect, each numeric
    control x feature interaction (intercept first, then by degree)."""
    base = model_terms([f.name for f in controls], model, levels)
    numeric = [f.name for f in controls if not f.categorical]
    return base[:1] + [t for t in base[1:] if ":" not in t and "^" not in t] + list(noise_names) + [
        t for t in base[1:] if ":" in t or "^" in t] + [f"{x}:{z}" for x in numeric for z in noise_names]


def _split(spec: ModelSpec, k: int):
    """The exponents of the spec's terms over the control columns (the first ``k``) and over the features."""
    return spec.exponents[:, :k], spec.exponents[:, k:]


def _conditional_matrix(spec: ModelSpec, k: int, zc: np.ndarray, derivative: int | None = None):
    """``(A, control exponents)``: full coefficients -> conditional ones at coded features ``zc`` (or, with
    ``derivative`` j, of the derivative by feature j there)."""
    ec, en = _split(spec, k)
    rows = [tuple(e) for e in ec]
    cond = list(dict.fromkeys(rows))
    A = np.zeros((len(rows), len(cond)))
    for i, (r, e) in enumerate(zip(rows, en)):
        if derivative is None:
            A[i, cond.index(r)] = float(np.prod(zc ** e))
        elif e[derivative] > 0:
            d = e.copy()
            d[derivative] -= 1
            A[i, cond.index(r)] = float(e[derivative] * np.prod(zc ** d))
    return A, np.array(cond, dtype=float).reshape(len(cond), k)


def conditional(fit: ModelFit, controls, zc: np.ndarray, region_radius: float | None = None) -> ModelFit:
    """The combined-array ``fit`` at coded features ``zc``: a ModelFit over the ``controls`` alone (its
    predictions and intervals those of ``fit`` there; the ANOVA, statistics and diagnostics stay the
    combined model's)."""
    controls = tuple(controls)
    k_names = len(controls)
    pr = fit.predictor
    levels = dict(pr.spec.levels)
    cols = column_names([f.name for f in controls], levels)
    A, ec = _conditional_matrix(pr.spec, len(cols), np.asarray(zc, float))
    beta = A.T @ pr.spec.coef
    V = A.T @ pr.xtx_inv @ A
    terms = [term_name(e.astype(int), cols) for e in ec]
    spec = ModelSpec.of([f.name for f in controls], terms, beta, pr.spec.transform, controls)
    predictor = Predictor(spec, V, pr.mse, pr.df_resid, pr.t95)
    coefs = _coefficient_table(terms, beta, V, pr.mse, pr.df_resid)
    coded = dict(zip(terms, beta.tolist()))
    actual = actual_coefficients(coded, _column_factors(controls))
    lhs = label(fit.transform, fit.response)
    sp = None if fit.model == "cubic" or levels else StationaryPoint.of_model(coded, controls, region_radius,
                                                                              backward(fit.transform))
    model_terms_kept = list(dict.fromkeys(term_name(parse_term(t, fit.names)[:k_names], [f.name for f in controls])
                                          for t in fit.terms))
    return replace(fit, factors=controls, terms=tuple(model_terms_kept), coefficients=coefs, predictor=predictor,
                   equation_coded=equation(coded, lhs), equation_actual=equation(actual, lhs),
                   coefficients_actual=actual, stationary_point=sp, coded_runs=fit.coded_runs[:, :k_names])


def _column_factors(factors) -> list:
    return [g for f in factors for g in ([f] if not f.categorical else
                                         [Factor(f"{f.name}[{j}]", -1.0, 1.0) for j in range(1, len(f.levels))])]


def _coefficient_table(terms, beta, V, mse, dfr) -> pd.DataFrame:
    se = np.sqrt(np.maximum(np.diag(V), 0.0) * mse)
    with np.errstate(divide="ignore", invalid="ignore"):
        t = np.where(se > 0, beta / se, np.nan)
    p = 2 * stats.t.sf(np.abs(t), dfr)
    half = stats.t.ppf(0.975, dfr) * se
    return pd.DataFrame({"term": list(terms), "coef": beta, "std_err": se,
                         "t": [None if not np.isfinite(v) else float(v) for v in t],
                         "p": [None if not np.isfinite(v) else float(v) for v in p],
                         "ci_low": beta - half, "ci_high": beta + half, "vif": [None] * len(terms)})


def feature_slopes(fit: ModelFit, controls, noise: NoiseFeatures, zc: np.ndarray | None = None):
    """Per feature, the conditional coefficients of the derivative ``dy/dz_j`` in actual units of ``z_j``
    (a polynomial in the coded controls), at coded features ``zc`` (default: their mean): a list of
    ``(exponents over the control columns, coefficients)``."""
    zc = noise.coded(noise.mean) if zc is None else zc
    spec = fit.predictor.spec
    k = spec.exponents.shape[1] - len(noise.factors)
    out = []
    for j, f in enumerate(noise.factors):
        A, ec = _conditional_matrix(spec, k, zc, derivative=j)
        out.append((ec, A.T @ spec.coef / float(f.half_range)))
    return out


def poe_fit(fit: ModelFit, mean_fit: ModelFit, noise: NoiseFeatures, name: str) -> ModelFit:
    """Design-Expert's propagation of error of ``fit`` (a combined-array fit of an untransformed response)
    as a ModelFit over the controls (see the module docstring): ``name`` its response, its spec POE^2's
    polynomial with the ``power:2`` transform, ``observed`` its values at the runs fitted."""
    controls = mean_fit.factors
    cols = column_names([f.name for f in controls], dict(mean_fit.spec.levels))
    poly: dict = {tuple([0] * len(cols)): fit.stats.std_dev ** 2}
    for (ec, c), f in zip(feature_slopes(fit, controls, noise), noise.factors):
        s2 = noise.sd[f.name] ** 2
        for a, ca in zip(ec, c):
            for b, cb in zip(ec, c):
                if ca and cb:
                    e = tuple((a + b).astype(int))
                    poly[e] = poly.get(e, 0.0) + s2 * ca * cb
    order = sorted(poly, key=lambda e: (sum(e), [-x for x in e]))
    terms = [term_name(e, cols) for e in order]
    coef = np.array([poly[e] for e in order])
    spec = ModelSpec.of([f.name for f in controls], terms, coef, "power:2", controls)
    p = len(terms)
    predictor = Predictor(spec, np.zeros((p, p)), 0.0, mean_fit.df_resid, mean_fit.predictor.t95)
    observed = spec.mean(mean_fit.coded_runs)
    table = pd.DataFrame({"term": terms, "coef": coef, "std_err": None, "t": None, "p": None, "ci_low": None,
                          "ci_high": None, "vif": None})
    coded = dict(zip(terms, coef.tolist()))
    lhs = f"{name}^2"
    note = (f"{name}: the propagation of error of {fit.response} over the flights' features "
            f"({', '.join(noise.names)}): POE^2 = sum_j (d{fit.response}/dz_j)^2 s_j^2 + s^2; its ANOVA and "
            f"diagnostics are {fit.response}'s combined model's")
    return replace(mean_fit, response=name, transform="power:2", terms=tuple(terms), removed_terms=(),
                   reduction_steps=(), coefficients=table, predictor=predictor, equation_coded=equation(coded, lhs),
                   equation_actual=equation(actual_coefficients(coded, _column_factors(controls)), lhs),
                   coefficients_actual=actual_coefficients(coded, _column_factors(controls)),
                   stationary_point=None, box_cox=None, observed=observed, stats=replace(mean_fit.stats, std_dev=0.0),
                   flags=(note,), warnings=())


def interactions(fit: ModelFit, noise: NoiseFeatures) -> list[dict]:
    """The combined model's control x feature terms kept: ``{term, coef, p}`` (coded units)."""
    names = set(noise.names)
    out = []
    for r in fit.coefficients.to_dict("records"):
        parts = r["term"].split(":")
        if len(parts) == 2 and parts[1] in names and parts[0] not in names:
            out.append({"term": r["term"], "control": parts[0], "feature": parts[1], "coef": float(r["coef"]),
                        "p": None if r["p"] is None else float(r["p"])})
    return out


def noise_summary(fits: dict, noise: NoiseFeatures, alpha: float) -> dict:
    """analysis.json's ``noise``: the features (their mean, SD and range over the training flights) and,
    per response, the control x feature interactions kept, each with its coefficient and p
    (``interactions`` lists them all, with their response)."""
    per = {r: interactions(f, noise) for r, f in fits.items()}
    rows = [{"response": r, **i, "significant": i["p"] is not None and i["p"] < alpha}
            for r, items in per.items() for i in items]
    return {**noise.to_dict(), "interactions": rows}


#: the most control x feature interactions the report names in words (the most significant first)
MAX_WORDS = 8


def dependence_words(noise: dict, units: dict | None = None) -> list[str]:
    """What the report says of each significant control x feature interaction: which gain's effect depends
    on which feature, and by how much (the change of the gain's coded slope across the flights' range)."""
    out = []
    rows = sorted((i for i in noise.get("interactions", []) if i.get("significant")), key=lambda i: i["p"])
    for i in rows[:MAX_WORDS]:
        lo, hi = noise["range"][i["feature"]]
        change = 2 * i["coef"]
        out.append(f"{i['response']}: the effect of {i['control']} depends on {i['feature']} (p {i['p']:.2g}): "
                   f"from {i['feature']} = {lo:.4g} to {hi:.4g} the slope of {i['response']} in {i['control']} "
                   f"(per coded unit) changes by {change:+.4g}, so the best {i['control']} moves with the flight")
    if len(rows) > MAX_WORDS:
        out.append(f"and {len(rows) - MAX_WORDS} more significant control x feature interactions "
                   "(analysis.json's noise.interactions)")
    if not out and noise.get("interactions") is not None:
        out.append("no control x feature interaction is significant: the best gains do not depend on the "
                   f"flight's {', '.join(noise['features'])} (within what these runs can tell)")
    return out
