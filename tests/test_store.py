import csv

import pandas as pd
import pytest

from rsm_tune.errors import InputError
from rsm_tune.store import csv_columns, fresh, open_store, write_csv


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
    assert not [p for p in tmp_path.iterdir() if p.name.startswith("old-")]
    live.close()


def test_a_damaged_store_is_an_input_error_and_kept(tmp_path):
    (tmp_path / "runs.sqlite").write_bytes(b"not a database at all" * 100)
    before = (tmp_path / "runs.sqlite").read_bytes()
    with pytest.raises(InputError, match="damaged run store"):
        open_store(tmp_path)
    assert (tmp_path / "runs.sqlite").read_bytes() == before
