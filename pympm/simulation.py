"""Simulation: the allocated C state, its zero-copy views and settings.

Running (:mod:`pympm.running`) and velocity regions (:mod:`pympm.regions`)
live in their own modules; ``Simulation`` exposes them as methods.
"""
import numpy as np

from . import regions, running, solver
from ._core import (InvalidInputError, _check, as_count, as_f64, as_real, c_double_ptr,
                    context, error_from, ffi, lib, make_view)
from .contact import DETECT, MAX_BODIES, NORMALS, Contact
from .grid import Grid

__all__ = ["Simulation"]

# name -> (mpm_field, read-only in Python); SCALAR_FIELDS have shape (n,)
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
    "affine": (lib.MPM_FIELD_AFFINE, False),  # only once the transfer is apic or tpic
}
GRID_FIELDS = {
    "mass": lib.MPM_GRID_MASS,
    "momentum": lib.MPM_GRID_MOMENTUM,
    "force": lib.MPM_GRID_FORCE,
    "fint": lib.MPM_GRID_FINT,
}
SCALAR_FIELDS = ("mass", "vol0", "material", "body")
TYPESTR = {lib.MPM_DTYPE_F64: ("<f8", 8), lib.MPM_DTYPE_I32: ("<i4", 4)}
PHASES = ("bin", "stencil", "p2g", "grid", "g2p", "other")


def _field_property(name, doc):
    return property(lambda self: self._field(name), doc=doc)


class Simulation:
    """An allocated MPM simulation (built by :meth:`Scene.build`).

    The particle fields are zero-copy numpy views of the C arrays in
    numpy's (n, k) convention, one row per particle: ``sim.pos[:, 0]`` are
    the x coordinates, ``sim.pos[i]`` is particle i's position, and the
    scalar fields (``mass``, ``vol0``, ``material``, ``body``) have shape
    (n,).  The C storage is one array per component (struct of arrays), so
    the views are strided: a component column is contiguous, a row is not.
    Writing a view changes what C sees.  ``material`` and ``body`` are
    read-only.

    Attributes
    ----------
    order : ndarray of int, shape (n,)
        Input index (the order of ``Scene.add_particles``) of particle i.
    contact : Contact or None
        The contact settings (:meth:`set_contact`); None without contact.
    """

    order = None
    contact = None

    # ================================================= creation
    def __init__(self):
        """Not for use: ``Scene(...).build()`` creates a Simulation."""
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

    def _add_material(self, m):
        params = m.c_params()
        mid = ffi.new("int *")
        _check(lib.mpm_sim_add_material(self._ctx, self._ptr, m.entry.c_kind,
                                        c_double_ptr(params), len(params), mid), self._ctx)
        self._materials.append(m)
        return int(mid[0])

    @classmethod
    def resume(cls, checkpoint, threads=None):
        """The simulation stored in a checkpoint file (``run(...,
        checkpoint=...)``); running it on gives bit for bit the state of the
        run that wrote it.  ``threads`` replaces the stored thread count."""
        from .checkpoint import load
        return load(checkpoint, threads=threads)

    # ================================================= size, clock, settings
    @property
    def n(self):
        """Number of particles."""
        return int(lib.mpm_sim_particle_count(self._ptr))

    @property
    def n_state(self):
        """State variables per particle (rows of :attr:`state`)."""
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
    def last_dt(self):
        """Time step of the last step taken [s] (the automatic one with dt = "auto")."""
        return float(lib.mpm_sim_last_dt(self._ptr))

    @property
    def grid(self):
        """The Grid (as the C core holds it)."""
        s = ffi.new("mpm_grid_spec *")
        _check(lib.mpm_sim_get_grid(self._ctx, self._ptr, s), self._ctx)
        return Grid.from_spec(s)

    @property
    def solver(self):
        """Solver settings as a dict, the keys of ``Scene`` (:data:`pympm.solver.KEYS`)."""
        s = ffi.new("mpm_solver_spec *")
        _check(lib.mpm_sim_get_solver(self._ctx, self._ptr, s), self._ctx)
        return solver.from_spec(s)

    def set_solver(self, **changes):
        """Change solver settings between runs, e.g. ``sim.set_solver(dt=1e-4, damping=0.1)``.

        The keys are those of ``Scene``.  Switching between a fixed and the
        automatic time step drops the Courant number and bound of the old
        mode (``dt="auto"`` alone takes the default Courant number).
        """
        d = solver.changed(self.solver, changes)
        _check(lib.mpm_sim_set_solver(self._ctx, self._ptr, solver.to_spec(d)), self._ctx)

    @property
    def materials(self):
        """The materials, a list in id order (a copy)."""
        return list(self._materials)

    def params(self):
        """JSON-ready description: grid, solver, materials, particle count."""
        s = self.solver
        s["gravity"] = list(s["gravity"])
        return {"grid": self.grid.as_dict(), "solver": s,
                "materials": [m.as_dict() for m in self._materials],
                "n_particles": self.n, "n_state": self.n_state}

    # ================================================= particle fields (views)
    def _field(self, name, writeable=None):
        try:
            fid, ro = FIELDS[name]
        except KeyError:
            raise InvalidInputError(f"field: unknown particle field {name!r}") from None
        ptr = ffi.new("void **")
        ncomp, stride, dtype = ffi.new("int64_t *"), ffi.new("int64_t *"), ffi.new("int *")
        _check(lib.mpm_sim_field(self._ctx, self._ptr, fid, ptr, ncomp, stride, dtype), self._ctx)
        if ptr[0] == ffi.NULL:
            raise InvalidInputError(f"field: {name!r} exists once the transfer is 'apic' or "
                                    f"'tpic' (set_solver(transfer=...)); this scene has "
                                    f"transfer {self.solver['transfer']!r}")
        typestr, size = TYPESTR[dtype[0]]
        readonly = ro if writeable is None else not writeable
        if name in SCALAR_FIELDS:
            return make_view(self, ptr[0], (self.n,), (size,), typestr, readonly)
        # component c of particle i is at ptr[c * stride + i]
        return make_view(self, ptr[0], (self.n, ncomp[0]), (size, stride[0] * size),
                         typestr, readonly)

    pos = _field_property("pos", "Positions (n, 2) [m].")
    vel = _field_property("vel", "Velocities (n, 2) [m/s].")
    mass = _field_property("mass", "Masses (n,) [kg/m].")
    vol0 = _field_property("vol0", "Initial areas (n,) [m^2].")
    half0 = _field_property("half0", "Initial domain half-sizes (n, 2) [m].")
    F = _field_property("F", "Deformation gradients (n, 4): F11, F12, F21, F22 [-].")
    stress = _field_property("stress", "Cauchy stress (n, 4): xx, yy, zz, xy [Pa].")
    state = _field_property("state", "Material state variables (n, n_state).")
    affine = _field_property("affine", "Affine velocity matrices (n, 4), row-major 2 x 2: "
                             "B_p = sum_i N_ip v_i (x_i - x_p)^T [m^2/s] of the apic "
                             "transfer on ugimp and gauss2..4, the velocity gradient C_p "
                             "[1/s] of tpic (and of apic on mpm and gauss1); zero after a "
                             "change of transfer or interpolation.  Only once the transfer "
                             "is apic or tpic (InvalidInputError before).")
    material = _field_property("material", "Material ids (n,), int32, read-only.")
    body = _field_property("body", "Body ids (n,), int32, read-only (see :meth:`set_body`).")

    def fields(self):
        """All particle fields as a dict name -> view (see the properties;
        ``affine`` where the particles carry it)."""
        return {name: self._field(name) for name in FIELDS
                if name != "affine" or self._has_affine()}

    def _has_affine(self):
        ptr = ffi.new("void **")
        _check(lib.mpm_sim_field(self._ctx, self._ptr, lib.MPM_FIELD_AFFINE, ptr, ffi.NULL,
                                 ffi.NULL, ffi.NULL), self._ctx)
        return ptr[0] != ffi.NULL

    def snapshot(self):
        """Copies of all particle fields plus ``time`` and ``step``."""
        snap = {name: np.array(v) for name, v in self.fields().items()}
        snap["time"], snap["step"] = self.time, self.step
        return snap

    def set_body(self, index, body):
        """Move particles ``index`` (indices, slice or boolean mask) to body
        ``body`` (0..31), e.g. to split a continuum between runs.  With
        contact the new body gets its own nodal field from the next step,
        after the existing bodies in the hierarchy unless the order names it."""
        body = as_count(body, "body", maximum=MAX_BODIES - 1)
        view = self._field("body", writeable=True)
        try:
            view[index] = body
        except (IndexError, TypeError, ValueError, OverflowError) as exc:
            raise InvalidInputError(f"index: cannot select particles with {index!r}: {exc}") from None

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

    # ================================================= grid fields
    def map(self):
        """Map particles to the grid without advancing (see :meth:`grid_field`)."""
        _check(lib.mpm_sim_map(self._ctx, self._ptr), self._ctx)

    def grid_field(self, name, body=None):
        """Nodal field of the last step or :meth:`map`: an array (nyn, nxn)
        for "mass", (nyn, nxn, 2) for the vector fields (x, y last).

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
        view = make_view(self, ptr[0], (nyn, nxn, ncomp), (nxn * 8, 8, stride * 8), "<f8",
                         readonly=True)
        return np.array(view[..., 0] if name == "mass" else view)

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

    # ================================================= running (pympm.running)
    run = running.run
    run_until = running.run_until
    settle = running.settle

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

    # ================================================= velocity regions (pympm.regions)
    add_velocity_region = regions.add_velocity_region
    set_velocity_region = regions.set_velocity_region
    move_velocity_region = regions.move_velocity_region
    velocity_region_reaction = regions.velocity_region_reaction
    velocity_regions = property(regions.velocity_regions)

    # ================================================= contact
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

    # ================================================= diagnostics
    def energy(self):
        """Energies [J/m], momentum (2,) [kg/s] and mass [kg/m] of the particles."""
        e = ffi.new("mpm_energy *")
        _check(lib.mpm_sim_energy(self._ctx, self._ptr, e), self._ctx)
        return {"kinetic": e.kinetic, "strain": e.strain, "gravity": e.gravity,
                "momentum": np.array([e.momentum[0], e.momentum[1]]), "mass": e.mass}

    def void_ratio(self):
        """Void ratio e = (1 + e0) det F - 1 of every particle [-], shape (n,);
        NaN for particles of materials without an initial void ratio e0
        (seed Section 3.2: the dilation cut-off compares it with e_max)."""
        F = self.F
        J = F[:, 0] * F[:, 3] - F[:, 1] * F[:, 2]
        e0 = np.array([getattr(m, "e0", np.nan) for m in self._materials] or [np.nan])
        return (1.0 + e0[self.material]) * J - 1.0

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
        """Zero the wall times and counters of :meth:`timing`."""
        lib.mpm_sim_timing_reset(self._ptr)

    def __repr__(self):
        s = self.solver
        dt = s["dt"] if isinstance(s["dt"], str) else f"{s['dt']:.3g}"
        return (f"<pympm.Simulation n={self.n} interp={s['interp']} scheme={s['scheme']} "
                f"dt={dt} step={self.step} time={self.time:.6g}>")
