/* Particle to grid: mass, momentum and forces (seed Eqs. 14, 28).  All
 * scatters run in the coloured tile order of transfer.h. */
#include "transfer.h"

/* f_i += -V_p sigma_p . dN_ip + m_p b N_ip, V_p = det(F) V0 (seed Eq. 14);
 * f holds (fx, fy) pairs per node. */
MPM_INLINE void force_k(const mpm_particles *P, int64_t p, const int32_t *restrict sn,
                        const double *restrict sw, const double *restrict sgx,
                        const double *restrict sgy, double bx, double by, double *restrict f,
                        const int64_t K)
{
    const int64_t n = P->n;
    const double V = mpm_det2(P->F, n, p) * P->vol0[p];
    const double sxx = V * P->stress[p], syy = V * P->stress[n + p];
    const double sxy = V * P->stress[3 * n + p];
    const double mbx = P->mass[p] * bx, mby = P->mass[p] * by;
    for (int64_t k = 0; k < K; k++) {
        double *q = f + 2 * (size_t)sn[k];
        q[0] += mbx * sw[k] - (sxx * sgx[k] + sxy * sgy[k]);
        q[1] += mby * sw[k] - (sxy * sgx[k] + syy * sgy[k]);
    }
}

/* m_i += N m_p, pi_i += N m_p v_p (seed Eq. 28); mp holds (m, px, py, -). */
MPM_INLINE void mass_momentum_k(double *restrict mp, const mpm_particles *P, int64_t p,
                                const int32_t *restrict sn, const double *restrict sw,
                                double with_mass, const int64_t K)
{
    const double m = P->mass[p], mm = m * with_mass;
    const double mvx = m * P->vel[p], mvy = m * P->vel[P->n + p];
    for (int64_t k = 0; k < K; k++) {
        double *q = mp + 4 * (size_t)sn[k];
        const double w = sw[k];
        q[0] += w * mm;
        q[1] += w * mvx;
        q[2] += w * mvy;
        q[3] += 0.0 * w;
    }
}

#define STENCIL(s, p)                                                                    \
    const int32_t *sn = (s)->sn + (p) * K;                                               \
    const double *sw = (s)->sw + (p) * K, *sgx = (s)->sgx + (p) * K, *sgy = (s)->sgy + (p) * K; \
    (void)sgx;                                                                           \
    (void)sgy

void mpm_p2g_mass_momentum(mpm_sim *s, int with_force)
{
    mpm_grid *g = &s->g;
    const mpm_particles *P = &s->p;
    const int64_t K = s->K;
    const double bx = s->solver.gravity[0], by = s->solver.gravity[1];
    double *mp = g->mp, *f = g->f;
#pragma omp parallel num_threads(MPM_COLOUR_THREADS(s))
    {
        MPM_FOR_COLOURED(s, {
            STENCIL(s, p);
            MPM_SWITCH_K(K, mass_momentum_k, mp, P, p, sn, sw, 1.0);
            if (with_force) {
                MPM_SWITCH_K(K, force_k, P, p, sn, sw, sgx, sgy, bx, by, f);
            }
        })
    }
}

void mpm_p2g_momentum(mpm_sim *s)
{
    const mpm_particles *P = &s->p;
    const int64_t K = s->K;
    double *mp = s->g.mp;
#pragma omp parallel num_threads(MPM_COLOUR_THREADS(s))
    {
        MPM_FOR_COLOURED(s, {
            STENCIL(s, p);
            MPM_SWITCH_K(K, mass_momentum_k, mp, P, p, sn, sw, 0.0);
        })
    }
}

void mpm_p2g_internal_force(mpm_sim *s)
{
    const mpm_particles *P = &s->p;
    const int64_t K = s->K;
    double *fi = s->g.fi;
#pragma omp parallel num_threads(MPM_COLOUR_THREADS(s))
    {
        MPM_FOR_COLOURED(s, {
            STENCIL(s, p);
            MPM_SWITCH_K(K, force_k, P, p, sn, sw, sgx, sgy, 0.0, 0.0, fi);
        })
    }
}

/* USF: velocity gradient from the nodal velocities, constitutive update,
 * then the forces of the new stress, in one pass over the particle. */
MPM_INLINE int usf_k(mpm_sim *s, const double *restrict v, double *restrict f, int64_t p,
                     const int32_t *sn, const double *sw, const double *sgx, const double *sgy,
                     double bx, double by, const int64_t K)
{
    double L[4];
    mpm_gather_L(v, 2, K, sn, sgx, sgy, L);
    const int st = mpm_constitutive(s, p, L);
    force_k(&s->p, p, sn, sw, sgx, sgy, bx, by, f, K);
    return st;
}

mpm_fault mpm_p2g_usf_stress_force(mpm_sim *s)
{
    const int64_t K = s->K;
    const double bx = s->solver.gravity[0], by = s->solver.gravity[1];
    const double *v = s->g.v;
    double *f = s->g.f;
    mpm_fault fault = {-1, MPM_OK};
#pragma omp parallel num_threads(MPM_COLOUR_THREADS(s))
    {
        mpm_fault mine = {-1, MPM_OK};
        MPM_FOR_COLOURED(s, {
            STENCIL(s, p);
            int st = MPM_OK;
            switch (K) {
            case 4: st = usf_k(s, v, f, p, sn, sw, sgx, sgy, bx, by, 4); break;
            case 9: st = usf_k(s, v, f, p, sn, sw, sgx, sgy, bx, by, 9); break;
            case 16: st = usf_k(s, v, f, p, sn, sw, sgx, sgy, bx, by, 16); break;
            default: st = usf_k(s, v, f, p, sn, sw, sgx, sgy, bx, by, K); break;
            }
            if (st != MPM_OK) mpm_fault_merge(&mine, (mpm_fault){p, st});
        })
#pragma omp critical(mpm_fault_usf)
        mpm_fault_merge(&fault, mine);
    }
    return fault;
}
