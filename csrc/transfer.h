/* Loop helpers shared by the transfer files (p2g.c, g2p.c). */
#ifndef MPM_TRANSFER_H
#define MPM_TRANSFER_H

#include "interp.h"
#include "materials.h"

#ifdef _OPENMP
#include <omp.h>
#endif

/* Call fn(..., W, K) with the stencil shape as compile-time constants, so
 * that the entry loops unroll: W = 2 (MPM, Gauss) or 3 (uGIMP) for K / W^2
 * tensor-product blocks (Gauss: K = 4, 16, 36, 64, a block per point),
 * W = 0 for general entries. */
#define MPM_SWITCH_STENCIL(s, fn, ...)                            \
    switch ((s)->interp.tp * 1000 + (int)(s)->K) {                \
    case 2004: fn(__VA_ARGS__, 2, 4); break;                      \
    case 3009: fn(__VA_ARGS__, 3, 9); break;                      \
    case 2016: fn(__VA_ARGS__, 2, 16); break;                     \
    case 2036: fn(__VA_ARGS__, 2, 36); break;                     \
    case 2064: fn(__VA_ARGS__, 2, 64); break;                     \
    default: fn(__VA_ARGS__, 0, (int)(s)->K); break;              \
    }

/* Tensor-product stencils (W = 2: MPM and each Gauss point, W = 3: uGIMP).
 * Block bl of particle p has W x W nodes from node sn[p * nb + bl] (rows of
 * nxn nodes) and the 1D factors Sx[W], dSx[W], Sy[W], dSy[W], with
 * N_ip = Sx Sy, dN_ip/dx = dSx Sy and dN_ip/dy = Sx dSy.  For W = 3 all
 * four are stored (MPM_TP_VALS = 12 per block); for W = 2 only Sx and Sy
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
 * w (N_ip), gx, gy (dN_ip/dx, dN_ip/dy) in the body.  The order is the
 * same for tensor-product blocks (block by block, rows of nodes, x
 * fastest) and for the general entries they expand to. */
#define MPM_FOR_ENTRIES(s, p, W, K, ...)                                                  \
    do {                                                                                  \
        if ((W) == 0) {                                                                   \
            const int32_t *restrict en_ = (s)->sn + (size_t)(p) * (K);                    \
            const double *restrict ew_ = (s)->sw + (size_t)(p) * 3 * (K);                 \
            for (int k_ = 0; k_ < (K); k_++) {                                            \
                const int32_t nd = en_[k_];                                               \
                const double w = ew_[k_], gx = ew_[(K) + k_], gy = ew_[2 * (K) + k_];     \
                (void)w; (void)gx; (void)gy;                                              \
                __VA_ARGS__                                                               \
            }                                                                             \
        } else {                                                                          \
            const int nb_ = (W) ? (K) / ((W) * (W)) : 0;                                  \
            for (int bl_ = 0; bl_ < nb_; bl_++) {                                         \
                MPM_TP_BLOCK(s, p, W, nb_, bl_);                                          \
                for (int jb_ = 0; jb_ < (W); jb_++)                                       \
                    for (int ia_ = 0; ia_ < (W); ia_++) {                                 \
                        const int32_t nd = (int32_t)b_ + jb_ * nxn_ + ia_;                \
                        const double w = Sx[ia_] * Sy[jb_];                               \
                        const double gx = dSx[ia_] * Sy[jb_];                             \
                        const double gy = Sx[ia_] * dSy[jb_];                             \
                        (void)w; (void)gx; (void)gy;                                      \
                        __VA_ARGS__                                                       \
                    }                                                                     \
            }                                                                             \
        }                                                                                 \
    } while (0)

/* This thread's share [*k0, *k1) of colour c's tile list: contiguous
 * runs of tiles holding equal numbers of particles (cprefix, from the tile
 * sort).  Contiguous shares keep a thread's particles and nodes together
 * in memory; measured against tile-by-tile dynamic scheduling, 2 threads
 * ran 16-18 % faster (MPM, uGIMP, 100k). */
static inline void mpm_colour_share(const mpm_sim *s, int c, int64_t *k0, int64_t *k1)
{
#ifdef _OPENMP
    const int64_t T = omp_get_num_threads(), me = omp_get_thread_num();
#else
    const int64_t T = 1, me = 0;
#endif
    const int64_t *pre = s->cprefix[c], n = s->n_ctiles[c];
    int64_t b[2];
    for (int e = 0; e < 2; e++) {
        /* first tile whose particles start at or after the share's target */
        const int64_t target = pre[n] * (me + e) / T;
        int64_t lo = 0, hi = n;
        while (lo < hi) {
            const int64_t mid = lo + (hi - lo) / 2;
            if (pre[mid] < target) lo = mid + 1;
            else hi = mid;
        }
        b[e] = lo;
    }
    *k0 = b[0];
    *k1 = me == T - 1 ? n : b[1];
}

/* Visit the particles tile by tile, in the 2 x 2 colour order: within one
 * colour no two tiles write the same node, so tiles run on different
 * threads without atomics, and every node receives its contributions in
 * the same order (colour, tile, particle index) for any thread count.
 * Must run inside a parallel region; `p` is the particle in the body. */
#define MPM_FOR_COLOURED_TILES(s, ...)                                               \
    for (int c_ = 0; c_ < 4; c_++) {                                                \
        int64_t k0_, k1_;                                                           \
        mpm_colour_share(s, c_, &k0_, &k1_);                                        \
        for (int64_t k_ = k0_; k_ < k1_; k_++) {                                    \
            const int64_t t_ = (s)->ctiles[c_][k_];                                 \
            __VA_ARGS__                                                             \
        }                                                                           \
        _Pragma("omp barrier")                                                      \
    }
#define MPM_FOR_COLOURED(s, ...)                                                     \
    MPM_FOR_COLOURED_TILES(s, {                                                     \
        for (int64_t q_ = (s)->tile_start[t_]; q_ < (s)->tile_start[t_ + 1]; q_++) { \
            const int64_t p = (s)->perm[q_];                                        \
            __VA_ARGS__                                                             \
        }                                                                           \
    })

/* The particle loops of a pass with the kernel fn(s, p, args..., W, K)
 * inside, one loop per stencil shape (MPM_SWITCH_STENCIL(s,
 * MPM_COLOURED_LOOP, s, fn, args...)): the shape is chosen once per pass,
 * not per particle.  MPM_COLOURED_LOOP scatters in the coloured tile order,
 * MPM_PARTICLE_LOOP visits the particles in index order (no scatter).  Both
 * must run inside a parallel region. */
#define MPM_COLOURED_LOOP(s, fn, ...) MPM_FOR_COLOURED(s, { fn(s, p, __VA_ARGS__); })
/* As MPM_COLOURED_LOOP, for a kernel fn(s, q0, q1, args..., W, K) that takes
 * the particles perm[q0 .. q1) of one tile, at most MPM_BATCH at a time. */
#define MPM_BATCH 64
#define MPM_COLOURED_BATCH(s, fn, ...)                                               \
    MPM_FOR_COLOURED_TILES(s, {                                                     \
        const int64_t e_ = (s)->tile_start[t_ + 1];                                 \
        for (int64_t q_ = (s)->tile_start[t_]; q_ < e_; q_ += MPM_BATCH)             \
            fn(s, q_, q_ + MPM_BATCH < e_ ? q_ + MPM_BATCH : e_, __VA_ARGS__);       \
    })
#define MPM_PARTICLE_LOOP(s, fn, ...)                                   \
    do {                                                                \
        const int64_t np_ = (s)->p.n;                                   \
        _Pragma("omp for schedule(static)")                             \
        for (int64_t p = 0; p < np_; p++) fn(s, p, __VA_ARGS__);       \
    } while (0)

/* Threads of the coloured loops: one when a stencil reaches too far. */
#define MPM_COLOUR_THREADS(s) ((s)->serial ? 1 : (s)->nthreads)

/* Keep the fault of the lowest particle index (deterministic). */
static inline void mpm_fault_merge(mpm_fault *into, mpm_fault f)
{
    if (f.p >= 0 && (into->p < 0 || f.p < into->p)) *into = f;
}

/* All four finite: x - x is +0 for finite x and NaN for inf or NaN (one
 * vector of subtractions instead of four classifications). */
static inline int mpm_finite4(double a, double b, double c, double d)
{
    return (a - a) + (b - b) + (c - c) + (d - d) == 0.0;
}

static inline double mpm_det2(const double *F, int64_t n, int64_t p)
{
    return F[p] * F[3 * n + p] - F[n + p] * F[2 * n + p];
}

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
 * the store buffer (measured: the mass pass took 45 % longer). */
MPM_INLINE void mpm_tp_mass_momentum(const mpm_sim *s, int64_t p, double *restrict mp,
                                     double m, double px, double py, const int W, const int K)
{
    const int NB = K / (W * W);
    for (int bl = 0; bl < NB; bl++) {
        MPM_TP_BLOCK(s, p, W, NB, bl);
        double am[3], ax[3], ay[3];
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
        double ax[3], ay[3], bx[3], by[3];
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

/* F and stress update of particle p from its velocity gradient L (row-major):
 * F <- (I + dt L) F (seed Eqs. 20-23), trial stress and return by the
 * material (Eqs. 24-26), objective push-forward (Eq. 27).  *Jnew (if not
 * NULL) = det F of the updated F (valid when F was updated: J > 0).
 * mpm_elastic_run repeats the elastic case as one loop over particles (the
 * compiler vectorises it only with the operations written out in the loop;
 * with them in shared helpers it did not): keep the two in step. */
MPM_INLINE int mpm_constitutive(mpm_sim *s, int64_t p, const double L[4], double *Jnew)
{
    mpm_particles *P = &s->p;
    const int64_t n = P->n;
    const double dt = s->dt;
    /* dF = I + dt L (seed Eq. 23); F <- dF F (Eq. 20) */
    const double d11 = 1.0 + dt * L[0], d12 = dt * L[1], d21 = dt * L[2], d22 = 1.0 + dt * L[3];
    double *F = P->F;
    const double f11 = F[p], f12 = F[n + p], f21 = F[2 * n + p], f22 = F[3 * n + p];
    const double g11 = d11 * f11 + d12 * f21, g12 = d11 * f12 + d12 * f22;
    const double g21 = d21 * f11 + d22 * f21, g22 = d21 * f12 + d22 * f22;
    const double J = g11 * g22 - g12 * g21;
    if (!(J > 0.0)) return isfinite(J) ? MPM_EJACOBIAN : MPM_ENONFINITE;
    if (Jnew) *Jnew = J;
    F[p] = g11;
    F[n + p] = g12;
    F[2 * n + p] = g21;
    F[3 * n + p] = g22;

    /* Reference state S := sigma^k; trial S + dt C : eps_dot (Eqs. 24-26),
     * plane strain (de_zz = 0), tensor shear. */
    double *sig = P->stress;
    double S[4];
    const double de[4] = {dt * L[0], dt * L[3], 0.0, 0.5 * dt * (L[1] + L[2])};
    const mpm_material *m = &s->mat[P->material[p]];
    if (m->J_cut > 0.0 && J >= m->J_cut && P->state[2 * n + p] == 0.0) {
        /* dilation cut-off reached: no dilation from now on; the point
         * joins a new body at the end of the step (mpm_cutoff_apply) */
        P->state[2 * n + p] = 1.0;
#pragma omp atomic write
        s->cut_pending = 1;
    }
    if (m->kind == MPM_MAT_ELASTIC) {
        /* in registers: filling S element by element and adding to it as a
         * vector stalled on store forwarding (a quarter of this pass) */
        const double lt = m->lam * (de[0] + de[1]), g2 = 2.0 * m->G;
        S[0] = sig[p] + (lt + g2 * de[0]);
        S[1] = sig[n + p] + (lt + g2 * de[1]);
        S[2] = sig[2 * n + p] + lt;
        S[3] = sig[3 * n + p] + g2 * de[3];
    } else {
        S[0] = sig[p];
        S[1] = sig[n + p];
        S[2] = sig[2 * n + p];
        S[3] = sig[3 * n + p];
        const int st = mpm_material_update(m, P->state + p, n, de, S);
        if (st != MPM_OK) return st;
    }

    /* Objective push-forward sigma = dF S dF^T / dJ (Eq. 27 with the
     * transpose; REFERENCES.md Section 0).  sigma_zz is not pushed forward:
     * dF has no out-of-plane part, and dividing by dJ would make sigma_zz
     * drift under a rigid spin by 1 / (1 + w^2 dt^2) per step. */
    const double dJ = d11 * d22 - d12 * d21;
    const double inv = 1.0 / dJ;
    const double a11 = d11 * S[0] + d12 * S[3], a12 = d11 * S[3] + d12 * S[1];
    const double a21 = d21 * S[0] + d22 * S[3], a22 = d21 * S[3] + d22 * S[1];
    const double sxx = (a11 * d11 + a12 * d12) * inv;
    const double syy = (a21 * d21 + a22 * d22) * inv;
    const double sxy = (a11 * d21 + a12 * d22) * inv;
    if (!mpm_finite4(sxx, syy, sxy, S[2]))
        return MPM_ENONFINITE;
    sig[p] = sxx;
    sig[n + p] = syy;
    sig[2 * n + p] = S[2];
    sig[3 * n + p] = sxy;
    return MPM_OK;
}

/* The elastic case of mpm_constitutive for the nq consecutive particles
 * p0 .. p0 + nq - 1, all of material m (linear elastic), vectorised across
 * the particles; L holds their velocity gradients by component (L[c][i]).
 * The same operations as mpm_constitutive (no contraction to FMA under
 * -std=c99), so the results are the same bit for bit.  Jn[i] = det F.
 * Returns the first failing i (its status in *code), or -1. */
MPM_INLINE int mpm_elastic_run(mpm_sim *s, int64_t p0, int nq, const mpm_material *m,
                               double L[4][MPM_BATCH], double *Jn, int *code)
{
    const int64_t n = s->p.n;
    double *restrict F0 = s->p.F + p0, *restrict F1 = F0 + n, *restrict F2 = F0 + 2 * n,
                     *restrict F3 = F0 + 3 * n;
    double *restrict S0 = s->p.stress + p0, *restrict S1 = S0 + n, *restrict S2 = S0 + 2 * n,
                     *restrict S3 = S0 + 3 * n;
    const double *restrict L0 = L[0], *restrict L1 = L[1], *restrict L2 = L[2],
                           *restrict L3 = L[3];
    const double dt = s->dt, lam = m->lam, g2 = 2.0 * m->G;
    unsigned char bad[MPM_BATCH];
    _Pragma("omp simd")
    for (int i = 0; i < nq; i++) {
        const double d11 = 1.0 + dt * L0[i], d12 = dt * L1[i], d21 = dt * L2[i];
        const double d22 = 1.0 + dt * L3[i];
        const double f11 = F0[i], f12 = F1[i], f21 = F2[i], f22 = F3[i];
        const double g11 = d11 * f11 + d12 * f21, g12 = d11 * f12 + d12 * f22;
        const double g21 = d21 * f11 + d22 * f21, g22 = d21 * f12 + d22 * f22;
        const double J = g11 * g22 - g12 * g21;
        const double de0 = dt * L0[i], de1 = dt * L3[i], de3 = 0.5 * dt * (L1[i] + L2[i]);
        const double lt = lam * (de0 + de1);
        const double t0 = S0[i] + (lt + g2 * de0), t1 = S1[i] + (lt + g2 * de1);
        const double t2 = S2[i] + lt, t3 = S3[i] + g2 * de3;
        const double dJ = d11 * d22 - d12 * d21;
        const double inv = 1.0 / dJ;
        const double a11 = d11 * t0 + d12 * t3, a12 = d11 * t3 + d12 * t1;
        const double a21 = d21 * t0 + d22 * t3, a22 = d21 * t3 + d22 * t1;
        const double sxx = (a11 * d11 + a12 * d12) * inv;
        const double syy = (a21 * d21 + a22 * d22) * inv;
        const double sxy = (a11 * d21 + a12 * d22) * inv;
        const int okF = J > 0.0, ok = okF && mpm_finite4(sxx, syy, sxy, t2);
        bad[i] = (unsigned char)!ok;
        Jn[i] = J;
        F0[i] = okF ? g11 : f11;
        F1[i] = okF ? g12 : f12;
        F2[i] = okF ? g21 : f21;
        F3[i] = okF ? g22 : f22;
        S0[i] = ok ? sxx : S0[i];
        S1[i] = ok ? syy : S1[i];
        S2[i] = ok ? t2 : S2[i];
        S3[i] = ok ? sxy : S3[i];
    }
    for (int i = 0; i < nq; i++)
        if (bad[i]) {
            *code = !(Jn[i] > 0.0) && isfinite(Jn[i]) ? MPM_EJACOBIAN : MPM_ENONFINITE;
            return i;
        }
    return -1;
}

#endif /* MPM_TRANSFER_H */
