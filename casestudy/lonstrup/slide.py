"""The Lønstrup slide run: trigger, slide, snapshots (seed paper, Section 3.3).

Procedure
---------
1. **Initial stress** (:func:`settle`): the elastic gravity state of
   :func:`scene.initial_stress` (gradual gravity, damping, kinetic below
   1e-6 x strain energy), clay and sand welded in one field.
2. **Switch** to the real materials (:func:`build`): a new scene from the
   settled positions, stresses and deformation gradients, with the
   Mohr-Coulomb clay (body 0) and sand (body 1) of the paper (Section 3.2),
   the sand with the dilation cut-off e0 = 0.5, e_max = 0.8, and
   multi-body frictional contact between them, clay-sand mu = 0.6 (paper,
   Section 3.2).  Bodies created by the cut-off take tan(phi) against their
   parent and the parent's friction against the others (core behaviour).
3. **Trigger**: the clay density is raised in the same step (the paper's
   "increasing the density of the clay", Section 4): the settled stress
   no longer balances the heavier clay.  The run is undamped, Delta t =
   0.002 s (paper, Section 3.3), until the sliding motion stops or at most
   ``t_end`` = 12 s (the paper's slide lasts about 9 s; the limit leaves
   room to see whether and when this one stops).

Stop criterion.  The slide has stopped when the clay's *sliding* kinetic
energy, 1/2 sum m |u|^2 with u the clay points' mean velocity over the last
``stop_window`` (0.5 s, i.e. displacement / 0.5 s), falls below
``stop_ratio`` (1 %) of its peak, after ``stop_after`` (1 s).  Not the
particle kinetic energy itself: after the clay has come to rest (its front
static to 0.1 m over several seconds) the undamped section keeps ringing
and the FLIP particle velocities keep a noise of about 0.6 m/s (median over
the clay), so the particle kinetic energy stays at about 6 % of its peak
(measured, 4 000 kg/m^3 to 13 s) and a ratio test on it never ends a run.
The windowed velocity averages the oscillation out.

Densities.  :func:`find_trigger` finds the smallest density that starts the
slide (criterion below); :func:`find_runout` the smallest at which the
clay reaches the beach by the paper's 5.8 s.  The slide run uses the
latter (``Params.clay_density``; the report sets it from the bisection).

Contact normals and hierarchy.  Every normal mode of the core but
"independent" follows the master-slave hierarchy: the master body takes the
outward normal of its own density gradient at a shared node and the slave
its negative (the paper's n2 = -n1).  The default (``Params.normals =
"colour"``, pympm's default) takes that gradient from the particle
positions smoothed by a radial kernel of 2.5 h (colour-function normals),
which does not see the grid orientation; the earlier setting, "hierarchy",
took the York et al. nodal mass gradient, exact on a grid-aligned face but
several degrees off on a tilted one (the interface here dips 8, 24 and 60
degrees).  Contact is detected where the bodies' particle domains touch
along the normal (``detect="domains"``; the earlier "velocity": wherever
both have mass at a node and approach), and a body with less than
``min_share`` (3 %) of a node's mass takes no part in contact there (the
earlier setting: 0; an intermediate default, 0.2, let isolated cut-off
sand points fall through the sand, README).  With the
default contact the runout bracket ends at ``runout_hi`` = 6000 kg/m^3,
not 8000: the 8000 kg/m^3 run fails (det F <= 0) before the clay reaches
the beach.  ``Params(normals="hierarchy", detect="velocity",
min_share=0.0)`` runs the earlier contact (README: old and new compared).
**Sand is the master** (``order=(1, 0)``): the
sand body is large and continuous across the whole interface, so its density
gradient is a well-resolved normal of the interface; the clay is a lens
that thins to a cell or two towards its upper end, where its own density
gradient points through the lens rather than along the interface normal.
The cut-off bodies rank after both.  The other choice (clay master) is run
as a sensitivity in the report.

Trigger bisection (:func:`find_trigger`).  Criterion: *the slide has
started* when the largest displacement of any clay point from the settled
state exceeds ``threshold`` (default one cell, h = 2.5 m) within
``T_short`` (default 3 s) of the density rise.  Bracket [1900, 8000]
kg/m^3 (the natural density, which stands, and a density at which the
slide runs on); bisection to ``tol`` (default 50 kg/m^3).

Performance note: on an otherwise idle 2-core machine the slide runs 1.4
times faster on 2 threads (200 steps: 0.172 s against 0.241 s); while
other jobs kept both cores busy, 2 threads ran 12 times slower than one
(1.96 s against 0.165 s: OpenMP threads waiting for a core at every
barrier), and again 4.3-5.5 times slower when one other process kept one
core busy (2 s of slide: 5.4 and 6.8 s against 1.25 s).  The case study
runs on one thread (``threads=1``) so that its run time does not depend on
what else the machine does.
"""
from dataclasses import dataclass, field, replace
import json
import pathlib
import time as _time

import numpy as np

import pympm

from . import geometry as geo
from . import scene as S

__all__ = ["Params", "Result", "settle", "build", "run", "find_trigger", "slid",
           "find_runout", "reached_beach",
           "QUICK", "PAPER_TIMES", "final_state", "evaluate", "contact"]

PAPER_TIMES = (0.0, 2.9, 5.8, 9.0)      # the paper's Fig. 4 snapshots [s]


@dataclass
class Params:
    """Slide-run parameters.  Paper values marked (paper, section)."""
    # settle_tol 1e-5 (scene default 1e-6): 3 400 instead of 3 960 settling steps; the settled
    # stress differs by 0.3 % (relative L2) and the K0 errors by < 0.001 (measured, README)
    scene: S.Params = field(default_factory=lambda: S.Params(threads=1, sand_e_max=0.8,
                                                             settle_tol=1e-5))
    settle_dt_factor: float = 2.0   # initial-stress time step / the slide's (see settle); None: 1
    clay_density: float = 4500.0    # density of the slide run [kg/m^3] (the report sets it from find_runout)
    mu: float = 0.6                 # clay-sand friction (paper, 3.2)
    order: tuple = (geo.SAND, geo.CLAY)   # contact hierarchy, master first (see module doc)
    # contact normals, detection and mass-share threshold (pympm.Contact; the pympm defaults).
    # The old setting, with which the earlier figures were measured (README):
    # normals="hierarchy", detect="velocity", min_share=0.0
    normals: str = "colour"         # radial-kernel colour-gradient normals from the particle positions
    detect: str = "domains"         # contact only where the bodies' particle domains touch
    min_share: float = 0.03         # a body with < 3 % of a node's mass takes no part in contact there
    t_end: float = 12.0             # [s] limit (paper, 3.3: the slide lasts about 9 s); the stop criterion ends it
    sample_every: int = 25          # history and stop-test interval [steps] (0.05 s; the callback costs ~4 %, at 10 steps ~10 %)
    snap_every: float = 0.5         # regular HDF5 snapshots [s], plus PAPER_TIMES
    stop_ratio: float = 1e-2        # stop once the clay's sliding kinetic energy < stop_ratio x its peak
    stop_window: float = 0.5        # [s] the sliding velocity is the clay displacement over this window
    stop_after: float = 1.0         # [s]
    # trigger bisection
    T_short: float = 3.0            # [s]
    threshold: float = None         # [m]; None: one cell h
    bracket: tuple = (1900.0, 8000.0)   # [kg/m^3]
    tol: float = 50.0               # [kg/m^3]
    # runout bisection (find_runout): the clay front reaches the beach by T_beach
    T_beach: float = 5.8            # [s] (paper, 3.3 and Fig. 4: clay and sand interact on the beach at 5.8 s)
    runout_tol: float = 100.0       # [kg/m^3]
    # high end of the runout bracket [kg/m^3]; None: bracket[1].  Not 8000: with the default
    # contact the 8000 run fails (det F <= 0 in the sand at 2.95 s) and 7000 loses a point off
    # the grid at 5.5 s, both before the beach; 6000 runs (measured, README)
    runout_hi: float = 6000.0


def QUICK(p=None):
    """Quick mode (PYMPM_QUICK=1): the coarse grid (40 x 16 cells, 2 x 2
    points) and a 3 s slide; bisection to 400 kg/m^3 over 1.5 s runs with
    a 1 m threshold."""
    p = p or Params()
    return replace(p, scene=S.coarse(p.scene), t_end=6.0, T_short=1.5, tol=400.0,
                   snap_every=0.5, threshold=1.0, T_beach=5.8, runout_tol=1000.0)


@dataclass
class Result:
    """A slide run."""
    params: Params
    clay_density: float
    built: S.Built
    settled_pos: np.ndarray         # (n, 2) settled positions [m]
    history: dict                   # t, kinetic, strain, gravity, disp_max, disp_clay, n_bodies, n_cut
    snaps: dict                     # time -> dict(pos, vel, body, eps_p, cut, e, stress)
    output: str                     # HDF5 path or ""
    steps: int
    stopped: str                    # "t_end", "kinetic" or the failure
    failure: str
    wall: float                     # [s]
    wall_output: float              # of which writing HDF5 [s]
    contact: dict = field(default_factory=dict)
    J0: np.ndarray = None           # (n,) det F of the settled state [-]
    mass0: np.ndarray = None        # (n,) point masses at the start of the run [kg/m]


def settle(p=None):
    """The elastic initial-stress state of :func:`scene.initial_stress` (raises on failure).

    The quasi-static stage runs at ``p.settle_dt_factor`` (2) times the
    slide's time step (0.004 s at the paper's 0.002 s: Courant number 0.72
    for the elastic P-wave at h / 3; the factor keeps that number when the
    cells are halved) with the same ramp time (1 s) and criterion; the
    settled state is an equilibrium, not a trajectory.  Measured on the full
    section: 1 510 steps against 3 400 at 0.002 s, settled stresses within
    0.36 % (relative L2) and positions within 8 mm of the 0.002-s state, K0
    errors within 0.002 (README).
    """
    p = p or Params()
    f = 1.0 if p.settle_dt_factor is None else float(p.settle_dt_factor)
    sp = replace(p.scene, dt=p.scene.dt * f)
    st = S.initial_stress(sp, elastic=True)
    if st.failure or not st.settled:
        raise RuntimeError(f"initial stress did not settle: {st.failure or st.ratio}")
    return st


def contact(p):
    """The clay-sand ``pympm.Contact`` of the slide: friction ``p.mu``,
    hierarchy ``p.order``, and ``p.normals``, ``p.detect``, ``p.min_share``."""
    return pympm.Contact(pairs={(geo.CLAY, geo.SAND): p.mu}, order=list(p.order),
                         normals=p.normals, detect=p.detect, min_share=p.min_share)


def build(settled, p=None, clay_density=None):
    """The slide scene: settled state, Mohr-Coulomb materials, contact,
    clay density ``clay_density`` (default ``p.clay_density``)."""
    p = p or Params()
    rho = p.clay_density if clay_density is None else float(clay_density)
    sp = replace(p.scene, clay_density=rho)
    return S.build(sp, elastic=False, section=settled.built.section, pos=settled.pos,
                   stress=settled.stress, F=settled.F, contact=contact(p))


def _snap(sim):
    return {"pos": np.array(sim.pos), "vel": np.array(sim.vel),
            "body": np.array(sim.body).copy(), "eps_p": np.array(sim.state[:, 0]).copy(),
            "cut": np.array(sim.state[:, 2]).copy(), "e": sim.void_ratio(),
            "stress": np.array(sim.stress), "time": sim.time}


def run(settled, p=None, clay_density=None, t_end=None, output=None, keep=None, stop=True):
    """Run the slide from the settled state.

    Parameters
    ----------
    settled : scene.Settled
    p : Params
    clay_density : float, optional
        Default ``p.clay_density``.
    t_end : float, optional
        Default ``p.t_end`` [s].
    output : path, optional
        HDF5 file (XDMF sidecar beside it): snapshots at every
        ``p.snap_every`` seconds and at the paper's 0, 2.9, 5.8, 9.0 s, the
        last state, and the energy history under ``/history``.
    keep : sequence of float, optional
        Times [s] whose particle state is kept in memory (``Result.snaps``)
        besides t = 0 and the end; default the paper's times.
    stop : bool
        Apply the kinetic-energy stop criterion.

    A pympm error (particle leaving the grid, det F <= 0, ...) does not
    raise: it ends the run and is recorded in ``failure`` (the HDF5 file
    keeps the last state with the error's name as its status).
    """
    p = p or Params()
    t_end = p.t_end if t_end is None else float(t_end)
    dt = p.scene.dt
    b = build(settled, p, clay_density)
    sim = b.sim
    mass0 = np.array(sim.mass).copy()
    F0 = settled.F
    J0 = F0[:, 0] * F0[:, 3] - F0[:, 1] * F0[:, 2]
    clay = b.material == geo.CLAY
    pos0 = settled.pos
    n_steps = int(round(t_end / dt))
    every = max(1, int(p.sample_every))
    snap_steps = set(int(round(t / dt)) for t in np.arange(0.0, t_end + 1e-9, p.snap_every))
    snap_steps |= {int(round(t / dt)) for t in PAPER_TIMES if t <= t_end + 1e-9}
    snap_steps.add(n_steps)
    keep_steps = set(int(round(t / dt)) for t in (PAPER_TIMES if keep is None else keep)
                     if t <= t_end + 1e-9)
    keep_steps |= {0, n_steps}
    # snapshot steps must fall on sampling steps
    if any(s % every for s in snap_steps | keep_steps):
        every = int(np.gcd.reduce(np.array(sorted(snap_steps | keep_steps | {every}))))
    H = {k: [] for k in ("t", "kinetic", "strain", "gravity", "disp_max", "disp_clay",
                         "n_bodies", "n_cut", "clay_front", "slide_kinetic")}
    mclay = mass0[clay]
    lag = max(1, int(round(p.stop_window / (every * dt))))   # samples per stop window
    back = []                                                # clay positions of the last window
    snaps = {}
    writer = pympm.io.RunWriter(output, sim) if output else None
    w_out = [0.0]
    peak = [0.0]
    why = ["t_end"]

    def sample(s, step, t):
        e = s.energy()
        d = np.linalg.norm(s.pos - pos0, axis=1)
        H["t"].append(t)
        H["kinetic"].append(e["kinetic"])
        H["strain"].append(e["strain"])
        H["gravity"].append(e["gravity"])
        H["disp_max"].append(float(d.max()))
        H["disp_clay"].append(float(d[clay].max()) if clay.any() else 0.0)
        H["n_bodies"].append(len(np.unique(s.body)))
        H["n_cut"].append(int((s.state[:, 2] > 0).sum()))
        xc = s.pos[clay]
        H["clay_front"].append(float(np.percentile(xc[:, 0], 1)) if clay.any() else float("nan"))
        back.append(xc)
        if len(back) > lag:
            u = (xc - back.pop(0)) / (lag * every * dt)      # mean velocity over the window
            ks = 0.5 * float(np.sum(mclay * (u[:, 0] ** 2 + u[:, 1] ** 2)))
        else:
            ks = float("nan")
        H["slide_kinetic"].append(ks)
        k = s.step
        if k in keep_steps:
            snaps[round(t, 6)] = _snap(s)
        if writer is not None and k in snap_steps:
            w = _time.perf_counter()
            writer.write(s)
            w_out[0] += _time.perf_counter() - w
        if ks == ks:
            peak[0] = max(peak[0], ks)
        if stop and t >= p.stop_after and ks < p.stop_ratio * peak[0]:
            why[0] = "kinetic"
            return True
        return False

    failure = ""
    w0 = _time.perf_counter()
    sample(sim, 0, 0.0)
    try:
        sim.run(n_steps, every=every, callback=sample)
    except pympm.MpmError as exc:
        failure = f"{type(exc).__name__}: {exc}"
        why[0] = failure
    if sim.step not in keep_steps or failure or why[0] == "kinetic":
        snaps[round(sim.time, 6)] = _snap(sim)
    if writer is not None:
        w = _time.perf_counter()
        if writer.last_step != sim.step:
            writer.write(sim, status="ok" if not failure else failure.split(":")[0])
        writer.close()
        w_out[0] += _time.perf_counter() - w
    wall = _time.perf_counter() - w0
    hist = {k: np.asarray(v) for k, v in H.items()}
    if output:
        import h5py
        with h5py.File(output, "a") as f:
            g = f.create_group("history")
            for k, v in hist.items():
                g.create_dataset(k, data=v)
            g.attrs["clay_density"] = b.params.clay_density
            g.attrs["stopped"] = why[0]
            g.attrs["params"] = json.dumps({"mu": p.mu, "order": list(p.order),
                                            "normals": p.normals, "detect": p.detect,
                                            "min_share": p.min_share, "t_end": t_end,
                                            "stop_ratio": p.stop_ratio,
                                            "stop_window": p.stop_window}, sort_keys=True)
    return Result(p, b.params.clay_density, b, pos0, hist, snaps, str(output or ""),
                  sim.step, why[0], failure, wall, w_out[0], sim.contact_stats(), J0, mass0)


def threshold(p):
    return p.scene.geometry.h if p.threshold is None else float(p.threshold)


def slid(r, p):
    """The bisection's criterion: the largest clay displacement within the
    run exceeds :func:`threshold` (a failed run counts as slid only if it
    had already passed the threshold)."""
    return bool(r.history["disp_clay"].max() > threshold(p))


def find_trigger(settled, p=None, log=None, allow_low=False):
    """Smallest clay density that starts the slide, by bisection.

    Each trial is a run of ``p.T_short`` seconds from the settled state at
    the trial density; criterion :func:`slid`.  The bracket ``p.bracket``
    is checked first (the low end must stand, the high end slide).  If the
    low end already slides, this raises, or with ``allow_low`` returns that
    end as the density with ``met_at_low_end`` True (the trigger is then at
    or below it; with ``min_share`` 0.2, an earlier default, the natural
    1900 kg/m^3 slid, README).

    Returns
    -------
    dict
        ``density`` (the upper end of the final bracket: the smallest
        density tested that slides), ``bracket`` (final), ``trials`` list of
        (density, largest clay displacement [m], slid, seconds), ``wall``,
        ``met_at_low_end``.
    """
    p = p or Params()

    def trial(rho):
        r = run(settled, p, rho, t_end=p.T_short, stop=False)
        d = float(r.history["disp_clay"].max())
        ok = slid(r, p)
        msg = (f"largest clay displacement {d:6.3f} m in {p.T_short:g} s -> "
               f"{'slides' if ok else 'stands'}")
        return ok, d, r, msg

    return _search(trial, *map(float, p.bracket), p.tol, "find_trigger", "slides",
                   f"largest clay displacement > {threshold(p):g} m within {p.T_short:g} s", log,
                   allow_low)


def _search(trial, lo, hi, tol, name, what, criterion, log=None, allow_low=False):
    """Bisect the density bracket [lo, hi] until hi - lo <= tol, both ends
    checked first.  trial(rho) -> (passes, measured value, run, log text),
    True above the threshold.  Returns the dict of find_trigger.  If the
    low end already passes: raise, or with ``allow_low`` return it as the
    density (``met_at_low_end`` True, ``bracket`` (nan, lo))."""
    w0 = _time.perf_counter()
    trials = []

    def test(rho):
        ok, value, r, msg = trial(rho)
        trials.append((float(rho), value, ok, r.wall))
        if log:
            log(f"  rho = {rho:7.1f} kg/m^3: {msg}" + (f" ({r.failure})" if r.failure else ""))
        return ok

    if test(lo):
        if allow_low:
            return {"density": lo, "bracket": (float("nan"), lo), "trials": trials,
                    "wall": _time.perf_counter() - w0, "criterion": criterion, "tol": tol,
                    "met_at_low_end": True}
        raise RuntimeError(f"{name}: at the low end {lo} of the bracket the criterion "
                           f"is already met ({what})")
    if not test(hi):
        raise RuntimeError(f"{name}: at the high end {hi} of the bracket the criterion "
                           f"is not met ({what})")
    while hi - lo > tol:
        mid = 0.5 * (lo + hi)
        lo, hi = (lo, mid) if test(mid) else (mid, hi)
    return {"density": hi, "bracket": (lo, hi), "trials": trials,
            "wall": _time.perf_counter() - w0, "criterion": criterion, "tol": tol,
            "met_at_low_end": False}


def reached_beach(r, p):
    """The runout bisection's criterion: the clay front (1st percentile of
    the clay x) has passed the toe of the slope (the first point of the
    pre-slide profile, x = 90 m) within the run."""
    g = r.built.section.params
    x_toe = float(geo.read_profile(g.profile_csv or geo.DATA / "pre_slide_profile.csv")[0, 0])
    return bool(np.nanmin(r.history["clay_front"]) < x_toe)


def find_runout(settled, p=None, lo=None, log=None, hi=None):
    """Smallest clay density at which the slide reaches the beach by ``p.T_beach``.

    Each trial is a run of ``p.T_beach`` seconds (the paper's 5.8 s, when
    its clay and sand interact on the beach) from the settled state;
    criterion :func:`reached_beach`.  Bracket [``lo`` (default the low end
    of ``p.bracket``), ``hi`` (default ``p.runout_hi``, or if that is None
    the high end of ``p.bracket``)], both ends checked first; bisection to
    ``p.runout_tol``.

    Returns
    -------
    dict
        as :func:`find_trigger`; trials are (density, clay front at the end
        of the trial [m], reached, seconds).
    """
    p = p or Params()

    def trial(rho):
        r = run(settled, p, rho, t_end=p.T_beach, stop=False)
        front = float(np.nanmin(r.history["clay_front"]))
        ok = reached_beach(r, p)
        msg = (f"clay front (1st percentile) {front:6.1f} m by {p.T_beach:g} s -> "
               f"{'on the beach' if ok else 'not on the beach'}")
        return ok, front, r, msg

    if hi is None:
        hi = p.bracket[1] if p.runout_hi is None else p.runout_hi
    return _search(trial, float(p.bracket[0] if lo is None else lo), float(hi),
                   p.runout_tol, "find_runout", "reaches the beach",
                   f"clay front (1st percentile) seaward of the toe by {p.T_beach:g} s", log)


def final_state(r):
    """Positions, areas and masses of the last state of a run."""
    t = max(r.snaps)
    s = r.snaps[t]
    sim = r.built.sim
    F = np.array(sim.F)
    J = F[:, 0] * F[:, 3] - F[:, 1] * F[:, 2]
    vol0 = np.array(sim.vol0)
    return {"time": t, "pos": s["pos"], "vol": vol0 * J, "vol0": vol0,
            "mass": np.array(sim.mass), "material": r.built.material, "snap": s}


def evaluate(r, tol=0.5):
    """Final and initial (t = 0, settled) surfaces, one column per cell,
    and :func:`post.metrics` of the final state."""
    from . import post
    sec = r.built.section
    p = sec.params
    fs = final_state(r)
    surf = post.surface_from_points(fs["pos"], fs["vol"], p.x_left, p.x_right, p.h)
    s0 = r.snaps[min(r.snaps)]
    init = post.surface_from_points(s0["pos"], fs["vol0"] * r.J0, p.x_left, p.x_right, p.h)
    pre = geo.read_profile(p.profile_csv or geo.DATA / "pre_slide_profile.csv")
    m = post.metrics(surf, init, pre, sec.survey, sec, fs["pos"], fs["material"], fs["vol"],
                     fs["vol0"] * r.J0, fs["mass"], r.mass0, tol)
    clay = fs["material"] == geo.CLAY
    m["clay_front_initial_min"], m["clay_front_initial_p1"] = post.clay_front(s0["pos"],
                                                                              fs["material"])
    m["clay_back_initial"] = float(s0["pos"][clay, 0].max()) if clay.any() else float("nan")
    m["clay_back"] = float(fs["pos"][clay, 0].max()) if clay.any() else float("nan")
    return {"surface": surf, "initial": init, "metrics": m, "final": fs}
