"""Multi-body frictional contact settings (seed Section 2.4).

With a :class:`Contact` given to :class:`pympm.Scene`, every body (the
``body`` id of :meth:`Scene.add_particles`) has its own nodal fields, and
where bodies meet at a grid node their velocities are corrected so that
they do not interpenetrate, slide with Coulomb friction or stick, and
separate freely.  Without it, all bodies share one field (the original
MPM, in which bodies touching one cell early and may stick together).
"""
from ._core import InvalidInputError, as_count, as_number

__all__ = ["Contact", "NORMALS", "DETECT", "MAX_BODIES"]

MAX_BODIES = 32
DETECT = {"velocity": 0, "domains": 1}
NORMALS = {"hierarchy": 0, "independent": 1, "smoothed": 2, "difference": 3, "colour": 4}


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
    normals : str, default "colour"
        How the interface normal at a node is found.  All but "independent"
        follow the paper's master-slave hierarchy (the first body present at
        a node takes the outward normal of its own density gradient, the
        second its negative, the k-th the normal of the combined density of
        the bodies before it), which conserves momentum between two bodies.
        "colour": the density gradient of the particles smoothed by a radial
        kernel of radius 2.5 h (colour-function normals, Brackbill, Kothe &
        Zemach 1992): it does not see the grid, so an interface at any angle
        gets its own normal (measured on the tilted incline: within 0.05
        degrees).  "hierarchy": the York et al. (1999) nodal mass gradient
        sum m_p grad N_i(x_p), exact on a grid-aligned face but several
        degrees off on a tilted one (a frictionless block on a 25 degree
        interface slides 10-15 % short).  "smoothed": the York gradient
        averaged over the 5 x 5 nodes around.  "difference": from the
        combined field, n = (g_1 - g_2)/|g_1 - g_2|.  "independent": every
        body its own York normal (York et al. 1999), for comparison: wrong
        where a small body meets a large one.
    detect : str, default "domains"
        "domains": a body is corrected at a node only where its particle
        domains (deformed by F) and those of the other body, within 2.5 h of
        the node, touch along the normal by the end of the step: contact
        starts when the surfaces meet.  "velocity": wherever both bodies
        have mass at a node and approach (Bardenhagen et al. 2000), i.e. as
        soon as their stencils overlap, up to about 3 cells before the
        surfaces touch; ``gap`` then adds the centroid test.
    body_normals : dict, optional
        ``{body: (nx, ny)}``: prescribed outward normals for bodies whose
        interface direction is known (a flat slope); they replace the
        computed direction wherever that body takes part in contact.
    min_share : float, default 0.03
        A body with less than this share of a node's mass takes no part in
        contact at that node.  At such fringe nodes its velocity is the
        force over a tiny mass (shares of 1e-4..1e-8 reached 2-300 m/s),
        which is where the elastic disks blew up: with 0 they fail on 80
        cells a side, with 0.03 they complete.  Larger values help friction
        on a tilted interface (0.2: within 0.4 % at mu = 0.2) but let a small
        or thin body, which never holds that share, pass through the other
        (Lonstrup: cut-off sand points fell through the dense sand).
    """

    def __init__(self, friction=0.0, pairs=None, order=None, normals="colour", gap=0.0,
                 body_normals=None, min_share=0.03, detect="domains"):
        if detect not in DETECT:
            raise InvalidInputError(f"detect: unknown mode {detect!r} (known: {', '.join(DETECT)})")
        self.detect = detect
        self.min_share = as_number(min_share, "min_share")
        if not 0.0 <= self.min_share < 0.5:
            raise InvalidInputError(f"min_share: {min_share!r} must lie in [0, 0.5)")
        self.body_normals = {}
        for b, vec in (body_normals or {}).items():
            b = as_count(b, "body_normals")
            if not 0 <= b < MAX_BODIES:
                raise InvalidInputError(f"body_normals: body id {b} outside 0..{MAX_BODIES - 1}")
            try:
                nx, ny = (as_number(c, f"body_normals[{b}]") for c in vec)
            except TypeError:
                raise InvalidInputError(f"body_normals[{b}]: expected (nx, ny), got {vec!r}")
            if nx == 0.0 and ny == 0.0:
                raise InvalidInputError(f"body_normals[{b}]: the direction (0, 0) has no length")
            self.body_normals[b] = (nx, ny)
        self.friction = as_number(friction, "friction")
        self.gap = as_number(gap, "gap", what="a number of cells")
        if self.gap > 0.0 and detect == "domains":
            raise InvalidInputError("gap: the centroid test belongs to detect='velocity'; "
                                    "detect='domains' tests the particle domains themselves")
        self.pairs = {}
        for key, mu in (pairs or {}).items():
            try:
                a, b = (as_count(k, f"pairs[{key!r}]") for k in key)
            except (TypeError, ValueError):
                raise InvalidInputError(f"pairs: keys must be pairs of body ids, got {key!r}")
            for v in (a, b):
                if not 0 <= v < MAX_BODIES:
                    raise InvalidInputError(f"pairs[{key!r}]: body id {v} outside 0..{MAX_BODIES - 1}")
            self.pairs[(min(a, b), max(a, b))] = as_number(mu, f"pairs[{key!r}]")
        self.order = [] if order is None else [as_count(b, "order") for b in order]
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
                "order": list(self.order), "normals": self.normals, "gap": self.gap,
                "min_share": self.min_share, "detect": self.detect,
                "body_normals": {str(b): list(v) for b, v in self.body_normals.items()}}

    def __repr__(self):
        return (f"Contact(friction={self.friction}, pairs={self.pairs}, order={self.order}, "
                f"normals={self.normals!r}, detect={self.detect!r}, gap={self.gap}, "
                f"min_share={self.min_share}, "
                f"body_normals={self.body_normals})")

