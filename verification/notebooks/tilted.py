# %% [markdown]
# # Contact on an interface at any angle to the grid: the tilted incline
#
# **Problem** (REFERENCES §2 and §8; seed §2.4). The block-on-incline closed form holds
# whatever the orientation of the slope relative to the grid. Here the slab (body 0,
# $2 \times 0.3$ m) and the block (body 1, $0.2 \times 0.1$ m) are particle lattices
# rotated so that their interface makes the angle $\alpha$ with the grid's $x$ axis;
# gravity is turned so that the slope angle against gravity stays $\theta = 25°$, and
# the slab is held by velocity regions (boxes of nodes with $v = 0$) at least four cells
# below its surface. At $\alpha = \theta$ gravity is vertical. Both bodies: $E = 10$ MPa,
# $\nu = 0.3$, $\rho = 2000$ kg/m³, 2 × 2 points per cell, $h = 0.025$ m.
#
# **Closed form** (rigid bodies, released from rest): $s(t) = \tfrac12 g(\sin\theta -
# \mu\cos\theta)\,t^2$ for $\mu < \tan\theta = 0.466$, $s = 0$ above. The procedure is the
# grid-aligned case's (`incline`): damped settling with the bodies stuck, then release.
#
# **Why the angle matters.** Contact acts on the velocity component along the interface
# normal at each node. A normal off by $\delta$ turns part of the sliding velocity into
# an apparent approach, which is removed every step: a frictionless block loses
# roughly $\sin^2\delta$ of its relative velocity per step at the corrected nodes, so
# even a few degrees hold it back by several per cent over thousands of steps. The York
# et al. (1999) nodal mass gradient $\sum_p m_p \nabla N_i(x_p)$ is exact for a
# grid-aligned face but several degrees off (up to 180° at the fringe nodes) on a
# tilted one. pympm's default takes the normal from the particle positions with a
# radial kernel of radius $2.5h$ (the colour-function gradient of Brackbill, Kothe &
# Zemach 1992), which does not see the grid: measured against the exact face normal at
# the interface nodes, within 0.05° at every angle.
#
# Contact is detected from the particle domains (deformed by $F$) along the normal line
# through each node, and a body with less than 20 % of a node's mass takes no part in
# contact there (`min_share`): at such fringe nodes its velocity is the force over a
# small mass, and without the threshold they absorb normal impulse without friction.

# %%
from dataclasses import replace

import matplotlib.pyplot as plt
import numpy as np

from verification.cases import quick
from verification.cases import tilted as case

Q = case.QUICK if quick() else {}
ANGLES = (10.0, 45.0) if quick() else case.ANGLES
P = replace(case.Params(), **Q)
print(P)

# %% [markdown]
# ## Slide error against the interface angle, per normal scheme (frictionless)

# %%
schemes = ({k: case.SCHEMES[k] for k in ("colour (default)", "hierarchy (York)")}
           if quick() else case.SCHEMES)
SCHEME_ANGLES = ANGLES if quick() else (0.0, 10.0, 25.0, 45.0, 60.0)
by_scheme = {}
for label, kw in schemes.items():
    by_scheme[label] = [(a, e) for a, e, _ in case.sweep(SCHEME_ANGLES, mu=0.0, **Q, **kw)]
fig, ax = plt.subplots(figsize=(6.5, 4))
for label, rows in by_scheme.items():
    ax.plot([a for a, _ in rows], [100 * e for _, e in rows], "o-", label=label)
ax.axhspan(-100 * case.TOL, 100 * case.TOL, color="0.9", label="±1 %")
ax.set_xlabel("interface angle to the grid α [°]")
ax.set_ylabel("slide error (s - s_exact)/s_exact [%]")
ax.set_yscale("symlog", linthresh=1.0)
ax.legend(fontsize=7)
plt.show()
print(f"{'scheme':>18} " + " ".join(f"{a:>7.0f}°" for a in SCHEME_ANGLES))
for label, rows in by_scheme.items():
    print(f"{label:>18} " + " ".join(f"{100 * e:+7.2f}%" for _, e in rows))

# %% [markdown]
# ## Default contact: MPM, uGIMP and the 2 × 2 Gauss scheme; μ = 0, 0.2 and 0.6 (sticks)
#
# For the sticking block the figure is the displacement (settling included) over the
# frictionless slide.

# %%
interps = ("ugimp",) if quick() else INTERP_KINDS
table = {}
MUS = (0.2,) if quick() else (0.0, 0.2, 0.6)
for interp in interps:
    for mu in MUS:
        table[interp, mu] = case.sweep(ANGLES, mu=mu, interp=interp, **Q)
fig, axs = plt.subplots(1, len(MUS), figsize=(3.7 * len(MUS), 3.5), squeeze=False)
axs = axs[0]
for ax, mu in zip(axs, MUS):
    for interp in interps:
        rows = table[interp, mu]
        ax.plot([a for a, _, _ in rows], [100 * e for _, e, _ in rows], "o-", label=interp)
    ax.set_title(f"μ = {mu}" + (" (sticks)" if mu > np.tan(np.radians(P.theta)) else ""))
    ax.set_xlabel("α [°]")
    ax.axhline(0, color="k", lw=0.5)
axs[0].set_ylabel("error [%]")
axs[0].legend()
plt.show()
print(f"{'interp':>7} {'mu':>4} " + " ".join(f"{a:>7.0f}°" for a in ANGLES))
for (interp, mu), rows in table.items():
    print(f"{interp:>7} {mu:4.1f} " + " ".join(f"{100 * e:+7.2f}%" for _, e, _ in rows))

# %% [markdown]
# ## Convergence with h (uGIMP, μ = 0.2)

# %%
conv_angles = () if quick() else (10.0, 30.0, 45.0)
hs = () if quick() else (0.025, 0.0125)
conv = {h: case.sweep(conv_angles, mu=0.2, **{**Q, "h": h}) for h in hs} if conv_angles else {}
print(f"{'h [m]':>8} " + " ".join(f"{a:>7.0f}°" for a in conv_angles))
for h, rows in conv.items():
    print(f"{h:8.4f} " + " ".join(f"{100 * e:+7.2f}%" for _, e, _ in rows))

# %% [markdown]
# ## Check (the test's assertion)

# %%
r = table["ugimp", MUS[0]][-1][2]
assert case.error(r) < case.TOL, case.error(r)
print(f"alpha = {r.params.alpha}°, mu = {r.params.mu}: error {100 * case.error(r):.3f} % < {100 * case.TOL:.0f} %")
