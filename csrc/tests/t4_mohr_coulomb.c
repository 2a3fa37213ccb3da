/* Mohr-Coulomb return (mohr_coulomb.c): hand-checked cases on the seed's
 * sand (E = 20 MPa, nu = 0.4, c = 0, phi = 35, psi = 5) and others, the
 * plane-strain point function against the 3x3 one, parameter checks.
 * The expected numbers were worked out separately from the formulas quoted
 * in the comments (not from the library's code path). */
#include "check.h"
#include "mohr_coulomb.h"

#include <string.h>

static const double E = 20e6, NU = 0.4;

static double rel(double a, double b, double scale) { return fabs(a - b) / scale; }

/* Seed Eq. 32 for a diagonal 3x3 stress (its diagonal sorted ascending). */
static double f_diag(const double s[9], double c, double phi_deg)
{
    double a = s[0], b = s[4], d = s[8], t;
    if (b < a) { t = a; a = b; b = t; }
    if (d < b) { t = b; b = d; d = t; }
    if (b < a) { t = a; a = b; b = t; }
    const double sp = sin(phi_deg * 3.14159265358979323846 / 180.0);
    return 0.5 * (d - a) + 0.5 * (a + d) * sp - c * sqrt(1.0 - sp * sp);
}

static void diag9(double x, double y, double z, double s[9])
{
    memset(s, 0, 9 * sizeof(double));
    s[0] = x; s[4] = y; s[8] = z;
}

int main(void)
{
    mpm_ctx *ctx;
    mpm_ctx_alloc(&ctx);
    double t[9], o[9];
    int32_t r;

    /* 1. Plane-strain uniaxial compression on the sand (syy = 0, szz = nu sxx):
     * sorted (-300, -120, 0) kPa, f~ = k 0 - (-300 kPa) = 300 kPa,
     * s = s^B - f~ D b / (a^T D b) with a = (-1, 0, k), b = (-1, 0, m). */
    diag9(-300e3, 0.0, -120e3, t);
    CHECK_OK(ctx, mpm_mc_return(ctx, 1, t, E, NU, 0.0, 35.0, 5.0, o, &r));
    CHECK(r == MPM_MC_PLANE, "uniaxial: region %d", r);
    CHECK(rel(o[0], -271127.2303744423, 3e5) < 1e-12 && rel(o[8], -137840.0052828229, 3e5) < 1e-12
              && rel(o[4], -73472.78283261498, 3e5) < 1e-12,
          "uniaxial: %.10g %.10g %.10g", o[0], o[4], o[8]);
    CHECK(o[1] == 0.0 && o[2] == 0.0 && o[5] == 0.0 && o[3] == 0.0 && o[6] == 0.0 && o[7] == 0.0,
          "uniaxial: off-diagonal not zero");
    CHECK(fabs(f_diag(o, 0.0, 35.0)) < 1e-10 * 3e5, "uniaxial: f = %g", f_diag(o, 0.0, 35.0));

    /* 2. Triaxial compression (-400, -20, -20) kPa on the sand: by symmetry
     * both planes k s3 - s1 and k s2 - s1 are active with equal multipliers,
     * s = s^B - dl D (-2, m, m), dl from f~(s) = 0. */
    diag9(-20e3, -400e3, -20e3, t);
    CHECK_OK(ctx, mpm_mc_return(ctx, 1, t, E, NU, 0.0, 35.0, 5.0, o, &r));
    CHECK(r == MPM_MC_COMPRESSION_LINE, "triaxial: region %d", r);
    CHECK(rel(o[4], -352277.3368597005, 4e5) < 1e-12 && rel(o[0], -95463.65458091059, 4e5) < 1e-12
              && o[0] == o[8],
          "triaxial: %.16g %.16g %.16g", o[0], o[4], o[8]);

    /* 3. Tensile hydrostatic trials go to the apex c cot(phi) (1, 1, 1):
     * sand -> 0; phi = 30, c = 10 kPa -> 17.32 kPa; clay (psi = 0) with
     * mean 6 MPa > c cot(1 deg) = 5.729 MPa -> the apex by convention. */
    diag9(50e3, 50e3, 50e3, t);
    CHECK_OK(ctx, mpm_mc_return(ctx, 1, t, E, NU, 0.0, 35.0, 5.0, o, &r));
    CHECK(r == MPM_MC_APEX && o[0] == 0.0 && o[4] == 0.0 && o[8] == 0.0 && o[1] == 0.0,
          "sand apex: region %d, %g %g %g", r, o[0], o[4], o[8]);
    diag9(1e5, 1e5, 1e5, t);
    CHECK_OK(ctx, mpm_mc_return(ctx, 1, t, E, 0.3, 10e3, 30.0, 30.0, o, &r));
    CHECK(r == MPM_MC_APEX && rel(o[0], 17320.50807568877, 1e5) < 1e-14 && o[0] == o[4]
              && o[4] == o[8],
          "associated apex: region %d, %.16g", r, o[0]);
    diag9(6e6, 6e6 + 1e5, 6e6 - 1e5, t);
    t[1] = t[3] = 3e4;
    CHECK_OK(ctx, mpm_mc_return(ctx, 1, t, E, NU, 100e3, 1.0, 0.0, o, &r));
    CHECK(r == MPM_MC_APEX && rel(o[0], 100e3 / tan(3.14159265358979323846 / 180.0), 6e6) < 1e-14
              && o[1] == 0.0,
          "clay apex: region %d, %.16g", r, o[0]);

    /* 4. Elastic trials come back bit for bit (general and plane inputs). */
    const double el[9] = {-1.1e5, 0.3e4, -0.7e4, 0.3e4, -0.9e5, 0.2e4, -0.7e4, 0.2e4, -1.0e5};
    CHECK_OK(ctx, mpm_mc_return(ctx, 1, el, E, NU, 0.0, 35.0, 5.0, o, &r));
    CHECK(r == MPM_MC_ELASTIC && memcmp(o, el, sizeof el) == 0, "elastic: region %d", r);
    memcpy(t, el, sizeof el);
    CHECK_OK(ctx, mpm_mc_return(ctx, 1, t, E, NU, 0.0, 35.0, 5.0, t, &r));   /* in place */
    CHECK(r == MPM_MC_ELASTIC && memcmp(t, el, sizeof el) == 0, "elastic in place: region %d", r);

    /* 5. Tresca (phi = 0, c = 50 kPa): pure in-plane shear of 80 kPa gives
     * s3 - s1 = 160 kPa > 2c; the plane return is along D(-1, 0, 1), i.e.
     * the shear alone is scaled to c: sxy = 50 kPa. */
    diag9(0.0, 0.0, 0.0, t);
    t[1] = t[3] = 80e3;
    CHECK_OK(ctx, mpm_mc_return(ctx, 1, t, E, NU, 50e3, 0.0, 0.0, o, &r));
    CHECK(r == MPM_MC_PLANE && rel(o[1], 50e3, 8e4) < 1e-12 && fabs(o[0]) < 1e-9 && fabs(o[4]) < 1e-9
              && o[8] == 0.0,
          "tresca: region %d, %.16g %.16g %.16g", r, o[1], o[0], o[4]);

    /* 6. The plane-strain point function agrees with the 3x3 one. */
    mpm_mc_params p;
    CHECK_OK(ctx, mpm_mc_params_init(ctx, &p, E, NU, 0.0, 35.0, 5.0));
    unsigned long long seed = 12345;
    double emax = 0.0;
    int nreg[5] = {0, 0, 0, 0, 0}, mism = 0;
    for (int i = 0; i < 20000; i++) {
        double v[4];
        for (int j = 0; j < 4; j++) {
            seed = seed * 6364136223846793005ULL + 1442695040888963407ULL;
            v[j] = ((double)(seed >> 11) / 9007199254740992.0 - (j == 3 ? 0.5 : 0.7)) * 4e5;
        }
        double s9[9] = {v[0], v[3], 0.0, v[3], v[1], 0.0, 0.0, 0.0, v[2]}, o9[9];
        const int r9 = mpm_mc_return_point(&p, s9, o9);
        const int r4 = mpm_mc_return_point_ps(&p, v);
        mism += r9 != r4;
        nreg[r4]++;
        const double e = fmax(fmax(fabs(v[0] - o9[0]), fabs(v[1] - o9[4])),
                              fmax(fabs(v[2] - o9[8]), fabs(v[3] - o9[1])));
        emax = fmax(emax, e / 4e5);
    }
    CHECK(mism == 0 && emax < 1e-14, "plane-strain path: %d region mismatches, max diff %g",
          mism, emax);
    CHECK(nreg[0] && nreg[1] && nreg[2] && nreg[3] && nreg[4],
          "plane-strain path regions %d %d %d %d %d", nreg[0], nreg[1], nreg[2], nreg[3], nreg[4]);

    /* 7. Bad parameters and arguments: MPM_EINVAL naming the culprit. */
    struct { double E, nu, c, phi, psi; const char *name; } bad[] = {
        {0.0, NU, 0.0, 35.0, 5.0, "E ="},          {-1.0, NU, 0.0, 35.0, 5.0, "E ="},
        {E, 0.5, 0.0, 35.0, 5.0, "nu ="},          {E, -1.0, 0.0, 35.0, 5.0, "nu ="},
        {E, NU, -1.0, 35.0, 5.0, "cohesion c ="},  {E, NU, 0.0, 90.0, 5.0, "phi ="},
        {E, NU, 0.0, -1.0, 0.0, "phi ="},          {E, NU, 0.0, 35.0, 36.0, "psi ="},
        {E, NU, 0.0, 35.0, -1.0, "psi ="},         {E, NU, 0.0, 0.0, 0.0, "both zero"},
        {NAN, NU, 0.0, 35.0, 5.0, "E ="},
    };
    for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
        const mpm_status st = mpm_mc_return(ctx, 1, el, bad[i].E, bad[i].nu, bad[i].c,
                                            bad[i].phi, bad[i].psi, o, &r);
        CHECK(st == MPM_EINVAL && strstr(mpm_ctx_errmsg(ctx), bad[i].name),
              "bad parameter %zu: %s (%s)", i, mpm_strerror(st), mpm_ctx_errmsg(ctx));
    }
    CHECK(mpm_mc_return(ctx, -1, el, E, NU, 0.0, 35.0, 5.0, o, &r) == MPM_EINVAL, "n < 0");
    CHECK(mpm_mc_return(ctx, 1, NULL, E, NU, 0.0, 35.0, 5.0, o, &r) == MPM_EINVAL, "NULL trial");
    CHECK_OK(ctx, mpm_mc_return(ctx, 0, NULL, E, NU, 0.0, 35.0, 5.0, NULL, NULL));
    diag9(INFINITY, 0.0, 0.0, t);
    CHECK(mpm_mc_return(ctx, 1, t, E, NU, 0.0, 35.0, 5.0, o, &r) == MPM_EINVAL
              && strstr(mpm_ctx_errmsg(ctx), "non-finite"),
          "non-finite trial: %s", mpm_ctx_errmsg(ctx));

    mpm_ctx_free(ctx);
    return check_report("t4_mohr_coulomb");
}
