"""analysis.json read back typed (issue 37, typed results): StoredAnalysis and StoredFit hold the file's values
in typed parts (FitStatistics, LackOfFit, BoxCox, Verdict, ...), and their to_dict() is the file again, byte for
byte, for every committed report (the report hands that JSON on to its figures, whose inputs hashes are of it)."""
import dataclasses
import json
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from rsm_tune.modelfit import FitStatistics, LackOfFit
from rsm_tune.outputs import json_text
from rsm_tune.storedanalysis import KEYS, StoredAnalysis, StoredFit, stored_analysis
from rsm_tune.transforms import BoxCox
from rsm_tune.verdicts import Verdict

ROOT = Path(__file__).resolve().parents[1]
COMMITTED = sorted((ROOT / "reports").glob("*/analysis.json"))


@pytest.mark.parametrize("path", COMMITTED, ids=lambda p: p.parent.name)
def test_every_committed_analysis_reads_back_to_the_same_bytes(path):
    text = path.read_text()
    data = json.loads(text)
    a = StoredAnalysis.from_dict(data)
    assert json_text(a.to_dict()) == text
    for r, f in a.responses.items():
        entry = data["responses"][r]
        assert isinstance(f, StoredFit) and isinstance(f.fit, FitStatistics) and isinstance(f.verdict, Verdict)
        assert f.fit.adj_r2 == entry["fit"]["adj_r2"] and f.verdict.trust == entry["verdict"]["trust"]
        assert (f.box_cox is None) == (entry["box_cox"] is None)
        if f.box_cox is not None:
            assert isinstance(f.box_cox, BoxCox) and f.box_cox.lam == entry["box_cox"]["lambda"]
        if entry["lack_of_fit"]:
            assert isinstance(f.lack_of_fit, LackOfFit) and f.lack_of_fit.p == entry["lack_of_fit"]["p"]


def test_the_keys_follow_the_writer_and_an_analyze_entry_has_no_verdict():
    """A fresh fit's JSON (``rsm-tune analyze --format json``: no verdict) reads back to the same keys, in
    KEYS' order."""
    from rsm_tune.factors import Factor
    from rsm_tune.model import fit

    x = np.linspace(-1, 1, 9)
    rng = np.random.default_rng(2)
    df = pd.DataFrame({"a": np.tile(x, 2), "y": np.exp(1 + 0.5 * np.tile(x, 2) + rng.normal(0, 0.05, 18))})
    df["a_coded"] = df["a"]
    data = json.loads(json.dumps(fit(df, [Factor("a", -1, 1)], "y", model="quadratic").to_dict()))
    got = StoredFit.from_dict(data)
    assert list(got.to_dict()) == list(data) == [k for k in KEYS if k in data]
    assert got.verdict is None and got.to_dict() == data and got.box_cox.to_dict() == data["box_cox"]


def test_a_stored_analysis_is_frozen_and_says_each_model_in_a_line():
    a = StoredAnalysis.from_dict(json.loads(COMMITTED[0].read_text()))
    with pytest.raises(dataclasses.FrozenInstanceError):
        a.options = {}
    f = next(iter(a.responses.values()))
    with pytest.raises(dataclasses.FrozenInstanceError):
        f.model = "linear"
    lines = a.summary().splitlines()
    assert len(lines) == len(a.responses)
    for line, (r, f) in zip(lines, a.responses.items()):
        assert line.startswith(f"{r}: {f.model} model") and f"adjusted R² {f.fit.adj_r2:.3g}" in line
        assert line.endswith(f.verdict.summary())
    assert a.alpha == a.options["alpha"]
    assert stored_analysis(a) is a and stored_analysis(None) is None and stored_analysis({}) is None
