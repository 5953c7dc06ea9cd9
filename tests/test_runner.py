"""The runner and `rsm-tune run`: executors, failures, timeouts, resume, refusal."""
import csv
import json
import os
import re
import signal
import sqlite3
import subprocess
import sys
import time
from pathlib import Path

import pytest

from rsm_tune.store import open_store
from rsm_tune.workflow import run_campaign
from tests.campaign_helpers import toy_campaign
from tests.conftest import assert_input_error, run_cli, run_console


def _results(out: Path) -> dict:
    rows = list(csv.DictReader((out / "runs.csv").open()))
    return {int(r["run_id"]): (r["x"], r["y"], r["out"], r["status"]) for r in rows}


def test_one_toy_campaign_through_every_executor(tmp_path):
    """... and what the target prints is kept with each run on every executor (issue 35 item 12)."""
    path = toy_campaign(tmp_path, target="toy_targets:prints")
    results = {}
    for kind in ("serial", "process", "dask"):
        s = run_campaign(path, out=str(tmp_path / kind), executor=kind, workers=2, quiet=True, analyse=False)
        assert s.counts == {"ok": 13} and s.executed == 13
        results[kind] = _results(tmp_path / kind)
        con = sqlite3.connect(tmp_path / kind / "runs.sqlite")
        printed = con.execute("SELECT actual, stdout, stderr FROM runs").fetchall()
        con.close()
        assert [(o, e) for _, o, e in printed] == [(f"planning at x = {json.loads(a)['x']:.3f}\nraw bytes\n",
                                                    "warning: a noisy target\n") for a, _, _ in printed], kind
    assert results["serial"] == results["process"] == results["dask"]
    # the values are the target's own: check one centre run by hand
    centre = [v for v in results["serial"].values() if float(v[0]) == 0 and float(v[1]) == 0][0]
    assert float(centre[2]) == pytest.approx(10 - 0.25 - 2 * 0.0625)


def test_failures_are_recorded_and_the_campaign_goes_on(tmp_path):
    path = toy_campaign(tmp_path, target="toy_targets:flaky")
    s = run_campaign(path, quiet=True, analyse=False)
    store = open_store(tmp_path / "out")
    df = store.frame()
    store.close()
    assert s.counts["failed"] > 0 and s.counts["ok"] > 0 and sum(s.counts.values()) == 13
    errors = set(df.loc[df.status == "failed", "error"])
    assert any(e.startswith("RuntimeError: boom at high x") for e in errors)
    assert any("non-finite value for response(s): out" in e for e in errors)
    assert any("did not return response(s): out" in e for e in errors)
    # a second run retries only the failed ones, which fail again
    again = run_campaign(path, quiet=True, analyse=False)
    assert again.executed == s.counts["failed"]
    # the summary names each failed run: id, settings, status and message
    bad = df[df.status == "failed"]
    assert len(again.failed) == len(bad) and {f["run_id"] for f in again.failed} == set(bad.run_id)
    first = bad.iloc[0]
    line = (f"  run {first.run_id} (x = {first.x:.4g}, y = {first.y:.4g}) failed: {first.error}")
    assert line in again.summary().splitlines()


def test_a_response_returned_as_none_is_undefined_for_that_run(tmp_path):
    path = toy_campaign(tmp_path, target="toy_targets:undefined_other",
                        responses=[{"name": "out", "goal": "maximize"}, {"name": "other"}])
    s = run_campaign(path, quiet=True)
    assert s.counts == {"ok": 13}
    rows = list(csv.DictReader((tmp_path / "out" / "runs.csv").open()))
    blank = [r for r in rows if float(r["x"]) > 0.5]
    assert blank and all(r["other"] == "" and r["out"] != "" for r in blank)
    fit = json.loads((tmp_path / "out" / "analysis.json").read_text())["responses"]
    total = {r["source"]: r["df"] for r in fit["other"]["anova"]}["Cor Total"]
    assert total == 13 - len(blank) - 1 and {r["source"]: r["df"] for r in fit["out"]["anova"]}["Cor Total"] == 12


def test_timeout_and_retries(tmp_path):
    path = toy_campaign(tmp_path, target="toy_targets:sleepy", timeout_s=0.3)
    s = run_campaign(path, quiet=True, analyse=False, executor="process", workers=2)
    store = open_store(tmp_path / "out")
    df = store.frame()
    store.close()
    slow = df[df.x > 0.5]
    assert (slow.status == "timeout").all() and len(slow) == s.counts["timeout"] > 0
    assert slow.error.str.contains("timed out after 0.3 s").all()
    assert (df[df.x <= 0.5].status == "ok").all()
    retry = toy_campaign(tmp_path, "retry.yaml", target="toy_targets:once_then_ok", retries=1,
                         fixed={"marker_file": str(tmp_path / "m")}, output="out2")
    assert run_campaign(retry, quiet=True, analyse=False).counts == {"ok": 13}


def test_a_worker_that_dies_does_not_stop_the_campaign(tmp_path):
    path = toy_campaign(tmp_path, target="toy_targets:killer", executor={"kind": "process", "workers": 2})
    s = run_campaign(path, quiet=True, analyse=False)
    store = open_store(tmp_path / "out")
    df = store.frame()
    store.close()
    dead = df[(df.x > 0.5) & (df.y > 0.5)]
    assert len(dead) == 1 and dead.status.iloc[0] == "failed" and "worker died" in dead.error.iloc[0]
    assert s.counts == {"ok": 12, "failed": 1}


def _logged_campaign(tmp_path, sleep):
    return toy_campaign(tmp_path, target="toy_targets:logged",
                        factors=[{"name": n, "low": -1, "high": 1} for n in "xyz"],
                        design={"type": "factorial", "levels": 3, "randomize": True, "seed": 2},
                        fixed={"log": str(tmp_path / "calls.log"), "sleep": sleep},
                        executor={"kind": "serial"})


def _ok_ids(db):
    con = sqlite3.connect(db)
    try:
        return {r[0] for r in con.execute("SELECT run_id FROM runs WHERE status = 'ok'")}
    except sqlite3.OperationalError:  # the schema is not there yet
        return set()
    finally:
        con.close()


def test_resume_after_sigkill_runs_every_run_exactly_once(tmp_path):
    path = _logged_campaign(tmp_path, 0.1)
    proc = subprocess.Popen([str(Path(sys.executable).with_name("rsm-tune")), "run", str(path), "--quiet"],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    db = tmp_path / "out" / "runs.sqlite"
    deadline = time.time() + 60
    while time.time() < deadline:
        if db.exists() and len(_ok_ids(db)) >= 6:
            break
        time.sleep(0.05)
    os.kill(proc.pid, signal.SIGKILL)
    proc.wait()
    done_before = _ok_ids(db)
    assert 6 <= len(done_before) < 27
    calls_before = [tuple(json.loads(line)) for line in (tmp_path / "calls.log").read_text().splitlines()]
    resumed = run_cli("run", path, "--quiet")
    assert resumed.returncode == 0, resumed.stderr
    calls = [tuple(json.loads(line)) for line in (tmp_path / "calls.log").read_text().splitlines()]
    after = calls[len(calls_before):]
    con = sqlite3.connect(db)
    rows = con.execute("SELECT run_id, status, actual FROM runs").fetchall()
    con.close()
    assert len(rows) == 27 and all(r[1] == "ok" for r in rows)
    points = {r[0]: tuple(json.loads(r[2])[n] for n in "xyz") for r in rows}
    # nothing finished before the kill ran again; everything else ran exactly once now
    assert not {points[i] for i in done_before} & set(after)
    assert sorted(after) == sorted(points[i] for i in set(points) - done_before)
    assert len(list(csv.DictReader((tmp_path / "out" / "runs.csv").open()))) == 27


def test_second_run_on_a_busy_folder_is_refused(tmp_path):
    path = _logged_campaign(tmp_path, 0.2)
    exe = str(Path(sys.executable).with_name("rsm-tune"))
    first = subprocess.Popen([exe, "run", str(path), "--quiet"], stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    db = tmp_path / "out" / "runs.sqlite"
    deadline = time.time() + 60
    while time.time() < deadline and not (db.exists() and _ok_ids(db)):
        time.sleep(0.05)
    second = run_cli("run", path, "--quiet")
    first.kill()
    first.wait()
    assert_input_error(second, "in use by another rsm-tune run")


def test_changed_campaign_is_refused_and_fresh_moves_aside(tmp_path):
    path = toy_campaign(tmp_path)
    assert run_cli("run", path, "--quiet").returncode == 0
    changed = toy_campaign(tmp_path, design={"type": "ccd", "alpha": "face", "center": 5})
    assert_input_error(run_cli("run", changed, "--quiet"), "runs.sqlite", "different campaign", "--fresh")
    ok = run_cli("run", changed, "--quiet", "--fresh")
    assert ok.returncode == 0, ok.stderr
    assert len(list((tmp_path / "out").glob(".superseded/*/runs.sqlite"))) == 1


def test_timing_warning_for_parallel_timing_responses(tmp_path):
    path = toy_campaign(tmp_path, responses=[{"name": "out"}, {"name": "other_time"}],
                        target="toy_targets:quad")
    proc = run_cli("run", path, "--quiet", "--executor", "process", "--workers", "2")
    assert "warning: response(s) other_time look like timings" in proc.stderr


def test_a_target_that_raises_systemexit_is_a_failed_run(tmp_path):
    path = toy_campaign(tmp_path, target="toy_targets:exits")
    for kind in ("serial", "process"):
        s = run_campaign(path, out=str(tmp_path / kind), executor=kind, workers=2, quiet=True, analyse=False)
        store = open_store(tmp_path / kind)
        df = store.frame()
        store.close()
        assert s.counts["failed"] == int((df.x > 0.5).sum()) > 0, kind
        assert set(df.loc[df.status == "failed", "error"]) == {"SystemExit: 4"}


def test_a_target_that_raises_keyboardinterrupt_is_a_failed_run(tmp_path):
    """issue 23 item 9: a KeyboardInterrupt the target raises itself (no signal) is a failed run, on
    every executor, and a resume retries those runs instead of aborting again."""
    path = toy_campaign(tmp_path, target="toy_targets:interrupts")
    for kind in ("serial", "process"):
        try:
            s = run_campaign(path, out=str(tmp_path / kind), executor=kind, workers=2, quiet=True, analyse=False)
            store = open_store(tmp_path / kind)
            df = store.frame()
            store.close()
            bad = int((df.x > 0.5).sum())
            assert s.counts == {"ok": 13 - bad, "failed": bad} and bad > 0, kind
            assert set(df.loc[df.status == "failed", "error"]) == {"KeyboardInterrupt: "}, kind
            again = run_campaign(path, out=str(tmp_path / kind), executor=kind, workers=2, quiet=True,
                                 analyse=False)
        except KeyboardInterrupt:  # not pytest's own: the campaign took the target's for a Ctrl-C
            pytest.fail(f"{kind}: the target's KeyboardInterrupt interrupted the campaign")
        assert again.executed == bad and again.counts == s.counts, kind


def test_a_real_sigint_while_a_target_runs_still_interrupts(tmp_path):
    """issue 23 item 9: a SIGINT that reaches the process while a serial target runs interrupts the
    campaign (the run in flight goes back to pending), however the target's KeyboardInterrupt is told
    apart from it."""
    import threading
    if threading.current_thread() is not threading.main_thread():
        pytest.skip("signals reach the main thread only")
    path = toy_campaign(tmp_path, target="toy_targets:sigint_self")
    previous = signal.signal(signal.SIGINT, signal.default_int_handler)
    try:
        with pytest.raises(KeyboardInterrupt):
            run_campaign(path, quiet=True, analyse=False)
    finally:
        signal.signal(signal.SIGINT, previous)
    assert signal.getsignal(signal.SIGINT) is previous  # the runner put the handler back
    con = sqlite3.connect(tmp_path / "out" / "runs.sqlite")
    states = dict(con.execute("SELECT status, COUNT(*) FROM runs GROUP BY status").fetchall())
    con.close()
    assert "failed" not in states and "running" not in states and states["pending"] >= 1, states


def _pids_alive(pids):
    alive = []
    for p in pids:
        try:
            os.kill(p, 0)
            with open(f"/proc/{p}/stat") as fh:
                if fh.read().split()[2] != "Z":
                    alive.append(p)
        except (ProcessLookupError, FileNotFoundError):
            pass
    return alive


@pytest.mark.parametrize("sig", [signal.SIGTERM, signal.SIGKILL])
def test_killed_process_pool_leaves_no_workers_and_resumes(tmp_path, sig):
    log = tmp_path / "calls.log"
    path = toy_campaign(tmp_path, target="toy_targets:counted", fixed={"log": str(log), "sleep": 0.4},
                        executor={"kind": "process", "workers": 2})
    exe = Path(sys.executable).with_name("rsm-tune")
    proc = subprocess.Popen([str(exe), "run", str(path), "--quiet"], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True)
    deadline = time.time() + 60
    while time.time() < deadline and (not log.exists() or len(log.read_text().splitlines()) < 3):
        time.sleep(0.05)
    children = [int(p) for p in subprocess.run(["pgrep", "-P", str(proc.pid)], capture_output=True,
                                               text=True).stdout.split()]
    assert children, "the pool had no workers"
    proc.send_signal(sig)
    _, err = proc.communicate(timeout=30)
    if sig == signal.SIGTERM:
        assert proc.returncode == 143 and "interrupted (SIGTERM)" in err and "Traceback" not in err
    deadline = time.time() + 10
    while _pids_alive(children) and time.time() < deadline:
        time.sleep(0.1)
    assert not _pids_alive(children), "pool workers outlived their parent"
    calls = len(log.read_text().splitlines())
    time.sleep(0.5)  # longer than one run (0.4 s): a runner still going would have logged one by now
    assert len(log.read_text().splitlines()) == calls  # nobody goes on running targets
    done = run_cli("run", path, "--quiet", "--format", "json")
    assert done.returncode == 0, done.stderr
    s = json.loads(done.stdout)
    assert s["counts"] == {"ok": 13} and s["executed"] + s["reused"] == 13 + s.get("confirm", 0)
    con = sqlite3.connect(tmp_path / "out" / "runs.sqlite")
    assert con.execute("SELECT COUNT(*) FROM runs WHERE kind = 'design' AND status = 'ok'").fetchone()[0] == 13
    con.close()


def test_dask_enforces_timeouts_and_bounds_worker_killers(tmp_path):
    """Dask gives up an overdue run and bounds a worker killer.

    issue 23 item 6: the worker of an abandoned run restarts without the runner waiting for it (no 30 s
    stall, no run queued for the restarting worker timing out), distributed prints no traceback, and
    the stored duration is the time the run had when it was given up, not 0.
    """
    path = toy_campaign(tmp_path, target="toy_targets:sleepy", timeout_s=0.5, executor={"kind": "dask", "workers": 2})
    proc = run_console("run", path, "--quiet", timeout=300)
    assert proc.returncode == 0, proc.stderr
    assert "Traceback" not in proc.stderr, proc.stderr
    store = open_store(tmp_path / "out")
    df = store.frame()
    store.close()
    slow = df[df.x > 0.5]
    assert set(slow.status) == {"timeout"} and set(df.loc[df.x <= 0.5, "status"]) == {"ok"}
    assert slow.error.str.contains("abandoned").all()
    assert (slow.duration >= 0.5).all() and (slow.duration < 5).all(), slow.duration
    assert ((slow.finished - slow.started) - slow.duration).abs().max() < 0.05
    path = toy_campaign(tmp_path, "k.yaml", target="toy_targets:killer", output="k")
    s = run_campaign(path, executor="dask", workers=2, quiet=True, analyse=False)
    store = open_store(tmp_path / "k")
    df = store.frame()
    store.close()
    killers = (df.x > 0.5) & (df.y > 0.5)
    assert set(df.loc[killers, "status"]) == {"failed"} and set(df.loc[~killers, "status"]) == {"ok"}
    assert df.loc[killers, "error"].str.startswith("KilledWorker").all()
    assert s.counts == {"ok": 12, "failed": 1}


def test_fresh_against_a_live_run_is_refused_and_moves_nothing(tmp_path):
    log = tmp_path / "calls.log"
    path = toy_campaign(tmp_path, target="toy_targets:counted", fixed={"log": str(log), "sleep": 0.2})
    exe = Path(sys.executable).with_name("rsm-tune")
    live = subprocess.Popen([str(exe), "run", str(path), "--quiet"], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True)
    deadline = time.time() + 60
    while time.time() < deadline and not log.exists():
        time.sleep(0.05)
    assert_input_error(run_cli("run", path, "--fresh", "--quiet"), "in use by another rsm-tune run")
    assert not (tmp_path / "out" / ".superseded").exists()
    _, err = live.communicate(timeout=120)
    assert live.returncode == 0, err
    con = sqlite3.connect(tmp_path / "out" / "runs.sqlite")
    assert con.execute("SELECT COUNT(*) FROM runs WHERE status = 'ok'").fetchone()[0] == 13
    con.close()
    assert len(log.read_text().splitlines()) == 13


def test_fresh_puts_the_old_store_and_outputs_aside_in_one_named_folder(toy_run):
    """issue 24: `--fresh` moves the store and every output rsm-tune wrote into one new folder
    DIR/.superseded/YYYY-MM-DDTHH-MM-SS/, says so on stderr in one line, and leaves the user's files; a
    second --fresh gets a folder of its own."""
    path, out = toy_run
    (out / "notes.txt").write_text("mine")
    before = {p.name: p.read_bytes() for p in out.iterdir() if p.is_file() and p.name not in ("notes.txt", ".lock")}
    assert {"runs.sqlite", "runs.csv", "analysis.json", "optimum.json", "tuned.yaml", "report.md",
            "manifest.json"} <= set(before)
    proc = run_cli("run", path, "--quiet", "--fresh")
    assert proc.returncode == 0, proc.stderr
    lines = [line for line in proc.stderr.splitlines() if line.startswith("--fresh:")]
    aside = [p for p in (out / ".superseded").iterdir()]
    assert len(aside) == 1 and re.fullmatch(r"\d{4}-\d\d-\d\dT\d\d-\d\d-\d\d", aside[0].name)
    assert lines == [f"--fresh: the old store and outputs are in {aside[0]}"]
    assert {p.name: p.read_bytes() for p in aside[0].iterdir()} == before  # every one, as it was
    assert (out / "notes.txt").read_text() == "mine" and not (aside[0] / "notes.txt").exists()
    assert "13 run(s) executed now, 0 reused" in proc.stdout  # started afresh: the 13 design runs again
    assert {"runs.sqlite", "analysis.json", "report.md"} <= {p.name for p in out.iterdir()}
    again = run_cli("run", path, "--quiet", "--fresh")
    assert again.returncode == 0, again.stderr
    assert len(list((out / ".superseded").iterdir())) == 2


class _Counting:
    """A stand-in store that keeps each committed batch's sizes."""

    def __init__(self):
        self.batches = []

    def commit_batch(self, started, finished, back_to_pending=()):
        self.batches.append((len(started), len(finished), list(back_to_pending)))


def test_outcomes_are_committed_in_growing_batches_and_at_the_end(monkeypatch):
    """issue 28: batches of 1, 2, 4 ... runs (each followed by on_commit), then the rest at the end."""
    from rsm_tune import runbatch

    monkeypatch.setattr(runbatch, "FLUSH_S", 3600.0)
    monkeypatch.setattr(runbatch, "FLUSH_RUNS", 4)
    store, commits = _Counting(), []
    buf = runbatch.RunBuffer(store, on_commit=lambda: commits.append(len(store.batches)))
    for i in range(12):
        buf.start(i)
        buf.finish(i, {"status": "ok"})
    assert store.batches == [(1, 1, []), (2, 2, []), (4, 4, []), (4, 4, [])]  # 1 + 2 + 4 + 4 = 11 runs
    buf.start(12)
    buf.commit(back_to_pending=[12])  # run 11 (started and finished) and run 12 (started, put back)
    assert store.batches[-1] == (2, 1, [12]) and commits == [1, 2, 3, 4]
    monkeypatch.setattr(runbatch, "FLUSH_S", 0.0)  # a batch older than FLUSH_S is committed at once
    buf.finish(13, {"status": "ok"})
    assert store.batches[-1] == (0, 1, [])


def test_chunks_take_about_chunk_s_and_a_share_of_the_queue():
    from rsm_tune import runbatch
    from rsm_tune.executors import SerialExecutor

    class Pool:
        workers, enforces_timeout = 2, True

    class Cluster:
        workers, enforces_timeout = 2, False

    runs = [{"run_id": i, "params": {}} for i in range(1000)]
    batch = runbatch._Batch(_Counting(), runs, Pool(), ("t", None, [], None), 0, None, None)
    assert batch.chunk_size(4) == 1  # no run time known yet
    batch.mean_s = 0.01
    assert batch.chunk_size(4) == round(runbatch.CHUNK_S / 0.01)
    batch.mean_s = 0.0
    assert batch.chunk_size(1) == runbatch.MAX_CHUNK and batch.chunk_size(8) == 1000 // 8
    batch.queue = batch.queue.__class__(runs[:10])
    assert batch.chunk_size(4) == 3  # 10 runs over a window of 4: ceil(10 / 4)
    for executor, timeout in ((SerialExecutor(), None), (Cluster(), 2.0)):  # one run a task
        other = runbatch._Batch(_Counting(), runs, executor, ("t", None, [], timeout), 0, None, None)
        other.mean_s = 0.0
        assert other.chunk_size(4) == 1
    assert runbatch._Batch(_Counting(), runs, Cluster(), ("t", None, [], None), 0, None, None).chunked


def _killer_run(db: Path) -> int:
    """The one design run at x > 0.5 and y > 0.5 (where toy_targets.aborts aborts), from its stored settings."""
    con = sqlite3.connect(db)
    rows = con.execute("SELECT run_id, actual FROM runs").fetchall()
    con.close()
    ids = [rid for rid, a in rows if json.loads(a)["x"] > 0.5 and json.loads(a)["y"] > 0.5]
    assert len(ids) == 1
    return ids[0]


def test_a_target_that_aborts_the_process_fails_that_run_after_two_deaths(tmp_path):
    """issue 35 item 6: under the serial executor a target that aborts the process (os.abort(), SIGABRT) kills
    the console script; the next start says which run did it and runs it again; the second death makes it a
    failed run ("the process died running it"), never run again, and the campaign finishes with every other
    run stored exactly once."""
    path = toy_campaign(tmp_path, target="toy_targets:aborts", design={"type": "ccd", "alpha": "rotatable",
                                                                        "center": 1, "randomize": True, "seed": 7})
    db, exe = tmp_path / "out" / "runs.sqlite", str(Path(sys.executable).with_name("rsm-tune"))
    first = subprocess.run([exe, "run", str(path), "--quiet"], capture_output=True, text=True, timeout=120)
    assert first.returncode == -signal.SIGABRT, first.stderr
    killer = _killer_run(db)
    assert (tmp_path / "out" / ".running").read_text().split()[0] == str(killer)
    second = subprocess.run([exe, "run", str(path), "--quiet"], capture_output=True, text=True, timeout=120)
    assert second.returncode == -signal.SIGABRT
    assert second.stderr.startswith(f"warning: run {killer} killed the process last time (Fatal Python error: "
                                    "Aborted; attempt 1 of 2): it runs again\n"), second.stderr
    third = run_cli("run", path, "--quiet", "--format", "json")
    assert third.returncode == 0, third.stderr
    assert third.stderr.startswith(f"warning: run {killer} killed the process last time (Fatal Python error: "
                                   "Aborted; attempt 2 of 2): recorded as failed (the process died running it)\n")
    error = "the process died running it (2 times; Fatal Python error: Aborted)"
    failed = json.loads(third.stdout)["failed"]
    assert [(f["run_id"], f["status"], f["error"]) for f in failed] == [(killer, "failed", error)]
    con = sqlite3.connect(db)
    rows = con.execute("SELECT run_id, status, died, error FROM runs ORDER BY run_id").fetchall()
    con.close()
    assert [r[0] for r in rows] == list(range(1, 10))  # a 2-factor CCD with one centre point: 9 runs, each once
    assert [r[1:] for r in rows if r[0] != killer] == [("ok", 0, None)] * 8
    assert [r[1:] for r in rows if r[0] == killer] == [("failed", 2, error)]
    assert not (tmp_path / "out" / ".running").exists()
    again = run_cli("run", path, "--quiet", "--format", "json")  # it is failed for good: never run again
    assert again.returncode == 0 and json.loads(again.stdout)["executed"] == 0 and again.stderr == ""


def test_what_a_serial_target_prints_is_kept_with_its_run_and_json_stays_parseable(tmp_path):
    """issue 35 item 12: a target's prints (stdout, stderr, stdout's byte buffer) no longer land in the command's
    own output: each run keeps its own in the store, and a failed run shows the end of it (bounded)."""
    path = toy_campaign(tmp_path, target="toy_targets:prints_then_fails")
    proc = run_cli("run", path, "--quiet", "--format", "json")
    assert proc.returncode == 0 and "planning" not in proc.stderr
    _check_printed(tmp_path / "out", json.loads(proc.stdout))


def _check_printed(out: Path, result: dict) -> None:
    con = sqlite3.connect(out / "runs.sqlite")
    rows = con.execute("SELECT actual, status, stdout, stderr FROM runs").fetchall()
    con.close()
    assert len(rows) == 13
    for actual, status, stdout, stderr in rows:
        x = json.loads(actual)["x"]
        assert stdout == f"planning at x = {x:.3f}\nraw bytes\n"
        if status == "ok":
            assert stderr == "warning: a noisy target\n"
        else:  # 15 + 5000 characters said last, of which the store keeps the last 4000
            assert stderr == "[1,040 characters cut] " + ("warning: a noisy target\ngiving up now: " + "z" * 5000
                                                          + "\n")[-4000:]
    (f,) = result["failed"]
    assert f["error"] == "RuntimeError: no path" and f["stdout"] == "planning at x = 1.000\nraw bytes\n"
    assert f["stderr"] == "[4,040 characters cut] " + "z" * 999 + "\n"  # the last 1,000 of the 5,040 said


def test_what_a_pool_worker_s_target_prints_stays_out_of_the_json(tmp_path):
    """issue 35 item 12: the same through the process pool, whose workers wrote to the console script's stdout."""
    path = toy_campaign(tmp_path, target="toy_targets:prints_then_fails", executor={"kind": "process", "workers": 2})
    proc = run_console("run", path, "--quiet", "--format", "json")
    assert proc.returncode == 0, proc.stderr
    assert "planning" not in proc.stderr
    _check_printed(tmp_path / "out", json.loads(proc.stdout))


def test_a_serial_call_that_raises_outside_the_target_fails_its_run_once(tmp_path, monkeypatch):
    """The serial executor's runs are called in the runner's loop: a call that raises around the target (not in
    it) is a failed run, not retried, and the others go on, as a future's error was."""
    from rsm_tune import runbatch

    real, calls = runbatch._marked, []

    def marked(mark, run_id, *args):
        calls.append(run_id)
        if run_id == 3:
            raise RuntimeError("the mark could not be set")
        return real(mark, run_id, *args)

    monkeypatch.setattr(runbatch, "_marked", marked)
    path = toy_campaign(tmp_path, retries=2)
    s = run_campaign(path, out=str(tmp_path / "out"), quiet=True, analyse=False)
    store = open_store(tmp_path / "out")
    df = store.frame().set_index("run_id")
    store.close()
    assert s.counts == {"ok": 12, "failed": 1} and calls.count(3) == 1 and len(calls) == 13
    assert df.loc[3, "status"] == "failed" and df.loc[3, "error"] == "RuntimeError: the mark could not be set"
    assert df.loc[3, "attempts"] == 1 and (df.drop(index=3).attempts == 1).all()
