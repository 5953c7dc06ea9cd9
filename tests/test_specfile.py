"""Spec files: bounded YAML, one-line validation errors, and the sections campaigns and comparisons share."""
import re
from pathlib import Path

import pytest

from rsm_tune.campaign import load_campaign
from rsm_tune.errors import InputError
from rsm_tune.specfile import ExecutorSpec, RandomScenarios, output_dir, read_yaml, validate
from tests.campaign_helpers import toy_campaign


def test_read_and_validate(tmp_path):
    p = tmp_path / "s.yaml"
    p.write_text("kind: process\nworkers: 3\n")
    assert validate(ExecutorSpec, read_yaml(p), p) == ExecutorSpec(kind="process", workers=3)
    p.write_text("kind: process\nworkerz: 3\n")
    with pytest.raises(InputError, match=r"s\.yaml: workerz: unknown key$"):
        validate(ExecutorSpec, read_yaml(p), p)
    with pytest.raises(InputError, match="count: missing key"):
        validate(RandomScenarios, {"seed": 1}, p)
    with pytest.raises(InputError, match="must be a mapping"):
        validate(ExecutorSpec, [1, 2], p)
    bomb = "a: &a [x, x, x, x, x, x, x, x, x, x]\n" + "".join(
        f"{c}: &{c} [*{p_}, *{p_}, *{p_}, *{p_}, *{p_}, *{p_}, *{p_}, *{p_}, *{p_}, *{p_}]\n"
        for p_, c in zip("abcde", "bcdef"))
    p.write_text(bomb)
    with pytest.raises(InputError, match="expands to more than 100,000 YAML nodes"):
        read_yaml(p)


def test_output_dir_resolution(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    folder = tmp_path / "exp"
    assert output_dir(folder, "../reports/x") == tmp_path / "reports" / "x"  # normalised
    assert output_dir(folder, "out", override="elsewhere") == tmp_path / "elsewhere"  # the working folder's
    assert output_dir(folder, "/abs/o") == Path("/abs/o")
    with pytest.raises(InputError, match="--out: the folder name holds a NUL byte"):
        output_dir(folder, "out", override="a\0b")


def test_numbers_with_an_exponent_are_numbers_and_counts_are_no_booleans(tmp_path):
    """issue 23 minor: YAML 1.1 reads 1e300 and even 1.0e300 as strings (PyYAML wants 1.0e+300); a spec file
    reads them as the numbers they are.  And a whole-number field refuses true (which pydantic took for 1)."""
    p = tmp_path / "n.yaml"
    p.write_text("a: [1e300, 1.0e300, -2E-3, .5e3, 1.0e+300, 10, 1e, e3, name1e3, '1e3']\n")
    assert read_yaml(p) == {"a": [1e300, 1e300, -0.002, 500.0, 1e300, 10, "1e", "e3", "name1e3", "1e3"]}
    c = toy_campaign(tmp_path, design={"type": "ccd", "alpha": 1.5, "center": 5})
    c.write_text(c.read_text().replace("alpha: 1.5", "alpha: 1.5e0"))
    assert load_campaign(c, check_target=False).spec.design.alpha == 1.5
    c.write_text(c.read_text().replace("alpha: 1.5e0", "alpha: 1e300"))
    with pytest.raises(InputError, match=r"toy\.yaml: design\.alpha: must be a positive number up to 100 "
                                         r"\(.*coded units\), got 1e\+300$"):
        load_campaign(c, check_target=False)
    for over, field in (({"replicates": True}, "replicates"), ({"confirm": {"runs": True}}, "confirm.runs"),
                        ({"design": {"type": "ccd", "seed": True}}, "design.seed"),
                        ({"executor": {"kind": "process", "workers": True}}, "executor.workers")):
        with pytest.raises(InputError, match=rf"b\.yaml: {re.escape(field)}: Input should be a valid integer$"):
            load_campaign(toy_campaign(tmp_path, "b.yaml", **over), check_target=False)


def test_yaml_errors_say_where(tmp_path):
    """issue 24: a YAML error names the file, the 1-based line and column, and the problem, on one line."""
    from tests.conftest import assert_input_error, run_cli

    p = tmp_path / "s.yaml"
    p.write_text("a: 1\nb: c: d\n")  # the second ':' of line 2 is its 5th character
    with pytest.raises(InputError, match=r"s\.yaml: YAML syntax error at line 2, column 5: "
                                         r"mapping values are not allowed here$"):
        read_yaml(p)
    p.write_text("name: [oops\n")  # the sequence is still open where the file ends: line 2, column 1
    with pytest.raises(InputError, match=r"s\.yaml: YAML syntax error at line 2, column 1: "
                                         r"expected ',' or ']', but got '<stream end>'$"):
        read_yaml(p)
    p.write_text("a: 1\nb: !nope 2\n")  # a tag the safe loader cannot build, starting at column 4
    with pytest.raises(InputError, match=r"s\.yaml: YAML error at line 2, column 4: could not determine a "
                                         r"constructor for the tag '!nope'$"):
        read_yaml(p)
    p.write_text("a: 1\nb: x\x07\n")  # a control character, the 5th of line 2 (it was a traceback, exit 1)
    with pytest.raises(InputError, match=r"s\.yaml: YAML syntax error at line 2, column 5: unacceptable character "
                                         r"#x0007: special characters are not allowed$"):
        read_yaml(p)
    c = toy_campaign(tmp_path)
    c.write_text(c.read_text() + "replicates: [1\n")
    lines = len(c.read_text().splitlines())
    assert_input_error(run_cli("design", c), f"toy.yaml: YAML syntax error at line {lines + 1}, column 1")
