"""Every registered verification case meets its tolerance at its default
parameters (``check``, the criterion its notebook ends with); no case file
is left unregistered, and every case has the layout of cases/TEMPLATE.py."""
import importlib
import pathlib

import pytest

from verification.cases import CASES, INTERP_KINDS

HERE = pathlib.Path(__file__).parent


def test_every_case_file_is_registered():
    files = {p.stem for p in (HERE / "cases").glob("*.py") if p.stem not in ("__init__", "TEMPLATE")}
    assert files == set(CASES), f"unregistered: {files - set(CASES)}, missing: {set(CASES) - files}"


#: What every case module provides (the layout of cases/TEMPLATE.py).
LAYOUT = ("Params", "QUICK", "TOL", "run", "error", "check")


@pytest.mark.parametrize("name", CASES + ["TEMPLATE"])
def test_case_has_the_template_layout(name):
    mod = importlib.import_module(f"verification.cases.{name}")
    missing = [a for a in LAYOUT if not hasattr(mod, a)]
    assert not missing, f"{name} lacks {missing}"
    assert mod.__doc__ and "\n\n" in mod.__doc__.strip(), f"{name}: no module docstring"


@pytest.mark.parametrize("name", CASES)
def test_case_within_tolerance(name):
    mod = importlib.import_module(f"verification.cases.{name}")
    mod.check(mod.run(mod.Params()))


def test_column_light_nodes():
    """A column whose free sides cross cell boundaries settles without
    throwing particles off, with the default light-node threshold."""
    from verification.cases import column
    r = column.run(column.Params(config="light"))
    column.check(r)
    assert column.speed_ratio(r) < column.SPEED_TOL


@pytest.mark.parametrize("interp", INTERP_KINDS)
def test_column_converges_without_cell_crossing(interp):
    """With settlement far below h the sigma_yy error falls at first order."""
    from verification.cases import column
    p = column.Params(E=column.STIFF_E, settle_tol=column.STIFF_SETTLE_TOL, interp=interp,
                      max_steps=400000)
    order = column.convergence(p, nys=(16, 32, 64), interps=(interp,))[interp]
    assert order > column.STIFF_ORDER, f"{interp}: order {order:.2f}"


def test_footing_fbar_removes_locking():
    """With F-bar the limit load no longer grows with nu towards 1/2."""
    from verification.cases import footing
    p = footing.Params(n=footing.NU_N, fbar=True)
    change = footing.nu_sensitivity(p)
    assert abs(change) < footing.NU_TOL, f"F-bar: q_u changes by {change:+.4f} from nu 0.45 to 0.49"


@pytest.mark.parametrize("scheme", ["usl", "musl"])
def test_bar_other_schemes(scheme):
    from verification.cases import bar
    err = bar.error(bar.run(bar.Params(scheme=scheme)))
    assert err < bar.SCHEME_TOL, f"bar, {scheme}: error {err:.3e}"


def test_bar_pic_dissipates():
    from verification.cases import bar
    drift = bar.energy_drift(bar.run(bar.Params(pic=0.05)))
    assert drift < -bar.PIC_LOSS, f"bar, pic 0.05: energy drift {drift:+.2e} per period"
