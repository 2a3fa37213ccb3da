"""The dilation cut-off (seed Section 3.2): sand that loosens to its
maximum void ratio stops dilating and becomes a new continuum.

Model: a Mohr-Coulomb point's void ratio is e = (1 + e0) J - 1 with
J = det F; when e reaches e_max (J >= (1 + e_max) / (1 + e0)) the point
returns with psi = 0 from then on and moves to a new body, created on first
use and ranked after every body in the contact hierarchy, which the contact
algorithm then treats as a separate continuum: the loose sand can slide
over the dense sand beneath it.

Two checks:

1. Element (``run_element``): one point of sand under an isotropic
   confinement p0 = 1 MPa is driven (``Simulation.drive``) by a simple
   shear with a slight imposed expansion, L = [[0, gamma_dot], [0,
   eps_dot]], so that J = (1 + dt eps_dot)^k grows steadily and crosses the
   cut-off (1 + e_max) / (1 + e0) at a known step (e_max = 0.51 here).
   Before the cut the plastic volumetric over the equivalent plastic strain
   increment follows the flow rule with psi, sin psi / sqrt(1/3 +
   sin^2 psi / 9) (``dilatancy``; the dilatancy the element tests verify);
   after it the plastic volumetric strain must not grow at all (psi = 0,
   the stress stays compressive on the yield plane).

2. Shear box (``run``): a 2 x 0.4 m sand layer on a fixed base between
   smooth (slip) side walls, at rest under gravity (sigma_h = K0 sigma_v,
   K0 = 1 - sin phi), sheared by a top plate (a velocity region: the top
   node row between 0.2 m from either end, moving in x at 0.05 m/s).
   Contact is on; the new body's friction against the dense sand is
   tan phi.  The sand dilates in the band under the plate; points there reach
   e_max and join a new body; with contact, that loose body slides with the
   plate over the dense sand beneath, which stays at rest.  Measured: bodies
   present, points cut, the mean velocity of the loose and the dense sand
   between the plate's ends, and that every cut point (state 2) is in the
   new body and no dense point is.

   The side walls are part of the check, not a convenience: the at-rest
   state (sigma_h = K0 sigma_v, no shear stress) is an equilibrium only
   against walls that carry sigma_h.  Earlier the layer stood free in a
   box twice as wide, so its ends were vertical faces of cohesionless sand
   (c = 0) loaded by K0 sigma_v: they collapsed from the first steps (the
   corners at 0.25 m/s after 0.04 s), slumped some 0.6 m outwards and
   spread into a spray of cut points with J up to 9 (e ~ 12).  Such a lone
   point falling back onto the pile got a compressive stress of ~140 kPa
   (E = 20 MPa on the volume J V0) and rebounded at 7 m/s, above its free-
   fall speed, until one left the grid, after 1.2 to 1.9 s depending on
   the round-off (the Courant number: 0.3 passed, 0.2999999 and 0.29
   failed).  That slump is not the mechanism this case checks (it was
   outside the measured region), and the box has walls.

The sand is the paper's (E = 20 MPa, nu = 0.40, rho = 1900, c = 0,
phi = 35 deg) with psi = 20 deg and e_max = 0.6 (e0 = 0.5) instead of the
paper's psi = 5 deg and e_max = 0.8: the same mechanism, reached after a
shear strain of tenths instead of several units, so the check takes
seconds.
"""
import dataclasses
import time

import numpy as np

import pympm
from pympm.geometry import ParticleSet, rectangle
from verification.cases import within

G = 9.81


@dataclasses.dataclass
class Params:
    E: float = 20e6
    nu: float = 0.40
    rho: float = 1900.0
    phi: float = 35.0
    psi: float = 20.0
    e0: float = 0.5
    e_max: float = 0.6
    h: float = 0.05               # cell size [m]
    ppc: int = 2
    length: float = 2.0           # layer [m]
    height: float = 0.4
    plate_v: float = 0.05         # top plate velocity [m/s]
    plate_inset: float = 0.2      # plate ends this far inside the layer ends [m]
    t_end: float = 2.0            # [s]
    samples: int = 10
    courant: float = 0.3


QUICK = dict(t_end=1.0)
TOL = 1.0                         # see error()


@dataclasses.dataclass
class Result:
    params: Params
    t: np.ndarray
    bodies: list                  # bodies present per sample
    n_cut: np.ndarray             # points past the cut-off per sample
    v_loose: np.ndarray           # mean x velocity of the loose body under the plate [m/s]
    v_dense: np.ndarray           # of the dense sand in the upper half under the plate
    v_max: np.ndarray             # largest speed of any point [m/s]
    consistent: bool              # every cut point is in a new body, no dense point is
    final: dict                   # pos, body, void ratio at the end
    seconds: float


def sand(p):
    return pympm.MohrCoulomb(p.E, p.nu, p.rho, 0.0, p.phi, p.psi, e0=p.e0, e_max=p.e_max)


def run(p=None):
    p = p or Params()
    mat = sand(p)
    dt = p.courant * p.h / mat.wave_speed()
    x0 = p.length / 2
    # the box: smooth side walls at the layer's ends (see the module docstring)
    grid = pympm.Grid(origin=(x0, 0.0), h=p.h, nx=int(round(p.length / p.h)),
                      ny=int(round(2.5 * p.height / p.h)),
                      bc={"xmin": "slip", "xmax": "slip", "ymin": "fixed"})
    scene = pympm.Scene(grid, interp="ugimp", dt=dt, gravity=(0.0, -G), contact=pympm.Contact())
    ps = rectangle(x0, 0.0, x0 + p.length, p.height, p.h, p.ppc)
    # at rest: sigma_v = -rho g depth, sigma_h = (1 - sin phi) sigma_v (Jaky)
    syy = -p.rho * G * (p.height - ps.pos[:, 1])
    sxx = (1.0 - np.sin(np.radians(p.phi))) * syy
    scene.add_particles(ps, mat, stress=np.stack([sxx, syy, p.nu * (sxx + syy), 0 * syy], 1))
    sim = scene.build()
    a, b = x0 + p.plate_inset, x0 + p.length - p.plate_inset
    sim.add_velocity_region((a, b, p.height - 0.26 * p.h, p.height + 0.26 * p.h), vx=p.plate_v)
    t0 = time.perf_counter()
    out = {"t": [], "bodies": [], "n_cut": [], "v_loose": [], "v_dense": [], "v_max": []}
    n_each = int(round(p.t_end / p.samples / dt))
    for _ in range(p.samples):
        sim.run(n_each)
        body, x = sim.body, sim.pos[:, 0]
        under = (x > a + 0.3) & (x < b - 0.3)
        loose = under & (body != 0)
        dense = under & (body == 0) & (sim.pos[:, 1] > p.height / 2)
        out["t"].append(sim.time)
        out["bodies"].append(sim.contact_stats()["bodies"])
        out["n_cut"].append(int((sim.state[:, 2] > 0).sum()))
        out["v_loose"].append(sim.vel[:, 0][loose].mean() if loose.any() else np.nan)
        out["v_dense"].append(sim.vel[:, 0][dense].mean())
        out["v_max"].append(np.hypot(sim.vel[:, 0], sim.vel[:, 1]).max())
    cut = sim.state[:, 2] > 0
    consistent = bool(np.all(sim.body[cut] != 0) and np.all(sim.body[~cut] == 0))
    final = {"pos": np.array(sim.pos), "body": np.array(sim.body),
             "e": sim.void_ratio(), "eq_p": np.array(sim.state[:, 0])}
    return Result(p, np.array(out["t"]), out["bodies"], np.array(out["n_cut"]),
                  np.array(out["v_loose"]), np.array(out["v_dense"]), np.array(out["v_max"]), consistent, final,
                  time.perf_counter() - t0)


LOOSE_MIN = 0.4                   # loose body: at least this fraction of the plate velocity
DENSE_MAX = 0.05                  # dense sand beneath: at most this fraction


def error(r):
    """< 1 when the mechanism is complete: a second body appeared, the cut
    points are exactly the new body's, and over the second half of the run
    the loose body moves with at least LOOSE_MIN of the plate velocity
    while the dense sand beneath stays below DENSE_MAX of it (it slides
    over the dense sand).  max(LOOSE_MIN / loose, dense / DENSE_MAX)."""
    p = r.params
    if len(r.bodies[-1]) < 2 or not r.consistent:
        return np.inf
    half = slice(len(r.t) // 2, None)
    loose = np.nanmean(r.v_loose[half]) / p.plate_v
    dense = np.abs(r.v_dense[half]).max() / p.plate_v
    return max(LOOSE_MIN / loose if loose > 0 else np.inf, dense / DENSE_MAX)


def check(result):
    """The criterion of verification/test_cases.py and of the notebook's
    last cell: error(result) < TOL."""
    return within("cutoff", error(result), TOL)


def dilatancy(psi_deg):
    """Plastic volumetric over equivalent plastic strain increment on the
    yield plane: sin psi / sqrt(1/3 + sin^2 psi / 9) (state 0 is
    sqrt(2/3 de_p,dev : de_p,dev))."""
    s = np.sin(np.radians(psi_deg))
    return s / np.sqrt(1.0 / 3.0 + s * s / 9.0)


# ------------------------------------------------------------ element

@dataclasses.dataclass
class ElementParams:
    E: float = 20e6
    nu: float = 0.40
    phi: float = 35.0
    psi: float = 20.0
    e0: float = 0.5
    e_max: float = 0.51           # close to e0: the expansion stays small and elastic-compatible
    p0: float = 1e6               # isotropic confinement [Pa] (compressive)
    gamma_dot: float = 1.0        # [1/s]
    eps_dot: float = 0.05         # imposed expansion rate [1/s]
    dt: float = 1e-4
    steps: int = 3000


@dataclasses.dataclass
class ElementResult:
    params: ElementParams
    t: np.ndarray
    J: np.ndarray
    ev_p: np.ndarray              # accumulated plastic volumetric strain
    eq_p: np.ndarray              # accumulated equivalent plastic strain
    flag: np.ndarray
    t_cut_exact: float            # when J reaches (1 + e_max) / (1 + e0)


def run_element(p=None):
    p = p or ElementParams()
    mat = pympm.MohrCoulomb(p.E, p.nu, 1900.0, 0.0, p.phi, p.psi, e0=p.e0, e_max=p.e_max)
    grid = pympm.Grid(h=1.0, nx=4, ny=4)
    scene = pympm.Scene(grid, dt=p.dt)
    one = ParticleSet(np.array([[2.0, 2.0]]), np.array([1.0]), np.array([[0.5, 0.5]]))
    scene.add_particles(one, mat, stress=(-p.p0, -p.p0, -p.p0, 0.0))
    sim = scene.build()
    L = np.array([[0.0, p.gamma_dot], [0.0, p.eps_dot]])
    rows = []
    for _ in range(p.steps):
        sim.drive(L, 1)
        F = sim.F[0]
        rows.append((F[0] * F[3] - F[1] * F[2], sim.state[0, 1], sim.state[0, 0], sim.state[0, 2]))
    rows = np.array(rows)
    t = p.dt * np.arange(1, p.steps + 1)
    # F22 = prod (1 + dt eps_dot) and F11 = 1, so J = (1 + dt eps_dot)^k
    J_cut = (1 + p.e_max) / (1 + p.e0)
    k_cut = np.ceil(np.log(J_cut) / np.log1p(p.dt * p.eps_dot))
    return ElementResult(p, t, rows[:, 0], rows[:, 1], rows[:, 2], rows[:, 3], k_cut * p.dt)


def element_ratios(r):
    """Plastic volumetric / equivalent plastic strain increments before and
    after the cut, and the step where the flag appeared."""
    k = int(np.argmax(r.flag > 0))
    dv, dq = np.diff(r.ev_p), np.diff(r.eq_p)
    before = dv[: k - 1][dq[: k - 1] > 0]
    dq_b = dq[: k - 1][dq[: k - 1] > 0]
    return {"k_cut": k, "t_cut": r.t[k], "before": float(np.median(before / dq_b)),
            "after_max_dev": float(np.abs(dv[k:]).max()), "after_deq": float(dq[k:].sum())}
