"""The console-script wrapper: the collector's thresholds, and an interrupted command's exit skips the teardown's
collections."""
import atexit
import gc
import os
import subprocess
import sys
from pathlib import Path

import pytest

from rsm_tune import cli


@pytest.fixture(autouse=True)
def _thresholds(monkeypatch):
    """The console script sets this process's collector: each test here gives the test run's back."""
    from rsm_tune import execution
    monkeypatch.setattr(execution, "TARGET_THRESHOLDS", [None])
    kept = gc.get_threshold()
    yield
    gc.set_threshold(*kept)


def test_the_console_script_collects_less_often_and_main_leaves_the_collector_alone(monkeypatch):
    gc.set_threshold(700, 10, 10)  # Python's own
    seen = []
    monkeypatch.setattr(cli, "main", lambda: seen.append(gc.get_threshold()) or 0)
    with pytest.raises(SystemExit):
        cli.run()
    assert seen == [(10_000, 10, 10)]  # set before the command runs
    gc.set_threshold(700, 10, 10)
    monkeypatch.undo()
    assert cli.main(["design", "missing.yaml"]) == 2
    assert gc.get_threshold() == (700, 10, 10)


def test_a_target_runs_under_the_collector_the_process_had_before_the_console_script(monkeypatch, tmp_path):
    from rsm_tune import execution
    (tmp_path / "collector_target.py").write_text(
        "import gc\n\n\ndef collector(p):\n    return {'threshold0': float(gc.get_threshold()[0])}\n")
    monkeypatch.setattr(sys, "path", list(sys.path))  # the target's folder goes on it: this test's only
    monkeypatch.setattr(execution, "_TARGETS", {})
    gc.set_threshold(700, 10, 10)  # Python's own
    monkeypatch.setattr(cli, "main", lambda: 0)
    with pytest.raises(SystemExit):
        cli.run()
    assert gc.get_threshold() == (10_000, 10, 10)
    try:
        out = execution.execute_one("collector_target:collector", str(tmp_path), {}, ["threshold0"])
    finally:
        sys.modules.pop("collector_target", None)
    assert out["status"] == "ok" and out["responses"] == {"threshold0": 700.0}  # Python's, as it was set above
    assert gc.get_threshold() == (10_000, 10, 10)  # the command's again after the target


@pytest.mark.parametrize(("code", "frozen"), [(130, True), (143, True), (0, False), (2, False)])
def test_an_interrupted_command_freezes_its_objects_after_every_other_exit_handler(monkeypatch, code, frozen):
    registered = []

    def command():
        atexit.register(print)  # an exit handler the command registers (a pool's, OMPL's gc.collect)
        return code

    monkeypatch.setattr(atexit, "register", lambda fn, *args: registered.append((fn, args)))
    monkeypatch.setattr(cli, "main", command)
    with pytest.raises(SystemExit) as exc:
        cli.run()
    assert exc.value.code == code
    assert [fn for fn, _ in registered][1:] == [print]  # registered first: atexit runs it last
    fn, args = registered[0]
    before = gc.get_freeze_count()
    try:
        fn(*args)
        assert (gc.get_freeze_count() > before) is frozen
    finally:
        gc.unfreeze()


def test_the_command_line_computes_with_one_blas_thread_on_any_machine():
    """A threaded BLAS sums in an order that depends on the cores: the committed optimum moved in its last
    digits (new confirmation runs) between a shell and the test suite.  Importing the CLI pins it."""
    import os
    import subprocess
    import sys
    import textwrap

    env = {k: v for k, v in os.environ.items() if k not in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS",
                                                           "MKL_NUM_THREADS")}
    code = textwrap.dedent("""
        import rsm_tune.cli, numpy, threadpoolctl
        print(sorted({p["num_threads"] for p in threadpoolctl.threadpool_info() if p["user_api"] == "blas"}))
    """)
    out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "[1]"
    free = subprocess.run([sys.executable, "-c", code.replace("rsm_tune.cli, ", "")], env=env,
                          capture_output=True, text=True, check=True)
    assert free.stdout.strip() != "[1]" or os.cpu_count() == 1  # without the CLI, BLAS takes every core


def test_openblas_kernels_are_pinned_only_where_the_cpu_runs_them_and_nothing_is_set():
    """Issue 34: OpenBLAS picks its kernels by CPU, so leverages and fitted numbers differed in their last
    digits between machines. Haswell's kernels are pinned on an x86-64 CPU with AVX2 and FMA; a value already
    set (some platforms set it: older builds crash) is kept, and another CPU or system keeps OpenBLAS's choice."""
    from rsm_tune.cli import blas_core
    avx2 = "processor\t: 0\nflags\t\t: fpu sse2 avx avx2 fma bmi2\n"
    assert blas_core({}, "x86_64", avx2) == "Haswell"
    assert blas_core({"OPENBLAS_CORETYPE": "ARMV8"}, "x86_64", avx2) is None
    assert blas_core({}, "x86_64", "flags\t\t: fpu sse2 avx\n") is None  # Sandy Bridge: no AVX2
    assert blas_core({}, "aarch64", "Features\t: fp asimd\n") is None
    assert blas_core({}, "x86_64", "") is None  # no /proc/cpuinfo


def test_numpy_avx512_loops_are_left_out_only_where_the_cpu_has_them_and_nothing_is_set():
    """numpy's AVX-512 loops round differently from its AVX2 ones in the last bit (a Box-Cox curve's 14th
    digit, then other alternative optima on the desirability's flat ridge): they are left out on an x86-64
    CPU with AVX-512, by the names of the numpy installed; a user's setting and other machines keep theirs."""
    from rsm_tune.cli import numpy_simd_off
    avx512 = "processor\t: 0\nflags\t\t: fpu sse2 avx avx2 fma avx512f avx512cd avx512bw\n"
    avx2 = "flags\t\t: fpu sse2 avx avx2 fma bmi2\n"
    assert numpy_simd_off({}, "x86_64", avx512, "2.4.6") == "X86_V4 AVX512_ICL AVX512_SPR"
    assert numpy_simd_off({}, "x86_64", avx512, "2.5.0rc1") == "X86_V4 AVX512_ICL AVX512_SPR"
    assert numpy_simd_off({}, "x86_64", avx512, "2.3.1").split() == [
        "AVX512F", "AVX512CD", "AVX512_KNL", "AVX512_KNM", "AVX512_SKX", "AVX512_CLX", "AVX512_CNL", "AVX512_ICL",
        "AVX512_SPR"]
    assert numpy_simd_off({"NPY_DISABLE_CPU_FEATURES": "AVX2"}, "x86_64", avx512, "2.4.6") is None
    assert numpy_simd_off({"NPY_ENABLE_CPU_FEATURES": "X86_V4"}, "x86_64", avx512, "2.4.6") is None
    assert numpy_simd_off({}, "x86_64", avx2, "2.4.6") is None  # no AVX-512: numpy runs AVX2 already
    assert numpy_simd_off({}, "aarch64", avx512, "2.4.6") is None
    assert numpy_simd_off({}, "x86_64", "", "2.4.6") is None


def test_the_cli_leaves_numpys_avx512_loops_out_in_its_process():
    """On this machine's CPU (where it has AVX-512), importing the CLI before numpy leaves numpy's AVX-512
    dispatch targets off, as numpy itself reports them; without the CLI numpy takes them."""
    flags = Path("/proc/cpuinfo").read_text() if Path("/proc/cpuinfo").exists() else ""
    if "avx512f" not in flags.split():
        pytest.skip("no AVX-512 on this CPU")
    env = {k: v for k, v in os.environ.items() if not k.startswith("NPY_")}
    code = ("import rsm_tune.cli, numpy\n"
            "from numpy._core._multiarray_umath import __cpu_dispatch__ as d, __cpu_features__ as f\n"
            "print(sorted(k for k in d if f.get(k) and ('512' in k or k == 'X86_V4')))")
    out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "[]"
    free = subprocess.run([sys.executable, "-c", code.replace("rsm_tune.cli, ", "")], env=env,
                          capture_output=True, text=True, check=True)
    assert free.stdout.strip() != "[]"
