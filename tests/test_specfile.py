"""Spec files: bounded YAML, one-line validation errors, and the sections campaigns and comparisons share."""
from pathlib import Path

import pytest

from rsm_tune.errors import InputError
from rsm_tune.specfile import ExecutorSpec, RandomScenarios, output_dir, read_yaml, validate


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
