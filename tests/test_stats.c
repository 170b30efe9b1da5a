/*
 * test_stats -- the run's counters (vtm_sim_stats) are IDAS's own, summed over
 * every restart: the Jacobian and residual counts equal the calls IDAS made
 * to libvtm's callbacks (counted independently in the simulation), through
 * events, held-input restarts and consistent-initialisation retries; so do
 * the energy accounts' error-test failures (vtm_stats.quad_error_test_failures).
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

static void check_counts(vtm_sim *s, long min_restarts)
{
    vtm_stats st;
    vtm_sim_stats(s, &st);
    print_message("steps %ld residuals %ld (calls %ld) jacobians %ld (calls %ld) restarts %ld "
                  "events %ld error-test failures %ld, of the accounts %ld (rate calls %ld, "
                  "IDACalcIC %ld)\n", st.steps, st.residuals, s->calls_res, st.jacobians,
                  s->calls_jac, st.restarts, st.events, st.error_test_failures,
                  st.quad_error_test_failures, s->calls_quad, s->calls_ic);
    assert_true(st.steps > 0);
    assert_true(st.restarts >= min_restarts);
    assert_int_equal(st.jacobians, s->calls_jac);
    assert_int_equal(st.residuals, s->calls_res);
    assert_true(st.nonlinear_iterations <= st.residuals);
    /* the accounts' rates are evaluated once in each IDACalcIC's setup
     * (IDAInitialSetup) and once per step attempt that passed the states'
     * error test, which the accounts' test then accepts (a step) or rejects:
     * so their error-test failures, harvested across IDAReInit (which keeps
     * IDAS's count) and IDAQuadReInit (which zeroes it), are the calls less
     * the steps and the setups */
    if (s->nacc > 0)
        assert_int_equal(st.quad_error_test_failures, s->calls_quad - st.steps - s->calls_ic);
    else
        assert_int_equal(st.quad_error_test_failures, 0);
}

static void run_text(const char *text, double stop, long min_restarts)
{
    vtm_ctx *ctx = vtm_ctx_new();
    vtm_model *m = NULL;
    vtm_sim *s = NULL;
    assert_non_null(ctx);
    if (vtm_model_load_string(ctx, text, "stats.yaml", ".", &m) || vtm_sim_new(m, &s))
        fail_msg("%s", vtm_errmsg(ctx));
    /* counted from the start: consistent initialisation included */
    if (vtm_sim_run(s, stop))
        fail_msg("%s", vtm_errmsg(ctx));
    check_counts(s, min_restarts);
    vtm_sim_free(s);
    vtm_model_free(m);
    vtm_ctx_free(ctx);
}

/* A heater switched with hysteresis: every switching restarts IDAS. */
static void test_counts_through_events(void **state)
{
    (void)state;
    run_text("vtm: 1\nname: hysteresis\ncomponents:\n"
             "  block: {type: thermal_mass, C: \"10 kJ/K\", T0: \"30 degC\"}\n"
             "  amb: {type: fixed_temperature, T: \"20 degC\"}\n"
             "  loss: {type: conductor, a: block, b: amb, G: \"10 W/K\"}\n"
             "  sw: {type: switch, input: block.T, on_above: \"60 degC\", off_below: \"40 degC\", on: 0, off: 1000}\n"
             "  heater: {type: heat_source, node: block, Q: sw.y}\n"
             "simulation: {stop: 5000, rtol: 1e-8, atol: 1e-8}\n",
             5000, 3);
}

/* The shipped car model: flows, a thermostat, a fan switch, input breakpoints;
 * at 1e-3 also restarts after corrector failures. */
static void car_at(double tol)
{
    const char *src = getenv("VTM_SOURCE_DIR");
    char *path = vtm__strfmt("%s/models/car_udds.yaml", src ? src : "..");
    vtm_ctx *ctx = vtm_ctx_new();
    vtm_model *m = NULL;
    vtm_sim *s = NULL;
    if (vtm_model_load_file(ctx, path, &m))
        fail_msg("%s", vtm_errmsg(ctx));
    m->rtol = m->atol = tol;
    if (vtm_sim_new(m, &s) || vtm_sim_run(s, m->stop))
        fail_msg("%s", vtm_errmsg(ctx));
    print_message("rtol = atol = %g: %ld restarts after corrector failures\n", tol,
                  s->rescue_count);
    check_counts(s, 10);
    vtm_sim_free(s);
    vtm_model_free(m);
    vtm_ctx_free(ctx);
    free(path);
}

static void test_counts_car(void **state)
{
    (void)state;
    car_at(1e-5);
    car_at(1e-3);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_counts_through_events),
        cmocka_unit_test(test_counts_car),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
