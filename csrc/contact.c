/* Multi-body frictional contact (seed Section 2.4): one nodal field per
 * body, master-slave normals, Coulomb friction in velocity form after
 * Bardenhagen, Brackbill & Sulsky (2000) and Bardenhagen et al. (2001).
 *
 * Cost: nothing while one body is present (the scene runs on g.all).  With
 * several, each body's field is active only on the tiles its particles
 * reach, and the correction visits only the tiles where two or more body
 * fields are active, and there only the bodies present in that tile. */
#include "contact.h"
#include "materials.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>
#ifdef _OPENMP
#include <omp.h>
#define MPM_THREAD_NUM() omp_get_thread_num()
#else
#define MPM_THREAD_NUM() 0
#endif

static int popcount32(uint32_t x)
{
    int c = 0;
    for (; x; x &= x - 1) c++;
    return c;
}

int mpm_contact_node(int k, const double *m, double *v, const double *grad, const double sig[3],
                     const double *mu, int normals, double tn_tol, const double *cen, double gap,
                     const double *sep, double dt)
{
    double M = 0.0, px = 0.0, py = 0.0;
    for (int c = 0; c < k; c++) {
        M += m[c];
        px += m[c] * v[2 * c];
        py += m[c] * v[2 * c + 1];
    }
    if (!(M > 0.0)) return 0;
    const double cx = px / M, cy = py / M;
    double Gx = 0.0, Gy = 0.0; /* grad summed over the bodies before c */
    double Ax = 0.0, Ay = 0.0; /* grad summed over all bodies */
    for (int c = 0; c < k; c++) {
        Ax += grad[2 * c];
        Ay += grad[2 * c + 1];
    }
    int corrected = 0;
    for (int c = 0; c < k; c++) {
        double nx, ny;
        if (normals == MPM_NORMALS_INDEPENDENT || (c == 0 && normals != MPM_NORMALS_DIFFERENCE)) {
            nx = grad[2 * c]; /* outward: down the body's own mass gradient */
            ny = grad[2 * c + 1];
        } else if (normals == MPM_NORMALS_DIFFERENCE) {
            /* out of the bodies up to c into the others (c = 0), or out of
             * the others into the bodies before c: for two bodies
             * n_1 = (g_1 - g_2)/|g_1 - g_2| = -n_2 */
            const double sx = c == 0 ? grad[0] : Gx, sy = c == 0 ? grad[1] : Gy;
            nx = (c == 0 ? 1.0 : -1.0) * (2.0 * sx - Ax);
            ny = (c == 0 ? 1.0 : -1.0) * (2.0 * sy - Ay);
        } else {
            nx = -Gx; /* into the bodies before it */
            ny = -Gy;
        }
        Gx += grad[2 * c];
        Gy += grad[2 * c + 1];
        const double len = sqrt(nx * nx + ny * ny);
        if (!(len > 0.0)) continue;
        nx /= len;
        ny /= len;
        const double dx = v[2 * c] - cx, dy = v[2 * c + 1] - cy;
        const double dn = dx * nx + dy * ny;
        if (!(dn > 0.0)) continue; /* separating or at rest: free */
        if (sep && sep[c] - dt * dn * M / (M - m[c]) > gap) continue; /* apart after the step */
        if (!sep && gap > 0.0) {
            /* displacement test: the centroid of the other bodies' mass at
             * the node must lie within gap of this body's along n */
            double ox = 0.0, oy = 0.0, mo = M - m[c];
            for (int d = 0; d < k; d++)
                if (d != c) {
                    ox += m[d] * cen[2 * d];
                    oy += m[d] * cen[2 * d + 1];
                }
            if ((ox / mo - cen[2 * c]) * nx + (oy / mo - cen[2 * c + 1]) * ny > gap) continue;
        }
        const double tn = nx * (sig[0] * nx + sig[2] * ny) + ny * (sig[2] * nx + sig[1] * ny);
        if (tn > tn_tol) continue; /* tensile: the bodies may separate */
        const double tx = dx - dn * nx, ty = dy - dn * ny;
        const double tl = sqrt(tx * tx + ty * ty);
        if (tl <= mu[c] * dn) {
            v[2 * c] = cx; /* stick */
            v[2 * c + 1] = cy;
        } else {
            const double r = mu[c] * dn / tl;
            v[2 * c] -= dn * nx + r * tx;
            v[2 * c + 1] -= dn * ny + r * ty;
        }
        corrected++;
    }
    return corrected;
}

/* ------------------------------------------------------------ per step */

/* Contact geometry from the particles near the contact tiles.
 *
 * Colour-gradient normals (normals = COLOUR): for every node of the contact
 * tiles and every body with a field there, the outward gradient of the
 * body's mass density smoothed by the radial kernel
 * W(r) = (1 - r^2/R^2)^3, r < R = 2.5 h,
 *     g_i = sum_p m_p (6/R^2) (1 - r^2/R^2)^2 (x_i - x_p) = -grad sum_p m_p W,
 * the colour-function normal of Brackbill, Kothe & Zemach (1992, J. Comput.
 * Phys. 100:335) taken from the particle positions.  A radial kernel does
 * not see the grid: for a flat body face it points along the face normal
 * whatever the face's angle to the grid.  Written into cs[0..1] in place of
 * the York gradient.
 *
 * Domain separation (detect = DOMAINS): along the line through the node in
 * the direction of the unit normal n of the node's first body (in the
 * contact order, colour gradient), the extent of every body's particle
 * domains within R of the node that the line crosses: lo = min (x_p -
 * x_i).n - e_p and hi = max (x_p - x_i).n + e_p, with e_p = l_x |(F^T n)_x| +
 * l_y |(F^T n)_y| the half-width along n of the domain F [-l_x, l_x] x [-l_y,
 * l_y] (and the same along the tangent for the crossing test).  A body
 * none of whose domains the line crosses (a small body beside it) is
 * measured by all its domains within R instead, so that it cannot pass
 * unseen.  (The second half of lo, hi holds the all-domain
 * extents.)
 * Written into cs[5], cs[6] (the centroid slots, unused then); the gap
 * between two bodies at the node is the lower body's hi against the upper
 * one's lo (mpm_contact_correct).
 *
 * Each tile sums the particles of its 3 x 3 neighbour tiles in their
 * listed order (a particle within R of a node is listed within one tile of
 * it: R + 1 + slack <= MPM_TILE cells), so the result does not depend on
 * the thread count. */
#define MPM_COLOUR_R 2.5
/* Domains closer than this [cells] count as touching: the F-deformed
 * domains of two bodies pressed together do not tile exactly, and with a
 * zero allowance contact flickered at a sliding interface (figures in
 * docs/MEASUREMENTS.md). */
#define MPM_TOUCH_TOL 0.05
typedef struct {
    double g[MPM_MAX_BODIES][MPM_TILE * MPM_TILE][2];
    double lo[2 * MPM_MAX_BODIES][MPM_TILE * MPM_TILE], hi[2 * MPM_MAX_BODIES][MPM_TILE * MPM_TILE];
    double n[MPM_TILE * MPM_TILE][2];
} tile_geometry;

/* Visit the particles of the bodies in slot[] near the contact nodes of
 * tile t (box[] = i0, i1, j0, j1: the padded node range that holds them,
 * on[]: which nodes of the tile are contact nodes) and the contact nodes
 * within R of each: body slot sl, padded node (i, j), offsets dx, dy [m]
 * from the particle to the node, q2 = r^2 / R^2. */
#define MPM_FOR_NEAR_NODES(s, t, slot, box, on, ...)                                             \
    do {                                                                                         \
        const mpm_grid *g_ = &(s)->g;                                                            \
        const mpm_particles *P_ = &(s)->p;                                                       \
        const int64_t i0_ = (box)[0], i1_ = (box)[1], j0_ = (box)[2], j1_ = (box)[3];           \
        int64_t ti0_, ti1_, tj0_, tj1_;                                                          \
        mpm_tile_range(g_, t, &ti0_, &ti1_, &tj0_, &tj1_);                                       \
        const double xlo_ = (double)i0_ - MPM_COLOUR_R, xhi_ = (double)(i1_ - 1) + MPM_COLOUR_R; \
        const double ylo_ = (double)j0_ - MPM_COLOUR_R, yhi_ = (double)(j1_ - 1) + MPM_COLOUR_R; \
        const int64_t tx_ = (t) % g_->ntx, ty_ = (t) / g_->ntx;                                  \
        const double inv_R2_ = 1.0 / (MPM_COLOUR_R * MPM_COLOUR_R);                              \
        for (int64_t uy_ = ty_ - 1; uy_ <= ty_ + 1; uy_++) {                                      \
            if (uy_ < 0 || uy_ >= g_->nty) continue;                                             \
            for (int64_t ux_ = tx_ - 1; ux_ <= tx_ + 1; ux_++) {                                  \
                if (ux_ < 0 || ux_ >= g_->ntx) continue;                                         \
                const int64_t u_ = uy_ * g_->ntx + ux_;                                          \
                for (int64_t q_ = (s)->tile_start[u_]; q_ < (s)->tile_start[u_ + 1]; q_++) {     \
                    const int64_t p = (s)->perm[q_];                                             \
                    const int sl = (slot)[P_->body[p]];                                          \
                    if (sl < 0) continue;                                                        \
                    const double xp_ = (P_->pos[p] - g_->ox) * g_->inv_h + MPM_PAD;              \
                    const double yp_ = (P_->pos[P_->n + p] - g_->oy) * g_->inv_h + MPM_PAD;      \
                    if (xp_ <= xlo_ || xp_ >= xhi_ || yp_ <= ylo_ || yp_ >= yhi_) continue;      \
                    int64_t a0_ = (int64_t)ceil(xp_ - MPM_COLOUR_R);                             \
                    int64_t a1_ = (int64_t)floor(xp_ + MPM_COLOUR_R);                            \
                    int64_t b0_ = (int64_t)ceil(yp_ - MPM_COLOUR_R);                             \
                    int64_t b1_ = (int64_t)floor(yp_ + MPM_COLOUR_R);                            \
                    if (a0_ < i0_) a0_ = i0_;                                                    \
                    if (a1_ > i1_ - 1) a1_ = i1_ - 1;                                            \
                    if (b0_ < j0_) b0_ = j0_;                                                    \
                    if (b1_ > j1_ - 1) b1_ = j1_ - 1;                                            \
                    for (int64_t j = b0_; j <= b1_; j++)                                         \
                        for (int64_t i = a0_; i <= a1_; i++) {                                   \
                            const int node = (int)((j - tj0_) * MPM_TILE + (i - ti0_));          \
                            if (!(on)[node]) continue;                                           \
                            const double ux = (double)i - xp_, uy = (double)j - yp_;             \
                            const double q2 = (ux * ux + uy * uy) * inv_R2_;                     \
                            if (q2 >= 1.0) continue;                                             \
                            const double dx = ux * g_->h, dy = uy * g_->h;                       \
                            __VA_ARGS__                                                          \
                        }                                                                        \
                }                                                                                \
            }                                                                                    \
        }                                                                                        \
    } while (0)

static void contact_geometry(mpm_sim *s, int normals, int domains)
{
    mpm_contact *ct = &s->ct;
    const mpm_grid *g = &s->g;
    const mpm_particles *P = &s->p;
    const int64_t np = P->n;
    const double c6 = 6.0 / (MPM_COLOUR_R * MPM_COLOUR_R * g->h * g->h);
    tile_geometry *work = (tile_geometry *)ct->geo;
#pragma omp parallel for schedule(dynamic, 1) num_threads(s->nthreads)
    for (int64_t k = 0; k < ct->n_ctiles; k++) {
        tile_geometry *tg = work + MPM_THREAD_NUM();
        const int64_t t = ct->ctiles[k];
        const uint32_t mask = ct->node_bodies[t];
        int slot[MPM_MAX_BODIES], ids[MPM_MAX_BODIES], nb = 0;
        for (int b = 0; b < MPM_MAX_BODIES; b++) slot[b] = -1;
        for (int r = 0; r < MPM_MAX_BODIES; r++) /* slots in the contact order */
            if (mask & (1u << ct->order[r])) {
                slot[ct->order[r]] = nb;
                ids[nb++] = ct->order[r];
            }
        int64_t i0, i1, j0, j1;
        mpm_tile_range(g, t, &i0, &i1, &j0, &j1);
        /* the contact nodes: two or more bodies with mass (only those are
         * corrected), and the node range that holds them */
        unsigned char on[MPM_TILE * MPM_TILE];
        int64_t box[4] = {i1, i0, j1, j0};
        for (int64_t j = j0; j < j1; j++)
            for (int64_t i = i0; i < i1; i++) {
                const int64_t nd = j * g->nxn + i;
                int k2 = 0;
                for (int q = 0; q < nb && k2 < 2; q++) k2 += ct->field[ids[q]]->mp[4 * nd] > 0.0;
                const int node = (int)((j - j0) * MPM_TILE + (i - i0));
                on[node] = k2 >= 2;
                if (!on[node]) continue;
                if (i < box[0]) box[0] = i;
                if (i + 1 > box[1]) box[1] = i + 1;
                if (j < box[2]) box[2] = j;
                if (j + 1 > box[3]) box[3] = j + 1;
            }
        if (box[0] >= box[1]) continue; /* no contact node in this tile */
        memset(tg->g, 0, (size_t)nb * sizeof tg->g[0]);
        MPM_FOR_NEAR_NODES(s, t, slot, box, on, {
            const double w = P->mass[p] * c6 * (1.0 - q2) * (1.0 - q2);
            tg->g[sl][node][0] += w * dx;
            tg->g[sl][node][1] += w * dy;
        });
        for (int64_t j = j0; j < j1; j++)
            for (int64_t i = i0; i < i1; i++) {
                const int node = (int)((j - j0) * MPM_TILE + (i - i0));
                const int64_t nd = j * g->nxn + i;
                if (normals)
                    for (int q = 0; q < nb; q++) {
                        double *c = ct->field[ids[q]]->cs + MPM_NCS * nd;
                        c[0] = tg->g[q][node][0];
                        c[1] = tg->g[q][node][1];
                    }
                /* the first body with mass at the node gives the direction */
                tg->n[node][0] = tg->n[node][1] = 0.0;
                for (int q = 0; q < nb; q++) {
                    if (!(ct->field[ids[q]]->mp[4 * nd] > 0.0)) continue;
                    const double l = hypot(tg->g[q][node][0], tg->g[q][node][1]);
                    if (l > 0.0) {
                        tg->n[node][0] = tg->g[q][node][0] / l;
                        tg->n[node][1] = tg->g[q][node][1] / l;
                    }
                    break;
                }
            }
        if (!domains) continue;
        for (int q = 0; q < nb; q++) /* the bodies of this tile, both halves */
            for (int e = 0; e < MPM_TILE * MPM_TILE; e++) {
                tg->lo[q][e] = tg->lo[q + MPM_MAX_BODIES][e] = INFINITY;
                tg->hi[q][e] = tg->hi[q + MPM_MAX_BODIES][e] = -INFINITY;
            }
        MPM_FOR_NEAR_NODES(s, t, slot, box, on, {
            const double nx = tg->n[node][0], ny = tg->n[node][1];
            const double *F = P->F;
            const double ex = F[p] * nx + F[2 * np + p] * ny;
            const double ey = F[np + p] * nx + F[3 * np + p] * ny;
            const double e = P->half0[p] * fabs(ex) + P->half0[np + p] * fabs(ey);
            /* only domains that the line through the node along n crosses */
            const double tx = F[p] * -ny + F[2 * np + p] * nx;
            const double ty = F[np + p] * -ny + F[3 * np + p] * nx;
            const double et = P->half0[p] * fabs(tx) + P->half0[np + p] * fabs(ty);
            const double c = -(dx * nx + dy * ny); /* (x_p - x_i).n */
            const int w = fabs(dx * ny - dy * nx) > et; /* 1: the line misses the domain */
            if (c - e < tg->lo[sl + w * MPM_MAX_BODIES][node])
                tg->lo[sl + w * MPM_MAX_BODIES][node] = c - e;
            if (c + e > tg->hi[sl + w * MPM_MAX_BODIES][node])
                tg->hi[sl + w * MPM_MAX_BODIES][node] = c + e;
        });
        for (int q = 0; q < nb; q++) {
            double *cs = ct->field[ids[q]]->cs;
            for (int64_t j = j0; j < j1; j++)
                for (int64_t i = i0; i < i1; i++) {
                    const int node = (int)((j - j0) * MPM_TILE + (i - i0));
                    double *c = cs + MPM_NCS * (j * g->nxn + i);
                    /* the domains the line crosses; if it crosses none of
                     * this body's (a small body beside the line), all of its
                     * domains within R, so that no body goes unseen */
                    const int w = tg->lo[q][node] == INFINITY ? MPM_MAX_BODIES : 0;
                    c[5] = tg->lo[q + w][node];
                    c[6] = tg->hi[q + w][node];
                }
        }
    }
}
#undef MPM_FOR_NEAR_NODES

/* The York gradient of field f at node n averaged over the 5 x 5 nodes
 * around it with the binomial weights (1, 4, 6, 4, 1)/16 in each direction
 * (nodes of tiles out of the field's reach hold zeros). */
static void node_grad_smoothed(const mpm_grid *g, const mpm_nodal *f, int64_t n, double out[2])
{
    static const double w[5] = {1.0 / 16, 4.0 / 16, 6.0 / 16, 4.0 / 16, 1.0 / 16};
    const int r = 2;
    const int64_t i = n % g->nxn, j = n / g->nxn;
    double gx = 0.0, gy = 0.0;
    for (int b = -r; b <= r; b++) {
        if (j + b < 0 || j + b >= g->nyn) continue;
        for (int a = -r; a <= r; a++) {
            if (i + a < 0 || i + a >= g->nxn) continue;
            const double *cs = f->cs + MPM_NCS * ((j + b) * g->nxn + i + a);
            gx += w[a + r] * w[b + r] * cs[0];
            gy += w[a + r] * w[b + r] * cs[1];
        }
    }
    out[0] = gx;
    out[1] = gy;
}

mpm_status mpm_contact_prepare(mpm_ctx *ctx, mpm_sim *s, int dilate)
{
    mpm_contact *ct = &s->ct;
    mpm_grid *g = &s->g;
    ct->multi = ct->enabled && popcount32(ct->present) >= 2;
    ct->n_iface = ct->n_corrected = 0;
    ct->normals_done = 0;
    if (!ct->multi) {
        mpm_grid_activate(g, &g->all, s->ptiles_all, s->n_ptiles, dilate, s->nthreads);
        ct->fields_from_bodies = 0;
        return MPM_OK;
    }
    ct->fields_from_bodies = 1;
    if ((ct->normals == MPM_NORMALS_COLOUR || ct->detect == MPM_DETECT_DOMAINS) &&
        ct->n_geo < s->nthreads) {
        free(ct->geo);
        ct->n_geo = 0;
        ct->geo = malloc((size_t)s->nthreads * sizeof(tile_geometry));
        if (!ct->geo)
            return MPM_FAIL(ctx, MPM_ENOMEM, s->step, -1, "cannot allocate the contact geometry "
                            "work space of %d threads", s->nthreads);
        ct->n_geo = s->nthreads;
    }
    for (int b = 0; b < MPM_MAX_BODIES; b++) {
        if (!(ct->present & (1u << b)) || ct->field[b]) continue;
        mpm_nodal *f = calloc(1, sizeof *f);
        if (!f) return MPM_FAIL(ctx, MPM_ENOMEM, s->step, -1, "cannot allocate body %d", b);
        mpm_status st = mpm_nodal_alloc(ctx, g, f, 1);
        if (st == MPM_OK) st = mpm_vbc_field_alloc(ctx, s, f);
        if (st != MPM_OK) {
            mpm_nodal_release(f);
            free(f);
            return st;
        }
        ct->field[b] = f;
    }
    /* Each body's tiles; then which body fields are active on each node tile. */
    for (int r = 0; r < MPM_MAX_BODIES; r++) {
        const int b = ct->order[r];
        if (!(ct->present & (1u << b))) continue;
        int64_t nt = 0;
        for (int64_t k = 0; k < s->n_ptiles; k++)
            if (ct->tile_bodies[s->ptiles_all[k]] & (1u << b)) ct->btiles[nt++] = s->ptiles_all[k];
        mpm_nodal *f = ct->field[b];
        mpm_grid_activate(g, f, ct->btiles, nt, dilate, s->nthreads);
        for (int64_t k = 0; k < f->n_active; k++) ct->node_bodies[f->active[k]] = 0;
    }
    ct->n_ctiles = 0;
    for (int r = 0; r < MPM_MAX_BODIES; r++) {
        const int b = ct->order[r];
        if (!(ct->present & (1u << b))) continue;
        const mpm_nodal *f = ct->field[b];
        for (int64_t k = 0; k < f->n_active; k++) {
            const int64_t t = f->active[k];
            const uint32_t before = ct->node_bodies[t];
            if (before && popcount32(before) == 1) ct->ctiles[ct->n_ctiles++] = t;
            ct->node_bodies[t] = before | (1u << b);
        }
    }
    return MPM_OK;
}

void mpm_contact_correct(mpm_sim *s, int stage)
{
    mpm_contact *ct = &s->ct;
    if ((ct->normals == MPM_NORMALS_COLOUR || ct->detect == MPM_DETECT_DOMAINS) &&
        !ct->normals_done) {
        contact_geometry(s, ct->normals == MPM_NORMALS_COLOUR, ct->detect == MPM_DETECT_DOMAINS);
        ct->normals_done = 1;
    }
    const mpm_grid *g = &s->g;
    const double inv_dt = 1.0 / s->dt;
    const int domains = ct->detect == MPM_DETECT_DOMAINS;
    int64_t n_iface = 0, n_corr = 0;
#pragma omp parallel for schedule(static) num_threads(s->nthreads) reduction(+ : n_iface, n_corr)
    for (int64_t k = 0; k < ct->n_ctiles; k++) {
        const int64_t t = ct->ctiles[k];
        const uint32_t mask = ct->node_bodies[t];
        int ids[MPM_MAX_BODIES], nb = 0;
        for (int r = 0; r < MPM_MAX_BODIES; r++)
            if (mask & (1u << ct->order[r])) ids[nb++] = ct->order[r];
        int64_t i0, i1, j0, j1;
        mpm_tile_range(g, t, &i0, &i1, &j0, &j1);
        for (int64_t j = j0; j < j1; j++)
            for (int64_t n = j * g->nxn + i0; n < j * g->nxn + i1; n++) {
                double m[MPM_MAX_BODIES], v[2 * MPM_MAX_BODIES], v0[2 * MPM_MAX_BODIES];
                double gr[2 * MPM_MAX_BODIES], mu[MPM_MAX_BODIES], sig[3] = {0.0, 0.0, 0.0};
                double cen[2 * MPM_MAX_BODIES];
                mpm_nodal *fl[MPM_MAX_BODIES];
                int who[MPM_MAX_BODIES], kk = 0;
                double M = 0.0;
                for (int q = 0; q < nb; q++) {
                    mpm_nodal *f = ct->field[ids[q]];
                    const double mq = f->mp[4 * n];
                    if (!(mq > 0.0)) continue;
                    const double *w = stage == MPM_CONTACT_VELOCITY ? f->v + 2 * n : f->aw + 4 * n + 2;
                    const double *cs = f->cs + MPM_NCS * n;
                    fl[kk] = f;
                    who[kk] = ids[q];
                    m[kk] = mq;
                    v[2 * kk] = v0[2 * kk] = w[0];
                    v[2 * kk + 1] = v0[2 * kk + 1] = w[1];
                    if (ct->normals == MPM_NORMALS_SMOOTHED) {
                        node_grad_smoothed(g, f, n, gr + 2 * kk);
                    } else { /* York, or the colour gradient written over it */
                        gr[2 * kk] = cs[0];
                        gr[2 * kk + 1] = cs[1];
                    }
                    sig[0] += cs[2];
                    sig[1] += cs[3];
                    sig[2] += cs[4];
                    if (ct->prescribed & (1u << ids[q])) {
                        const double gl = hypot(gr[2 * kk], gr[2 * kk + 1]);
                        gr[2 * kk] = gl * ct->pnormal[ids[q]][0];
                        gr[2 * kk + 1] = gl * ct->pnormal[ids[q]][1];
                    }
                    if (domains) { /* the extents along n (contact_geometry) */
                        cen[2 * kk] = cs[5];
                        cen[2 * kk + 1] = cs[6];
                    } else { /* centroids, made relative to the node below */
                        cen[2 * kk] = cs[5] / mq;
                        cen[2 * kk + 1] = cs[6] / mq;
                    }
                    M += mq;
                    kk++;
                }
                if (kk < 2) continue;
                /* A body with a share below min_share of the node's mass
                 * takes no part in its contact: its velocity there is the
                 * extrapolation of a few points at the edge of their stencils
                 * (the force over a small mass), and the approach it shows is
                 * no load that friction could act on. */
                if (ct->min_share > 0.0) {
                    int kept = 0;
                    for (int c = 0; c < kk; c++) {
                        if (m[c] < ct->min_share * M) continue;
                        fl[kept] = fl[c];
                        who[kept] = who[c];
                        m[kept] = m[c];
                        v[2 * kept] = v0[2 * kept] = v0[2 * c];
                        v[2 * kept + 1] = v0[2 * kept + 1] = v0[2 * c + 1];
                        gr[2 * kept] = gr[2 * c];
                        gr[2 * kept + 1] = gr[2 * c + 1];
                        cen[2 * kept] = cen[2 * c];
                        cen[2 * kept + 1] = cen[2 * c + 1];
                        kept++;
                    }
                    kk = kept;
                    if (kk < 2) continue;
                }
                n_iface++;
                for (int c = 0; c < 3; c++) sig[c] /= M;
                /* friction of each body against its partner: the heaviest other body */
                for (int c = 0; c < kk; c++) {
                    int best = c == 0 ? 1 : 0;
                    for (int d = 0; d < kk; d++)
                        if (d != c && m[d] > m[best]) best = d;
                    mu[c] = ct->mu[who[c]][who[best]];
                }
                double sep[MPM_MAX_BODIES];
                if (domains) {
                    /* gap of each body to the bodies before it (the master:
                     * to those after it) along the node's normal: the lower
                     * body's upper extent against the upper body's lower one */
                    double below = -INFINITY;
                    for (int c = 0; c < kk; c++) {
                        if (c == 0) {
                            double above = INFINITY;
                            for (int d = 1; d < kk; d++) above = fmin(above, cen[2 * d]);
                            sep[0] = above - cen[1];
                        } else {
                            sep[c] = cen[2 * c] - below;
                        }
                        below = fmax(below, cen[2 * c + 1]);
                    }
                } else if (ct->gap > 0.0) {
                    const int64_t ii = n % g->nxn, jj = n / g->nxn;
                    const double xi = g->ox + (double)(ii - MPM_PAD) * g->h;
                    const double yi = g->oy + (double)(jj - MPM_PAD) * g->h;
                    for (int c = 0; c < kk; c++) {
                        cen[2 * c] -= xi;
                        cen[2 * c + 1] -= yi;
                    }
                }
                const int rule = ct->normals == MPM_NORMALS_INDEPENDENT ||
                                         ct->normals == MPM_NORMALS_DIFFERENCE
                                     ? ct->normals
                                     : MPM_NORMALS_HIERARCHY;
                if (!mpm_contact_node(kk, m, v, gr, sig, mu, rule, ct->tn_tol, cen,
                                      (domains ? MPM_TOUCH_TOL : ct->gap) * g->h, domains ? sep : NULL, s->dt))
                    continue;
                n_corr++;
                for (int c = 0; c < kk; c++) {
                    double wx = v[2 * c], wy = v[2 * c + 1];
                    if (wx == v0[2 * c] && wy == v0[2 * c + 1]) continue;
                    mpm_box_bc(g, n, &wx, &wy);
                    mpm_nodal *f = fl[c];
                    if (stage == MPM_CONTACT_VELOCITY) {
                        f->v[2 * n] = wx;
                        f->v[2 * n + 1] = wy;
                    } else {
                        double *a = f->aw + 4 * n;
                        a[0] += (wx - v0[2 * c]) * inv_dt;
                        a[1] += (wy - v0[2 * c + 1]) * inv_dt;
                        a[2] = wx;
                        a[3] = wy;
                        f->mp[4 * n + 1] = wx * m[c];
                        f->mp[4 * n + 2] = wy * m[c];
                    }
                }
            }
    }
    ct->n_iface += n_iface;
    ct->n_corrected += n_corr;
}

void mpm_contact_release(mpm_sim *s)
{
    mpm_contact *ct = &s->ct;
    for (int b = 0; b < MPM_MAX_BODIES; b++) {
        mpm_nodal_release(ct->field[b]);
        free(ct->field[b]);
        ct->field[b] = NULL;
    }
    free(ct->geo);
    ct->geo = NULL;
    ct->n_geo = 0;
    free(ct->tile_bodies);
    free(ct->btiles);
    free(ct->node_bodies);
    free(ct->ctiles);
    ct->tile_bodies = ct->node_bodies = NULL;
    ct->btiles = ct->ctiles = NULL;
}

/* ------------------------------------------------------------ API */

void mpm_contact_init(mpm_sim *s)
{
    for (int b = 0; b < MPM_MAX_BODIES; b++) {
        s->ct.order[b] = s->ct.rank[b] = b;
        s->ct.cut_of[b] = -1;
    }
}

/* ------------------------------------------------------------ dilation cut-off */

/* The body that cut-off points of body b join: created on first use as the
 * free id ranked after every body in use, with b's friction against the
 * others and mu_parent (the material's tan phi) against b itself (loose
 * sand on the dense sand it came from).  Returns b itself if all ids are
 * taken. */
static int cut_body(mpm_sim *s, int b, double mu_parent)
{
    mpm_contact *ct = &s->ct;
    if (ct->cut_of[b] >= 0) return ct->cut_of[b];
    uint32_t used = 0;
    for (int64_t p = 0; p < s->p.n; p++) {
        const int32_t q = s->p.body[p];
        if (q >= 0 && q < MPM_MAX_BODIES) used |= 1u << q;
    }
    for (int k = 0; k < MPM_MAX_BODIES; k++)
        if (ct->cut_of[k] >= 0) used |= 1u << ct->cut_of[k];
    int last = -1;
    for (int k = 0; k < MPM_MAX_BODIES; k++)
        if ((used & (1u << k)) && ct->rank[k] > last) last = ct->rank[k];
    int id = -1;
    for (int r = last + 1; r < MPM_MAX_BODIES && id < 0; r++)
        if (!(used & (1u << ct->order[r]))) id = ct->order[r];
    if (id < 0) return b;
    for (int k = 0; k < MPM_MAX_BODIES; k++) ct->mu[id][k] = ct->mu[k][id] = ct->mu[b][k];
    ct->mu[id][b] = ct->mu[b][id] = mu_parent;
    ct->mu[id][id] = ct->mu[b][b];
    ct->cut_of[b] = id;
    ct->cut_of[id] = id; /* its own points never move again */
    return id;
}

void mpm_cutoff_apply(mpm_sim *s)
{
    mpm_particles *P = &s->p;
    const int64_t n = P->n;
    /* serial, in particle order: deterministic */
    for (int64_t p = 0; p < n; p++) {
        const mpm_material *m = &s->mat[P->material[p]];
        if (!mpm_material_cutoff_pending(m, P->state + p, n)) continue;
        /* body ids are checked only with contact; others stay where they are */
        if (P->body[p] >= 0 && P->body[p] < MPM_MAX_BODIES)
            P->body[p] = cut_body(s, P->body[p], mpm_material_cut_friction(m));
        mpm_material_cutoff_moved(P->state + p, n);
        s->ct.n_cut++;
    }
    s->cut_pending = 0;
    s->sorted = 0; /* the tile sort records the new bodies */
}

mpm_status mpm_sim_contact_enable(mpm_ctx *ctx, mpm_sim *s, int normals)
{
    MPM_CHECK(ctx, s != NULL, MPM_EINVAL, "simulation is NULL");
    MPM_CHECK(ctx, normals >= MPM_NORMALS_HIERARCHY && normals <= MPM_NORMALS_COLOUR,
              MPM_EINVAL, "contact normals %d: not one of hierarchy (0), independent (1), smoothed (2), "
              "difference (3), colour (4)", normals);
    mpm_contact *ct = &s->ct;
    if (!ct->enabled) {
        const size_t T = (size_t)s->g.ntiles;
        ct->tile_bodies = calloc(T, sizeof(uint32_t));
        ct->node_bodies = calloc(T, sizeof(uint32_t));
        ct->btiles = malloc(T * sizeof(int64_t));
        ct->ctiles = malloc(T * sizeof(int64_t));
        if (!ct->tile_bodies || !ct->node_bodies || !ct->btiles || !ct->ctiles) {
            mpm_contact_release(s);
            return MPM_FAIL(ctx, MPM_ENOMEM, -1, -1, "cannot allocate contact work arrays");
        }
        ct->enabled = 1;
    }
    ct->normals = normals;
    s->sorted = 0; /* the tile sort records the bodies from now on */
    return MPM_OK;
}

mpm_status mpm_sim_contact_friction(mpm_ctx *ctx, mpm_sim *s, int a, int b, double mu)
{
    MPM_CHECK(ctx, s != NULL, MPM_EINVAL, "simulation is NULL");
    MPM_CHECK(ctx, isfinite(mu) && mu >= 0.0, MPM_EINVAL,
              "friction coefficient mu = %g must be finite and >= 0", mu);
    if (a == -1 && b == -1) {
        for (int i = 0; i < MPM_MAX_BODIES; i++)
            for (int j = 0; j < MPM_MAX_BODIES; j++) s->ct.mu[i][j] = mu;
        return MPM_OK;
    }
    MPM_CHECK(ctx, a >= 0 && a < MPM_MAX_BODIES && b >= 0 && b < MPM_MAX_BODIES, MPM_EINVAL,
              "body ids (%d, %d) must lie in 0..%d (or both be -1 for every pair)", a, b,
              MPM_MAX_BODIES - 1);
    s->ct.mu[a][b] = s->ct.mu[b][a] = mu;
    return MPM_OK;
}

mpm_status mpm_sim_contact_order(mpm_ctx *ctx, mpm_sim *s, const int32_t *order, int n)
{
    MPM_CHECK(ctx, s != NULL && (order != NULL || n == 0), MPM_EINVAL,
              "simulation or order is NULL");
    MPM_CHECK(ctx, n >= 0 && n <= MPM_MAX_BODIES, MPM_EINVAL,
              "contact order of %d bodies (at most %d)", n, MPM_MAX_BODIES);
    uint32_t seen = 0;
    for (int k = 0; k < n; k++) {
        MPM_CHECK(ctx, order[k] >= 0 && order[k] < MPM_MAX_BODIES, MPM_EINVAL,
                  "contact order entry %d: body id %d outside 0..%d", k, (int)order[k],
                  MPM_MAX_BODIES - 1);
        MPM_CHECK(ctx, !(seen & (1u << order[k])), MPM_EINVAL,
                  "contact order entry %d: body %d is listed twice", k, (int)order[k]);
        seen |= 1u << order[k];
    }
    mpm_contact *ct = &s->ct;
    int r = 0;
    for (int k = 0; k < n; k++) ct->order[r++] = order[k];
    for (int b = 0; b < MPM_MAX_BODIES; b++)
        if (!(seen & (1u << b))) ct->order[r++] = b;
    for (r = 0; r < MPM_MAX_BODIES; r++) ct->rank[ct->order[r]] = r;
    return MPM_OK;
}

mpm_status mpm_sim_contact_gap(mpm_ctx *ctx, mpm_sim *s, double cells)
{
    MPM_CHECK(ctx, s != NULL, MPM_EINVAL, "simulation is NULL");
    MPM_CHECK(ctx, isfinite(cells) && cells >= 0.0, MPM_EINVAL,
              "contact gap = %g cells must be finite and >= 0 (0: off)", cells);
    s->ct.gap = cells;
    return MPM_OK;
}

mpm_status mpm_sim_contact_detect(mpm_ctx *ctx, mpm_sim *s, int detect)
{
    MPM_CHECK(ctx, s != NULL, MPM_EINVAL, "simulation is NULL");
    MPM_CHECK(ctx, detect == MPM_DETECT_VELOCITY || detect == MPM_DETECT_DOMAINS, MPM_EINVAL,
              "contact detection %d: not velocity (0) or domains (1)", detect);
    s->ct.detect = detect;
    return MPM_OK;
}

mpm_status mpm_sim_contact_min_share(mpm_ctx *ctx, mpm_sim *s, double share)
{
    MPM_CHECK(ctx, s != NULL, MPM_EINVAL, "simulation is NULL");
    MPM_CHECK(ctx, isfinite(share) && share >= 0.0 && share < 0.5, MPM_EINVAL,
              "contact min_share = %g must lie in [0, 0.5)", share);
    s->ct.min_share = share;
    return MPM_OK;
}

mpm_status mpm_sim_contact_body_normal(mpm_ctx *ctx, mpm_sim *s, int body, double nx,
                                       double ny)
{
    MPM_CHECK(ctx, s != NULL, MPM_EINVAL, "simulation is NULL");
    MPM_CHECK(ctx, body >= 0 && body < MPM_MAX_BODIES, MPM_EINVAL,
              "body id %d outside 0..%d", body, MPM_MAX_BODIES - 1);
    MPM_CHECK(ctx, isfinite(nx) && isfinite(ny), MPM_EINVAL,
              "normal of body %d: (%g, %g) must be finite", body, nx, ny);
    mpm_contact *ct = &s->ct;
    const double l = hypot(nx, ny);
    if (l == 0.0) {
        ct->prescribed &= ~(1u << body);
        ct->pnormal[body][0] = ct->pnormal[body][1] = 0.0;
    } else {
        ct->prescribed |= 1u << body;
        ct->pnormal[body][0] = nx / l;
        ct->pnormal[body][1] = ny / l;
    }
    return MPM_OK;
}

mpm_status mpm_sim_contact_stats(mpm_ctx *ctx, const mpm_sim *s, uint32_t *present,
                                 int64_t *interface_nodes, int64_t *corrected_nodes)
{
    MPM_CHECK(ctx, s != NULL, MPM_EINVAL, "simulation is NULL");
    if (present) *present = s->ct.present;
    if (interface_nodes) *interface_nodes = s->ct.n_iface;
    if (corrected_nodes) *corrected_nodes = s->ct.n_corrected;
    return MPM_OK;
}
