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

import os
from pathlib import Path
from typing import Any, Literal, Optional, Union

import numpy as np
import pandas as pd
import yaml
from pydantic import BaseModel, ConfigDict, Field, ValidationError, field_validator, model_validator

from .design import ALPHAS, Factor, make_design, randomized_order
from .errors import InputError
from .paths import digest, fingerprint, resolve_paths
from .targets import import_target
from .terms import aliased_terms, design_matrix, model_terms

Goal = Literal["minimize", "maximize", "target", "in_range", "none"]


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid")


class FactorSpec(_Strict):
    name: str
    low: float
    high: float
    symbol: str = ""
    units: str = ""

    @model_validator(mode="after")
    def _ordered(self):
        if self.low >= self.high:
            raise ValueError(f"low >= high ({self.low:g} >= {self.high:g})")
        return self


class DesignSpec(_Strict):
    type: Literal["ccd", "bbd", "factorial"] = "ccd"
    alpha: Union[float, str] = "rotatable"
    center: Optional[Union[int, tuple[int, int]]] = None  # default: ccd 6, bbd 3, factorial 0
    levels: Literal[2, 3] = 2
    randomize: bool = True
    seed: int = 0

    @field_validator("alpha")
    @classmethod
    def _alpha(cls, v):
        if isinstance(v, str) and v not in ALPHAS:
            raise ValueError(f"unknown alpha '{v}' (known: {', '.join(ALPHAS)} or a number)")
        if not isinstance(v, str) and v <= 0:
            raise ValueError("must be positive")
        return v


class ResponseSpec(_Strict):
    name: str
    symbol: str = ""
    units: str = ""
    goal: Goal = "none"
    target: Optional[float] = None
    lower: Optional[float] = None
    upper: Optional[float] = None
    weight: float = Field(default=1.0, ge=0.1, le=10)
    lower_weight: Optional[float] = Field(default=None, ge=0.1, le=10)
    upper_weight: Optional[float] = Field(default=None, ge=0.1, le=10)
    importance: int = Field(default=3, ge=1, le=5)
    transform: str = "none"


class AnalysisSpec(_Strict):
    model: Literal["linear", "2fi", "quadratic", "cubic"] = "quadratic"
    reduce: Literal["none", "backward", "forward", "stepwise"] = "none"
    alpha: float = Field(default=0.05, gt=0, lt=1)
    alpha_in: Optional[float] = Field(default=None, gt=0, lt=1)
    alpha_out: Optional[float] = Field(default=None, gt=0, lt=1)
    hierarchy: bool = True
    average_scenarios: bool = True


class OptimizeSpec(_Strict):
    starts: int = Field(default=20, ge=0)
    seed: int = 0
    region: Literal["cube", "sphere", "auto"] = "auto"
    ranges: dict[str, tuple[float, float]] = Field(default_factory=dict)
    fixed: dict[str, float] = Field(default_factory=dict)
    goals: dict[str, str] = Field(default_factory=dict)


class ConfirmSpec(_Strict):
    runs: int = Field(default=3, ge=1)


class ExecutorSpec(_Strict):
    kind: Literal["serial", "process", "dask"] = "serial"
    workers: int = Field(default=2, ge=1)
    address: Optional[str] = None


class ScenarioSpec(BaseModel):
    model_config = ConfigDict(extra="allow")
    name: str


class CampaignSpec(_Strict):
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
    executor: ExecutorSpec = Field(default_factory=ExecutorSpec)
    output: str = "output"
    timeout_s: Optional[float] = Field(default=None, gt=0)
    retries: int = Field(default=0, ge=0)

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
        return output_dir(self.folder, self.spec.output, override)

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


def output_dir(folder: Path, output: str, override: str | None = None) -> Path:
    """The output folder: ``override`` (relative to the working folder) or ``output`` (relative to ``folder``)."""
    if "\0" in str(override or output):
        raise InputError(f"output: the folder name holds a NUL byte: {str(override or output)!r}")
    out = Path(override) if override else Path(output)
    out = out if out.is_absolute() else (Path.cwd() / out if override else folder / out)
    return Path(os.path.normpath(out))


def _field(loc) -> str:
    parts = []
    for item in loc:
        parts.append(f"[{item}]" if isinstance(item, int) else ("." if parts else "") + str(item))
    return "".join(parts)


def read_yaml(path: Path) -> Any:
    """Read a YAML file, mapping a missing file or bad YAML to :class:`InputError`."""
    try:
        text = path.read_text()
    except FileNotFoundError:
        raise InputError(f"{path}: file not found") from None
    except IsADirectoryError:
        raise InputError(f"{path}: is a folder, not a file") from None
    try:
        return yaml.safe_load(text)
    except yaml.YAMLError as exc:
        raise InputError(f"{path}: not valid YAML ({str(exc).splitlines()[0]})") from None


def validate(model: type[BaseModel], data: Any, path: Path, what: str = "campaign"):
    """Validate ``data`` with a pydantic model; the first error becomes one InputError naming file and field."""
    if not isinstance(data, dict):
        raise InputError(f"{path}: a {what} file must be a mapping of keys")
    try:
        return model.model_validate(data)
    except ValidationError as exc:
        err = exc.errors()[0]
        msg = "unknown key" if err["type"] == "extra_forbidden" else err["msg"].removeprefix("Value error, ")
        if err["type"] == "missing":
            msg = "missing key"
        where = _field(err["loc"])
        raise InputError(f"{path}: {where + ': ' if where else ''}{msg}") from None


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
            params = dict(c.fixed)
            params.update({k: v for k, v in sc.items() if k != "name"})
            params.update({f.name: float(pt[f.name]) for f in c.factors})
            row["params"] = params
            rows.append(row)
    runs = pd.DataFrame(rows)
    runs.insert(0, "run_order", np.arange(1, len(runs) + 1))
    runs.insert(0, "run_id", np.arange(1, len(runs) + 1))
    return runs
