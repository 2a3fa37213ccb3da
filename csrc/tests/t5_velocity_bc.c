/* Velocity regions: a region covering a block drives it at the prescribed
 * velocity with the reaction equal to the momentum rate; a block resting on
 * a region with v = 0 under gravity is carried by a reaction equal to its
 * weight; results do not depend on the thread count; misuse is refused. */
#include "check.h"

#include <string.h>

static double total_mass(mpm_ctx *ctx, mpm_sim *s)
{
    double *mass;
    int64_t nc, st;
    int dt;
    mpm_sim_field(ctx, s, MPM_FIELD_MASS, (void **)&mass, &nc, &st, &dt);
    double m = 0.0;
    for (int64_t p = 0; p < mpm_sim_particle_count(s); p++) m += mass[p];
    return m;
}

/* A region covering every node the block visits: particles move at exactly
 * the prescribed velocity, and the reaction is the momentum rate minus the
 * gravity load. */
static void driven(mpm_ctx *ctx, int interp)
{
    const double g = 9.81, vx = 0.3, vy = -0.1, dtime = 1e-4;
    mpm_grid_spec gs = {{0.0, 0.0}, 0.1, 30, 30, {0, 0, 0, 0}, {0, 0, 0, 0}};
    mpm_solver_spec v = {interp, 0, MPM_USF, dtime, 0.0, {0.0, -g}, 0.0, 1e-3, 1, 0.0, 0, MPM_TRANSFER_FLIP};
    mpm_sim *s = make_block(ctx, &gs, &v, 1.0, 1.5, 5, 5, 2, 1000.0, 1e6, 0.3);
    CHECK(s != NULL, "alloc: %s", mpm_ctx_errmsg(ctx));
    if (!s) return;
    const int64_t n = mpm_sim_particle_count(s);
    const double M = total_mass(ctx, s);
    double *pos, *vel;
    int64_t nc, st;
    int dt;
    mpm_sim_field(ctx, s, MPM_FIELD_POS, (void **)&pos, &nc, &st, &dt);
    mpm_sim_field(ctx, s, MPM_FIELD_VEL, (void **)&vel, &nc, &st, &dt);
    double *x0 = malloc(2 * (size_t)n * sizeof(double));
    memcpy(x0, pos, 2 * (size_t)n * sizeof(double));
    const double box[4] = {0.5, 2.5, 0.5, 2.5};
    int id = -1;
    CHECK_OK(ctx, mpm_sim_add_velocity_region(ctx, s, box, 3, vx, vy, &id));
    CHECK(id == 0, "first region id %d", id);
    double R[2] = {1.0, 1.0};
    CHECK_OK(ctx, mpm_sim_velocity_region_reaction(ctx, s, id, R));
    CHECK(R[0] == 0.0 && R[1] == 0.0, "reaction before the first step (%g, %g)", R[0], R[1]);
    /* first step: from rest to v, R = M v / dt - M g */
    mpm_run_spec r1 = {1, 0, NULL, NULL, 0.0, 0.0, 0.0, 0};
    CHECK_OK(ctx, mpm_sim_run(ctx, s, &r1, NULL));
    CHECK_OK(ctx, mpm_sim_velocity_region_reaction(ctx, s, id, R));
    const double ex0 = M * vx / dtime, ex1 = M * vy / dtime + M * g;
    CHECK(fabs(R[0] - ex0) < 1e-9 * fabs(ex0) && fabs(R[1] - ex1) < 1e-9 * fabs(ex1),
          "interp %d: first-step reaction (%.12g, %.12g), expected (%.12g, %.12g)", interp, R[0],
          R[1], ex0, ex1);
    mpm_run_spec r = {999, 0, NULL, NULL, 0.0, 0.0, 0.0, 0};
    CHECK_OK(ctx, mpm_sim_run(ctx, s, &r, NULL));
    const double T = mpm_sim_time(s);
    double ep = 0.0, ev = 0.0;
    for (int64_t p = 0; p < n; p++) {
        ep = fmax(ep, fmax(fabs(pos[p] - x0[p] - vx * T), fabs(pos[n + p] - x0[n + p] - vy * T)));
        ev = fmax(ev, fmax(fabs(vel[p] - vx), fabs(vel[n + p] - vy)));
    }
    CHECK(ep < 1e-10 && ev < 1e-10, "interp %d: driven block pos err %g, vel err %g", interp, ep,
          ev);
    /* steady: R carries the weight, nothing else */
    CHECK_OK(ctx, mpm_sim_velocity_region_reaction(ctx, s, id, R));
    CHECK(fabs(R[0]) < 1e-6 * M * g && fabs(R[1] - M * g) < 1e-6 * M * g,
          "interp %d: steady reaction (%g, %g), weight %g", interp, R[0], R[1], M * g);
    /* a new velocity takes effect in the next step */
    CHECK_OK(ctx, mpm_sim_set_velocity_region(ctx, s, id, 0.0, 0.0));
    CHECK_OK(ctx, mpm_sim_run(ctx, s, &r1, NULL));
    CHECK_OK(ctx, mpm_sim_velocity_region_reaction(ctx, s, id, R));
    CHECK(fabs(R[0] + M * vx / dtime) < 1e-9 * M * vx / dtime, "stop reaction %g", R[0]);
    ev = 0.0;
    for (int64_t p = 0; p < n; p++) ev = fmax(ev, fmax(fabs(vel[p]), fabs(vel[n + p])));
    CHECK(ev < 1e-12, "stopped block still moves (%g m/s)", ev);
    /* a region moved along with the block keeps driving it */
    const double box2[4] = {0.5, 2.5, 0.5, 2.5};
    CHECK_OK(ctx, mpm_sim_move_velocity_region(ctx, s, id, box2));
    CHECK_OK(ctx, mpm_sim_set_velocity_region(ctx, s, id, -vx, 0.0));
    CHECK_OK(ctx, mpm_sim_run(ctx, s, &r1, NULL));
    ev = 0.0;
    for (int64_t p = 0; p < n; p++) ev = fmax(ev, fmax(fabs(vel[p] + vx), fabs(vel[n + p])));
    CHECK(ev < 1e-12, "moved region: velocity error %g", ev);
    free(x0);
    mpm_sim_free(s);
}

/* An elastic block on a region with v = 0 under its bottom node row, free
 * box sides: after settling with local damping the reaction is the weight. */
static mpm_sim *resting(mpm_ctx *ctx, int cx, int cy, int threads, int *id)
{
    const double h = 0.1, E = 1e6, nu = 0.3, rho = 1000.0;
    const double cp = sqrt(E * (1 - nu) / ((1 + nu) * (1 - 2 * nu) * rho));
    mpm_grid_spec gs = {{0.0, 0.0}, h, cx + 10, cy + 10, {0, 0, 0, 0}, {0, 0, 0, 0}};
    mpm_solver_spec v = {MPM_INTERP_MPM, 0, MPM_USF, 0.2 * 0.5 * h / cp, 0.0, {0.0, -9.81}, 0.5,
                         1e-3, threads, 0.0, 0, MPM_TRANSFER_FLIP};
    mpm_sim *s = make_block(ctx, &gs, &v, 5 * h, 5 * h, cx, cy, 2, rho, E, nu);
    if (!s) return NULL;
    /* the node row y = 5 h, all of its width and one node beyond each side */
    const double box[4] = {4 * h, (5 + cx + 1) * h, 4.5 * h, 5.5 * h};
    if (mpm_sim_add_velocity_region(ctx, s, box, 3, 0.0, 0.0, id) != MPM_OK) {
        mpm_sim_free(s);
        return NULL;
    }
    return s;
}

static void static_load(mpm_ctx *ctx)
{
    int id;
    mpm_sim *s = resting(ctx, 10, 10, 1, &id);
    CHECK(s != NULL, "alloc: %s", mpm_ctx_errmsg(ctx));
    if (!s) return;
    const double W = total_mass(ctx, s) * 9.81;
    mpm_run_spec r = {6000, 0, NULL, NULL, 0.0, 0.0, 0.0, 0};
    CHECK_OK(ctx, mpm_sim_run(ctx, s, &r, NULL));
    double R[2];
    CHECK_OK(ctx, mpm_sim_velocity_region_reaction(ctx, s, id, R));
    mpm_energy e;
    CHECK_OK(ctx, mpm_sim_energy(ctx, s, &e));
    printf("resting block: reaction (%.6g, %.6g) N/m, weight %.6g N/m (%.3g %%), "
           "kinetic/strain %.2g\n", R[0], R[1], W, 100 * (R[1] / W - 1), e.kinetic / e.strain);
    CHECK(fabs(R[1] - W) < 0.01 * W, "reaction_y %g vs weight %g", R[1], W);
    CHECK(fabs(R[0]) < 0.01 * W, "reaction_x %g (symmetric block)", R[0]);
    mpm_sim_free(s);
}

/* Same scene on 1 and 2 threads (4800 particles, above the serial cut-off):
 * identical state and reaction bit for bit. */
static void determinism(mpm_ctx *ctx)
{
    double R[2][2];
    double *state[2] = {NULL, NULL};
    int64_t n = 0;
    for (int t = 0; t < 2; t++) {
        int id;
        mpm_sim *s = resting(ctx, 40, 30, t + 1, &id);
        CHECK(s != NULL, "alloc: %s", mpm_ctx_errmsg(ctx));
        if (!s) return;
        n = mpm_sim_particle_count(s);
        mpm_run_spec r = {300, 0, NULL, NULL, 0.0, 0.0, 0.0, 0};
        CHECK_OK(ctx, mpm_sim_run(ctx, s, &r, NULL));
        CHECK_OK(ctx, mpm_sim_velocity_region_reaction(ctx, s, id, R[t]));
        state[t] = malloc(8 * (size_t)n * sizeof(double));
        double *f;
        int64_t nc, st;
        int dt;
        mpm_sim_field(ctx, s, MPM_FIELD_POS, (void **)&f, &nc, &st, &dt);
        memcpy(state[t], f, 2 * (size_t)n * sizeof(double));
        mpm_sim_field(ctx, s, MPM_FIELD_VEL, (void **)&f, &nc, &st, &dt);
        memcpy(state[t] + 2 * n, f, 2 * (size_t)n * sizeof(double));
        mpm_sim_field(ctx, s, MPM_FIELD_STRESS, (void **)&f, &nc, &st, &dt);
        memcpy(state[t] + 4 * n, f, 4 * (size_t)n * sizeof(double));
        mpm_sim_free(s);
    }
    CHECK(n > 4096, "determinism scene has %lld particles", (long long)n);
    CHECK(memcmp(R[0], R[1], sizeof R[0]) == 0, "reaction 1 thread (%.17g, %.17g) vs 2 (%.17g, %.17g)",
          R[0][0], R[0][1], R[1][0], R[1][1]);
    CHECK(memcmp(state[0], state[1], 8 * (size_t)n * sizeof(double)) == 0,
          "state differs between 1 and 2 threads");
    CHECK(R[0][1] > 0.0, "no reaction in the determinism scene");
    free(state[0]);
    free(state[1]);
}

static void misuse(mpm_ctx *ctx)
{
    mpm_grid_spec gs = {{0.0, 0.0}, 0.1, 10, 10, {0, 0, 0, 0}, {0, 0, 0, 0}};
    mpm_solver_spec v = {MPM_INTERP_MPM, 0, MPM_USF, 1e-4, 0.0, {0.0, 0.0}, 0.0, 1e-3, 1, 0.0, 0, MPM_TRANSFER_FLIP};
    mpm_sim *s = make_block(ctx, &gs, &v, 0.2, 0.2, 2, 2, 2, 1000.0, 1e6, 0.3);
    CHECK(s != NULL, "alloc: %s", mpm_ctx_errmsg(ctx));
    if (!s) return;
    int id;
    double R[2];
    const double ok[4] = {0.0, 0.2, 0.0, 0.2};
    const double empty[4] = {0.02, 0.08, 0.0, 1.0};   /* between two node columns */
    const double flipped[4] = {0.5, 0.2, 0.0, 1.0};
    const double outside[4] = {5.0, 6.0, 5.0, 6.0};
    CHECK(mpm_sim_add_velocity_region(ctx, s, ok, 0, 0.0, 0.0, &id) == MPM_EINVAL, "mask 0");
    CHECK(mpm_sim_add_velocity_region(ctx, s, ok, 4, 0.0, 0.0, &id) == MPM_EINVAL, "mask 4");
    CHECK(mpm_sim_add_velocity_region(ctx, s, ok, 1, NAN, 0.0, &id) == MPM_EINVAL, "NaN vx");
    CHECK(mpm_sim_add_velocity_region(ctx, s, ok, 2, NAN, 0.0, &id) == MPM_OK,
          "an unprescribed component may be anything: %s", mpm_ctx_errmsg(ctx));
    CHECK(mpm_sim_add_velocity_region(ctx, s, empty, 3, 0.0, 0.0, &id) == MPM_EINVAL,
          "box without nodes");
    CHECK(strstr(mpm_ctx_errmsg(ctx), "no grid node") != NULL, "message: %s", mpm_ctx_errmsg(ctx));
    CHECK(mpm_sim_add_velocity_region(ctx, s, flipped, 3, 0.0, 0.0, &id) == MPM_EINVAL, "x0 > x1");
    CHECK(mpm_sim_add_velocity_region(ctx, s, outside, 3, 0.0, 0.0, &id) == MPM_EINVAL, "outside");
    CHECK(mpm_sim_add_velocity_region(ctx, s, NULL, 3, 0.0, 0.0, &id) == MPM_EINVAL, "NULL box");
    const double huge[4] = {-1e300, 1e300, 1e300, 1e300};
    CHECK(mpm_sim_add_velocity_region(ctx, s, huge, 3, 0.0, 0.0, &id) == MPM_EINVAL, "far box");
    CHECK(mpm_sim_move_velocity_region(ctx, s, 0, empty) == MPM_EINVAL, "move to an empty box");
    CHECK(mpm_sim_move_velocity_region(ctx, s, 3, ok) == MPM_EINVAL, "move an unknown id");
    for (int k = 1; k < 8; k++) CHECK_OK(ctx, mpm_sim_add_velocity_region(ctx, s, ok, 3, 0.0, 0.0, &id));
    CHECK(id == 7, "eighth region id %d", id);
    CHECK(mpm_sim_add_velocity_region(ctx, s, ok, 3, 0.0, 0.0, &id) == MPM_EINVAL, "ninth region");
    CHECK(mpm_sim_set_velocity_region(ctx, s, 8, 0.0, 0.0) == MPM_EINVAL, "set unknown id");
    CHECK(mpm_sim_set_velocity_region(ctx, s, 1, INFINITY, 0.0) == MPM_EINVAL, "set inf");
    CHECK(mpm_sim_velocity_region_reaction(ctx, s, -1, R) == MPM_EINVAL, "reaction of id -1");
    CHECK(mpm_sim_velocity_region_reaction(ctx, s, 0, NULL) == MPM_EINVAL, "NULL output");
    mpm_sim_free(s);
}

int main(void)
{
    mpm_ctx *ctx;
    mpm_ctx_alloc(&ctx);
    driven(ctx, MPM_INTERP_MPM);
    driven(ctx, MPM_INTERP_UGIMP);
    static_load(ctx);
    determinism(ctx);
    misuse(ctx);
    mpm_ctx_free(ctx);
    return check_report("t5_velocity_bc");
}
