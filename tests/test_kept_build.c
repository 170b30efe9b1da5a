/*
 * test_kept_build -- the build loading makes (and vtm_model_check makes) is kept on
 * the model for the next vtm_model_run (run.c, "the kept build"). For every public
 * function that takes a model it may change, and for vtm__run and
 * vtm_sim_set_input: a model loaded, passed through it and run writes the same
 * traces and energy CSV, with the same solver counters, as the same model loaded,
 * passed through it and run with a build of the run's own (the kept build dropped
 * by hand); and after the call the model holds no build (vtm_model_check and
 * vtm_model_set_timing: the build of the model as it is). A run takes the build
 * once.
 *
 * The model: a thermal mass heated through an input column, losing heat to a fixed
 * temperature, with a thermostat (events) switching a second heater.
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

#include "study.h"

static char dir[256];
static vtm_ctx *ctx;
static vtm_experiment *exp_heatup; /* loaded once: results borrow its names */

static const char model_text[] =
    "vtm: 1\nname: kept\n"
    "inputs:\n  load: {file: load.csv, time: {column: time, unit: s}, columns: {Q: {column: Q_W, unit: W}}}\n"
    "components:\n"
    "  block:   {type: thermal_mass, C: \"50 kJ/K\", T0: \"20 degC\"}\n"
    "  ambient: {type: fixed_temperature, T: \"20 degC\"}\n"
    "  heater:  {type: heat_source, node: block, Q: load.Q}\n"
    "  skin:    {type: conductor, a: block, b: ambient, G: \"40 W/K\"}\n"
    "  sw:      {type: switch, input: block.T, on_above: \"70 degC\", off_below: \"60 degC\", on: 0, off: 1500}\n"
    "  boost:   {type: heat_source, node: block, Q: sw.y}\n"
    "simulation: {start: 0, stop: \"5000 s\", rtol: 1e-8, atol: 1e-8}\n"
    "outputs:\n  traces: {file: traces.csv, interval: \"50 s\"}\n  energy: {file: energy.csv}\n";

static const char exp_text[] =
    "vtm-experiment: 1\nname: heatup\n"
    "data: {file: data.csv, time: {column: t_s, unit: s}}\n"
    "drive:\n  load: {Q: {column: heater_W, unit: W}}\n"
    "measure:\n  block.T: {column: T_C, unit: degC, sigma: \"0.2 K\"}\n";

static void path_of(char *p, size_t n, const char *name) { snprintf(p, n, "%s/%s", dir, name); }

static void write_file(const char *name, const char *text)
{
    char path[512];
    path_of(path, sizeof path, name);
    FILE *f = fopen(path, "w");
    assert_non_null(f);
    fputs(text, f);
    fclose(f);
}

static char *read_all(const char *name, long *len)
{
    char path[512];
    path_of(path, sizeof path, name);
    FILE *f = fopen(path, "rb");
    assert_non_null(f);
    fseek(f, 0, SEEK_END);
    *len = ftell(f);
    fseek(f, 0, SEEK_SET);
    char *b = malloc((size_t)*len + 1);
    assert_non_null(b);
    assert_int_equal(fread(b, 1, (size_t)*len, f), (size_t)*len);
    fclose(f);
    return b;
}

static int same_file(const char *a, const char *b)
{
    long na, nb;
    char *x = read_all(a, &na), *y = read_all(b, &nb);
    int same = na == nb && !memcmp(x, y, (size_t)na);
    free(x);
    free(y);
    return same;
}

static int setup(void **state)
{
    (void)state;
    snprintf(dir, sizeof dir, "/tmp/vtm_test_kept_XXXXXX");
    assert_non_null(mkdtemp(dir));
    write_file("load.csv", "time,Q_W\n0,2000\n2000,2000\n2000.5,1000\n10000,1000\n");
    write_file("model.yaml", model_text);
    write_file("exp.yaml", exp_text);
    /* data: a heat-up at 2500 W, T(t) = 20 + (Q/G) (1 - exp(-t G/C)) degC, plus a pattern */
    char path[512];
    path_of(path, sizeof path, "data.csv");
    FILE *f = fopen(path, "w");
    assert_non_null(f);
    fprintf(f, "t_s,heater_W,T_C\n");
    for (int i = 0; i <= 40; i++) {
        double t = 50.0 * i;
        fprintf(f, "%g,2500,%.12g\n", t, 20 + 62.5 * (1 - exp(-t * 40 / 50e3)) + 0.1 * sin(i));
    }
    fclose(f);
    ctx = vtm_ctx_new();
    assert_non_null(ctx);
    path_of(path, sizeof path, "exp.yaml");
    if (vtm_experiment_load_file(ctx, path, NULL, &exp_heatup))
        fail_msg("%s", vtm_errmsg(ctx));
    return 0;
}

static int teardown(void **state)
{
    (void)state;
    vtm_experiment_free(exp_heatup);
    vtm_ctx_free(ctx);
    char cmd[512];
    snprintf(cmd, sizeof cmd, "rm -rf '%s'", dir);
    return system(cmd) == 0 ? 0 : -1;
}

static vtm_model *load(void)
{
    char path[512];
    vtm_model *m = NULL;
    path_of(path, sizeof path, "model.yaml");
    if (vtm_model_load_file(ctx, path, &m))
        fail_msg("%s", vtm_errmsg(ctx));
    assert_non_null(m->built); /* the load's build, kept */
    return m;
}

static vtm_experiment *experiment(void) { return exp_heatup; }

/* Run m writing traces and energy as <tag>.csv, <tag>_energy.csv. */
static void run(vtm_model *m, const char *tag, vtm_stats *stats)
{
    char out[512], en[512], name[64];
    snprintf(name, sizeof name, "%s.csv", tag);
    path_of(out, sizeof out, name);
    snprintf(name, sizeof name, "%s_energy.csv", tag);
    path_of(en, sizeof en, name);
    double wall, res, big;
    if (vtm_model_run(m, out, en, 0, stats, &wall, &res, &big))
        fail_msg("%s", vtm_errmsg(ctx));
    assert_null(m->built); /* taken, or never there: used once */
}

/* ---- the calls --------------------------------------------------------------- */

static void c_none(vtm_model *m) { (void)m; }
static void c_set_param(vtm_model *m) { assert_int_equal(vtm_model_set_param(m, "skin.G", 55), VTM_OK); }
static void c_set_setting(vtm_model *m)
{
    assert_int_equal(vtm_model_set_param(m, "simulation.stop", 4000), VTM_OK);
}
static void c_set_text(vtm_model *m)
{
    assert_int_equal(vtm_model_set_param_text(m, "block.C", "40 kJ/K"), VTM_OK);
}
static void c_check(vtm_model *m) { assert_int_equal(vtm_model_check(m), VTM_OK); }
static void c_set_check(vtm_model *m)
{
    c_set_param(m);
    assert_null(m->built);
    c_check(m);
}
static void c_reduction(vtm_model *m)
{
    FILE *f = tmpfile();
    assert_non_null(f);
    assert_int_equal(vtm_model_write_reduction(m, f), VTM_OK);
    fclose(f);
}
static void c_sim_new(vtm_model *m)
{
    vtm_sim *s = NULL;
    assert_int_equal(vtm_sim_new(m, &s), VTM_OK);
    assert_null(m->built);
    assert_int_equal(vtm_sim_run(s, 100), VTM_OK);
    vtm_sim_free(s);
}
/* a hold set through a simulation of the model while the model holds a build
 * (vtm_model_check's, made after the simulation): the hold reaches the run */
static void c_set_input(vtm_model *m)
{
    vtm_sim *s = NULL;
    assert_int_equal(vtm_sim_new(m, &s), VTM_OK);
    c_check(m);
    assert_non_null(m->built);
    assert_int_equal(vtm_sim_set_input(s, "load.Q", 2600), VTM_OK);
    vtm_sim_free(s);
}
static FILE *devnull;
static void c_timing(vtm_model *m)
{
    vtm_sim *before = m->built;
    vtm_model_set_timing(m, devnull);
    assert_ptr_equal(m->built, before); /* the build does not read it */
}
static void c_jacobian(vtm_model *m)
{
    int bad = -1;
    assert_int_equal(vtm_model_check_jacobian(m, 1e-6, NULL, &bad), VTM_OK);
    assert_int_equal(bad, 0);
}
static vtm_compare_result *compared(vtm_model *m)
{
    vtm_experiment *e = experiment();
    vtm_compare_result *r = NULL;
    if (vtm_compare(m, &e, 1, &r))
        fail_msg("%s", vtm_errmsg(ctx));
    return r;
}
static void c_compare(vtm_model *m) { vtm_compare_free(compared(m)); }
static void c_compare_csv(vtm_model *m)
{
    vtm_compare_result *r = compared(m);
    assert_null(m->built);
    assert_int_equal(vtm_model_check(m), VTM_OK); /* a build for vtm_compare_write_csv to drop */
    char path[512];
    path_of(path, sizeof path, "compare.csv");
    assert_int_equal(vtm_compare_write_csv(m, r, path, NULL, 0), VTM_OK);
    vtm_compare_free(r);
}
static void c_output_check(vtm_model *m)
{
    char path[512];
    path_of(path, sizeof path, "somewhere.csv");
    assert_int_equal(vtm_output_check(m, path, "--out", NULL, 0), VTM_OK);
}
static vtm_calibrate_result *calibrated(vtm_model *m)
{
    vtm_experiment *e = experiment();
    const char *p = "skin.G";
    vtm_calibrate_options o = {0};
    o.max_iterations = 3;
    o.gradient = VTM_GRADIENT_FD;
    vtm_calibrate_result *r = NULL;
    if (vtm_calibrate(m, &e, 1, &p, 1, &o, &r))
        fail_msg("%s", vtm_errmsg(ctx));
    return r;
}
static void c_calibrate(vtm_model *m) { vtm_calibrate_free(calibrated(m)); }
/* apply and write, each called while the model holds a build (vtm_model_check's) */
static void c_calibrate_apply(vtm_model *m)
{
    vtm_calibrate_result *r = calibrated(m);
    assert_int_equal(vtm_model_check(m), VTM_OK);
    assert_int_equal(vtm_calibrate_apply(m, r), VTM_OK);
    assert_null(m->built);
    assert_int_equal(vtm_model_check(m), VTM_OK);
    char path[512];
    path_of(path, sizeof path, "fitted.yaml");
    assert_int_equal(vtm_calibrate_write(m, r, path, NULL, 0), VTM_OK);
    vtm_calibrate_free(r);
}
static vtm_diagnosis *diagnosed(vtm_model *m)
{
    vtm_experiment *e = experiment();
    vtm_diagnose_opts o = {0};
    o.threads = 1;
    o.max_accept = 1;
    vtm_diagnosis *d = NULL;
    if (vtm_diagnose(m, &e, 1, &o, &d))
        fail_msg("%s", vtm_errmsg(ctx));
    return d;
}
static void c_diagnose(vtm_model *m)
{
    vtm_diagnosis *d = diagnosed(m);
    assert_null(m->built);
    assert_int_equal(vtm_model_check(m), VTM_OK);
    char path[512];
    path_of(path, sizeof path, "diagnosed.yaml");
    assert_int_equal(vtm_diagnosis_write_model(d, m, path, NULL, 0), VTM_OK);
    vtm_diagnosis_free(d);
}
/* the study layer's run: an experiment's inputs and window for the run only */
static void c_study_run(vtm_model *m)
{
    vtm_experiment *e = experiment();
    vtm__runreq rq = {0};
    const char *v = "block.T";
    double times[3] = {0, 500, 1000}, values[3];
    rq.exp = e;
    rq.nvars = 1;
    rq.vars = &v;
    rq.ntimes = 3;
    rq.times = times;
    rq.values = values;
    if (vtm__run(m, &rq, NULL))
        fail_msg("%s", vtm_errmsg(ctx));
    assert_true(values[2] > values[0]);
}

typedef struct call {
    const char *name;
    void (*fn)(vtm_model *m);
    int keeps;     /* 1: the model holds a build after it */
} call;

static const call calls[] = {
    {"none", c_none, 1},
    {"vtm_model_set_param", c_set_param, 0},
    {"vtm_model_set_param (a setting)", c_set_setting, 0},
    {"vtm_model_set_param_text", c_set_text, 0},
    {"vtm_model_check", c_check, 1},
    {"vtm_model_set_param, vtm_model_check", c_set_check, 1},
    {"vtm_model_write_reduction", c_reduction, 0},
    {"vtm_sim_new", c_sim_new, 0},
    {"vtm_sim_set_input", c_set_input, 0},
    {"vtm_model_set_timing", c_timing, 1},
    {"vtm_model_check_jacobian", c_jacobian, 0},
    {"vtm_compare", c_compare, 0},
    {"vtm_compare_write_csv", c_compare_csv, 0},
    {"vtm_output_check", c_output_check, 0},
    {"vtm_calibrate", c_calibrate, 0},
    {"vtm_calibrate_apply, vtm_calibrate_write", c_calibrate_apply, 0},
    {"vtm_diagnose, vtm_diagnosis_write_model", c_diagnose, 0},
    {"vtm__run", c_study_run, 0},
};

static void same_stats(const vtm_stats *a, const vtm_stats *b)
{
    assert_int_equal(a->steps, b->steps);
    assert_int_equal(a->residuals, b->residuals);
    assert_int_equal(a->jacobians, b->jacobians);
    assert_int_equal(a->nonlinear_iterations, b->nonlinear_iterations);
    assert_int_equal(a->error_test_failures, b->error_test_failures);
    assert_int_equal(a->events, b->events);
    assert_int_equal(a->restarts, b->restarts);
    assert_int_equal(a->quad_error_test_failures, b->quad_error_test_failures);
}

/* Each call, then a run with the kept build (when one is left) against a run that
 * builds its own. */
static void test_each_call(void **state)
{
    (void)state;
    devnull = fopen("/dev/null", "w");
    assert_non_null(devnull);
    vtm_stats none = {0};
    for (size_t k = 0; k < sizeof calls / sizeof calls[0]; k++) {
        const call *c = &calls[k];
        vtm_stats a, b;
        vtm_model *m = load();
        c->fn(m);
        if (c->keeps)
            assert_non_null(m->built);
        else
            assert_null(m->built);
        run(m, "a", &a);
        vtm_model *r = load();
        c->fn(r);
        vtm__model_unbuild(r); /* the reference builds in its run */
        run(r, "b", &b);
        print_message("%-44s steps %ld residuals %ld Jacobians %ld events %ld\n", c->name, a.steps,
                      a.residuals, a.jacobians, a.events);
        same_stats(&a, &b);
        assert_true(same_file("a.csv", "b.csv"));
        assert_true(same_file("a_energy.csv", "b_energy.csv"));
        if (k == 0) {
            none = a;
            assert_true(a.events >= 2); /* the thermostat switched: restarts are compared too */
            char from[512], to[512];
            path_of(from, sizeof from, "a.csv");
            path_of(to, sizeof to, "none.csv");
            assert_int_equal(rename(from, to), 0);
        }
        /* a change reaches the run (the comparison can tell a stale build) */
        if (c->fn == c_set_param || c->fn == c_set_text || c->fn == c_set_input)
            assert_false(same_file("b.csv", "none.csv"));
        /* a second run of the same model builds its own: the same again */
        if (c->fn == c_none) {
            vtm_stats again;
            run(m, "c", &again);
            same_stats(&again, &none);
            assert_true(same_file("c.csv", "none.csv"));
        }
        vtm_model_free(m);
        vtm_model_free(r);
    }
    fclose(devnull);
}

/* A build with the kept one's settings: the run sets what it decides on the kept
 * build (trace interval, first step) as on its own, whatever the options (--out). */
static void test_run_options(void **state)
{
    (void)state;
    vtm_model *m = load();
    assert_int_equal(vtm_model_set_param(m, "outputs.traces.max_rows", 1e6), VTM_OK);
    assert_int_equal(vtm_model_check(m), VTM_OK);
    vtm_stats a, b;
    run(m, "a", &a);
    vtm_model *r = load();
    assert_int_equal(vtm_model_set_param(r, "outputs.traces.max_rows", 1e6), VTM_OK);
    run(r, "b", &b);
    same_stats(&a, &b);
    assert_true(same_file("a.csv", "b.csv"));
    /* traces over their limit: refused with the kept build as without it */
    assert_int_equal(vtm_model_set_param(m, "outputs.traces.max_rows", 10), VTM_OK);
    assert_int_equal(vtm_model_check(m), VTM_EMODEL);
    assert_null(m->built);
    vtm_model_free(m);
    vtm_model_free(r);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_each_call),
        cmocka_unit_test(test_run_options),
    };
    return cmocka_run_group_tests(tests, setup, teardown);
}
