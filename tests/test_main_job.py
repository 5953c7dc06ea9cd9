"""The README's main job on a copy of the repository at another path: nothing runs, nothing changes,
and a re-tuned arm is the only one that runs again."""
import csv
import json
import shutil
import subprocess

import pytest
import yaml

from tests.conftest import ROOT, run_cli


@pytest.fixture(scope="module")
def clone(tmp_path_factory):
    """The tracked files of this checkout, copied into a folder whose path holds a space."""
    dest = tmp_path_factory.mktemp("main job") / "a clone"
    files = subprocess.run(["git", "ls-files", "-z", "--cached", "--others", "--exclude-standard"], cwd=ROOT,
                           capture_output=True, check=True).stdout
    names = [n for n in files.decode().split("\0") if n]
    if not names:
        pytest.skip("not a git checkout")
    for name in names:
        if (ROOT / name).is_file():
            (dest / name).parent.mkdir(parents=True, exist_ok=True)
            shutil.copy2(ROOT / name, dest / name)
    return dest


def _digests(folder):
    import hashlib
    return {p.relative_to(folder).as_posix(): hashlib.sha256(p.read_bytes()).hexdigest()
            for p in sorted(folder.rglob("*")) if p.is_file() and p.name != ".lock"}


def test_main_job_runs_nothing_and_changes_nothing(clone):
    before = _digests(clone / "reports")
    run = run_cli("run", "experiments/apfa_ccd.yaml", "--quiet", "--format", "json", cwd=clone)
    assert run.returncode == 0, run.stderr
    js = json.loads(run.stdout)
    assert js["executed"] == 0 and js["reused"] == 115 and js["out"] == "reports/apfa-ccd"
    cmp = run_cli("compare", "experiments/compare.yaml", "--quiet", "--format", "json", cwd=clone)
    assert cmp.returncode == 0, cmp.stderr
    js = json.loads(cmp.stdout)
    assert js["executed"] == 0 and js["reused"] == 50 and js["out"] == "reports/planners"
    assert _digests(clone / "reports") == before


def test_a_retuned_arm_alone_runs_again(clone):
    tuned = clone / "reports" / "apfa-ccd" / "tuned.yaml"
    data = yaml.safe_load(tuned.read_text())
    data["params"]["k_att"] += 1
    tuned.write_text(yaml.safe_dump(data, sort_keys=False))
    csv_path = clone / "reports" / "planners" / "runs.csv"
    old = {r["run_id"]: r for r in csv.DictReader(csv_path.open())}
    cmp = run_cli("compare", "experiments/compare.yaml", "--quiet", "--format", "json", cwd=clone)
    assert cmp.returncode == 0, cmp.stderr
    js = json.loads(cmp.stdout)
    assert js["executed"] == 10 and js["reused"] == 40
    new = {r["run_id"]: r for r in csv.DictReader(csv_path.open())}
    for rid, row in old.items():
        if row["arm"] != "APFA* tuned":
            assert new[rid] == row
        else:
            assert new[rid]["status"] == "superseded"
    assert sum(r["arm"] == "APFA* tuned" and r["status"] == "ok" for r in new.values()) == 10
