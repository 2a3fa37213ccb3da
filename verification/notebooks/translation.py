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
# # Verification 1: rigid translation across cell boundaries
#
# **Problem.** A free, stress-free elastic block (5 x 4 cells, 2 x 2 particles
# per cell, h = 0.1 m, E = 1 MPa) moves at a uniform velocity
# v0 = (1.3, 0.7) m/s with no body force, for 500 steps of dt = 1 ms: 6.5 cells
# in x and 3.5 cells in y, so every particle crosses several cell boundaries
# in both directions.
#
# **Exact solution.** x_p(t) = x_p(0) + v0 t, v_p(t) = v0, sigma = 0 for every
# interpolation and scheme (REFERENCES.md Section 3, item 2).  A uniform nodal
# velocity field is reproduced exactly by any partition of unity, so the only
# admissible error is round-off.  This checks the *dimensionally correct* form
# of seed Eq. 30 (x += dt sum_i (pi_i / m_i) N_ip): the printed form
# x += dt / m_p sum_i pi_i N_ip moves each particle by its share of the nodal
# momentum divided by its own mass and fails this test at order 1.
#
# **Measured.** For mpm, ugimp, gauss1..gauss4 and the schemes usf, usl and
# musl: max |x - x0 - v0 t| / |v0 t|, max |v - v0| / |v0| and
# max |sigma| / (E |v0| dt / h) (stress in units of the stress of a one-step
# strain increment of one cell); the error is the largest of the three.
#
# **Tolerance.** Each step rounds x_p (|x| up to L = 2 m) by at most eps |x|;
# after N = 500 steps the worst-case linear accumulation is
# N eps L / |v0 t| = 3e-13 of the displacement.  TOL = 1e-12.
#
# **USL and the light-node threshold.** USL computes the velocity gradient
# from the updated nodal velocities (pi_i + dt f_i) / m_i.  With MPM's linear
# hats a particle just past a cell boundary puts a tiny mass on the nodes it
# has just reached; the round-off in f_i / m_i there enters the stress, the
# stress enters f_i, and the loop grows.  Nodes lighter than
# mass_tol x (mean particle mass) get no force; the default 1e-3 is not enough
# for USL here, 0.05 is (the C test t2_transfer measured 0.01 unstable).  USL
# is therefore run with mass_tol = 0.05; the last section shows the sweep.

# %%
# %matplotlib inline
import time
from dataclasses import replace

import matplotlib.pyplot as plt
import numpy as np

from verification.cases import quick
from verification.cases import translation as case

params = case.quick_params() if quick() else case.Params()
t0 = time.perf_counter()
result = case.run(params)
print(f"{len(result.errors)} runs, {params.steps} steps each, {result.seconds:.2f} s")

# %% [markdown]
# ## Errors per interpolation and scheme

# %%
print(f"{'interp':8s} {'scheme':6s} {'position':>10s} {'velocity':>10s} {'stress':>10s}")
for (interp, scheme), e in result.errors.items():
    print(f"{interp:8s} {scheme:6s} {e['pos']:10.2e} {e['vel']:10.2e} {e['stress']:10.2e}")
print(f"\nerror = {case.error(result):.2e}, round-off bound N eps L/|v0 t| = "
      f"{case.roundoff_bound(params):.2e}, TOL = {case.TOL:.0e}")

# %%
fig, ax = plt.subplots(figsize=(8, 3.5))
labels = [f"{i}\n{s}" for i, s in result.errors]
xs = np.arange(len(labels))
for k, (name, m) in enumerate((("pos", "o"), ("vel", "s"), ("stress", "^"))):
    ax.semilogy(xs, [max(e[name], 1e-18) for e in result.errors.values()], m, label=name)
ax.axhline(case.TOL, color="k", ls="--", label="TOL")
ax.axhline(case.roundoff_bound(params), color="gray", ls=":", label="N eps L / |v0 t|")
ax.set_xticks(xs)
ax.set_xticklabels(labels, fontsize=6)
ax.set_ylabel("normalised error")
ax.set_title("Rigid translation: error per interpolation and scheme")
ax.legend(fontsize=7, ncol=5)
fig.tight_layout()

# %% [markdown]
# ## Round-off accumulation with the number of steps
#
# The position error grows at most linearly with N (each step adds one rounding
# of x_p); it must stay below N eps L / |v0 t| for every N.

# %%
steps_list = [25, 50, 100, 200] if quick() else [25, 50, 100, 200, 350, 500]
fig, ax = plt.subplots(figsize=(5, 3.5))
for interp in ("mpm", "ugimp", "gauss4"):
    errs = case.sweep_steps(params, steps_list, interp=interp, scheme="usf")
    ax.loglog(steps_list, [max(e["pos"], 1e-18) for e in errs], "o-", label=f"{interp} pos")
    ax.loglog(steps_list, [max(e["vel"], 1e-18) for e in errs], "s--", label=f"{interp} vel")
bound = [case.roundoff_bound(replace(params, steps=s)) for s in steps_list]
ax.loglog(steps_list, bound, "k:", label="N eps L / |v0 t|")
ax.set_xlabel("steps N")
ax.set_ylabel("normalised error")
ax.set_title("USF: error against steps")
ax.legend(fontsize=7)
fig.tight_layout()

# %% [markdown]
# ## USL: the light-node threshold
#
# Error of the MPM/USL run against mass_tol (inf, drawn at the top, = the run
# failed with a non-finite value or a particle leaving the grid).

# %%
tols = [1e-3, 1e-2, 5e-2] if quick() else [1e-3, 3e-3, 1e-2, 2e-2, 5e-2, 1e-1]
fig, ax = plt.subplots(figsize=(5, 3.5))
print(f"{'interp':8s} " + " ".join(f"{t:>9.0e}" for t in tols))
for interp in ("mpm", "ugimp"):
    errs = [max(e.values()) for e in case.sweep_mass_tol(params, tols, interp=interp)]
    print(f"{interp:8s} " + " ".join(f"{e:9.2e}" for e in errs))
    ax.loglog(tols, [min(e, 1e3) for e in errs], "o-", label=f"{interp}/usl")
ax.axhline(case.TOL, color="k", ls="--", label="TOL")
ax.set_xlabel("mass_tol")
ax.set_ylabel("error (1e3 = failed)")
ax.set_title("USL translation against the light-node threshold")
ax.legend(fontsize=7)
fig.tight_layout()
print(f"notebook time {time.perf_counter() - t0:.1f} s")

# %% [markdown]
# ## Result

# %%
assert case.error(result) < case.TOL, case.error(result)
