"""Run time against error: the verification cases over resolution,
interpolation and update scheme.

Every run is one call of the case's public ``run(Params(...))`` and
``error(result)`` (``verification/cases``); its wall time is measured here
around the whole call (scene set-up, build and time loop: what a user
waits for), and the process CPU time beside it (``cpu``: on the one thread
most of these runs use, the time the run had a core, which other jobs on
the machine change much less than the wall clock).  Runs shorter than ``REPEAT_BELOW`` seconds are repeated up to
``REPEATS`` times and the shortest wall time kept (the code is
deterministic, so the error is the same each time; the repeats only damp
the noise of the shared machine).

The configuration grid per case (``GRIDS``) is cut to keep the full sweep
within its share of the ``make bench`` budget: the cheap 1D bar gets the
full product of resolution x points per cell x interpolation x scheme
(except gauss3/gauss4 with 3 points per cell at the finest grid); the
column, incline, footing and disks (2D, settling, long loading or contact
runs) fewer resolutions, and the slow Gauss schemes and variants only where
they can matter.  What is left out is listed in ``GRIDS`` and reported with
the results.

Schemes: USF, USL and MUSL with FLIP velocities, and USF with a PIC
fraction (``PIC``) for the cases that take one (bar, footing).  The footing
always runs with its own small PIC fraction (0.01, part of its set-up).
The disk collision also sweeps its contact variant (``DISK_VARIANTS``), the
footing its F-bar variant ("fbar": the solver key of that name).

A run that stops with a pympm error is a record with ``failure`` set and
no error; such records (and columns that did not settle) are never on a
Pareto front or in a target table.
"""
from dataclasses import replace
import itertools
import math
import time

import pympm
from pympm.grid import INTERPS
from verification.cases import INTERP_KINDS, bar, column, disks, footing, incline

from . import Timer, cheapest, load, pareto_front

PIC = 0.05                   # PIC fraction of the "usf+pic" variant [-]
TARGETS = (0.1, 0.01, 0.001)
REPEATS = 3
REPEAT_BELOW = 0.2           # s


def _schemes(pic=True):
    s = [("usf", 0.0), ("usl", 0.0), ("musl", 0.0)]
    return s + [("usf", PIC)] if pic else s


def scheme_label(scheme, pic):
    return scheme if not pic else f"{scheme}+pic{pic:g}"


# --------------------------------------------------------------- case adapters
# Each adapter: params(res, ppc, interp, scheme, pic) -> Params,
# measure(result) -> (particles, steps, error, failure), resolution name.

def _bar_params(res, ppc, interp, scheme, pic):
    return replace(bar.Params(), nx=res, ppc=ppc, interp=interp, scheme=scheme, pic=pic)


def _bar_measure(r):
    return len(r.X), r.steps, bar.error(r), ""


def _column_params(res, ppc, interp, scheme, pic):
    assert pic == 0.0
    return replace(column.Params(), ny=res, ppc=ppc, interp=interp, scheme=scheme)


def _column_measure(r):
    fail = r.failure or ("" if r.settled else "not settled")
    return len(r.Y), r.steps, column.error(r), fail


def _incline_params(res, ppc, interp, scheme, pic):
    assert pic == 0.0
    return replace(incline.Params(), h=res, ppc=ppc, interp=interp, scheme=scheme)


def _incline_measure(r):
    return r.n, r.steps, incline.error(r), ""


def _footing_params(res, ppc, interp, scheme, pic, variant=""):
    """``variant`` "fbar": with F-bar (the solver key), else without."""
    p = footing.Params()
    return replace(p, n=res, ppc=ppc, interp=interp, scheme=scheme,
                   pic=pic if pic else p.pic, threads=1, fbar=variant == "fbar")


def _footing_measure(r):
    return r.n_particles, r.steps, footing.error(r), r.failure


# The disk collision's contact variants: the default contact (colour
# normals, detection from the particle domains); the paper's algorithm (York
# normals, the velocity test alone, every body at every node); the same with
# the centroid displacement test of one cell; one shared nodal field.
_SEED = dict(contact=True, normals="hierarchy", detect="velocity", min_share=0.0)
DISK_VARIANTS = {"domains": dict(contact=True), "velocity": dict(_SEED, gap=0.0),
                 "gap1": dict(_SEED, gap=1.0), "1field": dict(contact=False)}
DISK_EVERY = 100             # history samples every 100 steps (35 per run)


def _disks_params(res, ppc, interp, scheme, pic, variant="domains"):
    return replace(disks.Params(), h=res, ppc=ppc, interp=interp, scheme=scheme, pic=pic,
                   every=DISK_EVERY, snapshots=(), raise_errors=True,
                   **DISK_VARIANTS[variant])


def _disks_measure(r):
    """Error: |1 - E_end / E_0| of kinetic + strain energy (an elastic
    collision conserves it, REFERENCES.md section 1); the rebound ratio
    (1 for rigid disks) and the dip of the total energy during the
    collision beside it."""
    steps = int(round(r.t[-1] / r.params.dt))
    extra = {"rebound": disks.rebound_ratio(r), "energy_loss": disks.energy_loss(r),
             "energy_dip": disks.energy_dip(r),
             "rebound_error": abs(1.0 - disks.rebound_ratio(r)),
             "separated": math.isfinite(disks.separation_time(r))}
    return r.n, steps, abs(disks.energy_loss(r)), r.failure, extra


CASES = {
    # name: (module, params, measure, resolution label, what the error is)
    "bar": (bar, _bar_params, _bar_measure, "nx",
            "RMS relative L2 velocity error over one period"),
    "column": (column, _column_params, _column_measure, "ny",
               "relative L2 error of the settled sigma_yy"),
    "incline": (incline, _incline_params, _incline_measure, "h",
                "relative error of the block's slide after 0.5 s"),
    "footing": (footing, _footing_params, _footing_measure, "n",
                "relative error of the limit load against (2 + pi) c"),
    "disks": (disks, _disks_params, _disks_measure, "h",
              "|1 - E_end / E_0| of kinetic + strain energy (elastic: 0)"),
}

# The configuration grids: list of (resolutions, ppcs, interps, schemes).
GRIDS = {
    # gauss3/gauss4 with 3 points per cell at 256 cells: 75 s of the bar's
    # 210 s (measured under load 3), dominated by the cheaper schemes
    "bar": [((8, 16, 32, 64, 128), (1, 2, 3), INTERPS, _schemes()),
            ((256,), (1, 2, 3), tuple(i for i in INTERPS if i not in ("gauss3", "gauss4")),
             _schemes()),
            ((256,), (1, 2), ("gauss3", "gauss4"), _schemes())],
    "column": [((16, 32, 64), (2,), INTERPS, _schemes(pic=False)),
               ((16, 32, 64), (1, 3), INTERP_KINDS, _schemes(pic=False)[:1]),
               ((128,), (2,), ("mpm", "ugimp", "gauss1", "bspline2", "bspline3"),
                _schemes(pic=False)[:1])],
    # h = 0.0125 (uGIMP, MUSL) took 242 s under load 5 and gave 0.0031, more
    # than every coarser run: the slide error does not converge in h here
    "incline": [((0.1, 0.05, 0.025), (2,), ("mpm", "ugimp", "gauss1", "gauss2", "bspline2",
                                            "bspline3"),
                 [("usf", 0.0), ("musl", 0.0)])],
    # n = 16 costs 8 times n = 8 (4x the particles, 2x the steps): uGIMP
    # only, the most accurate scheme at n = 8; n = 32 (about 10 min) is
    # beyond the budget
    "footing": [((4, 8), (2,), ("mpm", "ugimp", "gauss1", "gauss2", "bspline2", "bspline3"),
                 [("usf", 0.0), ("musl", 0.0)]),
                ((16,), (2,), ("ugimp",), [("musl", 0.0)]),
                # F-bar (the "fbar" variant): the schemes it can help, at
                # the same resolutions
                ((4, 8), (2,), ("mpm", "ugimp", "gauss2"), [("usf", 0.0), ("musl", 0.0)],
                 ("fbar",)),
                ((16,), (2,), ("ugimp",), [("usf", 0.0), ("musl", 0.0)], ("fbar",))],
    # gauss1 is MPM bit for bit; h = 0.00625 only with the displacement test
    # (every run without it fails from h = 0.025 on)
    "disks": [((0.05, 0.025, 0.0125), (2,), INTERP_KINDS, _schemes(pic=False),
               ("domains", "velocity", "gap1")),
              ((0.00625,), (2,), ("ugimp", "gauss2"), _schemes(pic=False)[:1], ("gap1",)),
              ((0.05, 0.025), (2,), ("mpm", "ugimp"), _schemes(pic=False)[:1], ("1field",))],
}
QUICK_GRIDS = {
    "bar": [((8, 16), (2,), INTERP_KINDS, [("usf", 0.0), ("musl", 0.0)])],
    "column": [((16,), (2,), ("ugimp",), [("usf", 0.0)])],
    "incline": [],
    "footing": [],
    "disks": [((0.05,), (2,), ("ugimp",), [("usf", 0.0)], ("domains", "velocity", "gap1"))],
}


def configurations(case, quick=False):
    """The (res, ppc, interp, scheme, pic, variant) tuples of ``case``'s sweep
    (``variant`` is "" except for the disks' contact variants)."""
    grids = (QUICK_GRIDS if quick else GRIDS)[case]
    out = []
    for g in grids:
        ress, ppcs, interps, schemes = g[:4]
        variants = g[4] if len(g) > 4 else ("",)
        for res, ppc, interp, (scheme, pic), var in itertools.product(ress, ppcs, interps,
                                                                        schemes, variants):
            out.append((res, ppc, interp, scheme, pic, var))
    return out


def label(scheme, pic, variant=""):
    """The scheme column of the tables: update scheme, PIC fraction, variant."""
    return scheme_label(scheme, pic) + (f"/{variant}" if variant else "")


def run_one(case, res, ppc, interp, scheme, pic=0.0, variant=""):
    """One run of ``case``: a record (dict) of the configuration, wall time [s],
    particles, steps, particle-steps per second and error.

    A pympm error (an unstable or failed run) gives a record with ``error``
    None and ``failure`` naming the error class: never a result."""
    mod, params, measure, res_name, _ = CASES[case]
    p = params(res, ppc, interp, scheme, pic, variant) if variant else \
        params(res, ppc, interp, scheme, pic)
    walls, cpus = [], []
    for _ in range(REPEATS):
        c0 = time.process_time()
        with Timer() as t:
            try:
                r = mod.run(p)
            except pympm.MpmError as exc:  # bar, incline and disks (raise_errors) do not catch
                r = exc
        cpus.append(time.process_time() - c0)
        walls.append(t.seconds)
        if t.seconds >= REPEAT_BELOW or isinstance(r, Exception):
            break
    extra = {}
    if isinstance(r, Exception):
        n, steps, err, fail = 0, getattr(r, "step", 0) or 0, math.inf, \
            f"{type(r).__name__}: {r}"[:300]
    else:
        n, steps, err, fail, *more = measure(r)
        extra = more[0] if more else {}
    wall = min(walls)
    err = float(err)
    rec = {"case": case, "res_name": res_name, "res": res, "ppc": ppc, "interp": interp,
           "scheme": label(scheme, pic, variant), "pic": pic, "variant": variant,
           "particles": int(n), "steps": int(steps), "wall": wall, "cpu": min(cpus),
           "repeats": len(walls),
           "pups": n * steps / wall if wall > 0 else math.inf,
           "error": err if math.isfinite(err) else None, "failure": fail}
    rec.update(extra)
    return rec


def usable(records):
    """The records that are results: a finite error and no failure (a run
    that failed, or a column that did not settle, is shown but never picked)."""
    return [r for r in records if r["error"] is not None and not r["failure"]]


def sweep(case, quick=False, log=None):
    """All configurations of ``case`` (see ``GRIDS``): list of records."""
    recs = []
    for cfg in configurations(case, quick):
        rec = run_one(case, *cfg)
        rec["load"] = load()
        recs.append(rec)
        if log:
            log(f"{case} {rec['res_name']}={rec['res']} ppc={rec['ppc']} {rec['interp']} "
                f"{rec['scheme']}: error {rec['error']}, {rec['wall']:.3g} s")
    return recs


def table(records, targets=TARGETS, y="error"):
    """The cheapest configuration per case for each target error.

    Returns
    -------
    list of dict
        {case, target, reached, config..., wall, error}.  Where no run of the
        sweep reached the target, ``reached`` is False and ``best_*`` give
        the smallest error the sweep did reach, its configuration and wall
        time.  Only :func:`usable` records count.
    """
    keys = ("res_name", "res", "ppc", "interp", "scheme", "wall", "cpu", "error", "particles",
            "steps")
    rows = []
    for case in sorted({r["case"] for r in records}):
        recs = [r for r in usable([r for r in records if r["case"] == case])
                if r.get(y) is not None]
        best = min(recs, key=lambda r: r[y]) if recs else None
        for tgt, r in cheapest(recs, targets, y=y):
            row = {"case": case, "target": tgt, "reached": r is not None, "runs": len(recs)}
            if r is not None:
                row.update({k: r.get(k) for k in keys})
                row["error"] = r[y]
            elif best is not None:
                row.update({"best_" + k: best.get(k) for k in keys})
                row["best_error"] = best[y]
            rows.append(row)
    return rows


def fronts(records):
    """{case: Pareto front of the usable records (sorted by wall time)}."""
    return {case: pareto_front(usable([r for r in records if r["case"] == case]))
            for case in sorted({r["case"] for r in records})}


def run_all(quick=False, cases=tuple(CASES), log=None):
    """The sweep of every case: {"records", "table", "fronts", "seconds" per case}."""
    recs, secs = [], {}
    for case in cases:
        with Timer() as t:
            recs += sweep(case, quick, log)
        secs[case] = t.seconds
    return {"records": recs, "table": table(recs),
            # the disks measured by their rebound instead: |1 - rebound ratio|
            "table_rebound": table([r for r in recs if r["case"] == "disks"],
                                   y="rebound_error"),
            "fronts": {c: [recs.index(r) for r in f] for c, f in fronts(recs).items()},
            "seconds": secs,
            "errors": {c: CASES[c][4] for c in cases},
            "grids": {c: [[list(g[0]), list(g[1]), list(g[2]),
                           [scheme_label(*s) for s in g[3]]] + ([list(g[4])] if len(g) > 4 else [])
                          for g in (QUICK_GRIDS if quick else GRIDS)[c]] for c in cases}}
