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
# Problem, exact solution, error measure and tolerance, as the case module
# `verification/cases/translation.py` states them.  The last section shows
# the sweep of USL's light-node threshold.

# %%
# %matplotlib inline
import time
from dataclasses import replace

import matplotlib.pyplot as plt
import numpy as np

from verification.cases import describe, notebook_params, quick
from verification.cases import translation as case

describe(case)

# %%
params = notebook_params(case.Params(), case.QUICK)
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
# ## Result: the test's criterion

# %%
case.check(result)
