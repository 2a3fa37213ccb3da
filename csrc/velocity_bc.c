/* Prescribed nodal velocities in box regions (footings, loading plates,
 * moving walls) and the reaction force they exert on the material.
 *
 * A region constrains the chosen velocity components of every grid node
 * inside its box in the grid update, exactly as a fixed box side does (the
 * FLIP acceleration (w - v0) / dt then carries the reaction), and in the
 * nodal velocity used for the velocity gradient.  The reaction of node i is
 * R_i = m_i (v_prescribed - v_free) / dt with v_free = v0_i + dt f_i / m_i
 * the velocity the node would get without the constraint (f_i the total
 * nodal force before local damping: damping is a numerical force that does
 * not act on a prescribed component), i.e. R_i = m_i (v_p - v0_i) / dt - f_i,
 * the imposed momentum rate minus the unbalanced force [N/m].
 *
 * Determinism: each tile's nodes add into that tile's own slot
 * (vreg_part of its field), and the slots are summed serially in the order of the fields and the active
 * tile list, which does not depend on the thread count. */
#include "mpm_internal.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#define NPART (2 * MPM_MAX_VREGIONS)

/* Check a box and find the padded node index ranges inside it. */
static mpm_status box_nodes(mpm_ctx *ctx, const mpm_sim *s, const double box[4], int64_t r[4])
{
    MPM_CHECK(ctx, box != NULL, MPM_EINVAL, "velocity region box is NULL");
    MPM_CHECK(ctx, isfinite(box[0]) && isfinite(box[1]) && isfinite(box[2]) && isfinite(box[3]),
              MPM_EINVAL, "velocity region box (%g, %g, %g, %g) must be finite", box[0], box[1],
              box[2], box[3]);
    MPM_CHECK(ctx, box[0] <= box[1] && box[2] <= box[3], MPM_EINVAL,
              "velocity region box [%g, %g] x [%g, %g] needs x0 <= x1 and y0 <= y1", box[0],
              box[1], box[2], box[3]);
    const mpm_grid *g = &s->g;
    /* Nodes x = ox + (i - PAD) h inside [x0, x1], with a tolerance of
     * 1e-9 h so that a bound on a node line includes that line. */
    const double eps = 1e-9, hi_x = (double)g->nxn, hi_y = (double)g->nyn;
    /* clamp in double first: a far-away (finite) bound must not overflow the cast */
    const double a0 = fmin(fmax(ceil((box[0] - g->ox) * g->inv_h - eps) + MPM_PAD, -1.0), hi_x);
    const double a1 = fmin(fmax(floor((box[1] - g->ox) * g->inv_h + eps) + MPM_PAD, -1.0), hi_x);
    const double b0 = fmin(fmax(ceil((box[2] - g->oy) * g->inv_h - eps) + MPM_PAD, -1.0), hi_y);
    const double b1 = fmin(fmax(floor((box[3] - g->oy) * g->inv_h + eps) + MPM_PAD, -1.0), hi_y);
    int64_t i0 = (int64_t)a0, i1 = (int64_t)a1, j0 = (int64_t)b0, j1 = (int64_t)b1;
    if (i0 < 0) i0 = 0;
    if (j0 < 0) j0 = 0;
    if (i1 > g->nxn - 1) i1 = g->nxn - 1;
    if (j1 > g->nyn - 1) j1 = g->nyn - 1;
    MPM_CHECK(ctx, i0 <= i1 && j0 <= j1, MPM_EINVAL,
              "velocity region box [%g, %g] x [%g, %g] holds no grid node (h = %g, origin "
              "(%g, %g))", box[0], box[1], box[2], box[3], g->h, g->ox, g->oy);
    r[0] = i0;
    r[1] = i1;
    r[2] = j0;
    r[3] = j1;
    return MPM_OK;
}

/* Allocate the per-tile partial reactions of nf (once). */
static mpm_status mpm_vbc_field_alloc_any(mpm_ctx *ctx, const mpm_sim *s, mpm_nodal *nf)
{
    if (nf->vreg_part) return MPM_OK;
    const mpm_grid *g = &s->g;
    nf->vreg_part = calloc((size_t)g->ntiles * NPART, sizeof(double));
    nf->vreg_tmask = calloc((size_t)g->ntiles, 1);
    if (!nf->vreg_part || !nf->vreg_tmask) {
        free(nf->vreg_part);
        free(nf->vreg_tmask);
        nf->vreg_part = NULL;
        nf->vreg_tmask = NULL;
        return MPM_FAIL(ctx, MPM_ENOMEM, -1, -1,
                        "cannot allocate velocity region work arrays (%lld tiles)",
                        (long long)g->ntiles);
    }
    return MPM_OK;
}

mpm_status mpm_vbc_field_alloc(mpm_ctx *ctx, const mpm_sim *s, mpm_nodal *nf)
{
    return s->n_vreg > 0 ? mpm_vbc_field_alloc_any(ctx, s, nf) : MPM_OK;
}

mpm_status mpm_sim_add_velocity_region(mpm_ctx *ctx, mpm_sim *s, const double box[4], int mask,
                                       double vx, double vy, int *id)
{
    MPM_CHECK(ctx, s != NULL && box != NULL && id != NULL, MPM_EINVAL,
              "simulation, box or id is NULL");
    MPM_CHECK(ctx, s->n_vreg < MPM_MAX_VREGIONS, MPM_EINVAL,
              "too many velocity regions (at most %d)", MPM_MAX_VREGIONS);
    MPM_CHECK(ctx, mask >= 1 && mask <= 3, MPM_EINVAL,
              "velocity region mask %d must be 1 (x), 2 (y) or 3 (both)", mask);
    MPM_CHECK(ctx, (!(mask & 1) || isfinite(vx)) && (!(mask & 2) || isfinite(vy)), MPM_EINVAL,
              "prescribed velocity (%g, %g) must be finite", vx, vy);
    int64_t ij[4];
    MPM_TRY(box_nodes(ctx, s, box, ij));
    /* partial-reaction slots of every field in use and allocated */
    MPM_TRY(mpm_vbc_field_alloc_any(ctx, s, &s->g.all));
    for (int b = 0; b < MPM_MAX_BODIES; b++)
        if (s->ct.field[b]) MPM_TRY(mpm_vbc_field_alloc_any(ctx, s, s->ct.field[b]));
    mpm_vregion *r = &s->vreg[s->n_vreg];
    memset(r, 0, sizeof *r);
    memcpy(r->box, box, sizeof r->box);
    r->i0 = ij[0];
    r->i1 = ij[1];
    r->j0 = ij[2];
    r->j1 = ij[3];
    r->mask = mask;
    r->v[0] = (mask & 1) ? vx : 0.0;
    r->v[1] = (mask & 2) ? vy : 0.0;
    *id = s->n_vreg++;
    return MPM_OK;
}

mpm_status mpm_sim_set_velocity_region(mpm_ctx *ctx, mpm_sim *s, int id, double vx, double vy)
{
    MPM_CHECK(ctx, s != NULL, MPM_EINVAL, "simulation is NULL");
    MPM_CHECK(ctx, id >= 0 && id < s->n_vreg, MPM_EINVAL,
              "velocity region %d does not exist (%d regions)", id, s->n_vreg);
    mpm_vregion *r = &s->vreg[id];
    MPM_CHECK(ctx, (!(r->mask & 1) || isfinite(vx)) && (!(r->mask & 2) || isfinite(vy)),
              MPM_EINVAL, "prescribed velocity (%g, %g) must be finite", vx, vy);
    r->v[0] = (r->mask & 1) ? vx : 0.0;
    r->v[1] = (r->mask & 2) ? vy : 0.0;
    return MPM_OK;
}

mpm_status mpm_sim_move_velocity_region(mpm_ctx *ctx, mpm_sim *s, int id, const double box[4])
{
    MPM_CHECK(ctx, s != NULL, MPM_EINVAL, "simulation is NULL");
    MPM_CHECK(ctx, id >= 0 && id < s->n_vreg, MPM_EINVAL,
              "velocity region %d does not exist (%d regions)", id, s->n_vreg);
    int64_t ij[4];
    MPM_TRY(box_nodes(ctx, s, box, ij));
    mpm_vregion *r = &s->vreg[id];
    memcpy(r->box, box, sizeof r->box);
    r->i0 = ij[0];
    r->i1 = ij[1];
    r->j0 = ij[2];
    r->j1 = ij[3];
    return MPM_OK;
}

mpm_status mpm_sim_velocity_region_reaction(mpm_ctx *ctx, const mpm_sim *s, int id, double out[2])
{
    MPM_CHECK(ctx, s != NULL && out != NULL, MPM_EINVAL, "simulation or output is NULL");
    MPM_CHECK(ctx, id >= 0 && id < s->n_vreg, MPM_EINVAL,
              "velocity region %d does not exist (%d regions)", id, s->n_vreg);
    out[0] = s->vreg[id].reaction[0];
    out[1] = s->vreg[id].reaction[1];
    return MPM_OK;
}

unsigned mpm_vbc_tile_mask(const mpm_sim *s, int64_t i0, int64_t i1, int64_t j0, int64_t j1)
{
    unsigned m = 0;
    for (int r = 0; r < s->n_vreg; r++) {
        const mpm_vregion *v = &s->vreg[r];
        if (v->i0 < i1 && v->i1 >= i0 && v->j0 < j1 && v->j1 >= j0) m |= 1u << r;
    }
    return m;
}

void mpm_vbc_apply(const mpm_sim *s, unsigned rmask, int64_t i, int64_t j, double m, double v0x,
                   double v0y, double fx, double fy, double *wx, double *wy, double *part)
{
    int own[2] = {-1, -1};
    for (int r = 0; r < s->n_vreg; r++) {
        if (!(rmask & (1u << r))) continue;
        const mpm_vregion *v = &s->vreg[r];
        if (i < v->i0 || i > v->i1 || j < v->j0 || j > v->j1) continue;
        if (v->mask & 1) own[0] = r; /* the last region added wins */
        if (v->mask & 2) own[1] = r;
    }
    if (own[0] >= 0) {
        *wx = s->vreg[own[0]].v[0];
        if (part) part[2 * own[0]] += m * (*wx - v0x) / s->dt - fx;
    }
    if (own[1] >= 0) {
        *wy = s->vreg[own[1]].v[1];
        if (part) part[2 * own[1] + 1] += m * (*wy - v0y) / s->dt - fy;
    }
}

void mpm_vbc_reduce(mpm_sim *s, mpm_nodal *const *fl, int nf)
{
    double R[NPART];
    for (int c = 0; c < NPART; c++) R[c] = 0.0;
    for (int b = 0; b < nf; b++) {
        const mpm_nodal *f = fl[b];
        for (int64_t k = 0; k < f->n_active; k++) {
            if (!f->vreg_tmask[k]) continue;
            const double *p = f->vreg_part + (size_t)k * NPART;
            for (int c = 0; c < 2 * s->n_vreg; c++) R[c] += p[c];
        }
    }
    for (int r = 0; r < s->n_vreg; r++) {
        s->vreg[r].reaction[0] = R[2 * r];
        s->vreg[r].reaction[1] = R[2 * r + 1];
    }
}
