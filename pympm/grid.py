"""Background grid description, interpolation names and ``interp_weights``."""
import numpy as np

from ._core import (InvalidInputError, _check, as_count, as_f64, as_number, c_double_ptr,
                    context, ffi, lib)

__all__ = ["Grid", "interp_weights", "parse_interp", "interp_name",
           "INTERPS", "SCHEMES", "BC_NAMES", "SIDES"]

BC_NAMES = {"free": lib.MPM_BC_FREE, "fixed": lib.MPM_BC_FIXED, "slip": lib.MPM_BC_SLIP,
            "friction": lib.MPM_BC_FRICTION}
SIDES = {"xmin": lib.MPM_SIDE_XMIN, "xmax": lib.MPM_SIDE_XMAX,
         "ymin": lib.MPM_SIDE_YMIN, "ymax": lib.MPM_SIDE_YMAX}
SIDE_ALIASES = {"left": "xmin", "right": "xmax", "bottom": "ymin", "top": "ymax"}
INTERPS = ("mpm", "ugimp", "gauss1", "gauss2", "gauss3", "gauss4", "bspline2", "bspline3", "cpdi")
#: name -> mpm_interp of the schemes without a parameter
_PLAIN = {"mpm": lib.MPM_INTERP_MPM, "ugimp": lib.MPM_INTERP_UGIMP,
          "bspline2": lib.MPM_INTERP_BSPLINE2, "bspline3": lib.MPM_INTERP_BSPLINE3,
          "cpdi": lib.MPM_INTERP_CPDI}
SCHEMES = {"usf": lib.MPM_USF, "usl": lib.MPM_USL, "musl": lib.MPM_MUSL}


def parse_interp(name):
    """Interpolation name -> (mpm_interp, gauss_n).

    "mpm" (bilinear hats), "ugimp" (undeformed GIMP), "gauss1".."gauss4"
    (n x n Gauss points mapped by F), "bspline2" and "bspline3" (quadratic
    and cubic uniform B-splines on 3 x 3 and 4 x 4 nodes, Steffen, Kirby &
    Berzins 2008).  At the box sides the B-splines are cut: the node beyond
    a side is folded onto the side node and its neighbour (its value
    extrapolated linearly from them), which keeps the partition of unity
    and linear completeness and makes the side node interpolate on the
    side, so a wall condition holds on the wall (docs/DEVELOPMENT.md).
    B-splines ignore the particle half-sizes.
    "cpdi": the hats averaged over the parallelogram domain x_p +- F (lx, 0)
    +- F (0, ly) through its four corners (Sadeghirad, Brannon & Burghardt
    2011): exact internal forces of a homogeneous deformation on any grid.
    """
    if isinstance(name, str) and name in _PLAIN:
        return _PLAIN[name], 0
    if isinstance(name, str) and len(name) == 6 and name.startswith("gauss") \
            and name[5] in "1234":
        return lib.MPM_INTERP_GAUSS, int(name[5])
    raise InvalidInputError(f"interp: unknown interpolation {name!r} "
                            f"(known: {', '.join(INTERPS)})")


def interp_name(interp, gauss_n):
    """(mpm_interp, gauss_n) -> interpolation name."""
    if interp == lib.MPM_INTERP_GAUSS:
        return f"gauss{int(gauss_n)}"
    return {v: k for k, v in _PLAIN.items()}[int(interp)]


def parse_scheme(name):
    if name not in SCHEMES:
        raise InvalidInputError(f"scheme: unknown scheme {name!r} (known: {', '.join(SCHEMES)})")
    return SCHEMES[name]


def scheme_name(value):
    return {v: k for k, v in SCHEMES.items()}[int(value)]


class Grid:
    """Uniform background grid of square cells.

    Parameters
    ----------
    origin : (float, float), default (0, 0)
        Lower-left corner of the box [m].
    h : float
        Cell size [m], > 0.
    nx, ny : int
        Number of cells in x and y, >= 1.
    bc : dict, optional
        Side -> "free" | "fixed" | "slip" | "friction".  Sides are "xmin",
        "xmax", "ymin", "ymax" (or "left", "right", "bottom", "top").  Unnamed
        sides are free.  "friction" is a unilateral Coulomb contact with the
        fixed wall: material pressing on it slides with friction ``wall_mu``
        (or sticks), material moving away is free.
    wall_mu : dict, optional
        Side -> friction coefficient [-] of a "friction" side (default 0).
    """

    def __init__(self, origin=(0.0, 0.0), h=None, nx=None, ny=None, bc=None, wall_mu=None):
        o = as_f64(origin, name="origin")
        if o.shape != (2,) or not np.all(np.isfinite(o)):
            raise InvalidInputError(f"origin: expected two finite numbers, got {origin!r}")
        as_number(h, "h", strict=True, what="a cell size [m]")
        for name, v in (("nx", nx), ("ny", ny)):
            as_count(v, name, minimum=1)
        self.origin = (float(o[0]), float(o[1]))
        self.h = float(h)
        self.nx, self.ny = int(nx), int(ny)
        self.bc = {s: "free" for s in SIDES}
        for name, d in (("bc", bc), ("wall_mu", wall_mu)):
            if not isinstance(d, (dict, type(None))):
                raise InvalidInputError(f"{name}: expected a dict side -> value, got {d!r}")
        for side, kind in (bc or {}).items():
            key = SIDE_ALIASES.get(side, side)
            if key not in SIDES:
                raise InvalidInputError(f"bc: unknown side {side!r} (use xmin, xmax, ymin, ymax "
                                        "or left, right, bottom, top)")
            if not isinstance(kind, str) or kind not in BC_NAMES:
                raise InvalidInputError(f"bc[{side!r}]: unknown condition {kind!r} "
                                        "(use free, fixed, slip, friction)")
            self.bc[key] = kind
        self.wall_mu = {}
        for side, mu in (wall_mu or {}).items():
            key = SIDE_ALIASES.get(side, side)
            if self.bc.get(key) != "friction":
                raise InvalidInputError(f"wall_mu[{side!r}]: side is not a 'friction' side "
                                        f"(bc = {self.bc.get(key)!r})")
            self.wall_mu[key] = as_number(mu, f"wall_mu[{side!r}]")

    def tile_order(self, pos):
        """Permutation grouping particles by the tile of their home cell.

        The core bins particles into tiles of ``mpm_grid_layout`` nodes
        every step; storing them in this order makes the transfers walk
        memory almost sequentially.  Stable: input order within a tile.

        Parameters
        ----------
        pos : array_like, shape (n, 2)
            Positions [m].

        Returns
        -------
        numpy.ndarray of int64, shape (n,)
        """
        pad, tile = ffi.new("int *"), ffi.new("int *")
        lib.mpm_grid_layout(pad, tile)
        pos = np.asarray(pos, dtype=np.float64).reshape(-1, 2)
        c = np.floor((pos - np.asarray(self.origin)) / self.h).astype(np.int64) + pad[0]
        c = np.clip(c, 0, None) // tile[0]
        ntx = (self.nx + 1 + 2 * pad[0] + tile[0] - 1) // tile[0]
        return np.argsort(c[:, 1] * ntx + c[:, 0], kind="stable")

    @property
    def extent(self):
        """(xmin, xmax, ymin, ymax) of the box [m]."""
        x0, y0 = self.origin
        return (x0, x0 + self.nx * self.h, y0, y0 + self.ny * self.h)

    def spec(self):
        """A new ``mpm_grid_spec *`` describing this grid."""
        s = ffi.new("mpm_grid_spec *")
        s.origin[0], s.origin[1] = self.origin
        s.h, s.nx, s.ny = self.h, self.nx, self.ny
        for side, idx in SIDES.items():
            s.bc[idx] = BC_NAMES[self.bc[side]]
            s.mu[idx] = self.wall_mu.get(side, 0.0)
        return s

    @classmethod
    def from_spec(cls, s):
        names = {v: k for k, v in BC_NAMES.items()}
        bc = {side: names[int(s.bc[idx])] for side, idx in SIDES.items()}
        mu = {side: float(s.mu[idx]) for side, idx in SIDES.items() if bc[side] == "friction"}
        return cls((s.origin[0], s.origin[1]), s.h, int(s.nx), int(s.ny), bc, mu)

    def as_dict(self):
        d = {"origin": list(self.origin), "h": self.h, "nx": self.nx,
             "ny": self.ny, "bc": dict(self.bc)}
        if self.wall_mu:
            d["wall_mu"] = dict(self.wall_mu)
        return d

    def __repr__(self):
        mu = f", wall_mu={self.wall_mu}" if self.wall_mu else ""
        return (f"Grid(origin={self.origin}, h={self.h}, nx={self.nx}, ny={self.ny}, "
                f"bc={self.bc}{mu})")

    def __eq__(self, other):
        return isinstance(other, Grid) and self.as_dict() == other.as_dict()


def _rows(a, ncomp, name, n=None):
    """Per-particle rows (n, ncomp) -> component-major contiguous (ncomp, n)."""
    arr = np.asarray(a, dtype=np.float64)
    if arr.ndim == 1 and arr.shape[0] == ncomp:
        arr = arr[None, :]
    arr = as_f64(arr, (n, ncomp), name)
    return np.ascontiguousarray(arr.T)


def interp_weights(grid, interp, pos, half, F=None):
    """Stencil weights and gradients as the integrator computes them.

    Parameters
    ----------
    grid : Grid
    interp : str
        "mpm", "ugimp", "gauss1".."gauss4", "bspline2" or "bspline3".
    pos : array_like, shape (n, 2)
        Particle positions [m] (one row per particle).
    half : array_like, shape (n, 2)
        Half-sizes of the undeformed particle domains [m].
    F : array_like, shape (n, 4), optional
        Deformation gradients (F11, F12, F21, F22); identity by default.

    Returns
    -------
    dict
        ``node_i``, ``node_j`` (int64) and ``w`` [-], ``gx``, ``gy`` [1/m],
        each shaped (n, K) with K = 4 (mpm), 9 (ugimp, bspline2), 16
        (bspline3, cpdi) or 4 n^2 (gauss n).
        Node indices are those of the box and may be -1 or nx + 1 / ny + 1
        on the padding.  Entries of the same node are not merged.
    """
    kind, gn = parse_interp(interp)
    p = _rows(pos, 2, "pos")
    n = p.shape[1]
    hh = _rows(half, 2, "half", n)
    if F is None:
        f = np.zeros((4, n))
        f[0] = f[3] = 1.0
    else:
        f = _rows(F, 4, "F", n)
    K = int(lib.mpm_interp_entries(kind, gn))
    if K < 0:
        raise InvalidInputError(f"interp: {interp!r} rejected by the C core")
    ni = np.zeros((n, K), dtype=np.int64)
    nj = np.zeros((n, K), dtype=np.int64)
    w, gx, gy = (np.zeros((n, K)) for _ in range(3))
    ctx = context()
    _check(lib.mpm_interp_weights(
        ctx, grid.spec(), kind, gn, n, c_double_ptr(p), c_double_ptr(hh), c_double_ptr(f),
        ffi.from_buffer("int64_t[]", ni), ffi.from_buffer("int64_t[]", nj),
        c_double_ptr(w), c_double_ptr(gx), c_double_ptr(gy)), ctx)
    return {"node_i": ni, "node_j": nj, "w": w, "gx": gx, "gy": gy}
