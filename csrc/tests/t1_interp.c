/* Interpolation: partition of unity and linear completeness, zero gradient
 * sum, Gauss n = 1 identical to MPM, Gauss -> uGIMP as n grows. */
#include "check.h"

#include <string.h>

#define NP 37

static void moments(int interp, int q, double stretch, double *e_pu, double *e_lin,
                    double *e_g, double *e_glin)
{
    mpm_ctx *ctx;
    mpm_ctx_alloc(&ctx);
    mpm_grid_spec g = {{0.0, 0.0}, 0.1, 10, 10, {0, 0, 0, 0}, {0, 0, 0, 0}};
    double pos[2 * NP], half[2 * NP], F[4 * NP];
    for (int p = 0; p < NP; p++) {
        pos[p] = 0.3 + 0.4 * p / (NP - 1.0) + 1e-3;
        pos[NP + p] = 0.47 + 0.1 * p / (NP - 1.0);
        half[p] = half[NP + p] = 0.025;
        F[p] = stretch;
        F[NP + p] = 0.05 * (stretch - 1.0);
        F[2 * NP + p] = 0.0;
        F[3 * NP + p] = 1.0;
    }
    int64_t K = mpm_interp_entries(interp, q);
    int64_t *ni = malloc(sizeof(int64_t) * NP * K), *nj = malloc(sizeof(int64_t) * NP * K);
    double *w = malloc(sizeof(double) * NP * K), *gx = malloc(sizeof(double) * NP * K),
           *gy = malloc(sizeof(double) * NP * K);
    CHECK_OK(ctx, mpm_interp_weights(ctx, &g, interp, q, NP, pos, half, F, ni, nj, w, gx, gy));
    *e_pu = *e_lin = *e_g = *e_glin = 0.0;
    for (int p = 0; p < NP; p++) {
        double s = 0, sx = 0, sgx = 0, sgy = 0, sgxx = 0, sgyy = 0, sgxy = 0;
        for (int64_t k = 0; k < K; k++) {
            const double xi = ni[p * K + k] * g.h, yi = nj[p * K + k] * g.h;
            s += w[p * K + k];
            sx += w[p * K + k] * xi;
            sgx += gx[p * K + k];
            sgy += gy[p * K + k];
            sgxx += gx[p * K + k] * xi;
            sgyy += gy[p * K + k] * yi;
            sgxy += gx[p * K + k] * yi;
        }
        *e_pu = fmax(*e_pu, fabs(s - 1.0));
        *e_lin = fmax(*e_lin, fabs(sx - pos[p]));
        *e_g = fmax(*e_g, fmax(fabs(sgx), fabs(sgy)) * g.h);
        *e_glin = fmax(*e_glin, fmax(fmax(fabs(sgxx - 1.0), fabs(sgyy - 1.0)), fabs(sgxy)));
    }
    free(ni); free(nj); free(w); free(gx); free(gy);
    mpm_ctx_free(ctx);
}

int main(void)
{
    const int schemes[9][2] = {{MPM_INTERP_MPM, 0}, {MPM_INTERP_UGIMP, 0}, {MPM_INTERP_GAUSS, 1},
                               {MPM_INTERP_GAUSS, 2}, {MPM_INTERP_GAUSS, 3}, {MPM_INTERP_GAUSS, 4},
                               {MPM_INTERP_BSPLINE2, 0}, {MPM_INTERP_BSPLINE3, 0},
                               {MPM_INTERP_CPDI, 0}};
    for (int k = 0; k < 9; k++) {
        double a, b, c, d;
        moments(schemes[k][0], schemes[k][1], 1.0, &a, &b, &c, &d);
        CHECK(a < 1e-14 && b < 1e-14 && c < 1e-12 && d < 1e-12,
              "scheme %d/%d: sum N - 1 = %g, sum N x - x = %g, sum dN h = %g, sum dN x - I = %g",
              schemes[k][0], schemes[k][1], a, b, c, d);
        /* partition of unity holds for any F (every Gauss point's hats sum to 1) */
        moments(schemes[k][0], schemes[k][1], 1.13, &a, &b, &c, &d);
        CHECK(a < 1e-14 && c < 1e-12, "stretched scheme %d/%d: pu %g grad sum %g",
              schemes[k][0], schemes[k][1], a, c);
    }

    /* Gauss n = 1 reproduces MPM bit for bit; Gauss converges to uGIMP. */
    mpm_ctx *ctx;
    mpm_ctx_alloc(&ctx);
    mpm_grid_spec g = {{0.0, 0.0}, 0.1, 10, 10, {0, 0, 0, 0}, {0, 0, 0, 0}};
    double pos[2 * NP], half[2 * NP];
    for (int p = 0; p < NP; p++) {
        pos[p] = 0.2 + 0.1 * p / (NP - 1.0);
        pos[NP + p] = 0.31 + 0.05 * p / (NP - 1.0);
        half[p] = half[NP + p] = 0.025;
    }
    int64_t ni[NP * 64], nj[NP * 64], mi[NP * 64], mj[NP * 64];
    double w[NP * 64], gx[NP * 64], gy[NP * 64], v[NP * 64], vx[NP * 64], vy[NP * 64];
    CHECK_OK(ctx, mpm_interp_weights(ctx, &g, MPM_INTERP_MPM, 0, NP, pos, half, NULL, ni, nj, w, gx, gy));
    CHECK_OK(ctx, mpm_interp_weights(ctx, &g, MPM_INTERP_GAUSS, 1, NP, pos, half, NULL, mi, mj, v, vx, vy));
    CHECK(memcmp(w, v, sizeof(double) * NP * 4) == 0 && memcmp(gx, vx, sizeof(double) * NP * 4) == 0 &&
              memcmp(ni, mi, sizeof(int64_t) * NP * 4) == 0,
          "Gauss n = 1 differs from MPM");

    /* max |S_gauss - S_uGIMP| on the node grid falls with n */
    double prev = 1e9;
    for (int q = 1; q <= 4; q++) {
        double dmax = 0;
        CHECK_OK(ctx, mpm_interp_weights(ctx, &g, MPM_INTERP_UGIMP, 0, NP, pos, half, NULL, ni, nj, w, gx, gy));
        CHECK_OK(ctx, mpm_interp_weights(ctx, &g, MPM_INTERP_GAUSS, q, NP, pos, half, NULL, mi, mj, v, vx, vy));
        const int64_t K = 4 * q * q;
        for (int p = 0; p < NP; p++)
            for (int k = 0; k < 9; k++) {
                double sg = 0;
                for (int64_t e = 0; e < K; e++)
                    if (mi[p * K + e] == ni[p * 9 + k] && mj[p * K + e] == nj[p * 9 + k]) sg += v[p * K + e];
                dmax = fmax(dmax, fabs(sg - w[p * 9 + k]));
            }
        CHECK(dmax < prev, "Gauss n = %d: max |S - S_uGIMP| = %g did not fall (previous %g)", q, dmax, prev);
        printf("gauss %d: max |S_gauss - S_ugimp| = %.3e\n", q, dmax);
        prev = dmax;
    }

    /* misuse is reported, not crashed on */
    double bad_half[2 * NP];
    for (int p = 0; p < 2 * NP; p++) bad_half[p] = 0.2;
    CHECK(mpm_interp_weights(ctx, &g, MPM_INTERP_UGIMP, 0, NP, pos, bad_half, NULL, ni, nj, w, gx, gy) == MPM_EINVAL,
          "uGIMP with half-size > h/2 not refused");
    CHECK(mpm_interp_weights(ctx, &g, MPM_INTERP_GAUSS, 7, NP, pos, half, NULL, ni, nj, w, gx, gy) == MPM_EINVAL,
          "gauss_n = 7 not refused");
    pos[3] = -5.0;
    CHECK(mpm_interp_weights(ctx, &g, MPM_INTERP_MPM, 0, NP, pos, half, NULL, ni, nj, w, gx, gy) == MPM_EBOUNDS,
          "particle outside the grid not reported");
    mpm_ctx_free(ctx);
    return check_report("t1_interp");
}
