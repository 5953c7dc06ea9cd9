"""How runs are analysed, as one typed object: :class:`AnalysisOptions`, and its changes, :class:`AnalysisChanges`.

A campaign's analysis section (and its responses' transforms) make its ``AnalysisOptions``
(:attr:`rsm_tune.frozen.FrozenSpec.analysis_options`); a command's options (``--model``, ``--reduce``,
``--alpha``, ...) make an ``AnalysisChanges``, which travels unchanged through the folder commands and
the steps' context (what it changes, :meth:`AnalysisChanges.against`, enters the steps' inputs hashes) until
:meth:`AnalysisOptions.updated` applies it; :func:`rsm_tune.model.fit` reads the result.  Options are
checked where they are made, so that a bad value is refused before anything is read, with the option's
name: a campaign file's by its schema, the others here.

The choices written down:

* ``transforms`` maps a response to its transform; a change to one response's transform keeps the
  others' (a command's ``--transform y=log`` does not undo a campaign's ``transform: log`` of another
  response).
* ``alpha_in`` and ``alpha_out`` default to ``alpha`` (Design-Expert's single "alpha" for each).
* ``scenarios`` (``mean``, ``block``, ``all`` or ``features``) says how a campaign's flights enter the fit;
  a CSV's rows are what they are, and ignore it.  A campaign's ``average_scenarios: false`` is ``all``;
  ``features`` keeps each flight a row with its features as noise variables (:mod:`rsm_tune.noise`).
"""
from __future__ import annotations

from dataclasses import dataclass, fields, replace

from .errors import InputError, excerpt
from .transforms import parse_transform

MODELS = ("linear", "2fi", "quadratic", "cubic", "suggested")
REDUCTIONS = ("none", "backward", "forward", "stepwise")
CONVENTIONS = ("textbook", "design-expert")
SCENARIOS = ("mean", "block", "all", "features")

_CHOICES = {"model": MODELS, "reduce": REDUCTIONS, "conventions": CONVENTIONS, "scenarios": SCENARIOS}


def _pairs(transforms) -> tuple:
    """``transforms`` (a mapping or pairs) as sorted ``(response, transform)`` pairs, each transform checked."""
    items = dict(transforms).items() if transforms is not None else ()
    for name, t in items:
        try:
            parse_transform(t)
        except InputError as exc:
            raise InputError(f"transforms: {name}: {exc}".replace("transform: ", "")) from None
    return tuple(sorted((str(k), str(v)) for k, v in items))


def _check(name: str, value) -> None:
    """A bad option's InputError, naming it; None passes (unset)."""
    if value is None:
        return
    if name in _CHOICES and value not in _CHOICES[name]:
        raise InputError(f"{name}: must be one of {', '.join(_CHOICES[name])}, got {excerpt(value)}")
    if name.startswith("alpha") and (isinstance(value, bool) or not isinstance(value, (int, float))
                                     or not 0 < value < 1):
        raise InputError(f"{name}: must lie strictly between 0 and 1, got {excerpt(value)}")
    if name == "hierarchy" and not isinstance(value, bool):
        raise InputError(f"hierarchy: must be true or false, got {excerpt(value)}")


@dataclass(frozen=True)
class AnalysisOptions:
    """How a response-surface model is fitted (see :func:`rsm_tune.model.fit`).

    Attributes
    ----------
    model : {"linear", "2fi", "quadratic", "cubic", "suggested"}
        The model order; ``suggested`` is the fit summary's suggestion (:mod:`rsm_tune.fitsummary`).
    reduce : {"none", "backward", "forward", "stepwise"}
        Term elimination by p-value.
    alpha : float
        The significance level of every test and verdict.
    alpha_in, alpha_out : float, optional
        p to enter (forward, stepwise) and to leave (backward, stepwise); None is ``alpha``.
    hierarchy : bool
        A reduced model keeps the lower-order terms of the terms it keeps.
    conventions : {"textbook", "design-expert"}
        The curvature test's denominator and predicted R2's total (:func:`rsm_tune.model.fit`).
    transforms : tuple of (str, str)
        Response -> transform (``none``, ``log``, ``log10``, ``sqrt``, ``inverse``, ``power:L``); a mapping
        is accepted and stored as sorted pairs, without ``none`` (a response not named is fitted
        untransformed).
    scenarios : {"mean", "block", "all", "features"}
        A campaign's flights averaged per design point, blocked on, each its own row, or each its own row
        with the flights' features as noise variables (the combined-array model).
    """

    model: str = "quadratic"
    reduce: str = "none"
    alpha: float = 0.05
    alpha_in: float | None = None
    alpha_out: float | None = None
    hierarchy: bool = True
    conventions: str = "textbook"
    transforms: tuple = ()
    scenarios: str = "mean"

    def __post_init__(self):
        for f in fields(self):
            if f.name != "transforms":
                _check(f.name, getattr(self, f.name))
        for name in ("model", "reduce", "alpha", "hierarchy", "conventions", "scenarios"):
            if getattr(self, name) is None:
                raise InputError(f"{name}: must be given (None is only an AnalysisChanges' 'unchanged')")
        object.__setattr__(self, "transforms", tuple(p for p in _pairs(self.transforms) if p[1] != "none"))

    def transform(self, response: str) -> str:
        """The transform of ``response`` (``none`` when it is not named)."""
        return dict(self.transforms).get(response, "none")

    def of_responses(self, names) -> "AnalysisOptions":
        """These options with the transforms of ``names`` only (a table that lacks a response)."""
        return replace(self, transforms={r: t for r, t in self.transforms if r in set(names)})

    @property
    def enter(self) -> float:
        """The p to enter a term: ``alpha_in``, else ``alpha``."""
        return self.alpha if self.alpha_in is None else self.alpha_in

    @property
    def leave(self) -> float:
        """The p to leave: ``alpha_out``, else ``alpha``."""
        return self.alpha if self.alpha_out is None else self.alpha_out

    def updated(self, changes: "AnalysisChanges | None" = None, **values) -> "AnalysisOptions":
        """These options with ``changes``' given fields (and ``values``, the same fields as keywords).

        A changed ``transforms`` is merged response by response into these options' transforms.
        """
        given = {**(changes.given() if changes is not None else {}), **AnalysisChanges(**values).given()}
        if "transforms" in given:
            given["transforms"] = {**dict(self.transforms), **dict(given["transforms"])}
        return replace(self, **given)

    def to_dict(self) -> dict:
        """The options in JSON's terms (``transforms`` a mapping)."""
        return {f.name: dict(self.transforms) if f.name == "transforms" else getattr(self, f.name)
                for f in fields(self)}


@dataclass(frozen=True)
class AnalysisChanges:
    """Changes to a campaign's :class:`AnalysisOptions` (a command's options): the same fields, None where
    a field keeps its value.  Checked as it is made."""

    model: str | None = None
    reduce: str | None = None
    alpha: float | None = None
    alpha_in: float | None = None
    alpha_out: float | None = None
    hierarchy: bool | None = None
    conventions: str | None = None
    transforms: tuple | None = None
    scenarios: str | None = None

    def __post_init__(self):
        for f in fields(self):
            if f.name != "transforms":
                _check(f.name, getattr(self, f.name))
        object.__setattr__(self, "transforms", _pairs(self.transforms) or None)

    def given(self) -> dict:
        """The fields given, by name (``transforms`` a mapping)."""
        out = {f.name: getattr(self, f.name) for f in fields(self) if getattr(self, f.name) is not None}
        if "transforms" in out:
            out["transforms"] = dict(out["transforms"])
        return out

    def against(self, options: AnalysisOptions) -> dict:
        """The fields these changes move away from ``options``, in JSON's terms (a change to the value that
        stands is none): what enters a step's inputs hash, so that ``--model quadratic`` on a quadratic
        campaign leaves its outputs up to date."""
        new, old = options.updated(self).to_dict(), options.to_dict()
        return {k: v for k, v in new.items() if old[k] != v}

    def __bool__(self) -> bool:
        return bool(self.given())
