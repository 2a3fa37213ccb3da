"""CPDI: exact internal forces of a homogeneous deformation at any
orientation to the grid (a sheared and rotated lattice, not only the
stretch along x of verification case homogeneous), and the weights'
moments for a general F."""
import numpy as np
import pytest

import pympm

H = 0.1


def deformed_block(interp, F, n=24, sigma=(1e5, -4e4, 3e4, 2e4)):
    """n x n particles of the lattice h/2 mapped by F about the box centre,
    uniform stress; returns the simulation after map() and the node mask of
    nodes farther than 2 h (in the deformed body) from its edges."""
    grid = pympm.Grid(h=H, nx=40, ny=40)
    c = np.array([2.0, 2.0])
    s = np.arange(n) * (H / 2) + H / 4 - n * H / 4
    X = np.array([(x, y) for y in s for x in s])
    F2 = np.array(F, float).reshape(2, 2)
    ps = pympm.ParticleSet(c + X @ F2.T, np.full(len(X), (H / 2) ** 2), np.full((len(X), 2), H / 4))
    scene = pympm.Scene(grid, interp=interp, dt=1e-4)
    scene.add_particles(ps, pympm.Elastic(1e6, 0.3, 1000.0), stress=sigma)
    sim = scene.build()
    sim.F[...] = np.ravel(F2)
    sim.map()
    gx, gy = sim.grid_nodes()
    xy = np.stack(np.meshgrid(gx, gy), axis=-1) - c
    Xn = xy @ np.linalg.inv(F2).T          # node positions in the undeformed block
    half = n * H / 4
    # the node's support (2 h in the deformed frame) inside the body
    reach = 2.0 * H * np.abs(np.linalg.inv(F2)).sum(axis=1).max()
    inner = (np.abs(Xn) < half - reach).all(axis=-1)
    return sim, inner


@pytest.mark.parametrize("F", [(1.13, 0.0, 0.0, 1.0), (1.1, 0.35, -0.2, 0.9),
                               (np.cos(0.5), -np.sin(0.5), np.sin(0.5), np.cos(0.5))])
def test_uniform_stress_gives_no_interior_force(F):
    sim, inner = deformed_block("cpdi", F)
    assert inner.sum() > 20
    f = sim.grid_field("fint")[inner]
    err = np.abs(f).max() / (1e5 * H)
    assert err < 1e-12, f"F = {F}: max |f_int| / (sigma h) = {err:.3e}"
    # the schemes that are not exact show the error the test looks for
    sim_u, _ = deformed_block("ugimp", F)
    assert np.abs(sim_u.grid_field("fint")[inner]).max() / (1e5 * H) > 1e-4


def test_weights_moments_for_a_general_F():
    grid = pympm.Grid(h=H, nx=10, ny=10)
    rng = np.random.default_rng(3)
    pos = rng.uniform(0.3, 0.7, size=(50, 2))
    half = rng.uniform(0.1, 0.5, size=(50, 2)) * H
    F = np.column_stack([1 + 0.3 * rng.uniform(-1, 1, 50), 0.3 * rng.uniform(-1, 1, 50),
                         0.3 * rng.uniform(-1, 1, 50), 1 + 0.3 * rng.uniform(-1, 1, 50)])
    w = pympm.interp_weights(grid, "cpdi", pos, half, F)
    xi, yi = w["node_i"] * H, w["node_j"] * H
    np.testing.assert_allclose(w["w"].sum(axis=1), 1.0, atol=1e-14)
    np.testing.assert_allclose((w["w"] * xi).sum(axis=1), pos[:, 0], atol=1e-14)
    np.testing.assert_allclose(w["gx"].sum(axis=1) * H, 0.0, atol=1e-12)
    np.testing.assert_allclose((w["gx"] * xi).sum(axis=1), 1.0, atol=1e-12)
    np.testing.assert_allclose((w["gy"] * xi).sum(axis=1), 0.0, atol=1e-12)
    np.testing.assert_allclose((w["gy"] * yi).sum(axis=1), 1.0, atol=1e-12)
