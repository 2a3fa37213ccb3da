/* F-bar: the volumetric part of every particle's deformation increment
 * averaged over its cell (solver.fbar; fbar.c holds the method and its
 * source).  An extra particle -> cell -> particle pass between the nodal
 * velocities and the stress update; the stress passes (p2g.c, g2p.c) then
 * take the velocity gradient it leaves instead of gathering one. */
#ifndef MPM_FBAR_H
#define MPM_FBAR_H

#include "transfer.h"

/* Start of a step with F-bar: allocate the work arrays on first use
 * (particles and the cell sums of every field of this step) and note each
 * particle's home cell at its position at the start of the step. */
mpm_status mpm_fbar_prepare(mpm_ctx *ctx, mpm_sim *s);
/* Gather every particle's velocity gradient from the nodal velocities of
 * the stress update (updated = 0: v; 1: the updated velocities of aw, USL),
 * average det(I + dt L) over each cell and leave the F-bar velocity
 * gradient in s->fb.L. */
void mpm_fbar_average(mpm_sim *s, int updated);
void mpm_fbar_release(mpm_sim *s);
/* L[c][i] = component c of the F-bar velocity gradient of particle pp[i],
 * i < nq (the batches of the USF pass, p2g.c). */
void mpm_fbar_load(const mpm_sim *s, const int64_t *pp, int nq, double L[4][MPM_BATCH]);

/* The velocity gradient of particle p's stress update: the F-bar one of
 * this step when Lb = s->fb.L (row-major per particle, component-major
 * over particles), else gathered from v (stride vs; seed Eq. 23).  Lb is
 * fixed for a whole pass (NULL without F-bar). */
MPM_INLINE void mpm_stress_L(const mpm_sim *s, int64_t p, const double *restrict Lb,
                             const double *restrict v, int vs, double L[4], const int W,
                             const int K)
{
    if (Lb) {
        const int64_t n = s->p.n;
        for (int c = 0; c < 4; c++) L[c] = Lb[c * n + p];
        return;
    }
    mpm_gather_L(s, p, v, vs, L, W, K);
}

#endif /* MPM_FBAR_H */
