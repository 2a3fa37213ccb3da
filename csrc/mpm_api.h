/* pympm public API: declarations only (cffi reads this file as it is, so it
 * holds no preprocessor lines).  Include "mpm.h" from C.
 *
 * Units are SI throughout (m, s, kg, Pa).  Plane strain: in-plane x, y;
 * sigma_zz is carried as a real stress component.  Tension is positive.
 *
 * Ownership: every object is created by an *_alloc function that returns a
 * status and writes the handle last (NULL on failure, nothing leaked) and is
 * released by the matching *_free, which accepts NULL.  No pointer to caller
 * memory is kept after a call returns.
 */

/* ---------------------------------------------------------------- status */
typedef enum {
    MPM_OK = 0,          /* success */
    MPM_ENOMEM = 1,      /* memory allocation failed */
    MPM_EINVAL = 2,      /* misuse: an argument or parameter is invalid */
    MPM_EBOUNDS = 3,     /* a particle (or its domain) left the grid */
    MPM_EJACOBIAN = 4,   /* det F <= 0 at a particle */
    MPM_ENONFINITE = 5,  /* a non-finite value appeared in the particle state */
    MPM_ENOCONV = 6,     /* a constitutive return mapping failed */
    MPM_EIO = 7,         /* input or output failed */
    MPM_EINTR = 8,       /* the run callback asked to stop */
    MPM_EUNSTABLE = 9    /* the run was judged unstable (energy growth) */
} mpm_status;

/* ------------------------------------------------------------ enums */
typedef enum {
    MPM_INTERP_MPM = 0,    /* bilinear hat functions at the particle (Sulsky 1994) */
    MPM_INTERP_UGIMP = 1,  /* analytic GIMP weights, undeformed domain (Bardenhagen & Kober 2004) */
    MPM_INTERP_GAUSS = 2,  /* n x n Gauss points mapped by F into the domain (seed Eqs. 15-19) */
    MPM_INTERP_BSPLINE2 = 3, /* quadratic uniform B-splines, 3 x 3 nodes (Steffen et al. 2008) */
    MPM_INTERP_BSPLINE3 = 4, /* cubic uniform B-splines, 4 x 4 nodes (Steffen et al. 2008) */
    MPM_INTERP_CPDI = 5    /* convected parallelogram domain from F (Sadeghirad et al. 2011) */
} mpm_interp;

typedef enum {
    MPM_USF = 0,   /* update stress first (seed Section 2.3) */
    MPM_USL = 1,   /* update stress last */
    MPM_MUSL = 2   /* modified USL: nodal velocities recomputed from updated particles */
} mpm_scheme;

typedef enum {
    MPM_TRANSFER_FLIP = 0, /* FLIP velocity update, blended with PIC by `pic` (seed Eq. 30) */
    MPM_TRANSFER_APIC = 1, /* affine PIC (Jiang et al. 2015): each particle carries
                            * B_p = sum_i N_ip v_i (x_i - x_p)^T (MPM_FIELD_AFFINE) and
                            * scatters m_p N_ip (v_p + B_p D_p^-1 (x_i - x_p)),
                            * D_p = sum_i N_ip (x_i - x_p)(x_i - x_p)^T; conserves
                            * angular momentum.  On the bilinear hats of MPM and gauss1
                            * (D_p singular on grid lines) the C form, the same as TPIC */
    MPM_TRANSFER_TPIC = 2  /* Taylor PIC (Nakamura et al. 2023): each particle carries the
                            * velocity gradient C_p = sum_i v_i (x) dN_ip (MPM_FIELD_AFFINE)
                            * and scatters m_p N_ip (v_p + C_p (x_i - x_p)) */
} mpm_transfer;

typedef enum {
    MPM_BC_FREE = 0,   /* no constraint */
    MPM_BC_FIXED = 1,  /* both velocity components zero on the side */
    MPM_BC_SLIP = 2,   /* normal velocity zero on the side (roller) */
    MPM_BC_FRICTION = 3 /* unilateral Coulomb contact with the fixed wall, friction mu[side];
                         * material moving away from the wall is free */
} mpm_bc;

typedef enum {
    MPM_NORMALS_HIERARCHY = 0,  /* master-slave normals (seed Section 2.4) from the York et
                                 * al. (1999) mass gradients: the first body present at a
                                 * node (in the contact order) takes the outward normal of
                                 * its own mass gradient, the second its negative, the k-th
                                 * the normal of the combined mass of the bodies before it */
    MPM_NORMALS_INDEPENDENT = 1,/* every body its own mass-gradient normal (York et al.
                                 * 1999); not momentum-conserving, kept for comparison */
    MPM_NORMALS_SMOOTHED = 2,   /* hierarchy, the York gradients averaged over the 5 x 5
                                 * nodes around (binomial weights) */
    MPM_NORMALS_DIFFERENCE = 3, /* from the combined field: n_1 = (g_1 - g_2)/|g_1 - g_2|,
                                 * n_2 = -n_1 (the bodies after c count against it) */
    MPM_NORMALS_COLOUR = 4      /* hierarchy, the gradients from the particle positions with
                                 * a radial kernel of radius 2.5 h (colour-function normals,
                                 * Brackbill, Kothe & Zemach 1992): independent of the grid's
                                 * orientation; the default of pympm */
} mpm_normals;

typedef enum {
    MPM_SIDE_XMIN = 0, MPM_SIDE_XMAX = 1, MPM_SIDE_YMIN = 2, MPM_SIDE_YMAX = 3
} mpm_side;

typedef enum {
    MPM_MAT_ELASTIC = 0,       /* linear isotropic elasticity; params {E [Pa], nu [-]} */
    MPM_MAT_MOHR_COULOMB = 1   /* Mohr-Coulomb (seed Eqs. 32-34), Clausen return;
                                * params {E [Pa], nu [-], c [Pa], phi [deg], psi [deg]};
                                * state {equivalent plastic strain
                                * sqrt(2/3 de_p:de_p) summed over steps [-],
                                * accumulated plastic volumetric strain [-]} */
} mpm_material_kind;

typedef enum {
    MPM_FIELD_POS = 0,      /* double (2, n): position [m] */
    MPM_FIELD_VEL = 1,      /* double (2, n): velocity [m/s] */
    MPM_FIELD_MASS = 2,     /* double (1, n): mass per unit thickness [kg/m] */
    MPM_FIELD_VOL0 = 3,     /* double (1, n): initial area (volume per unit thickness) [m^2] */
    MPM_FIELD_HALF0 = 4,    /* double (2, n): initial half-sizes of the particle domain [m] */
    MPM_FIELD_F = 5,        /* double (4, n): deformation gradient F11, F12, F21, F22 */
    MPM_FIELD_STRESS = 6,   /* double (4, n): Cauchy stress xx, yy, zz, xy [Pa] */
    MPM_FIELD_MATERIAL = 7, /* int32 (1, n): material id (index of mpm_sim_add_material) */
    MPM_FIELD_BODY = 8,     /* int32 (1, n): body id */
    MPM_FIELD_STATE = 9,    /* double (n_state, n): per-material state variables */
    MPM_FIELD_AFFINE = 10,  /* double (4, n), row-major 2 x 2: B_p [m^2/s] of APIC (uGIMP,
                             * Gauss n >= 2) or C_p [1/s] of TPIC (and APIC on MPM,
                             * gauss1); NULL until a scene first uses one of them (then
                             * kept, zero after a change of transfer or interpolation) */
    MPM_FIELD_COUNT = 11
} mpm_field;

typedef enum { MPM_DTYPE_F64 = 0, MPM_DTYPE_I32 = 1 } mpm_dtype;

typedef enum {
    MPM_GRID_MASS = 0,      /* (1, nodes): nodal mass [kg/m] */
    MPM_GRID_MOMENTUM = 1,  /* (2, nodes): nodal momentum, after the grid update [kg/s] */
    MPM_GRID_FORCE = 2,     /* (2, nodes): nodal force (internal + external) [N/m] */
    MPM_GRID_FINT = 3       /* (2, nodes): nodal internal force only [N/m] */
} mpm_grid_field;

typedef enum {
    MPM_MC_ELASTIC = 0,           /* f <= 0: trial stress kept as it is */
    MPM_MC_PLANE = 1,             /* returned to the yield plane (region I) */
    MPM_MC_COMPRESSION_LINE = 2,  /* returned to the line sigma_2 = sigma_3 (region II) */
    MPM_MC_EXTENSION_LINE = 3,    /* returned to the line sigma_1 = sigma_2 (region III) */
    MPM_MC_APEX = 4               /* returned to the apex c cot(phi) (1, 1, 1) */
} mpm_mc_region;

/* ------------------------------------------------------------ specs */
typedef struct {
    double origin[2];   /* lower-left corner of the box [m] */
    double h;           /* cell size [m], > 0 */
    int64_t nx, ny;     /* number of cells, >= 1 */
    int bc[4];          /* mpm_bc for each mpm_side */
    double mu[4];       /* wall friction coefficient of MPM_BC_FRICTION sides [-], >= 0 */
} mpm_grid_spec;

typedef struct {
    int interp;         /* mpm_interp */
    int gauss_n;        /* Gauss points per direction for MPM_INTERP_GAUSS, 1..4 */
    int scheme;         /* mpm_scheme */
    double dt;          /* time step [s], > 0 */
    double pic;         /* PIC fraction of the FLIP velocity update, [0, 1]; 0 = FLIP
                         * (must be 0 with the APIC and TPIC transfers) */
    double gravity[2];  /* body force per unit mass [m/s^2] */
    double damping;     /* local (Cundall) damping coefficient, [0, 1); 0 = none */
    double mass_tol;    /* nodes lighter than mass_tol * (mean particle mass) get no force, >= 0 */
    int threads;        /* OpenMP threads; 0 = the OpenMP default */
    double courant;     /* > 0: automatic time step: every step takes
                         * dt = min(dt_max, courant h / max_p (c_p + |v_p|)), c_p the
                         * P-wave speed of particle p at its current density, dt_max
                         * the `dt` given here; 0 = the fixed dt */
    int fbar;           /* 1: F-bar, the volumetric part of each particle's deformation
                         * increment averaged over its cell (csrc/fbar.c); 0 = off */
    int transfer;       /* mpm_transfer (0: FLIP) */
} mpm_solver_spec;

/* Called every `every` steps from mpm_sim_run; return 0 to go on, anything
 * else to stop the run with MPM_EINTR. */
typedef int (*mpm_callback)(void *user, int64_t step, double time);

typedef struct {
    int64_t n_steps;        /* steps to take, >= 0 */
    int64_t every;          /* call `callback` (and test `stop_ratio`) every `every` steps; 0 = never */
    mpm_callback callback;  /* may be NULL */
    void *user;             /* passed to callback */
    double stop_ratio;      /* > 0: stop early once kinetic < stop_ratio * strain energy (quasi-static) */
    double max_energy_growth; /* > 0: MPM_EUNSTABLE once kinetic + strain energy exceeds this factor times its value at the start of the run plus the work gravity has done since; 0 = off */
    double t_end;           /* > 0: stop at this time [s] (the last step is shortened to end on it); 0 = off */
    int64_t check_every;    /* > 0: test stop_ratio and max_energy_growth every this many steps
                             * instead of every `every` (a callback may need to see every step) */
} mpm_run_spec;

typedef struct {
    double kinetic;      /* sum m |v|^2 / 2 [J/m] */
    double strain;       /* stored elastic energy [J/m] */
    double gravity;      /* -sum m g.x [J/m] (potential of the body force) */
    double momentum[2];  /* sum m v [kg m/s /m] */
    double mass;         /* sum m [kg/m] */
} mpm_energy;

typedef struct {
    double seconds[6];   /* wall time per phase: bin, stencil, p2g, grid, g2p+constitutive, other */
    int64_t steps;       /* steps timed */
    int64_t active_nodes;/* nodes in active tiles at the last step */
    int64_t serial_steps;/* steps run serially because a stencil reached too far for colouring */
} mpm_timing;

/* ------------------------------------------------------------ context */
typedef struct mpm_ctx mpm_ctx;
typedef struct mpm_sim mpm_sim;

/* A context records the last failure; one per thread of the caller. */
mpm_status mpm_ctx_alloc(mpm_ctx **out);
void mpm_ctx_free(mpm_ctx *ctx);
/* Message of the last failure ("" if none): what, where (step, particle), values. */
const char *mpm_ctx_errmsg(const mpm_ctx *ctx);
/* Step and particle of the last failure, -1 where not applicable. */
void mpm_ctx_errwhere(const mpm_ctx *ctx, int64_t *step, int64_t *particle);
/* Fixed description of a status code. */
const char *mpm_strerror(int status);
const char *mpm_version(void);
/* Ghost node layers around the box, and the edge of the tiles (in nodes)
 * that particles are binned into each step. */
void mpm_grid_layout(int *pad, int *tile);
/* 1 if the library was built with OpenMP, else 0. */
int mpm_openmp(void);

/* ------------------------------------------------------------ simulation */
/* Create a scene with n_particles particles, all fields zero except F = I.
 * The caller fills the particle fields through mpm_sim_field before running.
 * @return MPM_OK, MPM_EINVAL (bad spec), MPM_ENOMEM. */
mpm_status mpm_sim_alloc(mpm_ctx *ctx, const mpm_grid_spec *grid,
                         const mpm_solver_spec *solver, int64_t n_particles,
                         int n_state, mpm_sim **out);
void mpm_sim_free(mpm_sim *sim);

/* Replace the solver settings between runs (dt, damping, scheme, ...). */
mpm_status mpm_sim_set_solver(mpm_ctx *ctx, mpm_sim *sim, const mpm_solver_spec *solver);
mpm_status mpm_sim_get_solver(mpm_ctx *ctx, const mpm_sim *sim, mpm_solver_spec *out);
/* The time step of the last step taken (the automatic one with courant > 0) [s]. */
double mpm_sim_last_dt(const mpm_sim *sim);
mpm_status mpm_sim_get_grid(mpm_ctx *ctx, const mpm_sim *sim, mpm_grid_spec *out);

/* Add a material of kind `kind` with n_params parameters; its id is written to *id.
 * @return MPM_OK, MPM_EINVAL (unknown kind, wrong count, parameter out of range). */
mpm_status mpm_sim_add_material(mpm_ctx *ctx, mpm_sim *sim, int kind,
                                const double *params, int n_params, int *id);
int mpm_sim_material_count(const mpm_sim *sim);

/* Borrow a particle field: *ptr points at component 0, component c of
 * particle p is at ptr[c * stride + p].  Valid until mpm_sim_free. */
mpm_status mpm_sim_field(mpm_ctx *ctx, mpm_sim *sim, int field, void **ptr, int64_t *ncomp,
                         int64_t *stride, int *dtype);
int64_t mpm_sim_particle_count(const mpm_sim *sim);
int mpm_sim_state_count(const mpm_sim *sim);
double mpm_sim_time(const mpm_sim *sim);
int64_t mpm_sim_step(const mpm_sim *sim);
void mpm_sim_set_time(mpm_sim *sim, double time, int64_t step);

/* A copy of a grid field (refreshed by each call, owned by the sim):
 * node (i, j) component c at ptr[c * stride + j * nxn + i]
 * with nxn = nx + 1 (+ padding, see *pad: node i of the box is column i + pad).
 * Values are those of the last step or mpm_sim_map; nodes outside the
 * particles' reach are zero. */
mpm_status mpm_sim_grid_field(mpm_ctx *ctx, mpm_sim *sim, int field, double **ptr, int64_t *ncomp,
                              int64_t *stride, int64_t *nxn, int64_t *nyn, int64_t *pad);

/* Check the particle data (positive mass and volume, valid material ids,
 * positions inside the box, det F > 0, finite velocity, F, stress and state
 * variables) and derive from it what the steps use (the light-node mass
 * threshold).  Run does this at its start.
 * @return MPM_OK, MPM_EINVAL, MPM_EBOUNDS, MPM_EJACOBIAN, MPM_ENONFINITE. */
mpm_status mpm_sim_check(mpm_ctx *ctx, mpm_sim *sim);

/* The per-particle checks of mpm_sim_check (the messages name the particle
 * and the field), writing nothing: for data written through the field
 * pointers while a run is under way (from its callback) without changing
 * what the run derived at its start.
 * @return MPM_OK, MPM_EINVAL, MPM_EBOUNDS, MPM_EJACOBIAN, MPM_ENONFINITE. */
mpm_status mpm_sim_validate(mpm_ctx *ctx, const mpm_sim *sim);

/* Check that every particle lies inside the box and, for a scheme whose
 * stencil is mapped by F (Gauss), that its stencil lies inside the padded
 * grid: the bounds check the next step would make, for the end of a run.
 * @return MPM_OK, MPM_EBOUNDS, MPM_ENONFINITE, MPM_EINVAL. */
mpm_status mpm_sim_check_bounds(mpm_ctx *ctx, const mpm_sim *sim);

/* Map the particles to the grid (mass, momentum, internal and external
 * force) without advancing: for diagnostics and tests. */
mpm_status mpm_sim_map(mpm_ctx *ctx, mpm_sim *sim);

/* Advance the scene.  *done receives the steps taken (may be NULL).
 * On failure the state of the failed step is kept as far as it was
 * written; the message names the step and the particle.
 * @return MPM_OK, MPM_EINVAL, MPM_EBOUNDS, MPM_EJACOBIAN, MPM_ENONFINITE,
 *         MPM_ENOCONV, MPM_EINTR, MPM_EUNSTABLE, MPM_ENOMEM. */
mpm_status mpm_sim_run(mpm_ctx *ctx, mpm_sim *sim, const mpm_run_spec *run, int64_t *done);

/* Material-point driver: apply the homogeneous velocity gradient L
 * (row-major L11, L12, L21, L22 [1/s]) to every particle for n_steps steps of
 * the solver's dt, through the same F and stress update as a time step
 * (seed Eqs. 20-27), without moving the particles or touching the grid.
 * For element tests and objectivity checks.
 * @return MPM_OK, MPM_EINVAL, MPM_EJACOBIAN, MPM_ENONFINITE, MPM_ENOCONV. */
mpm_status mpm_sim_drive(mpm_ctx *ctx, mpm_sim *sim, const double *L, int64_t n_steps);

/* Energies and momentum of the particles. */
mpm_status mpm_sim_energy(mpm_ctx *ctx, const mpm_sim *sim, mpm_energy *out);

/* Accumulated phase timings since the last reset. */
void mpm_sim_timing(const mpm_sim *sim, mpm_timing *out);
void mpm_sim_timing_reset(mpm_sim *sim);

/* ------------------------------------------------------------ interpolation */
/* Number of stencil entries per particle for a scheme (4 for MPM, 9 for
 * uGIMP and quadratic B-splines, 16 for cubic B-splines and CPDI, 4 n^2 for Gauss),
 * or -1 for an invalid scheme. */
int64_t mpm_interp_entries(int interp, int gauss_n);

/* Weights and gradients of n particles against the grid of `grid`, as the
 * integrator computes them: for particle p, entry k < K, node (i, j) of the
 * box (may be -1 or nx+1 for padding nodes) is node_i/node_j[p*K+k], weight
 * w[p*K+k] [-], gradient gx, gy [1/m].  Entries of the same node are not
 * merged.  pos (2, n), half (2, n), F (4, n) component-major with stride n.
 * @return MPM_OK, MPM_EINVAL, MPM_EBOUNDS. */
mpm_status mpm_interp_weights(mpm_ctx *ctx, const mpm_grid_spec *grid, int interp,
                              int gauss_n, int64_t n, const double *pos,
                              const double *half, const double *F,
                              int64_t *node_i, int64_t *node_j, double *w,
                              double *gx, double *gy);

/* ------------------------------------------------------------ plasticity */
/* Return n trial stresses (3x3 symmetric, row-major, 9 doubles each, tension
 * positive, Pa) to the Mohr-Coulomb surface (seed Eq. 32) with plastic
 * potential angle psi (Eq. 34), linear isotropic elasticity (E, nu),
 * cohesion c [Pa], friction phi and dilation psi [degrees]: the closed-form
 * return of Clausen, Damkilde & Andersen (2006, 2007), no iterations.
 * Only the upper triangle of each trial is read.  Elastic trials are copied
 * bit for bit.  With psi = 0 a trial whose mean stress exceeds c cot(phi)
 * has no admissible return and goes to the apex (tension cut-off).
 * @param[in]  n        number of stresses, >= 0
 * @param[in]  trial    (n, 3, 3) trial stresses [Pa]
 * @param[in]  E, nu    Young's modulus [Pa] > 0, Poisson's ratio in (-1, 0.5)
 * @param[in]  c        cohesion [Pa] >= 0
 * @param[in]  phi_deg  friction angle [deg] in [0, 90)
 * @param[in]  psi_deg  dilation angle [deg] in [0, phi]; c > 0 or phi > 0
 * @param[out] out      (n, 3, 3) returned stresses [Pa]; may be trial itself
 * @param[out] region   (n) mpm_mc_region of each point
 * @return MPM_OK, MPM_EINVAL (bad parameter, NULL array, non-finite trial). */
mpm_status mpm_mc_return(mpm_ctx *ctx, int64_t n, const double *trial, double E, double nu,
                         double c, double phi_deg, double psi_deg, double *out, int32_t *region);

/* ------------------------------------------------------------ contact */
/* Multi-body frictional contact (seed Section 2.4; Bardenhagen et al. 2000,
 * 2001).  Once enabled, every body (the particle field MPM_FIELD_BODY, ids
 * 0..31) has its own nodal mass, momentum and force; where two or more
 * bodies have mass at a node and approach each other there (and the normal
 * traction n.sigma.n of the body is not tensile), their velocities are
 * corrected towards the centre-of-mass velocity: no interpenetration,
 * Coulomb friction with the coefficient of the pair, separation free.
 * Bodies may appear during a run (new ids in the body field).  With one
 * body present the scene takes the single-field path at no extra cost.
 * Without contact, body ids are ignored and all bodies share one field.
 * @param[in] normals  mpm_normals
 * @return MPM_OK, MPM_EINVAL (bad mode). */
mpm_status mpm_sim_contact_enable(mpm_ctx *ctx, mpm_sim *sim, int normals);
/* Coulomb friction coefficient mu >= 0 between bodies a and b (symmetric);
 * a = b = -1 sets every pair.  Default 0 (frictionless).
 * @return MPM_OK, MPM_EINVAL (body id outside 0..31, bad mu). */
mpm_status mpm_sim_contact_friction(mpm_ctx *ctx, mpm_sim *sim, int a, int b, double mu);
/* The master-slave hierarchy: order[0] is the master, then order[1], ...;
 * bodies not listed follow in increasing id.  Default: increasing id.
 * @return MPM_OK, MPM_EINVAL (id outside 0..31, repeated id, n > 32). */
mpm_status mpm_sim_contact_order(mpm_ctx *ctx, mpm_sim *sim, const int32_t *order, int n);
/* Displacement test of contact, in cells: a body is corrected at a node
 * only where the mass centroid of the other bodies there lies within
 * `cells` x h of its own along the normal (bodies touching: 2/3 to 1 cell;
 * the velocity test alone engages as soon as the stencils overlap, up to
 * ~3 cells early for uGIMP).  0 (the default) turns the test off.
 * @return MPM_OK, MPM_EINVAL (negative or non-finite). */
mpm_status mpm_sim_contact_gap(mpm_ctx *ctx, mpm_sim *sim, double cells);

typedef enum {
    MPM_DETECT_VELOCITY = 0,    /* contact wherever two bodies have mass at a node and
                                 * approach (Bardenhagen et al. 2000), with gap > 0 also the
                                 * centroid displacement test */
    MPM_DETECT_DOMAINS = 1      /* and only where the bodies' particle domains, deformed by
                                 * F, touch along the normal by the end of the step */
} mpm_detect;

/* Contact detection, an mpm_detect.  Status: MPM_EINVAL for another value. */
mpm_status mpm_sim_contact_detect(mpm_ctx *ctx, mpm_sim *sim, int detect);

/* Contact only among the bodies that hold at least `share` of a node's
 * mass (0 <= share < 0.5; 0: every body with mass there).
 * Status: MPM_EINVAL for a share outside [0, 0.5). */
mpm_status mpm_sim_contact_min_share(mpm_ctx *ctx, mpm_sim *sim, double share);

/* Prescribe the outward unit normal of body b's interface (a flat
 * interface whose direction is known): wherever body b takes part in
 * contact, its mass gradient is replaced by one of the same length along
 * (nx, ny).  (0, 0) removes the prescription.
 * @param[in] body  0 .. MPM_MAX_BODIES-1
 * @param[in] nx, ny  direction, normalised here; both zero: computed normals
 * Status: MPM_EINVAL for a bad body id or a non-finite direction. */
mpm_status mpm_sim_contact_body_normal(mpm_ctx *ctx, mpm_sim *sim, int body, double nx,
                                       double ny);
/* Bodies present at the last step (bit b set for body b) and the number of
 * nodes where contact was tested and where it corrected a velocity in the
 * last step (both stages summed). */
mpm_status mpm_sim_contact_stats(mpm_ctx *ctx, const mpm_sim *sim, uint32_t *present, int64_t *interface_nodes,
                                 int64_t *corrected_nodes);
/* As mpm_sim_grid_field for the field of one body (contact scenes); body = -1
 * is the whole scene.  Bodies without a field give zeros.
 * @return MPM_OK, MPM_EINVAL (bad field or body), MPM_ENOMEM. */
mpm_status mpm_sim_body_grid_field(mpm_ctx *ctx, mpm_sim *sim, int body, int field, double **ptr,
                                   int64_t *ncomp, int64_t *stride, int64_t *nxn, int64_t *nyn,
                                   int64_t *pad);

/* ------------------------------------------------------------ velocity regions */
/* Prescribe velocity components on the grid nodes inside the box
 * [x0, x1] x [y0, y1] (bounds included, ghost nodes too), for footings,
 * loading plates and moving walls.  Applied in every grid update like a
 * fixed boundary, after the box sides (a region overrides a side on the
 * components it prescribes; of overlapping regions the one added last wins):
 * the FLIP acceleration includes the reaction.  Up to 8 regions.
 * @param[in]  box   x0, x1, y0, y1 [m], finite, x0 <= x1, y0 <= y1;
 *                   must contain at least one node of the padded grid
 * @param[in]  mask  bit 0: prescribe x, bit 1: prescribe y (1, 2 or 3)
 * @param[in]  vx, vy  prescribed velocity [m/s] (a component not in mask is ignored)
 * @param[out] id    region id, 0..7
 * @return MPM_OK, MPM_EINVAL (bad argument, no node inside, too many regions). */
mpm_status mpm_sim_add_velocity_region(mpm_ctx *ctx, mpm_sim *sim, const double box[4], int mask,
                                       double vx, double vy, int *id);
/* Change the prescribed velocity of region id [m/s] (takes effect in the next step).
 * @return MPM_OK, MPM_EINVAL (unknown id, non-finite velocity). */
mpm_status mpm_sim_set_velocity_region(mpm_ctx *ctx, mpm_sim *sim, int id, double vx, double vy);
/* Move region id to a new box (checked as in mpm_sim_add_velocity_region),
 * e.g. to follow a footing as it settles; takes effect in the next step.
 * @return MPM_OK, MPM_EINVAL (unknown id, bad box, no node inside). */
mpm_status mpm_sim_move_velocity_region(mpm_ctx *ctx, mpm_sim *sim, int id, const double box[4]);
/* Reaction force [N/m] the region exerted on the material in the last step:
 * the sum over its nodes (and prescribed components) of
 * m_i (v_prescribed - v_free) / dt, v_free = v_i + dt f_i / m_i with the
 * nodal velocity from P2G and the total nodal force f_i before local
 * damping, i.e. the momentum rate imposed minus the unbalanced nodal force.
 * Zero before the first step.  Bitwise identical for any thread count.
 * @param[out] out  reaction x, y [N/m]
 * @return MPM_OK, MPM_EINVAL (unknown id, NULL output). */
mpm_status mpm_sim_velocity_region_reaction(mpm_ctx *ctx, const mpm_sim *sim, int id,
                                            double out[2]);

/* ------------------------------------------------------------ checkpoint */
/* Everything a run needs to continue bit for bit (settings, materials,
 * particles, the tile listing that fixes the summation order, velocity
 * regions, contact with the bodies created by the dilation cut-off, time
 * and step) as one byte buffer, read back by the same build: the size in
 * bytes; write into a buffer of exactly that size; read into a new
 * simulation (threads >= 0 replaces the stored thread count: results do
 * not depend on it).
 * @return MPM_OK, MPM_EINVAL (wrong size, not a checkpoint of this build),
 * MPM_ENOMEM. */
mpm_status mpm_sim_checkpoint_size(mpm_ctx *ctx, const mpm_sim *sim, int64_t *nbytes);
mpm_status mpm_sim_checkpoint_write(mpm_ctx *ctx, const mpm_sim *sim, void *buf, int64_t nbytes);
mpm_status mpm_sim_checkpoint_read(mpm_ctx *ctx, const void *buf, int64_t nbytes, int threads,
                                   mpm_sim **out);
