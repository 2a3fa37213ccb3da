"""Homogeneous states: the grid-crossing internal-force error and a
homogeneous deformation driven by a linear velocity field.

(a) Uniform stress, f_int at interior nodes (REFERENCES.md Section 3, item 3).
A block of 20 x 10 particles (10 x 5 cells of the undeformed lattice, h =
0.1 m), 2 per cell per direction in the undeformed lattice, is
homogeneously stretched in x only (by 13 % by default): positions spaced ``stretch`` h / 2 in x
and h / 2 in y, F = diag(stretch, 1), vol0 = (h/2)^2 and half0 = h/4 of the
undeformed lattice (so uGIMP keeps l_p fixed, the "uGIMP, l_p fixed" column),
and translated by an offset of k h / (n_offsets - 1), k = 0..n_offsets-1, in
x (37 offsets by default).  It carries a uniform sigma_xx = sigma = 100 kPa.  div sigma = 0, so the exact
internal force vanishes at every node whose support lies inside the body.
``Simulation.map`` gives f_int; we measure max |f_int| over interior nodes
(nodes x_i with [x_i - 1.5 h, x_i + 1.5 h] inside the body in x and likewise
in y) and over all offsets, divided by sigma h.  The y direction is
commensurate (nodes at y-multiples of h, spacing h/2), so each interior row
of nodes sees the same 1D problem, integrated over y with sum_p N_j(y_p)
(h/2) = h: |f_int| / (sigma h) is the 1D quantity |f_int| / sigma of the
REFERENCES table (10 cells, 2 particles per cell, 37 offsets):

    stretch 1.0 (commensurate): 0 for all schemes;
    stretch 1.13: MPM 0.565, uGIMP 0.073, seed Gauss 1, 2, 4, 8 GP:
    0.565, 0.282, 0.197, 0.116 ("roughly 1/n").

Here gaussN is N x N Gauss-Legendre points per particle, i.e. N per
direction, the 1D count of the table.  Checks: commensurate lattice at
round-off (each nodal force sums at most a few hundred terms of size
sigma h / 4, so |f| / (sigma h) <= 256 eps / 4 ~ 1.4e-14; bound 1e-13);
gauss1 == mpm to round-off (one Gauss point at the particle is MPM, seed
Section 2.2); every interpolation equals an independent 1D numpy calculation
(``force_1d``) to round-off; the stretched error falls with the Gauss count
over 1, 2, 4 points per direction (the table's counts; 3 points gives 0.314,
MORE than 2 points: its centre point, weight 8/18, behaves like MPM);
uGIMP < MPM; CPDI (the hats' corner mean over the parallelogram the F of
the particles maps their domains to, Sadeghirad, Brannon & Burghardt 2011)
below 1e-12 at the default stretch: the deformed domains tile the body and
share their edges, so the internal force of a uniform stress vanishes at
every interior node on any grid (measured 5.5e-15 at 13 %, against uGIMP
0.0735 and gauss2 0.2825).

(b) Homogeneous deformation, v = A (x - x_c) on all particles of a free
square block (40 x 40 cells, h = 0.05 m, 2 x 2 particles per cell,
E = 1 MPa, nu = 0.3, zero initial stress; USF, no body force), run for 10
steps of dt = 0.3 h / c_p; by default A = 0.0125 s^-1 x [[1, 0.4], [0.4,
-0.5]] (stretch plus pure shear, symmetric).  With particle velocities
constant (FLIP, zero nodal force in the interior) the motion is
x = (I + A t) X and the explicit F update gives F = I + A t exactly.  The
small-strain plane-strain closed form is

    eps = sym(A) t,  sigma = lam tr(eps) I + 2 G eps,  sigma_zz = lam tr(eps).

The hypoelastic update with the push-forward of seed Eq. 27 (a Truesdell-
type rate) and the L = A (I + A t)^-1 seen by the particles differ from it by
terms of order |eps| |sigma|, so the relative error on interior particles is
first order in |eps|: |sigma - sigma_exact| / |sigma_exact| = c |eps| with
c of order 1 (c = 0.40 for the default A, measured with the material-point
driver alone along the exact path, ``driver_stress``).  The tolerance is
1.0 |eps|.  The free surface is unloaded, so boundary particles differ and a
disturbance enters at the p-wave speed, with an explicit-scheme precursor
that decays by about 20x per 2 cells ahead of it; only particles farther
than c_p t + 8 h from every edge are measured (their error is then the
driver's to 1e-8 relative for MPM/Gauss, 1e-5 for uGIMP, whose wider
stencil carries the precursor further).

error(result) = the worst ratio of a check to its tolerance (1 when a
check sits at its tolerance, inf when an ordering check fails); TOL = 1.
"""
from dataclasses import dataclass, field, replace
import math
import time

import numpy as np

import pympm
from pympm.grid import INTERPS
from verification.cases import within

EPS = np.finfo(float).eps
REFERENCE = {  # REFERENCES.md Section 3 item 3, 1D, 13 % stretch, max |f_int| / sigma
    "mpm": 0.565, "ugimp": 0.073, "gauss1": 0.565, "gauss2": 0.282, "gauss4": 0.197,
}
ROUNDOFF_FORCE = 1e-13   # |f_int| / (sigma h) bound for exact-arithmetic zeros (see doc)
EXACT_FORCE = 1e-12      # CPDI's grid-crossing force at the default stretch (issue 16's bound)
STRESS_C = 1.0           # (b): relative stress error bound in units of |eps|
MARGIN_CELLS = 8         # (b): measured particles lie c_p t + 8 h inside the edges


@dataclass
class Params:
    # (a) grid-crossing internal force
    h: float = 0.1                  # cell size [m]
    cells_x: int = 10               # undeformed body length in cells (x) [-]
    cells_y: int = 5                # body height in cells (y) [-]
    stretch: float = 1.13           # stretch in x of the lattice and F11 [-]
    n_offsets: int = 37             # translations k h / (n_offsets - 1), k = 0.. [-]
    sigma: float = 1e5              # uniform sigma_xx [Pa]
    interps: tuple = INTERPS        # interpolations [-]
    # (b) homogeneous deformation by v = A (x - x_c)
    b_h: float = 0.05               # cell size [m]
    b_cells: int = 40               # block size in cells (square) [-]
    b_rate: float = 0.0125          # scale of A [1/s]
    b_A: tuple = (1.0, 0.4, 0.4, -0.5)  # A / b_rate, row-major [-]
    b_steps: int = 10               # steps [-]
    b_cfl: float = 0.3              # dt = cfl h / c_p [-]
    b_interps: tuple = INTERPS      # interpolations run in (b) [-]
    E: float = 1e6                  # Young's modulus [Pa]
    nu: float = 0.3                 # Poisson's ratio [-]
    rho: float = 1000.0             # density [kg/m^3]


QUICK = {"n_offsets": 13, "b_cells": 30}


@dataclass
class Result:
    params: Params
    offsets: np.ndarray                               # body translations [m]
    force: dict = field(default_factory=dict)         # interp -> (n_offsets,) max |f|/(sigma h), stretched
    force_comm: dict = field(default_factory=dict)    # interp -> (n_offsets,), stretch 1
    b: dict = field(default_factory=dict)             # interp -> dict of part (b) results
    seconds: float = 0.0


# ------------------------------------------------------------------ (a)
def force_body(params, interp, stretch, offset):
    """max |f_int| / (sigma h) over interior nodes for one body position."""
    p = params
    h = p.h
    nx_p, ny_p = 2 * p.cells_x, 2 * p.cells_y
    x_left = 3 * h + offset
    y_low = 3 * h
    dx = stretch * h / 2
    xs = x_left + (np.arange(nx_p) + 0.5) * dx
    ys = y_low + (np.arange(ny_p) + 0.5) * h / 2
    X, Y = np.meshgrid(xs, ys)
    n = X.size
    x_right = x_left + nx_p * dx
    grid = pympm.Grid(h=h, nx=int(math.ceil(x_right / h)) + 4, ny=p.cells_y + 6)
    scene = pympm.Scene(grid, interp=interp, dt=1e-4, threads=1)
    ps = pympm.ParticleSet(np.column_stack([X.ravel(), Y.ravel()]), np.full(n, (h / 2) ** 2),
                           np.full((n, 2), h / 4))
    scene.add_particles(ps, pympm.Elastic(p.E, p.nu, p.rho), stress=(p.sigma, 0.0, 0.0, 0.0))
    sim = scene.build()
    sim.F[:, 0] = stretch
    sim.map()
    f = np.asarray(sim.grid_field("fint"))
    gx, gy = sim.grid_nodes()
    r = reach(interp) * h
    ix = (gx - r >= x_left - 1e-12) & (gx + r <= x_right + 1e-12)
    iy = (gy - r >= y_low - 1e-12) & (gy + r <= y_low + p.cells_y * h + 1e-12)
    fi = f[iy][:, ix]
    return float(np.max(np.hypot(fi[..., 0], fi[..., 1])) / (p.sigma * h))


def reach(interp):
    """Support half-width of a node's function in cells: the interior nodes
    measured are those whose support lies inside the body (2 for the cubic
    B-spline, 3/2 for the others)."""
    return 2.0 if interp == "bspline3" else 1.5


def _dN_bspline(d, h, degree):
    """1D uniform B-spline gradient dN/dx of degree 2 or 3 centred on the node
    (Steffen, Kirby & Berzins 2008), d = x_p - x_i."""
    u, s = np.abs(d) / h, np.sign(d)
    if degree == 2:
        return np.where(u < 0.5, -2.0 * u, np.where(u < 1.5, -(1.5 - u), 0.0)) * s / h
    return np.where(u < 1.0, -2.0 * u + 1.5 * u * u,
                    np.where(u < 2.0, -0.5 * (2.0 - u) ** 2, 0.0)) * s / h


def force_sweep(params, interp, stretch):
    offs = offsets(params)
    return np.array([force_body(params, interp, stretch, o) for o in offs])


def _dS_ugimp(d, h, lp):
    """1D uGIMP gradient dS/dx (REFERENCES.md Section 3 table), d = x_p - x_i."""
    a = np.abs(d)
    g = np.zeros_like(d)
    m1 = a < lp
    m2 = (a >= lp) & (a < h - lp)
    m3 = (a >= h - lp) & (a < h + lp)
    g[m1] = -d[m1] / (h * lp)
    g[m2] = -np.sign(d[m2]) / h
    g[m3] = -np.sign(d[m3]) * (h + lp - a[m3]) / (2 * h * lp)
    return g


def force_1d(params, interp, stretch):
    """Independent 1D numpy calculation of max |f_int| / sigma over offsets.

    f_i = -sigma sum_p V_p dN_ip, V_p = stretch h / 2; "mpm" and "gaussN"
    (N Gauss-Legendre points at x_p + stretch (h/4) xi, weights w / 2, on
    linear hats; gauss1 = mpm), "ugimp" (l_p = h / 4 fixed), "bspline2",
    "bspline3" (the splines at x_p) and "cpdi" (the hats' mean over the ends
    x_p +- stretch h / 4 of the domain, gradient their difference over its
    length).
    """
    p = params
    h = p.h
    nxp = 2 * p.cells_x
    V = stretch * h / 2
    out = []
    for off in offsets(p):
        xl = 3 * h + off
        xr = xl + nxp * V
        xp = xl + (np.arange(nxp) + 0.5) * V
        nodes = np.arange(int(xr / h) + 3) * h
        r = reach(interp) * h
        nodes = nodes[(nodes - r >= xl - 1e-12) & (nodes + r <= xr + 1e-12)]
        d = xp[None, :] - nodes[:, None]
        if interp == "ugimp":
            f = -V * _dS_ugimp(d, h, h / 4).sum(axis=1)
        elif interp.startswith("bspline"):
            f = -V * _dN_bspline(d, h, int(interp[-1])).sum(axis=1)
        elif interp == "cpdi":
            lp = stretch * h / 4
            hat = lambda t: np.maximum(0.0, 1.0 - np.abs(t) / h)  # noqa: E731
            f = -V * ((hat(d + lp) - hat(d - lp)) / (2 * lp)).sum(axis=1)
        else:
            n = 1 if interp == "mpm" else int(interp[5:])
            xi, w = np.polynomial.legendre.leggauss(n)
            dg = d[:, :, None] + stretch * (h / 4) * xi[None, None, :]
            hat = np.where(np.abs(dg) < h, -np.sign(dg) / h, 0.0)
            f = -V * (hat * (w / 2)).sum(axis=(1, 2))
        out.append(np.abs(f).max())
    return np.array(out)


def offsets(params):
    return np.arange(params.n_offsets) * params.h / (params.n_offsets - 1)


def sweep_stretch(params, stretches, interps=INTERPS):
    """max over offsets of |f_int| / (sigma h) against the stretch."""
    return {i: np.array([force_sweep(params, i, s).max() for s in stretches]) for i in interps}


# ------------------------------------------------------------------ (b)
def A_matrix(params):
    return params.b_rate * np.array(params.b_A, dtype=float).reshape(2, 2)


def exact(t, params):
    """Small-strain plane-strain stress (xx, yy, zz, xy) [Pa] at time t [s] of (b)."""
    A = A_matrix(params)
    eps = 0.5 * (A + A.T) * t
    G = params.E / (2 * (1 + params.nu))
    lam = params.E * params.nu / ((1 + params.nu) * (1 - 2 * params.nu))
    tr = eps[0, 0] + eps[1, 1]
    return np.array([lam * tr + 2 * G * eps[0, 0], lam * tr + 2 * G * eps[1, 1], lam * tr,
                     2 * G * eps[0, 1]])


def driver_stress(params, dt, steps):
    """The same constitutive update (``Simulation.drive``) along the exact
    homogeneous path, L_k = A (I + A t_k)^-1 (so F_k = I + A t_k): stress
    (xx, yy, zz, xy) [Pa] after ``steps`` steps."""
    grid = pympm.Grid(h=1.0, nx=1, ny=1)
    scene = pympm.Scene(grid, dt=dt, threads=1)
    scene.add_particles(pympm.ParticleSet(np.array([[0.5, 0.5]]), np.ones(1),
                                          np.full((1, 2), 0.25)),
                        pympm.Elastic(params.E, params.nu, params.rho))
    sim = scene.build()
    A = A_matrix(params)
    for k in range(steps):
        sim.drive(A @ np.linalg.inv(np.eye(2) + A * (k * dt)), 1)
    return np.array(sim.stress[0])


def run_b(params, interp, steps=None, rate=None):
    """Part (b) for one interpolation: relative interior stress error and context."""
    p = params if rate is None else replace(params, b_rate=rate)
    steps = p.b_steps if steps is None else steps
    h = p.b_h
    mat = pympm.Elastic(p.E, p.nu, p.rho)
    cp = mat.wave_speed()
    dt = p.b_cfl * h / cp
    L = p.b_cells * h
    grid = pympm.Grid(h=h, nx=p.b_cells + 8, ny=p.b_cells + 8)
    x0 = 4 * h
    xc = x0 + L / 2
    scene = pympm.Scene(grid, interp=interp, scheme="usf", dt=dt, threads=1)
    A = A_matrix(p)
    ps = pympm.geometry.rectangle(x0, x0, x0 + L, x0 + L, h=h, ppc=2)
    scene.add_particles(ps, mat, velocity=lambda x: (x - xc) @ A.T)
    sim = scene.build()
    X = np.array(sim.pos)
    sim.run(steps)
    t = sim.time
    margin = cp * t + MARGIN_CELLS * h
    x, y = X.T
    d_edge = np.minimum.reduce([x - x0, x0 + L - x, y - x0, x0 + L - y])
    inner = d_edge > margin
    se = exact(t, p)
    sig = np.asarray(sim.stress)
    fro = lambda s: np.sqrt(s[..., 0] ** 2 + s[..., 1] ** 2 + s[..., 2] ** 2  # noqa: E731
                            + 2 * s[..., 3] ** 2)
    d = sig - se
    rel = fro(d) / fro(se)
    A_norm = np.linalg.norm(0.5 * (A + A.T))
    eps_max = A_norm * t
    sd = driver_stress(p, dt, steps)
    rel_drv = fro(sig - sd) / fro(se)
    Fe = np.eye(2) + A * t
    dF = np.asarray(sim.F) - Fe.ravel()
    return {"rel_inner": float(rel[inner].max()) if inner.any() else np.inf,
            "rel_all": float(rel.max()),
            "rel_driver": float(rel_drv[inner].max()) if inner.any() else np.inf,
            "rel_driver_closed": float(fro(sd - se) / fro(se)), "n_inner": int(inner.sum()), "n": sim.n,
            "eps": float(eps_max), "t": t, "dt": dt, "margin": margin,
            "F_err_inner": float(np.abs(dF[inner]).max()) if inner.any() else np.inf,
            "X": X, "rel": rel, "inner": inner, "stress": sig, "exact": se}


def sweep_rate(params, rates, interp="mpm"):
    """Part (b) relative interior error against the rate (i.e. the strain |eps|)."""
    return [run_b(params, interp, rate=r) for r in rates]


# ------------------------------------------------------------------ case
def run(params=None):
    p = params or Params()
    t0 = time.perf_counter()
    res = Result(p, offsets(p))
    for i in p.interps:
        res.force[i] = force_sweep(p, i, p.stretch)
        res.force_comm[i] = force_sweep(p, i, 1.0)
    for i in p.b_interps:
        b = run_b(p, i)
        res.b[i] = {k: b[k] for k in ("rel_inner", "rel_all", "rel_driver",
                                      "rel_driver_closed", "n_inner", "n", "eps", "t",
                                      "F_err_inner")}
    res.seconds = time.perf_counter() - t0
    return res


def checks(result):
    """Each check as (value, tolerance); ordering checks give 0 (pass) or inf."""
    out = {}
    f, fc = result.force, result.force_comm
    out["commensurate"] = (max(v.max() for v in fc.values()), ROUNDOFF_FORCE)
    if "gauss1" in f and "mpm" in f:
        out["gauss1 == mpm"] = (float(np.abs(f["gauss1"] - f["mpm"]).max()), ROUNDOFF_FORCE)
    # Monotone in the Gauss count over 1, 2, 4 points per direction (the
    # counts of the REFERENCES table).  3 points is NOT below 2: the centre
    # point (weight 8/18) acts like MPM; measured 0.314 > 0.2825.
    gs = [f[i].max() for i in ("gauss1", "gauss2", "gauss4") if i in f]
    mono = all(a > b for a, b in zip(gs, gs[1:]))
    out["gauss 1 > 2 > 4"] = (0.0 if mono else np.inf, 1.0)
    for i in f:
        ref = force_1d(result.params, i, result.params.stretch)
        out[f"{i} == 1D numpy"] = (float(np.abs(f[i] - ref).max()), ROUNDOFF_FORCE)
    if "cpdi" in f:  # exact for a homogeneous deformation, on any grid
        out["cpdi exact"] = (float(f["cpdi"].max()), EXACT_FORCE)
    if "ugimp" in f and "mpm" in f:
        out["ugimp < mpm"] = (0.0 if f["ugimp"].max() < f["mpm"].max() else np.inf, 1.0)
    for i, b in result.b.items():
        out[f"(b) {i}"] = (b["rel_inner"], STRESS_C * b["eps"])
    return out


def error(result):
    """Worst ratio value / tolerance over :func:`checks` [-]."""
    return float(max(v / t for v, t in checks(result).values()))


TOL = 1.0


def check(result):
    """The criterion of verification/test_cases.py and of the notebook's
    last cell: error(result) < TOL."""
    return within("homogeneous", error(result), TOL)
