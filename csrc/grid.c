/* Background grid: nodal storage, tile activity, and the grid update.
 * Only nodes in active tiles (those within reach of a particle) are cleared
 * or updated, so empty regions of the box cost nothing per step. */
#include "mpm_internal.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

void mpm_grid_layout(int *pad, int *tile)
{
    if (pad) *pad = MPM_PAD;
    if (tile) *tile = MPM_TILE;
}

mpm_status mpm_grid_spec_check(mpm_ctx *ctx, const mpm_grid_spec *spec)
{
    MPM_CHECK(ctx, spec != NULL, MPM_EINVAL, "grid spec is NULL");
    MPM_CHECK(ctx, isfinite(spec->h) && spec->h > 0.0, MPM_EINVAL,
              "grid cell size h = %g must be positive and finite", spec->h);
    MPM_CHECK(ctx, isfinite(spec->origin[0]) && isfinite(spec->origin[1]), MPM_EINVAL,
              "grid origin (%g, %g) must be finite", spec->origin[0], spec->origin[1]);
    MPM_CHECK(ctx, spec->nx >= 1 && spec->ny >= 1, MPM_EINVAL,
              "grid needs at least one cell in each direction (nx = %lld, ny = %lld)",
              (long long)spec->nx, (long long)spec->ny);
    /* node counts with the padding, in double: no integer sum can overflow
     * (nx may be as large as INT64_MAX) */
    const double nxn = (double)spec->nx + (1 + 2 * MPM_PAD), nyn = (double)spec->ny + (1 + 2 * MPM_PAD);
    MPM_CHECK(ctx, nxn * nyn < 2.0e9, MPM_EINVAL,
              "nx, ny: a grid of %lld x %lld cells is too large: %.4g nodes with the padding, "
              "at most 2e9",
              (long long)spec->nx, (long long)spec->ny, nxn * nyn);
    static const char *const side[4] = {"xmin", "xmax", "ymin", "ymax"};
    for (int s = 0; s < 4; s++) {
        MPM_CHECK(ctx, spec->bc[s] >= MPM_BC_FREE && spec->bc[s] <= MPM_BC_FRICTION, MPM_EINVAL,
                  "bc %s: condition %d is not one of free (0), fixed (1), slip (2), "
                  "friction (3)", side[s], spec->bc[s]);
        MPM_CHECK(ctx, spec->bc[s] != MPM_BC_FRICTION || (isfinite(spec->mu[s]) && spec->mu[s] >= 0.0),
                  MPM_EINVAL, "wall_mu %s: wall friction mu = %g must be finite and >= 0",
                  side[s], spec->mu[s]);
    }
    return MPM_OK;
}

void mpm_nodal_release(mpm_nodal *nf)
{
    if (!nf) return;
    free(nf->mp);
    free(nf->tile_on);
    free(nf->active);
    free(nf->prev);
    free(nf->vreg_part);
    free(nf->vreg_tmask);
    free(nf->fbar);
    memset(nf, 0, sizeof *nf);
}

mpm_status mpm_nodal_alloc(mpm_ctx *ctx, const mpm_grid *g, mpm_nodal *nf, int contact)
{
    memset(nf, 0, sizeof *nf);
    const size_t N = (size_t)g->nnodes, per = contact ? 12 + MPM_NCS : 12;
    /* One block for the nodal values.  calloc: pages of an empty region
     * are never touched. */
    nf->mp = calloc(per * N, sizeof(double));
    nf->tile_on = calloc((size_t)g->ntiles, 1);
    nf->active = malloc((size_t)g->ntiles * sizeof(int64_t));
    nf->prev = malloc((size_t)g->ntiles * sizeof(int64_t));
    if (!nf->mp || !nf->tile_on || !nf->active || !nf->prev) {
        mpm_nodal_release(nf);
        return MPM_FAIL(ctx, MPM_ENOMEM, -1, -1, "cannot allocate nodal fields of %lld nodes",
                        (long long)g->nnodes);
    }
    nf->f = nf->mp + 4 * N;
    nf->v = nf->f + 2 * N;
    nf->aw = nf->v + 2 * N;
    nf->cs = contact ? nf->aw + 4 * N : NULL;
    return MPM_OK;
}

void mpm_grid_release(mpm_grid *g)
{
    if (!g) return;
    mpm_nodal_release(&g->all);
    free(g->fi);
    free(g->diag);
    free(g->bcmask);
    memset(g, 0, sizeof *g);
}

mpm_status mpm_grid_init(mpm_ctx *ctx, mpm_grid *g, const mpm_grid_spec *spec)
{
    memset(g, 0, sizeof *g);
    MPM_TRY(mpm_grid_spec_check(ctx, spec));
    g->ox = spec->origin[0];
    g->oy = spec->origin[1];
    g->h = spec->h;
    g->inv_h = 1.0 / spec->h;
    g->nx = spec->nx;
    g->ny = spec->ny;
    memcpy(g->bc, spec->bc, sizeof g->bc);
    for (int k = 0; k < 4; k++) g->wall_mu[k] = spec->bc[k] == MPM_BC_FRICTION ? spec->mu[k] : 0.0;
    /* A point never leaves through a wall: its nodes on and beyond the wall
     * do not move into it, but the interior nodes of its stencil do, so the
     * position update can carry a centre a little past the wall (seen:
     * 1e-7 m); it is put back on the wall (g2p.c). */
    {
        const double lo[2] = {g->ox, g->oy};
        const double hi[2] = {g->ox + ((double)spec->nx - 1e-9) * g->h,
                              g->oy + ((double)spec->ny - 1e-9) * g->h};
        for (int d = 0; d < 2; d++) {
            g->wlo[d] = spec->bc[2 * d] != MPM_BC_FREE ? lo[d] : -INFINITY;
            g->whi[d] = spec->bc[2 * d + 1] != MPM_BC_FREE ? hi[d] : INFINITY;
        }
    }
    g->nxn = spec->nx + 1 + 2 * MPM_PAD;
    g->nyn = spec->ny + 1 + 2 * MPM_PAD;
    g->nnodes = g->nxn * g->nyn;
    g->ntx = (g->nxn + MPM_TILE - 1) / MPM_TILE;
    g->nty = (g->nyn + MPM_TILE - 1) / MPM_TILE;
    g->ntiles = g->ntx * g->nty;

    MPM_TRY(mpm_nodal_alloc(ctx, g, &g->all, 0));
    g->fi = calloc(2 * (size_t)g->nnodes, sizeof(double));
    g->bcmask = calloc((size_t)g->nnodes, 1);
    if (!g->fi || !g->bcmask) {
        mpm_grid_release(g);
        return MPM_FAIL(ctx, MPM_ENOMEM, -1, -1, "cannot allocate a grid of %lld nodes",
                        (long long)(g->nnodes));
    }

    /* Boundary masks: the node line of a side and the ghost nodes beyond it. */
    const int64_t i0 = MPM_PAD, i1 = MPM_PAD + g->nx, j0 = MPM_PAD, j1 = MPM_PAD + g->ny;
    for (int64_t j = 0; j < g->nyn; j++)
        for (int64_t i = 0; i < g->nxn; i++) {
            unsigned char m = 0;
            int sides[4] = {i <= i0, i >= i1, j <= j0, j >= j1};
            for (int s = 0; s < 4; s++) {
                if (!sides[s] || g->bc[s] == MPM_BC_FREE) continue;
                if (g->bc[s] == MPM_BC_FIXED) m |= 3;
                else if (g->bc[s] == MPM_BC_SLIP) m |= (s < 2) ? 1 : 2; /* the normal component */
                else m |= (unsigned char)(4u << s);                    /* frictional wall */
            }
            g->bcmask[j * g->nxn + i] = m;
        }
    return MPM_OK;
}

/* Zero the nodal fields of field nf on one node tile: the scattered sums
 * (mass, momentum, force, contact sums), and with `all` the velocities
 * too.  A tile active in consecutive steps needs only the sums cleared:
 * the grid passes write v and aw on every node of an active tile
 * (field_velocity, node_update), and a tile that falls inactive is
 * cleared whole, so that nodes out of reach read zero. */
static void tile_clear(const mpm_grid *g, mpm_nodal *nf, int64_t t, int all)
{
    int64_t i0, i1, j0, j1;
    mpm_tile_range(g, t, &i0, &i1, &j0, &j1);
    const size_t w = (size_t)(i1 - i0) * sizeof(double);
    for (int64_t j = j0; j < j1; j++) {
        const size_t n0 = (size_t)(j * g->nxn + i0);
        memset(nf->mp + 4 * n0, 0, 4 * w);
        memset(nf->f + 2 * n0, 0, 2 * w);
        if (nf->cs) memset(nf->cs + MPM_NCS * n0, 0, MPM_NCS * w);
        if (all) {
            memset(nf->v + 2 * n0, 0, 2 * w);
            memset(nf->aw + 4 * n0, 0, 4 * w);
        }
    }
}

void mpm_grid_activate(const mpm_grid *g, mpm_nodal *nf, const int64_t *ptiles, int64_t n_ptiles,
                       int dilate, int nthreads)
{
    /* Previous active set becomes `prev`; flags are cleared lazily. */
    int64_t *tmp = nf->prev;
    nf->prev = nf->active;
    nf->n_prev = nf->n_active;
    nf->active = tmp;
    for (int64_t k = 0; k < nf->n_prev; k++) nf->tile_on[nf->prev[k]] = 2; /* was on */

    int64_t na = 0;
    for (int64_t k = 0; k < n_ptiles; k++) {
        const int64_t t = ptiles[k], tx = t % g->ntx, ty = t / g->ntx;
        for (int64_t b = ty - dilate; b <= ty + dilate; b++) {
            if (b < 0 || b >= g->nty) continue;
            for (int64_t a = tx - dilate; a <= tx + dilate; a++) {
                if (a < 0 || a >= g->ntx) continue;
                const int64_t u = b * g->ntx + a;
                if (nf->tile_on[u] != 1) {
                    nf->tile_on[u] = 1;
                    nf->active[na++] = u;
                }
            }
        }
    }
    nf->n_active = na;
    /* Tiles that fell inactive: clear and unflag. */
    for (int64_t k = 0; k < nf->n_prev; k++) {
        const int64_t t = nf->prev[k];
        if (nf->tile_on[t] == 2) {
            tile_clear(g, nf, t, 1);
            nf->tile_on[t] = 0;
        }
    }
#pragma omp parallel for schedule(static) num_threads(nthreads)
    for (int64_t k = 0; k < na; k++) tile_clear(g, nf, nf->active[k], 0);
}

/* The nodal fields of this step: g.all, or with multi-body contact one per
 * body present, in the contact order (the bodies' fields are allocated by
 * mpm_contact_prepare). */
int mpm_grid_fields(const mpm_sim *s, mpm_nodal **out)
{
    const mpm_contact *ct = &s->ct;
    if (!ct->multi) {
        out[0] = (mpm_nodal *)&s->g.all;
        return 1;
    }
    int k = 0;
    for (int r = 0; r < MPM_MAX_BODIES; r++) {
        const int b = ct->order[r];
        if (ct->present & (1u << b)) out[k++] = ct->field[b];
    }
    return k;
}

/* Nodal velocity of node n (padded column i, row j) of field nf with the
 * boundary conditions; `regions` (a tile constant, so the compiler drops
 * the call where it is 0) applies the velocity regions of rmask. */
static inline void node_velocity(const mpm_sim *s, mpm_nodal *nf, int64_t n, int64_t i,
                                 int64_t j, int regions, unsigned rmask)
{
    const double m = nf->mp[4 * n];
    double vx = m > 0.0 ? nf->mp[4 * n + 1] / m : 0.0;
    double vy = m > 0.0 ? nf->mp[4 * n + 2] / m : 0.0;
    mpm_box_bc(&s->g, n, &vx, &vy);
    if (regions) mpm_vbc_apply(s, rmask, i, j, m, 0.0, 0.0, 0.0, 0.0, &vx, &vy, NULL);
    nf->v[2 * n] = vx;
    nf->v[2 * n + 1] = vy;
}

static void field_velocity(mpm_sim *s, mpm_nodal *nf)
{
    const mpm_grid *g = &s->g;
#pragma omp parallel for schedule(static) num_threads(s->nthreads)
    for (int64_t k = 0; k < nf->n_active; k++) {
        int64_t i0, i1, j0, j1;
        mpm_tile_range(g, nf->active[k], &i0, &i1, &j0, &j1);
        const unsigned rm = s->n_vreg ? mpm_vbc_tile_mask(s, i0, i1, j0, j1) : 0u;
        if (!rm) {
            for (int64_t j = j0; j < j1; j++)
                for (int64_t i = i0; i < i1; i++)
                    node_velocity(s, nf, j * g->nxn + i, i, j, 0, 0u);
        } else {
            for (int64_t j = j0; j < j1; j++)
                for (int64_t i = i0; i < i1; i++)
                    node_velocity(s, nf, j * g->nxn + i, i, j, 1, rm);
        }
    }
}

void mpm_grid_velocity(mpm_sim *s)
{
    mpm_nodal *fl[MPM_MAX_BODIES];
    const int nf = mpm_grid_fields(s, fl);
    for (int b = 0; b < nf; b++) field_velocity(s, fl[b]);
}

void mpm_grid_clear_momentum(mpm_sim *s)
{
    const mpm_grid *g = &s->g;
    mpm_nodal *fl[MPM_MAX_BODIES];
    const int nfl = mpm_grid_fields(s, fl);
    for (int b = 0; b < nfl; b++) {
        mpm_nodal *nf = fl[b];
#pragma omp parallel for schedule(static) num_threads(s->nthreads)
        for (int64_t k = 0; k < nf->n_active; k++) {
            int64_t i0, i1, j0, j1;
            mpm_tile_range(g, nf->active[k], &i0, &i1, &j0, &j1);
            for (int64_t j = j0; j < j1; j++)
                for (int64_t n = j * g->nxn + i0; n < j * g->nxn + i1; n++)
                    nf->mp[4 * n + 1] = nf->mp[4 * n + 2] = 0.0;
        }
    }
}

/* Grid update of node n (padded column i, row j) of field nf: damping,
 * light-node guard, momentum update, boundary conditions, then (with
 * `regions`, a tile constant) the velocity regions of rmask, whose
 * reactions add into part. */
static inline void node_update(const mpm_sim *s, mpm_nodal *nf, int64_t n, int64_t i, int64_t j,
                               int regions, unsigned rmask, double *part)
{
    const double dt = s->dt, inv_dt = 1.0 / dt, alpha = s->solver.damping;
    double *restrict mp = nf->mp, *restrict f = nf->f, *restrict aw = nf->aw;
    const double m = mp[4 * n];
    if (m <= 0.0) {
        aw[4 * n] = aw[4 * n + 1] = aw[4 * n + 2] = aw[4 * n + 3] = 0.0;
        return;
    }
    const double inv_m = 1.0 / m;
    const double v0x = mp[4 * n + 1] * inv_m, v0y = mp[4 * n + 2] * inv_m;
    const double f0x = f[2 * n], f0y = f[2 * n + 1];
    double fx = f0x, fy = f0y;
    /* Local non-viscous damping (Cundall 1987): a force of
     * magnitude alpha |f| opposing the nodal velocity. */
    if (alpha > 0.0) {
        fx -= alpha * fabs(fx) * (v0x > 0.0 ? 1.0 : (v0x < 0.0 ? -1.0 : 0.0));
        fy -= alpha * fabs(fy) * (v0y > 0.0 ? 1.0 : (v0y < 0.0 ? -1.0 : 0.0));
    }
    /* Light nodes (a stencil barely touching them) take no
     * force: f/m would be large and throw particles off. */
    if (m < s->m_light) fx = fy = 0.0;
    double wx = v0x + dt * fx * inv_m, wy = v0y + dt * fy * inv_m;
    mpm_box_bc(&s->g, n, &wx, &wy);
    /* Prescribed velocities override the box sides; the reaction uses the
     * undamped force (velocity_bc.c). */
    if (regions) mpm_vbc_apply(s, rmask, i, j, m, v0x, v0y, f0x, f0y, &wx, &wy, part);
    /* The acceleration includes the boundary reaction, so the
     * FLIP update sees the constraint. */
    aw[4 * n] = (wx - v0x) * inv_dt;
    aw[4 * n + 1] = (wy - v0y) * inv_dt;
    aw[4 * n + 2] = wx;
    aw[4 * n + 3] = wy;
    mp[4 * n + 1] = wx * m;
    mp[4 * n + 2] = wy * m;
    f[2 * n] = fx;
    f[2 * n + 1] = fy;
}

static void field_update(mpm_sim *s, mpm_nodal *nf)
{
    const mpm_grid *g = &s->g;
    const int nreg = s->n_vreg;
#pragma omp parallel for schedule(static) num_threads(s->nthreads)
    for (int64_t k = 0; k < nf->n_active; k++) {
        int64_t i0, i1, j0, j1;
        mpm_tile_range(g, nf->active[k], &i0, &i1, &j0, &j1);
        const unsigned rm = nreg ? mpm_vbc_tile_mask(s, i0, i1, j0, j1) : 0u;
        if (!rm) {
            if (nreg) nf->vreg_tmask[k] = 0;
            for (int64_t j = j0; j < j1; j++)
                for (int64_t i = i0; i < i1; i++)
                    node_update(s, nf, j * g->nxn + i, i, j, 0, 0u, NULL);
        } else {
            /* this tile's own slot of partial reactions (summed in tile order) */
            double *part = nf->vreg_part + (size_t)k * (2 * MPM_MAX_VREGIONS);
            for (int c = 0; c < 2 * MPM_MAX_VREGIONS; c++) part[c] = 0.0;
            nf->vreg_tmask[k] = (unsigned char)rm;
            for (int64_t j = j0; j < j1; j++)
                for (int64_t i = i0; i < i1; i++)
                    node_update(s, nf, j * g->nxn + i, i, j, 1, rm, part);
        }
    }
}

void mpm_grid_update(mpm_sim *s)
{
    mpm_nodal *fl[MPM_MAX_BODIES];
    const int nf = mpm_grid_fields(s, fl);
    for (int b = 0; b < nf; b++) field_update(s, fl[b]);
}
