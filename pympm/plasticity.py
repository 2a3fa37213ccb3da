"""Stand-alone constitutive returns (not yet part of the time step).

:func:`mohr_coulomb_return` wraps ``mpm_mc_return``: the closed-form
Mohr-Coulomb return of Clausen, Damkilde & Andersen (2006, 2007) in principal
stress space, in the seed's convention (tension positive, sigma_1 <= sigma_2
<= sigma_3, seed Eqs. 32 and 34).
"""
import numpy as np

from ._core import (InvalidInputError, NonFiniteError, _check, as_f64, as_real, c_double_ptr,
                    context, ffi, lib)

__all__ = ["mohr_coulomb_return", "REGIONS"]

#: Names of the values of ``mpm_mc_region``, indexed by the region code.
REGIONS = ("elastic", "plane", "compression line", "extension line", "apex")


def mohr_coulomb_return(stress, E, nu, c, phi, psi):
    """Return trial stresses to the Mohr-Coulomb yield surface.

    Parameters
    ----------
    stress : array_like, shape (n, 3, 3) or (3, 3)
        Symmetric trial stresses [Pa], tension positive.
    E : float
        Young's modulus [Pa], > 0.
    nu : float
        Poisson's ratio [-], in (-1, 0.5).
    c : float
        Cohesion [Pa], >= 0.
    phi : float
        Friction angle [deg], in [0, 90).
    psi : float
        Dilation angle [deg], in [0, phi].  ``c > 0 or phi > 0`` is required.

    Returns
    -------
    returned : ndarray, same shape as ``stress``
        Returned stresses [Pa].  Elastic trials are returned bit for bit.
    region : ndarray of int32, shape (n,) (or a 0-d array for a (3, 3) input)
        Index into :data:`REGIONS` of each point.  With ``psi = 0``, trials
        whose mean stress exceeds ``c cot(phi)`` cannot be returned with a
        non-negative plastic multiplier; they go to the apex by convention.

    Raises
    ------
    InvalidInputError
        Bad shape, non-symmetric or non-finite stress, or a parameter out of
        range (the message names it).
    NonFiniteError
        A returned stress is not finite (trial stresses near the largest
        double overflow); ``.particle`` is the index of the first such point.
    """
    arr = as_f64(stress, name="stress")
    single = arr.shape == (3, 3)
    if single:
        arr = arr.reshape(1, 3, 3)
    if arr.ndim != 3 or arr.shape[1:] != (3, 3):
        raise InvalidInputError(f"stress: expected shape (n, 3, 3) or (3, 3), got {arr.shape}")
    if not np.isfinite(arr).all():
        raise InvalidInputError("stress: non-finite component")
    asym = np.abs(arr - arr.transpose(0, 2, 1)).max(initial=0.0)
    if asym > 1e-12 * max(np.abs(arr).max(initial=0.0), 1.0):
        raise InvalidInputError(f"stress: not symmetric (max |s_ij - s_ji| = {asym:g} Pa)")
    n = arr.shape[0]
    out = np.empty_like(arr)
    region = np.empty(n, dtype=np.int32)
    prm = [as_real(v, name) for v, name in ((E, "E"), (nu, "nu"), (c, "c"), (phi, "phi"),
                                             (psi, "psi"))]
    ctx = context()
    _check(lib.mpm_mc_return(ctx, n, c_double_ptr(arr), *prm, c_double_ptr(out),
                             ffi.from_buffer("int32_t[]", region)), ctx)
    bad = ~np.isfinite(out.reshape(n, 9)).all(axis=1)
    if bad.any():
        p = int(np.flatnonzero(bad)[0])
        raise NonFiniteError(lib.MPM_ENONFINITE,
                             f"mohr_coulomb_return: the returned stress of point {p} is not "
                             f"finite (trial principal stresses {np.linalg.eigvalsh(arr[p])} Pa; "
                             f"stresses this large overflow the return)", particle=p)
    if single:
        return out[0], region.reshape(())
    return out, region
