"""Axial vibration of an elastic bar (REFERENCES.md section 4a).

A bar of length L, one or a few cells high, vibrates in its first mode.
Plane strain with nu = 0 and slip (roller) box sides at the top and bottom
make the motion one-dimensional; the box spans exactly the bar in x and its
x-sides are fixed (fixed-fixed) or fixed at x = 0 and free at x = L
(fixed-free).  With the initial velocity v0 sin(beta X) and zero stress,

    u(X, t) = (v0 / omega) sin(beta X) sin(omega t),
    v(X, t) = v0 sin(beta X) cos(omega t),
    sigma_xx(X, t) = E beta (v0 / omega) cos(beta X) sin(omega t),

with omega = beta c, c = sqrt(E / rho), beta = n pi / L (fixed-fixed) or
(2n - 1) pi / (2 L) (fixed-free); the total energy is rho A v0^2 L / 4
(A = bar height, per unit thickness).  Tielen et al. (2017) section 4.1:
L = 25 m, E = 100 Pa, rho = 1 kg/m^3, v0 = 0.1 m/s, fixed-fixed, first mode
(period T = 2 pi / omega = 5 s).

Measured: the particle velocity error relative to the amplitude,
e(t) = ||v_p - v(X_p, t)||_2 / ||v0 sin(beta X_p)||_2 (volume-weighted sums
over the particles, X_p = initial position), as its RMS over ``samples``
equally spaced times of each period; and the total energy drift per period.

Time step: dt = courant * (h / ppc) / c, i.e. the Courant number is taken on
the particle spacing (default 0.2, so c dt = 0.1 h at 2 particles per cell).
"""
from dataclasses import dataclass, field, replace

import numpy as np

import pympm
from pympm.grid import INTERPS
from pympm.geometry import rectangle
from verification.cases import fit_order, within



@dataclass
class Params:
    L: float = 25.0            # bar length [m]
    E: float = 100.0           # Young's modulus [Pa]
    rho: float = 1.0           # density [kg/m^3]
    v0: float = 0.1            # velocity amplitude [m/s]
    mode: int = 1              # mode number n [-]
    ends: str = "fixed-fixed"  # "fixed-fixed" or "fixed-free"
    nx: int = 64               # cells along the bar [-]
    ny: int = 1                # cells across the bar [-]
    ppc: int = 2               # particles per cell and direction [-]
    courant: float = 0.2       # c dt / (h / ppc) [-]
    periods: float = 1.0       # simulated time in periods [-]
    samples: int = 20          # error samples per period [-]
    interp: str = "ugimp"      # "mpm", "ugimp", "gauss1".."gauss4", "bspline2", "bspline3"
    scheme: str = "usf"        # "usf", "usl", "musl"
    pic: float = 0.0           # PIC fraction [-]
    threads: int = 1           # OpenMP threads (the runs are tiny) [-]


# Quick mode (notebook under PYMPM_QUICK=1): the sweep stops at 32 cells.
QUICK = {"nx": 32}
QUICK_NXS = (8, 16, 32)
NXS = (8, 16, 32, 64, 128)

# Tolerance on error(run(Params())) (ugimp, 64 cells, 2 ppc, one period).
# Measured 3.57e-3 with a fitted order of 1.5 over 8..128 cells (the error
# is concentrated in the first cell at each fixed end, where the particle
# velocity error is O(h): an O(h) layer of width h gives O(h^1.5) in L2).
# Extrapolating the 32-cell error (1.03e-2) at first order instead would
# give 5.1e-3 at 64 cells; TOL lies between, 26 % above the measured value
# (the code is deterministic, so the margin is for compiler/platform
# round-off only) and fails if the order drops to 1.
TOL = 4.5e-3
# |energy drift| per period at the default parameters: measured -7.4e-6
# (it falls as h^3.3: -7.2e-5 at 32 cells).  3e-5 fails at 32 cells and for
# any grid-crossing MPM run (+1e-2 at 128 cells with "mpm").
ENERGY_TOL = 3e-5
# USL and MUSL at the default parameters (FLIP): measured 4.34e-3 and 4.46e-3;
# they add an O(dt) splitting error to USF's 3.57e-3.  SCHEME_TOL is the
# first-order extrapolation from 32 cells quoted above.
SCHEME_TOL = 5.1e-3
# A PIC fraction dissipates: measured -2.97e-2 of the energy per period at
# pic = 0.05 and -0.44 with pure PIC, for every scheme.  The test asserts
# the loss exceeds PIC_LOSS at pic = 0.05 (FLIP loses 7e-6).
PIC_LOSS = 1e-2

# The B-splines ("bspline2", "bspline3"; defaults otherwise), tested in
# verification/test_bar.py: measured errors at 64 cells 4.12e-3 and 4.62e-3,
# at 32 cells 1.20e-2 and 1.40e-2, fitted orders 1.62 and 1.67 over 16..64
# cells.  Not the order 2 of the literature: the error sits in the first
# cell at each fixed end (O(h) particle velocities there under FLIP, as for
# uGIMP, ~h^1.5 in L2), and from 128 cells on the quadratic spline's
# grid-crossing noise (C1 splines; particles travel 0.4 h at 128 cells) adds
# a floor near 2e-3 (docs/MEASUREMENTS.md).  BSPLINE_TOL is the 64-cell
# value plus 15 % (round-off margin as TOL's); BSPLINE_ORDER fails if the
# order between 32 and 64 cells (measured 1.54, 1.60) drops to first order.
BSPLINE_TOL = {"bspline2": 4.7e-3, "bspline3": 5.3e-3}
BSPLINE_ORDER = 1.4


@dataclass
class Result:
    params: Params
    t: np.ndarray               # sample times [s]
    err: np.ndarray             # relative velocity L2 error at each t [-]
    energy: np.ndarray          # total energy (kinetic + strain) at each t [J/m]
    energy0: float              # exact total energy rho A v0^2 L / 4 [J/m]
    X: np.ndarray               # initial particle x [m]
    vel: np.ndarray             # final particle vx [m/s]
    disp: np.ndarray            # final particle x displacement [m]
    stress: np.ndarray          # final particle sigma_xx [Pa]
    steps: int = 0
    wall: float = 0.0           # wall time of the run [s]
    extra: dict = field(default_factory=dict)


def wave_speed(p):
    """Bar wave speed c = sqrt(E / rho) [m/s] (nu = 0)."""
    return np.sqrt(p.E / p.rho)


def beta(p):
    """Wave number of the mode [1/m]."""
    if p.ends == "fixed-fixed":
        return p.mode * np.pi / p.L
    if p.ends == "fixed-free":
        return (2 * p.mode - 1) * np.pi / (2 * p.L)
    raise ValueError(f"ends: expected 'fixed-fixed' or 'fixed-free', got {p.ends!r}")


def omega(p):
    """Angular frequency [rad/s]."""
    return beta(p) * wave_speed(p)


def period(p):
    return 2 * np.pi / omega(p)


def exact(X, t, p):
    """Closed form at initial position X [m] and time t [s].

    Returns
    -------
    dict
        ``u`` displacement [m], ``v`` velocity [m/s], ``sigma`` sigma_xx [Pa].
    """
    b, w = beta(p), omega(p)
    return {"u": p.v0 / w * np.sin(b * X) * np.sin(w * t),
            "v": p.v0 * np.sin(b * X) * np.cos(w * t),
            "sigma": p.E * b * p.v0 / w * np.cos(b * X) * np.sin(w * t)}


def energy_exact(p):
    """rho A v0^2 L / 4 [J/m] with A = ny h = the bar height."""
    A = p.ny * p.L / p.nx
    return p.rho * A * p.v0 ** 2 * p.L / 4


def cell_size(p):
    return p.L / p.nx


def time_step(p):
    return p.courant * cell_size(p) / p.ppc / wave_speed(p)


def setup(p):
    """The Scene of one run."""
    h = cell_size(p)
    right = "fixed" if p.ends == "fixed-fixed" else "free"
    grid = pympm.Grid(origin=(0.0, 0.0), h=h, nx=p.nx, ny=p.ny,
                      bc={"xmin": "fixed", "xmax": right, "ymin": "slip", "ymax": "slip"})
    scene = pympm.Scene(grid, interp=p.interp, scheme=p.scheme, dt=time_step(p), pic=p.pic,
                        threads=p.threads)
    parts = rectangle(0.0, 0.0, p.L, p.ny * h, h, p.ppc)
    b = beta(p)
    scene.add_particles(parts, pympm.Elastic(p.E, 0.0, p.rho),
                        velocity=lambda x: np.column_stack([p.v0 * np.sin(b * x[:, 0]),
                                                            np.zeros(len(x))]))
    return scene


def run(params=None):
    """Run ``params.periods`` periods, sampling the error ``samples`` times a period."""
    import time as _time
    p = params or Params()
    sim = setup(p).build()
    X = np.array(sim.pos[:, 0])
    V = np.array(sim.vol0)
    ref = np.sqrt(np.sum(V * exact(X, 0.0, p)["v"] ** 2))
    T = period(p)
    n_samp = max(1, int(round(p.samples * p.periods)))
    t_s = np.arange(1, n_samp + 1) * (p.periods * T / n_samp)
    ts, errs, ens = [], [], []
    wall0 = _time.perf_counter()
    for t in t_s:
        sim.run_until(t)
        v = sim.vel[:, 0]
        errs.append(np.sqrt(np.sum(V * (v - exact(X, sim.time, p)["v"]) ** 2)) / ref)
        e = sim.energy()
        ens.append(e["kinetic"] + e["strain"])
        ts.append(sim.time)
    wall = _time.perf_counter() - wall0
    return Result(p, np.array(ts), np.array(errs), np.array(ens), energy_exact(p), X,
                  np.array(sim.vel[:, 0]), np.array(sim.pos[:, 0]) - X, np.array(sim.stress[:, 0]),
                  sim.step, wall)


def error(result):
    """RMS over the samples of the relative velocity L2 error [-]."""
    return float(np.sqrt(np.mean(result.err ** 2)))


def check(result):
    """The criterion of verification/test_cases.py and of the notebook's
    last cell: error(result) < TOL and |energy drift per period| < ENERGY_TOL."""
    drift = energy_drift(result)
    assert abs(drift) < ENERGY_TOL, f"bar: energy drift per period {drift:.2e}"
    return within("bar", error(result), TOL)


def energy_drift(result):
    """Relative total-energy change per period, (E(t_end) - E0) / E0 / periods [-].

    E0 is the discrete initial energy sum m v^2 / 2 (the particles' sampling
    of rho A v0^2 L / 4)."""
    p = result.params
    X = result.X
    e0 = 0.5 * p.rho * np.sum((p.L / p.nx / p.ppc) ** 2 * exact(X, 0.0, p)["v"] ** 2)
    return float((result.energy[-1] - e0) / e0 / p.periods)


def sweep(params=None, nxs=NXS, interps=INTERPS):
    """Error and energy drift against h for each interpolation.

    Returns
    -------
    dict
        ``h`` (len(nxs),) [m]; per interpolation name a dict with ``err``,
        ``drift``, ``wall`` arrays and the fitted ``order``.
    """
    p0 = params or Params()
    out = {"h": np.array([p0.L / n for n in nxs]), "nx": np.array(nxs)}
    for name in interps:
        res = [run(replace(p0, nx=n, interp=name)) for n in nxs]
        err = np.array([error(r) for r in res])
        out[name] = {"err": err, "drift": np.array([energy_drift(r) for r in res]),
                     "wall": np.array([r.wall for r in res]),
                     "order": fit_order(out["h"], err)}
    return out


def convergence(params=None, nxs=NXS, interps=INTERPS):
    """Measured order per interpolation: {name: order}."""
    s = sweep(params, nxs, interps)
    return {name: s[name]["order"] for name in interps}
