# ---
# jupyter:
#   jupytext:
#     text_representation:
#       extension: .py
#       format_name: percent
#   kernelspec:
#     display_name: Python 3
#     language: python
#     name: python3
# ---

# %% [markdown]
# # Verification: the Mohr–Coulomb return at a stress point
#
# The C routine, the independent reference, the material sets, the trial
# families and the requirements (with |σ| the Frobenius norm of the trial),
# as the case module `verification/cases/mc_return.py` states them.  The
# tables below give every measure against its requirement; over the
# corrections larger than 1e-3 (|σ| + c) the plain sines of the corrector
# direction are printed as well.

# %%
# %matplotlib inline
import math
import time
from dataclasses import replace

import matplotlib.pyplot as plt
import numpy as np

from pympm.plasticity import REGIONS
from verification.cases import mc_return as case
from verification.cases import describe, notebook_params

describe(case)

# %%
t_start = time.perf_counter()
params = notebook_params(case.Params(), case.QUICK, full=replace(case.Params(), **case.FULL))
result = case.run(params)
M = {n: case.measures(s, params) for n, s in result.sets.items()}
print(f"{params.n} trials per set, {len(result.sets)} sets, {result.seconds:.1f} s")

# %% [markdown]
# ## Results per material set
#
# Shares of the trials per return region; worst yield violation; worst
# difference to the reference (principal values, and tensors); worst
# corrector-direction error over the plane and line regions (and the apex
# position); elastic trials returned bit for bit out of the elastic trials; the
# rotation-invariance error; and the time of `pympm.mohr_coulomb_return` per
# point (best of three calls on all trials; a shared machine, so ±30 %).

# %%
short = {"elastic": "elast", "plane": "plane", "compression line": "c-line",
         "extension line": "e-line", "apex": "apex"}
hdr = (f"{'set':10s} {'points':>7s} " + " ".join(f"{short[r]:>6s}" for r in REGIONS)
       + f" {'violation':>9s} {'ref princ':>9s} {'ref tens':>9s} {'direction':>9s}"
       f" {'bit-for-bit':>13s} {'rotation':>9s} {'ns/pt':>6s}")
print(hdr + "\n" + "-" * len(hdr))
for n, m in M.items():
    share = 100 * m["counts"] / m["points"]
    print(f"{n:10s} {m['points']:7d} " + " ".join(f"{v:5.1f}%" for v in share)
          + f" {m['violation']:9.1e} {m['reference principal']:9.1e} {m['reference tensor']:9.1e}"
          f" {max(m['direction'].values()):9.1e}"
          f" {m['elastic'] - m['elastic mismatches']:6d}/{m['elastic']:<6d}"
          f" {m['rotation']:9.1e} {m['ns']['all']:6.0f}")

print("\nper region: corrector direction error, and equal principal values on lines/apex")
for n, m in M.items():
    print(f"{n:10s} direction: " + ", ".join(f"{k} {v:.1e}" for k, v in m["direction"].items())
          + "; labels: " + ", ".join(f"{k} {v:.1e}" for k, v in m["labels"].items()))
print("\nplain sine of the corrector against D b (plane) / normal part (lines), "
      "corrections > 1e-3 (|sigma| + c)")
for n, s in result.sets.items():
    e = case.direction_errors(s, floor=0.0, min_correction=1e-3)
    e.pop("apex", None)
    print(f"{n:10s} " + ", ".join(f"{k} {v:.1e}" for k, v in e.items()))
print("\nelastic/plastic boundary, the reference's labels, Kuhn-Tucker")
for n, m in M.items():
    print(f"{n:10s} max f(trial) of elastic {m['classify elastic']:+.1e}, min f(trial) of plastic "
          f"{-m['classify plastic']:+.1e} (x (|sigma| + c)); labels agree {m['labels agree']:.5%}"
          f" (surface family {m['labels agree on surface']:.2%}); "
          f"max |f| of plastic {m['violation plastic']:.1e}; "
          f"trials without a Kuhn-Tucker solution {m['no KT solution']}")

# %% [markdown]
# ## Time per point
#
# `mohr_coulomb_return` checks its input in numpy (shape, finiteness,
# symmetry) before calling `mpm_mc_return`; "C only" calls the routine through
# cffi without these checks.  The trials with xz = yz = 0 take the closed-form
# 2×2 eigen-decomposition, the others a Jacobi eigen-decomposition; the last
# columns are the general-3D trials per return region.  This stand-alone
# routine decomposes every trial, elastic ones included; the time step's
# plane-strain return (`mpm_mc_return_ps`) is not timed here.

# %%
keys = list(next(iter(M.values()))["ns"])
print(f"{'set':10s} " + " ".join(f"{k.replace('3D ', ''):>12s}" for k in keys))
print(f"{'':10s} " + " ".join(f"{'(3D)' if k.startswith('3D') else '':>12s}" for k in keys))
for n, m in M.items():
    print(f"{n:10s} " + " ".join(f"{m['ns'][k]:12.0f}" for k in keys))
print("[ns per point]")

# %% [markdown]
# ## Which family reaches which region
#
# Counts per trial family (rows) and return region (columns).

# %%
for n, s in result.sets.items():
    tab = np.zeros((len(case.FAMILIES), 5), dtype=int)
    np.add.at(tab, (s["family"], s["region"]), 1)
    print(f"{n}:")
    print(f"  {'family':28s} " + " ".join(f"{short[r]:>6s}" for r in REGIONS))
    for f, row in zip(case.FAMILIES, tab):
        print(f"  {f:28s} " + " ".join(f"{v:6d}" for v in row))

# %% [markdown]
# ## Normalised errors and the verdict
#
# Each requirement as measured/allowed; the largest ten over all sets.

# %%
errs = case.errors(result)
for k, v in sorted(errs.items(), key=lambda kv: -kv[1])[:10]:
    print(f"  {k:36s} {v:9.2e}")
err = case.error(result)
print(f"\nerror = {err:.3e} (TOL = {case.TOL:g}); the last cell asserts it")

# %% [markdown]
# ## π-plane and meridian plane
#
# A random slice of the trials (the exactly hydrostatic family left out),
# coloured by the region of their return: trials as small open circles, the
# returned stresses as dots, a few joined by their correction.
#
# *π-plane.*  Principal values split into the mean σm and the deviator d; the
# point is drawn at the projection of d onto the deviatoric plane (s3 axis
# upwards) divided by R(σm) = σc − (k − 1)σm, the size of the yield section at
# its own mean stress (k d3 − d1 = R on the yield plane).  In these
# coordinates every section is the same hexagon (drawn), every returned stress
# off the apex lies on it, and trials outside it are plastic.  Points
# at or near the apex (R ≤ 0.05 S, S the stress scale below) are left out.
# Each point's three principal values go to the three axes in a random order
# (the same for the trial and its returned stress), so all six sextants are
# populated: plane returns land on the hexagon's sides, line returns on its
# corners.
#
# *Meridian plane.*  p = −tr σ/3 (compression positive) against
# q = √(3 J2), in units of the stress scale (σc, or 100 kPa for the sand), with
# the compression (s2 = s3, dashed) and extension (s1 = s2, dotted) meridians
# of the yield surface; every returned stress lies between them, on them for
# the line returns, and at the apex (q = 0) for the apex returns.

# %%
colors = {0: "0.6", 1: "C0", 2: "C1", 3: "C2", 4: "C3"}
N_SHOW = 1500
e1 = np.array([1.0, -1.0, 0.0]) / math.sqrt(2)
e2 = np.array([-1.0, -1.0, 2.0]) / math.sqrt(6)


def pi_coords(lam_unordered, k, sc):
    sm = lam_unordered.mean(axis=1)
    d = lam_unordered - sm[:, None]
    R = sc - (k - 1) * sm
    with np.errstate(divide="ignore", invalid="ignore"):
        return d @ e1 / R, d @ e2 / R, R


def hexagon(k):
    th = np.linspace(0, 2 * np.pi, 721)
    n = np.outer(np.cos(th), e1) + np.outer(np.sin(th), e2)
    ns = np.sort(n, axis=1)
    rho = 1.0 / (k * ns[:, 2] - ns[:, 0])
    return rho * np.cos(th), rho * np.sin(th)


def meridian_lines(k, sc, pmin, pmax):
    """p, q along the compression and extension meridians (tension positive s)."""
    # compression: s2 = s3 = t, s1 = k t - sc; extension: s1 = s2 = t, s3 = (t + sc) / k
    t = np.linspace(-3 * pmax, sc / (k - 1) if k > 1 else 3 * pmax, 400)
    s1 = k * t - sc
    pc, qc = -(s1 + 2 * t) / 3, t - s1
    s3 = (t + sc) / k
    pe, qe = -(2 * t + s3) / 3, s3 - t
    return (pc, qc), (pe, qe)


fig, axs = plt.subplots(2, len(result.sets), figsize=(4.2 * len(result.sets), 8.2))
rng = np.random.default_rng(1)
for col, (n, s) in enumerate(result.sets.items()):
    k, sc, m, apex, D = case.constants(**s["mat"])
    S = case.stress_scale(s["mat"])
    pick = rng.choice(np.flatnonzero(s["family"] != len(case.FAMILIES) - 1), N_SHOW, replace=False)
    # principal values in the trial's eigenvector order, unsorted by a random permutation
    perm = rng.permuted(np.tile(np.arange(3), (N_SHOW, 1)), axis=1)
    lamB = np.take_along_axis(s["lamB"][pick], perm, axis=1)
    VB = s["VB"][pick]
    lam_out = np.einsum("nji,njk,nki->ni", VB, s["out"][pick], VB)   # diagonal of V^T out V
    lam_out = np.take_along_axis(lam_out, perm, axis=1)
    reg = s["region"][pick]
    ax = axs[0, col]
    xt, yt, Rt = pi_coords(lamB, k, sc)
    xo, yo, Ro = pi_coords(lam_out, k, sc)
    ok = (Rt > 0.05 * S) & (Ro > 0.05 * S)
    hx, hy = hexagon(k)
    ax.plot(hx, hy, "k-", lw=1)
    for r in range(5):
        sel = ok & (reg == r)
        if not sel.any():
            continue
        ax.scatter(xt[sel], yt[sel], s=6, facecolors="none", edgecolors=colors[r], lw=0.5)
        ax.scatter(xo[sel], yo[sel], s=5, color=colors[r], label=f"{REGIONS[r]}")
    for i in np.flatnonzero(ok & (reg > 0))[:60]:
        ax.plot([xt[i], xo[i]], [yt[i], yo[i]], color=colors[reg[i]], lw=0.4)
    ax.set_xlim(-2.5, 2.5)
    ax.set_ylim(-2.5, 2.5)
    ax.set_aspect("equal")
    ax.set_title(f"{n}: pi-plane, deviator / R(mean)")
    ax.set_xlabel("(s_a - s_b)/sqrt(2) / R")
    if col == 0:
        ax.set_ylabel("(2 s_c - s_a - s_b)/sqrt(6) / R")
    ax.legend(fontsize=6, loc="lower right", markerscale=2)
    # meridian plane
    ax = axs[1, col]
    tr_all = s["lamB"][pick]
    out_all = np.sort(lam_out, axis=1)

    def pq(l):
        p = -l.mean(axis=1)
        d = l + p[:, None]
        return p, np.sqrt(1.5 * (d ** 2).sum(axis=1))

    pt, qt = pq(tr_all)
    po, qo = pq(out_all)
    for r in range(5):
        sel = reg == r
        if not sel.any():
            continue
        ax.scatter(pt[sel] / S, qt[sel] / S, s=6, facecolors="none", edgecolors=colors[r], lw=0.5)
        ax.scatter(po[sel] / S, qo[sel] / S, s=5, color=colors[r], label=REGIONS[r])
    (pc, qc), (pe, qe) = meridian_lines(k, sc, pt.min(), max(abs(pt).max(), S))
    ax.plot(pc / S, qc / S, "k--", lw=0.8)
    ax.plot(pe / S, qe / S, "k:", lw=0.8)
    lo, hi = np.percentile(pt / S, [1, 99])
    ax.set_xlim(lo - 0.3 * (hi - lo), hi + 0.3 * (hi - lo))
    ax.set_ylim(0, 1.2 * np.percentile(qt / S, 99))
    ax.set_xlabel("p = -tr(sigma)/3 / S")
    if col == 0:
        ax.set_ylabel("q = sqrt(3 J2) / S")
    ax.set_title(f"{n}: meridian plane (S = {S / 1e3:.0f} kPa)")
fig.tight_layout()
plt.show()

# %% [markdown]
# ## Disagreement with the reference
#
# Per trial, the largest difference of the returned principal values (and of
# the returned tensors) to the reference, relative to |σ| + c.  Trials with an
# exact zero difference (among them the elastic ones, returned bit for bit by
# both) are counted in the legend and drawn at 1e-18.  The requirement is 1e-8.

# %%
fig, axs = plt.subplots(1, 2, figsize=(12, 3.8))
bins = np.logspace(-18, -8, 61)
for ax, which in zip(axs, ("principal values", "tensors")):
    for n, s in result.sets.items():
        e_lam, e_t = case.reference_differences(s)
        e = e_lam if which == "principal values" else e_t
        zero = int((e == 0).sum())
        ax.hist(np.maximum(e, 1e-18), bins=bins, histtype="step", lw=1.2,
                label=f"{n} (max {e.max():.1e}; {zero} exact)")
    ax.axvline(case.REFERENCE_TOL, color="k", ls="--", lw=0.8)
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("|C - reference| / (|sigma| + c)")
    ax.set_ylabel("trials")
    ax.set_title(f"difference to the reference: {which}")
    ax.legend(fontsize=7)
fig.tight_layout()
plt.show()

# %% [markdown]
# ## Do the checks discriminate?
#
# The same measures on the same trials when the C routine is called with
# slightly wrong parameters (the reference and the checks keep the right
# ones): ψ − 0.1°, φ + 0.1°, ν + 0.01, c × (1 + 1e-6).  Each departs from the
# requirements by orders of magnitude; the requirements are not met by
# accident.

# %%
name = "associated" if "associated" in result.sets else next(iter(result.sets))
s0 = result.sets[name]
mat0 = s0["mat"]
print(f"{name}: normalised error (measured / allowed) with a perturbed C call")
for label, change in (("none", {}),
                      ("psi - 0.1 deg", dict(psi=max(mat0["psi"] - 0.1, 0.0))),
                      ("phi + 0.1 deg", dict(phi=mat0["phi"] + 0.1)),
                      ("nu + 0.01", dict(nu=mat0["nu"] + 0.01)),
                      ("c x (1 + 1e-6)", dict(c=mat0["c"] * (1 + 1e-6)))):
    bad = case.return_and_decompose(name, dict(mat0, **change), s0["trial"])
    bad.update(mat=mat0, family=s0["family"], ref=s0["ref"], ref_region=s0["ref_region"],
               n_none=s0["n_none"], rotation=0.0, scale=s0["scale"])
    norm = case.normalised(case.measures(bad, params))
    worst = sorted(norm.items(), key=lambda kv: -kv[1])[:3]
    print(f"  {label:16s} error {max(norm.values()):9.2e}  (" +
          ", ".join(f"{k} {v:.1e}" for k, v in worst) + ")")

print(f"\nnotebook: {time.perf_counter() - t_start:.1f} s")

# %% [markdown]
# ## Result: the test's criterion

# %%
case.check(result)
