"""A block on an incline built with the geometry tilted: contact on an
interface at any angle to the grid (REFERENCES.md sections 2 and 8; seed
paper section 2.4).

The case ``incline`` tilts gravity over a grid-aligned slab, so its nodal
normals are exact by construction and cannot reveal normal errors.  Here
the slab (body 0, 2 x 0.3 m) and the block (body 1, 0.2 x 0.1 m) are
particle lattices rotated so that their interface makes the angle alpha
with the grid's x axis; gravity is turned so that the slope angle against
gravity stays theta = 25 deg (at alpha = theta gravity is vertical), and
the slab is held by velocity regions (boxes of nodes with v = 0) at least
``hold_depth`` = 4 cells below its surface: the interface between slab and
block crosses the grid cells at the angle alpha.  Both bodies E = 100 MPa,
nu = 0.3, rho = 2000 kg/m^3, 2 x 2 points per cell, h = 0.025 m.

Why the angle matters.  Contact acts on the velocity component along the
interface normal at each node.  A normal off by delta turns part of the
sliding velocity into an apparent approach, which is removed every step: a
frictionless block loses roughly sin^2 delta of its relative velocity per
step at the corrected nodes, so even a few degrees hold it back by several
per cent over thousands of steps.  The York et al. (1999) nodal mass
gradient sum_p m_p grad N_i(x_p) is exact for a grid-aligned face but
several degrees off (up to 180 deg at the fringe nodes) on a tilted one.
pympm's default takes the normal from the particle positions with a radial
kernel of radius 2.5 h (the colour-function gradient of Brackbill, Kothe &
Zemach 1992), which does not see the grid.  Contact is detected from the
particle domains (deformed by F) along the normal line through each node,
and a body with less than ``min_share`` of a node's mass takes no part in
contact there: at such fringe nodes its velocity is the force over a small
mass, and they would absorb normal impulse without friction.

Local frame: s down the slope, n out of it; the slab fills
[0, L] x [-T, 0], the block [s0, s0 + l] x [0, b].  A point (s, n) sits at
x = x_top + s cos(theta) + n sin(theta), y = y_top - s sin(theta) + n cos(theta).

Closed form (rigid bodies, Coulomb friction mu, released from rest),
``incline.exact``: s(t) = 1/2 g (sin theta - mu cos theta) t^2 while
mu < tan theta (= 0.466), s = 0 otherwise.  The procedure is that of ``incline``:
settle with local damping and the bodies stuck, release (damping off,
friction mu, time 0), and follow the block's centre of mass along the
slope.  ``error`` is as in ``incline``.

Measured (h = 0.025, uGIMP, E = 100 MPa, default contact: colour normals,
domain detection, min_share = 0.03; |slide error| at alpha = 0, 10, 20,
25, 30, 45, 60 degrees):

    mu = 0      0.56  0.11  0.15  0.27  0.29  0.08  0.18 %
    mu = 0.2    0.52  0.08  0.18  0.03  1.18  0.85  0.22 %
    mu = 0.6    sticks: 1e-5 to 5e-4 of the frictionless slide

MPM (gauss2), signed, at 10, 30, 45, 60 degrees: mu = 0 -0.08 (-0.08),
-0.20 (-0.22), -0.16 (-0.09), -0.32 (-0.29) %; mu = 0.2 -0.18 (-0.05),
+1.12 (+1.45), +0.87 (+0.97), -0.43 (-0.46) %.  uGIMP at h/2 = 0.0125,
mu = 0.2: 0.25 % at 10 degrees, 0.41 % at 30.

and with the seed's algorithm (York normals, detection wherever both
bodies have mass, every body at every node) a frictionless block slides
15 % short at 25 and 45 degrees (h = 0.025) and stops at h = 0.05.  The
1 % is missed at 30 degrees with mu = 0.2.  What remains there comes from
the first 20-50 ms after the release: the elastic shear stored while the
bodies settle stuck is released when the friction drops (with E = 10 MPa
it gave +1.7 % at 30 and 60 degrees, with 100 MPa +1.2 and 0.2 %), and
fringe nodes where one body holds a small share of the mass stick with a
large apparent approach and carry normal impulse almost without friction
(leaving bodies below 20 % of a node's mass out of contact removed that,
but let thin bodies pass through each other; the default leaves out only
those below 3 %).  Sampled every 5 ms after the release (30 degrees, mu =
0.2), the block gains 8.7 mm/s over the closed form in the first 15 ms and
keeps that lead (it fades slowly, to 7.7 mm/s at 0.2 s): the friction acts
at about 60 % of mu N during the onset of slip and at mu N after it; with
the settling damping of 0.5 the block also lifts off at 6 mm/s when the
damping is switched off (0.6 mm/s with a settling damping of 0.1, which
gives +0.63 % after 1 s of settling but +1.14 % after 2 s: at this level
the figure depends on the state the settling leaves).  The stuck block is
never quite at rest under the domain test (mean normal velocity 0.3 to
1.1 mm/s, sampled every 0.1 s of the settling).
"""
import concurrent.futures
import dataclasses
import multiprocessing
import os
import time

import numpy as np

import pympm
from pympm.geometry import ParticleSet

from . import incline, overrides, within

G = incline.G


@dataclasses.dataclass
class Params:
    theta: float = 25.0           # slope angle against gravity [deg]
    alpha: float = 25.0           # angle of the interface to the grid's x axis [deg]
    mu: float = 0.0               # friction slab/block [-]
    h: float = 0.025              # cell size [m]
    ppc: int = 2                  # points per cell and direction
    interp: str = "ugimp"
    normals: str = "colour"
    gap: float = 0.0              # contact displacement test [cells]
    prescribe: bool = False       # prescribe the slab's normal (out of the slope)
    min_share: float = 0.03        # contact min_share (pympm.Contact)
    detect: str = "domains"       # contact detection (pympm.Contact)
    E: float = 1e8                # Young's modulus of both bodies [Pa] (see the module text)
    nu: float = 0.3
    rho: float = 2000.0           # [kg/m^3]
    slab: tuple = (2.0, 0.3)      # length along the slope, thickness [m]
    block: tuple = (0.2, 0.1)     # length, height [m]
    s_block: float = 0.2          # upslope end of the block along the slope [m]
    phase: tuple = (0.37, 0.21)   # offset of the slab's top corner in the grid [cells]
    courant: float = 0.3
    settle_time: float = 1.0      # damped settling with the bodies stuck [s]
    settle_mu: float = 2.0
    settle_damping: float = 0.5
    t_end: float = 0.5            # released run [s]
    samples: int = 26
    settle_normal: bool = False   # settle under the normal part of gravity only
    threads: int = 1              # OpenMP threads of a run (the sweeps run one per core)
    hold_depth: float = 4.0       # velocity regions lie this many cells below the surface


QUICK = dict(h=0.05, settle_time=0.5)
TOL = 0.01                        # 1 % of the closed form (issue 12)
STICK_TOL = 0.005                 # sticking: below 0.5 % of the frictionless slide
ANGLES = (0.0, 10.0, 20.0, 25.0, 30.0, 45.0, 60.0)


Result = incline.Result


def rotated_lattice(s0, s1, n0, n1, d, theta_deg, top):
    """Points of the square lattice of spacing d filling [s0, s1] x [n0, n1]
    in the slope frame, mapped to the grid frame; the domains stay
    axis-aligned squares of side d (same area)."""
    th = np.radians(theta_deg)
    ss = s0 + (np.arange(int(round((s1 - s0) / d))) + 0.5) * d
    ns = n0 + (np.arange(int(round((n1 - n0) / d))) + 0.5) * d
    S, N = np.meshgrid(ss, ns)
    S, N = S.ravel(), N.ravel()
    x = top[0] + S * np.cos(th) + N * np.sin(th)
    y = top[1] - S * np.sin(th) + N * np.cos(th)
    n = x.size
    return ParticleSet(np.column_stack([x, y]), np.full(n, d * d), np.full((n, 2), 0.5 * d))


def frame(alpha_deg):
    """Unit vectors down the slope and out of it, in the grid frame."""
    a = np.radians(alpha_deg)
    return np.array([np.cos(a), -np.sin(a)]), np.array([np.sin(a), np.cos(a)])


def layout(p):
    """Grid and the slab's top corner (x_top, y_top) for the parameters."""
    th = np.radians(p.alpha)
    L, T = p.slab
    b = p.block[1]
    c, s = np.cos(th), np.sin(th)
    # extent in the grid frame relative to the top corner
    xs = [0.0, L * c, -T * s, L * c - T * s, 3 * b * s, L * c + 3 * b * s]
    ys = [0.0, -L * s, -T * c, -L * s - T * c, 3 * b * c]
    pad = 3 * p.h
    nx = int(np.ceil((max(xs) - min(xs) + 2 * pad) / p.h)) + 1
    ny = int(np.ceil((max(ys) - min(ys) + 2 * pad) / p.h)) + 1
    top = (pad - min(xs) + p.phase[0] * p.h, pad - min(ys) + p.phase[1] * p.h)
    return pympm.Grid(h=p.h, nx=nx, ny=ny), top


def hold_boxes(p, top, count=8):
    """Boxes of nodes that hold the slab: a staircase under its surface,
    each box at least hold_depth cells below the surface everywhere."""
    th = np.radians(p.alpha)
    L, T = p.slab
    c, s = np.cos(th), np.sin(th)
    depth = p.hold_depth * p.h
    boxes = []
    if p.alpha == 0.0:
        count = 1
    # slab bottom face spans x from top[0] - T s to top[0] + L c - T s
    x_lo, x_hi = top[0] - T * s, top[0] + L * c
    edges = np.linspace(x_lo, x_hi, count + 1)
    for a, b in zip(edges[:-1], edges[1:]):
        # surface y at x (clipped to the slab's top face), its lowest in [a, b]
        xb = min(b, top[0] + L * c)
        y_surf = top[1] - (xb - top[0]) * np.tan(th) if xb > top[0] else top[1]
        y_hi = y_surf - depth / max(c, 1e-12)
        y_lo = top[1] - L * s - T * c - p.h
        if y_hi > y_lo + p.h:
            boxes.append((a, b, y_lo, y_hi))
    return boxes


def gravity(p, settle=False):
    """Gravity in the grid frame; for the settling only its part normal to
    the slope (see the module text)."""
    tdir, ndir = frame(p.alpha)
    th = np.radians(p.theta)
    g = -G * np.cos(th) * ndir + (0.0 if settle else G * np.sin(th) * tdir)
    return (float(g[0]), float(g[1]))


def build(p, contact):
    mat = pympm.Elastic(p.E, p.nu, p.rho)
    dt = p.courant * p.h / mat.wave_speed()
    grid, top = layout(p)
    d = p.h / p.ppc
    L, T = p.slab
    slab = rotated_lattice(0.0, L, -T, 0.0, d, p.alpha, top)
    block = rotated_lattice(p.s_block, p.s_block + p.block[0], 0.0, p.block[1], d, p.alpha, top)
    scene = pympm.Scene(grid, interp=p.interp, dt=dt, gravity=gravity(p, settle=p.settle_normal),
                        threads=p.threads,
                        damping=p.settle_damping, contact=contact)
    scene.add_particles(slab, mat, body=0)
    scene.add_particles(block, mat, body=1)
    sim = scene.build()
    for box in hold_boxes(p, top):
        sim.add_velocity_region(box, vx=0.0, vy=0.0)
    return sim, dt


def run(p=None):
    """Settle, release and follow the block along the slope."""
    p = p or Params()
    settle_mu = p.mu if incline.sticks(p) else p.settle_mu
    bn = {0: tuple(frame(p.alpha)[1])} if p.prescribe else None
    kw = dict(normals=p.normals, gap=p.gap, body_normals=bn, min_share=p.min_share,
              detect=p.detect)
    sim, dt = build(p, pympm.Contact(friction=settle_mu, **kw))
    tdir = frame(p.alpha)[0]
    blk = sim.body == 1

    def along():
        return float(tdir @ sim.pos[blk].mean(axis=0))

    t0 = time.perf_counter()
    s_start = along()
    sim.run(int(round(p.settle_time / dt)))
    sim.set_solver(damping=0.0, gravity=gravity(p))
    sim.set_contact(pympm.Contact(friction=p.mu, **kw))
    sim.set_time(0.0, 0)
    s0 = along()
    t, s, n_run = incline.follow(sim, p, dt, along)
    return Result(p, t, s, incline.exact(p.theta, p.mu, t),
                  incline.exact(p.theta, 0.0, t), sim.n, n_run, time.perf_counter() - t0,
                  s0 - s_start)


def error(r):
    """Relative error of the final slide |s - s_exact| / s_exact (sticking:
    the displacement during and after the settling over the frictionless
    slide)."""
    if incline.sticks(r.params):
        return (abs(r.s_settle) + abs(r.s[-1])) / r.s_free[-1]
    return abs(r.s[-1] - r.s_exact[-1]) / r.s_exact[-1]


def check(result):
    """The criterion of verification/test_cases.py and of the notebook's
    last cell: error(result) < TOL."""
    return within("tilted", error(result), TOL)


def signed_error(r):
    """(s - s_exact) / s_exact for a sliding block (negative: held back);
    the error() figure for a sticking one."""
    return error(r) if incline.sticks(r.params) else (r.s[-1] - r.s_exact[-1]) / r.s_exact[-1]


def _one(kw):
    r = run(Params(**kw))
    return signed_error(r), r


def sweep(angles=ANGLES, **kw):
    """Signed error against the interface angle: list of (alpha, error,
    result).  The runs are independent and go to a pool of one process
    per core (each run is single-threaded and deterministic)."""
    base = {**overrides(QUICK), **kw}
    jobs = [dict(base, alpha=a) for a in angles]
    with concurrent.futures.ProcessPoolExecutor(max_workers=min(len(jobs), os.cpu_count() or 1),
                                                mp_context=multiprocessing.get_context("spawn")) as ex:
        out = list(ex.map(_one, jobs))
    return [(a, e, r) for a, (e, r) in zip(angles, out)]


# The normal schemes compared in the notebook (pympm.Contact options); all
# but "seed" keep the default detection and min_share.
SCHEMES = {
    "colour (default)": {},
    "hierarchy (York)": dict(normals="hierarchy"),
    "smoothed York": dict(normals="smoothed"),
    "difference": dict(normals="difference"),
    "prescribed": dict(prescribe=True),
    "independent": dict(normals="independent"),
    "seed algorithm": dict(normals="hierarchy", detect="velocity", min_share=0.0),
}
