/* Particle to grid: mass, momentum and forces (seed Eqs. 14, 28).  All
 * scatters run in the coloured tile order of transfer.h. */
#include "affine.h"
#include "fbar.h"

/* f_i += -V_p sigma_p . dN_ip + m_p b N_ip, V_p = det(F) V0 (seed Eq. 14);
 * f holds (fx, fy) pairs per node (NULL: the force of p's field). */
MPM_INLINE void force_k(const mpm_sim *s, int64_t p, double bx, double by, double *restrict f,
                        double J, const int W, const int K)
{
    if (!f) f = mpm_field_of(s, p)->f;
    const mpm_particles *P = &s->p;
    const int64_t n = P->n;
    /* J: det F when the caller has it, else 0 */
    const double V = (J > 0.0 ? J : mpm_det2(P->F, n, p)) * P->vol0[p];
    const double sxx = V * P->stress[p], syy = V * P->stress[n + p];
    const double sxy = V * P->stress[3 * n + p];
    const double mbx = P->mass[p] * bx, mby = P->mass[p] * by;
    if (W) {
        mpm_tp_force(s, p, f, mbx, mby, sxx, syy, sxy, W, K);
        return;
    }
    MPM_FOR_ENTRIES(s, p, W, K, {
        double *q = f + 2 * (size_t)nd;
        q[0] += mbx * w - (sxx * gx + sxy * gy);
        q[1] += mby * w - (sxy * gx + syy * gy);
    });
}

/* m_i += N m_p, pi_i += N m_p v_p (seed Eq. 28) into the field of p; with
 * mass and a body field, also its contact data: the mass gradient
 * sum m_p dN_ip (York et al. 1999 normals), sum N m_p sigma_p and the
 * mass moment sum N m_p x_p.  A: the transfer's affine part of the
 * momentum (affine.h; 0 for FLIP).  Without mass (the MUSL remap) the
 * particles have moved by dt v_p since their stencils were computed, so the
 * affine offsets are taken from x_p - dt v_p (x_p^n up to round-off; not for
 * a centre put back on a wall, off by what the wall took). */
MPM_INLINE void mass_momentum_k(const mpm_sim *s, int64_t p, int with_mass, const int A,
                                const int W, const int K)
{
    const mpm_particles *P = &s->p;
    const mpm_nodal *nf = mpm_field_of(s, p);
    double *restrict mp = nf->mp;
    const double m = P->mass[p], mm = with_mass ? m : 0.0;
    const double mvx = m * P->vel[p], mvy = m * P->vel[P->n + p];
    if (A) {
        const int64_t n = P->n;
        const double back = with_mass ? 0.0 : s->dt;
        const double *Ap = P->affine;
        const double M[4] = {Ap[p], Ap[n + p], Ap[2 * n + p], Ap[3 * n + p]};
        mpm_affine_momentum(s, p, A, mp, mm, m, P->vel[p], P->vel[n + p],
                            P->pos[p] - back * P->vel[p], P->pos[n + p] - back * P->vel[n + p],
                            M, W, K);
    } else if (W) {
        mpm_tp_mass_momentum(s, p, mp, mm, mvx, mvy, W, K);
    } else {
        MPM_FOR_ENTRIES(s, p, W, K, {
            double *q = mp + 4 * (size_t)nd;
            q[0] += w * mm;
            q[1] += w * mvx;
            q[2] += w * mvy;
        });
    }
    if (with_mass && nf->cs) {
        const int64_t n = P->n;
        const double msx = m * P->stress[p], msy = m * P->stress[n + p];
        const double msxy = m * P->stress[3 * n + p];
        const double mx = m * P->pos[p], my = m * P->pos[n + p];
        double *restrict cs = nf->cs;
        MPM_FOR_ENTRIES(s, p, W, K, {
            double *q = cs + MPM_NCS * (size_t)nd;
            q[0] += m * gx;
            q[1] += m * gy;
            q[2] += w * msx;
            q[3] += w * msy;
            q[4] += w * msxy;
            q[5] += w * mx;
            q[6] += w * my;
        });
    }
}

MPM_INLINE void mass_momentum_force_k(const mpm_sim *s, int64_t p, int with_force, double bx,
                                      double by, const int A, const int W, const int K)
{
    mass_momentum_k(s, p, 1, A, W, K);
    if (with_force) force_k(s, p, bx, by, NULL, 0.0, W, K);
}

/* The affine transfers' passes, apart from FLIP's (whose parallel regions
 * stay as they were without them). */
MPM_HOT static void affine_mass_momentum(mpm_sim *s, int with_force, double bx, double by)
{
#pragma omp parallel num_threads(MPM_COLOUR_THREADS(s))
    {
        MPM_SWITCH_TRANSFER(s, MPM_SWITCH_STENCIL, s, MPM_COLOURED_LOOP, s,
                            mass_momentum_force_k, with_force, bx, by);
    }
}

MPM_HOT static void affine_momentum(mpm_sim *s)
{
#pragma omp parallel num_threads(MPM_COLOUR_THREADS(s))
    {
        MPM_SWITCH_TRANSFER(s, MPM_SWITCH_STENCIL, s, MPM_COLOURED_LOOP, s, mass_momentum_k, 0);
    }
}

MPM_HOT void mpm_p2g_mass_momentum(mpm_sim *s, int with_force)
{
    const double bx = s->solver.gravity[0], by = s->solver.gravity[1];
    if (s->solver.transfer != MPM_TRANSFER_FLIP) {
        affine_mass_momentum(s, with_force, bx, by);
        return;
    }
#pragma omp parallel num_threads(MPM_COLOUR_THREADS(s))
    {
        MPM_SWITCH_STENCIL(s, MPM_COLOURED_LOOP, s, mass_momentum_force_k, with_force, bx, by, 0);
    }
}

MPM_HOT void mpm_p2g_momentum(mpm_sim *s)
{
    if (s->solver.transfer != MPM_TRANSFER_FLIP) {
        affine_momentum(s);
        return;
    }
#pragma omp parallel num_threads(MPM_COLOUR_THREADS(s))
    {
        MPM_SWITCH_STENCIL(s, MPM_COLOURED_LOOP, s, mass_momentum_k, 0, 0);
    }
}

MPM_HOT void mpm_p2g_internal_force(mpm_sim *s)
{
    double *fi = s->g.fi;
#pragma omp parallel num_threads(MPM_COLOUR_THREADS(s))
    {
        MPM_SWITCH_STENCIL(s, MPM_COLOURED_LOOP, s, force_k, 0.0, 0.0, fi, 0.0);
    }
}

/* USF: velocity gradient from the nodal velocities (or F-bar's), constitutive update,
 * then the forces of the new stress, for a batch of particles of one tile
 * (perm[q0 .. q1)), one step at a time.  Each loop runs over independent
 * particles; the update, kept apart from the gather and the scatter, is
 * ready to be vectorised across particles (on its own the split measured
 * within noise: docs/MEASUREMENTS.md). */
MPM_INLINE void usf_k(mpm_sim *s, int64_t q0, int64_t q1, double bx, double by,
                      mpm_fault *fault, const int W, const int K)
{
    double L[4][MPM_BATCH], J[MPM_BATCH];
    const int64_t *restrict perm = s->perm;
    const int nq = (int)(q1 - q0);
    if (s->solver.fbar) {
        mpm_fbar_load(s, perm + q0, nq, L); /* the velocity gradients of mpm_fbar_average */
    } else {
        for (int i = 0; i < nq; i++) {
            const int64_t p = perm[q0 + i];
            double l[4];
            mpm_gather_L(s, p, mpm_field_of(s, p)->v, 2, l, W, K);
            for (int c = 0; c < 4; c++) L[c][i] = l[c];
        }
    }
    /* consecutive particles of one elastic material (the stable tile sort
     * keeps particles sorted at build in runs): the vectorised update */
    const int64_t p0 = perm[q0];
    const int32_t *restrict mat = s->p.material + p0;
    int one = perm[q1 - 1] - p0 == nq - 1 && s->mat[mat[0]].kind == MPM_MAT_ELASTIC;
    for (int i = 1; one && i < nq; i++) one = mat[i] == mat[0];
    if (one) {
        int code = MPM_OK;
        const int i = mpm_elastic_run(s, p0, nq, &s->mat[mat[0]], L, J, &code);
        if (i >= 0) mpm_fault_merge(fault, (mpm_fault){p0 + i, code});
    } else {
        for (int i = 0; i < nq; i++) {
            const int64_t p = perm[q0 + i];
            const double l[4] = {L[0][i], L[1][i], L[2][i], L[3][i]};
            J[i] = 0.0;
            const int st = mpm_constitutive(s, p, l, &J[i]);
            if (st != MPM_OK) mpm_fault_merge(fault, (mpm_fault){p, st});
        }
    }
    for (int i = 0; i < nq; i++) {
        const int64_t p = perm[q0 + i];
        force_k(s, p, bx, by, mpm_field_of(s, p)->f, J[i], W, K);
    }
}

MPM_HOT mpm_fault mpm_p2g_usf_stress_force(mpm_sim *s)
{
    const double bx = s->solver.gravity[0], by = s->solver.gravity[1];
    mpm_fault fault = {-1, MPM_OK};
#pragma omp parallel num_threads(MPM_COLOUR_THREADS(s))
    {
        mpm_fault mine = {-1, MPM_OK};
        MPM_SWITCH_STENCIL(s, MPM_COLOURED_BATCH, s, usf_k, bx, by, &mine);
#pragma omp critical(mpm_fault_usf)
        mpm_fault_merge(&fault, mine);
    }
    return fault;
}
