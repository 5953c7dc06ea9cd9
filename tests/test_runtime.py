"""The frozen spec handed down and the runtime that holds the target (issue 37): rsm_tune/frozen.py,
rsm_tune/runtable.py and rsm_tune/runtime.py."""
import dataclasses
import hashlib
import json

import pytest

from rsm_tune.campaign import load_campaign
from rsm_tune.frozen import FrozenSpec
from rsm_tune.runtable import build_runs
from rsm_tune.runtime import Runtime
from tests.campaign_helpers import toy_campaign


def _seed(base: int, identity) -> int:
    """A run's seed as rsm_tune.targets documents it, computed here by hand: the first 8 hex digits of the
    SHA-256 of the JSON of [base seed, identity], modulo 2^31."""
    text = json.dumps([base, list(identity)])
    return int(hashlib.sha256(text.encode()).hexdigest()[:8], 16) % 2 ** 31


def test_the_frozen_spec_is_plain_values_and_cannot_be_changed(tmp_path):
    c = load_campaign(toy_campaign(tmp_path))
    spec = c.frozen
    assert isinstance(spec, FrozenSpec) and c.frozen is spec  # computed once
    # a rotatable CCD of 2 factors: 4 corners, 4 axial points at sqrt(2), 5 centre runs, the sphere of radius sqrt(2)
    assert len(spec.design) == 13 and len(spec.base_design) == 13
    assert spec.region_radius == pytest.approx(2 ** 0.5)
    assert spec.factor_names == ["x", "y"] and spec.response_names == ["out"] and spec.design_warnings == []
    with pytest.raises(dataclasses.FrozenInstanceError):
        spec.name = "other"


def test_a_runtime_seeds_a_random_targets_runs_and_imports_it_once(tmp_path):
    c = load_campaign(toy_campaign(tmp_path, target="toy_targets:quad_seeded"))
    rt = Runtime(c.frozen)
    assert rt.target() is rt.target() and rt.target().__name__ == "quad_seeded"
    params = rt.seeded({"x": 0.5, "y": 0.0}, ("confirm", 1, ""))
    assert params == {"x": 0.5, "y": 0.0, "seed": _seed(7, ("confirm", 1, ""))}
    assert rt.seeded({"x": 0.5, "seed": 3}, ("confirm", 1, "")) == {"x": 0.5, "seed": 3}  # a fixed seed stays
    runs = build_runs(rt.spec, rt.seed_hook())
    first = runs.iloc[0]
    assert first["params"]["seed"] == _seed(7, ("design", int(first["std_order"]), int(first["replicate"]), ""))


def test_a_target_that_is_not_random_keeps_its_params(tmp_path):
    rt = Runtime(load_campaign(toy_campaign(tmp_path)).frozen)
    assert rt.seed_hook() is None
    assert rt.seeded({"x": 1.0, "y": -1.0}, ("design", 1, 1, "")) == {"x": 1.0, "y": -1.0}
