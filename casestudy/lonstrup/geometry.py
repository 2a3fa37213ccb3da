"""Cross-section of the Lønstrup slide (seed paper, Section 3): data, points, materials.

Frame and units: x [m] is horizontal distance from the model's left (sea)
edge, increasing inland; z [m] is elevation above mean sea level.  The
model box is ``x_left <= x <= x_left + width``, ``z_base <= z <= z_base +
ny h`` with square cells ``h = width / nx``.

What the paper states (Section 3.3) and this module reproduces by default:
80 x 32 computational cells, 3 x 3 material points per cell, the slope
geometry from a ground profile (the paper's GIS data, here the CSV
``data/pre_slide_profile.csv``), the beach and seabed to the left of the
slope inclined at 6 %, two materials (clay, sand).  Everything else (the
200 m width, the base elevation, the profile itself, the clay-sand
interface) is an assumption documented in ``data/README.md``.

How the points are made: the region below the ground surface is a polygon
(the surface polyline closed along the base of the box), filled with
``pympm.geometry.polygon``: a regular lattice of 3 x 3 points per cell
aligned with the grid, a point kept when its centre lies below the
surface.  Each point is then clay or sand according to the interface
polylines of ``data/layers.csv`` (:func:`classify`).

Point count.  The default reconstruction gives 10 956 points against the
paper's 10 977 (-21, -0.19 %; :func:`point_count` computes it, the tests
check it): 820 clay and 10 136 sand points in 1 260 of the 2 560 cells.  The
count is fixed by the area below the surface, 10 977 (h/3)^2 = 7 623 m^2
at h = 2.5 m.  The one datum with no other source, the base elevation
``z_base``, was set (to the nearest 0.5 m: -21.5 m) to match that area; the
remaining difference is the lattice staircase along a surface that is not
the paper's (its GIS profile is not public), and 0.5 m of base depth is
worth 120 to 170 points.  The paper's number is itself not a multiple of 9
(10 977 = 9 x 1219 + 6): it too fills the cells cut by the surface
partially, as the centre-inside rule here does.

Colours for plots follow the paper's Figs. 3-4: sand dark, clay light,
with initially vertical stripes (:func:`stripes`,
:func:`plot_configuration`).

A user with the real GIS profile or a borehole log replaces the CSV files
in ``data/`` (same columns) and nothing else; :func:`write_data`
regenerates the shipped reconstruction from the parametric generator.
"""
from dataclasses import dataclass, asdict
import csv
import pathlib

import numpy as np

from pympm.geometry import polygon

__all__ = ["Params", "Section", "DATA", "CLAY", "SAND", "MATERIALS", "read_profile",
           "read_layers", "extend_beach", "surface_at", "synthetic_profile",
           "synthetic_interface", "reconstruct_survey", "write_data", "section",
           "points", "classify", "point_count", "cell_counts", "stripes",
           "plot_configuration", "area_below", "PAPER_POINTS"]

DATA = pathlib.Path(__file__).with_name("data")
CLAY, SAND = 0, 1                 # material / body index: clay is body 0, sand body 1
MATERIALS = {"clay": CLAY, "sand": SAND}
PAPER_POINTS = 10977              # seed paper Section 3.3 and Fig. 3 caption


@dataclass
class Params:
    """Cross-section parameters (defaults: the shipped reconstruction).

    Grid and points (seed paper, Section 3.3):
    nx, ny = 80, 32 cells; ppc = 3 points per cell and direction.
    Beach and seabed slope (Section 3.3): 6 %.
    All other values are assumptions; see ``data/README.md``.
    """
    # --- model box
    x_left: float = 0.0            # left (sea) edge of the box [m]          (assumption)
    width: float = 200.0           # box width [m]; h = width / nx = 2.5 m     (assumption)
    z_base: float = -21.5          # elevation of the box base [m a.s.l.]     (assumption, fitted to the paper's point count)
    nx: int = 80                   # cells in x [-]                           (paper, 3.3)
    ny: int = 32                   # cells in z [-]                           (paper, 3.3)
    ppc: int = 3                   # points per cell and direction [-]        (paper, 3.3)
    beach_slope: float = 0.06      # beach / seabed inclination [-]           (paper, 3.3)
    # --- data files (None: the shipped CSVs)
    profile_csv: str = None        # pre-slide ground profile (x, z)
    layers_csv: str = None         # interface polylines (interface, above, x, z)
    survey_csv: str = None         # post-slide ground profile (x, z)
    # --- parametric generator (used by write_data / synthetic_*; not read when the CSVs are)
    x_toe: float = 90.0            # toe of the slope [m]                     (assumption)
    z_toe: float = 2.0             # toe elevation [m a.s.l.]                 (assumption)
    cliff_height: float = 40.0     # crest above toe [m]                      (assumption)
    x_crest: float = 145.0         # crest (top of the face) [m]              (assumption, revised)
    toe_round: float = 0.35        # sand toe apron, fraction of the face [-] (assumption, revised)
    crest_round: float = 0.10      # crest rounding, fraction of the face [-] (assumption, revised)
    gis_dx: float = 10.0           # profile sampling [m]                     (paper, 3.1: GIS resolution 10 m)
    # clay-sand interface (second revision, see data/README.md "Revision"): a tri-linear slip
    # surface under the whole face: a flat toe segment under the sand apron, a middle part
    # under the face, steep at the back
    x_out: float = 93.0            # lower outcrop of the interface, on the sand apron [m]  (assumption)
    dip_toe: float = 8.0           # dip of the toe segment [deg]                    (assumption)
    x_bend: float = 110.0          # end of the toe segment [m]; None: no toe segment (assumption)
    dip_low: float = 24.0          # dip of the middle part [deg]                    (assumption)
    x_kink: float = 140.0          # where the interface steepens [m]                (assumption)
    dip: float = 60.0              # dip of the upper (inland) part [deg]            (assumption)

    @property
    def h(self):
        """Cell size [m]."""
        return self.width / self.nx

    @property
    def x_right(self):
        return self.x_left + self.width

    @property
    def z_top(self):
        return self.z_base + self.ny * self.h


@dataclass
class Section:
    """A cross-section: ground surface, interfaces and the box it lives in."""
    params: Params
    surface: np.ndarray            # (m, 2) pre-slide ground surface over the box, x increasing [m]
    interfaces: list               # [(name, material_above, (k, 2) polyline)], paint order
    survey: np.ndarray = None      # (s, 2) post-slide ground surface (reconstruction) [m]


# ---------------------------------------------------------------- CSV I/O
def _read_rows(path):
    """Rows of a CSV file: '#' comment lines and blank lines skipped, first row = header."""
    path = pathlib.Path(path)
    with open(path, newline="", encoding="utf-8") as f:
        lines = [ln for ln in f if ln.strip() and not ln.lstrip().startswith("#")]
    rows = list(csv.reader(lines))
    if not rows:
        raise ValueError(f"{path}: no header line (only comments or empty)")
    header = [c.strip() for c in rows[0]]
    return header, [[c.strip() for c in r] for r in rows[1:]], path


def _float(s, path, row, col):
    try:
        v = float(s)
    except ValueError:
        raise ValueError(f"{path}: data row {row}: column {col!r}: not a number: {s!r}") from None
    if not np.isfinite(v):
        raise ValueError(f"{path}: data row {row}: column {col!r}: not finite: {s!r}")
    return v


def _check_polyline(xz, what):
    """(k, 2) array with k >= 2 and strictly increasing x, else ValueError."""
    if xz.shape[0] < 2:
        raise ValueError(f"{what}: need at least 2 points, got {xz.shape[0]}")
    dx = np.diff(xz[:, 0])
    bad = np.nonzero(dx <= 0)[0]
    if bad.size:
        i = bad[0]
        raise ValueError(f"{what}: x must increase strictly; point {i + 1} x = {xz[i + 1, 0]:g} "
                         f"follows x = {xz[i, 0]:g}")
    return xz


def read_profile(path):
    """A ground profile CSV with columns ``x, z`` [m] -> array (m, 2).

    Raises ValueError on a missing column, a non-number, fewer than two
    points or x not strictly increasing.
    """
    header, rows, path = _read_rows(path)
    for col in ("x", "z"):
        if col not in header:
            raise ValueError(f"{path}: header {header} has no column {col!r}")
    ix, iz = header.index("x"), header.index("z")
    xz = np.array([[_float(r[ix], path, k + 1, "x"), _float(r[iz], path, k + 1, "z")]
                   for k, r in enumerate(rows)]).reshape(-1, 2)
    return _check_polyline(xz, str(path))


def read_layers(path):
    """Interface polylines CSV, columns ``interface, above, x, z``.

    Each interface is the run of rows sharing a name, in file order, with x
    strictly increasing; ``above`` (one of "clay", "sand", the same on every
    row of an interface) is the material between it and the ground surface.
    Interfaces are applied in file order (later ones paint over earlier
    ones, as younger deposits over older); below all of them, and outside
    their x-ranges, the soil is sand.

    Returns
    -------
    list of (name, material index, (k, 2) array)
    """
    header, rows, path = _read_rows(path)
    for col in ("interface", "above", "x", "z"):
        if col not in header:
            raise ValueError(f"{path}: header {header} has no column {col!r}")
    ci, ca, cx, cz = (header.index(c) for c in ("interface", "above", "x", "z"))
    out, order = {}, []
    for k, r in enumerate(rows):
        name, above = r[ci], r[ca].lower()
        if above not in MATERIALS:
            raise ValueError(f"{path}: data row {k + 1}: above = {r[ca]!r}; "
                             f"expected one of {sorted(MATERIALS)}")
        if name not in out:
            out[name] = (above, [])
            order.append(name)
        elif out[name][0] != above:
            raise ValueError(f"{path}: interface {name!r}: 'above' changes from "
                             f"{out[name][0]!r} to {above!r} at data row {k + 1}")
        out[name][1].append((_float(r[cx], path, k + 1, "x"), _float(r[cz], path, k + 1, "z")))
    if not order:
        raise ValueError(f"{path}: no interface rows")
    return [(n, MATERIALS[out[n][0]],
             _check_polyline(np.array(out[n][1]), f"{path}: interface {n!r}")) for n in order]


def _write_csv(path, header, rows, comments):
    with open(path, "w", newline="", encoding="utf-8") as f:
        for c in comments:
            f.write(f"# {c}\n" if c else "#\n")
        w = csv.writer(f, lineterminator="\n")
        w.writerow(header)
        for r in rows:
            w.writerow([f"{v:.2f}" if isinstance(v, float) else v for v in r])


# ---------------------------------------------------------------- surfaces
def surface_at(profile, x):
    """Ground elevation [m] of a profile (m, 2) at x (linear interpolation)."""
    return np.interp(x, profile[:, 0], profile[:, 1])


def extend_beach(profile, p):
    """The profile extended to the box edges.

    Left of its first point: the beach and seabed at ``p.beach_slope``
    (6 %, seed Section 3.3: "The part of the model to the left of the slope,
    that represents the beach and the seabed, is modelled with an
    inclination of 6 %").  Right of its last point: level.  The profile is
    clipped to the box.  Raises ValueError if the surface leaves the box.
    """
    prof = np.asarray(profile, dtype=float)
    x0, z0 = prof[0]
    pts = []
    if x0 > p.x_left:
        pts.append((p.x_left, z0 - p.beach_slope * (x0 - p.x_left)))
    pts += [tuple(q) for q in prof if p.x_left < q[0] < p.x_right]
    if prof[-1, 0] < p.x_right:
        pts.append((p.x_right, prof[-1, 1]))
    else:
        pts.append((p.x_right, surface_at(prof, p.x_right)))
    if prof[0, 0] <= p.x_left:
        pts.insert(0, (p.x_left, surface_at(prof, p.x_left)))
    out = np.array(pts)
    lo, hi = out[:, 1].min(), out[:, 1].max()
    if lo <= p.z_base or hi >= p.z_top:
        raise ValueError(f"ground surface z in [{lo:g}, {hi:g}] m leaves the box "
                         f"({p.z_base:g}, {p.z_top:g}) m: change z_base, ny or width")
    return out


def area_below(profile, z_base, x0=None, x1=None):
    """Area between a profile and the level z_base over [x0, x1] [m^2] (trapezoids)."""
    prof = np.asarray(profile, dtype=float)
    x0 = prof[0, 0] if x0 is None else x0
    x1 = prof[-1, 0] if x1 is None else x1
    xs = np.unique(np.concatenate([[x0, x1], prof[(prof[:, 0] > x0) & (prof[:, 0] < x1), 0]]))
    z = surface_at(prof, xs) - z_base
    return float(np.sum(0.5 * (z[1:] + z[:-1]) * np.diff(xs)))


# ---------------------------------------------------------------- parametric generator
def _face(p, x):
    """Pre-slide face: toe (x_toe, z_toe) to crest (x_crest, z_toe + H), rounded
    at both ends by linear runs of toe_round / crest_round of the face length
    at half the mean gradient; level inland of the crest."""
    L, H = p.x_crest - p.x_toe, p.cliff_height
    a, b = p.toe_round, p.crest_round
    # normalised control points (xi, eta): gentle toe run, straight face, gentle crest run
    ea, eb = 0.5 * a, 0.5 * b
    xi = np.array([0.0, a, 1.0 - b, 1.0])
    eta = np.array([0.0, ea, 1.0 - eb, 1.0])
    s = np.clip((np.asarray(x, dtype=float) - p.x_toe) / L, 0.0, 1.0)
    return p.z_toe + H * np.interp(s, xi, eta)


def synthetic_profile(p=None):
    """The reconstructed pre-slide profile: the face from toe to the box's
    right edge sampled every ``gis_dx`` (10 m, the paper's GIS resolution),
    as the CSV holds it (the beach is added by :func:`extend_beach`)."""
    p = p or Params()
    xs = np.arange(p.x_toe, p.x_right + 0.5 * p.gis_dx, p.gis_dx)
    return np.column_stack([xs, _face(p, xs)])


def synthetic_interface(profile, p=None):
    """The reconstructed clay-sand interface (clay above), a polyline (k, 2).

    A tri-linear surface under the face: from the lower outcrop at ``x_out``
    it rises inland at ``dip_toe`` to ``x_bend`` (the toe segment; omitted
    when ``x_bend`` is None), at ``dip_low`` to ``x_kink`` and from there at
    ``dip`` until it meets the ground again (on the upper face, the crest or
    the plateau).  The clay is the body between it and the ground.  The
    inland end is carried 1 m (vertically) past the ground surface along its
    segment, the seaward end along the first segment until 1 m above the
    ground or as far above it as it gets, so the clay body closes cleanly.
    """
    p = p or Params()
    full = extend_beach(profile, p)
    zg = lambda x: surface_at(full, x)  # noqa: E731
    segs = ([] if p.x_bend is None else [(p.x_bend, p.dip_toe)]) + [(p.x_kink, p.dip_low)]
    xs_ = [p.x_out] + [x for x, _ in segs]
    if not (p.x_toe <= p.x_out and all(a < b for a, b in zip(xs_, xs_[1:])) and
            xs_[-1] < p.x_right):
        raise ValueError(f"interface: need x_toe <= x_out < x_bend < x_kink < right edge, got "
                         f"x_out = {p.x_out:g}, x_bend = {p.x_bend}, x_kink = {p.x_kink:g}")
    z_out = float(zg(p.x_out))
    verts, x, z = [], p.x_out, z_out
    for xe, d in segs:
        z, x = z + np.tan(np.radians(d)) * (xe - x), xe
        if z >= zg(x):
            raise ValueError(f"interface: the segment at {d:g} deg ending at x = {x:g} does not "
                             f"pass below the ground (the face must be steeper)")
        verts.append((x, z))
    # seaward end: the first segment extended seaward until it is 1 m above the
    # ground, or (where the toe flattens first) as far above it as it gets
    t0 = np.tan(np.radians(segs[0][1]))
    xs = np.linspace(p.x_out, max(p.x_left, p.x_out - 20.0), 2001)
    gap = z_out + t0 * (xs - p.x_out) - zg(xs)
    x1 = float(xs[np.argmax(gap >= 1.0)] if (gap >= 1.0).any() else xs[np.argmax(gap)])
    P1 = (x1, z_out + t0 * (x1 - p.x_out))
    # inland end: the upper segment until 1 m above the ground
    tu = np.tan(np.radians(p.dip))
    xs = np.linspace(x, p.x_right, 4001)
    gap = z + tu * (xs - x) - zg(xs)
    if not (gap >= 1.0).any():
        raise ValueError(f"dip {p.dip:g} deg: the interface never reaches the ground surface "
                         f"inside the box")
    x4 = float(xs[np.argmax(gap >= 1.0)])
    return np.array([P1] + verts + [(x4, z + tu * (x4 - x))])


def reconstruct_survey(profile, interface, p=None, front=70.0, dx=5.0):
    """Post-slide ground surface reconstructed from the paper's description.

    NOT a survey: the paper's survey (Fig. 2, right) is not public.  The
    paper states that its simulated clay "slides down the sand" and came to
    rest "at a newly formed interface between the two materials (between
    x = 70 m and x = 90 m)" (Section 3.3), and that the model's result is
    "qualitatively and quantitatively similar to the slide observed on
    location" (Section 4).  The reconstruction is:

    * unchanged seaward of ``front`` (default 70 m, the seaward end of the
      paper's 70-90 m) and inland of the upper interface outcrop;
    * the clay gone from the face: the ground is the sand it rested on (the
      interface, and the ground wherever there was no clay), covered by
    * a planar deposit surface rising from the beach at ``front`` until it
      first meets that sand surface (the lower face or the exposed
      interface), its inclination solved for so that the area below the
      ground (the mass; no bulking assumed) equals the pre-slide area.

    Not represented: the plastic flattening of the exposed sand at the
    upper slope (paper: x = 130-150 m) and any crest retreat.

    Returns
    -------
    survey : (s, 2) array
        Points every ``dx`` metres (assumed pole spacing) over
        [front - 10 m, right edge].
    deposit : float
        The solved deposit inclination [deg].
    """
    p = p or Params()
    full = extend_beach(profile, p)
    itf = np.asarray(interface, dtype=float)
    xs = np.linspace(front, p.x_right, 20001)
    zi = np.interp(xs, itf[:, 0], itf[:, 1], left=np.inf, right=np.inf)  # inf: no interface
    zg = surface_at(full, xs)
    zf = float(surface_at(full, front))
    sand = np.minimum(zg, zi)                   # the ground with the clay removed
    target = area_below(full, p.z_base, p.x_left, p.x_right)

    def post(angle):
        dep = zf + np.tan(np.radians(angle)) * (xs - front)
        # the deposit covers the sand from ``front`` inland until it first
        # meets the sand surface (the lower face or the exposed interface);
        # inland of that the exposed sand, or the untouched pre-slide ground
        meet = (dep <= sand) & (xs > front)
        k = int(np.argmax(meet)) if meet.any() else xs.size
        z = sand.copy()
        z[:k] = np.maximum(dep[:k], sand[:k])
        return np.vstack([full[full[:, 0] < front], np.column_stack([xs, z])])

    f = lambda a: area_below(post(a), p.z_base, p.x_left, p.x_right) - target  # noqa: E731
    lo, hi = 0.1, 45.0
    if f(lo) > 0 or f(hi) < 0:
        raise ValueError(f"reconstruct_survey: no deposit inclination in [{lo}, {hi}] deg "
                         "balances the area; change front")
    for _ in range(50):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if f(mid) < 0 else (lo, mid)
    angle = 0.5 * (lo + hi)
    prof = post(angle)
    xo = np.arange(front - 10.0, p.x_right + 0.5 * dx, dx)
    xo = np.unique(np.concatenate([xo[xo <= p.x_right], [p.x_right]]))
    return np.column_stack([xo, surface_at(prof, xo)]), float(angle)


def write_data(p=None, directory=None):
    """Regenerate the three CSV files of the reconstruction from the generator.

    Writes ``pre_slide_profile.csv``, ``layers.csv`` and
    ``post_slide_survey.csv`` into ``directory`` (default: ``data/``).
    """
    p = p or Params()
    d = pathlib.Path(directory) if directory is not None else DATA
    d.mkdir(parents=True, exist_ok=True)
    prof = synthetic_profile(p)
    itf = synthetic_interface(prof, p)
    surv, angle = reconstruct_survey(prof, itf, p)
    frame = "x: metres from the model's left (sea) edge, inland positive; z: metres above mean sea level"
    _write_csv(d / "pre_slide_profile.csv", ["x", "z"], [tuple(map(float, q)) for q in prof], [
        "Lonstrup slide, pre-slide ground profile: RECONSTRUCTION (the paper's 2007 GIS data are not public).",
        frame,
        f"Slope from the toe (x = {p.x_toe:g}) to the model's right edge, sampled every {p.gis_dx:g} m",
        "(the paper's GIS resolution, Section 3.1). The beach and seabed left of the first point are",
        "added by the model at 6 % (paper, Section 3.3). Provenance of every number: data/README.md.",
        "Regenerate: python -m casestudy.lonstrup.geometry --write-data"])
    _write_csv(d / "layers.csv", ["interface", "above", "x", "z"],
               [("clay_on_sand", "clay", float(q[0]), float(q[1])) for q in itf], [
        "Lonstrup slide, clay-sand interface: RECONSTRUCTION (no borehole log or layer map is public).",
        frame,
        "One row per polyline vertex; rows with the same 'interface' form one polyline (x increasing);",
        "'above' is the material between that polyline and the ground surface. Interfaces paint in",
        "file order; everything else is sand. The ends lie at or above the ground so the body closes.",
        f"Assumed (second revision): clay body over the whole face on an interface that crops out on "
        f"the sand apron at x = {p.x_out:g} m, rises inland at {p.dip_toe:g} deg to x = {p.x_bend} m, "
        f"at {p.dip_low:g} deg to x = {p.x_kink:g} m, then at {p.dip:g} deg to the ground. "
        f"See data/README.md."])
    _write_csv(d / "post_slide_survey.csv", ["x", "z"], [tuple(map(float, q)) for q in surv], [
        "Lonstrup slide, post-slide ground profile: RECONSTRUCTION, NOT THE SURVEY.",
        "The land survey of 3 December 2008 (paper, Fig. 2 right) is not public. This profile is built",
        "from the paper's description of its simulated final state (clay at rest on a new clay-sand",
        "interface between x = 70 and 90 m; plastic sand at x = 130-150 m; Section 3.3), which the",
        "paper calls similar to the observed slide (Section 4): the clay gone from the face (ground =",
        "the interface it rested on), a planar deposit from x = 70 m rising inland at the angle",
        f"({angle:.1f} deg) that keeps the area below the ground equal to the pre-slide area.",
        "Comparing a run with it measures agreement with the paper's description, not with the site.",
        frame])
    return d


# ---------------------------------------------------------------- the section and its points
def section(p=None, profile=None, layers=None, survey=None):
    """The cross-section from the CSV files (default) or given arrays.

    Parameters
    ----------
    p : Params
    profile : (m, 2) array, optional
        Pre-slide profile; default: ``p.profile_csv`` or the shipped CSV.
    layers : list of (name, material, (k, 2) array), optional
        Interfaces; default: ``p.layers_csv`` or the shipped CSV.
    survey : (s, 2) array, optional
        Post-slide profile; default: ``p.survey_csv`` or the shipped CSV
        (None if that file does not exist).
    """
    p = p or Params()
    if profile is None:
        profile = read_profile(p.profile_csv or DATA / "pre_slide_profile.csv")
    else:
        profile = _check_polyline(np.asarray(profile, dtype=float).reshape(-1, 2), "profile")
    if layers is None:
        layers = read_layers(p.layers_csv or DATA / "layers.csv")
    if survey is None:
        path = pathlib.Path(p.survey_csv) if p.survey_csv else DATA / "post_slide_survey.csv"
        survey = read_profile(path) if path.exists() else None
    full = extend_beach(profile, p)
    for name, _, line in layers:
        for end in (line[0], line[-1]):
            if p.x_left < end[0] < p.x_right and end[1] < surface_at(full, end[0]) - 1e-9:
                raise ValueError(f"interface {name!r}: end point ({end[0]:g}, {end[1]:g}) lies "
                                 f"below the ground surface ({float(surface_at(full, end[0])):g} m); "
                                 "an interface must end above the ground or outside the box")
    return Section(p, full, list(layers), survey)


def classify(pos, sec):
    """Material index (CLAY or SAND) of points (n, 2) by the interface polylines.

    A point inside an interface's x-range and above it takes that
    interface's ``above`` material; interfaces apply in order; all other
    points are sand.
    """
    pos = np.asarray(pos, dtype=float).reshape(-1, 2)
    mat = np.full(pos.shape[0], SAND, dtype=np.int32)
    for _, above, line in sec.interfaces:
        inside = (pos[:, 0] >= line[0, 0]) & (pos[:, 0] <= line[-1, 0])
        hit = inside & (pos[:, 1] > np.interp(pos[:, 0], line[:, 0], line[:, 1]))
        mat[hit] = above
    return mat


def points(sec):
    """Material points below the ground surface and their materials.

    Returns
    -------
    ps : pympm.ParticleSet
        3 x 3 points per cell (``ppc``) on the grid-aligned lattice, those
        with centres below the surface (``pympm.geometry.polygon``).
    material : ndarray of int32, shape (n,)
        CLAY (0) or SAND (1).
    """
    p = sec.params
    verts = np.vstack([[p.x_left, p.z_base], [p.x_right, p.z_base], sec.surface[::-1]])
    ps = polygon(verts, p.h, p.ppc, origin=(p.x_left, p.z_base))
    return ps, classify(ps.pos, sec)


def point_count(p=None):
    """Number of material points of the section at ``p`` (default: the reconstruction)."""
    return len(points(section(p))[0])


def cell_counts(sec, pos=None):
    """(cells in the box, cells holding at least one point)."""
    p = sec.params
    pos = points(sec)[0].pos if pos is None else pos
    i = np.floor((pos[:, 0] - p.x_left) / p.h).astype(int)
    j = np.floor((pos[:, 1] - p.z_base) / p.h).astype(int)
    return p.nx * p.ny, int(np.unique(j * p.nx + i).size)


# ---------------------------------------------------------------- plotting
def stripes(pos0, width=10.0, x0=0.0):
    """Stripe index 0/1 of points from their initial x: vertical bands ``width`` [m] wide."""
    return (np.floor((np.asarray(pos0)[:, 0] - x0) / width).astype(int) % 2).astype(np.int8)


# sand dark, clay light (Figs. 3-4); two shades each for the stripes
_SHADES = {SAND: ("#4a4a4a", "#6e6e6e"), CLAY: ("#d9d9d9", "#f2f2f2")}


def plot_configuration(ax, pos, material, stripes=None, size=None, surface=None, survey=None):
    """Points coloured by material like the paper's Figs. 3-4.

    Parameters
    ----------
    ax : matplotlib Axes
    pos : (n, 2) array
        Positions [m].
    material : (n,) int
        CLAY (0, light) or SAND (1, dark).
    stripes : (n,) int, optional
        0/1 from :func:`stripes` of the initial positions: alternate shades.
    size : float, optional
        Marker size [points^2]; default from the point density.
    surface, survey : (m, 2) arrays, optional
        Pre-slide surface (solid line) and post-slide profile (dashed,
        labelled as a reconstruction).
    """
    pos = np.asarray(pos, dtype=float)
    if pos.ndim != 2 or pos.shape[1] != 2:
        raise ValueError(f"pos: expected positions (n, 2), got shape {pos.shape}")
    material = np.asarray(material).reshape(-1)
    st = np.zeros(len(material), dtype=int) if stripes is None else np.asarray(stripes).reshape(-1)
    colours = np.empty(len(material), dtype=object)
    for m, shades in _SHADES.items():
        for k in (0, 1):
            colours[(material == m) & (st == k)] = shades[k]
    s = size if size is not None else max(0.5, 2e4 / max(len(material), 1))
    ax.scatter(pos[:, 0], pos[:, 1], c=list(colours), s=s, marker="s", linewidths=0)
    if surface is not None:
        ax.plot(surface[:, 0], surface[:, 1], "k-", lw=0.8, label="pre-slide profile")
    if survey is not None:
        ax.plot(survey[:, 0], survey[:, 1], "r--", lw=1.0,
                label="post-slide profile (reconstruction, not the survey)")
    ax.set_aspect("equal")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("z [m a.s.l.]")
    return ax


def _main(argv=None):
    import argparse
    ap = argparse.ArgumentParser(description="Lønstrup cross-section: data and point count")
    ap.add_argument("--write-data", action="store_true",
                    help="regenerate data/*.csv from the parametric generator")
    a = ap.parse_args(argv)
    if a.write_data:
        print(f"wrote {write_data()}")
    sec = section()
    ps, mat = points(sec)
    total, filled = cell_counts(sec, ps.pos)
    print(f"points {len(ps)} (paper {PAPER_POINTS}), clay {int(np.sum(mat == CLAY))}, "
          f"sand {int(np.sum(mat == SAND))}; cells {sec.params.nx} x {sec.params.ny} = {total}, "
          f"{filled} holding points; h = {sec.params.h:g} m")
    print("params:", {k: v for k, v in asdict(sec.params).items() if v is not None})


if __name__ == "__main__":
    _main()
