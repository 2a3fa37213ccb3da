/* Grid activity: a scene covering a small part of its box touches only the
 * tiles around its particles; nodes elsewhere stay zero. */
#include "check.h"

int main(void)
{
    mpm_ctx *ctx;
    mpm_ctx_alloc(&ctx);
    /* a 10 x 10-cell block in a 200 x 100-cell box (0.5 % of the box) */
    mpm_grid_spec g = {{0.0, 0.0}, 0.1, 200, 100, {0, 0, MPM_BC_FIXED, 0}, {0, 0, 0, 0}};
    mpm_solver_spec v = {MPM_INTERP_UGIMP, 0, MPM_USF, 1e-4, 0.0, {0.0, -9.81}, 0.0, 1e-3, 1, 0.0, 0, MPM_TRANSFER_FLIP};
    mpm_sim *s = make_block(ctx, &g, &v, 5.0, 0.0, 10, 10, 2, 1000.0, 1e6, 0.3);
    CHECK(s != NULL, "alloc: %s", mpm_ctx_errmsg(ctx));
    mpm_run_spec r = {20, 0, NULL, NULL, 0.0, 0.0, 0.0, 0};
    CHECK_OK(ctx, mpm_sim_run(ctx, s, &r, NULL));
    mpm_timing t;
    mpm_sim_timing(s, &t);
    /* tiles of 8 x 8 nodes within one tile of the particles: at most
     * (10 cells + 3 tiles)^2 nodes, against 21525 in the box */
    int pad0, tile;
    mpm_grid_layout(&pad0, &tile);
    const double bound = (10.0 + 3.0 * tile) * (10.0 + 3.0 * tile);
    CHECK(t.active_nodes > 0 && t.active_nodes <= bound,
          "active nodes %lld > %g: empty regions are not skipped", (long long)t.active_nodes, bound);
    printf("active nodes %lld of %lld in the box\n", (long long)t.active_nodes,
           (long long)((g.nx + 1 + 2 * pad0) * (g.ny + 1 + 2 * pad0)));
    double *m;
    int64_t nc, st, nxn, nyn, pad;
    CHECK_OK(ctx, mpm_sim_grid_field(ctx, s, MPM_GRID_MASS, &m, &nc, &st, &nxn, &nyn, &pad));
    double far = 0.0, total = 0.0;
    for (int64_t j = 0; j < nyn; j++)
        for (int64_t i = 0; i < nxn; i++) {
            const double x = (double)(i - pad) * g.h;
            total += m[j * nxn + i];
            if (x < 3.0 || x > 8.0) far += fabs(m[j * nxn + i]);
        }
    CHECK(far == 0.0, "mass %g on nodes far from the block", far);
    CHECK(fabs(total - 1000.0 * 1.0) < 1e-9 * 1000.0, "grid mass %g != particle mass 1000", total);

    /* the block falls and lands: tiles it left are cleared */
    mpm_sim_free(s);
    mpm_grid_spec g2 = {{0.0, 0.0}, 0.1, 40, 60, {0, 0, MPM_BC_FIXED, 0}, {0, 0, 0, 0}};
    s = make_block(ctx, &g2, &v, 1.0, 4.0, 5, 5, 2, 1000.0, 1e6, 0.3);
    r.n_steps = 8000; /* 0.8 s: falls about 3.1 m */
    CHECK_OK(ctx, mpm_sim_run(ctx, s, &r, NULL));
    CHECK_OK(ctx, mpm_sim_grid_field(ctx, s, MPM_GRID_MASS, &m, &nc, &st, &nxn, &nyn, &pad));
    far = 0.0;
    for (int64_t j = 0; j < nyn; j++)
        for (int64_t i = 0; i < nxn; i++)
            if ((double)(j - pad) * g2.h > 4.0) far += fabs(m[j * nxn + i]);
    CHECK(far == 0.0, "stale mass %g left where the block was", far);
    mpm_sim_free(s);
    mpm_ctx_free(ctx);
    return check_report("t3_grid");
}
