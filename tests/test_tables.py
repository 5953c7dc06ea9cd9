"""rsm_tune.tables: the DATA of analyze, optimize, predict and steepest, a table of runs or a campaign folder
(issue 37: the commands' logic in the library)."""
import itertools

import pandas as pd
import pytest

from rsm_tune.analysisoptions import AnalysisChanges
from rsm_tune.errors import InputError
from rsm_tune.tables import Columns, analyze_data, optimize_data, table_factors

XZ = Columns(("x", "z"), ("y",))


def _never():
    pytest.fail("the analysis options were read before the table's own errors")


def _surface(x, z):
    return 10 - (x - 1.5) ** 2 - (z + 0.2) ** 2


def _quadratic_csv(path):
    """A rotatable CCD in x, z (axial points at +-sqrt 2) of :func:`_surface`, whose maximum lies at x = 1.5,
    z = -0.2; its two centre runs are the surface's +-0.001 (their mean is the surface's: least squares fits it
    exactly)."""
    a = 2 ** 0.5
    points = list(itertools.product([-1, 1], [-1, 1])) + [(-a, 0), (a, 0), (0, -a), (0, a)]
    rows = [(x, z, _surface(x, z)) for x, z in points]
    rows += [(0, 0, _surface(0, 0) + 0.001), (0, 0, _surface(0, 0) - 0.001)]
    pd.DataFrame(rows, columns=["x", "z", "y"]).to_csv(path, index=False)
    return path


def test_a_tables_own_errors_come_before_its_analysis_options(tmp_path):
    with pytest.raises(InputError, match="missing.csv: file not found"):
        analyze_data(tmp_path / "missing.csv", XZ, _never)
    with pytest.raises(InputError, match="give --factor and --response"):
        analyze_data(_quadratic_csv(tmp_path / "d.csv"), Columns(("x",)), _never)


def test_a_folder_refuses_a_tables_columns_before_reading_anything(tmp_path):
    with pytest.raises(InputError, match="^--factor: .* is a campaign folder"):
        analyze_data(tmp_path, XZ, _never)
    with pytest.raises(InputError, match="^--block: .* is a campaign folder"):
        analyze_data(tmp_path, Columns(block="b"), _never)


def test_factor_texts_and_their_hard_limits():
    factors, limits = table_factors(["x:0:10:-5:", "z", "c=a,b"])
    assert [f.name for f in factors] == ["x", "z", "c"] and factors[2].categorical
    assert (factors[0].low, factors[0].high) == (0, 10) and limits == {"x": (-5.0, None)}
    with pytest.raises(InputError, match=r"the hard limits \[1, \] must hold LOW and HIGH \[0, 10\]"):
        table_factors(["x:0:10:1:"])
    with pytest.raises(InputError, match="MAX must be a finite number"):
        table_factors(["x:0:10::inf"])
    with pytest.raises(InputError, match="given twice"):
        table_factors(["x", "x:0:1"])


def test_a_tables_optimum_lies_in_its_region_and_keeps_its_hard_limit(tmp_path):
    """The surface is separable, so z stays at -0.2 while x stops at the region's edge: 1 in the cube [-1, 1]
    (the default), sqrt 2 in the cube [-alpha, alpha] (``--region alpha``), 1.2 with a hard limit x <= 1.2."""
    csv = _quadratic_csv(tmp_path / "d.csv")
    cube, notes = optimize_data(csv, XZ, AnalysisChanges, {"y": "max"}, {}, seed=1)
    assert notes == [] and cube.best.factors_actual == pytest.approx({"x": 1.0, "z": -0.2}, abs=1e-3)
    alpha, _ = optimize_data(csv, XZ, AnalysisChanges, {"y": "max"}, {}, region="alpha", seed=1)
    assert alpha.best.factors_actual == pytest.approx({"x": 2 ** 0.5, "z": -0.2}, abs=1e-3)
    held, _ = optimize_data(csv, Columns(("x:-1:1::1.2", "z"), ("y",)), AnalysisChanges, {"y": "max"}, {},
                            region="alpha", seed=1)
    assert held.best.factors_actual == pytest.approx({"x": 1.2, "z": -0.2}, abs=1e-3)
    with pytest.raises(InputError, match="give at least one goal"):
        optimize_data(csv, XZ, AnalysisChanges, {}, {})
    with pytest.raises(InputError, match="no model for response 'w'"):
        optimize_data(csv, XZ, AnalysisChanges, {"w": "max"}, {})
