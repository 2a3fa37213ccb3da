"""Mohr-Coulomb stress return (``pympm.mohr_coulomb_return``, csrc/mohr_coulomb.c).

The C routine is the closed-form return of Clausen, Damkilde & Andersen
(2006, 2007).  It is checked here on random trial stresses against an
independent, slow reference: the generic multi-surface return that tries
every combination of active planes among the six Mohr-Coulomb planes in
principal space and keeps the solution that satisfies the Kuhn-Tucker
conditions (active f = 0, inactive f <= 0, multipliers >= 0).  Nothing of
the C formulas (boundary planes, line parameters, apex test) is reused.

Convention: tension positive, principal stresses ascending (seed Eq. 32).
"""
import time

import numpy as np
import pytest

import pympm
from pympm.plasticity import REGIONS, mohr_coulomb_return

N = 100_000          # trial stresses per material set
N_ROT = 20_000       # of which this many are also checked for rotation invariance

MATERIALS = {
    # the seed's clay and sand (Section 3.2)
    "clay": dict(E=20e6, nu=0.4, c=100e3, phi=1.0, psi=0.0),
    "sand": dict(E=20e6, nu=0.4, c=0.0, phi=35.0, psi=5.0),
    "associated": dict(E=20e6, nu=0.3, c=10e3, phi=30.0, psi=30.0),
    "tresca": dict(E=20e6, nu=0.4, c=50e3, phi=0.0, psi=0.0),
}
PLANE, CLINE, ELINE, APEX = 1, 2, 3, 4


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


def yield_f(s, phi, c):
    """Seed Eq. 32 on ascending principal values s (..., 3)."""
    sp = np.sin(np.radians(phi))
    return 0.5 * (s[..., 2] - s[..., 0]) + 0.5 * (s[..., 0] + s[..., 2]) * sp \
        - c * np.cos(np.radians(phi))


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


def trials(mat, n, rng):
    """A mix of trial stresses meant to hit every return region."""
    k, sc, m, apex, D = constants(**mat)
    S = sc if sc > 0 else 100e3                   # stress scale [Pa]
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
    h = a0 + rng.uniform(-3, 3, n - sum(len(p) for p in parts)) * S
    parts.append(np.eye(3) * h[:, None, None])
    return np.concatenate(parts)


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
    scale = np.linalg.norm(sB, axis=1) + mat["c"] + 1.0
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

    def admissible(s, dl, dlscale):
        f = s @ A.T - sc
        return (f <= tol[:, None]).all(axis=1) & (dl * dlscale >= -tol[:, None]).all(axis=1)

    combos = [(a,) for a in range(6)] + [(a, b) for a in range(6) for b in range(a + 1, 6)]
    for act in combos:
        act = list(act)
        M = A[act] @ DB[act].T                        # (p, p)
        if abs(np.linalg.det(M)) < 1e-12 * np.linalg.norm(M) ** len(act):
            continue                                  # parallel planes (phi = 0)
        dl = np.linalg.solve(M, fB[:, act].T).T       # (n, p)
        s = sB - dl @ DB[act]
        ok = ~done & admissible(s, dl, np.linalg.norm(DB[act], axis=1))
        out[ok] = s[ok]
        region[ok] = names.get(frozenset(act), -1)
        done |= ok
    if apex is not None:
        d = sB - apex
        inside = np.zeros(n, dtype=bool)
        for tri in [(a, b, c) for a in range(6) for b in range(a + 1, 6) for c in range(b + 1, 6)]:
            G = DB[list(tri)].T                       # columns are generators
            if abs(np.linalg.det(G)) < 1e-12 * np.linalg.norm(G) ** 3:
                continue
            dl = np.linalg.solve(G, d.T).T
            inside |= (dl * np.linalg.norm(G, axis=0) >= -tol[:, None]).all(axis=1)
        ok = ~done & inside
        out[ok] = apex
        region[ok] = APEX
        done |= ok
    none = ~done
    if apex is not None:                              # psi = 0: no KT solution beyond the apex
        out[none] = apex
        region[none] = APEX
    return out, region, int(none.sum())


# ------------------------------------------------------------------ fixture
@pytest.fixture(scope="module", params=list(MATERIALS))
def case(request):
    name = request.param
    mat = MATERIALS[name]
    rng = np.random.default_rng(sum(map(ord, name)))
    trial = trials(mat, N, rng)
    t0 = time.perf_counter()
    out, region = mohr_coulomb_return(trial, **mat)
    seconds = time.perf_counter() - t0
    lamB, VB = np.linalg.eigh(trial)
    lam = np.linalg.eigvalsh(out)
    scale = np.linalg.norm(trial, axis=(1, 2)) + mat["c"]
    return dict(name=name, mat=mat, trial=trial, out=out, region=region, lamB=lamB, VB=VB,
                lam=lam, scale=scale, seconds=seconds, rng=rng)


# ------------------------------------------------------------------ tests
def test_every_region_hit(case):
    counts = np.bincount(case["region"], minlength=5)
    print(f"\n{case['name']}: " + ", ".join(f"{r} {c}" for r, c in zip(REGIONS, counts))
          + f"; {case['seconds'] * 1e3:.1f} ms for {N} returns")
    assert counts.sum() == N
    want = [0, 1, 2, 3] + ([4] if case["mat"]["phi"] > 0 else [])
    assert (counts[want] > 100).all(), counts
    if case["mat"]["phi"] == 0:
        assert counts[APEX] == 0


def test_on_or_inside_surface(case):
    f = yield_f(case["lam"], case["mat"]["phi"], case["mat"]["c"])
    viol = f / case["scale"]
    print(f"\n{case['name']}: max f / (|sigma| + c) = {viol.max():.3e}")
    assert viol.max() <= 1e-10
    plastic = case["region"] > 0
    assert np.abs(viol[plastic]).max() <= 1e-10      # plastic points end on the surface


def test_elastic_bit_for_bit(case):
    el = case["region"] == 0
    assert np.array_equal(case["out"][el], case["trial"][el])
    f = yield_f(case["lamB"][el], case["mat"]["phi"], case["mat"]["c"])
    assert (f <= 1e-12 * case["scale"][el]).all()
    fpl = yield_f(case["lamB"][~el], case["mat"]["phi"], case["mat"]["c"])
    assert (fpl >= -1e-12 * case["scale"][~el]).all()


def test_corrector_direction(case):
    """sigma_trial - sigma in principal space lies in span{D dg/dsigma} of the active planes."""
    k, sc, m, apex, D = constants(**case["mat"])
    d = case["lamB"] - case["lam"]
    reg = case["region"]
    Db = D @ np.array([-1.0, 0.0, m])
    Db2 = D @ np.array([-1.0, m, 0.0])
    Db3 = D @ np.array([0.0, -1.0, m])
    # relative to |d|, with a floor of 1e-14 |sigma| for trials barely outside
    nd = np.linalg.norm(d, axis=1) + 1e-6 * case["scale"]
    sel = reg == PLANE
    par = np.linalg.norm(np.cross(d[sel], Db), axis=1) / (nd[sel] * np.linalg.norm(Db))
    errs = [par.max(initial=0)]
    for r, other in ((CLINE, Db2), (ELINE, Db3)):
        N = np.cross(Db, other)
        sel = reg == r
        errs.append((np.abs(d[sel] @ N) / (nd[sel] * np.linalg.norm(N))).max(initial=0))
    sel = reg == APEX
    if apex is not None and sel.any():
        errs.append((np.abs(case["out"][sel] - apex * np.eye(3)).max(axis=(1, 2))
                     / case["scale"][sel]).max())
    print(f"\n{case['name']}: corrector direction errors {['%.2e' % e for e in errs]}")
    assert max(errs) <= 1e-8


def test_agrees_with_reference(case):
    ref, rreg, n_none = reference_principal(case["lamB"], case["mat"])
    if n_none:
        # only psi = 0 beyond the apex has no Kuhn-Tucker solution
        assert case["mat"]["psi"] == 0 and case["mat"]["phi"] > 0
    # principal values, and the full tensors rebuilt with LAPACK's eigenvectors
    e_lam = (np.abs(case["lam"] - ref).max(axis=1) / case["scale"]).max()
    V = case["VB"]
    ref_t = np.einsum("nij,nj,nkj->nik", V, ref, V)
    e_t = (np.abs(case["out"] - ref_t).max(axis=(1, 2)) / case["scale"]).max()
    agree = np.mean(rreg == case["region"])
    print(f"\n{case['name']}: max rel. difference to the reference: principal {e_lam:.3e}, "
          f"tensor {e_t:.3e}; region labels agree on {agree:.5%}; "
          f"{n_none} trials without a Kuhn-Tucker solution")
    assert e_lam <= 1e-8
    assert e_t <= 1e-8
    assert agree >= 0.999


def test_region_labels_consistent(case):
    lam, reg, sc = case["lam"], case["region"], case["scale"]
    tol = 1e-10 * sc
    assert (np.abs(lam[reg == CLINE, 2] - lam[reg == CLINE, 1]) <= tol[reg == CLINE]).all()
    assert (np.abs(lam[reg == ELINE, 1] - lam[reg == ELINE, 0]) <= tol[reg == ELINE]).all()
    ap = reg == APEX
    assert (np.ptp(lam[ap], axis=1) <= tol[ap]).all()


def test_rotation_invariance(case):
    rng = np.random.default_rng(7)
    mat = case["mat"]
    sel = rng.choice(N, N_ROT, replace=False)
    trial, out = case["trial"][sel], case["out"][sel]
    Q = random_rotations(N_ROT, rng)
    rot = lambda a: np.einsum("nij,njk,nlk->nil", Q, a, Q)
    out_r, reg_r = mohr_coulomb_return(rot(trial), **mat)
    err = (np.abs(out_r - rot(out)).max(axis=(1, 2)) / case["scale"][sel]).max()
    print(f"\n{case['name']}: rotation invariance error {err:.3e}")
    assert err <= 1e-9


# ------------------------------------------------------------------ API
def test_single_tensor_and_regions():
    # plane-strain uniaxial compression (syy = 0, szz = nu sxx) on the sand: plane
    out, reg = mohr_coulomb_return(np.diag([-300e3, 0.0, -120e3]), **MATERIALS["sand"])
    assert out.shape == (3, 3) and reg.shape == () and REGIONS[int(reg)] == "plane"
    # uniaxial stress (s2 = s3 = 0): the compression line
    out, reg = mohr_coulomb_return(np.diag([-300e3, 0.0, 0.0]), **MATERIALS["sand"])
    assert REGIONS[int(reg)] == "compression line" and out[1, 1] == out[2, 2]
    out, reg = mohr_coulomb_return(np.eye(3) * 1e5, **MATERIALS["associated"])
    assert REGIONS[int(reg)] == "apex"
    np.testing.assert_allclose(out, np.eye(3) * 10e3 / np.tan(np.radians(30)), rtol=1e-14)
    assert pympm.mohr_coulomb_return is mohr_coulomb_return
    out, reg = mohr_coulomb_return(np.zeros((0, 3, 3)), **MATERIALS["sand"])
    assert out.shape == (0, 3, 3) and reg.shape == (0,)


@pytest.mark.parametrize("change,match", [
    (dict(E=0.0), "E"), (dict(nu=0.5), "nu"), (dict(nu=-1.0), "nu"), (dict(c=-1.0), "c"),
    (dict(phi=90.0), "phi"), (dict(phi=-1.0), "phi"), (dict(psi=40.0), "psi"),
    (dict(psi=-1.0), "psi"), (dict(c=0.0, phi=0.0, psi=0.0), "cohesion"),
    (dict(E=float("nan")), "E")])
def test_bad_parameters(change, match):
    prm = dict(MATERIALS["sand"], **change)
    with pytest.raises(pympm.InvalidInputError) as ei:
        mohr_coulomb_return(np.eye(3), **prm)
    assert ei.value.code == pympm.lib.MPM_EINVAL
    assert match in ei.value.message


def test_bad_stress():
    with pytest.raises(pympm.InvalidInputError, match="shape"):
        mohr_coulomb_return(np.zeros((4, 3)), **MATERIALS["sand"])
    with pytest.raises(pympm.InvalidInputError, match="symmetric"):
        mohr_coulomb_return(np.triu(np.ones((3, 3))), **MATERIALS["sand"])
    bad = np.zeros((2, 3, 3))
    bad[1, 0, 0] = np.inf
    with pytest.raises(pympm.InvalidInputError, match="non-finite"):
        mohr_coulomb_return(bad, **MATERIALS["sand"])
