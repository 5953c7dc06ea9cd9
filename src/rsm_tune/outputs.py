"""What an output folder holds and what each output was made from: ``DIR/manifest.json``.

This module owns output folders: which files in them are rsm-tune's
(:data:`OWN_FILES`, :func:`check_output_folder`), how outputs are written
(:func:`json_text`, :func:`read_json`, :class:`Outputs`) and how paths and
warnings are shown to people (:func:`shown_path`, :func:`timing_warning`).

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
The steps themselves and the one loop that runs them are :mod:`rsm_tune.pipeline`'s.
"""
from __future__ import annotations

import hashlib
import json
import os
import sys
from dataclasses import dataclass, field
from pathlib import Path

from . import __version__
from .errors import InputError
from .jsontext import json_text  # noqa: F401 - the steps write their files' JSON from here
from .paths import digest, inside, shown_path  # noqa: F401 - shown_path: imported from here
from .sources import step_code
from .store import OWN_FILES, write_if_changed  # noqa: F401 - OWN_FILES: here since 0.3

MANIFEST = "manifest.json"



def file_sha(path: Path) -> str | None:
    """SHA-256 (hex, 16 digits) of a file's bytes, or None when it does not exist."""
    try:
        return hashlib.sha256(Path(path).read_bytes()).hexdigest()[:16]
    except (FileNotFoundError, IsADirectoryError, NotADirectoryError):
        return None


#: the environment variable that turns a report's figures off (``off``), for tests and quick looks
FIGURES_VARIABLE = "RSM_TUNE_FIGURES"


def figures_wanted() -> bool:
    """Whether reports draw their figures: yes unless ``RSM_TUNE_FIGURES=off``.

    A report made without figures says so in its inputs hash, so that the next command with figures on
    redraws it rather than calling it up to date.
    """
    value = os.environ.get(FIGURES_VARIABLE, "on").strip().lower()
    if value not in ("on", "off"):
        raise InputError(f"{FIGURES_VARIABLE}={value!r}: expected on or off")
    return value == "on"


def inputs_hash(kind: str, *parts) -> str:
    """The inputs hash of a step: its kind, its parts, the rsm-tune version and the code that shapes it.

    ``kind`` names the output (``analysis``, ``report``, ``comparison report``, ...; see
    :data:`rsm_tune.sources.SHAPED_BY`): the source of the modules and templates that make it enters
    the hash, so that changed code makes exactly the outputs it shapes out of date.
    """
    return digest({"rsm_tune": __version__, "code": step_code(kind), "parts": [kind, *parts]})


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
            except (ValueError, KeyError, TypeError, UnicodeDecodeError, RecursionError):
                raise InputError(f"{self.path}: damaged manifest (not the JSON rsm-tune writes); "
                                 "delete it to rebuild every output") from None
            self._check_steps()

    def _check_steps(self) -> None:
        """Every step ``{"inputs": str, "files": {name: sha or null}}``, every name inside the folder.

        A manifest names the files that a later command may delete as stale: an absolute name or
        one that leads out of the folder (``../x``, a symlink) is damage, and nothing is deleted.
        """
        for step, entry in self.steps.items():
            ok = (isinstance(entry, dict) and isinstance(entry.get("inputs"), str)
                  and isinstance(entry.get("files", {}), dict)
                  and all(isinstance(v, (str, type(None))) for v in entry.get("files", {}).values()))
            if not ok:
                raise InputError(f"{self.path}: damaged manifest (step '{step}' is not the JSON rsm-tune writes); "
                                 "delete it to rebuild every output")
            bad = next((n for n in entry.get("files", {}) if not inside(self.folder, n)), None)
            if bad is not None:
                raise InputError(f"{self.path}: damaged manifest (step '{step}' lists {bad!r}, which is not "
                                 "inside the folder); nothing was deleted; delete the manifest to rebuild every output")

    def up_to_date(self, step: str, inputs: str) -> bool:
        """True when ``step`` was made from ``inputs`` and its files are as it wrote them."""
        entry = self.steps.get(step)
        if self.force or not entry or entry.get("inputs") != inputs:
            return False
        return all(file_sha(self.folder / name) == sha for name, sha in entry.get("files", {}).items())

    def write(self, step: str, inputs: str, files: dict, keep=(), figures: dict | None = None) -> list[str]:
        """Write a step's files (name relative to the folder -> text or bytes) and record them.

        Files that the step wrote last time and no longer writes (a figure of a term
        the reduced model dropped) are removed: they were rsm-tune's, and left in
        place they would show results that no longer hold (``keep`` names files
        to leave alone although not written this time).  ``figures`` (a report's figure
        name -> the inputs hash it was drawn from) is recorded with them
        (:meth:`figure_hashes`).  Returns the names of the files whose content changed.
        """
        outside = next((n for n in files if not inside(self.folder, n)), None)
        if outside is not None:  # names come from the code and file_stem; this is the last line of defence
            raise ValueError(f"output {outside!r} would be written outside {self.folder}")
        self.remove_stale(step, [*files, *keep])
        changed = []
        for name, content in files.items():
            path = self.folder / name
            path.parent.mkdir(parents=True, exist_ok=True)
            if write_if_changed(path, content):
                changed.append(name)
        self.record(step, inputs, list(files), figures)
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

    def record(self, step: str, inputs: str, names: list[str], figures: dict | None = None) -> None:
        """Record files that a step wrote itself (e.g. through a figures hook), and its figures' inputs hashes."""
        self.steps[step] = {"inputs": inputs, "files": {n: file_sha(self.folder / n) for n in sorted(names)}}
        if figures:
            self.steps[step]["figures"] = dict(sorted(figures.items()))
        self.save()

    def figure_hashes(self, step: str) -> dict[str, str]:
        """Figure name -> the inputs hash it was drawn from, for the step's figures whose files are still as
        it wrote them; none for a step recorded without them (a manifest of rsm-tune 0.4 or older, or a
        damaged entry: each figure is then drawn once again).  ``force`` does not clear them: the step says
        which figures it redraws (``rsm-tune report --force`` every one)."""
        entry = self.steps.get(step) or {}
        figures, files = entry.get("figures"), entry.get("files") or {}
        if not isinstance(figures, dict):
            return {}
        return {n: h for n, h in figures.items() if isinstance(n, str) and isinstance(h, str) and n in files
                and files[n] is not None and file_sha(self.folder / n) == files[n]}

    def files(self, step: str) -> list[str]:
        return list(self.steps.get(step, {}).get("files", {}))

    def save(self) -> None:
        data = {"rsm_tune": __version__, "steps": dict(sorted(self.steps.items()))}
        write_if_changed(self.path, json.dumps(data, indent=1, sort_keys=True) + "\n")


#: the top-level keys, and their types, of each JSON output as its writer makes them; a file read back
#: without them is damaged (``solutions`` must hold at least one solution)
SHAPES: dict[str, dict[str, type]] = {
    "analysis.json": {"responses": dict},
    "optimum.json": {"goals": dict, "solutions": list},
    "confirmation.json": {"point": dict, "runs": int, "responses": dict},
    "validation.json": {"points": dict, "scenarios": list, "responses": dict},
    "steepest.json": {"response": str, "path": list},
    "evaluation.json": {"df": dict, "leverage": list, "fds": dict},
    "comparison.json": {"arms": list, "scenarios": list, "metrics": dict},
}

#: the keys, and their types, of each item of a list that SHAPES names (steepest.json's path steps), then the
#: optional keys' types (``extrapolated``: a path written before steps were marked has none, and is read as it is)
ITEMS: dict[str, tuple[str, dict[str, type], dict[str, type]]] = {
    "steepest.json": ("path", {"step": int, "predicted": (int, float)}, {"extrapolated": bool}),
}


def _damaged(path: Path, what: str) -> InputError:
    return InputError(f"{path}: damaged ({what}); run `rsm-tune run` on its campaign, or delete the file, "
                      "to rebuild it")


def read_json(path: Path, parse=None):
    """An output's JSON, checked against its :data:`SHAPES` entry and, with ``parse``, turned into what the
    caller uses (``Optimum.from_dict``).

    A file that is not JSON, lacks a key its writer always writes, or that ``parse`` cannot read is an
    InputError that names the file and says how to rebuild it; the file is kept as it is.
    """
    try:
        data = json.loads(Path(path).read_text())
    except (ValueError, UnicodeDecodeError, RecursionError):  # RecursionError: nested beyond Python's stack
        raise _damaged(path, "not the JSON rsm-tune writes") from None
    shape = SHAPES.get(Path(path).name)
    if shape is not None:
        if not isinstance(data, dict):
            raise _damaged(path, f"a JSON {type(data).__name__}, not an object")
        for key, kind in shape.items():
            value = data.get(key)
            if not isinstance(value, kind) or (isinstance(value, bool) and kind is not bool):
                raise _damaged(path, f"'{key}' missing or not a JSON {kind.__name__}")
        if "solutions" in shape and not all(isinstance(x, dict) for x in data["solutions"] or [None]):
            raise _damaged(path, "'solutions' holds no solution")
        _check_items(path, data)
    if parse is None:
        return data
    try:
        return parse(data)
    except (KeyError, TypeError, ValueError, AttributeError, IndexError) as exc:
        raise _damaged(path, f"{type(exc).__name__}: {exc}") from None


def _check_items(path: Path, data: dict) -> None:
    """Each item of the list :data:`ITEMS` names for this file has its keys, of their types."""
    key, shape, optional = ITEMS.get(Path(path).name, (None, {}, {}))
    for i, item in enumerate(data.get(key) or [] if key else []):
        if not isinstance(item, dict):
            raise _damaged(path, f"'{key}'[{i}] is not a JSON object")
        for k, kind in [*shape.items(), *((k, t) for k, t in optional.items() if k in item)]:
            v = item.get(k)
            if not isinstance(v, kind) or (isinstance(v, bool) and kind is not bool):
                raise _damaged(path, f"'{key}'[{i}].{k} missing or of the wrong type")


def phase(message: str, quiet: bool = False) -> None:
    """Say on stderr what a command is doing now (``analysing 3 responses``), when stderr is a terminal.

    Only a person watching needs it: redirected or captured, stderr keeps to warnings and the one
    error line.
    """
    if not quiet and sys.stderr.isatty():
        print(f"{message} ...", file=sys.stderr, flush=True)


def timing_warning(names, executor, what: str = "response") -> str | None:
    """A warning when some of ``names`` look like timings and several workers (``executor``, an
    ExecutorSettings) share the cores."""
    timed = [n for n in names if "time" in n.lower()]
    if timed and executor.parallel:
        return (f"warning: {what}(s) {', '.join(timed)} look like timings; {executor.workers} parallel workers share "
                "cores and inflate timing noise")
    return None


def check_output_folder(spec_path: Path, out: Path) -> None:
    """Refuse an output folder that would overwrite the spec file itself or files that are not rsm-tune's.

    A folder with a run store is rsm-tune's (whether it is this campaign's is
    the store's to say); a new or empty folder is fine; otherwise each file in
    it must be one that rsm-tune writes.
    """
    out = Path(out)
    if out.exists() and not out.is_dir():
        raise InputError(f"{spec_path}: output: {out} is a file, not a folder")
    for parent in out.parents:
        if parent.exists() and not parent.is_dir():
            raise InputError(f"{spec_path}: output: {out} lies under a file ({parent})")
    try:
        out.mkdir(parents=True, exist_ok=True)
        probe = out / ".rsm-tune-write-test"
        probe.touch()
        probe.unlink()
    except OSError as exc:
        raise InputError(f"{spec_path}: output: cannot write in {out} ({exc.strerror or exc})") from None
    for name in ("campaign.yaml", "runs.csv", "report.md", "report.html", "tuned.yaml"):
        try:
            if (out / name).resolve() == Path(spec_path).resolve():
                raise InputError(f"{spec_path}: output: the output folder would overwrite this file "
                                 f"({name}); choose another output folder")
        except OSError:
            pass
    if not out.is_dir() or (out / "runs.sqlite").exists():
        return
    foreign = sorted(p.name for p in out.iterdir() if p.name not in OWN_FILES and p.name != "figures"
                     and not p.name.startswith(("old-", ".")))
    if foreign:
        raise InputError(f"{out}: output: the folder holds files that rsm-tune did not write ({foreign[0]}"
                         f"{', ...' if len(foreign) > 1 else ''}); choose an empty or new output folder")


@dataclass
class CommandRun:
    """What a command that runs and writes did: its result (the main output file's content), the output
    folder, the runs executed now and reused from the store, and each step's note."""

    result: dict
    out: Path
    executed: int
    reused: int
    steps: list = field(default_factory=list)

    def to_dict(self) -> dict:
        """``--format json``: out, executed, reused, steps, then the result."""
        return {"out": shown_path(self.out), "executed": self.executed, "reused": self.reused,
                "steps": list(self.steps), **self.result}

    def tables(self) -> str:
        """The result as text (each command's own)."""
        return ""

    def summary(self) -> str:
        lines = [self.tables(), f"{shown_path(self.out)}: {self.executed} run(s) executed now, {self.reused} reused"]
        return "\n".join(lines + [f"  {note}" for note in self.steps])

