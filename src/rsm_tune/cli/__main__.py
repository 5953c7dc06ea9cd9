"""``python -m rsm_tune.cli``: the console script."""
from . import run

run()
