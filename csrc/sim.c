/* The simulation object: grid, particles, materials, solver settings and
 * per-step work arrays; validation and energies. */
#include "fbar.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

static mpm_status solver_check(mpm_ctx *ctx, const mpm_solver_spec *v)
{
    MPM_CHECK(ctx, v != NULL, MPM_EINVAL, "solver spec is NULL");
    MPM_CHECK(ctx, v->scheme >= MPM_USF && v->scheme <= MPM_MUSL, MPM_EINVAL,
              "scheme %d is not one of USF (0), USL (1), MUSL (2)", v->scheme);
    MPM_CHECK(ctx, isfinite(v->dt) && v->dt > 0.0, MPM_EINVAL,
              "time step dt = %g s must be positive and finite", v->dt);
    MPM_CHECK(ctx, v->pic >= 0.0 && v->pic <= 1.0, MPM_EINVAL,
              "PIC fraction pic = %g must lie in [0, 1]", v->pic);
    MPM_CHECK(ctx, v->transfer >= MPM_TRANSFER_FLIP && v->transfer <= MPM_TRANSFER_TPIC,
              MPM_EINVAL, "transfer %d is not one of FLIP (0), APIC (1), TPIC (2)",
              v->transfer);
    MPM_CHECK(ctx, v->transfer == MPM_TRANSFER_FLIP || v->pic == 0.0, MPM_EINVAL,
              "pic = %g: the PIC fraction blends the FLIP update only; transfer %s takes "
              "the particle velocity from the grid (pic must be 0)", v->pic,
              v->transfer == MPM_TRANSFER_APIC ? "APIC" : "TPIC");
    MPM_CHECK(ctx, v->damping >= 0.0 && v->damping < 1.0, MPM_EINVAL,
              "damping = %g must lie in [0, 1)", v->damping);
    MPM_CHECK(ctx, isfinite(v->mass_tol) && v->mass_tol >= 0.0, MPM_EINVAL,
              "mass_tol = %g must be >= 0", v->mass_tol);
    MPM_CHECK(ctx, isfinite(v->gravity[0]) && isfinite(v->gravity[1]), MPM_EINVAL,
              "gravity (%g, %g) must be finite", v->gravity[0], v->gravity[1]);
    MPM_CHECK(ctx, v->threads >= 0 && v->threads <= 1024, MPM_EINVAL,
              "threads = %d must lie in 0..1024 (0: OpenMP default)", v->threads);
    MPM_CHECK(ctx, isfinite(v->courant) && v->courant >= 0.0 && v->courant <= 2.0, MPM_EINVAL,
              "courant = %g must lie in [0, 2] (0: fixed dt)", v->courant);
    MPM_CHECK(ctx, v->fbar == 0 || v->fbar == 1, MPM_EINVAL,
              "fbar = %d must be 0 (off) or 1 (on)", v->fbar);
    return MPM_OK;
}

static void stencil_free(mpm_sim *s)
{
    free(s->sn);
    free(s->sw);
    s->sn = NULL;
    s->sw = NULL;
}

static mpm_status stencil_alloc(mpm_ctx *ctx, mpm_sim *s, const mpm_interp_def *d)
{
    const size_t n = (size_t)s->p.n;
    int32_t *sn = malloc(n * (size_t)d->ni * sizeof(int32_t));
    double *sw = malloc(n * (size_t)d->nd * sizeof(double));
    if (!sn || !sw) {
        free(sn);
        free(sw);
        return MPM_FAIL(ctx, MPM_ENOMEM, -1, -1, "cannot allocate stencils (%lld values)",
                        (long long)(n * (size_t)d->nd));
    }
    stencil_free(s);
    s->sn = sn;
    s->sw = sw;
    s->K = d->K;
    return MPM_OK;
}

/* Threads for a scene: below MPM_SERIAL_BELOW particles a parallel region
 * costs more than it saves (docs/MEASUREMENTS.md), so small scenes run on
 * one.  Results do not depend on it. */
#define MPM_SERIAL_BELOW 4096
static int threads_of(const mpm_solver_spec *v, int64_t n)
{
#ifdef _OPENMP
    if (n < MPM_SERIAL_BELOW) return 1;
    return v->threads > 0 ? v->threads : omp_get_max_threads();
#else
    (void)v;
    (void)n;
    return 1;
#endif
}

void mpm_sim_free(mpm_sim *s)
{
    if (!s) return;
    mpm_grid_release(&s->g);
    mpm_particles_release(&s->p);
    stencil_free(s);
    free(s->ptile);
    free(s->perm);
    free(s->tile_start);
    free(s->tile_count);
    free(s->ctiles[0]);
    free(s->cprefix[0]);
    free(s->ptiles_all);
    mpm_contact_release(s);
    mpm_fbar_release(s);
    free(s);
}

mpm_status mpm_sim_alloc(mpm_ctx *ctx, const mpm_grid_spec *grid,
                         const mpm_solver_spec *solver, int64_t n_particles, int n_state,
                         mpm_sim **out)
{
    MPM_CHECK(ctx, out != NULL, MPM_EINVAL, "output handle is NULL");
    *out = NULL;
    MPM_TRY(mpm_grid_spec_check(ctx, grid));
    MPM_TRY(solver_check(ctx, solver));
    mpm_interp_def d;
    MPM_TRY(mpm_interp_setup(ctx, &d, solver->interp, solver->gauss_n));
    mpm_sim *s = calloc(1, sizeof *s);
    if (!s) return MPM_FAIL(ctx, MPM_ENOMEM, -1, -1, "cannot allocate the simulation");
    s->solver = *solver;
    s->dt = solver->dt;
    s->gspec = *grid;
    s->interp = d;
    s->nthreads = threads_of(solver, n_particles);
    mpm_contact_init(s);
    mpm_status st = mpm_grid_init(ctx, &s->g, grid);
    if (st == MPM_OK) st = mpm_particles_init(ctx, &s->p, n_particles, n_state);
    if (st == MPM_OK) st = stencil_alloc(ctx, s, &d);
    if (st == MPM_OK && solver->transfer != MPM_TRANSFER_FLIP)
        st = mpm_particles_affine(ctx, &s->p);
    if (st == MPM_OK) {
        const size_t N = (size_t)n_particles, T = (size_t)s->g.ntiles;
        s->ptile = malloc(2 * N * sizeof(int32_t));
        s->perm = malloc(N * sizeof(int64_t));
        s->tile_start = malloc((T + 1) * sizeof(int64_t));
        s->tile_count = malloc(MPM_SORT_CHUNKS * T * sizeof(int64_t));
        s->ctiles[0] = malloc(T * sizeof(int64_t));
        s->ptiles_all = malloc(T * sizeof(int64_t));
        if (!s->ptile || !s->perm || !s->tile_start || !s->tile_count || !s->ctiles[0] ||
            !s->ptiles_all)
            st = MPM_FAIL(ctx, MPM_ENOMEM, -1, -1, "cannot allocate work arrays for %lld particles",
                          (long long)n_particles);
        else {
            /* far outside the grid: every particle is listed at the first step */
            for (size_t i = 0; i < 2 * N; i++) s->ptile[i] = MPM_UNLISTED;
            /* colour c's tiles are at most ceil(ntx/2) * ceil(nty/2) */
            const size_t q = T / 4 + (size_t)s->g.ntx + (size_t)s->g.nty + 1;
            free(s->ctiles[0]);
            s->ctiles[0] = malloc(4 * q * sizeof(int64_t));
            s->cprefix[0] = malloc(4 * (q + 1) * sizeof(int64_t));
            if (!s->ctiles[0] || !s->cprefix[0])
                st = MPM_FAIL(ctx, MPM_ENOMEM, -1, -1, "cannot allocate tiles");
            else
                for (int c = 1; c < 4; c++) {
                    s->ctiles[c] = s->ctiles[0] + (size_t)c * q;
                    s->cprefix[c] = s->cprefix[0] + (size_t)c * (q + 1);
                }
        }
    }
    if (st != MPM_OK) {
        mpm_sim_free(s);
        return st;
    }
    *out = s;
    return MPM_OK;
}

mpm_status mpm_sim_set_solver(mpm_ctx *ctx, mpm_sim *s, const mpm_solver_spec *solver)
{
    MPM_CHECK(ctx, s != NULL, MPM_EINVAL, "simulation is NULL");
    MPM_TRY(solver_check(ctx, solver));
    mpm_interp_def d;
    MPM_TRY(mpm_interp_setup(ctx, &d, solver->interp, solver->gauss_n));
    if (d.ni != s->interp.ni || d.nd != s->interp.nd) MPM_TRY(stencil_alloc(ctx, s, &d));
    /* the affine field, once allocated, stays (views of it may be held);
     * B and C are not each other (affine.h: which one depends on the
     * transfer and the interpolation), so a change of either zeroes it */
    if (solver->transfer != MPM_TRANSFER_FLIP) MPM_TRY(mpm_particles_affine(ctx, &s->p));
    if (s->p.affine && (solver->transfer != s->solver.transfer ||
                        solver->interp != s->solver.interp ||
                        solver->gauss_n != s->solver.gauss_n))
        memset(s->p.affine, 0, 4 * (size_t)s->p.n * sizeof(double));
    s->interp = d;
    s->solver = *solver;
    s->dt = solver->dt;
    s->smax = 0.0;
    s->nthreads = threads_of(solver, s->p.n);
    return MPM_OK;
}

mpm_status mpm_sim_get_solver(mpm_ctx *ctx, const mpm_sim *s, mpm_solver_spec *out)
{
    MPM_CHECK(ctx, s != NULL && out != NULL, MPM_EINVAL, "simulation or output is NULL");
    *out = s->solver;
    return MPM_OK;
}

mpm_status mpm_sim_get_grid(mpm_ctx *ctx, const mpm_sim *s, mpm_grid_spec *out)
{
    MPM_CHECK(ctx, s != NULL && out != NULL, MPM_EINVAL, "simulation or output is NULL");
    *out = s->gspec;
    return MPM_OK;
}

mpm_status mpm_sim_add_material(mpm_ctx *ctx, mpm_sim *s, int kind, const double *params,
                                int n_params, int *id)
{
    MPM_CHECK(ctx, s != NULL && id != NULL, MPM_EINVAL, "simulation or id is NULL");
    MPM_CHECK(ctx, kind >= 0 && kind < mpm_material_kind_count, MPM_EINVAL,
              "unknown material kind %d", kind);
    MPM_CHECK(ctx, s->nmat < (int)(sizeof s->mat / sizeof s->mat[0]), MPM_EINVAL,
              "too many materials (at most %d)", (int)(sizeof s->mat / sizeof s->mat[0]));
    MPM_CHECK(ctx, n_params >= 0 && n_params <= MPM_MAX_PARAMS && (params || n_params == 0),
              MPM_EINVAL, "bad parameter array (%d parameters)", n_params);
    const mpm_material_kind_def *k = &mpm_material_kinds[kind];
    MPM_CHECK(ctx, k->n_state <= s->p.nstate, MPM_EINVAL,
              "material '%s' needs %d state variables per particle; the scene has %d",
              k->name, k->n_state, s->p.nstate);
    mpm_material m;
    memset(&m, 0, sizeof m);
    m.kind = kind;
    for (int i = 0; i < n_params; i++) m.prm[i] = params[i];
    MPM_TRY(k->init(ctx, &m, params, n_params));
    s->mat[s->nmat] = m;
    *id = s->nmat++;
    return MPM_OK;
}

int mpm_sim_material_count(const mpm_sim *s) { return s ? s->nmat : 0; }

mpm_status mpm_sim_field(mpm_ctx *ctx, mpm_sim *s, int field, void **ptr, int64_t *ncomp,
                         int64_t *stride, int *dtype)
{
    MPM_CHECK(ctx, s != NULL, MPM_EINVAL, "simulation is NULL");
    MPM_CHECK(ctx, mpm_particles_field(&s->p, field, ptr, ncomp, stride, dtype) == MPM_OK,
              MPM_EINVAL, "unknown particle field %d", field);
    return MPM_OK;
}

int64_t mpm_sim_particle_count(const mpm_sim *s) { return s ? s->p.n : 0; }
int mpm_sim_state_count(const mpm_sim *s) { return s ? s->p.nstate : 0; }
double mpm_sim_time(const mpm_sim *s) { return s ? s->time : 0.0; }
double mpm_sim_last_dt(const mpm_sim *s) { return s ? s->dt : 0.0; }
int64_t mpm_sim_step(const mpm_sim *s) { return s ? s->step : 0; }

void mpm_sim_set_time(mpm_sim *s, double time, int64_t step)
{
    if (!s) return;
    s->time = time;
    s->step = step;
}

/* Component c of grid field `field` of nf at node n, or 0 without nf. */
static double nodal_value(const mpm_grid *g, const mpm_nodal *nf, int field, int c, int64_t n)
{
    switch (field) {
    case MPM_GRID_MASS: return nf ? nf->mp[4 * n] : 0.0;
    case MPM_GRID_MOMENTUM: return nf ? nf->mp[4 * n + 1 + c] : 0.0;
    case MPM_GRID_FORCE: return nf ? nf->f[2 * n + c] : 0.0;
    default: return g->fi[2 * n + c];
    }
}

mpm_status mpm_sim_body_grid_field(mpm_ctx *ctx, mpm_sim *s, int body, int field,
                                   double **ptr, int64_t *ncomp, int64_t *stride, int64_t *nxn,
                                   int64_t *nyn, int64_t *pad)
{
    MPM_CHECK(ctx, s != NULL, MPM_EINVAL, "simulation is NULL");
    MPM_CHECK(ctx, body >= -1 && body < MPM_MAX_BODIES, MPM_EINVAL,
              "body = %d: must be -1 (the whole scene) or 0 .. %d", body, MPM_MAX_BODIES - 1);
    MPM_CHECK(ctx, field >= MPM_GRID_MASS && field <= MPM_GRID_FINT, MPM_EINVAL,
              "unknown grid field %d", field);
    MPM_CHECK(ctx, body < 0 || field != MPM_GRID_FINT, MPM_EINVAL,
              "the internal force is kept for the whole scene only (body = %d)", body);
    mpm_grid *g = &s->g;
    const int nc = field == MPM_GRID_MASS ? 1 : 2;
    const int slot = field == MPM_GRID_MASS ? 0 : field == MPM_GRID_MOMENTUM ? 1 : field == MPM_GRID_FORCE ? 3 : 5;
    /* The transfers keep node-major storage; diagnostics get a
     * component-major copy per field (component c of node n at
     * [c * nnodes + n]). */
    const int64_t N = g->nnodes;
    if (!g->diag) {
        g->diag = malloc(7 * (size_t)N * sizeof(double));
        if (!g->diag)
            return MPM_FAIL(ctx, MPM_ENOMEM, -1, -1,
                            "cannot allocate the grid field copy (%lld nodes)", (long long)N);
    }
    double *dst = g->diag + (size_t)slot * (size_t)N;
    const mpm_contact *ct = &s->ct;
    /* Where the values are: the body fields after a per-body step (one of
     * them, or their sum), else the whole-scene field (which is also the
     * field of a body that had the scene to itself). */
    const int from_bodies = ct->fields_from_bodies && field != MPM_GRID_FINT;
    if (!from_bodies && body >= 0 && ct->present != (1u << body)) {
        memset(dst, 0, (size_t)nc * (size_t)N * sizeof(double));
    } else if (!from_bodies) {
        for (int c = 0; c < nc; c++)
            for (int64_t n = 0; n < N; n++) dst[c * N + n] = nodal_value(g, &g->all, field, c, n);
    } else {
        /* a body's field holds only the tiles it was active on */
        memset(dst, 0, (size_t)nc * (size_t)N * sizeof(double));
        for (int b = 0; b < MPM_MAX_BODIES; b++) {
            if ((body >= 0 && b != body) || !ct->field[b] || !(ct->present & (1u << b))) continue;
            const mpm_nodal *f = ct->field[b];
            for (int64_t k = 0; k < f->n_active; k++) {
                int64_t i0, i1, j0, j1;
                mpm_tile_range(g, f->active[k], &i0, &i1, &j0, &j1);
                for (int64_t j = j0; j < j1; j++)
                    for (int64_t n = j * g->nxn + i0; n < j * g->nxn + i1; n++)
                        for (int c = 0; c < nc; c++) dst[c * N + n] += nodal_value(g, f, field, c, n);
            }
        }
    }
    if (ptr) *ptr = dst;
    if (ncomp) *ncomp = nc;
    if (stride) *stride = N;
    if (nxn) *nxn = g->nxn;
    if (nyn) *nyn = g->nyn;
    if (pad) *pad = MPM_PAD;
    return MPM_OK;
}

mpm_status mpm_sim_grid_field(mpm_ctx *ctx, mpm_sim *s, int field, double **ptr,
                              int64_t *ncomp, int64_t *stride, int64_t *nxn, int64_t *nyn,
                              int64_t *pad)
{
    return mpm_sim_body_grid_field(ctx, s, -1, field, ptr, ncomp, stride, nxn, nyn, pad);
}

/* Whether every particle passes particles_check, field by field in loops
 * without branches that the compiler vectorises (on 100k particles about
 * 10x faster than the per-particle checks with their messages); *msum
 * gets the total mass, summed in particle order. */
static int particles_all_valid(const mpm_sim *s, double *msum)
{
    const mpm_particles *P = &s->p;
    const mpm_grid *g = &s->g;
    const int64_t n = P->n;
    const size_t N = (size_t)n;
    const double x0 = g->ox, x1 = g->ox + (double)g->nx * g->h;
    const double y0 = g->oy, y1 = g->oy + (double)g->ny * g->h;
    const double *restrict mass = P->mass, *restrict vol0 = P->vol0, *restrict pos = P->pos;
    const double *restrict F = P->F;
    int bad = 0;
    for (int64_t p = 0; p < n; p++)
        bad |= !(vol0[p] > 0.0) | !(vol0[p] < INFINITY) | !(mass[p] > 0.0) |
               !(mass[p] < INFINITY) | !(pos[p] >= x0) | !(pos[p] < x1) | !(pos[n + p] >= y0) |
               !(pos[n + p] < y1);
    if (s->solver.interp != MPM_INTERP_MPM) {
        const double hmax = s->solver.interp == MPM_INTERP_UGIMP ? 0.5 * g->h : INFINITY;
        const double *restrict half = P->half0;
        for (size_t i = 0; i < 2 * N; i++) bad |= !(half[i] > 0.0) | !(half[i] <= hmax);
    }
    const int32_t *restrict mat = P->material, *restrict body = P->body;
    const int32_t nmat = s->nmat, nb = s->ct.enabled ? MPM_MAX_BODIES : INT32_MAX;
    for (int64_t p = 0; p < n; p++)
        bad |= (mat[p] < 0) | (mat[p] >= nmat) | (body[p] < 0 && s->ct.enabled) | (body[p] >= nb);
    const int nv = s->solver.transfer != MPM_TRANSFER_FLIP ? 5 : 4;
    const double *restrict vals[5] = {P->vel, P->F, P->stress, P->state, P->affine};
    const size_t len[5] = {2 * N, 4 * N, 4 * N, (size_t)P->nstate * N, 4 * N};
    for (int f = 0; f < nv; f++) {
        const double *restrict v = vals[f];
        for (size_t i = 0; i < len[f]; i++) bad |= !(fabs(v[i]) < INFINITY);
    }
    for (int64_t p = 0; p < n; p++) bad |= !(mpm_det2(F, n, p) > 0.0);
    if (bad) return 0;
    double sum = 0.0;
    for (int64_t p = 0; p < n; p++) sum += mass[p];
    *msum = sum;
    return 1;
}

/* Every particle's fields as a step relies on them; *msum gets the total
 * mass.  The message names the particle, the field (and component) and the
 * value.  Nothing is written. */
static mpm_status particles_check(mpm_ctx *ctx, const mpm_sim *s, double *msum)
{
    static const char *const FC[4] = {"F11", "F12", "F21", "F22"};
    static const char *const SC[4] = {"xx", "yy", "zz", "xy"};
    const mpm_particles *P = &s->p;
    const mpm_grid *g = &s->g;
    const int64_t n = P->n;
    const int ns = P->nstate;
    MPM_CHECK(ctx, s->nmat > 0, MPM_EINVAL, "the scene has no material");
    if (particles_all_valid(s, msum)) return MPM_OK;
    /* find the first offending particle and say what is wrong */
    const double x0 = g->ox, x1 = g->ox + (double)g->nx * g->h;
    const double y0 = g->oy, y1 = g->oy + (double)g->ny * g->h;
    const int gimp = s->solver.interp == MPM_INTERP_UGIMP;
    double sum = 0.0;
    for (int64_t p = 0; p < n; p++) {
        const double m = P->mass[p], v0 = P->vol0[p], lx = P->half0[p], ly = P->half0[n + p];
        const double x = P->pos[p], y = P->pos[n + p];
        const int32_t mat = P->material[p];
        /* vol0 before mass: a bad initial volume gives a bad mass too */
        if (!(isfinite(v0) && v0 > 0.0))
            return MPM_FAIL(ctx, MPM_EINVAL, s->step, p,
                            "particle %lld: vol0 (initial volume) %g must be positive and finite",
                            (long long)p, v0);
        if (!(isfinite(m) && m > 0.0))
            return MPM_FAIL(ctx, MPM_EINVAL, s->step, p,
                            "particle %lld: mass %g must be positive and finite", (long long)p, m);
        if (s->solver.interp != MPM_INTERP_MPM &&
            !(lx > 0.0 && ly > 0.0 && (!gimp || (lx <= 0.5 * g->h && ly <= 0.5 * g->h))))
            return MPM_FAIL(ctx, MPM_EINVAL, s->step, p,
                            "particle %lld: half0 (half-sizes) (%g, %g) must be positive%s (h = %g)",
                            (long long)p, lx, ly, gimp ? " and at most h/2 for uGIMP" : "", g->h);
        if (s->ct.enabled && (P->body[p] < 0 || P->body[p] >= MPM_MAX_BODIES))
            return MPM_FAIL(ctx, MPM_EINVAL, s->step, p,
                            "particle %lld: body id %d must lie in 0..%d with contact",
                            (long long)p, (int)P->body[p], MPM_MAX_BODIES - 1);
        if (mat < 0 || mat >= s->nmat)
            return MPM_FAIL(ctx, MPM_EINVAL, s->step, p,
                            "particle %lld: material id %d is not one of the %d materials",
                            (long long)p, (int)mat, s->nmat);
        if (!(isfinite(x) && isfinite(y)))
            return MPM_FAIL(ctx, MPM_ENONFINITE, s->step, p,
                            "particle %lld: pos (%g, %g) is not finite", (long long)p, x, y);
        if (!(x >= x0 && x < x1 && y >= y0 && y < y1))
            return MPM_FAIL(ctx, MPM_EBOUNDS, s->step, p,
                            "particle %lld at (%g, %g) lies outside the box [%g, %g] x [%g, %g]",
                            (long long)p, x, y, x0, x1, y0, y1);
        for (int c = 0; c < 2; c++)
            if (!isfinite(P->vel[c * n + p]))
                return MPM_FAIL(ctx, MPM_ENONFINITE, s->step, p,
                                "particle %lld: vel[%d] = %g is not finite", (long long)p, c,
                                P->vel[c * n + p]);
        for (int c = 0; c < 4; c++)
            if (!isfinite(P->F[c * n + p]))
                return MPM_FAIL(ctx, MPM_ENONFINITE, s->step, p,
                                "particle %lld: F %s = %g is not finite", (long long)p, FC[c],
                                P->F[c * n + p]);
        for (int c = 0; c < 4; c++)
            if (!isfinite(P->stress[c * n + p]))
                return MPM_FAIL(ctx, MPM_ENONFINITE, s->step, p,
                                "particle %lld: stress %s = %g is not finite", (long long)p, SC[c],
                                P->stress[c * n + p]);
        for (int k = 0; k < ns; k++)
            if (!isfinite(P->state[(size_t)k * (size_t)n + (size_t)p]))
                return MPM_FAIL(ctx, MPM_ENONFINITE, s->step, p,
                                "particle %lld: state variable %d = %g is not finite", (long long)p,
                                k, P->state[(size_t)k * (size_t)n + (size_t)p]);
        for (int c = 0; c < 4 && s->solver.transfer != MPM_TRANSFER_FLIP; c++)
            if (!isfinite(P->affine[c * n + p]))
                return MPM_FAIL(ctx, MPM_ENONFINITE, s->step, p,
                                "particle %lld: affine[%d] = %g is not finite", (long long)p, c,
                                P->affine[c * n + p]);
        const double J = mpm_det2(P->F, n, p);
        if (!(J > 0.0))
            return MPM_FAIL(ctx, MPM_EJACOBIAN, s->step, p, "particle %lld: det F = %g <= 0",
                            (long long)p, J);
        sum += m;
    }
    *msum = sum;
    return MPM_OK;
}

mpm_status mpm_sim_check(mpm_ctx *ctx, mpm_sim *s)
{
    MPM_CHECK(ctx, s != NULL, MPM_EINVAL, "simulation is NULL");
    double msum = 0.0;
    MPM_TRY(particles_check(ctx, s, &msum));
    const int64_t n = s->p.n;
    s->m_light = s->solver.mass_tol * msum / (double)n;
    /* contact's tensile release threshold: far above the round-off of the
     * stress of a body in free flight (~1e-13 Pa of either sign), far below
     * any real tension (a strain of 1e-9) */
    double emax = 0.0;
    for (int k = 0; k < s->nmat; k++)
        if (s->mat[k].E > emax) emax = s->mat[k].E;
    s->ct.tn_tol = 1e-9 * emax;
    return MPM_OK;
}

mpm_status mpm_sim_validate(mpm_ctx *ctx, const mpm_sim *s)
{
    MPM_CHECK(ctx, s != NULL, MPM_EINVAL, "simulation is NULL");
    double msum = 0.0;
    return particles_check(ctx, s, &msum);
}

mpm_status mpm_sim_check_bounds(mpm_ctx *ctx, const mpm_sim *s)
{
    MPM_CHECK(ctx, s != NULL, MPM_EINVAL, "simulation is NULL");
    const mpm_particles *P = &s->p;
    const mpm_grid *g = &s->g;
    const int64_t n = P->n;
    const double x0 = g->ox, x1 = g->ox + (double)g->nx * g->h;
    const double y0 = g->oy, y1 = g->oy + (double)g->ny * g->h;
    /* Inside the box, the stencils of MPM and uGIMP (half-sizes <= h/2)
     * stay inside the padded grid; the Gauss points of a scheme mapped by F
     * are checked as the binning of the next step would check them. */
    const int mapped = s->interp.reach_lo < 0;
    int32_t nd[4 * MPM_MAX_GAUSS * MPM_MAX_GAUSS];
    double buf[3 * 4 * MPM_MAX_GAUSS * MPM_MAX_GAUSS];
    for (int64_t p = 0; p < n; p++) {
        const double x = P->pos[p], y = P->pos[n + p];
        if (!(x >= x0 && x < x1 && y >= y0 && y < y1))
            return MPM_FAIL(ctx, isfinite(x) && isfinite(y) ? MPM_EBOUNDS : MPM_ENONFINITE,
                            s->step, p,
                            "step %lld: particle %lld at (%g, %g) lies outside the box "
                            "[%g, %g] x [%g, %g]",
                            (long long)s->step, (long long)p, x, y, x0, x1, y0, y1);
        if (mapped) {
            const double Fp[4] = {P->F[p], P->F[n + p], P->F[2 * n + p], P->F[3 * n + p]};
            const int64_t hx = (int64_t)floor((x - g->ox) * g->inv_h) + MPM_PAD;
            const int64_t hy = (int64_t)floor((y - g->oy) * g->inv_h) + MPM_PAD;
            int reach[4] = {0, 0, 0, 0};
            if (mpm_interp_fill(&s->interp, g, x, y, P->half0[p], P->half0[n + p], Fp, hx, hy,
                                nd, buf, reach))
                return MPM_FAIL(ctx, MPM_EBOUNDS, s->step, p,
                                "step %lld: the domain of particle %lld at (%g, %g), mapped by F "
                                "(%g, %g, %g, %g), leaves the grid",
                                (long long)s->step, (long long)p, x, y, Fp[0], Fp[1], Fp[2],
                                Fp[3]);
        }
    }
    return MPM_OK;
}

double mpm_signal_speed(const mpm_sim *s, int64_t p)
{
    const mpm_particles *P = &s->p;
    const int64_t n = P->n;
    const mpm_material *m = &s->mat[P->material[p]];
    const double J = mpm_det2(P->F, n, p);
    const double vx = P->vel[p], vy = P->vel[n + p];
    /* c^2 = (lambda + 2 G) / rho, rho = m / (J V0) */
    return sqrt((m->lam + 2.0 * m->G) * J * P->vol0[p] / P->mass[p]) + sqrt(vx * vx + vy * vy);
}

mpm_status mpm_sim_energy(mpm_ctx *ctx, const mpm_sim *s, mpm_energy *out)
{
    MPM_CHECK(ctx, s != NULL && out != NULL, MPM_EINVAL, "simulation or output is NULL");
    const mpm_particles *P = &s->p;
    const int64_t n = P->n;
    const double gx = s->solver.gravity[0], gy = s->solver.gravity[1];
    double ke = 0.0, se = 0.0, ge = 0.0, mx = 0.0, my = 0.0, mt = 0.0;
    /* serial: the sums are reproducible bit for bit */
    for (int64_t p = 0; p < n; p++) {
        const double m = P->mass[p], vx = P->vel[p], vy = P->vel[n + p];
        ke += 0.5 * m * (vx * vx + vy * vy);
        mx += m * vx;
        my += m * vy;
        mt += m;
        ge -= m * (gx * P->pos[p] + gy * P->pos[n + p]);
        const int32_t k = P->material[p];
        if (k >= 0 && k < s->nmat) {
            const double sg[4] = {P->stress[p], P->stress[n + p], P->stress[2 * n + p],
                                  P->stress[3 * n + p]};
            se += mpm_material_energy_density(&s->mat[k], sg) * mpm_det2(P->F, n, p) *
                  P->vol0[p];
        }
    }
    out->kinetic = ke;
    out->strain = se;
    out->gravity = ge;
    out->momentum[0] = mx;
    out->momentum[1] = my;
    out->mass = mt;
    return MPM_OK;
}

void mpm_sim_timing(const mpm_sim *s, mpm_timing *out)
{
    if (s && out) *out = s->timing;
}

void mpm_sim_timing_reset(mpm_sim *s)
{
    if (s) memset(&s->timing, 0, sizeof s->timing);
}
