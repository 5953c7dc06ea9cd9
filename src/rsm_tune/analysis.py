"""Analysis of a whole table of runs: one ModelFit per response.

``analyze_frame`` is the notebook-level entry point; ``analyze_campaign``
reads a campaign's stored runs (scenarios averaged per design point unless
asked otherwise) and returns the same.
"""
from __future__ import annotations

from dataclasses import dataclass, field, replace

import numpy as np
import pandas as pd

from .analysisoptions import AnalysisChanges, AnalysisOptions
from .contracts import RunStatus
from .errors import InputError
from .model import fit
from .noise import NoiseFeatures, conditional, noise_features, noise_summary, poe_fit
from .reference import spreads_by
from .verdicts import model_trust


@dataclass(frozen=True)
class Analysis:
    """Fits by response name, the options they were fitted with, and the campaign's claims checked against
    them."""

    fits: dict
    claims: tuple = ()
    options: AnalysisOptions = AnalysisOptions()
    combined: dict = field(default_factory=dict)  # the features model: response -> its combined-array fit
    noise: NoiseFeatures | None = None  # the features model: the training flights' features as noise factors
    flights: dict = field(default_factory=dict)  # response -> {flight: its model on that flight} (``over``)

    @property
    def alpha(self) -> float:
        """The significance level of every test, and of the lack-of-fit test in each model's verdict."""
        return self.options.alpha

    def to_dict(self) -> dict:
        """analysis.json: each response's fit with its verdict (:func:`rsm_tune.verdicts.model_trust`), the
        options the fits were made with, the claims."""
        out = {"options": self.options.to_dict(), "responses": {}}
        for name, f in self.fits.items():
            d = f.to_dict()
            d["verdict"] = model_trust(f, self.alpha).to_dict()
            out["responses"][name] = d
        if self.claims:
            out["claims"] = [dict(c) for c in self.claims]
        if self.noise is not None:
            out["noise"] = noise_summary(self.combined, self.noise, self.alpha)
        return out

    def flight_fits(self, response: str) -> dict:
        """Flight name -> the model of ``response`` on that training flight: the features model at the
        flight's features, else the flight's own model (:func:`flight_models`); empty when there is none."""
        if self.noise is not None and response in self.combined:
            controls = self.fits[response].factors
            return {name: conditional(self.combined[response], controls, self.noise.coded(z))
                    for name, z in self.noise.values.items()}
        return dict(self.flights.get(response, {}))

    def summary(self) -> str:
        return ("\n\n" + "=" * 78 + "\n\n").join(f.summary() for f in self.fits.values())

    @property
    def warnings(self) -> list[str]:
        return [w for f in self.fits.values() for w in f.warnings]


def analyze_frame(df: pd.DataFrame, factors, responses, options: AnalysisOptions | None = None, *,
                  block=None, run_labels=None, region_radius=None, source="data", bounds: dict | None = None,
                  **changes) -> Analysis:
    """Fit every response of ``df`` with ``options`` (see :func:`rsm_tune.model.fit`; ``bounds`` maps a bounded
    response to its (LO, HI); ``changes`` are fields of :class:`rsm_tune.analysisoptions.AnalysisOptions`
    changed, a notebook's shorthand)."""
    try:
        options = (options or AnalysisOptions()).updated(**changes)
    except InputError as exc:
        raise InputError(f"{source}: {exc}") from None
    unknown = {r for r, _ in options.transforms} - set(responses)
    if unknown:
        raise InputError(f"--transform: no response named '{sorted(unknown)[0]}'")
    fits = {r: fit(df, factors, r, options, block=block, run_labels=run_labels, region_radius=region_radius,
                   source=source, bounds=(bounds or {}).get(r)) for r in responses}
    return Analysis(fits, options=options)


def campaign_table(frame: pd.DataFrame, factor_names, response_names, scenarios: str = "mean",
                   spreads: dict | None = None) -> pd.DataFrame:
    """One row per design run: ok runs only, scenarios averaged (``mean``), kept as rows (``all``) or as a block.

    ``spreads`` (a spread response's name -> the response it is of) adds, with scenarios averaged, each design
    run's SD across its scenarios (the dual response's second surface; :func:`rsm_tune.reference.spreads_by`).
    """
    spreads = spreads or {}
    ok = frame[frame.status == RunStatus.OK].copy()
    for r in list(response_names) + list(spreads.values()):
        if r not in ok.columns:
            ok[r] = np.nan
    means = [r for r in response_names if r not in spreads]
    if scenarios == "mean" and ok["scenario"].nunique() > 1:
        keys = ["std_order", "replicate"]
        agg = ok.groupby(keys, as_index=False).agg({**{f: "first" for f in factor_names},
                                                    **{r: "mean" for r in means}, "run_order": "min"})
        if spreads:
            agg = agg.merge(spreads_by(ok, keys, spreads), on=keys, how="left")
        return agg.sort_values("run_order").reset_index(drop=True)
    return ok.sort_values("run_order").reset_index(drop=True)


def analyze_campaign(spec, frame: pd.DataFrame, changes: AnalysisChanges | None = None,
                     features=None) -> Analysis:
    """Analyse a campaign's stored runs with the options of its ``analysis`` section and responses
    (``spec``: its :class:`rsm_tune.frozen.FrozenSpec`, whose ``analysis_options``), changed by ``changes``.

    ``features`` (training scenario name -> {feature: value}, or a callable that returns them, such as
    :meth:`rsm_tune.runtime.Runtime.flight_features`; called only when needed) are what ``scenarios:
    features`` fits as noise variables (:func:`rsm_tune.noise.analyze_features`)."""
    options = spec.analysis_options.updated(changes)
    scenarios = options.scenarios
    if scenarios == "features":
        feats = features() if callable(features) else features
        return _with_claims(spec, _features_analysis(spec, frame, options, feats or {}))
    responses = spec.response_names if scenarios == "mean" else spec.per_run_names  # a spread needs means
    unknown = {r for r, _ in options.transforms} - set(spec.response_names)
    if unknown:
        raise InputError(f"--transform: no response named '{sorted(unknown)[0]}'")
    options = options.of_responses(responses)
    data = campaign_table(frame, spec.factor_names, responses, scenarios,
                          spec.spreads if scenarios == "mean" else None)
    if data.empty:
        raise InputError(f"{spec.path}: no ok runs to analyse")
    data, block = _blocks(spec, data, scenarios)
    result = analyze_frame(data, spec.factors, responses, options, block=block,
                           run_labels=data["run_order"].to_numpy(), region_radius=spec.region_radius,
                           source=str(spec.path), bounds=spec.bounds)
    if spec.over:
        result = replace(result, flights=flight_models(spec, frame, options, list(spec.over)))
    return _with_claims(spec, result)


def _with_claims(spec, result: Analysis) -> Analysis:
    if spec.spec.claims:
        result = replace(result, claims=tuple(check_claims(result.fits, spec.factors, spec.spec.claims)))
    return result


def _features_analysis(spec, frame: pd.DataFrame, options: AnalysisOptions, features: dict) -> Analysis:
    """The combined-array model (:mod:`rsm_tune.noise`): one row a run, the flights' features as noise
    factors; ``fits`` are the mean models (at the features' mean), with each POE response's."""
    noise = noise_features(features, f"{spec.path}: scenarios")
    responses = [r for r in spec.per_run_names]
    options = options.of_responses(responses)
    data = campaign_table(frame, spec.factor_names, responses, "all")
    if data.empty:
        raise InputError(f"{spec.path}: no ok runs to analyse")
    unknown = sorted(set(data["scenario"]) - set(noise.values))
    if unknown:
        raise InputError(f"{spec.path}: scenario '{unknown[0]}' has runs but no features")
    for f in noise.names:
        data[f] = data["scenario"].map({s: z[f] for s, z in noise.values.items()}).astype(float)
    data, block = _blocks(spec, data, "all")
    radius = spec.region_radius
    combined = {r: fit(data, spec.factors, r, options, block=block, run_labels=data["run_order"].to_numpy(),
                       region_radius=radius, source=str(spec.path), noise=noise.factors) for r in responses}
    zbar = noise.coded(noise.mean)
    fits = {r: conditional(m, spec.factors, zbar, radius) for r, m in combined.items()}
    for name, of in spec.poes.items():
        fits[name] = poe_fit(combined[of], fits[of], noise, name)
    return Analysis(fits, options=options, combined=combined, noise=noise)


def flight_models(spec, frame: pd.DataFrame, options: AnalysisOptions, responses: list[str]) -> dict:
    """Response -> {training flight: the model fitted to that flight's runs alone} (each flight flies the
    whole design): what ``over`` holds a limit on when the flights are averaged (``scenarios: mean``)."""
    ok = frame[frame.status == RunStatus.OK]
    out = {r: {} for r in responses}
    for sc in spec.scenarios:
        data = campaign_table(ok[ok.scenario == sc["name"]], spec.factor_names, responses, "all")
        data, block = _blocks(spec, data, "all")
        for r in responses:
            out[r][sc["name"]] = fit(data, spec.factors, r, options.of_responses([r]), block=block,
                                     region_radius=spec.region_radius,
                                     source=f"{spec.path}: scenario '{sc['name']}'")
    return out


def block_numbers(spec, std_order) -> np.ndarray:
    """Each run's block: 1, or 2 for the runs of an augmentation (their std_order follows the base design's)."""
    n_base = len(spec.base_design)
    return np.where(np.asarray(std_order, dtype=int) > n_base, 2, 1)


def _blocks(spec, data: pd.DataFrame, scenarios: str) -> tuple[pd.DataFrame, str | None]:
    """The block column of the fit: the augmentation's blocks, the scenarios (``scenarios="block"``), both
    (one block per combination), or None."""
    parts = []
    if spec.augmentation is not None:
        data = data.assign(block=block_numbers(spec, data["std_order"]))
        parts.append(data["block"].astype(str))
    if scenarios == "block":
        parts.append(data["scenario"].astype(str))
    if not parts:
        return data, None
    if len(parts) == 1:
        return data, "block" if spec.augmentation is not None else "scenario"
    return data.assign(block_scenario=parts[0] + "/" + parts[1]), "block_scenario"


ZERO_BASE_RTOL = 1e-3
"""A claim's base ``y(from)`` is at or near zero, and no percentage is given, when ``|y(from)|`` is at most this
times the largest ``|y|`` observed for the response."""


def check_claims(fits: dict, factors, claims) -> list[dict]:
    """Each claim with the fitted model's own change of its response (original scale) and whether they agree.

    ``predicted_pct = 100 (y(to) - y(from)) / |y(from)|``, with ``y`` the model's
    back-transformed prediction at the claim's factor value and the other
    factors at ``at`` (actual units) or at their centre: its sign is the sign of
    the change, also for a negative response.  ``agrees`` is true when the
    predicted change (``y(to) - y(from)``) and the stated one have the same sign.
    ``note`` (None when there is nothing to say) flags what makes the claim's
    check weak: a base at or near zero (``|y(from)|`` at most
    :data:`ZERO_BASE_RTOL` times the largest ``|y|`` observed; then
    ``predicted_pct`` is None, as a percentage of it means nothing), and a
    ``from``, ``to`` or ``at`` value outside the range the fitted runs cover in
    that factor (``[low, high]``, or a CCD's axial points beyond), where the
    model extrapolates.
    """
    out = []
    for cl in claims:
        m = fits[cl.response]
        point = {f.name: (f.low + f.high) / 2 for f in factors}
        point.update(cl.at)
        ys = []
        for value in (cl.from_, cl.to):
            point[cl.factor] = value
            ys.append(float(m.predict(dict(point)).mean))
        change = ys[1] - ys[0]
        scale = float(np.abs(m.observed).max())
        near_zero = abs(ys[0]) <= ZERO_BASE_RTOL * scale
        pct = None if near_zero else 100.0 * change / abs(ys[0])
        notes = _outside_runs(m, cl)
        if near_zero:
            notes.insert(0, f"the base y(from) = {ys[0]:.4g} is at or near zero (|y(from)| <= {ZERO_BASE_RTOL:g} x "
                            f"the largest |{cl.response}| observed, {scale:.4g}): no percentage")
        out.append({"response": cl.response, "factor": cl.factor, "from": cl.from_, "to": cl.to, "at": dict(cl.at),
                    "change_pct": cl.change_pct, "source": cl.source, "predicted_from": ys[0],
                    "predicted_to": ys[1], "predicted_pct": pct,
                    "agrees": bool(np.sign(change) == np.sign(cl.change_pct)),
                    "note": "; ".join(notes) or None})
    return out


def _outside_runs(m, cl) -> list[str]:
    """A note for each of the claim's settings outside the range of the fitted runs in its factor."""
    notes = []
    settings = [(cl.factor, "from", cl.from_), (cl.factor, "to", cl.to)] + [(k, f"at.{k}", v) for k, v in cl.at.items()]
    for name, label, value in settings:
        j = m.names.index(name)
        f = m.factors[j]
        lo, hi = (float(f.decode(c)) for c in (m.coded_runs[:, j].min(), m.coded_runs[:, j].max()))
        slack = 1e-9 * (hi - lo)
        if not lo - slack <= value <= hi + slack:
            notes.append(f"{label} = {value:g} lies outside the runs' {name} range [{lo:.6g}, {hi:.6g}]: "
                         f"the model extrapolates")
    return notes
