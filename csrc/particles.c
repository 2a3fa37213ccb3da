/* Particle storage: struct of arrays, one contiguous block per field,
 * vector and tensor fields component-major (component c of particle p at
 * [c * n + p]) so that the particle loops run at unit stride. */
#include "mpm_internal.h"

#include <stdlib.h>
#include <string.h>

void mpm_particles_release(mpm_particles *p)
{
    if (!p) return;
    free(p->pos);
    free(p->vel);
    free(p->mass);
    free(p->vol0);
    free(p->half0);
    free(p->F);
    free(p->stress);
    free(p->state);
    free(p->material);
    free(p->body);
    free(p->affine);
    memset(p, 0, sizeof *p);
}

mpm_status mpm_particles_init(mpm_ctx *ctx, mpm_particles *p, int64_t n, int nstate)
{
    memset(p, 0, sizeof *p);
    MPM_CHECK(ctx, n >= 1, MPM_EINVAL, "a scene needs at least one particle (n = %lld)",
              (long long)n);
    MPM_CHECK(ctx, nstate >= 0 && nstate <= 64, MPM_EINVAL,
              "state variables per particle must be in 0..64 (got %d)", nstate);
    p->n = n;
    p->nstate = nstate;
    const size_t N = (size_t)n;
    p->pos = calloc(2 * N, sizeof(double));
    p->vel = calloc(2 * N, sizeof(double));
    p->mass = calloc(N, sizeof(double));
    p->vol0 = calloc(N, sizeof(double));
    p->half0 = calloc(2 * N, sizeof(double));
    p->F = calloc(4 * N, sizeof(double));
    p->stress = calloc(4 * N, sizeof(double));
    p->state = calloc(nstate > 0 ? (size_t)nstate * N : 1, sizeof(double));
    p->material = calloc(N, sizeof(int32_t));
    p->body = calloc(N, sizeof(int32_t));
    if (!p->pos || !p->vel || !p->mass || !p->vol0 || !p->half0 || !p->F || !p->stress ||
        !p->state || !p->material || !p->body) {
        mpm_particles_release(p);
        return MPM_FAIL(ctx, MPM_ENOMEM, -1, -1, "cannot allocate %lld particles",
                        (long long)n);
    }
    for (size_t i = 0; i < N; i++) p->F[i] = p->F[3 * N + i] = 1.0;
    return MPM_OK;
}

mpm_status mpm_particles_affine(mpm_ctx *ctx, mpm_particles *p)
{
    if (p->affine) return MPM_OK;
    p->affine = calloc(4 * (size_t)p->n, sizeof(double));
    if (!p->affine)
        return MPM_FAIL(ctx, MPM_ENOMEM, -1, -1,
                        "cannot allocate the affine matrices of %lld particles", (long long)p->n);
    return MPM_OK;
}

mpm_status mpm_particles_field(mpm_particles *p, int field, void **ptr, int64_t *ncomp,
                               int64_t *stride, int *dtype)
{
    void *q = NULL;
    int64_t nc = 1;
    int dt = MPM_DTYPE_F64;
    switch (field) {
    case MPM_FIELD_POS: q = p->pos; nc = 2; break;
    case MPM_FIELD_VEL: q = p->vel; nc = 2; break;
    case MPM_FIELD_MASS: q = p->mass; break;
    case MPM_FIELD_VOL0: q = p->vol0; break;
    case MPM_FIELD_HALF0: q = p->half0; nc = 2; break;
    case MPM_FIELD_F: q = p->F; nc = 4; break;
    case MPM_FIELD_STRESS: q = p->stress; nc = 4; break;
    case MPM_FIELD_MATERIAL: q = p->material; dt = MPM_DTYPE_I32; break;
    case MPM_FIELD_BODY: q = p->body; dt = MPM_DTYPE_I32; break;
    case MPM_FIELD_STATE: q = p->state; nc = p->nstate; break;
    case MPM_FIELD_AFFINE: q = p->affine; nc = 4; break;
    default: return MPM_EINVAL;
    }
    if (ptr) *ptr = q;
    if (ncomp) *ncomp = nc;
    if (stride) *stride = p->n;
    if (dtype) *dtype = dt;
    return MPM_OK;
}
