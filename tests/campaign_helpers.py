"""Helpers to write toy campaigns into a temporary folder."""
import shutil
from pathlib import Path

import yaml

HERE = Path(__file__).resolve().parent


def toy_campaign(folder: Path, name="toy.yaml", **over) -> Path:
    """Write a 2-factor CCD campaign on tests/toy_targets.py (copied beside it)."""
    shutil.copy(HERE / "toy_targets.py", folder / "toy_targets.py")
    spec = {
        "name": "toy",
        "target": "toy_targets:quad",
        "factors": [{"name": "x", "low": -1, "high": 1}, {"name": "y", "low": -1, "high": 1}],
        "design": {"type": "ccd", "alpha": "rotatable", "center": 5, "randomize": True, "seed": 7},
        "responses": [{"name": "out", "goal": "maximize"}],
        "executor": {"kind": "serial"},
        "output": "out",
    }
    spec.update(over)
    path = folder / name
    path.write_text(yaml.safe_dump(spec, sort_keys=False))
    return path
