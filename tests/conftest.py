import os
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

ROOT = Path(__file__).resolve().parents[1]
EXPERIMENTS = ROOT / "experiments"


def small_workshop(**over):
    """A 10 x 10 x 6 m workshop mapping with one box, for tests."""
    ws = {
        "name": "test-shop",
        "bounds": {"min": [0, 0, 0], "max": [10, 10, 6]},
        "resolution": 0.25,
        "uav": {"radius": 0.2},
        "altitude": {"min": 0.5, "max": 5.5},
        "safety_distance": 0.8,
        "start": [1, 1, 1.5],
        "goal": [9, 9, 2.5],
        "obstacles": [{"name": "block", "min": [4, 3, 0], "max": [6, 7, 4], "clearance": 0.3}],
    }
    ws.update(over)
    return ws


@pytest.fixture
def write_yaml(tmp_path):
    def _write(data, name="file.yaml"):
        p = tmp_path / name
        p.write_text(yaml.safe_dump(data, sort_keys=False) if not isinstance(data, str) else data)
        return p
    return _write


def run_cli(*args, cwd=None, timeout=600):
    """Run the real console script; returns the CompletedProcess."""
    exe = Path(sys.executable).with_name("rsm-tune")
    cmd = [str(exe)] if exe.exists() else [sys.executable, "-m", "rsm_tune.cli"]
    env = dict(os.environ, PYTHONUNBUFFERED="1")
    return subprocess.run(cmd + [str(a) for a in args], capture_output=True, text=True, cwd=cwd,
                          timeout=timeout, env=env)


def assert_input_error(proc, *needles):
    """Exit 2, one line on stderr naming every needle, no traceback."""
    assert proc.returncode == 2, (proc.returncode, proc.stdout, proc.stderr)
    err = proc.stderr.strip()
    assert "Traceback" not in proc.stderr, proc.stderr
    assert len(err.splitlines()) == 1, err
    assert err.startswith("error:"), err
    for n in needles:
        assert n in err, (n, err)
