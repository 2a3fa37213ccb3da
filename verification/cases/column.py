"""Elastic column under self-weight (REFERENCES.md section 4b).

A column of height H (top free) is loaded by gravity g applied at t = 0 and
brought to rest by local (Cundall) damping with ``Simulation.settle``: the
run stops when the kinetic energy is below ``settle_tol`` (1e-6) times the
strain energy.  Two configurations:

* ``"confined"``: the column fills the box in x (``ncol`` cells wide); the
  box sides and base are slip (rollers), so the state is one-dimensional:

      sigma_yy(Y) = -rho g (H - Y),  sigma_xx = sigma_zz = K0 sigma_yy,
      K0 = nu / (1 - nu),
      u_y(Y) = -(rho g / M) (H Y - Y^2 / 2),  M = E (1 - nu) / ((1 + nu)(1 - 2 nu)).

  sigma_yy(Y) with Y the initial height is exact also at finite strain (the
  weight above a material point per unit width); u_y is small-strain (the
  base strain is 1.5 % at the defaults).
* ``"light"``: a free-standing column ``width`` cells wide (default 2.37 h)
  whose sides lie off the cell boundaries (left side at ``offset`` h, right
  side 0.001 h short of a node line, so the bulge (nu = 0.3) carries it
  across), base fixed, sides free.  The nodes just outside the sides get a
  tiny mass; ``mass_tol`` (default 1e-3 of the mean particle mass) keeps
  them from taking a force.  Away from the base sigma_yy is still
  -rho g (H - Y) (equilibrium of a free-sided column); the base fixity adds
  a local disturbance over about one width.  The top settlement is compared
  with the plane-strain unconfined value rho g H^2 / (2 M) with
  M = E / (1 - nu^2).

Measured: the relative L2 error of sigma_yy over the particles (light: those
at least one width above the base),
||sigma_yy - exact||_2 / ||exact||_2 (area-weighted); the relative error
of sigma_xx and sigma_zz against K0 sigma_yy (confined); the top
settlement; and the largest particle speed during the run, compared with
v_bound = 2 g H / c (the top speed when the wave reflected at the base
returns, the peak of the undamped 1D response to suddenly applied gravity).

Expected accuracy: with linear (or uGIMP, for particles inside one cell)
gradients the strain is constant in a cell and equals the cell average, so
the two particle rows of a cell carry sigma_yy errors of +-rho g h / 4; the
relative L2 error is then sqrt(3) h / (4 H), first order in h: 1.35 % at
H / h = 32.

Time step: dt = courant * (h / ppc) / c, c the plane-strain P-wave speed.
"""
from dataclasses import dataclass, field, replace

import numpy as np

import pympm
from pympm.grid import INTERPS
from pympm.geometry import ParticleSet, rectangle
from verification.cases import fit_order, within



@dataclass
class Params:
    H: float = 10.0            # column height [m]
    E: float = 1.0e7           # Young's modulus [Pa]
    nu: float = 0.3            # Poisson's ratio [-]
    rho: float = 2000.0        # density [kg/m^3]
    g: float = 9.81            # gravity [m/s^2]
    config: str = "confined"   # "confined" or "light"
    ny: int = 32               # cells over the height [-]
    ncol: int = 1              # confined: column width in cells [-]
    width: float = 2.37        # light: column width in cells [-]
    offset: float = 4.629      # light: left side at offset * h [-]
    ppc: int = 2               # particles per cell and direction [-]
    courant: float = 0.2       # c dt / (h / ppc) [-]
    settle_tol: float = 1e-6   # stop when kinetic < settle_tol * strain energy [-]
    damping: float = 0.5       # Cundall damping coefficient while settling [-]
    max_steps: int = 50000     # settle step limit [-]
    every: int = 20            # settle test / speed sample interval [steps]
    interp: str = "ugimp"      # "mpm", "ugimp", "gauss1".."gauss4", "bspline2", "bspline3"
    scheme: str = "usf"        # "usf", "usl", "musl"
    mass_tol: float = 1e-3     # light-node threshold (fraction of mean particle mass) [-]
    threads: int = 1           # OpenMP threads (the runs are tiny) [-]


QUICK = {"max_steps": 20000}
# Stiff variant (settlement << h at every resolution: no cell crossing), where
# every scheme converges at first order; the test asserts STIFF_ORDER.
STIFF_E = 1.0e9
STIFF_SETTLE_TOL = 1e-9  # kinetic/strain 1e-6 stops early at 128 cells (3 % error)
STIFF_ORDER = 0.7
QUICK_NYS = (16, 32)
# ny = 8 is left out: there the particle kinetic energy stalls at 1.6e-6 x
# strain (FLIP velocities the grid does not see, which grid damping cannot
# remove), above settle_tol, while the positions no longer change.
NYS = (16, 32, 64, 128)

# The requirement: relative L2 error of sigma_yy <= 2 % at the
# default resolution.  Predicted sqrt(3) / (4 * 32) = 1.35 % (see above);
# the measured value is in the notebook and the report.
TOL = 0.02
# Light-node configuration (config="light", defaults otherwise): settled,
# sigma_yy error (one width above the base) within the same 2 %, and the
# largest particle speed below SPEED_TOL * v_bound, v_bound = 2 g H / c
# (the exact bound of the undamped continuum; damping only lowers it, a
# thrown-off particle exceeds it by orders of magnitude).
SPEED_TOL = 1.0
# Left running long after it settles, the light column (10 m tall, 0.74 m wide)
# tips over with sideways momentum growing about 4.5x per 5000 steps, for any
# mass_tol and for MUSL alike.  That is self-weight buckling, not a numerical
# instability: the critical height of a free-standing strip under its own
# weight, l = (7.837 E' I / q)^(1/3) with E' = E / (1 - nu^2), I = b^3 / 12 and
# q = rho g b, is 5.9 m here (Greenhill's column).  A 2.3 m wide column
# (critical height 12 m) stays up over the same 60000 steps.

# The B-splines, tested in verification/test_column.py.  Stiff variant at
# 32 cells: measured 0.122 % (bspline2) and 0.104 % (bspline3) against
# uGIMP's first-order 1.35 %; BSPLINE_STIFF_TOL is 0.15 %.  The default
# (soft) column at 64 cells: 0.78 % / 0.62 % at settle_tol = 1e-6, where the
# error is the unfinished settling, not the discretisation: at settle_tol =
# 1e-10 (200000 steps, kinetic/strain still above it) bspline2 gives
# 0.079 % and bspline3 0.102 % (docs/MEASUREMENTS.md), so the 0.1 %
# is reached by bspline2 at 64 cells; BSPLINE_SETTLED_TOL asserts it (slow).
BSPLINE_STIFF_TOL = 1.5e-3
BSPLINE_SETTLED_TOL = 1.0e-3


@dataclass
class Result:
    params: Params
    Y: np.ndarray               # initial particle heights [m]
    X: np.ndarray               # initial particle x [m]
    pos: np.ndarray             # settled positions (n, 2) [m]
    stress: np.ndarray          # settled stress (n, 4) [Pa]
    vol0: np.ndarray            # particle areas [m^2]
    steps: int                  # steps taken to settle
    settled: bool               # kinetic < settle_tol * strain reached
    vmax: float                 # largest particle speed seen during the run [m/s]
    energy: dict                # final sim.energy()
    wall: float = 0.0           # wall time [s]
    failure: str = ""           # error message if the run raised (e.g. a particle left the grid)
    extra: dict = field(default_factory=dict)


def cell_size(p):
    return p.H / p.ny


def modulus(p):
    """Constrained modulus M [Pa]: confined E(1-nu)/((1+nu)(1-2nu)), light E/(1-nu^2)."""
    E, nu = p.E, p.nu
    if p.config == "confined":
        return E * (1 - nu) / ((1 + nu) * (1 - 2 * nu))
    if p.config == "light":
        return E / (1 - nu * nu)
    raise ValueError(f"config: expected 'confined' or 'light', got {p.config!r}")


def k0(p):
    return p.nu / (1 - p.nu)


def p_wave_speed(p):
    E, nu = p.E, p.nu
    return np.sqrt(E * (1 - nu) / ((1 + nu) * (1 - 2 * nu) * p.rho))


def time_step(p):
    return p.courant * cell_size(p) / p.ppc / p_wave_speed(p)


def speed_bound(p):
    """v_bound = 2 g H / c [m/s] (c: the 1D wave speed sqrt(M / rho) of the configuration)."""
    return 2 * p.g * p.H / np.sqrt(modulus(p) / p.rho)


def exact(Y, p):
    """Settled state at initial height Y [m].

    Returns
    -------
    dict
        ``syy`` [Pa]; ``sxx`` = ``szz`` = K0 syy (confined) or 0 / nu syy
        (light, plane strain: sxx = 0, szz = nu syy); ``uy`` [m].
    """
    syy = -p.rho * p.g * (p.H - Y)
    M = modulus(p)
    uy = -(p.rho * p.g / M) * (p.H * Y - Y * Y / 2)
    if p.config == "confined":
        return {"syy": syy, "sxx": k0(p) * syy, "szz": k0(p) * syy, "uy": uy}
    return {"syy": syy, "sxx": 0 * syy, "szz": p.nu * syy, "uy": uy}


def settlement_exact(p):
    """Top settlement rho g H^2 / (2 M) [m] (positive downwards)."""
    return p.rho * p.g * p.H ** 2 / (2 * modulus(p))


def _particles(p):
    h = cell_size(p)
    if p.config == "confined":
        return rectangle(0.0, 0.0, p.ncol * h, p.H, h, p.ppc)
    # Off-lattice: nxp columns exactly filling the width, square rows in y.
    W, x0 = p.width * h, p.offset * h
    nxp = max(1, int(round(W / (h / p.ppc))))
    dx, dy = W / nxp, h / p.ppc
    xs = x0 + (np.arange(nxp) + 0.5) * dx
    ys = (np.arange(p.ny * p.ppc) + 0.5) * dy
    X, Y = np.meshgrid(xs, ys)
    n = X.size
    return ParticleSet(np.column_stack([X.ravel(), Y.ravel()]), np.full(n, dx * dy),
                       np.tile([dx / 2, dy / 2], (n, 1)))


def setup(p):
    h = cell_size(p)
    if p.config == "confined":
        grid = pympm.Grid(origin=(0.0, 0.0), h=h, nx=p.ncol, ny=p.ny + 1,
                          bc={"xmin": "slip", "xmax": "slip", "ymin": "slip"})
    else:
        nx = int(np.ceil(p.offset + p.width)) + 4
        grid = pympm.Grid(origin=(0.0, 0.0), h=h, nx=nx, ny=p.ny + 2,
                          bc={"ymin": "fixed"})
    scene = pympm.Scene(grid, interp=p.interp, scheme=p.scheme, dt=time_step(p),
                        gravity=(0.0, -p.g), mass_tol=p.mass_tol, threads=p.threads)
    scene.add_particles(_particles(p), pympm.Elastic(p.E, p.nu, p.rho))
    return scene


def run(params=None):
    """Apply gravity at t = 0 and settle with Cundall damping."""
    import time as _time
    import warnings
    p = params or Params()
    sim = setup(p).build()
    X, Y = np.array(sim.pos[:, 0]), np.array(sim.pos[:, 1])
    vmax = [0.0]

    def track(s, step, t):
        v = s.vel
        vmax[0] = max(vmax[0], float(np.sqrt(np.max(v[:, 0] ** 2 + v[:, 1] ** 2))))
        return False

    old = sim.solver["damping"]
    sim.set_solver(damping=p.damping)
    wall0 = _time.perf_counter()
    failure = ""
    step0 = sim.step
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            sim.run(p.max_steps, every=p.every, callback=track, stop_ratio=p.settle_tol)
    except pympm.MpmError as exc:  # reported in the Result, judged by the caller
        failure = f"{type(exc).__name__}: {exc}"
    steps = sim.step - step0
    wall = _time.perf_counter() - wall0
    sim.set_solver(damping=old)
    e = sim.energy()
    settled = not failure and e["kinetic"] < p.settle_tol * e["strain"]
    return Result(p, Y, X, np.array(sim.pos), np.array(sim.stress), np.array(sim.vol0),
                  steps, settled, vmax[0], e, wall, failure)


def _rel(V, a, b):
    return float(np.sqrt(np.sum(V * (a - b) ** 2) / np.sum(V * b ** 2)))


def error(result, base_skip=None):
    """Relative L2 error of sigma_yy over the particles [-] (inf if the run failed).

    Confined: all particles.  Light: the particles with Y >= base_skip
    (default one column width, ``width * h``), because the fixed base of a
    free-sided column disturbs the uniaxial state over about one width
    (a real 2D effect, not a discretization error); ``base_skip=0`` gives
    the whole column."""
    if result.failure:
        return float("inf")
    p = result.params
    if base_skip is None:
        base_skip = p.width * cell_size(p) if p.config == "light" else 0.0
    m = result.Y >= base_skip
    ex = exact(result.Y[m], p)
    return _rel(result.vol0[m], result.stress[m, 1], ex["syy"])


def check(result):
    """The criterion of verification/test_cases.py and of the notebook's
    last cell: the column settled and error(result) < TOL."""
    assert result.settled, f"column did not settle: {result.failure or result.energy}"
    return within("column", error(result), TOL)


def lateral_error(result):
    """Relative L2 errors of sigma_xx and sigma_zz against K0 sigma_yy_exact (confined) [-]."""
    ex = exact(result.Y, result.params)
    return {"sxx": _rel(result.vol0, result.stress[:, 0], ex["sxx"]),
            "szz": _rel(result.vol0, result.stress[:, 2], ex["szz"])}


def settlement(result):
    """Top settlement [m] (positive down), extrapolated to Y = H.

    The mean settlement of the top particle row (at Y_top = H - h/(2 ppc)) is
    scaled by the exact profile ratio u(H) / u(Y_top); returns (measured,
    exact)."""
    p = result.params
    top = result.Y > result.Y.max() - 1e-9 * p.H
    uy = result.pos[top, 1] - result.Y[top]
    yt = result.Y[top][0]
    ex = exact(np.array([yt, p.H]), p)["uy"]
    return float(-np.mean(uy) * ex[1] / ex[0]), settlement_exact(p)


def speed_ratio(result):
    """Largest particle speed seen / (2 g H / c) [-]."""
    return result.vmax / speed_bound(result.params)


def sweep(params=None, nys=NYS, interps=INTERPS):
    """sigma_yy error, K0 error, settlement error and speed ratio against h.

    Returns
    -------
    dict
        ``h`` [m]; per interpolation a dict of arrays ``err``, ``sxx``,
        ``settle`` (relative settlement error), ``speed``, ``steps``,
        ``wall`` and the fitted ``order`` of ``err``.
    """
    p0 = params or Params()
    out = {"h": np.array([p0.H / n for n in nys]), "ny": np.array(nys)}
    for name in interps:
        res = [run(replace(p0, ny=n, interp=name)) for n in nys]
        err = np.array([error(r) for r in res])
        st = [settlement(r) for r in res]
        out[name] = {"err": err,
                     "sxx": np.array([lateral_error(r)["sxx"] for r in res]),
                     "settle": np.array([m / e - 1 for m, e in st]),
                     "speed": np.array([speed_ratio(r) for r in res]),
                     "settled": np.array([r.settled for r in res]),
                     "steps": np.array([r.steps for r in res]),
                     "wall": np.array([r.wall for r in res]),
                     "order": fit_order(out["h"], err)}
    return out


def convergence(params=None, nys=NYS, interps=INTERPS):
    """Measured order of the sigma_yy error per interpolation: {name: order}."""
    s = sweep(params, nys, interps)
    return {name: s[name]["order"] for name in interps}
