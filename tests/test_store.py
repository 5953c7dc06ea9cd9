import csv
import errno
import hashlib
import shlex
import shutil
import sqlite3
import subprocess
import sys
from pathlib import Path

import pandas as pd
import pytest

from rsm_tune import store as store_module
from rsm_tune.errors import InputError
from rsm_tune.store import csv_columns, fresh, open_store, write_csv, write_if_changed
from tests.campaign_helpers import toy_campaign
from tests.conftest import assert_input_error, run_cli


def _runs(n=3):
    return pd.DataFrame([{"run_id": i, "std_order": i, "run_order": i, "point_type": "center", "replicate": 1,
                          "scenario": "", "x": 0.5 * i, "x_coded": i - 2.0, "params": {"x": 0.5 * i}}
                         for i in range(1, n + 1)])


def test_record_frame_and_csv(tmp_path):
    s = open_store(tmp_path)
    s.add_runs(_runs(), ["x"])
    s.add_runs(_runs(), ["x"])  # idempotent
    assert [r["run_id"] for r in s.pending()] == [1, 2, 3]
    s.mark_started(2)
    s.record(2, {"status": "ok", "responses": {"out": 4.5}, "duration": 0.25, "started": 1.0, "finished": 1.25})
    s.record(3, {"status": "failed", "error": "ValueError: bad", "duration": 0.1})
    assert s.counts() == {"pending": 1, "ok": 1, "failed": 1}
    assert [r["run_id"] for r in s.pending()] == [1, 3]
    write_csv(s, tmp_path / "runs.csv", ["x"], ["out"])
    rows = list(csv.DictReader((tmp_path / "runs.csv").open()))
    assert list(rows[0]) == csv_columns(["x"], ["out"])
    assert rows[1]["out"] == "4.5" and rows[1]["status"] == "ok" and rows[1]["duration_s"] == "0.25"
    assert rows[2]["error"] == "ValueError: bad" and rows[2]["out"] == ""
    assert rows[1]["x"] == "1.0" and rows[1]["x_coded"] == "0.0"
    s.close()


def test_bind_refuses_a_changed_campaign(tmp_path):
    s = open_store(tmp_path)
    s.bind("aaaa", {})
    s.bind("aaaa", {})
    with pytest.raises(InputError, match="different campaign.*--fresh"):
        s.bind("bbbb", {})
    s.close()


def test_lock_is_exclusive(tmp_path):
    a, b = open_store(tmp_path), open_store(tmp_path)
    a.lock()
    with pytest.raises(InputError, match="in use by another rsm-tune run"):
        b.lock()
    a.unlock()
    b.lock()
    a.close()
    b.close()


def test_fresh_moves_aside_and_deletes_nothing(tmp_path):
    s = open_store(tmp_path)
    s.add_runs(_runs(), ["x"])
    s.close()
    (tmp_path / "runs.csv").write_text("old\n")
    aside = fresh(tmp_path)
    assert (aside / "runs.sqlite").exists() and (aside / "runs.csv").read_text() == "old\n"
    assert not (tmp_path / "runs.sqlite").exists()
    assert fresh(tmp_path) is None


def _keyed(keys):
    return pd.DataFrame([{"run_id": 0, "std_order": 0, "run_order": i + 1, "point_type": "arm", "replicate": 1,
                          "scenario": "", "arm": k[0], "params": {"k": k}, "key": k} for i, k in enumerate(keys)])


def test_keyed_runs_are_reused_superseded_and_reinstated(tmp_path):
    s = open_store(tmp_path)
    runs = s.sync_keyed(_keyed(["a1", "b1"]))
    assert list(runs.run_id) == [1, 2]
    s.record(1, {"status": "ok", "responses": {"m": 1.0}})
    s.record(2, {"status": "ok", "responses": {"m": 2.0}})
    runs = s.sync_keyed(_keyed(["a1", "b2"]))  # b's parameters changed
    assert list(runs.run_id) == [1, 3]
    st = dict(s.con.execute("SELECT run_id, status FROM runs").fetchall())
    assert st == {1: "ok", 2: "superseded", 3: "pending"}
    assert [r["run_id"] for r in s.pending()] == [3]
    assert s.frame().set_index("run_id").loc[2, "m"] == 2.0  # kept with its result
    runs = s.sync_keyed(_keyed(["a1", "b1"]))  # and back
    st = dict(s.con.execute("SELECT run_id, status FROM runs").fetchall())
    assert list(runs.run_id) == [1, 2] and st == {1: "ok", 2: "ok", 3: "superseded"}
    s.close()


def test_opening_and_binding_again_writes_nothing(tmp_path):
    s = open_store(tmp_path)
    s.add_runs(_runs(), ["x"])
    s.bind("aaaa", {"spec": 1})
    s.close()
    before = (tmp_path / "runs.sqlite").read_bytes()
    s = open_store(tmp_path)
    s.bind("aaaa", {"spec": 1})
    s.add_runs(_runs(), ["x"])
    s.frame()
    s.close()
    assert (tmp_path / "runs.sqlite").read_bytes() == before


def test_fresh_on_a_live_folder_touches_nothing(tmp_path):
    from rsm_tune.store import claim
    live = claim(tmp_path, "aaaa", {})
    live.add_runs(_runs(), ["x"])
    before = (tmp_path / "runs.sqlite").read_bytes()
    with pytest.raises(InputError, match="in use by another rsm-tune run"):
        claim(tmp_path, "aaaa", {}, fresh_start=True)
    assert (tmp_path / "runs.sqlite").read_bytes() == before
    assert not (tmp_path / ".superseded").exists()
    live.close()


def test_a_damaged_store_is_an_input_error_and_kept(tmp_path):
    (tmp_path / "runs.sqlite").write_bytes(b"not a database at all" * 100)
    before = (tmp_path / "runs.sqlite").read_bytes()
    with pytest.raises(InputError, match="damaged run store"):
        open_store(tmp_path)
    assert (tmp_path / "runs.sqlite").read_bytes() == before


# -- issue 23 -----------------------------------------------------------------
def _db(folder):
    return sqlite3.connect(folder / "runs.sqlite")


def _toy_run(tmp_path, **over):
    path = toy_campaign(tmp_path, **over)
    proc = run_cli("run", path, "--quiet")
    assert proc.returncode == 0, proc.stderr
    return path, tmp_path / "out"


def _tree(folder):
    return {p.relative_to(folder).as_posix(): (p.read_bytes(), p.stat().st_mtime_ns)
            for p in sorted(folder.rglob("*")) if p.is_file() and p.name != ".lock"}


def _filling_connections(monkeypatch, after_starts: int):
    """sqlite3.connect made to fill the database: 512-byte pages, and after the ``after_starts``-th run
    started no page more (SQLite's own ``max_page_count``, so SQLite itself says the disk is full)."""
    real = sqlite3.connect
    started = [0]

    class Filling(sqlite3.Connection):
        def _started(self, sql, count):  # runs marked running, or finished in the batch that started them
            if sql.startswith("UPDATE runs SET status") and "attempts = attempts + 1" in sql:
                before, started[0] = started[0], started[0] + count
                if before < after_starts <= started[0]:
                    pages = super().execute("PRAGMA page_count").fetchone()[0]
                    super().execute(f"PRAGMA max_page_count = {pages}")

        def execute(self, sql, *args):
            self._started(sql, 1)
            return super().execute(sql, *args)

        def executemany(self, sql, rows):  # the runner's batches: a statement for the runs of a kind
            rows = list(rows)
            self._started(sql, len(rows))
            return super().executemany(sql, rows)

    def connect(*args, **kwargs):
        con = real(*args, factory=Filling, **kwargs)
        con.execute("PRAGMA page_size = 512")  # before the database is made; nothing once it is
        return con

    monkeypatch.setattr(sqlite3, "connect", connect)


def test_a_full_disk_stops_the_run_and_it_resumes_with_every_run_stored_once(tmp_path, monkeypatch):
    """issue 23 item 13: a full database is exit 2 naming the store and its stored runs, not an
    OperationalError; the store stays consistent and the next run, with space again, goes on."""
    log = tmp_path / "calls.log"
    path = toy_campaign(tmp_path, target="toy_targets:counted", fixed={"log": str(log), "sleep": 0})
    _filling_connections(monkeypatch, after_starts=4)
    proc = run_cli("run", path, "--quiet")
    assert_input_error(proc, str(tmp_path / "out" / "runs.sqlite"), "no space left on device (")
    monkeypatch.undo()
    con = _db(tmp_path / "out")
    assert con.execute("PRAGMA integrity_check").fetchone()[0] == "ok"
    ok = con.execute("SELECT COUNT(*) FROM runs WHERE status = 'ok'").fetchone()[0]
    total = con.execute("SELECT COUNT(*) FROM runs").fetchone()[0]
    con.close()
    assert f"({ok} runs stored)" in proc.stderr
    assert 0 < ok < total == 13
    first = len(log.read_text().splitlines())
    assert run_cli("run", path, "--quiet").returncode == 0
    assert len(log.read_text().splitlines()) - first == total - ok  # only the runs not stored are made again
    con = _db(tmp_path / "out")
    rows = con.execute("SELECT std_order, replicate, scenario, status FROM runs WHERE kind = 'design'").fetchall()
    con.close()
    assert len(rows) == 13 and len({r[:3] for r in rows}) == 13 and {r[3] for r in rows} == {"ok"}


def test_no_space_for_the_csv_is_an_input_error_that_keeps_the_old_file(tmp_path, monkeypatch):
    """issue 23 item 13: ENOSPC writing runs.csv names the store and its stored runs; the old CSV is
    kept and no half-written copy is left."""
    s = open_store(tmp_path)
    s.add_runs(_runs(), ["x"])
    s.record(2, {"status": "ok", "responses": {"out": 4.5}})
    (tmp_path / "runs.csv").write_text("old\n")

    def full(self, data):
        Path.write_text(self, "half")
        raise OSError(errno.ENOSPC, "No space left on device", str(self))

    monkeypatch.setattr(Path, "write_bytes", full)
    with pytest.raises(InputError, match=r"runs.sqlite: no space left on device \(1 runs stored\)"):
        write_csv(s, tmp_path / "runs.csv", ["x"], ["out"])
    with pytest.raises(InputError, match=r"report.md: no space left on device"):
        write_if_changed(tmp_path / "report.md", "text")
    monkeypatch.undo()
    assert (tmp_path / "runs.csv").read_text() == "old\n"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["runs.csv", "runs.sqlite", "runs.sqlite-shm",
                                                         "runs.sqlite-wal"]
    s.close()


def _read_only_folder(monkeypatch, folder):
    """As if ``folder`` could not be written (the tests run as root, where chmod stops nothing): SQLite
    cannot open its store for writing, and its lock file cannot be made."""
    real = sqlite3.connect
    store = str(folder / "runs.sqlite")

    def connect(database, *args, **kwargs):
        if str(database) == store:
            raise sqlite3.OperationalError("attempt to write a readonly database")
        return real(database, *args, **kwargs)

    def no_lock(where):
        raise PermissionError(errno.EACCES, "Permission denied", str(Path(where) / ".lock"))

    monkeypatch.setattr(sqlite3, "connect", connect)
    monkeypatch.setattr(store_module, "FolderLock", no_lock)


def test_a_read_only_folder_is_read_and_not_called_damaged(tmp_path, monkeypatch):
    """issue 23 item 14: commands that only read work in a read-only folder (and write nothing); those
    that write say the folder is read-only, not that the store is damaged."""
    path, out = _toy_run(tmp_path)
    before = _tree(out)
    _read_only_folder(monkeypatch, out)
    for args in (("analyze", out), ("predict", out, "--at", "x=0", "--at", "y=0"), ("report", out)):
        proc = run_cli(*args)
        assert proc.returncode == 0, (args, proc.stderr)
    assert _tree(out) == before
    for args in (("run", path, "--quiet"), ("run", path, "--quiet", "--fresh")):
        assert_input_error(run_cli(*args), f"{out} is read-only (cannot write the run store)")
    with store_module.Store(out) as store:
        store.lock()
        assert store.frame().shape[0] == 13
        with pytest.raises(InputError, match="is read-only .cannot write the run store.$"):
            store.set_meta("note", 1)
    assert _tree(out) == before


def test_a_store_opened_to_read_writes_nothing(tmp_path):
    """issue 23 item 14: ``Store(folder)`` reads through a connection that refuses writes, so that a
    reading command cannot change the store; a write method turns it into a writing one."""
    s = open_store(tmp_path)
    s.add_runs(_runs(), ["x"])
    s.close()
    before = _tree(tmp_path)
    with store_module.Store(tmp_path) as s:
        assert len(s.frame()) == 3
        with pytest.raises(sqlite3.OperationalError, match="readonly"):
            s.con.execute("UPDATE runs SET status = 'ok'")
    assert _tree(tmp_path) == before
    with store_module.Store(tmp_path) as s:
        s.record(1, {"status": "ok", "responses": {"out": 1.0}})
        assert s.counts() == {"ok": 1, "pending": 2}


@pytest.mark.parametrize("column", ["responses", "attempts"])
def test_a_dropped_column_is_a_damaged_store(tmp_path, column):
    """issue 23 item 15: a store that lost a column is "damaged run store ...: table runs lacks column X"
    (exit 2), not a traceback; nothing in the folder changes."""
    path, out = _toy_run(tmp_path)
    con = _db(out)
    con.execute(f"ALTER TABLE runs DROP COLUMN {column}")
    con.commit()
    con.close()
    before = _tree(out)
    for args in (("analyze", out), ("run", path, "--quiet")):
        assert_input_error(run_cli(*args), "runs.sqlite: damaged run store", f"table runs lacks column {column}")
    assert _tree(out) == before


def test_a_renumbered_run_is_damage_not_a_second_run(tmp_path):
    """issue 23 item 15: a design run whose run id was changed by hand is reported as damage; it is not
    made again and counted twice."""
    path, out = _toy_run(tmp_path)
    con = _db(out)
    con.execute("UPDATE runs SET run_id = 99 WHERE run_id = 3")
    con.commit()
    con.close()
    before = _tree(out)
    for args in (("run", path, "--quiet"), ("analyze", out)):
        assert_input_error(run_cli(*args), "runs.sqlite: damaged run store", "design run 99 is in run order 3")
    assert _tree(out) == before


def test_run_ids_that_do_not_match_their_design_points_are_damage(tmp_path):
    """issue 23 item 15: one design point under two run ids, or a design run stored under another's id,
    or one key twice, is a damaged store."""
    s = open_store(tmp_path)
    s.add_runs(_runs(), ["x"])
    s.con.execute("UPDATE runs SET run_id = 7, run_order = 7 WHERE run_id = 3")  # renumbered, order and all
    with pytest.raises(InputError, match=r"damaged run store \(run 7 holds run 3's design point"):
        s.add_runs(_runs(), ["x"])
    s.con.execute("INSERT INTO runs (run_id, kind, std_order, run_order, replicate, scenario) "
                  "VALUES (3, 'design', 9, 3, 1, '')")  # another point under run 3's id
    with pytest.raises(InputError, match=r"run 3 holds std_order 9, replicate 1, scenario ''"):
        s.add_runs(_runs(), ["x"])
    s.con.execute("UPDATE runs SET std_order = 2 WHERE run_id = 3")  # two runs of one design point
    s.close()
    with pytest.raises(InputError, match=r"damaged run store \(runs 2, 3 are one design run \(std_order 2"):
        open_store(tmp_path)
    k = tmp_path / "keyed"
    s = open_store(k)
    s.sync_keyed(_keyed(["a1", "b1"]))
    s.con.execute("UPDATE runs SET key = 'a1' WHERE run_id = 2")
    s.close()
    with pytest.raises(InputError, match=r"damaged run store \(design runs 1, 2 have one key"):
        open_store(k)


def _read_only_mount(folder, *command):
    """Run ``command`` where ``folder`` is bind-mounted read-only onto itself (a private mount namespace);
    None when this machine does not allow it."""
    if shutil.which("unshare") is None:
        return None
    f = shlex.quote(str(folder))
    mount = f"mount --bind {f} {f} && mount -o remount,ro,bind {f} && [ ! -w {f} ]"
    if subprocess.run(["unshare", "-m", "sh", "-c", mount], capture_output=True).returncode != 0:
        return None
    return subprocess.run(["unshare", "-m", "sh", "-c", f"{mount} && exec {shlex.join(map(str, command))}"],
                          capture_output=True, text=True, timeout=600)


def test_a_really_read_only_folder(tmp_path):
    """issue 23 item 14: on a read-only mount, analyze reads the store (SQLite cannot make its -wal there)
    and confirm, which would add runs, says the folder is read-only."""
    path, out = _toy_run(tmp_path)
    before = _tree(out)
    exe = Path(sys.executable).with_name("rsm-tune")
    proc = _read_only_mount(out, exe, "analyze", out)
    if proc is None:
        pytest.skip("no read-only bind mount here (needs unshare and mount privileges)")
    assert proc.returncode == 0 and "Response out" in proc.stdout, proc.stderr
    proc = _read_only_mount(out, exe, "confirm", out)
    assert_input_error(proc, f"{out} is read-only (cannot write the run store)")
    assert _tree(out) == before


def test_a_batch_is_one_transaction_of_starts_outcomes_and_runs_put_back(tmp_path):
    """issue 28: the runner's batch: starts (attempts counted), outcomes, then started runs put back to
    pending, all or nothing."""
    s = open_store(tmp_path)
    s.add_runs(_runs(4), ["x"])
    ok = {"status": "ok", "responses": {"out": 2.5}, "started": 5.0, "finished": 6.0, "duration": 1.0, "worker": "w"}
    s.commit_batch([(1, 1.0, ""), (2, 2.0, ""), (2, 3.0, ""), (3, 4.0, "")], [(1, ok)], back_to_pending=[3, 1])
    rows = s.con.execute("SELECT run_id, status, attempts, started, responses FROM runs ORDER BY run_id").fetchall()
    # run 1 finished (not put back: it is no longer running); run 2 started twice; run 3 put back; run 4 untouched
    assert rows == [(1, "ok", 1, 5.0, '{"out": 2.5}'), (2, "running", 2, 3.0, None), (3, "pending", 1, 4.0, None),
                    (4, "pending", 0, None, None)]
    with pytest.raises(sqlite3.IntegrityError):  # a bad row fails the whole batch
        s.commit_batch([(4, 7.0, "")], [(2, {**ok, "status": None})])
    assert s.con.execute("SELECT status, attempts FROM runs WHERE run_id = 4").fetchone() == ("pending", 0)
    s.close()


def test_frame_records_are_to_dict_records(tmp_path):
    df = pd.DataFrame({"i": [1, 2], "f": [0.5, float("nan")], "s": ["a", None], "o": [{"k": 1}, None],
                       "b": [True, False]})
    assert repr(store_module.frame_records(df)) == repr(df.to_dict("records"))  # repr: nan is not nan
    assert [type(v) for v in store_module.frame_records(df)[0].values()] == [int, float, str, dict, bool]


def _old_columns(folder, columns):
    con = _db(folder)
    try:
        return con.execute(f"SELECT {', '.join(columns)} FROM runs ORDER BY run_id").fetchall()
    finally:
        con.close()


def test_an_old_store_is_read_as_it_is_and_migrated_by_its_first_write(tmp_path):
    """issue 35 items 6 and 12: a store made before runs kept what their target printed and how often their
    process died (and before runs had keys) is read, and claimed by a `run` with nothing to run, without a byte
    changed; the first write adds the columns, losing nothing stored."""
    path, out = _toy_run(tmp_path)
    con = _db(out)
    for column in ("key", "died", "stdout", "stderr"):
        con.execute(f"ALTER TABLE runs DROP COLUMN {column}")
    con.commit()
    con.close()
    con = _db(out)
    old = [r[1] for r in con.execute("PRAGMA table_info(runs)")]
    con.close()
    assert "stdout" not in old and "key" not in old
    before, rows = (out / "runs.sqlite").read_bytes(), _old_columns(out, old)
    again = run_cli("run", path, "--quiet", "--format", "json")
    assert again.returncode == 0 and '"executed": 0' in again.stdout
    with store_module.Store(out, write=True) as s:
        assert len(s.frame()) == 13 and s.pending() == [] and s.note_death() is None
        assert {r["stdout"] for r in s.with_status(["ok"])} == {None}
    assert (out / "runs.sqlite").read_bytes() == before
    with store_module.Store(out) as s:
        s.record(1, {"status": "ok", "responses": {"out": 1.0}, "stdout": "said\n"})
    assert [r for r in _old_columns(out, old) if r[0] != 1] == [r for r in rows if r[0] != 1]
    assert _old_columns(out, ["run_id", "key", "died", "stdout", "stderr"])[:2] == [(1, None, 0, "said\n", None),
                                                                                   (2, None, 0, None, None)]


def test_the_committed_stores_open_and_stay_byte_for_byte_when_nothing_runs(tmp_path):
    """issue 35 items 6 and 12: every committed report's runs.sqlite (a copy) opens, reads and is claimed for
    writing without a byte changed, whatever columns this version added."""
    stores = sorted((Path(__file__).resolve().parents[1] / "reports").glob("*/runs.sqlite"))
    assert len(stores) >= 5
    for i, src in enumerate(stores):
        folder = tmp_path / str(i)
        folder.mkdir()
        shutil.copy(src, folder / "runs.sqlite")
        before = (folder / "runs.sqlite").read_bytes()
        for write in (False, True):
            with store_module.Store(folder, write=write) as s:
                assert len(s.frame(None)) > 0 and s.note_death() is None
                s.pending()
                s.with_status(["failed", "timeout"])
        assert (folder / "runs.sqlite").read_bytes() == before, src
        assert sorted(p.name for p in folder.iterdir()) == ["runs.sqlite"]


def test_responses_named_like_the_new_columns_are_not_shadowed(tmp_path):
    """issue 35 items 6 and 12: the store's died, stdout and stderr columns stay out of the run frame, so that a
    response of those names (a name the campaign file allows) is the target's value."""
    s = open_store(tmp_path)
    s.add_runs(_runs(1), ["x"])
    s.record(1, {"status": "ok", "responses": {"died": 3.0, "stdout": 1.5, "stderr": 2.5}, "stdout": "text"})
    df = s.frame()
    s.close()
    assert df.loc[0, ["died", "stdout", "stderr"]].tolist() == [3.0, 1.5, 2.5]


def test_a_death_is_a_typed_result_that_says_itself():
    """Issue 37: Store.note_death's finding is a frozen Death, whose summary is the warning line the runner prints."""
    import dataclasses

    from rsm_tune.store import Death
    first = Death(7, 1, False)
    assert dataclasses.is_dataclass(first) and first.to_dict() == {"run_id": 7, "died": 1, "failed": False,
                                                                    "fatal": ""}
    assert first.summary() == "run 7 killed the process last time (attempt 1 of 2): it runs again"
    assert Death(7, 2, True, "Fatal Python error: Segmentation fault").summary() == (
        "run 7 killed the process last time (Fatal Python error: Segmentation fault; attempt 2 of 2): recorded as "
        "failed (the process died running it)")


def _digest_by_hand(folder, kind=None):
    """The runs' digest as its docstring says: SHA-256 of each row's repr, one after another, in run id order."""
    import hashlib
    con = _db(folder)
    q = "SELECT run_id, kind, key, scenario, replicate, actual, status, error, responses FROM runs"
    rows = con.execute(q + (" WHERE kind = ?" if kind else "") + " ORDER BY run_id", (kind,) if kind else ())
    h = hashlib.sha256("".join(repr(r) for r in rows).encode())
    con.close()
    return h.hexdigest()[:16]


def test_the_digest_follows_every_change_of_the_store(tmp_path):
    s = open_store(tmp_path)
    s.add_runs(_runs(), ["x"])
    first = s.digest("design")
    assert first == _digest_by_hand(tmp_path, "design") == s.digest("design")  # asked twice: the same
    assert s.digest() == _digest_by_hand(tmp_path)
    s.record(2, {"status": "ok", "responses": {"out": 4.5}, "duration": 0.25, "started": 1.0, "finished": 1.25})
    assert s.digest("design") == _digest_by_hand(tmp_path, "design") != first  # a write through this store
    con = _db(tmp_path)
    con.execute("UPDATE runs SET responses = '{\"out\": 5.0}' WHERE run_id = 2")
    con.commit()
    con.close()
    assert s.digest("design") == _digest_by_hand(tmp_path, "design")  # and through another connection
    assert s.digest("reference") == _digest_by_hand(tmp_path, "reference")
    s.close()


def test_a_kept_frame_is_the_stores_until_it_changes(tmp_path):
    s = open_store(tmp_path)
    s.add_runs(_runs(), ["x"])
    first = s.frame()
    first.loc[0, "x"] = 99.0  # the caller's copy: the next reader sees the store's runs
    assert s.frame()["x"].tolist() == [0.5, 1.0, 1.5]
    s.record(2, {"status": "ok", "responses": {"out": 4.5}, "duration": 0.25, "started": 1.0, "finished": 1.25})
    assert s.frame()["out"].tolist()[1] == 4.5  # a write through this store
    con = _db(tmp_path)
    con.execute("UPDATE runs SET responses = '{\"out\": 5.0}' WHERE run_id = 2")
    con.commit()
    con.close()
    last = s.frame(keep=False)  # and one through another connection
    assert last["out"].tolist()[1] == 5.0
    last.loc[1, "out"] = -1.0  # kept by none: the store reads its runs again
    assert s.frame(keep=False)["out"].tolist()[1] == 5.0
    s.close()


def test_a_batch_counts_every_attempt_of_its_runs(tmp_path):
    s = open_store(tmp_path)
    s.add_runs(_runs(), ["x"])
    done = {"status": "ok", "responses": {"out": 4.5}, "started": 2.0, "finished": 3.0, "duration": 1.0,
            "worker": "h:1"}
    # run 1 started and finished; run 2 started twice (a retry) and finished; run 3 started and still running
    s.commit_batch([(1, 1.5, ""), (2, 1.5, ""), (2, 1.6, ""), (3, 1.7, "w")], [(1, done), (2, done)])
    con = _db(tmp_path)
    rows = con.execute("SELECT run_id, status, attempts, started, finished, worker, responses FROM runs "
                       "ORDER BY run_id").fetchall()
    con.close()
    assert rows == [(1, "ok", 1, 2.0, 3.0, "h:1", '{"out": 4.5}'), (2, "ok", 2, 2.0, 3.0, "h:1", '{"out": 4.5}'),
                    (3, "running", 1, 1.7, None, "w", None)]
    s.close()


def test_runs_not_one_of_which_succeeded_are_a_typed_failure():
    """Issue 37: every_run_failed gives an AllFailed (frozen), whose to_dict is the file's ``failed`` entry in
    its key order (``stage`` only when named), read back by from_dict; a set with one ok run is no failure."""
    import dataclasses
    import json

    import pandas as pd

    from rsm_tune.store import AllFailed, every_run_failed, failures
    runs = pd.DataFrame({"status": ["failed", "timeout", "failed"],
                         "error": [None, "TimeoutError: 5 s", "RuntimeError: no path"]})
    f = every_run_failed(runs, "held-out")
    assert isinstance(f, AllFailed) and dataclasses.is_dataclass(f)
    with pytest.raises(dataclasses.FrozenInstanceError):
        f.runs = 4
    text = "failed: 3 of 3 runs (held-out); the first error: TimeoutError: 5 s"
    assert json.dumps(f.to_dict()) == json.dumps({"runs": 3, "stage": "held-out", "error": "TimeoutError: 5 s",
                                                  "text": text})
    assert f.summary() == text and f["text"] == text  # read by key too, as the dict it was
    plain = every_run_failed(runs)
    assert list(plain.to_dict()) == ["runs", "error", "text"] and plain.stage is None
    assert AllFailed.from_dict(f.to_dict()) == f and failures({"a": f.to_dict()})["a"].runs == 3
    assert every_run_failed(pd.DataFrame({"status": ["failed", "ok"], "error": ["x", None]})) is None
    assert every_run_failed(runs.iloc[:0]) is None


def test_the_compiled_json_of_a_run_is_json_dumps():
    import json
    import math

    from rsm_tune.store.adding import _params_json, compiled_json
    flat, nested = compiled_json(check_circular=False), compiled_json(str)
    for value in ({"a": 0.1 + 0.2, "b": -1e-300, "c": "é\"", "d": math.nan}, {}, {"x": 3, "y": True, "z": None}):
        assert flat(value) == json.dumps(value) == nested(value)
    loop: list = [1]
    loop.append(loop)
    with pytest.raises(ValueError, match="Circular"):  # the params' encoder keeps the standard check
        nested({"p": loop})
    with pytest.raises(ValueError, match="Circular"):  # and so does a run's params, first written unchecked
        _params_json({"p": loop})
    assert _params_json({"a": 1.5, "l": [1, {"b": None}], "p": Path("/a")}) == json.dumps(
        {"a": 1.5, "l": [1, {"b": None}], "p": "/a"})
    assert nested({"p": Path("/a")}) == json.dumps({"p": "/a"})  # default=str


def test_one_kinds_digest_and_every_runs_made_together(tmp_path):
    s = open_store(tmp_path)
    s.add_runs(_runs(), ["x"])
    s.add_runs(_runs(5).iloc[3:], ["x"], kind="reference")  # runs 4 and 5, of another kind
    assert s.digest("design") == _digest_by_hand(tmp_path, "design") != _digest_by_hand(tmp_path)
    assert s.digest() == _digest_by_hand(tmp_path)  # the pass that made the design's made every run's
    assert s.digest("reference") == _digest_by_hand(tmp_path, "reference")
    assert s.digest("reference", ["", "other"]) == _digest_by_hand(tmp_path, "reference")  # on named scenarios
    assert s.digest("design", ["other"]) == hashlib.sha256(b"").hexdigest()[:16]  # no run on that scenario
    s.close()


def test_each_runs_settings_are_stored_as_its_own(tmp_path):
    s = open_store(tmp_path)
    runs = _runs(4)
    runs["x"] = [0.5, 0.5, -0.0, 0.0]  # replicates of a point, and a -0.0 of another point beside a 0.0
    runs["x_coded"] = [-0.0, -0.0, 0.0, -0.0]
    runs["std_order"] = [1, 1, 2, 3]
    s.add_runs(runs, ["x"])
    con = _db(tmp_path)
    stored = con.execute("SELECT actual, coded FROM runs ORDER BY run_id").fetchall()
    con.close()
    assert stored == [('{"x": 0.5}', '{"x": -0.0}')] * 2 + [('{"x": -0.0}', '{"x": 0.0}'),
                                                              ('{"x": 0.0}', '{"x": -0.0}')]
    s.close()
