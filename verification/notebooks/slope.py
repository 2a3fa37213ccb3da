# %% [markdown]
# # Drained sand slope: stable below φ, fails above
#
# Material, geometry, the infinite-slope closed form, the two-stage
# procedure, the measures and the pass/fail criterion, as the case module
# `verification/cases/slope.py` states them.  Below: the stable and the
# failing slope at the fine cells, then a sweep of β.

# %%
from dataclasses import replace

import matplotlib.pyplot as plt
import numpy as np

from verification.cases import describe, notebook_params, quick
from verification.cases import slope as case

describe(case)

# %%
P = notebook_params(case.Params(), case.QUICK)
PF = P if quick() else replace(P, **case.FULL)          # the fine run of the figures
BETAS = case.QUICK_BETAS if quick() else case.BETAS
print(P)
print("fine run:", PF.h, "m cells; dt =", case.time_step(PF), "s")
print("D_fail = %.3f m, D_stable = %.3f m" % (case.d_fail(P), case.d_stable(P)))

# %% [markdown]
# ## The stable and the failing slope

# %%
# the sweep at the fine cells (it holds the stable and the failing slope)
rows_fine, res = case.sweep(PF, BETAS)
rs, rf = res.runs[P.beta_stable], res.runs[P.beta_fail]
for r in (rs, rf):
    s = case.summary(r, PF)
    print(f"beta {r.beta:4.1f}  FS {s['FS']:.3f}  max disp {s['disp_max']:.3f} m  "
          f"p99 {s['disp_p99']:.3f} m  elastic {s['elastic']:.4f} m  "
          f"angle {s['angle0']:.1f} -> {s['angle']:.1f} deg  max eps_p {s['eps_p_max']:.2f}  "
          f"K max/end {s['K_max']:.3g}/{s['K_end']:.3g} J/m  wall {s['wall']:.1f} s")

# %%
fig, axes = plt.subplots(2, 2, figsize=(13, 6.5), sharex="col")
for col, r in enumerate((rs, rf)):
    for row, (pos, title) in enumerate(((r.pos0, "settled (elastic)"), (r.pos, f"after {PF.T:g} s"))):
        ax = axes[row, col]
        ep = r.eps_p if row else np.zeros_like(r.eps_p)
        sc = ax.scatter(pos[:, 0], pos[:, 1], c=np.log10(np.maximum(ep, 1e-4)), s=1.5,
                        cmap="viridis", vmin=-3, vmax=0.5)
        ax.set_aspect("equal")
        ax.set_title(f"beta = {r.beta:g} deg, {title}")
        ax.set_ylabel("y [m]")
axes[1, 0].set_xlabel("x [m]")
axes[1, 1].set_xlabel("x [m]")
fig.colorbar(sc, ax=axes, label="log10 equivalent plastic strain (state 0)", shrink=0.8)
plt.show()

# %%
fig, axes = plt.subplots(1, 2, figsize=(13, 3.6))
for ax, r in zip(axes, (rs, rf)):
    for pos, lab in ((r.pos0, "before"), (r.pos, "after")):
        xs, ys = case.surface(pos, PF)
        ax.plot(xs, ys, label=lab)
    xt = PF.crest + PF.H / np.tan(np.radians(r.beta))
    xr = xt - PF.H / 2 / np.tan(np.radians(PF.phi))
    ax.plot([xr, xr + PF.H / np.tan(np.radians(PF.phi))], [PF.base + PF.H, PF.base], "k:",
            label="phi through the mid-height")
    ax.set_aspect("equal")
    ax.set_title(f"ground surface, beta = {r.beta:g} deg (final {case.slope_angle(r.pos, PF):.1f} deg)")
    ax.set_xlabel("x [m]")
    ax.legend(fontsize=8)
plt.show()

# %%
fig, axes = plt.subplots(1, 2, figsize=(12, 3.8))
for r in (rs, rf):
    axes[0].semilogy(r.t, np.maximum(r.kinetic, 1e-3), label=f"beta = {r.beta:g}")
    axes[1].plot(r.t, r.umax, label=f"beta = {r.beta:g}")
axes[0].set_ylabel("kinetic energy [J/m]")
axes[1].set_ylabel("largest displacement [m]")
axes[1].axhline(case.d_fail(PF), color="r", lw=0.8, ls="--", label="D_fail")
axes[1].axhline(case.d_stable(PF), color="g", lw=0.8, ls="--", label="D_stable")
for ax in axes:
    ax.set_xlabel("t [s]")
    ax.legend(fontsize=8)
fig.tight_layout()
plt.show()

# %% [markdown]
# ## Sweep of the slope angle
#
# Final largest displacement against β at the default (coarse) cells and at the
# fine cells, with φ marked.

# %%
sweeps = {PF.h: rows_fine}
if PF.h != P.h:
    sweeps[P.h] = case.sweep(P, BETAS)[0]
fig, axes = plt.subplots(1, 2, figsize=(12, 4))
for h, rows in sweeps.items():
    b = [r["beta"] for r in rows]
    axes[0].semilogy(b, [r["disp_max"] for r in rows], "o-", label=f"max, h = {h:g} m")
    axes[0].semilogy(b, [max(r["disp_p99"], 1e-4) for r in rows], "s--", label=f"99 %, h = {h:g} m")
    axes[1].plot(b, [r["angle"] for r in rows], "o-", label=f"h = {h:g} m")
axes[1].plot(BETAS, BETAS, "k:", lw=0.8, label="unchanged")
for ax in axes:
    ax.axvline(P.phi, color="r", lw=0.8, label="phi")
    ax.set_xlabel("initial slope angle beta [deg]")
    ax.legend(fontsize=8)
axes[0].set_ylabel("final displacement [m]")
axes[1].set_ylabel("final slope angle [deg]")
fig.tight_layout()
plt.show()
print(" h [m]  beta   FS    max disp  p99 disp  angle0 angle  plastic>1%  K_end  wall")
for h, rows in sweeps.items():
    for r in rows:
        print(f" {h:5.2f} {r['beta']:5.1f} {r['FS']:5.2f} {r['disp_max']:9.3f} {r['disp_p99']:9.3f} "
              f"{r['angle0']:6.1f} {r['angle']:5.1f} {r['frac_plastic']:10.3f} "
              f"{r['K_end']:7.2f} {r['wall']:5.1f}")

# %% [markdown]
# ## The test's criterion (default parameters)

# %%
r0 = res if PF == P else case.run(P)
print(f"error = max({r0.runs[P.beta_stable].disp.max():.3f} / {case.d_stable(P):.3f}, "
      f"{case.d_fail(P):.3f} / {r0.runs[P.beta_fail].disp.max():.3f}) = {case.error(r0):.3f}  "
      f"(TOL {case.TOL})")
case.check(r0)
