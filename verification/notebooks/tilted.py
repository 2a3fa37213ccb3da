# %% [markdown]
# # Contact on an interface at any angle to the grid: the tilted incline
#
# Set-up, closed form, why the interface angle matters for the contact
# normals, and the measured errors, as the case module
# `verification/cases/tilted.py` states them.

# %%
from dataclasses import replace

import matplotlib.pyplot as plt
import numpy as np

from verification.cases import INTERP_KINDS, describe, overrides, quick
from verification.cases import tilted as case

describe(case)

# %%
Q = overrides(case.QUICK)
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
# ## Result: the test's criterion (uGIMP, the first μ above, at the largest angle)

# %%
r = table["ugimp", MUS[0]][-1][2]
print(f"alpha = {r.params.alpha}°, mu = {r.params.mu}: error {100 * case.error(r):.3f} % "
      f"(TOL {100 * case.TOL:.0f} %)")
case.check(r)
