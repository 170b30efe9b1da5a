/*
 * test_aux -- the auxiliary parts of issue 7 against closed forms: the
 * thermostat with hysteresis (heated into its band and cooled back out: the
 * opening against the lag of the heating curve, the value it is held at, and
 * the lag of the cooling curve).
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

/* Load and build `text`; the status, with the message in `msg`. */
static vtm_status build_status(const char *text, char *msg, size_t size)
{
    vtm_ctx *ctx = vtm_ctx_new();
    vtm_model *m = NULL;
    vtm_status st = vtm_model_load_string(ctx, text, "test.yaml", ".", &m);
    if (st == VTM_OK) {
        vtm_sim *s = NULL;
        st = vtm_sim_new(m, &s);
        vtm_sim_free(s);
    }
    snprintf(msg, size, "%s", vtm_errmsg(ctx));
    vtm_model_free(m);
    vtm_ctx_free(ctx);
    return st;
}

/* ---- thermostat with hysteresis ------------------------------------------------ */

/* The sensed temperature rises at 0.1 K/s from 70 degC to 86 degC (t = 160 s)
 * and falls back at 0.1 K/s; T_open 80 degC, T_full 90 degC (D = 10 K),
 * H = 4 K, tau = 2 s. A lag of a target r0 + b (t - t1) from x1 at t1 is
 * x = r - b tau + (x1 - r0 + b tau) exp(-(t - t1)/tau). Heating (t > 100 s):
 * x = 0.01 (u - tau (1 - exp(-u/tau))), u = t - 100. After the reversal the
 * target s_h = 0.6 - 0.01 (t - 160) comes down to meet x where x' = 0, at
 * t = 160 + tau ln 2: x is held at 0.6 - 0.01 tau ln 2 = 0.58614 until the
 * cooling curve s_c = 1 - 0.01 (t - 160) (T + H) falls to it, at
 * t_c = 160 + 100 (1 - x_hold), then x = s_c + 0.01 tau (1 - exp(-(t - t_c)/tau))
 * to 260 s (s_c = 0: T = 76 degC = T_open - H), then it decays to 0. The element
 * without hysteresis beside it: the same opening while heating, and never held. */
static const char *hyst_model =
    "vtm: 1\nname: th\n"
    "tables:\n"
    "  ramp: {x: {unit: s, values: [0, 160, 320]}, y: {unit: degC, values: [70, 86, 70]}}\n"
    "components:\n"
    "  sensed: {type: fixed_temperature, T: {lookup: ramp, x: time}}\n"
    "  th: {type: thermostat, sensor: sensed, T_open: \"80 degC\", T_full: \"90 degC\", "
    "tau: \"2 s\", hysteresis: \"4 K\"}\n"
    "  plain: {type: thermostat, sensor: sensed, T_open: \"80 degC\", T_full: \"90 degC\", "
    "tau: \"2 s\"}\n"
    "simulation: {start: 0, stop: 320, rtol: 1e-10, atol: 1e-10}\n";

static void test_thermostat_hysteresis(void **state)
{
    fixture f;
    start(&f, hyst_model);
    const double tau = 2, xh = 0.6 - 0.01 * tau * log(2.0), tc = 160 + 100 * (1 - xh);
    run_to(&f, 99);
    assert_float_equal(var(&f, "th.opening"), 0.0, 1e-12);
    run_to(&f, 150);
    double u = 50, heat = 0.01 * (u - tau * (1 - exp(-u / tau)));
    assert_float_equal(var(&f, "th.opening"), heat, 1e-6);
    assert_float_equal(var(&f, "plain.opening"), heat, 1e-6);
    run_to(&f, 190); /* held; the plain one closes along the heating curve */
    assert_float_equal(var(&f, "th.opening"), xh, 1e-6);
    assert_float_equal(var(&f, "th.closing"), 1 - xh, 1e-6);
    assert_true(var(&f, "plain.opening") < xh - 0.25);
    run_to(&f, 200);
    assert_float_equal(var(&f, "th.opening"), xh, 1e-6);
    const double ts[] = {210, 230, 255};
    for (int i = 0; i < 3; i++) {
        run_to(&f, ts[i]);
        double sc = 1 - 0.01 * (ts[i] - 160);
        double x = sc + 0.01 * tau * (1 - exp(-(ts[i] - tc) / tau));
        assert_float_equal(var(&f, "th.opening"), x, 1e-6);
    }
    run_to(&f, 270);
    double x260 = 0.01 * tau * (1 - exp(-(260 - tc) / tau));
    assert_float_equal(var(&f, "th.opening"), x260 * exp(-10 / tau), 1e-6);
    finish(&f);
}

/* The hysteresis is a temperature difference, below 100 K: "4 degC" is an
 * absolute temperature (277.15 K) and refused. */
static void test_thermostat_hysteresis_domain(void **state)
{
    char msg[512];
    vtm_status st = build_status(
        "vtm: 1\nname: bad\ncomponents:\n"
        "  blk: {type: thermal_mass, C: \"1 kJ/K\", T0: \"300 K\"}\n"
        "  th: {type: thermostat, sensor: blk, T_open: \"80 degC\", T_full: \"90 degC\", "
        "tau: \"2 s\", hysteresis: \"4 degC\"}\n",
        msg, sizeof msg);
    assert_int_equal(st, VTM_EMODEL);
    assert_non_null(strstr(msg, "hysteresis"));
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_thermostat_hysteresis),
        cmocka_unit_test(test_thermostat_hysteresis_domain),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
