import contextlib
import io
import os
import shutil
import subprocess
import sys
import traceback
from pathlib import Path

# One BLAS thread per process: the suite already runs a process per core (xdist), and OpenBLAS's own threads
# on top of them spin against each other (a 150-column rank test took 20 s instead of 2 s).  Set before numpy
# is imported here or in the workers, which inherit the environment, as do the console scripts the tests start.
for _var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

# and the CLI's pins (OpenBLAS's kernels, numpy's loops: the same digits on every machine), which act only before
# numpy loads: the tests run the CLI in this process, as the console script runs it in its own
import rsm_tune.cli  # noqa: E402,F401,I001
import pytest  # noqa: E402
import yaml  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
EXPERIMENTS = ROOT / "experiments"


def pytest_configure(config):
    """Compile the planners' numba kernels once, in the controller, before the workers start.

    The kernels are cached on disk (``cache=True``); without this each xdist worker would compile
    them at once on a fresh clone, each paying several seconds of the same work.
    """
    config.addinivalue_line("markers", "figures: the test looks at a campaign report's figures (drawn for it "
                                       "alone; every other test's campaigns skip them, see _figures_off)")
    if hasattr(config, "workerinput"):  # an xdist worker: the controller has warmed the cache
        return
    import importlib.util

    import planner

    methods = ["astar", "apf", "apfa"] + (["rrtconnect"] if importlib.util.find_spec("ompl") else [])
    for method in methods:
        planner.plan(EXPERIMENTS / "workshop.yaml", method=method)
    # and the kernels only a mesh's triangles use (the distance band, its propagation, the inside test)
    from planner.obstacles import Mesh
    from planner.voxelgrid import grid
    from planner.workshop import Workshop
    from planner.worlds import box_triangles

    mesh = Mesh("warm-up", box_triangles((1.0, 1.0, 0.0), (2.0, 2.0, 1.5)), closed=True)
    tiny = Workshop("warm-up", (0.0, 0.0, 0.0), (3.0, 3.0, 3.0), 0.25, 0.2, 0.5, 2.5, 0.5, (0.5, 0.5, 1.0),
                    (2.5, 2.5, 2.0), (mesh,), source="<warm-up mesh>", content_hash="warm-up-mesh")
    grid(tiny).near_obstacles()
    planner.plan(tiny, method="astar")
    # and SIPP-A*'s kernel (a workshop with a moving box)
    planner.plan(planner.parse_workshop({**small_workshop(), "moving": [
        {"name": "m", "min": [1, 4, 0], "max": [2, 5, 3], "trajectory": [[0, 0, 0, 0], [5, 5, 0, 0]]}]},
        source="<warm-up moving>"), method="astar")


@pytest.fixture(autouse=True)
def _figures_off(request, monkeypatch):
    """Campaign reports without figures (``RSM_TUNE_FIGURES=off``, which the subprocesses a test starts
    inherit) unless the test is marked ``figures``: drawing a toy report's 15 figures takes seconds, and
    most tests look at its numbers."""
    if request.node.get_closest_marker("figures") is None:
        monkeypatch.setenv("RSM_TUNE_FIGURES", "off")


def small_workshop(**over):
    """A 10 x 10 x 6 m workshop mapping with one box, for tests."""
    ws = {
        "name": "test-shop",
        "bounds": {"min": [0, 0, 0], "max": [10, 10, 6]},
        "resolution": 0.25,
        "uav": {"radius": 0.2},
        "altitude": {"min": 0.5, "max": 5.5},
        "safety_distance": 0.8,
        "start": [1, 1, 1.5],
        "goal": [9, 9, 2.5],
        "obstacles": [{"name": "block", "min": [4, 3, 0], "max": [6, 7, 4], "clearance": 0.3}],
    }
    ws.update(over)
    return ws


@pytest.fixture
def write_yaml(tmp_path):
    def _write(data, name="file.yaml"):
        p = tmp_path / name
        p.write_text(yaml.safe_dump(data, sort_keys=False) if not isinstance(data, str) else data)
        return p
    return _write


_INSTALLED = tuple(str(Path(p).resolve()) for p in {sys.prefix, sys.base_prefix, sys.exec_prefix}) + (str(ROOT),)


def _forget_local_imports(path_before: list, modules_before: set) -> None:
    """Restore ``sys.path`` and drop the modules imported since from a campaign's own folder.

    A campaign's target module (``toy_targets``) is imported from the campaign's folder; every test has
    its own copy, which may differ, so none may outlive the call (or test) that imported it.
    """
    sys.path[:] = path_before
    for name in set(sys.modules) - modules_before:
        file = getattr(sys.modules[name], "__file__", None)
        if file and not str(Path(file).resolve()).startswith(_INSTALLED):
            del sys.modules[name]
    execution = sys.modules.get("rsm_tune.execution")
    if execution is not None:  # the targets a run imported, cached for the next run of this process
        execution._TARGETS.clear()


@pytest.fixture(autouse=True)
def _isolated_imports():
    """Each test starts with the imports it found: no campaign module of an earlier test."""
    path_before, modules_before = list(sys.path), set(sys.modules)
    yield
    _forget_local_imports(path_before, modules_before)


@pytest.fixture(scope="session")
def _toy_run(tmp_path_factory):
    """The reference toy campaign (``campaign_helpers.toy_campaign``) run once per worker, without figures."""
    from tests.campaign_helpers import toy_campaign

    base = tmp_path_factory.mktemp("toy-run")
    with pytest.MonkeyPatch.context() as mp:
        mp.setenv("RSM_TUNE_FIGURES", "off")
        done = run_cli("run", toy_campaign(base), "--quiet")
    assert done.returncode == 0, done.stderr
    return base


@pytest.fixture
def toy_run(_toy_run, tmp_path):
    """A copy of the run toy campaign in this test's folder: ``(campaign file, output folder)``.

    Its report has no figures (``RSM_TUNE_FIGURES=off``); a later command with figures on redraws it.
    """
    shutil.copytree(_toy_run, tmp_path, dirs_exist_ok=True)
    return tmp_path / "toy.yaml", tmp_path / "out"


@pytest.fixture(scope="session")
def fresh_paper_report(tmp_path_factory):
    """A copy of the committed reports/apfa-ccd whose report.html and report.md are drawn again by the current
    code (``rsm-tune report --force``, without figures), once per worker: rendering tests read what today's
    templates and renderer make of the stored results, not the committed files."""
    folder = tmp_path_factory.mktemp("paper-report") / "apfa-ccd"
    shutil.copytree(ROOT / "reports" / "apfa-ccd", folder)
    with pytest.MonkeyPatch.context() as mp:
        mp.setenv("RSM_TUNE_FIGURES", "off")
        done = run_cli("report", folder, "--force")
    assert done.returncode == 0 and "report.html, report.md: written" in done.stdout, done.stderr
    return folder


def run_console(*args, cwd=None, timeout=600):
    """Run the real console script in a subprocess; returns the CompletedProcess.

    Only for what a subprocess alone shows: the console script itself, signals, pools, Dask.
    """
    exe = Path(sys.executable).with_name("rsm-tune")
    cmd = [str(exe)] if exe.exists() else [sys.executable, "-m", "rsm_tune.cli"]
    env = dict(os.environ, PYTHONUNBUFFERED="1")
    return subprocess.run(cmd + [str(a) for a in args], capture_output=True, text=True, cwd=cwd,
                          timeout=timeout, env=env)


def run_cli(*args, cwd=None, timeout=None):
    """Run ``rsm_tune.cli.main(argv)`` in this process, as the console script would.

    Returns a CompletedProcess with the exit code and the captured stdout and stderr.  An
    exception that escapes ``main`` becomes exit 1 with its traceback on stderr, as in
    :func:`rsm_tune.cli.run`.  The working directory, ``sys.path`` and the modules a campaign
    imported from its own folder are restored afterwards, so that the next campaign's
    ``toy_targets`` is its own.  ``timeout`` is accepted for the subprocess form's sake.
    """
    from rsm_tune import cli

    argv = [str(a) for a in args]
    out, err = io.StringIO(), io.StringIO()
    path_before, modules_before, cwd_before = list(sys.path), set(sys.modules), os.getcwd()
    try:
        if cwd is not None:
            os.chdir(cwd)
        with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
            try:
                code = cli.main(argv)
            except SystemExit as exc:
                code = exc.code if isinstance(exc.code, int) else (0 if exc.code is None else 1)
                if exc.code is not None and not isinstance(exc.code, int):
                    print(exc.code, file=sys.stderr)
            except Exception:  # noqa: BLE001 - what the console script would print before exit 1
                traceback.print_exc()
                code = 1
    finally:
        os.chdir(cwd_before)
        _forget_local_imports(path_before, modules_before)
    return subprocess.CompletedProcess(["rsm-tune", *argv], code, out.getvalue(), err.getvalue())


def assert_input_error(proc, *needles):
    """Exit 2, one line on stderr naming every needle, no traceback."""
    assert proc.returncode == 2, (proc.returncode, proc.stdout, proc.stderr)
    err = proc.stderr.strip()
    assert "Traceback" not in proc.stderr, proc.stderr
    assert len(err.splitlines()) == 1, err
    assert err.startswith("error:"), err
    for n in needles:
        assert n in err, (n, err)
