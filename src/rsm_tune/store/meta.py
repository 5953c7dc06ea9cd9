"""The store's meta table: JSON values by key, and the campaign (and its content hash) a store is tied to.

A meta value is written only when it differs from the stored one, so binding an unchanged campaign writes
nothing.
"""
from __future__ import annotations

import json
import sqlite3
import time
from pathlib import Path

from ..errors import InputError
from ..paths import shown_path
from .connection import RESUME


class Meta:
    """Meta values and the campaign binding (a part of :class:`rsm_tune.store.Store`).

    Uses the store's ``con`` and ``path``, and its ``_writing`` (:class:`rsm_tune.store.writing.Writing`).
    """

    con: sqlite3.Connection
    path: Path

    def get_meta(self, key: str, default=None):
        row = self.con.execute("SELECT value FROM meta WHERE key = ?", (key,)).fetchone()
        if not row:
            return default
        try:
            return json.loads(row[0])
        except (TypeError, ValueError, RecursionError):  # RecursionError: JSON nested beyond Python's stack
            raise InputError(f"{self.path}: damaged run store (meta '{key}' is not JSON); {RESUME}") from None

    def set_meta(self, key: str, value) -> None:
        """Write a meta value, only when it differs from the stored one."""
        text = json.dumps(value, default=str)
        row = self.con.execute("SELECT value FROM meta WHERE key = ?", (key,)).fetchone()
        if row is None or row[0] != text:
            with self._writing() as con:
                con.execute("INSERT OR REPLACE INTO meta VALUES (?, ?)", (key, text))

    def bind(self, campaign_hash: str, campaign: dict, inputs: dict | None = None,
             inputs_folder: Path | None = None) -> None:
        """Tie the store to a campaign, or refuse if it was made for a different one.

        ``inputs`` (``{file relative to inputs_folder: digest}``, see :func:`rsm_tune.paths.file_marks`) is
        kept, so that a later refusal can name the file whose content (or geometry) changed."""
        old = self.get_meta("campaign_hash")
        if old is not None and old != campaign_hash:
            raise self.changed_error(inputs, inputs_folder,
                                     f"made for a different campaign (hash {old}, this one is {campaign_hash})")
        if old is None:
            self.set_meta("campaign_hash", campaign_hash)
            self.set_meta("created", time.strftime("%Y-%m-%dT%H:%M:%S"))
        self.set_meta("campaign", campaign)
        if inputs is not None:
            self.set_meta("inputs", inputs)

    def changed_error(self, inputs: dict | None, inputs_folder: Path | None, otherwise: str) -> InputError:
        """The refusal of a store whose campaign changed: naming the first input file whose digest differs
        from the one stored with the runs (``its geometry changed`` for a target's ``geometry:`` digest),
        else ``otherwise``; with both ways out."""
        ways = "run with --fresh to put the old store aside, or give the campaign another output: folder"
        stored = self.get_meta("inputs")
        if isinstance(stored, dict) and isinstance(inputs, dict):
            changed = [f for f in sorted(set(stored) | set(inputs)) if stored.get(f) != inputs.get(f)]
            if changed and all(f in stored and f in inputs for f in changed):
                f = changed[0]
                kind = str(inputs[f]).partition(":")[0] if ":" in str(inputs[f]) else "content"
                kind = kind if kind != "sha256" else "content"
                more = f" (and {len(changed) - 1} more)" if len(changed) > 1 else ""
                shown = shown_path(Path(inputs_folder) / f) if inputs_folder is not None else f
                return InputError(f"{shown}: its {kind} changed since the runs in {self.path}{more}; {ways}")
        return InputError(f"{self.path}: {otherwise}; {ways}")
