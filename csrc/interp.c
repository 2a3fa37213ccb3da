/* Interpolation schemes: the stencil (nodes, weights N_ip and gradients
 * dN_ip/dx) of one particle, as K entries.  A scheme stores them either as
 * tensor-product blocks (W x W nodes, N = Sx Sy: MPM one 2 x 2 block, uGIMP
 * and quadratic B-splines one 3 x 3, cubic B-splines one 4 x 4, Gauss one
 * 2 x 2 block per point) or as general entries (node,
 * N, dN/dx, dN/dy each; for schemes that do not factor, such as an exact
 * integration over the deformed domain).  Entries of one node are not
 * merged, so the integrator never needs to know which scheme made them.  A
 * new scheme adds a case here (mpm_interp_setup, mpm_interp_fill) only. */
#include "interp.h"

#include <gsl/gsl_integration.h>
#include <math.h>

int64_t mpm_interp_entries(int interp, int gauss_n)
{
    switch (interp) {
    case MPM_INTERP_MPM: return 4;
    case MPM_INTERP_UGIMP: return 9;
    case MPM_INTERP_BSPLINE2: return 9;
    case MPM_INTERP_BSPLINE3: return 16;
    case MPM_INTERP_CPDI: return 16; /* the 2 x 2 hats of each of the four corners */
    case MPM_INTERP_GAUSS:
        return (gauss_n >= 1 && gauss_n <= MPM_MAX_GAUSS) ? 4 * gauss_n * gauss_n : -1;
    default: return -1;
    }
}

mpm_status mpm_interp_setup(mpm_ctx *ctx, mpm_interp_def *d, int interp, int gauss_n)
{
    MPM_CHECK(ctx, interp >= MPM_INTERP_MPM && interp <= MPM_INTERP_CPDI, MPM_EINVAL,
              "interpolation %d is not one of mpm (0), ugimp (1), gauss (2), bspline2 (3), "
              "bspline3 (4), cpdi (5)", interp);
    if (interp == MPM_INTERP_GAUSS)
        MPM_CHECK(ctx, gauss_n >= 1 && gauss_n <= MPM_MAX_GAUSS, MPM_EINVAL,
                  "gauss_n = %d: the Gauss scheme takes 1 to %d points per direction",
                  gauss_n, MPM_MAX_GAUSS);
    d->interp = interp;
    d->gauss_n = interp == MPM_INTERP_GAUSS ? gauss_n : 0;
    d->K = mpm_interp_entries(interp, gauss_n);
    d->ngp = 0;
    /* tensor-product blocks: MPM one 2 x 2 block, uGIMP and quadratic
     * B-splines one 3 x 3, cubic B-splines one 4 x 4, Gauss one 2 x 2 block
     * (the hats of the point's cell) per point; CPDI general entries (its
     * gradients are corner values times corner vectors, not products) */
    d->tp = interp == MPM_INTERP_UGIMP || interp == MPM_INTERP_BSPLINE2 ? 3
            : interp == MPM_INTERP_BSPLINE3                           ? 4
            : interp == MPM_INTERP_CPDI                               ? 0
                                                                      : 2;
    d->nb = interp == MPM_INTERP_GAUSS ? gauss_n * gauss_n : 1;
    d->ni = d->tp ? d->nb : d->K;
    d->nd = d->tp ? MPM_TP_VALS(d->tp) * d->nb : 3 * d->K;
    d->gp_w[0] = 1.0; /* MPM: one block of weight 1 (Gauss overwrites) */
    if (interp == MPM_INTERP_MPM) {
        d->reach_lo = 0;  /* nodes home .. home + 1 (+ 1 where rounding puts x on the next cell) */
        d->reach_hi = 2;
    } else if (interp == MPM_INTERP_UGIMP) {
        d->reach_lo = 2;  /* nodes home - 1 .. home + 2 (domain width <= h), +1 for rounding */
        d->reach_hi = 3;
    } else if (interp == MPM_INTERP_BSPLINE2 || interp == MPM_INTERP_BSPLINE3) {
        d->reach_lo = 1;  /* nodes home - 1 .. home + 2, placed from the home node (interp.h) */
        d->reach_hi = 2;
    } else if (interp == MPM_INTERP_CPDI) {
        d->reach_lo = d->reach_hi = -1; /* the corners' cells: measured each step */
    } else {
        /* depends on F: measured each step; one point sits at the particle
         * and reaches as MPM does */
        d->reach_lo = gauss_n == 1 ? 0 : -1;
        d->reach_hi = gauss_n == 1 ? 2 : -1;
        /* Gauss-Legendre points and weights on [-1, 1] (GSL); weights
         * normalised to sum to one over the n x n points (seed Eq. 16). */
        gsl_integration_glfixed_table *t = gsl_integration_glfixed_table_alloc((size_t)gauss_n);
        if (!t) return MPM_FAIL(ctx, MPM_ENOMEM, -1, -1, "GSL Gauss table allocation failed");
        double xi[MPM_MAX_GAUSS], wi[MPM_MAX_GAUSS];
        for (int a = 0; a < gauss_n; a++)
            gsl_integration_glfixed_point(-1.0, 1.0, (size_t)a, &xi[a], &wi[a], t);
        gsl_integration_glfixed_table_free(t);
        for (int b = 0; b < gauss_n; b++)
            for (int a = 0; a < gauss_n; a++) {
                d->gp_x[d->ngp] = xi[a];
                d->gp_y[d->ngp] = xi[b];
                d->gp_w[d->ngp] = 0.25 * wi[a] * wi[b];
                d->ngp++;
            }
    }
    return MPM_OK;
}

mpm_status mpm_interp_weights(mpm_ctx *ctx, const mpm_grid_spec *grid, int interp,
                              int gauss_n, int64_t n, const double *pos,
                              const double *half, const double *F,
                              int64_t *node_i, int64_t *node_j, double *w,
                              double *gx, double *gy)
{
    MPM_CHECK(ctx, n >= 0, MPM_EINVAL, "particle count %lld is negative", (long long)n);
    MPM_CHECK(ctx, pos && half && node_i && node_j && w && gx && gy, MPM_EINVAL,
              "NULL array passed to mpm_interp_weights");
    mpm_interp_def d;
    MPM_TRY(mpm_interp_setup(ctx, &d, interp, gauss_n));
    mpm_grid g;
    MPM_TRY(mpm_grid_init(ctx, &g, grid));
    const int64_t K = d.K;
    int32_t nd[4 * MPM_MAX_GAUSS * MPM_MAX_GAUSS];
    double buf[3 * 4 * MPM_MAX_GAUSS * MPM_MAX_GAUSS];
    mpm_status st = MPM_OK;
    for (int64_t p = 0; p < n; p++) {
        const double x = pos[p], y = pos[n + p];
        const double Fp[4] = {F ? F[p] : 1.0, F ? F[n + p] : 0.0, F ? F[2 * n + p] : 0.0,
                              F ? F[3 * n + p] : 1.0};
        if (interp == MPM_INTERP_UGIMP &&
            !(half[p] > 0.0 && half[p] <= 0.5 * g.h && half[n + p] > 0.0 &&
              half[n + p] <= 0.5 * g.h)) {
            st = MPM_FAIL(ctx, MPM_EINVAL, -1, p,
                          "uGIMP needs half-sizes in (0, h/2]: particle %lld has (%g, %g), h = %g",
                          (long long)p, half[p], half[n + p], g.h);
            break;
        }
        const double fx = floor((x - g.ox) * g.inv_h), fy = floor((y - g.oy) * g.inv_h);
        int reach[4] = {0, 0, 0, 0};
        if (!isfinite(fx) || !isfinite(fy) ||
            mpm_interp_fill(&d, &g, x, y, half[p], half[n + p], Fp, (int64_t)fx + MPM_PAD,
                            (int64_t)fy + MPM_PAD, nd, buf, reach)) {
            st = MPM_FAIL(ctx, MPM_EBOUNDS, -1, p,
                          "particle %lld at (%g, %g): its stencil leaves the padded grid",
                          (long long)p, x, y);
            break;
        }
        for (int64_t k = 0; k < K; k++) {
            int64_t node;
            double wk, gxk, gyk;
            if (d.tp) {
                /* expand the tensor products in the integrator's entry order,
                 * with the factors of MPM_TP_BLOCK */
                const int W = d.tp, bl = (int)(k / (W * W)), e = (int)(k % (W * W));
                const int a = e % W, b = e / W;
                const double *t = buf + MPM_TP_VALS(W) * bl;
                const double ihw = g.inv_h * d.gp_w[W == 2 ? bl : 0];
                const double dSx[2] = {-g.inv_h, g.inv_h}, dSy[2] = {-ihw, ihw};
                const double Sx = t[a], Sy = W == 2 ? t[2 + b] : t[2 * W + b];
                node = nd[bl] + (int64_t)b * g.nxn + a;
                wk = Sx * Sy;
                gxk = (W == 2 ? dSx[a] : t[W + a]) * Sy;
                gyk = Sx * (W == 2 ? dSy[b] : t[3 * W + b]);
            } else {
                node = nd[k];
                wk = buf[k];
                gxk = buf[K + k];
                gyk = buf[2 * K + k];
            }
            node_i[p * K + k] = node % g.nxn - MPM_PAD;
            node_j[p * K + k] = node / g.nxn - MPM_PAD;
            w[p * K + k] = wk;
            gx[p * K + k] = gxk;
            gy[p * K + k] = gyk;
        }
    }
    mpm_grid_release(&g);
    return st;
}
