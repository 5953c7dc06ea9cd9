"""A campaign and its output folder: opened with the folder's stored augmentation, loaded from a store, and
checked unchanged since the folder's runs were made.

:func:`open_campaign` loads a campaign file with the second block that
``rsm-tune augment`` recorded in its folder (:func:`adopt_augmentation`);
:func:`load_stored_campaign` is the campaign a run store was made for; and
:func:`check_unchanged` refuses to make runs in a folder whose runs were made for
another version of the campaign or of the files it names.  The campaign itself
is :class:`rsm_tune.campaign.Campaign`.
"""
from __future__ import annotations

from pathlib import Path
from typing import Callable

from .campaign import Campaign, load_campaign, parse_campaign
from .errors import InputError
from .outputs import shown_path
from .specfile import output_dir, read_yaml
from .store import Store, stored_spec


def open_campaign(path: str | Path, out: str | None = None, adopt: bool = True) -> tuple[Campaign, Path]:
    """The campaign of ``path`` (its target imported) and its output folder (``out``, else its ``output``); with
    ``adopt``, with the second block that ``rsm-tune augment`` recorded in that folder (:func:`adopt_augmentation`)."""
    c = load_campaign(path)
    out_dir = output_dir(c.folder, c.spec.output, out, c.path)
    return (adopt_augmentation(c, out_dir) if adopt else c), out_dir


def adopt_augmentation(c: Campaign, out_dir: Path) -> Campaign:
    """``c`` with the second block that ``rsm-tune augment`` recorded in ``out_dir``'s store, if any.

    A campaign file that names its own, different augmentation is refused: the
    stored block-2 runs were made at other points.
    """
    stored = stored_spec(out_dir)
    aug = ((stored or {}).get("design") or {}).get("augment")
    if aug is None:
        return c
    adopted = c.with_augmentation(aug)
    if c.augmentation is None:
        return adopted
    if c.augmentation != adopted.augmentation:
        mine = c.raw["design"]["augment"]
        raise InputError(f"{c.path}: design.augment: {shown_path(out_dir)} was augmented with {aug}, this file "
                         f"says {mine}; choose another output folder, or run with --fresh")
    return c


def load_stored_campaign(folder: str | Path) -> Campaign:
    """The campaign a run store was made for (its file re-read if it still exists)."""
    folder = Path(folder)
    if not (folder / "runs.sqlite").exists():
        raise InputError(f"{folder}: no runs.sqlite here (not a campaign output folder)")
    with Store(folder) as store:
        meta = store.get_meta("campaign")
    if not meta or not isinstance(meta, dict) or "spec" not in meta:
        raise InputError(f"{folder}/runs.sqlite: no campaign recorded")
    if meta.get("kind") in ("comparison", "tuners"):
        raise InputError(f"{folder}: a {meta['kind']} folder, not a campaign's (use rsm-tune "
                         f"{'compare' if meta['kind'] == 'comparison' else 'tuners'})")
    path = Path(meta.get("path", "campaign.yaml"))
    return parse_campaign(meta["spec"], path if path.is_absolute() else (folder / path).resolve(), check_target=False)


def _changed_file(stored, c: Campaign) -> str:
    """``FILE: its geometry changed`` (or ``content``) for the first input file whose digest differs from the
    one the store kept (:meth:`Campaign.input_marks`), or "" when none can be named."""
    if not isinstance(stored, dict):
        return ""
    now = c.input_marks()
    changed = [f for f in sorted(set(stored) | set(now)) if stored.get(f) != now.get(f)]
    if not changed or not all(f in stored and f in now for f in changed):
        return ""
    kind = str(now[changed[0]]).partition(":")[0]
    return f"{shown_path(c.folder / changed[0])}: its {kind if kind != 'sha256' else 'content'} changed"


def check_unchanged(c: Campaign, folder: str | Path, redo: str | None = None,
                    recorded_as: Callable[[str], str] | None = None) -> None:
    """Refuse to make runs in an output folder whose runs were made for another version of the campaign.

    The folder's store records the :meth:`Campaign.content_hash` of the campaign
    its runs were made for.  ``rsm-tune run`` is refused a changed campaign when
    it binds the store; every other command that makes runs calls this first
    (``confirm``, ``validate``, ``steepest --run``, ``augment`` with the stored
    campaign, ``tuners`` with its campaign file's), so that nothing runs and no
    result is overwritten.  Two things must hash as recorded: ``c`` with the
    files it names as they are now (a changed workshop or data file), and the
    campaign file ``c.path`` as it reads now, when it exists and differs from
    ``c`` (a changed campaign file).

    Parameters
    ----------
    c : Campaign
    folder : str or Path
        The output folder; without a store there is nothing to check.
    redo : str, optional
        What the message advises (default: restore what changed, or start afresh with ``rsm-tune run FILE --fresh``).
    recorded_as : callable, optional
        The folder's hash made from the campaign's (a tuners folder records ``digest({"tuners": hash})``).

    Raises
    ------
    InputError
        Naming the folder or the campaign file, and what changed.
    """
    folder = Path(folder)
    if not (folder / "runs.sqlite").is_file():
        return
    with Store(folder) as store:
        recorded = store.get_meta("campaign_hash")
        stored_inputs = store.get_meta("inputs")
    wrap = recorded_as or (lambda h: h)
    if recorded is None:
        return
    redo = redo or f"restore what changed, or run `rsm-tune run {shown_path(c.path)} --fresh` to start afresh"
    data = read_yaml(c.path) if c.path.is_file() else c.raw
    if data != c.raw and wrap(parse_campaign(data, c.path, check_target=False).content_hash()) != recorded:
        raise InputError(f"{c.path}: changed since the runs in {shown_path(folder)} were made (its target, fixed "
                         f"values, factors, design, replicates, scenarios or responses); {redo}")
    if wrap(c.content_hash()) != recorded:
        changed = _changed_file(stored_inputs, c)
        if changed:
            raise InputError(f"{changed} since the runs in {shown_path(folder)} were made; {redo}")
        files = "; ".join(c.named_files()) or "none"
        raise InputError(f"{shown_path(folder)}: its runs were made for another version of {c.path.name} or of the "
                         f"files it names ({files}); {redo}")

