"""Scene: what to simulate (grid, solver settings, materials, particle bodies),
before the C state is allocated by :meth:`Scene.build`."""
import inspect

import numpy as np

from . import solver
from ._core import InvalidInputError, as_count, as_f64
from .contact import MAX_BODIES, Contact
from .geometry import ParticleSet
from .grid import Grid
from .materials import REGISTRY, Material
from .simulation import Simulation

__all__ = ["Scene"]


def _per_particle(value, pos, ncomp, name):
    """Constant, (n, ncomp) array or callable pos (n, 2) -> (n, ncomp) array."""
    n = pos.shape[0]
    if value is None:
        return np.zeros((n, ncomp))
    if callable(value):
        value = value(pos.copy())
    try:
        arr = np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError, OverflowError) as exc:
        raise InvalidInputError(f"{name}: cannot convert to float64 ({exc})") from None
    if arr.shape == (ncomp,):
        arr = np.broadcast_to(arr, (n, ncomp))
    arr = as_f64(arr, (n, ncomp), name)
    if not np.isfinite(arr).all():
        bad = int(np.flatnonzero(~np.isfinite(arr).all(axis=1))[0])
        raise InvalidInputError(f"{name}: non-finite value for particle {bad} of the set: "
                                f"{arr[bad].tolist()}")
    return arr


def _signature():
    """Scene(grid, interp, scheme, *, <the other solver keys>, n_state, contact)."""
    P = inspect.Parameter
    params = [P("self", P.POSITIONAL_OR_KEYWORD), P("grid", P.POSITIONAL_OR_KEYWORD)]
    for name, key in solver.KEYS.items():
        kind = P.POSITIONAL_OR_KEYWORD if name in ("interp", "scheme") else P.KEYWORD_ONLY
        default = P.empty if key.default is solver.REQUIRED else key.default
        params.append(P(name, kind, default=default))
    params += [P("n_state", P.KEYWORD_ONLY, default=0),
               P("contact", P.KEYWORD_ONLY, default=None)]
    return inspect.Signature(params)


class Scene:
    __doc__ = f"""Grid, solver settings, materials and particle bodies, before allocation.

    Parameters
    ----------
    grid : Grid
{solver.docs()}
    n_state : int, default 0
        State variables per particle (at least what the materials need).
    contact : Contact, optional
        Multi-body frictional contact between the bodies (the ``body`` ids
        of :meth:`add_particles`); without it all bodies share one field.

    The solver settings are kept in ``scene.solver`` (a dict).  Names and
    types are checked here, numeric ranges by the C core in :meth:`build`.
    """

    def __init__(self, *args, **kwargs):
        # the signature is made from the solver keys (pympm.solver.KEYS)
        a = _SIGNATURE.bind(self, *args, **kwargs)
        a.apply_defaults()
        a = a.arguments
        grid = a["grid"]
        if not isinstance(grid, Grid):
            raise InvalidInputError(f"grid: expected a pympm.Grid, got {type(grid).__name__}")
        as_count(grid.nx, "nx", minimum=1)  # the C core takes int64
        as_count(grid.ny, "ny", minimum=1)
        self.grid = grid
        self.solver = solver.settings({name: a[name] for name in solver.KEYS})
        self.n_state = as_count(a["n_state"], "n_state", maximum=64)
        self.materials = []
        self.bodies = []
        contact = a["contact"]
        if contact is not None and not isinstance(contact, Contact):
            raise InvalidInputError(f"contact: expected a pympm.Contact, got {type(contact).__name__}")
        self.contact = contact

    def add_material(self, material):
        """Register a material; returns its id (index in the order added).

        Adding the same object twice returns the id it already has.
        """
        if not isinstance(material, Material) or material.kind not in REGISTRY:
            raise InvalidInputError(f"material: expected a registered pympm material, "
                                    f"got {material!r}")
        for i, m in enumerate(self.materials):
            if m is material:
                return i
        self.materials.append(material)
        return len(self.materials) - 1

    def add_particles(self, particles, material, velocity=(0.0, 0.0), stress=None, body=0):
        """Add a body of particles.

        Parameters
        ----------
        particles : ParticleSet
        material : Material or int
            A material (added if new) or the id from :meth:`add_material`.
        velocity : (vx, vy), array (n, 2) or callable pos (n, 2) -> (n, 2)
            Initial velocity [m/s].
        stress : array (n, 4), (4,) or callable pos -> (n, 4), optional
            Initial Cauchy stress xx, yy, zz, xy [Pa]; zero by default.
        body : int, default 0
            Body id stored with the particles.

        Returns
        -------
        slice
            The indices of these particles in the simulation.
        """
        if not isinstance(particles, ParticleSet):
            raise InvalidInputError(f"particles: expected a ParticleSet, got {type(particles).__name__}")
        if isinstance(material, Material):
            mid = self.add_material(material)
        elif isinstance(material, (int, np.integer)) and 0 <= material < len(self.materials):
            mid = int(material)
        else:
            raise InvalidInputError(f"material: unknown material {material!r}")
        body = as_count(body, "body", maximum=MAX_BODIES - 1)
        vel = _per_particle(velocity, particles.pos, 2, "velocity")
        sig = _per_particle(stress, particles.pos, 4, "stress")
        start = sum(len(b["particles"]) for b in self.bodies)
        self.bodies.append({"particles": particles, "material": mid, "vel": vel,
                            "stress": sig, "body": int(body)})
        return slice(start, start + len(particles))

    @property
    def n(self):
        """Number of particles added so far."""
        return sum(len(b["particles"]) for b in self.bodies)

    def build(self, sort=False):
        """Allocate the C simulation, write all fields and check them.

        Parameters
        ----------
        sort : bool, default False
            Store the particles grouped by the grid tiles the core bins them
            into (8 x 8 nodes), in their input order within a tile.  The
            transfers then walk memory almost sequentially (about 25 %
            faster measured on a 100k-particle block).  The input index of
            particle i is ``sim.order[i]``.

        Returns
        -------
        Simulation

        Raises
        ------
        InvalidInputError
            A grid, solver or material parameter is out of range.
        BoundsError, JacobianError, NonFiniteError
            From ``mpm_sim_check``.
        """
        n_state = max([self.n_state] + [m.entry.n_state for m in self.materials])
        sim = Simulation._alloc(self.grid, solver.to_spec(self.solver), self.n, n_state)
        for m in self.materials:
            sim._add_material(m)
        if self.contact is not None:
            sim._set_contact(self.contact)
        order = np.arange(self.n)
        if self.bodies and sort:
            pos = np.concatenate([b["particles"].pos for b in self.bodies])
            order = self.grid.tile_order(pos)
        sim.order = order
        if self.bodies:
            cat = lambda key: np.concatenate([b[key] for b in self.bodies])[order]  # noqa: E731
            ps = [b["particles"] for b in self.bodies]
            vol0 = np.concatenate([p.vol0 for p in ps])[order]
            rho = np.concatenate([np.full(len(b["particles"]), self.materials[b["material"]].rho)
                                  for b in self.bodies])[order]
            sim.pos[...] = np.concatenate([p.pos for p in ps])[order]
            sim.vol0[...] = vol0
            sim.half0[...] = np.concatenate([p.half0 for p in ps])[order]
            sim.mass[...] = rho * vol0
            sim.vel[...] = cat("vel")
            sim.stress[...] = cat("stress")
            sim._field("material", writeable=True)[...] = np.concatenate(
                [np.full(len(b["particles"]), b["material"], np.int32) for b in self.bodies])[order]
            sim._field("body", writeable=True)[...] = np.concatenate(
                [np.full(len(b["particles"]), b["body"], np.int32) for b in self.bodies])[order]
        sim.check()
        return sim


_SIGNATURE = _signature()
Scene.__init__.__signature__ = _SIGNATURE
