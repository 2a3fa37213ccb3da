"""Multi-body contact through the Python API: settings, errors, grid
fields per body, wall friction, determinism across thread counts."""
import numpy as np
import pytest

import pympm
from pympm.geometry import rectangle


def two_blocks(contact, threads=1, h=0.05, ppc=2, gap_cells=0, v=0.5, mass_tol=1e-3):
    grid = pympm.Grid(h=h, nx=int(round(4.0 / h)), ny=int(round(1.2 / h)))
    mat = pympm.Elastic(1e5, 0.3, 1000.0)
    sc = pympm.Scene(grid, interp="ugimp", dt=0.2 * h / mat.wave_speed(), contact=contact,
                     threads=threads, mass_tol=mass_tol)
    x1 = 1.5 + 0.5
    sc.add_particles(rectangle(1.5, 0.3, x1, 0.8, h, ppc), mat, velocity=(v, 0.0), body=0)
    x2 = x1 + gap_cells * h
    sc.add_particles(rectangle(x2, 0.3, x2 + 0.5, 0.8, h, ppc), mat, velocity=(-v, 0.0), body=1)
    return sc.build()


def test_contact_settings_checked():
    with pytest.raises(pympm.InvalidInputError, match="friction"):
        pympm.Contact(friction=-1.0)
    with pytest.raises(pympm.InvalidInputError, match="twice"):
        pympm.Contact(order=[1, 1])
    with pytest.raises(pympm.InvalidInputError, match="normals"):
        pympm.Contact(normals="sideways")
    with pytest.raises(pympm.InvalidInputError, match="body"):
        pympm.Contact(pairs={(0, 40): 0.3})
    c = pympm.Contact(friction=0.2, pairs={(1, 0): 0.6})
    assert c.mu(0, 1) == 0.6 and c.mu(2, 3) == 0.2


def test_bad_body_id_with_contact():
    grid = pympm.Grid(h=0.1, nx=10, ny=10)
    sc = pympm.Scene(grid, dt=1e-4, contact=pympm.Contact())
    with pytest.raises(pympm.InvalidInputError, match="body"):
        sc.add_particles(rectangle(0.2, 0.2, 0.6, 0.6, 0.1), pympm.Elastic(1e6, 0.3, 1000), body=32)


def test_per_body_fields_sum_to_total_and_momentum():
    # mass_tol = 0: the light-node guard drops the force of nodes a stencil
    # barely reaches, which costs exact momentum conservation
    sim = two_blocks(pympm.Contact(), mass_tol=0.0)
    sim.run(40)  # touching and pressing
    st = sim.contact_stats()
    assert st["bodies"] == [0, 1] and st["interface_nodes"] > 0 and st["corrected_nodes"] > 0
    total = sim.grid_field("mass")
    parts = sim.grid_field("mass", body=0) + sim.grid_field("mass", body=1)
    np.testing.assert_allclose(parts, total, rtol=0, atol=1e-12 * total.max())
    assert np.isclose(total.sum(), sim.mass.sum(), rtol=1e-12)
    e = sim.energy()
    assert abs(e["momentum"][0]) < 1e-13 * sim.mass.sum() * 0.5


def test_blocks_rebound_and_separate():
    """Head-on blocks two cells apart: with contact they bounce apart and,
    once separated, no node needs a correction."""
    sim = two_blocks(pympm.Contact(), gap_cells=2)
    b = sim.body == 0
    sim.run(600)
    assert sim.vel[:, 0][b].mean() < 0.0 < sim.vel[:, 0][~b].mean()
    sim.run(100)
    assert sim.contact_stats()["corrected_nodes"] == 0


@pytest.mark.parametrize("threads", [2])
def test_contact_bitwise_identical_across_threads(threads):
    def state(t):
        sim = two_blocks(pympm.Contact(friction=0.3), threads=t, h=0.025, ppc=3)
        assert sim.n > 4096
        sim.run(150)
        return np.concatenate([sim.pos.ravel(), sim.vel.ravel(), sim.stress.ravel()])
    a, b = state(1), state(threads)
    assert np.array_equal(a, b)


def test_wall_friction_decelerates_at_mu_g():
    """A block sliding on a frictional floor: the velocity falls at mu g."""
    h, mu, g, v0 = 0.05, 0.3, 9.81, 2.0
    grid = pympm.Grid(h=h, nx=100, ny=10, bc={"ymin": "friction"}, wall_mu={"ymin": mu})
    mat = pympm.Elastic(1e7, 0.3, 1000.0)
    sc = pympm.Scene(grid, interp="ugimp", dt=0.3 * h / mat.wave_speed(), gravity=(0.0, -g),
                     damping=0.0)
    sc.add_particles(rectangle(0.5, 0.0, 1.0, 0.2, h, 2), mat, velocity=(v0, 0.0))
    sim = sc.build()
    sim.run(int(0.3 / sim.solver["dt"]))
    v = sim.vel[:, 0].mean()
    exact = v0 - mu * g * sim.time
    assert abs(v - exact) < 0.03 * v0, (v, exact)
    with pytest.raises(pympm.InvalidInputError, match="friction"):
        pympm.Grid(h=h, nx=10, ny=10, bc={"ymin": "slip"}, wall_mu={"ymin": 0.3})


def test_body_added_during_a_run():
    """One continuum split into two bodies between runs: from then on the
    halves have their own fields and contact between them."""
    sim = two_blocks(pympm.Contact(), v=0.0)
    sim.set_body(slice(None), 0)
    sim.run(20)
    assert sim.contact_stats()["bodies"] == [0]
    right = sim.pos[:, 0] > 2.0
    sim.set_body(right, 5)
    sim.run(20)
    assert sim.contact_stats()["bodies"] == [0, 5]
    assert np.array_equal(np.unique(sim.body), [0, 5])
    with pytest.raises(pympm.InvalidInputError, match="body"):
        sim.set_body(right, 99)
