"""Each exception class is raised by the case that should raise it."""
import numpy as np
import pytest

import pympm
from pympm import geometry, lib, ffi
from pympm._core import _check, context
from pympm_testutil import block_scene


def test_hierarchy():
    assert issubclass(pympm.InvalidInputError, ValueError)
    for cls in (pympm.InvalidInputError, pympm.BoundsError, pympm.JacobianError,
                pympm.NonFiniteError, pympm.ConvergenceError, pympm.OutputError,
                pympm.RunInterrupted, pympm.UnstableError):
        assert issubclass(cls, pympm.MpmError)


@pytest.mark.parametrize("E,nu,match", [(0.0, 0.3, "E"), (-1.0, 0.3, "E"),
                                        (1e6, 0.5, "nu"), (1e6, 0.7, "nu")])
def test_bad_elastic_parameters(E, nu, match):
    scene = pympm.Scene(pympm.Grid(h=0.1, nx=4, ny=4), dt=1e-4)
    scene.add_particles(geometry.rectangle(0.1, 0.1, 0.3, 0.3, h=0.1), pympm.Elastic(E, nu, 1000))
    with pytest.raises(pympm.InvalidInputError) as ei:
        scene.build()
    assert ei.value.code == lib.MPM_EINVAL
    assert match in ei.value.message


def test_bad_rho():
    with pytest.raises(pympm.InvalidInputError, match="rho"):
        pympm.Elastic(1e6, 0.3, 0.0)


@pytest.mark.parametrize("h", [0.0, -0.1, float("nan")])
def test_bad_cell_size(h):
    with pytest.raises(pympm.InvalidInputError, match="h"):
        pympm.Grid(h=h, nx=4, ny=4)


def test_bad_grid_args():
    with pytest.raises(pympm.InvalidInputError, match="nx"):
        pympm.Grid(h=0.1, nx=0, ny=4)
    with pytest.raises(pympm.InvalidInputError, match="side"):
        pympm.Grid(h=0.1, nx=4, ny=4, bc={"north": "fixed"})
    with pytest.raises(pympm.InvalidInputError, match="glue"):
        pympm.Grid(h=0.1, nx=4, ny=4, bc={"left": "glue"})
    g = pympm.Grid(h=0.1, nx=4, ny=4, bc={"bottom": "fixed", "right": "slip"})
    assert g.bc == {"xmin": "free", "xmax": "slip", "ymin": "fixed", "ymax": "free"}


@pytest.mark.parametrize("dt", [0.0, -1e-4])
def test_bad_dt(dt):
    with pytest.raises(pympm.InvalidInputError, match="dt"):
        block_scene(dt=dt).build()


def test_unknown_interp_and_scheme():
    grid = pympm.Grid(h=0.1, nx=4, ny=4)
    with pytest.raises(pympm.InvalidInputError, match="interp"):
        pympm.Scene(grid, interp="gauss5", dt=1e-4)
    with pytest.raises(pympm.InvalidInputError, match="scheme"):
        pympm.Scene(grid, scheme="xyz", dt=1e-4)
    with pytest.raises(pympm.InvalidInputError, match="interp"):
        pympm.interp_weights(grid, "cubic", [[0.2, 0.2]], [[0.05, 0.05]])


def test_wrong_shapes():
    scene = block_scene()
    ps = geometry.rectangle(0.1, 0.1, 0.3, 0.3, h=0.1)
    with pytest.raises(pympm.InvalidInputError, match="velocity"):
        scene.add_particles(ps, pympm.Elastic(1e6, 0.3, 1000), velocity=np.zeros((3, 2)))
    with pytest.raises(pympm.InvalidInputError, match="stress"):
        scene.add_particles(ps, pympm.Elastic(1e6, 0.3, 1000), stress=np.zeros((len(ps), 3)))
    with pytest.raises(pympm.InvalidInputError, match="material"):
        scene.add_particles(ps, 5)


def test_bad_run_args(sim):
    with pytest.raises(pympm.InvalidInputError, match="steps"):
        sim.run(-1)
    with pytest.raises(pympm.InvalidInputError, match="every"):
        sim.run(10, callback=lambda *a: False)


def test_particle_leaving_grid_is_bounds_error():
    # block moving right at 20 m/s reaches the edge of a 1.2 m box in ~0.02 s
    sim = block_scene(velocity=(20.0, 0.0), gravity=(0.0, 0.0), bc={}).build()
    with pytest.raises(pympm.BoundsError) as ei:
        sim.run(1000)
    err = ei.value
    assert err.code == lib.MPM_EBOUNDS
    assert err.step is not None and 0 < err.step <= 1000
    assert err.particle is not None and 0 <= err.particle < sim.n
    assert str(err.particle) in str(err) and err.message


def test_particle_outside_at_build_is_bounds_error():
    scene = block_scene(box=(1.0, 0.0, 1.4, 0.4))  # sticks out of the 1.2 m box
    with pytest.raises(pympm.BoundsError):
        scene.build()


def test_non_finite_stress():
    scene = block_scene()
    stress = np.zeros((scene.n, 4))
    stress[3, 0] = np.nan
    scene.bodies[0]["stress"] = stress
    with pytest.raises(pympm.NonFiniteError) as ei:
        scene.build()
    assert ei.value.code == lib.MPM_ENONFINITE


def test_non_finite_stress_in_run(sim):
    sim.stress[5, 0] = np.inf
    with pytest.raises(pympm.NonFiniteError) as ei:
        sim.run(5)
    assert ei.value.particle == 5


def test_inverted_jacobian(sim):
    sim.F[2, 0] = -1.0
    with pytest.raises(pympm.JacobianError) as ei:
        sim.check()
    assert ei.value.particle == 2


def test_output_error(sim, tmp_path):
    with pytest.raises(pympm.OutputError):
        sim.run(5, output=tmp_path / "no" / "such" / "dir" / "run.h5")


def test_run_interrupted_from_c(sim):
    stop = ffi.callback("int(void *, int64_t, double)", lambda user, step, t: 1)
    spec = ffi.new("mpm_run_spec *", {"n_steps": 10, "every": 2, "callback": stop})
    done = ffi.new("int64_t *")
    ctx = context()
    with pytest.raises(pympm.RunInterrupted) as ei:
        _check(lib.mpm_sim_run(ctx, sim._ptr, spec, done), ctx)
    assert ei.value.code == lib.MPM_EINTR
    assert done[0] == 2


def test_unstable_run():
    # about twice the Courant limit h / c: the energy grows from step to step
    sim = block_scene(dt=6e-3, gravity=(0, 0), bc={}, nx=40, ny=40,
                      box=(1.6, 1.6, 2.4, 2.4)).build()
    sim.vel[:, 0] = np.random.default_rng(0).normal(size=sim.n) * 1e-3
    with pytest.raises(pympm.UnstableError) as ei:
        sim.run(200, every=1, max_energy_growth=2.0)
    assert ei.value.code == lib.MPM_EUNSTABLE and ei.value.step is not None


@pytest.mark.parametrize("code,cls", [
    (lib.MPM_ENOMEM, pympm.OutOfMemoryError), (lib.MPM_EINVAL, pympm.InvalidInputError),
    (lib.MPM_EBOUNDS, pympm.BoundsError), (lib.MPM_EJACOBIAN, pympm.JacobianError),
    (lib.MPM_ENONFINITE, pympm.NonFiniteError), (lib.MPM_ENOCONV, pympm.ConvergenceError),
    (lib.MPM_EIO, pympm.OutputError), (lib.MPM_EINTR, pympm.RunInterrupted),
    (lib.MPM_EUNSTABLE, pympm.UnstableError)])
def test_status_mapping(code, cls):
    with pytest.raises(cls) as ei:
        _check(code)
    assert ei.value.code == code and ei.value.message
