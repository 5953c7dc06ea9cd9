"""A held-out validation's plan: the campaign's ``validation`` section (:class:`ValidationSpec`), its held-out
scenarios (listed, or drawn by a sampler and kept in the store), the points it flies (``tuned``,
``defaults``, the baselines, ``scheduled``) and their run table.

Each *point* is planned on every held-out scenario, as runs of kind ``validate`` in the campaign's store,
keyed by point, parameters and scenario (so a changed optimum re-runs only the tuned point's runs; its old
ones stay ``superseded``):

* ``tuned``: the optimum's factor values (the fixed values and the scenario as for any run);
* ``defaults``: no factor values at all: the target's own defaults;
* each baseline: its parameters over the fixed values: factors or fixed keys, or, for a target
  that declares ``validate(params)``, whatever that hook accepts.

The statistics of the runs are :mod:`rsm_tune.validation`'s.
"""
from __future__ import annotations

from typing import Annotated, Any, Optional, Union

import pandas as pd
from pydantic import Discriminator, Field, Tag, model_validator

from .errors import InputError, excerpt
from .paths import digest, fingerprint, resolve_paths
from .specfile import RandomScenarios, Strict
from .summary import scenario_words
from .targets import import_target, target_params

#: the names of the points every validation plans (baselines may not take them); with a gain schedule,
#: ``scheduled`` flies each held-out flight at the gains the schedule gives for its features
TUNED, DEFAULTS, SCHEDULED = "tuned", "defaults", "scheduled"


def _scenarios_kind(value) -> str:
    return "random-scenarios" if isinstance(value, dict) else "scenario-list"


class ValidationSpec(Strict):
    """A campaign's ``validation`` section."""

    scenarios: Annotated[Union[Annotated[list[dict[str, Any]], Tag("scenario-list")],
                               Annotated[dict[str, RandomScenarios], Tag("random-scenarios")]],
                         Discriminator(_scenarios_kind)]
    sampler: Optional[str] = None
    baselines: dict[str, dict[str, Any]] = Field(default_factory=dict)
    equivalence: Optional[float] = Field(default=None, gt=0, allow_inf_nan=False)  # a TOST margin, in D

    @model_validator(mode="after")
    def _check(self):
        if isinstance(self.scenarios, dict) and set(self.scenarios) != {"random"}:
            raise ValueError("scenarios: a list, or {random: {count, seed}}")
        if isinstance(self.scenarios, list):
            if not self.scenarios:
                raise ValueError("scenarios: at least one held-out scenario")
            names = []
            for i, s in enumerate(self.scenarios):
                if "name" not in s:
                    raise ValueError(f"scenarios[{i}]: missing key 'name'")
                if not isinstance(s["name"], str):  # as a campaign's scenarios: a name is text
                    raise ValueError(f"scenarios[{i}].name: expected text, got {excerpt(s['name'])}")
                if s["name"] in names:
                    raise ValueError(f"scenarios[{i}]: duplicate name '{s['name']}'")
                names.append(s["name"])
        for name in self.baselines:
            if name in (TUNED, DEFAULTS, SCHEDULED) or not str(name).strip():
                raise ValueError(f"baselines: '{name}' is reserved (the points are tuned, defaults and the "
                                 "baselines); choose another name")
        return self


_DRAWN: dict = {}  # drawn scenarios by key, for the checks before the runs and the step after them


def heldout_sampler(target: str, named: str | None, default: str | None, where: str) -> str:
    """The sampler of random scenarios for ``target`` ("module:function"): the one ``named``, else
    ``default`` when it serves the target, else an InputError naming ``where`` (the file and the key to add).

    A default sampler (the command line's is the planner's, ``planner.adapter:random_scenarios``) serves
    the targets of its own module only: it draws scenarios from what such a target reads (a workshop).
    """
    if named:
        return named
    if default and default.partition(":")[0] == target.partition(":")[0]:
        return default
    hint = f"; the default, {default}, draws scenarios for the targets of its module only" if default else ""
    raise InputError(f"{where}: missing: random scenarios need a sampler 'module:function' that draws them for "
                     f"{target}{hint}")


def _drawn(spec, random, sampler: str, where: str, store=None) -> list[dict]:
    """Random held-out scenarios from ``sampler`` (``where``: its key, for errors); kept in the store's meta,
    keyed by what they depend on, so that a run with nothing to do does not draw them again."""
    key = digest({"sampler": sampler, "fixed": fingerprint(spec.fixed, spec.folder), "count": random.count,
                  "seed": random.seed})
    saved = store.get_meta("heldout_scenarios") if store is not None else None
    if isinstance(saved, dict) and saved.get("key") == key and isinstance(saved.get("scenarios"), list):
        return saved["scenarios"]
    if key not in _DRAWN:
        fn = import_target(sampler, spec.folder, where)
        drawn = [dict(s) for s in fn(dict(spec.fixed), random.count, random.seed)]
        _DRAWN[key] = [{**s, "name": f"heldout-{i + 1}"} for i, s in enumerate(drawn)]
    if store is not None:
        store.set_meta("heldout_scenarios", {"key": key, "scenarios": _DRAWN[key]})
    return _DRAWN[key]


def resolve_heldout(spec, scenarios, sampler: str | None, where: str, store=None, folder=None,
                    default_sampler: str | None = None, sampler_key: str | None = None) -> list[dict]:
    """Held-out scenarios from a spec's ``scenarios`` (a list, or ``{random: RandomScenarios}``), resolved
    against ``folder`` (default: the campaign's); one that coincides with a training scenario is an InputError.

    Random ones are drawn by ``sampler`` (else ``default_sampler``, see :func:`heldout_sampler`;
    ``sampler_key`` names its key in errors, default ``{where}.sampler``) from the campaign's fixed
    values and are named ``heldout-1``, ``heldout-2``, ... (``store``: where they are kept between
    runs).  Two scenarios coincide when every key but the name is equal (files by content).
    """
    if isinstance(scenarios, dict):
        at = sampler_key or f"{where}.sampler"
        drawer = heldout_sampler(spec.spec.target, sampler, default_sampler, at)
        out = _drawn(spec, scenarios["random"], drawer, at, store)
    else:
        out = [resolve_paths(s, folder or spec.folder, f"{where}[{i}]") for i, s in enumerate(scenarios)]

    def key(sc):
        return digest(fingerprint({k: val for k, val in sc.items() if k != "name"}, spec.folder))

    training = {key(sc): sc["name"] for sc in spec.scenarios or [{"name": ""}]}
    for i, sc in enumerate(out):
        if key(sc) in training:
            words = scenario_words(spec.fixed)
            label = f"'{training[key(sc)]}'" if training[key(sc)] else f"({words['fixed']})"
            raise InputError(f"{where}.scenarios[{i}] ('{sc['name']}'): coincides with the training scenario "
                             f"{label}; held-out {words['flights']} must be new" + (
                                 " (choose another seed)" if isinstance(scenarios, dict) else ""))
    return out


def heldout_scenarios(spec, default_sampler: str | None = None, store=None) -> list[dict]:
    """The held-out scenarios of a campaign's ``validation`` section (see :func:`resolve_heldout`)."""
    v = spec.spec.validation
    return resolve_heldout(spec, v.scenarios, v.sampler, f"{spec.path}: validation", store,
                           default_sampler=default_sampler)


def check_baselines(spec, target) -> None:
    """Refuse a baseline parameter that is neither a factor nor a fixed key, unless the target declares
    ``validate(params)`` (see :mod:`rsm_tune.targets`), which then judges every baseline's runs.

    A target without that hook would take a misspelt parameter silently, and the baseline would be the
    defaults under another name.  ``target`` returns the imported target (:meth:`rsm_tune.runtime.Runtime.target`).
    """
    for name, params in spec.spec.validation.baselines.items():
        check_point_params(spec, target, f"validation.baselines.{name}", params, "a baseline")


def check_point_params(spec, target, where: str, params: dict, what: str) -> None:
    """Refuse a parameter of ``params`` (a baseline's, the reference's: ``what``, at the file's key ``where``)
    that is neither a factor nor a fixed key, unless the target (``target()``: :meth:`rsm_tune.runtime.Runtime.target`)
    declares ``validate(params)``."""
    if callable(getattr(target(), "validate", None)):
        return
    known = set(spec.factor_names) | set(spec.fixed)
    unknown = sorted(set(params) - known)
    if unknown:
        raise InputError(f"{spec.path}: {where}: unknown parameter '{unknown[0]}' ({what} sets factors or "
                         f"fixed values: {', '.join(sorted(known))}; the target {spec.spec.target} has no "
                         "validate hook to accept others)")


def validation_points(spec, target, point: dict) -> dict[str, dict]:
    """Point name -> the parameters it sets over the fixed values: tuned, defaults, then the baselines
    (checked by :func:`check_baselines` against ``target``)."""
    check_baselines(spec, target)
    out = {TUNED: {k: v if isinstance(v, str) else float(v) for k, v in point.items()}, DEFAULTS: {}}  # a level: text
    for name, params in spec.spec.validation.baselines.items():
        out[name] = resolve_paths(dict(params), spec.folder, f"{spec.path}: validation.baselines.{name}")
    return out


def validation_runs(spec, seeded, points: dict, scenarios: list[dict], scheduled: dict | None = None) -> pd.DataFrame:
    """The run table of a validation: point x scenario, each run keyed by point, parameters and scenario (its
    seed from ``seeded``, :meth:`rsm_tune.runtime.Runtime.seeded`); ``scheduled`` (held-out scenario name -> the
    schedule's gains for it) adds the ``scheduled`` point."""
    rows = []
    for sc in scenarios:
        own = {SCHEDULED: scheduled[sc["name"]]} if scheduled else {}
        for name, over in {**points, **own}.items():
            params = seeded(target_params(spec.fixed, sc, over), ("validate", name, sc["name"]))
            key = digest({"point": name, "params": fingerprint(params, spec.folder), "scenario": sc["name"]})
            n = len(rows) + 1
            rows.append({"run_id": n, "std_order": 0, "run_order": n, "point_type": "validate", "arm": name,
                         "replicate": 1, "scenario": sc["name"], "params": params, "key": key})
    return pd.DataFrame(rows)
