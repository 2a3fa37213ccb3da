"""Scenes and Simulations, under the names they had when one module held both.

The code lives in modules named for what they hold: :mod:`pympm.scene`
(what to simulate), :mod:`pympm.simulation` (the C state and its views),
:mod:`pympm.solver` (solver settings), :mod:`pympm.running` (the run loop)
and :mod:`pympm.regions` (velocity regions).
"""
from .regions import VelocityRegion, _box
from .running import NotSettledWarning, _Runner, run_counts
from .scene import Scene, _per_particle
from .simulation import FIELDS, GRID_FIELDS, PHASES, TYPESTR, Simulation
from .solver import DT_UNBOUNDED, SOLVER_KEYS
from .solver import from_spec as _solver_dict
from .solver import to_spec as _solver_spec

__all__ = ["Scene", "Simulation", "NotSettledWarning", "VelocityRegion"]
