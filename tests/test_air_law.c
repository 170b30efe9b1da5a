/*
 * test_air_law -- the volume-mass pressure-drop law of seed 000 eq. 3,
 * dp = c |q| m^e (libvtm: dp = c_q q |m|^e, q = m / rho_upwind), on an
 * ideal gas: the flow between two boundaries against the closed form
 * m = (dp rho_up / c_q)^(1/(e+1)) in both directions (the upwind node's
 * density is the one used: the boundaries differ in temperature), the volume
 * flow m / rho_up, and the analytic Jacobian (with d/drho through the upwind
 * volume's p and T: at the run's state, per component at rtol 2e-5) and the
 * sensitivity to c_q against finite differences in both flow directions, on
 * a resistance and a heat exchanger's air side.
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
#include "internal.h"

#define R_AIR (8.314462618 / 0.02897) /* [J/(kg*K)] molar mass 28.97 g/mol */

/* Boundary a at p_a, 25 degC, to boundary b at p_b, 5 degC. */
static void between(const char *type, double p_a, double p_b, double cq, double e)
{
    int ram = !strcmp(type, "ram_air");
    char text[2048];
    snprintf(text, sizeof text,
             "vtm: 1\nname: q\nplugins: [ram_air]\n"
             "media:\n  air: {kind: ideal_gas, molar_mass: \"28.97 g/mol\", cp: \"1006 J/(kg*K)\"}\n"
             "components:\n"
             "  a: {type: boundary, medium: air, p: \"%.17g Pa\", T: \"25 degC\"}\n"
             "  b: {type: boundary, medium: air, p: \"%.17g Pa\", T: \"5 degC\"}\n"
             "  r: {type: %s, from: a, to: b, c_q: %.17g, e: %.17g%s}\n"
             "simulation: {stop: 1, rtol: 1e-10, atol: 1e-12}\n",
             p_a, p_b, type, cq, e, ram ? ", speed: 0, CD: 0.5" : "");
    fixture f;
    start(&f, text);
    run_to(&f, 1);
    double dp = p_a - p_b, rho = dp >= 0 ? p_a / (R_AIR * 298.15) : p_b / (R_AIR * 278.15);
    double m = copysign(pow(fabs(dp) * rho / cq, 1 / (e + 1)), dp);
    double got = var(&f, "r.m_flow");
    /* the law is regularised below d = 30 g/s (law.c): dp is high by
     * (1 + (d/m)^2)^(e/2) - 1, the flow low by less than (d/m)^2 */
    double tol = pow(0.03 / m, 2);
    assert_true(fabs(got - m) < tol * fabs(m));
    assert_true(fabs(got - m) > 0.05 * tol * fabs(m)); /* and it is that, not 0 */
    if (!ram) {
        assert_true(fabs(var(&f, "r.V_flow") - got / rho) < 1e-9 * fabs(m / rho));
        assert_float_equal(var(&f, "r.dp"), dp, 1e-9);
    }
    /* against the power law with the density folded into c at 1.0 kg/m^3
     * (what a model without c_q did): the flow differs by rho^(1/(e+1)) */
    double m1 = copysign(pow(fabs(dp) / cq, 1 / (e + 1)), dp);
    assert_true(fabs(got / m1 - pow(rho, 1 / (e + 1))) < 2 * tol);
    finish(&f);
}

static void test_closed_form(void **state)
{
    static const char *const types[] = {"resistance", "ram_air"}; /* ram_air at rest */
    for (int k = 0; k < 2; k++) {
        between(types[k], 101525, 101325, 80, 1);   /* 200 Pa forward, e = 1: |q| m */
        between(types[k], 101325, 101625, 80, 1);   /* 300 Pa reversed: b upwind */
        between(types[k], 82573, 82373, 5.42, 1.8); /* the truck CAC's law at 1712 m */
        between(types[k], 82373, 82673, 5.42, 1.8);
    }
}

/* The law in a circuit: a fan-less air path boundary -> ram_air intake (at
 * 5 m/s: 6 Pa of ram) -> volume -> resistance
 * -> volume -> heat exchanger cold side -> boundary, pushed forward by an
 * inlet pressure rising 25 Pa/s from the outlet's (the ram the same way:
 * reversed, the vehicle backs at 5 m/s) (a start at rest: at m = 0
 * the law's slope is ~0, so a step in pressure has no consistent start),
 * then (second model) falling; the coolant side
 * between two boundaries. vtm_model_check_jacobian compares the analytic
 * Jacobian with central differences at forward and reversed flows and
 * perturbed states, and the sensitivity of dF to c_q. */
static const char *const path =
    "vtm: 1\nname: jac_air_law\nplugins: [ram_air]\n"
    "media:\n"
    "  air: {kind: ideal_gas, molar_mass: \"28.97 g/mol\", cp: \"1006 J/(kg*K)\"}\n"
    "  coolant: {kind: liquid, rho: \"1040 kg/m^3\", cp: \"3600 J/(kg*K)\"}\n"
    "components:\n"
    "  rise: {type: product, inputs: [time], k: \"%s Pa/s\"}\n"
    "  p_in: {type: sum, inputs: [rise.y, \"82373 Pa\"]}\n"
    "  inlet: {type: boundary, medium: air, p: p_in.y, T: \"25 degC\"}\n"
    "  grille: {type: ram_air, from: inlet, to: front, speed: \"%s m/s\", CD: 0.5, c_q: 1.51, e: 1.8}\n"
    "  front: {type: volume, medium: air, V: \"0.05 m^3\", p0: \"82373 Pa\", T0: \"30 degC\"}\n"
    "  core: {type: resistance, from: front, to: mid, c_q: 5.42, e: 1.8}\n"
    "  mid: {type: volume, medium: air, V: \"0.03 m^3\", p0: \"82373 Pa\", T0: \"35 degC\"}\n"
    "  hin: {type: boundary, medium: coolant, p: \"1.6 bar\", T: \"90 degC\"}\n"
    "  hout: {type: boundary, medium: coolant, p: \"1.5 bar\", T: \"85 degC\"}\n"
    "  radiator:\n"
    "    type: heat_exchanger\n"
    "    hot: {from: hin, to: hout, c2: 5.0e9}\n"
    "    cold: {from: mid, to: outlet, c_q: 6.63, e: 1.8}\n"
    "    Gc: \"1.5 kW/K\"\n"
    "  outlet: {type: boundary, medium: air, p: \"82373 Pa\", T: \"20 degC\"}\n"
    "simulation: {stop: 20, rtol: 1e-8, atol: 1e-8}\n";

static void check_path(const char *rate, double sign)
{
    char text[4096];
    snprintf(text, sizeof text, path, rate, sign > 0 ? "5" : "-5");
    fixture f;
    start(&f, text);
    run_to(&f, 20);
    double m = var(&f, "core.m_flow");
    assert_true(sign * m > 0.5); /* the flow goes the way the pressures push */
    /* in series: the same mass flow through the three laws (quasi-steady: the
     * volumes' mass changes by V/(R T) dp/dt ~ 2e-5 kg/s) */
    assert_true(fabs(var(&f, "grille.m_flow") - m) < 1e-4 * fabs(m));
    assert_true(fabs(var(&f, "radiator.cold.m_flow") - m) < 1e-4 * fabs(m));
    /* the drop over the core is its law at the upwind volume's density */
    const char *up = m > 0 ? "front" : "mid";
    char name[32];
    snprintf(name, sizeof name, "%s.p", up);
    double p_up = var(&f, name);
    snprintf(name, sizeof name, "%s.T", up);
    double rho = p_up / (R_AIR * var(&f, name));
    double d = 0.03; /* the regularisation width, law.c */
    double law = 5.42 * m * pow(m * m + d * d, 0.9) / rho;
    assert_true(fabs(var(&f, "core.dp") - law) < 1e-6 * fabs(law));
    /* at the run's state (a few kg/s, where d/drho through the upwind
     * volume's p and T is a visible part of each row) */
    vtm_sim *sm = f.sim;
    int checked = 0;
    for (int i = 0; i < sm->ncomps; i++) {
        const char *type = sm->comps[i].type->name;
        if (strcmp(type, "resistance") && strcmp(type, "heat_exchanger") && strcmp(type, "ram_air"))
            continue;
        vtm__jacbad worst[8];
        int bad = vtm__jaccheck(sm, i, 20, vtm__sim_y(sm), vtm__sim_yp(sm), 2e-5, worst, 8, NULL);
        for (int k = 0; k < bad && k < 8; k++)
            printf("d(%s)/d(%s): analytic %.10g, finite difference %.10g\n", sm->ename[worst[k].eq],
                   sm->uname[worst[k].unknown], worst[k].analytic, worst[k].fd);
        assert_int_equal(bad, 0);
        checked++;
    }
    assert_int_equal(checked, 3);
    /* rtol 1e-3: the checker's perturbed states put the flows near 0, inside
     * the 30 g/s regularised zone, where the central difference's truncation
     * against the curvature of m (m^2 + d^2)^(e/2) reaches 3e-4 (a wrong
     * entry is off by O(1): e.g. a missing d/drho term by dp/rho) */
    int mismatches = -1;
    assert_int_equal(vtm_model_check_jacobian(f.model, 1e-3, stdout, &mismatches), VTM_OK);
    assert_int_equal(mismatches, 0);
    finish(&f);
}

static void test_jacobian_both_ways(void **state)
{
    check_path("25", 1);   /* 500 Pa forward at t = 20 s */
    check_path("-25", -1); /* reversed */
}

static vtm_status load_error(const char *law, char *msg, size_t size)
{
    char text[1024];
    snprintf(text, sizeof text,
             "vtm: 1\nname: q\n"
             "media:\n  air: {kind: ideal_gas, molar_mass: \"28.97 g/mol\", cp: \"1006 J/(kg*K)\"}\n"
             "components:\n"
             "  a: {type: boundary, medium: air, p: \"101425 Pa\", T: \"25 degC\"}\n"
             "  b: {type: boundary, medium: air, p: \"101325 Pa\", T: \"25 degC\"}\n"
             "  r: {type: resistance, from: a, to: b, %s}\n"
             "simulation: {stop: 1}\n",
             law);
    vtm_ctx *ctx = vtm_ctx_new();
    vtm_model *m = NULL;
    vtm_status st = vtm_model_load_string(ctx, text, "test.yaml", ".", &m);
    if (!st) {
        vtm_sim *s = NULL;
        st = vtm_sim_new(m, &s);
        vtm_sim_free(s);
    }
    snprintf(msg, size, "%s", vtm_errmsg(ctx));
    vtm_model_free(m);
    vtm_ctx_free(ctx);
    return st;
}

static void test_errors(void **state)
{
    char msg[1024];
    assert_int_equal(load_error("c_q: 5", msg, sizeof msg), VTM_EMODEL);
    assert_non_null(strstr(msg, "c_q needs its exponent e"));
    assert_int_equal(load_error("c_q: 5, c: 5, e: 2", msg, sizeof msg), VTM_EMODEL);
    assert_non_null(strstr(msg, "give one law"));
    assert_int_equal(load_error("c_q: 5, c2: 1e3", msg, sizeof msg), VTM_EMODEL);
    assert_non_null(strstr(msg, "give one law"));
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_closed_form),
        cmocka_unit_test(test_jacobian_both_ways),
        cmocka_unit_test(test_errors),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
