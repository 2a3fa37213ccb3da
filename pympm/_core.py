"""Errors, status checking, contexts and zero-copy views over C memory.

Everything that touches the cffi module directly in more than one place lives
here: the status -> exception table, ``_check()``, the per-thread
``mpm_ctx`` and the ``__array_interface__`` holders behind every view.
"""
import os
import threading

import numpy as np

# OpenMP threads that wait at a barrier spin for about 300 000 iterations
# before they sleep (libgomp's default).  When other processes keep the
# cores busy, a spinning thread holds the core its partner needs: measured on
# the 2-core development machine under such load, 100k particles on 2 threads
# ran at 1.2 M particle-steps/s with the default, 11.9 M with a spin count of
# 10 000 and 18 M never spinning (one thread: 17 M); on the idle machine
# 10 000 costs nothing measurable (29.0 M against 25.5 M with the default).
# libgomp reads this when it is loaded (with libmpm, below); the user's own
# settings win.
if "GOMP_SPINCOUNT" not in os.environ and "OMP_WAIT_POLICY" not in os.environ:
    os.environ["GOMP_SPINCOUNT"] = "10000"

try:
    from ._mpm import ffi, lib
except ImportError as exc:  # pragma: no cover - only without a build
    raise ImportError(
        "pympm's compiled extension is missing or cannot load build/libmpm.so; "
        "run `make lib py` in the repository root") from exc

__all__ = [
    "ffi", "lib", "MpmError", "OutOfMemoryError", "InvalidInputError",
    "BoundsError", "JacobianError", "NonFiniteError", "ConvergenceError",
    "OutputError", "RunInterrupted", "UnstableError", "context", "_check",
    "as_f64", "make_view", "as_number", "as_count", "as_real",
]


# ------------------------------------------------------------------ errors
class MpmError(Exception):
    """A failure reported by the C core (or found by pympm's own checks).

    Attributes
    ----------
    code : int
        The ``mpm_status`` value (``MPM_E*``).
    message : str
        Details from ``mpm_ctx_errmsg`` (what, where, values).
    step : int or None
        Step of the failure, None where not applicable.
    particle : int or None
        Index of the offending particle, None where not applicable.
    """

    def __init__(self, code, message, step=None, particle=None):
        self.code = int(code)
        self.message = str(message)
        self.step = step
        self.particle = particle
        super().__init__(self.message)

    def __str__(self):
        where = []
        if self.step is not None:
            where.append(f"step {self.step}")
        if self.particle is not None:
            where.append(f"particle {self.particle}")
        suffix = f" [{', '.join(where)}]" if where else ""
        return f"{self.message}{suffix}"


class OutOfMemoryError(MpmError, MemoryError):
    """MPM_ENOMEM: an allocation failed."""


class InvalidInputError(MpmError, ValueError):
    """MPM_EINVAL: an argument or parameter is invalid (misuse)."""

    def __init__(self, message, code=None, step=None, particle=None):
        super().__init__(lib.MPM_EINVAL if code is None else code, message,
                         step, particle)


class BoundsError(MpmError):
    """MPM_EBOUNDS: a particle (or its domain) left the grid."""


class JacobianError(MpmError):
    """MPM_EJACOBIAN: det F <= 0 at a particle."""


class NonFiniteError(MpmError):
    """MPM_ENONFINITE: a non-finite value appeared in the particle state."""


class ConvergenceError(MpmError):
    """MPM_ENOCONV: a constitutive return mapping failed."""


class OutputError(MpmError):
    """MPM_EIO: input or output failed."""


class RunInterrupted(MpmError):
    """MPM_EINTR: the run callback asked to stop."""


class UnstableError(MpmError):
    """MPM_EUNSTABLE: the run was judged unstable (energy growth)."""


ERRORS = {
    lib.MPM_ENOMEM: OutOfMemoryError,
    lib.MPM_EINVAL: InvalidInputError,
    lib.MPM_EBOUNDS: BoundsError,
    lib.MPM_EJACOBIAN: JacobianError,
    lib.MPM_ENONFINITE: NonFiniteError,
    lib.MPM_ENOCONV: ConvergenceError,
    lib.MPM_EIO: OutputError,
    lib.MPM_EINTR: RunInterrupted,
    lib.MPM_EUNSTABLE: UnstableError,
}


def strerror(code):
    """Fixed description of a status code (``mpm_strerror``)."""
    return ffi.string(lib.mpm_strerror(int(code))).decode("utf-8", "replace")


def error_from(code, ctx=None):
    """Build the exception for status ``code`` from the details in ``ctx``."""
    code = int(code)
    message, step, particle = "", None, None
    if ctx is not None:
        message = ffi.string(lib.mpm_ctx_errmsg(ctx)).decode("utf-8", "replace")
        s = ffi.new("int64_t *", -1)
        p = ffi.new("int64_t *", -1)
        lib.mpm_ctx_errwhere(ctx, s, p)
        step = int(s[0]) if s[0] >= 0 else None
        particle = int(p[0]) if p[0] >= 0 else None
    if not message:
        message = strerror(code)
    cls = ERRORS.get(code, MpmError)
    if cls is InvalidInputError:
        return InvalidInputError(message, code, step, particle)
    return cls(code, message, step, particle)


def _check(status, ctx=None):
    """Raise the exception for a non-zero ``mpm_status``; return None on MPM_OK."""
    if status != lib.MPM_OK:
        raise error_from(status, ctx)


# ------------------------------------------------------------------ contexts
_local = threading.local()


def context():
    """The calling thread's ``mpm_ctx`` (created on first use, freed by gc)."""
    ctx = getattr(_local, "ctx", None)
    if ctx is None:
        pp = ffi.new("mpm_ctx **")
        _check(lib.mpm_ctx_alloc(pp))
        ctx = ffi.gc(pp[0], lib.mpm_ctx_free)
        _local.ctx = ctx
    return ctx


# ------------------------------------------------------------------ arrays
def as_number(value, name, minimum=0.0, strict=False, what="a number"):
    """float(value), finite and >= minimum (> minimum with strict), or
    InvalidInputError naming the parameter."""
    try:
        v = float(value)
    except (TypeError, ValueError, OverflowError):
        raise InvalidInputError(f"{name}: expected {what}, got {value!r}") from None
    if not (np.isfinite(v) and (v > minimum if strict else v >= minimum)):
        raise InvalidInputError(f"{name}: must be finite and {'>' if strict else '>='} "
                                f"{minimum:g}, got {value!r}")
    return v


INT64_MAX = 2 ** 63 - 1


def as_count(value, name, minimum=0, maximum=INT64_MAX):
    """int(value) for an integer in [minimum, maximum] (an int, a numpy integer
    or a float with an integral value), or InvalidInputError naming the
    parameter.  NaN, inf, strings, bools, fractions and values beyond int64 are
    rejected (the C core takes int64)."""
    ok = False
    if isinstance(value, np.ndarray) and value.ndim == 0:
        value = value.item()
    if isinstance(value, (int, np.integer)) and not isinstance(value, (bool, np.bool_)):
        v, ok = int(value), True
    elif isinstance(value, (float, np.floating)) and np.isfinite(value) \
            and float(value) == int(value):
        v, ok = int(value), True
    if not ok or not minimum <= v <= maximum:
        top = "" if maximum == INT64_MAX else f" and <= {maximum}"
        raise InvalidInputError(f"{name}: expected an integer >= {minimum}{top}, got {value!r}")
    return v


def as_real(value, name):
    """float(value), finite (any sign), or InvalidInputError naming the parameter."""
    try:
        v = float(value)
    except (TypeError, ValueError, OverflowError):
        raise InvalidInputError(f"{name}: expected a number, got {value!r}") from None
    if not np.isfinite(v):
        raise InvalidInputError(f"{name}: must be finite, got {value!r}")
    return v


def as_f64(a, shape=None, name="array"):
    """``np.ascontiguousarray(a, float64)``, optionally checked against ``shape``.

    ``shape`` entries of None match any length.  Raises InvalidInputError
    naming ``name`` on a mismatch or on non-finite values.
    """
    try:
        arr = np.ascontiguousarray(a, dtype=np.float64)
    except (TypeError, ValueError, OverflowError) as exc:
        raise InvalidInputError(f"{name}: cannot convert to float64 ({exc})") from None
    if shape is not None:
        ok = arr.ndim == len(shape) and all(
            s is None or s == d for s, d in zip(shape, arr.shape))
        if not ok:
            want = "(" + ", ".join("n" if s is None else str(s) for s in shape) + ")"
            raise InvalidInputError(f"{name}: expected shape {want}, got {arr.shape}")
    return arr


def c_double_ptr(arr):
    """A ``double *`` over a C-contiguous float64 array (no copy)."""
    return ffi.from_buffer("double[]", arr)


class _ViewHolder:
    """Exposes C memory through ``__array_interface__`` and keeps its owner.

    numpy stores the holder as the array's ``.base``; the holder references
    the Python object that owns the memory, so the memory lives at least as
    long as any view of it.
    """

    __slots__ = ("owner", "__array_interface__")

    def __init__(self, owner, address, shape, strides, typestr, readonly):
        self.owner = owner
        self.__array_interface__ = {
            "version": 3,
            "shape": tuple(int(s) for s in shape),
            "strides": tuple(int(s) for s in strides),
            "typestr": typestr,
            "data": (int(address), bool(readonly)),
        }


def make_view(owner, ptr, shape, strides, typestr, readonly=False):
    """numpy array over ``ptr`` (a cffi pointer) that keeps ``owner`` alive."""
    address = int(ffi.cast("uintptr_t", ptr))
    arr = np.asarray(_ViewHolder(owner, address, shape, strides, typestr, readonly))
    if readonly:
        arr.flags.writeable = False
    return arr
