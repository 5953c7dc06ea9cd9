"""The README's main job on a copy of the repository at another path: nothing runs, nothing changes,
and a re-tuned arm is the only one that runs again."""
import csv
import json
import shutil
import subprocess

import pytest
import yaml

from tests.conftest import EXPERIMENTS, ROOT, run_cli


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


def _yaml(name):
    return yaml.safe_load((EXPERIMENTS / name).read_text())


def _count(scenarios) -> int:
    """How many flights a scenarios entry names: a list, or {random: {count, seed}}."""
    return scenarios["random"]["count"] if isinstance(scenarios, dict) else len(scenarios)


def _campaign_runs(name) -> int:
    """The runs a campaign file stores, from its YAML: design x replicates x scenarios, then confirmation and
    validation runs."""
    spec = _yaml(name)
    design, k = spec["design"], len(spec["factors"])
    assert design["type"] == "ccd"  # 2^k corners, 2k axial points, the centre runs (a number or [factorial, axial])
    center = design["center"]
    n_design = 2 ** k + 2 * k + (sum(center) if isinstance(center, list) else center)
    from rsm_tune.factors import Factor
    from rsm_tune.makedesign import make_design
    assert len(make_design([Factor(f["name"], f["low"], f["high"]) for f in spec["factors"]], design)) == n_design
    scenarios = _count(spec.get("scenarios") or [{"name": ""}])
    confirmation = spec["confirm"]["runs"] * scenarios  # each confirmation replicate flies every scenario
    validation = spec["validation"]
    points = 2 + len(validation.get("baselines", {}))  # tuned, defaults and each baseline
    return n_design * spec.get("replicates", 1) * scenarios + confirmation + points * _count(validation["scenarios"])


def _arm_runs(name) -> int:
    """The runs of one arm of a comparison: scenarios x replicates."""
    spec = _yaml(name)
    return _count(spec["scenarios"]) * spec.get("replicates", 1)


def _comparison_runs(name) -> int:
    return len(_yaml(name)["arms"]) * _arm_runs(name)


@pytest.mark.figures  # the main job as a user runs it: its reports have their figures
def test_main_job_runs_nothing_and_changes_nothing(clone):
    before = _digests(clone / "reports")
    run = run_cli("run", "experiments/apfa_ccd.yaml", "--quiet", "--format", "json", cwd=clone)
    assert run.returncode == 0, run.stderr
    js = json.loads(run.stdout)
    assert js["executed"] == 0 and js["reused"] == _campaign_runs("apfa_ccd.yaml") and js["out"] == "reports/apfa-ccd"
    cmp = run_cli("compare", "experiments/compare.yaml", "--quiet", "--format", "json", cwd=clone)
    assert cmp.returncode == 0, cmp.stderr
    js = json.loads(cmp.stdout)
    assert js["executed"] == 0 and js["reused"] == _comparison_runs("compare.yaml")
    assert js["out"] == "reports/planners"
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
    arm = _arm_runs("compare.yaml")
    assert js["executed"] == arm and js["reused"] == _comparison_runs("compare.yaml") - arm
    new = {r["run_id"]: r for r in csv.DictReader(csv_path.open())}
    for rid, row in old.items():
        if row["arm"] != "APFA* tuned":
            assert new[rid] == row
        else:
            assert new[rid]["status"] == "superseded"
    assert sum(r["arm"] == "APFA* tuned" and r["status"] == "ok" for r in new.values()) == arm
