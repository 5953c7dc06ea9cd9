"""Paired comparisons of two points over the flights both flew: the t-test and the Wilcoxon test
(:func:`paired_test`, a :class:`PairedTest`), the difference's size (:func:`paired_effect`, a
:class:`PairedEffect`: its 95 % confidence interval, the effect size d_z, the power and the pairs 80 % power
needs, :func:`pairs_needed`) and the equivalence test (:func:`tost_paired`, a :class:`Tost`).

Both tests are two-sided; Wilcoxon drops zero differences.  When every difference is zero, or every
difference is the same number (t is then infinite), the tests are left out with a note saying so; fewer
than two pairs, likewise.  A held-out validation (:mod:`rsm_tune.validation`) and the tuner comparison
(:mod:`rsm_tune.tunerresult`) test with them, and keep each result's ``to_dict()`` in their JSON.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from scipy import stats
from statsmodels.stats.power import TTestPower

from .records import Shaped
from .summary import pvalue


@dataclass(frozen=True, eq=False)
class PairedEffect(Shaped):
    """The size of a paired difference (:func:`paired_effect`): its JSON is ``{"ci95", "sd_diff",
    "effect_size", "power", "n_needed"}``, in this order.

    Attributes
    ----------
    ci95 : tuple of float or None
        ``(low, high)``, the 95 % confidence interval of the mean difference (the point itself for equal
        non-zero differences); None with fewer than two pairs.
    sd_diff : float or None
        The differences' SD (``ddof=1``).
    effect_size : float or None
        Cohen's d_z, ``mean / sd``; None without spread.
    power : float or None
        The paired t-test's power to find that effect at two-sided alpha 0.05 with these pairs.
    n_needed : int or None
        The pairs that 80 % power needs (None beyond :data:`MAX_PAIRS`, or without an effect).
    """

    ci95: tuple | None = None
    sd_diff: float | None = None
    effect_size: float | None = None
    power: float | None = None
    n_needed: int | None = None

    @classmethod
    def from_dict(cls, data: dict) -> "PairedEffect":
        """The effect of its :meth:`to_dict` (or of a :class:`PairedTest`'s, which holds these keys)."""
        ci = data.get("ci95")
        return cls(None if ci is None else tuple(ci), data.get("sd_diff"), data.get("effect_size"),
                   data.get("power"), data.get("n_needed"))

    def to_dict(self) -> dict:
        return {"ci95": None if self.ci95 is None else list(self.ci95), "sd_diff": self.sd_diff,
                "effect_size": self.effect_size, "power": self.power, "n_needed": self.n_needed}

    def summary(self) -> str:
        """``95 % CI -0.01 to +0.034, d_z 0.12, power 0.10, 80 % power needs 540 pairs`` (what is known)."""
        if self.ci95 is None:
            return "too few pairs for an interval"
        lo, hi = self.ci95
        out = f"95 % CI {lo:+.3g} to {hi:+.3g}"
        if self.effect_size is None:
            return out + ", no spread"
        need = f"{self.n_needed:,} pairs" if self.n_needed is not None else "more than a million pairs"
        return out + f", d_z {self.effect_size:.2f}, power {self.power:.2f}, 80 % power needs {need}"


@dataclass(frozen=True, eq=False)
class PairedTest(Shaped):
    """A paired comparison of a against b (:func:`paired_test`): its JSON is ``{"n", "mean_diff", "t", "p_t",
    "w", "p_wilcoxon", "note", "ci95", "sd_diff", "effect_size", "power", "n_needed"}``, in this order (the
    last five the ``effect``'s).

    Attributes
    ----------
    n : int
        The pairs where both are finite.
    mean_diff : float or None
        The mean of ``a - b`` (None without pairs).
    t, p_t : float or None
        ``scipy.stats.ttest_rel``'s statistic and two-sided p (None when left out: see ``note``).
    w, p_wilcoxon : float or None
        ``scipy.stats.wilcoxon``'s statistic and two-sided p.
    note : str or None
        Why a test is left out (too few pairs, every difference zero or the same).
    effect : PairedEffect
        The difference's interval, effect size and power (:func:`paired_effect`).
    """

    n: int
    mean_diff: float | None
    t: float | None = None
    p_t: float | None = None
    w: float | None = None
    p_wilcoxon: float | None = None
    note: str | None = None
    effect: PairedEffect = field(default_factory=PairedEffect)

    @classmethod
    def from_dict(cls, data: dict) -> "PairedTest":
        """The test of its :meth:`to_dict` (validation.json's and tuners.json's tests hold it, with more keys)."""
        return cls(data["n"], data.get("mean_diff"), data.get("t"), data.get("p_t"), data.get("w"),
                   data.get("p_wilcoxon"), data.get("note"), PairedEffect.from_dict(data))

    def to_dict(self) -> dict:
        return {"n": self.n, "mean_diff": self.mean_diff, "t": self.t, "p_t": self.p_t, "w": self.w,
                "p_wilcoxon": self.p_wilcoxon, "note": self.note, **self.effect.to_dict()}

    @property
    def significant(self) -> bool:
        """Both tests given and below 0.05 (the Wilcoxon test alone when t is left out; False with neither)."""
        ps = [p for p in (self.p_t, self.p_wilcoxon) if p is not None]
        return bool(ps) and max(ps) < ALPHA

    def summary(self) -> str:
        """One line: the mean difference over the pairs, both tests' p (or the note), and the effect."""
        if self.mean_diff is None:
            return self.note or "no pairs"
        stat = self.note or f"t = {self.t:.4g}, p = {pvalue(self.p_t)}; Wilcoxon p = {pvalue(self.p_wilcoxon)}"
        if self.note and self.p_wilcoxon is not None:
            stat += f"; Wilcoxon p = {pvalue(self.p_wilcoxon)}"
        return f"mean difference {self.mean_diff:+.4g} over {self.n} pairs: {stat}; {self.effect.summary()}"


@dataclass(frozen=True, eq=False)
class Tost(Shaped):
    """The paired equivalence test within ``±margin`` (:func:`tost_paired`): its JSON is ``{"margin", "n", "p",
    "p_lower", "p_upper", "equivalent", "note"}`` in this order, without ``p_lower`` and ``p_upper`` when
    there is no test.

    Attributes
    ----------
    margin : float
    n : int
        The pairs where both are finite.
    p : float or None
        The larger of the two one-sided p values (None: no test, see ``note``).
    p_lower, p_upper : float or None
        The one-sided tests' p against ``-margin`` and ``+margin``.
    equivalent : bool or None
        ``p < 0.05``.
    note : str or None
    """

    margin: float
    n: int
    p: float | None = None
    p_lower: float | None = None
    p_upper: float | None = None
    equivalent: bool | None = None
    note: str | None = None

    @classmethod
    def from_dict(cls, data: dict) -> "Tost":
        """The test of its :meth:`to_dict` (validation.json's ``tost`` of a D test)."""
        return cls(data["margin"], data["n"], data.get("p"), data.get("p_lower"), data.get("p_upper"),
                   data.get("equivalent"), data.get("note"))

    def to_dict(self) -> dict:
        out = {"margin": self.margin, "n": self.n, "p": self.p}
        if self.p is not None:
            out.update(p_lower=self.p_lower, p_upper=self.p_upper)
        out.update(equivalent=self.equivalent, note=self.note)
        return out

    def summary(self) -> str:
        """``TOST within ±0.05: p = 0.0123 (equivalent)``, or the note."""
        if self.p is None:
            return self.note or "no equivalence test"
        said = "equivalent" if self.equivalent else "not shown equivalent"
        return f"TOST within ±{self.margin:g}: p = {pvalue(self.p)} ({said})"


def paired_test(a: np.ndarray, b: np.ndarray, unit: str = "flight") -> PairedTest:
    """``ttest_rel`` and ``wilcoxon`` of a against b over the pairs where both are finite.

    Parameters
    ----------
    a, b : array
        The two points' values on the same flights (NaN where a run gave none).
    unit : str
        What the note calls a pair: a flight, or a scenario.

    Returns
    -------
    PairedTest
        The tests (or a note saying why one is left out) and the difference's size (:func:`paired_effect`).
    """
    both = np.isfinite(a) & np.isfinite(b)
    x, y = a[both], b[both]
    d = x - y
    n, mean = int(len(d)), float(d.mean()) if len(d) else None
    effect = paired_effect(d)
    scale = max(1.0, float(np.abs(np.concatenate([x, y])).max())) if len(d) else 1.0
    if len(d) < 2:
        return PairedTest(n, mean, note=f"{len(d)} paired {unit}(s): too few to test", effect=effect)
    if np.all(np.abs(d) <= 1e-12 * scale):
        return PairedTest(n, mean, note=f"the differences are all zero (the same result on every {unit}): nothing "
                                        "to test", effect=effect)
    w = stats.wilcoxon(x, y)
    if np.ptp(d) <= 1e-12 * scale:
        return PairedTest(n, mean, w=float(w.statistic), p_wilcoxon=float(w.pvalue), effect=effect,
                          note=f"every difference is {d[0]:.6g}: t is infinite, only the Wilcoxon test is given")
    t = stats.ttest_rel(x, y)
    return PairedTest(n, mean, float(t.statistic), float(t.pvalue), float(w.statistic), float(w.pvalue),
                      effect=effect)


#: the power a paired comparison is planned for, and its two-sided significance level
POWER, ALPHA = 0.8, 0.05
#: the most pairs :func:`paired_effect` names as needed (a difference nearly zero needs millions)
MAX_PAIRS = 1_000_000


def paired_effect(d: np.ndarray) -> PairedEffect:
    """The paired differences ``d``'s 95 % confidence interval of the mean, effect size and power.

    ``ci95`` is ``mean ± t(0.975, n - 1) sd / sqrt(n)``; ``effect_size`` is Cohen's d_z, ``mean / sd``
    (``sd`` with ``ddof=1``); ``power`` is the paired t-test's power to find that effect at two-sided
    alpha 0.05 with these ``n`` pairs, and ``n_needed`` the number of pairs that would give it 80 % power
    (``statsmodels.stats.power.TTestPower``, rounded up; None beyond :data:`MAX_PAIRS`).  With fewer
    than two pairs, or differences all equal (no SD), each is None, or for equal non-zero differences
    the interval is the point itself.

    Parameters
    ----------
    d : array
        The paired differences (finite).

    Returns
    -------
    PairedEffect
    """
    n = len(d)
    if n < 2:
        return PairedEffect()
    mean, sd = float(d.mean()), float(d.std(ddof=1))
    if not sd > 1e-12 * max(1.0, abs(mean)):
        return PairedEffect((mean, mean), sd)
    half = float(stats.t.ppf(0.975, n - 1) * sd / np.sqrt(n))
    dz = mean / sd
    power = float(TTestPower().power(effect_size=abs(dz), nobs=n, alpha=ALPHA, alternative="two-sided"))
    return PairedEffect((mean - half, mean + half), sd, dz, power, pairs_needed(dz))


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


def tost_paired(a: np.ndarray, b: np.ndarray, margin: float) -> Tost:
    """The paired TOST of ``a`` and ``b`` being equivalent within ``±margin`` (two one-sided t-tests of the
    mean difference against ``-margin`` and ``+margin``; p the larger), over the pairs where both are finite:
    statsmodels' ``ttost_paired(a, b, -margin, margin)``.

    Parameters
    ----------
    a, b : array
        The two points' values on the same flights.
    margin : float
        The equivalence margin.

    Returns
    -------
    Tost
        With fewer than two pairs or no spread, no test (``p`` None and a note).
    """
    both = np.isfinite(a) & np.isfinite(b)
    d = a[both] - b[both]
    n = len(d)
    if n < 2 or not np.std(d, ddof=1) > 0:
        return Tost(float(margin), int(n), note="too few pairs, or no spread in the differences: no equivalence test")
    se = float(np.std(d, ddof=1) / np.sqrt(n))
    p_low = float(stats.t.sf((d.mean() + margin) / se, n - 1))
    p_high = float(stats.t.cdf((d.mean() - margin) / se, n - 1))
    p = max(p_low, p_high)
    return Tost(float(margin), int(n), p, p_low, p_high, bool(p < ALPHA))
