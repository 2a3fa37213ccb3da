"""Zero-copy views: shapes, sharing with C, lifetime, read-only fields."""
import gc

import numpy as np
import pytest

import pympm
from pympm import geometry
from pympm_testutil import block_scene

F64 = ["pos", "vel", "mass", "vol0", "half0", "F", "stress", "state"]
# numpy's (n, k): k components per particle; None marks the (n,) scalar fields
NCOMP = {"pos": 2, "vel": 2, "mass": None, "vol0": None, "half0": 2, "F": 4, "stress": 4,
         "state": 0, "material": None, "body": None}


def test_shapes_and_dtypes(sim):
    for name, nc in NCOMP.items():
        v = getattr(sim, name)
        assert v.shape == ((sim.n,) if nc is None else (sim.n, nc)), name
        assert v.dtype == (np.int32 if name in ("material", "body") else np.float64)
        assert not v.flags.owndata, name


def test_views_are_strided_struct_of_arrays(sim):
    """One C array per component: a column is contiguous, a row strided."""
    pos = sim.pos
    assert pos.strides[0] == 8 and pos.strides[1] >= 8 * sim.n
    assert pos[:, 0].flags.c_contiguous and not pos.flags.c_contiguous
    pos[3] = (0.55, 0.45)  # one particle's row, written through to C
    np.testing.assert_array_equal(sim.pos[3], (0.55, 0.45))
    assert sim.snapshot()["pos"][3].tolist() == [0.55, 0.45]


def test_initial_fields(sim):
    h, ppc = 0.1, 2
    np.testing.assert_allclose(sim.vol0, (h / ppc) ** 2)
    np.testing.assert_allclose(sim.half0, h / (2 * ppc))
    np.testing.assert_allclose(sim.mass, 1000.0 * (h / ppc) ** 2)
    np.testing.assert_array_equal(sim.F[:, [0, 3]], 1.0)
    np.testing.assert_array_equal(sim.F[:, [1, 2]], 0.0)
    assert np.all(sim.material == 0) and np.all(sim.body == 0)


def test_views_are_zero_copy(sim):
    a, b = sim.vel, sim.vel
    assert np.shares_memory(a, b)
    a[:, 0] = 2.5
    assert np.all(sim.vel[:, 0] == 2.5)
    e = sim.energy()  # C reads the written velocity
    np.testing.assert_allclose(e["momentum"][0], 2.5 * sim.mass.sum())
    np.testing.assert_allclose(e["kinetic"], 0.5 * sim.mass.sum() * 2.5 ** 2)


def test_c_writes_are_visible(sim):
    pos = sim.pos
    y0 = pos[:, 1].copy()
    sim.run(20)
    assert not np.array_equal(pos[:, 1], y0)  # same memory, updated by C
    assert sim.step == 20


def test_view_keeps_simulation_alive():
    sim = block_scene().build()
    pos, n = sim.pos, sim.n
    expected = pos.copy()
    del sim
    gc.collect()
    np.testing.assert_array_equal(pos, expected)
    assert pos.shape == (n, 2)
    pos[0, 0] += 1.0  # still writable memory


def test_read_only_fields(sim):
    for name in ("material", "body"):
        v = getattr(sim, name)
        assert not v.flags.writeable
        with pytest.raises(ValueError):
            v[0] = 1
        with pytest.raises(ValueError):
            v.flags.writeable = True
    for name in F64:
        assert getattr(sim, name).flags.writeable


def test_grid_fields(sim):
    sim.map()
    m = sim.grid_field("mass")
    x, y = sim.grid_nodes()
    assert m.shape == (len(y), len(x))
    np.testing.assert_allclose(m.sum(), sim.mass.sum(), rtol=1e-12)
    for name in ("momentum", "force", "fint"):
        assert sim.grid_field(name).shape == (len(y), len(x), 2)
    # box nodes lie on the grid lines
    g = sim.grid
    assert np.any(np.isclose(x, g.origin[0])) and np.any(np.isclose(x, g.extent[1]))
    # centre of mass from the grid equals that of the particles (linear reproduction)
    X = np.broadcast_to(x[None, :], m.shape)
    np.testing.assert_allclose((m * X).sum() / m.sum(), (sim.mass * sim.pos[:, 0]).sum()
                               / sim.mass.sum(), rtol=1e-10)
    with pytest.raises(pympm.InvalidInputError, match="velocity"):
        sim.grid_field("velocity")


def test_grid_field_stays_valid():
    """A field keeps its values after the next call, of another body or
    field, and after further steps."""
    sc = pympm.Scene(pympm.Grid(h=0.1, nx=12, ny=12), dt=1e-4, gravity=(0, -9.81),
                     contact=pympm.Contact())
    mat = pympm.Elastic(1e6, 0.3, 1000)
    sc.add_particles(geometry.rectangle(0.2, 0.2, 0.6, 0.4, h=0.1), mat, body=0)
    sc.add_particles(geometry.rectangle(0.2, 0.4, 0.6, 0.6, h=0.1), mat, body=1)
    sim = sc.build()
    sim.run(2)
    m0 = sim.grid_field("mass", body=0)
    kept = m0.copy()
    m1 = sim.grid_field("mass", body=1)
    sim.grid_field("momentum", body=1)
    sim.run(3)
    sim.grid_field("mass")
    np.testing.assert_array_equal(m0, kept)
    assert not np.array_equal(m0, m1)


def test_snapshot_is_a_copy(sim):
    snap = sim.snapshot()
    sim.vel[:, 0] = 1.0
    assert np.all(snap["vel"] == 0.0)
    assert snap["step"] == 0 and snap["time"] == 0.0
    assert set(NCOMP) <= set(snap)


def test_state_field():
    sim = block_scene(n_state=3).build()
    assert sim.state.shape == (sim.n, 3)
    sim.state[:, 2] = 7.0
    assert np.all(sim.snapshot()["state"][:, 2] == 7.0)


def test_solver_roundtrip(sim):
    s = sim.solver
    assert s["interp"] == "mpm" and s["scheme"] == "usf" and s["dt"] == 1e-4
    sim.set_solver(interp="gauss3", damping=0.2, scheme="musl")
    s = sim.solver
    assert (s["interp"], s["damping"], s["scheme"]) == ("gauss3", 0.2, "musl")
    with pytest.raises(pympm.InvalidInputError, match="bogus"):
        sim.set_solver(bogus=1)


def test_interp_weights_partition_of_unity():
    grid = pympm.Grid(h=0.5, nx=4, ny=4)
    rng = np.random.default_rng(1)
    pos = rng.uniform(0.5, 1.5, size=(20, 2))
    half = np.full((20, 2), 0.125)
    for interp, K in (("mpm", 4), ("ugimp", 9), ("gauss2", 16)):
        w = pympm.interp_weights(grid, interp, pos, half)
        assert w["w"].shape == (20, K) and w["node_i"].dtype == np.int64
        np.testing.assert_allclose(w["w"].sum(axis=1), 1.0, atol=1e-12)
        np.testing.assert_allclose(w["gx"].sum(axis=1), 0.0, atol=1e-10)
        np.testing.assert_allclose(w["gy"].sum(axis=1), 0.0, atol=1e-10)
    with pytest.raises(pympm.InvalidInputError, match="half"):
        pympm.interp_weights(grid, "mpm", pos, half[:5])


def test_bodies_materials_and_callables():
    grid = pympm.Grid(h=0.1, nx=10, ny=10)
    scene = pympm.Scene(grid, dt=1e-4)
    soft, stiff = pympm.Elastic(1e5, 0.3, 500.0), pympm.Elastic(1e7, 0.2, 2000.0)
    a = scene.add_particles(pympm.geometry.rectangle(0.2, 0.2, 0.4, 0.4, h=0.1), soft,
                            velocity=lambda p: np.column_stack([p[:, 1], -p[:, 0]]), body=3)
    sid = scene.add_material(stiff)
    b = scene.add_particles(pympm.geometry.disk(0.7, 0.7, 0.15, h=0.1), sid,
                            stress=(-1e3, -2e3, -1.5e3, 0.0), body=4)
    assert scene.add_material(soft) == 0 and sid == 1
    sim = scene.build()
    assert sim.n == b.stop and a == slice(0, 16)
    np.testing.assert_array_equal(sim.material[a], 0)
    np.testing.assert_array_equal(sim.material[b], 1)
    np.testing.assert_array_equal(sim.body[b], 4)
    np.testing.assert_allclose(sim.vel[a, 0], sim.pos[a, 1])
    np.testing.assert_allclose(sim.vel[a, 1], -sim.pos[a, 0])
    np.testing.assert_allclose(sim.stress[b], [[-1e3, -2e3, -1.5e3, 0.0]] * (b.stop - b.start))
    np.testing.assert_allclose(sim.mass[b], 2000.0 * 0.05 ** 2)
    assert [m.E for m in sim.materials] == [1e5, 1e7]
