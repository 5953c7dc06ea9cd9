"""The command line teaches itself: help with an example and defaults, --version, bare rsm-tune."""
import re

import pytest

import rsm_tune
from rsm_tune.cli import EXAMPLES
from tests.conftest import run_cli

COMMANDS = ["plan", "design", "run", "analyze", "optimize", "predict", "confirm", "validate", "report",
            "compare", "tuners"]


@pytest.mark.parametrize("command", COMMANDS)
def test_every_command_has_an_example_and_shows_its_defaults(command):
    proc = run_cli(command, "--help")
    assert proc.returncode == 0, proc.stderr
    assert f"example: rsm-tune {command} " in proc.stdout and EXAMPLES[command].split()[1] == command
    if "--format" in proc.stdout:
        assert re.search(r"output format\s+\(default:\s+\w+\)|which report to write\s+\(default:", proc.stdout)


def test_version_and_bare_command():
    v = run_cli("--version")
    assert v.returncode == 0 and v.stdout.strip() == f"rsm-tune {rsm_tune.__version__}"
    bare = run_cli()
    assert bare.returncode == 2 and "usage: rsm-tune" in bare.stderr and "example: rsm-tune run" in bare.stderr
    assert "Traceback" not in bare.stderr
