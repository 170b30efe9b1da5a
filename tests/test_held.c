/*
 * test_held -- a flow driven by a held input (interpolation: previous, a
 * zero-order hold) through the C API with no outputs: the run goes past the
 * jumps, the volume it fills follows the exact solution, and the steps that
 * end on a jump do not integrate across it (few error-test failures).
 *
 * The model (as tests/test_kinks.c): a flow_source driven by feed.m carries
 * liquid at T_in into a volume of mass M and out through a resistance to a
 * boundary, so M cp dT/dt = m cp (T_in - T) and
 *     T = T_in - (T_in - T0) exp(-I(t)/M),
 * I(t) = the integral of m: with m held at m_i on [i, i + 1) s, the sum of
 * the m_i before t plus m_i (t - i) in the current interval. The resistance's
 * flow and the volume's pressure are algebraic unknowns that jump at every
 * sample.
 */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>
#include <cmocka.h>

#include "internal.h"
#include "fixture.h"

#define NS 41 /* samples at t = 0, 1, ..., 40 s */
#define MASS 2.0 /* rho V, V = 2 L [kg] */
#define T_IN 353.15
#define T_0 293.15

static char dir[256];

static double m_at_sample(int i) { return 0.3 + 0.2 * sin(1.3 * i); }

/* the integral of the held m from 0 to t */
static double integral_of_m(double t)
{
    double s = 0;
    int i = 0;
    for (; i + 1 <= t && i < NS - 1; i++)
        s += m_at_sample(i);
    return s + m_at_sample(i) * (t - i);
}

static const char model[] =
    "vtm: 1\nname: held\n"
    "media:\n  water: {kind: liquid, rho: \"1000 kg/m^3\", cp: \"4200 J/(kg*K)\"}\n"
    "inputs:\n  feed: {file: feed.csv, time: {column: t, unit: s}, columns: {m: {column: m, unit: kg/s}}, "
    "interpolation: previous}\n"
    "components:\n"
    "  inlet:  {type: boundary, medium: water, p: \"1 bar\", T: \"80 degC\"}\n"
    "  source: {type: flow_source, from: inlet, to: tank, m_flow: feed.m, efficiency: 1}\n"
    "  tank:   {type: volume, medium: water, V: \"2 L\", T0: \"20 degC\"}\n"
    "  drain:  {type: resistance, from: tank, to: outlet, c2: 1e11}\n"
    "  outlet: {type: boundary, medium: water, p: \"1 bar\", T: \"20 degC\"}\n"
    "simulation: {start: 0, stop: \"40 s\", rtol: 1e-8, atol: 1e-8}\n";

static int setup(void **state)
{
    (void)state;
    scratch_dir(dir, sizeof dir, "test_held");
    char path[512];
    snprintf(path, sizeof path, "%s/feed.csv", dir);
    FILE *f = fopen(path, "w");
    assert_non_null(f);
    fprintf(f, "t,m\n");
    for (int i = 0; i < NS; i++)
        fprintf(f, "%d,%.17g\n", i, m_at_sample(i));
    fclose(f);
    return 0;
}

static int teardown(void **state)
{
    (void)state;
    return scratch_remove(dir);
}

/* T against the exact solution at the simulation's time */
static double T_error(fixture *f)
{
    double t = vtm_sim_time(f->sim);
    double T = T_IN - (T_IN - T_0) * exp(-integral_of_m(t) / MASS);
    return fabs(var(f, "tank.T") - T);
}

/* No outputs, one call to the end: past every jump, T exact to the
 * tolerance, one restart per jump, and the steps ending on a jump free of
 * it (before: IDA_ERR_FAIL at t = 9 s). */
static void test_held_no_outputs(void **state)
{
    (void)state;
    fixture f;
    start_in(&f, model, dir);
    run_to(&f, 40);
    vtm_stats st;
    vtm_sim_stats(f.sim, &st);
    double err = T_error(&f);
    print_message("no outputs: |T - exact| %.3g K at 40 s; %ld steps, %ld error-test failures, "
                  "%ld restarts\n", err, st.steps, st.error_test_failures, st.restarts);
    assert_int_equal(st.restarts, NS - 1);
    /* T rises 60 K; rtol 1e-8 of 353 K is 3.5e-6 K a step: within 20 of those
     * (as test_kinks) */
    assert_true(err < 7e-5);
    /* the flow on its held value: the left one up to a jump, the right one
     * after its restart */
    assert_true(fabs(var(&f, "drain.m_flow") - m_at_sample(NS - 1)) < 1e-8);
    /* a step onto a jump that saw the new value failed the error test about
     * 19 times a jump (an interval of constant flow needs none) */
    assert_true(st.error_test_failures < NS - 1);
    finish(&f);
}

/* With outputs, and in calls ending between and on samples: the same
 * solution, the values at a jump's time the right-hand ones. */
typedef struct trace {
    double worst_m, worst_m_sample;
    long n;
} trace;

static int check_output(void *user, double t, const double *v, int n)
{
    trace *tr = user;
    (void)n;
    int i = (int)floor(t + 1e-9);
    double m = m_at_sample(i < NS - 1 ? i : NS - 1);
    tr->worst_m = fmax(tr->worst_m, fabs(v[0] - m));
    if (fabs(t - floor(t + 0.5)) < 1e-9)
        tr->worst_m_sample = fmax(tr->worst_m_sample, fabs(v[0] - m));
    tr->n++;
    return 0;
}

static void test_held_outputs(void **state)
{
    (void)state;
    fixture f;
    start_in(&f, model, dir);
    trace tr;
    memset(&tr, 0, sizeof tr);
    int v = index_of(&f, "drain.m_flow");
    assert_int_equal(vtm_sim_set_output(f.sim, 0.25, &v, 1, check_output, &tr), VTM_OK);
    double worst = 0;
    for (double t = 2.5; t <= 40; t += 2.5) {
        run_to(&f, t);
        worst = fmax(worst, T_error(&f));
    }
    vtm_stats st;
    vtm_sim_stats(f.sim, &st);
    print_message("outputs: %ld, |T - exact| %.3g K, |m - m_i| %.3g kg/s (%.3g on the samples); "
                  "%ld steps, %ld error-test failures, %ld restarts\n", tr.n, worst, tr.worst_m,
                  tr.worst_m_sample, st.steps, st.error_test_failures, st.restarts);
    assert_int_equal(tr.n, 161);
    assert_int_equal(st.restarts, NS - 1);
    assert_true(worst < 7e-5);
    assert_true(tr.worst_m < 1e-8); /* at a sample: the new value */
    assert_true(st.error_test_failures < NS - 1);
    finish(&f);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_held_no_outputs),
        cmocka_unit_test(test_held_outputs),
    };
    return cmocka_run_group_tests(tests, setup, teardown);
}
