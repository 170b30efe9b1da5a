/*
 * test_kinks -- the integrator at the samples of a piecewise-linear input
 * (solve.c, the kink window): an exact solution checked to the tolerance,
 * the algebraic unknowns consistent at every output, in and out of the
 * windows, and held inputs still restarted at their jumps, stepped onto with
 * their old value (also through the API with no outputs).
 *
 * The model: a prescribed flow m(t) (a flow_source driven by input feed.m,
 * linear between samples 1 s apart, its slope changing at every one) carries
 * liquid at T_in into a volume of mass M and out through a resistance
 * dp = c2 q|q| to a boundary. With the source's efficiency 1 its power
 * dp q is the p/rho the flow gains, so the volume's energy balance is
 *     M cp dT/dt = m cp (T_in - T),   T = T_in - (T_in - T0) exp(-I(t)/M),
 * I(t) = the integral of m (exact: trapezoids, m is piecewise linear); the
 * resistance's flow is m(t) and the volume's pressure p_out + c2 q sqrt(q^2 + d^2),
 * q = m/rho (the quadratic law regularised at d = VTM_Q_SMALL = 1e-5 m^3/s,
 * components/law.c): algebraic unknowns whose slope jumps at every sample.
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

#define NS 41          /* samples at t = 0, 1, ..., 40 s */
#define RHO 1000.0
#define MASS 2.0       /* rho V, V = 2 L [kg] */
#define T_IN 353.15
#define T_0 293.15
#define C2 1e11        /* [Pa s^2/m^6] */
#define P_OUT 1e5

static char dir[256];

static double m_at_sample(int i) { return 0.3 + 0.2 * sin(1.3 * i); }

/* m(t), linear between the samples */
static double m_of(double t)
{
    int i = (int)floor(t);
    if (i >= NS - 1)
        return m_at_sample(NS - 1);
    double u = t - i;
    return m_at_sample(i) + u * (m_at_sample(i + 1) - m_at_sample(i));
}

/* the integral of m from 0 to t */
static double integral_of_m(double t)
{
    double s = 0;
    int i = 0;
    for (; i + 1 <= t && i < NS - 1; i++)
        s += 0.5 * (m_at_sample(i) + m_at_sample(i + 1));
    return s + 0.5 * (m_at_sample(i) + m_of(t)) * (t - i);
}

static const char model_fmt[] =
    "vtm: 1\nname: kinks\n"
    "media:\n  water: {kind: liquid, rho: \"1000 kg/m^3\", cp: \"4200 J/(kg*K)\"}\n"
    "inputs:\n  feed: {file: feed.csv, time: {column: t, unit: s}, columns: {m: {column: m, unit: kg/s}}%s}\n"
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
    scratch_dir(dir, sizeof dir, "test_kinks");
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

typedef struct trace {
    double worst_T, worst_m, worst_p, worst_p_sample;
    long n;
} trace;

static int check_output(void *user, double t, const double *v, int n)
{
    trace *tr = user;
    (void)n;
    double T = T_IN - (T_IN - T_0) * exp(-integral_of_m(t) / MASS), m = m_of(t);
    double q = m / RHO, p = P_OUT + C2 * q * sqrt(q * q + 1e-10);
    tr->worst_T = fmax(tr->worst_T, fabs(v[0] - T));
    tr->worst_m = fmax(tr->worst_m, fabs(v[1] - m));
    tr->worst_p = fmax(tr->worst_p, fabs(v[2] - p));
    if (fabs(t - floor(t + 0.5)) < 1e-9) /* on a sample: a step's end */
        tr->worst_p_sample = fmax(tr->worst_p_sample, fabs(v[2] - p));
    tr->n++;
    return 0;
}

static int count_output(void *user, double t, const double *v, int n)
{
    (void)t, (void)v, (void)n;
    ((trace *)user)->n++;
    return 0;
}

/* Run the model (window on or off), outputs every 0.05 s: on the samples and
 * between them, inside the windows' steps and after. */
static void run(int window, const char *interp, trace *tr, vtm_stats *st, long *kinks)
{
    char text[2048];
    snprintf(text, sizeof text, model_fmt, interp);
    fixture f;
    start_in(&f, text, dir);
    vtm_sim *s = f.sim;
    s->kink_window = window;
    int vars[3] = {vtm_sim_var_index(s, "tank.T"), vtm_sim_var_index(s, "drain.m_flow"),
                   vtm_sim_var_index(s, "tank.p")};
    for (int i = 0; i < 3; i++)
        assert_true(vars[i] >= 0);
    memset(tr, 0, sizeof *tr);
    assert_int_equal(vtm_sim_set_output(s, 0.05, vars, 3, check_output, tr), VTM_OK);
    run_to(&f, 40);
    vtm_sim_stats(s, st);
    *kinks = s->kinks;
    print_message("window %d: %ld outputs, |T - exact| %.3g K, |m - m(t)| %.3g kg/s, "
                  "|p - exact| %.3g Pa (%.3g on the samples); %ld steps, %ld Jacobians, %ld error-test failures, "
                  "%ld restarts, %ld kink windows\n", window, tr->n, tr->worst_T, tr->worst_m,
                  tr->worst_p, tr->worst_p_sample, st->steps, st->jacobians, st->error_test_failures, st->restarts,
                  *kinks);
    finish(&f);
}

/* The exact solution within the tolerance, with the window as without it,
 * and the algebraic unknowns on their equations at every output. */
static void test_exact_through_kinks(void **state)
{
    (void)state;
    trace on, off;
    vtm_stats son, soff;
    long kon, koff;
    run(1, "", &on, &son, &kon);
    run(0, "", &off, &soff, &koff);
    assert_int_equal(on.n, 801);
    /* a window at every sample after the start: every one is a kink (the
     * slope of the last one changes to 0, the input held after it) */
    assert_int_equal(kon, NS - 1);
    assert_int_equal(koff, 0);
    assert_int_equal(son.restarts, 0);
    /* T rises 60 K; rtol 1e-8 of 353 K is 3.5e-6 K a step: the global error
     * stays within 20 of those, as without the window */
    assert_true(on.worst_T < 7e-5);
    assert_true(off.worst_T < 7e-5);
    /* the algebraic unknowns on their equations at every output, on the
     * samples and between them (inside a window steps end on the outputs):
     * m = m(t) and p within 10 times their Newton tolerance (rtol m + atol,
     * rtol p = 1e-3 Pa) */
    assert_true(on.worst_m < 1e-8);
    assert_true(on.worst_p < 1e-2);
    assert_true(off.worst_p < 1e-2);
    /* left out of the error test after a kink, they no longer fail it there */
    assert_true(son.error_test_failures < soff.error_test_failures);
    assert_true(son.jacobians < soff.jacobians);
}

/* A held input (interpolation: previous) still restarts at every jump. */
static void test_held_input_restarts(void **state)
{
    (void)state;
    char text[2048];
    snprintf(text, sizeof text, model_fmt, ", interpolation: previous");
    fixture f;
    start_in(&f, text, dir);
    trace tr;
    memset(&tr, 0, sizeof tr);
    int vars[3] = {vtm_sim_var_index(f.sim, "tank.T"), vtm_sim_var_index(f.sim, "drain.m_flow"),
                   vtm_sim_var_index(f.sim, "tank.p")};
    assert_int_equal(vtm_sim_set_output(f.sim, 0.5, vars, 3, count_output, &tr), VTM_OK);
    /* run in pieces ending on samples: a jump at the end of one call is
     * restarted there, not skipped by the next call */
    for (int t = 5; t <= 40; t += 5)
        run_to(&f, t);
    vtm_stats st;
    vtm_sim_stats(f.sim, &st);
    print_message("held: %ld restarts, %ld kink windows\n", st.restarts, f.sim->kinks);
    assert_int_equal(st.restarts, NS - 1);
    assert_int_equal(f.sim->kinks, 0);
    /* T against the held flow's exact solution: I(t) = the sum of m_i */
    double I = 0;
    for (int i = 0; i < NS - 1; i++)
        I += m_at_sample(i);
    double T = T_IN - (T_IN - T_0) * exp(-I / MASS);
    int k = vtm_sim_var_index(f.sim, "tank.T");
    print_message("T(40 s) %.12g, exact %.12g\n", vtm_sim_var_value(f.sim, k), T);
    assert_true(fabs(vtm_sim_var_value(f.sim, k) - T) < 7e-5); /* as for the linear input */
    assert_int_equal(tr.n, 81);
    finish(&f);
}

/* ---- a held input through the API (the step onto a jump sees the old value) ----
 * With m held at m_i on [i, i + 1) s, I(t) is the sum of the m_i before t plus
 * m_i (t - i) in the current interval. Before the fix, a run with no outputs
 * failed at t = 9 s (IDA_ERR_FAIL) and one with outputs failed the error test
 * about 19 times a jump. */

/* the integral of the held m from 0 to t */
static double held_integral_of_m(double t)
{
    double s = 0;
    int i = 0;
    for (; i + 1 <= t && i < NS - 1; i++)
        s += m_at_sample(i);
    return s + m_at_sample(i) * (t - i);
}

/* the model with the input held */
static const char *held_text(void)
{
    static char text[2048];
    snprintf(text, sizeof text, model_fmt, ", interpolation: previous");
    return text;
}

/* T against the held flow's exact solution at the simulation's time */
static double held_T_error(fixture *f)
{
    double t = vtm_sim_time(f->sim);
    double T = T_IN - (T_IN - T_0) * exp(-held_integral_of_m(t) / MASS);
    return fabs(var(f, "tank.T") - T);
}

/* No outputs, one call to the end: past every jump, T exact to the
 * tolerance, one restart per jump, and the steps ending on a jump free of
 * it (before: IDA_ERR_FAIL at t = 9 s). */
static void test_held_no_outputs(void **state)
{
    (void)state;
    fixture f;
    start_in(&f, held_text(), dir);
    run_to(&f, 40);
    vtm_stats st;
    vtm_sim_stats(f.sim, &st);
    double err = held_T_error(&f);
    print_message("no outputs: |T - exact| %.3g K at 40 s; %ld steps, %ld error-test failures, "
                  "%ld restarts\n", err, st.steps, st.error_test_failures, st.restarts);
    assert_int_equal(st.restarts, NS - 1);
    /* T rises 60 K; rtol 1e-8 of 353 K is 3.5e-6 K a step: within 20 of those
     * (as for the linear input) */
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
typedef struct held_trace {
    double worst_m, worst_m_sample;
    long n;
} held_trace;

static int check_held_output(void *user, double t, const double *v, int n)
{
    held_trace *tr = user;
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
    start_in(&f, held_text(), dir);
    held_trace tr;
    memset(&tr, 0, sizeof tr);
    int v = index_of(&f, "drain.m_flow");
    assert_int_equal(vtm_sim_set_output(f.sim, 0.25, &v, 1, check_held_output, &tr), VTM_OK);
    double worst = 0;
    for (double t = 2.5; t <= 40; t += 2.5) {
        run_to(&f, t);
        worst = fmax(worst, held_T_error(&f));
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
        cmocka_unit_test(test_exact_through_kinks),
        cmocka_unit_test(test_held_input_restarts),
        cmocka_unit_test(test_held_no_outputs),
        cmocka_unit_test(test_held_outputs),
    };
    return cmocka_run_group_tests(tests, setup, teardown);
}
