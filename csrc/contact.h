/* Multi-body frictional contact: the correction at one node (contact.c),
 * exposed for the unit tests. */
#ifndef MPM_CONTACT_H
#define MPM_CONTACT_H

#include "mpm_internal.h"

/* Correct the velocities of the k >= 2 bodies with mass at one node, given
 * in hierarchy order (seed Section 2.4; Bardenhagen et al. 2000, 2001):
 * m[c] > 0 nodal mass [kg/m], v[2c..2c+1] velocity [m/s] (corrected in
 * place), grad[2c..2c+1] = sum_p m_p dN_i/dx (x_p) [kg/m^2] over the body's
 * particles, the negative of the gradient of the nodal mass with respect
 * to the node position, so pointing out of the body (York et al. 1999
 * normals), sig the
 * nodal stress (xx, yy, xy) [Pa] of the node (mass-weighted over all
 * bodies: the interface carries one traction), mu[c] the friction
 * coefficient of body c against its partner, normals the rule that
 * combines the gradients: MPM_NORMALS_HIERARCHY (also for the smoothed and
 * colour gradients, which the caller puts into grad), _INDEPENDENT or
 * _DIFFERENCE.
 *
 * With v_cm = sum m v / sum m and n_c the outward unit normal of body c,
 * body c is corrected when it approaches (dn = (v_c - v_cm).n_c > 0) and
 * the normal traction n_c.sig.n_c is not tensile (at most tn_tol [Pa], a
 * round-off allowance) and, with gap > 0, the mass centroid of the other
 * bodies at the node lies within gap [m] of this body's along n_c (cen[2c..]
 * the centroid of body c relative to the node): the normal part of
 * v_c - v_cm is removed and the tangential part t reduced by mu dn (Coulomb:
 * the tangential impulse is at most mu times the normal impulse), or
 * removed (stick) where |t| <= mu dn.  With sep != NULL (domain
 * detection) the gap test is replaced: body c is corrected only if
 * sep[c] [m], the gap between its particle domains and those of the bodies
 * before it (the first body: after it) along the normal, closes to within
 * gap [m] in the step dt [s] at the relative approach speed.  Returns the number of bodies
 * corrected.  With two bodies and hierarchy normals (n_2 = -n_1) the
 * correction conserves the nodal momentum (to round-off). */
int mpm_contact_node(int k, const double *m, double *v, const double *grad, const double sig[3],
                     const double *mu, int normals, double tn_tol, const double *cen, double gap,
                     const double *sep, double dt);

#endif /* MPM_CONTACT_H */
