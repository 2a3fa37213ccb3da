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
# # Verification 3: homogeneous states
#
# Both problems, (a) the internal force of a uniform stress on a stretched
# lattice and (b) a homogeneous deformation by a linear velocity field, with
# their exact solutions, checks and tolerances, as the case module
# `verification/cases/homogeneous.py` states them.

# %%
# %matplotlib inline
import time

import matplotlib.pyplot as plt
import numpy as np

from verification.cases import describe, notebook_params, quick
from verification.cases import homogeneous as case

describe(case)

# %% [markdown]
# ## (a) Uniform stress: the grid-crossing internal-force error
#
# max |f_int| / (sigma h) over interior nodes and offsets per interpolation,
# beside the independent 1D numpy calculation (`case.force_1d`) and the
# REFERENCES.md table.

# %%
t_start = time.perf_counter()
params = notebook_params(case.Params(), case.QUICK)
result = case.run(params)
print(f"{params.n_offsets} offsets, {result.seconds:.2f} s")

# %%
print(f"{'interp':8s} {'stretched':>10s} {'1D numpy':>10s} {'REFERENCES':>10s} "
      f"{'commensurate':>13s}")
for i in params.interps:
    ref = case.REFERENCE.get(i)
    ref_s = f"{ref:10.3f}" if ref is not None else f"{'-':>10s}"
    print(f"{i:8s} {result.force[i].max():10.4f} "
          f"{case.force_1d(params, i, params.stretch).max():10.4f} {ref_s} "
          f"{result.force_comm[i].max():13.2e}")

# %%
fig, axs = plt.subplots(1, 2, figsize=(10, 3.8))
ax = axs[0]
for i in params.interps:
    ax.plot(result.offsets / params.h, result.force[i], ".-", label=i)
ax.set_xlabel("offset / h")
ax.set_ylabel("max |f_int| / (sigma h), interior nodes")
ax.set_title("13 % stretch: force against the body position")
ax.legend(fontsize=7, ncol=2)
ax = axs[1]
ng = np.array([1, 2, 3, 4])
vals = [result.force[f"gauss{n}"].max() for n in ng]
ax.loglog(ng, vals, "o-", label="pympm gaussN (N per direction)")
ax.loglog([1, 2, 4, 8], [0.565, 0.282, 0.197, 0.116], "ks", mfc="none",
          label="REFERENCES 1D table")
ax.loglog(ng, 0.565 / ng, "k:", label="0.565 / N")
ax.axhline(result.force["ugimp"].max(), color="C3", ls="--", label="uGIMP")
ax.set_xlabel("Gauss points per direction N")
ax.set_ylabel("max |f_int| / (sigma h)")
ax.set_title("Gauss count (3 points is worse than 2)")
ax.legend(fontsize=7)
fig.tight_layout()

# %% [markdown]
# Right: three Gauss points per direction give a larger error than two (the
# middle point, weight 8/18, sits at the particle centre and behaves like
# MPM); the fall "roughly like 1/n" of the table holds for the counts it
# lists (1, 2, 4, 8), not monotonically in n.
#
# ### Error against the stretch

# %%
stretches = [1.0, 1.05, 1.13, 1.25] if quick() else [1.0, 1.02, 1.05, 1.08, 1.13, 1.2, 1.3]
sw = case.sweep_stretch(params, stretches, interps=("mpm", "ugimp", "gauss2", "gauss4"))
fig, ax = plt.subplots(figsize=(5.5, 3.6))
for i, v in sw.items():
    ax.plot(stretches, np.maximum(v, 1e-17), "o-", label=i)
ax.set_yscale("log")
ax.set_xlabel("stretch")
ax.set_ylabel("max |f_int| / (sigma h)")
ax.set_title("Grid-crossing force error against the stretch")
ax.legend(fontsize=7)
fig.tight_layout()

# %% [markdown]
# ## (b) Homogeneous deformation by a linear velocity field
#
# The relative stress error of the interior particles against the
# small-strain closed form, beside the material-point driver alone along the
# exact path (`Simulation.drive`, the constant c of the first-order error);
# the figure shows the free-surface disturbance the interior excludes.

# %%
print(f"{'interp':8s} {'|eps|':>9s} {'rel err':>9s} {'/|eps|':>7s} {'driver/|eps|':>12s} "
      f"{'MPM-driver':>10s} {'F err':>8s} {'measured':>8s}")
for i, b in result.b.items():
    print(f"{i:8s} {b['eps']:9.2e} {b['rel_inner']:9.2e} {b['rel_inner'] / b['eps']:7.3f} "
          f"{b['rel_driver_closed'] / b['eps']:12.3f} {b['rel_driver']:10.1e} "
          f"{b['F_err_inner']:8.1e} {b['n_inner']:5d}/{b['n']}")

# %%
bm = case.run_b(params, "mpm")
X = bm["X"]
x0 = 4 * params.b_h
Lb = params.b_cells * params.b_h
d_edge = np.minimum.reduce([X[:, 0] - x0, x0 + Lb - X[:, 0], X[:, 1] - x0, x0 + Lb - X[:, 1]]) / params.b_h
fig, axs = plt.subplots(1, 2, figsize=(10, 3.8))
ax = axs[0]
ax.semilogy(d_edge, bm["rel"], ".", ms=2)
ax.axvline(bm["margin"] / params.b_h, color="k", ls="--", label="c_p t + 8 h (measured beyond)")
ax.axhline(bm["eps"], color="C3", ls=":", label="tolerance |eps|")
ax.set_xlabel("distance from the nearest edge / h")
ax.set_ylabel("|sigma - sigma_exact|_F / |sigma_exact|_F")
ax.set_title("(b) MPM: the free-surface disturbance")
ax.legend(fontsize=7)
ax = axs[1]
rates = [0.0125, 0.125] if quick() else [0.00125, 0.0125, 0.125, 1.25]
sr = case.sweep_rate(params, rates, interp="mpm")
eps = np.array([b["eps"] for b in sr])
ax.loglog(eps, [b["rel_inner"] for b in sr], "o-", label="MPM interior vs closed form")
ax.loglog(eps, [b["rel_driver_closed"] for b in sr], "x--", label="driver vs closed form")
ax.loglog(eps, eps, "k:", label="|eps| (tolerance)")
ax.set_xlabel("|eps| = |sym(A)| t")
ax.set_ylabel("relative stress error")
ax.set_title("first order in the strain")
ax.legend(fontsize=7)
fig.tight_layout()
print(f"notebook time {time.perf_counter() - t_start:.1f} s")

# %% [markdown]
# ## Result: all checks (value / tolerance) and the test's criterion

# %%
for name, (v, tol) in case.checks(result).items():
    print(f"{name:22s} {v:10.3e}  tol {tol:9.3e}  ratio {v / tol:8.3e}")
case.check(result)
