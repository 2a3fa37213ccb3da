/* Checkpoint and restart: everything a run needs to continue bit for bit,
 * as one byte buffer that the caller stores (pympm writes it into an HDF5
 * file).  Held: grid and solver settings, materials, time and step, every
 * particle field, the tile each particle is listed in and the listing's
 * slack (they fix the summation order of the next steps), the velocity
 * regions, and the contact settings with the bodies the dilation cut-off
 * created and their friction.  Not held: what every step rebuilds (the
 * tile sort, stencils, nodal fields) and the timings.
 *
 * The layout is this build's structures byte for byte, behind a header
 * with their sizes: a checkpoint is read back by the same pympm build. */
#include "mpm_internal.h"

#include <stdlib.h>
#include <string.h>

#define CK_MAGIC "pympm-checkpoint-1"

typedef struct {
    char magic[24];
    int32_t sizes[6]; /* grid spec, solver spec, material, velocity region, contact, int64 */
    int64_t n;
    int32_t nstate, nmat, n_vreg, contact;
    int32_t affine; /* the particles carry the affine field (APIC, TPIC) */
} ck_header;

/* The contact settings and the state the cut-off changes (mpm_contact
 * without its work arrays). */
typedef struct {
    int32_t normals, detect;
    int32_t rank[MPM_MAX_BODIES], order[MPM_MAX_BODIES], cut_of[MPM_MAX_BODIES];
    double mu[MPM_MAX_BODIES][MPM_MAX_BODIES];
    double pnormal[MPM_MAX_BODIES][2];
    uint32_t prescribed;
    int64_t n_cut;
    double tn_tol, min_share, gap;
} ck_contact;

typedef struct {
    double time, dt;
    int64_t step;
    int32_t slack, listed;
} ck_clock;

static void ck_header_of(const mpm_sim *s, ck_header *h)
{
    memset(h, 0, sizeof *h);
    memcpy(h->magic, CK_MAGIC, sizeof CK_MAGIC);
    h->sizes[0] = (int32_t)sizeof(mpm_grid_spec);
    h->sizes[1] = (int32_t)sizeof(mpm_solver_spec);
    h->sizes[2] = (int32_t)sizeof(mpm_material);
    h->sizes[3] = (int32_t)sizeof(mpm_vregion);
    h->sizes[4] = (int32_t)sizeof(ck_contact);
    h->sizes[5] = (int32_t)sizeof(int64_t);
    h->n = s->p.n;
    h->nstate = s->p.nstate;
    h->nmat = s->nmat;
    h->n_vreg = s->n_vreg;
    h->contact = s->ct.enabled;
    h->affine = s->p.affine != NULL;
}

/* The particle arrays in a fixed order: pointer and size in bytes (the
 * affine field last, where the particles have it). */
#define CK_ARRAYS 11
static int ck_particle_arrays(const mpm_particles *P, void **ptr, size_t *len)
{
    const size_t n = (size_t)P->n, d = sizeof(double), i = sizeof(int32_t);
    void *p[] = {P->pos, P->vel, P->mass, P->vol0, P->half0, P->F, P->stress, P->state,
                 P->material, P->body, P->affine};
    const size_t l[] = {2 * n * d, 2 * n * d, n * d, n * d, 2 * n * d, 4 * n * d, 4 * n * d,
                        (size_t)P->nstate * n * d, n * i, n * i, 4 * n * d};
    const int na = P->affine ? CK_ARRAYS : CK_ARRAYS - 1;
    for (int k = 0; k < na; k++) {
        ptr[k] = p[k];
        len[k] = l[k];
    }
    return na;
}

static size_t ck_size(const mpm_sim *s)
{
    void *ptr[CK_ARRAYS];
    size_t len[CK_ARRAYS], sz = sizeof(ck_header) + sizeof(mpm_grid_spec) + sizeof(mpm_solver_spec) +
                         (size_t)s->nmat * sizeof(mpm_material) + sizeof(ck_clock) +
                         2 * (size_t)s->p.n * sizeof(int32_t) +
                         (size_t)s->n_vreg * sizeof(mpm_vregion) + sizeof(ck_contact);
    const int na = ck_particle_arrays(&s->p, ptr, len);
    for (int k = 0; k < na; k++) sz += len[k];
    return sz;
}

mpm_status mpm_sim_checkpoint_size(mpm_ctx *ctx, const mpm_sim *s, int64_t *nbytes)
{
    MPM_CHECK(ctx, s != NULL && nbytes != NULL, MPM_EINVAL, "simulation or output is NULL");
    *nbytes = (int64_t)ck_size(s);
    return MPM_OK;
}

static void put(unsigned char **w, const void *src, size_t len)
{
    memcpy(*w, src, len);
    *w += len;
}

mpm_status mpm_sim_checkpoint_write(mpm_ctx *ctx, const mpm_sim *s, void *buf, int64_t nbytes)
{
    MPM_CHECK(ctx, s != NULL && buf != NULL, MPM_EINVAL, "simulation or buffer is NULL");
    MPM_CHECK(ctx, nbytes == (int64_t)ck_size(s), MPM_EINVAL,
              "checkpoint buffer of %lld bytes: this simulation needs %lld",
              (long long)nbytes, (long long)ck_size(s));
    unsigned char *w = buf;
    ck_header h;
    ck_header_of(s, &h);
    put(&w, &h, sizeof h);
    put(&w, &s->gspec, sizeof s->gspec);
    put(&w, &s->solver, sizeof s->solver);
    put(&w, s->mat, (size_t)s->nmat * sizeof(mpm_material));
    const ck_clock c = {s->time, s->dt, s->step, s->slack, s->listed};
    put(&w, &c, sizeof c);
    void *ptr[CK_ARRAYS];
    size_t len[CK_ARRAYS];
    const int na = ck_particle_arrays(&s->p, ptr, len);
    for (int k = 0; k < na; k++) put(&w, ptr[k], len[k]);
    put(&w, s->ptile, 2 * (size_t)s->p.n * sizeof(int32_t));
    put(&w, s->vreg, (size_t)s->n_vreg * sizeof(mpm_vregion));
    const mpm_contact *ct = &s->ct;
    ck_contact k;
    memset(&k, 0, sizeof k);
    k.normals = ct->normals;
    k.detect = ct->detect;
    for (int b = 0; b < MPM_MAX_BODIES; b++) {
        k.rank[b] = ct->rank[b];
        k.order[b] = ct->order[b];
        k.cut_of[b] = ct->cut_of[b];
    }
    memcpy(k.mu, ct->mu, sizeof k.mu);
    memcpy(k.pnormal, ct->pnormal, sizeof k.pnormal);
    k.prescribed = ct->prescribed;
    k.n_cut = ct->n_cut;
    k.tn_tol = ct->tn_tol;
    k.min_share = ct->min_share;
    k.gap = ct->gap;
    put(&w, &k, sizeof k);
    return MPM_OK;
}

static const unsigned char *take(const unsigned char **r, const unsigned char *end, size_t len)
{
    if ((size_t)(end - *r) < len) return NULL;
    const unsigned char *p = *r;
    *r += len;
    return p;
}

#define CK_TAKE(dst, len)                                                                  \
    do {                                                                                   \
        const unsigned char *q_ = take(&r, end, (len));                                    \
        if (!q_) {                                                                         \
            st = MPM_FAIL(ctx, MPM_EINVAL, -1, -1, "checkpoint: the buffer ends early");   \
            goto fail;                                                                     \
        }                                                                                  \
        memcpy((dst), q_, (len));                                                          \
    } while (0)

mpm_status mpm_sim_checkpoint_read(mpm_ctx *ctx, const void *buf, int64_t nbytes, int threads,
                                   mpm_sim **out)
{
    MPM_CHECK(ctx, buf != NULL && out != NULL, MPM_EINVAL, "buffer or output handle is NULL");
    MPM_CHECK(ctx, nbytes >= (int64_t)sizeof(ck_header), MPM_EINVAL,
              "checkpoint of %lld bytes is too short", (long long)nbytes);
    *out = NULL;
    const unsigned char *r = buf, *end = r + nbytes;
    ck_header h;
    memcpy(&h, take(&r, end, sizeof h), sizeof h);
    MPM_CHECK(ctx, memcmp(h.magic, CK_MAGIC, sizeof CK_MAGIC) == 0, MPM_EINVAL,
              "not a pympm checkpoint (or one of another version)");
    MPM_CHECK(ctx,
              h.sizes[0] == (int32_t)sizeof(mpm_grid_spec) &&
                  h.sizes[1] == (int32_t)sizeof(mpm_solver_spec) &&
                  h.sizes[2] == (int32_t)sizeof(mpm_material) &&
                  h.sizes[3] == (int32_t)sizeof(mpm_vregion) &&
                  h.sizes[4] == (int32_t)sizeof(ck_contact) &&
                  h.sizes[5] == (int32_t)sizeof(int64_t),
              MPM_EINVAL, "checkpoint written by another pympm build (structure sizes differ)");
    MPM_CHECK(ctx, h.n >= 0 && h.nmat >= 0 && h.nmat <= 64 && h.n_vreg >= 0 &&
                       h.n_vreg <= MPM_MAX_VREGIONS && h.nstate >= 0 && h.nstate <= 64,
              MPM_EINVAL, "checkpoint header is corrupt (%lld particles, %d materials, %d "
              "regions, %d state variables)", (long long)h.n, h.nmat, h.n_vreg, h.nstate);
    mpm_grid_spec gs;
    mpm_solver_spec sv;
    mpm_status st = MPM_OK;
    mpm_sim *s = NULL;
    CK_TAKE(&gs, sizeof gs);
    CK_TAKE(&sv, sizeof sv);
    if (threads >= 0) sv.threads = threads;
    MPM_TRY(mpm_sim_alloc(ctx, &gs, &sv, h.n, h.nstate, &s));
    CK_TAKE(s->mat, (size_t)h.nmat * sizeof(mpm_material));
    s->nmat = h.nmat;
    ck_clock c;
    CK_TAKE(&c, sizeof c);
    s->time = c.time;
    s->dt = c.dt;
    s->step = c.step;
    s->slack = c.slack;
    s->listed = c.listed;
    if (h.affine) {
        st = mpm_particles_affine(ctx, &s->p);
        if (st != MPM_OK) goto fail;
    }
    {
        void *ptr[CK_ARRAYS];
        size_t len[CK_ARRAYS];
        const int na = ck_particle_arrays(&s->p, ptr, len);
        for (int k = 0; k < na; k++) CK_TAKE(ptr[k], len[k]);
    }
    CK_TAKE(s->ptile, 2 * (size_t)h.n * sizeof(int32_t));
    CK_TAKE(s->vreg, (size_t)h.n_vreg * sizeof(mpm_vregion));
    s->n_vreg = h.n_vreg;
    if (s->n_vreg > 0) {
        st = mpm_vbc_field_alloc(ctx, s, &s->g.all);
        if (st != MPM_OK) goto fail;
    }
    ck_contact k;
    CK_TAKE(&k, sizeof k);
    if (h.contact) {
        st = mpm_sim_contact_enable(ctx, s, k.normals);
        if (st != MPM_OK) goto fail;
        mpm_contact *ct = &s->ct;
        ct->detect = k.detect;
        for (int b = 0; b < MPM_MAX_BODIES; b++) {
            ct->rank[b] = k.rank[b];
            ct->order[b] = k.order[b];
            ct->cut_of[b] = k.cut_of[b];
        }
        memcpy(ct->mu, k.mu, sizeof k.mu);
        memcpy(ct->pnormal, k.pnormal, sizeof k.pnormal);
        ct->prescribed = k.prescribed;
        ct->n_cut = k.n_cut;
        ct->tn_tol = k.tn_tol;
        ct->min_share = k.min_share;
        ct->gap = k.gap;
    }
    if (r != end) {
        st = MPM_FAIL(ctx, MPM_EINVAL, -1, -1, "checkpoint: %lld bytes left over",
                      (long long)(end - r));
        goto fail;
    }
    *out = s;
    return MPM_OK;
fail:
    mpm_sim_free(s);
    return st;
}
