# %% [markdown]
# # Elastic column under self-weight
#
# Problem, closed forms, error measures and expected accuracy, as the case
# module `verification/cases/column.py` states them.  Below: the convergence
# in h of the confined column per interpolation, a stiff column without cell
# crossing, and the light-node column with the default `mass_tol = 1e-3` and
# with `mass_tol = 0` (largest particle speed against $v_\text{bound} = 2gH/c$,
# whether it settles, the $\sigma_{yy}$ error one width above the base).

# %%
from dataclasses import replace

import matplotlib.pyplot as plt
import numpy as np

from verification.cases import column as case
from verification.cases import describe, notebook_params, quick

describe(case)

# %%
P = notebook_params(case.Params(), case.QUICK)
NYS = case.QUICK_NYS if quick() else case.NYS
print(P)
print("dt =", case.time_step(P), "s; predicted sigma_yy error sqrt(3) h / (4 H) =",
      np.sqrt(3) / (4 * P.ny))

# %% [markdown]
# ## Confined column: convergence in h

# %%
s = case.sweep(P, nys=NYS)
fig, axes = plt.subplots(1, 2, figsize=(11, 4.2))
for name in case.INTERPS:
    axes[0].loglog(s["h"], s[name]["err"], "o-", label=f"{name} (order {s[name]['order']:.2f})")
    axes[1].loglog(s["h"], s[name]["sxx"], "o-", label=name)
axes[0].loglog(s["h"], np.sqrt(3) * s["h"] / (4 * P.H), "k:", label="sqrt(3) h / (4H)")
axes[0].axhline(case.TOL, color="r", lw=0.8, label="2 % requirement")
axes[0].set_ylabel("relative L2 error of sigma_yy")
axes[1].set_ylabel("relative L2 error of sigma_xx vs K0 sigma_yy")
for ax in axes:
    ax.set_xlabel("h [m]")
    ax.legend(fontsize=7)
fig.tight_layout()
plt.show()

# %%
print("interp  order  " + "  ".join(f"ny={n:<27d}" for n in s["ny"]))
print("        (sigma_yy err, sigma_xx err, settlement rel. err, steps)")
for name in case.INTERPS:
    d = s[name]
    cells = "  ".join(f"{e:.4f} {x:.4f} {st:+.4f} {n:6d}"
                      for e, x, st, n in zip(d["err"], d["sxx"], d["settle"], d["steps"]))
    print(f"{name:7s} {d['order']:5.2f}  {cells}")

# %% [markdown]
# Measured at full size (E = 10 MPa, base strain 1.5 %, settlement 0.073 m):
# uGIMP meets the 2 % requirement at 32 cells (1.06 %, predicted 1.35 %).  Its
# apparent stall at 64 and 128 cells (1.28 %, 2.0 %) is the stopping test, not
# the method: kinetic < 1e-6 × strain energy stops the damped run before the
# static state as the resolution grows.  Run on (the next cell, uGIMP only, a
# stricter 1e-9 or a step limit) the error keeps falling at first order.
# Linear hats (mpm = gauss1) and the Gauss schemes have several per cent error
# already at 16–32 cells and, at 64–128 cells, do not settle, lose particles or
# invert (det F ≤ 0): the settlement is 0.47 h at 64 and 0.93 h at 128 cells,
# particles and Gauss points cross cell boundaries, and the grid-crossing error
# (REFERENCES.md §3; the `homogeneous` case) drives them.  The fitted "orders" in
# the legend are therefore not convergence orders; see the table and the stiff
# column below.

# %%
strict = []
for ny in (NYS[:2] if quick() else NYS[1:]):
    r = case.run(replace(P, ny=ny, interp="ugimp", settle_tol=1e-9,
                         max_steps=20000 if quick() else 400000))
    strict.append((ny, case.error(r), r.steps, r.settled))
print("uGIMP, stopping test kinetic < 1e-9 strain (or the step limit):")
for ny, e, n, ok in strict:
    print(f"  ny = {ny:4d}: sigma_yy error {e:.4f}  steps {n:7d}  settled {ok}")

# %% [markdown]
# ## Stiff column: convergence without cell crossing
#
# To separate the discretisation error from grid crossing, the same confined
# column with E = 1 GPa settles by ρgH²/(2M) ≈ 0.7 mm, far below h at every
# resolution, so no particle domain crosses a cell boundary.  Every scheme then
# converges at about first order, as the CB-Geo hydrostatic column does with
# USF MPM (4.8 %, 2.3 %, 1.1 % for halved cells; REFERENCES.md §4b).  The
# failures of the soft column above are therefore grid-crossing errors, not an
# error of the update.

# %%
PS = replace(P, E=case.STIFF_E, settle_tol=case.STIFF_SETTLE_TOL, max_steps=400000)
ss = case.sweep(PS, nys=NYS)
fig, ax = plt.subplots(figsize=(5.5, 4.2))
for name in case.INTERPS:
    ax.loglog(ss["h"], ss[name]["err"], "o-", label=f"{name} (order {ss[name]['order']:.2f})")
ax.loglog(ss["h"], np.sqrt(3) * ss["h"] / (4 * P.H), "k:", label="sqrt(3) h / (4H)")
ax.set_xlabel("h [m]")
ax.set_ylabel("relative L2 error of sigma_yy")
ax.set_title("stiff column, E = %.0e Pa" % case.STIFF_E)
ax.legend(fontsize=7)
fig.tight_layout()
plt.show()
print("interp  order  " + "  ".join(f"ny={n:<8d}" for n in ss["ny"]))
for name in case.INTERPS:
    print(f"{name:7s} {ss[name]['order']:5.2f}  " + "  ".join(f"{e:.5f}   " for e in ss[name]["err"]))

# %% [markdown]
# ## Light nodes: free-standing column off the cell boundaries

# %%
PL = replace(P, config="light", ny=case.Params().ny)
rows = []
for name in (("ugimp", "mpm") if quick() else case.INTERPS):
    for mt in (1e-3, 0.0):
        r = case.run(replace(PL, interp=name, mass_tol=mt))
        meas, ex = case.settlement(r)
        rows.append((name, mt, r.settled, r.steps, case.speed_ratio(r), case.error(r),
                     case.error(r, base_skip=0.0), meas / ex - 1 if not r.failure else np.nan,
                     r.failure.split(":")[0]))
print("interp  mass_tol settled  steps  vmax/vbound  err(Y>=W)  err(all)  settle-err  failure")
for row in rows:
    print("{:7s} {:8.0e} {!s:7s} {:6d} {:11.3g} {:10.4f} {:9.4f} {:+10.4f}  {}".format(*row))

# %% [markdown]
# What the table shows (numbers at the default resolution, 32 cells over the height):
# with uGIMP and the default `mass_tol` the column settles (kinetic/strain < 1e-6)
# with the largest speed at 0.33 v_bound and the σyy error one width above the base
# within 2 %; with `mass_tol = 0` one particle next to the fixed base keeps
# rattling, kinetic/strain stays near 1e-5 and the run does not settle within the
# step limit (no particle is thrown off, but the state is not static).  Linear hats
# (mpm = gauss1) fail with either `mass_tol`: the column never settles and a particle
# finally leaves the grid.  The Gauss schemes settle with either value (their
# stencils give no node a tiny mass here), but with σyy errors of 5–7 % from
# grid crossing.  The settlement is compared with ρgH²/(2M), M = E/(1−ν²); the fixed
# base stiffens the column slightly, so the measured value is a little smaller.

# %% [markdown]
# ## The test's criterion (defaults: confined, uGIMP, 32 cells)

# %%
res = case.run(case.Params())
print(f"sigma_yy error {case.error(res):.4f} (TOL {case.TOL}), lateral {case.lateral_error(res)}, "
      f"settlement {case.settlement(res)}, steps {res.steps}, wall {res.wall:.2f} s")
case.check(res)
