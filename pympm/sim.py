"""Scenes (what to simulate) and Simulations (the C state and its views)."""
import math
import os
import warnings

import numpy as np

from ._core import (INT64_MAX, InvalidInputError, _check, as_count, as_f64, as_number,
                    as_real, c_double_ptr, context, error_from, ffi, lib, make_view)
from .contact import DETECT, MAX_BODIES, NORMALS, Contact
from .geometry import ParticleSet
from .grid import Grid, interp_name, parse_interp, parse_scheme, scheme_name
from .materials import REGISTRY, Material

__all__ = ["Scene", "Simulation", "NotSettledWarning"]

# name -> (mpm_field, read-only in Python)
FIELDS = {
    "pos": (lib.MPM_FIELD_POS, False),
    "vel": (lib.MPM_FIELD_VEL, False),
    "mass": (lib.MPM_FIELD_MASS, False),
    "vol0": (lib.MPM_FIELD_VOL0, False),
    "half0": (lib.MPM_FIELD_HALF0, False),
    "F": (lib.MPM_FIELD_F, False),
    "stress": (lib.MPM_FIELD_STRESS, False),
    "material": (lib.MPM_FIELD_MATERIAL, True),
    "body": (lib.MPM_FIELD_BODY, True),
    "state": (lib.MPM_FIELD_STATE, False),
}
GRID_FIELDS = {
    "mass": lib.MPM_GRID_MASS,
    "momentum": lib.MPM_GRID_MOMENTUM,
    "force": lib.MPM_GRID_FORCE,
    "fint": lib.MPM_GRID_FINT,
}
TYPESTR = {lib.MPM_DTYPE_F64: ("<f8", 8), lib.MPM_DTYPE_I32: ("<i4", 4)}
PHASES = ("bin", "stencil", "p2g", "grid", "g2p", "other")
SOLVER_KEYS = ("interp", "scheme", "dt", "pic", "gravity", "damping", "mass_tol", "threads",
               "courant", "dt_max")
DT_UNBOUNDED = 1e300  # dt_max of dt = "auto" without a bound


class NotSettledWarning(RuntimeWarning):
    """``Simulation.settle`` reached max_steps before the kinetic energy ratio fell below tol."""


def _solver_spec(d):
    """Solver dict (names as in Scene) -> new ``mpm_solver_spec *``."""
    unknown = set(d) - set(SOLVER_KEYS)
    if unknown:
        raise InvalidInputError(f"solver: unknown parameter(s) {', '.join(sorted(unknown))}")
    s = ffi.new("mpm_solver_spec *")
    for key in ("interp", "scheme"):
        if not isinstance(d[key], str):
            raise InvalidInputError(f"{key}: expected a name, got {d[key]!r}")
    s.interp, s.gauss_n = parse_interp(d["interp"])
    s.scheme = parse_scheme(d["scheme"])
    d = dict(d)
    auto = isinstance(d["dt"], str) and d["dt"] == "auto"
    if isinstance(d["dt"], str) and not auto:
        raise InvalidInputError(f"dt: expected a number or 'auto', got {d['dt']!r}")
    courant = as_real(d.get("courant", 0.3 if auto else 0.0), "courant")
    if auto:
        # automatic time step: dt_max bounds it
        d["dt"] = DT_UNBOUNDED if d.get("dt_max") is None else \
            as_number(d["dt_max"], "dt_max", strict=True)
        if not courant > 0:
            raise InvalidInputError(f"courant: dt = 'auto' needs a Courant number > 0, "
                                    f"got {d.get('courant')!r}")
    elif d.get("dt_max") is not None:
        raise InvalidInputError("dt_max: only with dt = 'auto'")
    s.courant = courant
    for key in ("dt", "pic", "damping", "mass_tol"):
        setattr(s, key, as_real(d[key], key))
    try:
        g = np.asarray(d["gravity"], dtype=np.float64)
    except (TypeError, ValueError, OverflowError):
        g = None
    if g is None or g.shape != (2,):
        raise InvalidInputError(f"gravity: expected (gx, gy), got {d['gravity']!r}")
    s.gravity[0], s.gravity[1] = as_real(g[0], "gravity"), as_real(g[1], "gravity")
    s.threads = as_count(d["threads"], "threads", maximum=1024)
    return s


def _solver_dict(s):
    auto = s.courant > 0
    return {"interp": interp_name(s.interp, s.gauss_n), "scheme": scheme_name(s.scheme),
            "dt": "auto" if auto else s.dt,
            "dt_max": (None if s.dt >= DT_UNBOUNDED else s.dt) if auto else None,
            "courant": s.courant, "pic": s.pic, "gravity": (s.gravity[0], s.gravity[1]),
            "damping": s.damping, "mass_tol": s.mass_tol, "threads": int(s.threads)}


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


class Scene:
    """Grid, solver settings, materials and particle bodies, before allocation.

    Parameters
    ----------
    grid : Grid
    interp : str, default "mpm"
        "mpm", "ugimp" or "gauss1".."gauss4".
    scheme : str, default "usf"
        "usf", "usl" or "musl".
    dt : float or "auto"
        Time step [s], > 0 (keyword, required).  "auto": every step takes
        dt = courant h / max_p (c_p + |v_p|) with c_p the P-wave speed at the
        particle's current density, at most ``dt_max``.
    courant : float, default 0.3 with dt = "auto"
        Courant number of the automatic time step, in (0, 2].
    dt_max : float, optional
        Upper bound of the automatic time step [s].
    pic : float, default 0
        PIC fraction of the particle velocity update [-], 0 = FLIP.
    gravity : (float, float), default (0, 0)
        Body force per unit mass [m/s^2].
    damping : float, default 0
        Local (Cundall) damping coefficient [-], in [0, 1).
    mass_tol : float, default 1e-3
        Nodes lighter than mass_tol * mean particle mass get no force [-].
    threads : int, default 0
        OpenMP threads, 0 = the OpenMP default.
    n_state : int, default 0
        State variables per particle (at least what the materials need).
    contact : Contact, optional
        Multi-body frictional contact between the bodies (the ``body`` ids
        of :meth:`add_particles`); without it all bodies share one field.

    Numeric ranges are checked by the C core in :meth:`build`.
    """

    def __init__(self, grid, interp="mpm", scheme="usf", *, dt, pic=0.0, gravity=(0.0, 0.0),
                 damping=0.0, mass_tol=1e-3, threads=0, n_state=0, contact=None,
                 courant=None, dt_max=None):
        if not isinstance(grid, Grid):
            raise InvalidInputError(f"grid: expected a pympm.Grid, got {type(grid).__name__}")
        as_count(grid.nx, "nx", minimum=1)  # the C core takes int64
        as_count(grid.ny, "ny", minimum=1)
        self.grid = grid
        try:
            gravity = tuple(gravity)
        except TypeError:
            raise InvalidInputError(f"gravity: expected (gx, gy), got {gravity!r}") from None
        self.solver = {"interp": interp, "scheme": scheme, "dt": dt, "pic": pic,
                       "gravity": gravity, "damping": damping,
                       "mass_tol": mass_tol, "threads": threads, "dt_max": dt_max}
        if courant is not None:
            self.solver["courant"] = courant
        _solver_spec(self.solver)  # names and types now, ranges in build()
        self.n_state = as_count(n_state, "n_state", maximum=64)
        self.materials = []
        self.bodies = []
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
        sim = Simulation._alloc(self.grid, _solver_spec(self.solver), self.n, n_state)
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
            sim.pos[...] = np.concatenate([p.pos for p in ps])[order].T
            sim.vol0[0] = vol0
            sim.half0[...] = np.concatenate([p.half0 for p in ps])[order].T
            sim.mass[0] = rho * vol0
            sim.vel[...] = cat("vel").T
            sim.stress[...] = cat("stress").T
            sim._field("material", writeable=True)[0] = np.concatenate(
                [np.full(len(b["particles"]), b["material"], np.int32) for b in self.bodies])[order]
            sim._field("body", writeable=True)[0] = np.concatenate(
                [np.full(len(b["particles"]), b["body"], np.int32) for b in self.bodies])[order]
        sim.check()
        return sim


def run_counts(steps, every):
    """``steps`` and ``every`` of a run, checked (integers >= 0, within int64);
    the one check for the Python API and the ``[run]`` table of scene files."""
    return as_count(steps, "steps"), as_count(every, "every")


def _box(box):
    """(x0, x1, y0, y1) [m] as a float64 array, finite, or InvalidInputError."""
    try:
        b = np.ascontiguousarray(box, dtype=np.float64).reshape(-1)
    except (TypeError, ValueError, OverflowError):
        b = None
    if b is None or b.size != 4 or not np.isfinite(b).all():
        raise InvalidInputError(f"box: expected four finite numbers (x0, x1, y0, y1), got {box!r}")
    return b


def _region_id(rid):
    return as_count(rid, "id", maximum=2 ** 31 - 1)


@ffi.def_extern(error=1)
def _pympm_run_callback(user, step, time):
    """C -> Python trampoline for mpm_run_spec.callback (never raises)."""
    runner = ffi.from_handle(user)
    try:
        return 1 if runner(int(step), float(time)) else 0
    except BaseException as exc:  # stored and re-raised after mpm_sim_run
        runner.exc = exc
        return 1


class _Runner:
    """State of one mpm_sim_run call as seen by the callback."""

    def __init__(self, sim, step0, total, callback, every, bar, writer, snapshots=(),
                 checkpoint=None, checkpoint_every=0, phase=None):
        self.sim, self.step0, self.total = sim, step0, total
        # `every` counts from this step (the run's start; 0 for a resumed run)
        self.phase = step0 if phase is None else phase
        self.callback, self.every, self.bar, self.writer = callback, every, bar, writer
        self.snapshots = list(snapshots)  # times still to write, ascending [s]
        self.checkpoint, self.checkpoint_every = checkpoint, checkpoint_every
        self.exc = None
        self.stopped = False

    def __call__(self, step, time):
        done = step - self.step0
        if self.bar is not None:
            self.bar.update(done, time)
        if self.checkpoint_every and step % self.checkpoint_every == 0:
            from .checkpoint import save
            save(self.sim, self.checkpoint)
        if self.snapshots and self.writer is not None:
            # the first state at or past each requested time (the callback
            # runs every step while snapshot times are pending)
            written = False
            while self.snapshots and time >= self.snapshots[0] - 1e-9 * max(1.0, abs(time)):
                self.snapshots.pop(0)
                if not written:
                    self.writer.write(self.sim)
                    written = True
        if self.every and (step - self.phase) % self.every == 0:
            if self.writer is not None:
                self.writer.write(self.sim)
            if self.callback is not None:
                stop = self.callback(self.sim, step, time)
                self.sim._validate_after_callback(step)
                if stop:
                    self.stopped = True
                    return 1
        return 0


class Simulation:
    """An allocated MPM simulation (built by :meth:`Scene.build`).

    The particle fields are zero-copy numpy views of the C arrays, shaped
    (ncomp, n): ``sim.pos[0]`` are the x coordinates and ``sim.pos.T`` gives
    one row per particle.  Writing a view changes what C sees.  ``material``
    and ``body`` are read-only.
    """

    def __init__(self):
        raise TypeError("use Scene(...).build() to create a Simulation")

    @classmethod
    def _alloc(cls, grid, solver_spec, n, n_state):
        self = object.__new__(cls)
        self._ctx = context()
        pp = ffi.new("mpm_sim **")
        _check(lib.mpm_sim_alloc(self._ctx, grid.spec(), solver_spec, int(n), int(n_state), pp),
               self._ctx)
        self._ptr = ffi.gc(pp[0], lib.mpm_sim_free)
        self._materials = []
        return self

    def _set_contact(self, c):
        _check(lib.mpm_sim_contact_enable(self._ctx, self._ptr, NORMALS[c.normals]), self._ctx)
        _check(lib.mpm_sim_contact_friction(self._ctx, self._ptr, -1, -1, c.friction), self._ctx)
        for (a, b), mu in c.pairs.items():
            _check(lib.mpm_sim_contact_friction(self._ctx, self._ptr, a, b, mu), self._ctx)
        order = ffi.new("int32_t[]", c.order or [0])
        _check(lib.mpm_sim_contact_order(self._ctx, self._ptr, order, len(c.order)), self._ctx)
        _check(lib.mpm_sim_contact_gap(self._ctx, self._ptr, c.gap), self._ctx)
        _check(lib.mpm_sim_contact_min_share(self._ctx, self._ptr, c.min_share), self._ctx)
        _check(lib.mpm_sim_contact_detect(self._ctx, self._ptr, DETECT[c.detect]), self._ctx)
        for b in range(MAX_BODIES):
            nx, ny = c.body_normals.get(b, (0.0, 0.0))
            _check(lib.mpm_sim_contact_body_normal(self._ctx, self._ptr, b, nx, ny), self._ctx)
        self.contact = c

    def set_contact(self, contact):
        """Replace the contact settings (friction, hierarchy, normals) between
        runs, e.g. to settle a scene with its bodies stuck and then release
        them with the friction of the test.  Contact cannot be switched off
        once on; use ``Contact(friction=...)`` values instead."""
        if not isinstance(contact, Contact):
            raise InvalidInputError(f"contact: expected a pympm.Contact, got {type(contact).__name__}")
        self._set_contact(contact)

    def void_ratio(self):
        """Void ratio e = (1 + e0) det F - 1 of every particle [-], shape (1, n);
        NaN for particles of materials without an initial void ratio e0
        (seed Section 3.2: the dilation cut-off compares it with e_max)."""
        F = self.F
        J = F[0] * F[3] - F[1] * F[2]
        e0 = np.array([getattr(m, "e0", np.nan) for m in self._materials] or [np.nan])
        return ((1.0 + e0[self.material[0]]) * J - 1.0)[None, :]

    def set_body(self, index, body):
        """Move particles ``index`` (indices, slice or boolean mask) to body
        ``body`` (0..31), e.g. to split a continuum between runs.  With
        contact the new body gets its own nodal field from the next step,
        after the existing bodies in the hierarchy unless the order names it."""
        body = as_count(body, "body", maximum=MAX_BODIES - 1)
        view = self._field("body", writeable=True)[0]
        try:
            view[index] = body
        except (IndexError, TypeError, ValueError, OverflowError) as exc:
            raise InvalidInputError(f"index: cannot select particles with {index!r}: {exc}") from None

    def contact_stats(self):
        """Contact in the last step: ``bodies`` present (list of ids),
        ``interface_nodes`` (nodes where two or more bodies have mass,
        summed over the two corrections of a step) and ``corrected_nodes``
        (of those, where a velocity was corrected)."""
        present = ffi.new("uint32_t *")
        ni, nc = ffi.new("int64_t *"), ffi.new("int64_t *")
        _check(lib.mpm_sim_contact_stats(self._ctx, self._ptr, present, ni, nc), self._ctx)
        return {"bodies": [b for b in range(MAX_BODIES) if int(present[0]) >> b & 1],
                "interface_nodes": int(ni[0]), "corrected_nodes": int(nc[0])}

    def _add_material(self, m):
        params = m.c_params()
        mid = ffi.new("int *")
        _check(lib.mpm_sim_add_material(self._ctx, self._ptr, m.entry.c_kind,
                                        c_double_ptr(params), len(params), mid), self._ctx)
        self._materials.append(m)
        return int(mid[0])

    # ------------------------------------------------------------ views
    def _field(self, name, writeable=None):
        try:
            fid, ro = FIELDS[name]
        except KeyError:
            raise InvalidInputError(f"field: unknown particle field {name!r}") from None
        ptr = ffi.new("void **")
        ncomp, stride, dtype = ffi.new("int64_t *"), ffi.new("int64_t *"), ffi.new("int *")
        _check(lib.mpm_sim_field(self._ctx, self._ptr, fid, ptr, ncomp, stride, dtype), self._ctx)
        typestr, size = TYPESTR[dtype[0]]
        readonly = ro if writeable is None else not writeable
        return make_view(self, ptr[0], (ncomp[0], self.n), (stride[0] * size, size),
                         typestr, readonly)

    pos = property(lambda self: self._field("pos"), doc="Positions (2, n) [m].")
    vel = property(lambda self: self._field("vel"), doc="Velocities (2, n) [m/s].")
    mass = property(lambda self: self._field("mass"), doc="Masses (1, n) [kg/m].")
    vol0 = property(lambda self: self._field("vol0"), doc="Initial areas (1, n) [m^2].")
    half0 = property(lambda self: self._field("half0"),
                     doc="Initial domain half-sizes (2, n) [m].")
    F = property(lambda self: self._field("F"),
                 doc="Deformation gradients (4, n): F11, F12, F21, F22 [-].")
    stress = property(lambda self: self._field("stress"),
                      doc="Cauchy stress (4, n): xx, yy, zz, xy [Pa].")
    state = property(lambda self: self._field("state"),
                     doc="Material state variables (n_state, n).")
    material = property(lambda self: self._field("material"),
                        doc="Material ids (1, n), int32, read-only.")
    body = property(lambda self: self._field("body"), doc="Body ids (1, n), int32, read-only.")

    def fields(self):
        """All particle fields as a dict name -> view (see the properties)."""
        return {name: self._field(name) for name in FIELDS}

    def snapshot(self):
        """Copies of all particle fields plus ``time`` and ``step``."""
        snap = {name: np.array(v) for name, v in self.fields().items()}
        snap["time"], snap["step"] = self.time, self.step
        return snap

    def grid_field(self, name, body=None):
        """Nodal field of the last step or :meth:`map`, an array (ncomp, nyn, nxn).

        ``name`` is "mass" [kg/m], "momentum" [kg/s], "force" or "fint" [N/m]
        ("fint" only from :meth:`map`, whole scene only).  ``body``: the
        field of one body of a contact scene; by default the whole scene
        (the sum over the bodies).  Node (i, j) of the box is at column
        i + pad, row j + pad; see :meth:`grid_nodes` for the coordinates.
        The array is a copy: it keeps its values after later calls and steps.
        """
        if not isinstance(name, str) or name not in GRID_FIELDS:
            raise InvalidInputError(f"name: unknown grid field {name!r} "
                                    f"(known: {', '.join(GRID_FIELDS)})")
        b = -1 if body is None else as_count(body, "body", minimum=-1, maximum=MAX_BODIES - 1)
        if not -1 <= b < MAX_BODIES or (b >= 0 and name == "fint"):
            raise InvalidInputError(f"body: {body!r} is not a body id in 0..{MAX_BODIES - 1}"
                                    + (" ('fint' is whole-scene only)" if name == "fint" else ""))
        ptr = ffi.new("double **")
        vals = [ffi.new("int64_t *") for _ in range(5)]
        _check(lib.mpm_sim_body_grid_field(self._ctx, self._ptr, b, GRID_FIELDS[name], ptr, *vals),
               self._ctx)
        ncomp, stride, nxn, nyn, _pad = (int(v[0]) for v in vals)
        # the C core fills one scratch buffer per field: copy it
        return np.array(make_view(self, ptr[0], (ncomp, nyn, nxn), (stride * 8, nxn * 8, 8),
                                  "<f8", readonly=True))

    def grid_nodes(self):
        """Node coordinates of the grid fields, padding included.

        Returns
        -------
        x : ndarray, shape (nxn,)
        y : ndarray, shape (nyn,)
            [m]
        """
        ptr = ffi.new("double **")
        vals = [ffi.new("int64_t *") for _ in range(5)]
        _check(lib.mpm_sim_grid_field(self._ctx, self._ptr, lib.MPM_GRID_MASS, ptr, *vals), self._ctx)
        _, _, nxn, nyn, pad = (int(v[0]) for v in vals)
        g = self.grid
        x = g.origin[0] + (np.arange(nxn) - pad) * g.h
        y = g.origin[1] + (np.arange(nyn) - pad) * g.h
        return x, y

    # ------------------------------------------------------------ scalars
    @property
    def n(self):
        """Number of particles."""
        return int(lib.mpm_sim_particle_count(self._ptr))

    @property
    def n_state(self):
        return int(lib.mpm_sim_state_count(self._ptr))

    @property
    def time(self):
        """Simulated time [s]."""
        return float(lib.mpm_sim_time(self._ptr))

    @property
    def step(self):
        """Steps taken since the start."""
        return int(lib.mpm_sim_step(self._ptr))

    def set_time(self, time, step):
        """Reset the clock (time [s], finite; step count, an integer >= 0)."""
        lib.mpm_sim_set_time(self._ptr, as_real(time, "time"), as_count(step, "step"))

    @property
    def grid(self):
        """The Grid (as the C core holds it)."""
        s = ffi.new("mpm_grid_spec *")
        _check(lib.mpm_sim_get_grid(self._ctx, self._ptr, s), self._ctx)
        return Grid.from_spec(s)

    @property
    def solver(self):
        """Solver settings as a dict (interp, scheme, dt, pic, gravity, damping, mass_tol, threads)."""
        s = ffi.new("mpm_solver_spec *")
        _check(lib.mpm_sim_get_solver(self._ctx, self._ptr, s), self._ctx)
        return _solver_dict(s)

    def set_solver(self, **changes):
        """Change solver settings between runs, e.g. ``sim.set_solver(dt=1e-4, damping=0.1)``."""
        d = self.solver
        unknown = set(changes) - set(SOLVER_KEYS)
        if unknown:
            raise InvalidInputError(f"set_solver: unknown parameter(s) {', '.join(sorted(unknown))}")
        if "dt" in changes and "courant" not in changes:
            # switching between a fixed and the automatic time step: the
            # Courant number (and bound) of the old mode do not carry over
            if isinstance(changes["dt"], str) and changes["dt"] == "auto":
                if d["dt"] != "auto":
                    del d["courant"]  # the default of dt = "auto"
            elif d["dt"] == "auto":
                d["courant"] = 0.0
                if "dt_max" not in changes:
                    d["dt_max"] = None
        d.update(changes)
        _check(lib.mpm_sim_set_solver(self._ctx, self._ptr, _solver_spec(d)), self._ctx)

    @property
    def materials(self):
        return list(self._materials)

    def params(self):
        """JSON-ready description: grid, solver, materials, particle count."""
        s = self.solver
        s["gravity"] = list(s["gravity"])
        return {"grid": self.grid.as_dict(), "solver": s,
                "materials": [m.as_dict() for m in self._materials],
                "n_particles": self.n, "n_state": self.n_state}

    # ------------------------------------------------------------ actions
    def check(self):
        """Validate the particle data (``mpm_sim_check``)."""
        _check(lib.mpm_sim_check(self._ctx, self._ptr), self._ctx)

    def _validate_after_callback(self, step):
        """The particle fields a run callback may have written through the
        views, checked before the next step uses them (``mpm_sim_validate``:
        nothing derived at the start of the run is recomputed)."""
        status = lib.mpm_sim_validate(self._ctx, self._ptr)
        if status != lib.MPM_OK:
            err = error_from(status, self._ctx)
            err.message = f"after the run callback at step {step}: {err.message}"
            err.args = (err.message,)
            raise err

    def map(self):
        """Map particles to the grid without advancing (see :meth:`grid_field`)."""
        _check(lib.mpm_sim_map(self._ctx, self._ptr), self._ctx)

    def drive(self, L, steps):
        """Material-point driver: apply a homogeneous velocity gradient.

        Every particle's F and stress go through the same update as in a
        time step (seed Eqs. 20-27) with the prescribed velocity gradient,
        for `steps` steps of the solver's dt; positions, velocities and the
        grid are not touched.  For element tests and objectivity checks.

        Parameters
        ----------
        L : array_like, shape (2, 2)
            Velocity gradient dv_i/dx_j [1/s].
        steps : int
            Number of steps of size ``solver["dt"]``.
        """
        L = as_f64(L, name="L").reshape(-1)
        if L.size != 4:
            raise InvalidInputError("L: must be a 2 x 2 array")
        if not np.isfinite(L).all():
            raise InvalidInputError(f"L: non-finite component {L.tolist()}")
        _check(lib.mpm_sim_drive(self._ctx, self._ptr, ffi.from_buffer("double[]", L),
                                 as_count(steps, "steps")), self._ctx)

    def add_velocity_region(self, box, vx=None, vy=None):
        """Prescribe nodal velocities inside a box (footing, loading plate, moving wall).

        In every grid update the given components of the nodes inside
        ``box`` (bounds included) are set, like a fixed boundary; the
        region is fixed in space.  At most 8 regions.

        Parameters
        ----------
        box : (x0, x1, y0, y1)
            Region [m]; must hold at least one grid node.
        vx, vy : float or None
            Prescribed velocity [m/s]; None leaves that component free
            (at least one must be given).

        Returns
        -------
        int
            Region id for :meth:`set_velocity_region` and
            :meth:`velocity_region_reaction`.
        """
        b = _box(box)
        mask = (1 if vx is not None else 0) | (2 if vy is not None else 0)
        if mask == 0:
            raise InvalidInputError("add_velocity_region: give vx, vy or both")
        rid = ffi.new("int *")
        _check(lib.mpm_sim_add_velocity_region(
            self._ctx, self._ptr, ffi.from_buffer("double[]", b), mask,
            as_real(vx, "vx") if vx is not None else 0.0,
            as_real(vy, "vy") if vy is not None else 0.0, rid),
            self._ctx)
        self._vregion_mask = getattr(self, "_vregion_mask", {})
        self._vregion_mask[int(rid[0])] = mask
        return int(rid[0])

    def set_velocity_region(self, id, vx=None, vy=None):
        """Change the prescribed velocity [m/s] of region ``id`` (from the next step).

        Give a value for each component the region prescribes and None for
        each it leaves free.
        """
        mask = getattr(self, "_vregion_mask", {}).get(_region_id(id))
        if mask is None:
            raise InvalidInputError(f"id: unknown velocity region {id!r}")
        for bit, name, val in ((1, "vx", vx), (2, "vy", vy)):
            if val is None and mask & bit:
                raise InvalidInputError(f"{name}: region {id} prescribes it; give a value")
            if val is not None and not mask & bit:
                raise InvalidInputError(f"{name}: region {id} leaves it free")
        _check(lib.mpm_sim_set_velocity_region(
            self._ctx, self._ptr, int(id), as_real(vx, "vx") if vx is not None else 0.0,
            as_real(vy, "vy") if vy is not None else 0.0), self._ctx)

    def move_velocity_region(self, id, box):
        """Move region ``id`` to ``box`` = (x0, x1, y0, y1) [m] (from the next step),
        e.g. to follow a footing as it settles; the box must hold a grid node."""
        b = _box(box)
        _check(lib.mpm_sim_move_velocity_region(self._ctx, self._ptr, _region_id(id),
                                                ffi.from_buffer("double[]", b)), self._ctx)

    def velocity_region_reaction(self, id):
        """Reaction force the region exerted on the material in the last step.

        The sum over its nodes of m (v_prescribed - v_free) / dt, i.e. the
        imposed momentum rate minus the unbalanced nodal force (before
        local damping); zero before the first step.

        Returns
        -------
        ndarray, shape (2,)
            Force x, y per unit thickness [N/m].
        """
        out = np.zeros(2)
        _check(lib.mpm_sim_velocity_region_reaction(self._ctx, self._ptr, _region_id(id),
                                                    ffi.from_buffer("double[]", out)),
               self._ctx)
        return out

    def energy(self):
        """Energies [J/m], momentum (2,) [kg/s] and mass [kg/m] of the particles."""
        e = ffi.new("mpm_energy *")
        _check(lib.mpm_sim_energy(self._ctx, self._ptr, e), self._ctx)
        return {"kinetic": e.kinetic, "strain": e.strain, "gravity": e.gravity,
                "momentum": np.array([e.momentum[0], e.momentum[1]]), "mass": e.mass}

    def timing(self):
        """Wall time per phase [s] since the last reset, plus counters."""
        t = ffi.new("mpm_timing *")
        lib.mpm_sim_timing(self._ptr, t)
        d = {p: t.seconds[i] for i, p in enumerate(PHASES)}
        d["total"] = sum(t.seconds[i] for i in range(len(PHASES)))
        d.update(steps=int(t.steps), active_nodes=int(t.active_nodes),
                 serial_steps=int(t.serial_steps))
        return d

    def timing_reset(self):
        lib.mpm_sim_timing_reset(self._ptr)

    def run(self, steps, every=0, callback=None, progress=None, stop_ratio=0.0,
            max_energy_growth=0.0, output=None, t_end=None, snapshots=None, checkpoint=None,
            checkpoint_every=0, append=False):
        """Advance ``steps`` time steps.

        Parameters
        ----------
        steps : int
            Steps to take, >= 0.
        every : int, default 0
            Call ``callback``, write ``output`` and test ``stop_ratio`` and
            ``max_energy_growth`` every ``every`` steps; 0 = never.
        callback : callable(sim, step, time) -> bool, optional
            Returning True stops the run (normally, no exception).  An
            exception raised inside is re-raised after the C run returns.
        progress : bool or None
            tqdm progress bar on stderr (terminal, Jupyter or log file); None:
            only once the run has taken a second; False: never.
        stop_ratio : float, default 0
            > 0: stop once kinetic < stop_ratio * strain energy.
        max_energy_growth : float, default 0
            > 0: raise UnstableError when kinetic + strain energy exceeds this
            factor times its value at the start of the run plus the work
            gravity has done since.
        output : str or path-like, optional
            HDF5 file (plus ``.xdmf`` sidecar): the initial state, every
            ``every`` steps, and the final state (also after a failure).
        t_end : float, optional
            Stop at this time [s], the last step shortened to end on it.
        snapshots : sequence of float, optional
            With ``output``: also write the first state at or after each of
            these times [s] (e.g. the figure times of a report), besides the
            ``every``-step ones.
        checkpoint : str or path-like, optional
            Checkpoint file (:mod:`pympm.checkpoint`), rewritten atomically
            at every step number divisible by ``checkpoint_every`` and at the
            end of the run; :meth:`resume` continues from it bit for bit.
        checkpoint_every : int, default 0
            Steps between checkpoints (0: only at the end).
        append : bool, default False
            Continue the ``output`` file instead of overwriting it (a run
            resumed from a checkpoint): snapshots after the current step
            are dropped and written again, and ``every`` counts from step 0
            as in the run it continues.

        Returns
        -------
        int
            Steps taken (fewer than ``steps`` if stopped early).

        Raises
        ------
        BoundsError, JacobianError, NonFiniteError, ConvergenceError,
        UnstableError, InvalidInputError
            From the C core; ``.step`` and ``.particle`` say where.
        """
        steps, every = run_counts(steps, every)
        stop_ratio = as_number(stop_ratio, "stop_ratio")
        max_energy_growth = as_number(max_energy_growth, "max_energy_growth")
        if t_end is not None:
            t_end = as_number(t_end, "t_end")
        try:
            times = [as_real(t, "snapshots") for t in (snapshots if snapshots is not None else ())]
        except TypeError:
            raise InvalidInputError(f"snapshots: expected a sequence of times [s], "
                                    f"got {snapshots!r}") from None
        checkpoint_every = as_count(checkpoint_every, "checkpoint_every")
        if checkpoint is None and checkpoint_every:
            raise InvalidInputError("checkpoint: checkpoint_every needs the checkpoint file")
        if checkpoint is not None:
            checkpoint = os.fspath(checkpoint)
        if callback is not None and not callable(callback):
            raise InvalidInputError("callback: must be callable(sim, step, time)")
        if callback is not None and every == 0:
            raise InvalidInputError("every: a callback needs every > 0")
        if stop_ratio and every == 0:
            raise InvalidInputError("every: stop_ratio is tested every `every` steps; set every > 0")
        if max_energy_growth and every == 0:
            raise InvalidInputError("every: max_energy_growth is tested every `every` steps; "
                                    "set every > 0")

        from .io import RunWriter
        from .progress import ProgressBar
        bar = (ProgressBar(steps, progress, t0=self.time, t_end=t_end, dt=self.solver["dt"])
               if progress is not False else None)
        if bar is not None and not bar.enabled:
            bar = None
        writer = RunWriter(output, self, append=bool(append)) if output is not None else None
        if snapshots is not None and writer is None:
            raise InvalidInputError("snapshots: needs output (the file to write them to)")
        pending = sorted(t for t in times if t > self.time)
        step0 = self.step
        c_every = every
        if bar is not None and every == 0:
            c_every = max(1, min(steps // 200, 100))
        if pending:
            c_every = 1  # the callback looks at every step while snapshots are pending
            # (the energy tests stay at `every`: check_every below)
        if checkpoint_every:
            c_every = math.gcd(c_every, checkpoint_every)
        if append and c_every:
            # a resumed run keeps the rhythm of the run it continues: `every`
            # counts from step 0 (the C loop counts from this run's start)
            c_every = math.gcd(c_every, step0) or c_every
        runner = _Runner(self, step0, steps, callback, every, bar, writer, pending, checkpoint,
                         checkpoint_every, phase=0 if append else None)
        handle = ffi.new_handle(runner)
        spec = ffi.new("mpm_run_spec *")
        spec.n_steps = steps
        spec.every = c_every
        if c_every and (callback is not None or writer is not None or bar is not None
                        or checkpoint_every):
            spec.callback = lib._pympm_run_callback
            spec.user = handle
        spec.stop_ratio = float(stop_ratio)
        spec.max_energy_growth = float(max_energy_growth)
        spec.t_end = 0.0 if t_end is None else float(t_end)
        spec.check_every = every  # the energy tests keep the caller's period
        done = ffi.new("int64_t *", 0)
        status = lib.MPM_OK
        try:
            if writer is not None and not (append and writer.last_step is not None):
                writer.write(self)
            status = lib.mpm_sim_run(self._ctx, self._ptr, spec, done)
            if runner.exc is not None:
                raise runner.exc
            if status == lib.MPM_EINTR and runner.stopped:
                status = lib.MPM_OK
            if status == lib.MPM_OK:
                # the last step moved the particles after its bounds check
                status = lib.mpm_sim_check_bounds(self._ctx, self._ptr)
            err = error_from(status, self._ctx) if status != lib.MPM_OK else None
            if writer is not None:
                if err is not None or writer.last_step != self.step:
                    writer.write(self, status="ok" if err is None else type(err).__name__)
            if err is not None:
                raise err
            if checkpoint is not None:
                from .checkpoint import save
                save(self, checkpoint)
        finally:
            if bar is not None:
                bar.close(self.step - step0, self.time)
            if writer is not None:
                writer.close()
        del handle
        return int(done[0])

    @classmethod
    def resume(cls, checkpoint, threads=None):
        """The simulation stored in a checkpoint file (``run(...,
        checkpoint=...)``); running it on gives bit for bit the state of the
        run that wrote it.  ``threads`` replaces the stored thread count."""
        from .checkpoint import load
        return load(checkpoint, threads=threads)

    def run_until(self, t_end, **kwargs):
        """Run to time ``t_end`` [s]; see :meth:`run`.  With a fixed dt:
        round((t_end - time) / dt) steps; with dt = "auto": until the time
        reaches t_end (the last step shortened)."""
        t_end = as_number(t_end, "t_end")
        if t_end < self.time:
            raise InvalidInputError(f"t_end: {t_end} is before the current time {self.time}")
        if self.solver["dt"] == "auto":
            return self.run(10 ** 12, t_end=t_end, **kwargs)
        dt = self.solver["dt"]
        steps = round((t_end - self.time) / dt)
        if steps > INT64_MAX:
            raise InvalidInputError(f"t_end: {t_end} s is more than 2^63 steps of {dt} s away")
        return self.run(steps, **kwargs)

    @property
    def last_dt(self):
        """Time step of the last step taken [s] (the automatic one with dt = "auto")."""
        return float(lib.mpm_sim_last_dt(self._ptr))

    def settle(self, tol=1e-6, max_steps=100000, every=100, damping=0.5, pic=0.0, **kwargs):
        """Damp the motion to a quasi-static state.

        Runs with local damping ``damping`` and PIC fraction ``pic`` until
        kinetic < tol * strain energy (tested every ``every`` steps) or
        ``max_steps``; then restores both settings.  The damping acts on the
        grid; particle velocity components the grid does not see (the FLIP
        null space) are removed only by the PIC part, so settling with pure
        FLIP (``pic=0``) can stall above a tight ``tol``; but PIC is so
        dissipative that the kinetic-energy test can stop a slow creep that
        is still far from equilibrium (measured: a column's stress error
        rose from 1.3 % to 15 %), so the default stays FLIP.  Warns with
        NotSettledWarning if not settled.

        Returns
        -------
        int
            Steps taken.
        """
        tol = as_number(tol, "tol")
        max_steps = as_count(max_steps, "max_steps")
        old = {"damping": self.solver["damping"], "pic": self.solver["pic"]}
        self.set_solver(damping=damping, pic=pic)
        try:
            done = self.run(max_steps, every=every, stop_ratio=tol, **kwargs)
        finally:
            self.set_solver(**old)
        if done >= max_steps:
            e = self.energy()
            warnings.warn(f"settle: not settled after {done} steps (kinetic {e['kinetic']:.3g} "
                          f"vs tol * strain {tol * e['strain']:.3g} J/m)", NotSettledWarning,
                          stacklevel=2)
        return done

    def __repr__(self):
        s = self.solver
        return (f"<pympm.Simulation n={self.n} interp={s['interp']} scheme={s['scheme']} "
                f"dt={s['dt']:.3g} step={self.step} time={self.time:.6g}>")

