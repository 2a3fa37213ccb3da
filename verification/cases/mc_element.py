"""Mohr-Coulomb element tests in plane strain: biaxial compression at
constant confinement and simple shear, driven by ``Simulation.drive``.

Conventions (seed Eqs. 32-34, REFERENCES.md Section 5): tension positive,
principal stresses ascending s1 <= s2 <= s3, k = (1 + sin phi)/(1 - sin phi),
sigma_c = 2 c cos phi / (1 - sin phi), m = (1 + sin psi)/(1 - sin psi); the
yield condition is k s3 - s1 - sigma_c = 0.

The driver runs the C update of a time step on one particle: dF = I + dt L,
elastic trial S^B = sigma^k + C : sym(dt L) with de_zz = 0, the closed-form
return S = R(S^B), push-forward sigma^{k+1} = dF S dF^T / dJ in the plane
(sigma_zz is not pushed forward).  Positions do not move.

Materials (``MATERIALS``; E = 20 MPa, nu = 0.40, seed Section 3.2): the
seed's sand (c = 0, phi = 35 deg, psi = 5 deg) and clay (c = 100 kPa,
phi = 1 deg, psi = 0), an associated set (c = 20 kPa, phi = psi = 30 deg)
and Tresca (c = 100 kPa, phi = psi = 0).  Start sigma = -p0 I, p0 =
100 kPa; strain increment |dt L| = de = 1e-5 per step.

(1) Biaxial compression, constant confinement.  From sigma = -p0 I the axial
rate L22 = -de/dt < 0 is prescribed and L11 is found every step (secant on
L11, the particle's F, stress and state restored between trials) such that
sigma_xx = -p0 after the step.  Elastic path: d sigma_xx = 0 and
d sigma_zz = nu d sigma_yy, so sigma_yy <= sigma_zz <= sigma_xx: sigma_zz is
the intermediate principal stress, s1 = sigma_yy, s3 = sigma_xx = -p0, and
the return lands on the yield plane (region I; checked at every step with
``pympm.mohr_coulomb_return`` on the reconstructed trial).  With
b = dg~/ds = (-1, 0, m) the plastic strain has no zz part, so sigma_zz keeps
changing only elastically; it stays intermediate.  (sigma_zz is not pushed
forward while the in-plane components are, so it departs from the small-
strain value -p0 + nu (s1 + p0) by O(eps |sigma|): reported, not checked.)
Closed-form limit:

    s1 = sigma_yy = -(k p0 + sigma_c).

Plastic strain increment on the plane, from g = (s3 - s1)/2 + (s3 + s1) sin psi / 2:
de1^p = -dl (1 - sin psi)/2, de2^p = 0, de3^p = dl (1 + sin psi)/2, so with
gamma^p = e3^p - e1^p (most tensile minus most compressive principal plastic
strain, >= 0) and e_v^p = e1^p + e2^p + e3^p (dilation positive):

    d e_v^p / d gamma^p = sin psi      (exact per increment, any dl).

Measured: per step the returned (pre-push-forward) stress is recovered
exactly, S = dF^-1 sigma^{k+1} dF^-T dJ, and de^p = sym(dt L) -
C^-1 (S - sigma^k) (total minus elastic strain, 3D compliance, zz
included); its principal values give d gamma^p and d e_v^p.

On the plateau the stress is stationary, so the strain rate is plastic and
L11 / L22 -> -m (to O(|sigma| / E): the convective terms need a small
elastic rate); reported.

Discrete plateau: with sigma_xx = -p0 held after the push-forward and
r = d22 / d11 the returned S has S_xx = -p0 r, S_yy = k S_xx - sigma_c, and
sigma_yy = (-k p0 r - sigma_c) r: it differs from the closed form by
(1 - r)(2 k p0 + sigma_c)/(k p0 + sigma_c) <= 2 dt |L22 - L11|, the push-
forward of the last increment (the return itself is exact).

(2) Simple shear, L = [[0, g], [0, 0]], g dt = de, from -p0 I.  tr L = 0 and
(psi = 0) the plastic flow is isochoric and in-plane, so sigma_zz = -p0 is
the intermediate principal stress and the in-plane mean s_m = (s1 + s3)/2
changes only by the convective terms of the push-forward.  Limit of the
maximum shear stress tau = (s3 - s1)/2 = sqrt(((sxx - syy)/2)^2 + sxy^2):

    tau = c cos phi - s_m sin phi    (Tresca, phi = 0: tau = c exactly),

evaluated with the measured s_m.  Push-forward residual for dF = [[1, a],
[0, 1]]: |d tau| <= a (tau + |S_yy|).  For a frictional dilatant material
(sand, psi > 0) under constant volume there is no plateau: plastic dilation
is compensated by elastic compression and the mean pressure grows; the
check is f = 0 on the returned stress S (round-off) and coaxiality of de^p
with S; the axis of s3 starts at 45 deg (isotropic start, pure shear
increment) and turns towards x by O(gamma) through the convective terms.

error(result) = the largest relative error of the limit stresses (biaxial
plateaus of sand, clay and an associated set; Tresca and phi = 1 deg shear
plateaus) against the closed forms, of the dilatancy ratios against
sin psi (absolute for psi = 0), and of f(S) on all plastic steps.
TOL = 8 de (= 8e-5), the push-forward bound: for the biaxial plateaus
(1 - r)(2 k p0 + sigma_c)/(k p0 + sigma_c) < 2 (1 - r) ~ 2 de (1 + |L11/L22|),
and on the plateau the stress is stationary, so the total strain rate is
the plastic one, L11 / L22 -> -m (1 + O(|sigma| / E)) (measured <= m), which
is largest for the associated set (psi = 30 deg, m = 3): 2 de (1 + 3).  The
shear plateaus have a (1 + |S_yy| / tau) ~ 2 de.  Each check is also held
to its own bound (``bounds``; the notebook asserts them): the plateaus sit
at 60-100 % of their bounds, the dilatancy ratios and f(S) at round-off.
A wrong k, sigma_c, flow direction or region would miss by far more.
"""
from dataclasses import dataclass, field
import math
import time

import numpy as np

import pympm
from verification.cases import within, yield_f

#: name -> (c [Pa], phi [deg], psi [deg]); sand and clay from the seed (Section 3.2).
MATERIALS = {
    "sand": (0.0, 35.0, 5.0),
    "clay": (100e3, 1.0, 0.0),
    "associated": (20e3, 30.0, 30.0),
    "tresca": (100e3, 0.0, 0.0),
}


@dataclass
class Params:
    E: float = 20e6                 # Young's modulus [Pa] (seed)
    nu: float = 0.40                # Poisson's ratio [-] (seed)
    rho: float = 1900.0             # density [kg/m^3] (does not enter)
    p0: float = 100e3               # initial isotropic pressure / confinement [Pa]
    dt: float = 1e-3                # time step [s]
    de: float = 1e-5                # strain increment per step |dt L| [-]
    biaxial_strain: float = 0.03    # final axial compressive strain [-]
    shear_strain: float = 0.08      # final engineering shear strain gamma [-]
    biaxial: tuple = ("sand", "clay", "associated")
    shear: tuple = ("tresca", "clay", "sand")
    sxx_tol: float = 1e-11          # mixed control: |sigma_xx + p0| / p0 [-]
    max_trials: int = 12            # mixed control: evaluations per step [-]
    plateau: float = 0.25           # last fraction of the steps taken as plateau [-]


QUICK = {"biaxial_strain": 0.02, "shear_strain": 0.05}   # same de, so the same TOL


@dataclass
class Result:
    params: Params
    biaxial: dict = field(default_factory=dict)   # name -> history dict
    shear: dict = field(default_factory=dict)     # name -> history dict
    seconds: float = 0.0


# ------------------------------------------------------------------ closed forms
def mc_constants(c, phi, psi):
    """k, sigma_c [Pa], m, sin psi of REFERENCES.md Section 5."""
    sp, ss = math.sin(math.radians(phi)), math.sin(math.radians(psi))
    k = (1 + sp) / (1 - sp)
    return k, 2 * c * math.cos(math.radians(phi)) / (1 - sp), (1 + ss) / (1 - ss), ss


def exact(params, name, test="biaxial", s_mean=None):
    """Closed-form limits.

    biaxial: dict with s1 = -(k p0 + sigma_c) [Pa] (the plateau of sigma_yy),
    s3 = -p0, sigma_zz at first yield -p0 + nu (s1 + p0) [Pa] and the
    dilatancy ratio d e_v^p / d gamma^p = sin psi.
    shear: dict with tau = c cos phi - s_m sin phi [Pa] (s_m the in-plane
    mean stress, default -p0) and the ratio sin psi.
    """
    c, phi, psi = MATERIALS[name]
    k, sc, m, spsi = mc_constants(c, phi, psi)
    p0 = params.p0
    if test == "biaxial":
        s1 = -(k * p0 + sc)
        return {"s1": s1, "s3": -p0, "szz_yield": -p0 + params.nu * (s1 + p0), "ratio": spsi}
    sm = -p0 if s_mean is None else s_mean
    ph = math.radians(phi)
    return {"tau": c * math.cos(ph) - sm * math.sin(ph), "ratio": spsi}


def principal(sig):
    """Ascending principal stresses (..., 3) of plane-strain stresses (..., 4)."""
    sig = np.asarray(sig)
    xx, yy, zz, xy = sig[..., 0], sig[..., 1], sig[..., 2], sig[..., 3]
    m, r = 0.5 * (xx + yy), np.hypot(0.5 * (xx - yy), xy)
    return np.sort(np.stack([m - r, m + r, zz], axis=-1), axis=-1)


def meridian(sig):
    """p = -tr(sigma)/3 [Pa] and q = sqrt(3 J2) [Pa] of stresses (..., 4)."""
    sig = np.asarray(sig)
    xx, yy, zz, xy = sig[..., 0], sig[..., 1], sig[..., 2], sig[..., 3]
    p = -(xx + yy + zz) / 3
    q = np.sqrt(0.5 * ((xx - yy) ** 2 + (yy - zz) ** 2 + (zz - xx) ** 2) + 3 * xy ** 2)
    return p, q


# ------------------------------------------------------------------ driver
def build(params, name):
    """One particle of material ``name`` at sigma = -p0 I."""
    c, phi, psi = MATERIALS[name]
    grid = pympm.Grid(h=1.0, nx=1, ny=1)
    scene = pympm.Scene(grid, dt=params.dt, threads=1)
    ps = pympm.ParticleSet(np.array([[0.5, 0.5]]), np.ones(1), np.full((1, 2), 0.25))
    p0 = params.p0
    scene.add_particles(ps, pympm.MohrCoulomb(params.E, params.nu, params.rho, c, phi, psi),
                        stress=np.array([[-p0, -p0, -p0, 0.0]]))
    return scene.build()


def _new_history(sim):
    return {"stress": [np.array(sim.stress[0])], "F": [np.array(sim.F[0])],
            "state": [np.array(sim.state[0])], "L": [], "trials": []}


def _record(h, sim, L, trials=1):
    h["stress"].append(np.array(sim.stress[0]))
    h["F"].append(np.array(sim.F[0]))
    h["state"].append(np.array(sim.state[0]))
    h["L"].append(np.array(L, dtype=float).reshape(4))
    h["trials"].append(trials)


def mixed_step(sim, L22, L11, target, tol, max_trials, slope=None):
    """One step with L22 prescribed and L11 such that sigma_xx = target.

    Secant on L11; the particle's F, stress and state are restored from a
    saved copy before every trial.  ``slope`` is d sigma_xx / d L11 from the
    previous step (default: the elastic (lambda + 2 G) dt is not known here,
    so a first secant point 1 % of |L22| away is used).  Returns
    (L11, trials, slope).
    """
    F, S, Q = sim.F, sim.stress, sim.state
    F0, S0, Q0 = np.array(F), np.array(S), np.array(Q)

    def g(x):
        F[...] = F0
        S[...] = S0
        Q[...] = Q0
        sim.drive(np.array([[x, 0.0], [0.0, L22]]), 1)
        return float(S[0, 0]) - target

    x0, g0, n = L11, g(L11), 1
    if abs(g0) <= tol:
        return x0, n, slope
    x1 = x0 - g0 / slope if slope else x0 + 0.01 * abs(L22)
    while True:
        g1 = g(x1)
        n += 1
        if abs(g1) <= tol:
            s = (g1 - g0) / (x1 - x0) if x1 != x0 else slope
            return x1, n, s
        if n >= max_trials or g1 == g0:
            raise RuntimeError(f"mixed control: sigma_xx residual {g1:.3e} Pa after {n} trials")
        x0, g0, x1 = x1, g1, x1 - g1 * (x1 - x0) / (g1 - g0)


def run_biaxial(params, name):
    p = params
    sim = build(p, name)
    h = _new_history(sim)
    L22 = -p.de / p.dt
    L11 = p.nu / (1 - p.nu) * abs(L22)       # elastic guess: d sigma_xx = 0
    slope = None
    nsteps = int(round(p.biaxial_strain / p.de))
    tol = p.sxx_tol * p.p0
    for _ in range(nsteps):
        L11, n, slope = mixed_step(sim, L22, L11, -p.p0, tol, p.max_trials, slope)
        _record(h, sim, [[L11, 0.0], [0.0, L22]], n)
    return _finish(h, p, name)


def run_shear(params, name):
    p = params
    sim = build(p, name)
    h = _new_history(sim)
    L = np.array([[0.0, p.de / p.dt], [0.0, 0.0]])
    for _ in range(int(round(p.shear_strain / p.de))):
        sim.drive(L, 1)
        _record(h, sim, L)
    return _finish(h, p, name)


def _finish(h, params, name):
    """Arrays, the recovered returned stress S, plastic strain increments and regions."""
    out = {k: np.array(v) for k, v in h.items()}
    out.update(analyse(out, params, name))
    out["name"] = name
    return out


def analyse(h, params, name):
    """Per step: returned stress S (pre push-forward), trial S^B, region of the
    stand-alone return of S^B, plastic strain increment de^p (4), its principal
    values, d gamma^p, d e_v^p, f(S), and the difference between the time-step
    material and ``pympm.mohr_coulomb_return`` on the same trial."""
    c, phi, psi = MATERIALS[name]
    E, nu, dt = params.E, params.nu, params.dt
    lam, G = E * nu / ((1 + nu) * (1 - 2 * nu)), E / (2 * (1 + nu))
    L = h["L"]
    sk, sn = h["stress"][:-1], h["stress"][1:]
    d11, d12, d21, d22 = 1 + dt * L[:, 0], dt * L[:, 1], dt * L[:, 2], 1 + dt * L[:, 3]
    dJ = d11 * d22 - d12 * d21
    # S = dF^-1 sigma dF^-T dJ in the plane; sigma_zz is not pushed forward.
    i11, i12, i21, i22 = d22 / dJ, -d12 / dJ, -d21 / dJ, d11 / dJ
    xx, yy, xy = sn[:, 0], sn[:, 1], sn[:, 3]
    a11, a12 = i11 * xx + i12 * xy, i11 * xy + i12 * yy
    a21, a22 = i21 * xx + i22 * xy, i21 * xy + i22 * yy
    S = np.stack([(a11 * i11 + a12 * i12) * dJ, (a21 * i21 + a22 * i22) * dJ, sn[:, 2],
                  (a11 * i21 + a12 * i22) * dJ], axis=1)
    de = np.stack([dt * L[:, 0], dt * L[:, 3], np.zeros(len(L)), 0.5 * dt * (L[:, 1] + L[:, 2])],
                  axis=1)
    tr = de[:, 0] + de[:, 1]
    trial = sk + np.stack([lam * tr + 2 * G * de[:, 0], lam * tr + 2 * G * de[:, 1],
                           lam * tr, 2 * G * de[:, 3]], axis=1)
    ds = S - sk
    dtr = ds[:, 0] + ds[:, 1] + ds[:, 2]
    ee = np.stack([((1 + nu) * ds[:, k] - nu * dtr) / E for k in range(3)]
                  + [(1 + nu) * ds[:, 3] / E], axis=1)
    dep = de - ee                                   # total minus elastic strain
    # principal plastic strains, in-plane eigenvalues and zz
    m, r = 0.5 * (dep[:, 0] + dep[:, 1]), np.hypot(0.5 * (dep[:, 0] - dep[:, 1]), dep[:, 3])
    ep = np.sort(np.stack([m - r, m + r, dep[:, 2]], axis=1), axis=1)
    # stand-alone return on the same trial (3x3)
    T = np.zeros((len(L), 3, 3))
    T[:, 0, 0], T[:, 1, 1], T[:, 2, 2] = trial[:, 0], trial[:, 1], trial[:, 2]
    T[:, 0, 1] = T[:, 1, 0] = trial[:, 3]
    R, region = pympm.mohr_coulomb_return(T, E, nu, c, phi, psi)
    R4 = np.stack([R[:, 0, 0], R[:, 1, 1], R[:, 2, 2], R[:, 0, 1]], axis=1)
    scale = np.abs(sk).max(axis=1)
    # angles of the s3 axis (most tensile in-plane) of sigma, S and de^p [deg]
    ang = lambda a: 0.5 * np.degrees(np.arctan2(2 * a[:, 3], a[:, 0] - a[:, 1]))
    return {"S": S, "trial": trial, "region": region, "dep": dep, "ep": ep,
            "dgamma": ep[:, 2] - ep[:, 0], "dev": ep.sum(axis=1),
            "f_S": yield_f(principal(S), c, phi), "f_sigma": yield_f(principal(sn), c, phi),
            "return_diff": np.abs(R4 - S).max(axis=1) / scale,
            "angle_sigma": ang(h["stress"]), "angle_S": ang(S), "angle_dep": ang(dep)}


def run(params=None):
    p = params or Params()
    t0 = time.perf_counter()
    res = Result(p)
    for name in p.biaxial:
        res.biaxial[name] = run_biaxial(p, name)
    for name in p.shear:
        res.shear[name] = run_shear(p, name)
    res.seconds = time.perf_counter() - t0
    return res


# ------------------------------------------------------------------ measurements
def axial_strain(h):
    """Compressive axial log strain -ln F22 and lateral ln F11 per sample [-]."""
    return -np.log(h["F"][:, 3]), np.log(h["F"][:, 0])


def shear_strain(h):
    """Engineering shear strain gamma = F12 per sample [-]."""
    return h["F"][:, 1]


def plastic_steps(h):
    return h["region"] != 0


def dilatancy(h):
    """Sum d e_v^p / sum d gamma^p over the plastic steps (recovered strains),
    the same with the core's state variable 1, and the core's state 0 per
    d gamma^p (the von Mises equivalent sqrt(2/3 |dev e^p|^2), which for
    plane flow is sqrt(1/3 + sin^2 psi / 9) per unit gamma^p)."""
    pl = plastic_steps(h)
    g = h["dgamma"][pl].sum()
    return {"gamma_p": g, "ratio": h["dev"][pl].sum() / g,
            "ratio_state": h["state"][-1, 1] / g, "state0_per_gamma": h["state"][-1, 0] / g}


def biaxial_summary(h, params):
    ex = exact(params, h["name"], "biaxial")
    n = len(h["L"])
    tail = slice(n - max(1, int(params.plateau * n)), n)
    syy = h["stress"][1:, 1][tail]
    c, phi, psi = MATERIALS[h["name"]]
    k, sc, m, spsi = mc_constants(c, phi, psi)
    dt = params.dt
    rr = (1 + dt * h["L"][:, 3]) / (1 + dt * h["L"][:, 0])
    discrete = (-k * params.p0 * rr - sc) * rr
    ps = principal(h["stress"][1:])
    zz_mid = bool(np.all((ps[tail, 1] == h["stress"][1:, 2][tail])))
    d = dilatancy(h)
    return {
        "s1_exact": ex["s1"], "s1_measured": float(syy[-1]),
        "s1_relerr": float(np.max(np.abs(syy / ex["s1"] - 1))),
        "discrete_relerr": float(np.max(np.abs(h["stress"][1:, 1] / discrete - 1)[tail])),
        "pushforward_bound": float(np.max(2 * dt * np.abs(h["L"][:, 3] - h["L"][:, 0]))),
        "sxx_resid": float(np.max(np.abs(h["stress"][1:, 0] / -params.p0 - 1))),
        "regions": sorted(set(h["region"][tail].tolist())),
        "all_plastic_on_plateau": bool(np.all(h["region"][tail] == 1)),
        "zz_intermediate": zz_mid,
        "szz_yield_exact": ex["szz_yield"],
        "szz_first_yield": float(h["stress"][1:, 2][np.argmax(h["region"] != 0)]),
        "szz_end": float(h["stress"][-1, 2]),
        "sin_psi": spsi, **d,
        "ratio_err": abs(d["ratio"] - spsi) / (spsi if spsi > 0 else 1.0),
        "f_S_rel": float(np.max(np.abs(h["f_S"][h["region"] != 0]))) / abs(ex["s1"]),
        "return_diff": float(h["return_diff"].max()),
        "ep2_rel": float(np.max(np.abs(h["ep"][:, 1][h["region"] != 0]))
                         / max(h["dgamma"].max(), 1e-300)),
        "rate_ratio": float(-h["L"][-1, 0] / h["L"][-1, 3]), "m": m,
        "trials_mean": float(np.mean(h["trials"])), "trials_max": int(np.max(h["trials"])),
    }


def shear_summary(h, params):
    c, phi, psi = MATERIALS[h["name"]]
    n = len(h["L"])
    tail = slice(n - max(1, int(params.plateau * n)), n)
    sig = h["stress"][1:]
    ps = principal(sig)
    tau = 0.5 * (ps[:, 2] - ps[:, 0])
    sm = 0.5 * (ps[:, 2] + ps[:, 0])
    pred = np.array([exact(params, h["name"], "shear", s)["tau"] for s in sm[tail]])
    pl = h["region"] != 0
    d = dilatancy(h) if pl.any() else {"ratio": float("nan")}
    spsi = mc_constants(c, phi, psi)[3]
    a = params.de
    return {
        "tau_exact_p0": exact(params, h["name"], "shear")["tau"],
        "tau_measured": float(tau[-1]), "tau_pred_end": float(pred[-1]),
        "tau_relerr": float(np.max(np.abs(tau[tail] / pred - 1))),
        "pushforward_bound": float(np.max(a * (1 + np.abs(h["S"][tail, 1]) / tau[tail]))),
        "s_mean_end": float(sm[-1]), "szz_end": float(sig[-1, 2]),
        "all_plastic_on_plateau": bool(np.all(h["region"][tail] != 0)),
        "regions": sorted(set(h["region"][tail].tolist())),
        "f_S_rel": float(np.max(np.abs(h["f_S"][pl]) / tau[pl])) if pl.any() else 0.0,
        "f_sigma_rel": float(np.max(np.abs(h["f_sigma"][tail]) / tau[tail])),
        "return_diff": float(h["return_diff"].max()),
        "coaxial_deg": float(np.max(np.abs(h["angle_S"][pl] - h["angle_dep"][pl]))) if pl.any()
        else 0.0,
        "angle_first": float(h["angle_sigma"][1]), "angle_end": float(h["angle_sigma"][-1]),
        "angle_dep_end": float(h["angle_dep"][-1]),
        "sin_psi": spsi, **d,
        "ratio_err": abs(d["ratio"] - spsi) / (spsi if spsi > 0 else 1.0),
        "tau_growth": float(tau[-1] / tau[tail][0] - 1),
    }


def errors(result):
    """Named relative errors entering error(result)."""
    p = result.params
    out = {}
    for name, h in result.biaxial.items():
        s = biaxial_summary(h, p)
        out[f"biaxial {name}: s1 plateau"] = s["s1_relerr"]
        out[f"biaxial {name}: dilatancy ratio"] = s["ratio_err"]
        out[f"biaxial {name}: f(S)"] = s["f_S_rel"]
        if not s["all_plastic_on_plateau"]:
            out[f"biaxial {name}: plateau not on the yield plane"] = math.inf
    for name, h in result.shear.items():
        s = shear_summary(h, p)
        if MATERIALS[name][2] == 0.0:       # isochoric: a plateau exists
            out[f"shear {name}: tau plateau"] = s["tau_relerr"]
        out[f"shear {name}: dilatancy ratio"] = s["ratio_err"]
        out[f"shear {name}: f(S)"] = s["f_S_rel"]
        if not s["all_plastic_on_plateau"]:
            out[f"shear {name}: plateau not plastic"] = math.inf
    return out


def error(result):
    return float(max(errors(result).values()))


def check(result):
    """The criterion of verification/test_cases.py and of the notebook's
    last cell: every check within its own bound (``bounds``) and
    error(result) < TOL."""
    for k, (e, b) in bounds(result).items():
        assert e < b, (k, e, b)
    return within("mc_element", error(result), TOL)


def bounds(result):
    """Named (relative error, its own bound) for the plateau checks, and
    (error, ROUND_TOL) for the round-off checks: dilatancy ratios, f(S), and
    the biaxial plateau against the exact plateau of the discrete update,
    (-k p0 r - sigma_c) r.  The biaxial bound 2 dt |L22 - L11| is strict but
    tight for c = 0 (the error is 1 - r^2 < 2 (1 - r)), ratio ~0.999."""
    p = result.params
    out = {}
    for name, h in result.biaxial.items():
        s = biaxial_summary(h, p)
        out[f"biaxial {name}: s1 plateau"] = (s["s1_relerr"], s["pushforward_bound"])
        out[f"biaxial {name}: discrete plateau"] = (s["discrete_relerr"], ROUND_TOL)
        out[f"biaxial {name}: dilatancy ratio"] = (s["ratio_err"], ROUND_TOL)
        out[f"biaxial {name}: f(S)"] = (s["f_S_rel"], ROUND_TOL)
    for name, h in result.shear.items():
        s = shear_summary(h, p)
        if MATERIALS[name][2] == 0.0:
            out[f"shear {name}: tau plateau"] = (s["tau_relerr"], s["pushforward_bound"])
        out[f"shear {name}: dilatancy ratio"] = (s["ratio_err"], ROUND_TOL)
        out[f"shear {name}: f(S)"] = (s["f_S_rel"], ROUND_TOL)
    return out


#: Round-off checks (sums over a few thousand steps of exact per-step identities).
ROUND_TOL = 1e-9
TOL = 8 * Params().de
