"""Elastic disk collision (Sulsky, Zhou & Schreyer 1995; REFERENCES.md section 1).

Two elastic disks of radius r = 0.2 m, centred at (0.2, 0.2) and (0.8, 0.8)
in the unit square (20 x 20 cells, h = 0.05 m, 2 x 2 particles per cell,
E = 1000 Pa, nu = 0.3, rho = 1000 kg/m^3, plane strain), move towards each
other along the diagonal with velocities +(0.1, 0.1) and -(0.1, 0.1) m/s
(dt = 1 ms, t_end = 3.5 s, no gravity, free grid sides; 416 particles).
Defaults: uGIMP, USF, FLIP, light-node guard off (mass_tol = 0, see below).

Two ways of letting the disks meet are run:

* one shared nodal field (no ``Contact``): the original MPM, in which the
  disks interact through the common nodal velocity once their stencils
  share nodes (Sulsky et al. 1995);
* multi-body contact (``Contact(friction=0)``): each disk has its own nodal
  field, and where both have mass at a node and approach each other the
  velocities are corrected (Bardenhagen, Brackbill & Sulsky 2000).

Closed-form facts
-----------------
* Total momentum is zero and conserved: every transfer and the contact
  correction conserve nodal momentum (exactly with n2 = -n1), so the
  particle momentum stays at round-off.  error(result) is the largest
  |sum m_p v_p| over the run relative to sum m_p |v_p(0)|; TOL = 1e-12
  (3500 steps of round-off of size eps: at most ~ 3500 x 2.2e-16 = 7.8e-13
  in the linear worst case; measured 5.5e-16).  This needs mass_tol = 0:
  the light-node guard (default mass_tol = 1e-3) drops the force of nodes
  a stencil barely reaches, which costs exact conservation (measured
  1.2e-4 with it).  The case therefore runs with mass_tol = 0.
* The disks move rigidly until they first share a grid node, so the
  centre distance is d0 - |v_rel| t before that, and the surfaces would
  touch at t_c = (|c2 - c1| - 2 r) / |v_rel| = 1.586 s (``rigid_contact_time``).
* The body fields first share a node at a time that follows from the
  particle positions and the stencil support alone (``overlap_time``):
  a node is reached by a particle when it lies within h + l_p (uGIMP, l_p
  = the particle half-size) or h (MPM) of it in both directions.  Along the
  diagonal that happens while the surface gap g still satisfies roughly
  g / sqrt(2) < 2 (h + l_p), i.e. about 2 (h + l_p) / (2 v) = 0.6 s before
  t_c.  The seed's contact (Bardenhagen et al. 2000) is detected from
  velocities: a shared node where the bodies approach is corrected at
  once, so the first correction comes at the overlap time, long before the
  surfaces touch.  pympm's default detects contact from the particle
  domains instead (``detect="domains"``): a node is corrected only where
  the two bodies' domains, deformed by F, touch along the normal line
  through it, and the first correction comes within one cell of approach
  of t_c (``touch_window``).

Measured (default parameters, deterministic) are the energies, the first
correction and kinetic-energy drop, the time of the kinetic-energy
minimum, the separation time, the rebound ratio and the energy change of
the collision; the tolerances are beside them below and in test_disks.py.
"""
from dataclasses import dataclass, field, replace
import math
import time

import numpy as np

import pympm
from pympm.geometry import disk
from verification.cases import within


@dataclass
class Params:
    h: float = 0.05                 # cell size [m] (unit square: 1/h cells a side)
    ppc: int = 2                    # particles per cell and direction [-]
    radius: float = 0.2             # disk radius [m]
    c1: tuple = (0.2, 0.2)          # centre of disk 1 (body 0) [m]
    c2: tuple = (0.8, 0.8)          # centre of disk 2 (body 1) [m]
    v: float = 0.1                  # velocity components of disk 1, (v, v); disk 2 has -(v, v) [m/s]
    E: float = 1000.0               # Young's modulus [Pa]
    nu: float = 0.3                 # Poisson's ratio [-]
    rho: float = 1000.0             # density [kg/m^3]
    dt: float = 1e-3                # time step [s]
    t_end: float = 3.5              # simulated time [s]
    interp: str = "ugimp"           # "mpm", "ugimp", "gauss1".."gauss4"
    scheme: str = "usf"             # "usf", "usl", "musl"
    pic: float = 0.0                # PIC fraction of the velocity update [-], 0 = FLIP
    transfer: str = "flip"          # "flip", "apic", "tpic" (pympm.solver.KEYS)
    contact: bool = True            # multi-body contact (False: one shared field)
    friction: float = 0.0           # Coulomb coefficient between the disks [-]
    normals: str = "colour"         # contact normals (pympm.Contact)
    min_share: float = 0.03          # contact among bodies with this share of a node's mass [-]
    detect: str = "domains"         # contact detection (pympm.Contact)
    gap: float = 0.0                # contact displacement test [cells], 0 = velocity test only
    mass_tol: float = 0.0           # light-node guard [-]; 0 for exact momentum
    every: int = 10                 # history sampling [steps]
    snapshots: tuple = (0.0, 1.0, 1.6, 2.0, 2.6, 3.5)  # particle snapshots [s]
    threads: int = 1                # OpenMP threads (the run is tiny) [-]
    raise_errors: bool = False      # True: a pympm error propagates (False: Result.failure)


# The default run is 3500 steps of 416 particles (well under a second):
# quick mode shortens nothing.
QUICK = {}

# error(run(Params())): max |momentum| / sum m |v0|.  See the docstring.
TOL = 1e-12

# Contact, FLIP, uGIMP, default parameters (the measured values in brackets):
# * contact is detected from the particle domains: the first correction
#   comes within touch_window() of the rigid touch t_c (1.50 s);
# * rebound ratio (0.812) within REBOUND;
# * 1 - E_end / E_0 (0.070) below ENERGY_TOL.  With the stencil-overlap
#   detection of the seed (detect="velocity", min_share=0) the default run
#   lost only 0.6 % but contact began at 1.01 s, 2.3 cells before the
#   touch, and on 40 x 40 cells the disks gained energy from step ~2000 and
#   blew up (JacobianError) for every interpolation; the default contact
#   completes on every grid (GRID_LOSS) at the price of the loss below,
#   which falls with h (the 2 % of issue 12 is not reached).
REBOUND = (0.78, 0.85)
ENERGY_TOL = 0.08
# 1 - E_end / E_0 on 20, 40 and 80 cells a side, measured for MPM / uGIMP /
# gauss2: 0.071 / 0.070 / 0.091 at h = 0.05; 0.070 / 0.060 / 0.062 at
# 0.025; 0.035 / 0.028 / 0.034 at 0.0125; the bound each grid meets.
GRID_LOSS = {0.05: 0.10, 0.025: 0.08, 0.0125: 0.04}
# Runs that do not complete (the tests mark them xfail): none with the
# default contact.  With min_share = 0 uGIMP and MPM failed on 80 x 80 cells
# (det F <= 0 after the rebound), with 0.01 uGIMP still did.
GRID_FAILS = {}
# APIC without a PIC blend (transfer="apic", pic = 0; issue 16 asks for at
# most 2 % lost per contact at h = 0.05 and 0.025): 1 - E_end / E_0 of one
# collision, measured for uGIMP / MPM / gauss2 (MPM: APIC's C form, the same
# transfer as TPIC; csrc/affine.h).  Not met: APIC transfers the velocity
# from the grid alone and dissipates what the particles' affine fields do
# not hold, like a PIC blend of about 1 % (PIC_LOSS).  The loss is real
# dissipation, not energy hidden in the affine part: the grid's kinetic
# energy after a P2G gives the same figures (0.426 and 0.209 for uGIMP).
# Without contact (one shared field) uGIMP loses 0.45 at h = 0.05 (FLIP
# gains 0.12).  It falls about as h.  Momentum stays at round-off (TOL).
APIC_LOSS = {0.05: {"ugimp": 0.426, "mpm": 0.304, "gauss2": 0.407},
             0.025: {"ugimp": 0.209, "mpm": 0.173, "gauss2": 0.216}}
APIC_TARGET = 0.02
# Energy above E_0 at any sample, APIC: none for uGIMP and gauss2; MPM's C
# form gains 0.35 % at h = 0.05 before the contact dissipates it (its
# affine energy m C D C^T / 2 follows D_p = diag(a (1 - a), b (1 - b)) h^2
# as the particles cross cells; the bench's falling MPM block inverts a
# particle at step 170 with it, as FLIP with USL does).
APIC_GAIN = {"ugimp": 1e-9, "gauss2": 1e-9, "mpm": 0.005}
KE_DROP = 1e-3                      # relative kinetic-energy drop that marks contact [-]
# A PIC blend that engages contact correctly (see pic_sweep): pic = 0.01
# loses 0.417 of the energy (FLIP 0.006); the test asserts > PIC_LOSS.
PIC = 0.01
PIC_LOSS = 0.3


@dataclass
class Result:
    params: Params
    t: np.ndarray                   # sample times [s]
    kinetic: np.ndarray             # sum m v^2 / 2 [J/m]
    strain: np.ndarray              # strain energy [J/m]
    momentum: np.ndarray            # (n_samples, 2) total momentum [kg/(m s)]
    centre1: np.ndarray             # (n_samples, 2) centre of mass of disk 1 [m]
    centre2: np.ndarray             # (n_samples, 2) centre of mass of disk 2 [m]
    vel1: np.ndarray                # (n_samples, 2) mean velocity of disk 1 [m/s]
    vel2: np.ndarray                # (n_samples, 2) mean velocity of disk 2 [m/s]
    corrected: np.ndarray           # contact-corrected nodes in the last step [-]
    interface: np.ndarray           # nodes where both body fields have mass [-]
    shared: np.ndarray              # nodes reached by both disks' stencils (geometric) [-]
    n: int = 0                      # particles [-]
    msv0: float = 0.0               # sum m_p |v_p(0)| [kg/(m s)]
    snapshots: dict = field(default_factory=dict)  # time -> (pos (n, 2), body (n,))
    failure: str = ""               # error message if the run stopped early
    wall: float = 0.0               # wall time of the run [s]

    @property
    def total(self):
        """Kinetic plus strain energy [J/m]."""
        return self.kinetic + self.strain

    @property
    def distance(self):
        """Distance between the disk centres of mass [m]."""
        return np.hypot(*(self.centre2 - self.centre1).T)


# ------------------------------------------------------------------ set-up
def material(p):
    return pympm.Elastic(p.E, p.nu, p.rho)


def setup(p):
    """The scene: two disks as bodies 0 and 1, contact or one shared field."""
    n = int(round(1.0 / p.h))
    grid = pympm.Grid(h=p.h, nx=n, ny=n)
    contact = (pympm.Contact(friction=p.friction, normals=p.normals, gap=p.gap,
                             min_share=p.min_share, detect=p.detect) if p.contact else None)
    sc = pympm.Scene(grid, interp=p.interp, scheme=p.scheme, dt=p.dt, pic=p.pic,
                     mass_tol=p.mass_tol, threads=p.threads, contact=contact,
                     transfer=p.transfer)
    mat = material(p)
    sc.add_particles(disk(*p.c1, p.radius, h=p.h, ppc=p.ppc), mat, velocity=(p.v, p.v), body=0)
    sc.add_particles(disk(*p.c2, p.radius, h=p.h, ppc=p.ppc), mat, velocity=(-p.v, -p.v), body=1)
    return sc.build()


def support(p):
    """Half-width [m] of the stencil of a particle in each direction."""
    return p.h if p.interp == "mpm" else p.h + 0.5 * p.h / p.ppc


def shared_nodes(pos, body, p):
    """Grid nodes reached by particles of both disks, from positions (n, 2).

    A node is reached by a particle when it lies strictly within
    ``support(p)`` of it in both directions (the shape function is then
    positive).  Returns the number of such nodes.
    """
    s, h = support(p), p.h
    nn = int(round(1.0 / h)) + 1
    reached = []
    for b in (0, 1):
        x, y = pos[body == b].T
        mask = np.zeros((nn, nn), bool)
        i0 = np.floor((x - s) / h).astype(int) + 1
        j0 = np.floor((y - s) / h).astype(int) + 1
        k = int(math.ceil(2 * s / h)) + 1
        for di in range(k):
            for dj in range(k):
                i, j = i0 + di, j0 + dj
                ok = ((np.abs(i * h - x) < s) & (np.abs(j * h - y) < s)
                      & (i >= 0) & (i < nn) & (j >= 0) & (j < nn))
                mask[j[ok], i[ok]] = True
        reached.append(mask)
    return int(np.count_nonzero(reached[0] & reached[1]))


# ------------------------------------------------------------------ closed form
def relative_speed(p):
    """|v2 - v1| along the line of centres [m/s]."""
    return 2 * math.sqrt(2) * p.v


def rigid_contact_time(p):
    """Time at which rigidly moving surfaces touch, (|c2 - c1| - 2 r) / |v_rel| [s]."""
    d0 = math.dist(p.c1, p.c2)
    return (d0 - 2 * p.radius) / relative_speed(p)


def exact(t, p):
    """Rigid motion before the first interaction: centre distance [m] and
    total momentum (zero) [kg/(m s)] at times t [s]; valid for t < overlap_time."""
    t = np.asarray(t, float)
    return {"distance": math.dist(p.c1, p.c2) - relative_speed(p) * t,
            "momentum": np.zeros(t.shape + (2,))}


def touch_window(p):
    """How far the first correction may lie from the rigid touch [s]: one
    cell of approach at the relative speed, plus one history sample."""
    return p.h / relative_speed(p) + (p.every + 1) * p.dt


def overlap_time(p):
    """First time step at which the two disks, moving rigidly, reach a common
    grid node (their body fields overlap) [s]: where velocity-based contact
    is first detected."""
    sim = setup(replace(p, contact=False))
    pos0, body = np.array(sim.pos), np.array(sim.body)
    vel = np.array(sim.vel)
    t_c = rigid_contact_time(p)
    for k in range(int(t_c / p.dt) + 2):
        t = k * p.dt
        if shared_nodes(pos0 + vel * t, body, p):
            return t
    return float("nan")


# ------------------------------------------------------------------ run
def run(params=None):
    p = params or Params()
    t0 = time.perf_counter()
    sim = setup(p)
    body = np.array(sim.body)
    m = np.array(sim.mass)
    in1, in2 = body == 0, body == 1
    m1, m2 = m[in1].sum(), m[in2].sum()
    msv0 = float(np.sum(m * np.linalg.norm(sim.vel, axis=1)))
    hist = {k: [] for k in ("t", "kinetic", "strain", "momentum", "centre1", "centre2",
                            "vel1", "vel2", "corrected", "interface", "shared")}
    snaps, want = {}, sorted(p.snapshots)

    def record(s, *_):
        e = s.energy()
        pos, vel = s.pos, s.vel
        hist["t"].append(s.time)
        hist["kinetic"].append(e["kinetic"])
        hist["strain"].append(e["strain"])
        hist["momentum"].append(e["momentum"])
        hist["centre1"].append(m[in1] @ pos[in1] / m1)
        hist["centre2"].append(m[in2] @ pos[in2] / m2)
        hist["vel1"].append(m[in1] @ vel[in1] / m1)
        hist["vel2"].append(m[in2] @ vel[in2] / m2)
        st = s.contact_stats() if p.contact else {"corrected_nodes": 0, "interface_nodes": 0}
        hist["corrected"].append(st["corrected_nodes"])
        hist["interface"].append(st["interface_nodes"])
        hist["shared"].append(shared_nodes(pos, body, p))
        for ts in want:
            if ts not in snaps and s.time >= ts - 0.5 * p.dt:
                snaps[ts] = (np.array(pos), body)
        return False

    record(sim)
    failure = ""
    try:
        sim.run(int(round(p.t_end / p.dt)), every=p.every, callback=record)
    except pympm.MpmError as exc:
        if p.raise_errors:
            raise
        failure = str(exc)
    out = {k: np.array(v) for k, v in hist.items()}
    return Result(p, out["t"], out["kinetic"], out["strain"], out["momentum"], out["centre1"],
                  out["centre2"], out["vel1"], out["vel2"], out["corrected"], out["interface"],
                  out["shared"], sim.n, msv0, snaps, failure, time.perf_counter() - t0)


# ------------------------------------------------------------------ measures
def momentum_error(result):
    """max_t |sum m_p v_p| / sum m_p |v_p(0)| [-]."""
    return float(np.max(np.hypot(*result.momentum.T)) / result.msv0)


def error(result):
    return momentum_error(result)


def check(result):
    """The criterion of verification/test_cases.py and of the notebook's
    last cell: error(result) < TOL."""
    return within("disks", error(result), TOL)


def _first(t, mask):
    return float(t[np.argmax(mask)]) if np.any(mask) else float("nan")


def first_contact(result):
    """First samples at which the disks interact [s]: ``shared`` (the
    stencils share a node), ``corrected`` (a contact correction, contact
    runs only) and ``kinetic`` (kinetic energy below (1 - KE_DROP) KE_0)."""
    r = result
    return {"shared": _first(r.t, r.shared > 0),
            "corrected": _first(r.t, r.corrected > 0),
            "kinetic": _first(r.t, r.kinetic < (1 - KE_DROP) * r.kinetic[0])}


def kinetic_minimum(result):
    """Time [s] and value [J/m] of the smallest kinetic energy."""
    k = int(np.argmin(result.kinetic))
    return float(result.t[k]), float(result.kinetic[k])


def separation_time(result):
    """First sample after the kinetic-energy minimum from which no node is
    corrected again (contact) or shared again (one field) and the centres
    move apart [s]; nan if the disks have not separated by the end."""
    r = result
    touching = r.corrected > 0 if r.params.contact else r.shared > 0
    k_min = int(np.argmin(r.kinetic))
    later = np.nonzero(touching[k_min:])[0]
    k = k_min + (later[-1] + 1 if len(later) else 0)
    if k >= len(r.t) or not np.all(np.diff(r.distance[k:]) >= 0.0):
        return float("nan")
    return float(r.t[k])


def rebound_ratio(result):
    """-(final mean velocity of disk 1 along the line of centres) / (initial) [-]:
    1 for a perfectly elastic rebound of rigid disks, < 1 when energy stays in
    vibration or is dissipated."""
    d = np.subtract(result.params.c2, result.params.c1)
    d = d / np.linalg.norm(d)
    return float(-(result.vel1[-1] @ d) / (result.vel1[0] @ d))


def energy_loss(result):
    """1 - E_end / E_0 of kinetic + strain energy [-] (negative: energy gained)."""
    return float(1.0 - result.total[-1] / result.total[0])


def energy_dip(result):
    """1 - min_t E / E_0: how far the total energy falls during the collision [-]."""
    return float(1.0 - result.total.min() / result.total[0])


def summary(result, t_overlap=None):
    """The measured figures of one run as a dict."""
    p = result.params
    fc = first_contact(result)
    tk, kmin = kinetic_minimum(result)
    out = {"contact": p.contact, "interp": p.interp, "pic": p.pic, "n": result.n,
           "t_rigid": rigid_contact_time(p), "t_shared": fc["shared"],
           "t_corrected": fc["corrected"], "t_ke_drop": fc["kinetic"],
           "t_ke_min": tk, "ke_min_frac": kmin / result.kinetic[0],
           "t_separation": separation_time(result), "d_min": float(result.distance.min()),
           "d_end": float(result.distance[-1]), "rebound": rebound_ratio(result),
           "energy_loss": energy_loss(result), "energy_dip": energy_dip(result),
           "momentum": momentum_error(result), "failure": result.failure,
           "wall": result.wall}
    if t_overlap is not None:
        out["t_overlap"] = t_overlap
    return out


def pic_sweep(params=None, pics=(0.0, 0.001, 0.002, 0.005, 0.01, 0.02, 0.05, 0.1, 0.2, 0.5, 1.0),
              contacts=(True, False)):
    """summary() for each PIC fraction, with contact and with one field."""
    p = params or Params()
    return [summary(run(replace(p, pic=a, contact=c))) for c in contacts for a in pics]
