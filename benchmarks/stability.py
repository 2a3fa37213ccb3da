"""Numerical-stability stress tests.

A run counts as unstable when pympm stops it with one of its errors
(``UnstableError`` from ``max_energy_growth``, ``JacobianError``,
``NonFiniteError``, ``BoundsError``, ``ConvergenceError``); every run here
sets ``max_energy_growth=GROWTH`` tested every ``EVERY`` steps.  The
Courant number is C = dt c / h with c the P-wave speed at rest and h the
cell size.

Cases
-----
block
    Elastic block (1 m x 0.5 m, E = 1 MPa, nu = 0.3, rho = 1000 kg/m^3) on
    a slip base under suddenly applied gravity, h = 0.05 m: a 2D wave
    problem with a free surface; run for ``TRANSITS`` P-wave transits of its
    height (at least ``MIN_STEPS`` steps).
bar
    The vibrating bar of ``verification/cases/bar.py`` (64 cells, one
    period): 1D, the particles cross about two cells.
contrast
    A stiff block (body 1) landing at 0.5 m/s on a soft slab (body 0) with
    frictional contact, stiffness ratio E_block / E_slab from 1 to 10^4,
    equal density; the Courant number is taken on the stiff block's wave
    speed.  (Resting on the slab from zero velocity instead, the reference
    energy is only the tiny work of gravity, and the energy the contact
    exchanges at a fixed step trips the growth test at ratio 1 already.)
collapse
    Large deformation: a soft sand column (Mohr-Coulomb, E = 2 MPa, phi =
    20 deg, c = 0, 0.3 m wide and 0.9 m high, half model) collapsing under its own weight on a rough
    base; the final height is below half the initial one (strain > 50 %).
slide
    A block sliding over many cells: ``verification/cases/incline.py`` with
    mu = 0.1 for 0.8 s (about 26 cells at h = 0.05 m).

For each case ``dt="auto"`` (``courant=0.3``, the default) is run beside
the fixed steps: it must be stable everywhere, and its cost is the number
of steps it takes against a fixed step of the same Courant number on the
initial wave speed.
"""
from dataclasses import replace
import math

import numpy as np

import pympm
from pympm.grid import INTERPS
from pympm.geometry import rectangle
from verification.cases import INTERP_KINDS, bar, incline

from . import UNSTABLE_NAMES, Timer, load

GROWTH = 2.0            # max_energy_growth [-]
EVERY = 5               # energy test interval [steps]
COURANTS = (0.05, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 1.0, 1.1, 1.2, 1.3, 1.4, 1.5,
            1.75, 2.0, 2.5, 3.0)
PPCS = (1, 2, 3, 4)
BISECT = 3              # bisections between the last stable and first unstable C
AUTO_COURANT = 0.3
TRANSITS = 10           # block: simulated time in P-wave transits of its height
MIN_STEPS = 400

UNSTABLE = tuple(getattr(pympm, n) for n in UNSTABLE_NAMES)


def outcome(fn):
    """Call ``fn()`` (which runs a simulation); returns a dict with
    ``stable`` (bool), ``failure`` (the pympm error class or ""),
    ``message``, ``fail_step``, ``wall`` [s] and whatever ``fn`` returned
    under ``value`` (None if it raised)."""
    value, fail, msg, step, peak = None, "", "", None, None
    with Timer() as t:
        try:
            value = fn()
        except UNSTABLE as exc:
            fail, msg, step = type(exc).__name__, str(exc), getattr(exc, "step", None)
            peak = getattr(exc, "peak", None)
    if isinstance(value, float):
        peak = value
    elif isinstance(value, dict):
        peak = value.get("peak")
    return {"stable": not fail, "failure": fail, "message": msg[:300], "fail_step": step,
            "wall": t.seconds, "value": value, "peak": peak}


def _run_to(sim, t_end, dt_fixed, dt_ref):
    """Run with the energy test to ``max(t_end, MIN_STEPS * dt_ref)``: a fixed
    dt takes round(that / dt) steps, dt="auto" (``dt_fixed`` None) runs to
    that time.  ``dt_ref`` is the fixed step of the same Courant number, so
    an automatic run and its fixed twin cover the same time.

    Returns the peak of (kinetic + strain) / (initial kinetic + strain + work
    of gravity) seen every EVERY steps (the quantity the core tests against
    GROWTH)."""
    t_end = max(t_end, MIN_STEPS * dt_ref)
    e0 = sim.energy()
    peak = [0.0]

    def track(s, step, t):
        e = s.energy()
        work = max(0.0, e0["gravity"] - e["gravity"])
        ref = e0["kinetic"] + e0["strain"] + work
        if ref > 0:
            peak[0] = max(peak[0], (e["kinetic"] + e["strain"]) / ref)
        return False
    kw = dict(every=EVERY, max_energy_growth=GROWTH, callback=track)
    try:
        if dt_fixed is None:
            sim.run_until(t_end, **kw)
        else:
            sim.run(int(round(t_end / dt_fixed)), **kw)
    except UNSTABLE as exc:
        exc.peak = peak[0]
        raise
    return peak[0]


# ---------------------------------------------------------------- block and bar

BLOCK = dict(E=1e6, nu=0.3, rho=1000.0, h=0.05, W=1.0, H=0.5)


def block_sim(interp, ppc, courant=None, auto=False, scheme="usf"):
    """The elastic block; fixed dt = courant h / c, or dt="auto" at ``courant``."""
    b = BLOCK
    h = b["h"]
    mat = pympm.Elastic(b["E"], b["nu"], b["rho"])
    grid = pympm.Grid(h=h, nx=int(round(2 * b["W"] / h)), ny=int(round(2 * b["H"] / h)),
                      bc={"ymin": "slip"})
    dt = "auto" if auto else courant * h / mat.wave_speed()
    sc = pympm.Scene(grid, interp=interp, scheme=scheme, dt=dt,
                     courant=courant if auto else None, gravity=(0.0, -9.81), threads=1)
    x0 = 0.5 * b["W"]
    sc.add_particles(rectangle(x0, 0.0, x0 + b["W"], b["H"], h, ppc), mat)
    return sc.build(), mat.wave_speed(), h


def block_t_end():
    b = BLOCK
    return TRANSITS * b["H"] / pympm.Elastic(b["E"], b["nu"], b["rho"]).wave_speed()


def block_run(interp, ppc, courant, auto=False, scheme="usf"):
    sim, c, h = block_sim(interp, ppc, courant, auto, scheme)

    dt_ref = courant * h / c
    rec = outcome(lambda: _run_to(sim, block_t_end(), None if auto else dt_ref, dt_ref))
    rec.update(case="block", interp=interp, ppc=ppc, courant=courant, auto=auto,
               scheme=scheme, steps=sim.step, particles=sim.n, time=sim.time)
    return rec


def bar_run(interp, ppc, courant, auto=False, scheme="usf"):
    """The bar at Courant number ``courant`` on h (the case's own courant is on h / ppc)."""
    p = replace(bar.Params(), interp=interp, ppc=ppc, courant=courant * ppc, scheme=scheme)
    sc = bar.setup(p)
    if auto:
        sc.solver.update(dt="auto", courant=courant)
    sim = sc.build()
    t_end = p.periods * bar.period(p)

    dt_ref = bar.time_step(p)
    rec = outcome(lambda: _run_to(sim, t_end, None if auto else dt_ref, dt_ref))
    rec.update(case="bar", interp=interp, ppc=ppc, courant=courant, auto=auto,
               scheme=scheme, steps=sim.step, particles=sim.n, time=sim.time)
    return rec


RUNNERS = {"block": block_run, "bar": bar_run}


def courant_sweep(case="block", interps=INTERPS, ppcs=PPCS, courants=COURANTS, bisect=BISECT,
                  log=None, scheme="usf"):
    """Stability map of ``case`` over interpolation x ppc x Courant number,
    for one update scheme.

    The grid ``courants`` is run in full (the map); then ``bisect``
    bisections between the largest stable C below the first unstable one
    and that unstable C refine the limit.

    Returns
    -------
    list of dict
        One record per run (see :func:`outcome`; ``refine`` marks the
        bisection runs).
    """
    run = RUNNERS[case]
    recs = []
    for interp in interps:
        for ppc in ppcs:
            row = []
            for c in courants:
                r = run(interp, ppc, c, scheme=scheme)
                r["refine"] = False
                row.append(r)
                if log:
                    log(f"{case} {scheme} {interp} ppc={ppc} C={c}: {r['failure'] or 'stable'}")
            lo, hi = limits(row)
            for _ in range(bisect if hi is not None and lo is not None else 0):
                mid = 0.5 * (lo + hi)
                r = run(interp, ppc, mid, scheme=scheme)
                r["refine"] = True
                row.append(r)
                if r["stable"]:
                    lo = mid
                else:
                    hi = mid
            recs += row
    return recs


def limits(records):
    """(largest stable C with every smaller C stable, smallest unstable C) of one
    (interp, ppc) row; None where there is none."""
    rs = sorted(records, key=lambda r: r["courant"])
    lo = None
    for r in rs:
        if not r["stable"]:
            return lo, r["courant"]
        lo = r["courant"]
    return lo, None


def _key(r):
    return r["case"], r.get("scheme", "usf"), r["interp"], r["ppc"]


def largest_stable(records):
    """{(case, scheme, interp, ppc): (largest stable C, first unstable C,
    stable above it?)}."""
    out = {}
    keys = sorted({_key(r) for r in records if not r.get("auto")})
    for k in keys:
        row = [r for r in records if _key(r) == k and not r.get("auto")]
        lo, hi = limits(row)
        above = hi is not None and any(r["stable"] and r["courant"] > hi for r in row)
        out[k] = (lo, hi, above)
    return out


def auto_sweep(case="block", interps=INTERPS, ppcs=PPCS, courant=AUTO_COURANT, log=None):
    """dt="auto" at ``courant`` for every interpolation and ppc, beside the
    fixed step of the same Courant number: stability, steps and wall time."""
    run = RUNNERS[case]
    recs = []
    for interp in interps:
        for ppc in ppcs:
            a = run(interp, ppc, courant, auto=True)
            f = run(interp, ppc, courant, auto=False)
            for r in (a, f):
                r["pair"] = len(recs) // 2
            recs += [a, f]
            if log:
                log(f"{case} auto {interp} ppc={ppc}: {a['failure'] or 'stable'}, "
                    f"{a['steps']} steps vs {f['steps']} fixed")
    return recs


# ---------------------------------------------------------------- stiffness contrast

CONTRAST = dict(E_soft=1e6, nu=0.3, rho=2000.0, h=0.05, slab=(2.0, 0.2), block=(0.4, 0.2),
                friction=0.3, soft_transits=5, v_impact=0.5)
RATIOS = (1.0, 10.0, 100.0, 1e3, 1e4)
CONTRAST_COURANTS = (0.3, 0.6, 0.9, 1.2)


def contrast_run(interp, ratio, courant, auto=False, ppc=2):
    """Stiff block on a soft slab, E_block = ratio * E_slab; C on the block's c."""
    p = CONTRAST
    h = p["h"]
    soft = pympm.Elastic(p["E_soft"], p["nu"], p["rho"])
    stiff = pympm.Elastic(p["E_soft"] * ratio, p["nu"], p["rho"])
    L, T = p["slab"]
    bl, bh = p["block"]
    grid = pympm.Grid(h=h, nx=int(round(L / h)), ny=int(round((T + 3 * bh) / h)),
                      bc={"ymin": "fixed", "xmin": "slip", "xmax": "slip"})
    dt = "auto" if auto else courant * h / stiff.wave_speed()
    sc = pympm.Scene(grid, interp=interp, dt=dt, courant=courant if auto else None,
                     gravity=(0.0, -9.81), threads=1,
                     contact=pympm.Contact(friction=p["friction"]))
    sc.add_particles(rectangle(0.0, 0.0, L, T, h, ppc), soft, body=0)
    x0 = 0.5 * (L - bl)
    sc.add_particles(rectangle(x0, T, x0 + bl, T + bh, h, ppc), stiff, body=1,
                     velocity=(0.0, -p["v_impact"]))
    sim = sc.build()
    t_end = p["soft_transits"] * T / soft.wave_speed()

    dt_ref = courant * h / stiff.wave_speed()
    rec = outcome(lambda: _run_to(sim, t_end, None if auto else dt_ref, dt_ref))
    rec.update(case="contrast", interp=interp, ppc=ppc, ratio=ratio, courant=courant,
               auto=auto, steps=sim.step, particles=sim.n, time=sim.time)
    return rec


def contrast_sweep(interps=INTERP_KINDS, ratios=RATIOS,
                   courants=CONTRAST_COURANTS, log=None):
    recs = []
    for interp in interps:
        for ratio in ratios:
            for c in courants:
                recs.append(contrast_run(interp, ratio, c))
            recs.append(contrast_run(interp, ratio, AUTO_COURANT, auto=True))
            if log:
                log(f"contrast {interp} {ratio:g}: "
                    + " ".join(r["failure"] or "ok" for r in recs[-len(courants) - 1:]))
    return recs


# ---------------------------------------------------------------- large deformation

COLLAPSE = dict(E=2e6, nu=0.3, rho=1800.0, phi=20.0, psi=0.0, c=0.0, h=0.05,
                W=0.3, H=0.9, t_end=1.5, ppc=2)
COLLAPSE_COURANTS = (0.3, 0.6, 0.9)


def collapse_run(interp, courant, auto=False, scheme="usf"):
    """Sand column collapse: final height / initial height (< 0.5: strain > 50 %)."""
    p = COLLAPSE
    h = p["h"]
    mat = pympm.MohrCoulomb(p["E"], p["nu"], p["rho"], p["c"], p["phi"], p["psi"])
    nx = int(round((p["W"] + 4 * p["H"]) / h)) + 2
    grid = pympm.Grid(h=h, nx=nx, ny=int(round(1.25 * p["H"] / h)),
                      bc={"ymin": "fixed", "xmin": "slip"})
    dt = "auto" if auto else courant * h / mat.wave_speed()
    sc = pympm.Scene(grid, interp=interp, scheme=scheme, dt=dt,
                     courant=courant if auto else None, gravity=(0.0, -9.81), threads=1)
    sc.add_particles(rectangle(0.0, 0.0, p["W"], p["H"], h, p["ppc"]), mat)
    sim = sc.build()

    dt_ref = courant * h / mat.wave_speed()

    def go():
        peak = _run_to(sim, p["t_end"], None if auto else dt_ref, dt_ref)
        y = np.array(sim.pos[:, 1])
        x = np.array(sim.pos[:, 0])
        return {"height": float(y.max() / p["H"]), "runout": float(x.max() / p["W"]),
                "peak": peak}
    rec = outcome(go)
    v = rec["value"] or {}
    rec.update(case="collapse", interp=interp, ppc=p["ppc"], courant=courant, auto=auto,
               steps=sim.step, particles=sim.n, time=sim.time,
               height=v.get("height"), runout=v.get("runout"))
    return rec


def collapse_sweep(interps=INTERPS, courants=COLLAPSE_COURANTS, log=None):
    recs = []
    for interp in interps:
        for c in courants:
            recs.append(collapse_run(interp, c))
        recs.append(collapse_run(interp, AUTO_COURANT, auto=True))
        if log:
            log("collapse " + interp + ": " + " ".join(
                f"{r['failure'] or 'ok'}(H={r['height'] if r['height'] is None else round(r['height'], 3)})"
                for r in recs[-len(courants) - 1:]))
    return recs


SLIDE = dict(mu=0.1, t_end=0.8, h=0.05, settle_time=0.5)
SLIDE_COURANTS = (0.3, 0.6, 0.9)


def slide_run(interp, courant):
    """The incline block sliding ~26 cells; error against the closed form.
    (The incline case runs without the energy test: its runs are only
    checked for the other pympm errors.)"""
    p = replace(incline.Params(), interp=interp, courant=courant, **SLIDE)
    rec = outcome(lambda: incline.run(p))
    r = rec.pop("value")
    rec.update(case="slide", interp=interp, ppc=p.ppc, courant=courant, auto=False,
               error=incline.error(r) if r is not None else None,
               cells=float(r.s_exact[-1] / p.h) if r is not None else None,
               steps=r.steps if r is not None else None)
    return rec


def slide_sweep(interps=INTERP_KINDS, courants=SLIDE_COURANTS, log=None):
    recs = []
    for interp in interps:
        for c in courants:
            recs.append(slide_run(interp, c))
            if log:
                log(f"slide {interp} C={c}: {recs[-1]['failure'] or 'ok'} "
                    f"error {recs[-1]['error']}")
    return recs


# ---------------------------------------------------------------- all

QUICK = dict(interps=("mpm", "ugimp"), ppcs=(2,), courants=(0.3, 3.0), bisect=1)
# The update schemes beside USF (the block only; USF has the full map above)
SCHEMES = ("usf", "usl", "musl")
SCHEME_SWEEP = dict(interps=INTERP_KINDS, ppcs=(1, 2, 4))
QUICK_SCHEMES = dict(interps=("ugimp",), ppcs=(2,), courants=(0.3, 3.0), bisect=1)
QUICK_SLIDE = dict(interps=("ugimp",), courants=(0.6,))


def _clean(recs):
    for r in recs:
        r.pop("value", None)
    return recs


def run_all(quick=False, log=None):
    """Every stability sweep: {"courant", "auto", "contrast", "collapse",
    "slide", "limits", "seconds"}."""
    out, secs = {}, {}
    with Timer() as t:
        if quick:
            cs = courant_sweep("block", log=log, **QUICK)
            for sch in SCHEMES[1:]:
                cs += courant_sweep("block", log=log, scheme=sch, **QUICK_SCHEMES)
        else:
            cs = courant_sweep("block", log=log) + courant_sweep("bar", log=log)
            for sch in SCHEMES[1:]:
                cs += courant_sweep("block", log=log, scheme=sch, **SCHEME_SWEEP)
    secs["courant"] = t.seconds
    out["courant"] = _clean(cs)
    with Timer() as t:
        if quick:
            au = auto_sweep("block", interps=("ugimp",), ppcs=(2,), log=log)
        else:
            au = auto_sweep("block", log=log) + auto_sweep("bar", log=log)
    secs["auto"] = t.seconds
    out["auto"] = _clean(au)
    with Timer() as t:
        out["contrast"] = _clean(contrast_sweep(
            interps=("ugimp",), ratios=(1.0, 1e4), courants=(0.6,), log=log) if quick
            else contrast_sweep(log=log))
    secs["contrast"] = t.seconds
    with Timer() as t:
        out["collapse"] = _clean(collapse_sweep(interps=("ugimp",), courants=(0.6,), log=log)
                                 if quick else collapse_sweep(log=log))
    secs["collapse"] = t.seconds
    with Timer() as t:
        out["slide"] = _clean(slide_sweep(log=log, **QUICK_SLIDE) if quick
                              else slide_sweep(log=log))
    secs["slide"] = t.seconds
    out["limits"] = [{"case": k[0], "scheme": k[1], "interp": k[2], "ppc": k[3],
                      "stable": v[0], "unstable": v[1], "stable_above": v[2]}
                     for k, v in largest_stable(out["courant"]).items()]
    out["per_scheme"] = per_scheme(out["limits"])
    out["seconds"] = secs
    out["load"] = load()
    return out


def per_scheme(limits):
    """The largest stable Courant number per case, update scheme and
    interpolation: the smallest over the points per cell swept (stable for
    all of them), with the ppc that sets it and the value at each ppc.
    ``stable`` None: unstable at the smallest C of the sweep; ``capped``:
    no unstable C was found (the limit is at least the largest C swept)."""
    out = []
    for key in sorted({(r["case"], r["scheme"], r["interp"]) for r in limits}):
        rows = [r for r in limits if (r["case"], r["scheme"], r["interp"]) == key]
        vals = [r["stable"] if r["stable"] is not None else 0.0 for r in rows]
        k = min(range(len(rows)), key=lambda i: vals[i])
        out.append({"case": key[0], "scheme": key[1], "interp": key[2],
                    "stable": rows[k]["stable"], "ppc": rows[k]["ppc"],
                    "capped": all(r["unstable"] is None for r in rows),
                    "by_ppc": {str(r["ppc"]): r["stable"] for r in rows}})
    return out
