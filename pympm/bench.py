"""The standard benchmark: an elastic block under gravity on a slip base.

``python -m pympm bench`` prints one JSON line; see :func:`run_bench`.
``--transfer flip,apic`` times the transfers named in turn, ``--rounds``
times each (interleaved, so that they share the machine's load), one line
per run and a last line with each transfer's median particle-steps per
second and their ratios to the first.
``--material sand`` and ``--material clay`` time the same block made of the
seed's Mohr-Coulomb soils (Section 3.2) in states where (nearly) every point
returns in every step:

sand
    Drained sand (E = 20 MPa, nu = 0.40, rho = 1900 kg/m^3, c = 0,
    phi = 35 deg, psi = 5 deg) starting from the active Rankine state,
    sigma_yy = -rho g (H - y), sigma_xx = K_a sigma_yy with
    K_a = (1 - sin phi) / (1 + sin phi), sigma_zz = nu (sigma_xx + sigma_yy):
    at yield everywhere, with free sides, so the block collapses under
    gravity.  It starts spreading with v = RATE (x - x_c, -y): without that
    the middle of a large block would sit on the yield surface with strain
    increments near zero until the collapse reaches it, and round-off would
    decide which points return.
clay
    Undrained clay (same E, nu, rho; c = 100 kPa, phi = 1 deg, psi = 0)
    in homogeneous unconfined compression without gravity: uniform stress
    at yield (sigma_yy = -2 c cos phi / (1 - sin phi), sigma_xx = 0,
    sigma_zz = nu sigma_yy), the matching uniform velocity field
    (v = RATE (x - x_c, -y)) and a smooth platen (vy prescribed) on the
    top node row.

For these the record also holds ``returns``: the share of points that
returned in one further (untimed) step, from the change of their plastic
strain, and the share per region of the return, classified from the
returned principal stresses (equal pairs: a line; all equal: the apex).
"""
import hashlib
import json
import math
import time

import numpy as np

from ._core import InvalidInputError, lib
from .contact import Contact
from .geometry import ParticleSet, rectangle
from .grid import Grid, parse_interp
from .materials import Elastic, MohrCoulomb
from .sim import Scene

__all__ = ["bench_scene", "bench_sim", "run_bench", "checksum", "MATERIALS"]

E, NU, RHO = 1e6, 0.3, 1000.0  # Pa, -, kg/m^3
H = 0.1                        # cell size [m]
MARGIN = 4                     # free cells left, right and above the block
COURANT = 0.3
WARMUP = 3
RHO_SOIL = 1900.0              # kg/m^3, seed section 3.2
#: Bench materials: the elastic block and the seed's sand and clay.
MATERIALS = {
    "elastic": Elastic(E, NU, RHO),
    "sand": MohrCoulomb(20e6, 0.40, RHO_SOIL, 0.0, 35.0, 5.0),
    "clay": MohrCoulomb(20e6, 0.40, RHO_SOIL, 100e3, 1.0, 0.0),
}
RATE = 0.05                    # initial spreading rate of the soil blocks [1/s]
# Particle-steps per second measured on the 2-core development machine, only
# to pick a default step count of about 1.5 s of work (a fixed table, so the
# default does not depend on the thread count and checksums stay comparable).
EST_PUPS = {"mpm": 1.5e7, "ugimp": 8e6, "gauss1": 1.5e7, "gauss2": 8e6,
            "gauss3": 4e6, "gauss4": 2.5e6, "bspline2": 8e6, "bspline3": 4e6, "cpdi": 5e6}


def _cells(particles, ppc):
    return max(1, int(round(math.sqrt(particles / ppc ** 2))))


def _spreading(parts, x0, cells):
    """Velocity RATE (x - x_c, -y) of the soil blocks [m/s]."""
    xc = x0 + 0.5 * cells * H
    return RATE * np.stack([parts.pos[:, 0] - xc, -parts.pos[:, 1]], axis=1)


def bench_scene(particles, interp="mpm", scheme="usf", threads=0, ppc=2, material="elastic",
                bodies=1, fbar=False, transfer="flip"):
    """Square block of about ``particles`` particles resting on a slip base.

    The block is centred in x with MARGIN cells on both sides and above;
    gravity -9.81 m/s^2 (none for the clay); dt from a Courant number of 0.3
    on the P-wave speed.  ``material`` is a key of MATERIALS (see the module
    text for the initial states of sand and clay).  With ``bodies`` > 1 the
    block is cut into that many horizontal layers of whole cells, each its
    own body, with frictional contact (mu = 0.3) between them.  ``fbar``:
    the solver key of the same name (F-bar).
    """
    parse_interp(interp)
    if material not in MATERIALS:
        raise ValueError(f"material: expected one of {sorted(MATERIALS)}, got {material!r}")
    mat = MATERIALS[material]
    cells = _cells(particles, ppc)
    nx, ny = cells + 2 * MARGIN, cells + MARGIN
    grid = Grid((0.0, 0.0), H, nx, ny, bc={"ymin": "slip", "xmin": "slip", "xmax": "slip"})
    dt = COURANT * H / mat.wave_speed()
    if not 1 <= int(bodies) <= min(cells, 32):
        raise InvalidInputError(f"bodies: expected 1..{min(cells, 32)}, got {bodies!r}")
    g = 0.0 if material == "clay" else 9.81
    scene = Scene(grid, interp=interp, scheme=scheme, dt=dt, gravity=(0.0, -g),
                  threads=threads, contact=Contact(friction=0.3) if bodies > 1 else None,
                  fbar=fbar, transfer=transfer)
    x0, top = MARGIN * H, cells * H
    parts = rectangle(x0, 0.0, x0 + cells * H, top, H, ppc)
    vel, stress = np.zeros((len(parts), 2)), np.zeros((len(parts), 4))
    if material == "sand":
        sphi = math.sin(math.radians(mat.phi))
        ka = (1.0 - sphi) / (1.0 + sphi)
        syy = -mat.rho * g * (top - parts.pos[:, 1])
        sxx = ka * syy
        stress = np.stack([sxx, syy, mat.nu * (sxx + syy), np.zeros_like(syy)], axis=1)
        vel = _spreading(parts, x0, cells)
    elif material == "clay":
        phi = math.radians(mat.phi)
        syy = -2.0 * mat.c * math.cos(phi) / (1.0 - math.sin(phi))
        stress[:] = (0.0, syy, mat.nu * syy, 0.0)
        vel = _spreading(parts, x0, cells)
    # layers of whole cells
    cuts = np.array([round(k * cells / bodies) * H for k in range(1, bodies)])
    layer = np.searchsorted(cuts, parts.pos[:, 1], side="right")
    for k in range(bodies):
        sel = layer == k
        sub = ParticleSet(parts.pos[sel], parts.vol0[sel], parts.half0[sel])
        scene.add_particles(sub, mat, velocity=vel[sel], stress=stress[sel], body=k)
    return scene


def bench_sim(particles, interp="mpm", scheme="usf", threads=0, ppc=2, material="elastic",
              bodies=1, fbar=False, transfer="flip"):
    """The built (sorted) simulation of :func:`bench_scene`, with the clay's platen."""
    sim = bench_scene(particles, interp, scheme, threads, ppc, material, bodies,
                      fbar, transfer).build(sort=True)
    if material == "clay":
        top = _cells(particles, ppc) * H
        sim.add_velocity_region((0.0, sim.grid.nx * H, top - 0.25 * H, top + 0.25 * H),
                                vy=-RATE * top)
    return sim


def return_census(sim, material):
    """Run one step and classify each point's return (see the module text).

    Returns
    -------
    dict
        ``returned``: share of points whose plastic strain changed;
        ``plane``, ``compression line``, ``extension line``, ``apex``:
        shares of all points per region.
    """
    mat = MATERIALS[material]
    # component rows (k, n) of the (n, k) views, for the 2 x 2 algebra below
    F0, st0 = sim.F.T.copy(), sim.state.T.copy()
    sim.run(1, progress=False)
    F1, st1, sig = sim.F.T.copy(), sim.state.T.copy(), sim.stress.T.copy()
    ret = (st1 != st0).any(axis=0)
    # undo the push-forward of this step: S = dJ dF^-1 sigma dF^-T with
    # dF = F1 F0^-1 (2 x 2 algebra written out)
    a, b, c, d = F0
    det0 = a * d - b * c
    m11, m12 = (F1[0] * d - F1[1] * c) / det0, (F1[1] * a - F1[0] * b) / det0
    m21, m22 = (F1[2] * d - F1[3] * c) / det0, (F1[3] * a - F1[2] * b) / det0
    dJ = m11 * m22 - m12 * m21
    i11, i12, i21, i22 = m22 / dJ, -m12 / dJ, -m21 / dJ, m11 / dJ
    a11, a12 = i11 * sig[0] + i12 * sig[3], i11 * sig[3] + i12 * sig[1]
    a21, a22 = i21 * sig[0] + i22 * sig[3], i21 * sig[3] + i22 * sig[1]
    sxx, syy = dJ * (a11 * i11 + a12 * i12), dJ * (a21 * i21 + a22 * i22)
    sxy = dJ * (a11 * i21 + a12 * i22)
    mean, r = 0.5 * (sxx + syy), np.hypot(0.5 * (sxx - syy), sxy)
    lam = np.sort(np.stack([mean - r, mean + r, sig[2]], axis=1), axis=1)
    tol = 1e-9 * (np.abs(lam).max(axis=1) + mat.c)
    apex = ret & (lam[:, 2] - lam[:, 0] <= tol)
    comp = ret & ~apex & (lam[:, 2] - lam[:, 1] <= tol)
    ext = ret & ~apex & ~comp & (lam[:, 1] - lam[:, 0] <= tol)
    plane = ret & ~apex & ~comp & ~ext
    n = max(len(ret), 1)
    return {"returned": ret.sum() / n, "plane": plane.sum() / n,
            "compression line": comp.sum() / n, "extension line": ext.sum() / n,
            "apex": apex.sum() / n}


def checksum(sim):
    """sha256 of the bytes of pos, vel, F and stress (bit-for-bit comparison)."""
    h = hashlib.sha256()
    for v in (sim.pos, sim.vel, sim.F, sim.stress):
        h.update(np.ascontiguousarray(v).tobytes())
    return h.hexdigest()


MAX_STEPS = 1000  # the undamped falling block with MPM hats gains energy from
                  # grid crossing and inverts particles after ~2000 steps


def default_steps(particles, interp):
    return min(MAX_STEPS, max(5, int(round(1.5 * EST_PUPS[interp] / max(particles, 1)))))


def run_bench(particles=100000, steps=None, interp="mpm", threads=0, scheme="usf",
              material="elastic", bodies=1, fbar=False, transfer="flip"):
    """Time ``steps`` steps (after WARMUP untimed ones) of the standard scene.

    Returns
    -------
    dict
        pups (particle-steps per second), particles, steps, threads, interp,
        scheme, material, bodies, fbar, seconds, cpu_seconds (CPU time of the process over
        the timed steps: on one thread, the time it really ran, for timings
        on a loaded machine), checksum, openmp, phases (phase seconds),
        and for sand and clay ``returns`` (see :func:`return_census`).
    """
    if steps is None:
        steps = default_steps(particles, interp)
    sim = bench_sim(particles, interp, scheme, threads, material=material, bodies=bodies,
                    fbar=fbar, transfer=transfer)
    sim.run(WARMUP, progress=False)
    sim.timing_reset()
    t0, c0 = time.perf_counter(), time.process_time()
    sim.run(steps, progress=False)
    seconds, cpu = time.perf_counter() - t0, time.process_time() - c0
    n = sim.n
    tm = sim.timing()
    rec = {"pups": n * steps / seconds if seconds > 0 else float("inf"),
           "particles": n, "steps": steps, "threads": threads, "interp": interp,
           "scheme": scheme, "material": material, "bodies": bodies, "fbar": bool(fbar),
           "transfer": transfer,
           "seconds": seconds,
           "cpu_seconds": cpu,
           "checksum": checksum(sim), "openmp": bool(lib.mpm_openmp()),
           "phases": {k: tm[k] for k in ("bin", "stencil", "p2g", "grid", "g2p", "other")}}
    if material != "elastic":
        rec["returns"] = return_census(sim, material)
    return rec


def main(args):
    transfers = [t.strip() for t in getattr(args, "transfer", "flip").split(",")]
    rounds = getattr(args, "rounds", 1) if len(transfers) > 1 else 1
    if rounds < 1:
        raise InvalidInputError(f"rounds: expected >= 1, got {rounds!r}")
    pups = {t: [] for t in transfers}
    for _ in range(rounds):
        for t in transfers:
            rec = run_bench(args.particles, args.steps, args.interp, args.threads, args.scheme,
                            getattr(args, "material", "elastic"), getattr(args, "bodies", 1),
                            getattr(args, "fbar", False), t)
            pups[t].append(rec["pups"])
            print(json.dumps(rec), flush=True)
    if len(transfers) > 1:
        med = {t: float(np.median(v)) for t, v in pups.items()}
        print(json.dumps({"median_pups": med, "rounds": rounds,
                          "ratio": {t: med[t] / med[transfers[0]] for t in transfers}}),
              flush=True)
    return 0
