"""A held-out validation's result, :class:`ValidationResult`: validation.json is its ``to_dict()``, and its
docstring lists that file's keys; its one line and its text tables.  Its paired tests of the tuned point
against each other point are :class:`HeldoutTest` objects.
"""
from __future__ import annotations

from dataclasses import dataclass

from .pairedtests import PairedTest, Tost
from .records import Shaped
from .store import failures
from .summary import human, number, pvalue, table


@dataclass(frozen=True, eq=False)
class HeldoutTest(Shaped):
    """The paired test of the tuned point against another over the held-out flights: validation.json's tests
    are ``{"against", **test.to_dict(), "tost"}`` (``tost`` only on a D test under a margin).

    Attributes
    ----------
    against : str
        The other point; differences are ``tuned - against``.
    test : PairedTest
    tost : Tost or None
        The equivalence test of the two points' D within a margin.
    """

    against: str
    test: PairedTest
    tost: Tost | None = None

    @classmethod
    def from_dict(cls, data: dict) -> "HeldoutTest":
        """The test of its :meth:`to_dict` (one of validation.json's ``tests``)."""
        return cls(data["against"], PairedTest.from_dict(data), Tost.from_dict(data["tost"]) if data.get("tost")
                   else None)

    def to_dict(self) -> dict:
        out = {"against": self.against, **self.test.to_dict()}
        if self.tost is not None:
            out["tost"] = self.tost.to_dict()
        return out

    def summary(self) -> str:
        """``tuned vs defaults: mean difference ...`` (:meth:`PairedTest.summary`), and the TOST where it has one."""
        return f"tuned vs {self.against}: {self.test.summary()}" + (
            "" if self.tost is None else f"; {self.tost.summary()}")


def _typed_tests(part: dict | None) -> dict | None:
    """A response's entry (or the desirability) of validation.json, its ``tests`` made :class:`HeldoutTest`."""
    if part is None:
        return None
    return {k: [t if isinstance(t, HeldoutTest) else HeldoutTest.from_dict(t) for t in v] if k == "tests" else v
            for k, v in part.items()}


def _json_tests(part: dict | None) -> dict | None:
    """:func:`_typed_tests` undone: the tests in validation.json's shape."""
    if part is None:
        return None
    return {k: [t.to_dict() for t in v] if k == "tests" else v for k, v in part.items()}


@dataclass(frozen=True, eq=False)
class ValidationResult(Shaped):
    """A held-out validation: validation.json is its :meth:`to_dict`, these keys in this order.

    points : dict
        Point name (``tuned``, ``defaults``, each baseline, ``scheduled``) -> ``{"params": {...}}``, the
        parameters it sets over the fixed values (``scheduled``: ``params`` None and ``per_scenario``,
        held-out scenario -> the schedule's gains on it).
    scenarios : list of dict
        The held-out scenarios, in the order of every per-scenario list.
    responses : dict
        Response -> ``{"per_scenario": {point: [value or None, ...]}, "summary": {point: {n, mean, sd, min,
        max}}, "tests": [HeldoutTest, ...], "gap": {...} or None}``: a test (:class:`HeldoutTest`) is
        ``{"against", n, mean_diff, t, p_t, w, p_wilcoxon, note, ci95, sd_diff, effect_size, power, n_needed}``
        in the JSON, of tuned against that point (:func:`rsm_tune.pairedtests.paired_test`); the gap
        ``{predicted, pi, heldout_mean, gap, gap_pct, inside_pi}``.
    failed : dict
        Point -> :class:`~rsm_tune.store.AllFailed` for each point whose every held-out run failed.
    compared : bool
        False when the tuned point failed, or every other point did: nothing could be compared.
    units : dict
        Response -> its units ("" for none).
    desirability : dict, optional
        With goals: ``{"per_scenario": {point: [D or None, ...]}, "summary": {point: {mean, sd, at_means}},
        "tests": [...]}``, the tests as above, each with its ``tost``
        (:func:`rsm_tune.pairedtests.tost_paired`) under a margin.
    limits : dict, optional
        With limits: response -> ``{"lower", "upper", "points": {point: {held, of, text}}}``
        (:func:`rsm_tune.validation.heldout_limits`).
    success_rate : dict
        Point -> the share of held-out flights on which every response came back.
    spreads : dict, optional
        With spread responses: name -> ``{"of", "sd", "n", "gap"}`` (:func:`rsm_tune.validation.heldout_spreads`).

    An optional key is absent from the JSON when None here.
    """

    points: dict
    scenarios: list
    responses: dict
    failed: dict
    compared: bool
    units: dict
    success_rate: dict
    desirability: dict | None = None
    limits: dict | None = None
    spreads: dict | None = None

    #: the keys of validation.json, in its order
    KEYS = ("points", "scenarios", "responses", "failed", "compared", "units", "desirability", "limits",
            "success_rate", "spreads")

    def __post_init__(self):
        if self.failed is not None:  # each a typed failure, given so or not
            object.__setattr__(self, "failed", failures(self.failed))

    @classmethod
    def from_dict(cls, data: dict) -> "ValidationResult":
        """The result of validation.json's content (its :meth:`to_dict`; the tests given as dicts or as
        :class:`HeldoutTest` objects)."""
        got = {k: data.get(k) for k in cls.KEYS}
        got["responses"] = {r: _typed_tests(v) for r, v in (got["responses"] or {}).items()}
        return cls(**{**got, "desirability": _typed_tests(got["desirability"])})

    def to_dict(self) -> dict:
        out = {k: getattr(self, k) for k in self.KEYS if getattr(self, k) is not None}
        out["responses"] = {r: _json_tests(v) for r, v in self.responses.items()}
        if self.failed is not None:
            out["failed"] = {p: f.to_dict() for p, f in self.failed.items()}
        if self.desirability is not None:
            out["desirability"] = _json_tests(self.desirability)
        return out

    @property
    def desirability_tests(self) -> list:
        """The paired tests of the held-out D (:class:`HeldoutTest`), empty without goals."""
        return (self.desirability or {}).get("tests", [])

    def line(self) -> str:
        """One line: each point's held-out desirability (or, without goals, its mean of the first response)."""
        failed = self.failed or {}

        def said(p, value):
            return f"{p} failed ({failed[p].runs} of {failed[p].runs} runs)" if p in failed else f"{p} {value}"

        if self.desirability:
            summary = self.desirability["summary"]
            line = "held-out D: " + ", ".join(said(p, number(s["mean"], ".3f")) for p, s in summary.items())
        else:
            r, v = next(iter(self.responses.items()))
            line = f"held-out mean {r}: " + ", ".join(
                said(p, "n/a" if s["mean"] is None else format(s["mean"], ".5g")) for p, s in v["summary"].items())
        return line + ("" if self.compared is not False else "; nothing could be compared")

    def summary(self) -> str:
        """Text tables: each point's held-out means and D, then the paired tests, limits, TOSTs and gaps."""
        return "\n".join(self._means() + self._tests() + self._gaps())

    def _means(self) -> list[str]:
        responses, units, failed = list(self.responses), self.units or {}, self.failed or {}
        has_d = bool(self.desirability)
        rows = []
        for p in self.points:
            row = [p] + [human(self.responses[r]["summary"][p]["mean"], units.get(r), 6, suffix=False)
                         for r in responses]
            if has_d:
                row.append(number(self.desirability["summary"][p]["mean"], ".4f"))
            if p in failed:  # no number: the failure in the first column, the rest empty
                row = [p, failed[p].text] + [""] * (len(row) - 2)
            rows.append(row + [number(self.success_rate[p], ".2f")])
        lines = [f"{len(self.scenarios)} held-out flight(s); means over the flights each point flew",
                 table(["point"] + responses + (["D"] if has_d else []) + ["success"], rows), ""]
        if failed:
            lines.append(f"left out of the paired tests, every run failed: {', '.join(failed)}"
                         + ("" if self.compared is not False else "; nothing could be compared"))
        return lines

    def _tests(self) -> list[str]:
        lines = []
        tests = [(r, h) for r, v in self.responses.items() for h in v["tests"]]
        for r, h in tests + [("D", h) for h in self.desirability_tests]:
            t = h.test
            stat = t.note or f"t = {t.t:.4g}, p = {pvalue(t.p_t)}; Wilcoxon p = {pvalue(t.p_wilcoxon)}"
            if t.note and t.p_wilcoxon is not None:
                stat += f"; Wilcoxon p = {pvalue(t.p_wilcoxon)}"
            diff = "" if t.mean_diff is None else f"mean difference {t.mean_diff:+.4g} over {t.n} flights: "
            lines.append(f"{r}: tuned vs {h.against}: {diff}{stat}")
        for lim in (self.limits or {}).values():
            lines.append("; ".join(c["text"] + f" ({p})" for p, c in lim["points"].items()))
        for h in self.desirability_tests:
            if h.tost is not None and h.tost.p is not None:
                lines.append(f"D: tuned vs {h.against}: {h.tost.summary()}")
        return lines

    def _gaps(self) -> list[str]:
        lines, units = [], self.units or {}
        for r, v in self.responses.items():
            g = v["gap"]
            if g:
                where = "inside" if g["inside_pi"] else "outside"
                u = units.get(r)
                lines.append(f"{r}: model predicts {human(g['predicted'], u, 5)} [PI {human(g['pi'][0], u)}, "
                             f"{human(g['pi'][1], u)}] at the tuned point; held-out mean "
                             f"{human(g['heldout_mean'], u, 5)} ({where} the interval)")
        return lines


def validation_result(data) -> ValidationResult:
    """``data`` as a :class:`ValidationResult` (validation.json's mapping, or the result itself)."""
    return data if isinstance(data, ValidationResult) else ValidationResult.from_dict(data)


def validation_line(data) -> str:
    """:meth:`ValidationResult.line` of ``data`` (the result, or validation.json's mapping)."""
    return validation_result(data).line()


def validation_summary(data) -> str:
    """:meth:`ValidationResult.summary` of ``data`` (the result, or validation.json's mapping)."""
    return validation_result(data).summary()
