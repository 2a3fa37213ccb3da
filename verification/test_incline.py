"""Frictional contact on an incline (issue 3, cases 2-4): sliding and
sticking against the rigid-body closed form, the master-slave normals
against independent ones, and a stack of three bodies."""
import pytest

from verification.cases import incline


@pytest.mark.parametrize("mu", [0.0, 0.4])
def test_block_slides_as_closed_form(mu):
    r = incline.run(incline.Params(mu=mu))
    assert incline.error(r) < incline.TOL, f"mu = {mu}: error {incline.error(r):.4f}"


@pytest.mark.parametrize("mu", [0.6, 0.7])
def test_block_sticks_above_tan_theta(mu):
    r = incline.run(incline.Params(mu=mu))
    assert incline.sticks(r.params)
    assert incline.error(r) < incline.STICK_TOL, f"stick: {incline.error(r):.4f} of free slide"


def test_independent_normals_hold_the_small_block_back():
    """The paper's reason for the hierarchy: independent normals disagree at
    the small block's nodes and hold it back; the hierarchy lets it slide.
    Shown with the paper's algorithm (York normals, velocity detection at
    every shared node), and still true with the default detection."""
    seed = dict(mu=0.0, detect="velocity", min_share=0.0)
    held = incline.run(incline.Params(normals="independent", **seed))
    free = incline.run(incline.Params(normals="hierarchy", **seed))
    assert held.s[-1] < 0.1 * held.s_exact[-1], f"independent: {held.s[-1]:.4f} m"
    assert incline.error(free) < incline.TOL
    held = incline.run(incline.Params(mu=0.0, normals="independent"))
    assert held.s[-1] < 0.8 * held.s_exact[-1], f"independent, default: {held.s[-1]:.4f} m"


@pytest.mark.parametrize("mu01, mu12", [(0.7, 0.2), (0.2, 0.7), (0.4, 0.1)])
def test_stack_of_three_bodies(mu01, mu12):
    """Each interface sticks or slides as the rigid-body solution says:
    errors within 3 % of the frictionless slide."""
    r = incline.run_stack(incline.StackParams(mu01=mu01, mu12=mu12))
    e1, e2 = incline.stack_error(r)
    assert e1 < incline.TOL and e2 < incline.TOL, (r.s_middle, r.s_top, r.s_exact)


def test_stack_exact_states():
    m1, m2 = 4.0, 1.0
    assert incline.stack_exact(30, 0.7, 0.7, m1, m2) == (0.0, 0.0)
    a1, a2 = incline.stack_exact(30, 0.7, 0.2, m1, m2)
    assert a1 == 0.0 and a2 > 0.0
    a1, a2 = incline.stack_exact(30, 0.2, 0.7, m1, m2)
    assert a1 == a2 > 0.0
    a1, a2 = incline.stack_exact(30, 0.4, 0.1, m1, m2)
    assert 0.0 < a1 < a2


def test_sliding_acceleration_converges_with_h():
    """The friction law after the release transient: the acceleration error
    falls from h = 0.05 to h = 0.025 and is below 1 % at both."""
    e = [abs(incline.acceleration(incline.run(incline.Params(h=h, mu=0.4)))[1])
         for h in (0.05, 0.025)]
    assert e[1] < e[0] < 0.01, e
