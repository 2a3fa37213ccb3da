/* A plain reference step: USF, USL and MUSL (seed Section 2.3) written as
 * scalar loops over particles and over dense nodal arrays, from the seed's
 * equations, on what the public API gives (particle fields, grid and solver
 * specs, the material parameters the test set).  The fast step of the
 * library (tiles, colours, batches, threads) must match it to round-off
 * (t7_reference.c); its shape functions serve the transpose test
 * (t8_transpose.c).  Contact's per-node correction (mpm_contact_node,
 * contact.h) and the Mohr-Coulomb return (mpm_mc_return) are the library's
 * own per-node and per-point routines; everything around them is here.
 * Functions are static inline so that a test may use a part of them.
 *
 * Nodes: (i, j) with i = -pad .. nx + pad, j = -pad .. ny + pad (pad from
 * mpm_grid_layout), stored at (j + pad) NX + (i + pad).  Particle fields
 * are component-major with stride n, as in the library. */
#ifndef MPM_TEST_REFERENCE_STEP_H
#define MPM_TEST_REFERENCE_STEP_H

#include "mpm.h"
#include "../contact.h"

#include <assert.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#define REF_MAXK 64   /* stencil entries per particle (Gauss 4 x 4: 16 points x 4 nodes) */
#define REF_MAXB 4    /* bodies of the reference scenes */

typedef struct {
    int kind;                      /* mpm_material_kind */
    double E, nu, c, phi, psi;     /* [Pa], [-], [Pa], [deg], [deg] */
} ref_material;

typedef struct {
    mpm_ctx *ctx;
    mpm_grid_spec g;
    mpm_solver_spec v;
    int64_t n;
    int nstate, nmat, contact, normals;
    ref_material mat[8];
    double mu[REF_MAXB][REF_MAXB];  /* friction per body pair */
    double *x, *u, *m, *V0, *l, *F, *sig, *st; /* position, velocity, mass, V0, half0, F, stress, state */
    int32_t *matid, *body;
    double m_light, tn_tol;
    int64_t count[7];  /* light nodes with force dropped, plastic returns, corrected contact
                        * nodes; returns to the plane, compression line, extension line, apex */
    /* stencils of this step: ne[p] entries at [p * REF_MAXK ..] */
    int *ne;
    int64_t *sn;
    double *sw, *sgx, *sgy;
    /* nodal fields, one per body with contact (nf of them this step) */
    int pad, nf;
    int64_t NX, NY, NN;
    double *gm, *gp, *gf, *gv, *ga, *gw, *gg, *gs; /* mass; momentum, force, velocity,
        * acceleration, updated velocity, mass gradient (2 each); sum N m sigma (3) */
} ref_sim;

/* ------------------------------------------------------------ shape functions */

/* Gauss-Legendre points and weights on [-1, 1], n = 1..4. */
static inline void ref_gauss_legendre(int n, double *xi, double *wi)
{
    if (n == 1) {
        xi[0] = 0.0;
        wi[0] = 2.0;
    } else if (n == 2) {
        xi[0] = -1.0 / sqrt(3.0);
        xi[1] = -xi[0];
        wi[0] = wi[1] = 1.0;
    } else if (n == 3) {
        xi[0] = -sqrt(0.6);
        xi[1] = 0.0;
        xi[2] = sqrt(0.6);
        wi[0] = wi[2] = 5.0 / 9.0;
        wi[1] = 8.0 / 9.0;
    } else {
        const double a = sqrt(3.0 / 7.0 - 2.0 / 7.0 * sqrt(1.2)), b = sqrt(3.0 / 7.0 + 2.0 / 7.0 * sqrt(1.2));
        xi[0] = -b;
        xi[1] = -a;
        xi[2] = a;
        xi[3] = b;
        wi[0] = wi[3] = (18.0 - sqrt(30.0)) / 36.0;
        wi[1] = wi[2] = (18.0 + sqrt(30.0)) / 36.0;
    }
}

static inline int64_t ref_node(const ref_sim *R, int64_t i, int64_t j)
{
    assert(i >= -R->pad && i <= R->g.nx + R->pad && j >= -R->pad && j <= R->g.ny + R->pad);
    return (j + R->pad) * R->NX + (i + R->pad);
}

static inline void ref_entry(ref_sim *R, int64_t p, int64_t i, int64_t j, double w, double gx, double gy)
{
    const int64_t k = p * REF_MAXK + R->ne[p]++;
    assert(R->ne[p] <= REF_MAXK);
    R->sn[k] = ref_node(R, i, j);
    R->sw[k] = w;
    R->sgx[k] = gx;
    R->sgy[k] = gy;
}

/* Bilinear hats N_i = (1 - |x - x_i| / h)(1 - |y - y_i| / h) of the four
 * nodes of the cell holding (x, y), gradients of that cell, times wt. */
static inline void ref_hats(ref_sim *R, int64_t p, double x, double y, double wt)
{
    const double h = R->g.h;
    const int64_t i0 = (int64_t)floor((x - R->g.origin[0]) / h);
    const int64_t j0 = (int64_t)floor((y - R->g.origin[1]) / h);
    for (int b = 0; b < 2; b++)
        for (int a = 0; a < 2; a++) {
            const double dx = x - (R->g.origin[0] + (double)(i0 + a) * h);
            const double dy = y - (R->g.origin[1] + (double)(j0 + b) * h);
            const double Nx = 1.0 - fabs(dx) / h, Ny = 1.0 - fabs(dy) / h;
            const double dNx = (a ? 1.0 : -1.0) / h, dNy = (b ? 1.0 : -1.0) / h;
            ref_entry(R, p, i0 + a, j0 + b, wt * Nx * Ny, wt * dNx * Ny, wt * Nx * dNy);
        }
}

/* 1D hat N(t) = max(0, 1 - |t| / h) and its integral from -inf to t. */
static inline double ref_hat1(double t, double h) { return fabs(t) < h ? 1.0 - fabs(t) / h : 0.0; }
static inline double ref_hat1_int(double t, double h)
{
    if (t <= -h) return 0.0;
    if (t <= 0.0) return (t + h) * (t + h) / (2.0 * h);
    if (t <= h) return h - (h - t) * (h - t) / (2.0 * h);
    return h;
}

/* uGIMP in 1D (Bardenhagen & Kober 2004): S_i = 1/(2l) int_{x-l}^{x+l} N_i,
 * dS_i/dx = (N_i(x + l) - N_i(x - l)) / (2l), for the three nodes from the
 * one at or left of x - l. */
static inline int64_t ref_gimp1(double x, double l, double o, double h, double S[3], double dS[3])
{
    const int64_t i0 = (int64_t)floor((x - l - o) / h);
    for (int k = 0; k < 3; k++) {
        const double xi = o + (double)(i0 + k) * h;
        S[k] = (ref_hat1_int(x + l - xi, h) - ref_hat1_int(x - l - xi, h)) / (2.0 * l);
        dS[k] = (ref_hat1(x + l - xi, h) - ref_hat1(x - l - xi, h)) / (2.0 * l);
    }
    return i0;
}

/* Uniform B-spline of degree 2 or 3 centred on a node, of d = (x - x_i) / h
 * (Steffen, Kirby & Berzins 2008), and its derivative in d, written from the
 * piecewise definition: quadratic 3/4 - d^2 (|d| < 1/2), (3/2 - |d|)^2 / 2
 * (|d| < 3/2); cubic 2/3 - d^2 + |d|^3 / 2 (|d| < 1), (2 - |d|)^3 / 6
 * (|d| < 2); zero beyond. */
static inline void ref_bspline1(int deg, double d, double *N, double *dN)
{
    const double a = fabs(d), sg = d < 0.0 ? -1.0 : 1.0;
    *N = *dN = 0.0;
    if (deg == 2) {
        if (a < 0.5) {
            *N = 0.75 - d * d;
            *dN = -2.0 * d;
        } else if (a < 1.5) {
            *N = 0.5 * (1.5 - a) * (1.5 - a);
            *dN = -sg * (1.5 - a);
        }
    } else {
        if (a < 1.0) {
            *N = 2.0 / 3.0 - d * d + 0.5 * a * a * a;
            *dN = -2.0 * d + 1.5 * sg * a * a;
        } else if (a < 2.0) {
            *N = (2.0 - a) * (2.0 - a) * (2.0 - a) / 6.0;
            *dN = -0.5 * sg * (2.0 - a) * (2.0 - a);
        }
    }
}

/* 1D B-spline weights of the nodes i0 - 2 .. i0 + 3 (i0 the cell of x) on a
 * box of n cells, cut at the sides: the weight of node -1 (n + 1) goes
 * twice to node 0 (n) and negated to node 1 (n - 1), the value of the
 * outer node being extrapolated linearly from the two (interp.h); nodes
 * -2 and n + 2 are never reached from inside the box. */
static inline int64_t ref_bspline_1d(int deg, double x, double o, double h, int64_t n,
                                     double S[6], double dS[6])
{
    const int64_t i0 = (int64_t)floor((x - o) / h) - 2;
    for (int k = 0; k < 6; k++)
        ref_bspline1(deg, (x - (o + (double)(i0 + k) * h)) / h, &S[k], &dS[k]);
    for (int k = 0; k < 6; k++) {
        const int64_t i = i0 + k;
        const int sgn = i == -1 ? 1 : i == n + 1 ? -1 : 0; /* direction into the box */
        if (!sgn || (S[k] == 0.0 && dS[k] == 0.0)) continue;
        S[k + sgn] += 2.0 * S[k];
        S[k + 2 * sgn] -= S[k];
        dS[k + sgn] += 2.0 * dS[k];
        dS[k + 2 * sgn] -= dS[k];
        S[k] = dS[k] = 0.0;
    }
    return i0;
}

/* The B-spline stencil at (x, y): every node two cells around, those with a
 * non-zero weight as entries. */
static inline void ref_bspline(ref_sim *R, int64_t p, double x, double y, int deg)
{
    const double h = R->g.h;
    double Sx[6], dSx[6], Sy[6], dSy[6];
    const int64_t i0 = ref_bspline_1d(deg, x, R->g.origin[0], h, R->g.nx, Sx, dSx);
    const int64_t j0 = ref_bspline_1d(deg, y, R->g.origin[1], h, R->g.ny, Sy, dSy);
    for (int b = 0; b < 6; b++)
        for (int a = 0; a < 6; a++)
            if (Sx[a] * Sy[b] != 0.0 || dSx[a] * Sy[b] != 0.0 || Sx[a] * dSy[b] != 0.0)
                ref_entry(R, p, i0 + a, j0 + b, Sx[a] * Sy[b], dSx[a] * Sy[b] / h,
                          Sx[a] * dSy[b] / h);
}

/* CPDI (Sadeghirad, Brannon & Burghardt 2011) written from the divergence
 * theorem over the parallelogram with corners x_c = x_p + F (+-lx, +-ly),
 * counter-clockwise: the hats interpolated linearly between the corners,
 * S_i = mean of N_i(x_c), grad S_i = (1/A) sum over the edges (a, b) of
 * (N_i(x_a) + N_i(x_b)) / 2 times the edge's outward normal (dy, -dx), A the
 * shoelace area.  One entry per corner, node and edge end. */
static inline void ref_cpdi(ref_sim *R, int64_t p, double x, double y, double lx, double ly)
{
    const int64_t n = R->n;
    const double *F = R->F, h = R->g.h;
    const double sx[4] = {-1.0, 1.0, 1.0, -1.0}, sy[4] = {-1.0, -1.0, 1.0, 1.0};
    /* corner offsets from x_p (the edges and the area from them, so that
     * their round-off does not grow with the distance from the origin) */
    double cx[4], cy[4], A = 0.0;
    for (int c = 0; c < 4; c++) {
        cx[c] = F[p] * sx[c] * lx + F[n + p] * sy[c] * ly;
        cy[c] = F[2 * n + p] * sx[c] * lx + F[3 * n + p] * sy[c] * ly;
    }
    for (int c = 0; c < 4; c++) A += 0.5 * (cx[c] * cy[(c + 1) % 4] - cx[(c + 1) % 4] * cy[c]);
    for (int c = 0; c < 4; c++) {
        const double X = x + cx[c], Y = y + cy[c];
        const int64_t i0 = (int64_t)floor((X - R->g.origin[0]) / h);
        const int64_t j0 = (int64_t)floor((Y - R->g.origin[1]) / h);
        /* the corner's share of its two edges (c-1, c) and (c, c+1) */
        const int cm = (c + 3) % 4, cp = (c + 1) % 4;
        const double nx = 0.5 * ((cy[c] - cy[cm]) + (cy[cp] - cy[c]));
        const double ny = -0.5 * ((cx[c] - cx[cm]) + (cx[cp] - cx[c]));
        for (int b = 0; b < 2; b++)
            for (int a = 0; a < 2; a++) {
                const double N = ref_hat1(X - (R->g.origin[0] + (double)(i0 + a) * h), h) *
                                 ref_hat1(Y - (R->g.origin[1] + (double)(j0 + b) * h), h);
                ref_entry(R, p, i0 + a, j0 + b, 0.25 * N, N * nx / A, N * ny / A);
            }
    }
}

/* The stencil of particle p (seed Eq. 16): MPM hats at x_p; uGIMP over
 * the undeformed domain x_p +- l; B-splines at x_p; Gauss: n x n points x_GP = x_p + F dx0
 * (Eqs. 17-19), dx0 = (l_x xi_a, l_y xi_b), weights w_a w_b / 4. */
static inline void ref_stencil(ref_sim *R, int64_t p)
{
    const int64_t n = R->n;
    const double x = R->x[p], y = R->x[n + p], lx = R->l[p], ly = R->l[n + p];
    R->ne[p] = 0;
    if (R->v.interp == MPM_INTERP_MPM) {
        ref_hats(R, p, x, y, 1.0);
    } else if (R->v.interp == MPM_INTERP_BSPLINE2 || R->v.interp == MPM_INTERP_BSPLINE3) {
        ref_bspline(R, p, x, y, R->v.interp == MPM_INTERP_BSPLINE2 ? 2 : 3);
    } else if (R->v.interp == MPM_INTERP_CPDI) {
        ref_cpdi(R, p, x, y, lx, ly);
    } else if (R->v.interp == MPM_INTERP_UGIMP) {
        double Sx[3], dSx[3], Sy[3], dSy[3];
        const int64_t i0 = ref_gimp1(x, lx, R->g.origin[0], R->g.h, Sx, dSx);
        const int64_t j0 = ref_gimp1(y, ly, R->g.origin[1], R->g.h, Sy, dSy);
        for (int b = 0; b < 3; b++)
            for (int a = 0; a < 3; a++)
                ref_entry(R, p, i0 + a, j0 + b, Sx[a] * Sy[b], dSx[a] * Sy[b], Sx[a] * dSy[b]);
    } else {
        const int q = R->v.gauss_n;
        double xi[4], wi[4];
        ref_gauss_legendre(q, xi, wi);
        const double *F = R->F;
        for (int b = 0; b < q; b++)
            for (int a = 0; a < q; a++) {
                const double dx0 = lx * xi[a], dy0 = ly * xi[b];
                ref_hats(R, p, x + F[p] * dx0 + F[n + p] * dy0, y + F[2 * n + p] * dx0 + F[3 * n + p] * dy0,
                         0.25 * wi[a] * wi[b]);
            }
    }
}

/* ------------------------------------------------------------ set-up */

/* Copy the particle state of sim (as the test filled it) into R. */
static inline void ref_init(ref_sim *R, mpm_ctx *ctx, mpm_sim *sim, const ref_material *mat, int nmat,
                     int contact, int normals, double mu)
{
    memset(R, 0, sizeof *R);
    R->ctx = ctx;
    mpm_sim_get_grid(NULL, sim, &R->g);
    mpm_sim_get_solver(NULL, sim, &R->v);
    R->n = mpm_sim_particle_count(sim);
    R->nstate = mpm_sim_state_count(sim);
    R->nmat = nmat;
    memcpy(R->mat, mat, (size_t)nmat * sizeof *mat);
    R->contact = contact;
    R->normals = normals;
    for (int a = 0; a < REF_MAXB; a++)
        for (int b = 0; b < REF_MAXB; b++) R->mu[a][b] = mu;
    const int64_t n = R->n;
    double **dst[8] = {&R->x, &R->u, &R->m, &R->V0, &R->l, &R->F, &R->sig, &R->st};
    const int fld[8] = {MPM_FIELD_POS, MPM_FIELD_VEL, MPM_FIELD_MASS, MPM_FIELD_VOL0,
                        MPM_FIELD_HALF0, MPM_FIELD_F, MPM_FIELD_STRESS, MPM_FIELD_STATE};
    for (int k = 0; k < 8; k++) {
        void *ptr;
        int64_t nc, stride;
        int dt;
        mpm_sim_field(NULL, sim, fld[k], &ptr, &nc, &stride, &dt);
        *dst[k] = malloc((size_t)(nc > 0 ? nc : 1) * (size_t)n * sizeof(double));
        memcpy(*dst[k], ptr, (size_t)nc * (size_t)n * sizeof(double));
    }
    int32_t **idst[2] = {&R->matid, &R->body};
    const int ifld[2] = {MPM_FIELD_MATERIAL, MPM_FIELD_BODY};
    for (int k = 0; k < 2; k++) {
        void *ptr;
        int64_t nc, stride;
        int dt;
        mpm_sim_field(NULL, sim, ifld[k], &ptr, &nc, &stride, &dt);
        *idst[k] = malloc((size_t)n * sizeof(int32_t));
        memcpy(*idst[k], ptr, (size_t)n * sizeof(int32_t));
    }
    /* light-node threshold: mass_tol times the mean particle mass; contact's
     * tensile allowance 1e-9 of the largest E (as mpm_sim_check sets them) */
    double msum = 0.0, emax = 0.0;
    for (int64_t p = 0; p < n; p++) msum += R->m[p];
    for (int k = 0; k < nmat; k++) emax = fmax(emax, mat[k].E);
    R->m_light = R->v.mass_tol * msum / (double)n;
    R->tn_tol = 1e-9 * emax;
    R->ne = malloc((size_t)n * sizeof(int));
    R->sn = malloc((size_t)n * REF_MAXK * sizeof(int64_t));
    R->sw = malloc((size_t)n * REF_MAXK * sizeof(double));
    R->sgx = malloc((size_t)n * REF_MAXK * sizeof(double));
    R->sgy = malloc((size_t)n * REF_MAXK * sizeof(double));
    mpm_grid_layout(&R->pad, NULL);
    R->NX = R->g.nx + 1 + 2 * R->pad;
    R->NY = R->g.ny + 1 + 2 * R->pad;
    R->NN = R->NX * R->NY;
    const size_t N = (size_t)REF_MAXB * (size_t)R->NN;
    R->gm = malloc(N * sizeof(double));
    R->gp = malloc(2 * N * sizeof(double));
    R->gf = malloc(2 * N * sizeof(double));
    R->gv = malloc(2 * N * sizeof(double));
    R->ga = malloc(2 * N * sizeof(double));
    R->gw = malloc(2 * N * sizeof(double));
    R->gg = malloc(2 * N * sizeof(double));
    R->gs = malloc(3 * N * sizeof(double));
}

static inline void ref_free(ref_sim *R)
{
    void *all[] = {R->x, R->u, R->m, R->V0, R->l, R->F, R->sig, R->st, R->matid, R->body, R->ne,
                   R->sn, R->sw, R->sgx, R->sgy, R->gm, R->gp, R->gf, R->gv, R->ga, R->gw, R->gg, R->gs};
    for (size_t k = 0; k < sizeof all / sizeof all[0]; k++) free(all[k]);
}

/* ------------------------------------------------------------ the step */

/* Field (body) of particle p and node index into the arrays of that field. */
static inline int ref_field(const ref_sim *R, int64_t p) { return R->nf > 1 ? R->body[p] : 0; }
#define REF_AT(f, nd) ((int64_t)(f) * R->NN + (nd))

/* Box sides: node lines i <= 0, i >= nx, j <= 0, j >= ny and the ghosts
 * beyond; fixed: both components zero, slip: the normal one, friction:
 * unilateral Coulomb contact with the wall. */
static inline void ref_box_bc(const ref_sim *R, int64_t nd, double *w)
{
    const int64_t i = nd % R->NX - R->pad, j = nd / R->NX - R->pad;
    const int on[4] = {i <= 0, i >= R->g.nx, j <= 0, j >= R->g.ny};
    int zero[2] = {0, 0};
    for (int s = 0; s < 4; s++) {
        if (on[s] && R->g.bc[s] == MPM_BC_FIXED) zero[0] = zero[1] = 1;
        if (on[s] && R->g.bc[s] == MPM_BC_SLIP) zero[s / 2] = 1;
    }
    for (int c = 0; c < 2; c++)
        if (zero[c]) w[c] = 0.0;
    for (int s = 0; s < 4; s++) {
        if (!on[s] || R->g.bc[s] != MPM_BC_FRICTION) continue;
        double *wn = &w[s / 2], *wt = &w[1 - s / 2];
        const double vn = (s & 1) ? *wn : -*wn; /* speed into the wall */
        if (vn <= 0.0) continue;
        *wn = 0.0;
        const double cut = R->g.mu[s] * vn;
        *wt = fabs(*wt) <= cut ? 0.0 : *wt - copysign(cut, *wt);
    }
}


/* f_i += m_p b N_ip - V_p sigma_p . dN_ip, V_p = J V0 (seed Eq. 14). */
static inline void ref_force(ref_sim *R, int64_t p, double J)
{
    const int64_t n = R->n;
    const int f = ref_field(R, p);
    const double V = J * R->V0[p], sxx = R->sig[p], syy = R->sig[n + p], sxy = R->sig[3 * n + p];
    for (int k = 0; k < R->ne[p]; k++) {
        const int64_t q = REF_AT(f, R->sn[p * REF_MAXK + k]);
        const double w = R->sw[p * REF_MAXK + k], gx = R->sgx[p * REF_MAXK + k], gy = R->sgy[p * REF_MAXK + k];
        R->gf[2 * q] += R->m[p] * R->v.gravity[0] * w - V * (sxx * gx + sxy * gy);
        R->gf[2 * q + 1] += R->m[p] * R->v.gravity[1] * w - V * (sxy * gx + syy * gy);
    }
}

/* P2G (seed Eq. 28): m_i, pi_i = sum N_ip m_p v_p, and for contact
 * sum m_p dN_ip (York et al. 1999 normals) and sum N_ip m_p sigma_p;
 * with_force: the forces of sigma^k; momentum_only: pi_i alone (MUSL). */
static inline void ref_p2g(ref_sim *R, int with_force, int momentum_only)
{
    const int64_t n = R->n;
    const size_t N = (size_t)R->nf * (size_t)R->NN;
    memset(R->gp, 0, 2 * N * sizeof(double));
    if (!momentum_only) {
        memset(R->gm, 0, N * sizeof(double));
        memset(R->gf, 0, 2 * N * sizeof(double));
        memset(R->gg, 0, 2 * N * sizeof(double));
        memset(R->gs, 0, 3 * N * sizeof(double));
    }
    for (int64_t p = 0; p < n; p++) {
        const int f = ref_field(R, p);
        const double m = R->m[p];
        for (int k = 0; k < R->ne[p]; k++) {
            const int64_t q = REF_AT(f, R->sn[p * REF_MAXK + k]);
            const double w = R->sw[p * REF_MAXK + k];
            for (int c = 0; c < 2; c++) R->gp[2 * q + c] += w * m * R->u[c * n + p];
            if (momentum_only) continue;
            R->gm[q] += w * m;
            if (R->nf < 2) continue;
            R->gg[2 * q] += m * R->sgx[p * REF_MAXK + k];
            R->gg[2 * q + 1] += m * R->sgy[p * REF_MAXK + k];
            R->gs[3 * q] += w * m * R->sig[p];
            R->gs[3 * q + 1] += w * m * R->sig[n + p];
            R->gs[3 * q + 2] += w * m * R->sig[3 * n + p];
        }
        if (with_force) {
            const double *F = R->F;
            ref_force(R, p, F[p] * F[3 * n + p] - F[n + p] * F[2 * n + p]);
        }
    }
}

/* Nodes where two or more bodies have mass: contact is tested there. */
static inline int ref_bodies_at(const ref_sim *R, int64_t nd)
{
    int k = 0;
    for (int f = 0; f < R->nf; f++) k += R->gm[REF_AT(f, nd)] > 0.0;
    return k;
}

/* Colour-function normals (Brackbill, Kothe & Zemach 1992), written over the
 * York gradient at the contact nodes: g_i = sum_p m_p (6 / R^2) (1 - r^2 / R^2)^2
 * (x_i - x_p) over the body's particles within R = 2.5 h of node i. */
static inline void ref_colour_normals(ref_sim *R)
{
    const int64_t n = R->n;
    const double Rk = 2.5 * R->g.h, c6 = 6.0 / (Rk * Rk);
    for (int64_t nd = 0; nd < R->NN; nd++) {
        if (ref_bodies_at(R, nd) < 2) continue;
        const double xi = R->g.origin[0] + (double)(nd % R->NX - R->pad) * R->g.h;
        const double yi = R->g.origin[1] + (double)(nd / R->NX - R->pad) * R->g.h;
        for (int f = 0; f < R->nf; f++) R->gg[2 * REF_AT(f, nd)] = R->gg[2 * REF_AT(f, nd) + 1] = 0.0;
        for (int64_t p = 0; p < n; p++) {
            const double dx = xi - R->x[p], dy = yi - R->x[n + p], q2 = (dx * dx + dy * dy) / (Rk * Rk);
            if (q2 >= 1.0) continue;
            const int64_t q = REF_AT(R->body[p], nd);
            R->gg[2 * q] += R->m[p] * c6 * (1.0 - q2) * (1.0 - q2) * dx;
            R->gg[2 * q + 1] += R->m[p] * c6 * (1.0 - q2) * (1.0 - q2) * dy;
        }
    }
}

/* Contact (seed Section 2.4) at every node where two or more bodies have
 * mass: stage 0 corrects the velocities gv of the velocity gradient, stage 1
 * the updated velocities gw (and with them ga and gp).  The correction at
 * one node is the library's mpm_contact_node, with the bodies in hierarchy
 * order (increasing id), the nodal stress sum N m sigma / sum N m over the
 * bodies there, and mu against the heaviest other body. */
static inline void ref_contact(ref_sim *R, int stage)
{
    if (R->nf < 2) return;
    static const double bw[5] = {1.0 / 16, 4.0 / 16, 6.0 / 16, 4.0 / 16, 1.0 / 16};
    for (int64_t nd = 0; nd < R->NN; nd++) {
        if (ref_bodies_at(R, nd) < 2) continue;
        double m[REF_MAXB], v[2 * REF_MAXB], v0[2 * REF_MAXB], gr[2 * REF_MAXB], mu[REF_MAXB];
        double sig[3] = {0.0, 0.0, 0.0}, cen[2 * REF_MAXB] = {0.0}, M = 0.0;
        int who[REF_MAXB], k = 0;
        for (int f = 0; f < R->nf; f++) {
            const int64_t q = REF_AT(f, nd);
            if (!(R->gm[q] > 0.0)) continue;
            const double *w = stage == 0 ? R->gv + 2 * q : R->gw + 2 * q;
            who[k] = f;
            m[k] = R->gm[q];
            M += m[k];
            v[2 * k] = v0[2 * k] = w[0];
            v[2 * k + 1] = v0[2 * k + 1] = w[1];
            gr[2 * k] = R->gg[2 * q];
            gr[2 * k + 1] = R->gg[2 * q + 1];
            if (R->normals == MPM_NORMALS_SMOOTHED) {
                /* York gradients averaged over the 5 x 5 nodes around */
                gr[2 * k] = gr[2 * k + 1] = 0.0;
                const int64_t i = nd % R->NX, j = nd / R->NX;
                for (int b = -2; b <= 2; b++)
                    for (int a = -2; a <= 2; a++) {
                        if (i + a < 0 || i + a >= R->NX || j + b < 0 || j + b >= R->NY) continue;
                        const int64_t r = REF_AT(f, (j + b) * R->NX + i + a);
                        gr[2 * k] += bw[a + 2] * bw[b + 2] * R->gg[2 * r];
                        gr[2 * k + 1] += bw[a + 2] * bw[b + 2] * R->gg[2 * r + 1];
                    }
            }
            for (int c = 0; c < 3; c++) sig[c] += R->gs[3 * q + c];
            k++;
        }
        for (int c = 0; c < 3; c++) sig[c] /= M;
        for (int c = 0; c < k; c++) {
            int best = c == 0 ? 1 : 0;
            for (int d = 0; d < k; d++)
                if (d != c && m[d] > m[best]) best = d;
            mu[c] = R->mu[who[c]][who[best]];
        }
        const int rule = R->normals == MPM_NORMALS_INDEPENDENT || R->normals == MPM_NORMALS_DIFFERENCE
                             ? R->normals : MPM_NORMALS_HIERARCHY;
        R->count[2] += mpm_contact_node(k, m, v, gr, sig, mu, rule, R->tn_tol, cen, 0.0, NULL, R->v.dt) > 0;
        for (int c = 0; c < k; c++) {
            const int64_t q = REF_AT(who[c], nd);
            ref_box_bc(R, nd, v + 2 * c);
            for (int e = 0; e < 2; e++) {
                if (stage == 0) {
                    R->gv[2 * q + e] = v[2 * c + e];
                } else {
                    R->ga[2 * q + e] += (v[2 * c + e] - v0[2 * c + e]) / R->v.dt;
                    R->gw[2 * q + e] = v[2 * c + e];
                    R->gp[2 * q + e] = v[2 * c + e] * m[c];
                }
            }
        }
    }
}

/* Nodal velocity v_i = pi_i / m_i with the box conditions, then contact. */
static inline void ref_velocity(ref_sim *R)
{
    for (int64_t q = 0; q < (int64_t)R->nf * R->NN; q++) {
        for (int c = 0; c < 2; c++) R->gv[2 * q + c] = R->gm[q] > 0.0 ? R->gp[2 * q + c] / R->gm[q] : 0.0;
        ref_box_bc(R, q % R->NN, R->gv + 2 * q);
    }
    ref_contact(R, 0);
}

/* Grid update (seed Eq. 29): local damping (Cundall), no force on nodes
 * lighter than m_light, w = v + dt f / m with the box conditions, the
 * acceleration a = (w - v) / dt (with the boundary reaction); then contact. */
static inline void ref_grid_update(ref_sim *R)
{
    const double dt = R->v.dt, alpha = R->v.damping;
    for (int64_t q = 0; q < (int64_t)R->nf * R->NN; q++) {
        const double m = R->gm[q];
        double v0[2], w[2];
        for (int c = 0; c < 2; c++) {
            R->ga[2 * q + c] = R->gw[2 * q + c] = 0.0;
            if (!(m > 0.0)) continue;
            v0[c] = R->gp[2 * q + c] / m;
            double f = R->gf[2 * q + c];
            f -= alpha * fabs(f) * (v0[c] > 0.0 ? 1.0 : v0[c] < 0.0 ? -1.0 : 0.0);
            if (m < R->m_light) f = 0.0, R->count[0] += c == 0;
            w[c] = v0[c] + dt * f / m;
        }
        if (!(m > 0.0)) continue;
        ref_box_bc(R, q % R->NN, w);
        for (int c = 0; c < 2; c++) {
            R->ga[2 * q + c] = (w[c] - v0[c]) / dt;
            R->gw[2 * q + c] = w[c];
            R->gp[2 * q + c] = w[c] * m;
        }
    }
    ref_contact(R, 1);
}

/* Velocity gradient L = sum_i v_i (x) dN_ip (seed Eq. 23), row-major. */
static inline void ref_gradient(const ref_sim *R, int64_t p, const double *gvel, double L[4])
{
    const int f = ref_field(R, p);
    for (int c = 0; c < 4; c++) L[c] = 0.0;
    for (int k = 0; k < R->ne[p]; k++) {
        const double *v = gvel + 2 * REF_AT(f, R->sn[p * REF_MAXK + k]);
        const double gx = R->sgx[p * REF_MAXK + k], gy = R->sgy[p * REF_MAXK + k];
        L[0] += v[0] * gx;
        L[1] += v[0] * gy;
        L[2] += v[1] * gx;
        L[3] += v[1] * gy;
    }
}

/* F <- (I + dt L) F (seed Eqs. 20-23); S = sigma^k + C : de (Eqs. 24-26, plane
 * strain, tensor shear), returned to the Mohr-Coulomb surface by the
 * library's mpm_mc_return, the plastic strains from de_p = C^-1 (S_trial - S);
 * sigma = dF S dF^T / det dF in plane, sigma_zz = S_zz (Eq. 27).  Returns
 * det F. */
static inline double ref_constitutive(ref_sim *R, int64_t p, const double L[4])
{
    const int64_t n = R->n;
    const double dt = R->v.dt, d[4] = {1.0 + dt * L[0], dt * L[1], dt * L[2], 1.0 + dt * L[3]};
    double *F = R->F, *sig = R->sig;
    const double f[4] = {F[p], F[n + p], F[2 * n + p], F[3 * n + p]};
    F[p] = d[0] * f[0] + d[1] * f[2];
    F[n + p] = d[0] * f[1] + d[1] * f[3];
    F[2 * n + p] = d[2] * f[0] + d[3] * f[2];
    F[3 * n + p] = d[2] * f[1] + d[3] * f[3];
    const double J = F[p] * F[3 * n + p] - F[n + p] * F[2 * n + p];
    assert(J > 0.0);
    const ref_material *mt = &R->mat[R->matid[p]];
    const double G = mt->E / (2.0 * (1.0 + mt->nu)), lam = mt->E * mt->nu / ((1.0 + mt->nu) * (1.0 - 2.0 * mt->nu));
    const double de[4] = {dt * L[0], dt * L[3], 0.0, 0.5 * dt * (L[1] + L[2])};
    double S[4];
    for (int c = 0; c < 4; c++) S[c] = sig[c * n + p] + (c < 3 ? lam * (de[0] + de[1]) : 0.0) + 2.0 * G * de[c];
    if (mt->kind == MPM_MAT_MOHR_COULOMB) {
        const double trial[9] = {S[0], S[3], 0.0, S[3], S[1], 0.0, 0.0, 0.0, S[2]};
        double out[9];
        int32_t region;
        const double psi = R->st[2 * n + p] != 0.0 ? 0.0 : mt->psi; /* past the dilation cut-off */
        mpm_status st = mpm_mc_return(R->ctx, 1, trial, mt->E, mt->nu, mt->c, mt->phi, psi, out, &region);
        assert(st == MPM_OK);
        (void)st;
        if (region != MPM_MC_ELASTIC) {
            R->count[1]++;
            R->count[2 + region]++;
            double ds[9], tr = 0.0, dev = 0.0;
            for (int c = 0; c < 9; c++) ds[c] = trial[c] - out[c];
            tr = ds[0] + ds[4] + ds[8];
            for (int c = 0; c < 9; c++) {
                const double e = ds[c] - (c % 4 == 0 ? tr / 3.0 : 0.0);
                dev += e * e;
            }
            R->st[p] += sqrt(2.0 / 3.0) * sqrt(dev) / (2.0 * G); /* sqrt(2/3 de_p,dev : de_p,dev) */
            R->st[n + p] += tr / (3.0 * lam + 2.0 * G);          /* tr de_p = tr ds / 3K */
            S[0] = out[0];
            S[1] = out[4];
            S[2] = out[8];
            S[3] = out[1];
        }
    }
    const double dJ = d[0] * d[3] - d[1] * d[2];
    /* A = dF S, sigma = A dF^T / dJ */
    const double a11 = d[0] * S[0] + d[1] * S[3], a12 = d[0] * S[3] + d[1] * S[1];
    const double a21 = d[2] * S[0] + d[3] * S[3], a22 = d[2] * S[3] + d[3] * S[1];
    sig[p] = (a11 * d[0] + a12 * d[1]) / dJ;
    sig[n + p] = (a21 * d[2] + a22 * d[3]) / dJ;
    sig[2 * n + p] = S[2];
    sig[3 * n + p] = (a11 * d[2] + a12 * d[3]) / dJ;
    return J;
}

/* G2P (seed Eq. 30, dimensionally correct form): v_p <- (1 - pic)(v_p + dt
 * sum N a_i) + pic sum N w_i, x_p <- x_p + dt sum N w_i, kept inside walls;
 * with_stress (USL): the constitutive update from the updated velocities. */
static inline void ref_g2p(ref_sim *R, int with_stress)
{
    const int64_t n = R->n;
    const double dt = R->v.dt, pic = R->v.pic;
    for (int64_t p = 0; p < n; p++) {
        const int f = ref_field(R, p);
        double a[2] = {0.0, 0.0}, w[2] = {0.0, 0.0};
        for (int k = 0; k < R->ne[p]; k++) {
            const int64_t q = REF_AT(f, R->sn[p * REF_MAXK + k]);
            for (int c = 0; c < 2; c++) {
                a[c] += R->sw[p * REF_MAXK + k] * R->ga[2 * q + c];
                w[c] += R->sw[p * REF_MAXK + k] * R->gw[2 * q + c];
            }
        }
        for (int c = 0; c < 2; c++) {
            R->u[c * n + p] = (1.0 - pic) * (R->u[c * n + p] + dt * a[c]) + pic * w[c];
            double x = R->x[c * n + p] + dt * w[c];
            const double lo = R->g.origin[c], hi = lo + ((double)(c ? R->g.ny : R->g.nx) - 1e-9) * R->g.h;
            if (R->g.bc[2 * c] != MPM_BC_FREE && x < lo) x = lo;
            if (R->g.bc[2 * c + 1] != MPM_BC_FREE && x > hi) x = hi;
            R->x[c * n + p] = x;
        }
        if (with_stress) {
            double L[4];
            ref_gradient(R, p, R->gw, L);
            ref_constitutive(R, p, L);
        }
    }
}

/* One step of the solver's scheme (seed Section 2.3). */
static inline void ref_step(ref_sim *R)
{
    const int64_t n = R->n;
    int nb = 0;
    for (int64_t p = 0; p < n; p++) nb = R->body[p] + 1 > nb ? R->body[p] + 1 : nb;
    R->nf = R->contact && nb >= 2 ? nb : 1;  /* one field per body once two are present */
    for (int64_t p = 0; p < n; p++) ref_stencil(R, p);  /* Eqs. 16-19, at x^k and F^k */
    const int colour = R->nf > 1 && R->normals == MPM_NORMALS_COLOUR;
    double L[4];
    switch (R->v.scheme) {
    case MPM_USF:
        ref_p2g(R, 0, 0);                                  /* Eq. 28 */
        if (colour) ref_colour_normals(R);
        ref_velocity(R);                                   /* v_i, contact */
        for (int64_t p = 0; p < n; p++) {
            ref_gradient(R, p, R->gv, L);
            ref_force(R, p, ref_constitutive(R, p, L));    /* Eqs. 20-27, then Eq. 14 */
        }
        ref_grid_update(R);                                /* Eq. 29, contact */
        ref_g2p(R, 0);                                     /* Eq. 30 */
        break;
    case MPM_USL:
        ref_p2g(R, 1, 0);                                  /* Eqs. 28, 14 */
        if (colour) ref_colour_normals(R);
        ref_grid_update(R);                                /* Eq. 29, contact */
        ref_g2p(R, 1);                                     /* Eq. 30, then Eqs. 20-27 */
        break;
    default: /* MUSL: the velocity gradient from the remapped updated velocities */
        ref_p2g(R, 1, 0);
        if (colour) ref_colour_normals(R);
        ref_grid_update(R);
        ref_g2p(R, 0);
        ref_p2g(R, 0, 1);                                  /* pi_i = sum N m_p v_p^{k+1} */
        ref_velocity(R);
        for (int64_t p = 0; p < n; p++) {
            ref_gradient(R, p, R->gv, L);
            ref_constitutive(R, p, L);
        }
        break;
    }
}

#undef REF_AT
#endif /* MPM_TEST_REFERENCE_STEP_H */
