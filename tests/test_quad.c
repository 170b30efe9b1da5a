/*
 * test_quad -- the energy accounts against their exact integrals where the
 * rates vary in time (the balance row cannot show their error: it sums the
 * same quadratures). Each model is run at rtol = atol = 1e-4, 1e-6, 1e-8 and
 * each account is checked against its exact value. Two bounds:
 *
 *   every case: the sum of the local tolerances IDAS holds the account to
 *   (solve.c, quad_tolerances: relative rtol, absolute at most QUAD_ATOL =
 *   1 J), steps x (rtol |E| + 1 J): the global error of an error-controlled
 *   quadrature, which no damping reduces, must not exceed it;
 *   and within ACC_TOL = 10 rtol of |E|, what a tool should meet; sine and
 *   pump within ACC_TOL_STEPS = 20 rtol. Measured (rtol 1e-4, 1e-6, 1e-8),
 *   each account's atol half of rtol times the size it is heading for
 *   (solve.c, quad_follow): ramp 0.00, 0.00, 0.00 rtol; lag 0.02, 0.10, 0.40;
 *   sine 3.11, 0.31, 8.90 (132, 561, 1029 steps); decay 0.31, 1.88, 1.02;
 *   pump 2.33, 2.14, 11.86 (51, 81, 146 steps). The sine's and the pump's
 *   errors are sums over their steps of local errors of either sign near
 *   the accounts' tolerance, which moved by 3x with its details (the
 *   fraction 1/10 to 1/2: sine 6-11 rtol at 1e-8, pump 4-14), hence 20, not
 *   10. With one atol of 1 J for every account, as before, the sine was 3.1,
 *   99, 502 rtol off (132, 244, 635 steps) and the pump 9.9, 1030, 31800
 *   (41, 44, 58 steps): the 1 J, far above rtol |E| (0.06 J and 0.01 J at
 *   rtol 1e-6), over the steps.
 *
 *   ramp      heat_source Q = a t into a thermal_mass: heat_in = a t^2 / 2;
 *   lag       Q = Q0 (1 - e^(-t/tau)) (a lag of a constant from 0):
 *             heat_in = Q0 (t - tau (1 - e^(-t/tau)));
 *   sine      Q from a table of 1 + sin samples over time (piecewise linear
 *             between the rows, so the exact integral is their trapezoid sum);
 *   decay     a thermal_mass cooling through a conductor into a fixed
 *             temperature: heat_out = C dT0 (1 - e^(-t/tau)), tau = C / G;
 *   pump      a pump whose speed ramps, w = w0 + a t, into a linear
 *             resistance (dp = c1 q = R1 w^2): work_in = R1^2 / (c1 eta)
 *             ((w0 + a T)^5 - w0^5) / (5 a).
 *
 * VTM_QUAD_VERBOSE=1 prints each error.
 */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <cmocka.h>

#include "vtm/vtm.h"
#include "fixture.h"

/* An account must be within this many rtol of its exact integral; where its
 * rate varies over the whole run (sine, pump), ACC_TOL_STEPS. */
#define ACC_TOL 10.0
#define ACC_TOL_STEPS 20.0
/* The largest absolute tolerance of an account [J] (solve.c, VTM__QUAD_ATOL_MAX). */
#define QUAD_ATOL 1.0

static const double rtols[] = {1e-4, 1e-6, 1e-8};

/* Run `body` (the components and after, with %g for rtol and atol) to `stop`
 * and check row (comp, kind) against `exact`. */
static void check_account(const char *name, const char *head, const char *body, double stop,
                          const char *comp, const char *kind, double exact, double tol)
{
    for (size_t i = 0; i < sizeof rtols / sizeof rtols[0]; i++) {
        double rtol = rtols[i];
        char text[8192], sim[256];
        snprintf(sim, sizeof sim, "simulation: {stop: %g, rtol: %g, atol: %g}\n", stop, rtol, rtol);
        snprintf(text, sizeof text, "vtm: 1\nname: %s\n%s%s%s", name, head, body, sim);
        fixture f;
        start(&f, text);
        run_to(&f, stop);
        double e = energy(&f, comp, kind), rel = fabs(e - exact) / fabs(exact);
        vtm_stats st;
        vtm_sim_stats(f.sim, &st);
        if (getenv("VTM_QUAD_VERBOSE"))
            fprintf(stderr, "%-6s rtol %.0e  %s,%s %.12g exact %.12g  rel %.2e = %.2f rtol  steps %ld\n",
                    name, rtol, comp, kind, e, exact, rel, rel / rtol, (long)st.steps);
        double local = (double)st.steps * (rtol * fabs(exact) + QUAD_ATOL) / fabs(exact);
        double bound = fmin(tol * rtol, local);
        if (!(rel <= bound))
            print_error("%s at rtol %g: %s,%s = %.12g J, exact %.12g J, relative %.3g > %.3g\n",
                        name, rtol, comp, kind, e, exact, rel, bound);
        assert_true(rel <= bound);
        finish(&f);
    }
}

static void test_ramp(void **state)
{
    (void)state;
    double a = 10, T = 100;
    check_account("ramp", "",
                  "components:\n"
                  "  blk: {type: thermal_mass, C: \"1 kJ/K\", T0: \"300 K\"}\n"
                  "  r: {type: product, inputs: [time], k: \"10 W/s\"}\n"
                  "  h: {type: heat_source, node: blk, Q: r.y}\n",
                  T, "h", "heat_in", a * T * T / 2, ACC_TOL);
}

static void test_lag(void **state)
{
    (void)state;
    double Q0 = 1000, tau = 10, T = 50;
    check_account("lag", "",
                  "components:\n"
                  "  blk: {type: thermal_mass, C: \"10 kJ/K\", T0: \"300 K\"}\n"
                  "  l: {type: lag, input: \"1000 W\", tau: \"10 s\", y0: \"0 W\"}\n"
                  "  h: {type: heat_source, node: blk, Q: l.y}\n",
                  T, "h", "heat_in", Q0 * (T - tau * (1 - exp(-T / tau))), ACC_TOL);
}

static void test_sine(void **state)
{
    (void)state;
    /* 1000 (1 + sin(2 pi t / 20 s)) W sampled each second over 60 s */
    char head[4096], xs[1024] = "", ys[2048] = "";
    double exact = 0, prev = 0;
    for (int k = 0; k <= 60; k++) {
        double q = 1000 * (1 + sin(2 * M_PI * k / 20.0));
        size_t lx = strlen(xs), ly = strlen(ys);
        snprintf(xs + lx, sizeof xs - lx, "%s%d", k ? ", " : "", k);
        snprintf(ys + ly, sizeof ys - ly, "%s%.17g", k ? ", " : "", q);
        if (k)
            exact += (prev + q) / 2;
        prev = q;
    }
    snprintf(head, sizeof head,
             "tables:\n  qt: {x: {unit: s, values: [%s]}, y: {unit: W, values: [%s]}}\n", xs, ys);
    check_account("sine", head,
                  "components:\n"
                  "  blk: {type: thermal_mass, C: \"10 kJ/K\", T0: \"300 K\"}\n"
                  "  h: {type: heat_source, node: blk, Q: {lookup: qt, x: time}}\n",
                  60, "h", "heat_in", exact, ACC_TOL_STEPS);
}

static void test_decay(void **state)
{
    (void)state;
    double C = 1e4, dT0 = 50, G = 100, tau = C / G, T = 300;
    check_account("decay", "",
                  "components:\n"
                  "  blk: {type: thermal_mass, C: \"10 kJ/K\", T0: \"350 K\"}\n"
                  "  amb: {type: fixed_temperature, T: \"300 K\"}\n"
                  "  g: {type: conductor, a: blk, b: amb, G: \"100 W/K\"}\n",
                  T, "amb", "heat_out", C * dT0 * (1 - exp(-T / tau)), ACC_TOL);
}

static void test_pump(void **state)
{
    (void)state;
    double R1 = 2, c1 = 1e8, eta = 0.8, w0 = 100, a = 2, T = 100;
    double exact = R1 * R1 / (c1 * eta) * (pow(w0 + a * T, 5) - pow(w0, 5)) / (5 * a);
    check_account("pump",
                  "media:\n  coolant: {kind: liquid, rho: \"1040 kg/m^3\", cp: \"3600 J/(kg*K)\"}\n",
                  "components:\n"
                  "  in: {type: boundary, medium: coolant, p: \"1 bar\", T: 300}\n"
                  "  r: {type: product, inputs: [time], k: \"2 rad/s^2\"}\n"
                  "  w: {type: sum, inputs: [\"100 rad/s\", r.y]}\n"
                  "  pump: {type: pump, from: in, to: v, speed: w.y, R1: 2, R3: 0, efficiency: 0.8}\n"
                  "  v: {type: volume, medium: coolant, V: \"1 L\", T0: 300}\n"
                  "  res: {type: resistance, from: v, to: out, c2: 0, c1: 1e8}\n"
                  "  out: {type: boundary, medium: coolant, p: \"1 bar\", T: 300}\n",
                  T, "pump", "work_in", exact, ACC_TOL_STEPS);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_ramp),  cmocka_unit_test(test_lag),  cmocka_unit_test(test_sine),
        cmocka_unit_test(test_decay), cmocka_unit_test(test_pump),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
