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
# # Verification: Mohr–Coulomb element tests in plane strain
#
# One material point of `pympm.MohrCoulomb` driven by `Simulation.drive`:
# the driver, the materials, the closed forms of (1) biaxial compression at
# constant confinement and (2) simple shear, the error measure and its
# tolerance, as the case module `verification/cases/mc_element.py` states
# them.

# %%
# %matplotlib inline
import math
import time
from dataclasses import replace

import matplotlib.pyplot as plt
import numpy as np

from verification.cases import describe, notebook_params, quick
from verification.cases import mc_element as case

describe(case)

# %%
t_start = time.perf_counter()
params = notebook_params(case.Params(), case.QUICK)
result = case.run(params)
B = {n: case.biaxial_summary(h, params) for n, h in result.biaxial.items()}
Sh = {n: case.shear_summary(h, params) for n, h in result.shear.items()}
print(f"de = {params.de:g} per step, {result.seconds:.2f} s")

# %% [markdown]
# ## Predicted vs measured

# %%
print(f"{'biaxial':11s} {'s1 exact [kPa]':>14s} {'measured':>11s} {'rel err':>9s} {'bound':>9s}"
      f" {'discrete':>9s} {'sin psi':>8s} {'dev/dgam':>10s} {'err':>8s} {'-L11/L22':>9s} {'m':>6s}"
      f" {'regions':>8s}")
for n, s in B.items():
    print(f"{n:11s} {s['s1_exact'] / 1e3:14.4f} {s['s1_measured'] / 1e3:11.4f} {s['s1_relerr']:9.2e}"
          f" {s['pushforward_bound']:9.2e} {s['discrete_relerr']:9.1e} {s['sin_psi']:8.5f}"
          f" {s['ratio']:10.7f} {s['ratio_err']:8.1e} {s['rate_ratio']:9.4f} {s['m']:6.3f}"
          f" {str(s['regions']):>8s}")
print("\n(discrete: against the exact plateau of the update, (-k p0 r - sigma_c) r)")
for n, s in B.items():
    print(f"{n:11s} sigma_zz: small-strain at yield {s['szz_yield_exact'] / 1e3:.2f} kPa, "
          f"measured at first yield {s['szz_first_yield'] / 1e3:.2f}, at the end "
          f"{s['szz_end'] / 1e3:.2f}; intermediate on the plateau: {s['zz_intermediate']}; "
          f"|de2^p|/dgamma {s['ep2_rel']:.1e}; f(S) {s['f_S_rel']:.1e}; "
          f"material vs mohr_coulomb_return {s['return_diff']:.1e}; "
          f"state 1 / gamma^p {s['ratio_state']:.7f}; state 0 / gamma^p {s['state0_per_gamma']:.5f} "
          f"(sqrt(1/3 + sin^2 psi/9) = {math.sqrt(1 / 3 + s['sin_psi'] ** 2 / 9):.5f}); "
          f"trials/step {s['trials_mean']:.2f} (max {s['trials_max']})")

print(f"\n{'shear':8s} {'tau(-p0) [kPa]':>14s} {'tau pred end':>12s} {'measured':>10s} {'rel err':>9s}"
      f" {'bound':>9s} {'f(S)':>8s} {'f(sigma)':>9s} {'dev/dgam':>9s} {'s3 axis start/end [deg]':>24s}"
      f" {'coaxial':>8s} {'tau growth':>10s}")
for n, s in Sh.items():
    print(f"{n:8s} {s['tau_exact_p0'] / 1e3:14.4f} {s['tau_pred_end'] / 1e3:12.4f}"
          f" {s['tau_measured'] / 1e3:10.4f} {s['tau_relerr']:9.2e} {s['pushforward_bound']:9.2e}"
          f" {s['f_S_rel']:8.1e} {s['f_sigma_rel']:9.1e} {s['ratio']:9.2e}"
          f" {s['angle_first']:11.4f} /{s['angle_end']:9.4f} {s['coaxial_deg']:8.1e}"
          f" {s['tau_growth']:10.2e}")
print("\n(tau pred end: c cos phi - s_m sin phi with the measured s_m; the sand has no plateau, "
      "tau growth over the last quarter)")
bnd = case.bounds(result)
print("\nerror / own bound:")
for k, (e, b) in bnd.items():
    print(f"  {k:38s} {e:9.2e}  bound {b:8.1e}  ({e / b:5.2f})")
print(f"\nerror = {case.error(result):.3e}, TOL = {case.TOL:.1e}")

# %% [markdown]
# ## Stress–strain curves with the predicted limits

# %%
colors = {"sand": "C1", "clay": "C0", "associated": "C2", "tresca": "C3"}
fig, axs = plt.subplots(1, 3, figsize=(14, 3.8))
ax = axs[0]
for n, h in result.biaxial.items():
    ea, el = case.axial_strain(h)
    ax.plot(100 * ea, -h["stress"][:, 1] / 1e3, color=colors[n], label=f"{n}: -sigma_yy")
    ax.plot(100 * ea, -h["stress"][:, 2] / 1e3, color=colors[n], ls=":", lw=1)
    ax.axhline(-B[n]["s1_exact"] / 1e3, color=colors[n], ls="--", lw=0.8)
ax.set_xlabel("axial strain -ln F22 [%]")
ax.set_ylabel("stress [kPa]")
ax.set_title("biaxial: -sigma_yy (solid), -sigma_zz (dotted),\nk p0 + sigma_c (dashed)")
ax.legend(fontsize=7)
ax = axs[1]
for n, h in result.biaxial.items():
    ea, el = case.axial_strain(h)
    ev = el - ea                                  # ln det F
    ax.plot(100 * ea, 100 * ev, color=colors[n], label=n)
ax.set_xlabel("axial strain [%]")
ax.set_ylabel("volumetric strain ln J [%] (dilation > 0)")
ax.set_title("biaxial: volume change")
ax.legend(fontsize=7)
ax = axs[2]
for n, h in result.shear.items():
    ps = case.principal(h["stress"])
    tau = 0.5 * (ps[:, 2] - ps[:, 0])
    ax.plot(100 * case.shear_strain(h), tau / 1e3, color=colors[n], label=n)
    if case.MATERIALS[n][2] == 0.0:
        sm = 0.5 * (ps[:, 2] + ps[:, 0])
        pred = [case.exact(params, n, "shear", v)["tau"] for v in sm]
        ax.plot(100 * case.shear_strain(h), np.array(pred) / 1e3, color=colors[n], ls="--", lw=0.8)
ax.set_xlabel("shear strain gamma = F12 [%]")
ax.set_ylabel("tau = (s3 - s1)/2 [kPa]")
ax.set_title("simple shear; dashed: c cos phi - s_m sin phi")
ax.legend(fontsize=7)
fig.tight_layout()
fig.savefig("/tmp/mc_element_curves.png", dpi=90)

# %% [markdown]
# ## Stress paths: meridian plane and π-plane
#
# Meridian plane p = −tr σ/3, q = √(3 J2), with the compression (s2 = s3) and
# extension (s1 = s2) meridians of each material; plane-strain paths lie
# between them.  π-plane: the deviatoric part of the principal stresses
# (in-plane larger, in-plane smaller, σ_zz) projected, with the Mohr–Coulomb
# section at the final mean pressure (normalized by (k − 1)p + σc).

# %%
def meridians(name, pmax):
    c, phi, psi = case.MATERIALS[name]
    k, sc, m, _ = case.mc_constants(c, phi, psi)
    t = np.linspace(-pmax * 1.3, 0.0 if k > 1 else 0.0, 200)
    if k > 1:
        t = np.linspace(-pmax * 1.3, sc / (k - 1), 200)
    s1 = k * t - sc                               # compression: s2 = s3 = t
    pc, qc = -(s1 + 2 * t) / 3, t - s1
    s3 = (t + sc) / k                             # extension: s1 = s2 = t
    pe, qe = -(2 * t + s3) / 3, s3 - t
    return pc, qc, pe, qe


def pi_xy(sig):
    a, b, z = [], [], []
    xx, yy, zz, xy = sig.T
    mm, r = 0.5 * (xx + yy), np.hypot(0.5 * (xx - yy), xy)
    hi, lo = mm + r, mm - r
    return (hi - lo) / math.sqrt(2), (2 * zz - hi - lo) / math.sqrt(6)


def pi_section(name, p):
    c, phi, psi = case.MATERIALS[name]
    k, sc, m, _ = case.mc_constants(c, phi, psi)
    th = np.linspace(0, 2 * np.pi, 721)
    e1, e2 = np.array([1, -1, 0]) / math.sqrt(2), np.array([-1, -1, 2]) / math.sqrt(6)
    n = np.outer(np.cos(th), e1) + np.outer(np.sin(th), e2)
    ns = np.sort(n, axis=1)
    rho = ((k - 1) * p + sc) / (k * ns[:, 2] - ns[:, 0])
    return rho * np.cos(th), rho * np.sin(th)


fig, axs = plt.subplots(1, 3, figsize=(14, 4.2))
for col, (label, runs) in enumerate((("biaxial", result.biaxial), ("simple shear", result.shear))):
    ax = axs[0]
    for n, h in runs.items():
        p, q = case.meridian(h["stress"])
        ax.plot(p / 1e3, q / 1e3, color=colors[n], ls="-" if col == 0 else "-.",
                label=f"{label}: {n}")
ax = axs[0]
for n in sorted(set(result.biaxial) | set(result.shear)):
    pmax = max(case.meridian(h["stress"])[0].max() for h in list(result.biaxial.values())
               + list(result.shear.values()))
    pc, qc, pe, qe = meridians(n, pmax)
    ax.plot(pc / 1e3, qc / 1e3, color=colors[n], lw=0.7, ls="--")
    ax.plot(pe / 1e3, qe / 1e3, color=colors[n], lw=0.7, ls=":")
allp = np.concatenate([case.meridian(h["stress"])[0] for h in list(result.biaxial.values())
                       + list(result.shear.values())])
allq = np.concatenate([case.meridian(h["stress"])[1] for h in list(result.biaxial.values())
                       + list(result.shear.values())])
ax.set_xlim(0, 1.3 * allp.max() / 1e3)
ax.set_ylim(0, 1.3 * allq.max() / 1e3)
ax.set_xlabel("p = -tr(sigma)/3 [kPa]")
ax.set_ylabel("q = sqrt(3 J2) [kPa]")
ax.set_title("meridian plane (dashed: compression,\ndotted: extension meridian)")
ax.legend(fontsize=6)
for col, (label, runs) in enumerate((("biaxial", result.biaxial), ("simple shear", result.shear))):
    ax = axs[1 + col]
    for n, h in runs.items():
        c, phi, psi = case.MATERIALS[n]
        k, sc, m, _ = case.mc_constants(c, phi, psi)
        pend = case.meridian(h["stress"][-1])[0]
        scale = (k - 1) * pend + sc
        x, y = pi_xy(h["stress"])
        ax.plot(x / scale, y / scale, color=colors[n], label=n)
        ax.plot(x[-1] / scale, y[-1] / scale, "o", color=colors[n], ms=4)
        sx, sy = pi_section(n, pend)
        ax.plot(sx / scale, sy / scale, color=colors[n], lw=0.7, ls="--")
    ax.set_aspect("equal")
    ax.axhline(0, color="gray", lw=0.4)
    ax.axvline(0, color="gray", lw=0.4)
    ax.set_xlabel("(s_hi - s_lo)/sqrt2 / ((k-1)p + sigma_c)")
    ax.set_ylabel("(2 s_zz - s_hi - s_lo)/sqrt6 / (...)")
    ax.set_title(f"pi-plane, {label}: MC section at the final p")
    ax.legend(fontsize=7)
fig.tight_layout()
fig.savefig("/tmp/mc_element_paths.png", dpi=90)

# %% [markdown]
# ## Dilatancy and principal axes
#
# Left: accumulated εvᵖ against γᵖ (recovered total-minus-elastic strains) with
# slope sin ψ.  Right, simple shear: the axis of s3 (most tensile in-plane
# principal stress) starts at 45° (isotropic start, pure-shear increment) and
# turns towards x by O(γ) through the convective terms of the push-forward;
# the plastic strain increment stays coaxial with the returned stress S.

# %%
fig, axs = plt.subplots(1, 2, figsize=(11, 3.8))
ax = axs[0]
for label, runs, ls in (("biaxial", result.biaxial, "-"), ("shear", result.shear, "-.")):
    for n, h in runs.items():
        pl = case.plastic_steps(h)
        g = np.cumsum(np.where(pl, h["dgamma"], 0.0))
        ev = np.cumsum(np.where(pl, h["dev"], 0.0))
        ax.plot(100 * g, 100 * ev, color=colors[n], ls=ls, label=f"{label}: {n}")
        ax.plot(100 * g[[0, -1]], 100 * g[[0, -1]] * case.mc_constants(*case.MATERIALS[n])[3],
                "k:", lw=0.8)
ax.set_xlabel("gamma^p = e3^p - e1^p [%]")
ax.set_ylabel("e_v^p [%]")
ax.set_title("plastic dilatancy (dotted: slope sin psi)")
ax.legend(fontsize=7)
ax = axs[1]
for n, h in result.shear.items():
    ax.plot(100 * case.shear_strain(h)[1:], h["angle_sigma"][1:], color=colors[n], label=f"{n}: sigma")
    pl = case.plastic_steps(h)
    ax.plot(100 * case.shear_strain(h)[1:][pl][::50], h["angle_dep"][pl][::50], ".",
            color=colors[n], ms=3, label=f"{n}: de^p")
ax.axhline(45, color="k", ls="--", lw=0.7, label="axes of D (45 deg)")
ax.set_xlabel("gamma [%]")
ax.set_ylabel("angle of the s3 axis to x [deg]")
ax.set_title("simple shear: principal axes")
ax.legend(fontsize=7)
fig.tight_layout()

# %% [markdown]
# ## The plateau error is the push-forward of the last increment: first order in de
#
# The biaxial sand and the Tresca shear plateaus at several strain increments;
# the error divided by de should be constant (about 2(1 + m) for the biaxial
# plateau, (1 + |S_yy|/τ) for the shear).

# %%
des = (8e-5, 4e-5, 2e-5) if quick() else (8e-5, 4e-5, 2e-5, 1e-5, 5e-6)
rows = []
for de in des:
    p = replace(params, de=de, biaxial=("sand",), shear=("tresca",),
                biaxial_strain=0.02, shear_strain=0.03)
    r = case.run(p)
    eb = case.biaxial_summary(r.biaxial["sand"], p)["s1_relerr"]
    es = case.shear_summary(r.shear["tresca"], p)["tau_relerr"]
    rows.append((de, eb, es))
    print(f"de = {de:7.1e}: biaxial sand {eb:.3e} ({eb / de:.3f} de), "
          f"Tresca shear {es:.3e} ({es / de:.3f} de)")
rows = np.array(rows)
fig, ax = plt.subplots(figsize=(5, 3.6))
ax.loglog(rows[:, 0], rows[:, 1], "o-", label="biaxial sand, s1 plateau")
ax.loglog(rows[:, 0], rows[:, 2], "s-", label="Tresca shear, tau plateau")
ax.loglog(rows[:, 0], case.TOL / params.de * rows[:, 0], "k--", label="TOL / de x de")
ax.set_xlabel("strain increment per step de")
ax.set_ylabel("plateau relative error")
ax.legend(fontsize=7)
fig.tight_layout()
order = np.polyfit(np.log(rows[:, 0]), np.log(rows[:, 1]), 1)[0]
print(f"fitted order (biaxial): {order:.3f}")

# %% [markdown]
# ## Edge case: ν = 0 puts the elastic path on an edge
#
# With ν = 0 the small-strain elastic path keeps σ_zz = σ_xx = −p0, i.e.
# s2 = s3: the compression line.  On that line (−σc + k t, t, t) with t = −p0
# the limit is the same s1 = −(k p0 + σc).  What the driver does: the returned
# S has S_xx = −p0 r with r = ΔF22/ΔF11 < 1, slightly above S_zz = −p0, so the
# trial is strictly inside the plane region by O(de) and the return stays on
# the plane.

# %%
p = replace(params, nu=0.0, biaxial=("sand",), shear=())
r = case.run(p)
s = case.biaxial_summary(r.biaxial["sand"], p)
h = r.biaxial["sand"]
print(f"nu = 0: regions on the plateau {s['regions']}, s1 rel err {s['s1_relerr']:.2e} "
      f"(bound {s['pushforward_bound']:.2e}), dilatancy err {s['ratio_err']:.1e}, "
      f"S_zz - S_xx at the end {h['S'][-1, 2] - h['S'][-1, 0]:.3e} Pa")
assert s["s1_relerr"] < s["pushforward_bound"]
print(f"notebook time {time.perf_counter() - t_start:.1f} s")

# %% [markdown]
# ## Result: the test's criterion (every check within its bound, error < TOL)

# %%
case.check(result)
