/* Mohr-Coulomb stress return: closed-form return in principal stress space
 * after Clausen, Damkilde & Andersen (2006, IJNME 66:1036-1059, "Efficient
 * return algorithms for associated plasticity with multiple yield planes";
 * 2007, C&S 85:1795-1807, "An efficient return algorithm for non-associated
 * plasticity with linear yield criteria in principal stress space").
 *
 * Conventions (seed Eq. 32, REFERENCES.md section 5): tension positive,
 * principal stresses ascending s1 <= s2 <= s3.  Clausen writes everything
 * in descending order; the translation below is that of REFERENCES.md.
 *   yield      f~ = k s3 - s1 - sc = 2 f / (1 - sin phi)        (seed Eq. 32)
 *   potential  g~ = m s3 - s1                                   (seed Eq. 34)
 * The corrector of each active plane is D b with D the normal block of the
 * isotropic stiffness (lambda + 2G on the diagonal, lambda off it). */
#include "mohr_coulomb.h"

#include <math.h>
#include <string.h>

static const double MC_PI = 3.14159265358979323846;

static void cross3(const double a[3], const double b[3], double out[3])
{
    out[0] = a[1] * b[2] - a[2] * b[1];
    out[1] = a[2] * b[0] - a[0] * b[2];
    out[2] = a[0] * b[1] - a[1] * b[0];
}

static double dot3(const double a[3], const double b[3])
{
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

/* D x for the normal block of isotropic stiffness: d0 = lambda + 2G, d1 = lambda. */
static void dmul(double d0, double d1, const double x[3], double out[3])
{
    const double s = d1 * (x[0] + x[1] + x[2]), g2 = d0 - d1;
    out[0] = s + g2 * x[0];
    out[1] = s + g2 * x[1];
    out[2] = s + g2 * x[2];
}

mpm_status mpm_mc_params_init(mpm_ctx *ctx, mpm_mc_params *p, double E, double nu, double c,
                              double phi_deg, double psi_deg)
{
    MPM_CHECK(ctx, p != NULL, MPM_EINVAL, "Mohr-Coulomb: parameter block is NULL");
    MPM_CHECK(ctx, isfinite(E) && E > 0.0, MPM_EINVAL,
              "Mohr-Coulomb: Young's modulus E = %g Pa must be positive", E);
    MPM_CHECK(ctx, isfinite(nu) && nu > -1.0 && nu < 0.5, MPM_EINVAL,
              "Mohr-Coulomb: Poisson's ratio nu = %g must lie in (-1, 0.5)", nu);
    MPM_CHECK(ctx, isfinite(c) && c >= 0.0, MPM_EINVAL,
              "Mohr-Coulomb: cohesion c = %g Pa must be >= 0", c);
    MPM_CHECK(ctx, isfinite(phi_deg) && phi_deg >= 0.0 && phi_deg < 90.0, MPM_EINVAL,
              "Mohr-Coulomb: friction angle phi = %g deg must lie in [0, 90)", phi_deg);
    MPM_CHECK(ctx, isfinite(psi_deg) && psi_deg >= 0.0 && psi_deg <= phi_deg, MPM_EINVAL,
              "Mohr-Coulomb: dilation angle psi = %g deg must lie in [0, phi = %g]",
              psi_deg, phi_deg);
    MPM_CHECK(ctx, c > 0.0 || phi_deg > 0.0, MPM_EINVAL,
              "Mohr-Coulomb: cohesion c and friction angle phi are both zero (no strength)");

    memset(p, 0, sizeof *p);
    const double G = E / (2.0 * (1.0 + nu));
    const double lam = E * nu / ((1.0 + nu) * (1.0 - 2.0 * nu));
    const double d0 = lam + 2.0 * G, d1 = lam;
    const double phi = phi_deg * MC_PI / 180.0, psi = psi_deg * MC_PI / 180.0;
    const double sphi = sin(phi), spsi = sin(psi);
    const double k = (1.0 + sphi) / (1.0 - sphi);   /* Clausen et al. (2006), k */
    const double sc = 2.0 * c * cos(phi) / (1.0 - sphi); /* sigma_c = 2 c sqrt(k) */
    const double m = (1.0 + spsi) / (1.0 - spsi);   /* Clausen et al. (2007), m */
    p->k = k;
    p->sc = sc;
    p->m = m;
    /* phi = 0 (Tresca): k = 1 and the surface is a prism with no apex. */
    p->has_apex = phi_deg > 0.0;
    p->apex = p->has_apex ? sc / (k - 1.0) : 0.0;   /* c cot phi */

    /* Plane (region I): a = (-1, 0, k), b = dg~/ds = (-1, 0, m),
     * R_p = D b / (a^T D b)  (Clausen et al. 2007, plane return). */
    const double a[3] = {-1.0, 0.0, k}, b[3] = {-1.0, 0.0, m};
    double Db[3];
    dmul(d0, d1, b, Db);
    const double aDb = dot3(a, Db);  /* > 0 for any admissible (nu, phi, psi) */
    for (int i = 0; i < 3; i++) p->Rp[i] = Db[i] / aDb;

    /* Compression line (sigma_2 = sigma_3, region II): p_c + t r_c with
     * neighbour plane k s2 - s1 - sc, b_2 = (-1, m, 0). */
    p->pc[0] = -sc; p->pc[1] = 0.0; p->pc[2] = 0.0;
    p->rc[0] = k;   p->rc[1] = 1.0; p->rc[2] = 1.0;
    /* Extension line (sigma_1 = sigma_2, region III): p_e + t r_e with
     * neighbour plane k s3 - s2 - sc, b_3 = (0, -1, m). */
    p->pe[0] = 0.0; p->pe[1] = 0.0; p->pe[2] = sc / k;
    p->re[0] = k;   p->re[1] = k;   p->re[2] = 1.0;

    /* Line parameter for non-associated flow (Clausen et al. 2007): the
     * corrector s^B - s lies in span{D b, D b_nb}, so with
     * N = (D b) x (D b_nb):  t = N . (s^B - p) / (N . r). */
    const double b2[3] = {-1.0, m, 0.0}, b3[3] = {0.0, -1.0, m};
    double Db2[3], Db3[3];
    dmul(d0, d1, b2, Db2);
    dmul(d0, d1, b3, Db3);
    cross3(Db, Db2, p->Nc);
    cross3(Db, Db3, p->Ne);
    p->Ncr = dot3(p->Nc, p->rc);
    p->Ner = dot3(p->Ne, p->re);

    /* Boundary planes between the regions: they contain the line and the
     * plane corrector R_p (Clausen et al. 2007).  Translated to ascending
     * order: region II if n_c . (s^B - p_c) > 0, region I if
     * n_e . (s^B - p_e) >= 0, else region III. */
    cross3(p->Rp, p->rc, p->nc);
    cross3(p->Rp, p->re, p->ne);

    /* Line parameters at the apex. */
    if (p->has_apex) {
        p->tc_apex = sc / (k - 1.0);
        p->te_apex = sc / (k * (k - 1.0));
    }
    p->iNcr = 1.0 / p->Ncr;
    p->iNer = 1.0 / p->Ner;

    /* Plastic strain of a principal correction dl = trial - returned (coaxial
     * with the trial): deviatoric part dev(dl) / 2G, volumetric tr(dl) / 3K.
     * On the plane dl = f~ R_p, so both are f~ times a constant. */
    p->ep_k = sqrt(2.0 / 3.0) / (2.0 * G);
    p->ev_k = 1.0 / (3.0 * lam + 2.0 * G);
    const double trp = p->Rp[0] + p->Rp[1] + p->Rp[2];
    const double q0 = p->Rp[0] - trp / 3.0, q1 = p->Rp[1] - trp / 3.0, q2 = p->Rp[2] - trp / 3.0;
    p->ep_plane = p->ep_k * sqrt(q0 * q0 + q1 * q1 + q2 * q2);
    p->ev_plane = p->ev_k * trp;
    return MPM_OK;
}

int mpm_mc_return_principal(const mpm_mc_params *p, double s[3])
{
    const double f = p->k * s[2] - s[0] - p->sc;   /* f~ (seed Eq. 32 scaled) */
    if (!(f > 0.0)) return MPM_MC_ELASTIC;
    return mpm_mc_principal_return(p, f, s);
}

/* ---------------------------------------------------------------- eigen */
/* Cyclic Jacobi on a symmetric 3x3 A (overwritten): eigenvalues on the
 * diagonal, eigenvectors in the columns of V.  Quadratic convergence; a
 * fixed cap of sweeps, left early once the off-diagonal part is below
 * round-off of the diagonal. */
#define MC_JACOBI_SWEEPS 12

static void jacobi3(double A[3][3], double V[3][3])
{
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++) V[i][j] = (i == j) ? 1.0 : 0.0;
    for (int sweep = 0; sweep < MC_JACOBI_SWEEPS; sweep++) {
        const double off = A[0][1] * A[0][1] + A[0][2] * A[0][2] + A[1][2] * A[1][2];
        const double dia = A[0][0] * A[0][0] + A[1][1] * A[1][1] + A[2][2] * A[2][2];
        if (off <= 1e-33 * dia || off == 0.0) break;
        for (int pq = 0; pq < 3; pq++) {
            const int P = pq == 2 ? 1 : 0, Q = pq == 0 ? 1 : 2;
            const double apq = A[P][Q];
            if (apq == 0.0) continue;
            /* Rotation zeroing A[P][Q] (Golub & Van Loan, Alg. 8.4.1). */
            const double tau = (A[Q][Q] - A[P][P]) / (2.0 * apq);
            const double at = fabs(tau);
            /* t = sign(tau) / (|tau| + sqrt(1 + tau^2)); ~1/(2 tau) where tau^2 would overflow */
            const double t = (tau >= 0.0 ? 1.0 : -1.0)
                             / (at < 1e150 ? at + sqrt(1.0 + at * at) : 2.0 * at);
            const double cs = 1.0 / sqrt(1.0 + t * t), sn = t * cs;
            for (int r = 0; r < 3; r++) {            /* A <- A J */
                const double x = A[r][P], y = A[r][Q];
                A[r][P] = cs * x - sn * y;
                A[r][Q] = sn * x + cs * y;
            }
            for (int r = 0; r < 3; r++) {            /* A <- J^T A */
                const double x = A[P][r], y = A[Q][r];
                A[P][r] = cs * x - sn * y;
                A[Q][r] = sn * x + cs * y;
            }
            A[P][Q] = A[Q][P] = 0.0;
            for (int r = 0; r < 3; r++) {            /* V <- V J */
                const double x = V[r][P], y = V[r][Q];
                V[r][P] = cs * x - sn * y;
                V[r][Q] = sn * x + cs * y;
            }
        }
    }
}

/* Closed-form 2x2 symmetric eigen-decomposition: eigenvalues hi >= lo, unit
 * eigenvector (c, s) of hi; (-s, c) belongs to lo.  The vector is taken from
 * the row of A - hi I with the larger entries, which stays accurate when
 * sxy is tiny. */
static void eig2(double sxx, double syy, double sxy, double *hi, double *lo, double *c,
                 double *s)
{
    /* sqrt rather than hypot: hypot's overflow care is costly in a fully
     * plastic step, and squares of stresses below 1e150 Pa cannot overflow */
    const double mean = 0.5 * (sxx + syy), d = 0.5 * (sxx - syy);
    const double r = sqrt(d * d + sxy * sxy);
    *hi = mean + r;
    *lo = mean - r;
    double vx, vy;
    if (r == 0.0) {
        vx = 1.0;
        vy = 0.0;
    } else if (d >= 0.0) {
        vx = d + r;
        vy = sxy;
    } else {
        vx = sxy;
        vy = r - d;
    }
    const double nv = sqrt(vx * vx + vy * vy);
    *c = vx / nv;
    *s = vy / nv;
}

/* Sort three eigenpairs ascending: idx receives the permutation. */
static void sort3(const double l[3], int idx[3])
{
    int a = 0, b = 1, c = 2, t;
    if (l[b] < l[a]) { t = a; a = b; b = t; }
    if (l[c] < l[b]) { t = b; b = c; c = t; }
    if (l[b] < l[a]) { t = a; a = b; b = t; }
    idx[0] = a; idx[1] = b; idx[2] = c;
}

int mpm_mc_return_point(const mpm_mc_params *p, const double trial[9], double out[9])
{
    const double sxx = trial[0], sxy = trial[1], sxz = trial[2];
    const double syy = trial[4], syz = trial[5], szz = trial[8];
    double lam[3], V[3][3];
    if (sxz == 0.0 && syz == 0.0) {
        /* Plane fast path: z is a principal direction, sigma_zz a principal value. */
        double hi, lo, c, s;
        eig2(sxx, syy, sxy, &hi, &lo, &c, &s);
        lam[0] = hi; lam[1] = lo; lam[2] = szz;
        V[0][0] = c;   V[0][1] = -s;  V[0][2] = 0.0;
        V[1][0] = s;   V[1][1] = c;   V[1][2] = 0.0;
        V[2][0] = 0.0; V[2][1] = 0.0; V[2][2] = 1.0;
    } else {
        double A[3][3] = {{sxx, sxy, sxz}, {sxy, syy, syz}, {sxz, syz, szz}};
        jacobi3(A, V);
        lam[0] = A[0][0]; lam[1] = A[1][1]; lam[2] = A[2][2];
    }
    int idx[3];
    sort3(lam, idx);
    double sp[3] = {lam[idx[0]], lam[idx[1]], lam[idx[2]]};
    const int region = mpm_mc_return_principal(p, sp);
    if (region == MPM_MC_ELASTIC) {
        if (out != trial) memcpy(out, trial, 9 * sizeof(double));
        return region;
    }
    if (region == MPM_MC_APEX) {                    /* hydrostatic: exact, whatever V is */
        for (int j = 0; j < 9; j++) out[j] = (j % 4 == 0) ? sp[0] : 0.0;
        return region;
    }
    /* sigma = V diag(s_new) V^T (coaxial return, isotropic elasticity).  In
     * the plane path the zero entries of V keep xz = yz = 0 exactly. */
    for (int i = 0; i < 3; i++)
        for (int j = i; j < 3; j++) {
            double v = 0.0;
            for (int a = 0; a < 3; a++) v += sp[a] * V[i][idx[a]] * V[j][idx[a]];
            out[3 * i + j] = out[3 * j + i] = v;
        }
    return region;
}

int mpm_mc_return_point_ps(const mpm_mc_params *p, double s[4])
{
    double dp[2];
    return mpm_mc_return_ps(p, s, dp);
}

/* ---------------------------------------------------------------- batch */
mpm_status mpm_mc_return(mpm_ctx *ctx, int64_t n, const double *trial, double E, double nu,
                         double c, double phi_deg, double psi_deg, double *out, int32_t *region)
{
    MPM_CHECK(ctx, n >= 0, MPM_EINVAL, "mpm_mc_return: n = %lld must be >= 0", (long long)n);
    MPM_CHECK(ctx, n == 0 || (trial && out && region), MPM_EINVAL,
              "mpm_mc_return: NULL array (trial, out or region)");
    mpm_mc_params p;
    MPM_TRY(mpm_mc_params_init(ctx, &p, E, nu, c, phi_deg, psi_deg));
    for (int64_t i = 0; i < n; i++) {
        const double *t = trial + 9 * i;
        for (int j = 0; j < 9; j++)
            if (!isfinite(t[j]))
                return MPM_FAIL(ctx, MPM_EINVAL, -1, i,
                                "mpm_mc_return: trial stress %lld has a non-finite component %d",
                                (long long)i, j);
    }
    for (int64_t i = 0; i < n; i++)
        region[i] = (int32_t)mpm_mc_return_point(&p, trial + 9 * i, out + 9 * i);
    return MPM_OK;
}
