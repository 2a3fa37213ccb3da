/* Grid to particle: velocity and position update (seed Eq. 30 in its
 * dimensionally correct form) and the velocity gradient for the
 * constitutive update (transfer.h). */
#include "transfer.h"

/* v_p += dt sum a_i N_ip (FLIP), blended with sum v_i N_ip (PIC);
 * x_p += dt sum v_i N_ip with v_i = pi_i / m_i (corrected Eq. 30). */
MPM_INLINE int update_k(mpm_sim *s, const double *restrict aw, int64_t p, int with_stress,
                        int restencil, int *lost, int *moved, int r[4], const int64_t K)
{
    mpm_particles *P = &s->p;
    const int64_t n = P->n;
    const double dt = s->solver.dt, pic = s->solver.pic, flip = 1.0 - pic;
    const int32_t *restrict sn = s->sn + p * K;
    const double *restrict sw = s->sw + p * K;
    double ax = 0.0, ay = 0.0, wx = 0.0, wy = 0.0;
    for (int64_t k = 0; k < K; k++) {
        const double *q = aw + 4 * (size_t)sn[k];
        const double w = sw[k];
        ax += w * q[0];
        ay += w * q[1];
        wx += w * q[2];
        wy += w * q[3];
    }
    const double vx = flip * (P->vel[p] + dt * ax) + pic * wx;
    const double vy = flip * (P->vel[n + p] + dt * ay) + pic * wy;
    const double x = P->pos[p] + dt * wx, y = P->pos[n + p] + dt * wy;
    P->vel[p] = vx;
    P->vel[n + p] = vy;
    P->pos[p] = x;
    P->pos[n + p] = y;
    if (!(isfinite(vx) && isfinite(vy) && isfinite(x) && isfinite(y))) return MPM_ENONFINITE;
    int st = MPM_OK;
    if (with_stress) {
        double L[4];
        /* USL: the gradient of the updated velocity, (wx, wy) of aw */
        mpm_gather_L(aw + 2, 4, K, sn, s->sgx + p * K, s->sgy + p * K, L);
        st = mpm_constitutive(s, p, L);
    }
    /* The next step's stencil while the particle is in cache; a particle
     * that left the grid is reported by the next step's own pass. */
    if (restencil && mpm_bin_stencil(s, p, moved, r)) *lost = 1;
    return st;
}

MPM_INLINE int stress_k(mpm_sim *s, const double *restrict v, int64_t p, const int64_t K)
{
    double L[4];
    mpm_gather_L(v, 2, K, s->sn + p * K, s->sgx + p * K, s->sgy + p * K, L);
    return mpm_constitutive(s, p, L);
}

mpm_fault mpm_g2p_update(mpm_sim *s, int with_stress, int restencil)
{
    const double *aw = s->g.aw;
    const int64_t K = s->K, n = s->p.n;
    mpm_fault fault = {-1, MPM_OK};
    int lost = 0, moved = 0, reach[4] = {0, 0, 0, 0};
#pragma omp parallel num_threads(s->nthreads)
    {
        mpm_fault mine = {-1, MPM_OK};
        int ls = 0, mv = 0, r[4] = {0, 0, 0, 0};
#pragma omp for schedule(static)
        for (int64_t p = 0; p < n; p++) {
            int st;
            switch (K) {
            case 4: st = update_k(s, aw, p, with_stress, restencil, &ls, &mv, r, 4); break;
            case 9: st = update_k(s, aw, p, with_stress, restencil, &ls, &mv, r, 9); break;
            case 16: st = update_k(s, aw, p, with_stress, restencil, &ls, &mv, r, 16); break;
            default: st = update_k(s, aw, p, with_stress, restencil, &ls, &mv, r, K); break;
            }
            if (st != MPM_OK) mpm_fault_merge(&mine, (mpm_fault){p, st});
        }
#pragma omp critical(mpm_fault_g2p)
        {
            mpm_fault_merge(&fault, mine);
            lost |= ls;
            moved |= mv;
            for (int k = 0; k < 4; k++)
                if (r[k] > reach[k]) reach[k] = r[k];
        }
    }
    if (restencil && fault.p < 0 && !lost) {
        s->stencil_valid = 1;
        s->tiles_changed |= moved;
        for (int k = 0; k < 4; k++) s->reach[k] = reach[k];
    }
    return fault;
}

mpm_fault mpm_g2p_stress(mpm_sim *s)
{
    const double *v = s->g.v;
    const int64_t K = s->K, n = s->p.n;
    mpm_fault fault = {-1, MPM_OK};
#pragma omp parallel num_threads(s->nthreads)
    {
        mpm_fault mine = {-1, MPM_OK};
#pragma omp for schedule(static)
        for (int64_t p = 0; p < n; p++) {
            int st;
            switch (K) {
            case 4: st = stress_k(s, v, p, 4); break;
            case 9: st = stress_k(s, v, p, 9); break;
            default: st = stress_k(s, v, p, K); break;
            }
            if (st != MPM_OK) mpm_fault_merge(&mine, (mpm_fault){p, st});
        }
#pragma omp critical(mpm_fault_g2p)
        mpm_fault_merge(&fault, mine);
    }
    return fault;
}
