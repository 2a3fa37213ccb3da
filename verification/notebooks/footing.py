# %% [markdown]
# # Undrained strip footing against Prandtl
#
# Problem, the model (half model, the footing as a moving velocity region,
# the two conventions for the footing edge), the choice of ν, the loading
# and the measured limit load, as the case module
# `verification/cases/footing.py` states them.  Below: the load–settlement
# curves and the refinement table for both edge conventions (they bracket
# the exact value and converge to it), the locking at higher ν, and F-bar
# (the solver key `fbar`), which removes it.

# %%
from dataclasses import replace

import matplotlib.pyplot as plt
import numpy as np

from verification.cases import footing as case
from verification.cases import describe, notebook_params, quick

describe(case)

# %%
P = notebook_params(case.Params(), case.QUICK)
NS = case.QUICK_NS if quick() else case.NS
# quick mode (the test suite): one edge convention, F-bar at the coarsest n
EDGES = (False,) if quick() else (False, True)
NS_FBAR = NS[:1] if quick() else NS
RUNS = {}


def run(p):
    """case.run, once per parameter set (the tables below share runs)."""
    key = repr(p)
    if key not in RUNS:
        RUNS[key] = case.run(p)
    return RUNS[key]


print(P)
print("dt =", case.time_step(P), "s, v0 =", case.velocity(P), "m/s, steps =", case.n_steps(P))

# %% [markdown]
# ## Load–settlement curves and mesh refinement

# %%
rows = {e: case.sweep(replace(P, edge_node=e), ns=NS, runner=run) for e in EDGES}
fig, ax = plt.subplots(figsize=(7, 4.5))
for e, ls in zip(EDGES, ("-", "--")):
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
for e in EDGES:
    for row in rows[e]:
        print(f"{row['n']:2d}  {row['h']:.4f}  {e!s:9s}  {row['qu']:6.3f}  {row['err']:+.4f}"
              f"  {row['kin']:10.2e}  {row['steps']:7d}  {row['particles']:7d}  {row['wall']:7.1f}")
if True in rows:
    mid = [(a["qu"] + b["qu"]) / 2 for a, b in zip(rows[False], rows[True])]
    print("mean of the two edge conventions:",
          ", ".join(f"n={r['n']}: {m:.3f}" for r, m in zip(rows[False], mid)))

# %% [markdown]
# ## F-bar: mesh refinement

# %%
fb = {e: case.sweep(replace(P, edge_node=e, fbar=True), ns=NS_FBAR, runner=run) for e in EDGES}
print(" n   edge node   q_u/c    error   q over the loaded width  wall [s]")
for e in EDGES:
    for row in fb[e]:
        w = 1.0 + (0.5 if e else -0.5) / row["n"]  # B/2 -+ h/2 over B/2
        print(f"{row['n']:2d}  {e!s:9s}  {row['qu']:6.3f}  {row['qu'] / case.NQ - 1:+.4f}"
              f"  {row['qu'] / w:6.3f} ({row['qu'] / w / case.NQ - 1:+.4f})  {row['wall']:7.1f}")

# %% [markdown]
# ## Poisson's ratio (locking), n = 4, without and with F-bar

# %%
for fbar in (False, True):
    for nu in ((0.45, 0.49) if quick() else (0.3, 0.45, 0.49)):
        r = run(replace(P, nu=nu, n=4, fbar=fbar))
        print(f"fbar {fbar!s:5s} nu = {nu}: q_u / c = {case.limit_load(r):.3f} "
              f"(error {case.error(r):+.4f}), steps {r.steps}, wall {r.wall:.1f} s")

# %% [markdown]
# ## The test's criterion (defaults)

# %%
res = run(case.Params())  # the n = 8 row of the refinement table
print(f"q_u / c = {case.limit_load(res):.3f} vs {case.NQ:.3f}: error {case.error(res):.4f} "
      f"(TOL {case.TOL}); KE / plastic work {case.kinetic_ratio(res):.2e}; wall {res.wall:.1f} s")
case.check(res)
