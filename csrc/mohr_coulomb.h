/* Mohr-Coulomb stress return (internal): the closed-form return in principal
 * stress space of Clausen, Damkilde & Andersen (2006, IJNME 66:1036-1059;
 * 2007, C&S 85:1795-1807), written in the seed's ascending order
 * sigma_1 <= sigma_2 <= sigma_3, tension positive (seed Eqs. 32, 34;
 * REFERENCES.md section 5).
 *
 * Use: fill an mpm_mc_params once per material with mpm_mc_params_init,
 * then call mpm_mc_return_point (full 3x3 trial) or mpm_mc_return_point_ps
 * (plane-strain layout xx, yy, zz, xy of the particle stress field) per
 * point.  No iterations; an elastic trial is left bit for bit unchanged. */
#ifndef MPM_MOHR_COULOMB_H
#define MPM_MOHR_COULOMB_H

#include "mpm_internal.h"


/* Validate (E > 0, -1 < nu < 0.5, c >= 0, 0 <= phi < 90, 0 <= psi <= phi,
 * c > 0 or phi > 0; angles in degrees) and fill *p.
 * @return MPM_OK, MPM_EINVAL (message names the parameter). */
mpm_status mpm_mc_params_init(mpm_ctx *ctx, mpm_mc_params *p, double E, double nu, double c,
                              double phi_deg, double psi_deg);

/* Principal-space return: s holds the ascending trial principal stresses on
 * entry and the returned ones on exit (still ascending).
 * @return the mpm_mc_region; for MPM_MC_ELASTIC s is untouched. */
int mpm_mc_return_principal(const mpm_mc_params *p, double s[3]);

/* Return one symmetric 3x3 trial stress (row-major, only the upper triangle
 * is read) into out (may equal trial).  Plane inputs (xz = yz = 0) take a
 * closed-form 2x2 path, others a cyclic Jacobi eigen-solver.  An elastic
 * trial is copied bit for bit.  @return the mpm_mc_region. */
int mpm_mc_return_point(const mpm_mc_params *p, const double trial[9], double out[9]);

/* Same for the plane-strain particle layout s = (xx, yy, zz, xy), in place. */
int mpm_mc_return_point_ps(const mpm_mc_params *p, double s[4]);

#endif /* MPM_MOHR_COULOMB_H */
