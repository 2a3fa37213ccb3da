"""Verification cases: one module per case, each comparing pympm against a
closed-form solution.  Every module in this folder must be listed in
``CASES``; a guard test fails on unregistered files.  ``TEMPLATE.py`` shows
the layout a new case follows (see verification/README.md).

Each module provides ``Params`` (dataclass with defaults and units),
``QUICK`` (overrides for a fast run), ``run(params) -> Result``,
``exact(...)``, ``error(result) -> float``, ``TOL`` (the error the test
asserts at the default parameters, with its justification) and
``check(result)`` (that assertion, called by the test and by the last cell
of the case's notebook); it may provide ``sweep(...)`` used by its notebook
for convergence plots.  The module docstring states the problem, the closed
form and its source; the notebook renders it (``describe``) instead of
restating it.

The helpers shared by the cases, their notebooks and the benchmarks live
here: the interpolations (``INTERPS``, pympm.grid's one list, and the
subset ``INTERP_KINDS``), quick mode (``quick``, ``overrides``,
``notebook_params``), the criterion (``within``), the docstring as Markdown
(``describe``), the fitted order (``fit_order``) and the Mohr-Coulomb yield
function (``yield_f``).
"""
import dataclasses
import math
import os
import re

import numpy as np

from pympm.grid import INTERPS

#: One interpolation of each kind of stencil, for the sweeps that cannot
#: afford all of ``INTERPS``: the linear hats ("mpm", 4 nodes; "gauss1"
#: reproduces them), uGIMP (9 nodes) and the smallest Gauss-point stencil
#: that differs from the hats ("gauss2", 16 nodes).
INTERP_KINDS = tuple(i for i in INTERPS if i in ("mpm", "ugimp", "gauss2"))

CASES = [
    "translation",   # rigid translation across cell boundaries
    "rotation",      # rigid spin: objectivity of the stress update
    "homogeneous",   # homogeneous deformation: grid-crossing internal force
    "bar",           # axial vibration of a bar: convergence in h
    "column",        # elastic column under self-weight
    "mc_return",     # Mohr-Coulomb return at a stress point: 10^5 random trials vs a reference
    "mc_element",    # Mohr-Coulomb element tests: biaxial compression, simple shear
    "footing",       # undrained strip footing against Prandtl's (2 + pi) c
    "slope",         # drained sand slope: stable below phi, fails above
    "incline",       # frictional contact: blocks on an incline, master-slave normals, a stack
    "tilted",        # the incline built at an angle to the grid: normals, detection, friction
    "disks",         # elastic disk collision: one field vs multi-body contact
    "cutoff",        # dilation cut-off: loosened sand stops dilating, becomes a new body
]


# ------------------------------------------------------------------ quick mode
def quick():
    """True when PYMPM_QUICK=1: notebooks, sweeps and benchmarks run at low
    resolution (what ``make test`` executes)."""
    return os.environ.get("PYMPM_QUICK", "") not in ("", "0")


def overrides(quick_overrides):
    """``quick_overrides`` (a case's ``QUICK`` dict) in quick mode, else ``{}``."""
    return dict(quick_overrides) if quick() else {}


def notebook_params(default, quick_overrides, full=None):
    """The parameters a notebook runs: ``default`` (a ``Params`` instance)
    with ``quick_overrides`` applied in quick mode, else ``full`` (default:
    ``default`` unchanged)."""
    if quick():
        return dataclasses.replace(default, **quick_overrides)
    return default if full is None else full


# ------------------------------------------------------------------ the criterion
def within(name, err, tol):
    """Assert ``err < tol``, the criterion of every case, and return ``err``.

    Each case's ``check(result)`` calls it with ``error(result)`` and
    ``TOL``; verification/test_cases.py and the notebook's last cell call
    ``check``.
    """
    assert err < tol, f"{name}: error {err:.3e} >= tolerance {tol:.3e}"
    return err


# ------------------------------------------------------------------ prose
def describe(case):
    """The case's module docstring as Markdown, for its notebook.

    The summary (the first paragraph) becomes a bold lead; ````code````
    becomes `` `code` ``; indented blocks (formulas) stay code blocks.
    Returns an ``IPython.display.Markdown`` object (the notebook shows it as
    the cell's output).
    """
    from IPython.display import Markdown

    text = re.sub(r"``([^`]+)``", r"`\1`", (case.__doc__ or "").strip("\n"))
    head, _, body = text.partition("\n\n")
    return Markdown(f"**{' '.join(head.split())}**\n\n{body}")


# ------------------------------------------------------------------ numerics
def fit_order(h, e):
    """Least-squares slope of log e against log h (the measured order); zero
    errors are left out."""
    h, e = np.asarray(h, float), np.asarray(e, float)
    ok = e > 0
    return float(np.polyfit(np.log(h[ok]), np.log(e[ok]), 1)[0])


def yield_f(s, c, phi):
    """Mohr-Coulomb yield function, seed Eq. 32 [Pa]:
    f = (s3 - s1)/2 + (s3 + s1) sin phi / 2 - c cos phi.

    Parameters
    ----------
    s : array (..., 3)
        Principal stresses, ascending (s1 <= s2 <= s3, tension positive) [Pa].
    c : float
        Cohesion [Pa].
    phi : float
        Friction angle [deg].
    """
    sp, cp = math.sin(math.radians(phi)), math.cos(math.radians(phi))
    return 0.5 * (s[..., 2] - s[..., 0]) + 0.5 * (s[..., 2] + s[..., 0]) * sp - c * cp
