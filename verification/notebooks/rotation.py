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
# # Verification 2: rigid spin and the objectivity of the stress update
#
# Problem, exact solution of the update, error measure and tolerance, as the
# case module `verification/cases/rotation.py` states them.

# %%
# %matplotlib inline
import time

import matplotlib.pyplot as plt
import numpy as np

from verification.cases import describe, notebook_params
from verification.cases import rotation as case

describe(case)

# %%
t_start = time.perf_counter()
params = notebook_params(case.Params(), case.QUICK)
result = case.run(params)
hist = case.errors_history(result)
nrev = case.steps_per_revolution(params)
rev = result.steps / nrev
print(f"w dt = {params.omega * params.dt:.4g}, {params.steps} steps = {params.steps / nrev:.3f} "
      f"revolutions, {result.seconds:.2f} s")

# %%
drift, fro_max = case.drift_per_revolution(result)
lag, lag3 = case.phase_lag(params, nrev)
detF = result.F[:, 0] * result.F[:, 3] - result.F[:, 1] * result.F[:, 2]
rows = [
    ("max stress error |sigma - R s0 R^T|_F / |s0|_F", hist["stress"].max()),
    ("max sigma_zz error / |s0|_F", hist["zz"].max()),
    ("max trace drift / |s0|_F", hist["trace"].max()),
    ("max Frobenius-norm drift (relative)", hist["frob"].max()),
    ("max von Mises drift / |s0|_F", hist["mises"].max()),
    ("Frobenius-norm drift per revolution (fit)", drift),
    ("phase lag per revolution N(a - atan a) [rad]", lag),
    ("  N a^3 / 3 [rad]", lag3),
    ("det F after one revolution, (1+a^2)^N", case.detF_growth(params, nrev)),
    ("stretch of F after one revolution, (1+a^2)^(N/2)",
     case.detF_growth(params, nrev) ** 0.5),
    ("det F measured at the end", detF[-1].max()),
    ("det F predicted at the end", case.detF_growth(params, params.steps)),
]
for name, v in rows:
    print(f"{name:55s} {v: .4e}")
print(f"\nerror = {case.error(result):.3e}, TOL = {case.TOL:.3e}")

# %%
fig, axs = plt.subplots(1, 2, figsize=(10, 3.6))
ax = axs[0]
for key, lab in (("stress", "stress error"), ("frob", "|sigma|_F drift"),
                 ("trace", "trace drift"), ("mises", "von Mises drift")):
    ax.semilogy(rev[1:], np.maximum(hist[key][1:], 1e-18), label=lab)
ax.semilogy(rev[1:], 8 * result.steps[1:] * case.EPS, "k--", label="8 N eps")
ax.set_xlabel("revolutions")
ax.set_ylabel("relative to |sigma0|_F")
ax.set_title("(a) driver with the transpose: round-off")
ax.legend(fontsize=7)
ax = axs[1]
s = result.stress[:, :, 0]
ax.plot(rev, s[:, 0] / 1e3, label="sxx")
ax.plot(rev, s[:, 1] / 1e3, label="syy")
ax.plot(rev, s[:, 3] / 1e3, label="sxy")
ax.plot(rev, s[:, 2] / 1e3, label="szz")
ex = np.array([case.exact(k, params, result.sigma0)[:, 0] for k in result.steps])
ax.plot(rev[::8], ex[::8, 0] / 1e3, "k.", ms=3, label="R s0 R^T")
ax.plot(rev[::8], ex[::8, 1] / 1e3, "k.", ms=3)
ax.plot(rev[::8], ex[::8, 3] / 1e3, "k.", ms=3)
ax.set_xlabel("revolutions")
ax.set_ylabel("stress [kPa]")
ax.set_title("particle 0")
ax.legend(fontsize=7, ncol=3)
fig.tight_layout()

# %% [markdown]
# ## Without the transpose (the misprint of Eq. 27), for comparison only
#
# dF S dF / dJ = R S R.  In 2D the symmetric deviatoric part D of S satisfies
# R D = D R^T, so R D R = D: the deviatoric stress does **not** rotate with the
# body, while the isotropic part p I becomes p R(2 theta): a skew-symmetric
# part appears and the symmetric part of the mean stress oscillates.  A second
# variant keeps the transpose but pushes sigma_zz forward as a 3x3 with
# dF_zz = 1: sigma_zz then decays by (1 + a^2)^-N.  Both computed in numpy.

# %%
n_cmp = int(min(params.steps, round(nrev)))
bad = case.no_transpose(params, result.sigma0, n_cmp)
zz = case.no_transpose(params, result.sigma0, n_cmp, zz_pushed=True)
k = np.arange(n_cmp + 1)
good = np.array([case.exact(j, params, result.sigma0)[:, 0] for j in k])
scale = case.frob(result.sigma0[:, :1])[0]
err_bad = np.sqrt((bad[:, 0, 0] - good[:, 0]) ** 2 + (bad[:, 1, 1] - good[:, 1]) ** 2
                  + (bad[:, 0, 1] - good[:, 3]) ** 2 + (bad[:, 1, 0] - good[:, 3]) ** 2) / scale
skew = np.abs(bad[:, 0, 1] - bad[:, 1, 0]) / scale
fig, ax = plt.subplots(figsize=(5.5, 3.6))
ax.plot(k / nrev, err_bad, label="no transpose: |sigma - R s0 R^T| / |s0|")
ax.plot(k / nrev, skew, label="no transpose: |s_xy - s_yx| / |s0|")
ax.plot(k / nrev, np.abs(zz[:, 2, 2] / result.sigma0[2, 0] - 1), label="3x3 push: |szz/szz0 - 1|")
ax.plot(k / nrev, np.full(len(k), case.error(result)), "k--", label="pympm (with transpose)")
ax.set_yscale("log")
ax.set_xlabel("revolutions")
ax.set_ylabel("relative error")
ax.set_title("Eq. 27 without the transpose")
ax.legend(fontsize=7)
fig.tight_layout()
print(f"after {n_cmp} steps: no-transpose error {err_bad[-1]:.3f}, max {err_bad.max():.3f}; "
      f"3x3 push: szz/szz0 = {zz[-1, 2, 2] / result.sigma0[2, 0]:.5f} "
      f"(predicted {(1 + (params.omega * params.dt) ** 2) ** -n_cmp:.5f})")

# %% [markdown]
# ## (b) Spinning elastic disk: full MPM, qualitative
#
# The disk of part (b) of the case: the centre stress against the static
# solution over time, and the stress field at the end.

# %%
dparams = notebook_params(case.DiskParams(), case.DISK_QUICK)
disk = case.run_disk(dparams)
rw2 = dparams.rho * dparams.omega ** 2 * dparams.radius ** 2
print(f"{disk['n']} particles, dt = {disk['dt']:.3g} s, {disk['steps']} steps; "
      f"rho w^2 R^2 = {rw2:.0f} Pa, static centre stress {disk['static']:.0f} Pa")
print(f"centre mean stress: max {disk['p_centre'].max():.0f} Pa = "
      f"{disk['p_centre'].max() / disk['static']:.2f} x static; min {disk['p_centre'].min():.0f} Pa")
print(f"max |sigma| anywhere: {disk['smax'].max():.0f} Pa = {disk['smax'].max() / rw2:.1f} rho w^2 R^2 "
      f"(at the staircase surface); kinetic energy {disk['kinetic'][0]:.2f} -> "
      f"{disk['kinetic'][-1]:.2f} J/m; mean det F at the end {disk['detF'][-1]:.5f}")

fig, axs = plt.subplots(1, 2, figsize=(10, 3.8))
ax = axs[0]
t = disk["t"] * dparams.omega / (2 * np.pi)
ax.plot(t, disk["p_centre"] / disk["static"], label="centre (r < 0.3 R) mean in-plane stress")
ax.plot(t, disk["smax"] / disk["static"] / 10, label="max |sigma| anywhere / 10")
ax.axhline(1, color="k", ls="--", label="static")
ax.axhline(2, color="gray", ls=":", label="2 x static")
ax.set_xlabel("revolutions")
ax.set_ylabel("stress / static centre stress")
ax.set_title("(b) spinning disk: stress stays bounded")
ax.legend(fontsize=7)
ax = axs[1]
c = disk["centre_xy"]
sp = disk["final_stress"]
sc = ax.scatter(disk["final_pos"][:, 0] - c[0], disk["final_pos"][:, 1] - c[1],
                c=0.5 * (sp[:, 0] + sp[:, 1]) / rw2, s=4, cmap="coolwarm", vmin=-2, vmax=2)
fig.colorbar(sc, ax=ax, label="mean in-plane stress / (rho w^2 R^2)")
ax.set_aspect("equal")
ax.set_title("final state")
fig.tight_layout()
print(f"notebook time {time.perf_counter() - t_start:.1f} s")

# %% [markdown]
# ## Result: the test's criterion

# %%
case.check(result)
