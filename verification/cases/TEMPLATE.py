"""Template case: a block thrown under gravity (copy this file to start a case).

The layout every case in verification/cases/ follows; verification/README.md
says how to add one (module, registration, test, notebook).  This module is
not registered in ``CASES`` and runs in no test but the layout check of
verification/test_cases.py; it is a working example, small enough to read
in one sitting.

The module docstring is the one statement of the problem: the notebook
renders it (``describe(case)``) instead of restating it.  It gives, in this
order, the problem with its default parameters, the closed form with its
source, what is measured, and the tolerance with its justification.

Problem.  A free, stress-free elastic block (4 x 4 cells, 2 x 2 particles
per cell, h = 0.1 m) starts at v0 = (0.5, 0) m/s under gravity
g = (0, -9.81) m/s^2 and moves for 500 steps of dt = 1 ms (0.5 s, 1.2 m
down, 0.25 m across: every particle crosses several cell boundaries).  USF,
FLIP, no light-node guard (mass_tol = 0: the guard drops the force of
nodes a stencil barely reaches, and the block would lag there).

Closed form.  A uniform nodal velocity is reproduced by any partition of
unity, so the velocity gradient and the stress stay zero and every node
accelerates by g (seed Eq. 29); the particle update (Eq. 30: FLIP velocity,
position moved with the updated nodal velocity) is then the semi-implicit
Euler step of a point mass:

    v_n = v0 + g t,   x_n = x0 + v0 t + g t (t + dt) / 2,   t = n dt,

the continuous x0 + v0 t + g t^2 / 2 plus the step's own offset g dt t / 2
(Hairer, Lubich & Wanner 2006, section I.1: symplectic Euler).

Measured: the largest particle position error over the displacement,
max |x - x_n| / |x_n - x0|, and velocity error over the velocity change,
max |v - v_n| / |g t|, over all particles and interpolations; the error is
the larger of the two.

Tolerance: each step rounds x_p (|x| <= 2 m) by at most eps |x| and the
partition-of-unity sums by a few eps; after N = 500 steps the worst-case
linear accumulation is N eps x_max / |x_n - x0| ~ 500 x 2.2e-16 x 2 / 1.2
~ 2e-13 (measured 2.2e-14).  TOL = 1e-11 is fifty times that bound: a missing body force, a force
on the wrong nodes or a wrong position update (x += dt pi / m_p) miss by
order 1e-3 to 1.
"""
from dataclasses import dataclass, field
import time

import numpy as np

import pympm
from pympm.geometry import rectangle
from pympm.grid import INTERPS
from verification.cases import within


# ------------------------------------------------------------------ parameters
@dataclass
class Params:
    h: float = 0.1                  # cell size [m]
    nx: int = 20                    # grid cells in x [-]
    ny: int = 20                    # grid cells in y [-]
    block: tuple = (0.4, 1.5, 4, 4)  # lower-left corner (x, y) [m], size in cells [-]
    ppc: int = 2                    # particles per cell and direction [-]
    v0: tuple = (0.5, 0.0)          # initial velocity [m/s]
    g: float = 9.81                 # gravity, acting in -y [m/s^2]
    dt: float = 1e-3                # time step [s]
    steps: int = 500                # steps [-]
    E: float = 1e6                  # Young's modulus [Pa]
    nu: float = 0.3                 # Poisson's ratio [-]
    rho: float = 1000.0             # density [kg/m^3]
    interps: tuple = INTERPS        # interpolations run [-]


#: Overrides of the notebook's quick mode (PYMPM_QUICK=1, what `make test`
#: executes); the test always runs Params() itself.
QUICK = {"steps": 100}

#: Tolerance on error(run(Params())): see the module docstring.
TOL = 1e-11


@dataclass
class Result:
    params: Params
    t: float                                    # final time [s]
    errors: dict = field(default_factory=dict)  # interp -> {"pos", "vel"} [-]
    seconds: float = 0.0                        # wall time [s]


# ------------------------------------------------------------------ closed form
def exact(t, x0, params):
    """Positions (n, 2) [m] and velocity (2,) [m/s] of the discrete update at t [s]."""
    p = params
    v0 = np.asarray(p.v0, dtype=float)
    a = np.array([0.0, -p.g])
    return x0 + (v0 * t + 0.5 * a * t * (t + p.dt)), v0 + a * t


# ------------------------------------------------------------------ run
def build(params, interp):
    """The Simulation of one interpolation."""
    p = params
    grid = pympm.Grid(h=p.h, nx=p.nx, ny=p.ny)
    scene = pympm.Scene(grid, interp=interp, dt=p.dt, gravity=(0.0, -p.g), mass_tol=0.0,
                        threads=1)
    x0, y0, cx, cy = p.block
    scene.add_particles(rectangle(x0, y0, x0 + cx * p.h, y0 + cy * p.h, h=p.h, ppc=p.ppc),
                        pympm.Elastic(p.E, p.nu, p.rho), velocity=p.v0)
    return scene.build()


def run(params=None):
    p = params or Params()
    t0 = time.perf_counter()
    res = Result(p, p.steps * p.dt)
    for interp in p.interps:
        sim = build(p, interp)
        x0 = np.array(sim.pos)
        sim.run(p.steps)
        xe, ve = exact(sim.time, x0, p)
        disp = np.hypot(*(xe[0] - x0[0]))
        res.errors[interp] = {
            "pos": float(np.max(np.linalg.norm(sim.pos - xe, axis=1)) / disp),
            "vel": float(np.max(np.linalg.norm(sim.vel - ve, axis=1)) / (p.g * sim.time)),
        }
    res.seconds = time.perf_counter() - t0
    return res


# ------------------------------------------------------------------ error and check
def error(result):
    """Largest normalised position or velocity error of all runs [-]."""
    return max(max(e.values()) for e in result.errors.values())


def check(result):
    """The criterion of verification/test_cases.py and of the notebook's
    last cell: error(result) < TOL."""
    return within("TEMPLATE", error(result), TOL)
