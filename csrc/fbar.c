/* F-bar against volumetric locking (solver.fbar): the volumetric part of
 * every particle's deformation increment replaced by its average over the
 * particles of its cell.
 *
 * With linear (and uGIMP) shape functions and one stress point per
 * particle, a nearly isochoric flow (undrained clay, plastic flow with
 * psi = 0, nu -> 1/2) puts more volume constraints on a cell than its
 * nodes have velocity unknowns: the response locks, too stiff, and a limit
 * load comes out too high (verification/cases/footing.py).  F-bar (de
 * Souza Neto, Peric, Dutko & Owen 1996, "Design of simple low order finite
 * elements for large strain analysis of nearly incompressible solids",
 * IJSS 33:3277-3296) relaxes the constraint to one per averaging domain;
 * Coombs, Charlton, Cortis & Augarde 2018 ("Overcoming volumetric locking
 * in material point methods", CMAME 333:1-21) take the background cell as
 * that domain in MPM and GIMP, in the incremental form used here.  For the
 * particles p of one cell of one field (the whole scene, or one body with
 * contact):
 *
 *   dJbar  = sum_p V_p dJ_p / sum_p V_p,   dJ_p = det dF_p,  dF_p = I + dt L_p,
 *   dFbar_p = (dJbar / dJ_p)^(1/2) dF_p                      (plane strain, d = 2),
 *
 * V_p = det(F_p) V0_p the volume at the start of the step, so that
 * sum_p V_p dJbar = sum_p V_p dJ_p: the particles of a cell keep the volume
 * change the velocity field gives them together, shared out evenly.  The
 * exponent 1/2 scales the in-plane 2 x 2 part; the out-of-plane stretch
 * dF_zz = 1 stays (plane strain), so det dFbar_p = dJbar.  The deviatoric
 * (isochoric) part of dF_p is unchanged.
 *
 * Why the cell and not the nodes: the cell average is one extra pass with
 * two sums per cell, independent of the stencil (MPM, uGIMP, Gauss), and
 * leaves the nodal fields alone; a nodal average (dJ projected to the
 * nodes with the shape functions and interpolated back) would cost a full
 * scatter and gather over every stencil.
 *
 * dFbar_p enters the unchanged constitutive update as the velocity gradient
 * Lbar_p with I + dt Lbar_p = dFbar_p, i.e. Lbar_p = a L_p + (a - 1) / dt I,
 * a = (dJbar / dJ_p)^(1/2): F, the trial strain increment and the
 * objective push-forward all take dFbar_p (constitutive.h).
 *
 * Determinism: the cell sums are scattered in the coloured tile order of
 * the transfers (schedule.h).  A particle's home cell lies within `slack`
 * cells of the tile it is listed in (binning.c), and slack <= MPM_TILE / 2,
 * so two tiles of one colour (MPM_TILE cells apart) never share a cell, and
 * every cell receives its particles in the order (colour, tile, particle
 * index) for any thread count. */
#include "fbar.h"

#include <math.h>
#include <stdlib.h>

void mpm_fbar_release(mpm_sim *s)
{
    free(s->fb.L);
    free(s->fb.dJ);
    free(s->fb.cell);
    s->fb.L = NULL;
    s->fb.dJ = NULL;
    s->fb.cell = NULL;
}

mpm_status mpm_fbar_prepare(mpm_ctx *ctx, mpm_sim *s)
{
    const int64_t n = s->p.n;
    const mpm_grid *g = &s->g;
    mpm_fbar *fb = &s->fb;
    if (n == 0) return MPM_OK;
    if (!fb->L) {
        fb->L = malloc(4 * (size_t)n * sizeof(double));
        fb->dJ = malloc((size_t)n * sizeof(double));
        fb->cell = malloc((size_t)n * sizeof(int32_t));
        if (!fb->L || !fb->dJ || !fb->cell) {
            mpm_fbar_release(s);
            return MPM_FAIL(ctx, MPM_ENOMEM, s->step, -1,
                            "fbar: cannot allocate the work arrays of %lld particles",
                            (long long)n);
        }
    }
    mpm_nodal *fl[MPM_MAX_BODIES];
    const int nf = mpm_grid_fields(s, fl);
    for (int b = 0; b < nf; b++)
        if (!fl[b]->fbar) {
            fl[b]->fbar = calloc(4 * (size_t)g->nnodes, sizeof(double));
            if (!fl[b]->fbar)
                return MPM_FAIL(ctx, MPM_ENOMEM, s->step, -1,
                                "fbar: cannot allocate the cell sums of %lld nodes",
                                (long long)g->nnodes);
        }
    const double *restrict pos = s->p.pos;
    int32_t *restrict cell = fb->cell;
    const int64_t nxn = g->nxn;
    /* every particle is inside the box here (mpm_step_prepare checked it) */
#pragma omp parallel for schedule(static) num_threads(s->nthreads)
    for (int64_t p = 0; p < n; p++) {
        int64_t hx = 0, hy = 0;
        mpm_home_node(g, pos[p], pos[n + p], &hx, &hy);
        cell[p] = (int32_t)(hy * nxn + hx);
    }
    return MPM_OK;
}

void mpm_fbar_load(const mpm_sim *s, const int64_t *pp, int nq, double L[4][MPM_BATCH])
{
    const double *restrict Lb = s->fb.L;
    const int64_t n = s->p.n;
    for (int i = 0; i < nq; i++)
        for (int c = 0; c < 4; c++) L[c][i] = Lb[c * n + pp[i]];
}

/* Gather L_p, keep it and dJ_p, and add V_p dJ_p and V_p to the sums of
 * p's cell in its field (reset first if they are of an earlier pass). */
MPM_INLINE void sum_k(mpm_sim *s, int64_t p, int updated, double stamp, const int W,
                      const int K)
{
    const mpm_nodal *nf = mpm_field_of(s, p);
    const mpm_particles *P = &s->p;
    const int64_t n = P->n;
    double L[4];
    if (updated)
        mpm_gather_L(s, p, nf->aw + 2, 4, L, W, K);
    else
        mpm_gather_L(s, p, nf->v, 2, L, W, K);
    double *restrict Lb = s->fb.L;
    for (int c = 0; c < 4; c++) Lb[c * n + p] = L[c];
    /* det(I + dt L) as mpm_constitutive forms dF */
    const double dt = s->dt;
    const double d11 = 1.0 + dt * L[0], d12 = dt * L[1], d21 = dt * L[2];
    const double d22 = 1.0 + dt * L[3];
    const double dJ = d11 * d22 - d12 * d21;
    s->fb.dJ[p] = dJ;
    const double V = mpm_det2(P->F, n, p) * P->vol0[p];
    double *restrict a = nf->fbar + 4 * (size_t)s->fb.cell[p];
    if (a[2] != stamp) {
        a[0] = 0.0;
        a[1] = 0.0;
        a[2] = stamp;
    }
    a[0] += V * dJ;
    a[1] += V;
}

MPM_HOT void mpm_fbar_average(mpm_sim *s, int updated)
{
    const double stamp = s->fb.stamp += 1.0;
    const int64_t n = s->p.n;
    if (n == 0) return;
#pragma omp parallel num_threads(MPM_COLOUR_THREADS(s))
    {
        MPM_SWITCH_STENCIL(s, MPM_COLOURED_LOOP, s, sum_k, updated, stamp);
    }
    double *restrict Lb = s->fb.L;
    const double *restrict dJs = s->fb.dJ;
    const int32_t *restrict cell = s->fb.cell;
    const double dt = s->dt;
#pragma omp parallel for schedule(static) num_threads(s->nthreads)
    for (int64_t p = 0; p < n; p++) {
        const double *a = mpm_field_of(s, p)->fbar + 4 * (size_t)cell[p];
        const double dJ = dJs[p], r = a[0] / (a[1] * dJ);
        /* dJ_p <= 0 or a non-finite sum: L_p unchanged, and the stress
         * update reports the inverted or non-finite point */
        if (!(dJ > 0.0 && r > 0.0 && isfinite(r))) continue;
        const double al = sqrt(r), b = (al - 1.0) / dt;
        Lb[p] = al * Lb[p] + b;
        Lb[n + p] *= al;
        Lb[2 * n + p] *= al;
        Lb[3 * n + p] = al * Lb[3 * n + p] + b;
    }
}
