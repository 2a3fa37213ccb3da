/* Unit tests of the nodal contact correction (contact.c): momentum
 * conservation, no relative normal velocity after the correction, the
 * Coulomb bound on the tangential impulse, stick, and no correction for
 * separating or tensile contact. */
#include "check.h"
#include "../contact.h"

#include <math.h>
#include <stdlib.h>

static double urand(unsigned *s)
{
    *s = *s * 1103515245u + 12345u;
    return ((*s >> 8) & 0xFFFFFF) / (double)0x1000000;
}

int main(void)
{
    unsigned seed = 12345;
    int n_corrected = 0, n_stick = 0, n_slide = 0;
    double worst_mom = 0.0, worst_rel = 0.0, worst_coulomb = 0.0;
    for (int trial = 0; trial < 100000; trial++) {
        const double m[2] = {0.1 + urand(&seed), 0.1 + urand(&seed)};
        double v[4], v0[4];
        for (int k = 0; k < 4; k++) v[k] = v0[k] = 2.0 * urand(&seed) - 1.0;
        const double ang = 6.283185307179586 * urand(&seed);
        /* body 0 lies on the side opposite to n: sum m dN points out of it */
        const double grad[4] = {3.0 * cos(ang), 3.0 * sin(ang), -2.0 * cos(ang) + 0.3 * urand(&seed), -2.0 * sin(ang)};
        const double sig[3] = {-1.0e3 * urand(&seed), -1.0e3 * urand(&seed), 200.0 * (urand(&seed) - 0.5)};
        const double mu_pair = 0.8 * urand(&seed), mu[2] = {mu_pair, mu_pair};
        const int c = mpm_contact_node(2, m, v, grad, sig, mu, MPM_NORMALS_HIERARCHY, 0.0, NULL, 0.0, NULL, 0.0);
        const double nx = cos(ang), ny = sin(ang); /* outward normal of body 0 */
        const double rel0 = (v0[0] - v0[2]) * nx + (v0[1] - v0[3]) * ny;
        const double tn = nx * (sig[0] * nx + sig[2] * ny) + ny * (sig[2] * nx + sig[1] * ny);
        if (rel0 <= 0.0 || tn > 0.0) {
            /* separating (or tensile): untouched */
            CHECK(c == 0 && v[0] == v0[0] && v[1] == v0[1] && v[2] == v0[2] && v[3] == v0[3],
                  "trial %d: separating bodies were corrected", trial);
            continue;
        }
        CHECK(c == 2, "trial %d: approaching bodies: %d corrected, expected 2", trial, c);
        n_corrected++;
        /* momentum */
        for (int d = 0; d < 2; d++) {
            const double p0 = m[0] * v0[d] + m[1] * v0[2 + d], p1 = m[0] * v[d] + m[1] * v[2 + d];
            const double e = fabs(p1 - p0) / (fabs(m[0] * v0[d]) + fabs(m[1] * v0[2 + d]) + 1e-300);
            if (e > worst_mom) worst_mom = e;
        }
        /* no relative normal velocity */
        const double rel1 = (v[0] - v[2]) * nx + (v[1] - v[3]) * ny;
        if (fabs(rel1) > worst_rel) worst_rel = fabs(rel1); /* velocities are O(1) m/s */
        /* impulses on body 0: normal In, tangential It <= mu In */
        const double jx = m[0] * (v[0] - v0[0]), jy = m[0] * (v[1] - v0[1]);
        const double In = -(jx * nx + jy * ny), It = fabs(-jx * ny + jy * nx);
        const double over = It - mu_pair * In; /* impulses are O(1) */
        if (over > worst_coulomb) worst_coulomb = over;
        const double tang1 = fabs(-(v[0] - v[2]) * ny + (v[1] - v[3]) * nx);
        if (tang1 < 1e-12) n_stick++;
        else {
            n_slide++;
            /* sliding: the bound is reached */
            CHECK(fabs(It - mu_pair * In) <= 1e-12,
                  "trial %d: sliding with It = %g != mu In = %g", trial, It, mu_pair * In);
        }
    }
    printf("corrected %d (stick %d, slide %d); worst relative momentum error %.2e, relative normal velocity "
           "%.2e m/s, tangential impulse above mu x normal %.2e\n", n_corrected, n_stick, n_slide, worst_mom, worst_rel, worst_coulomb);
    CHECK(n_corrected > 10000 && n_stick > 1000 && n_slide > 1000, "too few cases of each kind");
    CHECK(worst_mom < 1e-13, "momentum not conserved: %g", worst_mom);
    CHECK(worst_rel < 1e-12, "relative normal velocity left: %g", worst_rel);
    CHECK(worst_coulomb < 1e-12, "tangential impulse above mu times normal: %g", worst_coulomb);

    /* independent normals are not momentum-conserving where the gradients disagree */
    {
        const double m[2] = {1.0, 0.2}, grad[4] = {1.0, 0.0, -1.0, 0.6}, sig[3] = {0, 0, 0};
        const double mu[2] = {0.0, 0.0};
        double v[4] = {1.0, 0.0, -1.0, 0.0};
        const int c = mpm_contact_node(2, m, v, grad, sig, mu, MPM_NORMALS_INDEPENDENT, 0.0, NULL, 0.0, NULL, 0.0);
        const double py = m[0] * v[1] + m[1] * v[3];
        CHECK(c == 2 && fabs(py) > 1e-3, "independent normals: expected a momentum error, got %g", py);
    }
    /* a body alone at a node or zero gradient: nothing to do */
    {
        const double m[2] = {1.0, 1.0}, grad[4] = {0, 0, 0, 0}, sig[3] = {0, 0, 0}, mu[2] = {0.5, 0.5};
        double v[4] = {1.0, 0.0, -1.0, 0.0};
        CHECK(mpm_contact_node(2, m, v, grad, sig, mu, MPM_NORMALS_HIERARCHY, 0.0, NULL, 0.0, NULL, 0.0) == 0 && v[0] == 1.0,
              "zero normal: corrected");
    }
    /* domain detection: two bodies approaching along x at 1 m/s relative,
     * dt = 0.01 s: a gap of 0.02 m stays open in the step (no correction),
     * 0.005 m closes (corrected, momentum kept); the same for the
     * difference rule, whose normals are opposite too */
    {
        const double m[2] = {2.0, 1.0}, grad[4] = {1.0, 0.0, -1.0, 0.0}, sig[3] = {-1, -1, 0};
        const double mu[2] = {0.3, 0.3};
        for (int rule = 0; rule < 2; rule++) {
            const int nr = rule ? MPM_NORMALS_DIFFERENCE : MPM_NORMALS_HIERARCHY;
            double v[4] = {0.5, 0.2, -0.5, 0.0};
            double sep[2] = {0.02, 0.02};
            CHECK(mpm_contact_node(2, m, v, grad, sig, mu, nr, 0.0, NULL, 0.0, sep, 0.01) == 0 &&
                      v[0] == 0.5,
                  "rule %d: apart after the step but corrected", nr);
            sep[0] = sep[1] = 0.005;
            const double p0 = m[0] * v[0] + m[1] * v[2], q0 = m[0] * v[1] + m[1] * v[3];
            CHECK(mpm_contact_node(2, m, v, grad, sig, mu, nr, 0.0, NULL, 0.0, sep, 0.01) == 2,
                  "rule %d: touching within the step but not corrected", nr);
            CHECK(fabs(m[0] * v[0] + m[1] * v[2] - p0) < 1e-15 &&
                      fabs(m[0] * v[1] + m[1] * v[3] - q0) < 1e-15 && fabs(v[0] - v[2]) < 1e-15,
                  "rule %d: momentum or normal velocity after the correction", nr);
        }
    }
    return check_report("t6_contact");
}
