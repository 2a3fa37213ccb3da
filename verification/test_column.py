"""The column (verification/cases/column.py) with the quadratic and cubic B-splines."""
from dataclasses import replace

import pytest

from verification.cases import column


@pytest.mark.parametrize("interp", ["bspline2", "bspline3"])
def test_bspline_stiff_column(interp):
    p = replace(column.Params(), ny=32, interp=interp, E=column.STIFF_E,
                settle_tol=column.STIFF_SETTLE_TOL)
    r = column.run(p)
    assert r.settled, r.failure or r.energy
    assert column.error(r) < column.BSPLINE_STIFF_TOL


@pytest.mark.slow
def test_bspline2_column_reaches_a_tenth_of_a_percent():
    """The default column at 64 cells, settling towards kinetic < 1e-10
    strain for 200000 steps (about 25 s; measured 0.079 %)."""
    p = replace(column.Params(), ny=64, interp="bspline2", settle_tol=1e-10, max_steps=200000)
    r = column.run(p)
    assert not r.failure, r.failure
    assert column.error(r) < column.BSPLINE_SETTLED_TOL
