"""The Lønstrup scene: grid, boundary conditions, materials, bodies, initial stress.

Seed paper, Section 3 (Andersen & Andersen, "Material-point-method analysis
of collapsing slopes").  What comes from the paper:

* 80 x 32 cells, 3 x 3 points per cell (Section 3.3), via
  :mod:`casestudy.lonstrup.geometry`;
* undrained clay: E = 20 MPa, nu = 0.40, rho0 = 1900 kg/m^3, c = 100 kPa,
  phi = 1 deg, psi = 0 deg; drained sand: E = 20 MPa, nu = 0.40,
  rho0 = 1900 kg/m^3, c = 0, phi = 35 deg, psi = 5 deg (Section 3.2);
* Delta t = 0.002 s (Section 3.3);
* initial stresses "determined using the algorithm presented by Andersen &
  Andersen (2008), where the gravity is gradually applied to the material
  points" (Section 3.3);
* the slide "initiated by increasing the density of the clay" (Section 4):
  ``clay_density`` (default the paper's rho0 = 1900 kg/m^3).

Assumptions (see ``data/README.md``): g = 9.81 m/s^2; the base of the box
fixed (no slip: it lies 22 m below sea level inside the soil, not on a
smooth surface) and both sides slip (rollers: a cut through a laterally
extensive soil mass, horizontal displacement zero by symmetry of the far
field); the top free.

Bodies.  Clay is body 0 and sand body 1 (the particle ``body`` field), as
the paper's frictional contact between them needs.  Without a ``contact``
(:func:`build`) the scene runs as one shared velocity field (clay and sand
welded at the interface), as the initial stress and :func:`stability` do;
the slide run (:mod:`casestudy.lonstrup.slide`) passes a
``pympm.Contact`` with the paper's clay-sand mu = 0.6.

Initial stress (:func:`initial_stress`).  Gravity is ramped linearly from 0
to g over ``ramp_time`` with local (Cundall) damping, then held with damping
until quasi-static: kinetic energy below ``tol`` (1e-6) times the strain
energy, tested every ``every`` steps (``Simulation.settle``).  The default
stage is *elastic*: the same E, nu and densities with the plastic limits
removed, so the stress is the elastic gravity state.  Settled with the
Mohr-Coulomb materials from the start (``elastic=False``), the
cohesionless sand begins at the apex of its yield surface (zero stress) and
yields near the surface under the first increments: measured on the full
section, 31 % of the sand and 61 % of the clay points end with more than
1e-3 equivalent plastic strain and the crest area 0.26 m away from the
elastic state, although that settle also comes to rest (3 020 steps).

Stability as one field (:func:`stability`): switched from the settled
elastic state to the Mohr-Coulomb clay and sand and run undamped, the
section stands (measured, full section, 9 s: largest displacement about
5 cm, bounded, not growing; 5-6 % of the sand points, near the crest and
the face where the elastic state has tension, yield at the switch, no clay
point does).  The single field welds clay to sand, so this says nothing
about the triggered slide along the interface.

:func:`k0_compare` compares the settled stress with a K0 field.
"""
from dataclasses import dataclass, field, replace
import time as _time
import warnings

import numpy as np

import pympm
from pympm.geometry import ParticleSet

from . import geometry as geo

__all__ = ["Params", "Built", "Settled", "materials", "grid", "build", "initial_stress",
           "k0_field", "k0_compare", "stability", "K0_TOL", "p_wave_speed"]


@dataclass
class Params:
    """Scene parameters.  Values from the seed paper are marked (paper, section)."""
    geometry: geo.Params = field(default_factory=geo.Params)
    # clay, undrained (paper, 3.2)
    clay_E: float = 20.0e6         # [Pa]
    clay_nu: float = 0.40          # [-]
    clay_density: float = 1900.0   # rho0 [kg/m^3]; raised to trigger the slide (paper, 4)
    clay_c: float = 100.0e3        # [Pa]
    clay_phi: float = 1.0          # [deg]
    clay_psi: float = 0.0          # [deg]
    # sand, drained (paper, 3.2)
    sand_E: float = 20.0e6         # [Pa]
    sand_nu: float = 0.40          # [-]
    sand_density: float = 1900.0   # [kg/m^3]
    sand_c: float = 0.0            # [Pa]
    sand_phi: float = 35.0         # [deg]
    sand_psi: float = 5.0          # [deg]
    sand_e0: float = 0.5           # initial void ratio [-] (paper, 3.2)
    sand_e_max: float = 0.0        # dilation cut-off [-]; the paper's 0.8 in slide.py, 0 = off here
    # solver
    dt: float = 0.002              # time step [s] (paper, 3.3)
    g: float = 9.81                # gravity [m/s^2] (assumption: standard gravity)
    interp: str = "ugimp"          # interpolation (assumption; see README)
    scheme: str = "usf"
    pic: float = 0.0               # PIC fraction of the velocity update [-]
    threads: int = 0               # OpenMP threads, 0 = default
    mass_tol: float = 1e-3         # light-node guard (fraction of the mean particle mass) [-]
    bc_base: str = "fixed"         # base of the box (assumption)
    bc_sides: str = "slip"         # both sides (assumption)
    # initial stress: gradually applied gravity, then damped to rest
    ramp_time: float = 1.0         # gravity ramp 0 -> g [s] (assumption; > 2 P-wave transits of the section)
    ramp_increments: int = 50      # gravity raised in this many equal steps [-]
    settle_damping: float = 0.5    # local damping while settling [-]
    settle_pic: float = 0.01       # PIC fraction while settling [-] (see initial_stress)
    settle_tol: float = 1e-6       # quasi-static: kinetic < tol * strain energy [-]
    settle_every: int = 20         # test interval [steps]
    settle_max: int = 20000        # step limit after the ramp [-]


# Tolerances of the K0 comparison at the test's coarse setting (40 x 16
# cells, 2 x 2 points per cell; :func:`coarse`), elastic stage.  Measured
# (README.md): section sigma_yy error in the level parts 0.125 and lateral
# ratio K 0.680 (K0 = 0.667, +2 %); level-layer control sigma_yy 0.106,
# sigma_xx 0.120.  At this resolution the error is the first-order
# discretisation error of the cell-constant strain (h = 5 m, 2 points per
# cell); the tolerances leave about 20 % margin.
K0_TOL = {"syy_level": 0.15,     # section: rel. L2 of sigma_yy vs rho g depth, level parts
          "K_level": 0.10,       # section: |K - K0| / K0, level parts
          "syy_control": 0.13,   # level layer: rel. L2 of sigma_yy
          "sxx_control": 0.15}   # level layer: rel. L2 of sigma_xx vs K0 sigma_v


def p_wave_speed(E, nu, rho):
    """Plane-strain P-wave speed sqrt(E (1 - nu) / ((1 + nu)(1 - 2 nu) rho)) [m/s]."""
    return float(np.sqrt(E * (1 - nu) / ((1 + nu) * (1 - 2 * nu) * rho)))


def materials(p, elastic=False):
    """(clay, sand) pympm materials; ``elastic=True``: the elastic twins (same E, nu, rho)."""
    if elastic:
        return (pympm.Elastic(p.clay_E, p.clay_nu, p.clay_density),
                pympm.Elastic(p.sand_E, p.sand_nu, p.sand_density))
    return (pympm.MohrCoulomb(p.clay_E, p.clay_nu, p.clay_density, p.clay_c, p.clay_phi,
                              p.clay_psi),
            pympm.MohrCoulomb(p.sand_E, p.sand_nu, p.sand_density, p.sand_c, p.sand_phi,
                              p.sand_psi, e0=p.sand_e0, e_max=p.sand_e_max))


def grid(p):
    """nx x ny square cells over the box of the geometry; base and side conditions."""
    g = p.geometry
    for name in ("bc_base", "bc_sides"):
        if getattr(p, name) not in ("fixed", "slip", "free"):
            raise ValueError(f"{name}: expected 'fixed', 'slip' or 'free', got "
                             f"{getattr(p, name)!r}")
    return pympm.Grid(origin=(g.x_left, g.z_base), h=g.h, nx=g.nx, ny=g.ny,
                      bc={"ymin": p.bc_base, "xmin": p.bc_sides, "xmax": p.bc_sides})


@dataclass
class Built:
    """A built scene and the bookkeeping to read it."""
    params: Params
    section: geo.Section
    scene: pympm.Scene
    sim: pympm.Simulation
    pos0: np.ndarray               # (n, 2) lattice positions in simulation order [m]
    material: np.ndarray           # (n,) CLAY / SAND in simulation order
    vol0: np.ndarray               # (n,) initial areas [m^2]


def build(p=None, elastic=False, section=None, pos=None, stress=None, F=None, gravity=None,
          damping=0.0, contact=None):
    """The Lønstrup scene, built.

    Parameters
    ----------
    p : Params
    elastic : bool
        Elastic twins of the materials (initial-stress stage).
    section : geometry.Section, optional
        Default: ``geometry.section(p.geometry)`` (the CSV files).
    pos : (n, 2) array, optional
        Particle positions (e.g. settled ones) in the order of
        :func:`geometry.points` grouped clay first; default the lattice.
    stress : (n, 4) array, optional
        Initial stress xx, yy, zz, xy [Pa], same order; default zero.
    F : (n, 4) array, optional
        Deformation gradients F11, F12, F21, F22, same order; default the
        identity.  Carry the settled F with settled positions: rebuilt with
        F = I, the particle domains keep their lattice size at compressed
        positions and the restart excites a transient (measured on the
        coarse section, elastic to elastic: 2.2 cm in 3 s against 0.2 cm
        with F carried over).
    gravity : float, optional
        Initial gravity magnitude [m/s^2]; default ``p.g``.
    damping : float
        Local damping of the scene [-].
    contact : pympm.Contact, optional
        Multi-body frictional contact between clay (body 0) and sand
        (body 1); default none (one shared field).

    Returns
    -------
    Built
        Clay particles first (body 0), then sand (body 1).
    """
    p = p or Params()
    sec = section or geo.section(p.geometry)
    ps, mat = geo.points(sec)
    order = np.concatenate([np.nonzero(mat == geo.CLAY)[0], np.nonzero(mat == geo.SAND)[0]])
    ps = ParticleSet(ps.pos[order], ps.vol0[order], ps.half0[order])
    mat = mat[order]
    pos0 = ps.pos.copy()
    if pos is not None:
        pos = np.asarray(pos, dtype=float)
        if pos.shape != ps.pos.shape:
            raise ValueError(f"pos: expected shape {ps.pos.shape}, got {pos.shape}")
        ps = ParticleSet(pos, ps.vol0, ps.half0)
    if stress is not None:
        stress = np.asarray(stress, dtype=float)
        if stress.shape != (len(ps), 4):
            raise ValueError(f"stress: expected shape {(len(ps), 4)}, got {stress.shape}")
    gmag = p.g if gravity is None else float(gravity)
    scene = pympm.Scene(grid(p), interp=p.interp, scheme=p.scheme, dt=p.dt, pic=p.pic,
                        gravity=(0.0, -gmag), damping=damping, threads=p.threads,
                        mass_tol=p.mass_tol, contact=contact)
    clay, sand = materials(p, elastic)
    for mid, m in ((geo.CLAY, clay), (geo.SAND, sand)):
        sel = mat == mid
        if not sel.any():
            continue
        scene.add_particles(ps.select(sel), m, body=mid,
                            stress=None if stress is None else stress[sel])
    sim = scene.build()
    if F is not None:
        F = np.asarray(F, dtype=float)
        if F.shape != (len(ps), 4):
            raise ValueError(f"F: expected shape {(len(ps), 4)}, got {F.shape}")
        sim.F[...] = F
        sim.check()
    return Built(p, sec, scene, sim, pos0, mat, ps.vol0.copy())


@dataclass
class Settled:
    """Result of :func:`initial_stress`."""
    built: Built
    pos: np.ndarray                # (n, 2) settled positions [m]
    stress: np.ndarray             # (n, 4) settled stress [Pa]
    F: np.ndarray                  # (n, 4) settled deformation gradients [-]
    steps: int                     # ramp + settle steps
    ramp_steps: int
    settled: bool                  # kinetic < tol * strain reached
    ratio: float                   # final kinetic / strain energy [-]
    energy: dict
    wall: float                    # [s]
    failure: str = ""
    history: dict = field(default_factory=dict)   # t, kinetic, strain during the run


def initial_stress(p=None, elastic=True, section=None):
    """Settle the scene under gradually applied gravity with local damping.

    Gravity rises linearly from 0 to ``p.g`` in ``p.ramp_increments`` equal
    steps over ``p.ramp_time`` (the gradual application of the paper,
    Section 3.3), with local damping ``p.settle_damping``; then the full
    gravity is held, still damped, until the kinetic energy is below
    ``p.settle_tol`` times the strain energy (tested every
    ``p.settle_every`` steps) or ``p.settle_max`` steps.

    Parameters
    ----------
    p : Params
    elastic : bool, default True
        True: elastic twins of the materials (the stress state is elastic);
        False: the Mohr-Coulomb clay and sand themselves.

    PIC while settling (``p.settle_pic`` = 0.01).  Local damping acts on the
    grid; particle velocity components the grid does not see are removed
    only by a PIC fraction.  With pure FLIP the full section stalls at
    kinetic / strain = 7e-6 after 20 000 steps (never reaching 1e-6); with
    0.01 it reaches 1e-6 in about 3 700 steps, and the K0 comparison of the
    two states agrees to three digits (measured: sigma_yy error 0.0576 vs
    0.0580 in the level parts), so the PIC fraction does not stop a creep
    early here.  The PIC fraction of the later run (``p.pic``) is restored.
    """
    p = p or Params()
    b = build(p, elastic=elastic, section=section, gravity=0.0, damping=p.settle_damping)
    sim = b.sim
    sim.set_solver(pic=p.settle_pic)
    n_ramp = max(1, int(round(p.ramp_time / p.dt)))
    inc = max(1, int(p.ramp_increments))
    T, K, U = [], [], []

    def sample(s, step, t):
        e = s.energy()
        T.append(t)
        K.append(e["kinetic"])
        U.append(e["strain"])
        return False

    failure = ""
    w0 = _time.perf_counter()
    done = 0
    settled = False
    try:
        for k in range(inc):
            sim.set_solver(gravity=(0.0, -p.g * (k + 1) / inc))
            steps = (n_ramp * (k + 1)) // inc - (n_ramp * k) // inc
            sim.run(steps, every=steps, callback=sample)   # one sample per increment
            done += steps
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", pympm.NotSettledWarning)
            done += sim.settle(tol=p.settle_tol, max_steps=p.settle_max, every=p.settle_every,
                               damping=p.settle_damping, pic=p.settle_pic, callback=sample)
        e = sim.energy()
        settled = e["kinetic"] < p.settle_tol * e["strain"]
    except pympm.MpmError as exc:
        failure = f"{type(exc).__name__}: {exc}"
    wall = _time.perf_counter() - w0
    sim.set_solver(pic=p.pic, damping=0.0, gravity=(0.0, -p.g))
    e = sim.energy()
    return Settled(b, np.array(sim.pos), np.array(sim.stress),
                   np.array(sim.F), done, n_ramp,
                   settled, e["kinetic"] / e["strain"] if e["strain"] > 0 else float("inf"),
                   e, wall, failure, {"t": np.array(T), "kinetic": np.array(K),
                                      "strain": np.array(U)})


# ---------------------------------------------------------------- K0 comparison
def k0_field(pos, material, sec, p, nsub=64):
    """Geostatic estimate at points (n, 2): overburden and K0 stresses.

    sigma_v = g * integral of rho over the column from the point up to the
    local ground surface (rho per material, classified along the column, so
    a denser clay counts), i.e. rho g x depth for one density; sigma_h =
    K0 sigma_v.  Compression negative.

    Returns
    -------
    dict
        ``depth`` [m], ``sv`` (= -sigma_v) [Pa], ``sh_elastic`` with
        K0 = nu / (1 - nu), ``sh_jaky`` with K0 = 1 - sin(phi) for the sand
        (Jaky; the clay, undrained with phi = 1 deg, keeps nu / (1 - nu)),
        and ``K0_elastic``, ``K0_jaky`` per point.
    """
    pos = np.asarray(pos, dtype=float)
    material = np.asarray(material).reshape(-1)
    zs = geo.surface_at(sec.surface, pos[:, 0])
    depth = np.maximum(zs - pos[:, 1], 0.0)
    # midpoint rule over nsub sub-intervals of each column
    s = (np.arange(nsub) + 0.5) / nsub
    zz = pos[:, 1][:, None] + depth[:, None] * s[None, :]
    xx = np.broadcast_to(pos[:, 0][:, None], zz.shape)
    col = geo.classify(np.column_stack([xx.ravel(), zz.ravel()]), sec).reshape(zz.shape)
    rho = np.where(col == geo.CLAY, p.clay_density, p.sand_density)
    sv = -p.g * rho.mean(axis=1) * depth
    nu = np.where(material == geo.CLAY, p.clay_nu, p.sand_nu)
    k_el = nu / (1 - nu)
    k_jaky = np.where(material == geo.SAND, 1 - np.sin(np.radians(p.sand_phi)), k_el)
    return {"depth": depth, "sv": sv, "sh_elastic": k_el * sv, "sh_jaky": k_jaky * sv,
            "K0_elastic": k_el, "K0_jaky": k_jaky}


def level_mask(pos, sec, max_slope=0.1, reach=2.0, min_depth=None):
    """Points under nearly level ground: the surface gradient stays below
    ``max_slope`` within ``reach`` depths (at least one cell) either side,
    and the point is deeper than ``min_depth`` (default one cell) so the
    surface row, where the lattice staircase dominates, is left out."""
    h = sec.params.h
    min_depth = h if min_depth is None else min_depth
    pos = np.asarray(pos, dtype=float)
    s = sec.surface
    grad = np.abs(np.diff(s[:, 1]) / np.diff(s[:, 0]))
    depth = geo.surface_at(s, pos[:, 0]) - pos[:, 1]
    reach = np.maximum(reach * depth, h)
    lo, hi = pos[:, 0] - reach, pos[:, 0] + reach
    # segment k spans [s[k,0], s[k+1,0]]: steep if it overlaps [lo, hi]
    steep = grad > max_slope
    bad = np.zeros(len(pos), dtype=bool)
    for k in np.nonzero(steep)[0]:
        bad |= (lo < s[k + 1, 0]) & (hi > s[k, 0])
    return (~bad) & (depth > min_depth)


def _rel(w, a, b):
    den = np.sum(w * b * b)
    return float(np.sqrt(np.sum(w * (a - b) ** 2) / den)) if den > 0 else float("inf")


def k0_compare(settled):
    """Settled sigma_yy and sigma_xx against the K0 field (:func:`k0_field`).

    The estimate is a 1D (laterally confined, level-ground) state; it holds
    under the beach and the plateau, not under the face, where the slope
    carries shear and the vertical stress departs from rho g depth.  So the
    measures are given for the level parts (:func:`level_mask`) and for all
    points.

    Returns
    -------
    dict
        Relative L2 errors (area-weighted) ``syy_level``, ``syy_all``
        (sigma_yy vs -sigma_v), ``sxx_level`` (sigma_xx vs K0 sigma_v with
        K0 = nu / (1 - nu)), ``sxx_jaky_level`` (vs 1 - sin phi in the sand);
        ``K_level``: the measured sum(sigma_xx) / sum(sigma_yy) in the level
        parts; ``n_level``, ``n``; inf if the settling failed.
    """
    b = settled.built
    if settled.failure:
        return {k: float("inf") for k in ("syy_level", "syy_all", "sxx_level",
                                          "sxx_jaky_level", "K_level")}
    ref = k0_field(b.pos0, b.material, b.section, b.params)
    sig = settled.stress
    m = level_mask(b.pos0, b.section)
    w = b.vol0
    return {"syy_level": _rel(w[m], sig[m, 1], ref["sv"][m]),
            "syy_all": _rel(w, sig[:, 1], ref["sv"]),
            "sxx_level": _rel(w[m], sig[m, 0], ref["sh_elastic"][m]),
            "sxx_jaky_level": _rel(w[m], sig[m, 0], ref["sh_jaky"][m]),
            "K_level": float(np.sum(w[m] * sig[m, 0]) / np.sum(w[m] * sig[m, 1])),
            "n_level": int(m.sum()), "n": len(w)}


# ---------------------------------------------------------------- stability with the real materials
def stability(settled, T=2.0, damping=0.0, every=25):
    """Switch the settled (elastic) state to the Mohr-Coulomb clay and sand
    and run ``T`` seconds under full gravity, single shared field.

    Returns
    -------
    dict
        ``disp_max``, ``disp_p99`` [m] (from the settled positions);
        ``disp_max_clay``, ``disp_max_sand``; ``plastic_frac`` (points with
        equivalent plastic strain > 1e-3) per material; ``kinetic`` history
        [J/m] and ``t`` [s]; ``failure``.
    """
    b0 = settled.built
    p = b0.params
    b = build(p, elastic=False, section=b0.section, pos=settled.pos, stress=settled.stress,
              F=settled.F, damping=damping)
    sim = b.sim
    T_, K_ = [0.0], [sim.energy()["kinetic"]]

    def sample(s, step, t):
        T_.append(t)
        K_.append(s.energy()["kinetic"])
        return False

    failure = ""
    w0 = _time.perf_counter()
    try:
        sim.run(int(round(T / p.dt)), every=every, callback=sample)
    except pympm.MpmError as exc:
        failure = f"{type(exc).__name__}: {exc}"
    d = np.linalg.norm(sim.pos - settled.pos, axis=1)
    eps = np.array(sim.state[:, 0])
    clay = b.material == geo.CLAY
    return {"disp_max": float(d.max()), "disp_p99": float(np.percentile(d, 99)),
            "disp_max_clay": float(d[clay].max()) if clay.any() else 0.0,
            "disp_max_sand": float(d[~clay].max()),
            "plastic_frac_clay": float(np.mean(eps[clay] > 1e-3)) if clay.any() else 0.0,
            "plastic_frac_sand": float(np.mean(eps[~clay] > 1e-3)),
            "t": np.array(T_), "kinetic": np.array(K_), "pos": np.array(sim.pos),
            "eps_p": eps.copy(), "material": b.material, "wall": _time.perf_counter() - w0,
            "failure": failure}


def coarse(p=None, nx=40, ny=16, ppc=2):
    """The same section on a coarser grid (same box): for quick tests."""
    p = p or Params()
    return replace(p, geometry=replace(p.geometry, nx=nx, ny=ny, ppc=ppc))
