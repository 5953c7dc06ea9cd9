"""The house rules, checked on the source: layers that read straight down, short functions, the package
boundary, and a public API that exports what its functions return."""
import ast
import importlib
import inspect
import re
from pathlib import Path

import rsm_tune

ROOT = Path(__file__).resolve().parents[1]
PKG = ROOT / "src" / "rsm_tune"
PLANNER = ROOT / "planner"

#: deferred imports of rsm_tune's own modules, each with its reason in a comment on the line
DEFERRED_ALLOWED = {"steps.py", "study.py", "tuning.py", "figuretasks.py"}
MAX_FUNCTION_LINES = 80


def _modules(folder: Path, package: str) -> dict[str, Path]:
    out = {}
    for path in sorted(folder.rglob("*.py")):
        rel = path.relative_to(folder).with_suffix("")
        parts = [p for p in rel.parts if p != "__init__"]
        out[".".join([package, *parts])] = path
    return out


def _imports(path: Path, module: str, top_level: bool):
    """(line, imported module) of each import in ``path``: at module level, or inside functions."""
    tree = ast.parse(path.read_text())
    package = module if path.name == "__init__.py" else module.rpartition(".")[0]
    body_nodes = set(map(id, tree.body))
    for node in ast.walk(tree):
        if not isinstance(node, (ast.Import, ast.ImportFrom)):
            continue
        if (id(node) in body_nodes) != top_level:
            continue
        if isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")[: len(package.split(".")) - node.level + 1]
                name = ".".join(base + ([node.module] if node.module else []))
            else:
                name = node.module
            yield node.lineno, name, [a.name for a in node.names]
        else:
            for a in node.names:
                yield node.lineno, a.name, []


def _graph() -> dict[str, set[str]]:
    mods = _modules(PKG, "rsm_tune")
    graph = {}
    for mod, path in mods.items():
        deps = set()
        for _, name, names in _imports(path, mod, top_level=True):
            for cand in [f"{name}.{n}" for n in names] + [name]:
                if cand in mods and cand != mod:
                    deps.add(cand)
                    break
        graph[mod] = deps
    return graph


def test_no_import_cycle_between_modules():
    graph = _graph()
    state: dict[str, int] = {}

    def visit(m, trail):
        state[m] = 1
        for d in graph[m]:
            if d == "rsm_tune":  # the package's own lazy exports
                continue
            assert state.get(d) != 1, f"import cycle: {' -> '.join(trail + [m, d])}"
            if d not in state:
                visit(d, trail + [m])
        state[m] = 2

    for m in graph:
        if m not in state:
            visit(m, [])
    # and the layers named in docs/layout.md read straight down
    assert "rsm_tune.analysis" in graph["rsm_tune.stepcontext"]
    assert "rsm_tune.stepcontext" not in graph["rsm_tune.analysis"]
    assert "rsm_tune.steps" in graph["rsm_tune.workflow"] and "rsm_tune.workflow" not in graph["rsm_tune.steps"]
    loop = {"rsm_tune.workflow", "rsm_tune.steps", "rsm_tune.stepcontext"}  # the run, its steps and their context
    above = {"rsm_tune.folders", "rsm_tune.sequential"}  # the loop's steps serve the folder commands
    assert not any(d in loop for m, ds in graph.items() for d in ds
                   if m not in above | loop and not _in_cli(m))
    # and nothing below the command line imports it
    assert not any(_in_cli(d) for m, ds in graph.items() for d in ds if not _in_cli(m))


def _in_cli(module: str) -> bool:
    return module == "rsm_tune.cli" or module.startswith("rsm_tune.cli.")


def test_deferred_imports_are_few_and_say_why():
    found = []
    for mod, path in _modules(PKG, "rsm_tune").items():
        lines = path.read_text().splitlines()
        for lineno, name, _ in _imports(path, mod, top_level=False):
            if name and name.startswith("rsm_tune"):
                if not _in_cli(mod):  # the command line defers everything, to keep --help fast
                    found.append((path.name, lineno))
                    assert path.name in DEFERRED_ALLOWED, f"{path.name}:{lineno} defers an import of {name}"
                    assert "#" in lines[lineno - 1], f"{path.name}:{lineno}: a deferred import without its reason"
    assert len(found) <= 5


def test_the_two_packages_never_import_each_other():
    for mod, path in _modules(PKG, "rsm_tune").items():
        if _in_cli(mod):  # the command line, where the two meet
            continue
        for top in (True, False):
            for lineno, name, _ in _imports(path, mod, top):
                assert not (name or "").startswith("planner"), f"{path}:{lineno} imports {name}"
    for mod, path in _modules(PLANNER, "planner").items():
        for top in (True, False):
            for lineno, name, _ in _imports(path, mod, top):
                assert not (name or "").startswith("rsm_tune"), f"{path}:{lineno} imports {name}"


def _is_kernel(node) -> bool:
    return any("njit" in ast.unparse(d) or "jit" in ast.unparse(d) for d in node.decorator_list)


def test_no_long_functions_outside_the_numba_kernels():
    long = []
    for folder in (PKG, PLANNER):
        for path in folder.rglob("*.py"):
            for node in ast.walk(ast.parse(path.read_text())):
                if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)) and not _is_kernel(node):
                    n = node.end_lineno - node.lineno + 1
                    if n > MAX_FUNCTION_LINES:
                        long.append(f"{path.name}:{node.name} ({n} lines)")
    assert not long, long


#: planner's modules hold at most this many lines (issue 37: world.py had 1,599, workshop.py 898, and the
#: numba kernels' search.py 478 and sampling.py 529 before segments.py and gridkernels.py took their parts)
MAX_PLANNER_MODULE_LINES = 400


def test_planner_modules_are_small():
    """issue 37, smaller rooms: planner/world.py is the package planner/worlds/ (a module a format) and
    planner/workshop.py the model beside workshopspec.py, obstacles.py and voxelgrid.py, none over 400 lines."""
    long = [f"{path.relative_to(PLANNER)} ({n} lines)" for path in sorted(PLANNER.rglob("*.py"))
            if (n := len(path.read_text().splitlines())) > MAX_PLANNER_MODULE_LINES]
    assert not long, long
    assert not (PLANNER / "world.py").exists() and (PLANNER / "worlds" / "__init__.py").is_file()


def test_every_package_is_in_the_wheel():
    """pyproject.toml lists its packages by name: a new subpackage (planner/worlds/) left out of the list
    would be missing from an installed wheel though every test from the checkout passes."""
    import tomllib

    listed = set(tomllib.loads((ROOT / "pyproject.toml").read_text())["tool"]["setuptools"]["packages"])
    found = {".".join(init.parent.relative_to(base).parts)
             for base, folder in ((ROOT / "src", PKG), (ROOT, PLANNER)) for init in folder.rglob("__init__.py")
             if "templates" not in init.parts}
    assert found <= listed, sorted(found - listed)


def test_the_public_api_exports_what_its_functions_return():
    exported = set(rsm_tune.__all__)
    for name in rsm_tune.__all__:
        obj = getattr(rsm_tune, name)
        if not inspect.isfunction(obj):
            continue
        ret = inspect.signature(obj).return_annotation
        text = ret if isinstance(ret, str) else getattr(ret, "__name__", str(ret))
        for word in re.findall(r"[A-Z][A-Za-z]+", text):
            module = importlib.import_module(obj.__module__)
            if hasattr(module, word) and inspect.isclass(getattr(module, word)) and \
                    getattr(module, word).__module__.startswith("rsm_tune"):
                assert word in exported, f"{name}() returns {word}, which rsm_tune does not export"
    # and every name the package lists resolves
    for name in rsm_tune.__all__:
        assert getattr(rsm_tune, name) is not None


def test_the_layout_page_names_every_module():
    """issue 38: docs/layout.md (the README's "Layout" until the docs became a site) names each module of
    both packages by its file name, so that a new module cannot be left out of the layers it lists."""
    text = (ROOT / "docs" / "layout.md").read_text()
    names = {path.name for folder in (PKG, PLANNER) for path in folder.rglob("*.py") if path.name != "__init__.py"}
    assert names and not sorted(n for n in names if not re.search(rf"(?<![\w.]){re.escape(n)}\b", text))


#: packages split into parts by what they do, and the most lines one of their modules may have (issue 37)
#: rsm_tune's modules hold at most this many lines, the command line's at most CLI_MODULE_LINES (issue 37:
#: cli.py had 1,020 lines, optimize.py 850, workflow.py 758, model.py 708, report/plots.py 704)
MAX_MODULE_LINES, CLI_MODULE_LINES = 400, 300


def test_every_module_is_small():
    """issue 37, smaller rooms: no module of rsm_tune over 400 lines, none of its command line over 300."""
    long = [f"{path.relative_to(PKG)} ({n} lines)" for path in sorted(PKG.rglob("*.py"))
            if (n := len(path.read_text().splitlines()))
            > (CLI_MODULE_LINES if path.parent.name == "cli" else MAX_MODULE_LINES)]
    assert not long, long


MAX_PART_LINES = {"store": 250}


def test_the_split_rooms_stay_small():
    """issue 37, smaller rooms: the run store is a package of parts, none over 250 lines."""
    for package, most in MAX_PART_LINES.items():
        parts = sorted((PKG / package).glob("*.py"))
        assert len(parts) > 1, f"rsm_tune.{package} is not split into parts"
        long = [f"{p.name} ({n} lines)" for p in parts if (n := len(p.read_text().splitlines())) > most]
        assert not long, f"rsm_tune.{package}: {long}"


#: the loops layer and above: the modules that hold a loaded campaign (:class:`rsm_tune.campaign.Campaign`) and
#: its runtime (:class:`rsm_tune.runtime.Runtime`); campaign.py itself (and campaignfolder.py, which opens one
#: against its output folder) and the package's lazy exports
LOOPS = {"rsm_tune.campaign", "rsm_tune.campaignfolder", "rsm_tune.runtime", "rsm_tune.workflow", "rsm_tune.steps",
         "rsm_tune.stepcontext", "rsm_tune.folders", "rsm_tune.sequential",
         "rsm_tune.tables", "rsm_tune.preview", "rsm_tune.study", "rsm_tune.tuning", "rsm_tune"}
#: the names a campaign is handed down by (a tuner's problem holds it as ``problem.campaign``)
CAMPAIGN_NAMES = {"campaign", "c", "spec"}


def _campaign_methods() -> set[str]:
    """The methods of :class:`rsm_tune.campaign.Campaign` (its properties are plain fields of the frozen spec)."""
    tree = ast.parse((PKG / "campaign.py").read_text())
    cls = next(n for n in tree.body if isinstance(n, ast.ClassDef) and n.name == "Campaign")
    return {n.name for n in cls.body if isinstance(n, ast.FunctionDef) and not n.name.startswith("__")
            and not any(ast.unparse(d) in ("property", "cached_property") for d in n.decorator_list)}


def _held_campaign(node) -> bool:
    """Whether ``node`` names a campaign handed down: ``campaign``, ``c``, ``spec`` or ``x.campaign``."""
    return (isinstance(node, ast.Name) and node.id in CAMPAIGN_NAMES) or \
        (isinstance(node, ast.Attribute) and node.attr == "campaign")


def test_nothing_below_the_loops_calls_back_into_the_campaign():
    """issue 37, a campaign spec handed down: below the loops layer no module imports rsm_tune.campaign or
    calls a method of the campaign it was handed (design, seeded, flight_features, import_target, ...); they
    read the frozen spec's fields (rsm_tune.frozen) and call what the loops hand them (rsm_tune.runtime)."""
    methods = _campaign_methods()
    assert {"design", "seeded", "flight_features", "import_target", "content_hash"} <= methods
    found = []
    for mod, path in _modules(PKG, "rsm_tune").items():
        if mod in LOOPS or _in_cli(mod):
            continue
        for top in (True, False):
            for lineno, name, names in _imports(path, mod, top):
                if name == "rsm_tune.campaign" or (name == "rsm_tune" and "campaign" in names):
                    found.append(f"{path.relative_to(PKG)}:{lineno} imports rsm_tune.campaign")
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.Call) and isinstance(node.func, ast.Attribute) and \
                    node.func.attr in methods and _held_campaign(node.func.value):
                found.append(f"{path.relative_to(PKG)}:{node.lineno} calls {ast.unparse(node.func)}()")
    assert not found, found


#: the functions whose results crossed a module boundary as dicts whose keys only their writer knew (issue 37,
#: typed results), and the readers of the files the report reads back: each returns a frozen dataclass
TYPED_RESULTS = {"rsm_tune.pairedtests": ("paired_test", "paired_effect", "tost_paired"),
                 "rsm_tune.transforms": ("box_cox",), "rsm_tune.tunerresult": ("method_entry",),
                 "rsm_tune.storedanalysis": ("stored_analysis",),
                 "rsm_tune.validationresult": ("validation_result", "HeldoutTest.from_dict"),
                 "rsm_tune.verdicts": ("model_trust", "optimum_verdict"),
                 "rsm_tune.flightlimits": ("count_held", "FlightLimit.report"),
                 "rsm_tune.store.writing": ("Writing.note_death",), "rsm_tune.confirm": ("Confirmation.from_dict",),
                 "rsm_tune.steepest": ("SteepestPath.from_dict",),
                 "rsm_tune.evaluation": ("DesignEvaluation.from_dict",),
                 "rsm_tune.store.failed": ("every_run_failed", "AllFailed.from_dict"),
                 "rsm_tune.tuning": ("_failure",)}


def test_the_results_are_typed_not_dicts():
    """issue 37, no result dict crossing a module boundary: the functions above are annotated to return frozen
    dataclasses with summary() and to_dict() (None aside), and the paired test, called, gives one."""
    import dataclasses
    import types
    import typing

    import numpy as np

    for module, names in TYPED_RESULTS.items():
        mod = importlib.import_module(module)
        for name in names:  # a function, or Class.method
            owner, _, attr = name.rpartition(".")
            ret = typing.get_type_hints(getattr(getattr(mod, owner) if owner else mod, attr))["return"]
            kinds = [k for k in (typing.get_args(ret) if isinstance(ret, types.UnionType) else (ret,))
                     if k is not type(None)]
            assert kinds, f"{module}.{name} has no return annotation"
            for k in kinds:
                assert dataclasses.is_dataclass(k) and k.__dataclass_params__.frozen, f"{module}.{name} -> {k}"
                assert callable(getattr(k, "summary", None)) and callable(getattr(k, "to_dict", None)), k
    from rsm_tune.pairedtests import paired_test

    got = paired_test(np.array([1.0, 2.0, 4.0]), np.array([1.5, 2.2, 3.1]))
    assert dataclasses.is_dataclass(got) and not isinstance(got, dict)
    from rsm_tune.flightlimits import count_held

    held = count_held([0.2, 0.7, np.nan], 0.5, None)  # 0.7 alone keeps >= 0.5; the failed flight breaks it
    assert dataclasses.is_dataclass(held) and (held.held, held.of) == (1, 3)
