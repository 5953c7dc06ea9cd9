"""A campaign file's design shown before anything runs: ``rsm-tune design`` (its runs, the factors whose axial
points leave [low, high], a fraction's aliases) and ``rsm-tune evaluate`` (df, leverage, VIF, power,
efficiencies). The target is not imported; the design's warnings are said on stderr as it is built."""
from __future__ import annotations

import sys
from dataclasses import dataclass
from typing import Any

import pandas as pd

from .aliases import AliasStructure, alias_structure
from .campaign import Campaign, build_runs, load_campaign
from .evaluation import DesignEvaluation, evaluate_campaign
from .factors import outside_levels


def _design_campaign(path) -> Campaign:
    """A campaign file loaded to show its design (its target not imported), the design's warnings said."""
    c = load_campaign(path, check_target=False)
    for warning in c.design_warnings():
        print(f"warning: {warning}", file=sys.stderr)
    return c


def _augmented_words(aug) -> str:
    if aug is None:
        return ""
    return " augmented into a CCD" if aug.to == "ccd" else f" augmented by {aug.runs} D-optimal runs"


@dataclass(frozen=True)
class DesignPreview:
    """A campaign's run table as ``rsm-tune run`` would make it, before anything runs."""

    campaign: str
    design: Any  # the campaign file's design section
    replicates: int
    scenarios: int
    runs: pd.DataFrame  # run_id, orders, block, replicate, scenario, point_type, the factors actual and coded
    outside: list[str]
    aliases: AliasStructure | None
    symbols: str  # "A = k_att, B = k_rep, ...": the aliases' letters

    def to_csv(self) -> str:
        return self.runs.drop(columns=["point_type"]).to_csv(index=False)

    def to_dict(self) -> dict:
        return {"campaign": self.campaign, "design": self.design.model_dump(mode="json"),
                "runs": self.runs.to_dict("records"), "outside_levels": self.outside,
                "aliases": self.aliases.to_dict() if self.aliases else None}

    def summary(self, rows: int = 1000) -> str:
        """The design as text, its first ``rows`` runs (pandas lays out 10^5 rows x 40 columns in seconds)."""
        lines = [f"{self.campaign}: {self.design.type} design{_augmented_words(self.design.augment)}, "
                 f"{len(self.runs)} runs ({self.replicates} replicate(s), {self.scenarios} scenario(s))",
                 self.runs.head(rows).to_string(index=False, float_format=lambda v: f"{v:.6g}")]
        if len(self.runs) > rows:
            lines.append(f"... and {len(self.runs) - rows:,} more runs (--format csv or json prints every run)")
        if self.outside:
            lines.append(f"note: axial points lie outside [low, high] for {', '.join(self.outside)}")
        if self.aliases:
            lines.append(f"{self.aliases.summary()}\n  ({self.symbols})")
        return "\n".join(lines)


def design_preview(path) -> DesignPreview:
    """The run table of campaign file ``path`` (``rsm-tune design``), with a fraction's alias structure."""
    c = _design_campaign(path)
    runs = build_runs(c)
    cols = ["run_id", "std_order", "run_order"] + (["block"] if "block" in runs else []) + \
        ["replicate", "scenario", "point_type"] + c.factor_names + [f"{n}_coded" for n in c.factor_names]
    table, outside, aliases = runs[cols], outside_levels(runs, c.factors), None
    if c.spec.design.type in ("fracfact", "pb"):
        base = c.base_design()
        aliases = alias_structure(base[[f"{n}_coded" for n in c.factor_names]].to_numpy(),
                                  [f.symbol for f in c.factors])
    return DesignPreview(c.name, c.spec.design, c.spec.replicates, max(1, len(c.scenarios)), table, outside,
                         aliases,
                         ", ".join(f"{f.symbol} = {f.name}" for f in c.factors))


@dataclass(frozen=True)
class CampaignEvaluation:
    """A campaign's design evaluated before it runs (``rsm-tune evaluate``)."""

    campaign: str
    design_type: str
    evaluation: DesignEvaluation

    def to_dict(self) -> dict:
        return {"campaign": self.campaign, **self.evaluation.to_dict()}

    def summary(self) -> str:
        return f"{self.campaign}: {self.design_type} design\n{self.evaluation.summary()}"


def evaluate_preview(path) -> CampaignEvaluation:
    """The evaluation of campaign file ``path``'s design (:func:`rsm_tune.evaluation.evaluate_campaign`)."""
    c = _design_campaign(path)
    return CampaignEvaluation(c.name, c.spec.design.type, evaluate_campaign(c.frozen))
