"""Paired comparisons of two points over the flights both flew: the t-test and the Wilcoxon test
(:func:`paired_test`), the difference's size (:func:`paired_effect`: its 95 % confidence interval, the effect
size d_z, the power and the pairs 80 % power needs, :func:`pairs_needed`) and the equivalence test
(:func:`tost_paired`).

Both tests are two-sided; Wilcoxon drops zero differences.  When every difference is zero, or every
difference is the same number (t is then infinite), the tests are left out with a note saying so; fewer
than two pairs, likewise.  A held-out validation (:mod:`rsm_tune.validation`) and the tuner comparison
(:mod:`rsm_tune.tunerresult`) test with them.
"""
from __future__ import annotations

import numpy as np
from scipy import stats
from statsmodels.stats.power import TTestPower


def paired_test(a: np.ndarray, b: np.ndarray, unit: str = "flight") -> dict:
    """``ttest_rel`` and ``wilcoxon`` of a against b over the pairs where both are finite (or a note, which
    calls a pair a ``unit``: a flight, or a scenario)."""
    both = np.isfinite(a) & np.isfinite(b)
    x, y = a[both], b[both]
    d = x - y
    out = {"n": int(len(d)), "mean_diff": float(d.mean()) if len(d) else None, "t": None, "p_t": None,
           "w": None, "p_wilcoxon": None, "note": None}
    scale = max(1.0, float(np.abs(np.concatenate([x, y])).max())) if len(d) else 1.0
    if len(d) < 2:
        out["note"] = f"{len(d)} paired {unit}(s): too few to test"
    elif np.all(np.abs(d) <= 1e-12 * scale):
        out["note"] = f"the differences are all zero (the same result on every {unit}): nothing to test"
    elif np.ptp(d) <= 1e-12 * scale:
        w = stats.wilcoxon(x, y)
        out.update({"w": float(w.statistic), "p_wilcoxon": float(w.pvalue),
                    "note": f"every difference is {d[0]:.6g}: t is infinite, only the Wilcoxon test is given"})
    else:
        t = stats.ttest_rel(x, y)
        w = stats.wilcoxon(x, y)
        out.update({"t": float(t.statistic), "p_t": float(t.pvalue), "w": float(w.statistic),
                    "p_wilcoxon": float(w.pvalue)})
    out.update(paired_effect(d))
    return out


#: the power a paired comparison is planned for, and its two-sided significance level
POWER, ALPHA = 0.8, 0.05
#: the most pairs :func:`paired_effect` names as needed (a difference nearly zero needs millions)
MAX_PAIRS = 1_000_000


def paired_effect(d: np.ndarray) -> dict:
    """The paired differences ``d``'s 95 % confidence interval of the mean, effect size and power.

    ``ci95`` is ``mean ± t(0.975, n - 1) sd / sqrt(n)``; ``effect_size`` is Cohen's d_z, ``mean / sd``
    (``sd`` with ``ddof=1``); ``power`` is the paired t-test's power to find that effect at two-sided
    alpha 0.05 with these ``n`` pairs, and ``n_needed`` the number of pairs that would give it 80 % power
    (``statsmodels.stats.power.TTestPower``, rounded up; None beyond :data:`MAX_PAIRS`).  With fewer
    than two pairs, or differences all equal (no SD), each is None, or for equal non-zero differences
    the interval is the point itself.
    """
    out = {"ci95": None, "sd_diff": None, "effect_size": None, "power": None, "n_needed": None}
    n = len(d)
    if n < 2:
        return out
    mean, sd = float(d.mean()), float(d.std(ddof=1))
    out["sd_diff"] = sd
    if not sd > 1e-12 * max(1.0, abs(mean)):
        out["ci95"] = [mean, mean]
        return out
    half = float(stats.t.ppf(0.975, n - 1) * sd / np.sqrt(n))
    dz = mean / sd
    out.update({"ci95": [mean - half, mean + half], "effect_size": dz, "power": float(
        TTestPower().power(effect_size=abs(dz), nobs=n, alpha=ALPHA, alternative="two-sided"))})
    out["n_needed"] = pairs_needed(dz)
    return out


def pairs_needed(effect_size: float, power: float = POWER, alpha: float = ALPHA) -> int | None:
    """How many pairs a two-sided paired t-test needs to find ``effect_size`` (d_z) with ``power`` at ``alpha``
    (rounded up; None for no effect or beyond :data:`MAX_PAIRS`)."""
    es = abs(float(effect_size))
    if not es > 0 or TTestPower().power(effect_size=es, nobs=MAX_PAIRS, alpha=alpha) < power:
        return None
    if TTestPower().power(effect_size=es, nobs=2, alpha=alpha) >= power:
        return 2
    n = TTestPower().solve_power(effect_size=es, power=power, alpha=alpha, alternative="two-sided")
    return int(np.ceil(float(np.asarray(n).ravel()[0]) - 1e-9))


def tost_paired(a: np.ndarray, b: np.ndarray, margin: float) -> dict:
    """The paired TOST of ``a`` and ``b`` being equivalent within ``±margin`` (two one-sided t-tests of the
    mean difference against ``-margin`` and ``+margin``; p the larger), over the pairs where both are finite:
    statsmodels' ``ttost_paired(a, b, -margin, margin)``.  None with fewer than two pairs or no spread."""
    both = np.isfinite(a) & np.isfinite(b)
    d = a[both] - b[both]
    n = len(d)
    if n < 2 or not np.std(d, ddof=1) > 0:
        return {"margin": float(margin), "n": int(n), "p": None, "equivalent": None,
                "note": "too few pairs, or no spread in the differences: no equivalence test"}
    se = float(np.std(d, ddof=1) / np.sqrt(n))
    p_low = float(stats.t.sf((d.mean() + margin) / se, n - 1))
    p_high = float(stats.t.cdf((d.mean() - margin) / se, n - 1))
    p = max(p_low, p_high)
    return {"margin": float(margin), "n": int(n), "p": p, "p_lower": p_low, "p_upper": p_high,
            "equivalent": bool(p < ALPHA), "note": None}
