"""Rigid spin: objectivity of the stress update (seed Eq. 27 with the transpose).

(a) Material-point driver (the test).  Particles carrying an initial stress
sigma0 = (sigma_xx, sigma_yy, sigma_zz, sigma_xy) = (1, -1/2, 1/5, 1/3) x
100 kPa (and -sigma0, a rotated copy and a pure shear) are driven by
``Simulation.drive`` (the constitutive update of a time step, seed
Eqs. 20-27, without the grid) with the rigid-spin velocity gradient
L = [[0, -w], [w, 0]], w = 2 pi rad/s, for N = 3000 steps of dt = 1 ms.  The update is the one of
a time step (transfer.h ``mpm_constitutive``): the strain increment
sym(dt L) is zero, so the elastic trial stress is sigma^k, and the
push-forward sigma = dF S dF^T / dJ with the forward-Euler increment

    dF = I + dt L = sqrt(1 + a^2) R(theta1),  a = w dt,  theta1 = atan(a),

and dJ = 1 + a^2 is exactly R(theta1) S R(theta1)^T.  After N steps

    sigma_inplane = R(N theta1) sigma0 R(N theta1)^T,   sigma_zz = sigma0_zz

to round-off (REFERENCES.md Section 0: sigma_zz is not pushed forward, dF
has no out-of-plane part).  The invariants (trace, Frobenius norm, von Mises,
sigma_zz) are preserved to round-off.

Properties of the paper's explicit updates that are measured and reported
(not errors of the implementation):

* phase lag against the exact angle w t: N (a - atan a) ~ N a^3 / 3;
* F = dF^N = (1 + a^2)^(N/2) R(N theta1): the stretch of F grows by
  (1 + a^2)^(N/2) and det F by (1 + a^2)^N (the product of dJ).

error(result) = max over particles of
|sigma_inplane - R sigma0 R^T|_F / |sigma0|_F and |sigma_zz - sigma0_zz| / |sigma0|_F.
Round-off: one step does ~6 rounded operations per component on values of
size |sigma0|, so each step adds at most ~ 8 eps relative error and N steps
at most 8 N eps (linear worst case; a random walk gives ~ sqrt(N) eps).
TOL = 8 N eps at the default N = 3000 steps (3 revolutions), 5.3e-12.  The
misprinted Eq. 27 without the transpose gives errors of order 1 within a
fraction of a revolution.

(b) Spinning disk (qualitative, notebook only): an elastic disk of radius
R = 0.5 m (h = 0.05 m, 2 x 2 particles per cell, uGIMP, USF; E = 1 MPa,
nu = 0.3, rho = 1000 kg/m^3) with the rigid-rotation velocity
v = w e_z x (x - c), w = 2 rad/s, and zero initial stress is run with full
MPM for a quarter revolution.  Without an initial
centripetal stress the particles start on tangents; the disk stretches and a
tensile (centrifugal) stress of order rho w^2 R^2 develops, oscillating about
the static plane-strain rotating-disk solution
sigma_r(0) = sigma_theta(0) = (3 - 2 nu) / (8 (1 - nu)) rho w^2 R^2.
It must stay bounded (at most about twice the static value for this
suddenly-applied load).
"""
from dataclasses import dataclass, field
import math
import time

import numpy as np

import pympm
from verification.cases import within

EPS = np.finfo(float).eps


@dataclass
class Params:
    omega: float = 2 * math.pi      # spin rate [rad/s] (one revolution per second)
    dt: float = 1e-3                # time step [s]; a = omega dt = 6.3e-3
    steps: int = 3000               # driver steps [-] (about 3 revolutions)
    sigma0: tuple = (1.0e5, -0.5e5, 0.2e5, 1.0e5 / 3)  # initial stress xx, yy, zz, xy [Pa]
    E: float = 1e7                  # Young's modulus [Pa] (does not enter: zero strain rate)
    nu: float = 0.3                 # Poisson's ratio [-]
    rho: float = 1000.0             # density [kg/m^3]
    record_every: int = 10          # history sampling [steps]


QUICK = {"steps": 1000}


@dataclass
class Result:
    params: Params
    angle: np.ndarray               # N atan(w dt) at the samples [rad]
    steps: np.ndarray               # step numbers of the samples [-]
    stress: np.ndarray              # (n_samples, 4, n) particle stress [Pa]
    F: np.ndarray                   # (n_samples, 4, n) deformation gradients [-]
    sigma0: np.ndarray              # (4, n) initial stresses [Pa]
    seconds: float = 0.0            # wall time [s]


def initial_stresses(params):
    """(4, n) initial stresses: sigma0, -sigma0, a rotated copy and a pure shear [Pa]."""
    s = np.array(params.sigma0, dtype=float)
    rot = rotate(s[:, None], np.array([0.7]))[:, 0]
    shear = np.array([0.0, 0.0, 0.0, s[0]])
    return np.stack([s, -s, rot, shear], axis=1)


def rotate(sig, theta):
    """R(theta) sigma R(theta)^T for stresses (4, n) and angles (n,) or scalar [rad]."""
    c, s = np.cos(theta), np.sin(theta)
    xx, yy, zz, xy = sig
    rxx = c * c * xx - 2 * c * s * xy + s * s * yy
    ryy = s * s * xx + 2 * c * s * xy + c * c * yy
    rxy = c * s * (xx - yy) + (c * c - s * s) * xy
    return np.array([rxx, ryy, zz, rxy])


def exact(steps, params, sigma0):
    """Exact stress (4, n) of the driven update after ``steps`` steps [Pa]."""
    theta = steps * math.atan(params.omega * params.dt)
    return rotate(sigma0, theta)


def build_driver(params, sigma0):
    """A Simulation with one particle per initial stress (positions irrelevant)."""
    n = sigma0.shape[1]
    grid = pympm.Grid(h=1.0, nx=n, ny=1)
    scene = pympm.Scene(grid, dt=params.dt, threads=1)
    ps = pympm.ParticleSet(np.column_stack([np.arange(n) + 0.5, np.full(n, 0.5)]),
                           np.ones(n), np.full((n, 2), 0.25))
    scene.add_particles(ps, pympm.Elastic(params.E, params.nu, params.rho),
                        stress=sigma0.T.copy())
    return scene.build()


def run(params=None):
    p = params or Params()
    t0 = time.perf_counter()
    sig0 = initial_stresses(p)
    sim = build_driver(p, sig0)
    L = np.array([[0.0, -p.omega], [p.omega, 0.0]])
    # component rows (4, n), the layout of the closed forms below
    done, steps, S, Fs = 0, [0], [sim.stress.T.copy()], [sim.F.T.copy()]
    while done < p.steps:
        k = min(p.record_every, p.steps - done)
        sim.drive(L, k)
        done += k
        steps.append(done)
        S.append(sim.stress.T.copy())
        Fs.append(sim.F.T.copy())
    steps = np.array(steps)
    return Result(p, steps * math.atan(p.omega * p.dt), steps, np.array(S), np.array(Fs),
                  sig0, time.perf_counter() - t0)


def frob(sig):
    """Frobenius norm of the 3x3 plane-strain stress, per particle [Pa]."""
    xx, yy, zz, xy = sig
    return np.sqrt(xx ** 2 + yy ** 2 + zz ** 2 + 2 * xy ** 2)


def von_mises(sig):
    xx, yy, zz, xy = sig
    return np.sqrt(0.5 * ((xx - yy) ** 2 + (yy - zz) ** 2 + (zz - xx) ** 2) + 3 * xy ** 2)


def errors_history(result):
    """Per sample: max relative stress error and invariant drifts [-]."""
    p, s0 = result.params, result.sigma0
    scale = frob(s0)
    out = {"stress": [], "trace": [], "frob": [], "mises": [], "zz": []}
    for k, sig in zip(result.steps, result.stress):
        d = sig - exact(k, p, s0)
        out["stress"].append(np.max(frob(np.array([d[0], d[1], 0 * d[2], d[3]])) / scale))
        out["zz"].append(np.max(np.abs(d[2]) / scale))
        out["trace"].append(np.max(np.abs(sig[:3].sum(0) - s0[:3].sum(0)) / scale))
        out["frob"].append(np.max(np.abs(frob(sig) - scale) / scale))
        out["mises"].append(np.max(np.abs(von_mises(sig) - von_mises(s0)) / scale))
    return {k: np.array(v) for k, v in out.items()}


def error(result):
    h = errors_history(result)
    return float(max(h["stress"].max(), h["zz"].max()))


TOL = 8 * Params().steps * EPS


def check(result):
    """The criterion of verification/test_cases.py and of the notebook's
    last cell: error(result) < TOL."""
    return within("rotation", error(result), TOL)


def steps_per_revolution(params):
    """Driver steps for one revolution of the discrete update, 2 pi / atan(w dt)."""
    return 2 * math.pi / math.atan(params.omega * params.dt)


def phase_lag(params, steps):
    """Exact angle minus the discrete angle, N (a - atan a) [rad], and N a^3 / 3."""
    a = params.omega * params.dt
    return steps * (a - math.atan(a)), steps * a ** 3 / 3


def detF_growth(params, steps):
    """det F of the explicit update after ``steps`` steps, (1 + a^2)^N [-]."""
    a = params.omega * params.dt
    return (1 + a * a) ** steps


def drift_per_revolution(result):
    """Fitted drift of the Frobenius norm per revolution (relative) [-]."""
    p = result.params
    h = errors_history(result)
    rev = result.steps / steps_per_revolution(p)
    sig = result.stress
    fro = np.array([np.max(frob(s) / frob(result.sigma0) - 1) for s in sig])
    slope = np.polyfit(rev, fro, 1)[0] if len(rev) > 1 else 0.0
    return float(slope), float(h["frob"].max())


def no_transpose(params, sigma0, steps, zz_pushed=False):
    """The misprinted Eq. 27, sigma = dF S dF / dJ, in numpy (comparison only).

    Returns the (steps + 1, 3, 3) history of the first particle's stress.
    With ``zz_pushed`` the transpose is kept but sigma_zz is divided by dJ
    as a 3x3 push-forward with dF_zz = 1 would do.
    """
    a = params.omega * params.dt
    dF = np.array([[1.0, -a, 0.0], [a, 1.0, 0.0], [0.0, 0.0, 1.0]])
    dJ = 1 + a * a
    xx, yy, zz, xy = sigma0[:, 0]
    S = np.array([[xx, xy, 0.0], [xy, yy, 0.0], [0.0, 0.0, zz]])
    out = [S.copy()]
    for _ in range(steps):
        if zz_pushed:
            S = dF @ S @ dF.T / dJ
        else:
            S = dF @ S @ dF / dJ
            S[2, 2] = out[-1][2, 2]
        out.append(S.copy())
    return np.array(out)


# ------------------------------------------------------------------ (b) spinning disk
@dataclass
class DiskParams:
    radius: float = 0.5             # disk radius [m]
    h: float = 0.05                 # cell size [m]
    ppc: int = 2                    # particles per cell direction [-]
    omega: float = 2.0              # spin [rad/s]
    E: float = 1e6                  # Young's modulus [Pa]
    nu: float = 0.3                 # Poisson's ratio [-]
    rho: float = 1000.0             # density [kg/m^3]
    cfl: float = 0.3                # dt = cfl h / c_p [-]
    revolutions: float = 0.25       # simulated time in revolutions [-]
    interp: str = "ugimp"           # interpolation
    scheme: str = "usf"             # scheme
    every: int = 5                  # history sampling [steps]


DISK_QUICK = {"h": 0.1, "revolutions": 0.1}


def static_centre_stress(dp):
    """Static plane-strain rotating disk: sigma_r = sigma_theta at r = 0 [Pa]."""
    return (3 - 2 * dp.nu) / (8 * (1 - dp.nu)) * dp.rho * dp.omega ** 2 * dp.radius ** 2


def run_disk(dp=None):
    """Spinning disk: history of time, mean in-plane stress of the central
    particles, max |sigma|, kinetic energy and radius."""
    dp = dp or DiskParams()
    mat = pympm.Elastic(dp.E, dp.nu, dp.rho)
    dt = dp.cfl * dp.h / mat.wave_speed()
    L = 2 * dp.radius + 8 * dp.h
    nx = int(math.ceil(L / dp.h))
    c = 0.5 * nx * dp.h
    grid = pympm.Grid(h=dp.h, nx=nx, ny=nx)
    scene = pympm.Scene(grid, interp=dp.interp, scheme=dp.scheme, dt=dt, threads=1)
    ps = pympm.geometry.disk(c, c, dp.radius, h=dp.h, ppc=dp.ppc)
    w = dp.omega
    scene.add_particles(ps, mat, velocity=lambda x: np.column_stack([-w * (x[:, 1] - c),
                                                                     w * (x[:, 0] - c)]))
    sim = scene.build()
    r0 = np.hypot(sim.pos[:, 0] - c, sim.pos[:, 1] - c)
    centre = r0 < 0.3 * dp.radius
    steps = int(round(dp.revolutions * 2 * math.pi / w / dt))
    hist = {"t": [], "p_centre": [], "smax": [], "kinetic": [], "r_outer": [], "detF": []}

    def record(s, *_):
        sig = s.stress.T  # component rows
        hist["t"].append(s.time)
        hist["p_centre"].append(float(np.mean(0.5 * (sig[0] + sig[1])[centre])))
        hist["smax"].append(float(np.max(np.abs(sig[[0, 1, 3]]))))
        hist["kinetic"].append(s.energy()["kinetic"])
        r = np.hypot(s.pos[:, 0] - c, s.pos[:, 1] - c)
        hist["r_outer"].append(float(np.mean(r[r0 > dp.radius - dp.h])))
        F = s.F.T
        hist["detF"].append(float(np.mean(F[0] * F[3] - F[1] * F[2])))
        return False

    record(sim)
    sim.run(steps, every=dp.every, callback=record)
    out = {k: np.array(v) for k, v in hist.items()}
    out.update(dt=dt, steps=steps, static=static_centre_stress(dp), n=sim.n,
               r0=r0, final_stress=np.array(sim.stress), final_pos=np.array(sim.pos),
               centre_xy=(c, c))
    return out
