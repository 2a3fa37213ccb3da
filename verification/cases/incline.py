"""Frictional blocks on an incline: Coulomb friction between bodies, the
master-slave normals, and a stack of three bodies (REFERENCES.md section 2;
Bardenhagen, Brackbill & Sulsky 2000; seed paper section 2.4).

Set-up (plane strain, x along the slope, y normal to it): the incline is
an elastic slab (body 0) of ``slab`` = (length, thickness) on a fixed base
y = 0; an elastic block (body 1) of ``block`` = (length, height) rests on
it near its upslope end.  The slope angle theta enters through gravity,
rotated to (g sin theta, -g cos theta).  Defaults: slab 2 x 0.2 m, block
0.2 x 0.1 m, theta = 30 deg (tan theta = 0.577); both bodies E = 10 MPa,
nu = 0.3, rho = 2000 kg/m^3; uGIMP, USF, 2 x 2 points per cell.

Contact (seed section 2.4): each body has its own nodal fields; where both
have mass at a node and approach, the body velocities are corrected towards
the centre-of-mass velocity: the normal part removed, the tangential part
reduced by at most mu times the normal correction (stick below that).  The
normals and the detection are ``pympm.Contact``'s (``normals``,
``detect``, ``min_share``, ``gap``).

Closed form (rigid bodies, Coulomb friction mu, released from rest):

    mu <  tan theta:  s(t) = 1/2 g (sin theta - mu cos theta) t^2   (slides)
    mu >= tan theta:  s(t) = 0                                      (sticks)

Procedure.  Released at once from a stress-free state, the elastic slab
and block vibrate (the slab's top oscillates with an acceleration of the
order of g whatever its stiffness), and a block riding on a vibrating
base slips in ratchets even where mu > tan theta.  The closed form is for
rigid bodies at rest, so the scene is first settled for ``settle_time``
(1 s) with local damping and the bodies stuck (``settle_mu`` = 2), then released:
damping off, friction mu, time reset to 0.  The centre-of-mass
displacement of the block along the slope over ``t_end`` is compared with
s(t_end).

Small body on a large one (the case the paper's master-slave hierarchy is
for): with ``normals="independent"`` every body takes the normal of its
own mass gradient, and at the block's edge nodes the two normals disagree;
the block is held back (measured: 1.5 % of the frictionless slide).  With
the hierarchy (slab master, block normal = -slab normal) it slides as the
closed form says.

Stack of three bodies (``run_stack``): slab (0), a long middle block (1),
a short top block (2), with friction mu01 (slab/middle) and mu12
(middle/top); ``stack_exact`` gives the rigid-body accelerations of the
middle and top blocks (each interface sticks or slides).  Measured (h =
0.025, E = 1 MPa): every configuration within 2.2 % of the frictionless
slide.  Where both interfaces slide (mu01 = 0.4, mu12 = 0.1) the slab
friction on the long middle block falls short of mu N in spells (ratio
0.34-0.39 over 0.1 s windows, measured with E = 10 MPa, where the middle
block's displacement is then 28 % above the rigid value, 4.9 % of the
frictionless slide); the single block and the other stacks are not
affected.  Not understood yet.

``error(result)``: |s - s_exact| / s_exact where the block slides, and
s / s_frictionless where it should stick.  The release itself sets the
elastic bodies vibrating, and while the sliding speed is small against the
vibration the friction force changes direction and falls short of mu N:
with E = 1 MPa the displacement error grew from 0.7 % (h = 0.05) to 13 %
(h = 0.0125, mu = 0.4), with E = 10 MPa (the default) it is 0.3-1.1 %.
A block that should stick (mu >= tan theta) settles with its own friction
instead: the settled state of the stuck bodies (mu = 2) carries a locked-in
shear that redistributes when the friction drops, and close to the
threshold that slip spreads (mu = 0.6, 4 % above tan theta = 0.577, slid
3.5 % of the frictionless distance after a mu = 2 settle, 2.5 % at h = 0.05,
1.4 % with E = 100 MPa).  Settled at mu = 0.6 the block moves 0.13 mm during
the settling (the slab's top 0.07 mm) and 3 um in the 0.5 s after it
(2e-4 of the frictionless slide in all); the error counts both.
``acceleration(result)`` fits s = s0 + v0 t + a t^2 / 2 over the second half
of the run, after that transient: it measures the friction law itself and
converges with h (mu = 0.4, E = 10 MPa: +0.78 %, 0.00 %, -0.03 % at
h = 0.05, 0.025, 0.0125).
"""
import dataclasses
import time

import numpy as np

import pympm
from pympm.geometry import rectangle

from . import overrides, within

G = 9.81


@dataclasses.dataclass
class Params:
    theta: float = 30.0           # slope angle [deg]
    mu: float = 0.2               # friction slab/block [-]
    h: float = 0.025              # cell size [m]
    ppc: int = 2                  # points per cell and direction
    interp: str = "ugimp"
    scheme: str = "usf"
    normals: str = "colour"       # contact normals, detection, min_share (pympm.Contact)
    detect: str = "domains"
    min_share: float = 0.03
    gap: float = 0.0              # contact displacement test [cells]
    E: float = 1e7                # Young's modulus of both bodies [Pa] (see the module text)
    nu: float = 0.3
    rho: float = 2000.0           # [kg/m^3]
    slab: tuple = (2.0, 0.2)      # length, thickness [m]
    block: tuple = (0.2, 0.1)     # length, height [m]
    x_block: float = 0.2          # upslope end of the block [m]
    courant: float = 0.3          # dt = courant h / c_p
    settle_time: float = 1.0      # damped settling with the bodies stuck [s]
    settle_mu: float = 2.0
    settle_damping: float = 0.5
    t_end: float = 0.5            # released run [s]
    samples: int = 26             # displacement samples over the run


QUICK = dict(h=0.05, settle_time=0.5)
TOL = 0.03                        # 3 % of the closed form (issue 3)
STICK_TOL = 0.01                  # sticking: below 1 % of the frictionless slide


@dataclasses.dataclass
class Result:
    params: Params
    t: np.ndarray                 # sample times after release [s]
    s: np.ndarray                 # block centre-of-mass displacement along the slope [m]
    s_exact: np.ndarray
    s_free: np.ndarray            # frictionless closed form [m]
    n: int                        # particles
    steps: int
    seconds: float                # wall time of settle + run [s]
    s_settle: float = 0.0         # block displacement during the settling [m]


def exact(theta_deg, mu, t):
    """Rigid block released from rest: displacement along the slope [m]."""
    th = np.radians(theta_deg)
    a = G * (np.sin(th) - mu * np.cos(th))
    return 0.5 * max(a, 0.0) * np.asarray(t, dtype=float) ** 2


def _grid(p, height):
    return pympm.Grid(h=p.h, nx=int(round(p.slab[0] / p.h)), ny=int(round(height / p.h)),
                      bc={"ymin": "fixed"})


def _settle_and_release(sim, p, contact):
    dt = sim.solver["dt"]
    sim.run(int(round(p.settle_time / dt)))
    sim.set_solver(damping=0.0)
    sim.set_contact(contact)
    sim.set_time(0.0, 0)


def _gravity(theta_deg):
    th = np.radians(theta_deg)
    return (G * np.sin(th), -G * np.cos(th))


def _contact(p, mu):
    return pympm.Contact(friction=mu, normals=p.normals, gap=p.gap, detect=p.detect,
                         min_share=p.min_share)


def run(p=None):
    """Settle, release and follow the block; see the module docstring."""
    p = p or Params()
    mat = pympm.Elastic(p.E, p.nu, p.rho)
    dt = p.courant * p.h / mat.wave_speed()
    grid = _grid(p, p.slab[1] + 3 * p.block[1])
    # a block that should stick settles with its own friction (see the module text)
    settle_mu = p.mu if sticks(p) else p.settle_mu
    scene = pympm.Scene(grid, interp=p.interp, scheme=p.scheme, dt=dt,
                        gravity=_gravity(p.theta), damping=p.settle_damping,
                        contact=_contact(p, settle_mu))
    scene.add_particles(rectangle(0.0, 0.0, p.slab[0], p.slab[1], p.h, p.ppc), mat, body=0)
    scene.add_particles(rectangle(p.x_block, p.slab[1], p.x_block + p.block[0],
                                  p.slab[1] + p.block[1], p.h, p.ppc), mat, body=1)
    sim = scene.build()
    t0 = time.perf_counter()
    blk = sim.body == 1
    x_start = sim.pos[:, 0][blk].mean()
    _settle_and_release(sim, p, _contact(p, p.mu))
    x0 = sim.pos[:, 0][blk].mean()
    t, s, n_run = follow(sim, p, dt, lambda: sim.pos[:, 0][blk].mean())
    return Result(p, t, s, exact(p.theta, p.mu, t), exact(p.theta, 0.0, t), sim.n,
                  n_run, time.perf_counter() - t0, x0 - x_start)


def follow(sim, p, dt, position):
    """Run for p.t_end in p.samples pieces; returns the sample times [s],
    the displacement position() - position() at the start [m] and the
    number of steps."""
    x0 = position()
    n_run = int(round(p.t_end / dt))
    marks = np.unique(np.linspace(0, n_run, p.samples).round().astype(int))
    t, s = [0.0], [0.0]
    for a, b in zip(marks[:-1], marks[1:]):
        sim.run(int(b - a))
        t.append(sim.time)
        s.append(position() - x0)
    return np.array(t), np.array(s), n_run


def sticks(p):
    return p.mu >= np.tan(np.radians(p.theta))


def error(r):
    """Relative error of the final displacement; for a sticking block the
    displacement, during the settling and after it, over the frictionless
    one."""
    if sticks(r.params):
        return (abs(r.s_settle) + abs(r.s[-1])) / r.s_free[-1]
    return abs(r.s[-1] - r.s_exact[-1]) / r.s_exact[-1]


def check(result):
    """The criterion of verification/test_cases.py and of the notebook's
    last cell: error(result) < TOL."""
    return within("incline", error(result), TOL)


def acceleration(r):
    """Sliding acceleration from a quadratic fit over the second half of the
    run, and its relative error against g (sin theta - mu cos theta)."""
    k = len(r.t) // 2
    a = 2.0 * np.polyfit(r.t[k:], r.s[k:], 2)[0]
    th = np.radians(r.params.theta)
    exact = G * (np.sin(th) - r.params.mu * np.cos(th))
    return a, (a - exact) / exact if exact > 0 else np.nan


def sweep_mu(mus=(0.0, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7), **kw):
    """Final displacement against mu: list of (mu, s, s_exact)."""
    out = []
    for mu in mus:
        r = run(Params(mu=mu, **{**overrides(QUICK), **kw}))
        out.append((mu, r.s[-1], r.s_exact[-1], r))
    return out


def convergence(hs=(0.05, 0.025, 0.0125), **kw):
    """Errors against h: list of (h, displacement error, acceleration
    error, seconds)."""
    out = []
    for h in hs:
        r = run(Params(h=h, **kw))
        out.append((h, error(r), acceleration(r)[1], r.seconds))
    return out


# ------------------------------------------------------------ three bodies

@dataclasses.dataclass
class StackParams:
    theta: float = 30.0
    mu01: float = 0.7             # slab / middle block
    mu12: float = 0.2             # middle / top block
    h: float = 0.025
    ppc: int = 2
    interp: str = "ugimp"
    E: float = 1e6                # see the module text
    nu: float = 0.3
    rho: float = 2000.0
    slab: tuple = (2.0, 0.2)
    middle: tuple = (0.8, 0.1)
    top: tuple = (0.2, 0.1)
    x_middle: float = 0.2
    x_top: float = 0.3
    courant: float = 0.3
    settle_time: float = 1.0
    settle_mu: float = 2.0
    settle_damping: float = 0.5
    t_end: float = 0.5


@dataclasses.dataclass
class StackResult:
    params: StackParams
    s_middle: float               # displacements along the slope at t_end [m]
    s_top: float
    a_exact: tuple                # rigid-body accelerations (middle, top) [m/s^2]
    s_exact: tuple
    t: float


def stack_exact(theta_deg, mu01, mu12, m1, m2):
    """Rigid-body accelerations (a1 middle, a2 top) along the slope of two
    blocks stacked on a fixed incline, released from rest, Coulomb
    friction mu01 below the middle block and mu12 between the blocks.

    Tries the four stick/slide states and returns the consistent one:
    both stuck; middle stuck and top sliding; top stuck on a sliding
    middle; both sliding (top faster)."""
    th = np.radians(theta_deg)
    s, c = np.sin(th), np.cos(th)
    tan = s / c
    # both stuck
    if tan <= mu12 and tan <= mu01:
        return 0.0, 0.0
    # middle stuck, top slides
    a2 = G * (s - mu12 * c)
    if tan > mu12 and m1 * s + mu12 * m2 * c <= mu01 * (m1 + m2) * c:
        return 0.0, a2
    # top stuck on the middle, both slide together
    a = G * (s - mu01 * c)
    if tan > mu01 and mu01 <= mu12:
        return a, a
    # both slide
    a1 = G * (m1 * s + mu12 * m2 * c - mu01 * (m1 + m2) * c) / m1
    return max(a1, 0.0), a2


def run_stack(p=None):
    p = p or StackParams()
    mat = pympm.Elastic(p.E, p.nu, p.rho)
    dt = p.courant * p.h / mat.wave_speed()
    grid = _grid(p, p.slab[1] + p.middle[1] + 3 * p.top[1])
    scene = pympm.Scene(grid, interp=p.interp, dt=dt, gravity=_gravity(p.theta),
                        damping=p.settle_damping, contact=pympm.Contact(friction=p.settle_mu))
    y1 = p.slab[1]
    y2 = y1 + p.middle[1]
    scene.add_particles(rectangle(0.0, 0.0, p.slab[0], y1, p.h, p.ppc), mat, body=0)
    scene.add_particles(rectangle(p.x_middle, y1, p.x_middle + p.middle[0], y2, p.h, p.ppc),
                        mat, body=1)
    scene.add_particles(rectangle(p.x_top, y2, p.x_top + p.top[0], y2 + p.top[1], p.h, p.ppc),
                        mat, body=2)
    sim = scene.build()
    _settle_and_release(sim, p, pympm.Contact(pairs={(0, 1): p.mu01, (1, 2): p.mu12,
                                                      (0, 2): p.mu01}))
    b1, b2 = sim.body == 1, sim.body == 2
    x1, x2 = sim.pos[:, 0][b1].mean(), sim.pos[:, 0][b2].mean()
    sim.run(int(round(p.t_end / dt)))
    m1 = p.middle[0] * p.middle[1] * p.rho
    m2 = p.top[0] * p.top[1] * p.rho
    a = stack_exact(p.theta, p.mu01, p.mu12, m1, m2)
    t = sim.time
    return StackResult(p, sim.pos[:, 0][b1].mean() - x1, sim.pos[:, 0][b2].mean() - x2, a,
                       (0.5 * a[0] * t * t, 0.5 * a[1] * t * t), t)


def stack_error(r):
    """Error of each block's displacement relative to the frictionless
    slide 1/2 g sin(theta) t^2 (so that a sticking block, exact 0, is
    measured on the same scale)."""
    free = 0.5 * G * np.sin(np.radians(r.params.theta)) * r.t ** 2
    return (abs(r.s_middle - r.s_exact[0]) / free, abs(r.s_top - r.s_exact[1]) / free)
