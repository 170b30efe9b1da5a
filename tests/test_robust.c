/*
 * test_robust -- core weaknesses the issue-7 plugins ran into, each against a
 * closed form or the message it must give: a state driven out of a
 * component's domain failing with that component's message rather than the
 * NaN terms the retries end on.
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

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_domain_message_over_nan),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
