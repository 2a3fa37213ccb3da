"""The bar (verification/cases/bar.py) with the quadratic and cubic B-splines."""
from dataclasses import replace

import numpy as np
import pytest

from verification.cases import bar


@pytest.mark.parametrize("interp", ["bspline2", "bspline3"])
def test_bspline_bar_error_and_order(interp):
    e32, e64 = (bar.error(bar.run(replace(bar.Params(), nx=n, interp=interp))) for n in (32, 64))
    assert e64 < bar.BSPLINE_TOL[interp], f"{interp}: bar error {e64:.3e} at 64 cells"
    order = np.log2(e32 / e64)
    assert order > bar.BSPLINE_ORDER, f"{interp}: order {order:.2f} between 32 and 64 cells"
