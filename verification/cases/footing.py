"""Undrained strip footing on a weightless clay layer against Prandtl
(REFERENCES.md section 7).

A rigid, rough strip footing of width B is pushed at constant velocity into
a weightless (gravity 0) layer of Tresca-like Mohr-Coulomb clay: phi = 0,
psi = 0, cohesion c = 10 kPa (the clean Prandtl case; not the paper's
c = 100 kPa with phi = 1 deg).  The limit pressure is (Prandtl 1920)

    q_u = (2 + pi) c = 5.142 c,

for smooth and rough footings alike.  Half model by symmetry: the soil
occupies [0, W] x [0, D] with W = ``width`` x B/2 and D = ``depth`` x B/2
(defaults 5 and 4);
slip (roller) boundary at x = 0 (the symmetry line) and at x = W, fixed
base, free surface.  The footing is a velocity region on the node row
nearest to the footing base y = D - v0 t, moved down with it every ``every``
steps (``Simulation.move_velocity_region``; a region fixed at the initial
surface row loses the soil once the settlement approaches h, and the load
then falls), over 0 <= x <= B/2 - h (``edge_node=False``, the default) or
0 <= x <= B/2 (``edge_node=True``): vy = -v0, vx = 0 (rough).  On the grid
the footing width is only known to +-h/2: the prescribed nodes carry a
tributary half cell beyond the last one, so the loaded width is about
B/2 - h/2 or B/2 + h/2 for the two conventions; both converge to B/2.
Load q = -reaction_y / (B/2) (half model; the reaction is the force the
region exerts on the soil, ``Simulation.velocity_region_reaction``).

Elasticity: E = 400 c (E/c in the 300-500 range), nu = 0.45.  The limit load
of a perfectly plastic material does not depend on the elastic constants,
and with psi = 0 the plastic flow is isochoric, so nu only shapes the
elastic part of the curve.  nu = 0.45 instead of 0.49: with linear (and
uGIMP) shape functions and one-point-per-particle stress, near
incompressibility locks (the constraint count per cell outgrows the
velocity unknowns), which stiffens the response and raises the apparent
limit load; nu = 0.49 also makes the P-wave 7x faster than the shear wave
(3.3x at 0.45), i.e. twice as many steps for the same loading time.

Quasi-static loading: v0 = ``v_ratio`` * c_s (shear wave speed), and a
little local (Cundall) damping (``damping``, default 0.05) plus a small PIC
fraction (``pic``, default 0.01) to keep the dynamic oscillation of the
reaction small; the kinetic energy is reported against the plastic work
(external work minus stored elastic energy minus kinetic energy).

Measured: q / c against settlement / B; the limit load is the mean q over
the last ``plateau`` fraction of the settlement (default 20 %: 0.08-0.1 B;
by then the curve is flat); ``error`` is its relative deviation from
(2 + pi) c.

Measured (uGIMP, USF, 2 x 2 particles per cell), q_u / c against 5.142:
edge_node=False: n = 4: 5.72 (+11.3 %), n = 8: 5.62 (+9.3 %, the default,
about 10 s), n = 16: 5.54 (+7.8 %); edge_node=True: 7.05 (+37 %), 6.26
(+22 %), 5.87 (+14 %).  Both conventions lie above 2 + pi and approach it
under refinement; the remaining excess is volumetric locking (nu = 0.3:
6.58, 0.45: 7.05, 0.49: 7.83 at n = 4 with the edge node) and the
hardening of the curve at large settlement (heave and embedment).
Kinetic energy / plastic work stays below 0.2 % over the second half.

F-bar (``fbar=True``, the solver key: each particle's volume change per
step replaced by the volume-weighted mean over its cell, Coombs et al.
2018; csrc/fbar.c) removes the locking.  Measured (uGIMP, USF, 2 x 2
particles per cell, q_u / c, error against 5.142):

    n          4                8                16
    plain      5.72 (+11.3 %)   5.62 (+9.3 %)    5.54 (+7.8 %)   edge_node=False
    F-bar      4.94 (-3.9 %)    4.89 (-4.9 %)    5.21 (+1.4 %)   edge_node=False
    plain      7.05 (+37 %)     6.26 (+22 %)     5.87 (+14 %)    edge_node=True
    F-bar      6.27 (+22 %)     5.53 (+7.6 %)    5.54 (+7.7 %)   edge_node=True

With F-bar the two conventions no longer straddle the locking but the
footing width: divided by the width the prescribed nodes carry (B/2 - h/2
and B/2 + h/2) instead of B/2, they agree to 0.2 % (n = 8: 5.215 and
5.209, +1.4 %; n = 16: 5.380 and 5.371, +4.5 %; without F-bar n = 8: 5.99
and 5.89, +16 %; n = 16: 5.72 and 5.69, +11 %).  What remains is no
longer monotonic in n: the load jumps by 3-8 % each time the footing
region moves to the next node row (every h of settlement), and the
plateau window catches the saw-tooth at a different phase for each n.
The issue's 3 % at n = 8 is not reached with the load over B/2 (-4.9 %).

The limit load of a perfectly plastic solid does not depend on its elastic
constants, so the change of q_u between nu = 0.45 and 0.49 measures the
locking (``nu_sensitivity``): n = 4, plain +15.6 %, F-bar +0.4 % (``NU_TOL``
2 %).
"""
from dataclasses import dataclass, field, replace
import time as _time

import numpy as np

import pympm
from pympm.geometry import rectangle
from verification.cases import within


@dataclass
class Params:
    b: float = 1.0             # footing half-width B/2 [m]
    width: float = 5.0         # soil width W in units of B/2 [-]
    depth: float = 4.0         # soil depth D in units of B/2 [-]
    c: float = 10.0e3          # undrained cohesion [Pa]
    phi: float = 0.0           # friction angle [deg] (0: Tresca)
    E_over_c: float = 400.0    # stiffness ratio E / c [-]
    nu: float = 0.45           # Poisson's ratio [-]
    rho: float = 1800.0        # density (inertia only; gravity is 0) [kg/m^3]
    n: int = 8                 # cells across the footing half-width B/2 [-]
    ppc: int = 2               # particles per cell and direction [-]
    smax: float = 0.1          # final settlement / B [-]
    v_ratio: float = 1.0e-3    # footing velocity / shear wave speed [-]
    courant: float = 0.4       # c_p dt / h [-]
    damping: float = 0.05      # local (Cundall) damping [-]
    pic: float = 0.01          # PIC fraction [-]
    edge_node: bool = False    # the node at x = B/2 belongs to the footing (False: last node B/2 - h)
    rough: bool = True         # vx = 0 under the footing (False: smooth, vx free)
    interp: str = "ugimp"      # interpolation
    scheme: str = "usf"        # update scheme
    every: int = 10            # load sampling (and region update) interval [steps]
    follow: bool = True        # move the region with the footing base (False: fixed row y = D)
    plateau: float = 0.2       # limit load: mean q over the last plateau * smax [-]
    threads: int = 0           # OpenMP threads (0: default) [-]
    fbar: bool = False         # F-bar averaging of the volumetric deformation (solver key)


QUICK = {}                      # the default run is already quick (about 10 s)
NS = (4, 8, 16)                 # resolutions of the notebook's refinement table
QUICK_NS = (4, 8)              # includes the default n: the notebook reuses that run
NQ = 2.0 + np.pi
# The requirement: limit load within 10 % of (2 + pi) c at the
# default resolution.
TOL = 0.10
# Locking: |q_u(nu = 0.49) / q_u(nu = 0.45) - 1| at n = 4, for F-bar
# (measured 0.004; without F-bar 0.156); q_u has no elastic constant in it.
NU_PAIR = (0.45, 0.49)
NU_N = 4
NU_TOL = 0.02


@dataclass
class Result:
    params: Params
    settlement: np.ndarray      # footing settlement / B at the samples [-]
    q: np.ndarray               # footing pressure q / c [-]
    kinetic: np.ndarray         # kinetic energy [J/m]
    plastic: np.ndarray         # plastic work: external work - strain - kinetic [J/m]
    rx: np.ndarray              # horizontal reaction [N/m] (rough footing)
    steps: int
    wall: float
    n_particles: int
    failure: str = ""
    extra: dict = field(default_factory=dict)


def cell_size(p):
    return p.b / p.n


def moduli(p):
    """E, G, M (P-wave modulus) [Pa]."""
    E = p.E_over_c * p.c
    G = E / (2 * (1 + p.nu))
    M = E * (1 - p.nu) / ((1 + p.nu) * (1 - 2 * p.nu))
    return E, G, M


def wave_speeds(p):
    _, G, M = moduli(p)
    return np.sqrt(G / p.rho), np.sqrt(M / p.rho)


def time_step(p):
    return p.courant * cell_size(p) / wave_speeds(p)[1]


def velocity(p):
    return p.v_ratio * wave_speeds(p)[0]


def n_steps(p):
    return int(np.ceil(p.smax * 2 * p.b / (velocity(p) * time_step(p))))


def exact(p=None):
    """Prandtl's limit pressure q_u / c = 2 + pi (weightless, phi = 0)."""
    return NQ


def setup(p):
    h = cell_size(p)
    W, D = p.width * p.b, p.depth * p.b
    nx = int(round(W / h))
    ny = int(round(D / h)) + 4
    grid = pympm.Grid(origin=(0.0, 0.0), h=h, nx=nx, ny=ny,
                      bc={"xmin": "slip", "xmax": "slip", "ymin": "fixed"})
    scene = pympm.Scene(grid, interp=p.interp, scheme=p.scheme, dt=time_step(p),
                        damping=p.damping, pic=p.pic, threads=p.threads, fbar=p.fbar)
    E, _, _ = moduli(p)
    scene.add_particles(rectangle(0.0, 0.0, W, D, h, p.ppc),
                        pympm.MohrCoulomb(E, p.nu, p.rho, p.c, p.phi, 0.0))
    return scene


def run(params=None):
    """Push the footing down to ``smax`` B at constant velocity; sample the load."""
    p = params or Params()
    sim = setup(p).build()
    h, D = cell_size(p), p.depth * p.b
    v0 = velocity(p)
    box = (-0.5 * h, p.b + (1e-6 if p.edge_node else -0.5) * h, D - 0.5 * h, D + 0.5 * h)
    fid = sim.add_velocity_region(box, vx=0.0 if p.rough else None, vy=-v0)
    dt = sim.solver["dt"]
    S, Q, K, PW, RX = [0.0], [0.0], [0.0], [0.0], [0.0]
    work = [0.0]
    last = [0.0]

    def sample(s, step, t):
        r = s.velocity_region_reaction(fid)
        # power of the region on the soil: R . v_prescribed (vx = 0 or free)
        ry = float(r[1])
        work[0] += 0.5 * (ry + last[0]) * (-v0) * dt * p.every
        last[0] = ry
        e = s.energy()
        S.append(v0 * t / (2 * p.b))
        Q.append(-ry / p.b / p.c)
        K.append(e["kinetic"])
        PW.append(work[0] - e["strain"] - e["kinetic"])
        RX.append(float(r[0]))
        if p.follow:
            # the footing base is at D - v0 t: prescribe the node row nearest to it
            yb = D - v0 * (t + dt)
            s.move_velocity_region(fid, (box[0], box[1], yb - 0.5 * h, yb + 0.5 * h))
        return False

    failure = ""
    w0 = _time.perf_counter()
    try:
        sim.run(n_steps(p), every=p.every, callback=sample)
    except pympm.MpmError as exc:
        failure = f"{type(exc).__name__}: {exc}"
    wall = _time.perf_counter() - w0
    return Result(p, np.array(S), np.array(Q), np.array(K), np.array(PW), np.array(RX),
                  sim.step, wall, sim.n, failure)


def limit_load(result):
    """Mean q / c over the last ``plateau`` fraction of the settlement [-]."""
    p = result.params
    m = result.settlement >= (1 - p.plateau) * p.smax
    return float(np.mean(result.q[m])) if np.any(m) else float("nan")


def error(result):
    """Relative error of the limit load against (2 + pi) c [-] (inf if the run failed)."""
    if result.failure:
        return float("inf")
    return abs(limit_load(result) / exact(result.params) - 1.0)


def check(result):
    """The criterion of verification/test_cases.py and of the notebook's
    last cell: error(result) < TOL."""
    return within("footing", error(result), TOL)


def kinetic_ratio(result):
    """Largest kinetic energy / plastic work over the second half of the run [-]."""
    m = result.settlement >= 0.5 * result.params.smax
    return float(np.max(result.kinetic[m] / np.maximum(result.plastic[m], 1e-300)))


def nu_sensitivity(params=None, nus=NU_PAIR):
    """Relative change of the limit load from nus[0] to nus[1] (default at
    n = NU_N): zero for a solver free of volumetric locking [-]."""
    p = params or replace(Params(), n=NU_N)
    q = [limit_load(run(replace(p, nu=nu))) for nu in nus]
    return q[1] / q[0] - 1.0


def sweep(params=None, ns=NS, runner=None):
    """Limit load, error, steps and wall time for each resolution n (cells per
    B/2); ``runner`` (default :func:`run`) runs one Params."""
    p0 = params or Params()
    runner = runner or run
    rows = []
    for n in ns:
        r = runner(replace(p0, n=n))
        rows.append({"n": n, "h": cell_size(r.params), "result": r, "qu": limit_load(r),
                     "err": error(r), "kin": kinetic_ratio(r), "steps": r.steps,
                     "wall": r.wall, "particles": r.n_particles})
    return rows
