/* The time step (seed Section 2.3): the USF, USL and MUSL orders of the
 * phases, each one line, and the run loop.  Binning and stencils are in
 * binning.c, the transfers in p2g.c and g2p.c, the grid phases in grid.c,
 * contact in contact.c, velocity regions in velocity_bc.c. */
#include "fbar.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

/* Charge the time since *t to phase ph and restart the clock. */
static void lap(mpm_sim *s, int ph, double *t)
{
    const double now = mpm_wtime();
    s->timing.seconds[ph] += now - *t;
    *t = now;
}

/* The time step of this step: fixed, or from the Courant number with the
 * signal speed of the last particle update (computed here when unknown). */
static mpm_status step_size(mpm_ctx *ctx, mpm_sim *s)
{
    double dt = s->solver.dt;
    if (s->solver.courant > 0.0) {
        if (!(s->smax > 0.0)) {
            double smax = 0.0;
            const int64_t n = s->p.n;
#pragma omp parallel for schedule(static) num_threads(s->nthreads) reduction(max : smax)
            for (int64_t p = 0; p < n; p++) {
                const double sp = mpm_signal_speed(s, p);
                if (sp > smax) smax = sp;
            }
            s->smax = smax;
        }
        if (!(isfinite(s->smax) && s->smax > 0.0))
            return MPM_FAIL(ctx, MPM_ENONFINITE, s->step, -1,
                            "step %lld: the signal speed max(c + |v|) = %g is not positive and "
                            "finite: no automatic time step", (long long)s->step, s->smax);
        const double a = s->solver.courant * s->g.h / s->smax;
        if (a < dt) dt = a;
    }
    if (s->dt_cap > 0.0 && dt > s->dt_cap) dt = s->dt_cap;
    s->dt = dt;
    return MPM_OK;
}

/* The grid phases with what follows them on the grid: nodal velocities
 * v_i = pi_i / m_i with the boundary conditions, then the contact
 * correction of the body fields (seed Section 2.4); and the momentum update
 * (Eq. 29) with the boundary conditions and velocity regions, then the
 * contact correction of the updated velocities and the regions' reactions. */
static void nodal_velocity(mpm_sim *s)
{
    mpm_grid_velocity(s);
    if (s->ct.multi) mpm_contact_correct(s, MPM_CONTACT_VELOCITY);
}

static void nodal_update(mpm_sim *s)
{
    mpm_grid_update(s);
    if (s->ct.multi) mpm_contact_correct(s, MPM_CONTACT_UPDATED);
    if (s->n_vreg) {
        mpm_nodal *fl[MPM_MAX_BODIES];
        mpm_vbc_reduce(s, fl, mpm_grid_fields(s, fl));
    }
}

/* One phase of the step: run it and charge its time to timer ph; a
 * particle pass (PASS) returns the fault of its lowest failing particle. */
#define PHASE(ph, call)     \
    do {                    \
        call;               \
        lap(s, ph, &t);     \
    } while (0)
#define PASS(ph, call, what)                                           \
    do {                                                               \
        const mpm_fault f_ = call;                                     \
        lap(s, ph, &t);                                                \
        if (f_.p >= 0) return mpm_fault_status(ctx, s, f_, what);      \
    } while (0)

/* One time step in the order of the solver's scheme (seed Section 2.3;
 * weights and gradients, Eqs. 15-18, come from mpm_step_prepare).  USF
 * updates the stress with the velocities mapped at the start of the step,
 * USL with the updated grid velocities, MUSL with velocities mapped again
 * from the updated particles (Sulsky, Zhou & Schreyer 1995). */
mpm_status mpm_step(mpm_ctx *ctx, mpm_sim *s)
{
    MPM_TRY(step_size(ctx, s));
    MPM_TRY(mpm_step_prepare(ctx, s));
    if (s->solver.fbar) MPM_TRY(mpm_fbar_prepare(ctx, s)); /* home cells at the start */
    const int fbar = s->solver.fbar;
    double t = mpm_wtime();
    switch (s->solver.scheme) {
    case MPM_USF:
        PHASE(MPM_PH_P2G, mpm_p2g_mass_momentum(s, 0));      /* m_i, pi_i (Eq. 28) */
        PHASE(MPM_PH_GRID, nodal_velocity(s));                /* v_i, contact */
        if (fbar) PHASE(MPM_PH_G2P, mpm_fbar_average(s, 0));  /* L, cell-averaged dJ */
        PASS(MPM_PH_P2G, mpm_p2g_usf_stress_force(s),         /* F, sigma (Eqs. 20-27); */
             "the stress update");                            /* f_i (Eq. 14) */
        PHASE(MPM_PH_GRID, nodal_update(s));                  /* pi_i^k+1 (Eq. 29), contact */
        PASS(MPM_PH_G2P, mpm_g2p_update(s, 0), "the particle update"); /* x_p, v_p (Eq. 30) */
        break;
    case MPM_USL:
        PHASE(MPM_PH_P2G, mpm_p2g_mass_momentum(s, 1));      /* m_i, pi_i, f_i (28, 14) */
        PHASE(MPM_PH_GRID, nodal_update(s));                  /* Eq. 29, contact */
        if (fbar) {                                           /* L, cell-averaged dJ; */
            PHASE(MPM_PH_G2P, mpm_fbar_average(s, 1));       /* Eq. 30; F, sigma */
            PASS(MPM_PH_G2P, mpm_g2p_update(s, 0), "the particle update");
            PASS(MPM_PH_G2P, mpm_g2p_stress(s), "the stress update");
            break;
        }
        PASS(MPM_PH_G2P, mpm_g2p_update(s, 1),                /* Eq. 30; F, sigma */
             "the particle and stress update");               /* (Eqs. 20-27) */
        break;
    case MPM_MUSL:
    default:
        PHASE(MPM_PH_P2G, mpm_p2g_mass_momentum(s, 1));      /* m_i, pi_i, f_i (28, 14) */
        PHASE(MPM_PH_GRID, nodal_update(s));                  /* Eq. 29, contact */
        PASS(MPM_PH_G2P, mpm_g2p_update(s, 0), "the particle update"); /* Eq. 30 */
        PHASE(MPM_PH_P2G, (mpm_grid_clear_momentum(s), mpm_p2g_momentum(s))); /* pi_i again */
        PHASE(MPM_PH_GRID, nodal_velocity(s));                /* v_i, contact */
        if (fbar) PHASE(MPM_PH_G2P, mpm_fbar_average(s, 0));  /* L, cell-averaged dJ */
        PASS(MPM_PH_G2P, mpm_g2p_stress(s), "the stress update"); /* F, sigma (Eqs. 20-27) */
        break;
    }
    if (s->cut_pending) mpm_cutoff_apply(s);
    s->timing.steps++;
    return MPM_OK;
}
#undef PHASE
#undef PASS

mpm_status mpm_sim_map(mpm_ctx *ctx, mpm_sim *s)
{
    MPM_CHECK(ctx, s != NULL, MPM_EINVAL, "simulation is NULL");
    MPM_TRY(mpm_sim_check(ctx, s));
    s->sorted = 0;
    MPM_TRY(mpm_step_prepare(ctx, s));
    mpm_p2g_mass_momentum(s, 1);
    if (s->ct.multi) {
        /* the whole-scene field as well, for the diagnostics */
        mpm_grid_activate(&s->g, &s->g.all, s->ptiles_all, s->n_ptiles, s->dilate,
                          s->nthreads);
        s->ct.multi = 0;
        mpm_p2g_mass_momentum(s, 1);
        s->ct.multi = 1;
    }
    s->ct.fields_from_bodies = 0;
    memset(s->g.fi, 0, 2 * (size_t)s->g.nnodes * sizeof(double));
    s->fi_set = 1;
    mpm_p2g_internal_force(s);
    return MPM_OK;
}

mpm_status mpm_sim_run(mpm_ctx *ctx, mpm_sim *s, const mpm_run_spec *run, int64_t *done)
{
    if (done) *done = 0;
    MPM_CHECK(ctx, s != NULL && run != NULL, MPM_EINVAL, "simulation or run spec is NULL");
    MPM_CHECK(ctx, run->n_steps >= 0, MPM_EINVAL, "n_steps = %lld must be >= 0",
              (long long)run->n_steps);
    MPM_CHECK(ctx, run->every >= 0, MPM_EINVAL, "every = %lld must be >= 0",
              (long long)run->every);
    MPM_CHECK(ctx, run->stop_ratio >= 0.0 && run->max_energy_growth >= 0.0, MPM_EINVAL,
              "stop_ratio = %g and max_energy_growth = %g must be >= 0", run->stop_ratio,
              run->max_energy_growth);
    MPM_CHECK(ctx, run->check_every >= 0, MPM_EINVAL, "check_every = %lld must be >= 0",
              (long long)run->check_every);
    MPM_CHECK(ctx, isfinite(run->t_end) && run->t_end >= 0.0, MPM_EINVAL,
              "t_end = %g must be >= 0 (0: off)", run->t_end);
    MPM_CHECK(ctx, run->max_energy_growth == 0.0 || run->max_energy_growth > 1.0, MPM_EINVAL,
              "max_energy_growth = %g must be 0 (off) or greater than 1",
              run->max_energy_growth);
    MPM_TRY(mpm_sim_check(ctx, s));
    if (s->fi_set) {
        /* the internal force of mpm_sim_map is not that of the steps */
        memset(s->g.fi, 0, 2 * (size_t)s->g.nnodes * sizeof(double));
        s->fi_set = 0;
    }
    s->sorted = 0; /* the caller may have changed the particles' bodies */
    mpm_energy e0;
    MPM_TRY(mpm_sim_energy(ctx, s, &e0));
    s->smax = 0.0; /* the particles may have changed */
    for (int64_t k = 1; k <= run->n_steps; k++) {
        s->dt_cap = 0.0;
        if (run->t_end > 0.0) {
            const double left = run->t_end - s->time;
            if (left <= 1e-12 * run->t_end) break;
            s->dt_cap = left; /* the last step ends on t_end */
        }
        mpm_status st = mpm_step(ctx, s);
        s->dt_cap = 0.0;
        if (st != MPM_OK) return st;
        s->step++;
        s->time += s->dt;
        if (done) *done = k;
        if (run->every > 0 && k % run->every == 0) {
            double t0 = mpm_wtime();
            const int64_t ce = run->check_every > 0 ? run->check_every : run->every;
            if ((run->stop_ratio > 0.0 || run->max_energy_growth > 0.0) && k % ce == 0) {
                mpm_energy e;
                MPM_TRY(mpm_sim_energy(ctx, s, &e));
                if (run->max_energy_growth > 0.0) {
                    const double work = e0.gravity - e.gravity;
                    const double bound =
                        run->max_energy_growth * (e0.kinetic + e0.strain + (work > 0 ? work : 0));
                    const double now = e.kinetic + e.strain;
                    if (bound > 0.0 && now > bound) {
                        /* name the fastest particle: where the energy went */
                        const mpm_particles *P = &s->p;
                        int64_t pf = 0;
                        double vf = -1.0;
                        for (int64_t p = 0; p < P->n; p++) {
                            const double v2 = P->vel[p] * P->vel[p] + P->vel[P->n + p] * P->vel[P->n + p];
                            if (v2 > vf) {
                                vf = v2;
                                pf = p;
                            }
                        }
                        return MPM_FAIL(ctx, MPM_EUNSTABLE, s->step, pf,
                                        "step %lld: kinetic + strain energy %g J/m exceeds %g "
                                        "times the initial energy plus the work of gravity (%g "
                                        "J/m): the run is unstable (reduce the time step); the "
                                        "fastest particle is %lld at (%g, %g), speed %g m/s",
                                        (long long)s->step, now, run->max_energy_growth, bound,
                                        (long long)pf, P->pos[pf], P->pos[P->n + pf], sqrt(vf));
                    }
                }
                if (run->stop_ratio > 0.0 && e.kinetic < run->stop_ratio * e.strain) {
                    s->timing.seconds[MPM_PH_OTHER] += mpm_wtime() - t0;
                    return MPM_OK;
                }
            }
            if (run->callback) s->sorted = 0; /* it may change the particles' bodies */
            if (run->callback && run->callback(run->user, s->step, s->time) != 0)
                return MPM_FAIL(ctx, MPM_EINTR, s->step, -1,
                                "step %lld: the run callback asked to stop", (long long)s->step);
            s->timing.seconds[MPM_PH_OTHER] += mpm_wtime() - t0;
        }
    }
    return MPM_OK;
}
