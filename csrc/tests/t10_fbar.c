/* F-bar (fbar.c): the solver flag is checked; one step from F = I leaves
 * every particle of a cell with the cell's volume-weighted mean of det dF
 * and its own isochoric part of dF, and the cell's particle volume as
 * without F-bar; results are the same for 1 and 2 threads. */
#include "check.h"

#include <string.h>

static void bad_flag(mpm_ctx *ctx)
{
    mpm_grid_spec g = {{0.0, 0.0}, 0.1, 10, 10, {0, 0, 0, 0}, {0, 0, 0, 0}};
    mpm_solver_spec v = {MPM_INTERP_MPM, 0, MPM_USF, 1e-3, 0.0, {0.0, 0.0}, 0.0, 1e-3, 0, 0.0, 2, MPM_TRANSFER_FLIP};
    mpm_sim *s = NULL;
    CHECK(mpm_sim_alloc(ctx, &g, &v, 10, 0, &s) == MPM_EINVAL && s == NULL, "fbar = 2 accepted");
    CHECK(strstr(mpm_ctx_errmsg(ctx), "fbar") != NULL, "message without the name: %s",
          mpm_ctx_errmsg(ctx));
    v.fbar = 0;
    CHECK_OK(ctx, mpm_sim_alloc(ctx, &g, &v, 10, 0, &s));
    v.fbar = -1;
    CHECK(mpm_sim_set_solver(ctx, s, &v) == MPM_EINVAL, "set_solver: fbar = -1 accepted");
    v.fbar = 1;
    CHECK_OK(ctx, mpm_sim_set_solver(ctx, s, &v));
    mpm_solver_spec back;
    CHECK_OK(ctx, mpm_sim_get_solver(ctx, s, &back));
    CHECK(back.fbar == 1, "get_solver: fbar = %d", back.fbar);
    mpm_sim_free(s);
}

/* A free block of 2 x 2 points per cell, lower-left corner on a node, with
 * a smooth non-affine velocity field; one step with fbar (0 or 1). */
static mpm_sim *one_step(mpm_ctx *ctx, int interp, int q, int scheme, int fbar)
{
    mpm_grid_spec g = {{0.0, 0.0}, 0.1, 20, 20, {0, 0, 0, 0}, {0, 0, 0, 0}};
    mpm_solver_spec v = {interp, q, scheme, 1e-3, 0.0, {0.0, 0.0}, 0.0, 1e-3, 1, 0.0, fbar, MPM_TRANSFER_FLIP};
    mpm_sim *s = make_block(ctx, &g, &v, 0.5, 0.5, 10, 10, 2, 1000.0, 1e6, 0.3);
    if (!s) return NULL;
    double *vel, *pos;
    int64_t nc, st, n = mpm_sim_particle_count(s);
    int dt;
    mpm_sim_field(ctx, s, MPM_FIELD_VEL, (void **)&vel, &nc, &st, &dt);
    mpm_sim_field(ctx, s, MPM_FIELD_POS, (void **)&pos, &nc, &st, &dt);
    for (int64_t p = 0; p < n; p++) {
        vel[p] = 2.0 * sin(5.0 * pos[n + p]) + 3.0 * pos[p] * pos[p];
        vel[n + p] = -1.5 * cos(4.0 * pos[p]) * pos[n + p];
    }
    mpm_run_spec r = {1, 0, NULL, NULL, 0.0, 0.0, 0.0, 0};
    CHECK_OK(ctx, mpm_sim_run(ctx, s, &r, NULL));
    return s;
}

static void one_step_properties(mpm_ctx *ctx, int interp, int q, int scheme)
{
    mpm_sim *a = one_step(ctx, interp, q, scheme, 0), *b = one_step(ctx, interp, q, scheme, 1);
    CHECK(a && b, "alloc: %s", mpm_ctx_errmsg(ctx));
    if (!a || !b) return;
    const int64_t n = mpm_sim_particle_count(a);
    double *Fa, *Fb, *vol;
    int64_t nc, st;
    int dt;
    mpm_sim_field(ctx, a, MPM_FIELD_F, (void **)&Fa, &nc, &st, &dt);
    mpm_sim_field(ctx, b, MPM_FIELD_F, (void **)&Fb, &nc, &st, &dt);
    mpm_sim_field(ctx, a, MPM_FIELD_VOL0, (void **)&vol, &nc, &st, &dt);
    /* the block's cells 10 x 10 from (0.5, 0.5), 4 points each in index
     * order of rows of 20 points: cell (ci, cj) holds points of rows 2 cj,
     * 2 cj + 1 and columns 2 ci, 2 ci + 1 */
    double eiso = 0.0, ejbar = 0.0, evol = 0.0, spread = 0.0;
    for (int cj = 0; cj < 10; cj++)
        for (int ci = 0; ci < 10; ci++) {
            double va = 0.0, vb = 0.0, j0 = 0.0, jmin = 1e300, jmax = -1e300;
            for (int k = 0; k < 4; k++) {
                const int64_t p = (int64_t)(2 * cj + k / 2) * 20 + 2 * ci + k % 2;
                const double Ja = Fa[p] * Fa[3 * n + p] - Fa[n + p] * Fa[2 * n + p];
                const double Jb = Fb[p] * Fb[3 * n + p] - Fb[n + p] * Fb[2 * n + p];
                va += vol[p] * Ja;
                vb += vol[p] * Jb;
                jmin = fmin(jmin, Jb);
                jmax = fmax(jmax, Jb);
                j0 = fmax(j0, fabs(Ja - 1.0));
                /* F = dF from F = I: the isochoric parts F / sqrt(J) agree */
                for (int c = 0; c < 4; c++)
                    eiso = fmax(eiso, fabs(Fb[c * n + p] / sqrt(Jb) - Fa[c * n + p] / sqrt(Ja)));
            }
            ejbar = fmax(ejbar, jmax - jmin);
            evol = fmax(evol, fabs(vb - va) / va);
            spread = fmax(spread, j0);
        }
    CHECK(spread > 1e-5, "interp %d/%d scheme %d: the test field changes no volume (%g)", interp,
          q, scheme, spread);
    CHECK(eiso < 1e-14 && ejbar < 1e-14 && evol < 1e-14,
          "interp %d/%d scheme %d: isochoric part %g, spread of det F in a cell %g, cell "
          "volume %g", interp, q, scheme, eiso, ejbar, evol);
    mpm_sim_free(a);
    mpm_sim_free(b);
}

/* 4608 points (above the size below which the core runs serially) under
 * gravity on a fixed floor, 200 steps; the state summed per particle. */
static int run_block(mpm_ctx *ctx, int interp, int scheme, int threads, double *out, int64_t nout)
{
    mpm_grid_spec g = {{0.0, 0.0}, 0.05, 70, 40, {MPM_BC_SLIP, MPM_BC_SLIP, MPM_BC_FIXED, MPM_BC_FREE}, {0, 0, 0, 0}};
    mpm_solver_spec v = {interp, 0, scheme, 2e-4, 0.1, {0.0, -9.81}, 0.0, 1e-3, threads, 0.0, 1, MPM_TRANSFER_FLIP};
    mpm_sim *s = make_block(ctx, &g, &v, 0.3, 0.0, 48, 24, 2, 1000.0, 1e6, 0.45);
    if (!s) return 1;
    double *vel, *pos, *sig, *F;
    int64_t nc, st, n = mpm_sim_particle_count(s);
    int dt;
    mpm_sim_field(ctx, s, MPM_FIELD_VEL, (void **)&vel, &nc, &st, &dt);
    mpm_sim_field(ctx, s, MPM_FIELD_POS, (void **)&pos, &nc, &st, &dt);
    mpm_sim_field(ctx, s, MPM_FIELD_STRESS, (void **)&sig, &nc, &st, &dt);
    mpm_sim_field(ctx, s, MPM_FIELD_F, (void **)&F, &nc, &st, &dt);
    for (int64_t p = 0; p < n; p++) vel[p] = 0.3 * sin(7.0 * pos[n + p]);
    mpm_run_spec r = {test_steps(200), 0, NULL, NULL, 0.0, 0.0, 0.0, 0};
    CHECK_OK(ctx, mpm_sim_run(ctx, s, &r, NULL));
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
    const int interps[2] = {MPM_INTERP_MPM, MPM_INTERP_UGIMP};
    for (int c = 0; c < 2; c++)
        for (int sch = 0; sch < 3; sch++) {
            CHECK(run_block(ctx, interps[c], sch, 1, a, NO) == 0, "alloc");
            CHECK(run_block(ctx, interps[c], sch, 2, b, NO) == 0, "alloc");
            CHECK(memcmp(a, b, sizeof a) == 0, "interp %d scheme %d: 1 and 2 threads differ",
                  interps[c], sch);
        }
}

int main(void)
{
    mpm_ctx *ctx = NULL;
    if (mpm_ctx_alloc(&ctx) != MPM_OK) return 1;
    bad_flag(ctx);
    const int cases[3][2] = {{MPM_INTERP_MPM, 0}, {MPM_INTERP_UGIMP, 0}, {MPM_INTERP_GAUSS, 2}};
    for (int c = 0; c < 3; c++)
        for (int sch = 0; sch < 3; sch++) one_step_properties(ctx, cases[c][0], cases[c][1], sch);
    determinism(ctx);
    mpm_ctx_free(ctx);
    return check_report("t10_fbar");
}
