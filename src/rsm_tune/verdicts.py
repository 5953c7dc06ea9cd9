"""Whether to trust an answer: a verdict on each response's model and on the optimum, in words.

The rules are Design-Expert's and the RSM textbooks' (Myers, Montgomery and Anderson-Cook, ch. 2-3):

* a model is **do not use** when its adequate precision is below 4 (the signal does not stand out of
  the noise) or its predicted R² is negative (the overall mean predicts new runs better);
* it is **use with care** when its lack of fit is significant at ``alpha``, its predicted R² is
  below 0.5, or its adjusted R² exceeds the predicted R² by more than 0.2 (Design-Expert's flag);
  a confirmation outside its 95 % prediction interval makes it *use with care* too;
* else **use**.

An optimum with a factor at a limit of the region it was searched in may lie outside that region:
the verdict names the factors and the commands that look further (``rsm-tune recentre DIR --at
optimum`` for a new design around it, ``rsm-tune steepest DIR`` to follow the surface out).  A
held-out gain over the defaults is said to be significant or not at ``alpha``.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

from .records import Shaped
from .validationresult import validation_result

TRUST = ("use", "use with care", "do not use")
ADEQ_PRECISION_MIN = 4.0
PRED_R2_MIN = 0.5
ADJ_PRED_GAP_MAX = 0.2
#: a coded value this close to a limit is at it (the optimiser stops on the bound to rounding)
AT_LIMIT_TOL = 1e-6


@dataclass(frozen=True, eq=False)
class Verdict(Shaped):
    """The verdict on one response's model: analysis.json's ``verdict`` of each response, ``{"trust", "reasons"}``.

    ``trust`` is one of :data:`TRUST`; ``reasons`` say, in words, what decided it (empty for a clean *use*).
    """

    trust: str
    reasons: tuple = ()

    @classmethod
    def from_dict(cls, data: dict) -> "Verdict":
        return cls(data["trust"], tuple(data.get("reasons") or ()))

    def summary(self) -> str:
        return self.trust + (f" ({'; '.join(self.reasons)})" if self.reasons else "")


@dataclass(frozen=True, eq=False)
class OptimumVerdict(Shaped):
    """What the optimum's place in its region means: optimum.json's ``verdict``, ``{"at_limits", "meaning", "next"}``.

    ``at_limits`` holds ``{"factor", "value", "limit": "low" | "high"}`` for each factor at a limit (see
    :func:`at_limits`); ``meaning`` says what that means (None when no factor is at a limit) and ``next`` the
    commands that look further (empty when none applies).
    """

    at_limits: tuple = ()
    meaning: str | None = None
    next: tuple = ()

    @classmethod
    def from_dict(cls, data: dict) -> "OptimumVerdict":
        return cls(tuple(dict(e) for e in data.get("at_limits") or ()), data.get("meaning"),
                   tuple(data.get("next") or ()))

    def summary(self) -> str:
        if not self.meaning:
            return "no factor at a limit of the region searched"
        return self.meaning + ("; next: " + " or ".join(self.next) if self.next else "")


def _p(p) -> str:
    return "< 0.0001" if p < 1e-4 else f"{p:.3g}"


def _number(v) -> float | None:
    """``v``, or None where it is undefined (None, NaN or infinite: what the JSON of the fit writes as null)."""
    return None if v is None or not math.isfinite(v) else v


def model_trust(resp, alpha: float = 0.05, confirmation=None) -> Verdict:
    """The verdict on one response's fitted model.

    Parameters
    ----------
    resp : ModelFit or StoredFit
        The response's model (:class:`rsm_tune.modelfit.ModelFit`, or its entry of analysis.json read back,
        :class:`rsm_tune.storedanalysis.StoredFit`): its fit statistics and its lack-of-fit test.
    alpha : float
        The significance level of the lack-of-fit test.
    confirmation : ResponseCheck, optional
        The response's confirmation (:class:`rsm_tune.confirm.ResponseCheck`: ``passed`` and ``verdict``).

    Returns
    -------
    Verdict
        ``trust`` "use", "use with care" or "do not use", and the ``reasons`` in words.
    """
    fit = resp.stats if hasattr(resp, "stats") else resp.fit  # ModelFit's name for them, and analysis.json's
    lof = resp.lack_of_fit
    severe, care = [], []
    if fit.perfect_fit:
        return Verdict("use with care", ("a perfect fit: no residual, so no test of the model",))
    if _number(fit.r2) is None:  # R2 is undefined only for a constant response
        return Verdict("use with care", ("a constant response: every run gave the same value, so the model only "
                                         "repeats it",))
    adeq, pred, adj = _number(fit.adeq_precision), _number(fit.pred_r2), _number(fit.adj_r2)
    if adeq is not None and adeq < ADEQ_PRECISION_MIN:
        severe.append(f"adequate precision {adeq:.3g} is below {ADEQ_PRECISION_MIN:g}: the signal does not "
                      "stand out of the noise")
    if pred is not None and pred < 0:
        severe.append(f"predicted R² {pred:.3g} is negative: the overall mean predicts new runs better")
    elif pred is not None and pred < PRED_R2_MIN:
        care.append(f"predicted R² {pred:.3g} is below {PRED_R2_MIN:g}: it predicts new runs poorly")
    if pred is not None and adj is not None and adj - pred > ADJ_PRED_GAP_MAX:
        care.append(f"adjusted R² {adj:.3g} exceeds predicted R² {pred:.3g} by more than {ADJ_PRED_GAP_MAX:g}")
    p = None if lof is None else _number(lof.p)
    if p is not None and p < alpha:
        care.append(f"lack of fit is significant (p {_p(p)}): the model misses structure the replicates see")
    if confirmation is not None and confirmation.passed is False:
        care.append(f"the confirmation runs fell outside the 95 % PI ({confirmation.verdict or 'fail'})")
    trust = "do not use" if severe else "use with care" if care else "use"
    return Verdict(trust, tuple(severe + care))


def at_limits(optimum, factors) -> list[dict]:
    """The factors at a limit of the region the best solution was searched in.

    Parameters
    ----------
    optimum : Optimum
        The optimisation's result (:class:`rsm_tune.optimum.Optimum`): its ``region`` (``shape`` cube or
        sphere, ``radius``, ``ranges`` in actual units, ``fixed``) and its best solution.
    factors : sequence of Factor
        The campaign's factors (``name``, ``low``, ``high``, ``decode``).

    Returns
    -------
    list of dict
        ``{"factor", "value", "limit": "low" | "high"}`` in the factors' order (for a sphere, every
        factor of a solution on its surface, with the side its coordinate lies on).
    """
    best = optimum.best
    region = optimum.region or {}
    fixed, ranges = region.get("fixed") or {}, region.get("ranges") or {}
    coded = best.factors_coded
    out = []
    if region.get("shape") == "sphere" and region.get("radius"):
        norm = math.sqrt(sum(v * v for k, v in coded.items() if k not in fixed))
        if norm < region["radius"] - AT_LIMIT_TOL:
            return []
        return [{"factor": f.name, "value": best.factors_actual[f.name], "limit": "high" if coded[f.name] > 0
                 else "low"} for f in factors if f.name not in fixed and abs(coded[f.name]) > AT_LIMIT_TOL]
    for f in factors:
        if f.name in fixed or getattr(f, "categorical", False):  # a level is no limit
            continue
        lo, hi = ranges.get(f.name, (f.low, f.high))
        x, span = best.factors_actual[f.name], hi - lo
        for side, bound in (("low", lo), ("high", hi)):
            if abs(x - bound) <= AT_LIMIT_TOL * max(span, 1e-300):
                out.append({"factor": f.name, "value": x, "limit": side})
    return out


def optimum_verdict(optimum, factors, folder: str = "DIR") -> OptimumVerdict:
    """What the optimum's place in its region means, and the next command.

    ``optimum`` is an :class:`rsm_tune.optimum.Optimum` (see :func:`at_limits`); ``folder`` stands for the
    campaign's output folder in the commands (the report says what it is).

    Returns
    -------
    OptimumVerdict
        The factors at a limit (see :func:`at_limits`), what that means and the next commands; ``meaning``
        and ``next`` are None and empty when no factor is at a limit.
    """
    edge = tuple(at_limits(optimum, factors))
    if not edge:
        return OptimumVerdict()
    named = ", ".join(f"{e['factor']} at its {e['limit']} limit ({e['value']:.4g})" for e in edge)
    meaning = (f"{named}: the optimum may lie outside the region searched, where the models do not "
               "reach")
    if any(getattr(f, "categorical", False) for f in factors):  # steepest and recentre move numeric factors only
        return OptimumVerdict(edge, meaning + "; widen those ranges in the campaign file (recentre and steepest "
                              "refuse a campaign with a categorical factor)")
    nxt = [f"rsm-tune recentre {folder} --at optimum --out NEXT.yaml"]
    goal = next(((r, g.goal) for r, g in optimum.goals.items() if g.goal in ("minimize", "maximize")), None)
    if goal is not None:
        nxt.append(f"rsm-tune steepest {folder} --response {goal[0]} --goal {goal[1][:3]}")
    return OptimumVerdict(edge, meaning, tuple(nxt))


def heldout_verdict(validation, alpha: float = 0.05, against: str = "defaults",
                    unit: str = "flight") -> str | None:
    """The held-out gain of the tuned point over ``against`` in words, significant or not at ``alpha``.

    Uses the paired test of the overall desirability (``desirability.tests``) of ``validation`` (a
    :class:`~rsm_tune.validationresult.ValidationResult`, or validation.json's mapping; None: no validation); ``unit``
    is what a held-out scenario is called (a flight, or a scenario).  When every
    held-out run of the tuned point or of ``against`` failed, there is no gain to test, and it says so.
    """
    if validation is None:
        return None
    validation = validation_result(validation)
    failed = validation.failed or {}
    gone = next((p for p in ("tuned", against) if p in failed), None)
    if gone is not None:
        return (f"held-out D gain over the {against} is not known: the {gone} point failed on every {unit} "
                f"({failed[gone]['text']})")
    h = next((x for x in validation.desirability_tests if x.against == against), None)
    t = None if h is None else h.test
    if t is None or t.p_t is None or not math.isfinite(t.p_t):
        return None
    diff, p, effect = t.mean_diff, t.p_t, t.effect
    word = "significant" if p < alpha else "not significant"
    ci = (f" (95 % CI {effect.ci95[0]:+.3g} to {effect.ci95[1]:+.3g}, effect size d_z {effect.effect_size:.2f})"
          if effect.ci95 and effect.effect_size is not None else "")
    return (f"held-out D {'gain' if diff >= 0 else 'loss'} over the {against} {diff:+.3g}{ci} on {t.n} {unit}s: "
            f"{word} at {alpha:g} (paired t-test p {_p(p)})")
