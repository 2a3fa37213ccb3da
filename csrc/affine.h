/* The affine velocity transfers (APIC, TPIC): the sums over a particle's
 * stencil that need the node offsets x_i - x_p, and the particle's affine
 * part of the nodal momentum.  Used by the P2G and G2P passes (p2g.c,
 * g2p.c) when the solver's transfer is MPM_TRANSFER_APIC or _TPIC; FLIP
 * never reaches this file.
 *
 * APIC (Jiang, Schroeder, Selle, Teran & Stomakhin 2015, "The affine
 * particle-in-cell method", ACM TOG 34(4) 51, Eqs. 8-11): the particle
 * carries B_p = sum_i N_ip v_i (x_i - x_p)^T, computed in G2P with the
 * stencil of the step, and scatters the momentum
 *     m_p N_ip (v_p + B_p D_p^-1 (x_i - x_p)),
 *     D_p = sum_i N_ip (x_i - x_p)(x_i - x_p)^T,
 * with D_p from the stencil of the P2G (the next step's).  Storing B, not
 * C = B D^-1, is what conserves angular momentum exactly when D_p changes
 * with the particle's position (uGIMP, Gauss-GIMP with n >= 2 points): the
 * grid's angular momentum after P2G is sum_p m_p (x_p x v_p + B_p:eps),
 * the same as after the previous G2P.  It reproduces an affine velocity
 * field exactly only where D_p is constant; for these schemes D_p is
 * bounded below (uGIMP: D >= l^2/3 with the domain half-size l; Gauss:
 * D >= F sum_q w_q dx0_q dx0_q^T F^T) and changes little in a step.
 *
 * For the bilinear hats of one cell (MPM, gauss1) D_p = diag(a (1 - a),
 * b (1 - b)) h^2, with (a, b) the particle's place in its cell, is singular
 * on grid lines: B_p D_p^-1 with D_p of the next step amplifies the affine
 * part by D_old / D_new, without bound near a node (measured: the disks of
 * verification/cases/disks.py gained energy and inverted a particle, det F
 * <= 0, at step 3208 on h = 0.05).  There APIC takes the C form of Jiang et
 * al. for multilinear weights, C_p = B_p D_p^-1 at the G2P stencil, which
 * by N_ip D_p^-1 (x_i - x_p) = dN_ip is the velocity gradient
 * sum_i v_i (x) dN_ip and needs no inverse: the same transfer as TPIC
 * below.  It reproduces affine fields exactly and conserves angular
 * momentum up to m_p C_p (D_new - D_old):eps per step.
 *
 * TPIC (Nakamura, Matsumura & Mizutani 2023, "Taylor particle-in-cell
 * transfer and kernel correction for material point method", CMAME 403,
 * 115720): the particle carries its velocity gradient C_p = sum_i v_i (x)
 * dN_ip (the first-order Taylor term of the grid velocity about x_p) and
 * scatters m_p N_ip (v_p + C_p (x_i - x_p)), for every scheme. */
#ifndef MPM_AFFINE_H
#define MPM_AFFINE_H

#include "transfer.h"

/* Expand call(..., A) with the solver's transfer as the compile-time
 * constant A (0 for FLIP), as MPM_SWITCH_STENCIL does for the stencil: a
 * FLIP pass compiles as if the affine transfers did not exist. */
#define MPM_SWITCH_TRANSFER(s, call, ...)                                   \
    switch ((s)->solver.transfer) {                                         \
    case MPM_TRANSFER_APIC: call(__VA_ARGS__, MPM_TRANSFER_APIC); break;    \
    case MPM_TRANSFER_TPIC: call(__VA_ARGS__, MPM_TRANSFER_TPIC); break;    \
    default: call(__VA_ARGS__, 0); break;                                   \
    }

/* The tensor-product blocks of particle p's stencil (W > 0) with the
 * factors of MPM_TP_BLOCK and the node offsets ox[i] = x_{b+i} - xr,
 * oy[j] = y_{b+j} - yr of the block's columns and rows from the reference
 * position (as MPM_FOR_ENTRIES_AT, transfer.h, computes them), for the sums that factor
 * by rows. */
#define MPM_AFFINE_WMAX 4
#define MPM_AFFINE_BLOCKS(s, p, xr, yr, W, K, ...)                                       \
    do {                                                                                  \
        const double h_ = (s)->g.h;                                                       \
        const double ur_ = ((xr) - (s)->g.ox) * (s)->g.inv_h + MPM_PAD;                   \
        const double vr_ = ((yr) - (s)->g.oy) * (s)->g.inv_h + MPM_PAD;                   \
        const int64_t nx_ = (s)->g.nxn;                                                   \
        const int nb_ = (W) ? (K) / ((W) * (W)) : 0;                                      \
        for (int bl_ = 0; bl_ < nb_; bl_++) {                                             \
            MPM_TP_BLOCK(s, p, W, nb_, bl_);                                              \
            const int64_t bj_ = (int64_t)b_ / nx_, bi_ = (int64_t)b_ - bj_ * nx_;         \
            double ox[MPM_AFFINE_WMAX], oy[MPM_AFFINE_WMAX];                              \
            for (int i_ = 0; i_ < (W); i_++) {                                            \
                ox[i_] = h_ * ((double)(bi_ + i_) - ur_);                                 \
                oy[i_] = h_ * ((double)(bj_ + i_) - vr_);                                 \
            }                                                                             \
            __VA_ARGS__                                                                   \
        }                                                                                 \
    } while (0)

/* The form of transfer A on a stencil of shape (W, K): MPM_TRANSFER_APIC
 * (B carried, D^-1 at the P2G) or MPM_TRANSFER_TPIC (the velocity gradient
 * C carried), which APIC takes on the bilinear hats of one cell (MPM,
 * gauss1: one 2 x 2 block, K = 4). */
#define MPM_AFFINE_FORM(A, W, K) \
    ((A) == MPM_TRANSFER_APIC && !((W) == 2 && (K) == 4) ? MPM_TRANSFER_APIC : MPM_TRANSFER_TPIC)

/* D_p = sum_i N_ip (x_i - x_p)(x_i - x_p)^T as (xx, xy, yy). */
MPM_INLINE void mpm_affine_D(const mpm_sim *s, int64_t p, double xr, double yr, double D[3],
                             const int W, const int K)
{
    double d0 = 0.0, d1 = 0.0, d2 = 0.0;
    if (W) {
        /* per block the sums factor: sum Sx Sy dx^2 = (sum Sx dx^2)(sum Sy), ... */
        MPM_AFFINE_BLOCKS(s, p, xr, yr, W, K, {
            double sx = 0.0, sxd = 0.0, sxdd = 0.0, sy = 0.0, syd = 0.0, sydd = 0.0;
            for (int i = 0; i < W; i++) {
                sx += Sx[i];
                sxd += Sx[i] * ox[i];
                sxdd += Sx[i] * ox[i] * ox[i];
                sy += Sy[i];
                syd += Sy[i] * oy[i];
                sydd += Sy[i] * oy[i] * oy[i];
            }
            d0 += sxdd * sy;
            d1 += sxd * syd;
            d2 += sx * sydd;
        });
    } else {
        MPM_FOR_ENTRIES_AT(s, p, xr, yr, W, K, {
            d0 += w * dx * dx;
            d1 += w * dx * dy;
            d2 += w * dy * dy;
        });
    }
    D[0] = d0;
    D[1] = d1;
    D[2] = d2;
}

/* The affine momentum matrix m_p A_p of particle p's scatter
 * m_p N_ip (v_p + A_p (x_i - x_p)): APIC A = B D^-1, TPIC A = C (M holds
 * the particle's B or C, row-major).  D_p is positive definite for the
 * schemes that reach here under APIC (uGIMP: D >= l^2/3 with the domain
 * half-size l; Gauss n >= 2: D >= F sum_q w_q dx0_q dx0_q^T F^T); a
 * degenerate D (det <= 0, which these schemes do not produce) drops the
 * affine part. */
MPM_INLINE void mpm_affine_matrix(const mpm_sim *s, int64_t p, int A, double m, double xr,
                                  double yr, const double M[4], double mA[4], const int W,
                                  const int K)
{
    if (A == MPM_TRANSFER_TPIC) {
        for (int c = 0; c < 4; c++) mA[c] = m * M[c];
        return;
    }
    double D[3];
    mpm_affine_D(s, p, xr, yr, D, W, K);
    const double det = D[0] * D[2] - D[1] * D[1];
    const double k = det > 0.0 ? m / det : 0.0;
    mA[0] = k * (M[0] * D[2] - M[1] * D[1]);
    mA[1] = k * (M[1] * D[0] - M[0] * D[1]);
    mA[2] = k * (M[2] * D[2] - M[3] * D[1]);
    mA[3] = k * (M[3] * D[0] - M[2] * D[1]);
}

/* m_i += N m (mm: the mass scattered, 0 when only momentum is remapped),
 * pi_i += N m v_p + the affine part of transfer A into mp (4 per node);
 * M is the particle's B (APIC) or C (TPIC), (xr, yr) the position its
 * stencil was computed at. */
MPM_INLINE void mpm_affine_momentum(const mpm_sim *s, int64_t p, int A, double *restrict mp,
                                    double mm, double m, double vx, double vy, double xr,
                                    double yr, const double M[4], const int W, const int K)
{
    const double mvx = m * vx, mvy = m * vy;
    double a[4];
    mpm_affine_matrix(s, p, MPM_AFFINE_FORM(A, W, K), m, xr, yr, M, a, W, K);
    if (W) {
        /* row by row: N (m v + A d) = Sy (Sx (m v + A_y dy) + A_x Sx dx) */
        MPM_AFFINE_BLOCKS(s, p, xr, yr, W, K, {
            double sm[MPM_AFFINE_WMAX], sd[MPM_AFFINE_WMAX];
            for (int i = 0; i < W; i++) {
                sm[i] = Sx[i] * mm;
                sd[i] = Sx[i] * ox[i];
            }
            for (int j = 0; j < W; j++) {
                double *restrict row = mp + 4 * (b_ + (size_t)(j * nxn_));
                const double px = mvx + a[1] * oy[j], py = mvy + a[3] * oy[j];
                for (int i = 0; i < W; i++) {
                    row[4 * i] += Sy[j] * sm[i];
                    row[4 * i + 1] += Sy[j] * (Sx[i] * px + a[0] * sd[i]);
                    row[4 * i + 2] += Sy[j] * (Sx[i] * py + a[2] * sd[i]);
                }
            }
        });
        return;
    }
    MPM_FOR_ENTRIES_AT(s, p, xr, yr, W, K, {
        double *q = mp + 4 * (size_t)nd;
        q[0] += w * mm;
        q[1] += w * (mvx + (a[0] * dx + a[1] * dy));
        q[2] += w * (mvy + (a[2] * dx + a[3] * dy));
    });
}

/* G2P of transfer A for particle p: the new affine matrix into M (APIC
 * form: B = sum_i N_ip w_i (x_i - x_p)^T; TPIC form: C = sum_i w_i (x)
 * dN_ip) from the
 * updated nodal velocities w (pairs at stride ws in val), with (xr, yr)
 * the position of the stencil.  Returns 1 when L (row-major) now holds the
 * velocity gradient of w (it was needed here), else 0. */
MPM_INLINE int mpm_affine_gather(const mpm_sim *s, int64_t p, int A, const double *restrict val,
                                 int ws, double xr, double yr, double M[4], double L[4],
                                 const int W, const int K)
{
    if (MPM_AFFINE_FORM(A, W, K) == MPM_TRANSFER_TPIC) {
        mpm_gather_L(s, p, val, ws, L, W, K);
        for (int c = 0; c < 4; c++) M[c] = L[c];
        return 1;
    }
    double b0 = 0.0, b1 = 0.0, b2 = 0.0, b3 = 0.0;
    if (W) {
        /* row by row: sum_j Sy (sum_i Sx w dx, dy sum_i Sx w) */
        MPM_AFFINE_BLOCKS(s, p, xr, yr, W, K, {
            for (int j = 0; j < W; j++) {
                const double *restrict row = val + (size_t)ws * (b_ + (size_t)(j * nxn_));
                double rx = 0.0, ry = 0.0, rxd = 0.0, ryd = 0.0;
                for (int i = 0; i < W; i++) {
                    const double wx = Sx[i] * row[ws * i], wy = Sx[i] * row[ws * i + 1];
                    rx += wx;
                    ry += wy;
                    rxd += wx * ox[i];
                    ryd += wy * ox[i];
                }
                b0 += Sy[j] * rxd;
                b1 += Sy[j] * oy[j] * rx;
                b2 += Sy[j] * ryd;
                b3 += Sy[j] * oy[j] * ry;
            }
        });
    } else MPM_FOR_ENTRIES_AT(s, p, xr, yr, W, K, {
        const double *q = val + (size_t)ws * (size_t)nd;
        const double wx = w * q[0], wy = w * q[1];
        b0 += wx * dx;
        b1 += wx * dy;
        b2 += wy * dx;
        b3 += wy * dy;
    });
    M[0] = b0;
    M[1] = b1;
    M[2] = b2;
    M[3] = b3;
    return 0;
}

#endif /* MPM_AFFINE_H */
