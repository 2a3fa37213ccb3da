"""Rigid translation at constant velocity across cell boundaries.

A free elastic block with zero stress and no body force (5 x 4 cells, 2 x 2
particles per cell, h = 0.1 m, E = 1 MPa) moves at a uniform velocity
v0 = (1.3, 0.7) m/s for 500 steps of dt = 1 ms: 6.5 cells in x and 3.5 in
y, so every particle crosses several cell boundaries in both directions.
The exact solution is x_p(t) = x_p(0) + v0 t, v_p(t) = v0, sigma = 0
(REFERENCES.md Section 3, item 2).  A uniform nodal velocity field is
reproduced exactly by any partition of unity, so the only admissible error
is round-off.  The case tests the dimensionally correct form of seed
Eq. 30, x += dt sum_i (pi_i / m_i) N_ip: the particles move with the nodal
velocity pi_i / m_i; the printed form x += dt / m_p sum_i pi_i N_ip moves
each particle by its share of the nodal momentum over its own mass and
fails at order 1.

Every interpolation ("mpm", "ugimp", "gauss1".."gauss4") and every scheme
("usf", "usl", "musl") is run.  USL takes the velocity gradient from the
updated nodal velocities (pi + dt f) / m_i; under MPM's cell crossing a
particle just past a cell boundary puts a tiny mass m_i on the nodes it has
just reached, the round-off in f / m_i there enters the stress, the stress
enters f, and the loop grows.  Nodes lighter than mass_tol x (mean particle
mass) get no force: USL is run with the light-node threshold
``mass_tol_usl`` = 0.05 (the C test t2_transfer measured 0.01 unstable);
USF and MUSL use the default 1e-3.

The error is the largest of three normalised quantities over all particles,
interpolations and schemes:

* position: max |x - x0 - v0 t| / |v0 t|,
* velocity: max |v - v0| / |v0|,
* stress:   max |sigma| / (E |v0| dt / h), i.e. in units of the stress of
  the strain increment |v0| dt / h one step of relative nodal motion of one
  cell would cause.

Round-off: each step adds dt * (sum_i v_i N_ip) to x_p, rounding x_p (|x| of
order L) by at most eps |x| and the partition-of-unity sum by a few eps |v0|
dt.  After N steps the position error is at most ~ N eps max|x| / |v0 t|, or
N eps (x_max / |v0 t|) ~ 500 * 1.1e-16 * 2 ~ 1e-13 here; the velocity and
stress errors are bounded the same way (N steps of eps-sized increments).
TOL = 1e-12 is ten times that worst-case linear accumulation: a wrong Eq. 30
(x += dt pi / m_p), a partition-of-unity defect or a spurious force gives
errors of order 1e-3 to 1.
"""
from dataclasses import dataclass, field
import time

import numpy as np

import pympm
from pympm.grid import INTERPS
from verification.cases import within

SCHEMES = ("usf", "usl", "musl")
EPS = np.finfo(float).eps


@dataclass
class Params:
    h: float = 0.1                 # cell size [m]
    nx: int = 20                   # grid cells in x [-]
    ny: int = 14                   # grid cells in y [-]
    block: tuple = (0.3, 0.5, 5, 4)  # lower-left corner (x, y) [m] and size in cells (cx, cy) [-]
    ppc: int = 2                   # particles per cell direction [-]
    v0: tuple = (1.3, 0.7)         # translation velocity [m/s]
    dt: float = 1e-3               # time step [s]
    steps: int = 500               # steps [-]; 1.3 * 0.5 = 0.65 m = 6.5 cells in x
    E: float = 1e6                 # Young's modulus [Pa]
    nu: float = 0.3                # Poisson's ratio [-]
    rho: float = 1000.0            # density [kg/m^3]
    interps: tuple = INTERPS       # interpolations run [-]
    schemes: tuple = SCHEMES       # update schemes run [-]
    mass_tol: float = 1e-3         # light-node threshold for usf / musl [-]
    mass_tol_usl: float = 0.05     # light-node threshold for usl [-] (see module doc)
    threads: int = 1               # OpenMP threads (a small problem: one avoids the fork/join cost)


QUICK = {"steps": 200}


@dataclass
class Result:
    params: Params
    t: float                                   # final time [s]
    errors: dict = field(default_factory=dict)  # (interp, scheme) -> {"pos", "vel", "stress"}
    seconds: float = 0.0                       # wall time of all runs [s]


def exact(t, x0, params):
    """Exact positions (n, 2) [m] and velocity (2,) [m/s] at time t [s]."""
    v0 = np.asarray(params.v0, dtype=float)
    return x0 + v0 * t, v0


def build(params, interp, scheme, mass_tol=None):
    """The Simulation of one (interp, scheme) pair."""
    p = params
    if mass_tol is None:
        mass_tol = p.mass_tol_usl if scheme == "usl" else p.mass_tol
    grid = pympm.Grid(h=p.h, nx=p.nx, ny=p.ny)
    scene = pympm.Scene(grid, interp=interp, scheme=scheme, dt=p.dt, mass_tol=mass_tol,
                        threads=p.threads)
    x0, y0, cx, cy = p.block
    ps = pympm.geometry.rectangle(x0, y0, x0 + cx * p.h, y0 + cy * p.h, h=p.h, ppc=p.ppc)
    scene.add_particles(ps, pympm.Elastic(p.E, p.nu, p.rho), velocity=p.v0)
    return scene.build()


def run_one(params, interp, scheme, mass_tol=None, steps=None):
    """Normalised errors {"pos", "vel", "stress"} of one run (inf if the run fails)."""
    p = params
    steps = p.steps if steps is None else steps
    sim = build(p, interp, scheme, mass_tol)
    x0 = np.array(sim.pos)
    try:
        sim.run(steps)
    except pympm.MpmError:
        return {"pos": np.inf, "vel": np.inf, "stress": np.inf}
    xe, ve = exact(sim.time, x0, p)
    v0 = np.asarray(p.v0, dtype=float)
    disp = np.linalg.norm(v0) * sim.time
    dpos = np.max(np.linalg.norm(sim.pos - xe, axis=1))
    dvel = np.max(np.linalg.norm(sim.vel - ve, axis=1))
    sig_scale = p.E * np.linalg.norm(v0) * p.dt / p.h
    with np.errstate(invalid="ignore"):
        return {"pos": float(dpos / disp), "vel": float(dvel / np.linalg.norm(v0)),
                "stress": float(np.max(np.abs(sim.stress)) / sig_scale)}


def run(params=None):
    p = params or Params()
    t0 = time.perf_counter()
    res = Result(p, p.steps * p.dt)
    for interp in p.interps:
        for scheme in p.schemes:
            res.errors[(interp, scheme)] = run_one(p, interp, scheme)
    res.seconds = time.perf_counter() - t0
    return res


def error(result):
    """Largest normalised position, velocity or stress error of all runs [-]."""
    return max(max(e.values()) for e in result.errors.values())


TOL = 1e-12


def check(result):
    """The criterion of verification/test_cases.py and of the notebook's
    last cell: error(result) < TOL."""
    return within("translation", error(result), TOL)


def roundoff_bound(params):
    """Worst-case linear accumulation N eps x_max / |v0 t| of the position error [-]."""
    p = params
    x_max = max(p.nx, p.ny) * p.h
    return p.steps * EPS * x_max / (np.linalg.norm(p.v0) * p.steps * p.dt)


def sweep_steps(params, steps_list, interp="mpm", scheme="usf"):
    """Errors against the number of steps (the round-off accumulation)."""
    return [run_one(params, interp, scheme, steps=s) for s in steps_list]


def sweep_mass_tol(params, tols, interp="mpm", scheme="usl"):
    """Errors of USL against the light-node threshold mass_tol."""
    return [run_one(params, interp, scheme, mass_tol=t) for t in tols]
