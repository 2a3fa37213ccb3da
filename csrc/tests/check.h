/* Minimal test harness for the C tests: CHECK records failures, the
 * program exits non-zero if any check failed. */
#ifndef MPM_TEST_CHECK_H
#define MPM_TEST_CHECK_H

#include <math.h>
#include <stdio.h>
#include <stdlib.h>

#include "mpm.h"

static int checks_run, checks_failed;

#define CHECK(cond, ...)                                                  \
    do {                                                                  \
        checks_run++;                                                     \
        if (!(cond)) {                                                    \
            checks_failed++;                                              \
            fprintf(stderr, "%s:%d: check failed: %s: ", __FILE__, __LINE__, #cond); \
            fprintf(stderr, __VA_ARGS__);                                 \
            fprintf(stderr, "\n");                                        \
        }                                                                 \
    } while (0)

#define CHECK_OK(ctx, expr)                                               \
    do {                                                                  \
        mpm_status st_ = (expr);                                          \
        CHECK(st_ == MPM_OK, "%s -> %s: %s", #expr, mpm_strerror(st_), mpm_ctx_errmsg(ctx)); \
    } while (0)

/* Step count of a long run: `steps`, or a tenth of it (at least 10) when
 * MPM_TEST_SHORT is set (make sanitize: the sanitizers look at every code
 * path of a step, not at how long the run is). */
static inline int64_t test_steps(int64_t steps)
{
    const char *e = getenv("MPM_TEST_SHORT");
    return e && *e && *e != '0' ? (steps / 10 > 10 ? steps / 10 : 10) : steps;
}

static int check_report(const char *name)
{
    printf("%s: %d passed, %d failed\n", name, checks_run - checks_failed, checks_failed);
    return checks_failed ? 1 : 0;
}

/* A rectangular block of ppc x ppc points per cell, elastic material 0. */
static inline mpm_sim *make_block(mpm_ctx *ctx, const mpm_grid_spec *g, const mpm_solver_spec *v,
                           double x0, double y0, int cx, int cy, int ppc, double rho,
                           double E, double nu)
{
    const int64_t n = (int64_t)cx * cy * ppc * ppc;
    mpm_sim *s = NULL;
    if (mpm_sim_alloc(ctx, g, v, n, 0, &s) != MPM_OK) return NULL;
    int id;
    const double prm[2] = {E, nu};
    if (mpm_sim_add_material(ctx, s, MPM_MAT_ELASTIC, prm, 2, &id) != MPM_OK) {
        mpm_sim_free(s);
        return NULL;
    }
    double *pos, *mass, *vol, *half;
    int64_t nc, st;
    int dt;
    mpm_sim_field(ctx, s, MPM_FIELD_POS, (void **)&pos, &nc, &st, &dt);
    mpm_sim_field(ctx, s, MPM_FIELD_MASS, (void **)&mass, &nc, &st, &dt);
    mpm_sim_field(ctx, s, MPM_FIELD_VOL0, (void **)&vol, &nc, &st, &dt);
    mpm_sim_field(ctx, s, MPM_FIELD_HALF0, (void **)&half, &nc, &st, &dt);
    const double d = g->h / ppc;
    int64_t p = 0;
    for (int j = 0; j < cy * ppc; j++)
        for (int i = 0; i < cx * ppc; i++, p++) {
            pos[p] = x0 + (i + 0.5) * d;
            pos[n + p] = y0 + (j + 0.5) * d;
            vol[p] = d * d;
            mass[p] = rho * d * d;
            half[p] = half[n + p] = 0.5 * d;
        }
    return s;
}

#endif
