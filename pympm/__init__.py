"""pympm: a material point method library (C99 core, Python API through cffi).

Units are SI throughout (m, s, kg, Pa); plane strain, tension positive.

Quick start::

    import pympm
    grid = pympm.Grid(h=0.1, nx=20, ny=20, bc={"ymin": "fixed"})
    scene = pympm.Scene(grid, interp="ugimp", dt=1e-4, gravity=(0, -9.81))
    scene.add_particles(pympm.geometry.rectangle(0.5, 0.0, 1.5, 1.0, h=0.1),
                        pympm.Elastic(E=1e6, nu=0.3, rho=1000))
    sim = scene.build()
    sim.run(1000)
"""
__version__ = "0.1.0"

from ._core import (BoundsError, ConvergenceError, InvalidInputError, JacobianError,
                    MpmError, NonFiniteError, OutOfMemoryError, OutputError,
                    RunInterrupted, UnstableError, ffi, lib)
from . import checkpoint, geometry, io
from .contact import Contact
from .geometry import ParticleSet
from .grid import Grid, interp_weights
from .materials import Elastic, Material, MohrCoulomb
from .plasticity import mohr_coulomb_return
from .scene_file import load_scene
from .regions import VelocityRegion
from .running import NotSettledWarning
from .scene import Scene
from .simulation import Simulation


def openmp():
    """True if libmpm was built with OpenMP."""
    return bool(lib.mpm_openmp())


def c_version():
    """Version string of libmpm."""
    return ffi.string(lib.mpm_version()).decode()


__all__ = [
    "__version__", "MpmError", "OutOfMemoryError", "InvalidInputError", "BoundsError",
    "JacobianError", "NonFiniteError", "ConvergenceError", "OutputError", "RunInterrupted",
    "UnstableError", "geometry", "io", "Contact", "ParticleSet", "Grid", "interp_weights", "Elastic", "MohrCoulomb",
    "Material", "load_scene", "Scene", "Simulation", "NotSettledWarning", "VelocityRegion",
    "openmp",
    "c_version",
]
