"""The console-script wrapper: an interrupted command's exit skips the teardown's collections."""
import atexit
import gc

import pytest

from rsm_tune import cli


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
