"""The README's notebook example runs as written and finds the process's true optimum."""
import re
from pathlib import Path

import numpy as np
import pytest

README = Path(__file__).resolve().parents[1] / "README.md"


def test_the_notebook_example_runs_and_finds_the_optimum(capsys):
    text = README.read_text()
    block = re.search(r"### In a notebook.*?```python\n(.*?)```", text, re.S).group(1)
    scope: dict = {}
    exec(compile(block, "README.md", "exec"), scope)  # noqa: S102 - the README's own example
    fit, optimum, p = scope["fit"], scope["optimum"], scope["p"]
    assert fit.lack_of_fit is not None and fit.stats.adj_r2 > 0.9
    # the process's maximum, by hand: d/dtime = -(t - 86)/5 + 0.05 (T - 175) = 0,
    # d/dtemp = -(T - 176)/10 + 0.05 (t - 85) = 0
    A = np.array([[-1 / 5, 0.05], [0.05, -1 / 10]])
    b = np.array([-86 / 5 + 0.05 * 175, -176 / 10 + 0.05 * 85])
    t, T = np.linalg.solve(A, b)
    best = optimum.best.factors_actual
    assert best["time"] == pytest.approx(t, abs=0.6) and best["temp"] == pytest.approx(T, abs=0.9)
    assert isinstance(p.mean, float) and p.pi[0] < p.mean < p.pi[1]
    assert "Lack of Fit" in capsys.readouterr().out
