/* Binning: every particle's listed tile and stencil, the counting sort of
 * the particles by tile and the tile colouring, at the start of every step
 * (the cached listing is kept while no particle leaves its tile's slack). */
#include "transfer.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

/* List particle p in the tile of its home node (hx, hy). */
static inline void list_in(int32_t *pt, int64_t n, int64_t p, int64_t hx, int64_t hy)
{
    pt[p] = (int32_t)(hx / MPM_TILE);
    pt[n + p] = (int32_t)(hy / MPM_TILE);
}

/* Stencil of particle p at its current position and F, and its listed
 * tile.  Returns 0, or 1 if it (or its stencil) left the grid.  *moved is
 * set when the particle is listed in a new tile (its home cell drifted more
 * than s->slack cells out of the old one); r[] collects the reach from the
 * home cell (schemes whose reach depends on F). */
MPM_INLINE int bin_stencil(mpm_sim *s, int64_t p, int *moved, int r[4])
{
    const mpm_grid *g = &s->g;
    const mpm_particles *P = &s->p;
    const int64_t n = P->n;
    const double x = P->pos[p], y = P->pos[n + p];
    int64_t hx, hy;
    if (mpm_home_node(g, x, y, &hx, &hy)) return 1;
    /* still within `slack` cells of the tile it is listed in? */
    int32_t *restrict pt = s->ptile;
    const int64_t x0 = (int64_t)pt[p] * MPM_TILE, y0 = (int64_t)pt[n + p] * MPM_TILE;
    const int64_t a = s->slack;
    if (hx < x0 - a || hx >= x0 + MPM_TILE + a || hy < y0 - a || hy >= y0 + MPM_TILE + a) {
        list_in(pt, n, p, hx, hy);
        *moved = 1;
    }
    double Fp[4] = {1.0, 0.0, 0.0, 1.0};
    if (s->interp.reach_lo < 0) {
        Fp[0] = P->F[p];
        Fp[1] = P->F[n + p];
        Fp[2] = P->F[2 * n + p];
        Fp[3] = P->F[3 * n + p];
    }
    return mpm_interp_fill(&s->interp, g, x, y, P->half0[p], P->half0[n + p], Fp, hx, hy,
                           s->sn + (size_t)p * (size_t)s->interp.ni,
                           s->sw + (size_t)p * (size_t)s->interp.nd, r);
}

/* Stable counting sort of the particles by tile into perm, with the
 * non-empty tiles listed per colour (cost: particles + tiles).  The
 * particles are counted and placed in MPM_SORT_CHUNKS fixed index ranges,
 * in parallel; the order (tile, then particle index) is the serial one for
 * any thread count. */
static inline int64_t listed_tile(const mpm_sim *s, int64_t p)
{
    return (int64_t)s->ptile[s->p.n + p] * s->g.ntx + s->ptile[p];
}

/* List every particle in the tile of its home cell (positions inside the
 * grid, as checked by bin_stencil). */
static void list_exactly(mpm_sim *s)
{
    const mpm_grid *g = &s->g;
    const int64_t n = s->p.n;
    const double *restrict pos = s->p.pos;
    int32_t *restrict pt = s->ptile;
#pragma omp parallel for schedule(static) num_threads(s->nthreads)
    for (int64_t p = 0; p < n; p++) {
        int64_t hx = 0, hy = 0;
        mpm_home_node(g, pos[p], pos[n + p], &hx, &hy);
        list_in(pt, n, p, hx, hy);
    }
}

static void sort_by_tile(mpm_sim *s)
{
    mpm_grid *g = &s->g;
    const int64_t n = s->p.n, T = g->ntiles;
    int64_t *restrict cnt = s->tile_count; /* MPM_SORT_CHUNKS x T */
#pragma omp parallel for schedule(static) num_threads(s->nthreads)
    for (int c = 0; c < MPM_SORT_CHUNKS; c++) {
        int64_t *restrict k = cnt + (size_t)c * (size_t)T;
        memset(k, 0, (size_t)T * sizeof(int64_t));
        const int64_t p1 = n * (c + 1) / MPM_SORT_CHUNKS;
        for (int64_t p = n * c / MPM_SORT_CHUNKS; p < p1; p++) k[listed_tile(s, p)]++;
    }
    int64_t acc = 0;
    s->n_ptiles = 0;
    for (int c = 0; c < 4; c++) s->n_ctiles[c] = 0;
    for (int64_t t = 0; t < T; t++) {
        s->tile_start[t] = acc;
        for (int c = 0; c < MPM_SORT_CHUNKS; c++) {
            const int64_t v = cnt[(size_t)c * (size_t)T + (size_t)t];
            cnt[(size_t)c * (size_t)T + (size_t)t] = acc; /* becomes the write cursor */
            acc += v;
        }
        if (acc > s->tile_start[t]) {
            const int64_t tx = t % g->ntx, ty = t / g->ntx;
            const int col = (int)((tx & 1) | ((ty & 1) << 1));
            s->ctiles[col][s->n_ctiles[col]++] = t;
            s->ptiles_all[s->n_ptiles++] = t;
        }
    }
    s->tile_start[T] = acc;
    for (int c = 0; c < 4; c++) {
        int64_t *pre = s->cprefix[c];
        pre[0] = 0;
        for (int64_t k = 0; k < s->n_ctiles[c]; k++) {
            const int64_t t = s->ctiles[c][k];
            pre[k + 1] = pre[k] + (s->tile_start[t + 1] - s->tile_start[t]);
        }
    }
#pragma omp parallel for schedule(static) num_threads(s->nthreads)
    for (int c = 0; c < MPM_SORT_CHUNKS; c++) {
        int64_t *restrict k = cnt + (size_t)c * (size_t)T;
        const int64_t p1 = n * (c + 1) / MPM_SORT_CHUNKS;
        for (int64_t p = n * c / MPM_SORT_CHUNKS; p < p1; p++) s->perm[k[listed_tile(s, p)]++] = p;
    }
    if (s->ct.enabled) {
        /* which bodies have particles in each tile (contact.c) */
        uint32_t *tb = s->ct.tile_bodies, all = 0;
        const int32_t *body = s->p.body;
        const int64_t np = s->n_ptiles;
        memset(tb, 0, (size_t)T * sizeof(uint32_t));
#pragma omp parallel for schedule(static) num_threads(s->nthreads) reduction(| : all)
        for (int64_t k = 0; k < np; k++) {
            const int64_t t = s->ptiles_all[k];
            uint32_t b = 0;
            for (int64_t q = s->tile_start[t]; q < s->tile_start[t + 1]; q++)
                b |= 1u << body[s->perm[q]];
            tb[t] = b;
            all |= b;
        }
        s->ct.present = all;
    }
    s->sorted = 1;
}

MPM_HOT mpm_status mpm_step_prepare(mpm_ctx *ctx, mpm_sim *s)
{
    double t0 = mpm_wtime();

    /* Listed tile and stencil of every particle (weights and gradients once
     * per particle per step, reused by every transfer of the step). */
    const int64_t n = s->p.n;
    mpm_fault fault = {-1, MPM_OK};
    int reach[4] = {0, 0, 0, 0}, moved = 0;
#pragma omp parallel num_threads(s->nthreads)
    {
        mpm_fault mine = {-1, MPM_OK};
        int r[4] = {0, 0, 0, 0}, mv = 0;
#pragma omp for schedule(static)
        for (int64_t p = 0; p < n; p++)
            if (bin_stencil(s, p, &mv, r)) mpm_fault_merge(&mine, (mpm_fault){p, MPM_EBOUNDS});
#pragma omp critical(mpm_reach)
        {
            mpm_fault_merge(&fault, mine);
            moved |= mv;
            for (int k = 0; k < 4; k++)
                if (r[k] > reach[k]) reach[k] = r[k];
        }
    }
    if (fault.p >= 0) {
        s->sorted = 0;
        return mpm_fault_status(ctx, s, fault, "binning and the stencil computation");
    }
    if (moved) s->sorted = 0;
    if (s->interp.reach_lo >= 0) {
        reach[0] = reach[2] = s->interp.reach_lo;
        reach[1] = reach[3] = s->interp.reach_hi;
    }
    double t1 = mpm_wtime();
    s->timing.seconds[MPM_PH_STENCIL] += t1 - t0;

    /* A particle listed in a tile has its home cell within `slack` cells of
     * it, so its nodes lie within the reach plus the slack of the tile.
     * The slack is half of what the colouring leaves (MPM: 3 cells, uGIMP:
     * 1), and is set anew, with every particle listed in its home tile,
     * when the reach grows into it (schemes whose reach depends on F). */
    const int span = reach[0] + reach[1] > reach[2] + reach[3] ? reach[0] + reach[1]
                                                               : reach[2] + reach[3];
    if (!s->listed || span + 2 * s->slack > MPM_TILE) {
        s->slack = span < MPM_TILE ? (MPM_TILE - span) / 2 : 0;
        list_exactly(s);
        s->listed = 1;
        s->sorted = 0;
    }
    for (int k = 0; k < 4; k++) reach[k] += s->slack;

    /* Stable counting sort by listed tile, skipped while no particle
     * changed listed tile. */
    if (!s->sorted) sort_by_tile(s);
    s->serial = (reach[0] + reach[1] > MPM_TILE) || (reach[2] + reach[3] > MPM_TILE);
    if (s->serial) s->timing.serial_steps++;
    int rmax = 0;
    for (int k = 0; k < 4; k++) rmax = reach[k] > rmax ? reach[k] : rmax;
    const int dilate = rmax <= MPM_TILE ? 1 : (rmax + MPM_TILE - 1) / MPM_TILE;
    s->dilate = dilate;
    MPM_TRY(mpm_contact_prepare(ctx, s, dilate));
    mpm_nodal *fl[MPM_MAX_BODIES];
    const int nf = mpm_grid_fields(s, fl);
    s->timing.active_nodes = 0;
    for (int b = 0; b < nf; b++) s->timing.active_nodes += fl[b]->n_active * MPM_TILE * MPM_TILE;
    s->timing.seconds[MPM_PH_BIN] += mpm_wtime() - t1;
    return MPM_OK;
}

