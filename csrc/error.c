/* Error reporting: the context, status strings, version. */
#define _POSIX_C_SOURCE 199309L
#include "mpm_internal.h"

#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

mpm_status mpm_ctx_alloc(mpm_ctx **out)
{
    if (!out) return MPM_EINVAL;
    *out = NULL;
    mpm_ctx *c = calloc(1, sizeof *c);
    if (!c) return MPM_ENOMEM;
    c->step = c->particle = -1;
    *out = c;
    return MPM_OK;
}

void mpm_ctx_free(mpm_ctx *ctx) { free(ctx); }

const char *mpm_ctx_errmsg(const mpm_ctx *ctx) { return ctx ? ctx->msg : ""; }

void mpm_ctx_errwhere(const mpm_ctx *ctx, int64_t *step, int64_t *particle)
{
    if (step) *step = ctx ? ctx->step : -1;
    if (particle) *particle = ctx ? ctx->particle : -1;
}

mpm_status mpm__fail(mpm_ctx *ctx, mpm_status code, int64_t step, int64_t particle,
                     const char *func, const char *file, int line, const char *fmt, ...)
{
    if (!ctx) return code;
    ctx->code = code;
    ctx->step = step;
    ctx->particle = particle;
    va_list ap;
    va_start(ap, fmt);
    int k = vsnprintf(ctx->msg, sizeof ctx->msg, fmt, ap);
    va_end(ap);
    if (k < 0) k = 0;
    if ((size_t)k < sizeof ctx->msg)
        snprintf(ctx->msg + k, sizeof ctx->msg - (size_t)k, " [%s, %s:%d]", func, file, line);
    return code;
}

const char *mpm_strerror(int status)
{
    switch (status) {
    case MPM_OK: return "success";
    case MPM_ENOMEM: return "out of memory";
    case MPM_EINVAL: return "invalid argument";
    case MPM_EBOUNDS: return "a particle left the grid";
    case MPM_EJACOBIAN: return "det F <= 0 at a particle";
    case MPM_ENONFINITE: return "non-finite value in the particle state";
    case MPM_ENOCONV: return "return mapping failed";
    case MPM_EIO: return "input/output error";
    case MPM_EINTR: return "run stopped by the callback";
    case MPM_EUNSTABLE: return "run judged unstable";
    default: return "unknown status";
    }
}

const char *mpm_version(void) { return "0.1.0"; }

int mpm_openmp(void)
{
#ifdef _OPENMP
    return 1;
#else
    return 0;
#endif
}

double mpm_wtime(void)
{
#ifdef _OPENMP
    return omp_get_wtime();
#else
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
#endif
}

/* The error of a particle fault f during the named phase of a step. */
mpm_status mpm_fault_status(mpm_ctx *ctx, const mpm_sim *s, mpm_fault f, const char *phase)
{
    const mpm_particles *P = &s->p;
    const int64_t n = P->n, p = f.p;
    const double x = P->pos[p], y = P->pos[n + p];
    switch (f.code) {
    case MPM_EBOUNDS:
        return MPM_FAIL(ctx, MPM_EBOUNDS, s->step, p,
                        "step %lld: particle %lld at (%g, %g) left the grid (box [%g, %g] x [%g, %g]"
                        " with its stencil padding) during %s",
                        (long long)s->step, (long long)p, x, y, s->g.ox,
                        s->g.ox + (double)s->g.nx * s->g.h, s->g.oy,
                        s->g.oy + (double)s->g.ny * s->g.h, phase);
    case MPM_EJACOBIAN:
        return MPM_FAIL(ctx, MPM_EJACOBIAN, s->step, p,
                        "step %lld: det F <= 0 at particle %lld at (%g, %g) during %s "
                        "(the time step may be too large or the material inverted)",
                        (long long)s->step, (long long)p, x, y, phase);
    case MPM_ENOCONV:
        return MPM_FAIL(ctx, MPM_ENOCONV, s->step, p,
                        "step %lld: return mapping failed at particle %lld at (%g, %g)",
                        (long long)s->step, (long long)p, x, y);
    default:
        return MPM_FAIL(ctx, MPM_ENONFINITE, s->step, p,
                        "step %lld: non-finite value at particle %lld (position (%g, %g), "
                        "velocity (%g, %g)) during %s",
                        (long long)s->step, (long long)p, x, y, P->vel[p], P->vel[n + p], phase);
    }
}
