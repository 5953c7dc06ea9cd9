"""Re-make every committed report with the current code and say what moved.

Usage: ``python tools/remake.py [--skip-tuners] [--check]``

Runs, in the order the reports depend on each other, the commands that made reports/ (stored runs are
reused, so no planner runs unless a campaign changed), then compares every file under reports/ with
the committed one (``git show HEAD:path``).  A manifest.json is compared with its steps' ``inputs``
and per-figure hashes blanked: those hold the code digest of the modules that shape the step
(rsm_tune/sources.py), which any change to the code moves, while the output files' own hashes stay
compared.  With ``--check`` it exits 1 when any other byte differs (a restructuring of the code must
leave every output the same); without it, it only lists what moved.

The tuner comparison's stores are not committed (reports/tuners/.gitignore): in a clone that lacks
them ``rsm-tune tuners`` re-runs its 10,044 runs (about 13 minutes on two cores); ``--skip-tuners``
leaves it out.
"""
from __future__ import annotations

import argparse
import json
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]

#: the commands that made reports/, in dependency order (apfa_sequential_2.yaml is what recentre wrote
#: from the steepest runs of apfa-sequential)
COMMANDS: tuple[tuple[str, ...], ...] = (
    ("run", "experiments/apfa_ccd.yaml"),
    ("run", "experiments/apfa_ccd_robust.yaml"),
    ("run", "experiments/apfa_sequential.yaml"),
    ("steepest", "reports/apfa-sequential", "--response", "path_length", "--goal", "min", "--step-size", "0.5",
     "--run"),
    ("run", "experiments/apfa_sequential_2.yaml"),
    ("run", "experiments/rrtstar_ccd.yaml"),
    ("run", "experiments/ompl_planner_choice.yaml"),
    ("run", "experiments/warehouse_ccd.yaml"),
    ("run", "experiments/apfa_ccd_features.yaml"),
    ("run", "experiments/warehouse_ccd_features.yaml"),
    ("compare", "experiments/compare.yaml"),
    ("compare", "experiments/compare_suite.yaml"),
    ("compare", "experiments/warehouse_compare.yaml"),
    ("compare", "experiments/warehouse_dynamic_compare.yaml"),
    ("run", "experiments/warehouse_dynamic.yaml"),
)
TUNERS = ("tuners", "experiments/tuners.yaml")


def _blank_hashes(data: dict) -> dict:
    """A manifest with each step's code-bearing hashes (``inputs``, per-figure) blanked."""
    for step in data.get("steps", {}).values():
        if isinstance(step, dict):
            if "inputs" in step:
                step["inputs"] = "*"
            if isinstance(step.get("figures"), dict):
                step["figures"] = {k: "*" for k in step["figures"]}
    return data


def _committed(path: Path) -> bytes | None:
    rel = path.relative_to(ROOT).as_posix()
    done = subprocess.run(["git", "-C", str(ROOT), "show", f"HEAD:{rel}"], capture_output=True)
    return done.stdout if done.returncode == 0 else None


def _same(path: Path, before: bytes) -> bool:
    now = path.read_bytes()
    if now == before:
        return True
    if path.name != "manifest.json":
        return False
    try:
        return _blank_hashes(json.loads(now)) == _blank_hashes(json.loads(before))
    except ValueError:
        return False


def moved_files() -> list[str]:
    """Files under reports/ that differ from HEAD (manifests' code-bearing hashes aside), new or gone."""
    listed = subprocess.run(["git", "-C", str(ROOT), "status", "--porcelain", "--untracked-files=all", "reports"],
                            capture_output=True, text=True, check=True).stdout.splitlines()
    moved = []
    for line in listed:
        rel = line[3:].strip().strip('"')
        path = ROOT / rel
        before = _committed(path)
        if before is None or not path.exists() or not _same(path, before):
            moved.append(f"{line[:2].strip() or 'M'} {rel}")
    return moved


def remake(skip_tuners: bool = False) -> None:
    """Run every command that made reports/, stopping at the first that fails."""
    commands = COMMANDS if skip_tuners else (*COMMANDS, TUNERS)
    for command in commands:
        print("== rsm-tune", " ".join(command), flush=True)
        subprocess.run(["rsm-tune", *command, "--quiet"], cwd=ROOT, check=True)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--skip-tuners", action="store_true", help="leave out the tuner comparison")
    parser.add_argument("--check", action="store_true", help="exit 1 when an output other than a code "
                        "digest differs from the committed one")
    parser.add_argument("--no-run", action="store_true", help="only compare (the reports were re-made already)")
    args = parser.parse_args(argv)
    if not args.no_run:
        remake(args.skip_tuners)
    moved = moved_files()
    for line in moved:
        print(line)
    print(f"{len(moved)} file(s) differ from HEAD beyond the manifests' code digests")
    return 1 if (moved and args.check) else 0


if __name__ == "__main__":
    sys.exit(main())
