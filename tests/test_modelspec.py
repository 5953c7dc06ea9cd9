"""One prediction path: the fit's predict, the optimiser's stack, the figures (from analysis.json) and
`rsm-tune predict` give the same value at the same point, and it is the least-squares fit computed here."""
import json

import numpy as np
import pytest

from rsm_tune.design import ccd
from rsm_tune.factors import Factor
from rsm_tune.goals import Goal, desirability, overall
from rsm_tune.model import fit
from rsm_tune.modelspec import ModelSpec, SpecStack
from rsm_tune.optimize import optimize
from rsm_tune.pointprediction import point_prediction
from rsm_tune.report import modelgrid

F3 = [Factor("a", 0, 10), Factor("b", -2, 2), Factor("c", 100, 300)]


def _runs():
    d = ccd(F3, alpha="rotatable", center=4)
    X = d[[f"{f.name}_coded" for f in F3]].to_numpy()
    rng = np.random.default_rng(7)
    # a log-scale response with a small b:c term (which backward elimination removes), and a plain quadratic
    d["t"] = np.exp(1.0 + 0.4 * X[:, 0] - 0.3 * X[:, 1] + 0.01 * X[:, 1] * X[:, 2] + 0.2 * X[:, 0] ** 2
                    + rng.normal(0, 0.03, len(d)))
    d["q"] = 3 - X[:, 0] ** 2 - 0.5 * (X[:, 1] - 0.3) ** 2 + 0.2 * X[:, 2] + rng.normal(0, 0.05, len(d))
    return d, X


def _by_hand(d, X, terms, y, log):
    """The least-squares prediction of ``terms`` (names of products of coded factors), by numpy."""
    def column(Z, term):
        col = np.ones(len(Z))
        if term == "Intercept":
            return col
        for part in term.split(":"):
            base, _, power = part.partition("^")
            col = col * Z[:, "abc".index(base)] ** int(power or 1)
        return col

    M = np.column_stack([column(X, t) for t in terms])
    z = np.log(y) if log else y
    beta, *_ = np.linalg.lstsq(M, z, rcond=None)
    return lambda Z: (np.exp if log else (lambda v: v))(np.column_stack([column(Z, t) for t in terms]) @ beta)


def test_fit_optimiser_figures_and_predict_give_the_same_prediction():
    d, X = _runs()
    fits = {"t": fit(d, F3, "t", transform="log", reduce="backward"), "q": fit(d, F3, "q")}
    assert fits["t"].removed_terms  # a reduced model
    stored = json.loads(json.dumps({r: m.to_dict() for r, m in fits.items()}))  # analysis.json's entries
    Z = np.random.default_rng(1).uniform(-1, 1, (25, 3))  # random points of the cube
    stack = SpecStack.of({r: m.spec for r, m in fits.items()})
    for r, m in fits.items():
        hand = _by_hand(d, X, list(m.terms), d[r].to_numpy(), r == "t")(Z)
        spec = ModelSpec.from_stored(stored[r], F3)
        assert spec.terms == m.terms and spec.transform == m.transform
        assert m.predict(Z, coded=True).mean == pytest.approx(hand, rel=1e-9)
        assert modelgrid.evaluate(stored[r], ["a", "b", "c"], Z) == pytest.approx(hand, rel=1e-9)
        assert stack.predict(Z)[r] == pytest.approx(hand, rel=1e-9)
        actual = np.column_stack([f.decode(Z[:, j]) for j, f in enumerate(F3)])
        assert spec.code(actual) == pytest.approx(Z, abs=1e-12)
        at = dict(zip(["a", "b", "c"], actual[0]))
        assert point_prediction(fits, at).responses[r]["mean"] == pytest.approx(hand[0], rel=1e-9)
    # the optimiser's own predictions (its desirabilities) at its optimum are the figures' there
    goals = [Goal("t", "minimize", 1.0, 6.0), Goal("q", "maximize", 1.0, 3.2)]
    best = optimize(fits, goals, starts=4, seed=0).best
    x = np.array([[best.factors_coded[n] for n in "abc"]])
    drawn = {r: modelgrid.evaluate(stored[r], list("abc"), x) for r in fits}
    ds = {g.response: desirability(g, drawn[g.response]) for g in goals}
    assert best.desirability["overall"] == pytest.approx(float(overall(goals, ds)[0]), rel=1e-9)
    for r in fits:
        assert best.predicted[r]["mean"] == pytest.approx(float(drawn[r][0]), rel=1e-12)


def test_a_spec_without_coding_refuses_actual_settings_and_says_so():
    spec = ModelSpec.of(["x"], ["Intercept", "x", "x^2"], [1.0, 2.0, -1.0])
    assert spec.mean(np.array([[0.5]])) == pytest.approx([1 + 1 - 0.25])
    assert spec.to_dict() == {"names": ["x"], "terms": ["Intercept", "x", "x^2"], "coef": [1.0, 2.0, -1.0],
                              "transform": "none"}
    with pytest.raises(ValueError, match="no factor coding"):
        spec.code([[1.0]])
