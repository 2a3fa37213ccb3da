"""The incline built at an angle to the grid (verification/cases/tilted.py):
the default contact against the closed form at interface angles where the
seed's York normals fail, and the York normals failing there.  These run
on the case's QUICK grid (h = 0.05, about 10 s each; measured errors
-0.1 to -0.3 %); test_cases.py runs the default grid (h = 0.025, 25
degrees) and the notebook the whole table."""
import pytest

from verification.cases import tilted


def _run(**kw):
    return tilted.run(tilted.Params(**{**tilted.QUICK, **kw}))


@pytest.mark.parametrize("alpha", [10.0, 45.0, 60.0])
def test_frictionless_block_slides_at_any_angle(alpha):
    r = _run(alpha=alpha, mu=0.0)
    assert tilted.error(r) < tilted.TOL, f"alpha = {alpha}: {tilted.signed_error(r):+.4f}"


@pytest.mark.parametrize("alpha", [10.0, 30.0, 45.0, 60.0])
def test_frictional_block_slides_at_any_angle(alpha):
    r = _run(alpha=alpha, mu=0.2)
    assert tilted.error(r) < tilted.TOL, f"alpha = {alpha}: {tilted.signed_error(r):+.4f}"


def test_block_sticks_above_tan_theta():
    r = _run(alpha=60.0, mu=0.6)
    assert tilted.error(r) < tilted.STICK_TOL, f"{tilted.error(r):.5f}"


def test_york_normals_hold_a_tilted_block_back():
    """The seed's algorithm (York mass-gradient normals, detection wherever
    both bodies have mass) on a 25 degree interface: the frictionless block
    slides far short (measured: stops at h = 0.05, -15 % at h = 0.025)."""
    r = _run(alpha=25.0, mu=0.0, **tilted.SCHEMES["seed algorithm"])
    assert tilted.signed_error(r) < -0.05, tilted.signed_error(r)
