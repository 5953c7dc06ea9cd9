"""What the folder's steps share (:class:`StepContext`) and what they read back from the folder.

:class:`StepContext` holds the campaign, its store, its folder and what earlier
steps made (the fits on first use, the optimum, the confirmation, the
validation); the helpers below it read what a step needs from the folder's files
and store: each response's fit line (:func:`_fit_line`), the goals
``rsm-tune optimize DIR --goal ...`` left in the store (:data:`GOAL_OVERRIDES`),
the point validated and the files made at another optimum.  The steps
themselves are in :mod:`rsm_tune.steps`.
"""
from __future__ import annotations

import sys
from dataclasses import dataclass, field
from pathlib import Path

from .analysis import Analysis, analyze_campaign
from .analysisoptions import AnalysisChanges
from .campaign import Campaign
from .confirm import Confirmation
from .executors import ExecutorSettings
from .frozen import FrozenSpec
from .goals import campaign_goals
from .optimum import Optimum, same_point
from .outputs import Outputs, file_sha, inputs_hash, read_json, shown_path
from .reference import REFERENCE, relative_frame
from .runtime import Runtime, flight_features
from .store import Store
from .validationresult import ValidationResult


@dataclass
class StepContext:
    """What the steps after the runs share: the campaign, its store, its folder and what earlier steps made.

    ``spec`` (the campaign's :class:`rsm_tune.frozen.FrozenSpec`) and ``runtime`` (its
    :class:`rsm_tune.runtime.Runtime`: the target and its hooks) are what the steps hand down.

    ``analysis`` (the fits) is computed on first use; ``optimum`` and
    ``confirmation`` are set by their steps (from their files when these are up
    to date); ``executed`` and ``reused`` count the runs the steps made and the ones they found stored;
    ``default_sampler`` draws random held-out scenarios when the campaign names no sampler.
    """

    campaign: Campaign
    store: Store
    out: Path
    executor: ExecutorSettings
    quiet: bool = True
    force: bool = False
    analysis_changes: AnalysisChanges = field(default_factory=AnalysisChanges)
    optimum: Optimum | None = None
    confirmation: Confirmation | None = None
    validation: ValidationResult | None = None
    default_sampler: str | None = None
    executed: int = 0
    reused: int = 0
    runtime: Runtime | None = field(default=None, repr=False)
    outputs: Outputs = field(init=False)
    _analysis: Analysis | None = field(default=None, init=False, repr=False)
    _features: dict | None = field(default=None, init=False, repr=False)

    def __post_init__(self):
        self.out = Path(self.out)
        self.outputs = Outputs(self.out, self.force)
        if self.runtime is None:
            self.runtime = Runtime(self.campaign.frozen)

    @property
    def spec(self) -> FrozenSpec:
        """The campaign's parts, handed down to the steps' modules."""
        return self.runtime.spec

    @property
    def features(self) -> dict:
        """Training scenario name -> its features, where the analysis reads them (else ``{}``): see
        :func:`flight_features`."""
        if self._features is None:
            wanted = self.spec.uses_features or self.analysis_changes.scenarios == "features"
            self._features = flight_features(self.runtime, self.store) if wanted else {}
        return self._features

    @property
    def analysis(self) -> Analysis:
        """The campaign's fits (its stored ok runs, its analysis options with ``analysis_changes``), made on
        first use."""
        if self._analysis is None:
            self._analysis = analyze_campaign(self.spec, relative_frame(self.spec, self.runtime.seeded, self.store),
                                              self.analysis_changes, features=self.features)
            for w in self._analysis.warnings:
                print(f"warning: {w}", file=sys.stderr)
        return self._analysis

    def inputs(self, step: str, *parts, kind: str | None = "design", heldout: bool = False) -> str:
        """The inputs hash of ``step``: the spec, the stored runs of ``kind`` (None: every run; ``""``: none),
        ``parts`` and, for ratios, the reference's runs on the training flights (with ``heldout``: on every
        flight).  A step's hash holds only what it reads, so that a later step's runs (the held-out flights'
        and their reference runs) leave an earlier step up to date."""
        c = self.spec
        flights = None if heldout else [sc["name"] for sc in (c.scenarios or [{"name": ""}])]
        ref = (self.store.digest(REFERENCE, flights),) if c.reference is not None else ()
        runs = self.store.digest(kind) if kind != "" else None
        feats = ({"features": self.features},) if kind != "" and self.features else ()  # none: today's hash
        return inputs_hash(step, c.raw, runs, self.analysis_changes.against(c.analysis_options), *parts, *ref,
                           *feats)

    def sha(self, name: str) -> str | None:
        """The SHA-256 (16 hex digits) of a file in the folder, or None."""
        return file_sha(self.out / name)


def _validation_labels(table) -> list[tuple[str, dict]]:
    """``(label, params)`` of each validation run, for the target's checks."""
    return [(f"validation point '{p}', scenario '{s}'", prm)
            for p, s, prm in zip(table["arm"], table["scenario"], table["params"])]


def _fit_line(analysis: dict) -> str:
    """Each response's R2s and verdict, and the fit summary's suggestion where it is not the model fitted."""
    def said(f: dict) -> str:
        words = [f["verdict"]["trust"]] if f.get("verdict") else []
        suggested = [o["model"] for o in f.get("fit_summary", []) if o["suggested"]]
        if suggested and suggested[0] != f["model"]:
            words.append(f"the fit summary suggests {suggested[0]}")
        return f" ({'; '.join(words)})" if words else ""

    def r2s(f: dict) -> str:
        if f["r2"] is None:
            return f"constant {f['mean']:.6g}, R2 undefined"
        return (f"R2 {f['r2']:.4f}, adj R2 {f['adj_r2']:.4f}, pred R2 "
                f"{'n/a' if f['pred_r2'] is None else format(f['pred_r2'], '.4f')}")

    parts = [f"{r}: {r2s(f['fit'])}" + said(f) for r, f in analysis["responses"].items()]
    return "; ".join(parts)


def _has_goals(c) -> bool:
    return any(r.goal != "none" for r in c.responses) or bool(c.spec.optimize and c.spec.optimize.goals)


#: the store's meta key of the goals and importances `rsm-tune optimize DIR --goal ...` gave the folder
GOAL_OVERRIDES = "goal_overrides"


def _goal_options(saved: dict) -> str:
    """The command-line options of saved goal overrides (``{"goals", "importance"}``): ``--goal out=min ...``."""
    return " ".join([f"--goal {k}={v}" for k, v in (saved.get("goals") or {}).items()]
                    + [f"--importance {k}={v}" for k, v in (saved.get("importance") or {}).items()])


def _replaced_goals(ctx: StepContext) -> None:
    """Say in one line (stderr) that the folder's goals, from `rsm-tune optimize DIR --goal ...`, differ from the
    campaign file's, which `run` uses (they replace them), and how to get them back; then forget them."""
    saved = ctx.store.get_meta(GOAL_OVERRIDES)
    if not saved:
        return
    c = ctx.spec
    theirs = campaign_goals(c, saved.get("goals"), saved.get("importance"))
    mine = campaign_goals(c)
    if [g.to_dict() for g in theirs] != [g.to_dict() for g in mine]:
        words = ", ".join(f"{g.response} {g.goal}" + (f" (importance {g.importance})" if g.importance != 3 else "")
                          for g in mine if g.goal != "none")
        folder, options = shown_path(ctx.out), _goal_options(saved)
        print(f"note: {folder}: the folder's goals (from `rsm-tune optimize {folder} {options}`) differ from "
              f"{c.path.name}'s; run uses the campaign file's ({words}), so they replace them "
              f"(`rsm-tune optimize {folder} {options}` makes them again)", file=sys.stderr)
    ctx.store.set_meta(GOAL_OVERRIDES, None)


def _validated_point(ctx: StepContext) -> dict:
    """The optimum's best point, or the tuned point of DIR/validation.json when it is the same point (within
    POINT_TOL coded units): its held-out runs, keyed by their parameters, then stand for this optimum."""
    point = ctx.optimum.best.factors_actual
    path = ctx.out / "validation.json"
    made = ((((read_json(path) if path.exists() else None) or {}).get("points") or {}).get("tuned") or {}).get("params")
    if isinstance(made, dict) and set(made) == set(point) and same_point(made, point, ctx.spec.factors):
        return dict(made)
    return point


def _of_another_optimum(load: dict, factors=None) -> list[str]:
    """Drop from ``load`` (file name -> content) the confirmation and the validation made at another point than
    optimum.json's best (as after `rsm-tune optimize DIR --goal ...`; within POINT_TOL coded units of each of
    ``factors`` it is the same point); returns their names."""
    optimum = load.get("optimum.json") or {}
    if not optimum.get("solutions"):
        return []
    best = optimum["solutions"][0]["factors_actual"]
    points = {"confirmation.json": (load.get("confirmation.json") or {}).get("point"),
              "validation.json": (((load.get("validation.json") or {}).get("points") or {}).get("tuned") or {})
              .get("params")}
    stale = [n for n, point in points.items() if n in load and not same_point(point, best, factors)]
    for n in stale:
        del load[n]
    return stale

