/* The stencil forms of the transfers (p2g.c, g2p.c): the weights and
 * gradients of a particle's stencil entries, general and tensor-product,
 * and the sums over them (N_ip-weighted interpolation, mass and momentum,
 * forces, velocity gradient). */
#ifndef MPM_TRANSFER_H
#define MPM_TRANSFER_H

#include "constitutive.h"
#include "interp.h"
#include "schedule.h"

/* Call fn(..., W, K) with the stencil shape as compile-time constants, so
 * that the entry loops unroll: W = 2 (MPM, Gauss), 3 (uGIMP, quadratic
 * B-splines) or 4 (cubic B-splines) for K / W^2 tensor-product blocks
 * (Gauss: K = 4, 16, 36, 64, a block per point), W = 0 for general
 * entries. */
#define MPM_SWITCH_STENCIL(s, fn, ...)                            \
    switch ((s)->interp.tp * 1000 + (int)(s)->K) {                \
    case 2004: fn(__VA_ARGS__, 2, 4); break;                      \
    case 3009: fn(__VA_ARGS__, 3, 9); break;                      \
    case 2016: fn(__VA_ARGS__, 2, 16); break;                     \
    case 2036: fn(__VA_ARGS__, 2, 36); break;                     \
    case 2064: fn(__VA_ARGS__, 2, 64); break;                     \
    case 4016: fn(__VA_ARGS__, 4, 16); break;                     \
    default: fn(__VA_ARGS__, 0, (int)(s)->K); break;              \
    }

/* Tensor-product stencils (W = 2: MPM and each Gauss point, W = 3: uGIMP
 * and quadratic B-splines, W = 4: cubic B-splines).  Block bl of particle
 * p has W x W nodes from node sn[p * nb + bl] (rows of nxn nodes) and the
 * 1D factors Sx[W], dSx[W], Sy[W], dSy[W], with N_ip = Sx Sy,
 * dN_ip/dx = dSx Sy and dN_ip/dy = Sx dSy.  For W >= 3 all four are stored
 * (MPM_TP_VALS = 4 W per block); for W = 2 only Sx and Sy
 * (4 per block): the hat gradients are the constants dSx = (-1, 1) / h and
 * dSy = (-1, 1) w_b / h with the block's Gauss weight w_b (1 for MPM),
 * computed here exactly as the stencil fill would (interp.h, hat_block).
 * Every sum over a block is taken row by row: the x factors combine the
 * nodes of a row, the row's y factor scales the result.  That halves the
 * products of the entry-by-entry form, and each node's values are combined
 * as one short vector (node-major fields).  NB = K / W^2 blocks. */
#define MPM_TP_BLOCK(s, p, W, NB, bl)                                                \
    const int32_t nxn_ = (int32_t)(s)->g.nxn;                                        \
    const double *restrict t_ = (s)->sw + ((size_t)(p) * (NB) + (bl)) * MPM_TP_VALS(W); \
    const double ih_ = (s)->g.inv_h, ihw_ = ih_ * (s)->interp.gp_w[(W) == 2 ? (bl) : 0]; \
    const double dx_[2] = {-ih_, ih_}, dy_[2] = {-ihw_, ihw_};                       \
    const double *restrict Sx = t_;                                                  \
    const double *restrict dSx = (W) == 2 ? dx_ : t_ + (W);                          \
    const double *restrict Sy = (W) == 2 ? t_ + 2 : t_ + 2 * (W);                    \
    const double *restrict dSy = (W) == 2 ? dy_ : t_ + 3 * (W);                      \
    const size_t b_ = (size_t)(s)->sn[(size_t)(p) * (NB) + (bl)];                    \
    (void)Sx; (void)dSx; (void)Sy; (void)dSy; (void)nxn_

/* Visit the stencil entries of particle p, binding nd (padded node index),
 * w (N_ip), gx, gy (dN_ip/dx, dN_ip/dy) and dx, dy = x_i - (xr, yr), the
 * offsets of node i from a reference position (xr, yr) of the particle
 * (affine.h: where its stencil was computed).  The order is the same for
 * tensor-product blocks (block by block, rows of nodes, x fastest) and for
 * the general entries they expand to.  Offsets are taken in cell units
 * from the box origin, so that for the hats of one cell dx = -a h,
 * (1 - a) h with the cell coordinate a of interp.h; bodies that do not use
 * them (MPM_FOR_ENTRIES) leave them to dead-code elimination. */
#define MPM_FOR_ENTRIES_AT(s, p, xr, yr, W, K, ...)                                      \
    do {                                                                                  \
        const double h_ = (s)->g.h;                                                       \
        const double ur_ = ((xr) - (s)->g.ox) * (s)->g.inv_h + MPM_PAD;                   \
        const double vr_ = ((yr) - (s)->g.oy) * (s)->g.inv_h + MPM_PAD;                   \
        const int64_t nx_ = (s)->g.nxn;                                                   \
        if ((W) == 0) {                                                                   \
            const int32_t *restrict en_ = (s)->sn + (size_t)(p) * (K);                    \
            const double *restrict ew_ = (s)->sw + (size_t)(p) * 3 * (K);                 \
            for (int k_ = 0; k_ < (K); k_++) {                                            \
                const int32_t nd = en_[k_];                                               \
                const double w = ew_[k_], gx = ew_[(K) + k_], gy = ew_[2 * (K) + k_];     \
                const double dx = h_ * ((double)(nd % nx_) - ur_);                        \
                const double dy = h_ * ((double)(nd / nx_) - vr_);                        \
                (void)nd; (void)w; (void)gx; (void)gy; (void)dx; (void)dy;                \
                __VA_ARGS__                                                               \
            }                                                                             \
        } else {                                                                          \
            const int nb_ = (W) ? (K) / ((W) * (W)) : 0;                                  \
            for (int bl_ = 0; bl_ < nb_; bl_++) {                                         \
                MPM_TP_BLOCK(s, p, W, nb_, bl_);                                          \
                const int64_t bj_ = (int64_t)b_ / nx_, bi_ = (int64_t)b_ - bj_ * nx_;     \
                for (int jb_ = 0; jb_ < (W); jb_++) {                                     \
                    const double dy = h_ * ((double)(bj_ + jb_) - vr_);                   \
                    for (int ia_ = 0; ia_ < (W); ia_++) {                                 \
                        const int32_t nd = (int32_t)b_ + jb_ * nxn_ + ia_;                \
                        const double dx = h_ * ((double)(bi_ + ia_) - ur_);               \
                        const double w = Sx[ia_] * Sy[jb_];                               \
                        const double gx = dSx[ia_] * Sy[jb_];                             \
                        const double gy = Sx[ia_] * dSy[jb_];                             \
                        (void)nd; (void)w; (void)gx; (void)gy; (void)dx; (void)dy;        \
                        __VA_ARGS__                                                       \
                    }                                                                     \
                }                                                                         \
            }                                                                             \
        }                                                                                 \
    } while (0)

#define MPM_FOR_ENTRIES(s, p, W, K, ...) \
    MPM_FOR_ENTRIES_AT(s, p, (s)->g.ox, (s)->g.oy, W, K, __VA_ARGS__)

/* acc[c] = sum_i N_ip val_i[c], c < 4, for val with 4 values per node. */
MPM_INLINE void mpm_interp4(const mpm_sim *s, int64_t p, const double *restrict val,
                            double acc[4], const int W, const int K)
{
    double a[4] = {0.0, 0.0, 0.0, 0.0};
    if (W) {
        const int NB = K / (W * W);
        for (int bl = 0; bl < NB; bl++) {
            MPM_TP_BLOCK(s, p, W, NB, bl);
            for (int jb = 0; jb < W; jb++) {
                const double *restrict row = val + 4 * (b_ + (size_t)(jb * nxn_));
                double r[4] = {0.0, 0.0, 0.0, 0.0};
                for (int ia = 0; ia < W; ia++)
                    _Pragma("omp simd") for (int c = 0; c < 4; c++) r[c] += Sx[ia] * row[4 * ia + c];
                _Pragma("omp simd") for (int c = 0; c < 4; c++) a[c] += Sy[jb] * r[c];
            }
        }
    } else {
        MPM_FOR_ENTRIES(s, p, W, K, {
            const double *q = val + 4 * (size_t)nd;
            for (int c = 0; c < 4; c++) a[c] += w * q[c];
        });
    }
    for (int c = 0; c < 4; c++) acc[c] = a[c];
}

/* m_i += N_ip m, pi_i += N_ip (px, py) into mp (4 values per node: mass,
 * momentum x, y, unused).  Scalar on purpose, as is mpm_tp_force: values
 * computed one by one and combined as a vector pass through the stack,
 * and a vector load of separately stored values cannot be forwarded from
 * the store buffer (the mass pass took longer: docs/MEASUREMENTS.md). */
MPM_INLINE void mpm_tp_mass_momentum(const mpm_sim *s, int64_t p, double *restrict mp,
                                     double m, double px, double py, const int W, const int K)
{
    const int NB = K / (W * W);
    for (int bl = 0; bl < NB; bl++) {
        MPM_TP_BLOCK(s, p, W, NB, bl);
        double am[MPM_TP_WMAX], ax[MPM_TP_WMAX], ay[MPM_TP_WMAX];
        for (int ia = 0; ia < W; ia++) {
            am[ia] = Sx[ia] * m;
            ax[ia] = Sx[ia] * px;
            ay[ia] = Sx[ia] * py;
        }
        for (int jb = 0; jb < W; jb++) {
            double *restrict row = mp + 4 * (b_ + (size_t)(jb * nxn_));
            for (int ia = 0; ia < W; ia++) {
                row[4 * ia] += Sy[jb] * am[ia];
                row[4 * ia + 1] += Sy[jb] * ax[ia];
                row[4 * ia + 2] += Sy[jb] * ay[ia];
            }
        }
    }
}

/* f_i += m_p b N_ip - V_p sigma_p . dN_ip with m b = (mbx, mby) and V sigma =
 * (sxx, syy, sxy); f has 2 values per node. */
MPM_INLINE void mpm_tp_force(const mpm_sim *s, int64_t p, double *restrict f, double mbx,
                             double mby, double sxx, double syy, double sxy, const int W,
                             const int K)
{
    const int NB = K / (W * W);
    if (W == 2) {
        /* The hat gradients (-1, 1) / h and (-1, 1) w_b / h written out:
         * V sigma / h once per particle, the weight once per block, a third
         * fewer products than the general form below (rounding differs
         * from it in the last bits; w_b = 1 keeps MPM and gauss1 equal). */
        const double ih = s->g.inv_h, hx = sxx * ih, hxy = sxy * ih, hyy = syy * ih;
        for (int bl = 0; bl < NB; bl++) {
            MPM_TP_BLOCK(s, p, W, NB, bl);
            const double w = s->interp.gp_w[bl], cx = hxy * w, cy = hyy * w;
            const double ax0 = mbx * Sx[0] + hx, ax1 = mbx * Sx[1] - hx;
            const double ay0 = mby * Sx[0] + hxy, ay1 = mby * Sx[1] - hxy;
            const double bx0 = cx * Sx[0], bx1 = cx * Sx[1], by0 = cy * Sx[0], by1 = cy * Sx[1];
            double *restrict r0 = f + 2 * b_, *restrict r1 = f + 2 * (b_ + (size_t)nxn_);
            r0[0] += Sy[0] * ax0 + bx0;
            r0[1] += Sy[0] * ay0 + by0;
            r0[2] += Sy[0] * ax1 + bx1;
            r0[3] += Sy[0] * ay1 + by1;
            r1[0] += Sy[1] * ax0 - bx0;
            r1[1] += Sy[1] * ay0 - by0;
            r1[2] += Sy[1] * ax1 - bx1;
            r1[3] += Sy[1] * ay1 - by1;
        }
        return;
    }
    for (int bl = 0; bl < NB; bl++) {
        MPM_TP_BLOCK(s, p, W, NB, bl);
        double ax[MPM_TP_WMAX], ay[MPM_TP_WMAX], bx[MPM_TP_WMAX], by[MPM_TP_WMAX];
        for (int ia = 0; ia < W; ia++) {
            ax[ia] = mbx * Sx[ia] - sxx * dSx[ia];
            ay[ia] = mby * Sx[ia] - sxy * dSx[ia];
            bx[ia] = sxy * Sx[ia];
            by[ia] = syy * Sx[ia];
        }
        for (int jb = 0; jb < W; jb++) {
            double *restrict row = f + 2 * (b_ + (size_t)(jb * nxn_));
            for (int ia = 0; ia < W; ia++) {
                row[2 * ia] += Sy[jb] * ax[ia] - dSy[jb] * bx[ia];
                row[2 * ia + 1] += Sy[jb] * ay[ia] - dSy[jb] * by[ia];
            }
        }
    }
}

/* Velocity gradient L = sum_i v_i (x) dN_ip (seed Eq. 23), row-major;
 * v holds (vx, vy) pairs per node with stride vs doubles. */
MPM_INLINE void mpm_gather_L(const mpm_sim *s, int64_t p, const double *restrict v, int vs,
                             double L[4], const int W, const int K)
{
    double l0 = 0.0, l1 = 0.0, l2 = 0.0, l3 = 0.0;
    if (W == 2) {
        /* constant hat gradients (as in mpm_tp_force): differences of
         * node values, 1/h applied once at the end, w_b once per block */
        const int NB = K / 4;
        double gx[2] = {0.0, 0.0}, gy[2] = {0.0, 0.0};
        for (int bl = 0; bl < NB; bl++) {
            MPM_TP_BLOCK(s, p, W, NB, bl);
            const double w = s->interp.gp_w[bl];
            const double *restrict v0 = v + (size_t)vs * b_;
            const double *restrict v1 = v + (size_t)vs * (b_ + (size_t)nxn_);
            _Pragma("omp simd") for (int c = 0; c < 2; c++) {
                gx[c] += Sy[0] * (v0[vs + c] - v0[c]) + Sy[1] * (v1[vs + c] - v1[c]);
                gy[c] += w * ((Sx[0] * v1[c] + Sx[1] * v1[vs + c]) -
                              (Sx[0] * v0[c] + Sx[1] * v0[vs + c]));
            }
        }
        const double ih = s->g.inv_h;
        l0 = ih * gx[0];
        l2 = ih * gx[1];
        l1 = ih * gy[0];
        l3 = ih * gy[1];
    } else if (W) {
        const int NB = K / (W * W);
        double gx[2] = {0.0, 0.0}, gy[2] = {0.0, 0.0};
        for (int bl = 0; bl < NB; bl++) {
            MPM_TP_BLOCK(s, p, W, NB, bl);
            for (int jb = 0; jb < W; jb++) {
                const double *restrict row = v + (size_t)vs * (b_ + (size_t)(jb * nxn_));
                double rx[2] = {0.0, 0.0}, ry[2] = {0.0, 0.0};
                for (int ia = 0; ia < W; ia++)
                    _Pragma("omp simd") for (int c = 0; c < 2; c++) {
                        rx[c] += dSx[ia] * row[vs * ia + c];
                        ry[c] += Sx[ia] * row[vs * ia + c];
                    }
                _Pragma("omp simd") for (int c = 0; c < 2; c++) {
                    gx[c] += Sy[jb] * rx[c];
                    gy[c] += dSy[jb] * ry[c];
                }
            }
        }
        l0 = gx[0];
        l2 = gx[1];
        l1 = gy[0];
        l3 = gy[1];
    } else {
        MPM_FOR_ENTRIES(s, p, W, K, {
            const double *q = v + (size_t)vs * (size_t)nd;
            l0 += q[0] * gx;
            l2 += q[1] * gx;
            l1 += q[0] * gy;
            l3 += q[1] * gy;
        });
    }
    L[0] = l0;
    L[1] = l1;
    L[2] = l2;
    L[3] = l3;
}

#endif /* MPM_TRANSFER_H */
