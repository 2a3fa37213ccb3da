/* Transfers and the step: rigid translation, determinism across thread
 * counts, error reporting. */
#include "check.h"

#include <string.h>

static void translation(mpm_ctx *ctx, int interp, int gauss_n, int scheme, double mass_tol)
{
    mpm_grid_spec g = {{0.0, 0.0}, 0.1, 40, 20, {0, 0, 0, 0}, {0, 0, 0, 0}};
    mpm_solver_spec v = {interp, gauss_n, scheme, 1e-3, 0.0, {0.0, 0.0}, 0.0, mass_tol, 0, 0.0, 0, MPM_TRANSFER_FLIP};
    mpm_sim *s = make_block(ctx, &g, &v, 0.5, 0.5, 5, 5, 2, 1000.0, 1e6, 0.3);
    CHECK(s != NULL, "alloc: %s", mpm_ctx_errmsg(ctx));
    if (!s) return;
    double *vel, *pos, *sig;
    int64_t nc, st, n = mpm_sim_particle_count(s);
    int dt;
    mpm_sim_field(ctx, s, MPM_FIELD_VEL, (void **)&vel, &nc, &st, &dt);
    mpm_sim_field(ctx, s, MPM_FIELD_POS, (void **)&pos, &nc, &st, &dt);
    mpm_sim_field(ctx, s, MPM_FIELD_STRESS, (void **)&sig, &nc, &st, &dt);
    double *x0 = malloc(2 * (size_t)n * sizeof(double));
    memcpy(x0, pos, 2 * (size_t)n * sizeof(double));
    for (int64_t p = 0; p < n; p++) {
        vel[p] = 1.3;
        vel[n + p] = -0.7;
    }
    mpm_run_spec r = {500, 0, NULL, NULL, 0.0, 0.0, 0.0, 0};
    int64_t done;
    CHECK_OK(ctx, mpm_sim_run(ctx, s, &r, &done));
    const double T = mpm_sim_time(s);
    double ex = 0, ev = 0, es = 0;
    for (int64_t p = 0; p < n; p++) {
        ex = fmax(ex, fabs(pos[p] - (x0[p] + 1.3 * T)));
        ex = fmax(ex, fabs(pos[n + p] - (x0[n + p] - 0.7 * T)));
        ev = fmax(ev, fmax(fabs(vel[p] - 1.3), fabs(vel[n + p] + 0.7)));
        for (int c = 0; c < 4; c++) es = fmax(es, fabs(sig[c * n + p]));
    }
    CHECK(ex < 1e-12 && ev < 1e-12 && es < 1e-6, "interp %d/%d scheme %d: pos err %g vel err %g stress %g",
          interp, gauss_n, scheme, ex, ev, es);
    free(x0);
    mpm_sim_free(s);
}

/* Run a block under gravity on a slip floor; return a checksum-like copy. */
static int run_block(mpm_ctx *ctx, int interp, int q, int scheme, int threads, double *out, int64_t nout)
{
    /* 4608 particles: above the size below which the core runs serially */
    mpm_grid_spec g = {{0.0, 0.0}, 0.05, 70, 40, {MPM_BC_SLIP, MPM_BC_SLIP, MPM_BC_FIXED, MPM_BC_FREE}, {0, 0, 0, 0}};
    mpm_solver_spec v = {interp, q, scheme, 2e-4, 0.1, {0.0, -9.81}, 0.0, 1e-3, threads, 0.0, 0, MPM_TRANSFER_FLIP};
    mpm_sim *s = make_block(ctx, &g, &v, 0.3, 0.0, 48, 24, 2, 1000.0, 1e6, 0.3);
    if (!s) return 1;
    double *vel, *pos, *sig, *F;
    int64_t nc, st, n = mpm_sim_particle_count(s);
    int dt;
    mpm_sim_field(ctx, s, MPM_FIELD_VEL, (void **)&vel, &nc, &st, &dt);
    mpm_sim_field(ctx, s, MPM_FIELD_POS, (void **)&pos, &nc, &st, &dt);
    mpm_sim_field(ctx, s, MPM_FIELD_STRESS, (void **)&sig, &nc, &st, &dt);
    mpm_sim_field(ctx, s, MPM_FIELD_F, (void **)&F, &nc, &st, &dt);
    for (int64_t p = 0; p < n; p++) vel[p] = 0.3 * sin(7.0 * pos[n + p]);
    mpm_run_spec r = {test_steps(300), 0, NULL, NULL, 0.0, 0.0, 0.0, 0};
    mpm_status rs = mpm_sim_run(ctx, s, &r, NULL);
    CHECK(rs == MPM_OK, "block run: %s", mpm_ctx_errmsg(ctx));
    for (int64_t i = 0; i < nout && i < n; i++) {
        out[4 * i] = pos[i] + pos[n + i];
        out[4 * i + 1] = vel[i] + vel[n + i];
        out[4 * i + 2] = sig[i] + sig[n + i] + sig[2 * n + i] + sig[3 * n + i];
        out[4 * i + 3] = F[i] + F[3 * n + i];
    }
    mpm_sim_free(s);
    return 0;
}

static void determinism(mpm_ctx *ctx)
{
    enum { NO = 4608 };
    static double a[4 * NO], b[4 * NO];
    const int cases[6][2] = {{MPM_INTERP_MPM, 0},      {MPM_INTERP_UGIMP, 0},
                             {MPM_INTERP_GAUSS, 2},    {MPM_INTERP_GAUSS, 3},
                             {MPM_INTERP_BSPLINE2, 0}, {MPM_INTERP_BSPLINE3, 0}};
    for (int c = 0; c < 6; c++)
        for (int sch = 0; sch < 3; sch++) {
            run_block(ctx, cases[c][0], cases[c][1], sch, 1, a, NO);
            run_block(ctx, cases[c][0], cases[c][1], sch, 2, b, NO);
            CHECK(memcmp(a, b, sizeof a) == 0, "interp %d/%d scheme %d: 1 and 2 threads differ",
                  cases[c][0], cases[c][1], sch);
        }
}

static void errors(mpm_ctx *ctx)
{
    mpm_grid_spec g = {{0.0, 0.0}, 0.1, 10, 10, {0, 0, 0, 0}, {0, 0, 0, 0}};
    mpm_solver_spec v = {MPM_INTERP_MPM, 0, MPM_USF, 1e-3, 0.0, {0.0, 0.0}, 0.0, 1e-3, 0, 0.0, 0, MPM_TRANSFER_FLIP};
    mpm_sim *s = NULL;
    mpm_grid_spec bad = g;
    bad.h = -1.0;
    CHECK(mpm_sim_alloc(ctx, &bad, &v, 10, 0, &s) == MPM_EINVAL && s == NULL, "h < 0 accepted");
    mpm_solver_spec bv = v;
    bv.dt = 0.0;
    CHECK(mpm_sim_alloc(ctx, &g, &bv, 10, 0, &s) == MPM_EINVAL && s == NULL, "dt = 0 accepted");
    s = make_block(ctx, &g, &v, 0.2, 0.2, 2, 2, 2, 1000.0, 1e6, 0.3);
    int id;
    const double e_bad[2] = {-1.0, 0.3}, nu_bad[2] = {1e6, 0.5};
    CHECK(mpm_sim_add_material(ctx, s, MPM_MAT_ELASTIC, e_bad, 2, &id) == MPM_EINVAL, "E < 0 accepted");
    CHECK(mpm_sim_add_material(ctx, s, MPM_MAT_ELASTIC, nu_bad, 2, &id) == MPM_EINVAL, "nu = 0.5 accepted");
    double *vel, *pos;
    int64_t nc, st, n = mpm_sim_particle_count(s);
    int dt;
    mpm_sim_field(ctx, s, MPM_FIELD_VEL, (void **)&vel, &nc, &st, &dt);
    mpm_sim_field(ctx, s, MPM_FIELD_POS, (void **)&pos, &nc, &st, &dt);
    pos[3] = 0.0045; /* particle 3, alone near the left side, leaves in step 5 */
    pos[n + 3] = 0.75;
    vel[3] = -1.0;
    mpm_run_spec r = {1000, 0, NULL, NULL, 0.0, 0.0, 0.0, 0};
    int64_t done = -1, step, part;
    CHECK(mpm_sim_run(ctx, s, &r, &done) == MPM_EBOUNDS, "leaving particle not reported");
    mpm_ctx_errwhere(ctx, &step, &part);
    CHECK(part == 3 && step == done && done == 5 && strstr(mpm_ctx_errmsg(ctx), "particle 3"),
          "bounds error names step %lld particle %lld: %s", (long long)step, (long long)part,
          mpm_ctx_errmsg(ctx));
    mpm_sim_free(s);
    s = make_block(ctx, &g, &v, 0.2, 0.2, 2, 2, 2, 1000.0, 1e6, 0.3);
    double *sig;
    mpm_sim_field(ctx, s, MPM_FIELD_STRESS, (void **)&sig, &nc, &st, &dt);
    sig[5] = NAN;
    CHECK(mpm_sim_run(ctx, s, &r, &done) == MPM_ENONFINITE, "NaN stress not reported");
    mpm_sim_free(s);
}

int main(void)
{
    mpm_ctx *ctx;
    mpm_ctx_alloc(&ctx);
    /* USF and MUSL translate exactly with the default light-node threshold.
     * USL takes its velocity gradient from f / m, which round-off at nodes a
     * stencil barely touches amplifies under MPM's cell crossing: it needs a
     * larger threshold (0.05 of a particle's mass; 0.01 measured unstable). */
    for (int sch = 0; sch < 3; sch++) {
        const double tol = sch == MPM_USL ? 5e-2 : 1e-3;
        translation(ctx, MPM_INTERP_MPM, 0, sch, tol);
        translation(ctx, MPM_INTERP_UGIMP, 0, sch, tol);
        for (int q = 1; q <= 4; q++) translation(ctx, MPM_INTERP_GAUSS, q, sch, tol);
        translation(ctx, MPM_INTERP_BSPLINE2, 0, sch, tol);
        translation(ctx, MPM_INTERP_BSPLINE3, 0, sch, tol);
    }
    determinism(ctx);
    errors(ctx);
    mpm_ctx_free(ctx);
    return check_report("t2_transfer");
}
