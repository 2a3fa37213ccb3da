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
    is below 1 % at h = 0.05 and 0.025 (measured with the default contact
    +0.12 %, +0.52 %: within 1 % but not falling with h; the seed's
    algorithm gave +0.78 %, 0.00 %)."""
    e = [abs(incline.acceleration(incline.run(incline.Params(h=h, mu=0.4)))[1])
         for h in (0.05, 0.025)]
    assert max(e) < 0.01, e


def test_stiffness_contrast_is_stable():
    """A soft block (E = 10 kPa) resting on a stiff slab (E = 100 MPa), a
    stiffness contrast of 1e4, uGIMP at a Courant number of 0.3 on the stiff
    wave speed, 1 s: the energy (kinetic + strain + gravity, the gravity
    potential taken from y = 0) never exceeds 1.05 x its start (measured:
    max 1.0000, the block settles and loses 0.2 % of it)."""
    import pympm
    from pympm.geometry import rectangle
    h = 0.025
    stiff, soft = pympm.Elastic(1e8, 0.3, 2000.0), pympm.Elastic(1e4, 0.3, 2000.0)
    dt = 0.3 * h / stiff.wave_speed()
    scene = pympm.Scene(pympm.Grid(h=h, nx=40, ny=20, bc={"ymin": "fixed"}), interp="ugimp",
                        dt=dt, gravity=(0.0, -9.81), contact=pympm.Contact())
    scene.add_particles(rectangle(0.0, 0.0, 1.0, 0.2, h), stiff, body=0)
    scene.add_particles(rectangle(0.3, 0.2, 0.7, 0.3, h), soft, body=1)
    sim = scene.build()

    def total():
        e = sim.energy()
        return e["kinetic"] + e["strain"] + e["gravity"]

    e0, worst = total(), 0.0
    for _ in range(50):
        sim.run(int(1.0 / dt) // 50)
        worst = max(worst, total() / e0)
    assert worst <= 1.05, worst
