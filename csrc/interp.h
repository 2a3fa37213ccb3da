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

/* Uniform B-splines centred on the nodes (Steffen, Kirby & Berzins 2008,
 * "Analysis and reduction of quadrature errors in the material point
 * method", IJNME 76: the quadratic and cubic bases), 1D factors of one
 * particle.  With d = (x_p - x_i) / h the distance to node i in cells,
 *   quadratic: N(d) = 3/4 - d^2 for |d| < 1/2, (3/2 - |d|)^2 / 2 for
 *              1/2 <= |d| < 3/2 (support 3 cells, C1);
 *   cubic:     N(d) = 2/3 - d^2 + |d|^3 / 2 for |d| < 1, (2 - |d|)^3 / 6 for
 *              1 <= |d| < 2 (support 4 cells, C2);
 * dN/dx = N'(d) / h.  Both reproduce constant and linear fields on any
 * node set they cover (sum N_i = 1, sum N_i x_i = x_p). */

/* Quadratic: the three nodes base .. base + 2 around the node nearest to
 * the particle, s = d to the middle one in [-1/2, 1/2]. */
MPM_INLINE void bspline2(double s, double ih, double S[3], double dS[3])
{
    const double a = 0.5 - s, b = 0.5 + s;
    S[0] = 0.5 * a * a;
    S[2] = 0.5 * b * b;
    S[1] = 0.75 - s * s;
    dS[0] = -a * ih;
    dS[2] = b * ih;
    dS[1] = -2.0 * s * ih;
}

/* Cubic: the four nodes base .. base + 3, t = d to node base + 1 in [0, 1)
 * (the particle lies in the cell of nodes base + 1, base + 2); r = 1 - t,
 * and the outer pair mirrors the inner pair (t <-> r). */
MPM_INLINE void bspline3(double t, double ih, double S[4], double dS[4])
{
    const double r = 1.0 - t, t2 = t * t, r2 = r * r, c = 1.0 / 6.0;
    S[0] = c * r2 * r;
    S[3] = c * t2 * t;
    S[1] = 2.0 / 3.0 - 0.5 * t2 * (1.0 + r);
    S[2] = 2.0 / 3.0 - 0.5 * r2 * (1.0 + t);
    dS[0] = -0.5 * r2 * ih;
    dS[3] = 0.5 * t2 * ih;
    dS[1] = -t * (2.0 - 1.5 * t) * ih;
    dS[2] = r * (2.0 - 1.5 * r) * ih;
}

/* Box sides: the splines of the open interval are cut at the box sides by
 * folding the one node beyond a side that a particle inside the box can
 * reach (box index -1, or n + 1 for n cells) onto the side node and its
 * neighbour, as if its value were extrapolated linearly from them:
 * v_-1 = 2 v_0 - v_1, i.e. N_0 += 2 N_-1, N_1 -= N_-1 (and dN alike).  The
 * modified functions keep the partition of unity and the linear
 * completeness (2 x_0 - x_1 = x_-1), stay non-negative and smooth (C1
 * quadratic, C2 cubic: sums of the full splines), and interpolate at the
 * side: N_0 = 1 and every other function is 0 on it.  Quadratic: within
 * h / 2 of the side they are the linear hats of the side cell, elsewhere
 * the full splines; cubic: changed within one cell of the side.  So a node
 * condition on a side (grid.c: the node line of a wall and the nodes
 * beyond it) holds on the side itself, v = v_0, instead of being smeared
 * a sixth or an eighth of the neighbour's value onto it, which took the
 * bar's convergence down to order 1.2 (docs/MEASUREMENTS.md); and a
 * particle at a slip or fixed wall has no normal velocity (the clamp of
 * g2p.c stays for round-off).  The padding nodes get zero weights. */
MPM_INLINE void bspline_sides(int W, int64_t base, int64_t n, double *S, double *dS)
{
    if (base == -1) {
        S[1] += 2.0 * S[0];
        S[2] -= S[0];
        dS[1] += 2.0 * dS[0];
        dS[2] -= dS[0];
        S[0] = dS[0] = 0.0;
    }
    if (base + W - 1 == n + 1) {
        S[W - 2] += 2.0 * S[W - 1];
        S[W - 3] -= S[W - 1];
        dS[W - 2] += 2.0 * dS[W - 1];
        dS[W - 3] -= dS[W - 1];
        S[W - 1] = dS[W - 1] = 0.0;
    }
}

/* B-spline stencil of a particle at (x, y) with home node (hx, hy): one W x
 * W tensor-product block (W = 3 quadratic, 4 cubic), nodes hx - 1 .. hx + 2
 * at most in each direction (so the reach is fixed: 1 below the home node,
 * 2 above), cut at the box sides (bspline_sides).  The offsets are taken
 * from the home node itself, so the stencil and the binning's home cell
 * cannot disagree by rounding.  Returns 1 if a node falls outside the
 * padded grid.  Not inlined: inlined into the binning loop it took the
 * other schemes' binning 3 instructions per particle longer (register
 * pressure), while the call costs the B-splines a few per cent of it. */
#if defined(__GNUC__)
__attribute__((noinline))
#endif
static int bspline_block(const mpm_grid *g, int W, double x, double y, int64_t hx, int64_t hy,
                         int32_t *node, double *t)
{
    if (!(hx >= 1 && hx + 2 < g->nxn && hy >= 1 && hy + 2 < g->nyn)) return 1;
    /* position in cells from the home node, in [0, 1) */
    const double a = (x - g->ox) * g->inv_h - (double)(hx - MPM_PAD);
    const double b = (y - g->oy) * g->inv_h - (double)(hy - MPM_PAD);
    int64_t bx, by; /* first node of the block, box indices */
    if (W == 3) {
        /* the nearest node is hx + 1 for a >= 1/2, else hx */
        const int ua = a >= 0.5, ub = b >= 0.5;
        bx = hx - MPM_PAD - 1 + ua;
        by = hy - MPM_PAD - 1 + ub;
        bspline2(a - ua, g->inv_h, t, t + 3);
        bspline2(b - ub, g->inv_h, t + 6, t + 9);
    } else {
        bx = hx - MPM_PAD - 1;
        by = hy - MPM_PAD - 1;
        bspline3(a, g->inv_h, t, t + 4);
        bspline3(b, g->inv_h, t + 8, t + 12);
    }
    if (bx < 0 || by < 0 || bx + W - 1 > g->nx || by + W - 1 > g->ny) {
        bspline_sides(W, bx, g->nx, t, t + W);
        bspline_sides(W, by, g->ny, t + 2 * W, t + 3 * W);
    }
    node[0] = (int32_t)((by + MPM_PAD) * g->nxn + bx + MPM_PAD);
    return 0;
}

/* Raise reach[] (lo x, hi x, lo y, hi y, in nodes from the home node
 * (hx, hy), padded indices) to cover the cells u0..u1 x v0..v1 (unpadded
 * cell indices as doubles) of a stencil whose reach depends on F. */
MPM_INLINE void raise_reach(int reach[4], int64_t hx, int64_t hy, double u0, double u1,
                            double v0, double v1)
{
    const int lo_x = (int)(hx - MPM_PAD - (int64_t)u0), hi_x = (int)((int64_t)u1 + 1 + MPM_PAD - hx);
    const int lo_y = (int)(hy - MPM_PAD - (int64_t)v0), hi_y = (int)((int64_t)v1 + 1 + MPM_PAD - hy);
    if (lo_x > reach[0]) reach[0] = lo_x;
    if (hi_x > reach[1]) reach[1] = hi_x;
    if (lo_y > reach[2]) reach[2] = lo_y;
    if (hi_y > reach[3]) reach[3] = hi_y;
}

/* CPDI (Sadeghirad, Brannon & Burghardt 2011, "A convected particle domain
 * interpolation technique to extend applicability of the material point
 * method for problems involving massive deformations", IJNME 86): the
 * domain is the parallelogram x_p +- r1 +- r2 with r1 = F (lx, 0) and
 * r2 = F (0, ly), and the hats N_i are replaced over it by their linear
 * interpolation between the four corners x_c.  Then
 *   N_ip  = (1/4) sum_c N_i(x_c),
 *   dN_ip = (1/A) sum_c N_i(x_c) q_c   (divergence theorem over the
 *           parallelogram, A = 4 lx ly det F its area),
 * with q_c = (1/2) (x_{c+1} - x_{c-1}) rotated by -90 degrees, the corners
 * numbered counter-clockwise.  Neighbouring domains of a homogeneous
 * deformation share their edges and the corner values on them, so the
 * internal forces of a uniform stress cancel at every interior node, on
 * any grid (verification case homogeneous).  Four general entries per
 * corner (the hats of the corner's cell): node[16], and wbuf = N[16],
 * dN/dx[16], dN/dy[16].  Returns 1 if a corner's cell is outside the
 * padded grid. */
MPM_INLINE int cpdi_fill(const mpm_grid *g, double x, double y, double lx, double ly,
                         const double F[4], int64_t hx, int64_t hy, int32_t *node, double *wbuf,
                         int reach[4])
{
    const double r1x = F[0] * lx, r1y = F[2] * lx, r2x = F[1] * ly, r2y = F[3] * ly;
    const double cx[4] = {-r1x - r2x, r1x - r2x, r1x + r2x, r2x - r1x};
    const double cy[4] = {-r1y - r2y, r1y - r2y, r1y + r2y, r2y - r1y};
    const double ia = 1.0 / (4.0 * (r1x * r2y - r1y * r2x));
    /* q_c / A: corner 0 and 2 along +-(r1 - r2), corner 1 and 3 along +-(r1 + r2) */
    const double q1x = (r1y - r2y) * ia, q1y = (r2x - r1x) * ia;
    const double q2x = (r1y + r2y) * ia, q2y = -(r1x + r2x) * ia;
    const double qx[4] = {q1x, q2x, -q1x, -q2x}, qy[4] = {q1y, q2y, -q1y, -q2y};
    const double umax = (double)(g->nxn - 2 - MPM_PAD), vmax = (double)(g->nyn - 2 - MPM_PAD);
    double *restrict w = wbuf, *restrict gx = wbuf + 16, *restrict gy = wbuf + 32;
    double u0 = (double)(hx - MPM_PAD), u1 = u0 - 1.0, v0 = (double)(hy - MPM_PAD), v1 = v0 - 1.0;
    for (int c = 0; c < 4; c++) {
        const double u = (x + cx[c] - g->ox) * g->inv_h, v = (y + cy[c] - g->oy) * g->inv_h;
        const double fu = floor(u), fv = floor(v);
        if (!(fu >= -MPM_PAD && fu <= umax && fv >= -MPM_PAD && fv <= vmax)) return 1;
        const double a = u - fu, b = v - fv;
        const double Sx[2] = {1.0 - a, a}, Sy[2] = {1.0 - b, b};
        const int32_t base = (int32_t)(((int64_t)fv + MPM_PAD) * g->nxn + (int64_t)fu + MPM_PAD);
        for (int k = 0; k < 4; k++) {
            const double N = Sx[k & 1] * Sy[k >> 1];
            node[4 * c + k] = base + (int32_t)((k >> 1) * g->nxn + (k & 1));
            w[4 * c + k] = 0.25 * N;
            gx[4 * c + k] = N * qx[c];
            gy[4 * c + k] = N * qy[c];
        }
        u0 = fu < u0 ? fu : u0;
        u1 = fu > u1 ? fu : u1;
        v0 = fv < v0 ? fv : v0;
        v1 = fv > v1 ? fv : v1;
    }
    raise_reach(reach, hx, hy, u0, u1, v0, v1);
    return 0;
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
    case MPM_INTERP_CPDI:
        return cpdi_fill(g, x, y, lx, ly, F, hx, hy, node, wbuf, reach);
    case MPM_INTERP_GAUSS:
    default: {
        /* the B-splines here rather than as cases of their own: two more
         * cases made the switch a jump table, and MPM's binning pass 4 %
         * longer (instruction counts) */
        if (d->interp == MPM_INTERP_BSPLINE2) return bspline_block(g, 3, x, y, hx, hy, node, wbuf);
        if (d->interp == MPM_INTERP_BSPLINE3) return bspline_block(g, 4, x, y, hx, hy, node, wbuf);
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
        raise_reach(reach, hx, hy, u0, u1, v0, v1);
        return 0;
    }
    }
}

#endif /* MPM_INTERP_H */
