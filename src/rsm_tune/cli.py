"""The ``rsm-tune`` command line: parse, call the library, format.

This is the one module that imports both ``rsm_tune`` and ``planner``.  Input
errors of either package print ``error: <message>`` on one line and exit 2; a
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
import ast
import atexit
import difflib
import gc
import json
import math
import os
import re
import sys
from pathlib import Path

from . import __version__
from .errors import InputError

# One BLAS thread, set before numpy loads (neither import above loads it): a threaded BLAS sums in an order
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
    flags = next((line.split(":", 1)[1].split() for line in cpuinfo.splitlines() if line.startswith("flags")), [])
    return "Haswell" if {"avx2", "fma"} <= set(flags) else None


def _cpuinfo() -> str:
    try:
        with open("/proc/cpuinfo", encoding="ascii", errors="replace") as fh:
            return fh.read(1 << 20)
    except OSError:  # not Linux
        return ""


_core = blas_core(os.environ, os.uname().machine if hasattr(os, "uname") else "", _cpuinfo())
if _core:
    os.environ["OPENBLAS_CORETYPE"] = _core

EXIT_INPUT = 2
EXIT_NO_PATH = 3
EXIT_CONFIRMATION = 4  # with --strict: a confirmation verdict outside its prediction interval
TEXT_ROWS = 1000  # the most runs `rsm-tune design` prints as text
_MAX_SEED = 2 ** 63 - 1  # specfile.MAX_SEED, without importing pydantic to parse the command line


class _Parser(argparse.ArgumentParser):
    """argparse's parser, whose errors are one line and exit 2, and name the near miss of a mistyped word.

    ``commands`` (set by :func:`build_parser` on the top parser) are the subcommands' parsers: an
    unrecognized option is matched against the options of the command it was given to.
    """

    commands: dict | None = None

    def error(self, message):  # one line, exit 2, as for every other input error
        self.exit(EXIT_INPUT, f"error: {self.prog}: {_choice_hint(message)}\n")

    def parse_args(self, args=None, namespace=None):
        parsed, extras = self.parse_known_args(args, namespace)
        if extras:
            command = (self.commands or {}).get(getattr(parsed, "command", None), self)
            self.error(f"unrecognized arguments: {' '.join(extras)}{_option_hint(extras, command)}")
        return parsed


_INVALID_CHOICE = re.compile(r"invalid choice: (?P<value>.+?) \(choose from (?P<choices>.*)\)$")


def _literal(text: str, fallback):
    try:
        return ast.literal_eval(text)
    except (ValueError, SyntaxError):
        return fallback


def _choice_hint(message: str) -> str:
    """argparse's ``message``, its "(choose from ...)" turned into "(did you mean 'X'?)" when a choice is close.

    "argument command: " goes: the subcommand's destination is no word the user typed.
    """
    message = message.removeprefix("argument command: ")
    found = _INVALID_CHOICE.search(message)
    if not found:
        return message
    value = _literal(found["value"], found["value"])
    choices = _literal(f"[{found['choices']}]", found["choices"].split(", "))  # reprs in 3.11; else split
    near = difflib.get_close_matches(str(value), [str(c) for c in choices], n=1)
    if not near:
        return message
    return f"{message[:found.start()]}invalid choice: {found['value']} (did you mean {near[0]!r}?)"


def _option_hint(extras: list[str], parser: argparse.ArgumentParser) -> str:
    """`` (did you mean --X?)`` naming the options of ``parser`` closest to the unrecognized ones, or ``""``.

    Names are compared without their dashes, which would make ``--colour`` look like ``--out``.
    """
    options = {s.lstrip("-"): s for action in parser._actions for s in action.option_strings}
    near = []
    for extra in extras:
        if extra.startswith("-"):
            near += [options[m] for m in difflib.get_close_matches(extra.partition("=")[0].lstrip("-"), options, n=1)]
    return f" (did you mean {', '.join(dict.fromkeys(near))}?)" if near else ""


def _point(text: str, label: str, count: int = 3, shape: str = "X,Y,Z"):
    try:
        vals = [float(v) for v in text.split(",")]
    except ValueError:
        raise InputError(f"--{label}: expected {shape}, got {text!r}") from None
    if len(vals) != count:
        raise InputError(f"--{label}: expected {shape}, got {text!r}")
    return vals


#: options whose value may start with a minus sign (coordinates: Gazebo worlds are centred on the origin)
_SIGNED_OPTIONS = ("--start", "--goal", "--bounds", "--altitude", "--at")
_NEGATIVE = re.compile(r"^-[0-9.]")


def _attach_signed(argv: list[str]) -> list[str]:
    """``--start -3.2,1,1`` as ``--start=-3.2,1,1``: argparse takes a value that starts with a minus sign
    and is not a single number for an option."""
    out: list[str] = []
    i = 0
    while i < len(argv):
        if argv[i] in _SIGNED_OPTIONS and i + 1 < len(argv) and _NEGATIVE.match(argv[i + 1]):
            out.append(f"{argv[i]}={argv[i + 1]}")
            i += 2
        else:
            out.append(argv[i])
            i += 1
    return out


def _assignments(items, option: str, commas: bool = False) -> dict:
    """The NAME=VALUE items of a repeatable option; with ``commas`` an item may hold several, NAME=V,NAME=V."""
    out = {}
    for item in items or []:
        for part in item.split(",") if commas else [item]:
            name, sep, value = part.partition("=")
            if not sep or not name.strip():
                within = f" in {item!r}" if part != item else ""
                raise InputError(f"{option}: expected NAME=VALUE, got {part!r}{within}")
            out[name.strip()] = value.strip()
    return out


def _number(value: str):
    try:
        return float(value)
    except ValueError:
        return value


def _world_options(args) -> dict:
    """The workshop options of ``rsm-tune plan`` (those given) for :func:`planner.load_workshop`."""
    out: dict = {}
    if args.bounds:
        b = _point(args.bounds, "bounds", 6, "X0,Y0,Z0,X1,Y1,Z1")
        out["bounds"] = {"min": b[:3], "max": b[3:]}
    if args.altitude:
        out["altitude"] = dict(zip(("min", "max"), _point(args.altitude, "altitude", 2, "ZMIN,ZMAX")))
    if args.uav_radius is not None:
        out["uav"] = {"radius": args.uav_radius}
    if args.model_path:
        if any("\0" in m for m in args.model_path):
            raise InputError("--model-path: a folder name holds a NUL byte")
        out["model_path"] = [str(Path(m).resolve()) for m in args.model_path]
    if args.height is not None:
        out["height"] = args.height
    if args.speed is not None:
        out["speed_mps"] = args.speed
    return out


def _plan_params(args, planner, scheduled=None) -> tuple[str, dict]:
    """The method and parameters of ``rsm-tune plan``: the method is the one --params names (a categorical
    ``planner`` level, else ``provenance.fixed.method``), which an explicit --method must match, else
    --method, else apfa; a --param the method does not read is refused as an unknown name, and a tuned
    parameter it does not read (a categorical campaign's, tuned for another level) is said and ignored.
    With a schedule's gains for the flight (``scheduled``), those are the tuned parameters."""
    tuned = planner.load_params(args.params) if args.params else None
    if scheduled is not None:
        tuned = planner.Params(scheduled.params, scheduled.method or tuned.method,
                               "schedule" if scheduled.method else tuned.method_field, str(args.params))
    named = tuned.method if tuned is not None else None
    if args.method and named and args.method != named:
        raise InputError(f"--method {args.method}: {args.params} was tuned for {named} ({tuned.method_field}); "
                         f"give --method {named}, or leave --method out")
    method = args.method or named or "apfa"
    overrides = {k: _number(v) for k, v in _assignments(args.param, "--param").items()}
    if method not in planner.METHODS:
        return method, overrides  # planner.plan names the unknown method
    reads = planner.method_params(method)
    for name in overrides:
        if name in planner.PARAMS and name not in reads:
            raise InputError(f"--param: unknown parameter '{name}' for {method} (it reads: {', '.join(reads)})")
    for name in tuned or {}:
        if name not in reads:
            print(f"warning: {args.params}: params.{name}: {method} does not read it (ignored)", file=sys.stderr)
    return method, {**(tuned or {}), **overrides}


def cmd_plan(args) -> int:
    import planner

    start = _point(args.start, "start") if args.start else None
    goal = _point(args.goal, "goal") if args.goal else None
    if args.plot and (Path(args.plot).is_dir() or not Path(args.plot).parent.is_dir()):
        raise InputError(f"--plot: {args.plot} is a folder or lies in no existing folder; give a FILE.png path")
    ws = planner.load_workshop(args.workshop, **_world_options(args))
    if ws.flights is not None and start is None and goal is None:  # several flights (issue 40)
        from planner.multi import flights_command
        text, ok = flights_command(ws, args.multi, args.order, args.format, args.resolution)
        print(text)
        return 0 if ok else EXIT_NO_PATH
    scheduled = planner.schedule_lookup(args.params, (ws, start, goal)) if args.params else None
    method, params = _plan_params(args, planner, scheduled)
    if scheduled is not None:  # the flight's own gains from the file's schedule, said on stderr (stdout may be JSON)
        print(f"note: {args.params}: {scheduled.summary()}", file=sys.stderr)
    result = planner.plan(ws, start=start, goal=goal, method=method, params=params,
                          resolution=args.resolution)
    for warning in ws.warnings:  # after the plan: a refused flight is one error line
        print(f"warning: {warning}", file=sys.stderr)
    if args.format == "json":
        print(json.dumps({**result.to_dict(), "world": ws.describe(args.resolution)}, indent=1))
    else:
        print(result.summary())
    if args.plot and len(result.path) > 1:
        import matplotlib.pyplot as plt

        from planner.figures import paths_figure
        fig = paths_figure(ws, {planner.METHOD_LABELS[method]: result.path},
                           f"{planner.METHOD_LABELS[method]}: {result.status}")
        try:
            fig.savefig(args.plot, dpi=100)
        except OSError as exc:
            raise InputError(f"--plot: cannot write {args.plot} ({exc.strerror or exc})") from None
        finally:
            plt.close(fig)
    return 0 if result.ok else EXIT_NO_PATH


def _design_campaign(path):
    """A campaign file loaded to show its design (its target not imported), the design's warnings said."""
    from .specfile import require_file

    require_file(path)
    from .campaign import load_campaign

    c = load_campaign(path, check_target=False)
    for warning in c.design_warnings():
        print(f"warning: {warning}", file=sys.stderr)
    return c


def cmd_design(args) -> int:
    c = _design_campaign(args.campaign)
    from .aliases import alias_structure
    from .campaign import build_runs
    from .design import outside_levels

    runs = build_runs(c)
    cols = ["run_id", "std_order", "run_order"] + (["block"] if "block" in runs else []) + \
        ["replicate", "scenario", "point_type"] + c.factor_names + [f"{n}_coded" for n in c.factor_names]
    table = runs[cols]
    outside = outside_levels(runs, c.factors)
    d = c.spec.design
    aliases = None
    if d.type in ("fracfact", "pb"):
        base = c.base_design()
        aliases = alias_structure(base[[f"{n}_coded" for n in c.factor_names]].to_numpy(),
                                  [f.symbol for f in c.factors])
    if args.format == "csv":
        sys.stdout.write(table.drop(columns=["point_type"]).to_csv(index=False))
    elif args.format == "json":
        print(json.dumps({"campaign": c.name, "design": d.model_dump(mode="json"), "runs": table.to_dict("records"),
                          "outside_levels": outside, "aliases": aliases.to_dict() if aliases else None}, indent=1))
    else:
        print(f"{c.name}: {d.type} design{_augmented_words(d.augment)}, {len(runs)} runs "
              f"({c.spec.replicates} replicate(s), {max(1, len(c.scenarios))} scenario(s))")
        shown = table.head(TEXT_ROWS)  # pandas lays out 10^5 rows x 40 columns in seconds; csv and json give all
        print(shown.to_string(index=False, float_format=lambda v: f"{v:.6g}"))
        if len(table) > TEXT_ROWS:
            print(f"... and {len(table) - TEXT_ROWS:,} more runs (--format csv or json prints every run)")
        if outside:
            print(f"note: axial points lie outside [low, high] for {', '.join(outside)}")
        if aliases:
            symbols = ", ".join(f"{f.symbol} = {f.name}" for f in c.factors)
            print(f"{aliases.summary()}\n  ({symbols})")
    return 0


def _augmented_words(aug) -> str:
    if aug is None:
        return ""
    return " augmented into a CCD" if aug.to == "ccd" else f" augmented by {aug.runs} D-optimal runs"


def cmd_evaluate(args) -> int:
    c = _design_campaign(args.campaign)
    from .evaluation import evaluate_campaign

    result = evaluate_campaign(c)
    if args.format == "json":
        print(json.dumps({"campaign": c.name, **result.to_dict()}, indent=1))
    else:
        print(f"{c.name}: {c.spec.design.type} design\n{result.summary()}")
    return 0


def cmd_run(args) -> int:
    from .specfile import require_file

    require_file(args.campaign)
    from .workflow import run_campaign

    summary = run_campaign(args.campaign, out=args.out, executor=args.executor, workers=args.workers,
                           address=args.address, fresh=args.fresh, quiet=args.quiet, force=args.force,
                           default_sampler=DEFAULT_COMPARE_SAMPLER)
    print(json.dumps(summary.to_dict(), indent=1) if args.format == "json" else summary.summary())
    if summary.compared is False:  # held-out validation compared nothing: the tuned point's or the others' runs failed
        return EXIT_NO_PATH
    return EXIT_CONFIRMATION if args.strict and summary.confirmed is False else 0


#: analysis options that a campaign folder takes from its campaign file, refused there (exit 2)
CSV_ONLY = (("factor", "--factor"), ("block", "--block"))


def _analysis_changes(args):
    """The command's analysis options as one :class:`rsm_tune.analysisoptions.AnalysisChanges` (None where an
    option is not given: the campaign's value stands, else :class:`AnalysisOptions`' default)."""
    from .analysisoptions import AnalysisChanges

    values = {"model": args.model, "reduce": args.reduce, "alpha": args.alpha, "alpha_in": args.alpha_in,
              "alpha_out": args.alpha_out, "hierarchy": False if args.no_hierarchy else None,
              "conventions": args.conventions, "transforms": _assignments(args.transform, "--transform") or None,
              "scenarios": args.scenarios}
    try:
        return AnalysisChanges(**values)
    except InputError as exc:  # named by its field: say the option's name
        field, _, rest = str(exc).partition(": ")
        option = "--transform" if field == "transforms" else "--" + field.replace("_", "-")
        raise InputError(f"{option}: {rest}") from None


def _folder_changes(args, target: Path):
    """:func:`_analysis_changes` for a campaign folder, whose factors and blocks are its campaign's."""
    for attr, option in CSV_ONLY:
        if getattr(args, attr, None):
            raise InputError(f"{option}: {target} is a campaign folder, whose factors and blocks are its "
                             f"campaign file's; {option} is for a CSV file")
    return _analysis_changes(args)


def _csv_limit(value: str, name: str, side: str):
    if not value.strip():
        return None
    v = _number(value)
    if isinstance(v, str) or not math.isfinite(v):
        raise InputError(f"--factor {name}: {side} must be a finite number or empty (no limit), got {value!r}")
    return v


def _csv_factors(items) -> tuple[list, dict]:
    """A CSV's factors, ``--factor NAME[:LOW:HIGH[:MIN:MAX]]`` or ``--factor NAME=LEVEL1,LEVEL2,...``
    (categorical), and their hard limits ``{name: (MIN, MAX)}`` (actual units; an empty MIN or MAX is no
    limit)."""
    from .design import parse_factor_option

    factors, limits = [], {}
    for text in items or []:
        parts = text.split(":")
        if "=" not in text and len(parts) not in (1, 3, 5):
            raise InputError("--factor: expected NAME, NAME:LOW:HIGH, NAME:LOW:HIGH:MIN:MAX or "
                             f"NAME=LEVEL1,LEVEL2,..., got {text!r}")
        f = parse_factor_option(text if "=" in text else ":".join(parts[:3]))
        if f.name in [g.name for g in factors]:
            raise InputError(f"--factor {f.name}: given twice")
        factors.append(f)
        if len(parts) == 5 and not f.categorical:
            lo, hi = _csv_limit(parts[3], f.name, "MIN"), _csv_limit(parts[4], f.name, "MAX")
            if (lo is not None and lo > f.low) or (hi is not None and hi < f.high):
                raise InputError(f"--factor {f.name}: the hard limits [{parts[3]}, {parts[4]}] must hold LOW and "
                                 f"HIGH [{f.low:g}, {f.high:g}]")
            limits[f.name] = (lo, hi)
    return factors, limits


def _csv_region(region: str | None, analysis) -> dict:
    """:func:`rsm_tune.optimize.optimize`'s region keywords for ``--region`` on a CSV: ``cube`` [-1, 1] (coded),
    ``sphere`` of radius alpha or ``alpha`` the cube [-alpha, alpha], alpha the design's largest coded distance
    along a numeric factor (a CCD's axial distance; 1 for a factorial); a categorical factor's level is no
    coordinate of a sphere."""
    if region in (None, "cube"):
        return {}
    factors = next(iter(analysis.fits.values())).factors
    cats = [f.name for f in factors if f.categorical]
    if region == "sphere" and cats:
        raise InputError(f"--region sphere: the categorical factor {cats[0]} is no coordinate of a sphere; "
                         "give --region cube or alpha")
    numeric = [j for j, f in enumerate(factors) if not f.categorical]
    if not numeric:
        return {}
    alpha = max(float(abs(fit.coded_runs[:, numeric]).max()) for fit in analysis.fits.values())
    return {"radius": alpha} if region == "sphere" else {"cube": alpha}


def _limit_ranges(factors, limits: dict, half: float) -> dict:
    """``optimize``'s ``ranges`` (actual units) from hard limits: each side its limit, or the region's edge
    (``half`` coded units from the centre) where it has none."""
    by = {f.name: f for f in factors}
    return {k: (by[k].decode(-half) if lo is None else lo, by[k].decode(half) if hi is None else hi)
            for k, (lo, hi) in limits.items()}


def _goal_texts(args) -> dict:
    """Goal texts by response: ``--goals FILE.yaml``'s, then ``--goal NAME=TEXT``'s (which win)."""
    from .goals import goals_file, parse_goal

    texts = goals_file(args.goals) if args.goals else {}
    given = _assignments(args.goal, "--goal")
    for name, text in given.items():
        parse_goal(text, name)
    return {**texts, **given}


def _analyze_csv(args, target: Path):
    import pandas as pd

    from .specfile import require_file
    require_file(target, max_bytes=None)  # /dev/zero: pandas read it until memory ran out
    _refuse_campaign_file(target)
    factors = _csv_factors(args.factor)[0]
    if target.suffix.lower() in BENCHMARK_SUFFIXES:
        return _analyze_table(args, target, factors, _benchmark_table(target))
    try:
        header = [str(h).strip() for h in pd.read_csv(target, header=None, nrows=1, dtype=str).iloc[0]]
        df = pd.read_csv(target)
        text = [f.name for f in factors if f.categorical and f.name in df.columns]
        if text:  # a level is text as written ("1", "NA" and "None" too); only an empty cell is missing
            cells = pd.read_csv(target, usecols=text, dtype=str, keep_default_na=False)
            for name in text:
                df[name] = cells[name].str.strip().where(lambda c: c != "")
    except Exception as exc:  # noqa: BLE001 - any unreadable CSV is bad input
        raise InputError(f"{target}: not a readable CSV ({exc})") from None
    twice = sorted({h for h in header if header.count(h) > 1})
    if twice:  # pandas would rename the second 'x' to 'x.1', and a factor would read the first alone
        raise InputError(f"{target}: column '{twice[0]}' is named {header.count(twice[0])} times in the header; "
                         "name each column once")
    return _analyze_table(args, target, factors, df)


#: file endings read as an OMPL or MoveIt benchmark (a database, or a log through OMPL's parser)
BENCHMARK_SUFFIXES = (".db", ".sqlite", ".sqlite3", ".log")


def _benchmark_table(target: Path):
    from .benchmarkdb import read_benchmark_db, read_benchmark_log
    if target.suffix.lower() == ".log":
        return read_benchmark_log(target)
    return read_benchmark_db(target)


def _analyze_table(args, target: Path, factors, df):
    """The analysis of one table of runs (a CSV's, or a benchmark's): one row a run."""
    from .analysis import analyze_frame
    from .analysisoptions import AnalysisOptions
    if not args.factor or not args.response:
        raise InputError(f"{target}: give --factor and --response for a CSV file")
    if args.scenarios:
        raise InputError(f"--scenarios: {target} is a CSV file, one row a run; --scenarios is for a campaign "
                         "folder's flights")
    options = AnalysisOptions().updated(_analysis_changes(args))
    return analyze_frame(df, factors, args.response, options, block=args.block, source=str(target))


def _refuse_campaign_file(target: Path) -> None:
    """A YAML file given where a CSV or a campaign folder is wanted: say so, naming its output folder where the
    file says which (pandas would report a tokenising error over two lines)."""
    if target.suffix.lower() not in (".yaml", ".yml"):
        return
    from .paths import shown_path
    from .specfile import output_dir, read_yaml
    try:
        spec = read_yaml(target)
        where = f" ({shown_path(output_dir(target.parent, spec['output']))})" if isinstance(spec, dict) and \
            isinstance(spec.get("output"), str) else ""
    except InputError:
        where = ""
    raise InputError(f"{target}: a campaign file, not a CSV: give its output folder{where}, or a CSV of runs")


def cmd_analyze(args) -> int:
    from .analysis import analyze_campaign

    target = Path(args.data)
    if target.is_dir():
        from .campaign import load_stored_campaign
        from .reference import relative_frame
        from .store import Store
        changes = _folder_changes(args, target)
        c = load_stored_campaign(target)
        with Store(target) as store:
            frame = relative_frame(c, store)
        result = analyze_campaign(c, frame, changes)
    else:
        result = _analyze_csv(args, target)
    for w in result.warnings:
        print(f"warning: {w}", file=sys.stderr)
    if args.format == "json":
        print(json.dumps(result.to_dict(), indent=1))
    else:
        print(result.summary())
    return 0


def _int_assignments(items, option) -> dict:
    out = {}
    for k, v in _assignments(items, option).items():
        try:
            out[k] = int(v)
        except ValueError:
            raise InputError(f"{option} {k}: expected a whole number from 1 to 5, got {v!r}") from None
        if not 1 <= out[k] <= 5:
            raise InputError(f"{option} {k}: importance must be from 1 to 5, got {out[k]}")
    return out


def cmd_optimize(args) -> int:
    from .goals import Goal, parse_goal
    from .optimize import optimize

    goals = _goal_texts(args)
    importance = _int_assignments(args.importance, "--importance")
    target = Path(args.data)
    if target.is_dir():
        if args.region:
            raise InputError(f"--region: {target} is a campaign folder, which searches its design's region; "
                             "--region is for a CSV file")
        from .folders import optimize_folder
        result, notes = optimize_folder(target, goals=goals, importance=importance, starts=args.starts,
                                        seed=args.seed, force=args.force, analysis=_folder_changes(args, target))
        for note in notes:
            print(note, file=sys.stderr if args.format == "json" else sys.stdout)
    else:
        analysis = _analyze_csv(args, target)
        if not goals:
            raise InputError("--goal: give at least one goal, e.g. --goal y=max (or --goals FILE.yaml)")
        unknown = [k for k in list(goals) + list(importance) if k not in analysis.fits]
        if unknown:
            raise InputError(f"--goal: no model for response '{unknown[0]}' (responses: {', '.join(analysis.fits)})")
        gl = [Goal(k, **{"importance": importance.get(k, 3), **parse_goal(v, k)}) for k, v in goals.items()]
        factors, limits = _csv_factors(args.factor)
        region = _csv_region(args.region, analysis)
        ranges = _limit_ranges(factors, limits, region.get("radius") or region.get("cube") or 1.0)
        result = optimize(analysis.fits, gl, ranges=ranges or None, starts=args.starts if args.starts is not None
                          else 20, seed=args.seed or 0, **region)
    if args.format == "json":
        print(json.dumps(result.to_dict(), indent=1))
    else:
        print(result.summary())
    return 0


def cmd_predict(args) -> int:
    at = _assignments(args.at, "--at", commas=True)  # text: point_prediction reads a number or a level
    target = Path(args.data)
    if target.is_dir():
        from .folders import predict_folder
        result = predict_folder(target, at, _folder_changes(args, target))
    else:
        from .optimize import point_prediction
        result = point_prediction(_analyze_csv(args, target).fits, at)
    if result.outside:
        print("warning: the point lies outside the design region: the prediction is an extrapolation",
              file=sys.stderr)
    print(json.dumps(result.to_dict(), indent=1) if args.format == "json" else result.summary())
    return 0


def cmd_schedule(args) -> int:
    from .outputs import read_json
    from .schedule import Schedule

    at = _assignments(args.at, "--at", commas=True)
    folder = Path(args.folder)
    saved = folder / "optimum.json"
    if not folder.is_dir() or not saved.is_file():
        raise InputError(f"{folder}: no optimum.json (run `rsm-tune run` on a campaign with optimize.schedule)")
    data = read_json(saved).get("schedule")
    if not data:
        raise InputError(f"{saved}: no schedule (the campaign's optimize.schedule is off, or it has no features "
                         "model)")
    gains = Schedule.from_dict(data, str(saved)).lookup(at)
    for k, (given, used) in gains.clamped.items():
        print(f"note: {k} = {given:.6g} lies outside the schedule's grid: clamped to {used:.6g}", file=sys.stderr)
    print(json.dumps(gains.to_dict(), indent=1) if args.format == "json" else gains.summary())
    return 0


def cmd_confirm(args) -> int:
    from .folders import confirm_folder

    if not Path(args.folder).is_dir():
        raise InputError(f"{args.folder}: not a campaign output folder")
    result = confirm_folder(args.folder, runs=args.runs, executor=args.executor, workers=args.workers,
                            address=args.address, quiet=args.quiet)
    print(json.dumps(result.to_dict(), indent=1) if args.format == "json" else result.summary())
    return EXIT_CONFIRMATION if args.strict and not result.passed else 0


def cmd_validate(args) -> int:
    from .folders import validate_folder
    from .validation import validation_summary

    if not Path(args.folder).is_dir():
        raise InputError(f"{args.folder}: not a campaign output folder")
    data, notes = validate_folder(args.folder, executor=args.executor, workers=args.workers, address=args.address,
                                  quiet=args.quiet, force=args.force, default_sampler=DEFAULT_COMPARE_SAMPLER)
    for note in notes:
        print(note, file=sys.stderr if args.format == "json" else sys.stdout)
    print(json.dumps(data, indent=1) if args.format == "json" else validation_summary(data))
    return 0 if data.get("compared", True) else EXIT_NO_PATH


def cmd_report(args) -> int:
    from .folders import report_folder

    if not Path(args.folder).is_dir():
        raise InputError(f"{args.folder}: not a campaign output folder")
    formats = ("html", "md") if args.format == "both" else (args.format,)
    print(f"{args.folder}: {report_folder(args.folder, force=args.force, formats=formats)}")
    return 0


def _one_response(args, command: str) -> str:
    if not args.response or len(args.response) != 1:
        raise InputError(f"--response: {command} follows one response; give --response NAME once")
    return args.response[0]


def cmd_steepest(args) -> int:
    target = Path(args.data)
    response = _one_response(args, "steepest")
    opts = dict(steps=args.steps, step_size=args.step_size, by=args.by, canonical=args.canonical)
    if target.is_dir():
        from .sequential import steepest_folder
        result = steepest_folder(target, response, args.goal, run=args.run, executor=args.executor,
                                 workers=args.workers, address=args.address, quiet=args.quiet,
                                 analysis=_folder_changes(args, target), **opts)
    else:
        if args.run:
            raise InputError(f"--run: {target} is a CSV file; a path runs from a campaign output folder")
        from .steepest import steepest_path
        result = steepest_path(_analyze_csv(args, target).fits[response], args.goal,
                               limits=_csv_factors(args.factor)[1], **opts)
    print(json.dumps(result.to_dict(), indent=1) if args.format == "json" else result.summary())
    return 0


def cmd_augment(args) -> int:
    from .sequential import augment_folder

    if not Path(args.folder).is_dir():
        raise InputError(f"{args.folder}: not a campaign output folder")
    if args.optimal is None and (args.model or args.seed is not None):
        raise InputError(f"{'--model' if args.model else '--seed'}: belongs to --optimal N (D-optimal augmentation)")
    summary = augment_folder(args.folder, args.to, args.alpha, args.center, run=not args.no_run,
                             quiet=args.quiet, default_sampler=DEFAULT_COMPARE_SAMPLER, optimal=args.optimal,
                             model=args.model, seed=args.seed)
    print(json.dumps(summary.to_dict(), indent=1) if args.format == "json" else summary.summary())
    return 0


def cmd_recentre(args) -> int:
    from .sequential import recentre

    if not Path(args.folder).is_dir():
        raise InputError(f"{args.folder}: not a campaign output folder")
    out = recentre(args.folder, args.at, args.out, args.shrink, args.design)
    print(f"{out}: written (rsm-tune design {out} shows it; rsm-tune run {out} runs it)")
    return 0


#: The planner is the default subject of a comparison file that names no target or sampler (and the
#: default sampler of a campaign's random held-out scenarios).
DEFAULT_COMPARE_TARGET = "planner.adapter:evaluate"
DEFAULT_COMPARE_SAMPLER = "planner.adapter:random_scenarios"


def cmd_compare(args) -> int:
    from .specfile import require_file

    require_file(args.compare)
    from .study import run_study

    done = run_study(args.compare, out=args.out, executor=args.executor, workers=args.workers,
                     address=args.address, fresh=args.fresh, quiet=args.quiet, force=args.force,
                     default_target=DEFAULT_COMPARE_TARGET, default_sampler=DEFAULT_COMPARE_SAMPLER)
    print(json.dumps(done.to_dict(), indent=1) if args.format == "json" else done.summary())
    return 0 if done.result.get("compared", True) else EXIT_NO_PATH


def cmd_tuners(args) -> int:
    from .specfile import require_file

    require_file(args.tuners)
    from .tuning import run_tuners

    done = run_tuners(args.tuners, out=args.out, executor=args.executor, workers=args.workers,
                      address=args.address, quiet=args.quiet, force=args.force,
                      default_sampler=DEFAULT_COMPARE_SAMPLER)
    print(json.dumps(done.to_dict(), indent=1) if args.format == "json" else done.summary())
    return 0 if done.result["verdict"]["compared"] else EXIT_NO_PATH


def cmd_export(args) -> int:
    from .export import export_tuned, write_export

    done = export_tuned(args.tuned, args.to, method=args.method, name=args.name, at=args.at)
    for warning in done.warnings:
        print(f"warning: {warning}", file=sys.stderr)
    if args.output:
        print(f"{write_export(done, args.output, force=args.force)}: written ({args.to})", file=sys.stderr)
    else:
        print(done.text, end="")
    return 0


def _analysis_options(sp, campaign_defaults: bool = True) -> None:
    sp.add_argument("--factor", action="append", metavar="NAME[:LOW:HIGH[:MIN:MAX]]|NAME=LEVEL1,LEVEL2,...",
                    help="a factor column: NAME if already coded, NAME:LOW:HIGH in actual units, and a CSV's hard "
                         "limits MIN:MAX (either empty for none), kept by steepest, ridge and optimize; "
                         "NAME=LEVEL1,LEVEL2,... a categorical one (its levels, text, in the order given)")
    sp.add_argument("--response", action="append", metavar="NAME", help="a response column (repeatable)")
    sp.add_argument("--model", choices=["linear", "2fi", "quadratic", "cubic", "suggested"],
                    help="model order, or the fit summary's suggestion (default: the campaign's analysis section, "
                         "else quadratic)")
    sp.add_argument("--conventions", choices=["textbook", "design-expert"],
                    help="curvature test against pure error and predicted R2 over the total less the curvature SS "
                         "(textbook), or against the residual and over the whole total (design-expert); default: "
                         "the campaign's, else textbook")
    sp.add_argument("--reduce", choices=["none", "backward", "forward", "stepwise"],
                    help="term elimination by p-value (default: the campaign's, else none)")
    sp.add_argument("--alpha", type=float, help="significance level (default: the campaign's, else 0.05)")
    sp.add_argument("--alpha-in", type=float, help="p to enter in forward and stepwise selection (default: alpha)")
    sp.add_argument("--alpha-out", type=float, help="p to leave in backward and stepwise selection (default: alpha)")
    sp.add_argument("--no-hierarchy", action="store_true", help="allow non-hierarchical reduced models")
    sp.add_argument("--transform", action="append", metavar="NAME=T",
                    help="response transform: none, log, log10, sqrt, inverse, power:L")
    sp.add_argument("--block", metavar="COLUMN", help="a block column (fixed effect, not tested)")
    sp.add_argument("--scenarios", choices=["mean", "block", "all", "features"],
                    help="campaign folders: average scenarios per design point, block on them, keep each a row, or "
                         "keep each a row with the flights' features as noise variables (default: the campaign's "
                         "analysis.scenarios, else mean)")


def _executor_options(sp, fresh: bool = False) -> None:
    sp.add_argument("--executor", choices=["serial", "process", "dask"],
                    help="where runs execute (default: the file's executor section, else serial)")
    sp.add_argument("--workers", type=_count(1),
                    help="parallel workers for process and dask (default: the file's, else 2)")
    sp.add_argument("--address", help="dask scheduler address, tcp://host:port")
    if fresh:
        sp.add_argument("--fresh", action="store_true",
                        help="put the old store and outputs aside (in DIR/.superseded/TIME/) and start again")
    sp.add_argument("--quiet", action="store_true", help="no progress bar")


def _count(minimum: int, maximum: int = 10_000):
    """An argparse type: a whole number from ``minimum`` to ``maximum`` (bad values exit 2 before anything runs)."""
    def parse(text: str) -> int:
        try:
            value = int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"expected a whole number, got {text!r}") from None
        if not minimum <= value <= maximum:
            raise argparse.ArgumentTypeError(f"must be from {minimum} to {maximum:,}, got {value}")
        return value
    return parse


def _strict_option(sp) -> None:
    sp.add_argument("--strict", action="store_true",
                    help="exit 4 when a confirmation verdict lies outside its 95%% prediction interval")


def _force_option(sp) -> None:
    sp.add_argument("--force", action="store_true",
                    help="recompute every output, even those whose inputs did not change")


def build_parser() -> argparse.ArgumentParser:
    p = _Parser(prog="rsm-tune", description="Tune path planners by response surface methodology.",
                epilog=f"example: {EXAMPLES['run']}  (rsm-tune COMMAND --help for each command)")
    p.add_argument("--version", action="version", version=f"rsm-tune {__version__}")
    sub = p.add_subparsers(dest="command", parser_class=_Parser)
    p.commands = sub.choices
    _planning_commands(sub)
    _campaign_commands(sub)
    _folder_commands(sub)
    _sequential_commands(sub)
    _study_commands(sub)
    _export_commands(sub)
    for name, sp in sub.choices.items():
        sp.epilog = f"example: {EXAMPLES[name]}" + (f"  Exit 3: {EXITS[name]}." if name in EXITS else "")
        sp.formatter_class = _DefaultsFormatter
    return p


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


class _DefaultsFormatter(argparse.HelpFormatter):
    """Each option's help ends with its default, where it has one worth saying (not None or off)."""

    def _get_help_string(self, action):
        text = action.help or ""
        if action.default not in (None, False, argparse.SUPPRESS) and action.option_strings and \
                "default" not in text:
            text += " (default: %(default)s)"
        return text


def _planning_commands(sub) -> None:
    sp = sub.add_parser("plan", help="plan one path through a workshop, a Gazebo world, a mesh or a map")
    sp.add_argument("workshop", help="a workshop YAML file, a Gazebo world (.world, .sdf), a mesh (STL, OBJ, PLY, "
                                     "DAE, GLB) or a ROS occupancy map (its YAML)")
    sp.add_argument("--method",
                    help="apfa | astar | apf; with the ompl extra also rrtconnect | rrtstar | informedrrtstar | "
                         "prmstar | bitstar (default: the one --params was tuned for, else apfa)")
    sp.add_argument("--start", help="X,Y,Z in metres (default: the workshop's)")
    sp.add_argument("--goal", help="X,Y,Z in metres (default: the workshop's)")
    sp.add_argument("--param", action="append", metavar="NAME=VALUE", help="a planner parameter (repeatable)")
    sp.add_argument("--params", metavar="FILE.yaml", help="a tuned-parameter file {params: {...}}")
    sp.add_argument("--resolution", type=float, help="grid resolution in metres")
    sp.add_argument("--bounds", metavar="X0,Y0,Z0,X1,Y1,Z1",
                    help="the box to plan in; geometry outside it is ignored (default: the workshop's, or the "
                         "extent of the geometry)")
    sp.add_argument("--altitude", metavar="ZMIN,ZMAX", help="the altitude band (default: the workshop's, or the "
                                                           "floor to the ceiling less the UAV radius)")
    sp.add_argument("--uav-radius", type=float, help="the UAV's radius in metres (default: the workshop's, or 0.3)")
    sp.add_argument("--model-path", action="append", metavar="FOLDER",
                    help="a folder of Gazebo models (repeatable; also GAZEBO_MODEL_PATH, GZ_SIM_RESOURCE_PATH)")
    sp.add_argument("--height", type=float, help="an occupancy map's obstacle height in metres (default 2)")
    sp.add_argument("--speed", type=float, help="the flight's speed in m/s (default: the workshop's speed_mps, or 1)")
    sp.add_argument("--multi", choices=["prioritised", "cbs"],
                    help="a workshop's several flights: prioritised planning (default) or CBS")
    sp.add_argument("--order", metavar="I,J,...",
                    help="prioritised planning's order of the flights (default: as listed)")
    sp.add_argument("--format", choices=["text", "json"], default="text", help="output format")
    sp.add_argument("--plot", metavar="FILE.png", help="write a 3D figure of the path")
    sp.set_defaults(func=cmd_plan)


def _campaign_commands(sub) -> None:
    sp = sub.add_parser("design", help="print a campaign's design without running anything")
    sp.add_argument("campaign", help="campaign YAML file")
    sp.add_argument("--format", choices=["table", "csv", "json"], default="table", help="output format")
    sp.set_defaults(func=cmd_design)

    sp = sub.add_parser("evaluate", help="evaluate a campaign's design before it runs: df, leverage, VIF, power, "
                                         "efficiencies, the fraction of design space")
    sp.add_argument("campaign", help="campaign YAML file")
    sp.add_argument("--format", choices=["text", "json"], default="text", help="output format")
    sp.set_defaults(func=cmd_evaluate)

    sp = sub.add_parser("run", help="run a campaign (resumable), then analyse, optimise and report")
    sp.add_argument("campaign", help="campaign YAML file")
    sp.add_argument("--out", help="output folder (default: the campaign's output)")
    _executor_options(sp, fresh=True)
    _force_option(sp)
    _strict_option(sp)
    sp.add_argument("--format", choices=["text", "json"], default="text", help="output format")
    sp.set_defaults(func=cmd_run)


def _folder_commands(sub) -> None:
    sp = sub.add_parser("analyze", help="fit response-surface models to a CSV or a campaign folder")
    sp.add_argument("data", help="DATA.csv or a campaign output folder")
    _analysis_options(sp)
    sp.add_argument("--format", choices=["text", "json"], default="text", help="output format")
    sp.set_defaults(func=cmd_analyze)

    sp = sub.add_parser("optimize", help="desirability optimisation of the fitted models")
    sp.add_argument("data", help="a campaign output folder or DATA.csv")
    _analysis_options(sp)
    sp.add_argument("--goal", action="append", metavar="NAME=GOAL",
                    help="min, max, target:V or range:LO:HI, then any of :low=L :high=H :weight=W :importance=R "
                         "(e.g. y=max:low=70:high=85:weight=1:importance=3); repeatable")
    sp.add_argument("--goals", metavar="FILE.yaml",
                    help="goals by response, each a goal's text or a mapping {goal, low, high, target, weight, "
                         "importance}; --goal wins for its response")
    sp.add_argument("--region", choices=["cube", "sphere", "alpha"],
                    help="a CSV's search region (coded): cube [-1, 1] (default), sphere of radius alpha or the cube "
                         "[-alpha, alpha], alpha the design's largest coded distance along a factor (a CCD's axial)")
    sp.add_argument("--importance", action="append", metavar="NAME=1..5",
                    help="a goal's weight in the overall desirability, 1 (least) to 5 (most) (default: 3)")
    sp.add_argument("--starts", type=_count(0), help="random starts besides the design points (default 20)")
    sp.add_argument("--seed", type=_count(0, _MAX_SEED),
                    help="seed of the random starts (default: the campaign's, else 0)")
    _force_option(sp)
    sp.add_argument("--format", choices=["text", "json"], default="text", help="output format")
    sp.set_defaults(func=cmd_optimize)

    sp = sub.add_parser("predict", help="the models' predictions with 95%% CI and PI at one setting")
    sp.add_argument("data", help="a campaign output folder or DATA.csv")
    _analysis_options(sp)
    sp.add_argument("--at", action="append", metavar="NAME=V[,NAME=V...]",
                    help="factors' values in actual units (one for each; repeatable)")
    sp.add_argument("--format", choices=["text", "json"], default="text", help="output format")
    sp.set_defaults(func=cmd_predict)

    sp = sub.add_parser("schedule", help="a flight's gains from a campaign's gain schedule (optimize.schedule)")
    sp.add_argument("folder", help="a campaign output folder")
    sp.add_argument("--at", action="append", metavar="NAME=V[,NAME=V...]",
                    help="the flight's features (one for each of the schedule's; repeatable)")
    sp.add_argument("--format", choices=["text", "json"], default="text", help="output format")
    sp.set_defaults(func=cmd_schedule)

    sp = sub.add_parser("confirm", help="confirmation runs at a campaign's optimum")
    sp.add_argument("folder", help="a campaign output folder")
    sp.add_argument("--runs", type=_count(1), help="number of confirmation runs (default: the campaign's, or 3)")
    _executor_options(sp)
    _strict_option(sp)
    sp.add_argument("--format", choices=["text", "json"], default="text", help="output format")
    sp.set_defaults(func=cmd_confirm)

    sp = sub.add_parser("validate", help="plan the tuned point, the defaults and the baselines on held-out flights")
    sp.add_argument("folder", help="a campaign output folder whose campaign has a validation section")
    _executor_options(sp)
    _force_option(sp)
    sp.add_argument("--format", choices=["text", "json"], default="text", help="output format")
    sp.set_defaults(func=cmd_validate)

    sp = sub.add_parser("report", help="write report.html and report.md for a campaign folder")
    sp.add_argument("folder", help="a campaign output folder")
    sp.add_argument("--format", choices=["html", "md", "both"], default="both", help="which report to write")
    _force_option(sp)
    sp.set_defaults(func=cmd_report)


def _sequential_commands(sub) -> None:
    sp = sub.add_parser("steepest", help="the path of steepest ascent or descent (ridge analysis for a "
                                         "second-order model), and running it")
    sp.add_argument("data", help="DATA.csv or a campaign output folder")
    _analysis_options(sp)
    sp.add_argument("--goal", choices=["max", "min"], required=True, help="ascent (max) or descent (min)")
    sp.add_argument("--steps", type=_count(1, 1000), default=10, help="steps beyond the design centre")
    sp.add_argument("--step-size", type=float, default=1.0, help="coded units per step (see --by)")
    sp.add_argument("--by", choices=["largest", "distance"], default="largest",
                    help="largest: the largest effect's factor moves D per step; distance: D of Euclidean distance")
    sp.add_argument("--canonical", type=_count(1, 1000), metavar="K",
                    help="R rsm's canonical path instead: from the stationary point (rsm's near-stationary point on "
                         "a ridge) along eigenvector K (1-based, in the order of the eigenvalues, ascending)")
    sp.add_argument("--run", action="store_true", help="run the path (a campaign folder) until it stops improving")
    _executor_options(sp)
    sp.add_argument("--format", choices=["text", "json"], default="text", help="output format")
    sp.set_defaults(func=cmd_steepest)

    sp = sub.add_parser("augment", help="augment a two-level factorial campaign into a CCD, or any design by N "
                                        "D-optimal runs (block 2)")
    sp.add_argument("folder", help="a campaign output folder (of a two-level factorial design, for --to ccd)")
    sp.add_argument("--to", choices=["ccd"], default="ccd", help="the design to augment into")
    sp.add_argument("--optimal", type=_count(1, 10_000), metavar="N",
                    help="add N runs chosen D-optimally given the runs already made, over the design region "
                         "(its constraints; discrete factors on their allowed values), instead of a CCD block")
    sp.add_argument("--model", choices=["linear", "2fi", "quadratic", "cubic"],
                    help="--optimal: the model the runs are chosen for (default quadratic, or the campaign's cubic)")
    sp.add_argument("--seed", type=_count(0, _MAX_SEED),
                    help="--optimal: seed of the exchange's starts (default: the design's)")
    sp.add_argument("--alpha", type=_number, default="rotatable",
                    help="rotatable, orthogonal, spherical, face, practical or a number")
    sp.add_argument("--center", type=_count(0, 1000), default=2, help="centre runs in block 2")
    sp.add_argument("--no-run", action="store_true", help="record the new block without running it")
    sp.add_argument("--quiet", action="store_true", help="no progress bar")
    sp.add_argument("--format", choices=["text", "json"], default="text", help="output format")
    sp.set_defaults(func=cmd_augment)

    sp = sub.add_parser("recentre", help="write a new campaign file centred on a better region")
    sp.add_argument("folder", help="a campaign output folder")
    sp.add_argument("--at", required=True, metavar="optimum|best-path|X=V,...", help="the new centre")
    sp.add_argument("--shrink", type=float, default=1.0, help="scale the factors' half-ranges by F")
    sp.add_argument("--design", choices=["ccd", "bbd", "factorial", "fracfact", "pb"],
                    help="a new design type (default: the folder's)")
    sp.add_argument("--out", required=True, metavar="NEW.yaml", help="the campaign file to write")
    sp.set_defaults(func=cmd_recentre)


def _study_commands(sub) -> None:
    sp = sub.add_parser("compare", help="compare planners (arms x scenarios x replicates) with ANOVA and Tukey HSD")
    sp.add_argument("compare", help="comparison YAML file")
    sp.add_argument("--out", help="output folder (default: the file's output)")
    _executor_options(sp, fresh=True)
    _force_option(sp)
    sp.add_argument("--format", choices=["text", "json"], default="text", help="output format")
    sp.set_defaults(func=cmd_compare)

    sp = sub.add_parser("tuners", help="tuners (rsm, random, lhs-gp, tpe, defaults) at an equal budget, "
                                       "judged on held-out flights")
    sp.add_argument("tuners", help="tuners YAML file")
    sp.add_argument("--out", help="output folder (default: the file's output)")
    _executor_options(sp)
    _force_option(sp)
    sp.add_argument("--format", choices=["text", "json"], default="text", help="output format")
    sp.set_defaults(func=cmd_tuners)


def _export_commands(sub) -> None:
    sp = sub.add_parser("export", help="a tuned.yaml as a MoveIt planner configuration, ROS 2 parameters or JSON")
    sp.add_argument("tuned", metavar="TUNED.yaml", help="a tuned-parameter file (DIR/tuned.yaml)")
    sp.add_argument("--to", required=True, metavar="moveit|ros2|json",
                    help="moveit: an ompl_planning.yaml planner_configs entry (OMPL methods); ros2: a parameters "
                         "file; json: the parameters and their provenance")
    sp.add_argument("--method", help="the planner's method, e.g. rrtstar (default: the one tuned.yaml records)")
    sp.add_argument("--name", help="moveit: the planner configuration's name (default: e.g. RRTstarTuned); "
                                   "ros2: the node's, as it runs (required)")
    sp.add_argument("--at", metavar="FEATURE=VALUE,...", help="a tuned file with a gain schedule: export the gains "
                                                                "of this flight class (e.g. distance_m=12,clutter=0.3)")
    sp.add_argument("-o", "--output", metavar="FILE", help="write FILE instead of printing (never over a file)")
    sp.add_argument("--force", action="store_true", help="with --output: replace an existing FILE")
    sp.set_defaults(func=cmd_export)


def _is_input_error(exc: BaseException) -> bool:
    """An input error of either package (the planner's is checked only if it was imported)."""
    planner_errors = sys.modules.get("planner.errors")
    return isinstance(exc, InputError) or (
        planner_errors is not None and isinstance(exc, planner_errors.PlanInputError))


class Interrupted(KeyboardInterrupt):
    """SIGTERM, turned into an exception so that locks are released and workers stopped on the way out."""


def _on_sigterm(signum, frame):
    raise Interrupted()


def main(argv=None) -> int:
    """Entry point of the ``rsm-tune`` console script."""
    parser = build_parser()
    args = parser.parse_args(_attach_signed([str(a) for a in (sys.argv[1:] if argv is None else argv)]))
    if args.command is None:  # bare `rsm-tune`: the help, on stderr, as for any other incomplete command
        parser.print_help(sys.stderr)
        return EXIT_INPUT
    import signal
    previous = signal.signal(signal.SIGTERM, _on_sigterm)
    try:
        code = args.func(args)
    except BrokenPipeError:
        return 0
    except KeyboardInterrupt as exc:
        sig = "SIGTERM" if isinstance(exc, Interrupted) else "Ctrl-C"
        stored = getattr(exc, "stored", None)  # (finished, total) of the store, set by the runner
        runs = f"{stored[0]} of {stored[1]} runs stored" if stored else "finished runs are stored"
        print(f"error: interrupted ({sig}): {runs}; run the same command again to resume", file=sys.stderr)
        return 143 if isinstance(exc, Interrupted) else 130
    except Exception as exc:
        if not _is_input_error(exc):
            raise
        print(f"error: {exc}", file=sys.stderr)
        return EXIT_INPUT
    finally:
        signal.signal(signal.SIGTERM, previous)
    sys.stdout.flush()
    return code


def run() -> None:
    """Console-script wrapper: exit with :func:`main`'s code (interrupted, without the teardown's collections)."""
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


if __name__ == "__main__":
    run()
