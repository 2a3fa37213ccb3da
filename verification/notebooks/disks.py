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
# # Verification: elastic disk collision, one shared field against multi-body contact
#
# Problem, the two ways for the disks to meet, what is exact (momentum, the
# rigid touch, the stencil overlap) and the contact detection, as the case
# module `verification/cases/disks.py` states them.  Measured below:
# kinetic, strain and total energy; first contact; the minimum of the
# kinetic energy; separation; the rebound ratio; the energy lost by the
# collision for FLIP and for PIC blends; and the momentum error.

# %%
# %matplotlib inline
from dataclasses import replace
import time

import matplotlib.pyplot as plt
import numpy as np

from verification.cases import INTERP_KINDS, describe, notebook_params, quick
from verification.cases import disks as case

describe(case)

# %%
t_start = time.perf_counter()
base = notebook_params(case.Params(), case.QUICK)
t_c = case.rigid_contact_time(base)
t_ov = {i: case.overlap_time(replace(base, interp=i)) for i in ("ugimp", "mpm")}
runs = {
    "contact, FLIP, uGIMP": case.run(base),
    "one field, FLIP, uGIMP": case.run(replace(base, contact=False)),
    f"contact, PIC {case.PIC}, uGIMP": case.run(replace(base, pic=case.PIC)),
    f"one field, PIC {case.PIC}, uGIMP": case.run(replace(base, pic=case.PIC, contact=False)),
    "contact, FLIP, MPM": case.run(replace(base, interp="mpm")),
    "one field, FLIP, MPM": case.run(replace(base, interp="mpm", contact=False)),
    "contact, FLIP, uGIMP, mass_tol 1e-3": case.run(replace(base, mass_tol=1e-3)),
}
ref = runs["contact, FLIP, uGIMP"]
print(f"{ref.n} particles, {len(ref.t) - 1} samples, {ref.wall:.2f} s per run; "
      f"t_c = {t_c:.4f} s; geometric overlap time: uGIMP {t_ov['ugimp']:.3f} s, "
      f"MPM {t_ov['mpm']:.3f} s")

# %% [markdown]
# ## Energies
#
# The kinetic energy falls while the strain energy rises. The kinetic energy is smallest
# near the greatest compression, and it recovers as the disks rebound. The dashed line
# marks t_c and the dotted line the geometric overlap time of uGIMP.

# %%
fig, axs = plt.subplots(2, 3, figsize=(14, 7), sharex=True)
pairs = [("contact, FLIP, uGIMP", "one field, FLIP, uGIMP"),
         (f"contact, PIC {case.PIC}, uGIMP", f"one field, PIC {case.PIC}, uGIMP"),
         ("contact, FLIP, MPM", "one field, FLIP, MPM")]
for col, names in enumerate(pairs):
    for row, name in enumerate(names):
        ax, r = axs[row, col], runs[name]
        ax.plot(r.t, r.kinetic, label="kinetic")
        ax.plot(r.t, r.strain, label="strain")
        ax.plot(r.t, r.total, "k", label="total")
        ax.axvline(t_c, color="gray", ls="--", lw=0.8)
        ax.axvline(t_ov["ugimp" if "uGIMP" in name else "mpm"], color="gray", ls=":", lw=0.8)
        ax.set_title(name, fontsize=9)
        ax.set_ylim(0, 3.3)
        if col == 0:
            ax.set_ylabel("energy [J/m]")
        if row == 1:
            ax.set_xlabel("t [s]")
axs[0, 0].legend(fontsize=8)
fig.tight_layout()

# %% [markdown]
# ## The measured figures
#
# Times are sample times (every 10 steps, 0.01 s).
# * `t_shared`: the first sample at which the two disks' stencils share a node.
# * `t_corr`: the first contact correction.
# * `t_KE`: the kinetic energy first falls by more than 0.1 %.
# * `t_sep`: the first sample after the kinetic-energy minimum from which no node is
#   corrected again (contact) or shared again (one field).
# * `rebound`: minus the final mean velocity of disk 1 along the diagonal, over its
#   initial value.
# * `loss`: 1 - E_end / E_0 (negative means energy was gained).
# * `dip`: the largest fall of the total energy during the collision.
# * `mom`: the momentum error.

# %%
def row(name, s):
    return (f"{name:38s} {s['t_shared']:6.3f} {s['t_corrected']:6.3f} {s['t_ke_drop']:6.3f} "
            f"{s['t_ke_min']:6.3f} {s['t_separation']:6.3f} {s['d_min']:6.3f} {s['d_end']:6.3f} "
            f"{s['rebound']:7.3f} {s['energy_loss']:+7.3f} {s['energy_dip']:6.3f} "
            f"{s['momentum']:8.1e}")


print(f"{'run':38s} {'t_shar':>6s} {'t_corr':>6s} {'t_KE':>6s} {'t_KEmn':>6s} {'t_sep':>6s} "
      f"{'d_min':>6s} {'d_end':>6s} {'rebound':>7s} {'loss':>7s} {'dip':>6s} {'mom':>8s}")
summaries = {name: case.summary(r) for name, r in runs.items()}
for name, s in summaries.items():
    print(row(name, s))
s = summaries["contact, FLIP, uGIMP"]
print(f"\ncontact, FLIP, uGIMP: first correction {s['t_corrected']:.3f} s = "
      f"{t_c - s['t_corrected']:.3f} s before t_c (geometric overlap {t_ov['ugimp']:.3f} s); "
      f"kinetic energy down 0.1 % at {s['t_ke_drop']:.3f} s")
print(f"error (momentum) = {case.error(ref):.2e}, TOL = {case.TOL:.0e}")

# %% [markdown]
# **Reading the table.**
# * **Contact with FLIP and uGIMP.** The disks rebound and separate. The momentum error
#   stays at round-off. The energy after separation is about 7 % below the initial
#   2.600 J/m (the seed's velocity detection: 0.6 %, but it blows up on finer grids; the
#   loss falls to 2.8 % on 80 cells a side), and the rebound ratio is about 0.81: most of
#   the rest stays in the disks as vibration.
# * **Detection at the touch.** The first correction comes within one cell of approach
#   (0.18 s at h = 0.05) of t_c, about 0.5 s after the stencils first share a node; the
#   seed's velocity detection engaged at the overlap time (last section).
# * **One shared field.** The first KE drop comes later than with contact. With FLIP the
#   particle velocities change only through the nodal forces, which arise once the common
#   nodal velocity has strained the disks. In contact runs the correction changes the
#   nodal velocities at once. After separation the one-field run has *gained* energy (about
#   12 % with uGIMP). Its rebound ratio is higher.
# * **Standard MPM.** Both the one-field run and the contact run gain about 20 % energy:
#   particles crossing cell boundaries produce force noise.
# * **Total energy during the collision.** In every run the total falls by 20-30 % while
#   the disks are compressed and comes back as they separate. The kinetic plus strain
#   energy of the particles is not exactly what the discrete update conserves. A single
#   disk compressed radially dips by about 5 % in the same way.
# * **Light-node guard.** With mass_tol = 1e-3 the momentum error is about 1e-4: nodes
#   that a stencil barely reaches get no force. The case therefore runs with mass_tol = 0.

# %% [markdown]
# ## Snapshots
#
# Particles coloured by body, from the contact run with FLIP and uGIMP and from the
# one-field run with FLIP and uGIMP.

# %%
names = ["contact, FLIP, uGIMP", "one field, FLIP, uGIMP"]
times = sorted(ref.snapshots)
fig, axs = plt.subplots(len(names), len(times), figsize=(2.3 * len(times), 2.3 * len(names) + 0.3))
for i, name in enumerate(names):
    for j, ts in enumerate(times):
        ax = axs[i, j]
        pos, body = runs[name].snapshots[ts]
        ax.scatter(pos[:, 0], pos[:, 1], c=np.where(body == 0, "tab:blue", "tab:orange"), s=2)
        ax.set_xlim(0, 1)
        ax.set_ylim(0, 1)
        ax.set_aspect("equal")
        ax.set_xticks(np.arange(0, 1.01, base.h), minor=True)
        ax.set_yticks(np.arange(0, 1.01, base.h), minor=True)
        ax.grid(which="minor", lw=0.2)
        ax.tick_params(labelsize=6)
        ax.set_title(f"{name.split(',')[0]}, t = {ts:g} s", fontsize=8)
fig.tight_layout()

# %% [markdown]
# ## Energy lost against the PIC fraction
#
# The PIC part of the velocity update (v_p = (1 - a) v_FLIP + a sum N v_i) dissipates
# whatever the grid cannot represent. The figure shows the energy lost by t_end
# (1 - E_end / E_0) and the rebound ratio against the PIC fraction a, with contact and
# with one field.
#
# Rigid flight loses nothing, so the loss is the collision's. With contact, even
# a = 0.001 loses 20 % of the energy. The contact-corrected body fields differ strongly
# from the particles' FLIP velocities near the interface, and PIC discards that difference.
#
# Contact runs whose first correction comes later than one cell of approach after t_c are
# drawn as open circles: in those the disks interpenetrated before contact engaged.

# %%
pics = (0.0, 0.001, 0.01, 0.05, 1.0) if quick() else \
    (0.0, 0.001, 0.002, 0.005, 0.01, 0.02, 0.05, 0.1, 0.2, 0.5, 1.0)
sweep = case.pic_sweep(base, pics=pics)
fig, axs = plt.subplots(1, 2, figsize=(11, 3.8))
for contact, marker in ((True, "o"), (False, "s")):
    rows = [s for s in sweep if s["contact"] == contact]
    a = np.array([max(s["pic"], 3e-4) for s in rows])
    loss = np.array([s["energy_loss"] for s in rows])
    reb = np.array([s["rebound"] for s in rows])
    late = np.array([contact and s["t_corrected"] > t_c + case.touch_window(base)
                     for s in rows])
    lab = "contact" if contact else "one field"
    for ax, y in ((axs[0], loss), (axs[1], reb)):
        line, = ax.plot(a, y, marker + "-", label=lab)
        if late.any():
            ax.plot(a[late], y[late], marker, mfc="white", mec=line.get_color(), ms=9)
for ax, lab in ((axs[0], "energy lost 1 - E_end / E_0"), (axs[1], "rebound ratio")):
    ax.set_xscale("log")
    ax.set_xlabel("PIC fraction (FLIP plotted at 3e-4)")
    ax.set_ylabel(lab)
    ax.axhline(0, color="gray", lw=0.5)
    ax.legend(fontsize=8)
fig.tight_layout()
print(f"{'contact':>8s} {'pic':>6s} {'loss':>7s} {'rebound':>8s} {'t_shared':>8s} "
      f"{'t_corr':>7s} {'d_min':>6s} {'d_end':>6s}")
for s in sweep:
    print(f"{str(s['contact']):>8s} {s['pic']:6.3f} {s['energy_loss']:+7.3f} {s['rebound']:8.3f} "
          f"{s['t_shared']:8.3f} {s['t_corrected']:7.3f} {s['d_min']:6.3f} {s['d_end']:6.3f}")

# %% [markdown]
# ## Sensitivity of the FLIP contact result to dt, and a finer grid
#
# The energy change after separation with contact depends on the time step. The bound
# `ENERGY_TOL` of the case describes the default run (dt = 1 ms), not a converged
# value. The one-field result hardly depends on dt.
#
# At h = 0.025 m (1624 particles) the contact run with the seed's velocity detection did
# not finish (a particle near the interface inverted or left the grid during the
# rebound); with the domain detection it completes (next section for all grids).

# %%
dts = (2e-3, 1e-3) if quick() else (2e-3, 1e-3, 5e-4, 2.5e-4)
for contact in (True, False):
    for dt in dts:
        s = case.summary(case.run(replace(base, dt=dt, contact=contact, every=max(1, int(round(1e-2 / dt))))))
        print(f"{'contact' if contact else 'one field':9s} dt = {dt:.2e} s: loss {s['energy_loss']:+.4f}, "
              f"rebound {s['rebound']:.3f}, first correction {s['t_corrected']:.3f} s")
fine = case.run(replace(base, h=0.025))
s = case.summary(fine)
print(f"\nh = 0.025, contact: {fine.n} particles, reached t = {fine.t[-1]:.2f} s; "
      f"{'failure: ' + fine.failure[:160] if fine.failure else 'completed'}")
if fine.failure:
    print(f"  total energy before the failure: {fine.total.max() / fine.total[0]:.3g} x E_0")
else:
    print(f"  loss {s['energy_loss']:+.4f}, rebound {s['rebound']:.3f}, momentum {s['momentum']:.1e}")

# %% [markdown]
# ## Contact engages for every PIC blend (a fixed bug)
#
# A node is released as tensile when the nodal normal traction t_n exceeds a small
# tolerance. That tolerance was once zero: in rigid flight the stress is round-off
# (about 1e-13 Pa) of either sign, and with pic = 0.05 (and 0.1, 0.5) the first contact
# nodes looked tensile and stayed uncorrected; the disks passed into each other (smallest
# centre distance 0.24 m against 0.37 m with FLIP). The tolerance is now 1e-9 times the
# largest Young's modulus of the scene (a strain of 1e-9), far above round-off and far
# below any real tension. The run below checks it.

# %%
bad = case.summary(case.run(replace(base, pic=0.05)))
print(f"pic 0.05: first shared {bad['t_shared']:.3f} s, first correction {bad['t_corrected']:.3f} s, "
      f"smallest centre distance {bad['d_min']:.3f} m (FLIP {summaries['contact, FLIP, uGIMP']['d_min']:.3f} m)")
print(f"notebook time {time.perf_counter() - t_start:.1f} s")

# %% [markdown]
# ## Detection: the particle domains against the seed's velocity test
#
# With the velocity test alone (`detect="velocity"`, the seed's algorithm, here with its
# York normals and every body at every node) a node is a contact node as soon as both
# bodies have mass there, i.e. when the stencils overlap, up to about three cells
# (uGIMP, along the diagonal) before the surfaces touch; on 40 cells a side the disks
# then gain energy from step ~2000 and the run blows up. `gap = 1` adds the centroid
# displacement test (a body is corrected only where the other body's mass centroid at the
# node lies within one cell of its own along the normal). The default tests the particle
# domains themselves.

# %%
variants = {"domains (default)": {},
            "velocity (seed)": dict(detect="velocity", normals="hierarchy", min_share=0.0),
            "velocity + gap 1": dict(detect="velocity", normals="hierarchy", min_share=0.0,
                                     gap=1.0)}
print(f"{'detection':>18} {'h':>6} {'first correction [s]':>21} {'KE min [s]':>11} "
      f"{'rebound':>8} {'1 - E_end/E_0':>14}")
def summary_or_failure(head, p):
    """The summary of a run, or None after printing its failure."""
    rr = case.run(p)
    if rr.failure:
        print(f"{head}  failed: {rr.failure[:70]}")
        return None
    return case.summary(rr)


for label, kw in variants.items():
    for h in (0.05, 0.025):
        ss = summary_or_failure(f"{label:>18} {h:6.3f}", replace(base, h=h, **kw))
        if ss:
            print(f"{label:>18} {h:6.3f} {ss['t_corrected']:21.3f} {ss['t_ke_min']:11.3f} "
                  f"{ss['rebound']:8.3f} {ss['energy_loss']:+14.4f}")
print(f"rigid-motion touch: {case.rigid_contact_time(base):.3f} s")

# %% [markdown]
# ## Every grid and interpolation with the default contact
#
# Energy lost, momentum, and the first correction against the rigid touch, on 20, 40 and
# 80 cells a side. The bounds of the test (`GRID_LOSS`) are beside the measured values
# in the case module; every run completes and the losses fall with h.

# %%
grid_hs = (0.05,) if quick() else (0.05, 0.025, 0.0125)
print(f"{'h':>7} {'interp':>7} {'loss':>8} {'momentum':>9} {'first corr. - t_c [s]':>22}")
for h in grid_hs:
    for interp in INTERP_KINDS:
        ss = summary_or_failure(f"{h:7.4f} {interp:>7}", replace(base, h=h, interp=interp))
        if ss:
            print(f"{h:7.4f} {interp:>7} {ss['energy_loss']:+8.4f} {ss['momentum']:9.1e} "
                  f"{ss['t_corrected'] - t_c:+22.3f}")

# %% [markdown]
# ## Result: the test's criterion (contact, FLIP, uGIMP at the defaults)

# %%
case.check(runs["contact, FLIP, uGIMP"])
