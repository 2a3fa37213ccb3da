"""Velocity regions: boxes of grid nodes whose velocity is prescribed
(footings, loading plates, moving walls), and their handles.

The functions take the Simulation first; ``Simulation`` exposes them as its
``*_velocity_region*`` methods, and :class:`VelocityRegion` (what
``add_velocity_region`` returns) as its own.  A region is named by its
handle or by its integer id (``region.id``); both are accepted everywhere.
"""
import numpy as np

from ._core import InvalidInputError, _check, as_count, as_real, ffi, lib

__all__ = ["VelocityRegion"]

_COMPONENTS = ((1, "vx"), (2, "vy"))  # mask bit, name


class VelocityRegion:
    """Handle of one velocity region of a Simulation.

    Returned by ``Simulation.add_velocity_region``; it keeps its simulation
    alive.  ``int(region)`` is ``region.id``.
    """

    __slots__ = ("_sim", "_id")

    def __init__(self, sim, id):
        self._sim = sim
        self._id = int(id)

    @property
    def id(self):
        """Region id in its simulation (0, 1, ... in the order added)."""
        return self._id

    @property
    def sim(self):
        """The Simulation the region belongs to."""
        return self._sim

    @property
    def components(self):
        """The prescribed components, a tuple of "vx" and/or "vy"."""
        mask = _masks(self._sim)[self._id]
        return tuple(name for bit, name in _COMPONENTS if mask & bit)

    def set(self, vx=None, vy=None):
        """Change the prescribed velocity [m/s] (from the next step); see
        ``Simulation.set_velocity_region``."""
        set_velocity_region(self._sim, self, vx=vx, vy=vy)

    def move(self, box):
        """Move the region to ``box`` = (x0, x1, y0, y1) [m] (from the next step);
        see ``Simulation.move_velocity_region``."""
        move_velocity_region(self._sim, self, box)

    @property
    def reaction(self):
        """Reaction force (2,) [N/m] the region exerted on the material in the
        last step; see ``Simulation.velocity_region_reaction``."""
        return velocity_region_reaction(self._sim, self)

    def __index__(self):
        return self._id

    def __eq__(self, other):
        if not isinstance(other, VelocityRegion):
            return NotImplemented
        return other._sim is self._sim and other._id == self._id

    def __hash__(self):
        return hash((id(self._sim), self._id))

    def __repr__(self):
        return f"<pympm.VelocityRegion id={self._id} prescribes {', '.join(self.components)}>"


def _masks(sim):
    """Region id -> mask of prescribed components (1: vx, 2: vy) of ``sim``
    (kept on the Simulation: checkpoints store it)."""
    if not hasattr(sim, "_vregion_mask"):
        sim._vregion_mask = {}
    return sim._vregion_mask


def _box(box):
    """(x0, x1, y0, y1) [m] as a float64 array, finite, or InvalidInputError."""
    try:
        b = np.ascontiguousarray(box, dtype=np.float64).reshape(-1)
    except (TypeError, ValueError, OverflowError):
        b = None
    if b is None or b.size != 4 or not np.isfinite(b).all():
        raise InvalidInputError(f"box: expected four finite numbers (x0, x1, y0, y1), got {box!r}")
    return b


def region_id(sim, region):
    """The integer id of ``region`` (a VelocityRegion of ``sim`` or an id)."""
    if isinstance(region, VelocityRegion):
        if region.sim is not sim:
            raise InvalidInputError(f"id: {region!r} belongs to another simulation")
        return region.id
    return as_count(region, "id", maximum=2 ** 31 - 1)


def _velocity(vx, vy):
    return (as_real(vx, "vx") if vx is not None else 0.0,
            as_real(vy, "vy") if vy is not None else 0.0)


def add_velocity_region(sim, box, vx=None, vy=None):
    """Prescribe nodal velocities inside a box (footing, loading plate, moving wall).

    In every grid update the given components of the nodes inside
    ``box`` (bounds included) are set, like a fixed boundary; the
    region is fixed in space (:meth:`VelocityRegion.move` moves it).
    At most 8 regions.

    Parameters
    ----------
    box : (x0, x1, y0, y1)
        Region [m]; must hold at least one grid node.
    vx, vy : float or None
        Prescribed velocity [m/s]; None leaves that component free
        (at least one must be given).

    Returns
    -------
    VelocityRegion
        Its handle: ``.set(vx=, vy=)``, ``.move(box)``, ``.reaction``,
        ``.id``.  The methods ``set_velocity_region``,
        ``move_velocity_region`` and ``velocity_region_reaction`` take the
        handle or its id.
    """
    b = _box(box)
    mask = (1 if vx is not None else 0) | (2 if vy is not None else 0)
    if mask == 0:
        raise InvalidInputError("add_velocity_region: give vx, vy or both")
    rid = ffi.new("int *")
    _check(lib.mpm_sim_add_velocity_region(sim._ctx, sim._ptr, ffi.from_buffer("double[]", b),
                                           mask, *_velocity(vx, vy), rid), sim._ctx)
    _masks(sim)[int(rid[0])] = mask
    return VelocityRegion(sim, rid[0])


def velocity_regions(sim):
    """The velocity regions, a tuple of handles in the order added."""
    return tuple(VelocityRegion(sim, i) for i in sorted(_masks(sim)))


def set_velocity_region(sim, id, vx=None, vy=None):
    """Change the prescribed velocity [m/s] of region ``id`` (a handle or its
    id; from the next step).

    Give a value for each component the region prescribes and None for
    each it leaves free.
    """
    rid = region_id(sim, id)
    mask = _masks(sim).get(rid)
    if mask is None:
        raise InvalidInputError(f"id: unknown velocity region {id!r}")
    for (bit, name), val in zip(_COMPONENTS, (vx, vy)):
        if val is None and mask & bit:
            raise InvalidInputError(f"{name}: region {rid} prescribes it; give a value")
        if val is not None and not mask & bit:
            raise InvalidInputError(f"{name}: region {rid} leaves it free")
    _check(lib.mpm_sim_set_velocity_region(sim._ctx, sim._ptr, rid, *_velocity(vx, vy)),
           sim._ctx)


def move_velocity_region(sim, id, box):
    """Move region ``id`` (a handle or its id) to ``box`` = (x0, x1, y0, y1) [m]
    (from the next step), e.g. to follow a footing as it settles; the box
    must hold a grid node."""
    b = _box(box)
    _check(lib.mpm_sim_move_velocity_region(sim._ctx, sim._ptr, region_id(sim, id),
                                            ffi.from_buffer("double[]", b)), sim._ctx)


def velocity_region_reaction(sim, id):
    """Reaction force region ``id`` (a handle or its id) exerted on the
    material in the last step.

    The sum over its nodes of m (v_prescribed - v_free) / dt, i.e. the
    imposed momentum rate minus the unbalanced nodal force (before
    local damping); zero before the first step.

    Returns
    -------
    ndarray, shape (2,)
        Force x, y per unit thickness [N/m].
    """
    out = np.zeros(2)
    _check(lib.mpm_sim_velocity_region_reaction(sim._ctx, sim._ptr, region_id(sim, id),
                                                ffi.from_buffer("double[]", out)), sim._ctx)
    return out
