"""Path values: resolution, relative storage and content fingerprints independent of the checkout's place."""
import shutil

from rsm_tune.paths import digest, fingerprint, relative, resolve_paths


def test_fingerprint_is_content_not_place(tmp_path):
    a, b = tmp_path / "one", tmp_path / "two with space"
    for d in (a, b):
        d.mkdir()
        (d / "shop.yaml").write_text("x: 1\n")
    fa = fingerprint(resolve_paths({"workshop": "shop.yaml", "n": 3}, a), a)
    fb = fingerprint(resolve_paths({"workshop": "shop.yaml", "n": 3}, b), b)
    assert fa == fb and fa["n"] == 3
    import hashlib
    assert fa["workshop"] == "sha256:" + hashlib.sha256(b"x: 1\n").hexdigest()
    (b / "shop.yaml").write_text("x: 2\n")
    assert fingerprint(resolve_paths({"workshop": "shop.yaml"}, b), b) != fa


def test_relative_and_folders(tmp_path):
    (tmp_path / "data").mkdir()
    resolved = resolve_paths({"data_dir": "data", "out_file": "new.txt", "name": "x"}, tmp_path)
    assert resolved["data_dir"] == str((tmp_path / "data").resolve())
    assert relative(resolved, tmp_path) == {"data_dir": "data", "out_file": "new.txt", "name": "x"}
    moved = tmp_path / "moved"
    shutil.copytree(tmp_path / "data", moved / "data")
    assert fingerprint(resolved, tmp_path)["data_dir"] == "dir:data"
    assert fingerprint(resolve_paths({"data_dir": "data"}, moved), moved)["data_dir"] == "dir:data"


def test_digest_is_order_independent():
    assert digest({"a": 1, "b": [1, 2]}) == digest({"b": [1, 2], "a": 1})
    assert digest({"a": 1}) != digest({"a": 2}) and len(digest({})) == 16
