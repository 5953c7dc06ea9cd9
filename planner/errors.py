"""The planner package's one input-error class, and the bounded read of a YAML input file."""
from pathlib import Path

#: the largest YAML file (workshop, map, tuned parameters) the planner reads: 64 MiB
MAX_YAML_BYTES = 64 * 2 ** 20


class PlanInputError(ValueError):
    """Invalid input to the planner: a workshop file, a parameter, a start or goal.

    The message names the file (when there is one) and the field, so that a
    command line can print it on one line.
    """


def read_input(path: Path) -> bytes:
    """The bytes of the regular file ``path``; missing, a folder, a device or a FIFO (``/dev/zero`` was read until
    memory ran out, a FIFO until someone wrote to it), larger than :data:`MAX_YAML_BYTES` or unreadable is a
    PlanInputError."""
    if not path.exists():
        raise PlanInputError(f"{path}: file not found")
    if path.is_dir():
        raise PlanInputError(f"{path}: is a folder, not a file")
    if not path.is_file():
        raise PlanInputError(f"{path}: not a regular file (a device or a pipe)")
    if path.stat().st_size > MAX_YAML_BYTES:
        raise PlanInputError(f"{path}: larger than {MAX_YAML_BYTES // 2 ** 20} MiB")
    try:
        return path.read_bytes()
    except OSError as exc:
        raise PlanInputError(f"{path}: cannot be read ({exc.strerror})") from None
