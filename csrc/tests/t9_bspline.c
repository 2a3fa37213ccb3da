/* Quadratic and cubic B-splines (interp.h, bspline_block): at random
 * positions over the whole box, the cells next to its sides included (where
 * the stencil reaches the padding nodes), and on node lines,
 *   - partition of unity, sum N_i = 1, and zero gradient sum, sum dN_i = 0;
 *   - linear fields reproduced, sum N_i x_i = x (and the bilinear x y);
 *   - gradient consistency, sum dN_i/dx x_i = 1, sum dN_i/dy x_i = 0;
 *   - gradients against central differences of the weights;
 *   - the stencil shape (3 x 3, 4 x 4 nodes, within home - 1 .. home + 2);
 * and misuse refused. */
#include "check.h"

#include <float.h>
#include <string.h>

#define NP 2000

static double urand(unsigned *s)
{
    *s = *s * 1103515245u + 12345u;
    return ((*s >> 8) & 0xFFFFFF) / (double)0x1000000;
}

static const mpm_grid_spec G = {{-0.35, 1.2}, 0.1, 12, 9, {0, 0, 0, 0}, {0, 0, 0, 0}};

/* Weights of n particles; arrays of n * K allocated here. */
typedef struct {
    int64_t K, *ni, *nj;
    double *w, *gx, *gy;
} stencils;

static void stencils_free(stencils *S)
{
    free(S->ni);
    free(S->nj);
    free(S->w);
    free(S->gx);
    free(S->gy);
}

static int weights(mpm_ctx *ctx, int interp, int64_t n, const double *pos, stencils *S)
{
    S->K = mpm_interp_entries(interp, 0);
    const size_t m = (size_t)(n * S->K);
    S->ni = malloc(m * sizeof(int64_t));
    S->nj = malloc(m * sizeof(int64_t));
    S->w = malloc(m * sizeof(double));
    S->gx = malloc(m * sizeof(double));
    S->gy = malloc(m * sizeof(double));
    double *half = malloc(2 * (size_t)n * sizeof(double));
    for (int64_t k = 0; k < 2 * n; k++) half[k] = 0.25 * G.h;
    const mpm_status st =
        mpm_interp_weights(ctx, &G, interp, 0, n, pos, half, NULL, S->ni, S->nj, S->w, S->gx, S->gy);
    free(half);
    return st;
}

/* Positions: uniform over the box, a tenth of them on node lines or on the
 * lower sides (x = x0 or y = y0 exactly), the rest anywhere. */
static void positions(double *pos)
{
    unsigned seed = 99u;
    const double Lx = (double)G.nx * G.h, Ly = (double)G.ny * G.h;
    for (int p = 0; p < NP; p++) {
        double u = urand(&seed), v = urand(&seed);
        if (p % 10 == 1) u = floor(u * (double)G.nx) / (double)G.nx;
        if (p % 10 == 2) v = floor(v * (double)G.ny) / (double)G.ny;
        if (p == 3) u = v = 0.0;
        pos[p] = G.origin[0] + Lx * u;
        pos[NP + p] = G.origin[1] + Ly * v;
    }
}

static void moments(mpm_ctx *ctx, int interp, const char *name)
{
    double pos[2 * NP];
    positions(pos);
    stencils S;
    CHECK_OK(ctx, weights(ctx, interp, NP, pos, &S));
    const int64_t K = S.K, W = interp == MPM_INTERP_BSPLINE2 ? 3 : 4;
    double e_pu = 0, e_g = 0, e_lin = 0, e_bil = 0, e_glin = 0;
    int shape_ok = 1;
    for (int p = 0; p < NP; p++) {
        const double x = pos[p], y = pos[NP + p];
        /* the home cell as the library rounds it (times 1 / h) */
        const int64_t hi = (int64_t)floor((x - G.origin[0]) * (1.0 / G.h));
        const int64_t hj = (int64_t)floor((y - G.origin[1]) * (1.0 / G.h));
        double s = 0, sx = 0, sy = 0, sxy = 0, gx = 0, gy = 0, gxx = 0, gxy = 0, gyx = 0, gyy = 0;
        for (int64_t k = 0; k < K; k++) {
            const int64_t e = p * K + k;
            const double xi = S.ni[e] * G.h + G.origin[0] - x, yi = S.nj[e] * G.h + G.origin[1] - y;
            /* positions relative to the particle: the sums are then free of
             * the cancellation of the box coordinates */
            s += S.w[e];
            sx += S.w[e] * xi;
            sy += S.w[e] * yi;
            sxy += S.w[e] * xi * yi;
            gx += S.gx[e];
            gy += S.gy[e];
            gxx += S.gx[e] * xi;
            gxy += S.gx[e] * yi;
            gyx += S.gy[e] * xi;
            gyy += S.gy[e] * yi;
            /* a W x W block: entry k at (k % W, k / W) from the first */
            shape_ok &= S.ni[e] == S.ni[p * K] + k % W && S.nj[e] == S.nj[p * K] + k / W &&
                        S.ni[e] >= hi - 1 && S.ni[e] <= hi + 2 && S.nj[e] >= hj - 1 &&
                        S.nj[e] <= hj + 2;
        }
        e_pu = fmax(e_pu, fabs(s - 1.0));
        e_lin = fmax(e_lin, fmax(fabs(sx), fabs(sy)) / G.h);
        e_bil = fmax(e_bil, fabs(sxy) / (G.h * G.h));
        e_g = fmax(e_g, fmax(fabs(gx), fabs(gy)) * G.h);
        e_glin = fmax(e_glin, fmax(fmax(fabs(gxx - 1.0), fabs(gyy - 1.0)), fmax(fabs(gxy), fabs(gyx))));
    }
    /* each sum has K terms of size <= 1 (weights) or 1/h (gradients): a few
     * K eps */
    const double tol = 4.0 * (double)K * DBL_EPSILON;
    CHECK(shape_ok, "%s: a stencil is not a %lld x %lld block within home - 1 .. home + 2", name,
          (long long)W, (long long)W);
    CHECK(e_pu < tol && e_g < tol, "%s: sum N - 1 = %.3g, h sum dN = %.3g (tolerance %.3g)", name,
          e_pu, e_g, tol);
    CHECK(e_lin < tol && e_bil < tol,
          "%s: sum N (x_i - x) / h = %.3g, sum N (x_i - x)(y_i - y) / h^2 = %.3g (tolerance %.3g)",
          name, e_lin, e_bil, tol);
    CHECK(e_glin < tol, "%s: sum dN (x_i - x) - I = %.3g (tolerance %.3g)", name, e_glin, tol);
    printf("%s: sum N - 1 %.2g, h sum dN %.2g, linear %.2g, bilinear %.2g, sum dN x - I %.2g; ",
           name, e_pu, e_g, e_lin, e_bil, e_glin);
    stencils_free(&S);
}

/* Largest difference between h grad N and the central difference of N over
 * +-delta, node by node (the two stencils may cover different nodes). */
static void finite_differences(mpm_ctx *ctx, int interp, const char *name)
{
    enum { NQ = 400 };
    const double delta = 1e-6 * G.h;
    double pos[2 * NQ], shifted[4][2 * NQ];
    double all[2 * NP];
    positions(all);
    /* away from the box sides by delta, so that the shifts stay inside */
    for (int p = 0; p < NQ; p++) {
        pos[p] = fmax(all[p], G.origin[0] + 2.0 * delta);
        pos[NQ + p] = fmax(all[NP + p], G.origin[1] + 2.0 * delta);
    }
    for (int d = 0; d < 4; d++) {
        memcpy(shifted[d], pos, sizeof pos);
        const int c = d / 2;
        for (int p = 0; p < NQ; p++) shifted[d][c * NQ + p] += (d % 2 ? -delta : delta);
    }
    stencils S, Sd[4];
    CHECK_OK(ctx, weights(ctx, interp, NQ, pos, &S));
    for (int d = 0; d < 4; d++) CHECK_OK(ctx, weights(ctx, interp, NQ, shifted[d], &Sd[d]));
    const int64_t K = S.K, NX = G.nx + 7, NY = G.ny + 7; /* nodes -3 .. n + 3 */
    double *acc = calloc(2 * (size_t)(NX * NY), sizeof(double));
    double err = 0.0;
    for (int p = 0; p < NQ; p++) {
        /* acc = h grad N - h (N(x + delta) - N(x - delta)) / (2 delta) */
        for (int64_t k = 0; k < K; k++) {
            const int64_t e = p * K + k, nd = (S.nj[e] + 3) * NX + S.ni[e] + 3;
            acc[2 * nd] += G.h * S.gx[e];
            acc[2 * nd + 1] += G.h * S.gy[e];
        }
        for (int d = 0; d < 4; d++)
            for (int64_t k = 0; k < K; k++) {
                const int64_t e = p * K + k, nd = (Sd[d].nj[e] + 3) * NX + Sd[d].ni[e] + 3;
                acc[2 * nd + d / 2] -= (d % 2 ? -1.0 : 1.0) * G.h * Sd[d].w[e] / (2.0 * delta);
            }
        for (int d = -1; d < 4; d++) {
            const stencils *T = d < 0 ? &S : &Sd[d];
            for (int64_t k = 0; k < K; k++) {
                const int64_t e = p * K + k, nd = (T->nj[e] + 3) * NX + T->ni[e] + 3;
                err = fmax(err, fmax(fabs(acc[2 * nd]), fabs(acc[2 * nd + 1])));
                acc[2 * nd] = acc[2 * nd + 1] = 0.0;
            }
        }
    }
    /* central differences of a function with Lipschitz derivative L: error
     * <= L delta / 2 (L h^2 = 2 for both splines, the quadratic's N'' being
     * -2 and 1 per cell^2), so h |error| <= delta / h; round-off of the
     * weights (~1e-16) over 2 delta / h adds ~1e-10 */
    const double tol = delta / G.h + 1e-9;
    CHECK(err < tol, "%s: h grad N differs from the central differences by %.3g (tolerance %.3g)",
          name, err, tol);
    printf("h grad N against central differences %.2g\n", err);
    free(acc);
    stencils_free(&S);
    for (int d = 0; d < 4; d++) stencils_free(&Sd[d]);
}

static void misuse(mpm_ctx *ctx)
{
    CHECK(mpm_interp_entries(MPM_INTERP_BSPLINE2, 0) == 9 &&
              mpm_interp_entries(MPM_INTERP_BSPLINE3, 0) == 16 &&
              mpm_interp_entries(MPM_INTERP_CPDI + 1, 0) == -1,
          "entries: bspline2 %lld, bspline3 %lld, unknown scheme %lld", (long long)mpm_interp_entries(3, 0),
          (long long)mpm_interp_entries(4, 0), (long long)mpm_interp_entries(MPM_INTERP_CPDI + 1, 0));
    double pos[2] = {0.1, 1.5}, half[2] = {0.025, 0.025}, w[16], gx[16], gy[16];
    int64_t ni[16], nj[16];
    CHECK(mpm_interp_weights(ctx, &G, MPM_INTERP_CPDI + 1, 0, 1, pos, half, NULL, ni, nj, w, gx, gy) ==
              MPM_EINVAL,
          "an unknown interpolation not refused");
    /* beyond the padding (two cells outside the box): refused, not read out of bounds */
    const double far[2][2] = {{G.origin[0] - 1.5 * G.h, 1.5}, {0.1, G.origin[1] + (G.ny + 2.2) * G.h}};
    for (int k = 0; k < 2; k++)
        for (int interp = MPM_INTERP_BSPLINE2; interp <= MPM_INTERP_BSPLINE3; interp++) {
            double q[2] = {far[k][0], far[k][1]};
            CHECK(mpm_interp_weights(ctx, &G, interp, 0, 1, q, half, NULL, ni, nj, w, gx, gy) == MPM_EBOUNDS,
                  "interp %d: a particle at (%g, %g) outside the padded grid not reported", interp, q[0], q[1]);
        }
    /* an unknown scheme is refused, the message listing the known ones */
    mpm_solver_spec v = {MPM_INTERP_CPDI + 1, 0, MPM_USF, 1e-3, 0.0, {0.0, 0.0}, 0.0, 1e-3, 0, 0.0, 0, MPM_TRANSFER_FLIP};
    mpm_sim *s = NULL;
    CHECK(mpm_sim_alloc(ctx, &G, &v, 4, 0, &s) == MPM_EINVAL && s == NULL,
          "solver with an unknown interpolation not refused");
    CHECK(strstr(mpm_ctx_errmsg(ctx), "bspline3") != NULL, "message does not list the schemes: %s",
          mpm_ctx_errmsg(ctx));
}

int main(void)
{
    mpm_ctx *ctx;
    mpm_ctx_alloc(&ctx);
    moments(ctx, MPM_INTERP_BSPLINE2, "bspline2");
    finite_differences(ctx, MPM_INTERP_BSPLINE2, "bspline2");
    moments(ctx, MPM_INTERP_BSPLINE3, "bspline3");
    finite_differences(ctx, MPM_INTERP_BSPLINE3, "bspline3");
    misuse(ctx);
    mpm_ctx_free(ctx);
    return check_report("t9_bspline");
}
