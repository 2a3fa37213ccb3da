"""Velocity regions as handles, and solver keys shared by the API, TOML and C."""
import inspect
import textwrap

import numpy as np
import pytest

import pympm
from pympm import solver
from pympm.scene_file import load_scene
from pympm_testutil import block_scene

TOP = 0.4  # top of block_scene's block [m]
PLATE = (0.3, 0.9, TOP - 0.03, TOP + 0.03)  # the node row y = 0.4


def pressed():
    """The block of block_scene with a plate region on its top row of nodes."""
    return block_scene(gravity=(0.0, 0.0)).build()


# ------------------------------------------------------------------ handles
def test_add_returns_a_handle():
    sim = pressed()
    r = sim.add_velocity_region(PLATE, vy=-0.01)
    assert isinstance(r, pympm.VelocityRegion)
    assert r.id == 0 and int(r) == 0 and r.sim is sim
    assert r.components == ("vy",) and "vy" in repr(r)
    r2 = sim.add_velocity_region((0.3, 0.9, -0.03, 0.03), vx=0.0, vy=0.0)
    assert r2.id == 1 and r2.components == ("vx", "vy")
    assert sim.velocity_regions == (r, r2)


def test_handle_and_id_are_the_same_region():
    """The same run driven through the handle and through the integer id
    (the older methods) gives the same bits."""
    a, b = pressed(), pressed()
    ra = a.add_velocity_region(PLATE, vy=-0.01)
    rb = b.add_velocity_region(PLATE, vy=-0.01)
    a.run(20)
    b.run(20)
    assert np.array_equal(ra.reaction, b.velocity_region_reaction(rb.id))
    assert np.array_equal(ra.reaction, b.velocity_region_reaction(rb))
    assert ra.reaction[1] < 0  # the force on the material: the plate pushes it down
    ra.set(vy=-0.02)
    b.set_velocity_region(rb.id, vy=-0.02)
    box = (PLATE[0], PLATE[1], PLATE[2] - 0.1, PLATE[3] - 0.1)  # one node row down
    ra.move(box)
    b.move_velocity_region(rb.id, box)
    a.run(10)
    b.run(10)
    assert np.array_equal(a.pos, b.pos) and np.array_equal(a.vel, b.vel)
    assert np.array_equal(ra.reaction, rb.reaction)


def test_handle_sets_the_plate_velocity():
    sim = pressed()
    plate = sim.add_velocity_region(PLATE, vy=-0.01)
    sim.run(5)
    top = sim.pos[:, 1] > TOP - 0.05
    v0 = sim.vel[:, 1][top].mean()
    plate.set(vy=0.0)
    sim.run(30)
    assert v0 < 0 and abs(sim.vel[:, 1][top].mean()) < abs(v0)


def test_handle_checks():
    sim, other = pressed(), pressed()
    r = sim.add_velocity_region(PLATE, vy=-0.01)
    foreign = other.add_velocity_region(PLATE, vy=-0.01)
    with pytest.raises(pympm.InvalidInputError, match="^vx: region 0 leaves it free"):
        r.set(vx=1.0, vy=0.0)
    with pytest.raises(pympm.InvalidInputError, match="^vy: region 0 prescribes it"):
        r.set()
    with pytest.raises(pympm.InvalidInputError, match="^id: .*another simulation"):
        sim.velocity_region_reaction(foreign)
    with pytest.raises(pympm.InvalidInputError, match="^box"):
        r.move((0, 1, 0))
    assert r != foreign and r == sim.velocity_regions[0] and len({r, sim.velocity_regions[0]}) == 1


def test_handles_after_resume(tmp_path):
    sim = pressed()
    sim.add_velocity_region(PLATE, vy=-0.01)
    sim.run(5, checkpoint=tmp_path / "c.h5")
    back = pympm.Simulation.resume(tmp_path / "c.h5")
    (r,) = back.velocity_regions
    assert r.components == ("vy",)
    r.set(vy=-0.02)
    back.run(1)


# ------------------------------------------------------------------ solver keys
def test_one_list_of_solver_keys():
    sig = inspect.signature(pympm.Scene).parameters
    assert set(solver.KEYS) <= set(sig)
    assert tuple(pympm.Scene(pympm.Grid(h=0.1, nx=4, ny=4), dt=1e-3).solver) == solver.SOLVER_KEYS
    assert tuple(pressed().solver) == solver.SOLVER_KEYS
    for key in solver.KEYS:
        assert f"    {key} : " in pympm.Scene.__doc__
    with pytest.raises(TypeError):
        pympm.Scene(pympm.Grid(h=0.1, nx=4, ny=4))  # dt is required
    with pytest.raises(TypeError):
        pympm.Scene(pympm.Grid(h=0.1, nx=4, ny=4), dt=1e-3, cfl=0.3)


def scene_file(tmp_path, solver_lines):
    path = tmp_path / "s.toml"
    path.write_text(textwrap.dedent("""\
        [grid]
        h = 0.1
        nx = 12
        ny = 12
        bc = { ymin = "slip" }
        [solver]
        gravity = [0.0, -9.81]
        """) + solver_lines + textwrap.dedent("""\
        [[material]]
        name = "soil"
        kind = "elastic"
        E = 1e6
        nu = 0.3
        rho = 1000.0
        [[body]]
        shape = "rectangle"
        x0 = 0.4
        y0 = 0.0
        x1 = 0.8
        y1 = 0.4
        material = "soil"
        """))
    return path


def test_toml_sets_courant_and_dt_max(tmp_path):
    scene, _ = load_scene(scene_file(tmp_path, 'dt = "auto"\ncourant = 0.5\ndt_max = 1e-5\n'))
    sim = scene.build()
    assert sim.solver["dt"] == "auto"
    assert sim.solver["courant"] == 0.5 and sim.solver["dt_max"] == 1e-5
    sim.run(3)
    assert sim.last_dt == 1e-5  # the bound is below the Courant step of this block
    same = block_scene(dt="auto", courant=0.5, dt_max=1e-5).build()
    same.run(3)
    assert np.array_equal(sim.pos, same.pos)


def test_toml_courant_sets_the_step(tmp_path):
    sims = []
    for c in (0.2, 0.4):
        scene, _ = load_scene(scene_file(tmp_path, f'dt = "auto"\ncourant = {c}\n'))
        sims.append(scene.build())
        sims[-1].run(1)
    assert sims[1].last_dt == pytest.approx(2 * sims[0].last_dt, rel=1e-12)
    api = block_scene(dt="auto", courant=0.4).build()
    api.run(1)
    assert api.last_dt == sims[1].last_dt


@pytest.mark.parametrize("lines, name", [
    ('dt = 1e-4\ndt_max = 1e-3\n', "dt_max"),
    ('dt = "auto"\ncourant = "x"\n', "courant"),
    ('dt = "auto"\ncourant = 3.0\n', "courant"),
])
def test_toml_bad_solver_keys_are_named(tmp_path, lines, name):
    with pytest.raises(pympm.InvalidInputError, match=name):
        load_scene(scene_file(tmp_path, lines))[0].build()
