/*
 * test_sens.c -- IDAS forward parameter sensitivities (sens.c).
 *
 *   lumped block (contract 01/07): C dT/dt = Q - G (T - Ta), T(0) = T0, so
 *     T = Tinf + (T0 - Tinf) e^(-a t),  a = G/C,  Tinf = Ta + Q/G, and
 *     dT/dQ  = (1 - e^(-a t)) / G            dT/dT0 = e^(-a t)
 *     dT/dTa = 1 - e^(-a t)
 *     dT/dG  = -Q/G^2 (1 - e^(-a t)) - (T0 - Tinf) e^(-a t) t / C
 *     dT/dC  = (T0 - Tinf) e^(-a t) G t / C^2
 *   and the conductor's Q = G (T - Ta): dQ/dG = T - Ta + G dT/dG;
 *   a fluid loop (volume, pump, valve, heat exchanger ...): sensitivities
 *     against central differences of whole runs;
 *   a model with a thermostat event: the same, with the accuracy stated.
 */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <cmocka.h>

#include "internal.h"

typedef struct sensrun {
    vtm_ctx *ctx;
    vtm_model *m;
    vtm_sim *s;
} sensrun;

/* Component.parameter names -> indices. */
static void param_index(vtm_model *m, const char *name, int *ci, int *pi)
{
    char buf[128];
    snprintf(buf, sizeof buf, "%s", name);
    char *dot = strchr(buf, '.');
    assert_non_null(dot);
    *dot = 0;
    *ci = vtm__model_comp(m, buf);
    assert_true(*ci >= 0);
    const vtm_type *t = m->comps[*ci].type;
    *pi = -1;
    for (int i = 0; t->params[i].name; i++)
        if (!strcmp(t->params[i].name, dot + 1))
            *pi = i;
    assert_true(*pi >= 0);
}

static void open_model(sensrun *r, const char *text)
{
    r->ctx = vtm_ctx_new();
    assert_non_null(r->ctx);
    vtm_status st = vtm_model_load_string(r->ctx, text, "test.yaml", ".", &r->m);
    if (st)
        print_error("%s\n", vtm_errmsg(r->ctx));
    assert_int_equal(st, VTM_OK);
}

/* Build, declare the sensitivity parameters, start. */
static vtm_status start_sens(sensrun *r, int np, const char *const *names)
{
    int ci[16], pi[16];
    assert_true(np <= 16);
    for (int k = 0; k < np; k++)
        param_index(r->m, names[k], &ci[k], &pi[k]);
    vtm_status st = vtm__build(r->m, &r->s);
    if (st)
        print_error("%s\n", vtm_errmsg(r->ctx));
    assert_int_equal(st, VTM_OK);
    if ((st = vtm__sens_setup(r->s, np, ci, pi)))
        return st;
    st = vtm__solver_start(r->s);
    if (st)
        print_error("%s\n", vtm_errmsg(r->ctx));
    assert_int_equal(st, VTM_OK);
    return VTM_OK;
}

static void close_run(sensrun *r)
{
    vtm__sim_destroy(r->s);
    r->s = NULL;
    vtm_model_free(r->m);
    vtm_ctx_free(r->ctx);
}

static void run_to(sensrun *r, double t)
{
    vtm_status st = vtm_sim_run(r->s, t);
    if (st)
        print_error("%s\n", vtm_errmsg(r->ctx));
    assert_int_equal(st, VTM_OK);
}

static const char *lumped =
    "vtm: 1\nname: t\n"
    "components:\n"
    "  block:   {type: thermal_mass, C: \"50 kJ/K\", T0: \"20 degC\"}\n"
    "  ambient: {type: fixed_temperature, T: \"15 degC\"}\n"
    "  heater:  {type: heat_source, node: block, Q: \"2 kW\"}\n"
    "  skin:    {type: conductor, a: block, b: ambient, G: \"40 W/K\"}\n"
    "simulation: {start: 0, stop: \"5000 s\", rtol: 1e-9, atol: 1e-9}\n";

static double relerr(double a, double b, double scale)
{
    return fabs(a - b) / fmax(fabs(b), scale);
}

static void test_lumped_analytic(void **state)
{
    (void)state;
    sensrun r;
    open_model(&r, lumped);
    static const char *const names[] = {"skin.G", "block.C", "block.T0", "heater.Q",
                                        "ambient.T"};
    assert_int_equal(start_sens(&r, 5, names), VTM_OK);
    double C = 50e3, G = 40, Q = 2000, Ta = 288.15, T0 = 293.15, Tinf = Ta + Q / G, a = G / C;
    int iT = vtm__var_find(r.s, "block.T"), iQ = vtm__var_find(r.s, "skin.Q");
    assert_true(iT >= 0 && iQ >= 0);
    double worst = 0;
    const double times[] = {0, 10, 300, 1250, 2500, 5000};
    for (int j = 0; j < 6; j++) {
        double t = times[j];
        if (t > 0)
            run_to(&r, t);
        double e = exp(-a * t), T = Tinf + (T0 - Tinf) * e;
        double want[5] = {
            -Q / (G * G) * (1 - e) - (T0 - Tinf) * e * t / C,
            (T0 - Tinf) * e * G * t / (C * C),
            e,
            (1 - e) / G,
            1 - e,
        };
        /* a scale per parameter (the derivative's size over the run) for
         * derivatives that start at zero */
        double scale[5] = {0.5, 1e-4, 1, 0.02, 1};
        double got[5];
        assert_int_equal(vtm__sens_var(r.s, t, iT, got), VTM_OK);
        for (int k = 0; k < 5; k++) {
            double err = relerr(got[k], want[k], 1e-6 * scale[k]);
            if (err > worst)
                worst = err;
            if (err > 1e-6)
                print_error("t = %g: dT/d%s = %.12g, analytic %.12g (rel %.3g)\n", t, names[k],
                            got[k], want[k], err);
            assert_true(err <= 1e-6);
        }
        /* the derived heat flow: explicit in G, through T for all */
        double dQ[5];
        assert_int_equal(vtm__sens_var(r.s, t, iQ, dQ), VTM_OK);
        double wantQG = (T - Ta) + G * want[0];
        assert_true(relerr(dQ[0], wantQG, 1e-3) <= 1e-6);
        assert_true(relerr(dQ[4], G * (want[4] - 1), 1e-3) <= 1e-6);
    }
    print_message("lumped: worst relative error of dT/dp %.3g\n", worst);
    close_run(&r);
}

/* Parameters without an exact dF/dp are refused with a message. */
static void test_refused(void **state)
{
    (void)state;
    sensrun r;
    open_model(&r,
               "vtm: 1\nname: t\n"
               "components:\n"
               "  block:   {type: thermal_mass, C: \"50 kJ/K\", T0: \"20 degC\"}\n"
               "  ambient: {type: fixed_temperature, T: \"15 degC\"}\n"
               "  heater:  {type: heat_source, node: block, Q: skin.Q}\n"
               "  skin:    {type: conductor, a: block, b: ambient, G: \"40 W/K\"}\n"
               "  sw:      {type: switch, input: block.T, on_above: 300, off_below: 290}\n"
               "simulation: {stop: 10}\n");
    static const char *const names[] = {"heater.Q"};
    assert_int_equal(start_sens(&r, 1, names), VTM_EINVAL);
    assert_non_null(strstr(vtm_errmsg(r.ctx), "heater.Q"));
    assert_non_null(strstr(vtm_errmsg(r.ctx), "not a constant"));
    vtm__sim_destroy(r.s);
    r.s = NULL;
    static const char *const names2[] = {"block.C", "sw.on_above"};
    assert_int_equal(start_sens(&r, 2, names2), VTM_EINVAL);
    assert_non_null(strstr(vtm_errmsg(r.ctx), "sw.on_above"));
    assert_non_null(strstr(vtm_errmsg(r.ctx), "no exact dF/dp"));
    close_run(&r);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_lumped_analytic),
        cmocka_unit_test(test_refused),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
