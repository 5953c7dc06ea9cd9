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


_HEAVY = ("pyDOE3", "statsmodels", "matplotlib", "scipy.stats", "pandas")
_PROBE = """
import contextlib, io, json, sys
from rsm_tune import cli
seen = []
for argv in json.loads(sys.argv[1]):
    with contextlib.redirect_stdout(io.StringIO()), contextlib.redirect_stderr(io.StringIO()):
        try:
            code = cli.main(argv)
        except SystemExit as exc:
            code = exc.code
    seen.append([argv, code, sorted(m for m in HEAVY if m in sys.modules)])
print(json.dumps(seen))
"""


def test_cheap_commands_import_no_statistics_or_plotting():
    """--help, a missing file, a bad option and plan never import pyDOE3, statsmodels or matplotlib (issue 22).

    One fresh interpreter runs the cases in turn and lists the heavy modules loaded after each; a case that
    loaded one shows it in its own row and every row after.
    """
    import json
    import subprocess
    import sys

    from tests.conftest import EXPERIMENTS

    cases = [["--help"], ["run", "--help"], ["design", "missing.yaml"], ["run", "missing.yaml"],
             ["compare", "missing.yaml"], ["tuners", "missing.yaml"], ["run", "x.yaml", "--workers", "0"],
             ["design", "x.yaml", "--colour"], ["plan", str(EXPERIMENTS / "workshop.yaml"), "--format", "json"],
             ["plan", str(EXPERIMENTS / "workshop.yaml"), "--method", "nope"]]
    code = f"HEAVY = {_HEAVY!r}\n" + _PROBE
    proc = subprocess.run([sys.executable, "-c", code, json.dumps(cases)], capture_output=True, text=True,
                          timeout=120)
    assert proc.returncode == 0, proc.stderr
    rows = json.loads(proc.stdout)
    assert [r[1] for r in rows] == [0, 0, 2, 2, 2, 2, 2, 2, 0, 2]
    assert [r[2] for r in rows] == [[]] * len(cases), rows


def test_the_console_script_itself(tmp_path):
    """The installed ``rsm-tune`` script: its version, a missing file as one line and exit 2, a bad option."""
    from tests.conftest import assert_input_error, run_console

    v = run_console("--version")
    assert v.returncode == 0 and v.stdout.strip() == f"rsm-tune {rsm_tune.__version__}"
    assert_input_error(run_console("run", tmp_path / "missing.yaml"), "missing.yaml: file not found")
    assert_input_error(run_console("run", tmp_path / "x.yaml", "--workers", "0"), "--workers")


def test_version_and_bare_command():
    v = run_cli("--version")
    assert v.returncode == 0 and v.stdout.strip() == f"rsm-tune {rsm_tune.__version__}"
    bare = run_cli()
    assert bare.returncode == 2 and "usage: rsm-tune" in bare.stderr and "example: rsm-tune run" in bare.stderr
    assert "Traceback" not in bare.stderr


@pytest.mark.figures  # the figures' progress is one of the phases
def test_phases_are_said_on_a_terminal_and_not_in_a_pipe(tmp_path, monkeypatch):
    import os
    import pty
    import subprocess
    import sys
    from pathlib import Path

    from tests.campaign_helpers import toy_campaign

    path = toy_campaign(tmp_path)
    with monkeypatch.context() as mp:
        mp.setenv("RSM_TUNE_FIGURES", "off")  # only the terminal's run below draws them
        piped = run_cli("run", path)
    assert piped.returncode == 0 and piped.stderr == ""  # captured: warnings and errors only
    master, slave = pty.openpty()
    import fcntl
    import struct
    import termios
    fcntl.ioctl(slave, termios.TIOCSWINSZ, struct.pack("HHHH", 24, 100, 0, 0))  # a terminal 100 columns wide
    exe = str(Path(sys.executable).with_name("rsm-tune"))
    proc = subprocess.Popen([exe, "run", str(path), "--force"], stdout=subprocess.PIPE, stderr=slave)
    os.close(slave)
    chunks = []
    while True:
        try:
            data = os.read(master, 4096)
        except OSError:  # the terminal closed with the process
            break
        if not data:
            break
        chunks.append(data)
    proc.wait(timeout=120)
    os.close(master)
    said = b"".join(chunks).decode()
    assert proc.returncode == 0
    for line in ("analysing 1 response(s) ...", "optimising desirability (20 random starts and the design points) ...",
                 "drawing the report's figures ...", "figures: 100%"):
        assert line in said, said


def test_a_mistyped_command_or_option_is_named_with_its_near_miss():
    """issue 24: one line, exit 2, "did you mean" when a command, a choice or an option is close to the typo."""
    from tests.conftest import assert_input_error

    proc = run_cli("rnu", "x.yaml")
    assert_input_error(proc)
    assert proc.stderr.strip() == "error: rsm-tune: invalid choice: 'rnu' (did you mean 'run'?)"
    proc = run_cli("run", "x.yaml", "--forse")
    assert_input_error(proc)
    assert proc.stderr.strip() == "error: rsm-tune: unrecognized arguments: --forse (did you mean --force?)"
    proc = run_cli("run", "x.yaml", "--forse=1", "--quite", "extra")
    assert_input_error(proc)
    assert proc.stderr.strip() == ("error: rsm-tune: unrecognized arguments: --forse=1 --quite extra "
                                   "(did you mean --force, --quiet?)")
    assert_input_error(run_cli("plan", "w.yaml", "--format", "jsn"),
                       "rsm-tune plan: argument --format: invalid choice: 'jsn' (did you mean 'json'?)")
    # the options are the command's own: --strict is run's, not design's
    assert_input_error(run_cli("run", "x.yaml", "--strikt"), "(did you mean --strict?)")
    design = run_cli("design", "x.yaml", "--strikt")
    assert_input_error(design, "unrecognized arguments: --strikt")
    assert "did you mean" not in design.stderr
    # nothing close: argparse's own words, the choices listed
    far = run_cli("zzzz")
    assert_input_error(far, "rsm-tune: invalid choice: 'zzzz' (choose from 'plan', 'design', 'evaluate', 'run',")
    assert "did you mean" not in far.stderr
    assert_input_error(run_cli("plan", "w.yaml", "--format", "xml"),
                       "invalid choice: 'xml' (choose from 'text', 'json')")
    nothing = run_cli("run", "x.yaml", "--colour")
    assert_input_error(nothing, "rsm-tune: unrecognized arguments: --colour")
    assert "did you mean" not in nothing.stderr
