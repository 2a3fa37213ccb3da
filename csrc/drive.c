/* Material-point driver: the constitutive update under a prescribed
 * homogeneous velocity gradient, for element and objectivity tests. */
#include "transfer.h"

mpm_status mpm_sim_drive(mpm_ctx *ctx, mpm_sim *s, const double *L, int64_t n_steps)
{
    MPM_CHECK(ctx, s != NULL && L != NULL, MPM_EINVAL, "simulation or L is NULL");
    MPM_CHECK(ctx, n_steps >= 0, MPM_EINVAL, "n_steps = %lld must be >= 0", (long long)n_steps);
    MPM_CHECK(ctx, s->solver.courant == 0.0, MPM_EINVAL,
              "the material-point driver needs a fixed dt (courant = %g)", s->solver.courant);
    s->dt = s->solver.dt;
    for (int k = 0; k < 4; k++)
        MPM_CHECK(ctx, isfinite(L[k]), MPM_EINVAL, "L[%d] = %g is not finite", k, L[k]);
    MPM_TRY(mpm_sim_check(ctx, s));
    const double Lc[4] = {L[0], L[1], L[2], L[3]};
    const int64_t n = s->p.n;
    for (int64_t k = 0; k < n_steps; k++) {
        mpm_fault fault = {-1, MPM_OK};
#pragma omp parallel num_threads(s->nthreads)
        {
            mpm_fault mine = {-1, MPM_OK};
#pragma omp for schedule(static)
            for (int64_t p = 0; p < n; p++) {
                const int st = mpm_constitutive(s, p, Lc, NULL);
                if (st != MPM_OK) mpm_fault_merge(&mine, (mpm_fault){p, st});
            }
#pragma omp critical(mpm_fault_drive)
            mpm_fault_merge(&fault, mine);
        }
        if (fault.p >= 0)
            return MPM_FAIL(ctx, (mpm_status)fault.code, k, fault.p,
                            "driver step %lld: particle %lld: %s", (long long)k,
                            (long long)fault.p, mpm_strerror(fault.code));
    }
    return MPM_OK;
}
