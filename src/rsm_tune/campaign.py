"""Campaign files: pydantic models, ``load_campaign(path)`` and the run table.

A campaign says which function (``target: "module:function"``) to run at which
design points.  Validation errors become one :class:`InputError` naming the
file and the field.  Relative paths resolve against the campaign file's folder:
``output``, and every string in ``fixed`` or a scenario that names an existing
file or folder there (or whose key ends in ``file``, ``path``, ``dir`` or is
``workshop``).  The campaign's folder is also put on ``sys.path`` when its
target is imported, so a target can live in a module beside the file.
"""
from __future__ import annotations

import math
from pathlib import Path
from typing import Any, Literal, Optional, Union

import numpy as np
import pandas as pd
from pydantic import BaseModel, ConfigDict, Field, field_validator, model_validator

from .design import ALPHAS, Factor, design_size, make_design, randomized_order
from .errors import InputError
from .goals import GoalKind, parse_goal
from .paths import digest, fingerprint, resolve_paths
from .specfile import RunSections, Strict, output_dir, read_yaml, validate
from .store import Store
from .targets import import_target, target_params
from .terms import aliased_terms, design_matrix, model_terms
from .transforms import parse_transform
from .validation import ValidationSpec

#: column names of the run table and the model's own words: no factor or response may take them
RESERVED_NAMES = {"run_id", "std_order", "run_order", "point_type", "replicate", "scenario", "status", "error",
                  "params", "kind", "arm", "key", "coded", "actual", "responses", "started", "finished",
                  "duration", "duration_s", "worker", "attempts", "block", "Intercept"}


def _check_name(v: str) -> str:
    if not v or v != v.strip():
        raise ValueError(f"name {v!r}: must be non-empty, without leading or trailing spaces")
    bad = [c for c in (":", "^", "\0") if c in v]
    if bad:
        raise ValueError(f"name {v!r}: '{bad[0]}' is reserved (model terms are written x:y and x^2)")
    if v in RESERVED_NAMES or v.endswith("_coded"):
        raise ValueError(f"name {v!r} is reserved (a run-table column); choose another")
    return v


def _finite(v, what: str = "value"):
    if v is not None and not math.isfinite(v):
        raise ValueError(f"{what} must be a finite number, got {v}")
    return v


class FactorSpec(Strict):
    name: str
    low: float
    high: float
    symbol: str = ""
    units: str = ""

    _name = field_validator("name")(classmethod(lambda cls, v: _check_name(v)))

    @model_validator(mode="after")
    def _ordered(self):
        _finite(self.low, "low")
        _finite(self.high, "high")
        if self.low >= self.high:
            raise ValueError(f"low >= high ({self.low:g} >= {self.high:g})")
        return self


class DesignSpec(Strict):
    type: Literal["ccd", "bbd", "factorial"] = "ccd"
    alpha: Union[float, str] = "rotatable"
    center: Optional[Union[int, tuple[int, int]]] = None  # default: ccd 6, bbd 3, factorial 0
    levels: Literal[2, 3] = 2
    randomize: bool = True
    seed: int = 0

    @field_validator("alpha", mode="before")
    @classmethod
    def _alpha(cls, v):
        if isinstance(v, bool) or not isinstance(v, (int, float, str)):
            raise ValueError(f"a number or one of {', '.join(ALPHAS)}, got {v!r}")
        if isinstance(v, str) and v not in ALPHAS:
            raise ValueError(f"unknown alpha '{v}' (known: {', '.join(ALPHAS)} or a number)")
        if not isinstance(v, str) and not (math.isfinite(v) and v > 0):
            raise ValueError(f"must be a positive finite number, got {v}")
        return v

    @field_validator("center", mode="before")
    @classmethod
    def _center(cls, v):
        values = v if isinstance(v, (list, tuple)) else [v]
        if v is not None and any(isinstance(n, bool) or not isinstance(n, int) or n < 0 for n in values):
            raise ValueError(f"a whole number of centre points (0 or more), or a pair of them; got {v!r}")
        if isinstance(v, (list, tuple)) and len(v) != 2:
            raise ValueError(f"a number or a pair [factorial, axial]; got {v!r}")
        return v


class ResponseSpec(Strict):
    name: str
    symbol: str = ""
    units: str = ""
    goal: GoalKind = "none"
    target: Optional[float] = None
    lower: Optional[float] = None
    upper: Optional[float] = None
    weight: float = Field(default=1.0, ge=0.1, le=10)
    lower_weight: Optional[float] = Field(default=None, ge=0.1, le=10)
    upper_weight: Optional[float] = Field(default=None, ge=0.1, le=10)
    importance: int = Field(default=3, ge=1, le=5)
    transform: str = "none"

    _name = field_validator("name")(classmethod(lambda cls, v: _check_name(v)))

    @model_validator(mode="after")
    def _goal(self):
        for what in ("target", "lower", "upper"):
            _finite(getattr(self, what), what)
        if self.lower is not None and self.upper is not None and self.lower >= self.upper:
            raise ValueError(f"lower limit {self.lower:g} must be below upper limit {self.upper:g}")
        if self.goal == "target":
            if self.target is None:
                raise ValueError("a target goal needs a target value")
            if (self.lower is not None and self.target <= self.lower) or (
                    self.upper is not None and self.target >= self.upper):
                lims = ", ".join("observed" if v is None else f"{v:g}" for v in (self.lower, self.upper))
                raise ValueError(f"target {self.target:g} lies outside its limits [{lims}]")
        if self.goal == "in_range" and (self.lower is None or self.upper is None):
            raise ValueError("an in_range goal needs both lower and upper")
        try:
            parse_transform(self.transform)
        except InputError as exc:
            raise ValueError(str(exc).removeprefix("transform: ")) from None
        return self


class AnalysisSpec(Strict):
    model: Literal["linear", "2fi", "quadratic", "cubic"] = "quadratic"
    reduce: Literal["none", "backward", "forward", "stepwise"] = "none"
    alpha: float = Field(default=0.05, gt=0, lt=1)
    alpha_in: Optional[float] = Field(default=None, gt=0, lt=1)
    alpha_out: Optional[float] = Field(default=None, gt=0, lt=1)
    hierarchy: bool = True
    average_scenarios: bool = True


class OptimizeSpec(Strict):
    starts: int = Field(default=20, ge=0, le=10_000)
    seed: int = 0
    region: Literal["cube", "sphere", "auto"] = "auto"
    ranges: dict[str, tuple[float, float]] = Field(default_factory=dict)
    fixed: dict[str, float] = Field(default_factory=dict)
    goals: dict[str, str] = Field(default_factory=dict)

    @model_validator(mode="after")
    def _limits(self):
        for k, (a, b) in self.ranges.items():
            _finite(a, f"ranges.{k}")
            _finite(b, f"ranges.{k}")
            if a >= b:
                raise ValueError(f"ranges.{k}: low {a:g} must be below high {b:g}")
        for k, v in self.fixed.items():
            _finite(v, f"fixed.{k}")
        for k, v in self.goals.items():
            try:
                parse_goal(v, k)
            except InputError as exc:
                raise ValueError(f"goals.{k}: {str(exc).split(': ', 2)[-1]}") from None
        return self


class ClaimSpec(Strict):
    """A stated effect to check the fitted model against: ``response`` changes by ``change_pct`` percent
    when ``factor`` goes from ``from`` to ``to`` (actual units), other factors at ``at`` or their centre."""

    model_config = ConfigDict(extra="forbid", populate_by_name=True)
    response: str
    factor: str
    from_: float = Field(alias="from", allow_inf_nan=False)
    to: float = Field(allow_inf_nan=False)
    at: dict[str, float] = Field(default_factory=dict)
    change_pct: float = Field(allow_inf_nan=False)
    source: str = ""


class ConfirmSpec(Strict):
    runs: int = Field(default=3, ge=1, le=10_000)


class ScenarioSpec(BaseModel):
    model_config = ConfigDict(extra="allow")
    name: str


class CampaignSpec(RunSections):
    name: str
    target: str
    description: str = ""
    fixed: dict[str, Any] = Field(default_factory=dict)
    factors: list[FactorSpec] = Field(min_length=1)
    design: DesignSpec = Field(default_factory=DesignSpec)
    replicates: int = Field(default=1, ge=1)
    scenarios: list[ScenarioSpec] = Field(default_factory=list)
    responses: list[ResponseSpec] = Field(min_length=1)
    analysis: AnalysisSpec = Field(default_factory=AnalysisSpec)
    optimize: Optional[OptimizeSpec] = None
    confirm: Optional[ConfirmSpec] = None
    claims: list[ClaimSpec] = Field(default_factory=list)
    validation: Optional[ValidationSpec] = None
    output: str = "output"

    @model_validator(mode="after")
    def _unique(self):
        for label, items in (("factors", self.factors), ("responses", self.responses),
                             ("scenarios", self.scenarios)):
            seen = set()
            for i, it in enumerate(items):
                if it.name in seen:
                    raise ValueError(f"{label}[{i}]: duplicate name '{it.name}'")
                seen.add(it.name)
        clash = {f.name for f in self.factors} & {r.name for r in self.responses}
        if clash:
            raise ValueError(f"responses: '{sorted(clash)[0]}' is also a factor name")
        if ":" not in self.target:
            raise ValueError("target: must be 'module:function'")
        if self.optimize:
            names, responses = {f.name for f in self.factors}, {r.name for r in self.responses}
            for label, keys, known in (("ranges", self.optimize.ranges, names), ("fixed", self.optimize.fixed, names),
                                       ("goals", self.optimize.goals, responses)):
                for k in keys:
                    if k not in known:
                        raise ValueError(f"optimize.{label}: unknown {'response' if label == 'goals' else 'factor'} "
                                         f"'{k}' (known: {', '.join(sorted(known))})")
            for k, (a, b) in self.optimize.ranges.items():
                f = next(f for f in self.factors if f.name == k)
                if b < f.low or a > f.high:
                    raise ValueError(f"optimize.ranges.{k}: [{a:g}, {b:g}] lies outside the factor's "
                                     f"[{f.low:g}, {f.high:g}]")
        names, responses = {f.name for f in self.factors}, {r.name for r in self.responses}
        for i, cl in enumerate(self.claims):
            where = f"claims[{i}]"
            if cl.response not in responses:
                raise ValueError(f"{where}.response: unknown response '{cl.response}'")
            for k in [cl.factor, *cl.at]:
                if k not in names:
                    raise ValueError(f"{where}: unknown factor '{k}' (known: {', '.join(sorted(names))})")
            if cl.from_ == cl.to:
                raise ValueError(f"{where}: from and to are the same ({cl.to:g})")
        n = design_size(self.design.type, len(self.factors), self.design.levels, self.design.center)
        total = n * self.replicates * max(1, len(self.scenarios))
        if total > self.max_runs:
            raise ValueError(f"design: {total:,} runs exceed max_runs = {self.max_runs:,} (a {self.design.type} "
                             f"design in {len(self.factors)} factors, x {self.replicates} replicate(s) x "
                             f"{max(1, len(self.scenarios))} scenario(s)); raise max_runs to allow it")
        return self


class Campaign:
    """A loaded campaign: the validated spec, its file, its folder and its factors."""

    def __init__(self, spec: CampaignSpec, path: Path, raw: dict):
        self.spec = spec
        self.path = path
        self.folder = path.parent
        self.raw = raw
        self.factors = [Factor(f.name, f.low, f.high, f.symbol or chr(ord("A") + i), f.units)
                        for i, f in enumerate(spec.factors)]
        self.fixed = resolve_paths(spec.fixed, self.folder)
        self.scenarios = [resolve_paths(s.model_dump(), self.folder) for s in spec.scenarios]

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
    def response_names(self) -> list[str]:
        return [r.name for r in self.spec.responses]

    def output_dir(self, override: str | None = None) -> Path:
        return output_dir(self.folder, self.spec.output, override, self.path)

    def design(self) -> pd.DataFrame:
        return make_design(self.factors, self.spec.design.model_dump())

    def content_hash(self) -> str:
        """Hash of what the runs depend on: target, fixed, factors, design, replicates, scenarios, responses.

        Files named in ``fixed`` or a scenario enter by their content and
        folders by their path relative to the campaign file (see
        :func:`rsm_tune.paths.fingerprint`), so the hash does not depend on
        where the checkout lives, and a changed workshop changes it.
        """
        s = self.spec
        keep = {"target": s.target, "fixed": fingerprint(self.fixed, self.folder),
                "factors": [f.model_dump() for f in s.factors],
                "design": s.design.model_dump(), "replicates": s.replicates,
                "scenarios": [fingerprint(sc, self.folder) for sc in self.scenarios],
                "responses": sorted(r.name for r in s.responses)}
        return digest(keep)

    def to_dict(self) -> dict:
        return self.spec.model_dump(mode="json")

    def import_target(self):
        return import_target(self.spec.target, self.folder, f"{self.path}: target")


def parse_campaign(data: Any, path: Path, check_target: bool = True) -> Campaign:
    """Validate a campaign mapping read from ``path``."""
    spec = validate(CampaignSpec, data, path)
    c = Campaign(spec, path, data)
    _check_model_estimable(c)
    if check_target:
        c.import_target()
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


def _check_model_estimable(c: Campaign) -> None:
    try:
        design = c.design()
    except InputError as exc:
        raise InputError(f"{c.path}: {exc}") from None
    names = c.factor_names
    terms = model_terms(names, c.spec.analysis.model)
    coded = design[[f"{n}_coded" for n in names]].to_numpy()
    distinct = len(np.unique(coded.round(9), axis=0))
    if distinct < len(terms):
        raise InputError(f"{c.path}: design: {distinct} distinct design points are too few for the "
                         f"{c.spec.analysis.model} model, which needs at least {len(terms)}")
    bad = aliased_terms(design_matrix(coded, terms, names), terms)
    if bad:
        raise InputError(f"{c.path}: design: cannot estimate the {c.spec.analysis.model} model; "
                         f"aliased terms: {', '.join(bad)}")


def build_runs(c: Campaign) -> pd.DataFrame:
    """The run table: design point x replicate x scenario, with run order and params.

    Runs (points x replicates) are shuffled together with the design seed when
    ``randomize`` is on; a point's scenarios run one after another.
    """
    design = c.design()
    reps = c.spec.replicates
    block = pd.concat([design.assign(replicate=r + 1) for r in range(reps)], ignore_index=True)
    block["point_order"] = randomized_order(len(block), c.spec.design.randomize, c.spec.design.seed)
    block = block.sort_values("point_order", kind="stable").reset_index(drop=True)
    scenarios = c.scenarios or [{"name": ""}]
    rows = []
    for _, pt in block.iterrows():
        for sc in scenarios:
            row = {"std_order": int(pt["std_order"]), "point_type": pt["point_type"],
                   "replicate": int(pt["replicate"]), "scenario": sc["name"]}
            for f in c.factors:
                row[f.name] = float(pt[f.name])
                row[f"{f.name}_coded"] = float(pt[f"{f.name}_coded"])
            row["params"] = target_params(c.fixed, sc, {f.name: float(pt[f.name]) for f in c.factors})
            rows.append(row)
    runs = pd.DataFrame(rows)
    runs.insert(0, "run_order", np.arange(1, len(runs) + 1))
    runs.insert(0, "run_id", np.arange(1, len(runs) + 1))
    return runs


def load_stored_campaign(folder: str | Path) -> Campaign:
    """The campaign a run store was made for (its file re-read if it still exists)."""
    folder = Path(folder)
    if not (folder / "runs.sqlite").exists():
        raise InputError(f"{folder}: no runs.sqlite here (not a campaign output folder)")
    with Store(folder) as store:
        meta = store.get_meta("campaign")
    if not meta or not isinstance(meta, dict) or "spec" not in meta:
        raise InputError(f"{folder}/runs.sqlite: no campaign recorded")
    if meta.get("kind") in ("comparison", "tuners"):
        raise InputError(f"{folder}: a {meta['kind']} folder, not a campaign's (use rsm-tune "
                         f"{'compare' if meta['kind'] == 'comparison' else 'tuners'})")
    path = Path(meta.get("path", "campaign.yaml"))
    return parse_campaign(meta["spec"], path if path.is_absolute() else (folder / path).resolve(), check_target=False)
