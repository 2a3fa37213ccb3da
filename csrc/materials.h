/* Material dispatch used inside the particle loops.  The common models are
 * inlined here (no call through a pointer in the hot loop); any other kind
 * goes through the table of materials.c. */
#ifndef MPM_MATERIALS_H
#define MPM_MATERIALS_H

#include "mohr_coulomb.h"
#include "mpm_internal.h"

/* Linear isotropic elasticity in plane strain (de_zz = 0), seed Eqs.
 * 25-26: t = s + C : de for de = (xx, yy, xy) with tensor shear, lambda =
 * lam and 2 G = g2.  The one statement of the law: a macro, so that the
 * vectorised loop of mpm_elastic_run (constitutive.h) keeps it inline. */
#define MPM_ELASTIC_TRIAL(lam, g2, de0, de1, de3, s0, s1, s2, s3, t0, t1, t2, t3) \
    do {                                                                       \
        const double lt_ = (lam) * ((de0) + (de1));                            \
        (t0) = (s0) + (lt_ + (g2) * (de0));                                    \
        (t1) = (s1) + (lt_ + (g2) * (de1));                                    \
        (t2) = (s2) + lt_;                                                     \
        (t3) = (s3) + (g2) * (de3);                                            \
    } while (0)

/* The elastic trial in place: s <- s + C : de, de = (xx, yy, zz, xy) with
 * de_zz = 0 (every caller is plane strain). */
static inline int mpm_elastic_update(const mpm_material *m, double *state, int64_t sstride,
                                     const double de[4], double s[4])
{
    (void)state;
    (void)sstride;
    MPM_ELASTIC_TRIAL(m->lam, 2.0 * m->G, de[0], de[1], de[3], s[0], s[1], s[2], s[3], s[0],
                      s[1], s[2], s[3]);
    return MPM_OK;
}

/* Dilation cut-off (seed Section 3.2): a point whose void ratio e = (1 +
 * e0) J - 1 reaches e_max (J >= J_cut) stops dilating and joins a new,
 * loose body.  State slot MPM_STATE_CUT: 0 dense, 1 reached in this step,
 * 2 moved to its loose body. */
enum { MPM_STATE_CUT = 2 };

/* Flag the point if J reaches the cut-off now; returns 1 if it did. */
static inline int mpm_material_cutoff_reached(const mpm_material *m, double *state,
                                              int64_t sstride, double J)
{
    if (!(m->J_cut > 0.0 && J >= m->J_cut && state[MPM_STATE_CUT * sstride] == 0.0)) return 0;
    state[MPM_STATE_CUT * sstride] = 1.0;
    return 1;
}

/* Flagged in this step and not yet moved to its loose body. */
static inline int mpm_material_cutoff_pending(const mpm_material *m, const double *state,
                                              int64_t sstride)
{
    return state[MPM_STATE_CUT * sstride] == 1.0 && m->J_cut > 0.0;
}

static inline void mpm_material_cutoff_moved(double *state, int64_t sstride)
{
    state[MPM_STATE_CUT * sstride] = 2.0;
}

/* Friction of the loose body against the body it came from: tan phi. */
static inline double mpm_material_cut_friction(const mpm_material *m)
{
    return tan(m->prm[3] * 3.14159265358979323846 / 180.0);
}

/* Mohr-Coulomb: elastic trial and return (mohr_coulomb.h, inlined here so
 * that the stresses stay in registers); state 0 gains the equivalent plastic
 * strain sqrt(2/3 de_p,dev : de_p,dev), state 1 the volumetric plastic
 * strain tr(de_p), de_p = C^-1 (S_trial - S); state 2 is the dilation
 * cut-off flag (0: dense; 1, 2: past e_max, return with psi = 0).  An
 * elastic trial costs the yield test only. */
MPM_INLINE int mpm_mohr_coulomb_update_inline(const mpm_material *m, double *state,
                                                 int64_t sstride, const double de[4],
                                                 double s[4])
{
    mpm_elastic_update(m, state, sstride, de, s);
    double dp[2];
    /* past the dilation cut-off (state 2 set): no dilation */
    const mpm_mc_params *mc = state[MPM_STATE_CUT * sstride] != 0.0 ? &m->mc_cut : &m->mc;
    if (mpm_mc_return_ps(mc, s, dp) == MPM_MC_ELASTIC) return MPM_OK;
    state[0] += dp[0];
    state[sstride] += dp[1];
    return MPM_OK;
}

/* The same, out of line (the table entry of materials.c). */
int mpm_mohr_coulomb_update(const mpm_material *m, double *state, int64_t sstride,
                            const double de[4], double s[4]);

/* Stress update of one particle: the trial-and-returned stress S of the
 * material for the strain increment de; s holds sigma^k on entry. */
MPM_INLINE int mpm_material_update(const mpm_material *m, double *state, int64_t sstride,
                                      const double de[4], double s[4])
{
    switch (m->kind) {
    case MPM_MAT_ELASTIC: return mpm_elastic_update(m, state, sstride, de, s);
    case MPM_MAT_MOHR_COULOMB:
        return mpm_mohr_coulomb_update_inline(m, state, sstride, de, s);
    default: return mpm_material_kinds[m->kind].update(m, state, sstride, de, s);
    }
}

#endif /* MPM_MATERIALS_H */
