"""Multi-body frictional contact settings (seed Section 2.4).

With a :class:`Contact` given to :class:`pympm.Scene`, every body (the
``body`` id of :meth:`Scene.add_particles`) has its own nodal fields, and
where bodies meet at a grid node their velocities are corrected so that
they do not interpenetrate, slide with Coulomb friction or stick, and
separate freely.  Without it, all bodies share one field (the original
MPM, in which bodies touching one cell early and may stick together).
"""
from ._core import InvalidInputError, as_number

__all__ = ["Contact", "NORMALS", "MAX_BODIES"]

MAX_BODIES = 32
NORMALS = {"hierarchy": 0, "independent": 1, "difference": 2, "smoothed": 4, "smoothed-difference": 6, "smoothed2": 8, "smoothed3": 12, "isofd": 16, "moment2": 20, "moment3": 24, "colour": 28}


class Contact:
    """Contact between the bodies of a scene.

    Parameters
    ----------
    friction : float, default 0
        Coulomb friction coefficient [-] of every pair of bodies not named
        in ``pairs`` (0: frictionless).
    pairs : dict, optional
        ``{(a, b): mu}``: the coefficient of the pair of bodies a and b
        (symmetric).
    order : sequence of int, optional
        The master-slave hierarchy, master first; bodies not listed follow
        in increasing id.  Default: increasing id (body 0 is the master).
    normals : str, default "hierarchy"
        "hierarchy": the paper's master-slave normals (the first body
        present at a node takes the outward normal of its own mass gradient,
        the second its negative, the k-th the normal of the combined mass of
        the bodies before it); exactly momentum-conserving between two bodies.
        "independent": every body its own mass-gradient normal (York et al.
        1999), for comparison: wrong where a small body meets a large one.
    gap : float, default 0
        Displacement test in cells: a body is corrected at a node only where
        the other bodies' mass centroid there lies within ``gap`` cells of its
        own along the normal (touching bodies: 2/3 to 1 cell).  0: the
        velocity test alone, which engages as soon as the bodies' stencils
        overlap (for uGIMP up to about 3 cells before the surfaces touch).
    """

    def __init__(self, friction=0.0, pairs=None, order=None, normals="hierarchy", gap=0.0,
                 body_normals=None):
        self.body_normals = {int(b): tuple(float(c) for c in v)
                             for b, v in (body_normals or {}).items()}
        self.friction = as_number(friction, "friction")
        self.gap = as_number(gap, "gap", what="a number of cells")
        self.pairs = {}
        for key, mu in (pairs or {}).items():
            try:
                a, b = (int(k) for k in key)
            except (TypeError, ValueError):
                raise InvalidInputError(f"pairs: keys must be pairs of body ids, got {key!r}")
            for v in (a, b):
                if not 0 <= v < MAX_BODIES:
                    raise InvalidInputError(f"pairs[{key!r}]: body id {v} outside 0..{MAX_BODIES - 1}")
            self.pairs[(min(a, b), max(a, b))] = as_number(mu, f"pairs[{key!r}]")
        self.order = [] if order is None else [int(b) for b in order]
        if len(set(self.order)) != len(self.order):
            raise InvalidInputError(f"order: a body is listed twice in {order!r}")
        for b in self.order:
            if not 0 <= b < MAX_BODIES:
                raise InvalidInputError(f"order: body id {b} outside 0..{MAX_BODIES - 1}")
        if normals not in NORMALS:
            raise InvalidInputError(f"normals: unknown mode {normals!r} "
                                    f"(known: {', '.join(NORMALS)})")
        self.normals = normals

    def mu(self, a, b):
        """Friction coefficient between bodies a and b."""
        return self.pairs.get((min(a, b), max(a, b)), self.friction)

    def as_dict(self):
        return {"friction": self.friction,
                "pairs": {f"{a},{b}": mu for (a, b), mu in self.pairs.items()},
                "order": list(self.order), "normals": self.normals, "gap": self.gap}

    def __repr__(self):
        return (f"Contact(friction={self.friction}, pairs={self.pairs}, order={self.order}, "
                f"normals={self.normals!r}, gap={self.gap})")

