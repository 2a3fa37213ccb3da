# %% [markdown]
# # Undrained strip footing against Prandtl
#
# **Problem** (REFERENCES §7). A rigid, rough strip footing of width $B$ is pushed at
# constant velocity into a weightless ($g = 0$) layer of undrained clay, modelled as
# Mohr–Coulomb with $\varphi = 0$, $\psi = 0$ (Tresca), $c = 10$ kPa, $E = 400\,c$,
# $\nu = 0.45$.  (The clean Prandtl case $\varphi = 0$, not the paper's
# $c = 100$ kPa with $\varphi = 1°$.)  Exact limit pressure (Prandtl 1920), for smooth
# and rough footings:
#
# $$ q_u = (2 + \pi)\,c = 5.142\,c . $$
#
# **Model.** Half model by symmetry: soil $[0, 5\,B/2] \times [0, 4\,B/2]$, slip
# boundary at $x = 0$ (symmetry) and at the far side, fixed base, free surface.  The
# footing is a velocity region (`Simulation.add_velocity_region`) on the node row
# nearest to the footing base, moved down with it every 10 steps
# (`move_velocity_region`): $v_y = -v_0$, $v_x = 0$ (rough).  Load
# $q = -R_y/(B/2)$ from the region's reaction.  $v_0 = 10^{-3} c_s$ (shear wave speed);
# local damping 0.05 and PIC fraction 0.01 keep the reaction's dynamic oscillation
# small; the kinetic energy is compared with the plastic work.  $\nu = 0.45$ rather
# than 0.49: the collapse load of a perfectly plastic solid does not depend on the
# elastic constants and the plastic flow ($\psi = 0$) is isochoric anyway, while
# near-incompressible elasticity locks with linear / uGIMP shape functions (see the
# $\nu$ table below) and doubles the step count.
#
# **Footing edge.** On a grid the footing width is only known to $\pm h/2$: with the
# node at $x = B/2$ prescribed, the loaded width is effectively $B/2 + h/2$ (the
# tributary half cell beyond the edge); with the last prescribed node at $B/2 - h$ it
# is $B/2 - h/2$.  The case uses the second convention (`edge_node=False`); the
# refinement table shows both, which bracket the exact value and converge to it.
#
# **Measured:** $q/c$ against settlement$/B$; the limit load is the mean $q$ over the
# last 20 % of the settlement (0.08–0.1 $B$); its relative error against $2 + \pi$.

# %%
from dataclasses import replace

import matplotlib.pyplot as plt
import numpy as np

from verification.cases import footing as case
from verification.cases import quick

P = replace(case.Params(), **case.QUICK)
NS = case.QUICK_NS if quick() else case.NS
print(P)
print("dt =", case.time_step(P), "s, v0 =", case.velocity(P), "m/s, steps =", case.n_steps(P))

# %% [markdown]
# ## Load–settlement curves and mesh refinement

# %%
rows = {e: case.sweep(replace(P, edge_node=e), ns=NS) for e in (False, True)}
fig, ax = plt.subplots(figsize=(7, 4.5))
for e, ls in ((False, "-"), (True, "--")):
    for row in rows[e]:
        r = row["result"]
        ax.plot(r.settlement, r.q, ls, label=f"n = {row['n']} cells per B/2, edge node {e}")
ax.axhline(case.NQ, color="k", lw=1, label="2 + pi (Prandtl)")
ax.axhline(case.NQ * (1 + case.TOL), color="r", lw=0.6, ls=":", label="+-10 %")
ax.axhline(case.NQ * (1 - case.TOL), color="r", lw=0.6, ls=":")
ax.set_xlabel("settlement / B")
ax.set_ylabel("q / c")
ax.legend(fontsize=7)
fig.tight_layout()
plt.show()

# %%
print(" n   h [m]   edge node   q_u/c    error    KE/plastic work  steps  particles  wall [s]")
for e in (False, True):
    for row in rows[e]:
        print(f"{row['n']:2d}  {row['h']:.4f}  {e!s:9s}  {row['qu']:6.3f}  {row['err']:+.4f}"
              f"  {row['kin']:10.2e}  {row['steps']:7d}  {row['particles']:7d}  {row['wall']:7.1f}")
mid = [(a["qu"] + b["qu"]) / 2 for a, b in zip(rows[False], rows[True])]
print("mean of the two edge conventions:", ", ".join(f"n={r['n']}: {m:.3f}" for r, m in zip(rows[False], mid)))

# %% [markdown]
# ## Poisson's ratio (locking), n = 4

# %%
for nu in ((0.45, 0.49) if quick() else (0.3, 0.45, 0.49)):
    r = case.run(replace(P, nu=nu, n=4))
    print(f"nu = {nu}: q_u / c = {case.limit_load(r):.3f} (error {case.error(r):+.4f}), "
          f"steps {r.steps}, wall {r.wall:.1f} s")

# %% [markdown]
# ## The test's assertion (defaults)

# %%
res = case.run(case.Params())
err = case.error(res)
print(f"q_u / c = {case.limit_load(res):.3f} vs {case.NQ:.3f}: error {err:.4f} (TOL {case.TOL}); "
      f"KE / plastic work {case.kinetic_ratio(res):.2e}; wall {res.wall:.1f} s")
assert err < case.TOL
