# %% [markdown]
# # The dilation cut-off: loosened sand becomes a new continuum
#
# The model, the element check and the shear box, as the case module
# `verification/cases/cutoff.py` states them.

# %%
import matplotlib.pyplot as plt
import numpy as np

from verification.cases import cutoff as case
from verification.cases import describe, notebook_params

describe(case)

# %% [markdown]
# ## 1. Element: one point, simple shear with a slight imposed expansion
#
# The plastic volumetric against the equivalent plastic strain: the flow
# rule's slope up to the cut-off (red), flat after it.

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
# The cut points and the velocities of the loose and the dense sand over
# time; the figure shows the bodies and the void ratio at the end.

# %%
P = notebook_params(case.Params(), case.QUICK)
r = case.run(P)
print(f"bodies at the end: {r.bodies[-1]}, points past the cut-off: {r.n_cut[-1]}, "
      f"cut points exactly the new body: {r.consistent}, wall {r.seconds:.1f} s")
print(f"{'t [s]':>6} {'cut':>5} {'v loose / v plate':>18} {'v dense / v plate':>18}")
for t, n, vl, vd in zip(r.t, r.n_cut, r.v_loose, r.v_dense):
    print(f"{t:6.2f} {n:5d} {vl / P.plate_v:18.3f} {vd / P.plate_v:18.4f}")
print(f"error measure {case.error(r):.3f} (< {case.TOL} passes)")

fig, axs = plt.subplots(2, 1, figsize=(8, 5), sharex=True)
pos, body, e = r.final["pos"], r.final["body"], r.final["e"]
axs[0].scatter(pos[:, 0], pos[:, 1], c=np.where(body == 0, "0.3", "orange"), s=4)
axs[0].set_title("body: dense sand (grey), the new continuum (orange)")
sc = axs[1].scatter(pos[:, 0], pos[:, 1], c=e, s=4, cmap="viridis")
plt.colorbar(sc, ax=axs[1], label="void ratio e")
for ax in axs:
    ax.set_aspect("equal")
    ax.set_ylabel("y [m]")
axs[1].set_xlabel("x [m]")
plt.show()

# %% [markdown]
# ## Result: the test's criterion

# %%
case.check(r)
