"""Material descriptions and the name -> C kind registry.

A material is a Python object holding its parameters; ``c_params()`` gives the
array handed to ``mpm_sim_add_material`` in the order of the registry entry.
New constitutive models register themselves with :func:`register`.
"""
from dataclasses import dataclass

import numpy as np

from ._core import InvalidInputError, as_number, as_real, lib

__all__ = ["Material", "Elastic", "MohrCoulomb", "register", "REGISTRY", "from_dict"]


@dataclass(frozen=True)
class Kind:
    """Registry entry: C enum value, parameter names sent to C, Python class,
    and the names of the state variables (the output's field names)."""
    name: str
    c_kind: int
    param_names: tuple
    cls: type
    n_state: int = 0
    state_names: tuple = ()


REGISTRY = {}


def register(name, c_kind, param_names, n_state=0, state_names=()):
    """Class decorator: register a material class under ``name``; ``state_names``
    names its ``n_state`` state variables in order."""
    def deco(cls):
        REGISTRY[name] = Kind(name, int(c_kind), tuple(param_names), cls, int(n_state),
                              tuple(state_names))
        cls.kind = name
        return cls
    return deco


class Material:
    """Base class: a constitutive model plus a density.

    Subclasses define their parameters as attributes named in the registry
    entry, and ``rho`` [kg/m^3], used to give particles mass = rho * area.
    """

    kind = None
    rho = None

    @property
    def entry(self):
        return REGISTRY[self.kind]

    def c_params(self):
        """Parameters for C, as float64 array in registry order."""
        return np.array([float(getattr(self, p)) for p in self.entry.param_names],
                        dtype=np.float64)

    def as_dict(self):
        d = {"kind": self.kind, "rho": self.rho}
        d.update({p: getattr(self, p) for p in self.entry.param_names})
        return d


@register("elastic", lib.MPM_MAT_ELASTIC, ("E", "nu"))
class Elastic(Material):
    """Linear isotropic elasticity (plane strain).

    Parameters
    ----------
    E : float
        Young's modulus [Pa], > 0.
    nu : float
        Poisson's ratio [-], in (-1, 0.5).
    rho : float
        Density [kg/m^3], > 0.

    Range checks on E and nu are done by the C core when the material is
    added to a simulation (``Scene.build``); ``rho`` is checked here.
    """

    def __init__(self, E, nu, rho):
        self.E = as_real(E, "E")
        self.nu = as_real(nu, "nu")
        self.rho = as_number(rho, "rho", strict=True)

    def __repr__(self):
        return f"Elastic(E={self.E!r}, nu={self.nu!r}, rho={self.rho!r})"

    def wave_speed(self):
        """P-wave speed in plane strain, sqrt(E (1-nu) / ((1+nu)(1-2nu) rho)) [m/s]."""
        E, nu = self.E, self.nu
        return float(np.sqrt(E * (1 - nu) / ((1 + nu) * (1 - 2 * nu) * self.rho)))


@register("mohr-coulomb", lib.MPM_MAT_MOHR_COULOMB, ("E", "nu", "c", "phi", "psi", "e0", "e_max"),
          n_state=3, state_names=("plastic_strain", "plastic_volumetric_strain",
                                  "dilation_cutoff"))
class MohrCoulomb(Elastic):
    """Mohr-Coulomb plasticity with linear isotropic elasticity (plane strain).

    Yield function seed Eq. (32), plastic potential with dilation angle psi
    (Eq. 34), closed-form return in principal stress space (Clausen,
    Damkilde & Andersen 2006, 2007).  State variables per particle:
    the equivalent plastic strain sqrt(2/3 de_p:de_p) summed over steps
    (on the yield plane gamma_p sqrt(1/3 + sin^2 psi / 9)), the plastic
    volumetric strain, and the dilation cut-off flag (0: dense; 1 or 2:
    the void ratio has reached e_max).

    Dilation cut-off (seed Section 3.2): with ``e_max`` > 0 a point whose
    void ratio e = (1 + e0) J - 1 reaches e_max (J = det F) stops dilating
    (psi = 0 from then on) and joins a new body: the first such point of a
    body creates it, ranked after every body in the contact hierarchy, with
    the parent body's friction against the others and tan(phi) against the
    parent.  With contact (:class:`pympm.Contact`) the loose material can
    then slide over the dense material beneath it.

    Parameters
    ----------
    E : float
        Young's modulus [Pa], > 0.
    nu : float
        Poisson's ratio [-], in (-1, 0.5).
    rho : float
        Density [kg/m^3], > 0.
    c : float
        Cohesion [Pa], >= 0.
    phi : float
        Friction angle [degrees], in [0, 90).
    psi : float
        Dilation angle [degrees], in [0, phi]; c > 0 or phi > 0.
    e0 : float, default 0.5
        Initial void ratio [-], >= 0 (the paper's value), for the void ratio
        output and the cut-off.
    e_max : float, default 0
        Maximum void ratio [-] of the dilation cut-off, > e0; 0: no cut-off.
    """

    OPTIONAL = {"e0": 0.5, "e_max": 0.0}

    def __init__(self, E, nu, rho, c, phi, psi=0.0, e0=0.5, e_max=0.0):
        super().__init__(E, nu, rho)
        self.c = as_real(c, "c")
        self.phi = as_real(phi, "phi")
        self.psi = as_real(psi, "psi")
        self.e0 = as_real(e0, "e0")
        self.e_max = as_real(e_max, "e_max")

    def void_ratio(self, J):
        """Void ratio e = (1 + e0) J - 1 for det F = J [-]."""
        return (1.0 + self.e0) * np.asarray(J) - 1.0

    def __repr__(self):
        cut = f", e0={self.e0!r}, e_max={self.e_max!r}" if self.e_max else ""
        return (f"MohrCoulomb(E={self.E!r}, nu={self.nu!r}, rho={self.rho!r}, c={self.c!r}, "
                f"phi={self.phi!r}, psi={self.psi!r}{cut})")


def from_dict(d, where="material"):
    """Build a material from a mapping with a ``kind`` key (default "elastic")."""
    d = dict(d)
    kind = d.pop("kind", "elastic")
    if kind not in REGISTRY:
        raise InvalidInputError(f"{where}.kind: unknown material kind {kind!r} "
                                f"(known: {', '.join(sorted(REGISTRY))})")
    entry = REGISTRY[kind]
    allowed = set(entry.param_names) | {"rho"}
    for key in d:
        if key not in allowed:
            raise InvalidInputError(f"{where}: unknown key {key!r} for kind {kind!r}")
    missing = allowed - set(d) - set(getattr(entry.cls, "OPTIONAL", {}))
    if missing:
        raise InvalidInputError(f"{where}: missing {', '.join(sorted(missing))}")
    return entry.cls(**d)
