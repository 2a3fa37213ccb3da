"""Bad input is refused with a pympm error naming the parameter (issue 14).

One regression test per defect of the issue (D1-D9, the grid size overflow,
raw conversion errors); every scene here is a few particles for a few steps.
"""
import math
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import pympm
from pympm import geometry
from pympm.plasticity import mohr_coulomb_return
from pympm.scene_file import scene_from_dict

ROOT = Path(__file__).resolve().parents[1]
BIG = 2 ** 63


def small_sim(velocity=(0.0, 0.0), interp="mpm", material=None, bc=None, **kw):
    """The issue's scene: a 0.2 m elastic square in a 1.2 m free box."""
    sc = pympm.Scene(pympm.Grid(h=0.1, nx=12, ny=12, bc=bc), interp, dt=1e-3, **kw)
    sc.add_particles(geometry.rectangle(0.4, 0.4, 0.6, 0.6, h=0.1),
                     material or pympm.Elastic(1e6, 0.3, 1000), velocity=velocity)
    return sc.build()


def scene_dict(**run):
    """A TOML scene as tomllib parses it."""
    d = {"grid": {"h": 0.1, "nx": 12, "ny": 12, "bc": {"ymin": "slip"}},
         "solver": {"dt": 1e-4, "gravity": [0.0, -9.81]},
         "material": [{"name": "m", "kind": "elastic", "E": 1e6, "nu": 0.3, "rho": 1000.0}],
         "body": [{"shape": "rectangle", "x0": 0.4, "y0": 0.0, "x1": 0.6, "y1": 0.2,
                   "material": "m"}]}
    if run:
        d["run"] = run
    return d


def setter(field, comp, value, at=10):
    """A run callback writing ``value`` into component ``comp`` of particle 0
    at step ``at`` (the whole entry of a scalar field)."""
    def cb(sim, step, time):
        if step == at:
            view = getattr(sim, field)
            if view.ndim == 1:
                view[0] = value
            else:
                view[0, comp] = value
    return cb


# ------------------------------------------------------------------ D1
def test_d1_run_does_not_return_with_a_particle_outside_the_box():
    sim = small_sim(velocity=(100.0, 0.0))
    with pytest.raises(pympm.BoundsError, match="outside the box") as exc:
        sim.run(7)  # step 7 carries x to 1.275 > 1.2
    assert exc.value.step == 7 and exc.value.particle is not None


def test_d1_run_with_callbacks_and_t_end_checks_the_last_step_too():
    with pytest.raises(pympm.BoundsError, match="outside the box"):
        small_sim(velocity=(100.0, 0.0)).run(7, every=5, callback=lambda s, k, t: False)
    with pytest.raises(pympm.BoundsError, match="outside the box"):
        small_sim(velocity=(100.0, 0.0)).run_until(0.007)


def test_d1_absurd_F_from_a_callback_is_caught_by_the_end_of_run():
    # Gauss points mapped by F: F11 = 1e6 throws the domain off the grid
    sim = small_sim(interp="gauss2")
    with pytest.raises(pympm.BoundsError, match="mapped by F"):
        sim.run(10, every=10, callback=setter("F", 0, 1e6))


def test_d1_valid_runs_still_pass():
    sim = small_sim(velocity=(1.0, 0.0))
    assert sim.run(7, every=5, callback=lambda s, k, t: False) == 7


# ------------------------------------------------------------------ D2
@pytest.mark.parametrize("time, step, name", [(math.nan, 0, "time"), (math.inf, 0, "time"),
                                              (0.0, -1, "step"), (0.0, 1.5, "step"),
                                              ("x", 0, "time"), (0.0, BIG, "step")])
def test_d2_set_time(time, step, name):
    sim = small_sim()
    with pytest.raises(pympm.InvalidInputError, match=f"^{name}:"):
        sim.set_time(time, step)
    assert (sim.time, sim.step) == (0.0, 0)
    sim.set_time(0.5, 3)
    assert (sim.time, sim.step) == (0.5, 3)


# ------------------------------------------------------------------ D3, D4
@pytest.mark.parametrize("interp, field, comp, value, err, words", [
    ("mpm", "mass", 0, 0.0, pympm.InvalidInputError, "mass 0"),
    ("mpm", "mass", 0, -1.0, pympm.InvalidInputError, "mass -1"),
    ("mpm", "vol0", 0, -1.0, pympm.InvalidInputError, "vol0"),
    ("ugimp", "half0", 0, 0.0, pympm.InvalidInputError, "half0"),
    ("gauss2", "half0", 1, 0.0, pympm.InvalidInputError, "half0"),
    ("mpm", "F", 3, math.nan, pympm.NonFiniteError, "F F22"),
    ("mpm", "F", 0, -1.0, pympm.JacobianError, "det F"),
    ("mpm", "stress", 3, math.inf, pympm.NonFiniteError, "stress xy"),
    ("mpm", "vel", 1, math.nan, pympm.NonFiniteError, "vel[1]"),
    ("mpm", "pos", 0, 5.0, pympm.BoundsError, "outside the box"),
])
def test_d3_callback_writes_are_validated(interp, field, comp, value, err, words):
    sim = small_sim(interp=interp)
    with pytest.raises(err, match="after the run callback at step 10") as exc:
        sim.run(30, every=10, callback=setter(field, comp, value))
    assert words in str(exc.value) and exc.value.particle == 0 and exc.value.step == 10
    assert sim.step == 10  # refused before the next step used it


def test_d4_mohr_coulomb_state_is_validated():
    mc = pympm.MohrCoulomb(1e6, 0.3, 1000.0, 1e3, 30.0, 0.0)
    sim = small_sim(material=mc)
    with pytest.raises(pympm.NonFiniteError, match="state variable 0 = nan"):
        sim.run(20, every=10, callback=setter("state", 0, math.nan))
    sim = small_sim(material=mc)
    sim.state[2, 1] = math.inf  # between runs: refused when the run starts
    with pytest.raises(pympm.NonFiniteError, match="particle 2: state variable 1"):
        sim.run(1)


def test_d3_valid_callback_writes_pass_and_count_as_before():
    # a callback that writes valid values changes nothing the run derived
    # at its start (e.g. the light-node threshold): same result as a run
    # that writes the same values between two runs
    a, b = small_sim(velocity=(1.0, 0.0)), small_sim(velocity=(1.0, 0.0))
    a.run(20, every=10, callback=setter("vel", 0, 2.0))
    b.run(10)
    b.vel[0, 0] = 2.0
    b.run(10)
    assert np.array_equal(a.pos, b.pos) and np.array_equal(a.vel, b.vel)


# ------------------------------------------------------------------ D5
@pytest.mark.parametrize("key, value", [("steps", 1.5), ("every", 1.5), ("steps", -1),
                                        ("steps", math.nan), ("every", math.inf),
                                        ("steps", "10"), ("steps", True), ("steps", BIG)])
def test_d5_toml_run_counts_are_checked_like_the_api(key, value):
    with pytest.raises(pympm.InvalidInputError) as toml_err:
        scene_from_dict(scene_dict(**{key: value}))
    with pytest.raises(pympm.InvalidInputError) as api_err:
        small_sim().run(**{"steps": 1, key: value})
    assert toml_err.value.message == f"run.{api_err.value.message}"
    assert api_err.value.message.startswith(f"{key}:")


def test_d5_valid_run_table():
    _, run = scene_from_dict(scene_dict(steps=10.0, every=5, stop_ratio=0, output="a.h5"))
    assert run == {"steps": 10, "every": 5, "stop_ratio": 0.0, "output": "a.h5"}
    assert type(run["steps"]) is int
    for key, value in (("t_end", math.nan), ("stop_ratio", -1.0),
                       ("max_energy_growth", "x"), ("output", 3)):
        with pytest.raises(pympm.InvalidInputError, match=f"^run.{key}:"):
            scene_from_dict(scene_dict(**{key: value}))


# ------------------------------------------------------------------ D6
@pytest.mark.parametrize("bc", [[], {}, ["fixed"], "fixed"])
def test_d6_toml_bc_must_be_a_table_of_sides(bc):
    d = scene_dict()
    d["grid"]["bc"] = bc
    with pytest.raises(pympm.InvalidInputError, match="grid.bc: expected a table") as exc:
        scene_from_dict(d)
    assert "ymin" in str(exc.value) and "omit bc" in str(exc.value)
    del d["grid"]["bc"]  # every side free: still a legitimate scene
    scene, _ = scene_from_dict(d)
    assert set(scene.grid.bc.values()) == {"free"}


# ------------------------------------------------------------------ D7
def test_d7_particle_set_shapes_are_checked_never_reshaped():
    ps = geometry.rectangle(0.0, 0.0, 0.4, 0.2, h=0.1)
    with pytest.raises(pympm.InvalidInputError, match=r"pos: expected shape \(n, 2\).*\.T"):
        pympm.ParticleSet(ps.pos.T, ps.vol0, ps.half0)
    with pytest.raises(pympm.InvalidInputError, match=r"half0: expected shape \(n, 2\)"):
        pympm.ParticleSet(ps.pos, ps.vol0, ps.half0.T)
    with pytest.raises(pympm.InvalidInputError, match=r"vol0: expected shape \(n,\)"):
        pympm.ParticleSet(ps.pos, ps.vol0[:, None], ps.half0)
    with pytest.raises(pympm.InvalidInputError, match="vol0: expected shape.*disagree"):
        pympm.ParticleSet(ps.pos, ps.vol0[1:], ps.half0)
    with pytest.raises(pympm.InvalidInputError, match="vol0: initial volumes must be > 0"):
        pympm.ParticleSet(ps.pos, -ps.vol0, ps.half0)
    with pytest.raises(pympm.InvalidInputError, match="pos: non-finite value at particle 3"):
        pympm.ParticleSet(np.where(np.arange(len(ps))[:, None] == 3, np.nan, ps.pos),
                          ps.vol0, ps.half0)
    with pytest.raises(pympm.InvalidInputError, match="pos: cannot convert"):
        pympm.ParticleSet("abc", ps.vol0, ps.half0)
    same = pympm.ParticleSet(ps.pos.T.T, ps.vol0, ps.half0)  # (n, 2), not contiguous
    assert np.array_equal(same.pos, ps.pos)


# ------------------------------------------------------------------ D8
def test_d8_non_finite_mohr_coulomb_return_raises():
    with pytest.raises(pympm.NonFiniteError, match="point 0 is not finite") as exc:
        mohr_coulomb_return(-1e305 * np.diag([3.0, 1, 1]), 1e7, 0.3, 1e3, 30, 5)
    assert exc.value.particle == 0
    out, region = mohr_coulomb_return(-1e5 * np.diag([3.0, 1, 1]), 1e7, 0.3, 1e3, 30, 5)
    assert np.isfinite(out).all()
    for name, args in (("E", ("x", 0.3, 1e3, 30, 5)), ("phi", (1e7, 0.3, 1e3, math.nan, 5))):
        with pytest.raises(pympm.InvalidInputError, match=f"^{name}:"):
            mohr_coulomb_return(np.eye(3), *args)


# ------------------------------------------------------------------ D9
@pytest.mark.parametrize("snaps", [[math.nan], [0.001, math.inf], ["x"], 3.0])
def test_d9_snapshot_times_are_checked(tmp_path, snaps):
    sim = small_sim()
    with pytest.raises(pympm.InvalidInputError, match="^snapshots:"):
        sim.run(2, output=tmp_path / "run.h5", snapshots=snaps)
    assert sim.step == 0 and not (tmp_path / "run.h5").exists()


# ------------------------------------------------------------------ grid size
def test_grid_size_is_checked_without_overflow():
    sc = pympm.Scene(pympm.Grid(h=0.1, nx=BIG - 1, ny=12), dt=1e-3)
    sc.add_particles(geometry.rectangle(0.4, 0.4, 0.6, 0.6, h=0.1), pympm.Elastic(1e6, 0.3, 1000))
    with pytest.raises(pympm.InvalidInputError, match="too large") as exc:
        sc.build()
    msg = str(exc.value)
    assert "9223372036854775807 x 12 cells" in msg and "1.568e+20 nodes" in msg
    assert "-922" not in msg


# ------------------------------------------------------------------ conversions
@pytest.mark.parametrize("kw, name", [
    ({"dt": "fast"}, "dt"), ({"dt": math.nan}, "dt"), ({"dt": "auto", "dt_max": "x"}, "dt_max"),
    ({"dt": "auto", "dt_max": math.nan}, "dt_max"), ({"dt": "auto", "dt_max": -1.0}, "dt_max"),
    ({"dt": 1e-3, "pic": "x"}, "pic"), ({"dt": 1e-3, "damping": math.inf}, "damping"),
    ({"dt": 1e-3, "threads": math.nan}, "threads"), ({"dt": 1e-3, "threads": BIG}, "threads"),
    ({"dt": 1e-3, "n_state": math.inf}, "n_state"), ({"dt": 1e-3, "gravity": 9.81}, "gravity"),
    ({"dt": 1e-3, "gravity": ("a", 0)}, "gravity"), ({"dt": 1e-3, "courant": "x"}, "courant"),
    ({"dt": 1e-3, "scheme": ["usf"]}, "scheme"), ({"dt": 10 ** 400}, "dt"),
])
def test_scene_parameters_are_named(kw, name):
    with pytest.raises(pympm.InvalidInputError, match=f"^{name}:"):
        pympm.Scene(pympm.Grid(h=0.1, nx=12, ny=12), **kw)


def test_particle_and_run_parameters_are_named():
    sc = pympm.Scene(pympm.Grid(h=0.1, nx=12, ny=12), dt=1e-3)
    ps = geometry.rectangle(0.4, 0.4, 0.6, 0.6, h=0.1)
    mat = pympm.Elastic(1e6, 0.3, 1000)
    for kw, name in (({"body": math.nan}, "body"), ({"body": "1"}, "body"),
                     ({"velocity": "x"}, "velocity"), ({"velocity": (math.nan, 0)}, "velocity"),
                     ({"stress": (0, 0, 0, math.inf)}, "stress")):
        with pytest.raises(pympm.InvalidInputError, match=f"^{name}:"):
            sc.add_particles(ps, mat, **kw)
    sim = small_sim()
    calls = [({"steps": math.nan}, "steps"), ({"steps": BIG}, "steps"),
             ({"steps": 1, "every": "1"}, "every"), ({"steps": 1, "t_end": "x"}, "t_end"),
             ({"steps": 1, "every": 1, "stop_ratio": math.nan}, "stop_ratio"),
             ({"steps": 1, "every": 1, "max_energy_growth": "x"}, "max_energy_growth")]
    for kw, name in calls:
        with pytest.raises(pympm.InvalidInputError, match=f"^{name}:"):
            sim.run(**kw)
    checks = [(lambda: sim.run_until(math.nan), "t_end"),
              (lambda: sim.drive(np.zeros((2, 2)), math.nan), "steps"),
              (lambda: sim.drive([[0, math.nan], [0, 0]], 1), "L"),
              (lambda: sim.drive("ab", 1), "L"),
              (lambda: sim.set_body(0, math.nan), "body"),
              (lambda: sim.grid_field("mass", body="x"), "body"),
              (lambda: sim.add_velocity_region((0, 0.2, 0, "x"), vx=0.0), "box"),
              (lambda: sim.add_velocity_region((0, 0.2, 0, 0.2), vx="x"), "vx"),
              (lambda: sim.move_velocity_region(math.nan, (0, 0.2, 0, 0.2)), "id"),
              (lambda: sim.velocity_region_reaction(BIG), "id"),
              (lambda: sim.set_velocity_region("a", vx=1.0), "id"),
              (lambda: sim.settle(tol=math.nan), "tol"),
              (lambda: sim.settle(max_steps=1.5), "max_steps"),
              (lambda: sim.set_solver(dt_max=1e-3), "dt_max"),
              (lambda: sim.set_solver(dt="auto", dt_max=math.inf), "dt_max")]
    for call, name in checks:
        with pytest.raises(pympm.InvalidInputError, match=f"^{name}:"):
            call()
    assert sim.step == 0


def test_bad_vol0_is_reported_as_vol0():
    sc = pympm.Scene(pympm.Grid(h=0.1, nx=12, ny=12), dt=1e-3)
    ps = geometry.rectangle(0.4, 0.4, 0.6, 0.6, h=0.1)
    sc.add_particles(ps, pympm.Elastic(1e6, 0.3, 1000))
    sim = sc.build()
    sim.vol0[1] = -1.0  # the mass is still positive: vol0 is named
    with pytest.raises(pympm.InvalidInputError, match="particle 1: vol0"):
        sim.check()


def test_set_solver_switches_between_fixed_and_automatic_dt():
    sim = small_sim()
    sim.set_solver(dt="auto")  # no courant= needed: the default 0.3
    assert sim.solver["dt"] == "auto" and sim.solver["courant"] == 0.3
    assert sim.solver["dt_max"] is None
    sim.set_solver(dt="auto", dt_max=1e-3, courant=0.5)
    assert sim.solver["dt_max"] == 1e-3 and sim.solver["courant"] == 0.5
    sim.set_solver(damping=0.1)  # other changes keep the automatic step
    assert sim.solver["dt"] == "auto" and sim.solver["courant"] == 0.5
    sim.set_solver(dt=1e-4)  # back to a fixed step: Courant number and bound dropped
    assert sim.solver["dt"] == 1e-4 and sim.solver["courant"] == 0.0
    assert sim.solver["dt_max"] is None
    sim.run(2)
    assert sim.last_dt == 1e-4


def test_toml_conversion_errors_are_pympm_errors():
    cases = [(("grid", "nx"), math.nan, "nx"), (("grid", "h"), "x", "h"),
             (("solver", "dt"), "fast", "dt"), (("solver", "threads"), math.inf, "threads")]
    for (table, key), value, name in cases:
        d = scene_dict()
        d[table][key] = value
        with pytest.raises(pympm.InvalidInputError, match=f"^{name}"):
            scene_from_dict(d)
    d = scene_dict()
    d["body"][0]["id"] = 1.5
    with pytest.raises(pympm.InvalidInputError, match="^body:"):
        scene_from_dict(d)
    d = scene_dict()
    d["material"] = {"name": "m"}
    with pytest.raises(pympm.InvalidInputError, match="^material: expected an array"):
        scene_from_dict(d)


def test_cli_prints_one_line_for_bad_toml(tmp_path):
    scene = tmp_path / "bad.toml"
    scene.write_text('[grid]\nh = 0.1\nnx = 12\nny = 12\nbc = []\n[solver]\ndt = 1e-4\n')
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    r = subprocess.run([sys.executable, "-m", "pympm", "run", str(scene), "-q"],
                       capture_output=True, text=True, env=env, timeout=60)
    assert r.returncode == 1
    assert r.stderr.count("\n") == 1 and "grid.bc: expected a table" in r.stderr


def test_grid_counts_beyond_int64_are_named():
    with pytest.raises(pympm.InvalidInputError, match="^nx:"):
        pympm.Scene(pympm.Grid(h=0.1, nx=BIG, ny=12), dt=1e-3)
    d = scene_dict()
    d["grid"]["ny"] = BIG
    with pytest.raises(pympm.InvalidInputError, match="^ny:"):
        scene_from_dict(d)
