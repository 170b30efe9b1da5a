/*
 * test_events -- event storms are caught with a named error, and a fast but
 * finite switching rate is not a storm.
 *
 * A switch fed back through a lag is a relaxation oscillator: off (y = 1) the
 * lag rises from 0.4 to 0.6 in tau ln 1.5, on (y = 0) it falls back in the
 * same time; from y0 = 0.5 the first switching comes after tau ln 1.25. With
 * tau = 1 ns that is a storm (10^11 events over the run): the run stops at
 * once with "event storm", the time and the switch's name. With tau = 1 ms
 * over 1 s it is 2466 events in closed form, all of which must happen.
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

static const char *oscillator(const char *tau, const char *stop)
{
    static char text[1024];
    snprintf(text, sizeof text,
             "vtm: 1\nname: relaxation\ncomponents:\n"
             "  sw:    {type: switch, input: sense.y, on_above: 0.6, off_below: 0.4, on: 0, off: 1}\n"
             "  sense: {type: lag, input: sw.y, tau: \"%s\", y0: 0.5}\n"
             "simulation: {stop: %s, rtol: 1e-8, atol: 1e-8}\n",
             tau, stop);
    return text;
}

static void test_storm_is_named(void **state)
{
    (void)state;
    vtm_ctx *ctx = vtm_ctx_new();
    vtm_model *m = NULL;
    vtm_sim *s = NULL;
    if (vtm_model_load_string(ctx, oscillator("1 ns", "100"), "storm.yaml", ".", &m) ||
        vtm_sim_new(m, &s))
        fail_msg("%s", vtm_errmsg(ctx));
    assert_int_equal(vtm_sim_run(s, 100), VTM_ESOLVER);
    const char *msg = vtm_errmsg(ctx);
    print_message("%s\n", msg);
    assert_non_null(strstr(msg, "event storm at t = "));
    assert_non_null(strstr(msg, "firing in sw in "));
    /* it stops where the storm is: 101 events of 0.405 ns after 0.22 ns */
    double t = vtm_sim_time(s), period = 1e-9 * log(1.5);
    assert_true(t < 1e-9 * log(1.25) + 110 * period);
    double tm = atof(strstr(msg, "t = ") + 4);
    assert_float_equal(tm, t, 1e-3 * t);
    vtm_stats st;
    vtm_sim_stats(s, &st);
    assert_true(st.events <= 101 + s->nroots);
    vtm_sim_free(s);
    vtm_model_free(m);
    vtm_ctx_free(ctx);
}

static void test_fast_switching_is_not_a_storm(void **state)
{
    (void)state;
    vtm_ctx *ctx = vtm_ctx_new();
    vtm_model *m = NULL;
    vtm_sim *s = NULL;
    if (vtm_model_load_string(ctx, oscillator("1 ms", "1"), "fast.yaml", ".", &m) ||
        vtm_sim_new(m, &s))
        fail_msg("%s", vtm_errmsg(ctx));
    double tau = 1e-3, t1 = tau * log(1.25), period = tau * log(1.5);
    /* the first switching: just before, off; just after, on */
    if (vtm_sim_run(s, t1 * 0.999))
        fail_msg("%s", vtm_errmsg(ctx));
    int state_i = vtm_sim_var_index(s, "sw.state");
    assert_float_equal(vtm_sim_var_value(s, state_i), 0, 0);
    if (vtm_sim_run(s, t1 * 1.001))
        fail_msg("%s", vtm_errmsg(ctx));
    assert_float_equal(vtm_sim_var_value(s, state_i), 1, 0);
    if (vtm_sim_run(s, 1.0))
        fail_msg("%s", vtm_errmsg(ctx));
    vtm_stats st;
    vtm_sim_stats(s, &st);
    long expect = 1 + (long)floor((1.0 - t1) / period);
    print_message("%ld events, %ld expected\n", st.events, expect);
    assert_int_equal(st.events, expect);
    vtm_sim_free(s);
    vtm_model_free(m);
    vtm_ctx_free(ctx);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_storm_is_named),
        cmocka_unit_test(test_fast_switching_is_not_a_storm),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
