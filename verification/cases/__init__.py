"""Verification cases: one module per case, each comparing pympm against a
closed-form solution.  Every module in this folder must be listed here; a
guard test fails on unregistered files.

Each module provides ``Params`` (dataclass with defaults and units),
``QUICK`` (overrides for a fast run), ``run(params) -> Result``,
``exact(...)``, ``error(result) -> float`` and ``TOL`` (the error the test
asserts at the default parameters), and may provide ``sweep(...)`` used by
its notebook for convergence plots.
"""
import os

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


def quick():
    """True when PYMPM_QUICK=1: notebooks and sweeps run at low resolution."""
    return os.environ.get("PYMPM_QUICK", "") not in ("", "0")
