/* pympm C core: private structures shared by the implementation files. */
#ifndef MPM_INTERNAL_H
#define MPM_INTERNAL_H

#include "mpm.h"
#include <stddef.h>
#include <stdint.h>
#include <math.h>

#ifdef _OPENMP
#include <omp.h>
#endif

/* Forced inline for the kernels of the particle loops (left to itself gcc
 * moves the material dispatch, elastic included, out of the loops once the
 * Mohr-Coulomb return is inlined into it). */
#if defined(__GNUC__)
#define MPM_INLINE static inline __attribute__((always_inline))
#else
#define MPM_INLINE static inline
#endif

/* Ghost node layers around the box on every side: stencils of particles near
 * a side may reach past it (uGIMP, deformed Gauss domains). */
#define MPM_PAD 2
/* Tile edge in nodes.  Particles are binned by the tile of their home cell;
 * tiles of one colour (2 x 2 colouring) never write the same node while the
 * stencil reach (lower + upper, in nodes) is at most MPM_TILE. */
#define MPM_TILE 8
/* Stored doubles per tensor-product block of width W (see MPM_TP_BLOCK),
 * and the widest block (cubic B-splines). */
#define MPM_TP_VALS(W) ((W) == 2 ? 4 : 4 * (W))
#define MPM_TP_WMAX 4
/* Fixed particle ranges of the parallel tile sort (step.c). */
#define MPM_SORT_CHUNKS 8
/* Listed tile of a particle not yet listed (far outside any grid). */
#define MPM_UNLISTED (-(1 << 24))
#define MPM_ERRLEN 640
#define MPM_MAX_GAUSS 4
#define MPM_MAX_PARAMS 16

struct mpm_ctx {
    mpm_status code;
    int64_t step, particle;
    char msg[MPM_ERRLEN];
};

/* Record a failure in ctx and return code (never prints, never aborts). */
mpm_status mpm__fail(mpm_ctx *ctx, mpm_status code, int64_t step, int64_t particle,
                     const char *func, const char *file, int line, const char *fmt, ...);

#define MPM_FAIL(ctx, code, step, particle, ...) \
    mpm__fail((ctx), (code), (step), (particle), __func__, __FILE__, __LINE__, __VA_ARGS__)
/* Argument check, kept in release builds. */
#define MPM_CHECK(ctx, cond, code, ...) \
    do { if (!(cond)) return MPM_FAIL((ctx), (code), -1, -1, __VA_ARGS__); } while (0)
#define MPM_TRY(expr) \
    do { mpm_status mpm_s_ = (expr); if (mpm_s_ != MPM_OK) return mpm_s_; } while (0)
/* Run-time dispatch of the hot kernels (stencil, P2G, G2P) in the portable
 * build (-DMPM_DISPATCH, pympm/_build.py): GCC compiles them twice, OpenMP
 * regions included, for the x86-64-v2 baseline and for x86-64-v3 (AVX2,
 * FMA), and the loader picks the clone the CPU runs (ifunc).  An AVX-512
 * clone would double the build time again, and no machine here could time
 * it.  Measured: README, Performance. */
#if defined(MPM_DISPATCH) && defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__) \
    && __GNUC__ >= 12
#define MPM_HOT __attribute__((target_clones("arch=x86-64-v3", "default")))
#else
#define MPM_HOT
#endif

#ifdef MPM_DEBUG
#include <assert.h>
#define MPM_DEBUG_ASSERT(c) assert(c)
#else
#define MPM_DEBUG_ASSERT(c) ((void)0)
#endif

/* ------------------------------------------------------------------ grid */
#define MPM_NCS 8  /* contact values per node of a body field */
/* Nodal fields of one continuum: the whole scene (single field), or one body
 * of a multi-body scene with contact.  Node-major, so that one node's values
 * used together sit together (one vector load or store per node in the
 * transfers).  Each field has its own set of active tiles: a body costs only
 * the tiles its particles reach. */
typedef struct {
    double *mp;                /* 4 per node: mass, momentum x, y, unused (P2G) */
    double *f;                 /* 2 per node: total force */
    double *v;                 /* 2 per node: velocity used for the velocity gradient */
    double *aw;                /* 4 per node: acceleration (with boundary reaction), updated velocity */
    double *cs;                /* bodies only (else NULL), MPM_NCS per node: [0, 1] sum m_p
                                * dN_ip/dx, /dy (York gradient), replaced by the colour
                                * gradient on contact nodes with colour normals; [2, 3, 4]
                                * sum N m_p sigma_p xx, yy, xy (nodal stress times mass);
                                * [5, 6] sum N m_p x_p, y_p (the body's mass centroid, for
                                * the displacement test), replaced by the domain extents
                                * lo, hi along the normal with domain detection; [7] unused
                                * (contact.c) */
    unsigned char *tile_on;    /* node tile is active in the current step */
    int64_t *active, n_active; /* active node tiles */
    int64_t *prev, n_prev;     /* active node tiles of the previous step */
    /* Velocity regions (velocity_bc.c): per active tile k the partial
     * reactions 2 * MPM_MAX_VREGIONS at [k * 2 * MPM_MAX_VREGIONS] and
     * which regions touch the tile (0: none, the fast path); ntiles long,
     * allocated with the first region. */
    double *vreg_part;
    unsigned char *vreg_tmask;
    /* F-bar (fbar.c): 4 per node for the cell whose lower-left node it is:
     * sum V_p dJ_p, sum V_p over the field's particles in the cell, and the
     * stamp of the pass that summed them; NULL until F-bar first runs. */
    double *fbar;
} mpm_nodal;

typedef struct {
    double ox, oy, h, inv_h;   /* origin [m], cell size [m] */
    int64_t nx, ny;            /* cells of the box */
    int bc[4];                 /* mpm_bc per side */
    double wall_mu[4];         /* Coulomb friction of MPM_BC_FRICTION sides [-] */
    double wlo[2], whi[2];     /* particle centres are kept within [wlo, whi] (walls: the
                                * side, 1e-9 h inside on the upper sides; free: +-inf) */
    int64_t nxn, nyn, nnodes;  /* padded node counts; node (i, j) of the box is (i + PAD, j + PAD) */
    int64_t ntx, nty, ntiles;  /* tiles of MPM_TILE x MPM_TILE nodes */
    mpm_nodal all;             /* the single field (all particles) */
    double *fi;                /* 2 per node: internal force, filled by mpm_sim_map only */
    double *diag;              /* component-major copy for mpm_sim_grid_field, lazily allocated */
    /* bit 0: x velocity constrained, bit 1: y; bits 2-5: frictional wall
     * on side xmin, xmax, ymin, ymax (MPM_BC_FRICTION) */
    unsigned char *bcmask;
} mpm_grid;

/* Node ranges [i0, i1) x [j0, j1) (padded indices) of node tile t. */
static inline void mpm_tile_range(const mpm_grid *g, int64_t t, int64_t *i0, int64_t *i1,
                                  int64_t *j0, int64_t *j1)
{
    const int64_t tx = t % g->ntx, ty = t / g->ntx;
    *i0 = tx * MPM_TILE;
    *j0 = ty * MPM_TILE;
    *i1 = *i0 + MPM_TILE < g->nxn ? *i0 + MPM_TILE : g->nxn;
    *j1 = *j0 + MPM_TILE < g->nyn ? *j0 + MPM_TILE : g->nyn;
}
/* Home node of (x, y): the lower-left node of its cell, padded indices.
 * Returns 0, or 1 if the cell is outside the box. */
MPM_INLINE int mpm_home_node(const mpm_grid *g, double x, double y, int64_t *hx,
                             int64_t *hy)
{
    const double cx = floor((x - g->ox) * g->inv_h), cy = floor((y - g->oy) * g->inv_h);
    if (!(cx >= 0.0 && cx < (double)g->nx && cy >= 0.0 && cy < (double)g->ny)) return 1;
    *hx = (int64_t)cx + MPM_PAD;
    *hy = (int64_t)cy + MPM_PAD;
    return 0;
}

/* Frictional walls (bcmask bits 2-5, MPM_BC_FRICTION sides): a unilateral
 * Coulomb contact with the fixed wall, in the velocity form of the body
 * contact (contact.c).  A node moving into the wall at normal speed vn > 0
 * loses that normal velocity, and its tangential velocity is reduced by at
 * most mu vn (stick once it would reverse); a node moving away is free. */
static inline void mpm_wall_friction(const mpm_grid *g, unsigned b, double *wx, double *wy)
{
    for (int side = 0; side < 4; side++) {
        if (!(b & (4u << side))) continue;
        double *wn = side < 2 ? wx : wy, *wt = side < 2 ? wy : wx;
        const double vn = (side & 1) ? *wn : -*wn; /* speed into the wall */
        if (vn <= 0.0) continue;
        *wn = 0.0;
        const double slip = fabs(*wt), cut = g->wall_mu[side] * vn;
        *wt = slip <= cut ? 0.0 : *wt - copysign(cut, *wt);
    }
}

/* Box boundary conditions on a velocity (fixed, slip, friction). */
static inline void mpm_box_bc(const mpm_grid *g, int64_t n, double *wx, double *wy)
{
    const unsigned char b = g->bcmask[n];
    if (!b) return;
    if (b & 1) *wx = 0.0;
    if (b & 2) *wy = 0.0;
    if (b & 60) mpm_wall_friction(g, b, wx, wy);
}

/* Allocate (zeroed, pages touched only where used) and release the fields
 * of one continuum; `contact`: also the contact data cs. */
mpm_status mpm_nodal_alloc(mpm_ctx *ctx, const mpm_grid *g, mpm_nodal *nf, int contact);
void mpm_nodal_release(mpm_nodal *nf);
mpm_status mpm_grid_init(mpm_ctx *ctx, mpm_grid *g, const mpm_grid_spec *spec);
void mpm_grid_release(mpm_grid *g);
mpm_status mpm_grid_spec_check(mpm_ctx *ctx, const mpm_grid_spec *spec);
/* Activate the node tiles of field nf within `dilate` tiles of the particle
 * tiles in `ptiles`, and zero the accumulated fields there (and on tiles
 * that fell inactive since the last step). */
void mpm_grid_activate(const mpm_grid *g, mpm_nodal *nf, const int64_t *ptiles, int64_t n_ptiles,
                       int dilate, int nthreads);

/* ------------------------------------------------------------- particles */
typedef struct {
    int64_t n;
    int nstate;
    double *pos, *vel, *mass, *vol0, *half0, *F, *stress, *state; /* component-major, stride n */
    int32_t *material, *body;
    double *affine; /* (4, n) B or C of the APIC and TPIC transfers; NULL until first used */
} mpm_particles;

mpm_status mpm_particles_init(mpm_ctx *ctx, mpm_particles *p, int64_t n, int nstate);
/* Allocate the affine field (zeroed) if it is not yet. */
mpm_status mpm_particles_affine(mpm_ctx *ctx, mpm_particles *p);
void mpm_particles_release(mpm_particles *p);
mpm_status mpm_particles_field(mpm_particles *p, int field, void **ptr, int64_t *ncomp,
                               int64_t *stride, int *dtype);

/* --------------------------------------------------------- interpolation */
/* Parameters of a scheme; a scheme is a function filling K stencil entries
 * of one particle.  New schemes add a case to mpm_interp_fill only. */
typedef struct {
    int interp, gauss_n;
    int64_t K;                          /* entries per particle */
    int tp;                             /* tensor-product width W (2: MPM, Gauss; 3: uGIMP, bspline2; 4: bspline3), 0 = general entries */
    int nb;                             /* tensor-product blocks per particle (Gauss: one per point) */
    int64_t ni, nd;                     /* stored int32 and double values per particle */
    int reach_lo, reach_hi;             /* fixed reach in nodes, -1 if it depends on F */
    int ngp;                            /* Gauss points per particle */
    double gp_x[MPM_MAX_GAUSS * MPM_MAX_GAUSS];       /* reference coordinates in [-1, 1]^2 */
    double gp_y[MPM_MAX_GAUSS * MPM_MAX_GAUSS];
    double gp_w[MPM_MAX_GAUSS * MPM_MAX_GAUSS];       /* weights, summing to 1 */
} mpm_interp_def;

mpm_status mpm_interp_setup(mpm_ctx *ctx, mpm_interp_def *d, int interp, int gauss_n);
/* ------------------------------------------------------------- materials */
/* Constants of one material, all derived once from (E, nu, c, phi, psi). */
typedef struct {
    double k;            /* (1 + sin phi) / (1 - sin phi) [-] */
    double sc;           /* sigma_c = 2 c cos phi / (1 - sin phi) [Pa] */
    double m;            /* (1 + sin psi) / (1 - sin psi) [-] */
    double apex;         /* sigma_a = sigma_c / (k - 1) = c cot phi [Pa]; 0 without apex */
    int has_apex;        /* phi > 0 */
    double Rp[3];        /* plane corrector direction D b / (a^T D b) [-] */
    double pc[3], rc[3]; /* compression line (sigma_2 = sigma_3): p_c + t r_c [Pa], [-] */
    double pe[3], re[3]; /* extension line (sigma_1 = sigma_2): p_e + t r_e */
    double Nc[3], Ncr;   /* N = (D b) x (D b_2) and N . r_c for the compression-line parameter */
    double Ne[3], Ner;   /* N = (D b) x (D b_3) and N . r_e for the extension-line parameter */
    double nc[3], ne[3]; /* normals of the boundary planes I/II and I/III */
    double tc_apex, te_apex; /* line parameters of the apex [Pa] */
    double iNcr, iNer;   /* 1 / Ncr, 1 / Ner [1/Pa^2] */
    double ep_k, ev_k;   /* sqrt(2/3) / 2G, 1 / 3K [1/Pa]: plastic strain of a correction */
    double ep_plane, ev_plane; /* the same per unit f~ of a plane return [1/Pa] */
} mpm_mc_params;

typedef struct {
    int kind;
    double prm[MPM_MAX_PARAMS];
    double lam, G, E, nu;     /* elastic constants [Pa] */
    mpm_mc_params mc;         /* Mohr-Coulomb constants (MPM_MAT_MOHR_COULOMB) */
    /* Dilation cut-off (seed Section 3.2): a point whose void ratio
     * e = (1 + e0) J - 1 reaches e_max, i.e. J >= J_cut = (1 + e_max) / (1 + e0),
     * stops dilating (mc_cut: psi = 0) and joins a new body. */
    double e0, e_max, J_cut;  /* J_cut = 0: no cut-off */
    mpm_mc_params mc_cut;
} mpm_material;

typedef struct {
    const char *name;
    int n_params;
    int n_state;
    /* Validate the parameters and fill the derived constants. */
    mpm_status (*init)(mpm_ctx *ctx, mpm_material *m, const double *prm, int n);
    /* Stress update: s (xx, yy, zz, xy) holds the stress at the start of the
     * step and receives the trial-and-returned stress S of seed Eq. 26 for the
     * strain increment de (xx, yy, zz, xy; tensor shear).  state points at
     * the particle's first state variable, stride sstride.  Returns MPM_OK
     * or MPM_ENOCONV. */
    int (*update)(const mpm_material *m, double *state, int64_t sstride,
                  const double de[4], double s[4]);
} mpm_material_kind_def;

extern const mpm_material_kind_def mpm_material_kinds[];
extern const int mpm_material_kind_count;
/* Stored elastic energy density of stress s [J/m^3] (linear isotropic). */
double mpm_material_energy_density(const mpm_material *m, const double s[4]);

/* ------------------------------------------------------ velocity regions */
#define MPM_MAX_VREGIONS 8

typedef struct {
    double box[4];             /* x0, x1, y0, y1 [m] as given */
    int64_t i0, i1, j0, j1;    /* padded node index ranges inside the box, inclusive */
    int mask;                  /* bit 0: x prescribed, bit 1: y */
    double v[2];               /* prescribed velocity [m/s] */
    double reaction[2];        /* reaction of the last grid update [N/m] */
} mpm_vregion;

/* ------------------------------------------------------------- contact */
#define MPM_MAX_BODIES 32

/* Multi-body contact (seed Section 2.4; contact.c).  Without contact, or
 * while only one body has particles, the scene runs on the single field
 * g.all and none of this costs anything per step. */
typedef struct {
    int enabled;              /* mpm_sim_contact_enable was called */
    int normals;              /* mpm_normals */
    int multi;                /* this step runs one field per body */
    int rank[MPM_MAX_BODIES]; /* position of each body in the hierarchy (0: master) */
    int order[MPM_MAX_BODIES];/* bodies by rank */
    double mu[MPM_MAX_BODIES][MPM_MAX_BODIES]; /* Coulomb friction per pair [-] */
    mpm_nodal *field[MPM_MAX_BODIES];          /* allocated when the body first appears */
    uint32_t present;         /* bodies that have particles (set by the tile sort) */
    uint32_t *tile_bodies;    /* per particle tile: bodies with particles in it */
    int64_t *btiles;          /* scratch: one body's particle tiles */
    uint32_t *node_bodies;    /* per node tile: bodies whose field is active there */
    int64_t *ctiles, n_ctiles;/* node tiles where two or more body fields are active */
    int fields_from_bodies;   /* the last step ran per body: grid fields are sums */
    int64_t n_iface, n_corrected; /* nodes tested and corrected in the last step */
    int cut_of[MPM_MAX_BODIES];/* body that cut-off points of each body join, -1: none yet */
    int64_t n_cut;            /* points moved by the dilation cut-off so far */
    double tn_tol;            /* normal traction counted as tensile above this [Pa] */
    double pnormal[MPM_MAX_BODIES][2]; /* prescribed outward normals, (0, 0): computed */
    uint32_t prescribed;      /* bodies with a prescribed normal */
    double min_share;         /* bodies below this share of a node's mass skip its contact */
    int normals_done;         /* this step's contact geometry is in cs (contact.c) */
    int detect;               /* mpm_detect */
    void *geo;                /* per-thread work space of the contact geometry */
    int n_geo;
    double gap;               /* contact only where the bodies' centroids at a node lie
                               * within gap cells along the normal; 0: velocity test only */
} mpm_contact;

/* ------------------------------------------------------------ simulation */
typedef struct {
    int64_t p;       /* first failing particle, or -1 */
    int code;
} mpm_fault;

/* F-bar work arrays (fbar.c), allocated by the first step that uses it. */
typedef struct {
    double *L;       /* 4 per particle, component-major (stride n): the velocity gradient
                      * of the stress update, made F-bar by mpm_fbar_average */
    double *dJ;      /* per particle: det(I + dt L) of the gathered L */
    int32_t *cell;   /* per particle: lower-left node of its home cell (padded index) */
    double stamp;    /* averaging passes so far: cell sums of another stamp are stale */
} mpm_fbar;

struct mpm_sim {
    mpm_grid g;
    mpm_particles p;
    mpm_solver_spec solver;
    mpm_grid_spec gspec;
    mpm_interp_def interp;
    mpm_material mat[64];
    int nmat;
    int nthreads;
    double m_light;           /* absolute light-node mass threshold [kg/m] */
    double time;
    int64_t step;
    /* per-step work arrays */
    /* Tile in which each particle is listed (tile x at [p], y at [n + p]):
     * its home cell's tile when listed, kept while the home cell stays
     * within `slack` cells of that tile (step.c, bin_stencil), so
     * the particles are sorted again only when one drifts further. */
    int32_t *ptile;
    int slack;                /* cells a listed particle may drift out of its tile */
    int listed;               /* 0: list every particle in its home tile (step.c) */
    int64_t *perm;            /* particles sorted by tile (stable) */
    int64_t *tile_start;      /* ntiles + 1 offsets into perm */
    int64_t *tile_count;
    int64_t *ctiles[4];       /* non-empty particle tiles per colour */
    int64_t n_ctiles[4];
    int64_t *cprefix[4];      /* per colour: particles in its tiles before tile k (n_ctiles + 1) */
    int64_t *ptiles_all;      /* all non-empty particle tiles */
    int64_t n_ptiles;
    int64_t K;                /* stencil entries per particle */
    /* Stencils, particle-major.  Tensor-product schemes (interp.tp = W,
     * interp.nb = B blocks of W x W nodes): block b of particle p has its
     * lower-left node at sn[p * B + b] and its factors at sw[(p * B + b) *
     * MPM_TP_VALS(W) ..]: Sx[W], dSx[W], Sy[W], dSy[W] for W >= 3, Sx[2], Sy[2]
     * for W = 2 (constant gradients, transfer.h).  General schemes: sn[p * K + k]
     * = node of entry k, sw[p * 3K ..] = w[K], dN/dx[K], dN/dy[K]. */
    int32_t *sn;
    double *sw;
    int serial;               /* this step runs the coloured loops serially */
    int sorted;               /* perm and tile lists are valid for ptile */
    int dilate;               /* tiles activated around a particle tile this step */
    int fi_set;               /* g.fi holds the internal force of mpm_sim_map */
    int cut_pending;          /* a point reached its cut-off void ratio in this step */
    double dt;                /* time step of the current step [s] */
    double dt_cap;            /* > 0: the next step is at most this long (run to t_end) */
    double smax;              /* max_p (c_p + |v_p|) at the end of the last particle update
                               * (courant > 0), or 0 if unknown [m/s] */
    mpm_timing timing;
    /* Velocity regions (velocity_bc.c); their per-tile partial reactions
     * live in each field (mpm_nodal). */
    mpm_vregion vreg[MPM_MAX_VREGIONS];
    int n_vreg;
    mpm_contact ct;           /* multi-body contact (contact.c) */
    mpm_fbar fb;              /* F-bar (solver.fbar; fbar.c) */
};

/* The field particle p scatters to and gathers from. */
static inline mpm_nodal *mpm_field_of(const mpm_sim *s, int64_t p)
{
    return s->ct.multi ? s->ct.field[s->p.body[p]] : (mpm_nodal *)&s->g.all;
}

/* One time step (step.c). */
mpm_status mpm_step(mpm_ctx *ctx, mpm_sim *s);
/* Bin particles, compute stencils, activate tiles: the start of every step
 * (binning.c). */
mpm_status mpm_step_prepare(mpm_ctx *ctx, mpm_sim *s);
/* Timed phases (mpm_timing.seconds, in this order). */
enum { MPM_PH_BIN, MPM_PH_STENCIL, MPM_PH_P2G, MPM_PH_GRID, MPM_PH_G2P, MPM_PH_OTHER };
/* The status and message of a particle fault during a phase of step s
 * (error.c). */
mpm_status mpm_fault_status(mpm_ctx *ctx, const mpm_sim *s, mpm_fault f, const char *phase);

/* Transfers (p2g.c).  `with_force`: also scatter internal and external
 * forces from the current stresses.  mpm_p2g_internal_force scatters the
 * internal force alone into g.fi (diagnostics, mpm_sim_map). */
void mpm_p2g_mass_momentum(mpm_sim *s, int with_force);
void mpm_p2g_momentum(mpm_sim *s);
void mpm_p2g_internal_force(mpm_sim *s);
/* USF: gather the velocity gradient, update F and stress, scatter forces. */
mpm_fault mpm_p2g_usf_stress_force(mpm_sim *s);

/* Grid phases (grid.c).  The fields of this step: g.all, or one per body
 * present, in rank order; returns the count, out holds up to
 * MPM_MAX_BODIES pointers. */
int mpm_grid_fields(const mpm_sim *s, mpm_nodal **out);
/* Velocity from momentum with boundary conditions into vx, vy. */
void mpm_grid_velocity(mpm_sim *s);
/* Damping, momentum update, boundary conditions, velocity regions: w (new
 * velocity), a. */
void mpm_grid_update(mpm_sim *s);
/* Zero the momentum of the active nodes (MUSL remaps it). */
void mpm_grid_clear_momentum(mpm_sim *s);

/* Velocity regions (velocity_bc.c). */
/* Bit r set if region r holds a node of the node range [i0, i1) x [j0, j1). */
unsigned mpm_vbc_tile_mask(const mpm_sim *s, int64_t i0, int64_t i1, int64_t j0, int64_t j1);
/* Apply the regions in rmask to node (i, j) (padded indices): overwrite the
 * prescribed components of (*wx, *wy).  part (may be NULL): add this node's
 * reaction m (v_prescribed - v_free) / dt to part[2 r + c] of the region r
 * owning component c, v_free = v0 + dt f / m with the undamped force f. */
void mpm_vbc_apply(const mpm_sim *s, unsigned rmask, int64_t i, int64_t j, double m, double v0x,
                   double v0y, double fx, double fy, double *wx, double *wy, double *part);
/* Sum the per-tile partial reactions of the nf fields fl, in field and
 * tile order, into vreg[r].reaction. */
void mpm_vbc_reduce(mpm_sim *s, mpm_nodal *const *fl, int nf);
/* Allocate the partial-reaction arrays of nf if regions exist. */
mpm_status mpm_vbc_field_alloc(mpm_ctx *ctx, const mpm_sim *s, mpm_nodal *nf);

/* Contact (contact.c). */
/* After the tile sort: which bodies are present, whether the step runs per
 * body; allocate new bodies' fields; activate each body's tiles and list the
 * tiles where bodies meet.  Without multi, activates g.all. */
mpm_status mpm_contact_prepare(mpm_ctx *ctx, mpm_sim *s, int dilate);
enum { MPM_CONTACT_VELOCITY = 0, MPM_CONTACT_UPDATED = 1 };
/* Correct the body velocities where bodies meet: stage VELOCITY the nodal
 * velocities v of the velocity gradient, stage UPDATED the updated
 * velocities w (and with them the accelerations and momenta). */
void mpm_contact_correct(mpm_sim *s, int stage);
void mpm_contact_release(mpm_sim *s);
/* Default hierarchy (increasing body id), at allocation. */
void mpm_contact_init(mpm_sim *s);
/* End of a step with cut_pending: move the points flagged by the dilation
 * cut-off into the new body of their body (created on first use: after
 * every body in the hierarchy, friction as its parent's, tan phi against
 * the parent). */
void mpm_cutoff_apply(mpm_sim *s);

/* Grid to particle (g2p.c). */
/* Particle velocity and position update (USL: and the stress update). */
mpm_fault mpm_g2p_update(mpm_sim *s, int with_stress);
/* Velocity gradient from vx, vy, then F and stress update. */
mpm_fault mpm_g2p_stress(mpm_sim *s);

double mpm_wtime(void);
/* c_p + |v_p| of particle p: P-wave speed at the current density plus speed [m/s]. */
double mpm_signal_speed(const mpm_sim *s, int64_t p);

#endif /* MPM_INTERNAL_H */
