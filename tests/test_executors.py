"""Executors: the contract each one meets, settings from campaigns and the command line, and an
interrupted serial campaign (Ctrl-C) that stops cleanly and resumes."""
import os
import re
import signal
import sqlite3
import subprocess
import sys
import time
from pathlib import Path

import pytest

from rsm_tune.contracts import Executor
from rsm_tune.executors import (
    MAX_WORKERS_PER_CORE,
    ExecutorSettings,
    ProcessExecutor,
    SerialExecutor,
    executor_settings,
    make_executor,
)
from rsm_tune.specfile import ExecutorSpec
from tests.campaign_helpers import toy_campaign
from tests.conftest import run_cli


def _square(x):
    return x * x


@pytest.mark.parametrize("kind", ["serial", "process"])
def test_every_executor_meets_the_contract_and_computes(kind):
    ex = make_executor(kind, 2)
    try:
        assert isinstance(ex, Executor)
        for name in ("submit", "as_completed", "restart", "terminate", "shutdown"):
            assert callable(getattr(ex, name))
        futures = [ex.submit(_square, i) for i in range(5)]
        assert sorted(f.result() for f in ex.as_completed(futures)) == [0, 1, 4, 9, 16]
    finally:
        ex.shutdown()
    assert isinstance(SerialExecutor(), Executor)
    pool = ProcessExecutor(1)
    pool.terminate()  # stops at once, with nothing in flight


def test_settings_from_a_section_and_overrides(capsys):
    section = ExecutorSpec(kind="process", workers=3)
    assert executor_settings(section) == ExecutorSettings("process", 3, None)
    assert executor_settings(section, kind="serial", workers=1) == ExecutorSettings("serial", 1, None)
    assert executor_settings(section, address="tcp://h:1").address == "tcp://h:1"
    cap = MAX_WORKERS_PER_CORE * (os.cpu_count() or 1)
    assert executor_settings(section, workers=cap + 5).workers == cap
    assert "using" in capsys.readouterr().err
    assert ExecutorSettings("process", 2).parallel and not ExecutorSettings("serial", 4).parallel
    assert not ExecutorSettings("process", 1).parallel


def test_ctrl_c_in_a_serial_campaign_is_one_line_and_resumes(tmp_path):
    path = toy_campaign(tmp_path, target="toy_targets:logged",
                        factors=[{"name": n, "low": -1, "high": 1} for n in "xyz"],
                        design={"type": "factorial", "levels": 3, "randomize": True, "seed": 2},
                        fixed={"log": str(tmp_path / "calls.log"), "sleep": 0.1}, executor={"kind": "serial"})
    proc = subprocess.Popen([str(Path(sys.executable).with_name("rsm-tune")), "run", str(path), "--quiet"],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    db = tmp_path / "out" / "runs.sqlite"
    deadline = time.time() + 60
    while time.time() < deadline:
        if db.exists():
            con = sqlite3.connect(db)
            try:
                done = con.execute("SELECT COUNT(*) FROM runs WHERE status = 'ok'").fetchone()[0]
            except sqlite3.Error:
                done = 0
            con.close()
            if done >= 3:
                break
        time.sleep(0.05)
    proc.send_signal(signal.SIGINT)
    out, err = proc.communicate(timeout=60)
    assert proc.returncode == 130, err
    assert "Traceback" not in err and len(err.strip().splitlines()) == 1
    assert "interrupted (Ctrl-C)" in err and re.search(r": (\d+) of 27 runs stored; run the same command", err)
    stored = int(re.search(r": (\d+) of 27 runs stored", err).group(1))
    con = sqlite3.connect(db)
    states = dict(con.execute("SELECT status, COUNT(*) FROM runs GROUP BY status").fetchall())
    con.close()
    assert "running" not in states and 3 <= states["ok"] < 27  # the run in flight went back to pending
    assert stored == states["ok"]
    resumed = run_cli("run", path, "--quiet")
    assert resumed.returncode == 0, resumed.stderr
    lines = (tmp_path / "calls.log").read_text().splitlines()
    assert 27 <= len(lines) <= 28  # every run once, the interrupted one at most twice
