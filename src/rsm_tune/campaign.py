"""Campaign files: :class:`Campaign` (the loaded campaign), ``load_campaign(path)`` and the run table.

A campaign says which function (``target: "module:function"``) to run at which
design points.  Validation errors become one :class:`InputError` naming the
file and the field.  Relative paths resolve against the campaign file's folder:
``output``, and every string in ``fixed`` or a scenario that names an existing
file or folder there (or whose key ends in ``file``, ``path``, ``dir`` or is
``workshop``).  The campaign's folder is also put on ``sys.path`` when its
target is imported, so a target can live in a module beside the file.  The file's pydantic models are
in :mod:`rsm_tune.campaignspec`; a campaign opened against its output folder, and checked unchanged since
the folder's runs were made, in :mod:`rsm_tune.campaignfolder`.
"""
from __future__ import annotations

from functools import cached_property
from pathlib import Path
from typing import Any

import pandas as pd

from . import runtable
from .analysisoptions import AnalysisOptions
from .campaignspec import CampaignSpec, analysis_scenarios
from .designspec import AugmentSpec  # noqa: F401 - re-exported
from .errors import InputError
from .factors import Factor, category_levels
from .factorspec import RESERVED_NAMES  # noqa: F401 - re-exported
from .frozen import FrozenSpec, check_estimable, checked_features, content_hash, input_marks, named_files
from .makedesign import augment_alpha, axial_block, make_design, optimal_augmentation, region_radius
from .paths import resolve_paths
from .region import parse_constraint
from .responsespec import ResponseSpec
from .specfile import output_dir, read_yaml, validate
from .targets import FEATURES, declared, import_target, seeded, seeding

#: the model orders, lowest first
ORDERS = ("linear", "2fi", "quadratic", "cubic")


class Campaign:
    """A loaded campaign: the validated spec, its file, its folder and its factors."""

    def __init__(self, spec: CampaignSpec, path: Path, raw: dict):
        self.spec = spec
        self.path = path
        self.folder = path.parent
        self.raw = raw
        self.factors = [Factor(f.name, 0.0, len(f.levels) - 1.0, f.symbol or chr(ord("A") + i), f.units,
                               levels=tuple(f.texts)) if f.categorical else
                        Factor(f.name, f.low, f.high, f.symbol or chr(ord("A") + i), f.units, f.allowed())
                        for i, f in enumerate(spec.factors)]
        self.fixed = resolve_paths(spec.fixed, self.folder, f"{path}: fixed")
        self.scenarios = [resolve_paths(s.model_dump(), self.folder, f"{path}: scenarios[{i}]")
                          for i, s in enumerate(spec.scenarios)]
        self.reference = (None if spec.reference is None else
                          resolve_paths(dict(spec.reference), self.folder, f"{path}: reference"))
        #: each categorical factor's levels: text (as the design, the model and the store name them) -> the level
        #: as declared (a number stays a number for the target and in tuned.yaml)
        self.level_values = {f.name: dict(zip(f.texts, f.levels)) for f in spec.factors if f.categorical}

    @property
    def name(self) -> str:
        return self.spec.name

    @property
    def responses(self) -> list[ResponseSpec]:
        return self.spec.responses

    @property
    def factor_names(self) -> list[str]:
        return [f.name for f in self.factors]

    @property
    def numeric_factors(self) -> list[Factor]:
        """The factors that are not categorical (a constraint's, a steepest path's, a contour's axes)."""
        return [f for f in self.factors if not f.categorical]

    @property
    def levels(self) -> dict:
        """Each categorical factor's name -> its number of levels (empty without categorical factors)."""
        return category_levels(self.factors)

    @property
    def response_names(self) -> list[str]:
        return [r.name for r in self.spec.responses]

    @property
    def ratios(self) -> dict[str, str]:
        """Each ratio response's name -> the target's response it divides by the reference's (``ratio_of``)."""
        return {r.name: r.ratio_of for r in self.spec.responses if r.ratio_of}

    @property
    def bounds(self) -> dict[str, tuple]:
        """Each bounded response's name -> (LO, HI): its ``bounds``, and [0, 1] for a ``success`` response of a
        campaign whose fixed ``failure`` is ``record`` (the planner's 0 or 1 a run, so a rate across flights)."""
        out = {r.name: tuple(r.bounds) for r in self.spec.responses if r.bounds}
        if self.spec.fixed.get("failure") == "record" and "success" in self.response_names:
            out.setdefault("success", (0.0, 1.0))
        return out

    def transform_of(self, response) -> str:
        """A response's transform, ``logit`` with its bounds (``logit:LO:HI``, [0, 1] without any)."""
        if response.transform != "logit":
            return response.transform
        lo, hi = self.bounds.get(response.name, (0.0, 1.0))
        return f"logit:{lo!r}:{hi!r}"

    @property
    def spreads(self) -> dict[str, str]:
        """Each spread response's name -> the response whose SD across the scenarios it is (``spread_of``)."""
        return {r.name: r.spread_of for r in self.spec.responses if r.spread_of}

    @property
    def recorded_names(self) -> list[str]:
        """What the target returns and each run stores: the responses that are not derived, then the ones the
        ratios divide (without repeats); the campaign's responses when none is derived."""
        direct = [r.name for r in self.spec.responses if not (r.ratio_of or r.spread_of or r.poe_of)]
        return list(dict.fromkeys(direct + list(self.ratios.values())))

    @property
    def per_run_names(self) -> list[str]:
        """The responses that have a value per run (every response but the spreads and the POEs)."""
        return [n for n in self.response_names if n not in self.spreads and n not in self.poes]

    @property
    def poes(self) -> dict[str, str]:
        """Each POE response's name -> the response whose propagation of error it is (``poe_of``)."""
        return {r.name: r.poe_of for r in self.spec.responses if r.poe_of}

    @property
    def over(self) -> dict[str, object]:
        """Each response whose limits hold on the flights -> ``all`` or the fraction of flights (``over``)."""
        return {r.name: r.over for r in self.spec.responses if r.over != "mean"}

    @property
    def response_units(self) -> dict[str, str]:
        """Response name -> its units (``""`` where none are given)."""
        return {r.name: r.units for r in self.spec.responses}

    def output_dir(self, override: str | None = None) -> Path:
        return output_dir(self.folder, self.spec.output, override, self.path)

    @property
    def augmentation(self):
        """The design's second block (an :class:`AugmentSpec`), or None."""
        return self.spec.design.augment

    @property
    def design_model(self) -> str:
        """The model a design is built for and evaluated against: the analysis model, or ``quadratic`` when
        the fit summary is to suggest one after the runs (``model: suggested``)."""
        return design_model(self.analysis_model)

    @property
    def analysis_model(self) -> str:
        """The model fitted: the analysis section's, raised to ``quadratic`` once the design is augmented
        into a CCD (the purpose of the axial block); a ``cubic`` and ``suggested`` are kept."""
        m, aug = self.spec.analysis.model, self.augmentation
        if aug is not None and aug.to == "optimal":  # the model the runs were added for, where it is higher
            return max(m, aug.model or "quadratic", key=ORDERS.index) if m in ORDERS else m
        return "quadratic" if aug is not None and m in ("linear", "2fi") else m

    @property
    def analysis_options(self) -> AnalysisOptions:
        """How its runs are fitted: the analysis section (with :attr:`analysis_model`; ``average_scenarios:
        false`` keeps each flight a row) and the responses' transforms."""
        a = self.spec.analysis
        return AnalysisOptions(model=self.analysis_model, reduce=a.reduce, alpha=a.alpha, alpha_in=a.alpha_in,
                               alpha_out=a.alpha_out, hierarchy=a.hierarchy, conventions=a.conventions,
                               transforms={r.name: self.transform_of(r) for r in self.spec.responses
                                           if r.transform != "none"},
                               scenarios=analysis_scenarios(self.spec))

    def base_design(self) -> pd.DataFrame:
        """The design of the file's ``design`` section, without a second block (an optimal design's model
        defaults to the analysis section's)."""
        if getattr(self, "_base", None) is None:  # built once: an optimal design's exchange takes a while
            spec = self.spec.design.model_dump(exclude={"augment"})
            if spec["type"] == "optimal" and spec["model"] is None:
                spec["model"] = design_model(self.spec.analysis.model)
            self._base = make_design(self.factors, spec)
        return self._base.copy()

    @property
    def constraints(self) -> list:
        """The design region's linear constraints (:class:`rsm_tune.region.LinearConstraint`), in file order."""
        return [parse_constraint(t, [f.name for f in self.numeric_factors], f"design.constraints[{i}]")
                for i, t in enumerate(self.spec.design.constraints)]

    def design_warnings(self) -> list[str]:
        """What building the design says: a classical design's points moved to a discrete factor's allowed values."""
        if self.spec.design.type == "optimal":
            return []
        moved = self.base_design().attrs.get("moved", [])
        by = {}
        for m in moved:
            by.setdefault(m["factor"], []).append(m)
        return [f"{name}: {len(ms)} design point(s) moved to allowed values (e.g. std order {ms[0]['std_order']}: "
                f"{ms[0]['from']:.6g} -> {ms[0]['to']:.6g}); the design is no longer exactly a {self.spec.design.type}"
                for name, ms in by.items()]

    def augment_alpha(self) -> float | None:
        """The axial distance of the second block (see :func:`rsm_tune.makedesign.augment_alpha`), or None."""
        aug = self.augmentation
        if aug is None or aug.to != "ccd":
            return None
        base = self.base_design()
        corners = int((base["point_type"] == "factorial").sum())
        centre = int((base["point_type"] == "center").sum())
        return augment_alpha(len(self.factors), corners, aug.alpha, centre, aug.center)

    def design(self) -> pd.DataFrame:
        """The design points in standard order; an augmented design has a ``block`` column (1, then 2)."""
        base = self.base_design()
        aug = self.augmentation
        if aug is None:
            return base
        if aug.to == "optimal":
            if getattr(self, "_added", None) is None:  # built once: the exchange takes a while
                self._added = optimal_augmentation(self.factors, base, self.constraints, aug.model or "quadratic",
                                                   aug.runs, self.spec.design.seed if aug.seed is None else aug.seed)
            second = self._added.copy()
        else:
            second = axial_block(self.factors, self.augment_alpha(), aug.center)
        second["std_order"] += len(base)
        return pd.concat([base.assign(block=1), second.assign(block=2)], ignore_index=True)

    def region_radius(self) -> float | None:
        """The coded radius of a spherical design region, or None (the cube; always with categorical factors,
        whose level index is no coordinate of a sphere); see :func:`region_radius`."""
        if self.levels:
            return None
        aug = self.augmentation
        if aug is not None and aug.to == "ccd":
            return self.augment_alpha() if aug.alpha in ("rotatable", "spherical") else None
        return region_radius(self.spec.design.model_dump(), len(self.factors))

    @property
    def limits(self) -> dict[str, tuple]:
        """Each factor's hard limits ``(min, max)`` (None where not declared)."""
        return {f.name: (f.min_, f.max_) for f in self.spec.factors}

    def with_augmentation(self, augment: dict) -> "Campaign":
        """This campaign with ``augment`` ({to, alpha, center} or {to: optimal, runs, model, seed}) as its
        design's second block."""
        raw = dict(self.raw)
        raw["design"] = {**(raw.get("design") or {}), "augment": dict(augment)}
        return parse_campaign(raw, self.path, check_target=False)

    def content_hash(self) -> str:
        """Hash of what the runs depend on (:func:`rsm_tune.frozen.content_hash`)."""
        return content_hash(self.frozen)

    @property
    def uses_features(self) -> bool:
        """Whether the analysis reads the flights' features: the features model (``analysis.scenarios:
        features``, or ``--scenarios features``), a POE, a schedule, or a scenario that gives its own."""
        return (analysis_scenarios(self.spec) == "features" or any(r.poe_of for r in self.spec.responses)
                or bool(self.spec.optimize and self.spec.optimize.schedule)
                or any(sc.get(FEATURES) is not None for sc in self.scenarios))

    def flight_features(self, scenarios: list[dict] | None = None, where: str = "scenarios") -> dict[str, dict]:
        """Scenario name -> its features, for the training scenarios or ``scenarios`` (held-out flights)
        (:func:`rsm_tune.frozen.checked_features`); computed once per scenario (kept on the campaign)."""
        cache = self.__dict__.setdefault("_features", {})
        return checked_features(self.frozen, self.import_target, self.scenarios if scenarios is None else scenarios,
                                where, cache)

    def named_files(self) -> list[str]:
        """The files that ``fixed`` and the scenarios name (:func:`rsm_tune.frozen.named_files`)."""
        return named_files(self.frozen)

    def input_marks(self) -> dict[str, str]:
        """Each input file that ``fixed`` and the scenarios name, with its digest
        (:func:`rsm_tune.frozen.input_marks`)."""
        return input_marks(self.frozen)

    @cached_property
    def frozen(self) -> FrozenSpec:
        """This campaign's parts as plain values (:class:`rsm_tune.frozen.FrozenSpec`), what the modules
        below the loops receive; computed once."""
        names = ("spec", "path", "folder", "raw", "name", "factors", "factor_names", "numeric_factors", "levels",
                 "level_values", "limits", "fixed", "scenarios", "reference", "responses", "response_names",
                 "ratios", "bounds", "spreads", "poes", "over", "recorded_names", "per_run_names",
                 "response_units", "augmentation", "design_model", "analysis_model", "analysis_options",
                 "constraints", "uses_features")
        return FrozenSpec(**{n: getattr(self, n) for n in names},
                          transforms={r.name: self.transform_of(r) for r in self.responses},
                          design=self.design(),
                          base_design=self.base_design(), region_radius=self.region_radius(),
                          design_warnings=self.design_warnings())

    def to_dict(self) -> dict:
        return self.spec.model_dump(mode="json")

    def import_target(self):
        return import_target(self.spec.target, self.folder, f"{self.path}: target")

    def seed_hook(self):
        """The target's ``seeded`` hook (see :mod:`rsm_tune.targets`), or None (also when the target does
        not import: ``rsm-tune design`` shows a design without importing it); looked up once."""
        if not hasattr(self, "_seed_hook"):
            try:
                self._seed_hook = seeding(self.import_target())
            except InputError:
                self._seed_hook = None
        return self._seed_hook

    def declared(self, values: dict) -> dict:
        """``values`` with each categorical factor's level (its text) as the campaign declared it."""
        return declared(self.level_values, values)

    def seeded(self, params: dict, identity) -> dict:
        """A run's ``params`` (its levels as declared, :meth:`declared`) with its seed, where the target is random
        (see :mod:`rsm_tune.targets`)."""
        return seeded(self.seed_hook(), self.declared(params), self.spec.design.seed, identity)


def parse_campaign(data: Any, path: Path, check_target: bool = True) -> Campaign:
    """Validate a campaign mapping read from ``path``: its fields, its design for its model
    (:func:`rsm_tune.frozen.check_estimable`) and, with ``check_target``, its target's import."""
    c = Campaign(validate(CampaignSpec, data, path), path, data)
    try:
        frozen = c.frozen  # the design is built here
    except InputError as exc:
        raise InputError(f"{c.path}: {exc}") from None
    check_estimable(frozen)
    if check_target:
        import_target(frozen.spec.target, frozen.folder, f"{frozen.path}: target")
    return c


def load_campaign(path: str | Path, check_target: bool = True) -> Campaign:
    """Load and validate a campaign file.

    Parameters
    ----------
    path : str or Path
    check_target : bool
        Import the target to check that it exists and is callable.

    Returns
    -------
    Campaign

    Raises
    ------
    InputError
        Naming the file and the field.
    """
    path = Path(path).resolve() if Path(path).exists() else Path(path)
    return parse_campaign(read_yaml(path), path, check_target)


def design_model(model: str) -> str:
    """``model``, or ``quadratic`` for ``suggested`` (the order an RSM design is built for)."""
    return "quadratic" if model == "suggested" else model


def ordered_points(c: Campaign, design: pd.DataFrame, seed: int) -> pd.DataFrame:
    """:func:`rsm_tune.runtable.ordered_points` of the campaign's frozen spec."""
    return runtable.ordered_points(c.frozen, design, seed)


def run_points(c: Campaign) -> pd.DataFrame:
    """:func:`rsm_tune.runtable.run_points` of the campaign's frozen spec."""
    return runtable.run_points(c.frozen)


def build_runs(c: Campaign) -> pd.DataFrame:
    """The run table (:func:`rsm_tune.runtable.build_runs`), each run seeded by the target's hook."""
    return runtable.build_runs(c.frozen, c.seed_hook())

