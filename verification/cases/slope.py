"""Drained slope of the paper's sand: stable below phi, fails above
(infinite-slope theory; seed paper section 3.2 for the material).

Material (seed section 3.2): E = 20 MPa, nu = 0.40, rho = 1900 kg/m^3,
c = 0, phi = 35 deg, psi = 5 deg (non-associated Mohr-Coulomb).

Geometry (plane strain, x to the right, y up): a base layer of thickness
``base`` on a fixed (rough) base y = 0, and above it a slope of height
``H`` and angle ``beta`` descending to the right: crest plateau
0 <= x <= ``crest``, slope face from (crest, base + H) to
(crest + H cot beta, base), toe plateau of length ``runout`` to the right
side.  The sides are slip (rollers), ``crest`` and ``runout`` away from
the slope.  Defaults: H = 5 m, base 2 m, crest 8 m, runout 14 m, beta 30
deg (stable) and 45 deg (failing).

Closed form (infinite slope, limit equilibrium): for a cohesionless soil
the factor of safety of a slip plane parallel to the surface is

    FS = tan(phi) / tan(beta),

independent of the depth; FS < 1 (beta > phi) at every depth, so the
slope fails; FS > 1 (beta < phi) at every depth, and the slope stands.
A failed slope comes to rest near the angle of repose, beta_final ~ phi
(somewhat below with psi < phi, dynamic overshoot and FLIP/damping).

Procedure:
1. Initial stress.  Gravity is switched on at once on an *elastic* body
   of the same E, nu (``pympm.Elastic``) and settled with local damping
   (``Simulation.settle``, damping ``settle_damping`` = 0.5, kinetic <
   ``settle_tol`` x strain energy).
   Switched on at once on the sand, the dynamic overshoot of the gravity
   wave would itself make a frictional slope fail.
2. Sand.  A new Scene takes the settled positions and stresses
   (``stress=``) with the Mohr-Coulomb sand and runs for ``T`` seconds
   (default 15 s) with ``damping`` (default 0: undamped) and a small PIC
   fraction ``pic`` (default 0.001; see PIC below).  Where the elastic stress violates the yield condition (near
   the face, most of it for beta > phi) the first return maps it back and
   the unbalanced force drives the motion.

Measured: the displacement of every particle from its settled (elastic)
position at the end of the run, its maximum (``disp``) and the 99th
percentile; the kinetic energy history; the accumulated equivalent
plastic strain (state 0); the ground surface (highest particle per
particle-spacing column) before and after; the final slope angle (least-
squares line through the surface points between 20 % and 80 % of the
slope height above the toe plateau).

Pass/fail (``error``): max(disp_stable / D_stable, D_fail / disp_fail) < 1
with

    D_fail   = (H / 2)(cot phi - cot beta_fail)  (1.07 m at H = 5 m, 45 deg):
               the horizontal shift of the crest edge when the face turns
               about its mid-height from beta_fail down to phi, the least
               a slope that flattens to its angle of repose must move;
    D_stable = D_fail / 4  (0.27 m): a quarter of that, about half a cell
               at the default h = 0.5 m and about 20 x the elastic
               settlement under gravity (1.2 cm); a stable slope's
               particles should not move a sizeable fraction of the way
               a failing one must.

Measured (uGIMP, USF, 2 x 2 particles per cell, T = 15 s, pic = 0.001),
largest final displacement [m] and final slope angle [deg]:

    beta      25     30     35     37.5   40     42.5   45     50
    h 0.50    0.057  0.063  0.065  0.18   0.13   0.92   4.8    7.0
    h 0.25    0.028  0.033  0.032  0.092  5.7    5.9    6.6    7.6
    angle     (h 0.25) 37.5 -> 37.3, 40 -> 29.6, 42.5 -> 27.7, 45 -> 26.4,
              50 -> 24.5

Elastic settlement under gravity 1.2 cm.  Up to beta = phi the few moving
particles are corner particles of the lattice staircase on the face (99 %
of the particles move < 5 mm).  The failure angle is mesh dependent: the
slope fails between 37.5 and 40 deg at h = 0.25 m and between 42.5 and 45
deg at h = 0.5 m (where 42.5 deg only ravels, 0.9 m), above phi: the coarse
grid cannot resolve a shallow surface slip and stiffens the slope.  A
failed slope comes to rest at 24-30 deg, 5-10 deg below phi (dynamic
overshoot of the slide; psi < phi).  Default error: max(0.063 / 0.268,
1.070 / 4.82) = 0.24; about 6 s.
"""
from dataclasses import dataclass, field, replace
import time as _time

import numpy as np

import pympm
from pympm.geometry import ParticleSet, polygon
from verification.cases import within


@dataclass
class Params:
    E: float = 20.0e6          # Young's modulus [Pa] (seed 3.2)
    nu: float = 0.40           # Poisson's ratio [-]
    rho: float = 1900.0        # density [kg/m^3]
    c: float = 0.0             # cohesion [Pa]
    phi: float = 35.0          # friction angle [deg]
    psi: float = 5.0           # dilation angle [deg]
    g: float = 9.81            # gravity [m/s^2]
    H: float = 5.0             # slope height [m]
    base: float = 2.0          # base layer thickness below the toe [m]
    crest: float = 8.0         # crest plateau length (left side to crest edge) [m]
    runout: float = 14.0       # toe plateau length (toe to right side) [m]
    beta_stable: float = 30.0  # slope angle below phi [deg]
    beta_fail: float = 45.0    # slope angle above phi [deg]
    h: float = 0.5             # cell size [m]
    ppc: int = 2               # particles per cell and direction [-]
    courant: float = 0.4       # c_p dt / h [-]
    T: float = 15.0            # sand run time after the switch [s]
    damping: float = 0.0       # local damping during the sand run [-]
    pic: float = 0.001         # PIC fraction during the sand run [-] (see PIC below)
    settle_tol: float = 1e-6   # elastic stage: kinetic < tol * strain energy [-]
    settle_damping: float = 0.5  # elastic stage local damping [-]
    settle_max: int = 20000    # elastic stage step limit [-]
    every: float = 0.05        # sampling interval [s]
    interp: str = "ugimp"      # interpolation
    threads: int = 1           # OpenMP threads [-]


QUICK = {}                     # the default run is already quick
FULL = {"h": 0.25}             # the notebook's fine run
BETAS = (25.0, 30.0, 35.0, 37.5, 40.0, 42.5, 45.0, 50.0)
QUICK_BETAS = (30.0, 45.0)
TOL = 1.0
# PIC: pure FLIP (pic = 0) lets the stress-free surface particles of a
# cohesionless sand rattle in the FLIP null space, which neither the grid
# nor local damping sees: on the 30 deg slope (h = 0.5 m) the corner
# particles of the lattice staircase creep 0.13 m with eps_p up to 0.8 and
# the kinetic energy grows from 2 to 30 J/m over 4 s; the failed 45 deg
# mass flies apart and still has 1000 J/m after 15 s.  pic = 0.001 removes
# that (stable slope: 6 cm at h = 0.5 m, 3 cm at 0.25 m; the failed slope
# comes to rest) without arresting the slide; pic = 0.02 arrests the 45 deg
# slide after 0.4 m (its slip is not resolved by the coarse grid, so PIC
# takes it as noise).  Local damping 0.02-0.05 does neither.


@dataclass
class SlopeRun:
    beta: float                 # slope angle [deg]
    pos0: np.ndarray            # settled (elastic) positions (n, 2) [m]
    pos: np.ndarray             # final positions (n, 2) [m]
    ref: np.ndarray             # initial lattice positions, before gravity (n, 2) [m]
    eps_p: np.ndarray           # accumulated equivalent plastic strain (state 0) [-]
    ev_p: np.ndarray            # plastic volumetric strain (state 1) [-]
    t: np.ndarray               # sample times [s]
    kinetic: np.ndarray         # kinetic energy at the samples [J/m]
    umax: np.ndarray            # largest displacement at the samples [m]
    strain0: float              # elastic strain energy after settling [J/m]
    settle_steps: int
    steps: int
    wall: float
    failure: str = ""

    @property
    def disp(self):
        """Displacement magnitude of each particle from its settled position [m]."""
        return np.linalg.norm(self.pos - self.pos0, axis=1)

    @property
    def elastic_disp(self):
        """Largest displacement under gravity in the elastic stage [m]."""
        return float(np.max(np.linalg.norm(self.pos0 - self.ref, axis=1)))


@dataclass
class Result:
    params: Params
    runs: dict                  # beta -> SlopeRun
    extra: dict = field(default_factory=dict)


def p_wave_speed(p):
    M = p.E * (1 - p.nu) / ((1 + p.nu) * (1 - 2 * p.nu))
    return float(np.sqrt(M / p.rho))


def time_step(p):
    return p.courant * p.h / p_wave_speed(p)


def geometry(p, beta):
    """Polygon vertices (m, 2) and the box length L [m] for slope angle beta [deg]."""
    xc = p.crest
    xt = xc + p.H / np.tan(np.radians(beta))
    L = xt + p.runout
    top = p.base + p.H
    verts = [(0.0, 0.0), (L, 0.0), (L, p.base), (xt, p.base), (xc, top), (0.0, top)]
    return np.array(verts), L


def _grid(p, L):
    nx = int(np.ceil(L / p.h - 1e-9))
    ny = int(np.ceil((p.base + p.H) / p.h - 1e-9)) + 3
    return pympm.Grid(origin=(0.0, 0.0), h=p.h, nx=nx, ny=ny,
                      bc={"xmin": "slip", "xmax": "slip", "ymin": "fixed"})


def sand(p):
    return pympm.MohrCoulomb(p.E, p.nu, p.rho, p.c, p.phi, p.psi)


def setup(p, beta=None):
    """Elastic scene under gravity for slope angle ``beta`` (default beta_fail)."""
    beta = p.beta_fail if beta is None else beta
    verts, L = geometry(p, beta)
    scene = pympm.Scene(_grid(p, L), interp=p.interp, dt=time_step(p), gravity=(0.0, -p.g),
                        threads=p.threads)
    scene.add_particles(polygon(verts, p.h, p.ppc), pympm.Elastic(p.E, p.nu, p.rho))
    return scene


def run_one(p, beta, h5path=None):
    """Settle elastically, switch to the sand, run for p.T seconds."""
    import warnings
    verts, L = geometry(p, beta)
    ps = polygon(verts, p.h, p.ppc)
    scene = setup(p, beta)
    el = scene.build()
    ref = np.array(el.pos)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        nset = el.settle(tol=p.settle_tol, max_steps=p.settle_max, every=50,
                         damping=p.settle_damping)
    strain0 = el.energy()["strain"]
    pos0 = np.array(el.pos)
    # Sand: settled positions and stresses (areas and half-sizes of the lattice).
    settled = ParticleSet(pos0, ps.vol0, ps.half0)
    sc = pympm.Scene(_grid(p, L), interp=p.interp, dt=time_step(p), gravity=(0.0, -p.g),
                     damping=p.damping, pic=p.pic, threads=p.threads)
    sc.add_particles(settled, sand(p), stress=np.array(el.stress))
    sim = sc.build()
    dt = time_step(p)
    every = max(1, int(round(p.every / dt)))
    T, K, U = [0.0], [sim.energy()["kinetic"]], [0.0]

    def sample(s, step, t):
        T.append(t)
        K.append(s.energy()["kinetic"])
        U.append(float(np.max(np.linalg.norm(s.pos - pos0, axis=1))))
        return False

    failure = ""
    w0 = _time.perf_counter()
    try:
        sim.run(int(round(p.T / dt)), every=every, callback=sample, output=h5path)
    except pympm.MpmError as exc:
        failure = f"{type(exc).__name__}: {exc}"
    wall = _time.perf_counter() - w0
    st = np.array(sim.state)
    return SlopeRun(beta, pos0, np.array(sim.pos), ref, st[:, 0].copy(), st[:, 1].copy(),
                    np.array(T), np.array(K), np.array(U), strain0, nset, sim.step, wall,
                    failure)


def run(params=None, h5path=None, betas=None):
    """Run the stable and the failing slope (or ``betas``); Result.runs[beta]."""
    p = params or Params()
    betas = (p.beta_stable, p.beta_fail) if betas is None else betas
    runs = {}
    for b in betas:
        path = None if h5path is None else str(h5path).replace(".h5", f"_b{b:g}.h5")
        runs[float(b)] = run_one(p, float(b), path)
    return Result(p, runs)


def exact(beta, params=None):
    """Infinite-slope factor of safety tan(phi) / tan(beta) (c = 0) [-]; < 1 fails."""
    p = params or Params()
    return float(np.tan(np.radians(p.phi)) / np.tan(np.radians(beta)))


def d_fail(p):
    """(H / 2)(cot phi - cot beta_fail) [m]: crest-edge shift of a face turned to phi."""
    return 0.5 * p.H * (1 / np.tan(np.radians(p.phi)) - 1 / np.tan(np.radians(p.beta_fail)))


def d_stable(p):
    return 0.25 * d_fail(p)


def surface(pos, p):
    """Ground surface: the highest particle in each particle-spacing column.

    Returns x (column centres) and y [m]."""
    d = p.h / p.ppc
    x, y = pos.T
    k = np.floor(x / d).astype(int)
    ks = np.unique(k)
    top = np.array([y[k == j].max() for j in ks])
    return (ks + 0.5) * d, top + 0.5 * d


def slope_angle(pos, p, lo=0.2, hi=0.8):
    """Slope angle [deg]: least-squares line through the surface points between
    lo and hi of the slope height above the toe plateau."""
    xs, ys = surface(pos, p)
    z = (ys - p.base) / p.H
    m = (z >= lo) & (z <= hi)
    if m.sum() < 2:
        return float("nan")
    a = np.polyfit(xs[m], ys[m], 1)[0]
    return float(np.degrees(np.arctan(abs(a))))


def error(result):
    """max(disp_stable / D_stable, D_fail / disp_fail) [-] (inf if a run failed)."""
    p = result.params
    rs, rf = result.runs[float(p.beta_stable)], result.runs[float(p.beta_fail)]
    if rs.failure or rf.failure:
        return float("inf")
    return max(rs.disp.max() / d_stable(p), d_fail(p) / rf.disp.max())


def check(result):
    """The criterion of verification/test_cases.py and of the notebook's
    last cell: error(result) < TOL."""
    return within("slope", error(result), TOL)


def summary(r, p):
    """Per-run numbers: max and 99th-percentile displacement, final angle, ..."""
    d = r.disp
    return {"beta": r.beta, "FS": exact(r.beta, p), "disp_max": float(d.max()),
            "disp_p99": float(np.percentile(d, 99)), "elastic": r.elastic_disp,
            "angle0": slope_angle(r.pos0, p), "angle": slope_angle(r.pos, p),
            "eps_p_max": float(r.eps_p.max()), "frac_plastic": float(np.mean(r.eps_p > 0.01)),
            "K_max": float(r.kinetic.max()), "K_end": float(r.kinetic[-1]),
            "wall": r.wall, "steps": r.steps, "failure": r.failure}


def sweep(params=None, betas=BETAS):
    """summary() for each slope angle in ``betas``; returns (rows, Result)."""
    p = params or Params()
    res = run(p, betas=betas)
    return [summary(res.runs[float(b)], p) for b in betas], res
