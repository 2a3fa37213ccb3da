# ---
# jupyter:
#   jupytext:
#     text_representation:
#       extension: .py
#       format_name: percent
# ---

# %% [markdown]
# # Benchmarks: run time against error, stability, scaling
#
# This notebook renders the results of `python -m benchmarks` (run by
# `make bench`; the data are in `docs/benchmarks.json`, or the file named by
# `BENCH_JSON`).  Everything was measured on a 2-core machine shared with
# other jobs: wall times carry that noise, every ratio quoted below is taken
# between runs of the same sweep, and the load average is recorded with
# each run.
#
# * **Run time against error**: the verification cases (vibrating bar,
#   column under self-weight, block on an incline, strip footing, disk
#   collision) swept over
#   resolution, points per cell, interpolation (MPM, uGIMP, Gauss n = 1..4)
#   and update scheme (USF, USL, MUSL, USF with a PIC fraction).  The wall
#   time is that of the whole `run(Params)` call.
# * **Stability**: the largest stable Courant number C = dt c / h per
#   interpolation and points per cell, a stiffness contrast between two
#   bodies in contact, large deformation, and the automatic time step.
# * **Scaling**: particle-steps per second against N and threads, a cost
#   model in particles and touched nodes, and what skipping saves.

# %%
import json
import os

import matplotlib
import matplotlib.pyplot as plt
import numpy as np

import benchmarks
from benchmarks import accuracy, pareto_front

matplotlib.rcParams["figure.dpi"] = 90
ROOT = os.path.dirname(os.path.dirname(os.path.abspath(benchmarks.__file__)))
PATH = os.environ.get("BENCH_JSON", os.path.join(ROOT, "docs", "benchmarks.json"))
with open(PATH) as f:
    D = json.load(f)
meta = D["meta"]
print(f"results of {meta['date']} (git {meta['git']}), quick={meta['quick']}, "
      f"{meta['cpus']} CPUs, load {meta['load_start']:.2f} -> {meta['load_end']:.2f}")
for part, s in meta["seconds"].items():
    print(f"  {part:10s} {s:7.1f} s")


def md_table(rows, cols, fmt=None):
    """Print a plain-text table (rows: dicts; cols: (key, header))."""
    fmt = fmt or {}
    head = " | ".join(h for _, h in cols)
    print(head)
    print("-" * len(head))
    for r in rows:
        cells = []
        for k, _ in cols:
            v = r.get(k)
            cells.append("-" if v is None else (fmt[k](v) if k in fmt else str(v)))
        print(" | ".join(cells))


# %% [markdown]
# ## Run time against error
#
# Each point is one run.  Lines join the Pareto front of each case: the
# runs no other run beats in both wall time and error.  The configuration
# grid per case is cut to keep `make bench` within 30 minutes (the bar gets
# the full product; the 2D cases fewer resolutions and interpolations); it
# is printed below each plot.

# %%
A = D.get("accuracy")
if A:
    recs = A["records"]
    cases = sorted({r["case"] for r in recs})
    markers = dict(zip(accuracy.INTERPS, "os^vD*"))
    for case in cases:
        R = [r for r in recs if r["case"] == case]
        fig, ax = plt.subplots(figsize=(7, 4.5))
        for interp in accuracy.INTERPS:
            P = [r for r in R if r["interp"] == interp and r["error"] is not None]
            if P:
                ax.scatter([r["wall"] for r in P], [r["error"] for r in P], s=14,
                           marker=markers[interp], label=interp, alpha=0.7)
        front = pareto_front(accuracy.usable(R))
        ax.plot([r["wall"] for r in front], [r["error"] for r in front], "k-", lw=1,
                label="Pareto front")
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel("wall time [s]")
        ax.set_ylabel("error [-]")
        ax.set_title(f"{case}: {A['errors'][case]}")
        ax.legend(fontsize=8)
        plt.show()
        failed = [r for r in R if r["error"] is None or r["failure"]]
        print(f"{case}: {len(R)} runs in {A['seconds'][case]:.1f} s; {len(failed)} failed or "
              f"did not settle (not plotted if no error):")
        for r in failed[:10]:
            print(f"   {r['res_name']}={r['res']} ppc={r['ppc']} {r['interp']} {r['scheme']}: "
                  f"{r['failure'][:90]}")
        print("grid (resolutions, ppc, interpolations, schemes):", A["grids"][case])
        print("Pareto front:")
        md_table(front, [("res", R[0]["res_name"]), ("ppc", "ppc"),
                         ("interp", "interp"), ("scheme", "scheme"), ("wall", "wall [s]"),
                         ("error", "error")],
                 {"wall": lambda v: f"{v:.3g}", "error": lambda v: f"{v:.3g}"})

# %% [markdown]
# ### The cheapest configuration for a target error
#
# For each case and target error, the run of least wall time whose error is
# at most the target (its process CPU time beside it: every run of the
# sweep uses one thread, so a wall time well above the CPU time is time the
# run waited for a core while other jobs ran).  Where no run of the sweep reached a target, the row
# says so and gives the smallest error the sweep did reach (its
# configuration and wall time in brackets).  Failed runs, and columns that
# did not settle, are never picked.

# %%
def target_rows(table):
    rows = []
    for t in table:
        if t["reached"]:
            rows.append({**t, "outcome": "reached"})
        elif "best_error" in t:
            rows.append({"case": t["case"], "target": t["target"], "outcome": "NOT reached",
                         "res_name": t["best_res_name"], "res": t["best_res"],
                         "ppc": t["best_ppc"], "interp": t["best_interp"],
                         "scheme": t["best_scheme"], "wall": t["best_wall"],
                         "cpu": t.get("best_cpu"),
                         "error": t["best_error"], "best": True})
        else:
            rows.append({"case": t["case"], "target": t["target"], "outcome": "no usable run"})
    return rows


TARGET_COLS = [("case", "case"), ("target", "target"), ("outcome", "outcome"),
               ("res_name", "res"), ("res", "value"), ("ppc", "ppc"), ("interp", "interp"),
               ("scheme", "scheme"), ("wall", "wall [s]"), ("cpu", "CPU [s]"),
               ("error", "error")]
TARGET_FMT = {"wall": lambda v: f"{v:.3g}", "error": lambda v: f"{v:.3g}",
              "cpu": lambda v: f"{v:.3g}",
              "target": lambda v: f"{100 * v:g} %"}

if A:
    md_table(target_rows(A["table"]), TARGET_COLS, TARGET_FMT)
    print("\n(NOT reached: the configuration and wall time are those of the smallest error "
          "the sweep reached)")
    print("\nsweep time per case:", {c: round(s, 1) for c, s in A["seconds"].items()}, "s")

# %% [markdown]
# ### Disk collision
#
# The error above is the change of the total (kinetic + strain) energy over
# the run, which an elastic collision conserves.  Its sign changes with h
# and dt (the case measured -0.041 at dt = 2 ms and +0.031 at 0.5 ms for
# uGIMP, h = 0.05), so a small value can be a cancellation; the rebound
# ratio (1 for rigid disks: the disks separate with reversed momenta) and
# the dip of the total energy during the contact are beside it.  Runs that
# stop with a pympm error (the velocity test alone blows up at h <= 0.025
# with uGIMP and gauss2) are listed as failed and never picked.

# %%
if A and any(r["case"] == "disks" for r in A["records"]):
    R = [r for r in A["records"] if r["case"] == "disks"]
    md_table(sorted(R, key=lambda r: (r["variant"], -r["res"], r["interp"], r["scheme"])),
             [("res", "h"), ("interp", "interp"), ("scheme", "scheme"), ("particles", "N"),
              ("wall", "wall [s]"), ("energy_loss", "1 - E_end/E_0"),
              ("energy_dip", "energy dip"), ("rebound", "rebound"),
              ("separated", "separated"), ("failure", "failure")],
             {"wall": lambda v: f"{v:.3g}", "energy_loss": lambda v: f"{v:+.4f}",
              "energy_dip": lambda v: f"{v:.3f}", "rebound": lambda v: f"{v:.3f}",
              "failure": lambda v: v.split(":")[0] if v else ""})
    print("\nThe cheapest configuration by the rebound error |1 - rebound ratio|:")
    md_table(target_rows(A.get("table_rebound", [])), TARGET_COLS, TARGET_FMT)

# %% [markdown]
# ### Speed per interpolation
#
# Particle-steps per second of the accuracy runs (these are small scenes:
# per-run overhead of Python sampling and scene set-up lowers the rate at
# the coarse resolutions).

# %%
if A:
    fig, ax = plt.subplots(figsize=(7, 4))
    for interp in accuracy.INTERPS:
        P = [r for r in A["records"] if r["interp"] == interp and r["particles"] > 0]
        if P:
            ax.scatter([r["particles"] for r in P], [r["pups"] for r in P], s=10,
                       marker=markers[interp], label=interp, alpha=0.6)
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("particles")
    ax.set_ylabel("particle-steps / s (whole run)")
    ax.legend(fontsize=8)
    plt.show()

# %% [markdown]
# ## Stability
#
# A run is unstable when pympm stops it with one of its errors
# (`UnstableError` from `max_energy_growth = 2`, tested every 5 steps;
# `JacobianError`, `NonFiniteError`, `BoundsError`); the map shows the
# error class per Courant number C = dt c / h (c: P-wave speed at rest) and
# points per cell.  The sweep covers 0.05-1.5 and beyond (up to 3), because
# several schemes stay stable at 1.5.  Three bisections refine each limit.

# %%
S = D.get("stability")
if S:
    codes = {"": 0, "UnstableError": 1, "JacobianError": 2, "NonFiniteError": 3,
             "BoundsError": 4, "ConvergenceError": 5}
    cmap = matplotlib.colors.ListedColormap(["#4c9a2a", "#e8a33d", "#c0392b", "#6c3483",
                                             "#2e86c1", "#7f8c8d"])
    C = [r for r in S["courant"] if not r.get("refine")]
    for case, scheme in sorted({(r["case"], r.get("scheme", "usf")) for r in C}):
        R = [r for r in C if r["case"] == case and r.get("scheme", "usf") == scheme]
        interps = [i for i in accuracy.INTERPS if any(r["interp"] == i for r in R)]
        cs = sorted({r["courant"] for r in R})
        ppcs = sorted({r["ppc"] for r in R})
        fig, axs = plt.subplots(1, len(interps), figsize=(2.3 * len(interps), 3.2),
                                sharey=True, squeeze=False)
        for ax, interp in zip(axs[0], interps):
            M = np.full((len(ppcs), len(cs)), np.nan)
            for r in R:
                if r["interp"] == interp:
                    M[ppcs.index(r["ppc"]), cs.index(r["courant"])] = codes[r["failure"]]
            ax.imshow(M, cmap=cmap, vmin=-0.5, vmax=5.5, aspect="auto", origin="lower")
            ax.set_xticks(range(len(cs))[::3], [f"{c:g}" for c in cs][::3], fontsize=7)
            ax.set_yticks(range(len(ppcs)), ppcs)
            ax.set_title(interp, fontsize=9)
            ax.set_xlabel("C")
        axs[0][0].set_ylabel("points per cell (per direction)")
        handles = [matplotlib.patches.Patch(color=cmap(v), label=k or "stable")
                   for k, v in codes.items()]
        fig.legend(handles=handles, loc="lower center", ncol=6, fontsize=7,
                   bbox_to_anchor=(0.5, -0.08))
        fig.suptitle(f"stability map: {case}, {scheme.upper()}")
        plt.show()

# %% [markdown]
# ### Largest stable Courant number
#
# Per case, interpolation and points per cell: the largest C with every
# smaller C of the sweep stable (after the bisections), and the first
# unstable C.  "stable above" flags rows where a larger C was stable again.

# %%
if S:
    md_table(S["limits"], [("case", "case"), ("scheme", "scheme"), ("interp", "interp"),
                           ("ppc", "ppc"),
                           ("stable", "largest stable C"), ("unstable", "first unstable C"),
                           ("stable_above", "stable above")],
             {"stable": lambda v: f"{v:.3g}", "unstable": lambda v: f"{v:.3g}"})
    if S.get("per_scheme"):
        print("\nLargest stable C per scheme: the smallest over the points per cell swept "
              "(the ppc that sets it; C at each ppc); '>=' where no C of the sweep was unstable")
        rows = [{**r, "by": ", ".join(f"{k}: {'-' if v is None else f'{v:.3g}'}"
                                      for k, v in r["by_ppc"].items()),
                 "lim": ("-" if r["stable"] is None else
                         (">= " if r["capped"] else "") + f"{r['stable']:.3g}")}
                for r in S["per_scheme"]]
        md_table(rows, [("case", "case"), ("scheme", "scheme"), ("interp", "interp"),
                        ("lim", "largest stable C"), ("ppc", "set by ppc"),
                        ("by", "by ppc")])

# %% [markdown]
# ### The automatic time step
#
# `dt="auto"` with `courant=0.3` (the default) beside a fixed step of the
# same Courant number on the wave speed at rest, over the same simulated
# time.  The automatic step uses the current density and adds the largest
# particle speed, so it takes at least as many steps.

# %%
if S:
    rows = []
    au = S["auto"]
    for a, f in zip(au[0::2], au[1::2]):
        rows.append({"case": a["case"], "interp": a["interp"], "ppc": a["ppc"],
                     "auto": a["failure"] or "stable", "fixed": f["failure"] or "stable",
                     "steps_auto": a["steps"], "steps_fixed": f["steps"],
                     "ratio": a["steps"] / f["steps"] if f["steps"] else None,
                     "wall_ratio": (a["wall"] / a["steps"]) / (f["wall"] / f["steps"])
                     if a["steps"] and f["steps"] and f["wall"] > 0 else None})
    md_table(rows, [("case", "case"), ("interp", "interp"), ("ppc", "ppc"),
                    ("auto", "auto"), ("fixed", "fixed C=0.3"), ("steps_auto", "steps auto"),
                    ("steps_fixed", "steps fixed"), ("ratio", "steps ratio"),
                    ("wall_ratio", "time per step ratio")],
             {"ratio": lambda v: f"{v:.3f}", "wall_ratio": lambda v: f"{v:.2f}"})
    n_ok = sum(r["auto"] == "stable" for r in rows)
    print(f"\nauto stable in {n_ok} of {len(rows)} runs")

# %% [markdown]
# ### Stiffness contrast between two bodies in contact
#
# A stiff block lands at 0.5 m/s on a soft slab (frictional contact, mu =
# 0.3); C is taken on the stiff block's wave speed.  `peak` is the largest
# (kinetic + strain) / (initial kinetic + strain + work of gravity) seen
# every 5 steps (the quantity the growth test bounds by 2).

# %%
if S and S["contrast"]:
    R = S["contrast"]
    md_table(R, [("interp", "interp"), ("ratio", "E ratio"), ("courant", "C"),
                 ("auto", "auto"), ("failure", "outcome"), ("steps", "steps"),
                 ("peak", "peak energy ratio")],
             {"ratio": lambda v: f"{v:g}", "peak": lambda v: f"{v:.3g}",
              "failure": lambda v: v or "stable"})

# %% [markdown]
# ### Large deformation
#
# A soft sand column (Mohr-Coulomb, E = 2 MPa, phi = 20 deg, 0.3 m x
# 0.9 m half model) collapsing for 1.5 s: final height / initial height
# (below 0.5 means past 50 % strain) and run-out / initial width; and a
# block sliding about 26 cells down the incline of the verification case.

# %%
if S and S["collapse"]:
    md_table(S["collapse"], [("interp", "interp"), ("courant", "C"), ("auto", "auto"),
                             ("failure", "outcome"), ("steps", "steps"),
                             ("height", "H / H0"), ("runout", "runout / W0"),
                             ("wall", "wall [s]")],
             {"height": lambda v: f"{v:.3f}", "runout": lambda v: f"{v:.2f}",
              "wall": lambda v: f"{v:.2f}", "failure": lambda v: v or "stable"})
if S and S["slide"]:
    print()
    md_table(S["slide"], [("interp", "interp"), ("courant", "C"), ("failure", "outcome"),
                          ("cells", "cells slid"), ("error", "error"), ("wall", "wall [s]")],
             {"cells": lambda v: f"{v:.1f}", "error": lambda v: f"{v:.3g}",
              "wall": lambda v: f"{v:.2f}", "failure": lambda v: v or "stable"})

# %% [markdown]
# ## Scaling
#
# The standard block of `pympm.bench` (2 points per cell), N from 10^3 to
# 10^6, 1 and 2 threads, timed as `run_bench` does.  Seconds per step
# against N on log-log axes: slope 1 is linear cost.  One thread is timed
# by the process CPU time (solid lines; the time the step had a core, which
# the other jobs on the machine change little), two threads by the wall
# clock (dashed), which is all that counts for them and what the load
# changes most; the wall-clock rate of one thread is in the table beside
# it.

# %%
G = D.get("scaling")
if G:
    R = G["n_sweep"]
    fig, axs = plt.subplots(1, 2, figsize=(11, 4))
    for interp in sorted({r["interp"] for r in R}):
        for th, ls in ((1, "-"), (2, "--")):
            P = sorted((r for r in R if r["interp"] == interp and r["threads"] == th),
                       key=lambda r: r["particles"])
            if not P:
                continue
            n = [r["particles"] for r in P]
            axs[0].plot(n, [r["step_seconds"] for r in P], ls, marker="o", ms=3,
                        label=f"{interp}, {th} thr")
            axs[1].plot(n, [r["pups_cpu" if th == 1 else "pups"] for r in P], ls, marker="o",
                        ms=3, label=f"{interp}, {th} thr")
    for ax, lab in zip(axs, ("seconds per step", "particle-steps / s")):
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel("particles")
        ax.set_ylabel(lab)
        ax.legend(fontsize=7)
    plt.show()
    print("log-log slope of seconds per step against N (N >= 10^4): 1 thread",
          {k: round(v, 3) for k, v in G["slopes"].items()}, "; 2 threads",
          {k: round(v, 3) for k, v in G.get("slopes_2", {}).items()})
    rows = []
    for r in R:
        if r["threads"] == 2:
            one = [q for q in R if q["threads"] == 1 and q["interp"] == r["interp"]
                   and q["particles"] == r["particles"]]
            if one:
                rows.append({"interp": r["interp"], "N": r["particles"],
                             "pups1c": one[0]["pups_cpu"], "pups1": one[0]["pups"],
                             "pups2": r["pups"], "speedup": r["pups"] / one[0]["pups"],
                             "load": r["load"]})
    for r in rows:
        r["nodes"] = next(q["nodes"] for q in R if q["interp"] == r["interp"]
                          and q["particles"] == r["N"])
        r["per"] = r["nodes"] / r["N"]
    print("\nParticle-steps per second (nodes: nodes of the active tiles; 1 thr CPU: by "
          "CPU time; speed-up: wall clock, 2 threads over 1):")
    md_table(rows, [("interp", "interp"), ("N", "N"), ("nodes", "nodes"),
                    ("per", "nodes / N"), ("pups1c", "1 thr CPU"), ("pups1", "1 thr wall"),
                    ("pups2", "2 thr wall"), ("speedup", "speed-up"), ("load", "load")],
             {"pups1": lambda v: f"{v:.3g}", "pups2": lambda v: f"{v:.3g}",
              "pups1c": lambda v: f"{v:.3g}",
              "speedup": lambda v: f"{v:.2f}", "load": lambda v: f"{v:.2f}",
              "per": lambda v: f"{v:.2f}"})

# %% [markdown]
# ### Cost model: particles plus touched nodes
#
# With 1, 2 and 4 points per cell the particles per node change 16-fold, so
# a fit t = a N_p + b N_nodes + c can tell the two apart (N_nodes: the
# nodes of the active tiles, `timing()["active_nodes"]`), from the CPU time of one thread.  The fit is
# weighted to relative residuals.

# %%
if G:
    for interp, f in G["cost"]["fits"].items():
        print(f"{interp}: a = {f['a']:.3g} s per particle-step, b = {f['b']:.3g} s per "
              f"node-step, c = {f['c']:.3g} s; largest relative residual "
              f"{100 * f['max_rel_residual']:.1f} %")
    P = G["cost"]["points"]
    fig, ax = plt.subplots(figsize=(6, 4))
    for interp, f in G["cost"]["fits"].items():
        Q = [p for p in P if p["interp"] == interp]
        pred = [f["a"] * p["particles"] + f["b"] * p["nodes"] + f["c"] for p in Q]
        ax.scatter(pred, [p["step_seconds"] for p in Q], s=12, label=interp)
    lim = [min(p["step_seconds"] for p in P) / 1.5, max(p["step_seconds"] for p in P) * 1.5]
    ax.plot(lim, lim, "k-", lw=0.8)
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("model a N_p + b N_nodes + c [s/step]")
    ax.set_ylabel("measured [s/step]")
    ax.legend()
    plt.show()
    if G.get("model_check"):
        print("The model against the N sweep (1 thread, 10^3 to 10^6 particles, 2 points "
              "per cell; fitted at 10^4 to 3 x 10^5):")
        md_table(G["model_check"], [("interp", "interp"), ("particles", "N"),
                                    ("nodes", "nodes"), ("measured", "measured [s/step]"),
                                    ("predicted", "model [s/step]"),
                                    ("ratio", "measured / model")],
                 {"measured": lambda v: f"{v:.3g}", "predicted": lambda v: f"{v:.3g}",
                  "ratio": lambda v: f"{v:.2f}"})

# %% [markdown]
# ### What skipping saves
#
# Each row: the condition the code tests to skip work, the two
# configurations, and the measured ratio of CPU seconds per step (b / a, 1
# thread, shortest of interleaved repeats; spread = range of the per-pair
# ratios; the wall-clock ratio beside it): how much slower the scene is without the skip (below 1: the
# scene without it is faster).  Where the two scenes have different
# particle counts the ratio per particle is beside it.

# %%
if G:
    for r in G["savings"]:
        pp = (f"; per particle {r['per_particle']:.2f}x ({r['n_a']} vs {r['n_b']} particles)"
              if r.get("n_a") and r["n_a"] != r["n_b"] else "")
        wall = f"; wall clock {r['speedup_wall']:.2f}x" if "speedup_wall" in r else ""
        print(f"* {r['row']}: {r['speedup']:.2f}x  (spread {r['spread'][0]:.2f}-"
              f"{r['spread'][1]:.2f}; {r['t_a'] * 1e3:.2f} vs {r['t_b'] * 1e3:.2f} ms/step "
              f"CPU{wall}{pp})")
        print(f"    skip: {r['condition']}")
        print(f"    a = {r['a']};  b = {r['b']}" + (f";  {r['note']}" if r["note"] else ""))
