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
from tests.conftest import run_cli, run_console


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


def test_a_dying_pool_worker_leaves_the_others_quiet(tmp_path):
    """issue 23 item 17: when one pool worker dies (os._exit), the pool's other workers, stopped with
    SIGTERM, print no traceback (before, each raised the command line's ``Interrupted`` in itself)."""
    path = toy_campaign(tmp_path, target="toy_targets:killer", executor={"kind": "process", "workers": 2})
    proc = run_console("run", path, "--quiet", timeout=300)
    assert proc.returncode == 0, proc.stderr
    assert "store: failed 1, ok 12" in proc.stdout, proc.stdout
    for stream in (proc.stdout, proc.stderr):
        assert "Traceback" not in stream and "Interrupted" not in stream, stream


def _pool_worker_state(_):
    from rsm_tune.lock import FolderLock
    return (os.getpid(), list(FolderLock.held), signal.getsignal(signal.SIGINT) == signal.SIG_IGN,
            signal.getsignal(signal.SIGTERM) == signal.SIG_DFL)


def test_every_forked_pool_starts_its_workers_with_the_run_workers_initializer(tmp_path, monkeypatch):
    """issue 23 items 4 and 17: the optimiser's pool, like the runs' pool, has workers that hold none of
    the folder locks, leave Ctrl-C to the parent and die of SIGTERM (the command line's handler, which
    raises ``Interrupted``, is not theirs)."""
    import multiprocessing as mp

    from rsm_tune.lock import FolderLock
    from rsm_tune.slsqp import map_starts
    if "fork" not in mp.get_all_start_methods():
        pytest.skip("the pools fork")
    monkeypatch.setattr(os, "cpu_count", lambda: 4)
    lock = FolderLock(tmp_path)
    previous = signal.signal(signal.SIGTERM, lambda *a: None)
    try:
        states = map_starts(_pool_worker_state, list(range(48)))
        runs = ProcessExecutor(2)
        try:
            states += [runs.submit(_pool_worker_state, 0).result()]
        finally:
            runs.shutdown()
    finally:
        signal.signal(signal.SIGTERM, previous)
        lock.release()
    assert os.getpid() not in {s[0] for s in states}  # drawn in workers
    assert all(s[1:] == ([], True, True) for s in states), states


def _sleep(s):
    time.sleep(s)


def test_a_killed_pool_has_wound_down_and_left_the_exit_list_when_kill_pool_returns():
    """A killed pool's manager thread has ended (its workers reaped) when :func:`kill_pool` returns, and the
    interpreter's exit does not write to its wake-up pipe: at exit, concurrent.futures wakes every thread on
    that list without the lock the thread closes its pipe under (CPython 3.11), an EBADF traceback when the
    two meet; kill_pool once read the thread after ``shutdown()`` had forgotten it, and never waited."""
    import concurrent.futures.process as cfp

    from rsm_tune.pools import kill_pool, worker_pool
    pool = worker_pool(2)
    futures = [pool.submit(_sleep, 30) for _ in range(4)]
    manager, workers = pool._executor_manager_thread, list(pool._processes.values())
    assert manager in cfp._threads_wakeups and all(w.is_alive() for w in workers)
    started = time.monotonic()
    kill_pool(pool)
    assert time.monotonic() - started < 2.0
    assert not manager.is_alive() and manager not in cfp._threads_wakeups
    assert all(w.exitcode == -signal.SIGKILL for w in workers)  # reaped, killed
    assert all(f.done() for f in futures)


#: a pool worker killed half-way through sending its result: the header announces 1 MB, 10 bytes follow
_HALF_SENT = """
import struct, sys, time
from pathlib import Path
from rsm_tune.pools import kill_pool, worker_pool

def half_sent(flag):
    results = sys._getframe(1).f_locals["result_queue"]  # the pool worker's loop calls this task
    results._wlock.acquire()
    results._writer._send(struct.pack("!i", 1 << 20) + b"x" * 10)
    Path(flag).touch()
    time.sleep(60)

pool = worker_pool(2)
pool.submit(half_sent, sys.argv[1])
while not Path(sys.argv[1]).exists():
    time.sleep(0.01)
time.sleep(0.2)  # the manager thread reads the 10 bytes and waits for the rest
manager = pool._executor_manager_thread
kill_pool(pool)
print(manager.is_alive())
sys.exit(130)
"""


def test_a_pool_killed_while_a_worker_sends_a_result_winds_down_and_exits_at_once(tmp_path):
    """A worker killed half-way through sending a result (the report's figures, hundreds of kB a task) left
    the pool's manager thread waiting for the rest for ever (this process held a write end of the pipe
    too): the interpreter's exit, which joins that thread, hung."""
    started = time.monotonic()
    proc = subprocess.run([sys.executable, "-c", _HALF_SENT, str(tmp_path / "sent")], capture_output=True,
                          text=True, timeout=60)
    assert proc.returncode == 130 and proc.stderr == "", proc.stderr
    assert proc.stdout.split() == ["False"]  # wound down within kill_pool
    assert time.monotonic() - started < 10


def _start(cmd, env, log):
    return subprocess.Popen(cmd, stdout=log, stderr=subprocess.STDOUT, env=env, start_new_session=True)


def _stop(proc):
    try:
        os.killpg(proc.pid, signal.SIGKILL)
    except ProcessLookupError:
        pass
    proc.wait(timeout=30)


def test_a_real_cluster_keeps_every_run_once_when_a_worker_is_killed_hangs_or_dies(tmp_path):
    """issue 28: `dask scheduler` and two `dask worker` processes on loopback, as on a real cluster.

    One worker is killed (with its nanny) mid-campaign; on the other a run hangs past its timeout and one
    kills its worker process (the nanny brings it back).  Every run is stored once, the hanging run as
    timeout, the dying one as failed, and every other run's result is the one a serial run computes.
    """
    pytest.importorskip("dask.distributed")
    import json

    dask_cli = Path(sys.executable).with_name("dask")
    env = dict(os.environ, PYTHONPATH=str(tmp_path), DASK_DISTRIBUTED__SCHEDULER__ALLOWED_FAILURES="2")
    cluster_log = open(tmp_path / "cluster.log", "w")
    procs = [_start([str(dask_cli), "scheduler", "--host", "127.0.0.1", "--port", "0", "--no-dashboard",
                     "--scheduler-file", str(tmp_path / "scheduler.json")], env, cluster_log)]
    try:
        deadline = time.time() + 60
        while not (tmp_path / "scheduler.json").exists() and time.time() < deadline:
            time.sleep(0.1)
        address = json.loads((tmp_path / "scheduler.json").read_text())["address"]
        for name in ("doomed", "steady"):
            procs.append(_start([str(dask_cli), "worker", address, "--nthreads", "1", "--name", name,
                                 "--no-dashboard", "--host", "127.0.0.1"], env, cluster_log))
        from distributed import Client
        with Client(address, timeout="30s") as client:
            client.wait_for_workers(2, timeout=60)
        log = tmp_path / "calls.log"
        path = toy_campaign(tmp_path, target="toy_targets:hang_or_die", fixed={"log": str(log), "sleep": 0.1},
                            timeout_s=4,
                            executor={"kind": "dask"})
        exe = Path(sys.executable).with_name("rsm-tune")
        run = subprocess.Popen([str(exe), "run", str(path), "--executor", "dask", "--address", address, "--quiet"],
                               stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=env)
        while time.time() < deadline + 60 and (not log.exists() or len(log.read_text().splitlines()) < 3):
            time.sleep(0.05)
        _stop(procs[1])  # the doomed worker and its nanny, mid-campaign
        _, err = run.communicate(timeout=240)
        statuses = sqlite3.connect(tmp_path / "out" / "runs.sqlite").execute(
            "SELECT status, error, actual FROM runs").fetchall()
        assert run.returncode == 0, (err, statuses)
    finally:
        for proc in reversed(procs):
            _stop(proc)
        cluster_log.close()
    con = sqlite3.connect(tmp_path / "out" / "runs.sqlite")
    rows = con.execute("SELECT run_id, status, params, responses FROM runs WHERE kind = 'design'").fetchall()
    con.close()
    assert len(rows) == 13 and len({r[0] for r in rows}) == 13  # every run of the 13-point CCD, once
    for _, status, params, result in rows:
        p = json.loads(params)
        if p["x"] > 0.5 and p["y"] > 0.5:
            assert status == "failed"
        elif p["x"] < -0.5 and p["y"] < -0.5:
            assert status == "timeout"
        else:
            assert status == "ok" and json.loads(result)["out"] == pytest.approx(p["x"] + 2 * p["y"], abs=1e-12)
