"""What an output folder holds and what each output was made from: ``DIR/manifest.json``.

Every command that writes outputs (``run``, ``compare``, ``optimize``,
``report``) works in named steps (``analysis``, ``optimum``, ``confirmation``,
``tuned``, ``report``, ...).  A step's *inputs* are a short hash of everything
its outputs depend on (the stored runs, the campaign or comparison spec, the
options, the files of earlier steps, the rsm-tune version).  The manifest keeps,
per step, that hash and the SHA-256 of each file the step wrote.  A step is *up
to date* when its inputs hash is the recorded one and each of its files is
still there with the recorded content; it is then skipped and its files stay
byte for byte as they are.  ``force`` recomputes every step; even then a file
is rewritten only when its new content differs (:func:`write_if_changed`).
"""
from __future__ import annotations

import hashlib
import json
from pathlib import Path

from . import __version__
from .errors import InputError
from .paths import digest
from .store import write_if_changed

MANIFEST = "manifest.json"


def file_sha(path: Path) -> str | None:
    """SHA-256 (hex, 16 digits) of a file's bytes, or None when it does not exist."""
    try:
        return hashlib.sha256(Path(path).read_bytes()).hexdigest()[:16]
    except (FileNotFoundError, IsADirectoryError, NotADirectoryError):
        return None


def inputs_hash(*parts) -> str:
    """The inputs hash of a step: its parts and the rsm-tune version."""
    return digest({"rsm_tune": __version__, "parts": list(parts)})


class Outputs:
    """The manifest of one output folder.

    Parameters
    ----------
    folder : Path
        The output folder.
    force : bool
        Treat every step as out of date.
    """

    def __init__(self, folder: Path, force: bool = False):
        self.folder = Path(folder)
        self.force = force
        self.path = self.folder / MANIFEST
        self.steps: dict = {}
        if self.path.exists():
            try:
                data = json.loads(self.path.read_text())
                self.steps = dict(data["steps"])
            except (ValueError, KeyError, TypeError, UnicodeDecodeError):
                raise InputError(f"{self.path}: damaged manifest (not the JSON rsm-tune writes); "
                                 "delete it to rebuild every output") from None

    def up_to_date(self, step: str, inputs: str) -> bool:
        """True when ``step`` was made from ``inputs`` and its files are as it wrote them."""
        entry = self.steps.get(step)
        if self.force or not entry or entry.get("inputs") != inputs:
            return False
        return all(file_sha(self.folder / name) == sha for name, sha in entry.get("files", {}).items())

    def write(self, step: str, inputs: str, files: dict, keep=()) -> list[str]:
        """Write a step's files (name relative to the folder -> text or bytes) and record them.

        Files that the step wrote last time and no longer writes (a figure of a term
        the reduced model dropped) are removed: they were rsm-tune's, and left in
        place they would show results that no longer hold (``keep`` names files
        to leave alone although not written this time).  Returns the names of the
        files whose content changed.
        """
        self.remove_stale(step, [*files, *keep])
        changed = []
        for name, content in files.items():
            path = self.folder / name
            path.parent.mkdir(parents=True, exist_ok=True)
            if write_if_changed(path, content):
                changed.append(name)
        self.record(step, inputs, list(files))
        return changed

    def remove_stale(self, step: str, names) -> list[str]:
        """Remove the files this step recorded last time that are not among ``names``; returns them."""
        stale = [n for n in self.files(step) if n not in set(names)]
        for n in stale:
            try:
                (self.folder / n).unlink()
            except FileNotFoundError:
                pass
        return stale

    def record(self, step: str, inputs: str, names: list[str]) -> None:
        """Record files that a step wrote itself (e.g. through a figures hook)."""
        self.steps[step] = {"inputs": inputs, "files": {n: file_sha(self.folder / n) for n in sorted(names)}}
        self.save()

    def files(self, step: str) -> list[str]:
        return list(self.steps.get(step, {}).get("files", {}))

    def save(self) -> None:
        data = {"rsm_tune": __version__, "steps": dict(sorted(self.steps.items()))}
        write_if_changed(self.path, json.dumps(data, indent=1, sort_keys=True) + "\n")


def read_json(path: Path):
    """An output's JSON; a damaged file is an InputError that says how to rebuild it (the file is kept)."""
    try:
        return json.loads(Path(path).read_text())
    except (ValueError, UnicodeDecodeError):
        raise InputError(f"{path}: damaged (not the JSON rsm-tune writes); run `rsm-tune run` on its campaign, "
                         "or delete the file, to rebuild it") from None


def json_text(data) -> str:
    """The JSON text of an output file (indented, finite floats)."""
    return json.dumps(data, indent=1, default=float) + "\n"
