"""analysis.json read back as typed results: :class:`StoredAnalysis` (the file) and :class:`StoredFit` (one
response's entry, :meth:`rsm_tune.modelfit.ModelFit.to_dict` with its verdict).

The report (:mod:`rsm_tune.report.render`) reads a campaign's analysis from the file, not from the fits (their
memory is given back before the figures are drawn); these classes name the file's keys in one place, and
their ``to_dict()`` is the file's content again, key for key, so that what is handed on to the figures (whose
inputs hashes are of that JSON) is what was stored.
"""
from __future__ import annotations

from dataclasses import dataclass

from .modelfit import Curvature, FitStatistics, LackOfFit
from .records import Shaped
from .stationary import StationaryPoint
from .transforms import BoxCox
from .verdicts import Verdict

#: the keys of one response's entry in analysis.json, in their order; :data:`OPTIONAL` are absent when None
KEYS = ("model", "transform", "clipped_to", "terms", "removed_terms", "reduction_steps", "anova", "lack_of_fit",
        "lack_of_fit_note", "curvature", "grouped_anova", "fit_summary", "model_requested", "conventions", "fit",
        "flags", "equation_coded", "equation_actual", "coefficients_actual", "stationary_point", "box_cox",
        "diagnostics", "warnings", "verdict")
OPTIONAL = frozenset({"clipped_to", "curvature", "fit_summary", "model_requested", "verdict"})


def _stationary(data: dict | None) -> StationaryPoint | None:
    if data is None:
        return None
    return StationaryPoint(**{**data, "eigenvalues": tuple(data["eigenvalues"]),
                              "eigenvectors": tuple(data.get("eigenvectors") or ())})


@dataclass(frozen=True, eq=False)
class StoredFit(Shaped):
    """One response's model as analysis.json holds it: its :meth:`to_dict` is that entry, these keys in this order.

    Attributes
    ----------
    model, transform : str
        The model order fitted and the response's transform.
    terms, anova, diagnostics : list of dict
        The coefficients' rows (``term``, ``coef``, ``std_err``, ``t``, ``p``, ``ci_low``, ``ci_high``,
        ``vif``), the ANOVA's rows (``source``, ``ss``, ``df``, ``ms``, ``f``, ``p``) and each run's diagnostics.
    removed_terms, reduction_steps, grouped_anova, flags, warnings : list
    lack_of_fit : LackOfFit or None
    lack_of_fit_note : str or None
    conventions : str
    fit : FitStatistics
    equation_coded, equation_actual : str
    coefficients_actual : dict
    stationary_point : StationaryPoint or None
    box_cox : BoxCox or None
    clipped_to : list, optional
        The response's bounds, for a bounded response.
    curvature : Curvature, optional
        A first-order model of a two-level design with centre points.
    fit_summary : list of dict, optional
    model_requested : str, optional
        The model asked for, where another was fitted (``suggested``).
    verdict : Verdict, optional
        Whether to trust the model (analysis.json has it; ``rsm-tune analyze --format json`` has not).

    An optional key is absent from the JSON when None here.
    """

    model: str
    transform: str
    terms: list
    removed_terms: list
    reduction_steps: list
    anova: list
    lack_of_fit: LackOfFit | None
    lack_of_fit_note: str | None
    grouped_anova: list
    conventions: str
    fit: FitStatistics
    flags: list
    equation_coded: str
    equation_actual: str
    coefficients_actual: dict
    stationary_point: StationaryPoint | None
    box_cox: BoxCox | None
    diagnostics: list
    warnings: list
    clipped_to: list | None = None
    curvature: Curvature | None = None
    fit_summary: list | None = None
    model_requested: str | None = None
    verdict: Verdict | None = None

    @classmethod
    def from_dict(cls, data: dict) -> "StoredFit":
        """The model of one response's entry of analysis.json (its :meth:`to_dict`)."""
        typed = {"lack_of_fit": LackOfFit(**data["lack_of_fit"]) if data.get("lack_of_fit") else None,
                 "curvature": Curvature(**data["curvature"]) if data.get("curvature") else None,
                 "fit": FitStatistics(**data["fit"]),
                 "stationary_point": _stationary(data.get("stationary_point")),
                 "box_cox": BoxCox.from_dict(data["box_cox"]) if data.get("box_cox") else None,
                 "verdict": Verdict.from_dict(data["verdict"]) if data.get("verdict") else None}
        return cls(**{k: typed[k] if k in typed else data.get(k) for k in KEYS})

    def to_dict(self) -> dict:
        out = {}
        for k in KEYS:
            v = getattr(self, k)
            if v is None and k in OPTIONAL:
                continue
            out[k] = v.to_dict() if hasattr(v, "to_dict") else v
        return out

    @property
    def perfect(self) -> bool:
        """A perfect fit: no residual, so no test of the model."""
        return bool(self.fit.perfect_fit)

    def summary(self) -> str:
        """``quadratic model (log): adjusted R² 0.912, predicted R² 0.845; use`` (the verdict where it has one)."""
        f = self.fit
        words = f"{self.model} model" + (f" ({self.transform})" if self.transform != "none" else "")
        r2 = "" if f.adj_r2 is None else f": adjusted R² {f.adj_r2:.3g}" + (
            "" if f.pred_r2 is None else f", predicted R² {f.pred_r2:.3g}")
        return words + r2 + ("" if self.verdict is None else f"; {self.verdict.summary()}")


@dataclass(frozen=True, eq=False)
class StoredAnalysis(Shaped):
    """analysis.json read back (:meth:`rsm_tune.analysis.Analysis.to_dict`): its :meth:`to_dict` is the file's
    content, these keys in this order.

    Attributes
    ----------
    options : dict
        The options the fits were made with (:meth:`rsm_tune.analysisoptions.AnalysisOptions.to_dict`).
    responses : dict
        Response -> its :class:`StoredFit`.
    claims : list of dict, optional
        The campaign's claims checked against the fits.
    noise : dict, optional
        The features model's summary (:func:`rsm_tune.noise.noise_summary`).

    An optional key is absent from the JSON when None here.
    """

    options: dict
    responses: dict
    claims: list | None = None
    noise: dict | None = None

    @classmethod
    def from_dict(cls, data: dict) -> "StoredAnalysis":
        """The analysis of analysis.json's content."""
        return cls(data.get("options") or {}, {r: StoredFit.from_dict(v) for r, v in data["responses"].items()},
                   data.get("claims"), data.get("noise"))

    def to_dict(self) -> dict:
        out = {"options": self.options, "responses": {r: f.to_dict() for r, f in self.responses.items()}}
        if self.claims is not None:
            out["claims"] = self.claims
        if self.noise is not None:
            out["noise"] = self.noise
        return out

    @property
    def alpha(self) -> float | None:
        """The significance level the models were fitted at (None when the file does not say)."""
        return self.options.get("alpha")

    def summary(self) -> str:
        """One line a response: its name and :meth:`StoredFit.summary`."""
        return "\n".join(f"{r}: {f.summary()}" for r, f in self.responses.items())


def stored_analysis(data) -> StoredAnalysis | None:
    """``data`` as a :class:`StoredAnalysis` (analysis.json's mapping, the result itself, or None for none or an
    empty mapping)."""
    if isinstance(data, StoredAnalysis):
        return data
    return StoredAnalysis.from_dict(data) if data else None
