
import numpy as np
import pytest

from rsm_tune.campaign import build_runs, load_campaign
from rsm_tune.errors import InputError
from tests.campaign_helpers import toy_campaign


def test_load_resolves_paths_against_the_file(tmp_path):
    sub = tmp_path / "exp"
    sub.mkdir()
    (tmp_path / "shop.yaml").write_text("x: 1\n")
    path = toy_campaign(sub, fixed={"workshop": "../shop.yaml", "method": "apfa", "log_file": "l.txt"},
                        output="../reports/x")
    c = load_campaign(path)
    assert c.fixed["workshop"] == str((tmp_path / "shop.yaml").resolve())
    assert c.fixed["log_file"] == str((sub / "l.txt").resolve())
    assert c.fixed["method"] == "apfa"
    assert c.output_dir() == (sub / "../reports/x").resolve()


def test_hash_follows_the_design_not_the_executor(tmp_path):
    a = load_campaign(toy_campaign(tmp_path, "a.yaml"))
    b = load_campaign(toy_campaign(tmp_path, "b.yaml", executor={"kind": "process", "workers": 2},
                                   analysis={"reduce": "backward"}))
    c = load_campaign(toy_campaign(tmp_path, "c.yaml", design={"type": "ccd", "alpha": "face", "center": 5}))
    assert a.content_hash() == b.content_hash() != c.content_hash()


def test_runs_cover_points_replicates_and_scenarios(tmp_path):
    path = toy_campaign(tmp_path, replicates=2, fixed={"shift": 1.0, "x": 99.0},
                        scenarios=[{"name": "s1", "shift": 2.0}, {"name": "s2"}])
    c = load_campaign(path)
    runs = build_runs(c)
    assert len(runs) == 13 * 2 * 2
    assert runs["run_order"].tolist() == list(range(1, 53))
    counts = runs.groupby(["std_order", "replicate"]).size()
    assert (counts == 2).all() and len(counts) == 26
    first = runs.iloc[0]
    # factors over scenario over fixed
    assert first["params"]["x"] == first["x"] != 99.0
    shifts = {r["scenario"]: r["params"]["shift"] for r in runs.to_dict("records")}
    assert shifts == {"s1": 2.0, "s2": 1.0}
    np.testing.assert_allclose(runs["x"], runs["x_coded"])  # low -1, high 1
    # randomized with the seed: same order twice, not the standard order
    again = build_runs(load_campaign(path))
    assert runs["std_order"].tolist() == again["std_order"].tolist()
    assert runs["std_order"].tolist() != sorted(runs["std_order"].tolist())


def test_too_few_runs_and_aliasing(tmp_path):
    with pytest.raises(InputError, match="needs at least 10"):
        load_campaign(toy_campaign(tmp_path, factors=[{"name": n, "low": 0, "high": 1} for n in "abc"],
                                   design={"type": "factorial", "levels": 2}))
    # 2^4 + centre: 17 distinct points for 15 terms, but every square has the same column
    with pytest.raises(InputError, match=r"aliased terms: b\^2, c\^2, d\^2"):
        load_campaign(toy_campaign(tmp_path, factors=[{"name": n, "low": 0, "high": 1} for n in "abcd"],
                                   design={"type": "factorial", "levels": 2, "center": 3}))


def test_content_hash_does_not_depend_on_the_checkout_place(tmp_path):
    hashes = []
    for where in ("a", "b c/deeper"):
        d = tmp_path / where
        d.mkdir(parents=True)
        (d / "data.txt").write_text("0.5\n")
        hashes.append(load_campaign(toy_campaign(d, fixed={"data_file": "data.txt"})).content_hash())
    assert hashes[0] == hashes[1]
    (tmp_path / "a" / "data.txt").write_text("0.7\n")
    assert load_campaign(tmp_path / "a" / "toy.yaml").content_hash() != hashes[0]


def test_a_changed_referenced_file_is_refused_like_a_changed_campaign(tmp_path):
    from tests.conftest import assert_input_error, run_cli
    (tmp_path / "data.txt").write_text("0.5\n")
    path = toy_campaign(tmp_path, target="toy_targets:from_file", fixed={"data_file": "data.txt"})
    assert run_cli("run", path, "--quiet").returncode == 0
    store = (tmp_path / "out" / "runs.sqlite").read_bytes()
    (tmp_path / "data.txt").write_text("0.9\n")
    assert_input_error(run_cli("run", path, "--quiet"), "made for a different campaign", "--fresh")
    assert (tmp_path / "out" / "runs.sqlite").read_bytes() == store
