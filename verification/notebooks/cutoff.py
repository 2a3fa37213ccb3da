# %% [markdown]
# # The dilation cut-off: loosened sand becomes a new continuum
#
# **Model** (seed §3.2). A Mohr–Coulomb point carries the void ratio
# $e = (1 + e_0)\,J - 1$, $J = \det F$. When $e$ reaches $e_\max$ the point stops
# dilating (it returns with $\psi = 0$ from then on) and joins a new body, created on
# first use and ranked after every body in the contact hierarchy, so that the loose
# sand can slide over the dense sand beneath it. The paper uses $e_0 = 0.5$,
# $e_\max = 0.8$ and $\psi = 5°$; here $\psi = 20°$ and $e_\max = 0.6$ (element:
# 0.51) so that the cut-off is reached after a shear strain of tenths rather than
# units, and the check runs in seconds. The mechanism is the same.

# %%
from dataclasses import replace

import matplotlib.pyplot as plt
import numpy as np

from verification.cases import cutoff as case
from verification.cases import quick

# %% [markdown]
# ## 1. Element: one point, simple shear with a slight imposed expansion
#
# $L = \begin{pmatrix}0 & \dot\gamma\\ 0 & \dot\varepsilon\end{pmatrix}$ under an
# isotropic confinement of 1 MPa: $J = (1 + \Delta t\,\dot\varepsilon)^k$ crosses
# $(1 + e_\max)/(1 + e_0)$ at a known step. Before it, the plastic volumetric over the
# equivalent plastic strain increment is the flow rule's
# $\sin\psi / \sqrt{1/3 + \sin^2\psi/9}$; after it, zero.

# %%
er = case.run_element()
q = case.element_ratios(er)
print(f"cut at t = {q['t_cut']:.5f} s (predicted {er.t_cut_exact:.5f} s)")
print(f"dilatancy before: {q['before']:.6f} (flow rule {case.dilatancy(er.params.psi):.6f}); "
      f"largest plastic volumetric increment after: {q['after_max_dev']:.1e}")
fig, ax = plt.subplots(figsize=(6, 3.5))
ax.plot(er.eq_p, er.ev_p, "-")
k = q["k_cut"]
ax.plot(er.eq_p[k], er.ev_p[k], "ro", label="e reaches e_max")
ax.set_xlabel("equivalent plastic strain")
ax.set_ylabel("plastic volumetric strain")
ax.legend()
plt.show()

# %% [markdown]
# ## 2. Shear box: a sand layer sheared by a top plate
#
# A 2 × 0.4 m layer on a fixed base between smooth side walls (without them the
# cohesionless ends would slump), at rest under gravity ($\sigma_h = (1 - \sin\phi)
# \sigma_v$), sheared by a plate (the top node row between 0.2 m from either end moving
# at 0.05 m/s). Contact is on; the new body's friction against the dense sand is
# $\tan\phi$.

# %%
P = replace(case.Params(), **case.QUICK) if quick() else case.Params()
r = case.run(P)
print(f"bodies at the end: {r.bodies[-1]}, points past the cut-off: {r.n_cut[-1]}, "
      f"cut points exactly the new body: {r.consistent}, wall {r.seconds:.1f} s")
print(f"{'t [s]':>6} {'cut':>5} {'v loose / v plate':>18} {'v dense / v plate':>18}")
for t, n, vl, vd in zip(r.t, r.n_cut, r.v_loose, r.v_dense):
    print(f"{t:6.2f} {n:5d} {vl / P.plate_v:18.3f} {vd / P.plate_v:18.4f}")
print(f"error measure {case.error(r):.3f} (< {case.TOL} passes)")

fig, axs = plt.subplots(2, 1, figsize=(8, 5), sharex=True)
pos, body, e = r.final["pos"], r.final["body"], r.final["e"]
axs[0].scatter(pos[0], pos[1], c=np.where(body == 0, "0.3", "orange"), s=4)
axs[0].set_title("body: dense sand (grey), the new continuum (orange)")
sc = axs[1].scatter(pos[0], pos[1], c=e, s=4, cmap="viridis")
plt.colorbar(sc, ax=axs[1], label="void ratio e")
for ax in axs:
    ax.set_aspect("equal")
    ax.set_ylabel("y [m]")
axs[1].set_xlabel("x [m]")
plt.show()
