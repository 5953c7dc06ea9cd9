"""The ``rsm-tune`` command line: parse, call the library, format.

One module a family of commands (:mod:`.planning`, :mod:`.campaigns`, :mod:`.folders`, :mod:`.sequential`,
:mod:`.studies`, :mod:`.export`), each a ``cmd_*`` that parses its options, calls one library function and
formats its result, and an ``add_commands`` that adds its parsers; :mod:`.common` holds the options and
formats they share and the error wrapper, :mod:`.parser` the parser class. This package is the one place that
imports both ``rsm_tune`` and ``planner``.

Input errors of either package print ``error: <message>`` on one line and exit 2; a
planner that finds no path exits 3, and so does a command when nothing could
be compared (it prints its summary first; see :data:`EXITS`): ``tuners`` when a
method's every run failed and fewer than two methods have successful runs,
``compare`` when fewer than two arms have, ``validate`` and ``run`` when every
held-out run of the tuned point, or of every other point, failed; with
``--strict``, a confirmation outside its prediction interval exits 4; anything
else is a bug and exits 1 with its traceback.
"""
from __future__ import annotations

import argparse
import atexit
import gc
import os
import sys

# One BLAS thread, set before numpy loads (no import of this package loads it): a threaded BLAS sums in an order
# that depends on the machine's cores, so that the same runs gave an optimum different in its last digits (and
# new confirmation runs) on another machine; and the response-surface matrices are small: more threads spin.
for _var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")


def blas_core(environ, machine: str, cpuinfo: str) -> str | None:
    """The OpenBLAS kernel family to pin (``OPENBLAS_CORETYPE``), or None to leave OpenBLAS's choice alone.

    OpenBLAS picks its kernels by CPU (SkylakeX's AVX-512 ones round differently from Haswell's), so the
    same runs gave leverages and fitted numbers different in their last digits on another machine. An x86-64
    CPU with AVX2 and FMA runs Haswell's kernels, so they are pinned there; a value already set is never
    replaced (some platforms set it because older builds crash), and a CPU without those flags, another
    architecture or another system keeps OpenBLAS's own choice.
    """
    if "OPENBLAS_CORETYPE" in environ or machine.lower() not in ("x86_64", "amd64"):
        return None
    return "Haswell" if {"avx2", "fma"} <= _cpu_flags(cpuinfo) else None


def _cpu_flags(cpuinfo: str) -> set[str]:
    return set(next((line.split(":", 1)[1].split() for line in cpuinfo.splitlines() if line.startswith("flags")),
                    []))


#: numpy's dispatch targets above AVX2, by the names numpy 2.4 gave them (x86-64 levels) and the earlier ones
NUMPY_AVX512 = {(2, 4): "X86_V4 AVX512_ICL AVX512_SPR",
                (0, 0): "AVX512F AVX512CD AVX512_KNL AVX512_KNM AVX512_SKX AVX512_CLX AVX512_CNL AVX512_ICL "
                        "AVX512_SPR"}


def numpy_simd_off(environ, machine: str, cpuinfo: str, numpy_version: str) -> str | None:
    """numpy's SIMD loops to leave out (``NPY_DISABLE_CPU_FEATURES``), or None to leave numpy's choice alone.

    numpy picks its loops (``log``, ``exp``, sums) by CPU at import, and its AVX-512 ones round differently
    from the AVX2 ones in the last bit: the same runs gave a Box-Cox curve different in its 14th digit on an
    AVX-512 machine, and through the flat ridge of the desirability other alternative optima and another
    Pareto front. On an x86-64 CPU with AVX2, FMA and AVX-512 the AVX-512 loops are left out, so it runs the
    AVX2 loops every such machine runs; a variable the user set (either of numpy's two) is never replaced, and
    a CPU without AVX-512, another architecture or another system keeps numpy's own choice. The names are
    numpy's for its version (2.4 renamed its x86 targets; an unknown name would only warn).
    """
    if {"NPY_DISABLE_CPU_FEATURES", "NPY_ENABLE_CPU_FEATURES"} & set(environ):
        return None
    if machine.lower() not in ("x86_64", "amd64") or not {"avx2", "fma", "avx512f"} <= _cpu_flags(cpuinfo):
        return None
    try:
        version = tuple(int(part) for part in numpy_version.split(".")[:2])
    except ValueError:  # a development build's odd version: the newest names
        version = max(NUMPY_AVX512)
    return NUMPY_AVX512[max(v for v in NUMPY_AVX512 if v <= version)]


def _numpy_version() -> str:
    """numpy's version from its ``version.py``, read as text: importing numpy would fix its loops first."""
    import importlib.util
    import re

    spec = importlib.util.find_spec("numpy")
    try:
        with open(os.path.join(spec.submodule_search_locations[0], "version.py"), encoding="utf-8") as fh:
            found = re.search(r"""^version[^=]*=\s*['"]([^'"]+)""", fh.read(), re.MULTILINE)
    except (AttributeError, TypeError, IndexError, OSError):  # no numpy, or not laid out as a folder
        return ""
    return found.group(1) if found else ""


def _cpuinfo() -> str:
    try:
        with open("/proc/cpuinfo", encoding="ascii", errors="replace") as fh:
            return fh.read(1 << 20)
    except OSError:  # not Linux
        return ""


_machine, _info = (os.uname().machine if hasattr(os, "uname") else ""), _cpuinfo()
_core = blas_core(os.environ, _machine, _info)
if _core:
    os.environ["OPENBLAS_CORETYPE"] = _core
_simd = numpy_simd_off(os.environ, _machine, _info, _numpy_version()) if "numpy" not in sys.modules else None
if _simd:
    os.environ["NPY_DISABLE_CPU_FEATURES"] = _simd

from .. import __version__  # noqa: E402 - after the BLAS settings, which must precede any numpy
from . import campaigns, export, folders, planning, sequential, studies  # noqa: E402
from .common import (  # noqa: E402,F401 - the exit codes and defaults, named here as before
    DEFAULT_COMPARE_SAMPLER,
    DEFAULT_COMPARE_TARGET,
    EXIT_CONFIRMATION,
    EXIT_INPUT,
    EXIT_NO_PATH,
    Interrupted,
    guarded,
)
from .parser import DefaultsFormatter, Parser, attach_signed  # noqa: E402

#: the command families, in the order their commands are listed
FAMILIES = (planning, campaigns, folders, sequential, studies, export)

#: one example a command, shown at the end of its --help
EXAMPLES = {
    "plan": "rsm-tune plan experiments/workshop.yaml --method apfa --params reports/apfa-ccd/tuned.yaml",
    "design": "rsm-tune design experiments/apfa_ccd.yaml --format csv",
    "evaluate": "rsm-tune evaluate experiments/apfa_ccd.yaml --format json",
    "run": "rsm-tune run experiments/apfa_ccd.yaml",
    "analyze": "rsm-tune analyze reports/apfa-ccd --reduce none --format json",
    "optimize": "rsm-tune optimize reports/apfa-ccd --goal path_length=min --importance runtime=5",
    "confirm": "rsm-tune confirm reports/apfa-ccd --runs 5 --strict",
    "predict": "rsm-tune predict reports/apfa-ccd --at k_att=30 --at k_rep=18 --at step=0.7 --at rho0=3",
    "validate": "rsm-tune validate reports/apfa-ccd-robust",
    "schedule": "rsm-tune schedule reports/apfa-ccd-features --at distance_m=12,clutter=0.3",
    "report": "rsm-tune report reports/apfa-ccd --format md",
    "steepest": "rsm-tune steepest reports/apfa-sequential --response path_length --goal min --run",
    "augment": "rsm-tune augment reports/apfa-sequential-2 --to ccd --alpha face --center 2",
    "recentre": "rsm-tune recentre reports/apfa-sequential --at best-path --shrink 0.5 --out experiments/x.yaml",
    "compare": "rsm-tune compare experiments/compare.yaml",
    "tuners": "rsm-tune tuners experiments/tuners.yaml",
    "export": "rsm-tune export reports/rrtstar-ccd/tuned.yaml --to moveit --name RRTstarTuned",
}

#: when a command exits 3 (nothing could be compared), shown at the end of its --help; it prints its summary first
EXITS = {
    "run": "the held-out validation compared nothing (every held-out run of the tuned point, or of every other "
           "point, failed)",
    "validate": "nothing was compared (every held-out run of the tuned point, or of every other point, failed)",
    "compare": "nothing was compared (every run failed in all arms but at most one)",
    "tuners": "nothing was compared (a method's every run failed, and fewer than two methods have successful runs)",
}


def build_parser() -> argparse.ArgumentParser:
    """The ``rsm-tune`` parser: every command with its options, help, example and exit-3 case."""
    p = Parser(prog="rsm-tune", description="Tune path planners by response surface methodology.",
               epilog=f"example: {EXAMPLES['run']}  (rsm-tune COMMAND --help for each command)")
    p.add_argument("--version", action="version", version=f"rsm-tune {__version__}")
    sub = p.add_subparsers(dest="command", parser_class=Parser)
    p.commands = sub.choices
    for family in FAMILIES:
        family.add_commands(sub)
    for name, sp in sub.choices.items():
        sp.epilog = f"example: {EXAMPLES[name]}" + (f"  Exit 3: {EXITS[name]}." if name in EXITS else "")
        sp.formatter_class = DefaultsFormatter
    return p


def main(argv=None) -> int:
    """Entry point of the ``rsm-tune`` console script."""
    parser = build_parser()
    args = parser.parse_args(attach_signed([str(a) for a in (sys.argv[1:] if argv is None else argv)]))
    if args.command is None:  # bare `rsm-tune`: the help, on stderr, as for any other incomplete command
        parser.print_help(sys.stderr)
        return EXIT_INPUT
    return guarded(args.func, args)


#: the cyclic collector's thresholds in the console script (:func:`collect_less`): Python's are 700, 10, 10
COLLECTOR_THRESHOLDS = (10_000, 10, 10)


def collect_less() -> None:
    """Run the cyclic garbage collector less often in this process (:data:`COLLECTOR_THRESHOLDS`).

    At Python's thresholds a young collection runs every 700 new containers, and a full one each time the
    long-lived objects have grown by a quarter: the imports of numpy, pandas, statsmodels and matplotlib
    (some 190,000 objects) made five full collections, 0.25 to 0.3 s of a one-second command, and each
    10,000 runs' records one more (issue 39). At 10,000 the command makes none. What a collection frees is
    cycles only, at most some 10,000 containers more than before between two: the peak memory of 100,000
    runs stayed under 500 MB (``benchmarks/scale.py --targets``). Set by the console script, not by
    :func:`main`, which a caller's process (a test, a notebook) calls with its own collector left alone.
    A target is called under the thresholds the process had (:data:`rsm_tune.execution.TARGET_THRESHOLDS`):
    one that leaves cycles holding large buffers would otherwise keep some 14 times as many of them.
    """
    from ..execution import TARGET_THRESHOLDS
    TARGET_THRESHOLDS[0] = gc.get_threshold()
    gc.set_threshold(*COLLECTOR_THRESHOLDS)


def run() -> None:
    """Console-script wrapper: exit with :func:`main`'s code (interrupted, without the teardown's collections)."""
    collect_less()
    interrupted: list[int] = []
    atexit.register(_leave_to_the_system, interrupted)  # registered before the command's handlers: run after them
    code = main()
    if code in (130, 143):
        interrupted.append(code)
    sys.exit(code)


def _leave_to_the_system(interrupted: list[int]) -> None:
    """After an interruption, freeze every object, so that the interpreter's teardown does not collect them.

    The teardown collects every object of the process several times: once pandas,
    statsmodels and matplotlib are loaded (some 190,000 objects, 0.2 to 0.3 s of
    processor a collection), 6 to 10 s after the command's one line on a loaded
    machine, where Ctrl-C is to stop at once (0.5 to 1.3 s frozen).  The
    exit handlers have run by then (the pools' threads joined, OMPL's cycles
    collected, the logs flushed), and the stores and locks were closed on the way
    out: the operating system takes back the memory.
    """
    if interrupted:
        gc.freeze()
