/* Interpolation kernels, inlined into the stencil loop of step.c and used
 * by mpm_interp_weights (interp.c). */
#ifndef MPM_INTERP_H
#define MPM_INTERP_H

#include "mpm_internal.h"

#include <math.h>

/* Bilinear hats of the cell holding (x, y), scaled by wt, as one 2 x 2
 * tensor-product block: lower-left node, and Sx[2], Sy[2] with the weight
 * in the y factors (the gradients are constants, MPM_TP_BLOCK).  Returns 1
 * if the cell's nodes are outside the padded grid; (*ci, *cj) is the cell
 * (padded indices).  With wt = 1 these are MPM's weights bit for bit. */
MPM_INLINE int hat_block(const mpm_grid *g, double x, double y, double wt, int32_t *node,
                         double *t, int64_t *ci, int64_t *cj)
{
    /* cell coordinates from the box origin, as the home cell's (step.c),
     * so that the compiler computes them once for MPM */
    const double u = (x - g->ox) * g->inv_h, v = (y - g->oy) * g->inv_h;
    const double fu = floor(u), fv = floor(v);
    if (!(fu >= -MPM_PAD && fu <= (double)(g->nxn - 2 - MPM_PAD) && fv >= -MPM_PAD &&
          fv <= (double)(g->nyn - 2 - MPM_PAD)))
        return 1;
    const double a = u - fu, b = v - fv;
    *ci = (int64_t)fu + MPM_PAD;
    *cj = (int64_t)fv + MPM_PAD;
    *node = (int32_t)(*cj * g->nxn + *ci);
    t[0] = 1.0 - a;
    t[1] = a;
    t[2] = (1.0 - b) * wt;
    t[3] = b * wt;
    return 0;
}

/* 1D uGIMP weights of the three nodes base, base + 1, base + 2 for a
 * particle domain [a, b] = [x - l, x + l] of width 2l <= h, where
 * xi = (a - x_base) / h lies in [0, 1) (Bardenhagen & Kober 2004; the
 * piecewise forms of REFERENCES.md Section 3 regrouped by cell).  If the
 * domain stays inside the first cell the weights are linear; if it straddles
 * node base + 1, the outer nodes get the quadratic overlaps and the middle
 * node the rest, so the weights sum to one exactly. */
MPM_INLINE void gimp3(double xi, double l, double ih, double S[3], double dS[3])
{
    /* one division: with l / h, 1 / h and the gradients' / h written out,
     * eight per particle took most of the stencil pass */
    const double r = l * ih;          /* half-size in cells, <= 1/2 */
    const double over = xi + 2.0 * r - 1.0; /* (b - x_{base+1}) / h */
    if (over <= 0.0) {
        const double c = xi + r;      /* centre, in cells from x_base */
        S[0] = 1.0 - c;
        S[1] = c;
        S[2] = 0.0;
        dS[0] = -ih;
        dS[1] = ih;
        dS[2] = 0.0;
    } else {
        const double u = 1.0 - xi;    /* (x_{base+1} - a) / h */
        const double k = 0.25 / r, k2 = 2.0 * k * ih;
        S[0] = u * u * k;
        S[2] = over * over * k;
        S[1] = 1.0 - S[0] - S[2];
        dS[0] = -u * k2;
        dS[2] = over * k2;
        dS[1] = -(dS[0] + dS[2]);
    }
}

/* Fill the stencil of one particle whose home cell has lower-left node
 * (hx, hy) (padded indices): node[] and wbuf[] in the layout of interp.tp
 * (see mpm_sim).  Returns 0, or 1 if a node falls outside the padded grid.
 * When the scheme's reach is not fixed, reach[0..3] is raised to the node
 * offsets from the home node (lo x, hi x, lo y, hi y). */
MPM_INLINE int mpm_interp_fill(const mpm_interp_def *d, const mpm_grid *g, double x, double y,
                               double lx, double ly, const double F[4], int64_t hx, int64_t hy,
                               int32_t *node, double *wbuf, int reach[4])
{
    switch (d->interp) {
    case MPM_INTERP_MPM: {
        /* bilinear hat functions of the cell holding (x, y) */
        int64_t ci, cj;
        return hat_block(g, x, y, 1.0, node, wbuf, &ci, &cj);
    }
    case MPM_INTERP_UGIMP: {
        /* lower domain edge in padded cell units */
        const double u = (x - lx - g->ox) * g->inv_h + MPM_PAD;
        const double v = (y - ly - g->oy) * g->inv_h + MPM_PAD;
        const double bu = floor(u), bv = floor(v);
        if (!(bu >= 0.0 && bu <= (double)(g->nxn - 3) && bv >= 0.0 &&
              bv <= (double)(g->nyn - 3)))
            return 1;
        node[0] = (int32_t)((int64_t)bv * g->nxn + (int64_t)bu);
        gimp3(u - bu, lx, g->inv_h, wbuf, wbuf + 3);
        gimp3(v - bv, ly, g->inv_h, wbuf + 6, wbuf + 9);
        return 0;
    }
    case MPM_INTERP_GAUSS:
    default: {
        /* Gauss points x_GP = x_p + F dx0 (seed Eqs. 17-19), dx0 on the
         * initial rectangle of half-sizes (lx, ly); each point adds the
         * four hats of its cell, scaled by its weight (Eq. 16), as one
         * 2 x 2 block: hat_block's operations, in a loop over the points
         * that the compiler vectorises (bit for bit the same; -fno-trapping-
         * math lets floor vectorise; faster than point by point:
         * docs/MEASUREMENTS.md). */
        const int nq = d->ngp;
        if (nq == 1) {
            /* one point at the particle, weight 1: MPM's hats (x + F 0 = x) */
            int64_t ci, cj;
            return hat_block(g, x, y, d->gp_w[0], node, wbuf, &ci, &cj);
        }
        double ta[MPM_MAX_GAUSS * MPM_MAX_GAUSS], tb[MPM_MAX_GAUSS * MPM_MAX_GAUSS];
        double tc[MPM_MAX_GAUSS * MPM_MAX_GAUSS], td[MPM_MAX_GAUSS * MPM_MAX_GAUSS];
        double cu[MPM_MAX_GAUSS * MPM_MAX_GAUSS], cv[MPM_MAX_GAUSS * MPM_MAX_GAUSS];
        const double ox = g->ox, oy = g->oy, ih = g->inv_h;
        const double umax = (double)(g->nxn - 2 - MPM_PAD), vmax = (double)(g->nyn - 2 - MPM_PAD);
        const double *restrict gx = d->gp_x, *restrict gy = d->gp_y, *restrict gw = d->gp_w;
        int bad = 0;
        for (int q = 0; q < nq; q++) {
            const double dx0 = lx * gx[q], dy0 = ly * gy[q];
            const double xg = x + (F[0] * dx0 + F[1] * dy0);
            const double yg = y + (F[2] * dx0 + F[3] * dy0);
            const double u = (xg - ox) * ih, v = (yg - oy) * ih;
            const double fu = floor(u), fv = floor(v);
            bad |= !((fu >= -MPM_PAD) & (fu <= umax) & (fv >= -MPM_PAD) & (fv <= vmax));
            const double a = u - fu, b = v - fv;
            ta[q] = 1.0 - a;
            tb[q] = a;
            tc[q] = (1.0 - b) * gw[q];
            td[q] = b * gw[q];
            cu[q] = fu;
            cv[q] = fv;
        }
        if (bad) return 1;
        /* the reach from the extreme cells of the points (at least 0) */
        double u0 = (double)(hx - MPM_PAD), u1 = u0 - 1.0, v0 = (double)(hy - MPM_PAD), v1 = v0 - 1.0;
        for (int q = 0; q < nq; q++) {
            const int64_t ci = (int64_t)cu[q] + MPM_PAD, cj = (int64_t)cv[q] + MPM_PAD;
            node[q] = (int32_t)(cj * g->nxn + ci);
            double *t = wbuf + MPM_TP_VALS(2) * q;
            t[0] = ta[q];
            t[1] = tb[q];
            t[2] = tc[q];
            t[3] = td[q];
            u0 = cu[q] < u0 ? cu[q] : u0;
            u1 = cu[q] > u1 ? cu[q] : u1;
            v0 = cv[q] < v0 ? cv[q] : v0;
            v1 = cv[q] > v1 ? cv[q] : v1;
        }
        const int lo_x = (int)(hx - MPM_PAD - (int64_t)u0), hi_x = (int)((int64_t)u1 + 1 + MPM_PAD - hx);
        const int lo_y = (int)(hy - MPM_PAD - (int64_t)v0), hi_y = (int)((int64_t)v1 + 1 + MPM_PAD - hy);
        if (lo_x > reach[0]) reach[0] = lo_x;
        if (hi_x > reach[1]) reach[1] = hi_x;
        if (lo_y > reach[2]) reach[2] = lo_y;
        if (hi_y > reach[3]) reach[3] = hi_y;
        return 0;
    }
    }
}

#endif /* MPM_INTERP_H */
