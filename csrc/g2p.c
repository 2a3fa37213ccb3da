/* Grid to particle: velocity and position update (seed Eq. 30 in its
 * dimensionally correct form) and the velocity gradient for the
 * constitutive update (transfer.h). */
#include "affine.h"
#include "fbar.h"

/* Reduction of the per-thread results of a particle pass. */
typedef struct {
    mpm_fault fault;
    double smax; /* max c_p + |v_p| (automatic time step) */
} pass_result;

static void pass_merge(pass_result *into, const pass_result *r)
{
    mpm_fault_merge(&into->fault, r->fault);
    if (r->smax > into->smax) into->smax = r->smax;
}

/* v_p += dt sum a_i N_ip (FLIP), blended with sum v_i N_ip (PIC);
 * x_p += dt sum v_i N_ip with v_i = pi_i / m_i (corrected Eq. 30).
 * USL: then the stress update from the updated nodal velocities.  The
 * next step's stencils are computed in a pass of their own (step.c): fused
 * into this loop they cost more than the two loops apart
 * (docs/MEASUREMENTS.md), the loop being too long for the out-of-order
 * window to overlap consecutive particles. */
MPM_INLINE void update_k(mpm_sim *s, int64_t p, int with_stress, pass_result *r,
                         const int A, const int W, const int K)
{
    const double *restrict aw = mpm_field_of(s, p)->aw;
    mpm_particles *P = &s->p;
    const int64_t n = P->n;
    const double dt = s->dt, pic = s->solver.pic, flip = 1.0 - pic;
    double a[4], L[4];
    int have_L = 0;
    mpm_interp4(s, p, aw, a, W, K);
    const double ax = a[0], ay = a[1], wx = a[2], wy = a[3];
    double vx, vy;
    if (A) {
        /* APIC, TPIC: v_p = sum N_ip w_i and the new B_p or C_p (affine.h) */
        double M[4];
        have_L = mpm_affine_gather(s, p, A, aw + 2, 4, P->pos[p], P->pos[n + p], M, L, W, K);
        for (int c = 0; c < 4; c++) P->affine[c * n + p] = M[c];
        vx = wx;
        vy = wy;
    } else {
        vx = flip * (P->vel[p] + dt * ax) + pic * wx;
        vy = flip * (P->vel[n + p] + dt * ay) + pic * wy;
    }
    const double x = P->pos[p] + dt * wx, y = P->pos[n + p] + dt * wy;
    const mpm_grid *g = &s->g;
    P->vel[p] = vx;
    P->vel[n + p] = vy;
    /* back on the wall if the update carried the centre past it (grid.c) */
    P->pos[p] = fmin(fmax(x, g->wlo[0]), g->whi[0]);
    P->pos[n + p] = fmin(fmax(y, g->wlo[1]), g->whi[1]);
    if (!mpm_finite4(vx, vy, x, y)) {
        P->pos[p] = x;
        P->pos[n + p] = y;
        mpm_fault_merge(&r->fault, (mpm_fault){p, MPM_ENONFINITE});
        return;
    }
    if (with_stress) {
        if (!have_L) mpm_gather_L(s, p, aw + 2, 4, L, W, K); /* (wx, wy) of aw */
        const int st = mpm_constitutive(s, p, L, NULL);
        if (st != MPM_OK) mpm_fault_merge(&r->fault, (mpm_fault){p, st});
    }
    if (s->solver.courant > 0.0) {
        const double sp = mpm_signal_speed(s, p);
        if (sp > r->smax) r->smax = sp;
    }
}

/* The affine transfers' pass, apart from FLIP's (whose parallel region
 * stays as it was without them). */
MPM_HOT static pass_result affine_update(mpm_sim *s, int with_stress)
{
    pass_result all = {{-1, MPM_OK}, 0.0};
#pragma omp parallel num_threads(s->nthreads)
    {
        pass_result mine = {{-1, MPM_OK}, 0.0};
        MPM_SWITCH_TRANSFER(s, MPM_SWITCH_STENCIL, s, MPM_PARTICLE_LOOP, s, update_k,
                            with_stress, &mine);
#pragma omp critical(mpm_g2p_affine)
        pass_merge(&all, &mine);
    }
    return all;
}

MPM_HOT mpm_fault mpm_g2p_update(mpm_sim *s, int with_stress)
{
    pass_result all = {{-1, MPM_OK}, 0.0};
    if (s->solver.transfer != MPM_TRANSFER_FLIP) {
        all = affine_update(s, with_stress);
        s->smax = all.smax;
        return all.fault;
    }
#pragma omp parallel num_threads(s->nthreads)
    {
        pass_result mine = {{-1, MPM_OK}, 0.0};
        MPM_SWITCH_STENCIL(s, MPM_PARTICLE_LOOP, s, update_k, with_stress, &mine, 0);
#pragma omp critical(mpm_g2p)
        pass_merge(&all, &mine);
    }
    s->smax = all.smax;
    return all.fault;
}

MPM_INLINE void stress_k(mpm_sim *s, int64_t p, const double *restrict Lb, mpm_fault *fault,
                         const int W, const int K)
{
    double L[4];
    mpm_stress_L(s, p, Lb, mpm_field_of(s, p)->v, 2, L, W, K);
    const int st = mpm_constitutive(s, p, L, NULL);
    if (st != MPM_OK) mpm_fault_merge(fault, (mpm_fault){p, st});
}

MPM_HOT mpm_fault mpm_g2p_stress(mpm_sim *s)
{
    const double *Lb = s->solver.fbar ? s->fb.L : NULL; /* F-bar: mpm_fbar_average's L */
    mpm_fault fault = {-1, MPM_OK};
#pragma omp parallel num_threads(s->nthreads)
    {
        mpm_fault mine = {-1, MPM_OK};
        MPM_SWITCH_STENCIL(s, MPM_PARTICLE_LOOP, s, stress_k, Lb, &mine);
#pragma omp critical(mpm_fault_g2p)
        mpm_fault_merge(&fault, mine);
    }
    return fault;
}
