/*
 * test_oom -- every allocation of loading, building and running a model
 * fails in turn (fault injection after SQLite's and Lua's failing
 * allocators): the library must answer VTM_ENOMEM (or succeed), never
 * crash, and free what it took (tests/memcheck.sh runs this under valgrind).
 */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdio.h>
#include <string.h>
#include <cmocka.h>

#include "internal.h"

static const char *model =
    "vtm: 1\nname: oom\n"
    "media:\n  coolant: {kind: liquid, rho: 1040, cp: 3600}\n  air: {kind: ideal_gas, molar_mass: 0.029, cp: 1006}\n"
    "tables:\n  gc: {x: {unit: kg/s, values: [0, 1, 4]}, y: {unit: W/K, values: [0, 800, 2000]}}\n"
    "components:\n"
    "  tank: {type: volume, medium: coolant, V: \"2 L\", T0: \"85 degC\", reference: true, p0: \"1.5 bar\"}\n"
    "  jacket: {type: volume, medium: coolant, V: \"8 L\", T0: \"85 degC\", heat: \"40 kW\"}\n"
    "  pump: {type: pump, from: tank, to: jacket, speed: \"300 rad/s\", R1: 2.0, R3: 2.0e9}\n"
    "  air_in: {type: boundary, medium: air, p: 101325, T: \"25 degC\"}\n"
    "  air_out: {type: boundary, medium: air, p: 101000, T: \"25 degC\"}\n"
    "  radiator: {type: heat_exchanger, hot: {from: jacket, to: tank, c2: 5.0e9},\n"
    "             cold: {from: air_in, to: air_out, c: 75, e: 2}, Gc: {lookup: gc, x: radiator.cold.m_flow}}\n"
    "  ctl: {type: pi, measured: jacket.T, setpoint: \"90 degC\", kp: 2, ki: 0.1, limits: [0, 1]}\n"
    "  sw: {type: switch, input: jacket.T, on_above: \"95 degC\", off_below: \"90 degC\"}\n"
    "outputs:\n  traces: {interval: 10, variables: [jacket.T, radiator.Q]}\n"
    "simulation: {stop: 100}\n";

/* One attempt with the k-th allocation failing; returns 1 when no
 * allocation failed (k is past the last one). The context is shared: its
 * unit database is loaded once (UDUNITS-2 allocates on its own). */
static int attempt(vtm_ctx *ctx, long k, int *bad)
{
    vtm_status st;
    vtm_model *m = NULL;
    vtm_sim *s = NULL;
    vtm__fault_countdown = k;
    st = vtm_model_load_string(ctx, model, "oom.yaml", ".", &m);
    if (!st)
        st = vtm_sim_new(m, &s);
    if (!st)
        st = vtm_sim_run(s, 100);
    int untouched = vtm__fault_countdown > 0;
    vtm__fault_countdown = -1;
    /* an allocation failure may surface as the error of the step that needed
     * it, but must say so */
    if (st != VTM_OK && st != VTM_ENOMEM && !strstr(vtm_errmsg(ctx), "memory")) {
        print_error("k = %ld: status %d: %s\n", k, st, vtm_errmsg(ctx));
        (*bad)++;
    }
    if (untouched && st != VTM_OK) {
        print_error("k = %ld: no allocation failed but status %d: %s\n", k, st, vtm_errmsg(ctx));
        (*bad)++;
    }
    vtm_sim_free(s);
    vtm_model_free(m);
    return untouched;
}

static void test_every_allocation_fails_once(void **state)
{
    int bad = 0;
    long k = 0;
    vtm_ctx *ctx = vtm_ctx_new();
    assert_non_null(ctx);
    vtm_model *warm = NULL;
    assert_int_equal(vtm_model_load_string(ctx, model, "oom.yaml", ".", &warm), VTM_OK);
    vtm_model_free(warm);
    while (!attempt(ctx, k, &bad) && k < 200000)
        k++;
    printf("%ld allocations failed in turn\n", k);
    assert_true(k > 100);
    assert_int_equal(bad, 0);
    vtm_ctx_free(ctx);
}

/* The whole path `vtm run` takes: load, --set (a parameter and a setting),
 * check, vtm_model_run writing both CSVs. Here an allocation failure must
 * come out as VTM_ENOMEM (exit status 4), not as a model, solver or file
 * error, wherever it happens. */
static int run_attempt(vtm_ctx *ctx, long k, int *bad)
{
    vtm_model *m = NULL;
    vtm__fault_countdown = k;
    vtm_status st = vtm_model_load_string(ctx, model, "oom.yaml", ".", &m);
    if (!st)
        st = vtm_model_set_param_text(m, "jacket.V", "9 L");
    if (!st)
        st = vtm_model_set_param_text(m, "simulation.stop", "50 s");
    if (!st)
        st = vtm_model_check(m);
    if (!st)
        st = vtm_model_run(m, "oom_traces.csv", "oom_energy.csv", 0, NULL, NULL, NULL, NULL);
    int untouched = vtm__fault_countdown > 0;
    vtm__fault_countdown = -1;
    if (st != VTM_OK && st != VTM_ENOMEM) {
        print_error("k = %ld: status %s: %s\n", k, vtm_status_name(st), vtm_errmsg(ctx));
        (*bad)++;
    }
    if (untouched && st != VTM_OK) {
        print_error("k = %ld: no allocation failed but status %d: %s\n", k, st, vtm_errmsg(ctx));
        (*bad)++;
    }
    vtm_model_free(m);
    return untouched;
}

static void test_run_allocation_fails_as_enomem(void **state)
{
    int bad = 0;
    long k = 0;
    vtm_ctx *ctx = vtm_ctx_new();
    assert_non_null(ctx);
    vtm_model *warm = NULL;
    assert_int_equal(vtm_model_load_string(ctx, model, "oom.yaml", ".", &warm), VTM_OK);
    vtm_model_free(warm);
    while (!run_attempt(ctx, k, &bad) && k < 200000)
        k++;
    printf("%ld allocations of a run failed in turn\n", k);
    remove("oom_traces.csv");
    remove("oom_energy.csv");
    assert_true(k > 100);
    assert_int_equal(bad, 0);
    vtm_ctx_free(ctx);
}

/* A new context (the registry of built-in types) under the same treatment. */
static void test_context_allocation_fails(void **state)
{
    for (long k = 0; k < 1000; k++) {
        vtm__fault_countdown = k;
        vtm_ctx *ctx = vtm_ctx_new();
        int untouched = vtm__fault_countdown > 0;
        vtm__fault_countdown = -1;
        vtm_ctx_free(ctx);
        if (untouched) {
            assert_non_null(ctx);
            return;
        }
    }
    fail_msg("vtm_ctx_new allocates more than 1000 times");
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_every_allocation_fails_once),
        cmocka_unit_test(test_context_allocation_fails),
        cmocka_unit_test(test_run_allocation_fails_as_enomem),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
