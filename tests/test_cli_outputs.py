"""Outputs rewritten only when their inputs change, `--force`, and the JSON of `run` and `compare`."""
import json

from tests.campaign_helpers import toy_campaign
from tests.conftest import assert_input_error, run_cli


def _state(folder):
    return {p.relative_to(folder).as_posix(): (p.read_bytes(), p.stat().st_mtime_ns)
            for p in sorted(folder.rglob("*")) if p.is_file() and p.name != ".lock"}


def test_a_complete_campaign_is_up_to_date_and_untouched(tmp_path):
    path = toy_campaign(tmp_path, confirm={"runs": 2})
    first = run_cli("run", path, "--quiet", "--format", "json")
    assert first.returncode == 0, first.stderr
    js = json.loads(first.stdout)
    assert js["executed"] == 13 + 2 and js["reused"] == 0 and js["out"].endswith("out")
    out = tmp_path / "out"
    before = _state(out)
    again = run_cli("run", path, "--quiet")
    assert again.returncode == 0, again.stderr
    assert "0 run(s) executed now, 15 reused" in again.stdout
    for name in ("analysis.json", "optimum.json", "confirmation.json", "tuned.yaml", "report.html, report.md"):
        assert f"{name}: up to date" in again.stdout, (name, again.stdout)
    assert _state(out) == before  # byte for byte, and not even touched
    for cmd in (("report", out), ("optimize", out)):
        proc = run_cli(*cmd)
        assert proc.returncode == 0 and "up to date" in proc.stdout, proc.stdout
    assert _state(out) == before
    forced = run_cli("report", out, "--force")
    assert forced.returncode == 0 and "written" in forced.stdout
    assert {k: v[0] for k, v in _state(out).items()} == {k: v[0] for k, v in before.items()}


def test_changed_goals_rewrite_the_optimum_and_what_follows(tmp_path):
    path = toy_campaign(tmp_path)
    assert run_cli("run", path, "--quiet").returncode == 0
    out = tmp_path / "out"
    old = (out / "optimum.json").read_text()
    proc = run_cli("optimize", out, "--goal", "out=min")
    assert proc.returncode == 0 and "optimum.json: written" in proc.stdout, proc.stdout
    assert json.loads((out / "optimum.json").read_text())["goals"]["out"]["goal"] == "minimize"
    assert (out / "optimum.json").read_text() != old
    report = run_cli("report", out)
    assert report.returncode == 0 and "written" in report.stdout  # its optimum changed
    rerun = run_cli("run", path, "--quiet")  # back to the campaign's own goals
    assert "optimum.json: written" in rerun.stdout and "report.html, report.md: written" in rerun.stdout
    assert (out / "optimum.json").read_text() == old


def test_an_output_folder_never_overwrites_the_campaign_or_foreign_files(tmp_path):
    path = toy_campaign(tmp_path, "campaign.yaml", output=".")
    text = path.read_text()
    assert_input_error(run_cli("run", path, "--quiet"), "campaign.yaml", "output")
    assert path.read_text() == text
    other = tmp_path / "mine"
    other.mkdir()
    (other / "notes.txt").write_text("mine\n")
    assert_input_error(run_cli("run", toy_campaign(tmp_path, output="mine"), "--quiet"), "notes.txt")
    assert sorted(p.name for p in other.iterdir()) == ["notes.txt"]


def test_non_positive_counts_exit_2_and_change_nothing(tmp_path):
    path = toy_campaign(tmp_path, confirm={"runs": 2})
    assert run_cli("run", path, "--quiet").returncode == 0
    out = tmp_path / "out"
    before = {p.name: p.read_bytes() for p in out.iterdir() if p.is_file() and p.name != ".lock"}
    for args, needle in ((("confirm", out, "--runs", "-3"), "--runs"), (("confirm", out, "--runs", "0"), "--runs"),
                         (("confirm", out, "--workers", "0"), "--workers"),
                         (("optimize", out, "--starts", "-5"), "--starts"),
                         (("run", path, "--workers", "-1"), "--workers")):
        assert_input_error(run_cli(*args), needle)
    assert {p.name: p.read_bytes() for p in out.iterdir() if p.is_file() and p.name != ".lock"} == before
