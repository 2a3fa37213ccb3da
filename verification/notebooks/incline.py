# %% [markdown]
# # Frictional contact: blocks on an incline
#
# Set-up, closed form, the settle-then-release procedure, the small block on
# a large one, the stack of three bodies and the error measure, as the case
# module `verification/cases/incline.py` states them.

# %%
from dataclasses import replace

import matplotlib.pyplot as plt
import numpy as np

from verification.cases import incline as case
from verification.cases import describe, overrides, quick

describe(case)

# %%
Q = overrides(case.QUICK)
P = replace(case.Params(), **Q)
print(P)

# %% [markdown]
# ## Displacement against time for several friction coefficients

# %%
mus = (0.0, 0.2, 0.4, 0.7) if quick() else (0.0, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7)
runs = {mu: case.run(replace(P, mu=mu)) for mu in mus}
fig, ax = plt.subplots(figsize=(6, 4))
for mu, r in runs.items():
    line, = ax.plot(r.t, r.s, "o", ms=3, label=f"μ = {mu}")
    ax.plot(r.t, r.s_exact, "-", color=line.get_color(), lw=1)
ax.set_xlabel("time after release [s]")
ax.set_ylabel("block displacement along the slope [m]")
ax.set_title("points: pympm, lines: rigid-body closed form")
ax.legend(fontsize=8)
plt.show()

print(f"{'mu':>5} {'s [m]':>9} {'exact [m]':>10} {'error':>8}")
for mu, r in runs.items():
    print(f"{mu:5.2f} {r.s[-1]:9.5f} {r.s_exact[-1]:10.5f} {case.error(r):8.4f}"
          + ("  (stick: s / frictionless s)" if case.sticks(r.params) else ""))

# %% [markdown]
# ## Simulated against exact displacement at t = 0.5 s (the μ sweep)

# %%
fig, ax = plt.subplots(figsize=(5, 4))
m = np.array(list(runs))
ax.plot(m, [runs[k].s[-1] for k in runs], "o", label="pympm")
mm = np.linspace(0, max(m), 200)
ax.plot(mm, [case.exact(P.theta, x, P.t_end) for x in mm], "-", label="closed form")
ax.axvline(np.tan(np.radians(P.theta)), color="grey", ls=":", label="tan θ")
ax.set_xlabel("friction coefficient μ")
ax.set_ylabel("displacement at t = 0.5 s [m]")
ax.legend()
plt.show()

# %% [markdown]
# ## Convergence with the cell size (μ = 0.4)
#
# The displacement from rest includes the release transient (the bodies are elastic,
# the closed form is rigid); the acceleration fitted over the second half of the run
# measures the friction law itself.

# %%
hs = (0.05, 0.025) if quick() else (0.05, 0.025, 0.0125)
conv = case.convergence(hs, mu=0.4, **{k: v for k, v in Q.items() if k != "h"})
print(f"{'h [m]':>8} {'s error':>8} {'a error':>8} {'wall [s]':>9}")
for h, e, ea, sec in conv:
    print(f"{h:8.4f} {e:8.4f} {ea:+8.4f} {sec:9.1f}")
fig, ax = plt.subplots(figsize=(4.5, 3.5))
ax.loglog([c[0] for c in conv], [c[1] for c in conv], "o-", label="displacement at t = 0.5 s")
ax.loglog([c[0] for c in conv], [max(abs(c[2]), 1e-6) for c in conv], "s-",
          label="sliding acceleration (2nd half)")
ax.set_xlabel("h [m]")
ax.set_ylabel("relative error")
ax.legend(fontsize=8)
plt.show()

# %% [markdown]
# ## A small body on a large one: master–slave against independent normals
#
# With independent normals each body takes the normal of its own mass gradient. At
# the block's edges the two disagree, the correction is no longer opposite for the
# two bodies, and the block is held back. The hierarchy gives the block the negative
# of the slab's normal and it slides as the closed form says.

# %%
fig, ax = plt.subplots(figsize=(6, 4))
for normals in ("hierarchy", "independent"):
    r = case.run(replace(P, mu=0.0, normals=normals))
    ax.plot(r.t, r.s, "o-", ms=3, label=f"{normals}: s = {r.s[-1]:.4f} m")
ax.plot(r.t, r.s_exact, "k-", lw=1, label="closed form (frictionless)")
ax.set_xlabel("time after release [s]")
ax.set_ylabel("block displacement [m]")
ax.legend(fontsize=8)
plt.show()

# %% [markdown]
# ## Three bodies stacked
#
# Slab (0), a $0.8 \times 0.1$ m middle block (1) and a $0.2 \times 0.1$ m top block
# (2), with friction $\mu_{01}$ below the middle block and $\mu_{12}$ between the
# blocks. The rigid-body solution (`stack_exact`) tries the four stick/slide states
# and keeps the consistent one. Errors are relative to the frictionless slide
# $\tfrac12 g\sin\theta\,t^2$, so that a sticking block is measured on the same scale.

# %%
SP = replace(case.StackParams(), **Q)
print(f"{'mu01':>5} {'mu12':>5} {'s1 [m]':>9} {'exact':>9} {'s2 [m]':>9} {'exact':>9} {'err1':>7} {'err2':>7}")
for mu01, mu12 in ((0.7, 0.2), (0.2, 0.7), (0.4, 0.1), (0.7, 0.7)):
    r = case.run_stack(replace(SP, mu01=mu01, mu12=mu12))
    e1, e2 = case.stack_error(r)
    print(f"{mu01:5.2f} {mu12:5.2f} {r.s_middle:9.5f} {r.s_exact[0]:9.5f} {r.s_top:9.5f} "
          f"{r.s_exact[1]:9.5f} {e1:7.4f} {e2:7.4f}")

# %% [markdown]
# ## Result: the test's criterion (μ = 0.2, the default, on this notebook's grid)

# %%
case.check(runs[0.2])
