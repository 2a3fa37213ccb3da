"""Scaling in particles and threads, a cost model, and what skipping saves.

All timings use the standard benchmark scene of ``pympm.bench`` (an
elastic block on a slip base, ``bench_scene``/``bench_sim``/``run_bench``),
timed after ``WARMUP`` untimed steps.  The machine has 2 cores shared with
other jobs: every ratio in the savings table is taken between runs of the
same sweep, interleaved (A, B, A, B, ...) ``REPEATS`` times, from the
shortest time of each side; the spread of the per-pair ratios is kept
beside it, and the load average in each record.

Every timing records the wall clock and the process CPU time.  On one
thread the CPU time is the time the step actually had a core: under load
the wall clock of one run swings by 30 % and more (docs/MEASUREMENTS.md),
the CPU time by a few per cent, so the one-thread figures (the cost model,
the log-log slopes at one thread and the savings ratios) use CPU time,
with the wall-clock figure beside them.  Two threads are measured by the
wall clock only (their CPU time includes the time a thread waits at a
barrier).
"""
import math
import time

import numpy as np

import pympm
from pympm import bench
from pympm.geometry import rectangle
from verification.cases import INTERP_KINDS

from . import Timer, load

NS = (1000, 3000, 10000, 30000, 100000, 300000, 1000000)
#: The N x threads sweep times one interpolation of each kind of stencil
#: (4, 9 and 16 nodes), not all of pympm.grid.INTERPS: the cost of a step
#: follows the nodes a particle touches, and the sweep is the longest here.
INTERPS = INTERP_KINDS
THREADS = (1, 2)
REPEATS = 3
N_REPEATS = 2               # repeats per point of the N sweep
COST_REPEATS = 3            # repeats per point of the cost model
WARMUP = 3


def n_sweep(ns=NS, interps=INTERPS, threads=THREADS, steps=None, repeats=N_REPEATS, log=None):
    """Seconds per step of the bench scene for every N x interpolation x
    thread count (as ``run_bench``: WARMUP untimed steps, then ``steps``),
    plus the touched nodes of each scene (``timing()["active_nodes"]``).

    Each configuration is timed ``repeats`` times, the thread counts
    interleaved (1, 2, 1, 2, ...); the shortest wall time and the shortest
    CPU time are kept.

    Returns
    -------
    list of dict
        particles, nodes, interp, threads, steps, ``seconds`` / ``cpu_seconds``
        (shortest of the repeats), ``pups`` (wall clock), ``pups_cpu``,
        ``step_seconds`` (CPU time per step on one thread, wall clock on
        two), ``all_seconds`` (every repeat's wall clock), ``load``.
    ``steps`` None: a third of run_bench's default (about 0.5 s of work on an
    idle core, 5 to 333 steps), to bound the sweep's time when the second
    thread has to share its core with other jobs.
    """
    recs = []
    for interp in interps:
        for n in ns:
            k = steps or max(5, bench.default_steps(n, interp) // 3)
            wall, cpu = {t: [] for t in threads}, {t: [] for t in threads}
            nodes = count = None
            for _ in range(repeats):
                for t in threads:
                    sim = bench.bench_sim(n, interp, threads=t)
                    w, c = step_time(sim, k)
                    nodes, count = sim.timing()["active_nodes"], sim.n
                    wall[t].append(w * k)
                    cpu[t].append(c * k)
                    del sim
            for t in threads:
                w, c = min(wall[t]), min(cpu[t])
                r = {"interp": interp, "particles": count, "nodes": nodes, "threads": t,
                     "steps": k, "seconds": w, "cpu_seconds": c, "pups": count * k / w,
                     "pups_cpu": count * k / c, "step_seconds": (c if t == 1 else w) / k,
                     "all_seconds": wall[t], "repeats": repeats, "load": load()}
                recs.append(r)
                if log:
                    log(f"scaling {interp} N={count} threads={t}: {r['pups']:.3g} pups "
                        f"(CPU time: {r['pups_cpu']:.3g}; best of {repeats})")
    return recs


def step_time(sim, steps):
    """(wall-clock, process CPU) seconds per step of ``steps`` steps after
    WARMUP untimed ones."""
    sim.run(WARMUP, progress=False)
    c0, t0 = time.process_time(), time.perf_counter()
    sim.run(steps, progress=False)
    t1, c1 = time.perf_counter(), time.process_time()
    return (t1 - t0) / steps, (c1 - c0) / steps


def _steps_for(n, interp, budget=0.5, cap=200):
    """Steps for about ``budget`` seconds of work (5 to ``cap``: the bench
    block falls onto its base undamped, and with one point per cell MPM
    hats invert a particle after about 480 steps)."""
    return max(5, min(cap, int(round(budget * bench.EST_PUPS[interp] / max(n, 1)))))


def cost_model(ns=(10000, 100000, 300000), ppcs=(1, 2, 4), interps=("mpm", "ugimp"), budget=0.5,
               repeats=COST_REPEATS, log=None):
    """CPU seconds per step against particles and touched nodes (1 thread).

    Points per cell 1, 2, 4 change the particles per node 16-fold, so the
    two counts can be told apart.  Each point is the shortest of
    ``repeats`` timings (the whole set of points is run once per repeat, so
    a burst of load elsewhere hits one repeat of many points, not every
    repeat of one).  Fits t = a N_p + b N_nodes + c per interpolation
    (least squares, each point weighted by 1 / t so the residuals are
    relative).

    Returns
    -------
    dict
        ``points`` (records) and ``fits`` {interp: {a, b, c, max_rel_residual}}.
    """
    pts = {}
    for _ in range(repeats):
        for interp in interps:
            for n in ns:
                for ppc in ppcs:
                    sim = bench.bench_sim(n, interp, threads=1, ppc=ppc)
                    try:
                        w, t = step_time(sim, _steps_for(n, interp, budget))
                    except pympm.MpmError as exc:  # reported, left out of the fit
                        if log:
                            log(f"cost {interp} N={sim.n} ppc={ppc}: {type(exc).__name__}")
                        continue
                    nodes = sim.timing()["active_nodes"]
                    key = (interp, n, ppc)
                    p = pts.setdefault(key, {"interp": interp, "ppc": ppc, "particles": sim.n,
                                             "nodes": nodes, "all_seconds": [],
                                             "all_wall": []})
                    p["all_seconds"].append(t)
                    p["all_wall"].append(w)
                    p["step_seconds"] = min(p["all_seconds"])    # CPU time
                    p["step_wall"] = min(p["all_wall"])
                    p["load"] = load()
                    if log:
                        log(f"cost {interp} N={sim.n} ppc={ppc} nodes={nodes}: {t:.3g} s/step")
                    del sim
    pts = list(pts.values())
    fits = {}
    for interp in interps:
        P = [p for p in pts if p["interp"] == interp]
        A = np.array([[p["particles"], p["nodes"], 1.0] for p in P])
        y = np.array([p["step_seconds"] for p in P])
        w = 1.0 / y
        coef, *_ = np.linalg.lstsq(A * w[:, None], y * w, rcond=None)
        rel = (A @ coef - y) / y
        fits[interp] = {"a": float(coef[0]), "b": float(coef[1]), "c": float(coef[2]),
                        "max_rel_residual": float(np.max(np.abs(rel)))}
    return {"points": pts, "fits": fits}


def loglog_slope(records, interp, threads=1, nmin=10000):
    """Slope of log(seconds per step) against log N for N >= nmin (CPU time
    on one thread, wall clock on two: ``step_seconds``)."""
    R = [r for r in records if r["interp"] == interp and r["threads"] == threads
         and r["particles"] >= nmin]
    x = np.log([r["particles"] for r in R])
    y = np.log([r["step_seconds"] for r in R])
    return float(np.polyfit(x, y, 1)[0])


# ---------------------------------------------------------------- savings

def _pair(make_a, make_b, steps, repeats=REPEATS):
    """Interleaved timings of two simulations; returns dict with the shortest
    seconds per step of each and the per-pair ratios b / a."""
    wa, wb, ta, tb = [], [], [], []
    for _ in range(repeats):
        sa = make_a()
        w, c = step_time(sa, steps)
        wa.append(w)
        ta.append(c)
        sb = make_b()
        w, c = step_time(sb, steps)
        wb.append(w)
        tb.append(c)
    ratios = [b / a for a, b in zip(ta, tb)]
    return {"a": min(ta), "b": min(tb), "ratio": min(tb) / min(ta),
            "ratio_min": min(ratios), "ratio_max": max(ratios),
            "ratio_wall": min(wb) / min(wa), "n_a": sa.n, "n_b": sb.n}


# Mohr-Coulomb with the bench's elastic constants and a cohesion no stress
# of the bench block reaches: every point takes the yield test, none returns.
NEVER_YIELDS = pympm.MohrCoulomb(bench.E, bench.NU, bench.RHO, 1e12, 30.0, 0.0)


def _block_sim(n_cells, grid_cells, interp="ugimp", ppc=2, material=None, contact=None):
    """An n_cells x n_cells elastic block at the lower left of a grid of
    grid_cells x grid_cells cells (slip base), the bench material and h
    (``material`` replaces the material, ``contact`` is passed to the scene;
    the block is one body)."""
    h = bench.H
    mat = material or bench.MATERIALS["elastic"]
    grid = pympm.Grid((0.0, 0.0), h, grid_cells, grid_cells,
                      bc={"ymin": "slip", "xmin": "slip", "xmax": "slip"})
    sc = pympm.Scene(grid, interp=interp, dt=bench.COURANT * h / mat.wave_speed(),
                     gravity=(0.0, -9.81), threads=1, contact=contact)
    sc.add_particles(rectangle(h, 0.0, (1 + n_cells) * h, n_cells * h, h, ppc), mat)
    return sc.build(sort=True)


def savings(n=100000, log=None, quick=False):
    """The savings table: one row per skip the code makes, each a ratio of
    CPU seconds per step measured in this call (1 thread; the wall-clock
    ratio beside it).

    Returns
    -------
    list of dict
        ``row``, ``condition`` (what the code tests to skip), ``a``/``b``
        (the two configurations), seconds per step of each, ``speedup``
        (t_b / t_a: what the skip saves, > 1 is faster with the skip) and
        the per-pair spread.
    """
    rows = []
    reps = 1 if quick else REPEATS
    budget = 0.03 if quick else 1.0
    st = _steps_for(n, "ugimp", budget)

    def add(row, condition, a, b, res, note=""):
        rows.append({"row": row, "condition": condition, "a": a, "b": b,
                     "t_a": res["a"], "t_b": res["b"], "speedup": res["ratio"],
                     "n_a": res["n_a"], "n_b": res["n_b"], "speedup_wall": res["ratio_wall"],
                     "per_particle": res["ratio"] * res["n_a"] / res["n_b"],
                     "spread": [res["ratio_min"], res["ratio_max"]], "note": note,
                     "load": load()})
        if log:
            log(f"savings {row}: {b} / {a} = {res['ratio']:.3g}")

    # one body vs several
    for k in ((4,) if quick else (2, 4, 8)):
        res = _pair(lambda: bench.bench_sim(n, "ugimp", threads=1),
                    lambda: bench.bench_sim(n, "ugimp", threads=1, bodies=k), st, reps)
        add(f"one body vs {k} in contact",
            "contact off, or fewer than 2 bodies present: one shared nodal field, no "
            "per-body fields, normals or corrections (contact.c: ct->multi)",
            "1 body", f"{k} bodies (Contact, mu = 0.3)", res)
    cells = max(8, int(round(math.sqrt(n / 4))))       # ppc 2: 4 particles per cell
    st_small = _steps_for(cells * cells * 4, "ugimp", budget)
    # the condition itself: contact enabled but one body present
    res = _pair(lambda: _block_sim(cells, cells + 2),
                lambda: _block_sim(cells, cells + 2, contact=pympm.Contact(friction=0.3)),
                st_small, reps)
    add("contact off vs contact on with one body",
        "as above: with one body present ct->multi is 0 and the step is the "
        "single-field one", f"block of {cells}^2 cells, no Contact",
        "the same block, Contact(friction=0.3)", res,
        note="a ratio of 1 means the enabled contact costs nothing with one body")
    # elastic vs Mohr-Coulomb
    res = _pair(lambda: _block_sim(cells, cells + 2),
                lambda: _block_sim(cells, cells + 2, material=NEVER_YIELDS), st_small, reps)
    check = _block_sim(min(cells, 40), min(cells, 40) + 2, material=NEVER_YIELDS)
    check.run(st_small + WARMUP, progress=False)
    eps_p = float(np.max(np.abs(check.state[:, 0])))
    add("elastic vs Mohr-Coulomb that never yields",
        "material kind elastic (transfer.h: m->kind == MPM_MAT_ELASTIC): no yield test; "
        "a Mohr-Coulomb point below yield pays the trial stress through "
        "mpm_material_update and the yield test, no return",
        f"block of {cells}^2 cells, elastic",
        "the same block, Mohr-Coulomb with c = 1e12 Pa (same E, nu, rho)", res,
        note=f"largest plastic strain after {st_small + WARMUP} steps: {eps_p:.2g}")
    for mat in (("sand",) if quick else ("sand", "clay")):
        res = _pair(lambda: bench.bench_sim(n, "ugimp", threads=1),
                    lambda: bench.bench_sim(n, "ugimp", threads=1, material=mat), st, reps)
        census = bench.return_census(bench.bench_sim(min(n, 20000), "ugimp", threads=1,
                                                     material=mat), mat)
        add(f"elastic vs Mohr-Coulomb ({mat})",
            "material kind elastic (transfer.h: m->kind == MPM_MAT_ELASTIC): the trial "
            "stress is the update, in registers; any other kind goes through "
            "mpm_material_update (materials.h): the Mohr-Coulomb yield test at every "
            "point and the return where it fails",
            "elastic", f"Mohr-Coulomb {mat}", res,
            note=f"{100 * census['returned']:.0f} % of the {mat} points return each step")
    # a tenth of the grid vs all of it
    big = int(round(cells * math.sqrt(10)))
    res = _pair(lambda: _block_sim(cells, big), lambda: _block_sim(big - 4, big), st_small, reps)
    add("scene on 1/10 of its grid vs all of it",
        "only tiles of 8 x 8 nodes within reach of a particle are cleared, updated "
        "and walked (grid.c: mpm_grid_activate)",
        f"block of {cells}^2 cells in a {big}^2 grid",
        f"block of {big - 4}^2 cells filling the {big}^2 grid", res,
        note=f"the full scene has {(big - 4) ** 2 / cells ** 2:.1f}x the particles")
    res = _pair(lambda: _block_sim(cells, cells + 2), lambda: _block_sim(cells, big),
                st_small, reps)
    add("same block, grid fitted vs 10x larger",
        "as above: the empty 90 % of the larger grid is never touched",
        f"block of {cells}^2 cells in a {cells + 2}^2 grid",
        f"the same block in a {big}^2 grid", res,
        note="a ratio of 1 means the empty grid costs nothing")
    # uGIMP vs Gauss for undeformed points
    for g in (("gauss2",) if quick else ("gauss1", "gauss2", "gauss3", "gauss4")):
        res = _pair(lambda: bench.bench_sim(n, "ugimp", threads=1),
                    lambda: bench.bench_sim(n, g, threads=1), st, reps)
        add(f"uGIMP vs {g}",
            "uGIMP keeps the particle domain undeformed (F not used): its 9 weights are a "
            "tensor product of 3 + 3 analytic 1D weights with a fixed reach (interp.c: "
            "d->tp = 3, reach_lo/hi = 2/3); the Gauss scheme integrates over the deformed "
            f"domain with {4 * int(g[-1]) ** 2} stored entries and measures its reach every "
            "step.  Chosen per scene (Scene(interp=...)): the code does not switch a point "
            "to the analytic weights when it is undeformed",
            "ugimp", g, res, note=weights_note(g))
    return rows


def weights_note(gauss, samples=200, seed=1):
    """Largest difference of the merged nodal weights, uGIMP against ``gauss``,
    at F = I for random particle positions inside a cell (the two agree only
    where the Gauss rule integrates the hat functions exactly)."""
    rng = np.random.default_rng(seed)
    h = 1.0
    grid = pympm.Grid((0.0, 0.0), h, 8, 8)
    pos = 3.0 + rng.random((samples, 2))
    half = np.full((samples, 2), 0.25)
    a = pympm.interp_weights(grid, "ugimp", pos, half)
    b = pympm.interp_weights(grid, gauss, pos, half)

    def merged(w):
        out = np.zeros((samples, 11, 11))
        for p in range(samples):
            np.add.at(out[p], (w["node_i"][p], w["node_j"][p]), w["w"][p])
        return out
    d = float(np.max(np.abs(merged(a) - merged(b))))
    return f"max nodal weight difference at F = I, half-size h/4: {d:.2g}"


# ---------------------------------------------------------------- all

def run_all(quick=False, log=None):
    out, secs = {}, {}
    with Timer() as t:
        out["n_sweep"] = (n_sweep(ns=(1000, 3000), interps=("ugimp",), steps=10, repeats=1,
                                  log=log) if quick else n_sweep(log=log))
    secs["n_sweep"] = t.seconds
    with Timer() as t:
        out["cost"] = (cost_model(ns=(3000, 10000), ppcs=(1, 2), interps=("ugimp",), budget=0.03,
                                  repeats=1, log=log)
                       if quick else cost_model(log=log))
    secs["cost"] = t.seconds
    with Timer() as t:
        out["savings"] = savings(n=3000 if quick else 100000, log=log, quick=quick)
    secs["savings"] = t.seconds
    out["slopes"] = {i: loglog_slope(out["n_sweep"], i, 1, nmin=1000 if quick else 10000)
                     for i in sorted({r["interp"] for r in out["n_sweep"]})}
    out["slopes_2"] = {i: loglog_slope(out["n_sweep"], i, 2, nmin=1000 if quick else 10000)
                       for i in sorted({r["interp"] for r in out["n_sweep"]})}
    out["model_check"] = model_check(out["n_sweep"], out["cost"]["fits"])
    out["seconds"] = secs
    out["openmp"] = pympm.openmp()
    return out


def model_check(records, fits):
    """The cost model of :func:`cost_model` (fitted at 10^4 to 3 x 10^5
    particles) against the 1-thread points of the N sweep (10^3 to 10^6):
    measured / predicted seconds per step."""
    out = []
    for r in records:
        f = fits.get(r["interp"])
        if f is None or r["threads"] != 1:
            continue
        pred = f["a"] * r["particles"] + f["b"] * r["nodes"] + f["c"]
        out.append({"interp": r["interp"], "particles": r["particles"], "nodes": r["nodes"],
                    "measured": r["step_seconds"], "predicted": pred,
                    "ratio": r["step_seconds"] / pred if pred > 0 else None})
    return out
