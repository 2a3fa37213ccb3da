"""Mohr-Coulomb as a material of the time step: every particle stays on or
inside the yield surface, plastic strain accumulates only where the return
acted, and bad parameters are refused with a message naming them."""
import numpy as np
import pytest

import pympm


def principal(stress):
    """Ascending principal stresses of the plane-strain field (n, 4)."""
    s = stress
    S = np.zeros((len(s), 3, 3))
    S[:, 0, 0], S[:, 1, 1], S[:, 2, 2] = s[:, 0], s[:, 1], s[:, 2]
    S[:, 0, 1] = S[:, 1, 0] = s[:, 3]
    return np.linalg.eigvalsh(S)


def collapse(material, steps=1500):
    grid = pympm.Grid(h=0.1, nx=60, ny=20, bc={"ymin": "fixed", "xmin": "slip", "xmax": "slip"})
    scene = pympm.Scene(grid, interp="ugimp", dt=2e-4, gravity=(0.0, -9.81))
    scene.add_particles(pympm.geometry.rectangle(2.5, 0.0, 3.5, 1.5, h=0.1), material)
    sim = scene.build()
    sim.run(steps)
    return sim


def test_sand_column_collapses_on_the_yield_surface():
    sand = pympm.MohrCoulomb(E=20e6, nu=0.4, rho=1900.0, c=0.0, phi=35.0, psi=5.0)
    sim = collapse(sand)
    ev = principal(sim.stress)
    phi = np.radians(sand.phi)
    f = 0.5 * (ev[:, 2] - ev[:, 0]) + 0.5 * (ev[:, 0] + ev[:, 2]) * np.sin(phi)
    # The return puts the trial stress S on the surface; the objective
    # push-forward sigma = dF S dF^T / dJ that follows moves it off by
    # O(dt |L|) relative (measured at most 6e-6 here; dt |L| < 2e-3).
    assert np.all(f <= 1e-4 * (np.abs(ev).max(axis=1) + 1.0))
    # a cohesionless column 1.5 m high on a 1 m base cannot stand: it spreads
    assert sim.pos[:, 0].min() < 2.4 and sim.pos[:, 0].max() > 3.6
    assert sim.state.shape[1] == 3 and sim.state[:, 0].max() > 0.0
    assert np.all(sim.state[:, 2] == 0.0)  # no cut-off without e_max
    assert np.all(sim.state[:, 0] >= 0.0)


def test_strong_clay_stays_elastic():
    """With a cohesion far above the self-weight stresses no point yields and
    the run is identical to the elastic one (the return is never applied)."""
    clay = pympm.MohrCoulomb(E=20e6, nu=0.4, rho=1900.0, c=1e7, phi=1.0, psi=0.0)
    sim = collapse(clay, steps=300)
    el = collapse(pympm.Elastic(E=20e6, nu=0.4, rho=1900.0), steps=300)
    assert np.all(sim.state == 0.0)
    assert np.array_equal(sim.stress, el.stress) and np.array_equal(sim.pos, el.pos)


@pytest.mark.parametrize("kw, word", [(dict(c=-1.0), "cohesion"), (dict(phi=95.0), "friction"),
                                      (dict(psi=40.0), "dilation"), (dict(c=0.0, phi=0.0), "zero")])
def test_bad_parameters_are_refused(kw, word):
    p = dict(E=20e6, nu=0.4, rho=1900.0, c=1e3, phi=30.0, psi=0.0)
    p.update(kw)
    grid = pympm.Grid(h=0.1, nx=10, ny=10)
    scene = pympm.Scene(grid, dt=1e-4)
    scene.add_particles(pympm.geometry.rectangle(0.2, 0.2, 0.4, 0.4, h=0.1), pympm.MohrCoulomb(**p))
    with pytest.raises(pympm.InvalidInputError, match=word):
        scene.build()
