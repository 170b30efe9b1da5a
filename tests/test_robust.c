/*
 * test_robust -- core weaknesses the issue-7 plugins ran into, each against a
 * closed form or the message it must give: a state driven out of a
 * component's domain failing with that component's message rather than the
 * NaN terms the retries end on; algebraic loops checked per variable where a
 * type says which parameters each variable reads (tests/fixtures/split.c:
 * ya = 2 a, yb = 3 b, ysum = a + b), a loop among components alone accepted
 * and a true one still refused; two fans in parallel sharing a flow, and the
 * singular case (no flow dependence in either law) named as such.
 */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <cmocka.h>

#include "fixture.h"

/* A battery (plugins/ev) drained below SOC 0 at 20 kW: its state leaves
 * [0, 1] near 57 s, the retries end on states whose terms are NaN, and the
 * run used to fail with "its term of equation cell.charge is -nan". Now the
 * failure names the battery and its domain. */
static void test_domain_message_over_nan(void **state)
{
    vtm_ctx *ctx = vtm_ctx_new();
    vtm_model *m = NULL;
    vtm_sim *s = NULL;
    vtm_status st = vtm_model_load_string(
        ctx,
        "vtm: 1\nname: drain\nplugins: [ev]\n"
        "tables:\n"
        "  ocv: {x: {unit: \"1\", values: [0, 1]}, y: {unit: V, values: [3.0, 4.0]}}\n"
        "  r: {x: {unit: \"1\", values: [0, 1]}, y: {unit: mOhm, values: [2, 2]}}\n"
        "components:\n"
        "  cell: {type: battery, power: \"20 kW\", ocv: ocv, R: r, capacity: \"1 A*h\",\n"
        "         series: 100, parallel: 2, C: \"100 kJ/K\", SOC0: 0.5, T0: \"25 degC\"}\n"
        "simulation: {stop: 300}\n",
        "drain.yaml", ".", &m);
    if (st)
        print_error("%s\n", vtm_errmsg(ctx));
    assert_int_equal(st, VTM_OK);
    assert_int_equal(vtm_sim_new(m, &s), VTM_OK);
    st = vtm_sim_run(s, 300);
    assert_int_equal(st, VTM_ESOLVER);
    const char *msg = vtm_errmsg(ctx);
    if (!strstr(msg, "in component cell (battery): state of charge") || strstr(msg, "nan"))
        fail_msg("message: %s", msg);
    /* 0.5 of 2 x 1 A*h at I = 2P/(OCV + sqrt(OCV^2 - 4RP)), OCV falling from 350 V */
    assert_true(vtm_sim_time(s) > 50 && vtm_sim_time(s) < 60);
    vtm_sim_free(s);
    vtm_model_free(m);
    vtm_ctx_free(ctx);
}

/* A model with two fixture_split instances x and y; x.b and y.a as given. */
static vtm_status load_split(vtm_ctx *ctx, const char *xb, const char *ya, vtm_model **m)
{
    char text[2048];
    const char *dir = getenv("VTM_FIXTURE_DIR");
    snprintf(text, sizeof text,
             "vtm: 1\nname: sp\nplugins: [\"%s/split.so\"]\ncomponents:\n"
             "  x: {type: fixture_split, a: \"1 W\", b: %s}\n"
             "  y: {type: fixture_split, a: %s, b: \"5 W\"}\n"
             "  m: {type: thermal_mass, C: \"1 kJ/K\", T0: 300}\n"
             "  h: {type: heat_source, node: m, Q: x.yb}\n"
             "simulation: {stop: 10}\n",
             dir ? dir : "build/tests/fixtures", xb, ya);
    return vtm_model_load_string(ctx, text, "sp.yaml", ".", m);
}

/* x.b reads y.ya and y.a reads x.ya: x and y read each other, which the check
 * per component refused ("algebraic loop"), but x.yb <- y.ya <- x.ya <- a is
 * a chain: x.ya = 2, y.ya = 4, x.yb = 12 W heating 1 kJ/K for 10 s. Also x.b
 * from its own ya. */
static void test_loop_per_variable(void **state)
{
    const char *cases[2][2] = {{"y.ya", "x.ya"}, {"x.ya", "\"2 W\""}};
    const double want[2] = {12, 6};
    for (int k = 0; k < 2; k++) {
        fixture f = {vtm_ctx_new(), NULL, NULL};
        vtm_status st = load_split(f.ctx, cases[k][0], cases[k][1], &f.model);
        if (st == VTM_OK)
            st = vtm_sim_new(f.model, &f.sim);
        if (st)
            fail_msg("b: %s, a: %s: %s", cases[k][0], cases[k][1], vtm_errmsg(f.ctx));
        run_to(&f, 10);
        assert_float_equal(var(&f, "x.yb"), want[k], 1e-12);
        assert_float_equal(var(&f, "m.T"), 300 + want[k] * 10 / 1000, 1e-9);
        finish(&f);
    }
}

/* True loops stay refused, with the loop named: yb from itself, ysum (no
 * var_inputs: it reads every parameter) from itself, and x.yb <- y.ya <- x.yb;
 * a built-in (no var_inputs) as before. */
static void test_loop_still_refused(void **state)
{
    const char *cases[3][3] = {{"x.yb", "\"1 W\"", "algebraic loop: x.yb -> x.yb"},
                               {"x.ysum", "\"1 W\"", "algebraic loop: x.ysum -> x.ysum"},
                               {"y.ya", "x.yb", "algebraic loop: x.yb -> y.ya -> x.yb"}};
    for (int k = 0; k < 3; k++) {
        vtm_ctx *ctx = vtm_ctx_new();
        vtm_model *m = NULL;
        vtm_sim *s = NULL;
        vtm_status st = load_split(ctx, cases[k][0], cases[k][1], &m);
        if (st == VTM_OK)
            st = vtm_sim_new(m, &s);
        assert_int_equal(st, VTM_EMODEL);
        if (!strstr(vtm_errmsg(ctx), cases[k][2]) || !strstr(vtm_errmsg(ctx), "sp.yaml:5:3:"))
            fail_msg("want '%s', got: %s", cases[k][2], vtm_errmsg(ctx));
        vtm_sim_free(s);
        vtm_model_free(m);
        vtm_ctx_free(ctx);
    }
    vtm_ctx *ctx = vtm_ctx_new();
    vtm_model *m = NULL;
    vtm_sim *s = NULL;
    vtm_status st = vtm_model_load_string(
        ctx, "vtm: 1\nname: g\ncomponents:\n  g: {type: gain, input: g.y, k: 0.5}\n"
             "simulation: {stop: 1}\n", "g.yaml", ".", &m);
    if (st == VTM_OK)
        st = vtm_sim_new(m, &s);
    assert_int_equal(st, VTM_EMODEL);
    assert_non_null(strstr(vtm_errmsg(ctx), "algebraic loop: g.y -> g.y"));
    vtm_sim_free(s);
    vtm_model_free(m);
    vtm_ctx_free(ctx);
}

/* A gas boundary -> two identical fans in parallel -> an air volume -> a
 * resistance -> a boundary, at constant speed: they start and settle to
 * equal halves of the vent's flow, each on its law dp = R1 rho w^2 - R3 |q| m
 * (rho at the inlet, q = m / rho). */
#define FANS(R3)                                                                                  \
    "vtm: 1\nname: fans\nmedia:\n"                                                               \
    "  air: {kind: ideal_gas, molar_mass: \"28.97 g/mol\", cp: \"1005 J/(kg*K)\"}\n"                 \
    "components:\n"                                                                              \
    "  inlet: {type: boundary, medium: air, p: \"1 bar\", T: \"25 degC\"}\n"                       \
    "  fan1: {type: fan, from: inlet, to: box, speed: \"2000 rpm\", R1: 0.005, R2: 0, R3: " R3 "}\n" \
    "  fan2: {type: fan, from: inlet, to: box, speed: \"2000 rpm\", R1: 0.005, R2: 0, R3: " R3 "}\n" \
    "  box: {type: volume, medium: air, V: \"0.1 m^3\", T0: \"25 degC\", p0: \"1 bar\"}\n"          \
    "  vent: {type: resistance, from: box, to: outlet, c2: 20}\n"                                 \
    "  outlet: {type: boundary, medium: air, p: \"1 bar\", T: \"25 degC\"}\n"                       \
    "simulation: {stop: 10, rtol: 1e-7, atol: 1e-7}\n"

static void test_fans_in_parallel(void **state)
{
    fixture f;
    start(&f, FANS("20"));
    run_to(&f, 10);
    double m1 = var(&f, "fan1.m_flow"), m2 = var(&f, "fan2.m_flow"), mv = var(&f, "vent.m_flow");
    double rho = 1e5 / (8.314462618 / 28.97e-3 * 298.15), w = 2000 * 2 * M_PI / 60;
    assert_true(m1 > 0.1);
    assert_float_equal(m1, m2, 1e-7 * m1);
    assert_float_equal(m1 + m2, mv, 1e-5 * mv);
    double dp = var(&f, "box.p") - 1e5, q = m1 / rho;
    assert_float_equal(dp, 0.005 * rho * w * w - 20 * q * m1, 1e-5 * dp);
    finish(&f);
}

/* With R2 = R3 = 0 neither fan's pressure rise depends on its flow: the split
 * between them is undetermined (two ideal pressure sources in parallel), the
 * Jacobian singular. Before: "largest residual in fan1.momentum ... The linear
 * solver setup failed unrecoverably"; now the unknown is named. */
static void test_fans_singular(void **state)
{
    vtm_ctx *ctx = vtm_ctx_new();
    vtm_model *m = NULL;
    vtm_sim *s = NULL;
    assert_int_equal(vtm_model_load_string(ctx, FANS("0"), "fans.yaml", ".", &m), VTM_OK);
    vtm_status st = vtm_sim_new(m, &s);
    assert_int_equal(st, VTM_ESOLVER);
    const char *msg = vtm_errmsg(ctx);
    if (!strstr(msg, "the Jacobian is singular, nothing determines fan") || !strstr(msg, ".m_flow of fan"))
        fail_msg("message: %s", msg);
    vtm_sim_free(s);
    vtm_model_free(m);
    vtm_ctx_free(ctx);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_domain_message_over_nan),
        cmocka_unit_test(test_loop_per_variable),
        cmocka_unit_test(test_loop_still_refused),
        cmocka_unit_test(test_fans_in_parallel),
        cmocka_unit_test(test_fans_singular),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
