"""`rsm-tune design` and `rsm-tune run` bad input, through the real console script."""
import csv
import io
import json

import pytest
import yaml

from tests.campaign_helpers import toy_campaign
from tests.conftest import assert_input_error, run_cli


def test_design_formats(tmp_path):
    path = toy_campaign(tmp_path)
    table = run_cli("design", path)
    assert table.returncode == 0
    assert "13 runs" in table.stdout and "note: axial points lie outside [low, high] for x, y" in table.stdout
    rows = list(csv.DictReader(io.StringIO(run_cli("design", path, "--format", "csv").stdout)))
    assert list(rows[0]) == ["run_id", "std_order", "run_order", "replicate", "scenario", "x", "y",
                             "x_coded", "y_coded"]
    assert len(rows) == 13 and sorted(int(r["std_order"]) for r in rows) == list(range(1, 14))
    js = json.loads(run_cli("design", path, "--format", "json").stdout)
    assert js["outside_levels"] == ["x", "y"] and len(js["runs"]) == 13
    assert not (tmp_path / "out").exists()  # design runs nothing


def test_a_long_design_prints_its_first_runs_as_text(tmp_path, monkeypatch):
    """Text shows the first TEXT_ROWS runs and how many more there are; csv shows every run."""
    from rsm_tune.cli import campaigns as cli

    monkeypatch.setattr(cli, "TEXT_ROWS", 5)
    path = toy_campaign(tmp_path)
    text = run_cli("design", path).stdout.splitlines()
    assert text[-2] == "... and 8 more runs (--format csv or json prints every run)"
    assert len(text) == 1 + 1 + 5 + 1 + 1  # title, header, 5 runs, the count, the axial note
    assert len(run_cli("design", path, "--format", "csv").stdout.splitlines()) == 1 + 13


def _variant(tmp_path, **over):
    return toy_campaign(tmp_path, "bad.yaml", **over)


BAD = [
    ({"colour": "red"}, "colour: unknown key"),
    ({"factors": [{"name": "x", "low": 1, "high": 1}, {"name": "y", "low": 0, "high": 1}]},
     "factors[0]: low >= high"),
    ({"factors": [{"name": "x", "low": 0, "high": 1}, {"name": "x", "low": 0, "high": 2}]},
     "factors[1]: duplicate name 'x'"),
    ({"responses": [{"name": "out"}, {"name": "out"}]}, "responses[1]: duplicate name 'out'"),
    ({"design": {"type": "taguchi"}}, "design.type"),
    ({"design": {"type": "ccd", "alpha": "wild"}}, "design.alpha"),
    ({"design": {"type": "factorial", "levels": 2, "center": 1}},
     "too few for the quadratic model, which needs at least 6"),
    ({"target": "no_such_module:fn"}, "target: cannot import module 'no_such_module'"),
    ({"target": "toy_targets:not_callable"}, "'toy_targets:not_callable' is not callable"),
    ({"target": "toy_targets:missing"}, "has no attribute 'missing'"),
    ({"factors": [{"name": "x", "low": 0, "high": 1, "stride": 2}, {"name": "y", "low": 0, "high": 1}]},
     "factors[0].stride: unknown key"),
    ({"executor": {"kind": "cloud"}}, "executor.kind"),
]


CASES = [(c, o, n) for c in ("run", "design") for o, n in BAD if not (c == "design" and "target" in o)]


@pytest.mark.parametrize("command,over,needle", CASES)
def test_bad_campaigns(tmp_path, over, needle, command):
    path = _variant(tmp_path, **over)
    assert_input_error(run_cli(command, path, "--quiet" if command == "run" else "--format=table"),
                       "bad.yaml", needle)


def test_missing_keys_missing_file_and_not_yaml(tmp_path):
    spec = yaml.safe_load(toy_campaign(tmp_path).read_text())
    del spec["responses"]
    (tmp_path / "nores.yaml").write_text(yaml.safe_dump(spec))
    assert_input_error(run_cli("run", tmp_path / "nores.yaml"), "nores.yaml", "responses: missing key")
    assert_input_error(run_cli("run", tmp_path / "nope.yaml"), "nope.yaml: file not found")
    (tmp_path / "junk.yaml").write_text("name: [oops\n")
    assert_input_error(run_cli("design", tmp_path / "junk.yaml"), "junk.yaml: YAML syntax error at line 2, column 1")
    (tmp_path / "list.yaml").write_text("- 1\n- 2\n")
    assert_input_error(run_cli("run", tmp_path / "list.yaml"), "list.yaml: a campaign file must be a mapping")
