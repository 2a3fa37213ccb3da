"""Particle sets on a regular lattice: rectangles, disks, polygons.

Each grid cell of size ``h`` holds ``ppc x ppc`` particles, each the centre of
its square sub-cell of side ``h / ppc``.  The lattice is aligned with the cells
of a grid whose lower-left corner is ``origin``, so bodies cut from the same
lattice fit together without gaps or overlaps.
"""
from dataclasses import dataclass

import numpy as np

from ._core import InvalidInputError, as_count, as_number

__all__ = ["ParticleSet", "rectangle", "disk", "polygon", "lattice"]

_EPS = 1e-9  # tolerance in lattice units for points on a boundary


@dataclass
class ParticleSet:
    """Initial particle geometry.

    Attributes
    ----------
    pos : ndarray, shape (n, 2)
        Particle centres [m].
    vol0 : ndarray, shape (n,)
        Initial areas (volume per unit thickness) [m^2].
    half0 : ndarray, shape (n, 2)
        Initial half-sizes of the particle domains [m].
    """

    pos: np.ndarray
    vol0: np.ndarray
    half0: np.ndarray

    def __post_init__(self):
        # shapes are checked, never reshaped: a (2, n) array where (n, 2) is
        # expected would otherwise pair the coordinates of different particles
        for name, ncomp in (("pos", 2), ("vol0", 0), ("half0", 2)):
            try:
                arr = np.ascontiguousarray(getattr(self, name), dtype=np.float64)
            except (TypeError, ValueError, OverflowError) as exc:
                raise InvalidInputError(f"{name}: cannot convert to float64 ({exc})") from None
            want = (arr.ndim == 1) if ncomp == 0 else (arr.ndim == 2 and arr.shape[1] == ncomp)
            if not want:
                form = "(n,)" if ncomp == 0 else f"(n, {ncomp})"
                hint = " (a (2, n) array: pass its transpose .T)" \
                    if ncomp == 2 and arr.ndim == 2 and arr.shape[0] == 2 else ""
                raise InvalidInputError(f"{name}: expected shape {form}, got {arr.shape}{hint}")
            if not np.isfinite(arr).all():
                bad = int(np.flatnonzero(~np.isfinite(arr.reshape(len(arr), -1)).all(axis=1))[0])
                raise InvalidInputError(f"{name}: non-finite value at particle {bad}")
            setattr(self, name, arr)
        n = self.pos.shape[0]
        for name, want in (("vol0", (n,)), ("half0", (n, 2))):
            if getattr(self, name).shape != want:
                raise InvalidInputError(
                    f"{name}: expected shape {want}, one row per particle of pos "
                    f"{self.pos.shape}, got {getattr(self, name).shape} (the sets disagree "
                    f"on the particle count)")
        if n and not (self.vol0 > 0).all():
            bad = int(np.flatnonzero(~(self.vol0 > 0))[0])
            raise InvalidInputError(f"vol0: initial volumes must be > 0, got {self.vol0[bad]!r} "
                                    f"at particle {bad}")
        if n and not (self.half0 >= 0).all():
            bad = int(np.flatnonzero(~(self.half0 >= 0).all(axis=1))[0])
            raise InvalidInputError(f"half0: half-sizes must be >= 0, got "
                                    f"{self.half0[bad].tolist()} at particle {bad}")

    def __len__(self):
        return self.pos.shape[0]

    @property
    def n(self):
        """Number of particles."""
        return len(self)

    def __add__(self, other):
        return ParticleSet(np.concatenate([self.pos, other.pos]),
                           np.concatenate([self.vol0, other.vol0]),
                           np.concatenate([self.half0, other.half0]))

    def select(self, mask):
        """The particles where ``mask`` (bool array, shape (n,)) is True."""
        mask = np.asarray(mask, dtype=bool)
        return ParticleSet(self.pos[mask], self.vol0[mask], self.half0[mask])


#: Most particles per cell and direction a lattice takes (64 x 64 per cell).
MAX_PPC = 64


def _check_lattice(h, ppc):
    h = as_number(h, "h", strict=True, what="a cell size [m]")
    ppc = as_count(ppc, "ppc", minimum=1, maximum=MAX_PPC)
    return h, ppc


def _axis(lo, hi, o, d):
    """Lattice centres o + (k + 1/2) d with lo <= centre < hi."""
    kmin = int(np.ceil((lo - o) / d - 0.5 - _EPS))
    kmax = int(np.ceil((hi - o) / d - 0.5 - _EPS)) - 1
    return o + (np.arange(kmin, kmax + 1) + 0.5) * d


def lattice(x0, y0, x1, y1, h, ppc=2, origin=(0.0, 0.0)):
    """All lattice points with centres in the box [x0, x1) x [y0, y1).

    Parameters
    ----------
    x0, y0, x1, y1 : float
        Box corners [m].
    h : float
        Grid cell size [m].
    ppc : int
        Particles per cell in each direction.
    origin : (float, float)
        Grid origin [m] that the lattice is aligned with.

    Returns
    -------
    ParticleSet
        Ordered row by row (y outer, x inner).
    """
    h, ppc = _check_lattice(h, ppc)
    d = h / ppc
    xs = _axis(float(x0), float(x1), float(origin[0]), d)
    ys = _axis(float(y0), float(y1), float(origin[1]), d)
    X, Y = np.meshgrid(xs, ys)
    pos = np.column_stack([X.ravel(), Y.ravel()])
    n = pos.shape[0]
    return ParticleSet(pos, np.full(n, d * d), np.full((n, 2), 0.5 * d))


def rectangle(x0, y0, x1, y1, h, ppc=2, origin=(0.0, 0.0)):
    """Particles filling the rectangle [x0, x1] x [y0, y1].

    Parameters
    ----------
    x0, y0, x1, y1 : float
        Lower-left and upper-right corners [m]; x1 > x0, y1 > y0.
    h : float
        Grid cell size [m].
    ppc : int, default 2
        Particles per cell in each direction (ppc^2 per cell).
    origin : (float, float), default (0, 0)
        Origin of the grid the lattice is aligned with [m].

    Returns
    -------
    ParticleSet
        Areas (h/ppc)^2 [m^2], half-sizes h/(2 ppc) [m].
    """
    if not (x1 > x0 and y1 > y0):
        raise InvalidInputError(f"rectangle: need x1 > x0 and y1 > y0, got ({x0}, {y0}, {x1}, {y1})")
    return lattice(x0, y0, x1, y1, h, ppc, origin)


def disk(cx, cy, r, h, ppc=2, origin=(0.0, 0.0)):
    """Particles of the lattice whose centres lie inside the disk.

    Parameters
    ----------
    cx, cy : float
        Centre [m].
    r : float
        Radius [m], > 0.
    h, ppc, origin
        As for :func:`rectangle`.
    """
    if not r > 0:
        raise InvalidInputError(f"r: disk radius must be > 0, got {r}")
    ps = lattice(cx - r, cy - r, cx + r, cy + r, h, ppc, origin)
    d2 = (ps.pos[:, 0] - cx) ** 2 + (ps.pos[:, 1] - cy) ** 2
    return ps.select(d2 < r * r)


def _inside_polygon(pts, verts):
    """Even-odd rule for points (n, 2) against a closed polygon (m, 2)."""
    x, y = pts[:, 0], pts[:, 1]
    inside = np.zeros(len(pts), dtype=bool)
    xj, yj = verts[-1]
    for xi, yi in verts:
        crosses = (yi > y) != (yj > y)
        with np.errstate(divide="ignore", invalid="ignore"):
            xint = xi + (y - yi) * (xj - xi) / (yj - yi)
        inside ^= crosses & (x < xint)
        xj, yj = xi, yi
    return inside


def polygon(vertices, h, ppc=2, origin=(0.0, 0.0)):
    """Particles of the lattice whose centres lie inside a polygon.

    Parameters
    ----------
    vertices : array_like, shape (m, 2)
        Polygon corners in order (either orientation), m >= 3 [m].
    h, ppc, origin
        As for :func:`rectangle`.
    """
    v = np.asarray(vertices, dtype=np.float64)
    if v.ndim != 2 or v.shape[1] != 2 or v.shape[0] < 3:
        raise InvalidInputError(f"vertices: expected shape (m >= 3, 2), got {v.shape}")
    lo, hi = v.min(axis=0), v.max(axis=0)
    ps = lattice(lo[0], lo[1], hi[0], hi[1], h, ppc, origin)
    return ps.select(_inside_polygon(ps.pos, v))
