"""Quadratic and cubic B-splines (interp "bspline2", "bspline3") through the
Python API: TOML, checkpoint and restart, the weights at the box sides,
a block pushed against a slip wall, bad names."""
import hashlib

import numpy as np
import pytest

import pympm
from pympm import geometry
from pympm.scene_file import scene_from_dict

SPLINES = ("bspline2", "bspline3")


def digest(sim):
    h = hashlib.sha256()
    for name in ("pos", "vel", "F", "stress"):
        h.update(np.ascontiguousarray(getattr(sim, name)).tobytes())
    return h.hexdigest()


def block(interp, threads=1):
    """An elastic block thrown against the slip wall xmin, on a fixed base."""
    grid = pympm.Grid(h=0.05, nx=30, ny=16, bc={"xmin": "slip", "ymin": "fixed"})
    sc = pympm.Scene(grid, interp=interp, dt=2e-4, gravity=(0.0, -9.81), threads=threads)
    sc.add_particles(geometry.rectangle(0.0, 0.0, 0.5, 0.3, h=0.05), pympm.Elastic(2e6, 0.3, 1800),
                     velocity=(-0.5, 0.0))
    return sc.build()


@pytest.mark.parametrize("interp", SPLINES)
def test_weights_at_the_box_sides(interp):
    """Partition of unity and linear completeness up to the sides; nothing on
    the padding nodes; the side node interpolates (weight 1 on the side)."""
    grid = pympm.Grid(origin=(-0.2, 0.3), h=0.1, nx=6, ny=5)
    rng = np.random.default_rng(7)
    lo, hi = np.array([-0.2, 0.3]), np.array([0.4, 0.8])
    pos = lo + (hi - lo) * rng.random((500, 2))
    pos[:50, 0] = lo[0]                      # on the side x = xmin
    wt = pympm.interp_weights(grid, interp, pos, np.full((500, 2), 0.025))
    xi = grid.origin[0] + wt["node_i"] * grid.h
    yi = grid.origin[1] + wt["node_j"] * grid.h
    assert np.allclose(wt["w"].sum(axis=1), 1.0, rtol=0, atol=1e-14)
    assert np.allclose((wt["w"] * xi).sum(axis=1), pos[:, 0], rtol=0, atol=1e-14)
    assert np.allclose((wt["w"] * yi).sum(axis=1), pos[:, 1], rtol=0, atol=1e-14)
    assert np.allclose((wt["gx"] * xi).sum(axis=1), 1.0, rtol=0, atol=1e-12)
    pad = (wt["node_i"] < 0) | (wt["node_i"] > grid.nx) | (wt["node_j"] < 0) | (wt["node_j"] > grid.ny)
    assert np.all(wt["w"][pad] == 0.0) and np.all(wt["gx"][pad] == 0.0)
    on_side = (wt["node_i"][:50] == 0) & (wt["w"][:50] != 0.0)
    side_weight = np.where(on_side, wt["w"][:50], 0.0).sum(axis=1)
    assert np.allclose(side_weight, 1.0, rtol=0, atol=1e-14)


@pytest.mark.parametrize("interp", SPLINES)
def test_block_stays_inside_the_slip_wall(interp):
    sim = block(interp)
    sim.run(400, progress=False)
    assert np.all(sim.pos[:, 0] >= 0.0)
    assert np.all(np.isfinite(sim.stress))
    # the wall stopped the block: its centre of mass moved less than it
    # would have in free flight (0.5 m/s for 0.08 s = 0.04 m)
    assert sim.pos[:, 0].mean() > 0.25 - 0.04 + 0.01


@pytest.mark.parametrize("interp", SPLINES)
def test_threads_and_checkpoint_are_bitwise(interp, tmp_path):
    a = block(interp, threads=1)
    a.run(300, progress=False)
    b = block(interp, threads=2)
    b.run(120, progress=False, checkpoint=tmp_path / "c.h5")
    c = pympm.Simulation.resume(tmp_path / "c.h5", threads=2)
    assert c.solver["interp"] == interp
    c.run(180, progress=False)
    assert digest(c) == digest(a)


def test_toml_and_bad_names():
    data = {"grid": {"h": 0.1, "nx": 8, "ny": 8, "bc": {"ymin": "slip"}},
            "solver": {"interp": "bspline3", "dt": 1e-4},
            "material": [{"name": "m", "kind": "elastic", "E": 1e6, "nu": 0.3, "rho": 1000.0}],
            "body": [{"shape": "rectangle", "x0": 0.2, "y0": 0.0, "x1": 0.6, "y1": 0.4,
                      "material": "m"}]}
    scene, _ = scene_from_dict(data)
    sim = scene.build()
    assert sim.solver["interp"] == "bspline3"
    sim.run(5, progress=False)
    sim.set_solver(interp="bspline2")
    sim.run(5, progress=False)
    assert sim.solver["interp"] == "bspline2"
    with pytest.raises(pympm.InvalidInputError, match="interp"):
        sim.set_solver(interp="bspline4")
    with pytest.raises(pympm.InvalidInputError, match="interp"):
        pympm.Scene(pympm.Grid(h=0.1, nx=4, ny=4), interp="bspline", dt=1e-3)
