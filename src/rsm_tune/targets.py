"""Importing a campaign's target, ``"module:function"``: the one thing the runner needs of a campaign."""
from __future__ import annotations

import importlib
import sys
from pathlib import Path

from .errors import InputError


def import_target(ref: str, search_dir: Path | str | None = None, label: str = "target"):
    """Import ``module:function`` (with ``search_dir`` on sys.path) and check it is callable."""
    mod_name, _, fn_name = ref.partition(":")
    if search_dir is not None and str(search_dir) not in sys.path:
        sys.path.insert(0, str(search_dir))
    try:
        mod = importlib.import_module(mod_name)
    except Exception as exc:  # noqa: BLE001 - any import failure is the user's input
        raise InputError(f"{label}: cannot import module '{mod_name}' ({type(exc).__name__}: {exc})") from None
    fn = getattr(mod, fn_name, None)
    if fn is None:
        raise InputError(f"{label}: module '{mod_name}' has no attribute '{fn_name}'")
    if not callable(fn):
        raise InputError(f"{label}: '{ref}' is not callable")
    return fn
