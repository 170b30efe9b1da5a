/*
 * test_blocks -- the signal blocks of issue 7 against closed forms:
 * quotient (y = k u1 / u2: a heat input falling as 1/t, its units, u2 = 0
 * reported invalid with the component's name); clamp (a ramp held at both
 * limits: the heat it delivers); dead_band (a ramp through the band from
 * below to above); select (a heat input picked by time); rate_limiter (a
 * step followed at the rate, against the smoothed form's closed solution, and
 * a rate that is not the input's unit per second); select with hysteresis (a
 * two-level heater cycling through its band).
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

/* Q = k u1 / u2 = 2 kJ * 1 / (t + 10 s): C dT/dt = 2000 / (t + 10),
 * T = T0 + 2000 ln((t + 10) / 10) / C. */
static void test_quotient_ramp(void **state)
{
    fixture f;
    start(&f, "vtm: 1\nname: q\ncomponents:\n"
              "  blk: {type: thermal_mass, C: \"1 kJ/K\", T0: \"300 K\"}\n"
              "  den: {type: sum, inputs: [time, \"10 s\"]}\n"
              "  q: {type: quotient, u1: 1, u2: den.y, k: \"2 kJ\"}\n"
              "  h: {type: heat_source, node: blk, Q: q.y}\n"
              "simulation: {start: 0, stop: 90, rtol: 1e-9, atol: 1e-9}\n");
    run_to(&f, 90);
    assert_float_equal(var(&f, "q.y"), 20.0, 1e-9);
    assert_float_equal(var(&f, "blk.T"), 300.0 + 2.0 * log(10.0), 1e-5);
    finish(&f);
}

/* Q = k T / T_ref with T_ref = 300 K (units cancel: k carries the W):
 * Q = -3 W * T / 300 K = -0.01 W/K T, T = T0 exp(-0.01 t / C). */
static void test_quotient_decay(void **state)
{
    fixture f;
    start(&f, "vtm: 1\nname: qd\ncomponents:\n"
              "  blk: {type: thermal_mass, C: \"100 J/K\", T0: \"300 K\"}\n"
              "  q: {type: quotient, u1: blk.T, u2: \"300 K\", k: \"-3 W\"}\n"
              "  h: {type: heat_source, node: blk, Q: q.y}\n"
              "simulation: {start: 0, stop: 5000, rtol: 1e-9, atol: 1e-9}\n");
    run_to(&f, 5000);
    assert_float_equal(var(&f, "blk.T"), 300.0 * exp(-0.01 * 5000 / 100.0), 1e-4);
    assert_float_equal(var(&f, "q.y"), -0.01 * var(&f, "blk.T"), 1e-9);
    finish(&f);
}

/* A power over a temperature is a conductance, not a power. */
static void test_quotient_unit_mismatch(void **state)
{
    char msg[512];
    vtm_status st = build_status(
        "vtm: 1\nname: bad\ncomponents:\n"
        "  blk: {type: thermal_mass, C: \"1 kJ/K\", T0: \"300 K\"}\n"
        "  q: {type: quotient, u1: \"5 W\", u2: blk.T}\n"
        "  h: {type: heat_source, node: blk, Q: q.y}\n",
        msg, sizeof msg);
    assert_int_equal(st, VTM_EMODEL);
    assert_non_null(strstr(msg, "takes W"));
}

/* A gain's y is in k's unit times the input's: Q = k T with k = -0.01 W/K is a
 * power (before, y was reported in the input's K and the heat input refused it),
 * T = T0 exp(-0.01 t / C); a gain whose k leaves a conductance stays refused. */
static void test_gain_unit(void **state)
{
    fixture f;
    start(&f, "vtm: 1\nname: gd\ncomponents:\n"
              "  blk: {type: thermal_mass, C: \"100 J/K\", T0: \"300 K\"}\n"
              "  g: {type: gain, input: blk.T, k: \"-0.01 W/K\"}\n"
              "  h: {type: heat_source, node: blk, Q: g.y}\n"
              "simulation: {start: 0, stop: 5000, rtol: 1e-9, atol: 1e-9}\n");
    run_to(&f, 5000);
    assert_float_equal(var(&f, "blk.T"), 300.0 * exp(-0.01 * 5000 / 100.0), 1e-4);
    assert_float_equal(var(&f, "g.y"), -0.01 * var(&f, "blk.T"), 1e-9);
    finish(&f);
    char msg[512];
    vtm_status st = build_status(
        "vtm: 1\nname: bad\ncomponents:\n"
        "  blk: {type: thermal_mass, C: \"1 kJ/K\", T0: \"300 K\"}\n"
        "  g: {type: gain, input: \"5 W\", k: \"1 1/K\"}\n"
        "  h: {type: heat_source, node: blk, Q: g.y}\n",
        msg, sizeof msg);
    assert_int_equal(st, VTM_EMODEL);
    assert_non_null(strstr(msg, "takes W"));
}

/* u2 reaches 0 at t = 5 s: the run fails there, naming the component. */
static void test_quotient_zero(void **state)
{
    vtm_ctx *ctx = vtm_ctx_new();
    vtm_model *m = NULL;
    vtm_sim *s = NULL;
    vtm_status st = vtm_model_load_string(
        ctx,
        "vtm: 1\nname: z\ncomponents:\n"
        "  blk: {type: thermal_mass, C: \"1 kJ/K\", T0: \"300 K\"}\n"
        "  ng: {type: gain, input: time, k: -1}\n"
        "  den: {type: sum, inputs: [\"5 s\", ng.y]}\n"
        "  q: {type: quotient, u1: \"1 J\", u2: den.y}\n"
        "  h: {type: heat_source, node: blk, Q: q.y}\n"
        "simulation: {start: 0, stop: 10}\n",
        "z.yaml", ".", &m);
    if (st)
        print_error("%s\n", vtm_errmsg(ctx));
    assert_int_equal(st, VTM_OK);
    assert_int_equal(vtm_sim_new(m, &s), VTM_OK);
    st = vtm_sim_run(s, 10.0);
    assert_int_not_equal(st, VTM_OK);
    assert_non_null(strstr(vtm_errmsg(ctx), "q"));
    assert_non_null(strstr(vtm_errmsg(ctx), "u2 = 0"));
    vtm_sim_free(s);
    vtm_model_free(m);
    vtm_ctx_free(ctx);
}

/* Q = clamp(10 W/s t, 100 W, 300 W): 100 W to t = 10 s, 10 t to 30 s, then
 * 300 W; energy to 50 s: 1000 + 5 (30^2 - 10^2) + 6000 = 11000 J. */
static void test_clamp_ramp(void **state)
{
    fixture f;
    start(&f, "vtm: 1\nname: c\ncomponents:\n"
              "  blk: {type: thermal_mass, C: \"1 kJ/K\", T0: \"300 K\"}\n"
              "  r: {type: product, inputs: [time], k: \"10 W/s\"}\n"
              "  q: {type: clamp, input: r.y, limits: [\"100 W\", \"300 W\"]}\n"
              "  h: {type: heat_source, node: blk, Q: q.y}\n"
              "simulation: {start: 0, stop: 50, rtol: 1e-9, atol: 1e-9}\n");
    run_to(&f, 5);
    assert_float_equal(var(&f, "q.y"), 100.0, 1e-12);
    run_to(&f, 20);
    assert_float_equal(var(&f, "q.y"), 200.0, 1e-9);
    assert_float_equal(var(&f, "blk.T"), 300.0 + (1000.0 + 5.0 * (400 - 100)) / 1000.0, 1e-6);
    run_to(&f, 50);
    assert_float_equal(var(&f, "q.y"), 300.0, 1e-12);
    assert_float_equal(var(&f, "blk.T"), 311.0, 1e-6);
    assert_float_equal(energy(&f, "h", "heat_in"), 11000.0, 1e-3);
    finish(&f);
}

/* Limits in kelvin for an input that is a power. */
static void test_clamp_unit_mismatch(void **state)
{
    char msg[512];
    vtm_status st = build_status(
        "vtm: 1\nname: bad\ncomponents:\n"
        "  blk: {type: thermal_mass, C: \"1 kJ/K\", T0: \"300 K\"}\n"
        "  q: {type: clamp, input: \"5 W\", limits: [\"0 K\", \"10 K\"]}\n"
        "  h: {type: heat_source, node: blk, Q: q.y}\n",
        msg, sizeof msg);
    assert_int_equal(st, VTM_EMODEL);
    assert_non_null(strstr(msg, "clamp"));
}

/* u = 10 W/s t - 200 W through the band [-100 W, 100 W]: y = 10 t - 100 to
 * t = 10 s, 0 to 30 s, 10 t - 300 after; energy to 50 s:
 * (500 - 1000) + (5 (50^2 - 30^2) - 300 * 20) = 1500 J. */
static void test_dead_band_ramp(void **state)
{
    fixture f;
    start(&f, "vtm: 1\nname: d\ncomponents:\n"
              "  blk: {type: thermal_mass, C: \"1 kJ/K\", T0: \"300 K\"}\n"
              "  r: {type: product, inputs: [time], k: \"10 W/s\"}\n"
              "  u: {type: sum, inputs: [r.y, \"-200 W\"]}\n"
              "  q: {type: dead_band, input: u.y, limits: [\"-100 W\", \"100 W\"]}\n"
              "  h: {type: heat_source, node: blk, Q: q.y}\n"
              "simulation: {start: 0, stop: 50, rtol: 1e-9, atol: 1e-9}\n");
    run_to(&f, 5);
    assert_float_equal(var(&f, "q.y"), -50.0, 1e-9);
    run_to(&f, 20);
    assert_float_equal(var(&f, "q.y"), 0.0, 1e-12);
    assert_float_equal(var(&f, "blk.T"), 300.0 - 0.5, 1e-6);
    run_to(&f, 50);
    assert_float_equal(var(&f, "q.y"), 200.0, 1e-9);
    assert_float_equal(var(&f, "blk.T"), 301.5, 1e-6);
    assert_float_equal(energy(&f, "h", "heat_in"), 1500.0, 1e-3);
    finish(&f);
}

/* A band in kelvin for an input that is a power. */
static void test_dead_band_unit_mismatch(void **state)
{
    char msg[512];
    vtm_status st = build_status(
        "vtm: 1\nname: bad\ncomponents:\n"
        "  blk: {type: thermal_mass, C: \"1 kJ/K\", T0: \"300 K\"}\n"
        "  q: {type: dead_band, input: \"5 W\", limits: [\"0 K\", \"10 K\"]}\n"
        "  h: {type: heat_source, node: blk, Q: q.y}\n",
        msg, sizeof msg);
    assert_int_equal(st, VTM_EMODEL);
    assert_non_null(strstr(msg, "dead_band"));
}

/* Q = 300 W while t > 10 s, else 100 W: T(30 s) = 300 K + (1000 + 6000) J / C. */
static void test_select_time(void **state)
{
    fixture f;
    start(&f, "vtm: 1\nname: s\ncomponents:\n"
              "  blk: {type: thermal_mass, C: \"1 kJ/K\", T0: \"300 K\"}\n"
              "  q: {type: select, condition: time, threshold: \"10 s\", a: \"300 W\", b: \"100 W\"}\n"
              "  h: {type: heat_source, node: blk, Q: q.y}\n"
              "simulation: {start: 0, stop: 30, rtol: 1e-9, atol: 1e-9}\n");
    run_to(&f, 9.5);
    assert_float_equal(var(&f, "q.y"), 100.0, 1e-12);
    run_to(&f, 30);
    assert_float_equal(var(&f, "q.y"), 300.0, 1e-12);
    assert_float_equal(var(&f, "blk.T"), 307.0, 1e-6);
    assert_float_equal(energy(&f, "h", "heat_in"), 7000.0, 1e-3);
    finish(&f);
}

/* The two choices measure different things. */
static void test_select_unit_mismatch(void **state)
{
    char msg[512];
    vtm_status st = build_status(
        "vtm: 1\nname: bad\ncomponents:\n"
        "  blk: {type: thermal_mass, C: \"1 kJ/K\", T0: \"300 K\"}\n"
        "  q: {type: select, condition: time, a: \"5 W\", b: blk.T}\n"
        "  h: {type: heat_source, node: blk, Q: q.y}\n",
        msg, sizeof msg);
    assert_int_equal(st, VTM_EMODEL);
    assert_non_null(strstr(msg, "select"));
}

/* y' = r tanh(e / (r tau)), e = u - y, u = 100 W constant, y0 = 0, r = 10 W/s,
 * tau = 0.5 s: sinh(e / (r tau)) = sinh(20) exp(-t / tau). At 5 s y is near
 * the ramp r t = 50 W, and never above it. */
static void test_rate_limiter_step(void **state)
{
    fixture f;
    start(&f, "vtm: 1\nname: r\ncomponents:\n"
              "  blk: {type: thermal_mass, C: \"1 kJ/K\", T0: \"300 K\"}\n"
              "  q: {type: rate_limiter, input: \"100 W\", rate: \"10 W/s\", tau: \"0.5 s\", y0: \"0 W\"}\n"
              "  h: {type: heat_source, node: blk, Q: q.y}\n"
              "simulation: {start: 0, stop: 14, rtol: 1e-10, atol: 1e-10}\n");
    const double ts[] = {1, 5, 9.5, 11, 14};
    for (int i = 0; i < 5; i++) {
        run_to(&f, ts[i]);
        double e = 5.0 * asinh(sinh(20.0) * exp(-ts[i] / 0.5));
        assert_float_equal(var(&f, "q.y"), 100.0 - e, 1e-5);
        assert_true(var(&f, "q.y") <= 10.0 * ts[i] + 1e-9);
    }
    assert_float_equal(var(&f, "q.y"), 100.0, 1e-3);
    finish(&f);
}

/* Its output measures what its input does: a power is not a temperature. */
static void test_rate_limiter_unit_mismatch(void **state)
{
    char msg[512];
    vtm_status st = build_status(
        "vtm: 1\nname: bad\ncomponents:\n"
        "  blk: {type: thermal_mass, C: \"1 kJ/K\", T0: \"300 K\"}\n"
        "  q: {type: rate_limiter, input: blk.T, rate: \"1 K/s\"}\n"
        "  h: {type: heat_source, node: blk, Q: q.y}\n",
        msg, sizeof msg);
    assert_int_equal(st, VTM_EMODEL);
    assert_non_null(strstr(msg, "takes W"));
}

/* A rate in W/s for an input that is a temperature: the rate must be the
 * input's unit per second. */
static void test_rate_limiter_rate_unit(void **state)
{
    char msg[512];
    vtm_status st = build_status(
        "vtm: 1\nname: bad\ncomponents:\n"
        "  blk: {type: thermal_mass, C: \"1 kJ/K\", T0: \"300 K\"}\n"
        "  q: {type: rate_limiter, input: blk.T, rate: \"10 W/s\"}\n"
        "  k: {type: product, inputs: [q.y], k: \"1 W/K\"}\n"
        "  h: {type: heat_source, node: blk, Q: k.y}\n",
        msg, sizeof msg);
    assert_int_equal(st, VTM_EMODEL);
    assert_non_null(strstr(msg, "its rate is in"));
    /* K/min is a temperature per time: accepted */
    st = build_status(
        "vtm: 1\nname: ok\ncomponents:\n"
        "  blk: {type: thermal_mass, C: \"1 kJ/K\", T0: \"300 K\"}\n"
        "  q: {type: rate_limiter, input: blk.T, rate: \"10 K/min\"}\n"
        "  k: {type: product, inputs: [q.y], k: \"1 W/K\"}\n"
        "  h: {type: heat_source, node: blk, Q: k.y}\n",
        msg, sizeof msg);
    assert_int_equal(st, VTM_OK);
}

/* Heater 200 W while T <= 310 K, cooler -100 W once above, back to heating
 * only below 305 K (hysteresis 5 K), C = 1 kJ/K from 300 K: up at 0.2 K/s to
 * 310 K (t = 50 s), down at 0.1 K/s to 305 K (t = 100 s), up to 310 K
 * (t = 125 s), down again: a cycle of 75 s (without the band it chatters). */
static void test_select_hysteresis(void **state)
{
    fixture f;
    start(&f, "vtm: 1\nname: sh\ncomponents:\n"
              "  blk: {type: thermal_mass, C: \"1 kJ/K\", T0: \"300 K\"}\n"
              "  q: {type: select, condition: blk.T, threshold: \"310 K\", hysteresis: \"5 K\", "
              "a: \"-100 W\", b: \"200 W\"}\n"
              "  h: {type: heat_source, node: blk, Q: q.y}\n"
              "simulation: {start: 0, stop: 300, rtol: 1e-9, atol: 1e-9}\n");
    const double ts[] = {40, 75, 110, 140, 215};
    const double Ts[] = {308, 307.5, 307, 308.5, 308.5};
    for (int i = 0; i < 5; i++) {
        run_to(&f, ts[i]);
        assert_true(fabs(var(&f, "blk.T") - Ts[i]) < 1e-6);
    }
    run_to(&f, 300);
    assert_true(fabs(var(&f, "q.y") + 100) < 1e-12); /* cooling again from 275 s */
    assert_true(fabs(var(&f, "blk.T") - 307.5) < 1e-6);
    finish(&f);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_quotient_ramp),
        cmocka_unit_test(test_quotient_decay),
        cmocka_unit_test(test_quotient_unit_mismatch),
        cmocka_unit_test(test_quotient_zero),
        cmocka_unit_test(test_gain_unit),
        cmocka_unit_test(test_clamp_ramp),
        cmocka_unit_test(test_clamp_unit_mismatch),
        cmocka_unit_test(test_dead_band_ramp),
        cmocka_unit_test(test_dead_band_unit_mismatch),
        cmocka_unit_test(test_select_time),
        cmocka_unit_test(test_select_unit_mismatch),
        cmocka_unit_test(test_rate_limiter_step),
        cmocka_unit_test(test_rate_limiter_unit_mismatch),
        cmocka_unit_test(test_rate_limiter_rate_unit),
        cmocka_unit_test(test_select_hysteresis),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
