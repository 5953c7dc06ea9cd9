"""The output manifest: steps up to date, forced, and files written only when they change."""
import json

from rsm_tune.outputs import Outputs, file_sha
from rsm_tune.store import write_if_changed


def test_up_to_date_until_inputs_or_files_change(tmp_path):
    o = Outputs(tmp_path)
    assert not o.up_to_date("a", "h1")
    assert o.write("a", "h1", {"a.json": "{}\n", "fig/x.png": b"\x89PNG"}) == ["a.json", "fig/x.png"]
    again = Outputs(tmp_path)
    assert again.up_to_date("a", "h1") and not again.up_to_date("a", "h2")
    assert not Outputs(tmp_path, force=True).up_to_date("a", "h1")
    before = (tmp_path / "a.json").stat().st_mtime_ns
    assert again.write("a", "h1", {"a.json": "{}\n", "fig/x.png": b"\x89PNG"}) == []  # same content: not rewritten
    assert (tmp_path / "a.json").stat().st_mtime_ns == before
    (tmp_path / "fig" / "x.png").write_bytes(b"edited")
    assert not Outputs(tmp_path).up_to_date("a", "h1")
    (tmp_path / "fig" / "x.png").unlink()
    assert not Outputs(tmp_path).up_to_date("a", "h1")
    manifest = json.loads((tmp_path / "manifest.json").read_text())
    import hashlib
    assert manifest["steps"]["a"]["files"]["a.json"] == hashlib.sha256(b"{}\n").hexdigest()[:16]


def test_write_if_changed(tmp_path):
    p = tmp_path / "f.txt"
    assert write_if_changed(p, "one") and not write_if_changed(p, "one") and write_if_changed(p, b"two")
    assert p.read_bytes() == b"two" and file_sha(tmp_path / "none") is None
    assert [x.name for x in tmp_path.iterdir()] == ["f.txt"]  # no temporary file left


def test_files_a_step_no_longer_writes_are_removed_and_only_those(tmp_path):
    o = Outputs(tmp_path)
    o.write("report", "h1", {"report.md": "a\n", "figures/x_surface_a_b.png": b"1"})
    (tmp_path / "figures" / "mine.png").write_bytes(b"the user's")
    o.write("report", "h2", {"report.md": "b\n", "figures/x_surface_a_c.png": b"2"})
    assert sorted(p.name for p in (tmp_path / "figures").iterdir()) == ["mine.png", "x_surface_a_c.png"]
    assert Outputs(tmp_path).up_to_date("report", "h2")


def test_the_console_line_names_the_fit_summary_suggestion_where_it_is_not_the_model():
    from rsm_tune.stepcontext import _fit_line
    fit = {"r2": 0.9, "adj_r2": 0.85, "pred_r2": 0.8}
    summary = [{"model": m, "suggested": m == "2fi"} for m in ("linear", "2fi", "quadratic", "cubic")]
    line = _fit_line({"responses": {"a": {"model": "quadratic", "fit": fit, "fit_summary": summary,
                                          "verdict": {"trust": "use"}},
                                    "b": {"model": "2fi", "fit": fit, "fit_summary": summary},
                                    "c": {"model": "quadratic", "fit": fit}}})
    assert line == ("a: R2 0.9000, adj R2 0.8500, pred R2 0.8000 (use; the fit summary suggests 2fi); "
                    "b: R2 0.9000, adj R2 0.8500, pred R2 0.8000; c: R2 0.9000, adj R2 0.8500, pred R2 0.8000")


def test_figure_hashes_are_recorded_beside_the_files_and_an_old_manifest_has_none(tmp_path):
    """issue 39 item 1: a step's figures' inputs hashes are kept in the manifest beside its files, for the
    figures whose files are as written; a manifest without them (rsm-tune 0.4's) still reads, with none."""
    o = Outputs(tmp_path)
    files = {"report.md": "r\n", "figures/a.png": b"\x89PNG a", "figures/b.png": b"\x89PNG b"}
    o.write("report", "h1", files, figures={"figures/b.png": "hb", "figures/a.png": "ha"})
    entry = json.loads((tmp_path / "manifest.json").read_text())["steps"]["report"]
    assert entry["figures"] == {"figures/a.png": "ha", "figures/b.png": "hb"}
    assert set(entry["files"]) == set(files) and entry["inputs"] == "h1"  # the shape older code reads
    again = Outputs(tmp_path, force=True)  # force: the step says whether it redraws
    assert again.figure_hashes("report") == {"figures/a.png": "ha", "figures/b.png": "hb"}
    (tmp_path / "figures" / "a.png").write_bytes(b"edited")
    assert Outputs(tmp_path).figure_hashes("report") == {"figures/b.png": "hb"}
    (tmp_path / "figures" / "b.png").unlink()
    assert Outputs(tmp_path).figure_hashes("report") == {}
    old = json.loads((tmp_path / "manifest.json").read_text())
    del old["steps"]["report"]["figures"]
    (tmp_path / "manifest.json").write_text(json.dumps(old))
    o = Outputs(tmp_path)
    assert o.figure_hashes("report") == {} and o.files("report") == sorted(files)
    old["steps"]["report"]["figures"] = ["not", "a", "mapping"]
    (tmp_path / "manifest.json").write_text(json.dumps(old))
    assert Outputs(tmp_path).figure_hashes("report") == {}  # damaged hashes: every figure is drawn again
    o.write("report", "h2", {"report.md": "r\n"})  # written without figures: none recorded
    assert "figures" not in json.loads((tmp_path / "manifest.json").read_text())["steps"]["report"]
