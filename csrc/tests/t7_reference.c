/* The fast step against the plain reference step (reference_step.h): every
 * particle field (position, velocity, stress, F, volume det(F) V0, state)
 * after every step to 1e-12 relative to the field's scale, for every
 * interpolation (MPM, uGIMP, Gauss 1..4), every update scheme (USF, USL,
 * MUSL) and 1 and 2 threads, on three scenes: an elastic block with a
 * non-uniform initial velocity, deformation and stress under gravity, on a
 * fixed floor against a frictional wall; a Mohr-Coulomb block over an
 * elastic layer that yields (every return region), with local damping; and
 * a block thrown onto another (two bodies, contact with the C API's default
 * options and friction 0.3, each contact normal rule).  PIC fraction 0.05,
 * light-node threshold 0.02 throughout.
 *
 * Small scenes (576 to 640 particles) run 20 or 30 steps on one thread:
 * below 4096 particles the library runs serially whatever the solver asks
 * (sim.c, MPM_SERIAL_BELOW), so their 2-thread run would repeat the first.
 * Big ones (4096 to 4160 particles) run 2 steps on 1 and on 2 threads; the
 * two must also agree bit for bit.  In both, a further copy takes all steps
 * in one call (the tile sort is then skipped while no particle leaves its
 * tile's slack, step.c) and is compared at the end.
 *
 * Every field is held to 1e-12 except as stated at compare() (the plastic
 * strains, on the strain scale of the stress).  Colour-gradient contact
 * normals are summed over all particles in index order here, in tile order
 * in the library: round-off only.  Not covered: the dilation cut-off,
 * velocity regions, the automatic time step, and the contact options gap,
 * detect = domains, min_share and prescribed normals. */
#include "check.h"
#include "reference_step.h"

#include <stdio.h>
#include <string.h>
#include <time.h>

#define TOL 1e-12

enum { SC_ELASTIC, SC_MOHR_COULOMB, SC_CONTACT };
static const char *scene_name[] = {"elastic", "mohr-coulomb", "contact"};

/* Compared fields: position, velocity, stress, F, volume det(F) V0, state. */
enum { CF_POS, CF_VEL, CF_STRESS, CF_F, CF_VOL, CF_STATE, CF_COUNT };
static const char *cf_name[] = {"position", "velocity", "stress", "F", "volume", "state"};

typedef struct {
    double err;     /* max |lib - ref| / scale over the particles [-] */
    int64_t p;      /* particle of the largest difference */
    int step;       /* step after which it was seen */
} worst;

static void scene_materials(int sc, int *nmat, ref_material mat[2])
{
    mat[0] = (ref_material){MPM_MAT_ELASTIC, 1.0e6, 0.3, 0.0, 0.0, 0.0};
    mat[1] = (ref_material){MPM_MAT_MOHR_COULOMB, 1.0e6, 0.3, 1.0e3, 30.0, 5.0};
    *nmat = sc == SC_MOHR_COULOMB ? 2 : 1;
}

/* Fill particles [p0, p0 + cx cy 4) with a block of 2 x 2 points per cell from (x0, y0). */
static int64_t fill_block(double *pos, double *mass, double *vol, double *half, int64_t n, int64_t p0,
                          double h, double x0, double y0, int cx, int cy, double rho)
{
    const double d = 0.5 * h;
    int64_t p = p0;
    for (int j = 0; j < 2 * cy; j++)
        for (int i = 0; i < 2 * cx; i++, p++) {
            pos[p] = x0 + (i + 0.5) * d;
            pos[n + p] = y0 + (j + 0.5) * d;
            vol[p] = d * d;
            mass[p] = rho * d * d;
            half[p] = half[n + p] = 0.5 * d;
        }
    return p;
}

static int key_order(const void *a, const void *b)
{
    const int64_t x = *(const int64_t *)a, y = *(const int64_t *)b;
    return (x > y) - (x < y);
}

/* Scene sc with the solver spec v (interpolation, scheme, threads). */
static mpm_sim *scene(mpm_ctx *ctx, int sc, int big, const mpm_solver_spec *v, int normals)
{
    const double h = 0.05;
    /* cells of the block (contact: of the lower block; the upper one is half as wide) */
    const int cx = sc == SC_CONTACT ? (big ? 40 : 16) : (big ? 32 : 12);
    const int cy = sc == SC_CONTACT ? (big ? 18 : 6) : (big ? 32 : 12);
    const int cy1 = big ? 16 : 8; /* the upper block's cells in y */
    mpm_grid_spec g = {{0.0, 0.0}, h, 48, 40, {MPM_BC_SLIP, MPM_BC_FRICTION, MPM_BC_FIXED, MPM_BC_FREE},
                       {0.0, 0.3, 0.0, 0.0}};
    const int64_t n = sc == SC_CONTACT ? cx * cy * 4 + (cx / 2) * cy1 * 4 : cx * cy * 4;
    mpm_sim *s = NULL;
    CHECK_OK(ctx, mpm_sim_alloc(ctx, &g, v, n, 3, &s));
    if (!s) return NULL;
    ref_material mat[2];
    int nmat, id;
    scene_materials(sc, &nmat, mat);
    for (int k = 0; k < nmat; k++) {
        const double prm[5] = {mat[k].E, mat[k].nu, mat[k].c, mat[k].phi, mat[k].psi};
        CHECK_OK(ctx, mpm_sim_add_material(ctx, s, mat[k].kind, prm, mat[k].kind == MPM_MAT_ELASTIC ? 2 : 5, &id));
    }
    double *pos, *vel, *mass, *vol, *half, *F, *sig;
    int32_t *matid, *body;
    int64_t nc, st;
    int dt;
    mpm_sim_field(NULL, s, MPM_FIELD_POS, (void **)&pos, &nc, &st, &dt);
    mpm_sim_field(NULL, s, MPM_FIELD_VEL, (void **)&vel, &nc, &st, &dt);
    mpm_sim_field(NULL, s, MPM_FIELD_MASS, (void **)&mass, &nc, &st, &dt);
    mpm_sim_field(NULL, s, MPM_FIELD_VOL0, (void **)&vol, &nc, &st, &dt);
    mpm_sim_field(NULL, s, MPM_FIELD_HALF0, (void **)&half, &nc, &st, &dt);
    mpm_sim_field(NULL, s, MPM_FIELD_F, (void **)&F, &nc, &st, &dt);
    mpm_sim_field(NULL, s, MPM_FIELD_STRESS, (void **)&sig, &nc, &st, &dt);
    mpm_sim_field(NULL, s, MPM_FIELD_MATERIAL, (void **)&matid, &nc, &st, &dt);
    mpm_sim_field(NULL, s, MPM_FIELD_BODY, (void **)&body, &nc, &st, &dt);
    const double rho = 1800.0, gy = 9.81;
    if (sc == SC_CONTACT) {
        /* body 0 on the floor, at rest under its geostatic stress; body 1
         * 0.3 h above it, thrown down and sideways */
        const int64_t n0 = fill_block(pos, mass, vol, half, n, 0, h, 0.2, 0.0, cx, cy, rho);
        fill_block(pos, mass, vol, half, n, n0, h, 0.2 + 0.25 * cx * h, (cy + 0.3) * h, cx / 2, cy1, rho);
        for (int64_t p = 0; p < n; p++) {
            body[p] = p >= n0;
            if (p >= n0) {
                vel[p] = 1.0 + 0.2 * sin(4.0 * pos[n + p]);
                vel[n + p] = -2.0 + 0.3 * cos(3.0 * pos[p]);
            } else {
                sig[n + p] = -rho * gy * (cy * h - pos[n + p]);
                sig[p] = sig[2 * n + p] = 0.4 * sig[n + p];
            }
        }
        CHECK_OK(ctx, mpm_sim_contact_enable(ctx, s, normals));
        CHECK_OK(ctx, mpm_sim_contact_friction(ctx, s, 0, 1, 0.3));
        return s;
    }
    /* on the floor, against the frictional wall on the right */
    const double x0 = (g.nx - cx) * h;
    fill_block(pos, mass, vol, half, n, 0, h, x0, 0.0, cx, cy, rho);
    if (sc == SC_ELASTIC) {
        /* tile by tile in index order (a tile's particles consecutive): the
         * USF update then takes the vectorised elastic path (p2g.c) */
        int pad, tile;
        mpm_grid_layout(&pad, &tile);
        int64_t *key = malloc((size_t)n * sizeof(int64_t));
        double *tmp = malloc(2 * (size_t)n * sizeof(double));
        for (int64_t p = 0; p < n; p++) {
            const int64_t tx = ((int64_t)floor(pos[p] / h) + pad) / tile;
            const int64_t ty = ((int64_t)floor(pos[n + p] / h) + pad) / tile;
            key[p] = (ty * 64 + tx) * n + p;
        }
        qsort(key, (size_t)n, sizeof key[0], key_order);
        for (int64_t k = 0; k < n; k++) {
            const int64_t p = key[k] % n;
            tmp[k] = pos[p];
            tmp[n + k] = pos[n + p];
        }
        memcpy(pos, tmp, 2 * (size_t)n * sizeof(double));
        free(key);
        free(tmp);
    }
    const double H = cy * h;
    for (int64_t p = 0; p < n; p++) {
        const double x = pos[p], y = pos[n + p];
        if (sc == SC_ELASTIC) {
            /* a velocity field with shear, spin and stretch; into the
             * frictional wall on the right */
            vel[p] = 0.5 + 1.5 * sin(2.0 * y) + 0.8 * (y - 0.5 * H);
            vel[n + p] = -1.0 * cos(3.0 * x) - 0.6 * (x - x0 - 0.5 * cx * h);
            F[p] = 1.0 + 0.05 * sin(3.0 * x);
            F[n + p] = 0.15 * cos(2.0 * y);
            F[2 * n + p] = 0.08 * sin(5.0 * y);
            F[3 * n + p] = 1.0 - 0.04 * cos(4.0 * x);
            sig[p] = -2.0e3 * (1.0 + sin(x + y));
            sig[n + p] = -rho * gy * (H - y);
            sig[2 * n + p] = -1.0e3;
            sig[3 * n + p] = 5.0e2 * cos(2.0 * x);
        } else {
            /* geostatic stress with K0 = 0.2 (past yield at depth), a
             * shearing velocity and a stretching one near the top (tension:
             * the apex and extension returns); the lower quarter elastic */
            matid[p] = y > 0.25 * H;
            vel[p] = 1.5 * y / H + 3.0 * (x - x0 - 0.5 * cx * h) * (y / H) * (y / H);
            vel[n + p] = -0.3 * sin(2.0 * x);
            sig[n + p] = -rho * gy * (H - y);
            sig[p] = sig[2 * n + p] = 0.2 * sig[n + p];
        }
    }
    return s;
}

/* max |lib - ref| / scale per field, scale = max |ref| (or |lib|) over the
 * particles; a field that is zero in both compares exactly.  The state
 * (plastic strains) is a strain made from differences of stresses, de_p =
 * C^-1 (S_trial - S): its round-off is that of the stress divided by the
 * stiffness, whatever its own size, so its scale is at least the strain
 * scale max |sigma| / E (E the smallest of the scene).  Compared with its
 * own maximum alone, a plastic strain of 5e-4 grown from a 1e-14 relative
 * stress difference differed by 1.2e-12 (Mohr-Coulomb scene, uGIMP, MUSL,
 * step 6): the stress's own round-off, not a discrepancy. */
static void compare(mpm_sim *s, const ref_sim *R, int step, worst w[CF_COUNT])
{
    const int64_t n = R->n;
    double *pos, *vel, *F, *sig, *st;
    int64_t nc, stride;
    int dt;
    mpm_sim_field(NULL, s, MPM_FIELD_POS, (void **)&pos, &nc, &stride, &dt);
    mpm_sim_field(NULL, s, MPM_FIELD_VEL, (void **)&vel, &nc, &stride, &dt);
    mpm_sim_field(NULL, s, MPM_FIELD_F, (void **)&F, &nc, &stride, &dt);
    mpm_sim_field(NULL, s, MPM_FIELD_STRESS, (void **)&sig, &nc, &stride, &dt);
    mpm_sim_field(NULL, s, MPM_FIELD_STATE, (void **)&st, &nc, &stride, &dt);
    const double *lib[CF_COUNT] = {pos, vel, sig, F, NULL, st}, *ref[CF_COUNT] = {R->x, R->u, R->sig, R->F, NULL, R->st};
    const int ncomp[CF_COUNT] = {2, 2, 4, 4, 1, R->nstate};
    double emin = INFINITY, sig_scale = 0.0;
    for (int k = 0; k < R->nmat; k++) emin = fmin(emin, R->mat[k].E);
    for (int f = 0; f < CF_COUNT; f++) {
        double scale = f == CF_STATE ? sig_scale / emin : 0.0, dmax = 0.0;
        int64_t pmax = -1;
        for (int64_t p = 0; p < n; p++)
            for (int c = 0; c < ncomp[f]; c++) {
                double a, b;
                if (f == CF_VOL) {
                    a = (F[p] * F[3 * n + p] - F[n + p] * F[2 * n + p]) * R->V0[p];
                    b = (R->F[p] * R->F[3 * n + p] - R->F[n + p] * R->F[2 * n + p]) * R->V0[p];
                } else {
                    a = lib[f][c * n + p];
                    b = ref[f][c * n + p];
                }
                const double aa = fabs(a) > fabs(b) ? fabs(a) : fabs(b);
                scale = aa > scale ? aa : scale;
                if (!(fabs(a - b) <= dmax)) {
                    dmax = fabs(a - b);
                    pmax = p;
                }
            }
        if (f == CF_STRESS) sig_scale = scale;
        const double e = scale > 0.0 ? dmax / scale : dmax;
        if (!(e <= w[f].err)) w[f] = (worst){e, pmax, step};
    }
}

/* Bitwise identity of two library copies (the thread-count claim). */
static int same_state(mpm_sim *a, mpm_sim *b)
{
    const int fld[5] = {MPM_FIELD_POS, MPM_FIELD_VEL, MPM_FIELD_F, MPM_FIELD_STRESS, MPM_FIELD_STATE};
    for (int k = 0; k < 5; k++) {
        void *pa, *pb;
        int64_t nc, st;
        int dt;
        mpm_sim_field(NULL, a, fld[k], &pa, &nc, &st, &dt);
        mpm_sim_field(NULL, b, fld[k], &pb, &nc, &st, &dt);
        if (memcmp(pa, pb, (size_t)(nc * st) * sizeof(double)) != 0) return 0;
    }
    return 1;
}

/* One scene, interpolation, scheme (and contact normals): the library
 * against the reference after every step, stepped one call per step on 1
 * thread and (big scenes) on 2, and in one call for all steps. */
static void run_case(mpm_ctx *ctx, int sc, int big, int interp, int q, int scheme, int normals,
                     int steps, worst all[CF_COUNT], int64_t count[7])
{
    /* PIC fraction 0.05, light-node threshold 0.02; local damping in the
     * Mohr-Coulomb scene */
    const double damping = sc == SC_MOHR_COULOMB ? 0.1 : 0.0;
    mpm_solver_spec v = {interp, q, scheme, 2e-4, 0.05, {0.0, -9.81}, damping, 0.02, 1, 0.0, 0, MPM_TRANSFER_FLIP};
    mpm_sim *lib[3] = {NULL, NULL, NULL};
    for (int k = 0; k < 3; k++) {
        if (k == 1 && !big) continue;
        v.threads = k == 1 ? 2 : 1;
        lib[k] = scene(ctx, sc, big, &v, normals);
        if (!lib[k]) return;
    }
    ref_material mat[2];
    int nmat;
    scene_materials(sc, &nmat, mat);
    ref_sim R;
    ref_init(&R, ctx, lib[0], mat, nmat, sc == SC_CONTACT, normals, 0.3);
    worst w[CF_COUNT];
    memset(w, 0, sizeof w);
    int identical = 1;
    mpm_run_spec one = {1, 0, NULL, NULL, 0.0, 0.0, 0.0, 0};
    for (int k = 1; k <= steps; k++) {
        for (int c = 0; c < 2; c++)
            if (lib[c]) CHECK_OK(ctx, mpm_sim_run(ctx, lib[c], &one, NULL));
        ref_step(&R);
        compare(lib[0], &R, k, w);
        if (lib[1]) identical &= same_state(lib[0], lib[1]);
    }
    mpm_run_spec whole = {steps, 0, NULL, NULL, 0.0, 0.0, 0.0, 0};
    CHECK_OK(ctx, mpm_sim_run(ctx, lib[2], &whole, NULL));
    compare(lib[2], &R, steps, w);
    char tag[112];
    snprintf(tag, sizeof tag, "%s (%s), interp %d/%d, scheme %d, normals %d", scene_name[sc],
             big ? "big" : "small", interp, q, scheme, normals);
    CHECK(identical, "%s: 1 and 2 threads differ", tag);
    for (int f = 0; f < CF_COUNT; f++) {
        CHECK(w[f].err <= TOL, "%s: %s differs from the reference by %.3g (relative) at particle %lld after step %d",
              tag, cf_name[f], w[f].err, (long long)w[f].p, w[f].step);
        if (!(w[f].err <= all[f].err)) all[f] = w[f];
    }
    for (int c = 0; c < 7; c++) count[c] += R.count[c];
    ref_free(&R);
    for (int k = 0; k < 3; k++) mpm_sim_free(lib[k]);
}

int main(void)
{
    mpm_ctx *ctx;
    mpm_ctx_alloc(&ctx);
    const int interps[9][2] = {{MPM_INTERP_MPM, 0}, {MPM_INTERP_UGIMP, 0}, {MPM_INTERP_GAUSS, 1},
                               {MPM_INTERP_GAUSS, 2}, {MPM_INTERP_GAUSS, 3}, {MPM_INTERP_GAUSS, 4},
                               {MPM_INTERP_BSPLINE2, 0}, {MPM_INTERP_BSPLINE3, 0},
                               {MPM_INTERP_CPDI, 0}};
    /* Small scenes: 30 steps on 1 thread (below 4096 particles the library
     * runs serially whatever the solver asks, so 2 threads would repeat it);
     * contact with the hierarchy (York) and colour normals, and under USF
     * also the independent, smoothed and difference rules (20 steps).  Big
     * scenes (over 4096 particles): 2 steps on 1 and 2 threads; contact
     * with the colour normals. */
    const int norms[5] = {MPM_NORMALS_HIERARCHY, MPM_NORMALS_COLOUR, MPM_NORMALS_INDEPENDENT,
                          MPM_NORMALS_SMOOTHED, MPM_NORMALS_DIFFERENCE};
    for (int big = 0; big < 2; big++)
        for (int sc = 0; sc < 3; sc++) {
            worst all[CF_COUNT];
            int64_t count[7] = {0, 0, 0, 0, 0, 0, 0}, cases = 0;
            memset(all, 0, sizeof all);
            const clock_t t0 = clock();
            for (int i = 0; i < 9; i++)
                for (int sch = 0; sch < 3; sch++) {
                    /* norms[k] for k = k0 .. k1 (without contact: one case) */
                    const int k0 = big, k1 = sc != SC_CONTACT || big ? k0 : sch == MPM_USF ? 4 : 1;
                    for (int k = k0; k <= k1; k++) {
                        run_case(ctx, sc, big, interps[i][0], interps[i][1], sch, norms[k], big ? 2 : sc == SC_CONTACT ? 20 : 30,
                                 all, count);
                        cases++;
                    }
                }
            printf("%s (%s, %lld cases, %.1f s CPU): largest relative difference", scene_name[sc],
                   big ? "big, 1 and 2 threads" : "small", (long long)cases,
                   (double)(clock() - t0) / CLOCKS_PER_SEC);
            for (int f = 0; f < CF_COUNT; f++) printf(" %s %.2g", cf_name[f], all[f].err);
            printf("; light nodes %lld, plastic returns %lld (plane %lld, compression line %lld, extension "
                   "line %lld, apex %lld), corrected contact nodes %lld (summed over steps)\n",
                   (long long)count[0], (long long)count[1], (long long)count[3], (long long)count[4],
                   (long long)count[5], (long long)count[6], (long long)count[2]);
        }
    mpm_ctx_free(ctx);
    return check_report("t7_reference");
}
