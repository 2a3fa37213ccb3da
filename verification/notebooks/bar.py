# %% [markdown]
# # Axial vibration of an elastic bar
#
# Problem, closed form, error measure and time step, as the case module
# `verification/cases/bar.py` states them.  The sweeps below add the
# convergence in h for each interpolation (order from a least-squares fit of
# log e against log h) at two amplitudes: Tielen's $v_0 = 0.1$ (strain
# amplitude $v_0/c = 10^{-2}$, displacement amplitude $0.08$ m, i.e. $h/4$ at
# 78 cells: particles then cross cell boundaries) and $v_0 = 10^{-3}$ (no
# particle or Gauss point crosses a cell boundary up to 128 cells, and
# finite-strain effects are negligible).

# %%
from dataclasses import replace

import matplotlib.pyplot as plt
import numpy as np

from verification.cases import bar as case
from verification.cases import describe, notebook_params, quick

describe(case)

# %%
P = notebook_params(case.Params(), case.QUICK)
NXS = case.QUICK_NXS if quick() else case.NXS
print(P)
print("dt =", case.time_step(P), "s, period =", case.period(P), "s")

# %% [markdown]
# ## Convergence in h, Tielen amplitude v0 = 0.1 and small amplitude v0 = 1e-3

# %%
sweeps = {v0: case.sweep(replace(P, v0=v0), nxs=NXS) for v0 in (0.1, 1e-3)}

fig, axes = plt.subplots(1, 2, figsize=(11, 4.2), sharey=True)
for ax, (v0, s) in zip(axes, sweeps.items()):
    for name in case.INTERPS:
        ax.loglog(s["h"], s[name]["err"], "o-", label=f"{name} (order {s[name]['order']:.2f})")
    ax.loglog(s["h"], s["ugimp"]["err"][0] * (s["h"] / s["h"][0]) ** 2, "k:", label="slope 2")
    ax.set_xlabel("h [m]")
    ax.set_title(f"v0 = {v0:g}")
    ax.legend(fontsize=7)
axes[0].set_ylabel("RMS relative velocity L2 error")
fig.tight_layout()
plt.show()

# %%
for v0, s in sweeps.items():
    print(f"v0 = {v0:g}: error (energy drift per period)")
    print("interp  order  " + "  ".join(f"nx={n:<16d}" for n in s["nx"]))
    for name in case.INTERPS:
        cells = "  ".join(f"{e:.2e} ({d:+.1e})" for e, d in zip(s[name]["err"], s[name]["drift"]))
        print(f"{name:7s} {s[name]['order']:5.2f}  {cells}")
    print()

# %% [markdown]
# Reading the table: without cell crossing (v0 = 1e-3) all interpolations coincide
# (the particle domains and Gauss points stay in their cells, where all the stencils
# reduce to the linear hats) and the order is about 1.5: the error is concentrated in
# the first cell at each fixed end, where the particle velocity error is O(h), and a
# layer of width h with an O(h) error gives O(h^1.5) in L2. At v0 = 0.1, once
# particles (mpm = gauss1) or Gauss points (gauss2..4) cross cell boundaries the error
# jumps to 0.1–0.2 and grows with refinement (the grid-crossing error); uGIMP keeps
# converging until finite-strain effects (strain amplitude 1 %) give a floor of about
# 1.5e-3 against the small-strain closed form.

# %% [markdown]
# ## Energy over several periods (default resolution)

# %%
fig, ax = plt.subplots(figsize=(6, 3.5))
for name in ("ugimp", "mpm", "gauss2"):
    r = case.run(replace(P, interp=name, periods=5))
    e0 = case.energy_exact(r.params)
    ax.plot(r.t / case.period(P), r.energy / e0 - 1, label=name)
ax.set_xlabel("t / T")
ax.set_ylabel("E_total / (rho A v0^2 L / 4) - 1")
ax.legend()
fig.tight_layout()
plt.show()

# %% [markdown]
# ## Update schemes and the PIC fraction (default resolution)
#
# USF, USL and MUSL with pure FLIP and with a PIC share in the particle
# velocity update.  FLIP conserves the energy of the vibration to 1e-5 per
# period; any PIC share removes energy every step, and pure PIC damps the bar
# within a few periods.

# %%
print("scheme   pic    error      energy drift / period")
for sch in ("usf", "usl", "musl"):
    for pic in (0.0, 0.05, 1.0):
        r = case.run(replace(P, scheme=sch, pic=pic))
        print(f"{sch:6s} {pic:5.2f}  {case.error(r):.3e}  {case.energy_drift(r):+.3e}")

# %% [markdown]
# ## The test's criterion (defaults: uGIMP, 64 cells, v0 = 0.1)

# %%
res = case.run(case.Params())
print(f"error {case.error(res):.3e} (TOL {case.TOL:.1e}), energy drift per period "
      f"{case.energy_drift(res):+.2e} (ENERGY_TOL {case.ENERGY_TOL:.0e}), wall {res.wall:.2f} s")
case.check(res)
