"""The benchmark suite: run time against error, numerical stability, scaling.

Modules
-------
accuracy
    The verification cases swept over resolution, interpolation and update
    scheme: wall time, particle-steps per second and error of every run; the
    Pareto front per case and the cheapest configuration for a target error.
stability
    Largest stable Courant number per interpolation and points per cell,
    stiffness contrast between two bodies in contact, large deformation, and
    the automatic time step against fixed ones.
scaling
    Particle-steps per second against N and threads, a cost model linear in
    particles and touched nodes, and the measured savings of what the code
    skips.

``python -m benchmarks`` runs them all and writes ``docs/benchmarks.json``;
``make bench`` then renders ``benchmarks/notebooks/benchmarks.py`` to
``docs/benchmarks.html``.  Every sweep takes ``quick=True`` for a handful of
points (what ``make test`` runs).  Speed is measured here, never asserted
in tests; the machine is shared, so every ratio in a table is taken from
runs of the same sweep, and the load average is recorded beside it.
"""
import math
import os
import time

from verification.cases import quick  # noqa: F401  (quick mode, PYMPM_QUICK=1)

UNSTABLE_NAMES = ("UnstableError", "JacobianError", "NonFiniteError", "BoundsError",
                  "ConvergenceError")


def load():
    """1-minute load average of the machine (other jobs share its 2 cores)."""
    try:
        return os.getloadavg()[0]
    except OSError:  # pragma: no cover - not on Linux
        return float("nan")


class Timer:
    """Wall clock of a ``with`` block [s] (``.seconds``)."""

    def __enter__(self):
        self.t0 = time.perf_counter()
        return self

    def __exit__(self, *exc):
        self.seconds = time.perf_counter() - self.t0
        return False


def finite(x):
    return x is not None and isinstance(x, (int, float)) and math.isfinite(x)


def pareto_front(records, x="wall", y="error"):
    """The non-dominated records: no other record is at least as good in both
    ``x`` and ``y`` and better in one (both minimised).

    Records with a non-finite ``x`` or ``y`` (failed runs) are left out.
    Returns them sorted by ``x`` (so ``y`` falls along the front).
    """
    pts = sorted((r for r in records if finite(r.get(x)) and finite(r.get(y))),
                 key=lambda r: (r[x], r[y]))
    front, best = [], math.inf
    for r in pts:
        if r[y] < best:
            front.append(r)
            best = r[y]
    return front


def dominated(r, records, x="wall", y="error"):
    """True if some record of ``records`` dominates ``r``."""
    return any(o[x] <= r[x] and o[y] <= r[y] and (o[x] < r[x] or o[y] < r[y])
               for o in records if finite(o.get(x)) and finite(o.get(y)))


def cheapest(records, targets=(0.1, 0.01, 0.001), x="wall", y="error"):
    """For each target error, the record with ``y <= target`` and least ``x``.

    Returns
    -------
    list of (target, record or None)
        None where no run reached the target.
    """
    out = []
    for tgt in targets:
        ok = [r for r in records if finite(r.get(y)) and r[y] <= tgt and finite(r.get(x))]
        out.append((tgt, min(ok, key=lambda r: r[x]) if ok else None))
    return out
