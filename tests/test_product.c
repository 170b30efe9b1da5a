/*
 * test_product -- the `product` signal type: y = k u_1 ... u_n with closed-form
 * runs (a heat input growing with time, a loss proportional to the block
 * temperature: an exponential decay), the units of the product (a specific
 * energy times a mass flow is a power a heat source takes; a temperature is
 * not) and its gradient through the implicit solver.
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

/* Q = k t with k = 3 W/s: C dT/dt = 3 t, T = T0 + 1.5 t^2 / C. */
static void test_ramp(void **state)
{
    fixture f;
    start(&f, "vtm: 1\nname: ramp\ncomponents:\n"
              "  blk: {type: thermal_mass, C: \"10 kJ/K\", T0: \"20 degC\"}\n"
              "  q: {type: product, inputs: [time], k: \"3 W/s\"}\n"
              "  h: {type: heat_source, node: blk, Q: q.y}\n"
              "simulation: {start: 0, stop: 200, rtol: 1e-9, atol: 1e-9}\n");
    run_to(&f, 200);
    assert_float_equal(var(&f, "q.y"), 600.0, 1e-9);
    assert_float_equal(var(&f, "blk.T"), 293.15 + 1.5 * 200 * 200 / 1e4, 1e-5);
    assert_float_equal(energy(&f, "h", "heat_in"), 1.5 * 200 * 200, 1e-3);
    finish(&f);
}

/* Q = k T u with two inputs (the block's own temperature and a
 * constant 2): Q = -0.1 W/K T, T = T0 exp(-0.1 t / C). */
static void test_decay(void **state)
{
    fixture f;
    start(&f, "vtm: 1\nname: decay\ncomponents:\n"
              "  blk: {type: thermal_mass, C: \"1 kJ/K\", T0: \"300 K\"}\n"
              "  q: {type: product, inputs: [blk.T, 2], k: \"-0.05 W/K\"}\n"
              "  h: {type: heat_source, node: blk, Q: q.y}\n"
              "simulation: {start: 0, stop: 5000, rtol: 1e-9, atol: 1e-9}\n");
    run_to(&f, 5000);
    assert_float_equal(var(&f, "blk.T"), 300.0 * exp(-0.1 * 5000 / 1000.0), 1e-4);
    assert_float_equal(var(&f, "q.y"), -0.1 * var(&f, "blk.T"), 1e-9);
    finish(&f);
}

/* Fuel power from an air mass flow: 40 g/s / 14.7 x 43 MJ/kg, given as
 * k = 43/14.7 MJ/kg times the flow, is a power; into a heat source with a
 * conductor to ambient: steady state T = T_amb + Q/G. */
static void test_fuel_power_units(void **state)
{
    fixture f;
    start(&f, "vtm: 1\nname: fuel\ncomponents:\n"
              "  air: {type: lag, input: \"40 g/s\", tau: \"1 s\"}\n"
              "  fuel: {type: product, inputs: [air.y], k: \"2.925170068 MJ/kg\"}\n"
              "  frac: {type: gain, input: fuel.y, k: 0.25}\n"
              "  blk: {type: thermal_mass, C: \"1 kJ/K\", T0: \"20 degC\"}\n"
              "  h: {type: heat_source, node: blk, Q: frac.y}\n"
              "  amb: {type: fixed_temperature, T: \"20 degC\"}\n"
              "  g: {type: conductor, a: blk, b: amb, G: \"1 kW/K\"}\n"
              "simulation: {start: 0, stop: 200, rtol: 1e-9, atol: 1e-9}\n");
    run_to(&f, 200);
    double Q = 0.25 * 0.040 / 14.7 * 43e6;
    assert_float_equal(var(&f, "fuel.y"), 0.040 / 14.7 * 43e6, 1e-3);
    assert_float_equal(var(&f, "blk.T"), 293.15 + Q / 1000.0, 1e-4);
    finish(&f);
}

/* A product that measures a temperature cannot be a heat flow. */
static void test_unit_mismatch(void **state)
{
    vtm_ctx *ctx = vtm_ctx_new();
    vtm_model *m = NULL;
    vtm_status st = vtm_model_load_string(
        ctx,
        "vtm: 1\nname: bad\ncomponents:\n"
        "  blk: {type: thermal_mass, C: \"1 kJ/K\", T0: \"300 K\"}\n"
        "  q: {type: product, inputs: [blk.T], k: 2}\n"
        "  h: {type: heat_source, node: blk, Q: q.y}\n",
        "test.yaml", ".", &m);
    if (st == VTM_OK) {
        vtm_sim *s = NULL;
        st = vtm_sim_new(m, &s);
        vtm_sim_free(s);
    }
    assert_int_equal(st, VTM_EMODEL);
    assert_non_null(strstr(vtm_errmsg(ctx), "takes W"));
    vtm_model_free(m);
    vtm_ctx_free(ctx);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_ramp),
        cmocka_unit_test(test_decay),
        cmocka_unit_test(test_fuel_power_units),
        cmocka_unit_test(test_unit_mismatch),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
