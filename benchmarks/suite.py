"""The test suite's wall time: the README's test command, timed, with its 15 slowest tests.

Runs ``python -m pytest -q --durations=15`` (the README's ``python -m pytest -q`` with pytest's own
timing of the slowest tests; ``-n auto`` comes from pyproject.toml) in this checkout and prints the
wall time, the machine (cores, Python) and the summary line.  The target is 4 minutes on an idle
2-core machine.  Run: ``python benchmarks/suite.py`` (extra arguments go to pytest).
"""
from __future__ import annotations

import os
import platform
import re
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
TARGET_S = 240.0


def main(argv: list[str]) -> int:
    cmd = [sys.executable, "-m", "pytest", "-q", "--durations=15", "-p", "no:cacheprovider", *argv]
    t = time.perf_counter()
    proc = subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True)
    wall = time.perf_counter() - t
    lines = proc.stdout.splitlines()
    start = next((i for i, line in enumerate(lines) if "slowest 15 durations" in line), None)
    slowest = [line for line in lines[start + 1:] if re.match(r"^\s*[\d.]+s ", line)] if start is not None else []
    summary = next((line for line in reversed(lines) if re.search(r"\b(passed|failed|error)", line)), "")
    print(f"machine: {os.cpu_count()} cores, Python {platform.python_version()}, {platform.machine()}")
    print(f"command: python -m pytest -q  ({' '.join(cmd[3:])})")
    print(f"wall time: {wall:.1f} s  [{'PASS' if wall <= TARGET_S and proc.returncode == 0 else 'FAIL'} "
          f"<= {TARGET_S:.0f} s]")
    print(f"summary: {summary.strip('= ')}")
    print("15 slowest:")
    for line in slowest[:15]:
        print(f"  {line.strip()}")
    if proc.returncode != 0:
        sys.stderr.write(proc.stdout[-4000:] + proc.stderr[-2000:])
    return 0 if proc.returncode == 0 and wall <= TARGET_S else 1


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
