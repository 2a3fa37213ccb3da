/* The constitutive update of a material point (seed Eqs. 20-27): the
 * deformation gradient F <- (I + dt L) F, the trial stress and return of
 * the point's material (materials.h), and the objective push-forward. */
#ifndef MPM_CONSTITUTIVE_H
#define MPM_CONSTITUTIVE_H

#include "materials.h"
#include "schedule.h"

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
    if (mpm_material_cutoff_reached(m, P->state + p, n, J)) {
        /* no dilation from now on; the point joins a new body at the end
         * of the step (mpm_cutoff_apply) */
#pragma omp atomic write
        s->cut_pending = 1;
    }
    if (m->kind == MPM_MAT_ELASTIC) {
        /* in registers: filling S element by element and adding to it as a
         * vector stalled on store forwarding (a quarter of this pass) */
        MPM_ELASTIC_TRIAL(m->lam, 2.0 * m->G, de[0], de[1], de[3], sig[p], sig[n + p],
                          sig[2 * n + p], sig[3 * n + p], S[0], S[1], S[2], S[3]);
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
        double t0, t1, t2, t3;
        MPM_ELASTIC_TRIAL(lam, g2, de0, de1, de3, S0[i], S1[i], S2[i], S3[i], t0, t1, t2, t3);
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

#endif /* MPM_CONSTITUTIVE_H */
