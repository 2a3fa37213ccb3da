/* P2G and G2P are transposes: <P2G u, v> = <u, G2P v> to round-off, for
 * every interpolation, with random particle data u and nodal data v and a
 * deformed F at every particle (which moves the Gauss points).
 *
 * P2G is the library's own coloured, tiled scatter (mpm_sim_map, read back
 * with mpm_sim_grid_field): the nodal mass sum N m, momentum sum N m v and
 * internal force -sum V sigma . grad N.  G2P is the gather with the
 * library's weights and gradients (mpm_interp_weights): sum N v_i and the
 * velocity gradient sum v_i (x) grad N, paired with V sigma.  The weights
 * themselves are checked first against the shape functions written from
 * their formulas in reference_step.h.  On 1 and 2 threads (the scene has
 * more than the 4096 particles below which the library runs serially). */
#include "check.h"
#include "reference_step.h"

#include <float.h>
#include <stdio.h>
#include <string.h>

#define NP 4500

static double urand(unsigned *s)
{
    *s = *s * 1103515245u + 12345u;
    return ((*s >> 8) & 0xFFFFFF) / (double)0x1000000;
}

/* Random particles over the box (away from its sides by 3 cells), each with
 * a random F (det F > 0.5), half-sizes in [h/8, h/2], mass, velocity and
 * in-plane stress. */
static mpm_sim *random_scene(mpm_ctx *ctx, const mpm_grid_spec *g, int interp, int q, int threads)
{
    mpm_solver_spec v = {interp, q, MPM_USF, 1e-4, 0.0, {0.0, 0.0}, 0.0, 0.0, threads, 0.0, 0, MPM_TRANSFER_FLIP};
    mpm_sim *s = NULL;
    CHECK_OK(ctx, mpm_sim_alloc(ctx, g, &v, NP, 0, &s));
    if (!s) return NULL;
    int id;
    const double prm[2] = {1e6, 0.3};
    CHECK_OK(ctx, mpm_sim_add_material(ctx, s, MPM_MAT_ELASTIC, prm, 2, &id));
    double *pos, *vel, *mass, *vol, *half, *F, *sig;
    int64_t nc, st;
    int dt;
    mpm_sim_field(NULL, s, MPM_FIELD_POS, (void **)&pos, &nc, &st, &dt);
    mpm_sim_field(NULL, s, MPM_FIELD_VEL, (void **)&vel, &nc, &st, &dt);
    mpm_sim_field(NULL, s, MPM_FIELD_MASS, (void **)&mass, &nc, &st, &dt);
    mpm_sim_field(NULL, s, MPM_FIELD_VOL0, (void **)&vol, &nc, &st, &dt);
    mpm_sim_field(NULL, s, MPM_FIELD_HALF0, (void **)&half, &nc, &st, &dt);
    mpm_sim_field(NULL, s, MPM_FIELD_F, (void **)&F, &nc, &st, &dt);
    mpm_sim_field(NULL, s, MPM_FIELD_STRESS, (void **)&sig, &nc, &st, &dt);
    unsigned seed = 2024u;
    const double h = g->h, Lx = (double)g->nx * h, Ly = (double)g->ny * h;
    for (int64_t p = 0; p < NP; p++) {
        pos[p] = 3.0 * h + (Lx - 6.0 * h) * urand(&seed);
        pos[NP + p] = 3.0 * h + (Ly - 6.0 * h) * urand(&seed);
        half[p] = h * (0.125 + 0.375 * urand(&seed));
        half[NP + p] = h * (0.125 + 0.375 * urand(&seed));
        vol[p] = 4.0 * half[p] * half[NP + p];
        mass[p] = 1000.0 * vol[p] * (0.5 + urand(&seed));
        for (int c = 0; c < 2; c++) vel[c * NP + p] = 2.0 * urand(&seed) - 1.0;
        do {
            F[p] = 1.0 + 0.3 * (2.0 * urand(&seed) - 1.0);
            F[NP + p] = 0.3 * (2.0 * urand(&seed) - 1.0);
            F[2 * NP + p] = 0.3 * (2.0 * urand(&seed) - 1.0);
            F[3 * NP + p] = 1.0 + 0.3 * (2.0 * urand(&seed) - 1.0);
        } while (F[p] * F[3 * NP + p] - F[NP + p] * F[2 * NP + p] < 0.5);
        for (int c = 0; c < 4; c++) sig[c * NP + p] = 1e3 * (2.0 * urand(&seed) - 1.0);
    }
    return s;
}

/* The library's weights (merged by node) against the reference's: largest
 * difference of N and of h grad N over the particles. */
static void weights_check(mpm_ctx *ctx, mpm_sim *s, const mpm_grid_spec *g, int interp, int q,
                          const int64_t *ni, const int64_t *nj, const double *w, const double *gx,
                          const double *gy, int64_t K)
{
    ref_sim R;
    const ref_material mat = {MPM_MAT_ELASTIC, 1e6, 0.3, 0.0, 0.0, 0.0};
    ref_init(&R, ctx, s, &mat, 1, 0, 0, 0.0);
    double *acc = calloc(3 * (size_t)R.NN, sizeof(double));
    double ew = 0.0, eg = 0.0;
    for (int64_t p = 0; p < NP; p++) {
        ref_stencil(&R, p);
        for (int64_t k = 0; k < K; k++) {
            const int64_t nd = (nj[p * K + k] + R.pad) * R.NX + ni[p * K + k] + R.pad;
            acc[3 * nd] += w[p * K + k];
            acc[3 * nd + 1] += gx[p * K + k];
            acc[3 * nd + 2] += gy[p * K + k];
        }
        for (int k = 0; k < R.ne[p]; k++) {
            const int64_t nd = R.sn[p * REF_MAXK + k];
            acc[3 * nd] -= R.sw[p * REF_MAXK + k];
            acc[3 * nd + 1] -= R.sgx[p * REF_MAXK + k];
            acc[3 * nd + 2] -= R.sgy[p * REF_MAXK + k];
        }
        /* read and reset the nodes of both stencils */
        for (int pass = 0; pass < 2; pass++) {
            const int64_t m = pass ? R.ne[p] : K;
            for (int64_t k = 0; k < m; k++) {
                const int64_t nd = pass ? R.sn[p * REF_MAXK + k]
                                        : (nj[p * K + k] + R.pad) * R.NX + ni[p * K + k] + R.pad;
                ew = fmax(ew, fabs(acc[3 * nd]));
                eg = fmax(eg, g->h * fmax(fabs(acc[3 * nd + 1]), fabs(acc[3 * nd + 2])));
                acc[3 * nd] = acc[3 * nd + 1] = acc[3 * nd + 2] = 0.0;
            }
        }
    }
    /* Both compute the position within its cell from x / h (the library
     * as (x - x0) / h minus its floor, the formulas as (x - x_i) / h), whose
     * round-off grows with the distance from the origin in cells: a
     * tolerance of 8 eps max(nx, ny) on N; uGIMP's gradient divides by the
     * domain width 2 l >= h / 4, so 4 times that on h grad N. */
    const double tol = 8.0 * DBL_EPSILON * (double)(g->nx > g->ny ? g->nx : g->ny);
    CHECK(ew < tol && eg < 4.0 * tol, "interp %d/%d: library weights differ from the formulas: N by %.3g, "
          "h grad N by %.3g (tolerance %.3g, %.3g)", interp, q, ew, eg, tol, 4.0 * tol);
    printf("interp %d/%d: weights against the formulas: N %.2g, h grad N %.2g; ", interp, q, ew, eg);
    free(acc);
    ref_free(&R);
}

static void transpose(mpm_ctx *ctx, int interp, int q)
{
    const mpm_grid_spec g = {{0.0, 0.0}, 0.05, 64, 48, {0, 0, 0, 0}, {0, 0, 0, 0}};
    const int64_t K = mpm_interp_entries(interp, q);
    int64_t *ni = malloc((size_t)(NP * K) * sizeof(int64_t)), *nj = malloc((size_t)(NP * K) * sizeof(int64_t));
    double *w = malloc((size_t)(NP * K) * sizeof(double)), *gx = malloc((size_t)(NP * K) * sizeof(double));
    double *gy = malloc((size_t)(NP * K) * sizeof(double));
    for (int threads = 1; threads <= 2; threads++) {
        mpm_sim *s = random_scene(ctx, &g, interp, q, threads);
        if (!s) break;
        double *pos, *vel, *mass, *vol, *half, *F, *sig;
        int64_t nc, st;
        int dt;
        mpm_sim_field(NULL, s, MPM_FIELD_POS, (void **)&pos, &nc, &st, &dt);
        mpm_sim_field(NULL, s, MPM_FIELD_VEL, (void **)&vel, &nc, &st, &dt);
        mpm_sim_field(NULL, s, MPM_FIELD_MASS, (void **)&mass, &nc, &st, &dt);
        mpm_sim_field(NULL, s, MPM_FIELD_VOL0, (void **)&vol, &nc, &st, &dt);
        mpm_sim_field(NULL, s, MPM_FIELD_HALF0, (void **)&half, &nc, &st, &dt);
        mpm_sim_field(NULL, s, MPM_FIELD_F, (void **)&F, &nc, &st, &dt);
        mpm_sim_field(NULL, s, MPM_FIELD_STRESS, (void **)&sig, &nc, &st, &dt);
        CHECK_OK(ctx, mpm_interp_weights(ctx, &g, interp, q, NP, pos, half, F, ni, nj, w, gx, gy));
        if (threads == 1) weights_check(ctx, s, &g, interp, q, ni, nj, w, gx, gy, K);
        CHECK_OK(ctx, mpm_sim_map(ctx, s));
        double *gm, *gp, *gf;
        int64_t ncomp, stride, nxn, nyn, pad;
        CHECK_OK(ctx, mpm_sim_grid_field(NULL, s, MPM_GRID_MASS, &gm, &ncomp, &stride, &nxn, &nyn, &pad));
        const size_t N = (size_t)stride;
        /* copies: each grid field view is refreshed by the next call */
        double *nm = malloc(N * sizeof(double)), *np_ = malloc(2 * N * sizeof(double)), *nf = malloc(2 * N * sizeof(double));
        memcpy(nm, gm, N * sizeof(double));
        CHECK_OK(ctx, mpm_sim_grid_field(NULL, s, MPM_GRID_MOMENTUM, &gp, &ncomp, &stride, &nxn, &nyn, &pad));
        memcpy(np_, gp, 2 * N * sizeof(double));
        CHECK_OK(ctx, mpm_sim_grid_field(NULL, s, MPM_GRID_FINT, &gf, &ncomp, &stride, &nxn, &nyn, &pad));
        memcpy(nf, gf, 2 * N * sizeof(double));
        /* random nodal data v: a scalar and a vector */
        double *vs = malloc(N * sizeof(double)), *vv = malloc(2 * N * sizeof(double));
        unsigned seed = 77u;
        for (size_t i = 0; i < N; i++) vs[i] = 2.0 * urand(&seed) - 1.0;
        for (size_t i = 0; i < 2 * N; i++) vv[i] = 2.0 * urand(&seed) - 1.0;
        /* <P2G u, v> over the nodes and <u, G2P v> over the particles, with
         * the sums of |terms| as the round-off scale */
        double lhs[3] = {0, 0, 0}, rhs[3] = {0, 0, 0}, abs_l[3] = {0, 0, 0}, abs_r[3] = {0, 0, 0};
        for (size_t i = 0; i < N; i++) {
            const double t[3] = {nm[i] * vs[i], np_[i] * vv[i] + np_[N + i] * vv[N + i],
                                 nf[i] * vv[i] + nf[N + i] * vv[N + i]};
            for (int c = 0; c < 3; c++) {
                lhs[c] += t[c];
                abs_l[c] += fabs(t[c]);
            }
        }
        for (int64_t p = 0; p < NP; p++) {
            double s0 = 0.0, v0[2] = {0.0, 0.0}, L[4] = {0.0, 0.0, 0.0, 0.0};
            for (int64_t k = 0; k < K; k++) {
                const size_t nd = (size_t)((nj[p * K + k] + pad) * nxn + ni[p * K + k] + pad);
                s0 += w[p * K + k] * vs[nd];
                for (int c = 0; c < 2; c++) {
                    v0[c] += w[p * K + k] * vv[c * N + nd];
                    L[2 * c] += vv[c * N + nd] * gx[p * K + k];
                    L[2 * c + 1] += vv[c * N + nd] * gy[p * K + k];
                }
            }
            const double V = (F[p] * F[3 * NP + p] - F[NP + p] * F[2 * NP + p]) * vol[p];
            const double sxx = sig[p], syy = sig[NP + p], sxy = sig[3 * NP + p];
            const double t[3] = {mass[p] * s0, mass[p] * (vel[p] * v0[0] + vel[NP + p] * v0[1]),
                                 -V * (sxx * L[0] + sxy * (L[1] + L[2]) + syy * L[3])};
            for (int c = 0; c < 3; c++) {
                rhs[c] += t[c];
                abs_r[c] += fabs(t[c]);
            }
        }
        const char *what[3] = {"mass", "momentum", "internal force"};
        for (int c = 0; c < 3; c++) {
            const double e = fabs(lhs[c] - rhs[c]) / fmax(abs_l[c], abs_r[c]);
            CHECK(e < 1e-14, "interp %d/%d, %d thread(s), %s: <P2G u, v> = %.17g, <u, G2P v> = %.17g "
                  "(relative to the sum of |terms|: %.3g)", interp, q, threads, what[c], lhs[c], rhs[c], e);
            printf("%s%s %.2g", c ? ", " : (threads == 1 ? "transpose, 1 thread: " : "; 2 threads: "), what[c], e);
        }
        free(nm);
        free(np_);
        free(nf);
        free(vs);
        free(vv);
        mpm_sim_free(s);
    }
    printf("\n");
    free(ni);
    free(nj);
    free(w);
    free(gx);
    free(gy);
}

int main(void)
{
    mpm_ctx *ctx;
    mpm_ctx_alloc(&ctx);
    transpose(ctx, MPM_INTERP_MPM, 0);
    transpose(ctx, MPM_INTERP_UGIMP, 0);
    for (int q = 1; q <= 4; q++) transpose(ctx, MPM_INTERP_GAUSS, q);
    transpose(ctx, MPM_INTERP_BSPLINE2, 0);
    transpose(ctx, MPM_INTERP_BSPLINE3, 0);
    transpose(ctx, MPM_INTERP_CPDI, 0);
    mpm_ctx_free(ctx);
    return check_report("t8_transpose");
}
