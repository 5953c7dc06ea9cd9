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
