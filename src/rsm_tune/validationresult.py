"""A held-out validation's result, :class:`ValidationResult`: validation.json is its ``to_dict()``, and its
docstring lists that file's keys; its one line and its text tables.
"""
from __future__ import annotations

from dataclasses import dataclass

from .records import Shaped
from .summary import human, number, pvalue, table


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
        max}}, "tests": [...], "gap": {...} or None}``: a test is ``{"against", n, mean_diff, t, p_t, w,
        p_wilcoxon, note, ci95, sd_diff, effect_size, power, n_needed}`` of tuned against that point
        (:func:`rsm_tune.pairedtests.paired_test`); the gap ``{predicted, pi, heldout_mean, gap, gap_pct, inside_pi}``.
    failed : dict
        Point -> ``{"runs", "error", "text"}`` for each point whose every held-out run failed.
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

    @classmethod
    def from_dict(cls, data: dict) -> "ValidationResult":
        """The result of validation.json's content (its :meth:`to_dict`)."""
        return cls(**{k: data.get(k) for k in cls.KEYS})

    def to_dict(self) -> dict:
        return {k: getattr(self, k) for k in self.KEYS if getattr(self, k) is not None}

    def line(self) -> str:
        """One line: each point's held-out desirability (or, without goals, its mean of the first response)."""
        failed = self.failed or {}

        def said(p, value):
            return f"{p} failed ({failed[p]['runs']} of {failed[p]['runs']} runs)" if p in failed else f"{p} {value}"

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
                row = [p, failed[p]["text"]] + [""] * (len(row) - 2)
            rows.append(row + [number(self.success_rate[p], ".2f")])
        lines = [f"{len(self.scenarios)} held-out flight(s); means over the flights each point flew",
                 table(["point"] + responses + (["D"] if has_d else []) + ["success"], rows), ""]
        if failed:
            lines.append(f"left out of the paired tests, every run failed: {', '.join(failed)}"
                         + ("" if self.compared is not False else "; nothing could be compared"))
        return lines

    def _tests(self) -> list[str]:
        lines = []
        tests = [(r, t) for r, v in self.responses.items() for t in v["tests"]]
        d_tests = (self.desirability or {}).get("tests", [])
        for r, t in tests + [("D", t) for t in d_tests]:
            stat = t["note"] or f"t = {t['t']:.4g}, p = {pvalue(t['p_t'])}; Wilcoxon p = {pvalue(t['p_wilcoxon'])}"
            if t["note"] and t["p_wilcoxon"] is not None:
                stat += f"; Wilcoxon p = {pvalue(t['p_wilcoxon'])}"
            diff = "" if t["mean_diff"] is None else f"mean difference {t['mean_diff']:+.4g} over {t['n']} flights: "
            lines.append(f"{r}: tuned vs {t['against']}: {diff}{stat}")
        for lim in (self.limits or {}).values():
            lines.append("; ".join(c["text"] + f" ({p})" for p, c in lim["points"].items()))
        for t in d_tests:
            tost = t.get("tost")
            if tost and tost["p"] is not None:
                said = "equivalent" if tost["equivalent"] else "not shown equivalent"
                lines.append(f"D: tuned vs {t['against']}: TOST within ±{tost['margin']:g}: p = {pvalue(tost['p'])} "
                             f"({said})")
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
