"""Steps and the one pipeline that runs them: up to date or re-made, the manifest, the lock, and what was left out.

Every command that writes outputs (``run``, ``compare``, ``tuners``, and the folder commands ``optimize``,
``confirm``, ``validate``, ``report``) is a list of :class:`Step` classes run in order by one
:class:`Pipeline`.  A step says what it reads (earlier steps' files), what it writes, whether it applies
(:meth:`Step.left_out`: ``None``, or the reason it does not), its inputs hash (:meth:`Step.inputs`; see
:func:`rsm_tune.outputs.inputs_hash`), and how it is made (:meth:`Step.make`).  The pipeline alone decides:
a step whose inputs hash is the one the manifest recorded, whose files are still as it wrote them and that
has nothing left to run (:meth:`Step.current`) is *up to date* (:meth:`Step.reuse` reads back what later
steps need); every other step is re-made, its files written through the manifest
(:meth:`rsm_tune.outputs.Outputs.write`), which records them.  A step whose inputs hash is ``None`` (the runs
themselves, which the store keeps up to date run by run) is made every time and recorded nowhere.

To add a step: a subclass of :class:`Step`, and a line in the command's list of steps.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable, ClassVar, Sequence

from .outputs import Outputs
from .store import Store, claim


@dataclass(frozen=True)
class Made:
    """What a step made: its files (name relative to the folder -> text or bytes), which the pipeline writes.

    ``note`` is the step's line (None: it says nothing); ``keep`` names files of the step's last time to
    leave alone although not written now; ``figures`` maps a report's figures to the inputs hash each was
    drawn from; ``own`` lists files the step wrote itself (a hook's figures), recorded as they are;
    ``inputs``, when given, is the inputs hash to record in place of the one computed before the step ran
    (a step that makes runs changes the stored runs it reads).
    """

    files: dict = field(default_factory=dict)
    note: str | None = None
    keep: tuple = ()
    figures: dict | None = None
    own: list | None = None
    inputs: str | None = None


class Step:
    """One output step of a command: ``name`` (its manifest entry), ``reads`` (earlier steps' files) and
    ``writes`` (its own files), over the command's context ``ctx``.

    A subclass gives :meth:`inputs` and :meth:`make`; the others have defaults.  A step keeps what it
    worked out for one run on itself: the pipeline makes a new one for every run.
    """

    name: ClassVar[str] = ""
    reads: ClassVar[tuple[str, ...]] = ()
    writes: ClassVar[tuple[str, ...]] = ()

    def __init__(self, ctx: Any, pipeline: "Pipeline"):
        self.ctx = ctx
        self.pipeline = pipeline

    @property
    def outputs(self) -> Outputs:
        """The folder's manifest."""
        return self.pipeline.outputs

    def left_out(self) -> str | None:
        """Why the step does not apply to this run (nothing to optimise, no confirmation asked for), or None."""
        return None

    def inputs(self) -> str | None:
        """The step's inputs hash (None: made every time, recorded nowhere)."""
        raise NotImplementedError

    def current(self) -> bool:
        """Beyond its inputs hash and files, whether nothing is left for the step to do (no runs pending)."""
        return True

    def reuse(self) -> str | None:
        """The step is up to date: read back what later steps need; returns its line."""
        return f"{', '.join(self.writes)}: up to date"

    def make(self) -> Made:
        """Make the step's outputs."""
        raise NotImplementedError

    def said(self, made: Made, changed: list[str]) -> str | None:
        """The step's line once made (``changed``: the files whose content changed)."""
        return made.note


#: a step as a command lists it: a Step subclass, or a callable that makes one (``functools.partial`` with its
#: options)
StepKind = Callable[[Any, "Pipeline"], Step]


class Pipeline:
    """Runs a command's steps in order over one output folder and its manifest.

    Parameters
    ----------
    steps : sequence
        The step classes (or callables making a step from ``(ctx, pipeline)``), in order.
    folder : Path
        The output folder.
    force : bool
        Treat every step as out of date (a file is still rewritten only when its content differs).
    outputs : Outputs, optional
        The folder's manifest, when the command has it open already; else read on the first step that
        has an inputs hash (a damaged manifest is said after the runs, as ever).
    """

    def __init__(self, steps: Sequence[StepKind], folder: Path, force: bool = False, outputs: Outputs | None = None):
        self.steps = list(steps)
        self.folder = Path(folder)
        self.force = force
        self._outputs = outputs
        #: step name -> why it was left out of this run
        self.left: dict[str, str] = {}

    @property
    def outputs(self) -> Outputs:
        if self._outputs is None:
            self._outputs = Outputs(self.folder, self.force)
        return self._outputs

    @staticmethod
    def claim(folder: Path, content_hash: str, meta: dict, fresh: bool = False, inputs: dict | None = None,
              base: Path | None = None) -> Store:
        """The output folder's store, its lock taken first and held until the store closes
        (:func:`rsm_tune.store.claim`): every step runs under it."""
        return claim(folder, content_hash, meta, fresh, inputs, base)

    def run(self, ctx: Any) -> list[str]:
        """Run every step over ``ctx``; returns their lines (a step that says nothing adds none)."""
        return [note for note in (self.step(kind, ctx) for kind in self.steps) if note]

    def step(self, kind: StepKind, ctx: Any) -> str | None:
        """Run one step: left out, up to date, or made and written; returns its line."""
        step = kind(ctx, self)
        why = step.left_out()
        if why is not None:
            self.left[step.name] = why
            return None
        inputs = step.inputs()
        if inputs is not None and self.outputs.up_to_date(step.name, inputs) and step.current():
            return step.reuse()
        made = step.make()
        if inputs is None:
            return step.said(made, [])
        if made.own is not None:
            self.outputs.remove_stale(step.name, made.own)
            self.outputs.record(step.name, made.inputs or inputs, list(made.own))
            changed = list(made.own)
        else:
            changed = self.outputs.write(step.name, made.inputs or inputs, made.files, keep=made.keep,
                                         figures=made.figures)
        return step.said(made, changed)
