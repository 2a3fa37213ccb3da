"""Solver settings: the one list of keys, with defaults and checks.

:data:`KEYS` is read by ``Scene(...)`` (its signature and docstring),
``Simulation.solver`` / ``Simulation.set_solver``, the ``[solver]`` table of
scene files and the conversion to the C ``mpm_solver_spec``; a key added here
is accepted by all of them.
"""
from typing import NamedTuple

import numpy as np

from ._core import InvalidInputError, as_count, as_number, as_real, ffi, lib
from .grid import interp_name, parse_interp, parse_scheme, scheme_name

__all__ = ["KEYS", "SOLVER_KEYS", "TRANSFERS", "REQUIRED", "settings", "changed", "to_spec", "from_spec"]


class _Required:
    def __repr__(self):
        return "REQUIRED"


REQUIRED = _Required()  # the default of a key that must be given (dt)
DT_UNBOUNDED = 1e300  # the C dt of dt = "auto" without dt_max: no bound
COURANT_AUTO = 0.3  # the Courant number of dt = "auto" when none is given


class Key(NamedTuple):
    """One solver setting: its default, and type and meaning for the docs."""
    default: object
    kind: str
    doc: str


# In the order of Simulation.solver (and of the params written to output files).
KEYS = {
    "interp": Key("mpm", 'str, default "mpm"', '"mpm", "ugimp", "gauss1".."gauss4", "bspline2", "bspline3"\n'
                  '(quadratic, cubic B-splines) or "cpdi" (convected parallelogram domains).'),
    "scheme": Key("usf", 'str, default "usf"', '"usf", "usl" or "musl".'),
    "dt": Key(REQUIRED, 'float or "auto"',
              'Time step [s], > 0 (keyword, required).  "auto": every step takes\n'
              "dt = courant h / max_p (c_p + |v_p|) with c_p the P-wave speed at the\n"
              "particle's current density, at most ``dt_max``."),
    "dt_max": Key(None, "float, optional", "Upper bound of the automatic time step [s]."),
    "courant": Key(None, f'float, default {COURANT_AUTO} with dt = "auto"',
                   "Courant number of the automatic time step, in (0, 2]."),
    "pic": Key(0.0, "float, default 0", "PIC fraction of the particle velocity update [-], "
               "0 = FLIP (transfer \"flip\" only)."),
    "gravity": Key((0.0, 0.0), "(float, float), default (0, 0)",
                   "Body force per unit mass [m/s^2]."),
    "damping": Key(0.0, "float, default 0",
                   "Local (Cundall) damping coefficient [-], in [0, 1)."),
    "mass_tol": Key(1e-3, "float, default 1e-3",
                    "Nodes lighter than mass_tol * mean particle mass get no force [-]."),
    "fbar": Key(False, "bool, default False",
                "F-bar against volumetric locking: each particle's volume change in a step\n"
                "is replaced by the volume-weighted mean over the particles of its cell\n"
                "(Coombs et al. 2018; csrc/fbar.c).  For nearly isochoric flow (undrained\n"
                "clay, psi = 0, nu near 1/2)."),
    "threads": Key(0, "int, default 0", "OpenMP threads, 0 = the OpenMP default."),
    "transfer": Key("flip", 'str, default "flip"',
                    '"flip" (FLIP, blended with PIC by ``pic``), "apic" (affine PIC,\n'
                    "Jiang et al. 2015) or \"tpic\" (Taylor PIC, Nakamura et al. 2023): the\n"
                    "particle velocity update; apic and tpic carry a 2 x 2 matrix per\n"
                    "particle (``Simulation.affine``) and need pic = 0."),
}
TRANSFERS = {"flip": lib.MPM_TRANSFER_FLIP, "apic": lib.MPM_TRANSFER_APIC,
             "tpic": lib.MPM_TRANSFER_TPIC}
SOLVER_KEYS = tuple(KEYS)


def docs(indent="    "):
    """The numpy-style parameter entries of the keys (for docstrings)."""
    out = []
    for name, key in KEYS.items():
        out.append(f"{indent}{name} : {key.kind}")
        out.extend(f"{indent}    {line}" for line in key.doc.split("\n"))
    return "\n".join(out)


def _unknown(keys, where):
    unknown = set(keys) - set(KEYS)
    if unknown:
        raise InvalidInputError(f"{where}: unknown parameter(s) {', '.join(sorted(unknown))}")


def settings(given, where="solver"):
    """The full settings dict from the keys ``given`` (the others at their
    defaults), checked for names and types (ranges are the C core's).

    Raises
    ------
    InvalidInputError
        An unknown key, a missing required one or a value of the wrong type.
    """
    _unknown(given, where)
    d = {}
    for name, key in KEYS.items():
        value = given.get(name, key.default)
        if value is REQUIRED:
            raise InvalidInputError(f"{name}: required")
        d[name] = value
    if not isinstance(d["gravity"], str):
        try:
            d["gravity"] = tuple(d["gravity"])
        except TypeError:
            pass  # named by to_spec
    to_spec(d)
    return d


def changed(current, changes, where="set_solver"):
    """``current`` settings (a full dict) with ``changes`` applied.

    Switching between a fixed and the automatic time step drops the Courant
    number (and bound) of the old mode unless ``changes`` gives them.
    """
    _unknown(changes, where)
    d = dict(current)
    if "dt" in changes and "courant" not in changes:
        if isinstance(changes["dt"], str) and changes["dt"] == "auto":
            if d["dt"] != "auto":
                d["courant"] = None  # the default of dt = "auto"
        elif d["dt"] == "auto":
            d["courant"] = 0.0
            if "dt_max" not in changes:
                d["dt_max"] = None
    d.update(changes)
    return d


def to_spec(d):
    """Settings dict (all of :data:`KEYS`) -> new ``mpm_solver_spec *``."""
    _unknown(d, "solver")
    s = ffi.new("mpm_solver_spec *")
    for key in ("interp", "scheme", "transfer"):
        if not isinstance(d[key], str):
            raise InvalidInputError(f"{key}: expected a name, got {d[key]!r}")
    s.interp, s.gauss_n = parse_interp(d["interp"])
    s.scheme = parse_scheme(d["scheme"])
    if d["transfer"] not in TRANSFERS:
        raise InvalidInputError(f"transfer: unknown transfer {d['transfer']!r} "
                                f"(known: {', '.join(TRANSFERS)})")
    s.transfer = TRANSFERS[d["transfer"]]
    d = dict(d)
    auto = isinstance(d["dt"], str) and d["dt"] == "auto"
    if isinstance(d["dt"], str) and not auto:
        raise InvalidInputError(f"dt: expected a number or 'auto', got {d['dt']!r}")
    courant = d.get("courant")
    courant = as_real((COURANT_AUTO if auto else 0.0) if courant is None else courant, "courant")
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
    if not isinstance(d["fbar"], (bool, np.bool_)):
        raise InvalidInputError(f"fbar: expected true or false, got {d['fbar']!r}")
    s.fbar = int(bool(d["fbar"]))
    return s


def from_spec(s):
    """``mpm_solver_spec`` -> settings dict (the keys of :data:`KEYS`, in order)."""
    auto = s.courant > 0
    d = {"interp": interp_name(s.interp, s.gauss_n), "scheme": scheme_name(s.scheme),
         "dt": "auto" if auto else s.dt,
         "dt_max": (None if s.dt >= DT_UNBOUNDED else s.dt) if auto else None,
         "courant": s.courant, "pic": s.pic, "gravity": (s.gravity[0], s.gravity[1]),
         "damping": s.damping, "mass_tol": s.mass_tol, "fbar": bool(s.fbar),
         "threads": int(s.threads),
         "transfer": {v: k for k, v in TRANSFERS.items()}[int(s.transfer)]}
    assert tuple(d) == SOLVER_KEYS
    return d
