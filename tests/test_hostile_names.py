"""Hostile names, manifests and outputs read back (issue 23)."""
import json
from pathlib import Path

import pytest
import yaml

from rsm_tune.paths import file_stem, inside
from tests.conftest import assert_input_error, run_cli

# -- issue 23, items 1 to 3: nothing a name, a manifest or a description holds escapes the output folder

#: names that try to leave the folder, make subfolders or carry live Markdown (':' is refused in names)
_HOSTILE = ["yield/../../../../ESCAPED-a", "x/1", "../ESCAPED-b", "/tmp/ESCAPED-abs-c", "a\\..\\ESCAPED-d",
            "![img](www.evil.example/x.png)", "[x](evil.html)", "<img src=x onerror=alert(1)>", "`tick`", ".."]
_TARGET = '''
import math
NAMES = {names!r}

def hostile(p):
    a, b = p[NAMES[0]], p[NAMES[1]]
    y = 10 - (a - 0.3) ** 2 - 2 * (b + 0.2) ** 2 + 0.5 * a * b + 0.01 * math.sin(7 * a + 3 * b)
    return {{NAMES[2]: y, NAMES[3]: 1 + a + 0.5 * b + 0.01 * math.cos(5 * a * b)}}

def arms(p):
    return {{NAMES[2]: p["level"] + p.get("offset", 0.0), NAMES[3]: 2.0 * p["level"]}}
'''


def _outside_files(root: Path, *folders: Path) -> list[Path]:
    """Files under ``root`` whose path mentions ESCAPED and that lie in none of ``folders``."""
    return [p for p in root.rglob("*") if "ESCAPED" in str(p) and not any(f in p.parents for f in folders)]


def _live_markdown(md: str, out: Path) -> list[str]:
    """Links, and images other than the report's own figures, in ``md`` as GitHub-flavoured Markdown renders it."""
    from markdown_it import MarkdownIt

    live = []
    for tok in MarkdownIt("gfm-like").parse(md):
        for t in [tok, *(tok.children or [])]:
            if t.type == "link_open" or t.type == "html_inline" or t.type == "html_block":
                live.append(f"{t.type}: {t.attrs or t.content}")
            if t.type == "image":
                src = t.attrs.get("src", "")
                if not (src.startswith("figures/") and (out / src).is_file() and inside(out, src)):
                    live.append(f"image: {src}")
    return live


@pytest.mark.figures  # figure file names made from hostile names
def test_hostile_names_stay_inside_the_folder_and_inert(tmp_path):
    """Issue 23 items 1 and 3: hostile factor, response, arm, scenario and metric names, and a description and a
    claim's source with live Markdown, through run (figures, report) and compare: no file outside the output
    folders, no subfolder made by a name, no live link or foreign image in report.md."""
    work = tmp_path / "deep" / "er" / "work"
    work.mkdir(parents=True)
    f1, f2, r1, r2 = _HOSTILE[0], _HOSTILE[1], _HOSTILE[2], _HOSTILE[3]
    (work / "hostile_targets.py").write_text(_TARGET.format(names=[f1, f2, r1, r2]))
    link = "![pwn](http://evil.example/p.png) [click](javascript:alert(1)) <script>x</script> www.evil.example"
    spec = {"name": "hostile", "target": "hostile_targets:hostile", "description": link,
            "factors": [{"name": f1, "low": -1, "high": 1}, {"name": f2, "low": -1, "high": 1}],
            "design": {"type": "ccd", "alpha": "face", "center": 3, "seed": 1},
            "responses": [{"name": r1, "goal": "maximize", "units": "[u](javascript:x)"},
                          {"name": r2, "goal": "minimize"}],
            "claims": [{"response": r1, "factor": f1, "from": -1, "to": 1, "change_pct": 5, "source": link}],
            "confirm": {"runs": 1}, "output": "out"}
    (work / "c.yaml").write_text(yaml.safe_dump(spec, sort_keys=False))
    done = run_cli("run", work / "c.yaml", "--quiet")
    assert done.returncode == 0, done.stderr
    study = {"name": "hostile-compare", "target": "hostile_targets:arms",
             "arms": [{"name": _HOSTILE[4], "level": 1.0}, {"name": _HOSTILE[5], "level": 2.0},
                      {"name": _HOSTILE[6], "level": 3.0}, {"name": _HOSTILE[9], "level": 2.5}],
             "scenarios": [{"name": _HOSTILE[7]}, {"name": _HOSTILE[8], "offset": 1.0}],
             "replicates": 2, "metrics": [r1, r2], "output": "cmp"}
    (work / "s.yaml").write_text(yaml.safe_dump(study, sort_keys=False))
    done = run_cli("compare", work / "s.yaml", "--quiet")
    assert done.returncode == 0, done.stderr
    out, cmp = work / "out", work / "cmp"
    assert not Path("/tmp/ESCAPED-abs-c").exists()
    assert _outside_files(tmp_path.parent, out, cmp) == []
    made = {p.relative_to(work).parts[0] for p in work.rglob("*")} - {"__pycache__"}
    assert made == {"hostile_targets.py", "c.yaml", "s.yaml", "out", "cmp"}
    assert {p.name for p in out.iterdir() if p.is_dir()} == {"figures"}
    assert not [p for p in (out / "figures").iterdir() if p.is_dir()]  # `x/1` made no subfolder
    figures = sorted(p.name for p in (out / "figures").iterdir())
    assert len(figures) > 10 and all(".." not in name for name in figures)
    for folder in (out, cmp):
        md = (folder / "report.md").read_text()
        assert _live_markdown(md, folder) == [], folder
        assert "evil" in md  # the text is there, inert


def test_figure_names_from_different_names_never_collide():
    """Issue 23 item 1: the sanitiser keeps clean names as they are and tells changed names apart."""
    assert file_stem("path_length") == "path_length" and file_stem("k-rep") == "k-rep"
    a, b = file_stem("a/b"), file_stem("a_b")
    assert a != b and b == "a_b" and a.startswith("a_b-") and len(a) == len("a_b-") + 6
    for name in _HOSTILE:
        stem = file_stem(name)
        assert "/" not in stem and "\\" not in stem and not stem.startswith(".") and stem.isascii()


@pytest.mark.parametrize("entry", ["../VICTIM.txt", "ABSOLUTE", "figures/../../VICTIM.txt", "link/VICTIM.txt"])
def test_a_manifest_naming_files_outside_the_folder_deletes_nothing(toy_run, tmp_path, entry):
    """Issue 23 item 2: a manifest entry that is absolute or resolves outside the folder (after symlinks) is a
    damaged manifest: exit 2, nothing deleted, nothing rewritten."""
    path, out = toy_run
    victim = tmp_path / "VICTIM.txt"
    victim.write_text("keep me")
    (out / "link").symlink_to(tmp_path, target_is_directory=True)
    name = str(victim) if entry == "ABSOLUTE" else entry
    manifest = json.loads((out / "manifest.json").read_text())
    manifest["steps"]["report"]["files"][name] = "0" * 16
    (out / "manifest.json").write_text(json.dumps(manifest))
    def files():  # SQLite's -wal and -shm come and go with a connection
        return {p: p.read_bytes() for p in out.rglob("*") if p.is_file() and not p.name.endswith(("-wal", "-shm"))}

    before = files()
    for argv in (["report", out, "--force"], ["run", path, "--quiet", "--force"]):
        assert_input_error(run_cli(*argv), "manifest.json", "damaged manifest", "not inside the folder")
        assert victim.read_text() == "keep me"
        assert files() == before


@pytest.mark.parametrize("steps", [[1, 2], {"report": 5}, {"report": {"files": {}}},
                                   {"report": {"inputs": "x", "files": {"a": 5}}}])
def test_a_manifest_of_the_wrong_shape_is_damaged(toy_run, steps):
    """Issue 23 item 16 (manifest.json): JSON of the wrong shape is a damaged manifest, not a traceback."""
    path, out = toy_run
    (out / "manifest.json").write_text(json.dumps({"rsm_tune": "0", "steps": steps}))
    assert_input_error(run_cli("report", out), "manifest.json", "damaged manifest")


@pytest.mark.parametrize("name, text, argv", [
    ("analysis.json", "[1, 2]", ["report"]),
    ("analysis.json", '{"responses": 5}', ["report"]),
    ("optimum.json", '{"solutions": []}', ["confirm"]),
    ("optimum.json", '{"goals": {}, "solutions": []}', ["predict", "--at", "x=0", "--at", "y=0"]),
    ("optimum.json", '{"goals": {"out": 1}, "solutions": [{"rank": 1}]}', ["confirm"]),
    ("confirmation.json", '{"point": {}, "runs": true, "responses": {}}', ["report"]),
])
def test_outputs_read_back_in_the_wrong_shape_are_damaged(toy_run, name, text, argv):
    """Issue 23 item 16: analysis.json, optimum.json or confirmation.json that parse but have the wrong shape are
    "damaged FILE", exit 2, the file kept as it is (not KeyError or AttributeError tracebacks)."""
    _, out = toy_run
    (out / name).write_text(text)
    assert_input_error(run_cli(argv[0], out, *argv[1:]), name, "damaged")
    assert (out / name).read_text() == text
