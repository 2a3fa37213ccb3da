"""Mohr-Coulomb stress return at a single stress point:
``pympm.mohr_coulomb_return`` (csrc/mohr_coulomb.c) on random trial stresses.

The C routine, the return of the ``MohrCoulomb`` material in every time
step, is the closed-form return of Clausen, Damkilde & Andersen (2006,
2007) in principal stress space: the trial stress is decomposed into
principal values and directions, the region is chosen by the boundary
planes, the principal values are returned to the yield plane, to one of the
two edge lines or to the apex in closed form, and the stress is rotated back
with the eigenvectors of the trial.  It is checked here against an
independent, slow reference (``reference_principal``): the generic
multi-surface return over the six Mohr-Coulomb planes k s_i - s_j - sigma_c
= 0 (i != j) in principal space, which tries every set of one or two active
planes, solves the linear system for the plastic multipliers and keeps the
first solution that satisfies the Kuhn-Tucker conditions (active f = 0,
every f <= 0, multipliers >= 0); a trial whose offset from the apex lies in
the cone of D dg/dsigma over the six planes returns to the apex.  Nothing of
the C formulas (boundary planes, line parameters, apex test) is reused.
The reference accepts a candidate when every f <= 1e-11 (|sigma| + c) and
every multiplier >= -1e-11 (|sigma| + c) (relative tolerances only: for
c = 0 the surface is a cone and trials next to its apex can be arbitrarily
small); next to the clay's apex (phi = 1 deg) this admits a line return up
to ~1e-10 (|sigma| + c) beyond the apex, where the C routine returns the
apex itself: the largest disagreement of the two.

Convention: tension positive, principal stresses ascending s1 <= s2 <= s3,
k = (1 + sin phi)/(1 - sin phi), sigma_c = 2 c cos phi / (1 - sin phi),
m = (1 + sin psi)/(1 - sin psi); the yield plane is k s3 - s1 - sigma_c = 0
(seed Eq. 32, ``yield_f``) and the plastic potential's gradient on it is
b = (-1, 0, m) (Eq. 34).  Region codes follow ``pympm.plasticity.REGIONS``:
0 elastic, 1 plane, 2 compression line (s2 = s3), 3 extension line
(s1 = s2), 4 apex (s = c cot phi in all three).

Material sets (``MATERIALS``): the seed's clay (c = 100 kPa, phi = 1 deg,
psi = 0) and sand (c = 0, phi = 35 deg, psi = 5 deg), both with E = 20 MPa,
nu = 0.4; an associated set (c = 10 kPa, phi = psi = 30 deg, nu = 0.3); and
phi = psi = 0 (Tresca, c = 50 kPa).

Trials (``trials``), per material set, ten families (shares of n):
general symmetric tensors about a compressive mean and about the apex
(1/8 each); plane-strain tensors (xz = yz = 0, the C plane fast path; 1/8);
repeated or nearly repeated eigenvalues s2 = s3 - eps and s1 = s2 - eps
(eps = 0 for half of them, else 10^U(-12, -3) times the stress scale S),
each under general and under in-plane rotations (1/16 each; these lie on or
next to the planes through the hydrostatic axis and the edge lines); states
near the hydrostatic axis (deviator 10^U(-6, 0) S; 1/8); exactly
hydrostatic states (three equal eigenvalues) about the apex (1/8); and
(1/8) trials on the yield surface -- on the plane, on either edge line and
at the apex -- a quarter exactly there (up to the rounding of the
rotation), the others moved by 10^U(-14, -4) S in a random direction, so
they sit just inside or just outside the plane, the edge lines and the apex
(``surface_trials``).  S = sigma_c, or 100 kPa for c = 0.

Measures (``measures``), per set; each is normalised by its requirement in
``normalised`` and error(result) is the worst of them over all sets, so
error < TOL = 1 means that every requirement holds:

* violation: max f(sigma) / (|sigma_trial| + c) <= 1e-10, and |f| for the
  plastic points (they end on the surface) <= 1e-10;
* classification: elastic points have f(trial) <= 1e-12 (|sigma| + c), plastic
  ones f(trial) >= -1e-12 (|sigma| + c);
* elastic bit for bit: every elastic trial is returned unchanged (count of
  mismatches, which must be 0);
* corrector direction: sigma_trial - sigma in principal space is parallel to
  D b (plane, b = dg/dsigma = (-1, 0, m)) or lies in span{D b, D b'} (lines,
  b' = (-1, m, 0) compression, (0, -1, m) extension); the error is the sine
  of the angle (plane) or the normal component (lines) relative to
  |sigma_trial - sigma| + 1e-6 (|sigma| + c), i.e. the deviation is bounded by
  1e-8 of the correction or 1e-14 of the stress, whichever is larger:
  <= 1e-8.  At the apex the returned stress must equal the apex stress
  c cot(phi) I (relative to |sigma| + c) to 1e-8; the corrector's cone
  condition there is checked by the reference;
* reference: the largest difference of the principal values, and of the full
  tensors rebuilt with LAPACK's eigenvectors of the trial, to the reference,
  relative to |sigma| + c: <= 1e-8; the region labels agree on >= 99.9 %
  of the trials off the surface family (on it the labels are not unique:
  ``reference_agreement``);
  trials without a Kuhn-Tucker solution exist only for psi = 0, phi > 0
  (a mean stress beyond the apex, where every D b is deviatoric; both the
  reference and the C routine put them on the apex, the usual convention);
* labels: compression-line points have s2 = s3, extension-line points
  s1 = s2, apex points three equal values, to 1e-10 (|sigma| + c);
* rotation invariance: R(Q S Q^T) = Q R(S) Q^T on n_rot random rotations
  to 1e-9 (|sigma| + c);
* coverage: every region (apex only for phi > 0) gets > 100 points
  (min_hits); none reaches the apex for phi = 0.

Two remarks on the measures.  On the surface family the region labels are
not unique: a trial within round-off of a region boundary is rightly
labelled either way, and on an exact tie (s2 = s3, say) the reference
reaches the same stress through the tied plane k s2 - s1 = sigma_c, which
has no region name; there the returned stresses are compared and the labels
only reported.  And the floor 1e-6 (|sigma| + c) in the direction measure
matters for trials exactly on the surface, whose correction is of round-off
size and has no direction: direction errors of order 1e-9 come from such
points (a round-off of ~2e-15 (|sigma| + c) over the floor).

Each requirement is also a pytest assertion in tests/test_mohr_coulomb.py
at 10^5 trials per set.

Also measured: the time of ``pympm.mohr_coulomb_return`` per point (best of
``repeats``; the wrapper's input checks included, and of the bare C routine
``mpm_mc_return``), for all trials and per region.
"""
from dataclasses import dataclass, field, replace
import math
import time

import numpy as np

from pympm._core import c_double_ptr, context, ffi, lib
from pympm.plasticity import REGIONS, mohr_coulomb_return
from verification.cases import within, yield_f

MATERIALS = {
    # the seed's clay and sand (Section 3.2)
    "clay": dict(E=20e6, nu=0.4, c=100e3, phi=1.0, psi=0.0),
    "sand": dict(E=20e6, nu=0.4, c=0.0, phi=35.0, psi=5.0),
    "associated": dict(E=20e6, nu=0.3, c=10e3, phi=30.0, psi=30.0),
    "tresca": dict(E=20e6, nu=0.4, c=50e3, phi=0.0, psi=0.0),
}
ELASTIC, PLANE, CLINE, ELINE, APEX = range(5)

#: Trial families, in the order ``trials`` builds them (index = family code).
FAMILIES = (
    "general, compressive mean",
    "general, mean near apex",
    "plane strain",
    "s2 = s3 - eps, rotated",
    "s2 = s3 - eps, in-plane",
    "s1 = s2 - eps, rotated",
    "s1 = s2 - eps, in-plane",
    "near hydrostatic axis",
    "hydrostatic",
    "on / next to the surface",
)

SURFACE = FAMILIES.index("on / next to the surface")

# requirements (the issue's, and the tests')
VIOLATION_TOL = 1e-10      # f / (|sigma| + c)
CLASSIFY_TOL = 1e-12       # f(trial) / (|sigma| + c) at the elastic/plastic boundary
DIRECTION_TOL = 1e-8       # corrector direction
REFERENCE_TOL = 1e-8       # relative difference to the reference
AGREE_MIN = 0.999          # share of equal region labels
LABEL_TOL = 1e-10          # equal principal values on lines and apex
ROTATION_TOL = 1e-9        # rotation invariance
MIN_HITS = 100             # points per region


@dataclass
class Params:
    n: int = 25_000                     # trial stresses per material set
    n_rot: int = 5_000                  # of which this many are checked for rotation invariance
    materials: tuple = tuple(MATERIALS)
    repeats: int = 3                    # timing: best of this many calls
    min_hits: int = MIN_HITS            # coverage requirement per region


#: The default run (about 1 s) keeps verification/test_cases.py fast; the
#: full 10^5 trials per set run in tests/test_mohr_coulomb.py and in the
#: notebook (FULL); QUICK is the notebook's quick mode.
FULL = {"n": 100_000, "n_rot": 20_000}
QUICK = {"n": 10_000, "n_rot": 2_000}


@dataclass
class Result:
    params: Params
    sets: dict = field(default_factory=dict)    # name -> dict (see run_set)
    seconds: float = 0.0


# ------------------------------------------------------------------ material constants
def constants(E, nu, c, phi, psi):
    """k, sigma_c, m, apex stress (None for phi = 0) and the 3x3 normal stiffness D."""
    G = E / (2 * (1 + nu))
    lam = E * nu / ((1 + nu) * (1 - 2 * nu))
    D = np.full((3, 3), lam) + 2 * G * np.eye(3)
    sp, sq = np.sin(np.radians(phi)), np.sin(np.radians(psi))
    k = (1 + sp) / (1 - sp)
    sc = 2 * c * np.cos(np.radians(phi)) / (1 - sp)
    m = (1 + sq) / (1 - sq)
    apex = sc / (k - 1) if phi > 0 else None
    return k, sc, m, apex, D


def stress_scale(mat):
    """The stress scale S of the trials [Pa]: sigma_c, or 100 kPa for c = 0."""
    sc = constants(**mat)[1]
    return sc if sc > 0 else 100e3


# ------------------------------------------------------------------ random trials
def random_rotations(n, rng):
    """Uniform random rotations (QR of Gaussian matrices, sign-fixed, det +1)."""
    q, r = np.linalg.qr(rng.normal(size=(n, 3, 3)))
    q = q * np.sign(np.diagonal(r, axis1=1, axis2=2))[:, None, :]
    q[np.linalg.det(q) < 0, :, 0] *= -1
    return q


def inplane_rotations(n, rng):
    t = rng.uniform(0, 2 * np.pi, n)
    q = np.zeros((n, 3, 3))
    q[:, 0, 0] = q[:, 1, 1] = np.cos(t)
    q[:, 0, 1] = -np.sin(t)
    q[:, 1, 0] = np.sin(t)
    q[:, 2, 2] = 1
    return q


def from_principal(lam, rng, plane):
    """Tensors with principal values lam (n, 3): general rotations, or
    (plane) in-plane rotations with a random one of the values on zz."""
    n = len(lam)
    if plane:
        lam = rng.permuted(lam, axis=1)
        q = inplane_rotations(n, rng)
    else:
        q = random_rotations(n, rng)
    return np.einsum("nij,nj,nkj->nik", q, lam, q)


def trials(mat, n, rng, families=False):
    """A mix of n trial stresses (n, 3, 3) [Pa] meant to hit every return
    region; with ``families`` also the family code (index into FAMILIES) of each."""
    k, sc, m, apex, D = constants(**mat)
    S = stress_scale(mat)                         # stress scale [Pa]
    a0 = apex if apex is not None else 0.0        # hydrostatic reference
    per = n // 8
    parts = []
    # general symmetric tensors around compressive and near-apex means
    for centre in (-1.5 * S, a0):
        A = rng.normal(size=(per, 3, 3)) * S
        A = 0.5 * (A + A.transpose(0, 2, 1))
        A += np.eye(3) * (centre + rng.uniform(-2, 2, per) * S)[:, None, None]
        parts.append(A)
    # plane-strain tensors (xz = yz = 0)
    P = np.zeros((per, 3, 3))
    P[:, 0, 0], P[:, 1, 1], P[:, 2, 2] = (rng.uniform(-4, 1, (3, per)) * S
                                          + a0 * rng.integers(0, 2, per))
    P[:, 0, 1] = P[:, 1, 0] = rng.normal(size=per) * S
    parts.append(P)
    # on and near the edge lines: two equal (or nearly equal) principal values
    for pair in ((1, 2), (0, 1)):
        for plane in (False, True):
            lam = rng.uniform(-3, 1, (per // 2, 3)) * S + a0 * rng.integers(0, 2, (per // 2, 1))
            lam = np.sort(lam, axis=1)
            eps = np.where(rng.random(per // 2) < 0.5, 0.0,
                           10.0 ** rng.uniform(-12, -3, per // 2)) * S
            lam[:, pair[0]] = lam[:, pair[1]] - eps
            parts.append(from_principal(lam, rng, plane))
    # near the apex, and hydrostatic states (three equal principal values)
    lam = a0 + rng.normal(size=(per, 3)) * S * 10.0 ** rng.uniform(-6, 0, (per, 1)) \
        + rng.uniform(-1, 1, (per, 1)) * S
    parts.append(from_principal(lam, rng, rng.random() < 0.5))
    h = a0 + rng.uniform(-3, 3, per) * S
    parts.append(np.eye(3) * h[:, None, None])
    # on the yield surface (plane, edge lines, apex) and within 1e-14..1e-4 S of it
    parts.append(surface_trials(mat, n - sum(len(p) for p in parts), rng))
    out = np.concatenate(parts)
    if families:
        return out, np.repeat(np.arange(len(parts)), [len(p) for p in parts])
    return out


def surface_principal(mat, n, rng):
    """n ascending principal triples on the yield surface: on the plane, on
    the compression line (s2 = s3), on the extension line (s1 = s2) and (phi
    > 0) at the apex, in equal shares; s3 within 3 S below the apex (phi > 0)
    or in [-3 S, S] (phi = 0).  Returns the triples and the kind (PLANE, CLINE,
    ELINE, APEX) of each."""
    k, sc, m, apex, D = constants(**mat)
    S = stress_scale(mat)
    kinds = np.array([PLANE, CLINE, ELINE] + ([APEX] if apex is not None else []))
    kind = kinds[rng.integers(0, len(kinds), n)]
    s3 = apex - rng.uniform(0, 3, n) * S if apex is not None else rng.uniform(-3, 1, n) * S
    s1 = k * s3 - sc                              # k s3 - s1 - sc = 0
    s2 = s1 + rng.uniform(0, 1, n) * (s3 - s1)
    s2 = np.where(kind == CLINE, s3, np.where(kind == ELINE, s1, s2))
    lam = np.stack([s1, s2, s3], axis=1)
    if apex is not None:
        lam[kind == APEX] = apex
    return lam, kind


def surface_trials(mat, n, rng):
    """Trials on the yield surface (``surface_principal``), a quarter of them
    exactly (up to the rounding of the rotation), the others moved by
    10^U(-14, -4) S in a random direction of principal space (so just inside
    or just outside, next to the plane, the edge lines and the apex), under
    general or in-plane rotations."""
    S = stress_scale(mat)
    lam, _ = surface_principal(mat, n, rng)
    u = rng.normal(size=(n, 3))
    u /= np.linalg.norm(u, axis=1)[:, None]
    delta = np.where(rng.random(n) < 0.25, 0.0, 10.0 ** rng.uniform(-14, -4, n)) * S
    lam = lam + delta[:, None] * u
    plane = rng.random(n) < 0.5
    out = np.empty((n, 3, 3))
    out[plane] = from_principal(lam[plane], rng, True)
    out[~plane] = from_principal(lam[~plane], rng, False)
    return out


def seed(name):
    """The random seed of a material set's trials."""
    return sum(map(ord, name))


# ------------------------------------------------------------------ reference
def reference_principal(sB, mat):
    """Generic multi-surface return on ascending principal trials sB (n, 3).

    Six planes f_ij = k s_i - s_j - sc (i != j), potentials g_ij = m s_i - s_j.
    For one or two active planes solve sum_b (a_a . D b_b) dl_b = f_a(sB);
    for the apex (all planes active) check sB - apex in cone{D b_a}.
    Returns the principal values and the region code, and the number of
    trials with no Kuhn-Tucker solution (put on the apex: psi = 0 convention).
    """
    k, sc, m, apex, D = constants(**mat)
    n = len(sB)
    # relative tolerance (no absolute floor: the surface is a cone for c = 0,
    # and the trials next to its apex can be arbitrarily small)
    scale = np.maximum(np.linalg.norm(sB, axis=1) + mat["c"], np.finfo(float).tiny)
    tol = 1e-11 * scale
    pairs = [(i, j) for i in range(3) for j in range(3) if i != j]
    A = np.array([k * np.eye(3)[i] - np.eye(3)[j] for i, j in pairs])   # (6, 3)
    B = np.array([m * np.eye(3)[i] - np.eye(3)[j] for i, j in pairs])
    DB = B @ D                                                           # rows D b_a
    fB = sB @ A.T - sc                                                   # (n, 6)

    out = sB.copy()
    region = np.zeros(n, dtype=np.int32)
    done = fB.max(axis=1) <= 0.0
    # ascending order: plane (k s3 - s1) is index of (2, 0); lines add (1, 0) or (2, 1)
    names = {frozenset([pairs.index((2, 0))]): PLANE,
             frozenset([pairs.index((2, 0)), pairs.index((1, 0))]): CLINE,
             frozenset([pairs.index((2, 0)), pairs.index((2, 1))]): ELINE}

    def admissible(s, dl, dlscale, tol):
        f = s @ A.T - sc
        return (f <= tol[:, None]).all(axis=1) & (dl * dlscale >= -tol[:, None]).all(axis=1)

    combos = [(a,) for a in range(6)] + [(a, b) for a in range(6) for b in range(a + 1, 6)]
    for act in combos:
        act = list(act)
        M = A[act] @ DB[act].T                        # (p, p)
        if abs(np.linalg.det(M)) < 1e-12 * np.linalg.norm(M) ** len(act):
            continue                                  # parallel planes (phi = 0)
        idx = np.flatnonzero(~done)                   # the trials still without a solution
        dl = np.linalg.solve(M, fB[idx][:, act].T).T  # (len(idx), p)
        s = sB[idx] - dl @ DB[act]
        ok = admissible(s, dl, np.linalg.norm(DB[act], axis=1), tol[idx])
        out[idx[ok]] = s[ok]
        region[idx[ok]] = names.get(frozenset(act), -1)
        done[idx[ok]] = True
    if apex is not None:
        idx = np.flatnonzero(~done)
        d = sB[idx] - apex
        inside = np.zeros(len(idx), dtype=bool)
        for tri in [(a, b, c) for a in range(6) for b in range(a + 1, 6) for c in range(b + 1, 6)]:
            G = DB[list(tri)].T                       # columns are generators
            if abs(np.linalg.det(G)) < 1e-12 * np.linalg.norm(G) ** 3:
                continue
            dl = np.linalg.solve(G, d.T).T
            inside |= (dl * np.linalg.norm(G, axis=0) >= -tol[idx, None]).all(axis=1)
        out[idx[inside]] = apex
        region[idx[inside]] = APEX
        done[idx[inside]] = True
    none = ~done
    if apex is not None:                              # psi = 0: no KT solution beyond the apex
        out[none] = apex
        region[none] = APEX
    return out, region, int(none.sum())


# ------------------------------------------------------------------ one material set
def return_and_decompose(name, mat, trial):
    """Call the C return once; eigen-decompose trial and returned stresses."""
    t0 = time.perf_counter()
    out, region = mohr_coulomb_return(trial, **mat)
    seconds = time.perf_counter() - t0
    lamB, VB = np.linalg.eigh(trial)
    lam = np.linalg.eigvalsh(out)
    # |sigma| + c, floored for sigma = 0 with c = 0 (whose return must then be exact)
    scale = np.maximum(np.linalg.norm(trial, axis=(1, 2)) + mat["c"], np.finfo(float).tiny)
    return dict(name=name, mat=mat, trial=trial, out=out, region=region, lamB=lamB, VB=VB,
                lam=lam, scale=scale, seconds=seconds)


def run_set(name, n, mat=None, reference=True):
    """Trials, the C return and (reference) the reference for one material set.

    Returns a dict: name, mat, trial (n, 3, 3), family (n,), out, region,
    lamB / VB (ascending eigenvalues / eigenvectors of the trial), lam
    (of the returned stress), scale = |sigma_trial| + c, seconds (one call),
    and with the reference ref (n, 3), ref_region, n_none.
    """
    mat = MATERIALS[name] if mat is None else mat
    rng = np.random.default_rng(seed(name))
    trial, fam = trials(mat, n, rng, families=True)
    s = return_and_decompose(name, mat, trial)
    s["family"] = fam
    if reference:
        s["ref"], s["ref_region"], s["n_none"] = reference_principal(s["lamB"], mat)
    return s


# ------------------------------------------------------------------ measures
def region_counts(s):
    return np.bincount(s["region"], minlength=5)


def violation(s):
    """(max f / (|sigma| + c) over all points, max |f| / (|sigma| + c) over plastic points)."""
    viol = yield_f(s["lam"], s["mat"]["c"], s["mat"]["phi"]) / s["scale"]
    plastic = s["region"] > 0
    return float(viol.max()), float(np.abs(viol[plastic]).max(initial=0.0))


def relative_f_trial(s):
    return yield_f(s["lamB"], s["mat"]["c"], s["mat"]["phi"]) / s["scale"]


def classification(s):
    """(max f(trial) / scale over elastic points, max -f(trial) / scale over plastic points)."""
    f = relative_f_trial(s)
    el = s["region"] == 0
    return float(f[el].max(initial=-np.inf)), float((-f[~el]).max(initial=-np.inf))


def elastic_mismatches(s):
    """Number of elastic points whose returned stress differs from the trial in any bit."""
    el = s["region"] == 0
    a = s["out"][el].view(np.uint64)
    b = s["trial"][el].view(np.uint64)
    return int(np.any(a != b, axis=(1, 2)).sum())


def direction_errors(s, floor=1e-6, min_correction=0.0):
    """Corrector-direction errors {plane, compression line, extension line[, apex]}.

    ``floor``: the denominator is |d| + floor (|sigma| + c).  With floor = 0
    and min_correction = 1e-3, say, the plain sines over the points whose
    correction exceeds 1e-3 (|sigma| + c) (a round-off-sized correction of a
    trial on the surface has no direction)."""
    k, sc, m, apex, D = constants(**s["mat"])
    d = s["lamB"] - s["lam"]
    reg = s["region"]
    Db = D @ np.array([-1.0, 0.0, m])
    Db2 = D @ np.array([-1.0, m, 0.0])
    Db3 = D @ np.array([0.0, -1.0, m])
    # relative to |d|, with a floor of 1e-6 (|sigma| + c): the deviation is
    # bounded by 1e-8 |d| or 1e-14 (|sigma| + c) for trials barely outside
    nd = np.linalg.norm(d, axis=1) + floor * s["scale"]
    big = np.linalg.norm(d, axis=1) >= min_correction * s["scale"]
    reg = np.where(big, reg, -1)
    sel = reg == PLANE
    par = np.linalg.norm(np.cross(d[sel], Db), axis=1) / (nd[sel] * np.linalg.norm(Db))
    errs = {"plane": float(par.max(initial=0))}
    for r, other, key in ((CLINE, Db2, "compression line"), (ELINE, Db3, "extension line")):
        N = np.cross(Db, other)
        sel = reg == r
        errs[key] = float((np.abs(d[sel] @ N) / (nd[sel] * np.linalg.norm(N))).max(initial=0))
    sel = reg == APEX
    if apex is not None and sel.any():
        errs["apex"] = float((np.abs(s["out"][sel] - apex * np.eye(3)).max(axis=(1, 2))
                              / s["scale"][sel]).max())
    return errs


def reference_differences(s):
    """Per point: relative difference of the principal values and of the
    tensors (rebuilt with the trial's LAPACK eigenvectors) to the reference."""
    e_lam = np.abs(s["lam"] - s["ref"]).max(axis=1) / s["scale"]
    V = s["VB"]
    ref_t = np.einsum("nij,nj,nkj->nik", V, s["ref"], V)
    e_t = np.abs(s["out"] - ref_t).max(axis=(1, 2)) / s["scale"]
    return e_lam, e_t


def reference_agreement(s):
    """(max principal difference, max tensor difference, share of equal
    labels off the surface family).  On the surface family the labels are
    not unique: a trial within round-off of a region boundary is rightly
    labelled either way, and on a tie (s2 = s3 or s1 = s2 exactly) the
    reference reaches the same stress with the tied plane (k s2 - s1 for
    k s3 - s1, say), which has no region name (-1); there the stresses are
    compared (the first two values), and the labels only reported
    (``surface_label_agreement``)."""
    e_lam, e_t = reference_differences(s)
    off = s["family"] != SURFACE
    agree = np.mean(s["ref_region"][off] == s["region"][off]) if off.any() else 1.0
    return float(e_lam.max()), float(e_t.max()), float(agree)


def surface_label_agreement(s):
    """Share of equal labels on the surface family (reported, not required)."""
    on = s["family"] == SURFACE
    return float(np.mean(s["ref_region"][on] == s["region"][on])) if on.any() else math.nan


def label_errors(s):
    """Max relative spread of the values that must be equal: s3 - s2 on the
    compression line, s2 - s1 on the extension line, s3 - s1 at the apex."""
    lam, reg, sc = s["lam"], s["region"], s["scale"]
    c, e, a = reg == CLINE, reg == ELINE, reg == APEX
    return {"compression line": float((np.abs(lam[c, 2] - lam[c, 1]) / sc[c]).max(initial=0)),
            "extension line": float((np.abs(lam[e, 1] - lam[e, 0]) / sc[e]).max(initial=0)),
            "apex": float((np.ptp(lam[a], axis=1) / sc[a]).max(initial=0))}


def rotation_error(s, n_rot, rot_seed=7):
    """max |R(Q S Q^T) - Q R(S) Q^T| / (|sigma| + c) over n_rot random trials."""
    rng = np.random.default_rng(rot_seed)
    n = len(s["trial"])
    n_rot = min(n_rot, n)
    sel = rng.choice(n, n_rot, replace=False)
    trial, out = s["trial"][sel], s["out"][sel]
    Q = random_rotations(n_rot, rng)
    rot = lambda a: np.einsum("nij,njk,nlk->nil", Q, a, Q)
    out_r, _ = mohr_coulomb_return(rot(trial), **s["mat"])
    return float((np.abs(out_r - rot(out)).max(axis=(1, 2)) / s["scale"][sel]).max())


def _c_return(trial, mat):
    """The bare C routine mpm_mc_return (no Python-side input checks)."""
    trial = np.ascontiguousarray(trial, dtype=np.float64)
    out = np.empty_like(trial)
    region = np.empty(len(trial), dtype=np.int32)
    status = lib.mpm_mc_return(context(), len(trial), c_double_ptr(trial), float(mat["E"]),
                               float(mat["nu"]), float(mat["c"]), float(mat["phi"]),
                               float(mat["psi"]), c_double_ptr(out),
                               ffi.from_buffer("int32_t[]", region))
    assert status == lib.MPM_OK
    return out, region


def _best_ns(fn, trial, mat, repeats):
    if len(trial) == 0:
        return math.nan
    best = math.inf
    for _ in range(max(1, repeats)):
        t0 = time.perf_counter()
        fn(trial, mat)
        best = min(best, time.perf_counter() - t0)
    return 1e9 * best / len(trial)


def timing(s, repeats=3):
    """ns per point of pympm.mohr_coulomb_return and of the bare C call for
    all trials; of pympm.mohr_coulomb_return for the trials with xz = yz = 0
    (the C plane fast path: closed-form 2x2 eigen-decomposition), for the
    others (general 3D: Jacobi), and for these per region."""
    wrap = lambda t, m: mohr_coulomb_return(t, **m)
    mat, trial, reg = s["mat"], s["trial"], s["region"]
    out = {"all": _best_ns(wrap, trial, mat, repeats),
           "all, C only": _best_ns(_c_return, trial, mat, repeats)}
    general = (trial[:, 0, 2] != 0) | (trial[:, 1, 2] != 0)
    out["xz = yz = 0"] = _best_ns(wrap, trial[~general], mat, repeats)
    out["general 3D"] = _best_ns(wrap, trial[general], mat, repeats)
    for r, name in enumerate(REGIONS):
        out[f"3D {name}"] = _best_ns(wrap, trial[general & (reg == r)], mat, repeats)
    return out


def measures(s, params):
    """All measures of one material set (the values, not normalised)."""
    v_all, v_pl = violation(s)
    c_el, c_pl = classification(s)
    e_lam, e_t, agree = reference_agreement(s)
    counts = region_counts(s)
    want = [0, 1, 2, 3] + ([4] if s["mat"]["phi"] > 0 else [])
    return {
        "points": int(len(s["trial"])),
        "counts": counts,
        "coverage ok": bool(counts.sum() == len(s["trial"]) and (counts[want] > params.min_hits).all()
                            and (s["mat"]["phi"] > 0 or counts[APEX] == 0)),
        "violation": v_all, "violation plastic": v_pl,
        "classify elastic": c_el, "classify plastic": c_pl,
        "elastic": int(counts[0]), "elastic mismatches": elastic_mismatches(s),
        "direction": direction_errors(s),
        "reference principal": e_lam, "reference tensor": e_t, "labels agree": agree,
        "labels agree on surface": surface_label_agreement(s),
        "no KT solution": int(s["n_none"]),
        "no KT ok": bool(s["n_none"] == 0
                         or (s["mat"]["psi"] == 0 and s["mat"]["phi"] > 0)),
        "labels": label_errors(s),
        "rotation": s.get("rotation", math.nan),
        "ns": s.get("ns", {}),
    }


def normalised(m):
    """Each requirement as measured / allowed (<= 1 holds; inf for a failed count)."""
    inf = math.inf
    return {
        "violation": m["violation"] / VIOLATION_TOL,
        "violation plastic": m["violation plastic"] / VIOLATION_TOL,
        "classify elastic": max(m["classify elastic"], 0.0) / CLASSIFY_TOL,
        "classify plastic": max(m["classify plastic"], 0.0) / CLASSIFY_TOL,
        "elastic bit for bit": 0.0 if m["elastic mismatches"] == 0 else inf,
        "direction": max(m["direction"].values()) / DIRECTION_TOL,
        "reference principal": m["reference principal"] / REFERENCE_TOL,
        "reference tensor": m["reference tensor"] / REFERENCE_TOL,
        "labels agree": (1.0 - m["labels agree"]) / (1.0 - AGREE_MIN),
        "no KT solution": 0.0 if m["no KT ok"] else inf,
        "labels": max(m["labels"].values()) / LABEL_TOL,
        "rotation": m["rotation"] / ROTATION_TOL,
        "coverage": 0.0 if m["coverage ok"] else inf,
    }


# ------------------------------------------------------------------ driver
def run(params=None):
    p = params or Params()
    t0 = time.perf_counter()
    res = Result(p)
    for name in p.materials:
        s = run_set(name, p.n)
        s["rotation"] = rotation_error(s, p.n_rot)
        s["ns"] = timing(s, p.repeats)
        res.sets[name] = s
    res.seconds = time.perf_counter() - t0
    return res


def errors(result):
    """Named normalised errors ('set: measure') entering error(result)."""
    out = {}
    for name, s in result.sets.items():
        for key, v in normalised(measures(s, result.params)).items():
            out[f"{name}: {key}"] = float(v)
    return out


def exact(s):
    """The reference ('exact') principal values of a set's trials (n, 3)."""
    return s["ref"]


def error(result):
    """The worst normalised measure over all sets: < 1 when every requirement holds."""
    return float(max(errors(result).values()))


TOL = 1.0


def check(result):
    """The criterion of verification/test_cases.py and of the notebook's
    last cell: error(result) < TOL."""
    return within("mc_return", error(result), TOL)
